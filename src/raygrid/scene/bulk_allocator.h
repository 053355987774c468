// Allocator for large arrays (the scene's primitives, the World's, the grid's cells and references):
// transparent huge pages for big blocks, and elements left unconstructed by resize() for parallel
// loops to write, where asked.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

#include "raygrid/scene/block_cache.h"

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace raygrid {

// Blocks from 2 MiB up are 2 MiB aligned and advised MADV_HUGEPAGE: faulting fresh 4 KiB pages in
// costs far more than all the arithmetic of the World's build, huge pages a fraction of that
// (docs/grid.md, "Build"). Smaller blocks: small pages, aligned as T asks (the leaf blocks are
// loaded 32 bytes at a time). Freed, blocks from 128 KiB up are kept for the next block of their
// size and alignment (scene/block_cache.h).
//
// resize() leaves elements of trivially copyable, trivially destructible types (implicit-lifetime
// types: the allocation creates them) as the memory was: the caller must write every one, which
// the World's build does from parallel loops. Without it, resize would zero the whole array on one
// thread first, faulting in every page from there.
//
// kHugePages = false keeps the small pages, for an array written only in scattered stretches: a
// huge page is resident as soon as one byte of it is written. kUnconstructed = false constructs
// elements as std::allocator does (value-initialised, default member initialisers applied), for
// vectors grown by push_back and resized by code that expects std::vector's behaviour.
template <class T, bool kHugePages = true, bool kUnconstructed = true>
struct BulkAllocator {
  using value_type = T;
  static constexpr std::size_t kHugePage = std::size_t(2) << 20;
  template <class U>
  struct rebind {
    using other = BulkAllocator<U, kHugePages, kUnconstructed>;
  };

  BulkAllocator() = default;
  template <class U>
  BulkAllocator(const BulkAllocator<U, kHugePages, kUnconstructed>&) noexcept {}

  // Every block from aligned_alloc and back through free, small or huge: one pair of functions,
  // so that no path can mismatch them (GCC 12 warned, through vector's reallocation, when small
  // blocks came from operator new and only the size told the two apart).
  T* allocate(std::size_t n) {
    // Past this the rounding below could overflow; no machine has that much memory anyway.
    if (n > (std::size_t(PTRDIFF_MAX) - kHugePage) / sizeof(T)) throw std::bad_alloc();
    const Block b = block(n);
    if (b.bytes >= blockcache::kMinBytes)
      if (void* kept = blockcache::take(b.bytes, b.align)) return static_cast<T*>(kept);
    void* p = std::aligned_alloc(b.align, b.bytes);
    if (!p) throw std::bad_alloc();
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    if (b.huge) (void)madvise(p, b.bytes, MADV_HUGEPAGE);  // advice only: without it the pages are just small
#endif
    return static_cast<T*>(p);
  }
  // A large block is kept for the next allocation of its size (scene/block_cache.h): faulting
  // its pages in again would cost more than what a small scene's build writes into it.
  void deallocate(T* p, std::size_t n) noexcept {
    const Block b = block(n);
    if (b.bytes >= blockcache::kMinBytes)
      blockcache::give(p, b.bytes, b.align);
    else
      std::free(p);
  }

  // What n elements take: huge or small, the alignment, the bytes (a multiple of it, at least one).
  struct Block {
    bool huge;
    std::size_t align, bytes;
  };
  static Block block(std::size_t n) {
    const std::size_t bytes = n * sizeof(T);
    const bool huge = kHugePages && bytes >= kHugePage;
    constexpr std::size_t kSmallAlign = alignof(T) > alignof(std::max_align_t) ? alignof(T) : alignof(std::max_align_t);
    const std::size_t align = huge ? kHugePage : kSmallAlign;
    return {huge, align, (std::max<std::size_t>(bytes, 1) + align - 1) / align * align};
  }

  template <class U>
  void construct(U* p) {
    if constexpr (kUnconstructed) {
      static_assert(std::is_trivially_copyable_v<U> && std::is_trivially_destructible_v<U>,
                    "BulkAllocator leaves elements unconstructed: only for plain data");
      (void)p;
    } else {
      ::new (static_cast<void*>(p)) U();
    }
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }

  template <class U>
  bool operator==(const BulkAllocator<U, kHugePages, kUnconstructed>&) const noexcept {
    return true;
  }
};

template <class T, bool kHugePages = true>
using BulkVector = std::vector<T, BulkAllocator<T, kHugePages>>;

// The scene's long lists (a million triangles is 200 MB of TriangleDesc): huge pages, elements
// constructed as usual. Faulting in fresh small pages would be half of a large scene's parse
// (docs/formats.md, "Errors and speed").
template <class T>
using SceneVector = std::vector<T, BulkAllocator<T, true, false>>;

}  // namespace raygrid
