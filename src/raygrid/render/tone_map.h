// Exposure and tone curves: how linear film values become the [0, 1] values of 8-bit images and
// of the viewer's window. Float outputs (PFM, EXR) skip this and keep the film's linear values.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "raygrid/math/vec3.h"
#include "raygrid/scene/image.h"

namespace raygrid {

enum class ToneCurve : std::uint8_t {
  Clamp,     // values as they are; the writer clamps to [0, 1] (the default the course scenes expect)
  Reinhard,  // c / (1 + c) per channel: every value fits, highlights roll off
  Aces,      // Narkowicz's fit of the ACES filmic curve (on 0.6 c), per channel
};

struct ToneMapping {
  double exposure = 0;  // EV: values are scaled by 2^exposure before the curve
  ToneCurve curve = ToneCurve::Clamp;
  bool identity() const { return exposure == 0 && curve == ToneCurve::Clamp; }
};

// "clamp", "reinhard" or "aces"; nullopt for anything else.
std::optional<ToneCurve> parseToneCurve(const std::string& name);

// One linear colour through exposure and curve. NaN stays NaN (the writers turn it into 0).
Color toneMap(Color linear, const ToneMapping& tone);

// Every pixel of image, in place.
void toneMapImage(Image& image, const ToneMapping& tone);

}  // namespace raygrid
