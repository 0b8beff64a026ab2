// core/parallel.h: chunks cover the range once, in order, and what a chunk
// throws reaches the caller after every chunk has finished; items made on
// threads are taken in order by the caller as they come.
#include <gtest/gtest.h>

#include <atomic>
#include <numeric>
#include <stdexcept>
#include <vector>

#include "core/parallel.h"

namespace penrelief {
namespace {

TEST(ForEachChunk, CoversTheRangeOnceInContiguousChunks) {
  constexpr size_t kUnused = static_cast<size_t>(-1);
  for (size_t n : {0u, 1u, 5u, 1000u})
    for (int chunks : {1, 2, 3, 8, 2000}) {
      std::vector<int> hits(n, 0);
      std::vector<std::pair<size_t, size_t>> ranges(static_cast<size_t>(chunks),
                                                    {kUnused, kUnused});
      ForEachChunk(n, chunks, [&](size_t chunk, size_t begin, size_t end) {
        ranges[chunk] = {begin, end};
        for (size_t i = begin; i < end; ++i) ++hits[i];
      });
      for (size_t i = 0; i < n; ++i) EXPECT_EQ(hits[i], 1) << n << " " << chunks << " " << i;
      // The chunks used are the first ones, each starting where the last ended.
      size_t next = 0, used = 0;
      for (const auto& [begin, end] : ranges) {
        if (begin == kUnused) break;
        EXPECT_EQ(begin, next) << n << " " << chunks;
        next = end;
        ++used;
      }
      EXPECT_EQ(next, n);
      for (size_t k = used; k < ranges.size(); ++k) EXPECT_EQ(ranges[k].first, kUnused);
    }
}

TEST(ForEachChunk, RethrowsWhatAChunkThrewOnceAllFinished) {
  std::atomic<int> finished{0};
  EXPECT_THROW(ForEachChunk(100, 4,
                            [&](size_t chunk, size_t, size_t) {
                              if (chunk == 2) throw std::runtime_error("chunk 2");
                              ++finished;
                            }),
               std::runtime_error);
  EXPECT_EQ(finished.load(), 3);
}

TEST(InOrder, TheCallerTakesEveryItemInOrderWhileTheyAreMade) {
  for (int threads : {1, 2, 5}) {
    constexpr size_t n = 200;
    std::vector<size_t> value(n, 0);
    std::atomic<size_t> made{0};
    InOrder items(n, threads, [&](size_t i) {
      // Uneven work, so later items are often made before earlier ones.
      size_t v = i;
      for (size_t k = 0; k < (i * 7919) % 5000; ++k) v = v * 31 + k;
      value[i] = v | 1;
      ++made;
    });
    for (size_t i = 0; i < n; ++i) {
      items.Wait(i);
      ASSERT_NE(value[i], 0u) << "item " << i << " was not made when Wait returned";
    }
    EXPECT_EQ(made.load(), n) << threads;
  }
}

TEST(InOrder, WaitRethrowsWhatItsItemThrewAndLaterItemsAreNotMade) {
  std::atomic<int> madeAfter{0};
  std::vector<int> done(100, 0);
  {
    InOrder items(100, 1, [&](size_t i) {
      if (i == 40) throw std::runtime_error("item 40");
      if (i > 40) ++madeAfter;
      done[i] = 1;
    });
    for (size_t i = 0; i < 40; ++i) {
      items.Wait(i);
      EXPECT_EQ(done[i], 1);
    }
    EXPECT_THROW(items.Wait(40), std::runtime_error);
  }
  EXPECT_EQ(madeAfter.load(), 0) << "one thread stops claiming at the failure";
}

TEST(InOrder, ItemsNotWaitedForAreJoinedAtDestruction) {
  std::atomic<int> made{0};
  {
    InOrder items(1000, 3, [&](size_t) { ++made; });
    items.Wait(0);
  }
  EXPECT_GE(made.load(), 1);
  EXPECT_LE(made.load(), 1000);
}

}  // namespace
}  // namespace penrelief
