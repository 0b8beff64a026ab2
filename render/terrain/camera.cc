#include "render/terrain/camera.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

namespace penrelief::terrain {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

}  // namespace

glm::dvec2 LocalOriginFor(const ViewParams& params) {
  return {std::round(params.eastingM), std::round(params.northingM)};
}

Camera::Camera(const ViewParams& params, glm::dvec2 originXY)
    : params_(params), originXY_(originXY) {
  eye_ = {params.eastingM - originXY.x, params.northingM - originXY.y, params.elevationM};
  double az = params.azimuthDeg * kDegToRad, alt = params.altitudeDeg * kDegToRad;
  forward_ = {std::sin(az) * std::cos(alt), std::cos(az) * std::cos(alt), std::sin(alt)};
  // Right stays horizontal, so the image is upright at any altitude, straight down included.
  right_ = {std::cos(az), -std::sin(az), 0.0};
  up_ = glm::cross(right_, forward_);
  focalPx_ = (params.widthPx / 2.0) / std::tan(params.fovDeg * kDegToRad / 2.0);
  cx_ = params.widthPx / 2.0;
  cy_ = params.heightPx / 2.0;
  if (params.pageWidthMm > 0.0 && params.pageHeightMm > 0.0) {
    pageWidthMm_ = params.pageWidthMm;
    pageHeightMm_ = params.pageHeightMm;
    mmPerPx_ = std::min(pageWidthMm_ / params.widthPx, pageHeightMm_ / params.heightPx);
  } else {
    mmPerPx_ = kMmPerPt;
    pageWidthMm_ = params.widthPx * mmPerPx_;
    pageHeightMm_ = params.heightPx * mmPerPx_;
  }
  pageOffsetMm_ = {(pageWidthMm_ - params.widthPx * mmPerPx_) / 2.0,
                   (pageHeightMm_ - params.heightPx * mmPerPx_) / 2.0};
  ortho_ = params.orthographic;
  if (ortho_) pxPerM_ = 1000.0 / (params.mapScale * mmPerPx_);
}

std::optional<PageFromCrs> Camera::PageFromCrsAffine() const {
  if (!ortho_ || std::abs(forward_.z + 1.0) > 1e-12) return std::nullopt;
  // Project and PageFromScreen written out for a CRS point: looking straight
  // down, right and up are horizontal, so the page position is free of z.
  const double k = mmPerPx_ * pxPerM_;
  const glm::dvec2 eyeCrs = originXY_ + glm::dvec2(eye_);
  PageFromCrs t;
  t.a = k * right_.x;
  t.b = k * right_.y;
  t.c = pageOffsetMm_.x + mmPerPx_ * cx_ - k * (right_.x * eyeCrs.x + right_.y * eyeCrs.y);
  t.d = -k * up_.x;
  t.e = -k * up_.y;
  t.f = pageOffsetMm_.y + mmPerPx_ * cy_ + k * (up_.x * eyeCrs.x + up_.y * eyeCrs.y);
  return t;
}

glm::dvec3 Camera::RayOrigin(glm::dvec2 px) const {
  if (!ortho_) return eye_;
  return eye_ + right_ * ((px.x - cx_) / pxPerM_) - up_ * ((px.y - cy_) / pxPerM_);
}

glm::dvec3 Camera::RayDirection(glm::dvec2 px) const {
  if (ortho_) return forward_;
  glm::dvec3 d = forward_ * focalPx_ + right_ * (px.x - cx_) - up_ * (px.y - cy_);
  return glm::normalize(d);
}

std::array<Plane, 5> Camera::FrustumPlanes() const {
  std::array<Plane, 5> planes;
  planes[0].n = forward_;
  planes[0].d = -glm::dot(forward_, eye_) - params_.nearM;
  if (ortho_) {
    // A box: the sides are the image edges' planes along the view direction.
    const double hw = cx_ / pxPerM_, hh = cy_ / pxPerM_;
    planes[1] = {right_, -glm::dot(right_, eye_) + hw};
    planes[2] = {-right_, glm::dot(right_, eye_) + hw};
    planes[3] = {-up_, glm::dot(up_, eye_) + hh};
    planes[4] = {up_, -glm::dot(up_, eye_) + hh};
    return planes;
  }
  // Corner rays of the image; each side plane contains two of them and the eye.
  glm::dvec3 tl = RayDirection({0, 0}), tr = RayDirection({width(), 0});
  glm::dvec3 bl = RayDirection({0, height()}), br = RayDirection({width(), height()});
  auto side = [&](const glm::dvec3& a, const glm::dvec3& b) {
    Plane p;
    p.n = glm::normalize(glm::cross(a, b));
    if (glm::dot(p.n, forward_) < 0) p.n = -p.n;
    p.d = -glm::dot(p.n, eye_);
    return p;
  };
  planes[1] = side(tl, bl);  // left
  planes[2] = side(br, tr);  // right
  planes[3] = side(tr, tl);  // top
  planes[4] = side(bl, br);  // bottom
  return planes;
}

ViewRegion ComputeViewRegion(const Camera& camera, double zLo, double zHi, const Box2& box) {
  ViewRegion region;
  if (box.Empty() || !(zLo <= zHi)) return region;
  std::vector<Plane> planes;
  for (const Plane& p : camera.FrustumPlanes()) planes.push_back(p);
  planes.push_back({{0, 0, 1}, -zLo});
  planes.push_back({{0, 0, -1}, zHi});
  planes.push_back({{1, 0, 0}, -box.min.x});
  planes.push_back({{-1, 0, 0}, box.max.x});
  planes.push_back({{0, 1, 0}, -box.min.y});
  planes.push_back({{0, -1, 0}, box.max.y});
  // The polytope is bounded (the box and slab close it); enumerate its
  // vertices as feasible intersections of plane triples.
  double scale = std::max({box.Size().x, box.Size().y, zHi - zLo, 1.0});
  double tol = 1e-9 * scale;
  std::vector<glm::dvec2> pts;
  for (size_t a = 0; a < planes.size(); ++a)
    for (size_t b = a + 1; b < planes.size(); ++b)
      for (size_t c = b + 1; c < planes.size(); ++c) {
        glm::dvec3 na = planes[a].n, nb = planes[b].n, nc = planes[c].n;
        double det = glm::dot(na, glm::cross(nb, nc));
        if (std::abs(det) < 1e-12) continue;
        glm::dvec3 p = (-planes[a].d * glm::cross(nb, nc) - planes[b].d * glm::cross(nc, na) -
                        planes[c].d * glm::cross(na, nb)) /
                       det;
        bool inside = true;
        for (const Plane& q : planes)
          if (q.Distance(p) < -tol) {
            inside = false;
            break;
          }
        if (inside) pts.push_back({p.x, p.y});
      }
  if (pts.size() < 3) return region;
  // Convex hull on xy (monotone chain).
  std::sort(pts.begin(), pts.end(), [](const glm::dvec2& a, const glm::dvec2& b) {
    return a.x < b.x || (a.x == b.x && a.y < b.y);
  });
  auto cross = [](glm::dvec2 o, glm::dvec2 a, glm::dvec2 b) {
    return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
  };
  std::vector<glm::dvec2> hull(2 * pts.size());
  size_t k = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  for (size_t i = pts.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], pts[i - 1]) <= 0) --k;
    hull[k++] = pts[i - 1];
  }
  hull.resize(k > 0 ? k - 1 : 0);
  region.hull = hull;
  for (const glm::dvec2& p : hull) region.box.Extend(p);
  return region;
}

}  // namespace penrelief::terrain
