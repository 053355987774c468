// Large blocks kept after they are freed, for the next allocation of the same size: a rebuild of
// the grid (and World's second and third grids) reuses pages already faulted in.
#pragma once

#include <cstddef>

namespace raygrid::blockcache {

// Blocks from kMinBytes to kMaxBlockBytes are kept (from kMinBytes glibc maps each block afresh,
// so that every one of its pages is faulted in and cleared at first touch, and unmapped when
// freed), at most kMaxBlocks blocks and kMaxBytes bytes, the oldest given back first: what a
// small scene's build frees, and the nested level's 4 MiB leaf arena blocks of any build. Larger
// blocks (a large scene's references and log) are given back at once: only a rebuild of the same
// scene could use them, and they would crowd the arena blocks out. docs/grid.md, "Build", has
// what the faults cost a small scene's build.
constexpr std::size_t kMinBytes = std::size_t(128) << 10;
constexpr std::size_t kMaxBlockBytes = std::size_t(8) << 20;
constexpr std::size_t kMaxBlocks = 16;
constexpr std::size_t kMaxBytes = std::size_t(32) << 20;

// A kept block of exactly `bytes` bytes aligned to `align` (its contents whatever they were), or
// nullptr.
void* take(std::size_t bytes, std::size_t align) noexcept;
// Keeps the block (from aligned_alloc(align, bytes)), or frees it when it passes kMaxBlockBytes.
void give(void* p, std::size_t bytes, std::size_t align) noexcept;
// Frees every kept block (for tests, and to measure builds into fresh memory).
void release() noexcept;

}  // namespace raygrid::blockcache
