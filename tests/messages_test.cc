// Messages that point at the cause: a missing `extends` file is named with
// the scene and line that name it.
#include <gtest/gtest.h>

#include "core/error.h"
#include "render/scene/scene.h"
#include "tests/support/test_util.h"

namespace penrelief {
namespace {

TEST(Messages, MissingExtendsNamesTheSceneAndItsLine) {
  test::ScratchDir dir;
  std::string scene = dir.Write("s.toml", "# a scene\n\nextends = \"no_base.toml\"\n");
  try {
    scene::LoadScene(scene);
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(scene + ":3: extends \"no_base.toml\", which does not exist (looked for " +
                       dir.File("no_base.toml") + ")"),
              std::string::npos)
        << msg;
  }
}

}  // namespace
}  // namespace penrelief
