// What every fuzz target shares: a reader may refuse its input with an error (that is its job),
// but it may not crash, trip a sanitizer, hang or exhaust memory.
#pragma once

#include <cstddef>
#include <cstdint>
#include <new>
#include <stdexcept>
#include <string>

#include "raygrid/io/scene_error.h"

namespace raygrid::fuzz {

// Runs read(); errors the readers throw by design are the expected outcome, so they are
// swallowed. Anything else (a crash, a sanitizer report, another exception) ends the run.
template <typename Read>
int expectOnlyCleanErrors(Read&& read) {
  try {
    read();
  } catch (const SceneError&) {
  } catch (const std::runtime_error&) {
  }
  return 0;
}

// The name messages give the input: a file in a folder that holds nothing else, so that includes,
// textures and libraries named by the input are not found.
inline const std::string kInputPath = "/nonexistent-raygrid-fuzz/input";

}  // namespace raygrid::fuzz
