// The GL back end of render against the CPU path: stroke quads against
// RasterizeInk, visible length by layer with the GPU mask, the PNGs' ink IoU,
// and the command line's --backend gl.
#include <cmath>

#include <gtest/gtest.h>

#include "core/atomic_file.h"
#include "machine/profile.h"
#include "render/gl/pipeline_gl.h"
#include "render/gl/preview_model.h"
#include "render/gl/strokes_gl.h"
#include "render/gl/surface_mask.h"
#include "render/lines/mask_compare.h"
#include "render/lines/stroke_io.h"
#include "render/scene/machine_view.h"
#include "render/scene/scene_toml.h"
#include "tests/support/gl_context.h"
#include "tests/support/test_util.h"

namespace penrelief {
namespace {

// The small Figure 13 drawn, and the preview page its camera gives.
struct SmallFig13Page {
  scene::Scene scene = test::SmallFig13();
  scene::DrawingJob job = scene::BuildDrawingJob(scene);
  lines::PreviewSize size = lines::PreviewSizeFor(job.mesh.camera);
  render_gl::InkView view{size.width, size.height, size.pxPerMm, {0, 0}};
};

// A scene's mesh with what a restyle reads: facet normals, vertex adjacency,
// the silhouettes of its style, and the preview page its camera gives.
struct RestyleInputs {
  scene::MeshJob job;
  BigVector<glm::vec3> normals;
  mesh::VertexAdjacency adjacency;
  lines::StrokeSet silhouettes;
  lines::PreviewSize size;
  render_gl::InkView view;
  explicit RestyleInputs(const scene::Scene& scene)
      : job(scene::BuildMeshJob(scene)),
        normals(lines::FacetNormals(job.mesh)),
        adjacency(mesh::BuildVertexAdjacency(job.mesh)),
        size(lines::PreviewSizeFor(job.camera)),
        view{size.width, size.height, size.pxPerMm, {0, 0}} {
    lines::ExtractSilhouettes(job.mesh, lines::FacetFacing(job.mesh, normals, job.camera.eye()),
                              scene.style, silhouettes);
  }
  // The drainage edges steeper than `minSlope` and the silhouettes, as restyle segments.
  void Upload(render_gl::GlStrokes& strokes, double minSlope) const {
    strokes.Upload(render_gl::GlRestyleSegmentsOf(
                       lines::ListDrainageEdges(job.mesh, adjacency, normals, minSlope),
                       silhouettes, job.camera, view),
                   view);
  }
};

// A colour-only target of the page's size, for the strokes' coverage.
gl::Framebuffer CoverageTarget(const lines::PreviewSize& size) {
  return gl::Framebuffer(size.width, size.height, {.samples = 0, .depth = false, .color = true});
}

// Uploads the page's visible strokes; then the page's coverage target.
gl::Framebuffer UploadVisible(render_gl::GlStrokes& strokes, const SmallFig13Page& page) {
  strokes.Upload(render_gl::GlSegmentsOf(page.job.drawing.visible, page.job.mesh.camera, page.view),
                 page.view);
  return CoverageTarget(page.size);
}

// The page's visible strokes uploaded, and its coverage target bound.
struct VisibleStrokesOnThePage {
  SmallFig13Page page;
  render_gl::GlStrokes strokes;
  gl::Framebuffer fb = UploadVisible(strokes, page);
  VisibleStrokesOnThePage() { fb.Bind(); }
};

TEST(GlStrokes, QuadsInkLikeRasterizeInk) {
  PENRELIEF_REQUIRE_GL();
  // Without the depth test the quads must ink exactly what the CPU inks:
  // round caps and joins, graded widths, anti-aliased edges.
  VisibleStrokesOnThePage on;
  auto& [scene, job, size, view] = on.page;
  const terrain::Camera& cam = job.mesh.camera;
  on.strokes.Draw(view, false, 1, 0.0, cam.nearM(), true);
  Image gpu = render_gl::InkImageFromCoverage(on.fb);
  Image cpu = lines::RasterizePreview(job.drawing.visible, cam);
  ASSERT_EQ(gpu.pixels.size(), cpu.pixels.size());
  size_t off = 0, inked = 0;
  for (size_t i = 0; i < cpu.pixels.size(); ++i) {
    inked += cpu.pixels[i] < 128;
    off += std::abs(cpu.pixels[i] - gpu.pixels[i]) > 2;
  }
  EXPECT_GT(inked, 1000u);
  EXPECT_LE(off, inked / 1000) << off << " of " << inked << " inked pixels differ by more than 2";
  EXPECT_GE(lines::InkIoU(cpu, gpu), 0.999);
}

TEST(GlStrokes, CandidateListsOfOwnWidthStrokesInkLikeRasterizeInk) {
  PENRELIEF_REQUIRE_GL();
  // Strokes of their own widths (kFixedWidth, as hachures are) listed once
  // and drawn by the full-screen pass, which reads each segment's radius as
  // graded, against the CPU's ink; a pen wider than the lists is refused.
  VisibleStrokesOnThePage on;
  auto& [scene, job, size, view] = on.page;
  const terrain::Camera& cam = job.mesh.camera;
  ASSERT_TRUE(on.strokes.BuildCandidates(view, false, 1, 0.0, cam.nearM(), {scene.style, 0.0}));
  ASSERT_TRUE(on.strokes.CandidatesFit(view, {scene.style, 0.0}));
  on.strokes.DrawCandidates(view, {scene.style, 0.0});
  Image lists = render_gl::InkImageFromCoverage(on.fb);
  Image cpu = lines::RasterizePreview(job.drawing.visible, cam);
  EXPECT_GT(lines::InkedPixels(cpu), 1000u);
  EXPECT_GE(lines::InkIoU(cpu, lists), 0.98);
  EXPECT_FALSE(on.strokes.CandidatesFit(view, {scene.style, 4.0 * scene.style.maxWidthPt}));
}

TEST(GlStrokes, CandidateListsAreTheSameOnAnyThreadsAndInTheBackground) {
  PENRELIEF_REQUIRE_GL();
  // Keys are unique, so bands of rows listed apart give the same lists, and
  // lists started in the background draw the page the synchronous ones draw.
  SmallFig13Page page;
  auto& [scene, job, size, view] = page;
  const terrain::Camera& cam = job.mesh.camera;
  const std::vector<render_gl::GlSegment> segments =
      render_gl::GlSegmentsOf(job.drawing.visible, cam, view);
  render_gl::CandidateListParams p;
  p.width = view.width;
  p.height = view.height;
  p.radiusPx = 2.5f;
  const std::vector<uint32_t> one = render_gl::ListCandidates(segments, p, 1);
  EXPECT_EQ(render_gl::ListCandidates(segments, p, 3), one);
  EXPECT_EQ(render_gl::ListCandidates(segments, p, 7), one);
  size_t listed = 0;
  for (uint32_t key : one) listed += key != render_gl::kEmptyCandidate;
  EXPECT_GT(listed, one.size() / 8);
  Image pages[2];
  for (int k = 0; k < 2; ++k) {
    render_gl::GlStrokes strokes;
    strokes.Upload(segments, view);
    if (k == 1) {
      ASSERT_TRUE(strokes.StartCandidates(view, false, 1, 0.0, cam.nearM(), {scene.style, 0.0}));
    }
    gl::Framebuffer fb = CoverageTarget(size);
    fb.Bind();
    ASSERT_TRUE(strokes.BuildCandidates(view, false, 1, 0.0, cam.nearM(), {scene.style, 0.0}));
    strokes.DrawCandidates(view, {scene.style, 0.0});
    pages[k] = render_gl::InkImageFromCoverage(fb);
  }
  EXPECT_EQ(pages[0].pixels, pages[1].pixels);
}

TEST(GlStrokes, PointSpritesInkLikeQuads) {
  PENRELIEF_REQUIRE_GL();
  // The same segments as point sprites (uploaded for the view drawn) and as
  // quads only (uploaded for another view), with the depth test on.
  SmallFig13Page page;
  auto& [scene, job, size, view] = page;
  const terrain::Camera& cam = job.mesh.camera;
  const int ss = scene.mask.supersample;
  gl::Framebuffer mask(cam.width() * ss, cam.height() * ss,
                       {.samples = 0, .depth = true, .color = false});
  render_gl::GlSurface surface(*job.mesh.terrain.surface);
  surface.DrawDepth(render_gl::GlPatchesFromPlan(
                        mesh::PlanTessellation(*job.mesh.terrain.surface, cam, scene.tessellation),
                        surface.maxLevel()),
                    cam, mask);
  std::vector<render_gl::GlSegment> segments =
      render_gl::GlSegmentsOf(job.drawing.candidates, cam, view);
  Image inks[2];
  for (int k = 0; k < 2; ++k) {
    render_gl::GlStrokes strokes;
    strokes.Upload(segments, k == 0 ? view : render_gl::InkView{1, 1, view.pxPerMm, {0, 0}});
    strokes.SetMask(mask);
    gl::Framebuffer fb = CoverageTarget(size);
    fb.Bind();
    strokes.Draw(view, true, ss, scene.mask.depthTolerance, cam.nearM(), true);
    inks[k] = render_gl::InkImageFromCoverage(fb);
  }
  size_t inked = 0, off = 0;
  for (size_t i = 0; i < inks[0].pixels.size(); ++i) {
    inked += inks[1].pixels[i] < 128;
    off += std::abs(inks[0].pixels[i] - inks[1].pixels[i]) > 2;
  }
  EXPECT_GT(inked, 1000u);
  EXPECT_LE(off, inked / 1000) << off << " of " << inked << " inked pixels differ by more than 2";
}

TEST(GlStrokes, RestyleOnTheGpuInksLikeExtractFormLines) {
  PENRELIEF_REQUIRE_GL();
  // Widths graded in the vertex shader from the kept normals (equations 2-4)
  // against the CPU's ExtractFormLines and ExtractSilhouettes for each style.
  scene::Scene scene = test::SmallFig13();
  const RestyleInputs in(scene);
  auto& [job, normals, adjacency, silhouettes, size, view] = in;
  const terrain::Camera& cam = job.camera;
  const mesh::SurfaceMesh& mesh = job.mesh;
  render_gl::GlStrokes strokes;
  in.Upload(strokes, scene.style.minSlope);
  gl::Framebuffer fb = CoverageTarget(size);
  lines::StyleParams other = scene.style;
  other.lightAzimuthDeg = 100;
  other.lightAltitudeDeg = 30;
  other.maxWidthPt = 2.0;
  other.slopeWeight = 0.7;
  other.minWidthPt = 0.6;
  other.silhouetteWidthPt = 1.0;
  for (const lines::StyleParams& style : {scene.style, other}) {
    fb.Bind();
    strokes.Draw(view, false, 1, 0.0, cam.nearM(), true, nullptr, {style, 0.0});
    Image gpu = render_gl::InkImageFromCoverage(fb);
    lines::StrokeSet cpu;
    lines::ExtractFormLines(mesh, adjacency, normals, style, cpu);
    lines::ExtractSilhouettes(mesh, lines::FacetFacing(mesh, normals, cam.eye()), style, cpu);
    cpu.page.clear();
    for (const glm::dvec3& p : cpu.world) cpu.page.push_back(cam.PageFromScreen(cam.Project(p).px));
    Image ref = lines::RasterizeInk(cpu, size.width, size.height, size.pxPerMm);
    EXPECT_GT(lines::InkedPixels(ref), 1000u);
    EXPECT_GE(lines::InkIoU(ref, gpu), 0.99) << "light " << style.lightAzimuthDeg;
  }
}

// The restyle's full-screen pass over per-pixel candidate lists against the
// stroke draw it replaces and against the CPU's clipped strokes, per style
// (the lists built once, for the widest style), on fig13 and plot_a4.
void ExpectCandidatesInkLikeTheStrokeDraw(scene::Scene scene) {
  const RestyleInputs in(scene);
  auto& [job, normals, adjacency, silhouettes, size, view] = in;
  const terrain::Camera& cam = job.camera;
  const mesh::SurfaceMesh& mesh = job.mesh;
  const int ss = scene.mask.supersample;
  gl::Framebuffer mask(cam.width() * ss, cam.height() * ss,
                       {.samples = 0, .depth = true, .color = false});
  render_gl::GlSurface surface(*job.terrain.surface);
  surface.DrawDepth(render_gl::GlPatchesFromPlan(
                        mesh::PlanTessellation(*job.terrain.surface, cam, scene.tessellation),
                        surface.maxLevel()),
                    cam, mask);
  lines::VisibilityMask cpuMask(render_gl::ReadDepthRaster(mask, cam, ss), cam,
                                scene.mask.depthTolerance);
  render_gl::GlStrokes strokes;
  in.Upload(strokes, scene.style.minSlope);
  strokes.SetMask(mask);
  gl::Framebuffer fb = CoverageTarget(size);
  lines::StyleParams other = scene.style;
  other.lightAzimuthDeg = 100;
  other.lightAltitudeDeg = 30;
  other.maxWidthPt = 0.6 * scene.style.maxWidthPt;
  other.slopeWeight = 0.7;
  other.minWidthPt = 0.6 * scene.style.minWidthPt;
  fb.Bind();
  ASSERT_TRUE(strokes.BuildCandidates(view, true, ss, scene.mask.depthTolerance, cam.nearM(),
                                      {scene.style, 0.0}));
  for (const lines::StyleParams& style : {scene.style, other}) {
    ASSERT_TRUE(strokes.CandidatesFit(view, {style, 0.0}));
    fb.Bind();
    strokes.DrawCandidates(view, {style, 0.0});
    Image lists = render_gl::InkImageFromCoverage(fb);
    fb.Bind();
    strokes.Draw(view, true, ss, scene.mask.depthTolerance, cam.nearM(), true, nullptr,
                 {style, 0.0});
    Image draw = render_gl::InkImageFromCoverage(fb);
    lines::StrokeSet cpu;
    lines::ExtractFormLines(mesh, adjacency, normals, style, cpu);
    lines::ExtractSilhouettes(mesh, lines::FacetFacing(mesh, normals, cam.eye()), style, cpu);
    Image ref = lines::RasterizePreview(lines::ClipToVisible(cpu, cpuMask, cam), cam);
    EXPECT_GT(lines::InkedPixels(ref), 1000u);
    EXPECT_GE(lines::InkIoU(draw, lists), 0.98) << "light " << style.lightAzimuthDeg;
    EXPECT_GE(lines::InkIoU(ref, lists), 0.98) << "light " << style.lightAzimuthDeg;
  }
  // A wider style than the lists were built for needs them built again.
  lines::StyleParams wider = scene.style;
  wider.maxWidthPt = 2.0 * scene.style.maxWidthPt;
  EXPECT_FALSE(strokes.CandidatesFit(view, {wider, 0.0}));
}

TEST(GlStrokes, CandidateListsInkLikeTheStrokeDrawFig13) {
  PENRELIEF_REQUIRE_GL();
  ExpectCandidatesInkLikeTheStrokeDraw(test::SmallFig13());
}

TEST(GlStrokes, CandidateListsInkLikeTheStrokeDrawPlotA4) {
  PENRELIEF_REQUIRE_GL();
  scene::Scene scene = scene::LoadScene(test::SourcePath("scenes/plot_a4.toml"));
  ExpectCandidatesInkLikeTheStrokeDraw(scene);
}

TEST(GlRender, Fig13SmallMatchesTheCpuPath) {
  PENRELIEF_REQUIRE_GL();
  scene::Scene scene = test::SmallFig13();
  scene::DrawingJob cpu = scene::BuildDrawingJob(scene);
  render_gl::GlDrawing gl =
      render_gl::DrawStrokesGl(cpu.mesh, scene.tessellation, scene.style, scene.mask, true);
  auto lc = lines::PageLengthMm(cpu.drawing.visible), lg = lines::PageLengthMm(gl.drawing.visible);
  for (int c : {static_cast<int>(lines::StrokeClass::Silhouette),
                static_cast<int>(lines::StrokeClass::FormLine)}) {
    ASSERT_GT(lc[c], 0.0);
    EXPECT_NEAR(lg[c] / lc[c], 1.0, 0.005)
        << lines::StrokeClassName(static_cast<lines::StrokeClass>(c));
  }
  EXPECT_EQ(gl.drawing.candidates.world.size(), cpu.drawing.candidates.world.size());
  ASSERT_TRUE(gl.ink);
  Image cpuInk = lines::RasterizePreview(cpu.drawing.visible, cpu.mesh.camera);
  EXPECT_GE(lines::InkIoU(cpuInk, *gl.ink), 0.97);
  EXPECT_GT(gl.gl.glPatches, 0u);
  EXPECT_GT(gl.gl.segments, 0u);
}

TEST(GlRender, HiddenStrokesAreNotInked) {
  PENRELIEF_REQUIRE_GL();
  // Pixels that only hidden strokes would ink (inked by every candidate
  // without a depth test, not by the CPU's visible strokes) stay blank. The
  // tessellation keeps the facets the occluder would drop, so there are some.
  scene::Scene scene = test::SmallFig13();
  scene.tessellation.occlusionCulling = false;
  scene::DrawingJob cpu = scene::BuildDrawingJob(scene);
  render_gl::GlDrawing gl =
      render_gl::DrawStrokesGl(cpu.mesh, scene.tessellation, scene.style, scene.mask, true);
  const terrain::Camera& cam = cpu.mesh.camera;
  lines::PreviewSize size = lines::PreviewSizeFor(cam);
  render_gl::InkView view{size.width, size.height, size.pxPerMm, {0, 0}};
  render_gl::GlStrokes strokes;
  strokes.Upload(render_gl::GlSegmentsOf(cpu.drawing.candidates, cam, view), view);
  gl::Framebuffer fb = CoverageTarget(size);
  fb.Bind();
  strokes.Draw(view, false, 1, 0.0, cam.nearM(), true);
  Image all = render_gl::InkImageFromCoverage(fb);
  Image visible = lines::RasterizePreview(cpu.drawing.visible, cam);
  size_t hidden = 0, hiddenInked = 0;
  for (size_t i = 0; i < all.pixels.size(); ++i)
    if (all.pixels[i] < 128 && visible.pixels[i] == 255) {
      ++hidden;
      hiddenInked += gl.ink->pixels[i] < 128;
    }
  EXPECT_GT(hidden, 300u);
  EXPECT_LT(static_cast<double>(hiddenInked), 0.1 * static_cast<double>(hidden));
}

// The preview of a drawing for pens: each pen's layers in its colour (the
// rivers blue, as RasterizePens draws them), and a layer the panel hides
// leaves the page.
TEST(GlRender, PreviewShowsThePensColoursAndHidesALayer) {
  PENRELIEF_REQUIRE_GL();
  const machine::MachineProfile m =
      machine::LoadMachine(test::SourcePath("machines/grbl_servo_a4_pens.toml"));
  scene::Scene scene = scene::LoadScene(test::SourcePath("scenes/plot_a4_pens.toml"));
  scene.view.widthPx = 320;
  scene.view.heightPx = 200;
  scene::DrawForPens(scene, m);
  render_gl::PreviewModel model(scene);
  const lines::StrokeSet visible = model.VisibleStrokes();
  const std::vector<lines::SvgPen> pens = scene::PenLayers(scene, m, visible);
  ASSERT_EQ(pens.size(), 3u);
  EXPECT_EQ(pens[2].color, "#1f5fbf");
  model.SetPens(pens);
  // Pixels of blue ink (what they absorb: more red than blue) and of any ink.
  auto count = [&](size_t& blue, size_t& ink) {
    model.DrawPage();
    EXPECT_TRUE(model.colourPage());
    const std::vector<uint8_t> px =
        model.page().ReadPixelsRgba(0, 0, model.page().width(), model.page().height());
    blue = ink = 0;
    for (size_t i = 0; i + 3 < px.size(); i += 4) {
      ink += px[i] > 128 || px[i + 1] > 128 || px[i + 2] > 128;
      blue += px[i] > px[i + 2] + 60;
    }
  };
  size_t blue = 0, ink = 0;
  count(blue, ink);
  // The CPU reference at the page's size, inked at the page's samples a
  // pixel and averaged as the page is: the same pixels blue.
  const lines::PreviewSize size = lines::PreviewSizeFor(model.camera());
  const size_t k = static_cast<size_t>(model.InkSupersample());
  const Image ref = lines::RasterizePens(visible, pens, size.width * static_cast<int>(k),
                                         size.height * static_cast<int>(k), size.pxPerMm * k);
  size_t refBlue = 0;
  for (size_t y = 0; y < static_cast<size_t>(size.height); ++y)
    for (size_t x = 0; x < static_cast<size_t>(size.width); ++x) {
      unsigned absorbed[3] = {0, 0, 0};
      for (size_t dy = 0; dy < k; ++dy)
        for (size_t dx = 0; dx < k; ++dx)
          for (size_t c = 0; c < 3; ++c)
            absorbed[c] +=
                255u -
                ref.pixels[((y * k + dy) * static_cast<size_t>(ref.width) + x * k + dx) * 3 + c];
      refBlue += absorbed[0] / (k * k) > absorbed[2] / (k * k) + 60;
    }
  std::printf("preview for pens: %zu inked pixels, %zu blue (RasterizePens: %zu)\n", ink, blue,
              refBlue);
  EXPECT_GT(blue, 50u);
  EXPECT_NEAR(static_cast<double>(blue), static_cast<double>(refBlue), 0.1 * refBlue + 5);
  const unsigned all = (1u << lines::kStrokeClassCount) - 1;
  model.ShowClasses(all & ~(1u << static_cast<unsigned>(lines::StrokeClass::Water)));
  size_t blueHidden = 0, inkHidden = 0;
  count(blueHidden, inkHidden);
  EXPECT_EQ(blueHidden, 0u);
  EXPECT_LT(inkHidden, ink);
  model.ShowClasses(1u << static_cast<unsigned>(lines::StrokeClass::Water));
  size_t blueOnly = 0, inkOnly = 0;
  count(blueOnly, inkOnly);
  EXPECT_GE(blueOnly, blue);  // and where black crossed the rivers, blue alone now
  EXPECT_LT(inkOnly, ink / 10);
}

TEST(GlRender, CommandLineBackendGl) {
  PENRELIEF_REQUIRE_GL();
  test::ScratchDir dir;
  std::string scene = dir.Write("s.toml", "extends = \"" + test::SourcePath("scenes/fig13.toml") +
                                              "\"\n[view]\nwidth_px = 320\nheight_px = 200\n");
  test::RunResult r =
      test::RunPenrelief({"render", scene, "-o", dir.File("d.svg"), "--png", dir.File("d.png"),
                          "--stats", dir.File("s.json"), "--backend", "gl"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  std::string stats = ReadFile(dir.File("s.json"));
  EXPECT_NE(stats.find("\"backend\": \"gl\""), std::string::npos) << stats;
  EXPECT_NE(stats.find("\"gl_renderer\""), std::string::npos);
  EXPECT_NE(stats.find("\"mask_gpu_s\""), std::string::npos);
  test::RunResult bad =
      test::RunPenrelief({"render", scene, "-o", dir.File("e.svg"), "--backend", "vulkan"});
  EXPECT_EQ(bad.exitCode, 2);
  EXPECT_NE(bad.err.find("--backend"), std::string::npos) << bad.err;
  EXPECT_FALSE(test::FileExists(dir.File("e.svg")));
}

}  // namespace
}  // namespace penrelief

namespace penrelief {
namespace {

TEST(SceneToml, RoundTripsEveryViewAndStyleNumberExactly) {
  test::ScratchDir dir;
  scene::Scene s = scene::LoadScene(test::SourcePath("scenes/plot_a4.toml"));
  s.view.eastingM = 330249.12345678901;
  s.view.azimuthDeg = 1.0 / 3.0;
  s.view.altitudeDeg = -2.0000000000000004;
  s.style.lightAzimuthDeg = 123.456789;
  s.style.minSlope = 1e-4;
  s.tessellation.facetsPerPixel = 0.1 + 0.2;
  std::string path = dir.Write("saved.toml", scene::SceneToToml(s, s.path));
  scene::Scene r = scene::LoadScene(path);
  EXPECT_EQ(r.view.eastingM, s.view.eastingM);
  EXPECT_EQ(r.view.northingM, s.view.northingM);
  EXPECT_EQ(r.view.elevationM, s.view.elevationM);
  EXPECT_EQ(r.view.azimuthDeg, s.view.azimuthDeg);
  EXPECT_EQ(r.view.altitudeDeg, s.view.altitudeDeg);
  EXPECT_EQ(r.view.fovDeg, s.view.fovDeg);
  EXPECT_EQ(r.view.widthPx, s.view.widthPx);
  EXPECT_EQ(r.view.pageWidthMm, s.view.pageWidthMm);
  EXPECT_EQ(r.view.pageHeightMm, s.view.pageHeightMm);
  EXPECT_EQ(r.view.verticalExaggeration, s.view.verticalExaggeration);
  EXPECT_EQ(r.tessellation.facetsPerPixel, s.tessellation.facetsPerPixel);
  EXPECT_EQ(r.style.lightAzimuthDeg, s.style.lightAzimuthDeg);
  EXPECT_EQ(r.style.maxWidthPt, s.style.maxWidthPt);
  EXPECT_EQ(r.style.minWidthPt, s.style.minWidthPt);
  EXPECT_EQ(r.style.minSlope, s.style.minSlope);
  EXPECT_EQ(r.dem.path, s.dem.path);
  EXPECT_EQ(r.grid.spacingM, s.grid.spacingM);
}

}  // namespace
}  // namespace penrelief
