// The refusals tests provoke: what an Error said, of which kind, and the limit
// a LimitExceeded names.
#pragma once

#include <gtest/gtest.h>

#include <functional>
#include <optional>
#include <string>

#include "core/error.h"
#include "core/limits.h"

namespace penrelief::test {

struct Refusal {
  bool thrown = false;
  ErrorKind kind = ErrorKind::Usage;
  std::string message;
  std::optional<Limit> limit;  // set for a LimitExceeded
};

// The Error that `f` throws; when it throws none, an empty message, and a
// test failure if it `mustThrow`.
inline Refusal RefusalOf(const std::function<void()>& f, bool mustThrow = true) {
  try {
    f();
  } catch (const LimitExceeded& e) {
    return {true, e.kind(), e.what(), e.which()};
  } catch (const Error& e) {
    return {true, e.kind(), e.what(), std::nullopt};
  }
  if (mustThrow) {
    ADD_FAILURE() << "no error thrown";
  }
  return {};
}

// Its message; with `kind`, a test failure too when the Error is of another
// kind; `limit`, when given, gets the limit it names (nothing when none).
inline std::string ErrorOf(const std::function<void()>& f, std::optional<ErrorKind> kind = {},
                           std::optional<Limit>* limit = nullptr) {
  const Refusal r = RefusalOf(f);
  if (r.thrown && kind) {
    EXPECT_EQ(r.kind, *kind) << r.message;
  }
  if (limit) *limit = r.limit;
  return r.message;
}

}  // namespace penrelief::test
