#include "raygrid/render/tone_map.h"

#include <algorithm>
#include <cmath>

namespace raygrid {
namespace {

double reinhard(double c) { return c > 0 ? c / (1 + c) : c; }

// Krzysztof Narkowicz, "ACES Filmic Tone Mapping Curve" (2015); the 0.6 brings the fit to the
// exposure of the reference curve, as the article says.
double aces(double c) {
  const double x = 0.6 * c;
  const double y = (x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14);
  return std::isnan(y) ? y : std::clamp(y, 0.0, 1.0);
}

}  // namespace

std::optional<ToneCurve> parseToneCurve(const std::string& name) {
  if (name == "clamp") return ToneCurve::Clamp;
  if (name == "reinhard") return ToneCurve::Reinhard;
  if (name == "aces") return ToneCurve::Aces;
  return std::nullopt;
}

Color toneMap(Color linear, const ToneMapping& tone) {
  const Color c = tone.exposure == 0 ? linear : linear * std::exp2(tone.exposure);
  switch (tone.curve) {
    case ToneCurve::Clamp:
      return c;
    case ToneCurve::Reinhard:
      return Color(reinhard(c.x), reinhard(c.y), reinhard(c.z));
    case ToneCurve::Aces:
      return Color(aces(c.x), aces(c.y), aces(c.z));
  }
  return c;
}

void toneMapImage(Image& image, const ToneMapping& tone) {
  if (tone.identity()) return;
  for (Color& c : image.pixels) c = toneMap(c, tone);
}

}  // namespace raygrid
