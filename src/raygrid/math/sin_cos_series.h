// The Taylor coefficients of sinCos2Pi, on their own: the scalar form (sampling.h) and the lane
// form of light sampling (render/light_lanes.cpp) evaluate the same series, so they round alike.
#pragma once

namespace raygrid {

// 1/(2k+1)! and 1/(2k)! with alternating signs, highest power first (Horner's scheme).
inline constexpr double kSinSeries[] = {-1.0 / 1307674368000, 1.0 / 6227020800, -1.0 / 39916800, 1.0 / 362880,
                                        -1.0 / 5040,          1.0 / 120,        -1.0 / 6,        1};
inline constexpr double kCosSeries[] = {1.0 / 20922789888000,
                                        -1.0 / 87178291200,
                                        1.0 / 479001600,
                                        -1.0 / 3628800,
                                        1.0 / 40320,
                                        -1.0 / 720,
                                        1.0 / 24,
                                        -0.5,
                                        1};

}  // namespace raygrid
