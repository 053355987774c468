// ViewerApp's maps (M): the shaded colour through --exposure and --tonemap, or the cells, tests or
// normal AOV drawn as `render --aov` draws them in 8 bits, with the counts' legend in the status bar.
#include "raygrid/render/aov.h"
#include "raygrid/render/aov_heatmap.h"
#include "raygrid/render/tone_map.h"
#include "raygrid/viewer/viewer_app.h"

namespace raygrid {

namespace {

// The order M steps through, back to colour after the last.
constexpr Aov kMaps[] = {Aov::Color, Aov::Cells, Aov::Tests, Aov::Normal};

}  // namespace

void ViewerApp::cycleMap() {
  std::size_t i = 0;
  while (i < std::size(kMaps) && kMaps[i] != m_settings.aov) ++i;
  m_settings.aov = kMaps[(i + 1) % std::size(kMaps)];
  showMessage(std::string("map: ") + std::string(aovName(m_settings.aov)));
  viewChanged();
}

Image ViewerApp::shownImage() {
  Image film = m_renderer->snapshot();
  const Aov aov = m_renderer->settings().aov;  // what the film holds, even before a pending restart
  m_mapLegend.clear();
  if (!isSingleRayAov(aov)) {
    // Exposure and the tone curve are the colour's: the maps are shown as render writes them.
    toneMapImage(film, m_options.tone);
    return film;
  }
  double top = 0;
  if (isCountAov(aov)) {
    // Scaled to the pixels rendered so far, so that a frame in progress is not darkened by zeros.
    const Image weights = m_renderer->film().weights();
    const AovRange range = aovRange(film, &weights);
    top = heatmapTop(range, 0);
    m_mapLegend = aovLegendShort(aov, range, top);
  }
  return aovDisplayImage(film, aov, top);
}

}  // namespace raygrid
