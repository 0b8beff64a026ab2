#include "render/lines/hachure_stage.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "core/timer.h"
#include "render/lines/drawing.h"
#include "render/mesh/raster.h"
#include "render/terrain/terrain.h"

namespace penrelief::lines {

double PenFacetsPerPixel(double mmPerPx, double penWidthMm) {
  double r = mmPerPx / penWidthMm;
  return std::clamp(r * r, 0.05, 16.0);
}

StrokeDrawing DrawHachureStrokes(const terrain::BSplineSurface& surface,
                                 const mesh::SurfaceMesh& mesh, const terrain::Camera& camera,
                                 const StyleParams& style, const HachureParams& params,
                                 const MaskParams& maskParams, const SurfaceExists& exists) {
  StrokeDrawing d;
  d.candidates.pageWidthMm = d.visible.pageWidthMm = camera.pageWidthMm();
  d.candidates.pageHeightMm = d.visible.pageHeightMm = camera.pageHeightMm();
  if (mesh.Empty()) return d;

  Timer timer;
  mesh::DepthRaster raster = mesh::RasterizeDepth(mesh, camera, maskParams.supersample);
  VisibilityMask mask(raster, camera, maskParams.depthTolerance);
  d.times.mask = timer.Lap();

  if (params.silhouettes == SilhouetteMode::Contour) {
    ContourParams cp;
    cp.cellPx = params.contourCellPen * params.penWidthMm / camera.mmPerPx();
    ExtractContourGenerator(surface, camera, style, cp, exists, d.candidates, &d.contour);
    ExtractDataOutline(mesh, style, d.candidates);
  } else {
    BigVector<glm::vec3> normals = FacetNormals(mesh);
    // Facing as the camera sees it (parallel rays in an orthographic view).
    BigVector<uint8_t> facing(mesh.FacetCount());
    for (size_t f = 0; f < facing.size(); ++f) {
      const auto& t = mesh.triangles[f];
      glm::dvec3 c = (mesh.positions[t[0]] + mesh.positions[t[1]] + mesh.positions[t[2]]) / 3.0;
      facing[f] = glm::dot(glm::dvec3(normals[f]), camera.ToEye(c)) > 0.0 ? 1 : 0;
    }
    ExtractSilhouettes(mesh, facing, style, d.candidates);
  }
  d.times.silhouettes = timer.Lap();
  // The valley lines are the rivers' where rivers are drawn.
  SkeletonParams sk = params.skeleton;
  sk.valleys = !params.rivers.enabled;
  if (sk.enabled && (sk.valleys || sk.ridges)) {
    // Skeletal lines from the pen's width to MW, graded by upstream area.
    const double pen = params.skeletonPenMm > 0 ? params.skeletonPenMm : params.penWidthMm;
    sk.minWidthPt = pen / terrain::kMmPerPt;
    sk.maxWidthPt = std::max(sk.minWidthPt, style.maxWidthPt);
    ExtractSkeleton(surface, sk, exists, d.candidates, &d.skeleton);
  }
  if (params.rivers.enabled) {
    RiverParams rivers = params.rivers;
    const double pen = params.riverPenMm > 0 ? params.riverPenMm : params.penWidthMm;
    rivers.minWidthPt = pen / terrain::kMmPerPt;
    ExtractRivers(surface, params.skeleton, rivers, exists, d.candidates, &d.skeleton);
  }
  d.times.skeleton = timer.Lap();
  d.visible = ClipToVisible(d.candidates, mask, camera, &d.clip);
  if (params.silhouettes == SilhouetteMode::Contour)
    d.visible = DropShortPieces(d.visible, StrokeClass::Silhouette, params.minLengthMm);
  d.times.visibility = timer.Lap();

  // The fall lines are traced visible, straight into the visible set (the
  // candidates keep the silhouettes only), leaving out of their tone the ink
  // the other strokes already lay (silhouettes, skeleton, rivers; any pen).
  const PageCoverage others =
      CoverageOf(d.visible, ~(1u << static_cast<unsigned>(StrokeClass::FormLine)));
  TraceHachures(surface, camera, raster, mask, style, params, d.visible, &d.hachures, &others);
  d.times.formLines = timer.Lap();
  d.formLines.drawnEdges = d.hachures.lines;
  return d;
}

SurfaceExists ExistsIn(const terrain::TerrainModel& model, glm::dvec2 originXY) {
  if (model.outsideNodes == 0) return {};
  return [&model, originXY](const glm::dvec3& p) {
    const terrain::ControlGrid& g = model.grid;
    const glm::ivec2 n = g.NearestNode(glm::dvec2(p) + originXY);
    return model.outside[static_cast<size_t>(n.y) * g.nx + n.x] == 0;
  };
}

Image TargetTone(const terrain::BSplineSurface& surface, const mesh::SurfaceMesh& mesh,
                 const terrain::Camera& camera, const StyleParams& style,
                 const HachureParams& params, const MaskParams& mask) {
  mesh::DepthRaster raster = mesh::RasterizeDepth(mesh, camera, mask.supersample);
  return ToneImage(surface, camera, raster, style, params);
}

}  // namespace penrelief::lines
