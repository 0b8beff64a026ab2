#include "core/big_vector.h"

#include <sys/mman.h>

#include <algorithm>
#include <mutex>

namespace penrelief {
namespace {

constexpr size_t kHuge = size_t{1} << 21;
constexpr size_t kCacheLimit = size_t{768} << 20;  // bytes kept for reuse at most

struct CachedBlock {
  void* p;
  size_t bytes;  // rounded size
};

struct BlockCache {
  std::mutex mutex;
  std::vector<CachedBlock> blocks;  // free, ready for reuse
  std::vector<CachedBlock> live;    // handed out, with their real sizes
  size_t total = 0;                 // bytes in `blocks`
};

BlockCache& Cache() {
  static BlockCache* cache = new BlockCache;  // never destroyed: blocks live to exit
  return *cache;
}

size_t Rounded(size_t bytes) {
  return (bytes + kHuge - 1) / kHuge * kHuge;
}

}  // namespace

void* AllocateBig(size_t bytes) {
  if (bytes < kHuge) {
    void* p = std::malloc(bytes ? bytes : 1);
    if (!p) throw std::bad_alloc();
    return p;
  }
  size_t rounded = Rounded(bytes);
  BlockCache& c = Cache();
  std::lock_guard<std::mutex> lock(c.mutex);
  // Best fit among free blocks no more than twice the size asked for.
  auto best = c.blocks.end();
  for (auto it = c.blocks.begin(); it != c.blocks.end(); ++it)
    if (it->bytes >= rounded && it->bytes <= 2 * rounded &&
        (best == c.blocks.end() || it->bytes < best->bytes))
      best = it;
  if (best != c.blocks.end()) {
    CachedBlock b = *best;
    c.total -= b.bytes;
    c.blocks.erase(best);
    c.live.push_back(b);
    return b.p;
  }
  void* p = std::aligned_alloc(kHuge, rounded);
  if (!p) throw std::bad_alloc();
  madvise(p, rounded, MADV_HUGEPAGE);
  c.live.push_back({p, rounded});
  return p;
}

void FreeBig(void* p, size_t bytes) {
  if (!p) return;
  if (bytes < kHuge) {
    std::free(p);
    return;
  }
  BlockCache& c = Cache();
  std::lock_guard<std::mutex> lock(c.mutex);
  auto it =
      std::find_if(c.live.begin(), c.live.end(), [&](const CachedBlock& b) { return b.p == p; });
  CachedBlock block = it != c.live.end() ? *it : CachedBlock{p, Rounded(bytes)};
  if (it != c.live.end()) c.live.erase(it);
  if (c.total + block.bytes > kCacheLimit) {
    std::free(p);
    return;
  }
  c.blocks.push_back(block);
  c.total += block.bytes;
}

}  // namespace penrelief
