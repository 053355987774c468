// libFuzzer target: the OBJ reader with its material library. The input is the .obj text, then
// optionally a line "#--mtl--" and the text every mtllib line reads.
#include <string>
#include <string_view>

#include "fuzz_support.h"
#include "raygrid/io/obj_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  constexpr std::string_view kSeparator = "\n#--mtl--\n";
  const std::size_t split = input.find(kSeparator);
  const std::string_view obj = input.substr(0, split);
  const std::string mtl(split == std::string_view::npos ? std::string_view() : input.substr(split + kSeparator.size()));
  return raygrid::fuzz::expectOnlyCleanErrors(
      [&] { raygrid::readObjText(obj, raygrid::fuzz::kInputPath + ".obj", &mtl); });
}
