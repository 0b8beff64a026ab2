#include "core/big_vector.h"

#include <sys/mman.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <map>
#include <mutex>

namespace penrelief {
namespace {

// Under AddressSanitizer (the fuzz build) big blocks come from the C heap, so their bounds are
// checked.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif
#else
constexpr bool kSanitized = false;
#endif

constexpr size_t kHuge = size_t{1} << 21;
// Blocks from this size up are whole 2 MiB pages: one fault zeroing a page
// costs less than the 256 faults of 4 KiB pages that 1 MiB takes.
constexpr size_t kArenaMin = kHuge / 2;
constexpr size_t kArenaBytes = size_t{1} << 36;   // address space reserved, not memory
constexpr size_t kKeptLimit = size_t{768} << 20;  // freed bytes kept populated at most

// One reserved range of 2 MiB pages. Blocks are runs of pages, first fit
// from the bottom; a freed run joins its free neighbours, so a later block
// of another size reuses the pages (already populated) of several.
struct Arena {
  // A free run: its pages, and how many of them are still populated (which
  // ones is not known; a run cut in two keeps them in its first part).
  struct Run {
    size_t pages, kept;
  };
  std::mutex mutex;
  char* base = nullptr;  // null where the range could not be reserved
  size_t pages = 0;
  size_t top = 0;              // pages from here up have never been handed out
  std::map<size_t, Run> free;  // first page -> run, below top
  size_t kept = 0;             // the runs' kept pages

  Arena() {
    if (kSanitized) return;
    // Under strict overcommit the reservation would be charged in full: use the C heap.
    if (std::FILE* f = std::fopen("/proc/sys/vm/overcommit_memory", "r")) {
      const int mode = std::fgetc(f);
      std::fclose(f);
      if (mode == '2') return;
    }
    void* p = mmap(nullptr, kArenaBytes + kHuge, PROT_READ | PROT_WRITE,
                   MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
    if (p == MAP_FAILED) return;
    const uintptr_t aligned = (reinterpret_cast<uintptr_t>(p) + kHuge - 1) / kHuge * kHuge;
    base = reinterpret_cast<char*>(aligned);
    pages = kArenaBytes / kHuge;
    madvise(base, kArenaBytes, MADV_HUGEPAGE);
  }

  bool Holds(const void* p) const {
    const char* c = static_cast<const char*>(p);
    return base && c >= base && c < base + pages * kHuge;
  }

  // A run of n pages, or null when the range is full (or was never reserved).
  void* Take(size_t n) {
    for (auto it = free.begin(); it != free.end(); ++it) {
      if (it->second.pages < n) continue;
      const size_t first = it->first;
      const Run run = it->second;
      free.erase(it);
      const size_t taken = std::min(run.kept, n);
      kept -= taken;
      if (run.pages > n) free.emplace(first + n, Run{run.pages - n, run.kept - taken});
      return base + first * kHuge;
    }
    if (!base || top + n > pages) return nullptr;
    top += n;
    return base + (top - n) * kHuge;
  }

  void Give(void* p, size_t n) {
    const size_t first = static_cast<size_t>(static_cast<char*>(p) - base) / kHuge;
    Run run{n, n};
    if ((kept + n) * kHuge > kKeptLimit) {
      madvise(p, n * kHuge, MADV_DONTNEED);  // the pages go back; the run stays reserved
      run.kept = 0;
    }
    kept += run.kept;
    auto next = free.lower_bound(first);
    if (next != free.end() && next->first == first + n) {
      run.pages += next->second.pages;
      run.kept += next->second.kept;
      next = free.erase(next);
    }
    if (next != free.begin()) {
      auto prev = std::prev(next);
      if (prev->first + prev->second.pages == first) {
        prev->second.pages += run.pages;
        prev->second.kept += run.kept;
        return;
      }
    }
    free.emplace(first, run);
  }
};

Arena& TheArena() {
  static Arena* arena = new Arena;  // never destroyed: blocks live to exit
  return *arena;
}

size_t Pages(size_t bytes) {
  return (bytes + kHuge - 1) / kHuge;
}

}  // namespace

void* AllocateBig(size_t bytes) {
  if (bytes < kArenaMin) {
    void* p = std::malloc(bytes ? bytes : 1);
    if (!p) throw std::bad_alloc();
    return p;
  }
  Arena& a = TheArena();
  {
    std::lock_guard<std::mutex> lock(a.mutex);
    if (void* p = a.Take(Pages(bytes))) return p;
  }
  void* p = std::aligned_alloc(kHuge, Pages(bytes) * kHuge);
  if (!p) throw std::bad_alloc();
  madvise(p, Pages(bytes) * kHuge, MADV_HUGEPAGE);
  return p;
}

void FreeBig(void* p, size_t bytes) {
  if (!p) return;
  Arena& a = TheArena();
  if (bytes < kArenaMin || !a.Holds(p)) {
    std::free(p);
    return;
  }
  std::lock_guard<std::mutex> lock(a.mutex);
  a.Give(p, Pages(bytes));
}

void AdviseHugePages(void* p, size_t bytes) {
  const uintptr_t lo = (reinterpret_cast<uintptr_t>(p) + kHuge - 1) / kHuge * kHuge;
  const uintptr_t hi = (reinterpret_cast<uintptr_t>(p) + bytes) / kHuge * kHuge;
  if (hi > lo) madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);
}

size_t BigBytesKept() {
  Arena& a = TheArena();
  std::lock_guard<std::mutex> lock(a.mutex);
  return a.kept * kHuge;
}

}  // namespace penrelief
