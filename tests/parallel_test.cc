// core/parallel.h: chunks cover the range once, in order, and what a chunk
// throws reaches the caller after every chunk has finished.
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

}  // namespace
}  // namespace penrelief
