// Width-graded strokes on the GPU: each segment a screen-space quad, its ink
// the capsule coverage RasterizeInk computes (round caps and joins,
// anti-aliased, combined by maximum), kept where the segment's centre line
// passes ClipToVisible's test against the mask (the 3 x 3 neighbourhood and
// the relative depth slack). RasterizeInk of ClipToVisible's strokes is its
// CPU reference.
#pragma once

#include <atomic>
#include <future>
#include <memory>
#include <optional>
#include <vector>

#include <epoxy/gl.h>
#include <glm/glm.hpp>

#include "core/png_io.h"
#include "gl/framebuffer.h"
#include "gl/program.h"
#include "render/lines/strokes.h"
#include "render/terrain/camera.h"

namespace penrelief::render_gl {

// Where the strokes land: page millimetres to output pixels.
struct InkView {
  int width = 0, height = 0;  // output pixels
  double pxPerMm = 1.0;
  glm::dvec2 offsetPx{0.0};  // output pixel of the page's top left corner
};

// One segment as the GPU draws it (strokes.vert reads them from a buffer
// texture, four RGBA32F texels each; six vertices or one point each).
struct GlSegment {
  glm::vec4 ends;              // output pixels
  glm::vec4 image;             // image pixels of the camera
  glm::vec4 depth;             // 1/depth at each end, radius in output pixels (kFixedWidth), 0
  glm::vec4 normalKind{0.0f};  // unit normal of a form line's parent facet, and the kind
};
// Segments spanning at most this many output pixels along x and y may be point sprites.
constexpr float kPointSpanPx = 32.0f;

// Segment kinds: the width is the segment's own, a form line's from equations
// 2-4 over its normal under the drawn style, or the style's silhouette width.
constexpr float kFixedWidth = 0.0f, kFormLineWidth = 1.0f, kSilhouetteWidth = 2.0f;

// The style the shader grades kFormLineWidth and kSilhouetteWidth segments with.
struct GlStyle {
  lines::StyleParams style;
  double minWidthPt = 0.0;  // no segment drawn narrower (a pen's width), after grading
};

// Segments of the strokes with both ends in front of the near plane, for a
// camera and an output view (pure CPU).
std::vector<GlSegment> GlSegmentsOf(const lines::StrokeSet& strokes, const terrain::Camera& camera,
                                    const InkView& view);

struct GlStrokeStats {
  size_t segments = 0;
  double gpuSeconds = 0.0;  // the draw, from a timer query
};

// Every drainage edge (kFormLineWidth) and silhouette (kSilhouetteWidth) of a
// mesh, for restyling on the GPU without rebuilding anything (pure CPU).
std::vector<GlSegment> GlRestyleSegmentsOf(const lines::DrainageEdges& edges,
                                           const lines::StrokeSet& silhouettes,
                                           const terrain::Camera& camera, const InkView& view);

// What ListCandidates lists for: the output's size, the widest radius (output
// pixels) and Draw's mask test (the 3 x 3 farthest mask read back, top row
// first; empty for no test).
struct CandidateListParams {
  int width = 0, height = 0;
  float radiusPx = 0.0f;
  int supersample = 1;
  double depthTolerance = 0.0, nearM = 1.0;
  std::vector<float> farthest;
  int maskWidth = 0, maskHeight = 0;
};

// Needs a current OpenGL 4.5 context for its whole life.
class GlStrokes {
 public:
  GlStrokes();
  ~GlStrokes();
  GlStrokes(const GlStrokes&) = delete;
  GlStrokes& operator=(const GlStrokes&) = delete;

  // The segments, for drawing into `view`: those spanning at most
  // kPointSpanPx with their middle inside it are kept first, to be drawn as
  // point sprites while the style's widest stroke fits the driver's largest
  // point; the rest (and everything, when it does not fit) as quads.
  void Upload(std::vector<GlSegment> segments, const InkView& view);
  // Takes the mask strokes are tested against (its depth, near / depth, at
  // `supersample`): reduces it to each sample's 3 x 3 farthest, on the GPU.
  // Call again whenever the mask is redrawn.
  void SetMask(const gl::Framebuffer& mask);
  // Draws the uploaded segments' ink coverage (red channel, maximum blend)
  // into the bound framebuffer of the view's size, cleared first when `clear`;
  // with `depthTest`, only where the last SetMask's mask shows them.
  void Draw(const InkView& view, bool depthTest, int supersample, double depthTolerance,
            double nearM, bool clear, GlStrokeStats* stats = nullptr,
            const GlStyle& style = {}) const;

