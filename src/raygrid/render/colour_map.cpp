#include "raygrid/render/colour_map.h"

#include <algorithm>

namespace raygrid {

namespace {

// c0 … c6 per channel of c0 + x·(c1 + x·(c2 + …)), as published (shadertoy.com/view/WlfXRN).
constexpr double kViridis[7][3] = {
    {0.2777273272234177, 0.005407344544966578, 0.3340998053353061},
    {0.1050930431085774, 1.404613529898575, 1.384590162594685},
    {-0.3308618287255563, 0.214847559468213, 0.09509516302823659},
    {-4.634230498983486, -5.799100973351585, -19.33244095627987},
    {6.228269936347081, 14.17993336680509, 56.69055260068105},
    {4.776384997670288, -13.74514537774601, -65.35303263337234},
    {-5.435455855934631, 4.645852612178535, 26.3124352495832},
};

}  // namespace

Color viridis(double x) {
  x = x >= 0 ? std::min(x, 1.0) : 0.0;  // NaN too goes to 0
  double c[3];
  for (int k = 0; k < 3; ++k) {
    double v = kViridis[6][k];
    for (int i = 5; i >= 0; --i) v = v * x + kViridis[i][k];
    c[k] = std::clamp(v, 0.0, 1.0);
  }
  return {c[0], c[1], c[2]};
}

}  // namespace raygrid
