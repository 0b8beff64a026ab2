// penrelief preview end to end, under xvfb-run: a scripted session's
// screenshot against the headless render, a saved scene re-rendering to the
// same SVG as the session's export, orbit then full-quality refresh, and each
// bad case as a one-line error with exit 1 and no output.
#include <array>
#include <cstdlib>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/png_io.h"
#include "render/lines/mask_compare.h"
#include "tests/support/test_util.h"

namespace penrelief {
namespace {

// A bundled scene at 320 x 200 px, as `name` in `dir`; `more` is added to its [view].
std::string SmallScene(const test::ScratchDir& dir, const std::string& base = "scenes/fig13.toml",
                       const std::string& name = "small.toml", const std::string& more = "") {
  return dir.Write(name, "extends = \"" + test::SourcePath(base) +
                             "\"\n[view]\nwidth_px = 320\nheight_px = 200\n" + more);
}

// `penrelief preview SCENE --frames N --no-ui ARGS...` under the hang guard.
test::RunResult Preview(const std::string& scene, const std::string& frames,
                        const std::vector<std::string>& args) {
  std::vector<std::string> all = {"preview", scene, "--frames", frames, "--no-ui"};
  all.insert(all.end(), args.begin(), args.end());
  return test::RunPenrelief(all, 120);
}

// A session of `scene` driven by the script `events`, which saves under
// DIR/view and writes its stats to DIR/pv.json; `more` adds options.
test::RunResult Session(const test::ScratchDir& dir, const std::string& scene,
                        const std::string& frames, const std::string& events,
                        const std::vector<std::string>& more = {}) {
  std::vector<std::string> args = {"--script", dir.Write("events.txt", events),
                                   "--out",    dir.File("view"),
                                   "--stats",  dir.File("pv.json")};
  args.insert(args.end(), more.begin(), more.end());
  return Preview(scene, frames, args);
}

// `penrelief render ARGS...` under the hang guard.
test::RunResult Render(const std::vector<std::string>& args) {
  std::vector<std::string> all = {"render"};
  all.insert(all.end(), args.begin(), args.end());
  return test::RunPenrelief(all, 120);
}

Image Grey(const Image& rgb) {
  Image g(rgb.width, rgb.height, 1);
  for (size_t k = 0; k < g.pixels.size(); ++k) g.pixels[k] = rgb.pixels[k * rgb.channels];
  return g;
}

Image ReadPng(const std::string& path) {
  return DecodePng(ReadFile(path), path);
}

bool OneLine(const std::string& s) {
  return !s.empty() && s.find('\n') == s.size() - 1;
}

TEST(Preview, ScreenshotMatchesTheHeadlessRender) {
  ASSERT_NE(std::getenv("DISPLAY"), nullptr) << "run under xvfb-run -a";
  test::ScratchDir dir;
  std::string scene = SmallScene(dir);
  test::RunResult p =
      Preview(scene, "3", {"--screenshot", dir.File("shot.png"), "--stats", dir.File("pv.json")});
  ASSERT_EQ(p.exitCode, 0) << p.err;
  for (const char* backend : {"gl", "cpu"}) {
    std::string png = dir.File(std::string("render_") + backend + ".png");
    test::RunResult r =
        Render({scene, "-o", dir.File("r.svg"), "--png", png, "--backend", backend});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    Image shot = Grey(ReadPng(dir.File("shot.png"))), ref = ReadPng(png);
    ASSERT_EQ(shot.width, ref.width);
    ASSERT_EQ(shot.height, ref.height);
    EXPECT_GT(lines::InkedPixels(ref), 1000u);
    EXPECT_GE(lines::InkIoU(shot, ref), std::string(backend) == "gl" ? 0.99 : 0.97) << backend;
  }
  std::string stats = ReadFile(dir.File("pv.json"));
  EXPECT_NE(stats.find("\"gl_renderer\""), std::string::npos);
  EXPECT_NE(stats.find("\"idle\""), std::string::npos) << stats;
}

// Restyles after the first draw a page from each pixel's candidate lists:
// the screenshot still matches the headless render of the saved style.
TEST(Preview, RestyledScreenshotMatchesTheHeadlessRender) {
  ASSERT_NE(std::getenv("DISPLAY"), nullptr) << "run under xvfb-run -a";
  test::ScratchDir dir;
  std::string scene = SmallScene(dir);
  test::RunResult p = Session(dir, scene, "5",
                              "1 set light_azimuth 140\n"
                              "2 set max_width 2.5\n"
                              "3 set min_width 0.7\n"
                              "4 key S\n",
                              {"--screenshot", dir.File("shot.png")});
  ASSERT_EQ(p.exitCode, 0) << p.err;
  test::RunResult r = Render({dir.File("view.toml"), "-o", dir.File("r.svg"), "--png",
                              dir.File("r.png"), "--backend", "gl"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  test::RunResult d =
      Render({scene, "-o", dir.File("d.svg"), "--png", dir.File("d.png"), "--backend", "gl"});
  ASSERT_EQ(d.exitCode, 0) << d.err;
  Image shot = Grey(ReadPng(dir.File("shot.png"))), ref = ReadPng(dir.File("r.png")),
        before = ReadPng(dir.File("d.png"));
  ASSERT_EQ(shot.width, ref.width);
  ASSERT_EQ(shot.height, ref.height);
  EXPECT_GE(lines::InkIoU(shot, ref), 0.97);
  EXPECT_LT(lines::InkIoU(before, ref), 0.9) << "the restyle changed nothing";
  std::string stats = ReadFile(dir.File("pv.json"));
  EXPECT_NE(stats.find("\"lists\""), std::string::npos) << stats;
}

// A restyle frame draws its lists straight into the window (no page and
// blit): its pixels are exactly those of the next idle frame, which draws the
// page and blits it.
TEST(Preview, RestyleIntoTheWindowShowsThePageBlitsPixels) {
  ASSERT_NE(std::getenv("DISPLAY"), nullptr) << "run under xvfb-run -a";
  test::ScratchDir dir;
  std::string scene = SmallScene(dir);
  std::string script = dir.Write("events.txt",
                                 "1 set light_azimuth 140\n"
                                 "2 set max_width 2.5\n"
                                 "3 set light_altitude 25\n");
  for (const char* frames : {"4", "5"}) {  // the shot of the last restyle, then of an idle frame
    test::RunResult p = Preview(
        scene, frames,
        {"--script", script, "--screenshot", dir.File(std::string("shot") + frames + ".png"),
         "--stats", dir.File(std::string("pv") + frames + ".json")});
    ASSERT_EQ(p.exitCode, 0) << p.err;
  }
  std::string stats = ReadFile(dir.File("pv4.json"));
  EXPECT_NE(stats.find("\"restyles_into_window\": 3"), std::string::npos) << stats;
  Image restyle = ReadPng(dir.File("shot4.png")), idle = ReadPng(dir.File("shot5.png"));
  ASSERT_EQ(restyle.width, idle.width);
  ASSERT_EQ(restyle.height, idle.height);
  EXPECT_GT(lines::InkedPixels(idle), 1000u);
  EXPECT_EQ(restyle.pixels, idle.pixels);
}

// A session over Figure 13's hachure scene made small (its path in `scene`),
// ending in a screenshot shot.png.
test::RunResult HachureSession(const test::ScratchDir& dir, std::string& scene,
                               const std::string& frames, const std::string& events) {
  scene = SmallScene(dir, "scenes/fig13_hachures.toml", "hachures.toml");
  return Session(dir, scene, frames, events, {"--screenshot", dir.File("shot.png")});
}

// style.method = "hachures": the preview shows the hachure stage's strokes
// (restyles run it again on the CPU), not drainage lines.
TEST(Preview, HachureSceneShowsWhatRenderDraws) {
  ASSERT_NE(std::getenv("DISPLAY"), nullptr) << "run under xvfb-run -a";
  test::ScratchDir dir;
  std::string scene;
  // A restyle, then S and E: the screenshot is of the restyled view.
  test::RunResult p = HachureSession(dir, scene, "4", "1 set light_azimuth 160\n2 key E\n");
  ASSERT_EQ(p.exitCode, 0) << p.err;
  test::RunResult r =
      Render({dir.File("view.toml"), "-o", dir.File("r.svg"), "--png", dir.File("r.png")});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  test::RunResult d = Render({scene, "-o", dir.File("d.svg"), "--png", dir.File("d.png")});
  ASSERT_EQ(d.exitCode, 0) << d.err;
  Image shot = Grey(ReadPng(dir.File("shot.png"))), ref = ReadPng(dir.File("r.png")),
        before = ReadPng(dir.File("d.png"));
  ASSERT_EQ(shot.width, ref.width);
  ASSERT_EQ(shot.height, ref.height);
  EXPECT_GT(lines::InkedPixels(ref), 1000u);
  EXPECT_GE(lines::InkIoU(shot, ref), 0.97);
  // The light moved the hachures: the scene's own light draws another page.
  EXPECT_LT(lines::InkIoU(before, ref), 0.9);
  EXPECT_EQ(ReadFile(dir.File("view.svg")), ReadFile(dir.File("r.svg")));
  std::string stats = ReadFile(dir.File("pv.json"));
  EXPECT_NE(stats.find("\"method\": \"hachures\""), std::string::npos) << stats;
  EXPECT_NE(stats.find("\"restyle\": \"hachures recomputed on the CPU\""), std::string::npos)
      << stats;
}

// An orthographic map drawn with drainage: the GL mask projects in
// perspective, so its page is masked on the CPU and shows what render draws
// (through the GL mask it showed a quarter of the ink).
TEST(Preview, AnOrthographicDrainageMapShowsWhatRenderDraws) {
  ASSERT_NE(std::getenv("DISPLAY"), nullptr) << "run under xvfb-run -a";
  test::ScratchDir dir;
  const std::string scene = dir.Write(
      "map.toml",
      "extends = \"" + test::SourcePath("scenes/zion_map.toml") +
          "\"\n[view]\nwidth_px = 277\nheight_px = 400\n[style]\nmethod = \"drainage\"\n");
  test::RunResult p = Session(dir, scene, "3", "2 key S\n", {"--screenshot", dir.File("shot.png")});
  ASSERT_EQ(p.exitCode, 0) << p.err;
  test::RunResult r =
      Render({dir.File("view.toml"), "-o", dir.File("r.svg"), "--png", dir.File("r.png")});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  Image shot = Grey(ReadPng(dir.File("shot.png"))), ref = ReadPng(dir.File("r.png"));
  ASSERT_EQ(shot.width, ref.width);
  ASSERT_EQ(shot.height, ref.height);
  EXPECT_GT(lines::InkedPixels(ref), 1000u);
  EXPECT_GE(lines::InkIoU(shot, ref), 0.9);
}

// A slider frame places the hachures without the fit to the tone (fast); the
// first frame without edits fits them, so the page rests on what render draws.
TEST(Preview, HachuresAreFittedToTheToneOnceTheSlidersRest) {
  ASSERT_NE(std::getenv("DISPLAY"), nullptr) << "run under xvfb-run -a";
  test::ScratchDir dir;
  std::string scene;
  test::RunResult p = HachureSession(dir, scene, "5",
                                     "1 set light_azimuth 160\n2 set light_azimuth 170\n4 key S\n");
  ASSERT_EQ(p.exitCode, 0) << p.err;
  const nlohmann::json stats = nlohmann::json::parse(ReadFile(dir.File("pv.json")));
  EXPECT_EQ(stats.at("frames").at("restyle").at("count").get<int>(), 2);
  EXPECT_EQ(stats.at("frames").at("fit").at("count").get<int>(), 1) << "one fit, after both";
  test::RunResult r =
      Render({dir.File("view.toml"), "-o", dir.File("r.svg"), "--png", dir.File("r.png")});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_GE(lines::InkIoU(Grey(ReadPng(dir.File("shot.png"))), ReadPng(dir.File("r.png"))), 0.97);
}

// The facets-per-pixel slider acts on a hachure scene too (its density
// follows the pen until moved), and S saves the density it shows.
TEST(Preview, FacetsSliderRetessellatesAHachureScene) {
  ASSERT_NE(std::getenv("DISPLAY"), nullptr) << "run under xvfb-run -a";
  test::ScratchDir dir;
  std::string scene = SmallScene(dir, "scenes/fig13_hachures.toml", "hachures.toml");
  auto facets = [&](const std::string& events) {
    test::RunResult p = Session(dir, scene, "3", events);
    EXPECT_EQ(p.exitCode, 0) << p.err;
    std::string stats = ReadFile(dir.File("pv.json"));
    size_t at = stats.find("\"facets\": ");
    EXPECT_NE(at, std::string::npos) << stats;
    return std::stod(stats.substr(at + 10));
  };
  const double pen = facets("1 key S\n");
  const std::string saved = ReadFile(dir.File("view.toml"));
  const double coarse = facets("1 set facets_per_pixel 0.05\n2 key S\n");
  EXPECT_GT(pen, 1000.0);
  EXPECT_LT(coarse, 0.5 * pen);
  EXPECT_NE(ReadFile(dir.File("view.toml")), saved);
  EXPECT_NE(ReadFile(dir.File("view.toml")).find("facets_per_pixel = 0.05"), std::string::npos);
}

// Coarse frames drawn on the CPU (DrawStrokes, RasterizeInk, uploaded) and
// on the GPU (the coarse mesh's mask, the stroke draw) show the same page
// mid-drag; a bad --coarse is a usage error.
TEST(Preview, CoarseFramesOnTheCpuInkLikeOnTheGpu) {
  ASSERT_NE(std::getenv("DISPLAY"), nullptr) << "run under xvfb-run -a";
  test::ScratchDir dir;
  std::string scene = SmallScene(dir);
  std::string script = dir.Write("events.txt", "1 drag 160 100 175 104 10\n");
  Image shots[2];
  for (int k = 0; k < 2; ++k) {
    const std::string path = dir.File(k ? "gl.png" : "cpu.png");
    test::RunResult p = Preview(scene, "6",
                                {"--script", script, "--coarse", k ? "gl" : "cpu", "--screenshot",
                                 path, "--stats", dir.File("pv.json")});
    ASSERT_EQ(p.exitCode, 0) << p.err;
    std::string stats = ReadFile(dir.File("pv.json"));
    EXPECT_NE(stats.find("\"coarse\": true"), std::string::npos) << stats;
    EXPECT_NE(stats.find(k ? "\"coarse_frames\": \"gl\"" : "\"coarse_frames\": \"cpu\""),
              std::string::npos)
        << stats;
    shots[k] = Grey(ReadPng(path));
  }
  EXPECT_GT(lines::InkedPixels(shots[1]), 1000u);
  EXPECT_GE(lines::InkIoU(shots[0], shots[1]), 0.95);
  test::RunResult bad = test::RunPenrelief({"preview", scene, "--coarse", "fast"}, 60);
  EXPECT_EQ(bad.exitCode, 2);
  EXPECT_TRUE(OneLine(bad.err)) << bad.err;
  EXPECT_NE(bad.err.find("--coarse"), std::string::npos) << bad.err;
}

TEST(Preview, SavedSceneRerendersToTheExportedSvg) {
  ASSERT_NE(std::getenv("DISPLAY"), nullptr) << "run under xvfb-run -a";
  test::ScratchDir dir;
  std::string scene = SmallScene(dir);
  // Orbit, restyle, then E (which saves the view as STEM.toml and exports STEM.svg).
  test::RunResult p = Session(dir, scene, "10",
                              "# a drag, two sliders, export\n"
                              "1 drag 100 100 130 115 3\n"
                              "6 set light_azimuth 140\n"
                              "7 set slope_weight 0.6\n"
                              "9 key E\n");
  ASSERT_EQ(p.exitCode, 0) << p.err;
  std::string saved = ReadFile(dir.File("view.toml"));
  EXPECT_NE(saved.find("light_azimuth_deg = 140.0"), std::string::npos) << saved;
  EXPECT_NE(saved.find("slope_weight = 0.6"), std::string::npos) << saved;
  EXPECT_EQ(saved.find("azimuth_deg = 295.0"), std::string::npos) << "the drag did not orbit";
  test::RunResult r = Render({dir.File("view.toml"), "-o", dir.File("r.svg"), "--backend", "gl"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  std::string exported = ReadFile(dir.File("view.svg")), rendered = ReadFile(dir.File("r.svg"));
  EXPECT_GT(exported.size(), 10000u);
  EXPECT_EQ(exported, rendered);
  // The drag ran coarse and the release refreshed to full quality.
  std::string stats = ReadFile(dir.File("pv.json"));
  EXPECT_NE(stats.find("\"orbit\""), std::string::npos) << stats;
  EXPECT_NE(stats.find("\"refresh\""), std::string::npos) << stats;
  EXPECT_NE(stats.find("\"restyle\""), std::string::npos) << stats;
  EXPECT_NE(stats.find("\"coarse\": false"), std::string::npos) << stats;
}

TEST(Preview, SavedSceneOverALonLatLookAtBaseRerendersToTheSameSvg) {
  ASSERT_NE(std::getenv("DISPLAY"), nullptr) << "run under xvfb-run -a";
  test::ScratchDir dir;
  // The viewpoint in degrees, its height above the ground and a point to look at.
  std::string scene = SmallScene(dir, "scenes/fig13.toml", "lonlat.toml",
                                 "lon = -112.95\nlat = 37.18\nheight_above_ground_m = 600\n"
                                 "look_at = [-113.02, 37.21]\n");
  std::string script = dir.Write("events.txt",
                                 "1 drag 160 100 150 104 2\n"
                                 "5 set max_width 2.5\n"
                                 "7 key E\n");
  test::RunResult p = Preview(scene, "8", {"--script", script, "--out", dir.File("view")});
  ASSERT_EQ(p.exitCode, 0) << p.err;
  std::string saved = ReadFile(dir.File("view.toml"));
  EXPECT_NE(saved.find("easting_m = "), std::string::npos) << saved;
  EXPECT_NE(saved.find("max_width_pt = 2.5"), std::string::npos) << saved;
  test::RunResult r = Render({dir.File("view.toml"), "-o", dir.File("r.svg"), "--backend", "gl"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  std::string exported = ReadFile(dir.File("view.svg")), rendered = ReadFile(dir.File("r.svg"));
  EXPECT_GT(exported.size(), 10000u);
  EXPECT_EQ(exported, rendered);
  // Not the base's view: the drag moved it.
  test::RunResult b = Render({scene, "-o", dir.File("base.svg"), "--backend", "gl"});
  ASSERT_EQ(b.exitCode, 0) << b.err;
  EXPECT_NE(ReadFile(dir.File("base.svg")), rendered);
}

TEST(Preview, NoDisplayIsOneLineExitOneNoOutput) {
  test::ScratchDir dir;
  std::string scene = SmallScene(dir);
  std::string display = std::getenv("DISPLAY") ? std::getenv("DISPLAY") : "";
  unsetenv("DISPLAY");
  test::RunResult p = test::RunPenrelief(
      {"preview", scene, "--frames", "2", "--screenshot", dir.File("shot.png")}, 60);
  if (!display.empty()) setenv("DISPLAY", display.c_str(), 1);
  EXPECT_EQ(p.exitCode, 1);
  EXPECT_TRUE(OneLine(p.err)) << p.err;
  EXPECT_NE(p.err.find("DISPLAY"), std::string::npos) << p.err;
  EXPECT_FALSE(test::FileExists(dir.File("shot.png")));
}

TEST(Preview, DriverTooOldIsOneLineExitOneNoOutput) {
  // Mesa reports OpenGL 3.3 only: both the window and the headless render refuse.
  test::ScratchDir dir;
  std::string scene = SmallScene(dir);
  setenv("MESA_GL_VERSION_OVERRIDE", "3.3", 1);
  test::RunResult p = test::RunPenrelief(
      {"preview", scene, "--frames", "2", "--screenshot", dir.File("shot.png")}, 60);
  test::RunResult r = test::RunPenrelief(
      {"render", scene, "-o", dir.File("d.svg"), "--png", dir.File("d.png"), "--backend", "gl"},
      60);
  unsetenv("MESA_GL_VERSION_OVERRIDE");
  for (const test::RunResult* x : {&p, &r}) {
    EXPECT_EQ(x->exitCode, 1);
    EXPECT_TRUE(OneLine(x->err)) << x->err;
    EXPECT_NE(x->err.find("--backend cpu"), std::string::npos) << x->err;
  }
  EXPECT_FALSE(test::FileExists(dir.File("shot.png")));
  EXPECT_FALSE(test::FileExists(dir.File("d.svg")));
  EXPECT_FALSE(test::FileExists(dir.File("d.png")));
}

TEST(Preview, BadScriptLineNamesFileAndLine) {
  test::ScratchDir dir;
  std::string scene = SmallScene(dir);
  std::string script = dir.Write("bad.txt", "1 key S\n2 twirl 3\n");
  test::RunResult p = test::RunPenrelief(
      {"preview", scene, "--frames", "3", "--script", script, "--stats", dir.File("pv.json")}, 60);
  EXPECT_EQ(p.exitCode, 2);
  EXPECT_NE(p.err.find("bad.txt:2"), std::string::npos) << p.err;
  EXPECT_FALSE(test::FileExists(dir.File("pv.json")));
}

// Window pixels [x, y, width, height] of a stats key.
std::array<double, 4> Rect(const std::string& stats, const std::string& key) {
  std::array<double, 4> r{};
  size_t at = stats.find("\"" + key + "\": [");
  EXPECT_NE(at, std::string::npos) << key << " in " << stats;
  if (at == std::string::npos) return r;
  at = stats.find('[', at) + 1;
  for (double& v : r) {
    size_t end = 0;
    v = std::stod(stats.substr(at), &end);
    at = stats.find_first_not_of(", \n", at + end);
  }
  return r;
}

// At the default size the panel stands beside the page, never over it.
TEST(Preview, ThePanelDoesNotCoverThePageAtTheDefaultSize) {
  ASSERT_NE(std::getenv("DISPLAY"), nullptr) << "run under xvfb-run -a";
  test::ScratchDir dir;
  for (const char* scene : {"scenes/plot_a4_hachures.toml", "scenes/plot_a4.toml"}) {
    SCOPED_TRACE(scene);
    test::RunResult p =
        test::RunPenrelief({"preview", test::SourcePath(scene), "--frames", "2", "--screenshot",
                            dir.File("shot.png"), "--stats", dir.File("pv.json")},
                           120);
    ASSERT_EQ(p.exitCode, 0) << p.err;
    const std::string stats = ReadFile(dir.File("pv.json"));
    const std::array<double, 4> page = Rect(stats, "page_rect_px"),
                                panel = Rect(stats, "panel_rect_px");
    EXPECT_GT(page[2] * page[3], 1e4);
    EXPECT_GT(panel[2] * panel[3], 1e4);
    // Disjoint: the panel starts right of the page's right edge (or below its bottom).
    EXPECT_TRUE(panel[0] >= page[0] + page[2] - 0.5 || panel[1] >= page[1] + page[3] - 0.5)
        << stats;
    // The screenshot's page area is the page: the panel's pixels are not in it.
    Image shot = ReadPng(dir.File("shot.png"));
    EXPECT_GE(shot.width, page[0] + page[2] + panel[2] - 1);
  }
}

// The panel switches the method and sets the pen and the ceiling; S saves
// them, and render of the saved scene draws what E exported from the window.
TEST(Preview, ThePanelSwitchesTheMethodPenAndCeilingAndSSavesThem) {
  ASSERT_NE(std::getenv("DISPLAY"), nullptr) << "run under xvfb-run -a";
  test::ScratchDir dir;
  std::string scene = SmallScene(dir);
  test::RunResult p = Session(dir, scene, "6",
                              "1 set hachures 1\n"
                              "2 set max_tone 0.7\n"
                              "3 set pen_width 0.4\n"
                              "4 key E\n");
  ASSERT_EQ(p.exitCode, 0) << p.err;
  const std::string saved = ReadFile(dir.File("view.toml"));
  EXPECT_NE(saved.find("method = \"hachures\""), std::string::npos) << saved;
  EXPECT_NE(saved.find("max_tone = 0.7"), std::string::npos) << saved;
  EXPECT_NE(saved.find("pen_width_mm = 0.4"), std::string::npos) << saved;
  EXPECT_NE(ReadFile(dir.File("pv.json")).find("\"method\": \"hachures\""), std::string::npos);
  test::RunResult r = Render({dir.File("view.toml"), "-o", dir.File("r.svg")});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(ReadFile(dir.File("view.svg")), ReadFile(dir.File("r.svg")));
}

// = zooms the page about the cursor until the pen is 16 pixels wide; 0 shows it all.
TEST(Preview, ThePageZoomsInToThePensWidth) {
  ASSERT_NE(std::getenv("DISPLAY"), nullptr) << "run under xvfb-run -a";
  test::ScratchDir dir;
  std::string events;
  for (int f = 1; f <= 20; ++f) events += std::to_string(f) + " key =\n";
  auto zoomAfter = [&](const std::string& more) {
    test::RunResult p = Preview(test::SourcePath("scenes/plot_a4_hachures.toml"), "24",
                                {"--script", dir.Write("events.txt", events + more), "--stats",
                                 dir.File("pv.json"), "--screenshot", dir.File("zoom.png")});
    EXPECT_EQ(p.exitCode, 0) << p.err;
    const std::string stats = ReadFile(dir.File("pv.json"));
    return std::stod(stats.substr(stats.find("\"page_zoom\": ") + 13));
  };
  // plot_a4's 190 mm page in 640 px: 3.37 px/mm, the 0.3 mm pen 16 px at 15.8x.
  EXPECT_NEAR(zoomAfter(""), 16.0 / (0.3 * 640.0 / 190.0), 0.01);
  EXPECT_EQ(zoomAfter("22 key 0\n"), 1.0);
}

}  // namespace
}  // namespace penrelief
