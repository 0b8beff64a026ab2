#include "render/gl/preview_model.h"

#include <algorithm>

#include "core/timer.h"
#include "render/lines/hachure_stage.h"
#include "render/lines/stroke_io.h"

namespace penrelief::render_gl {

PreviewModel::PreviewModel(const scene::Scene& scene, int outputW, int outputH)
    : scene_(scene),
      dem_(std::make_unique<terrain::Dem>(terrain::Dem::Open(scene.dem))),
      job_(scene::BuildMeshJob(scene, *dem_)),
      camera_(job_.camera),
      outputW_(outputW),
      outputH_(outputH) {
  KeepResolvedView();
  mesh_ = std::move(job_.mesh);
  strokes_ = std::make_unique<GlStrokes>();
  Build(scene_.tessellation);
}

PreviewModel::~PreviewModel() = default;

void PreviewModel::MoveCoarse(const terrain::ViewParams& view) {
  Timer timer;
  scene_.view = view;
  camera_ = terrain::Camera(view, job_.camera.originXY());
  coarse_ = true;
  mesh::TessellationParams coarse = scene_.tessellation;
  coarse.facetsPerPixel = std::min(coarse.facetsPerPixel, coarseDensity_);
  coarse.maxErrorPx = std::max(coarse.maxErrorPx, kCoarseMaxErrorPx);
  mesh_ = job_.terrain.surface ? mesh::Tessellate(*job_.terrain.surface, camera_, coarse)
                               : mesh::SurfaceMesh();
  // Tessellate's density counts every projected facet, hidden and off-image
  // ones too: the next frame asks for what gives kCoarseFacetsPerPixel of the image.
  const double perPixel = static_cast<double>(mesh_.FacetCount()) /
                          (static_cast<double>(camera_.width()) * camera_.height());
  if (perPixel > 0.0)
    coarseDensity_ = std::clamp(coarse.facetsPerPixel * kCoarseFacetsPerPixel / perPixel,
                                0.25 * kCoarseFacetsPerPixel, kCoarseFacetsPerPixel);
  const double mesh = timer.Lap();
  if ((coarseOnCpu_ || camera_.orthographic()) && !hachures_ && job_.terrain.surface) {
    times_ = {};
    times_.mesh = mesh;
    cpuPage_ = true;
    pageCurrent_ = false;
    DrawStrokesOnCpu();
    return;
  }
  coarseParams_ = coarse;
  Build(coarse);
  times_.mesh = mesh;
}

void PreviewModel::DrawStrokesOnCpu() {
  Timer timer;
  lines::MaskParams mask = scene_.mask;
  if (coarse_) mask.supersample = 1;  // as the GL coarse frames' mask
  cpuVisible_ = lines::DrawStrokes(mesh_, camera_, scene_.style, mask).visible;
  times_.mask = timer.Lap();
  segments_ = 0;
  for (const lines::StrokeSet::Stroke& st : cpuVisible_.strokes)
    segments_ += st.count > 0 ? st.count - 1 : 0;
}

void PreviewModel::DrawPageOnCpu(const lines::StrokeSet& visible, int supersample) {
  // The page fitted to the output as UpdateView fits it, the shown layers
  // only, strokes no narrower than the pen, inked at `supersample` x the
  // output and averaged over each output pixel (the paper's ink area by area:
  // lines finer than a pixel give a gray, not moire); with pens, each layer in
  // its pen's colour.
  lines::StrokeSet onPage;
  onPage.pageWidthMm = visible.pageWidthMm;
  onPage.pageHeightMm = visible.pageHeightMm;
  const glm::dvec2 offsetMm = view_.offsetPx / view_.pxPerMm;
  for (const lines::StrokeSet::Stroke& st : visible.strokes) {
    if (!(shown_ & (1u << static_cast<unsigned>(st.cls))) || !visible.HasPage()) continue;
    std::vector<glm::dvec3> world(st.count);
    std::vector<float> widths(visible.widthPt.begin() + st.first,
                              visible.widthPt.begin() + st.first + st.count);
    std::vector<glm::dvec2> page(visible.page.begin() + st.first,
                                 visible.page.begin() + st.first + st.count);
    for (glm::dvec2& q : page) q += offsetMm;
    for (float& w : widths) w = std::max(w, static_cast<float>(penWidthPt_));
    onPage.Add(st.cls, world, widths, page);
  }
  const int k = std::max(1, supersample);
  const int iw = view_.width * k, ih = view_.height * k;
  const double pxPerMm = view_.pxPerMm * k;
  colourPage_ = !pens_.empty();
  // What the ink absorbs per channel (0 paper), rows of the output averaged
  // over k x k samples, GL rows bottom first: one channel (red) for black ink.
  const Image ink = colourPage_ ? lines::RasterizePens(onPage, pens_, iw, ih, pxPerMm)
                                : lines::RasterizeInk(onPage, iw, ih, pxPerMm);
  const size_t channels = colourPage_ ? 3 : 1, out = colourPage_ ? 4 : 1;
  const size_t w = static_cast<size_t>(view_.width), h = static_cast<size_t>(view_.height);
  std::vector<uint8_t> texels(w * h * out, 255);
  for (size_t y = 0; y < h; ++y)
    for (size_t x = 0; x < w; ++x)
      for (size_t c = 0; c < channels; ++c) {
        unsigned sum = 0;
        for (size_t dy = 0; dy < static_cast<size_t>(k); ++dy)
          for (size_t dx = 0; dx < static_cast<size_t>(k); ++dx)
            sum += 255u -
                   ink.pixels[((y * k + dy) * static_cast<size_t>(iw) + x * k + dx) * channels + c];
        texels[((h - 1 - y) * w + x) * out + c] = static_cast<uint8_t>((sum + k * k / 2) / (k * k));
      }
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTextureSubImage2D(page_->colorTexture(), 0, 0, 0, view_.width, view_.height,
                      colourPage_ ? GL_RGBA : GL_RED, GL_UNSIGNED_BYTE, texels.data());
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
}

int PreviewModel::InkSupersample() const {
  const double pen = std::max(scene_.hachures.penWidthMm, penWidthPt_ * terrain::kMmPerPt);
  const double pxPerMm = std::max(kInkPxPerMm, 2.0 / pen);
  return std::max(1, static_cast<int>(std::ceil(pxPerMm / view_.pxPerMm - 1e-9)));
}

void PreviewModel::SetOutputSize(int width, int height) {
  if (width == outputW_ && height == outputH_) return;
  outputW_ = width;
  outputH_ = height;
  SetPageZoom(pageZoom_, pageCentreMm_);
  if (!page_ || page_->width() != view_.width || page_->height() != view_.height)
    page_ = std::make_unique<gl::Framebuffer>(view_.width, view_.height,
                                              gl::FramebufferOptions{0, false, true});
}

void PreviewModel::SetPageZoom(double zoom, glm::dvec2 centreMm) {
  pageZoom_ = std::clamp(zoom, 1.0, MaxPageZoom());
  pageCentreMm_ = centreMm;
  UpdateView();
  pageCurrent_ = false;
  // Drainage segments are in output pixels: upload them for the new view.
  if (!(hachures_ && !coarse_) && !cpuPage_) Build(coarse_ ? coarseParams_ : scene_.tessellation);
}

double PreviewModel::MaxPageZoom() const {
  const double pen = std::max(scene_.hachures.penWidthMm, penWidthPt_ * terrain::kMmPerPt);
  return std::max(1.0, kZoomPenPx / (pen * fitPxPerMm_));
}

void PreviewModel::UpdateView() {
  lines::PreviewSize size = lines::PreviewSizeFor(camera_);
  int w = size.width, h = size.height;
  if (outputW_ > 0 && outputH_ > 0) w = outputW_, h = outputH_;
  // The page fitted to the output and centred on it, then zoomed about pageCentreMm_.
  fitPxPerMm_ = std::min(w / camera_.pageWidthMm(), h / camera_.pageHeightMm());
  const glm::dvec2 page(camera_.pageWidthMm(), camera_.pageHeightMm());
  if (pageZoom_ <= 1.0) pageCentreMm_ = 0.5 * page;
  const double k = fitPxPerMm_ * pageZoom_;
  view_ = {w, h, k, 0.5 * glm::dvec2(w, h) - k * pageCentreMm_};
}

unsigned PreviewModel::PresentClasses() const {
  if (!hachures_ || coarse_)
    return (1u << static_cast<unsigned>(lines::StrokeClass::Silhouette)) |
           (hachures_ ? 0u : 1u << static_cast<unsigned>(lines::StrokeClass::FormLine));
  unsigned present = 0;
  for (const lines::StrokeSet::Stroke& st : hachureVisible_.strokes)
    present |= 1u << static_cast<unsigned>(st.cls);
  return present;
}

bool PreviewModel::LayersOnCpu() const {
  const unsigned all = (1u << lines::kStrokeClassCount) - 1;
  return !coarse_ && !cpuPage_ && (!pens_.empty() || (shown_ & all) != all);
}

void PreviewModel::Refresh(const scene::Scene& scene) {
  Timer timer;
  scene::MeshJob job = scene::BuildMeshJob(scene, *dem_);
  scene_ = scene;
  job_ = std::move(job);
  camera_ = job_.camera;
  KeepResolvedView();
  mesh_ = std::move(job_.mesh);
  coarse_ = false;
  surface_.reset();
  const double mesh = timer.Lap();
  Build(scene_.tessellation);
  times_.mesh = mesh;
}

void PreviewModel::KeepResolvedView() {
  scene_.view = job_.camera.params();
  scene_.placement = {};
  hachures_ =
      scene_.hachures.method == lines::DrawMethod::Hachures && job_.terrain.surface.has_value();
  // Hachures without tessellation.facets_per_pixel follow the pen (BuildMeshJob):
  // that density, resolved once, is what the slider then moves and S saves.
  if (scene_.hachures.method == lines::DrawMethod::Hachures && !scene_.facetsPerPixelGiven) {
    scene_.tessellation.facetsPerPixel =
        lines::PenFacetsPerPixel(job_.camera.mmPerPx(), scene_.hachures.penWidthMm);
    scene_.facetsPerPixelGiven = true;
  }
}

void PreviewModel::Restyle(const lines::StyleParams& style) {
  scene_.style = style;
  pageCurrent_ = false;
  restyled_ = true;
  if (cpuPage_) DrawStrokesOnCpu();
  if (!hachures_ || coarse_) return;
  PlaceHachures(false);
}

void PreviewModel::FitHachures() {
  if (!hachures_ || coarse_) {
    fitDue_ = false;
    return;
  }
  PlaceHachures(true);
  pageCurrent_ = false;
}

void PreviewModel::PlaceHachures(bool fitTone) {
  Timer timer;
  std::vector<GlSegment> segments = HachureSegments(fitTone);
  segments_ = segments.size();
  strokes_->Upload(std::move(segments), view_);
  fitDue_ = !fitTone;
  times_.hachures = timer.Lap();
}

std::vector<GlSegment> PreviewModel::HachureSegments(bool fitTone) {
  lines::HachureParams params = scene_.hachures;
  params.fitTone = fitTone;
  hachureVisible_ = lines::DrawHachureStrokes(*job_.terrain.surface, mesh_, camera_, scene_.style,
                                              params, scene_.mask)
                        .visible;
  return GlSegmentsOf(hachureVisible_, camera_, view_);
}

void PreviewModel::Build(const mesh::TessellationParams& params) {
  Timer timer;
  times_ = {};
  cpuPage_ = false;
  pageCurrent_ = false;
  restyled_ = false;
  // Coarse frames' mask at one sample per pixel: a quarter of the fragments
  // at the default 2 x 2, for a neighbourhood test twice as wide.
  const int ss = maskSupersample_ = coarse_ ? 1 : scene_.mask.supersample;
  if (!mask_ || mask_->width() != camera_.width() * ss || mask_->height() != camera_.height() * ss)
    mask_ = std::make_unique<gl::Framebuffer>(camera_.width() * ss, camera_.height() * ss,
                                              gl::FramebufferOptions{0, true, false});
  UpdateView();
  if (!page_ || page_->width() != view_.width || page_->height() != view_.height)
    page_ = std::make_unique<gl::Framebuffer>(view_.width, view_.height,
                                              gl::FramebufferOptions{0, false, true});
  normals_ = lines::FacetNormals(mesh_);
  adjacency_ = mesh::BuildVertexAdjacency(mesh_);
  std::vector<GlSegment> segments;
  if (hachures_ && !coarse_) {
    segments = HachureSegments(true);
    fitDue_ = false;
    times_.hachures = timer.Lap();
  } else if (!mesh_.Empty()) {
    lines::StrokeSet silhouettes;
    lines::ExtractSilhouettes(mesh_, lines::FacetFacing(mesh_, normals_, camera_.eye()),
                              scene_.style, silhouettes);
    segments = GlRestyleSegmentsOf(
        hachures_ ? lines::DrainageEdges{}
                  : lines::ListDrainageEdges(mesh_, adjacency_, normals_, scene_.style.minSlope),
        silhouettes, camera_, view_);
  }
  times_.segments = timer.Lap();
  segments_ = segments.size();
  strokes_->Upload(std::move(segments), view_);
  times_.upload = timer.Lap();
  if (!job_.terrain.surface) {
    mask_->Bind();
    glClearDepth(0.0);
    glClear(GL_DEPTH_BUFFER_BIT);
    strokes_->SetMask(*mask_);
    times_.mask = timer.Lap();
    return;
  }
  if (coarse_) {
    if (!meshDepth_) meshDepth_ = std::make_unique<GlMeshDepth>();
    meshDepth_->Draw(mesh_, camera_, *mask_);
  } else {
    if (!surface_) surface_ = std::make_unique<GlSurface>(*job_.terrain.surface);
    const std::vector<GlPatch> patches = GlPatchesFromPlan(
        mesh::PlanTessellation(*job_.terrain.surface, camera_, params), surface_->maxLevel());
    times_.plan = timer.Lap();
    surface_->DrawDepth(patches, camera_, *mask_);
  }
  strokes_->SetMask(*mask_);
  glFinish();
  times_.mask = timer.Lap();
  // The GL mask projects in perspective from the eye: an orthographic view's
  // drainage page is masked and drawn on the CPU, as render draws it.
  if (camera_.orthographic() && !hachures_) {
    cpuPage_ = true;
    DrawStrokesOnCpu();
  }
}

double PreviewModel::DrawPage() {
  const GlStyle style{lines::LitFor(scene_.style, camera_), penWidthPt_};
  const int ss = maskSupersample_;
  if (pageCurrent_) {
    // An idle frame after a full-quality drainage page: list the candidates
    // in the background, so the first restyle finds them (or waits less).
    if (listsDue_ && !coarse_ && !hachures_ && candidateLists_ &&
        !strokes_->CandidatesFit(view_, style))
      strokes_->StartCandidates(view_, true, ss, scene_.mask.depthTolerance, camera_.nearM(),
                                style);
    listsDue_ = false;
    return 0.0;
  }
  pageCurrent_ = true;
  colourPage_ = false;
  if (cpuPage_) {
    DrawPageOnCpu(cpuVisible_, 1);
    return 0.0;
  }
  if (hachures_ && !coarse_) {
    DrawPageOnCpu(hachureVisible_, InkSupersample());
    return 0.0;
  }
  if (LayersOnCpu()) {
    DrawPageOnCpu(VisibleStrokes(), 1);
    return 0.0;
  }
  listsDue_ = true;
  times_.lists = 0.0;
  page_->Bind();
  glClearColor(0, 0, 0, 1);
  GlStrokeStats stats;
  if (ListsReady(style)) {
    page_->Bind();
    strokes_->DrawCandidates(view_, style, &stats);
    return stats.gpuSeconds;
  }
  // Hachure strokes come clipped by the CPU stage; the rest are tested against the mask.
  strokes_->Draw(view_, !(hachures_ && !coarse_), ss, scene_.mask.depthTolerance, camera_.nearM(),
                 true, &stats, style);
  return stats.gpuSeconds;
}

bool PreviewModel::ListsReady(const GlStyle& style) {
  // Full-quality drainage pages, once restyled, restyle by one full-screen
  // pass over each pixel's candidate list, listed once per view (and again
  // for a wider style); a fresh view is drawn stroke by stroke.
  if (coarse_ || hachures_ || !candidateLists_ ||
      !(restyled_ || strokes_->CandidatesFit(view_, style)))
    return false;
  if (!strokes_->CandidatesFit(view_, style)) {
    Timer timer;
    strokes_->BuildCandidates(view_, true, maskSupersample_, scene_.mask.depthTolerance,
                              camera_.nearM(), style);
    times_.lists = timer.Lap();
  }
  return strokes_->CandidatesFit(view_, style);
}

std::optional<double> PreviewModel::DrawRestyleOnto(int width, int height) {
  if (pageCurrent_ || cpuPage_ || LayersOnCpu() || width != view_.width || height != view_.height)
    return std::nullopt;
  const GlStyle style{lines::LitFor(scene_.style, camera_), penWidthPt_};
  times_.lists = 0.0;
  if (!ListsReady(style)) return std::nullopt;
  GlStrokeStats stats;
  strokes_->DrawCandidates(view_, style, &stats, true);
  return stats.gpuSeconds;  // page() stays stale: the next DrawPage draws it
}

lines::StrokeSet PreviewModel::VisibleStrokes() const {
  lines::StrokeSet candidates;
  candidates.pageWidthMm = camera_.pageWidthMm();
  candidates.pageHeightMm = camera_.pageHeightMm();
  if (mesh_.Empty()) return candidates;
  if (hachures_ && !coarse_) return hachureVisible_;
  if (cpuPage_) return cpuVisible_;
  lines::VisibilityMask mask(ReadDepthRaster(*mask_, camera_, maskSupersample_), camera_,
                             scene_.mask.depthTolerance);
  if (!hachures_)
    lines::ExtractFormLines(mesh_, adjacency_, normals_, lines::LitFor(scene_.style, camera_),
                            candidates);
  lines::ExtractSilhouettes(mesh_, lines::FacetFacing(mesh_, normals_, camera_.eye()), scene_.style,
                            candidates);
  return lines::ClipToVisible(candidates, mask, camera_);
}

}  // namespace penrelief::render_gl
