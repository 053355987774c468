// Counter-based random numbers: a pure function of (seed, pixel, sample, bounce, dimension).
// No generator state is shared, which is what makes images identical for any thread count.
#pragma once

#include <cstdint>

namespace raygrid {

// SplitMix64 finalizer: a bijective avalanche mix of 64 bits.
constexpr std::uint64_t mix64(std::uint64_t z) {
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// The random stream of one ray: keyed once, then indexed by dimension.
struct RandomStream {
  std::uint64_t key = 0;

  static constexpr RandomStream make(std::uint64_t seed, std::uint32_t pixel, std::uint32_t sample,
                                     std::uint32_t bounce) {
    std::uint64_t k = mix64(seed);
    k = mix64(k ^ (std::uint64_t(pixel) << 32 | sample));
    k = mix64(k ^ bounce);
    return {k};
  }
  // A derived stream for a child ray (e.g. the n-th child of this ray).
  constexpr RandomStream child(std::uint32_t n) const { return {mix64(key ^ (0xA24BAED4963EE407ull * (n + 1)))}; }

  // Uniform double in [0, 1) for the given dimension.
  constexpr double uniform(std::uint32_t dimension) const {
    return double(mix64(key + 0x632BE59BD9B4E019ull * (dimension + 1)) >> 11) * 0x1.0p-53;
  }
};

}  // namespace raygrid
