// Config files: typed, range-checked access and unknown keys as errors.
#include <gtest/gtest.h>

#include "core/config.h"
#include "core/error.h"
#include "core/json.h"
#include "tests/support/errors.h"
#include "tests/support/test_util.h"

namespace penrelief {
namespace {

std::string ErrorOf(const std::function<void()>& f) {
  return test::ErrorOf(f, ErrorKind::Usage);
}

TEST(Config, ReadsTypedValuesWithRanges) {
  ConfigFile c = ConfigFile::Parse("[a]\nx = 3\ny = 2.5\nname = \"z\"\nlist = [1, 2]\n", "t.toml");
  EXPECT_EQ(c.Number("a.x", 0, Range::Closed(0, 10)), 3.0);
  EXPECT_EQ(c.Number("a.y", 0, Range::Closed(0, 10)), 2.5);
  EXPECT_EQ(c.Number("a.missing", 7, Range::Any()), 7.0);
  EXPECT_EQ(c.String("a.name", ""), "z");
  EXPECT_EQ(c.NumberArray("a.list", 2)->at(1), 2.0);
  c.RejectUnknownKeys();
}

TEST(Config, OutOfRangeNamesKeyFileAndLine) {
  ConfigFile c = ConfigFile::Parse("[view]\n\nfov_deg = 0\n", "s.toml");
  std::string msg = ErrorOf([&] { c.Number("view.fov_deg", 18, Range::Open(0, 180)); });
  EXPECT_NE(msg.find("s.toml:3"), std::string::npos) << msg;
  EXPECT_NE(msg.find("view.fov_deg"), std::string::npos) << msg;
  EXPECT_NE(msg.find("(0, 180)"), std::string::npos) << msg;
}

TEST(Config, UnknownKeyIsAnErrorWithASuggestion) {
  ConfigFile c = ConfigFile::Parse("[view]\nazimuth_deg = 1\nazimth_deg = 2\n", "s.toml");
  c.Number("view.azimuth_deg", 0, Range::Any());
  std::string msg = ErrorOf([&] { c.RejectUnknownKeys(); });
  EXPECT_NE(msg.find("s.toml:3: unknown key 'view.azimth_deg'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("did you mean 'view.azimuth_deg'"), std::string::npos) << msg;
}

TEST(Config, WrongTypeAndBadSyntaxAreErrors) {
  ConfigFile c = ConfigFile::Parse("[v]\nw = \"wide\"\n", "s.toml");
  EXPECT_NE(ErrorOf([&] { c.Integer("v.w", Range::Any()); }).find("must be an integer"),
            std::string::npos);
  EXPECT_NE(
      ErrorOf([] { ConfigFile::Parse("[v\nx=1", "bad.toml"); }).find("bad.toml:1: not valid TOML"),
      std::string::npos);
  EXPECT_NE(ErrorOf([] { ConfigFile::Load("/nonexistent/scene.toml"); }).find("no such file"),
            std::string::npos);
}

TEST(Config, ExtendsLaysAFileOverItsBaseAndKeepsEachKeysFileAndLine) {
  test::ScratchDir dir;
  std::string base =
      dir.Write("base.toml",
                "[view]\nfov_deg = 30\nazimuth_deg = 10\n\n[style]\nslope_weight = 2\ntypo = 1\n");
  std::string child = dir.Write("child.toml", "extends = \"base.toml\"\n\n[view]\nfov_deg = 181\n");
  ConfigFile c = ConfigFile::Load(child);
  // The child's value wins and is reported at the child's line.
  std::string msg = ErrorOf([&] { c.Number("view.fov_deg", 18, Range::Open(0, 180)); });
  EXPECT_NE(msg.find(child + ":4: view.fov_deg"), std::string::npos) << msg;
  // Values the child leaves alone come from the base, with the base's line.
  EXPECT_EQ(c.Number("view.azimuth_deg", 0, Range::Any()), 10.0);
  msg = ErrorOf([&] { c.Number("style.slope_weight", 0.4, Range::Closed(0, 1)); });
  EXPECT_NE(msg.find(base + ":6: style.slope_weight"), std::string::npos) << msg;
  msg = ErrorOf([&] { c.RejectUnknownKeys(); });
  EXPECT_NE(msg.find(base + ":7: unknown key 'style.typo'"), std::string::npos) << msg;
  // A key with a dot inside its quotes is refused rather than silently ignored.
  ConfigFile q = ConfigFile::Parse("\"view.width_px\" = 10\n", "q.toml");
  q.Integer("view.width_px", 1600, Range::Any());
  EXPECT_NE(ErrorOf([&] { q.RejectUnknownKeys(); }).find("q.toml:1"), std::string::npos);
}

TEST(Json, WritesDeterministicFixedPrecision) {
  JsonWriter w;
  w.BeginObject()
      .Key("a")
      .Number(1.23456, 2)
      .Key("b")
      .BeginArray()
      .Int(1)
      .Number(-0.0001, 2)
      .EndArray();
  w.Key("s").String("q\"x").EndObject();
  EXPECT_EQ(w.str(), "{\n  \"a\": 1.23,\n  \"b\": [1, 0.00],\n  \"s\": \"q\\\"x\"\n}\n");
}

}  // namespace
}  // namespace penrelief
