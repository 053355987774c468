// Viridis, the perceptual colour map the count AOVs are drawn with: lightness rises evenly from
// dark blue to yellow, so equal steps of a count look like equal steps of colour, in grey too.
#pragma once

#include "raygrid/math/vec3.h"

namespace raygrid {

// Viridis (van der Walt and Smith, matplotlib 2.0) at x in [0, 1], clamped outside: Matt Zucker's
// published degree-6 minimax fit of the BIDS table (CC0); at 0, 1/2 and 1 it is within 4/255 of
// viridis' published #440154, #21918C and #FDE725.
// Linear in the sense of the PNG writer: the values are written as they are, no sRGB curve.
Color viridis(double x);

}  // namespace raygrid
