// libFuzzer target: the NFF reader on arbitrary text, with cones tessellated and exact.
#include <string_view>

#include "fuzz_support.h"
#include "raygrid/io/nff_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  // The first byte's low bit picks exact cones, so that both paths are fuzzed.
  raygrid::NffReadOptions options;
  options.coneSegments = size > 0 && (data[0] & 1) ? 0 : 8;
  return raygrid::fuzz::expectOnlyCleanErrors(
      [&] { raygrid::readNffText(text, raygrid::fuzz::kInputPath + ".nff", options); });
}
