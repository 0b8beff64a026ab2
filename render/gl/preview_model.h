// What the preview window shows, kept between frames: the terrain and its
// mesh for the current view, every drainage edge with its parent facet's
// normal, the silhouettes, and on the GPU the control net, the mask and the
// stroke quads. Moving the camera re-tessellates the kept surface coarsely;
// Refresh rebuilds the view exactly as `render` does (BuildMeshJob, over the
// DEM kept open); a new style only changes the shader's uniforms. Needs a
// current GL context.
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "gl/framebuffer.h"
#include "render/gl/mesh_depth.h"
#include "render/gl/strokes_gl.h"
#include "render/gl/surface_mask.h"
#include "render/lines/stroke_io.h"
#include "render/scene/pipeline.h"

namespace penrelief::render_gl {

// Facets per image pixel while the camera moves (the density Tessellate is
// asked for adapts from frame to frame to give it).
constexpr double kCoarseFacetsPerPixel = 0.25;
// The screen-space error coarse frames allow (Tessellate's maxErrorPx), pixels.
constexpr double kCoarseMaxErrorPx = 2.0;
// Hachure pages are inked at least this finely (and at 2 pixels a pen width)
// and averaged over each output pixel: the simulator's paper is 10 px/mm.
constexpr double kInkPxPerMm = 10.0;
// The page zooms in until the pen is this many output pixels wide.
constexpr double kZoomPenPx = 16.0;

// Seconds of the last MoveCoarse or Refresh (wall clock, the GPU finished).
struct PreviewBuildTimes {
  double mesh = 0.0;      // the terrain and mesh (Refresh: BuildMeshJob; coarse: Tessellate)
  double segments = 0.0;  // normals, adjacency, silhouettes, drainage edges, GlSegments
  double upload = 0.0;    // the segments to the GPU
  double plan = 0.0;      // PlanTessellation for the GPU's levels (0 when coarse)
  double mask = 0.0;      // the GPU's mask (coarse: the mesh's triangles) and its 3 x 3 farthest
                          // (coarse on the CPU: DrawStrokes, its mask and clip included)
  double lists = 0.0;  // the last DrawPage's wait for candidate lists (GlStrokes::BuildCandidates)
  // style.method = "hachures": DrawHachureStrokes on the CPU (also on restyle).
  double hachures = 0.0;
};

class PreviewModel {
 public:
  // Builds the scene's view at full quality, its page fitted to an output of
  // outputW x outputH pixels (0: PreviewSizeFor's, the PNG's size). Throws
  // what BuildMeshJob throws.
  explicit PreviewModel(const scene::Scene& scene, int outputW = 0, int outputH = 0);
  ~PreviewModel();

  // The scene shown; its view is plain ViewParams (a lon/lat, look-at or
  // height-above-ground placement resolved once, against the DEM), so moving
  // and saving it never goes back to the placement.
  const scene::Scene& scene() const { return scene_; }
  const terrain::Camera& camera() const { return camera_; }
  bool coarse() const { return coarse_; }
  // The density the next coarse frame asks Tessellate for.
  double coarseDensity() const { return coarseDensity_; }
  size_t facets() const { return mesh_.FacetCount(); }
  size_t segments() const { return segments_; }
  const PreviewBuildTimes& buildTimes() const { return times_; }
  // The page as drawn: RGBA whose red channel is ink coverage (the output's size).
  const gl::Framebuffer& page() const { return *page_; }
  // The kept surface, in the camera's local frame (for picking an orbit pivot).
  const terrain::BSplineSurface& surface() const { return *job_.terrain.surface; }

  // Moves the camera (ViewParams of the scene's frame) and re-tessellates the
  // kept surface at about kCoarseFacetsPerPixel and kCoarseMaxErrorPx, its
  // mask the coarse mesh's own triangles (GlMeshDepth) at one sample per
  // pixel; the scene's view becomes `view`.
  void MoveCoarse(const terrain::ViewParams& view);
  // Rebuilds everything for `scene` as render does, over the DEM the model
  // opened (`scene.dem` must be the one it was built with); on a data Error
  // the model keeps its previous state and the error propagates.
  void Refresh(const scene::Scene& scene);
  // A new style: grades the kept drainage edges anew on the GPU; with
  // hachures at full quality, runs the CPU's hachure stage again.
  void Restyle(const lines::StyleParams& style);
  // A hachure restyle places the lines without the fit to the tone (a
  // slider frame); FitHachures fits them, on the first frame without input.
  bool FitDue() const { return fitDue_; }
  void FitHachures();
  // style.method = "hachures": full-quality pages show DrawHachureStrokes'
  // visible strokes (what render draws); coarse pages the silhouettes only.
  bool hachures() const { return hachures_; }
  // Whether restyles of a full-quality drainage page use GlStrokes' candidate
  // lists (the default) or draw every stroke again (for the bench's comparison).
  void UseCandidateLists(bool on) {
    candidateLists_ = on;
    pageCurrent_ = false;
  }
  // Coarse frames of a drainage scene drawn on the CPU (DrawStrokes with a
  // one-sample mask, RasterizeInk, the page uploaded) instead of the GL mask
  // and stroke draw: on a software rasterizer (llvmpipe) it is the faster path.
  void SetCoarseOnCpu(bool on) { coarseOnCpu_ = on; }
  bool coarseOnCpu() const { return coarseOnCpu_; }
  // The page drawn into an output of width x height pixels (a window's page
  // area), fitted and centred.
  void SetOutputSize(int width, int height);
  // Zooms the page about a page point (mm) shown at the output's centre: 1
  // fits the page, at most MaxPageZoom (the pen kZoomPenPx pixels wide).
  void SetPageZoom(double zoom, glm::dvec2 centreMm);
  double pageZoom() const { return pageZoom_; }
  glm::dvec2 pageCentreMm() const { return pageCentreMm_; }
  double MaxPageZoom() const;
  // Output pixels per page millimetre, and the output pixel of the page's origin.
  const InkView& view() const { return view_; }
  // Strokes are drawn no narrower than this (a plotter's pen), points.
  void SetPenWidthPt(double pt) {
    penWidthPt_ = pt;
    pageCurrent_ = false;
  }
  // The drawing's pens (render --machine with [pens]): full-quality pages
  // show each pen's layers in its colour, drawn on the CPU (RasterizePens).
  void SetPens(std::vector<lines::SvgPen> pens) {
    pens_ = std::move(pens);
    pageCurrent_ = false;
  }
  // The stroke classes full-quality pages show (bit c for class c); a page
  // that hides one is drawn on the CPU.
  void ShowClasses(unsigned classes) {
    shown_ = classes;
    pageCurrent_ = false;
  }
  unsigned shownClasses() const { return shown_; }
  const std::vector<lines::SvgPen>& pens() const { return pens_; }
  // The stroke classes the page has (bit c for class c): a hachure page's
  // own, a drainage page's form lines and silhouettes.
  unsigned PresentClasses() const;
  // Whether page() holds colour: 1 - rgb is the page (else 1 - red, grey ink).
  bool colourPage() const { return colourPage_; }
  // A hachure page is inked at this many samples a pixel side (kInkPxPerMm
  // and two pixels a pen width at least) and averaged.
  int InkSupersample() const;

