// The data folder is found from the binary's place (or PENRELIEF_DATA), never
// from a compiled-in path: PREFIX/bin, BUILD/app and BUILD/tests/room all
// reach PREFIX/share/penrelief; further away, or without machines/, is an error.
#include <gtest/gtest.h>

#include <filesystem>

#include "core/data_dir.h"
#include "core/error.h"
#include "tests/support/test_util.h"

namespace penrelief {
namespace {

namespace fs = std::filesystem;

TEST(DataDir, FoundBesideTheBinaryUpToThreeLevels) {
  test::ScratchDir dir;
  const fs::path prefix = dir.path();
  fs::create_directories(prefix / "share/penrelief/machines");
  EXPECT_EQ(FindDataDir(prefix / "bin/penrelief", ""), prefix / "share/penrelief");
  EXPECT_EQ(FindDataDir(prefix / "tests/drivers/sim_tests", ""), prefix / "share/penrelief");
  EXPECT_EQ(FindDataDir(prefix / "a/b/c/x", ""), prefix / "share/penrelief");
  EXPECT_THROW(FindDataDir(prefix / "a/b/c/d/x", ""), Error);
}

TEST(DataDir, TheEnvironmentOverridesAndIsChecked) {
  test::ScratchDir dir;
  fs::create_directories(fs::path(dir.path()) / "mine/machines");
  fs::create_directories(fs::path(dir.path()) / "share/penrelief/machines");
  EXPECT_EQ(FindDataDir(fs::path(dir.path()) / "bin/penrelief", dir.File("mine")),
            dir.File("mine"));
  try {
    FindDataDir(fs::path(dir.path()) / "bin/penrelief", dir.File("nope"));
    FAIL() << "a PENRELIEF_DATA without machines/ was taken";
  } catch (const Error& e) {
    EXPECT_EQ(e.exitCode(), 1);
    EXPECT_NE(std::string(e.what()).find("PENRELIEF_DATA=" + dir.File("nope")), std::string::npos)
        << e.what();
  }
}

TEST(DataDir, MissingDataNamesWhereItLooked) {
  test::ScratchDir dir;
  fs::create_directories(fs::path(dir.path()) / "share/penrelief");  // no machines/
  try {
    FindDataDir(fs::path(dir.path()) / "bin/penrelief", "");
    FAIL() << "a data folder without machines/ was taken";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(dir.File("share/penrelief")), std::string::npos) << what;
    EXPECT_NE(what.find("PENRELIEF_DATA"), std::string::npos) << what;
  }
}

TEST(DataDir, TheTestBinaryFindsTheBuildTreesData) {
  EXPECT_TRUE(fs::exists(DataPath("machines/grbl_servo_a4.toml")));
  EXPECT_TRUE(fs::exists(DataPath("scenes/plot_a4.toml")));
  EXPECT_TRUE(fs::exists(DataPath("data/zion_srtm.tif")));
}

}  // namespace
}  // namespace penrelief
