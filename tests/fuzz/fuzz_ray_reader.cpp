// libFuzzer target: the .ray reader (lexer, dialect guess, every command) on arbitrary text.
#include <string>

#include "fuzz_support.h"
#include "raygrid/io/ray_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return raygrid::fuzz::expectOnlyCleanErrors([&] {
    raygrid::readRayText(std::string(reinterpret_cast<const char*>(data), size), raygrid::fuzz::kInputPath + ".ray");
  });
}
