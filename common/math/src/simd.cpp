#include "mhg/math/simd.h"

#include <cstdlib>
#include <string>

namespace mhg {

bool wideSimd() {
#if defined(__x86_64__) && defined(__GNUC__)
  static const bool cpuHas = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  const char* simd = std::getenv("MHG_SIMD");
  return cpuHas && !(simd && std::string(simd) == "portable");
#else
  return false;
#endif
}

}  // namespace mhg
