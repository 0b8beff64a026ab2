#include "render/lines/strokes.h"

#include <algorithm>
#include <cmath>

#include "core/parallel.h"
#include "render/mesh/raster.h"

namespace penrelief::lines {
namespace {

constexpr double kHalfPi = 1.57079632679489661923;

}  // namespace

glm::dvec3 ViewLightVector(const terrain::Camera& camera, double altitudeDeg) {
  const double alt = altitudeDeg * kHalfPi / 90.0;
  const glm::dvec3 upperLeft = glm::normalize(camera.up() - camera.right());
  return glm::normalize(std::cos(alt) * upperLeft - std::sin(alt) * camera.forward());
}

StyleParams LitFor(const StyleParams& style, const terrain::Camera& camera) {
  if (style.light != LightMode::View) return style;
  const glm::dvec3 l = ViewLightVector(camera, style.lightAltitudeDeg);
  StyleParams s = style;
  s.light = LightMode::Fixed;
  s.lightAzimuthDeg = std::fmod(std::atan2(l.x, l.y) * 90.0 / kHalfPi + 360.0, 360.0);
  s.lightAltitudeDeg = std::asin(std::clamp(l.z, -1.0, 1.0)) * 90.0 / kHalfPi;
  return s;
}

void StrokeSet::Add(StrokeClass cls, const std::vector<glm::dvec3>& pts,
                    const std::vector<float>& widths, const std::vector<glm::dvec2>& pagePts) {
  Stroke s;
  s.first = static_cast<uint32_t>(world.size());
  s.count = static_cast<uint32_t>(pts.size());
  s.cls = cls;
  strokes.push_back(s);
  world.insert(world.end(), pts.begin(), pts.end());
  widthPt.insert(widthPt.end(), widths.begin(), widths.end());
  page.insert(page.end(), pagePts.begin(), pagePts.end());
}

std::vector<size_t> StrokeRuns(const StrokeSet& strokes, size_t pointsPerRun, size_t maxRuns) {
  const size_t points = strokes.world.size();
  const size_t runs = std::clamp<size_t>(points / std::max<size_t>(pointsPerRun, 1), 1,
                                         std::max<size_t>(maxRuns, 1));
  return EqualRuns(strokes.strokes.size(), runs, [&](size_t si) {
    return si < strokes.strokes.size() ? size_t{strokes.strokes[si].first} : points;
  });
}

double FormLineWidth(const glm::dvec3& n, const glm::dvec3& light, const StyleParams& style) {
  double slopeRatio = std::acos(std::clamp(n.z, -1.0, 1.0)) / kHalfPi;
  double v = std::clamp(glm::dot(n, light), 0.0, 1.0);
  double slopeC = slopeRatio * style.maxWidthPt * style.slopeWeight;         // equation 2
  double shadeC = (1.0 - v) * style.maxWidthPt * (1.0 - style.slopeWeight);  // equation 3
  return slopeC + shadeC;                                                    // equation 4
}

BigVector<glm::vec3> FacetNormals(const mesh::SurfaceMesh& mesh) {
  BigVector<glm::vec3> normals(mesh.FacetCount());
  ForEachChunk(normals.size(), ThreadsFor(normals.size()), [&](size_t, size_t begin, size_t end) {
    for (size_t f = begin; f < end; ++f) {
      glm::dvec3 c = mesh::FacetCross(mesh, static_cast<uint32_t>(f));
      double len = glm::length(c);
      normals[f] = glm::vec3(len > 0 ? c / len : glm::dvec3(0, 0, 1));
    }
  });
  return normals;
}

BigVector<uint8_t> FacetFacing(const mesh::SurfaceMesh& mesh, const BigVector<glm::vec3>& normals,
                               const glm::dvec3& eye) {
  BigVector<uint8_t> facing(mesh.FacetCount());
  ForEachChunk(facing.size(), ThreadsFor(facing.size()), [&](size_t, size_t begin, size_t end) {
    for (size_t f = begin; f < end; ++f) {
      const auto& t = mesh.triangles[f];
      glm::dvec3 c = (mesh.positions[t[0]] + mesh.positions[t[1]] + mesh.positions[t[2]]) / 3.0;
      facing[f] = glm::dot(glm::dvec3(normals[f]), eye - c) > 0.0 ? 1 : 0;
    }
  });
  return facing;
}

void ExtractSilhouettes(const mesh::SurfaceMesh& mesh, const BigVector<uint8_t>& facing,
                        const StyleParams& style, StrokeSet& out) {
  // Silhouette edges and, per vertex, the silhouette edges that touch it.
  BigVector<uint32_t> silEdges;
  for (size_t e = 0; e < mesh.edges.size(); ++e) {
    const mesh::MeshEdge& me = mesh.edges[e];
    const bool silhouette = me.f[1] != mesh::kNoFacet && facing[me.f[0]] != facing[me.f[1]];
    const bool outline = me.f[1] == mesh::kNoFacet && !mesh.dataEdge.empty() &&
                         mesh.dataEdge[me.v[0]] && mesh.dataEdge[me.v[1]];
    if (silhouette || outline) silEdges.push_back(static_cast<uint32_t>(e));
  }
  if (silEdges.empty()) return;
  BigVector<uint32_t> start(mesh.VertexCount() + 1, 0);
  for (uint32_t e : silEdges) {
    ++start[mesh.edges[e].v[0] + 1];
    ++start[mesh.edges[e].v[1] + 1];
  }
  for (size_t v = 1; v < start.size(); ++v) start[v] += start[v - 1];
  BigVector<uint32_t> fill(start.begin(), start.end() - 1), incident(start.back());
  for (uint32_t k = 0; k < silEdges.size(); ++k)
    for (uint32_t v : mesh.edges[silEdges[k]].v) incident[fill[v]++] = k;
  auto degree = [&](uint32_t v) { return start[v + 1] - start[v]; };

  BigVector<uint8_t> used(silEdges.size(), 0);
  const float w = static_cast<float>(style.silhouetteWidthPt);
  // Walks from vertex `v` away along edge k while the chain continues through degree-2 vertices.
  auto walk = [&](uint32_t k, uint32_t v, std::vector<uint32_t>& verts) {
    while (true) {
      used[k] = 1;
      const mesh::MeshEdge& me = mesh.edges[silEdges[k]];
      uint32_t next = me.v[0] == v ? me.v[1] : me.v[0];
      verts.push_back(next);
      if (degree(next) != 2) return;
      uint32_t a = incident[start[next]], b = incident[start[next] + 1];
      uint32_t k2 = a == k ? b : a;
      if (used[k2]) return;  // closed loop
      k = k2;
      v = next;
    }
  };
  std::vector<uint32_t> fwd, back;
  std::vector<glm::dvec3> pts;
  // A chain of m edges has m + 1 points: room for them all at once, so the
  // form lines already in `out` are not copied into arrays twice their size.
  out.world.reserve(out.world.size() + 2 * silEdges.size());
  out.widthPt.reserve(out.widthPt.size() + 2 * silEdges.size());
  for (uint32_t k = 0; k < silEdges.size(); ++k) {
    if (used[k]) continue;
    const mesh::MeshEdge& me = mesh.edges[silEdges[k]];
    fwd.assign(1, me.v[0]);
    walk(k, me.v[0], fwd);
    // Extend backwards from v[0] when it is a chain interior vertex.
    back.clear();
    uint32_t v0 = me.v[0];
    if (degree(v0) == 2) {
      uint32_t a = incident[start[v0]], b = incident[start[v0] + 1];
      uint32_t k2 = a == k ? b : a;
      if (!used[k2]) {
        back.push_back(v0);
        walk(k2, v0, back);
      }
    }
    pts.clear();
    for (size_t i = back.size(); i-- > 1;) pts.push_back(mesh.positions[back[i]]);
    for (uint32_t v : fwd) pts.push_back(mesh.positions[v]);
    out.Add(StrokeClass::Silhouette, pts, std::vector<float>(pts.size(), w));
  }
}

void ExtractDataOutline(const mesh::SurfaceMesh& mesh, const StyleParams& style, StrokeSet& out) {
  if (mesh.dataEdge.empty()) return;
  // One facing for every facet: no edge is a silhouette, only the outline.
  ExtractSilhouettes(mesh, BigVector<uint8_t>(mesh.FacetCount(), 1), style, out);
}

namespace {

// For each vertex, the adjacency slot (index into adj.neighbours) of its
// sink, or kNoSink: the neighbour with the steepest drop over horizontal
// distance, at least minSlope, ties to the lower vertex index.
BigVector<uint32_t> SinkSlots(const mesh::SurfaceMesh& mesh, const mesh::VertexAdjacency& adj,
                              double minSlope) {
  BigVector<uint32_t> slot(mesh.VertexCount(), kNoSink);
  const double minSlope2 = minSlope * minSlope;
  ForEachChunk(slot.size(), ThreadsFor(slot.size()), [&](size_t, size_t begin, size_t end) {
    for (size_t v = begin; v < end; ++v) {
      const glm::dvec3& p = mesh.positions[v];
      // Compare squared slopes (drop > 0, so the order is the same) to avoid a square root.
      double best = minSlope2;
      uint32_t bestU = kNoSink;
      for (uint32_t k = adj.offsets[v]; k < adj.offsets[v + 1]; ++k) {
        uint32_t u = adj.neighbours[k];
        const glm::dvec3& q = mesh.positions[u];
        double drop = p.z - q.z;
        if (!(drop > 0.0)) continue;
        double run2 = (q.x - p.x) * (q.x - p.x) + (q.y - p.y) * (q.y - p.y);
        if (!(run2 > 0.0)) continue;
        double slope2 = drop * drop / run2;
        if (slope2 > best || (slope2 == best && bestU != kNoSink && u < bestU)) {
          best = slope2;
          bestU = u;
          slot[v] = k;
        }
      }
    }
  });
  return slot;
}

}  // namespace

BigVector<uint32_t> DrainageSinks(const mesh::SurfaceMesh& mesh, const mesh::VertexAdjacency& adj,
                                  double minSlope) {
  BigVector<uint32_t> sink = SinkSlots(mesh, adj, minSlope);
  for (uint32_t& k : sink)
    if (k != kNoSink) k = adj.neighbours[k];
  return sink;
}

uint32_t DrainageParentFacet(const mesh::MeshEdge& me, const BigVector<glm::vec3>& facetNormals) {
  uint32_t parent = me.f[0];
  if (me.f[1] != mesh::kNoFacet) {
    double s0 = 1.0 - facetNormals[me.f[0]].z, s1 = 1.0 - facetNormals[me.f[1]].z;
    if (s1 > s0 || (s1 == s0 && me.f[1] < me.f[0])) parent = me.f[1];
  }
  return parent;
}

DrainageEdges ListDrainageEdges(const mesh::SurfaceMesh& mesh, const mesh::VertexAdjacency& adj,
                                const BigVector<glm::vec3>& facetNormals, double minSlope) {
  DrainageEdges out;
  BigVector<uint32_t> slot = SinkSlots(mesh, adj, minSlope);
  for (size_t v = 0; v < slot.size(); ++v) {
    if (slot[v] == kNoSink) continue;
    out.from.push_back(mesh.positions[v]);
    out.to.push_back(mesh.positions[adj.neighbours[slot[v]]]);
    out.normal.push_back(
        facetNormals[DrainageParentFacet(mesh.edges[adj.edgeIds[slot[v]]], facetNormals)]);
  }
  return out;
}

namespace {

// Each vertex's sink (the vertex it drains to, or kNoSink) and the edge it drains along.
struct Drainage {
  BigVector<uint32_t> sink, edge;
};

// Each vertex's sink and drainage edge, from one scan.
Drainage DrainageOf(const mesh::SurfaceMesh& mesh, const mesh::VertexAdjacency& adj,
                    double minSlope) {
  Drainage d{SinkSlots(mesh, adj, minSlope),
             BigVector<uint32_t>(mesh.VertexCount(), mesh::kNoFacet)};
  ForEachChunk(d.sink.size(), ThreadsFor(d.sink.size()), [&](size_t, size_t begin, size_t end) {
    for (size_t v = begin; v < end; ++v)
      if (d.sink[v] != kNoSink) {
        d.edge[v] = adj.edgeIds[d.sink[v]];
        d.sink[v] = adj.neighbours[d.sink[v]];
      }
  });
  return d;
}

// Width of each vertex's drainage edge from its parent facet, and whether it is drawn
// (at least style.minWidthPt); counts the edges in `stats`.
void DrawnWidths(const mesh::SurfaceMesh& mesh, const Drainage& d,
                 const BigVector<glm::vec3>& facetNormals, const StyleParams& style,
                 BigVector<float>& width, BigVector<uint8_t>& drawn, FormLineStats& stats) {
  const glm::dvec3 light = mesh::LightVector(style.lightAzimuthDeg, style.lightAltitudeDeg);
  const size_t nv = d.sink.size();
  width.assign(nv, 0.0f);
  drawn.assign(nv, 0);
  const int threads = ThreadsFor(nv);
  std::vector<FormLineStats> counts(static_cast<size_t>(threads));
  ForEachChunk(nv, threads, [&](size_t chunk, size_t begin, size_t end) {
    FormLineStats c;  // counted here: the threads' counters would share a cache line
    for (size_t v = begin; v < end; ++v) {
      if (d.sink[v] == kNoSink) continue;
      ++c.drainageEdges;
      const uint32_t parent = DrainageParentFacet(mesh.edges[d.edge[v]], facetNormals);
      double w = FormLineWidth(glm::dvec3(facetNormals[parent]), light, style);
      if (w >= style.minWidthPt) {
        width[v] = static_cast<float>(w);
        drawn[v] = 1;
        ++c.drawnEdges;
      }
    }
    counts[chunk] = c;
  });
  for (const FormLineStats& c : counts) {
    stats.drainageEdges += c.drainageEdges;
    stats.drawnEdges += c.drawnEdges;
  }
}

// Each vertex's main parent: the end of the longest drawn chain arriving there, in flow
// order (Kahn's algorithm over the drawn edges; flow strictly descends, so it is a DAG).
BigVector<uint32_t> MainParents(const BigVector<uint32_t>& sink, const BigVector<uint8_t>& drawn) {
  const size_t nv = sink.size();
  BigVector<uint32_t> inDegree(nv, 0), upLength(nv, 0), mainParent(nv, kNoSink);
  for (size_t v = 0; v < nv; ++v)
    if (drawn[v]) ++inDegree[sink[v]];
  // Each vertex enters the queue once: an array with a read position is the queue.
  BigVector<uint32_t> queue;
  queue.reserve(nv);
  for (size_t v = 0; v < nv; ++v)
    if (inDegree[v] == 0) queue.push_back(static_cast<uint32_t>(v));
  for (size_t next = 0; next < queue.size(); ++next) {
    const uint32_t v = queue[next];
    if (!drawn[v]) continue;
    uint32_t s = sink[v];
    uint32_t len = upLength[v] + 1;
    if (len > upLength[s] || (len == upLength[s] && v < mainParent[s])) {
      upLength[s] = len;
      mainParent[s] = v;
    }
    if (--inDegree[s] == 0) queue.push_back(s);
  }
  return mainParent;
}

// Chains start where no drawn edge arrives; each continues through a vertex only if it
// arrived by that vertex's main parent. Adds one form-line stroke per chain.
void AddChains(const mesh::SurfaceMesh& mesh, const BigVector<uint32_t>& sink,
               const BigVector<uint8_t>& drawn, const BigVector<float>& width,
               const BigVector<uint32_t>& mainParent, size_t drawnEdges, StrokeSet& out) {
  const size_t nv = sink.size();
  // A chain has one point per drawn edge plus its end: at most twice the edges.
  size_t chains = 0;
  for (size_t v = 0; v < nv; ++v) chains += drawn[v] && mainParent[v] == kNoSink;
  out.world.reserve(out.world.size() + drawnEdges + chains);
  out.widthPt.reserve(out.widthPt.size() + drawnEdges + chains);
  out.strokes.reserve(out.strokes.size() + chains);
  std::vector<glm::dvec3> pts;
  std::vector<float> ws;
  for (size_t v0 = 0; v0 < nv; ++v0) {
    if (!drawn[v0] || mainParent[v0] != kNoSink) continue;
    pts.clear();
    ws.clear();
    uint32_t v = static_cast<uint32_t>(v0);
    while (true) {
      pts.push_back(mesh.positions[v]);
      ws.push_back(width[v]);
      uint32_t s = sink[v];
      if (!drawn[s] || mainParent[s] != v) {
        pts.push_back(mesh.positions[s]);
        ws.push_back(width[v]);
        break;
      }
      v = s;
    }
    out.Add(StrokeClass::FormLine, pts, ws);
  }
}

}  // namespace

// Steps: each vertex's drainage, the drawn widths, the main parents, then the chains.
void ExtractFormLines(const mesh::SurfaceMesh& mesh, const mesh::VertexAdjacency& adj,
                      const BigVector<glm::vec3>& facetNormals, const StyleParams& style,
                      StrokeSet& out, FormLineStats* statsOut) {
  FormLineStats stats;
  const Drainage drainage = DrainageOf(mesh, adj, style.minSlope);
  BigVector<float> width;
  BigVector<uint8_t> drawn;
  DrawnWidths(mesh, drainage, facetNormals, style, width, drawn, stats);
  const BigVector<uint32_t> mainParent = MainParents(drainage.sink, drawn);
  AddChains(mesh, drainage.sink, drawn, width, mainParent, stats.drawnEdges, out);
  if (statsOut) *statsOut = stats;
}

}  // namespace penrelief::lines