  // Draws the page into page() unless it already shows the current state;
  // returns the GPU's seconds (0 when nothing was drawn). The first call
  // that draws nothing after a full-quality drainage page starts its
  // candidate lists in the background (GlStrokes::StartCandidates).
  double DrawPage();
  // A restyle drawn by candidate lists straight into the bound framebuffer,
  // of width x height pixels, the page's size (a window's, with no page
  // texture and blit between), as black ink on white paper: the pixels a
  // blit of the page through page.frag would show. Returns the GPU's seconds,
  // or nullopt (nothing drawn) when the page is current or is not drawn by
  // the lists or not of that size; page() then no longer shows the current
  // state, and the next DrawPage draws it.
  std::optional<double> DrawRestyleOnto(int width, int height);
  // The visible strokes of the current state, clipped on the CPU against the
  // GPU's mask read back once (what `render --backend gl` writes as SVG);
  // with hachures at full quality, the hachure stage's (what `render` writes).
  lines::StrokeSet VisibleStrokes() const;

 private:
  void Build(const mesh::TessellationParams& params);
  void DrawStrokesOnCpu();  // cpuVisible_ by the CPU mask (coarse frames: one sample a pixel)
  // The shown layers of `visible` inked into page() at `supersample` x its
  // pixels, area-averaged; with pens, each in its pen's colour.
  void DrawPageOnCpu(const lines::StrokeSet& visible, int supersample);
  void UpdateView();         // view_ from the output size, the fit and the zoom
  bool LayersOnCpu() const;  // a drainage page with pens or a hidden layer: drawn on the CPU
  void KeepResolvedView();
  // Whether the page is drawn by candidate lists for `style` (listed now when due).
  bool ListsReady(const GlStyle& style);
  std::vector<GlSegment> HachureSegments(bool fitTone);
  // The hachure stage run again and its strokes uploaded; the fit then due unless `fitTone`.
  void PlaceHachures(bool fitTone);

  scene::Scene scene_;
  std::unique_ptr<terrain::Dem> dem_;  // opened once, read again by each Refresh
  scene::MeshJob job_;
  terrain::Camera camera_;
  mesh::SurfaceMesh mesh_;
  BigVector<glm::vec3> normals_;
  mesh::VertexAdjacency adjacency_;
  bool coarse_ = false;
  bool hachures_ = false;
  bool restyled_ = false;  // since the last Build
  bool fitDue_ = false;    // the hachures on the page are not fitted to the tone yet
  bool candidateLists_ = true;
  int maskSupersample_ = 1;                       // of mask_ as drawn
  double coarseDensity_ = kCoarseFacetsPerPixel;  // Tessellate's facetsPerPixel for coarse frames
  lines::StrokeSet hachureVisible_;  // the hachure stage's visible strokes (full quality)
  bool pageCurrent_ = false;
  bool listsDue_ = false;  // the next idle DrawPage starts the candidate lists
  bool coarseOnCpu_ = false;
  bool cpuPage_ = false;  // the page is the CPU's (cpuVisible_): coarse frames, orthographic views
  lines::StrokeSet cpuVisible_;  // its visible strokes
  double penWidthPt_ = 0.0;
  std::vector<lines::SvgPen> pens_;
  unsigned shown_ = ~0u;
  bool colourPage_ = false;
  int outputW_ = 0, outputH_ = 0;
  double pageZoom_ = 1.0, fitPxPerMm_ = 1.0;
  glm::dvec2 pageCentreMm_{0.0};
  mesh::TessellationParams coarseParams_;  // of the last coarse frame
  size_t segments_ = 0;
  PreviewBuildTimes times_;
  InkView view_;
  std::unique_ptr<GlSurface> surface_;
  std::unique_ptr<GlMeshDepth> meshDepth_;
  std::unique_ptr<gl::Framebuffer> mask_, page_;
  std::unique_ptr<GlStrokes> strokes_;
};

}  // namespace penrelief::render_gl
