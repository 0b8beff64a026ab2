#include "tests/support/gl_context.h"

#include "core/error.h"

namespace penrelief::test {

gl::Context* SharedHeadless(std::string* why) {
  static std::unique_ptr<gl::Context> ctx;
  static std::string error;
  static bool tried = false;
  if (!tried) {
    tried = true;
    try {
      ctx = gl::CreateHeadless();
    } catch (const Error& e) {
      error = e.what();
    }
  }
  if (ctx) ctx->MakeCurrent();
  if (why) *why = error;
  return ctx.get();
}

}  // namespace penrelief::test
