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
  const Image& film = m_shown;
  const Aov aov = m_shownAov;  // what the picture holds, which may be the previous view's
  m_mapLegend.clear();
  if (!isSingleRayAov(aov)) {
    // Exposure and the tone curve are the colour's: the maps are shown as render writes them.
    Image shown = film;
    toneMapImage(shown, m_options.tone);
    return shown;
  }
  double top = 0;
  if (isCountAov(aov)) {
    // A picture is whole (coarse blocks where no sample is yet): every pixel counts.
    const AovRange range = aovRange(film);
    top = heatmapTop(range, 0);
    m_mapLegend = aovLegendShort(aov, range, top);
  }
  return aovDisplayImage(film, aov, top);
}

}  // namespace raygrid
