// The paper's view: a pinhole camera at a viewpoint (easting, northing,
// elevation), looking along an azimuth (degrees clockwise from north) and an
// altitude (degrees above the horizontal), with a horizontal field of view.
// World space is the local frame: metres east, north and up (exaggerated)
// relative to a local origin; screen space is pixels, x right, y down.
#pragma once

#include <array>
#include <optional>

#include <glm/glm.hpp>

#include "render/terrain/geometry.h"

namespace penrelief::terrain {

struct ViewParams {
  double eastingM = 0.0;     // CRS easting of the viewpoint
  double northingM = 0.0;    // CRS northing of the viewpoint
  double elevationM = 0.0;   // viewpoint height in the exaggerated frame, as the paper states it
  double azimuthDeg = 0.0;   // view direction, clockwise from north
  double altitudeDeg = 0.0;  // view direction above the horizontal, [-90, 90]
  double fovDeg = 18.0;      // horizontal field of view, (0, 180)
  double verticalExaggeration = 1.0;
  int widthPx = 1600;
  int heightPx = 1000;
  double pageWidthMm = 0.0;  // 0: one pixel per point (25.4 / 72 mm)
  double pageHeightMm = 0.0;
  double nearM = 1.0;  // near clipping distance along the view axis
  // view.projection = "orthographic": parallel rays along the view direction,
  // page millimetres = ground metres * 1000 / mapScale (fovDeg unused).
  bool orthographic = false;
  double mapScale = 25000.0;  // view.scale, the scale's denominator
};

// page = [a b; d e] (E, N) + (c, f): millimetres on the page from CRS metres.
struct PageFromCrs {
  double a = 0, b = 0, c = 0, d = 0, e = 0, f = 0;
  glm::dvec2 Apply(glm::dvec2 en) const {
    return {a * en.x + b * en.y + c, d * en.x + e * en.y + f};
  }
};

// A projected point: pixel position and depth along the view axis (metres).
struct ScreenPoint {
  glm::dvec2 px{0.0};
  double depth = 0.0;
};

class Camera {
 public:
  // `originXY` is the CRS position of the local frame's origin.
  Camera(const ViewParams& params, glm::dvec2 originXY);

  const ViewParams& params() const { return params_; }
  glm::dvec2 originXY() const { return originXY_; }
  const glm::dvec3& eye() const { return eye_; }
  const glm::dvec3& forward() const { return forward_; }
  const glm::dvec3& right() const { return right_; }
  const glm::dvec3& up() const { return up_; }
  int width() const { return params_.widthPx; }
  int height() const { return params_.heightPx; }
  double focalPx() const { return focalPx_; }
  double nearM() const { return params_.nearM; }

  // Depth of a world point along the view axis (negative behind the eye).
  double Depth(const glm::dvec3& p) const { return glm::dot(p - eye_, forward_); }
  // Projects a world point; the caller checks depth > nearM() before trusting px.
  ScreenPoint Project(const glm::dvec3& p) const {
    glm::dvec3 d = p - eye_;
    double z = glm::dot(d, forward_);
    double inv = ortho_ ? pxPerM_ / focalPx_ : 1.0 / z;
    return {{cx_ + focalPx_ * glm::dot(d, right_) * inv, cy_ - focalPx_ * glm::dot(d, up_) * inv},
            z};
  }
  // The world-space direction (unit) through a pixel position.
  glm::dvec3 RayDirection(glm::dvec2 px) const;
  // Where the ray through a pixel starts: the eye, or for an orthographic
  // view the point of the eye's plane behind that pixel.
  glm::dvec3 RayOrigin(glm::dvec2 px) const;
  bool orthographic() const { return ortho_; }
  // Pixels per metre across the view at a depth.
  double PxPerMetre(double depth) const { return ortho_ ? pxPerM_ : focalPx_ / depth; }
  // The direction from a surface point towards the viewer (not unit).
  glm::dvec3 ToEye(const glm::dvec3& p) const { return ortho_ ? -forward_ : eye_ - p; }
  // The page-from-CRS affine of an orthographic view straight down (any
  // azimuth); nullopt for other views.
  std::optional<PageFromCrs> PageFromCrsAffine() const;

  // The near plane and the four side planes through the eye, normals inward.
  std::array<Plane, 5> FrustumPlanes() const;

  // Page layout: the image is scaled uniformly to fit the page and centred.
  double pageWidthMm() const { return pageWidthMm_; }
  double pageHeightMm() const { return pageHeightMm_; }
  double mmPerPx() const { return mmPerPx_; }
  glm::dvec2 PageFromScreen(glm::dvec2 px) const { return pageOffsetMm_ + px * mmPerPx_; }

 private:
  ViewParams params_;
  glm::dvec2 originXY_;
  glm::dvec3 eye_, forward_, right_, up_;
  double focalPx_, cx_, cy_;
  bool ortho_ = false;
  double pxPerM_ = 0.0;
  double pageWidthMm_, pageHeightMm_, mmPerPx_;
  glm::dvec2 pageOffsetMm_;
};

// Points (pt) to millimetres.
constexpr double kMmPerPt = 25.4 / 72.0;

// The local frame origin for a view: the viewpoint rounded to whole metres, so
// coordinates near the camera stay small (UTM northings lose ~0.5 m in float).
glm::dvec2 LocalOriginFor(const ViewParams& params);

// The convex region of ground the camera can see: the frustum cut by the slab
// zLo <= z <= zHi and the box, projected on the xy plane. Empty when the
// frustum misses the slab inside the box. All in the world frame.
struct ViewRegion {
  std::vector<glm::dvec2> hull;  // counter-clockwise
  Box2 box;
  bool Empty() const { return hull.size() < 3; }
};
ViewRegion ComputeViewRegion(const Camera& camera, double zLo, double zHi, const Box2& box);

}  // namespace penrelief::terrain
