// The tone options of 'render' and 'view': --exposure and --tonemap (render/tone_map.h).
#pragma once

#include "raygrid/render/tone_map.h"

namespace CLI {
class App;
}

namespace raygrid {

void addToneOptions(CLI::App& cmd, ToneMapping& tone);

}  // namespace raygrid
