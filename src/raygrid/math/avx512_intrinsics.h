// <immintrin.h> for the files compiled for AVX-512 (src/raygrid/CMakeLists.txt), with the
// warnings that GCC 12's AVX-512 headers raise at every use of some intrinsics silenced.
#pragma once

// Those intrinsics start from a deliberately undefined register (_mm512_undefined_pd), which
// -Wmaybe-uninitialized and -Wuninitialized report wherever they are inlined.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#include <immintrin.h>
