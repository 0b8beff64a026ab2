// Limits on input size and shape, stated once: each refusal is one line naming
// the limit; the command that set the limits adds the option that raises it.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "core/error.h"

namespace penrelief {

struct InputLimits {
  int maxDepth = 256;                   // nested XML elements or JSON arrays/objects
  int64_t maxUseCopies = 100000;        // SVG <use> instances in all
  int64_t maxPoints = 20000000;         // polyline points in a drawing
  int64_t maxInputBytes = 256LL << 20;  // one input file
  int64_t maxEntityBytes = 1LL << 20;   // text made by XML entity expansion
};

// The InputLimits field an input went over.
enum class Limit { Depth, UseCopies, Points, InputBytes };

// An input over one of its limits: a data Error that says which, so the
// command line can name the option that raises it.
class LimitExceeded : public Error {
 public:
  LimitExceeded(Limit which, const std::string& message)
      : Error(ErrorKind::Data, message), which_(which) {}
  Limit which() const { return which_; }

 private:
  Limit which_;
};

// Reads a whole file of at most `maxBytes`; throws LimitExceeded (InputBytes)
// naming the path, its size and the limit when it is larger, and a data Error
// when it cannot be read.
std::string ReadFileLimited(const std::string& path, int64_t maxBytes);

}  // namespace penrelief