  // A restyle as one full-screen pass (candidates.frag): per output pixel,
  // the kCandidates segments nearest it whose ink could cover it at `style`'s
  // widest stroke and whose nearest centre point passes Draw's mask test,
  // listed on the CPU (kept segments, the mask read back once; rows split
  // over threads), each kept as its distance and index; every draw grades
  // the segments once (radii.comp) and the pass reads their radii. Returns
  // false (nothing built) when there are kMaxListedSegments or more segments.
  bool BuildCandidates(const InkView& view, bool depthTest, int supersample, double depthTolerance,
                       double nearM, const GlStyle& style, GlStrokeStats* stats = nullptr);
  // Starts BuildCandidates' listing in the background (every core; the mask
  // read back now), for a later BuildCandidates of the same view, mask test
  // and no wider style to take instead of listing; Upload, SetMask or a list
  // for another view or style cancels it. False as BuildCandidates.
  bool StartCandidates(const InkView& view, bool depthTest, int supersample, double depthTolerance,
                       double nearM, const GlStyle& style);
  // The lists were built for this view, and `style` draws nothing wider.
  bool CandidatesFit(const InkView& view, const GlStyle& style) const;
  // Draw's ink from the lists (clear and depth test as they were built) into
  // the bound framebuffer of the view's size: coverage in red, or with
  // `inkOnPaper` the page as the preview shows it (grey 255 - coverage, the
  // pixels page.frag gives from the coverage). Needs CandidatesFit.
  void DrawCandidates(const InkView& view, const GlStyle& style, GlStrokeStats* stats = nullptr,
                      bool inkOnPaper = false) const;
  // Candidates kept per pixel (candidates.frag reads two texels of four).
  static constexpr unsigned kCandidates = 8;
  // A key holds a segment index in 24 bits.
  static constexpr size_t kMaxListedSegments = 0xFFFFFF;

 private:
  // Each segment's radius under the style into radii_ (radii.comp), bound for the draws.
  void Grade(const InkView& view, const GlStyle& style) const;
  double WidestPt(const GlStyle& style) const;
  CandidateListParams ListParams(const InkView& view, bool depthTest, int supersample,
                                 double depthTolerance, double nearM, const GlStyle& style) const;
  void CancelCandidates();
  void DrawSegments(const InkView& view, double widestPt) const;
  gl::Program program_, farthestProgram_, candidatesProgram_, radiiProgram_;
  std::unique_ptr<gl::Framebuffer> farthest_, farthestRows_;  // the 3 x 3 farthest; its first pass
  GLuint vao_ = 0, vbo_ = 0;
  GLuint radii_ = 0;                               // a float per segment (Grade)
  GLuint segmentsTexture_ = 0, radiiTexture_ = 0;  // vbo_ and radii_ as buffer textures
  size_t count_ = 0, capacity_ = 0;
  size_t pointCount_ = 0;         // segments [0, pointCount_) may be drawn as points
  glm::ivec2 uploadSize_{0};      // the view they were sorted for
  float maxFixedWidthPt_ = 0.0f;  // the widest kFixedWidth segment
  float maxPointSize_ = 1.0f;     // GL_POINT_SIZE_RANGE's upper end
  // As uploaded, for BuildCandidates (shared with a background listing).
  std::shared_ptr<const std::vector<GlSegment>> segments_;
  struct Pending {
    std::future<std::vector<uint32_t>> lists;
    std::shared_ptr<std::atomic<bool>> cancel;
    glm::ivec2 size;
    float radiusPx;
  };
  std::optional<Pending> pending_;  // StartCandidates' listing
  GLuint candidates_ = 0;           // per pixel kCandidates keys (BuildCandidates), or none
  GLuint candidatesTexture_ = 0;    // the same as an RGBA32UI buffer texture
  size_t candidatesBytes_ = 0;
  glm::ivec2 candidatesSize_{0};   // the view they were built for; 0 when stale
  float candidatesRadius_ = 0.0f;  // output pixels
};

// An empty slot of a candidate list.
constexpr uint32_t kEmptyCandidate = 0xFFFFFFFFu;

// Per output pixel (GL rows, bottom first), the GlStrokes::kCandidates keys
// of the segments nearest it whose ink could reach it at p.radiusPx and whose
// nearest centre-line point passes the mask test, nearest first: the distance
// over the reach in the top 8 bits, the segment's index below (pure CPU; on
// `threads` threads, by bands of rows; stops early, unfinished, once `cancel`).
std::vector<uint32_t> ListCandidates(const std::vector<GlSegment>& segments,
                                     const CandidateListParams& p, int threads,
                                     const std::atomic<bool>* cancel = nullptr);

// The page as grey ink from a coverage framebuffer (red channel): 255 (1 - c).
Image InkImageFromCoverage(const gl::Framebuffer& fb);

}  // namespace penrelief::render_gl
