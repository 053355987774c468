#include "raygrid/math/cpu_features.h"

namespace raygrid {

// libgcc's checks cover the operating system's saving of the vector registers (XCR0) too; each
// answer is asked once.
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
bool cpuHasAvx() {
  static const bool on = (__builtin_cpu_init(), __builtin_cpu_supports("avx"));
  return on;
}
bool cpuHasAvx2() {
  static const bool on = (__builtin_cpu_init(), __builtin_cpu_supports("avx2"));
  return on;
}
bool cpuHasAvx512() {
  static const bool on =
      (__builtin_cpu_init(),
       __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl"));
  return on;
}
#else
bool cpuHasAvx() { return false; }
bool cpuHasAvx2() { return false; }
bool cpuHasAvx512() { return false; }
#endif

}  // namespace raygrid
