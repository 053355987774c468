// What 'render --aov' writes: the AOV's values to PFM and EXR, its 8-bit view to PNG and PPM, and
// for the counts their range on stderr, so that renders at two grid resolutions can be compared.
#pragma once

#include <cstdio>
#include <string>

#include "raygrid/render/renderer.h"

namespace raygrid {

// The image to save at outputPath for the renderer's finished AOV render. For cells and tests it
// prints aovLegendText's line on `log` (nothing when it is null: --quiet); top is --aov-max (0: the
// image's max).
Image aovOutputImage(const Renderer& renderer, const std::string& outputPath, double top, std::FILE* log);

}  // namespace raygrid
