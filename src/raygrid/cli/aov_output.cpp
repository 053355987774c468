#include "raygrid/cli/aov_output.h"

#include <fmt/format.h>

#include <utility>

#include "raygrid/io/image_io.h"
#include "raygrid/render/aov.h"
#include "raygrid/render/aov_heatmap.h"

namespace raygrid {

Image aovOutputImage(const Renderer& renderer, const std::string& outputPath, double top, std::FILE* log) {
  const Aov aov = renderer.settings().aov;
  Image values = renderer.snapshot();
  if (isCountAov(aov)) {
    // Over the rendered pixels only: an interrupted render's missing tiles are not zero counts.
    const Image weights = renderer.film().weights();
    const AovRange range = aovRange(values, &weights);
    top = heatmapTop(range, top);
    if (log) fmt::print(log, "{}\n", aovLegendText(aov, range, top));
  }
  if (!isEightBitImagePath(outputPath)) return values;
  // Moved: a megapixel image is 24 MB, and a copy's page clearing cost more than its colouring.
  return aovDisplayImage(std::move(values), aov, top);
}

}  // namespace raygrid
