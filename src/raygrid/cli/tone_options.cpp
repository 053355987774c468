#include "raygrid/cli/tone_options.h"

#include <CLI/CLI.hpp>

namespace raygrid {

void addToneOptions(CLI::App& cmd, ToneMapping& tone) {
  cmd.add_option("--exposure", tone.exposure,
                 "exposure in EV: the colour's 8-bit output and the window show values x 2^EV (not --aov outputs)")
      ->check(CLI::Range(-64.0, 64.0));
  cmd.add_option_function<std::string>(
         "--tonemap", [&tone](const std::string& name) { tone.curve = *parseToneCurve(name); },
         "tone curve for the colour's 8-bit output and the window: clamp (default), reinhard or aces; PFM, EXR "
         "and --aov outputs are not tone mapped")
      ->check(CLI::IsMember({"clamp", "reinhard", "aces"}));
}

}  // namespace raygrid
