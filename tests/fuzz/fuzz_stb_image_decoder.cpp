// libFuzzer target: the stb image texture decoder on arbitrary bytes, with a budget of 1 MiB:
// a damaged header soon exceeds it, so its refusal is reached as well as the decoding, and no
// run spends seconds decoding a large image.
#include <vector>

#include "fuzz_support.h"
#include "raygrid/io/image_decoders.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::vector<unsigned char> bytes(data, data + size);
  std::uint64_t budget = std::uint64_t(1) << 20;
  return raygrid::fuzz::expectOnlyCleanErrors(
      [&] { raygrid::decodeStbImage(bytes, raygrid::fuzz::kInputPath, budget); });
}
