// Vectors for large per-vertex and per-sample arrays. Blocks of 1 MiB or more
// are runs of 2 MiB pages in one reserved range of address space, advised as
// transparent huge pages; a freed run stays populated (up to a limit) and
// joins its free neighbours, so the stages, which allocate and free arrays of
// similar sizes in turn, reuse pages instead of faulting and zeroing new ones
// (first-touch page faults and zeroing dominated them: mesh stage 0.66 s with
// plain 4 KiB pages, 0.30 s with huge pages).
#pragma once

#include <cstddef>
#include <cstdlib>
#include <new>
#include <vector>

namespace penrelief {

// A block of at least `bytes` (2 MiB aligned when large); throws std::bad_alloc.
void* AllocateBig(size_t bytes);
// Returns a block from AllocateBig of the same `bytes`.
void FreeBig(void* p, size_t bytes);
// Advises the whole 2 MiB pages inside [p, p + bytes) as transparent huge
// pages, for a large buffer that is not a BigVector (a drawing's text, say):
// its first touches then fault 2 MiB at a time.
void AdviseHugePages(void* p, size_t bytes);
// Freed bytes kept populated for reuse: at most 768 MiB, past which freed pages go back to the
// kernel.
size_t BigBytesKept();

template <typename T>
struct HugePageAllocator {
  using value_type = T;

  HugePageAllocator() = default;
  template <typename U>
  HugePageAllocator(const HugePageAllocator<U>&) {}

  T* allocate(size_t n) { return static_cast<T*>(AllocateBig(n * sizeof(T))); }
  void deallocate(T* p, size_t n) { FreeBig(p, n * sizeof(T)); }

  template <typename U>
  bool operator==(const HugePageAllocator<U>&) const {
    return true;
  }
};

template <typename T>
using BigVector = std::vector<T, HugePageAllocator<T>>;

}  // namespace penrelief
