// x^e for the exponents of shading (Phong shininess, spot drop-off): integer exponents, which is
// nearly every scene's, by repeated squaring instead of a libm pow call.
#pragma once

#include <cmath>
#include <cstdint>

namespace raygrid {

// The largest exponent taken by squaring (20 squarings).
constexpr double kMaxSquaredExponent = double(1 << 20);

// x^e for x in [0, 1] (a cosine) and e >= 0. Integer e up to kMaxSquaredExponent: by squaring,
// a relative error that grows with e, below e·2⁻⁵² (3·10⁻¹⁶ at e = 1, 7·10⁻¹⁴ at e = 300):
// far below what any image channel holds; otherwise pow itself.
inline double shadingPower(double x, double e) {
  if (!(e >= 0 && e <= kMaxSquaredExponent) || e != std::floor(e)) return std::pow(x, e);
  auto n = std::uint32_t(e);
  double result = 1, base = x;
  while (n) {
    if (n & 1) result *= base;
    n >>= 1;
    if (n) {
      base *= base;
      // Far below what any 8- or 16-bit channel shows: stop before the subnormals, which
      // cost a hundred cycles a multiplication.
      if (base < 1e-150) return result * 0.0;
    }
  }
  return result;
}

}  // namespace raygrid
