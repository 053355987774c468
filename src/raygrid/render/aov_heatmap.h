// How an AOV is shown in 8 bits (PNG, PPM, the viewer): counts through viridis from 0 to a
// stated top, normals moved from [-1, 1] into [0, 1]; and the range of counts, for the legend.
#pragma once

#include <cstdint>
#include <string>

#include "raygrid/render/render_settings.h"
#include "raygrid/scene/image.h"

namespace raygrid {

struct AovRange {
  double min = 0, max = 0, mean = 0;  // of the first channel over the pixels counted
  std::uint64_t pixels = 0;           // 0: no pixel counted, and the other fields are 0
};

// Over the pixels whose weight is positive (Film::weights: the rendered ones), every pixel
// when weights is null.
AovRange aovRange(const Image& values, const Image* weights = nullptr);

// The count shown as the map's top colour: `requested` when positive, else the image's max (at
// least 1, so that an image of zeros is all the bottom colour).
double heatmapTop(const AovRange& range, double requested);

// The 8-bit view of an AOV image: for cells and tests, count c becomes viridis(c / top) (0 the
// bottom colour #440154, top and above the top colour #FDE725); normals 0.5·(n + 1) (a miss,
// 0, stays black); the others unchanged (the writer clamps them).
Image aovDisplayImage(Image values, Aov aov, double top);

// "cells per ray: min 0, max 37, mean 8.214 over 65536 pixels; colour map viridis 0 to 37".
std::string aovLegendText(Aov aov, const AovRange& range, double top);
// The same for the viewer's status bar: "cells 0-37 mean 8.21 (map 0-37)".
std::string aovLegendShort(Aov aov, const AovRange& range, double top);

}  // namespace raygrid
