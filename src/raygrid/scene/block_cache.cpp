// The kept blocks: a short list, oldest first, under a mutex (a build frees and takes a
// few dozen blocks at most, each of megabytes).
#include "raygrid/scene/block_cache.h"

#include <cstddef>
#include <cstdlib>
#include <mutex>
#include <vector>

namespace raygrid::blockcache {

namespace {

struct Kept {
  void* p;
  std::size_t bytes, align;
};

struct Cache {
  Cache() { blocks.reserve(kMaxBlocks + 1); }  // so that give() never allocates
  std::mutex mutex;
  std::vector<Kept> blocks;  // oldest first
  std::size_t bytes = 0;
};

// Never destroyed: a vector freed during static destruction may still give its block back.
Cache& cache() {
  static Cache* c = new Cache;
  return *c;
}

}  // namespace

void* take(std::size_t bytes, std::size_t align) noexcept {
  Cache& c = cache();
  const std::lock_guard lock(c.mutex);
  for (auto it = c.blocks.end(); it != c.blocks.begin();) {
    --it;  // the newest first: the likeliest to be in the caches
    if (it->bytes != bytes || it->align != align) continue;
    void* p = it->p;
    c.blocks.erase(it);
    c.bytes -= bytes;
    return p;
  }
  return nullptr;
}

void give(void* p, std::size_t bytes, std::size_t align) noexcept {
  if (bytes > kMaxBlockBytes) {
    std::free(p);
    return;
  }
  {
    Cache& c = cache();
    const std::lock_guard lock(c.mutex);
    try {
      c.blocks.push_back({p, bytes, align});
    } catch (...) {
      std::free(p);
      return;
    }
    c.bytes += bytes;
    std::size_t drop = 0;
    std::size_t left = c.bytes;
    while (c.blocks.size() - drop > kMaxBlocks || left > kMaxBytes) left -= c.blocks[drop++].bytes;
    for (std::size_t i = 0; i < drop; ++i) std::free(c.blocks[i].p);
    c.blocks.erase(c.blocks.begin(), c.blocks.begin() + std::ptrdiff_t(drop));
    c.bytes = left;
  }
}

void release() noexcept {
  Cache& c = cache();
  const std::lock_guard lock(c.mutex);
  for (const Kept& k : c.blocks) std::free(k.p);
  c.blocks.clear();
  c.bytes = 0;
}

}  // namespace raygrid::blockcache
