// The headless GL context the GL tests share. The suite skips (with the
// reason) only when EGL truly cannot initialise; on CI's llvmpipe it runs.
#pragma once

#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "gl/context.h"

namespace penrelief::test {

// The process's headless context, created once; null (with `why` set) when EGL fails.
gl::Context* SharedHeadless(std::string* why);

#define PENRELIEF_REQUIRE_GL()                                                                 \
  do {                                                                                         \
    std::string why_;                                                                          \
    if (!::penrelief::test::SharedHeadless(&why_)) GTEST_SKIP() << "no headless GL: " << why_; \
  } while (0)

}  // namespace penrelief::test
