// Limits on input size and shape, stated once: each refusal is one line naming
// the limit and the option that changes it.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace penrelief {

struct InputLimits {
  int maxDepth = 256;                   // nested XML elements or JSON arrays/objects
  int64_t maxUseCopies = 100000;        // SVG <use> instances in all
  int64_t maxPoints = 20000000;         // polyline points in a drawing
  int64_t maxInputBytes = 256LL << 20;  // one input file
  int64_t maxEntityBytes = 1LL << 20;   // text made by XML entity expansion
};

// The option that changes each limit, for messages.
inline constexpr const char* kMaxDepthOption = "--max-depth";
inline constexpr const char* kMaxUseCopiesOption = "--max-use-copies";
inline constexpr const char* kMaxPointsOption = "--max-points";
inline constexpr const char* kMaxInputOption = "--max-input-mb";

// Reads a whole file of at most `maxBytes`; throws a data Error naming the path,
// its size, the limit and `option` when it is larger, or when it cannot be read.
std::string ReadFileLimited(const std::string& path, int64_t maxBytes,
                            std::string_view option = kMaxInputOption);

}  // namespace penrelief
