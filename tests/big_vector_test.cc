// The big-array allocator: blocks never overlap and keep what is written in
// them through any order of allocations and frees, and freed neighbours join
// so a larger block reuses their pages.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

#include "core/big_vector.h"

namespace penrelief {
namespace {

constexpr size_t kMiB = size_t{1} << 20;

struct Block {
  uint8_t* p;
  size_t bytes;
  uint8_t tag;
};

// Writes the block's tag on its first, middle and last bytes and one per 4 KiB page.
void Mark(const Block& b) {
  for (size_t i = 0; i < b.bytes; i += 4096) b.p[i] = b.tag;
  b.p[b.bytes / 2] = b.tag;
  b.p[b.bytes - 1] = b.tag;
}

bool Intact(const Block& b) {
  for (size_t i = 0; i < b.bytes; i += 4096)
    if (b.p[i] != b.tag) return false;
  return b.p[b.bytes / 2] == b.tag && b.p[b.bytes - 1] == b.tag;
}

TEST(BigVector, BlocksKeepTheirContentsThroughSeededAllocationsAndFrees) {
  std::mt19937 rng(2311);
  std::vector<Block> live;
  uint8_t tag = 1;
  for (int step = 0; step < 200; ++step) {
    if (!live.empty() && rng() % 3 == 0) {
      const size_t k = rng() % live.size();
      ASSERT_TRUE(Intact(live[k])) << "step " << step;
      FreeBig(live[k].p, live[k].bytes);
      live.erase(live.begin() + static_cast<long>(k));
      continue;
    }
    // From under a page to 12 MiB, most at a few MiB, as the stages ask.
    const size_t bytes = 1 + rng() % (rng() % 4 == 0 ? 12 * kMiB : 4 * kMiB);
    Block b{static_cast<uint8_t*>(AllocateBig(bytes)), bytes, tag};
    tag = static_cast<uint8_t>(tag % 250 + 1);
    if (bytes >= 2 * kMiB) {
      EXPECT_EQ(reinterpret_cast<uintptr_t>(b.p) % (2 * kMiB), 0u);
    }
    Mark(b);
    live.push_back(b);
  }
  for (const Block& b : live) {
    EXPECT_TRUE(Intact(b));
    FreeBig(b.p, b.bytes);
  }
}

TEST(BigVector, FreedNeighboursJoinSoALargerBlockReusesThem) {
  void* a = AllocateBig(4 * kMiB);
  void* b = AllocateBig(6 * kMiB);
  void* guard = AllocateBig(2 * kMiB);
  FreeBig(a, 4 * kMiB);
  FreeBig(b, 6 * kMiB);
  // 10 MiB fit only in the two joined runs below the guard, or lower still.
  void* c = AllocateBig(10 * kMiB);
  EXPECT_LT(c, guard);
  std::memset(c, 7, 10 * kMiB);
  FreeBig(c, 10 * kMiB);
  FreeBig(guard, 2 * kMiB);
}

// Blocks freed past the limit go back to the kernel, also where freed runs
// of both kinds join and are cut again (not touched here: no memory is used).
TEST(BigVector, FreedBytesKeptStayWithinTheLimit) {
  constexpr size_t kLimit = 768 * kMiB;
  for (int round = 0; round < 4; ++round) {
    std::vector<void*> blocks;
    for (int k = 0; k < 5; ++k) blocks.push_back(AllocateBig(300 * kMiB));
    for (size_t k = blocks.size(); k-- > 0;) {
      FreeBig(blocks[k], 300 * kMiB);
      EXPECT_LE(BigBytesKept(), kLimit) << "round " << round;
    }
    void* big = AllocateBig(900 * kMiB);  // across runs kept and given back
    FreeBig(big, 900 * kMiB);
    EXPECT_LE(BigBytesKept(), kLimit) << "round " << round;
  }
}

TEST(BigVector, AVectorGrowsAndShrinksThroughTheAllocator) {
  BigVector<double> v;
  for (int i = 0; i < 3'000'000; ++i) v.push_back(i * 0.5);
  BigVector<double> w = v;
  v.clear();
  v.shrink_to_fit();
  ASSERT_EQ(w.size(), 3'000'000u);
  for (int i = 0; i < 3'000'000; i += 9973) ASSERT_EQ(w[static_cast<size_t>(i)], i * 0.5);
}

}  // namespace
}  // namespace penrelief
