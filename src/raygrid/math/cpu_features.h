// What the processor offers beyond x86-64's baseline, asked at run time: the kernels compiled for
// AVX, AVX2 or AVX-512 run only where these say so, so the one binary runs on any x86-64.
#pragma once

namespace raygrid {

bool cpuHasAvx();
bool cpuHasAvx2();
// AVX-512 F, DQ and VL: what every lane kernel compiled for AVX-512 may use.
bool cpuHasAvx512();

}  // namespace raygrid
