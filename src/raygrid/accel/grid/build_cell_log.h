// The count pass's log of each primitive's cells, which the fill pass replays instead of binning
// again: per thread, blocks filled one after the other; a chunk's log is the stretches it wrote.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "raygrid/scene/bulk_allocator.h"

namespace raygrid {

// One thread's blocks. They grow geometrically from kFirstBlock to kLastBlock entries: a small
// scene's log stays in a few small pages, a large one's lands in huge pages, where a vector per
// chunk faulted in fresh small pages at every doubling and copied what it held (a fresh 4 KiB page
// costs some 10 µs, docs/grid.md, "Build").
class CellLogArena {
 public:
  // Starts a chunk's log.
  void begin(std::vector<std::span<const std::uint32_t>>& stretches) {
    m_stretches = &stretches;
    m_start = m_at;
  }
  void push(std::uint32_t entry) {
    if (m_at == m_end) grow();
    *m_at++ = entry;
  }
  // The entry pushed last (there is one).
  std::uint32_t& back() { return m_at[-1]; }
  // Ends the chunk's log.
  void end() {
    if (m_at != m_start) m_stretches->emplace_back(m_start, m_at);
    m_stretches = nullptr;
  }

 private:
  static constexpr std::size_t kFirstBlock = std::size_t(1) << 14, kLastBlock = std::size_t(1) << 20;

  // The current stretch is closed, unless it is empty, and a fresh block opened. back() stays
  // valid: a stretch never starts empty after a push, and the old block stays where it is.
  void grow() {
    if (m_stretches && m_at != m_start) m_stretches->emplace_back(m_start, m_at);
    const std::size_t size = m_blocks.empty() ? kFirstBlock : std::min(kLastBlock, 2 * m_blocks.back().size());
    m_blocks.emplace_back(size);  // left unwritten: push writes every entry it hands out
    m_at = m_start = m_blocks.back().data();
    m_end = m_at + size;
  }

  std::vector<BulkVector<std::uint32_t>> m_blocks;
  std::uint32_t *m_at = nullptr, *m_end = nullptr, *m_start = nullptr;
  std::vector<std::span<const std::uint32_t>>* m_stretches = nullptr;
};

// Reads a chunk's log back in order.
class CellLogReader {
 public:
  explicit CellLogReader(std::span<const std::span<const std::uint32_t>> stretches) : m_stretches(stretches) {}
  std::uint32_t next() {
    while (m_at == m_stretches[m_stretch].size()) {
      ++m_stretch;
      m_at = 0;
    }
    return m_stretches[m_stretch][m_at++];
  }

 private:
  std::span<const std::span<const std::uint32_t>> m_stretches;
  std::size_t m_stretch = 0, m_at = 0;
};

}  // namespace raygrid
