#include "render/mesh/mesh_builder.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <memory>
#include <string>

#include "core/error.h"
#include "core/parallel.h"

namespace penrelief::mesh {
namespace {

// Meshes larger than this are refused (indices are 32-bit; memory ~150 B a vertex).
constexpr size_t kMaxVertices = 120'000'000;
// A quad's diagonal is overruled when its smaller facet has less than this
// share of the other diagonal's smaller facet.
constexpr double kSliver = 0.25;
// A quad bends when its two splits' fold cosines differ by more than this.
// Measured on Figure 13 (1 - cosine of the fold): 0 (always the flattest
// split) skews drainage 2.3 degrees and unbalances diagonals to 0.55; never
// (always the checkerboard) zigzags silhouettes, 26% longer; 1e-5 keeps
// silhouettes within 1.5% of the flattest-split length with 0.514 balance
// and a 1.6 degree skew.
constexpr double kBend = 1e-5;

// Deterministic hash of a key to two values in [-1, 1), for sample jitter.
glm::dvec2 JitterOf(uint64_t key) {
  auto mix = [](uint64_t x) {
    x ^= x >> 33;
    x *= 0xff51afd7ed558ccdull;
    x ^= x >> 33;
    x *= 0xc4ceb9fe1a85ec53ull;
    x ^= x >> 33;
    return x;
  };
  uint64_t a = mix(key * 0x9e3779b97f4a7c15ull + 1), b = mix(a ^ 0x632be59bd9b4e019ull);
  auto unit = [](uint64_t x) {
    return static_cast<double>(x >> 11) / static_cast<double>(1ull << 52) - 1.0;
  };
  return {unit(a), unit(b)};
}

uint64_t JitterKey(uint64_t kind, uint64_t index, uint64_t k, uint64_t l) {
  return (((kind * 0x100000001b3ull + index) * 0x100000001b3ull + k) * 0x100000001b3ull) + l;
}

}  // namespace

uint32_t MeshBuilder::AddAt(double u, double v) {
  mesh_.positions.emplace_back();
  mesh_.normals.emplace_back();
  mesh_.uvs.push_back({u, v});
  return static_cast<uint32_t>(mesh_.positions.size() - 1);
}

void MeshBuilder::Set(uint32_t id, const terrain::SurfacePoint& sp, double u, double v) {
  mesh_.positions[id] = sp.p;
  mesh_.normals[id] = glm::vec3(sp.normal);
  mesh_.uvs[id] = {u, v};
}

// Their areas sum to the outline's, which any overlap exceeds.
bool MeshBuilder::TilesOutline(size_t first, std::span<const uint32_t> south,
                               std::span<const uint32_t> east, std::span<const uint32_t> north,
                               std::span<const uint32_t> west) const {
  double facets = 0.0;
  for (size_t f = first; f < facets_->size(); ++f) {
    const auto& t = (*facets_)[f];
    facets += std::abs(GroundArea(t[0], t[1], t[2]));
  }
  // Shoelace over the outline, counter-clockwise: south, east, north back, west back.
  std::vector<uint32_t> ring(south.begin(), south.end() - 1);
  ring.insert(ring.end(), east.begin(), east.end() - 1);
  ring.insert(ring.end(), north.rbegin(), north.rend() - 1);
  ring.insert(ring.end(), west.rbegin(), west.rend() - 1);
  double outline = 0.0;
  for (size_t i = 0; i < ring.size(); ++i) {
    const glm::dvec3 &a = mesh_.positions[ring[i]],
                     &b = mesh_.positions[ring[(i + 1) % ring.size()]];
    outline += a.x * b.y - a.y * b.x;
  }
  return std::abs(facets - outline) <= 1e-9 * std::abs(outline);
}

void MeshBuilder::Tri(uint32_t a, uint32_t b, uint32_t c) {
  if (GroundArea(a, b, c) < 0) std::swap(b, c);
  facets_->push_back({a, b, c});
}

double MeshBuilder::FoldCosine(uint32_t p0, uint32_t p1, uint32_t p2, uint32_t q0, uint32_t q1,
                               uint32_t q2) const {
  const auto& P = mesh_.positions;
  glm::dvec3 n1 = glm::cross(P[p1] - P[p0], P[p2] - P[p0]);
  glm::dvec3 n2 = glm::cross(P[q1] - P[q0], P[q2] - P[q0]);
  double l = glm::length(n1) * glm::length(n2);
  return l > 0 ? glm::dot(n1, n2) / l : 1.0;
}

// Where the surface bends across the quad, along the bend: the split whose
// facets are flattest (Dyn, Levin and Rippa 1990), which keeps silhouettes
// and channels straight; elsewhere along the diagonal given by `parity`,
// which callers alternate in a checkerboard, so diagonals lean both ways
// equally. Jitter can make a quad non-convex or make a diagonal cut a
// sliver; then the other one is taken.
void MeshBuilder::Quad(uint32_t a, uint32_t b, uint32_t c, uint32_t d, int parity) {
  // Signed areas on the ground plane; callers pass quads in either winding.
  auto area = [&](uint32_t p, uint32_t q, uint32_t r) { return GroundArea(p, q, r); };
  const double winding = area(a, b, c) + area(a, c, d) > 0 ? 1.0 : -1.0;
  // The smaller facet of a split, or a negative value when a facet folds over.
  auto smaller = [&](double x, double y) { return std::min(x * winding, y * winding); };
  const double ac = smaller(area(a, b, c), area(a, c, d));
  const double bd = smaller(area(a, b, d), area(b, c, d));
  bool useAC = (parity & 1) == 0;
  const double foldAC = FoldCosine(a, b, c, a, c, d), foldBD = FoldCosine(a, b, d, b, c, d);
  if (std::abs(foldAC - foldBD) > kBend) useAC = foldAC > foldBD;
  if (useAC && ac < kSliver * bd)
    useAC = false;
  else if (!useAC && bd < kSliver * ac)
    useAC = true;
  if (useAC) {
    Tri(a, b, c);
    Tri(a, c, d);
  } else {
    Tri(a, b, d);
    Tri(b, c, d);
  }
}

// Every facet keeps its winding even with jittered points. Where both rows
// step together (unjittered grids) the strip is a quad; elsewhere fans
// absorb the finer side's extra points.
void MeshBuilder::Zip(std::span<const uint32_t> outer, std::span<const uint32_t> inner, int axis,
                      int parity) {
  const long E = static_cast<long>(outer.size()) - 1;
  const long K = static_cast<long>(inner.size());
  auto along = [&](uint32_t v) { return mesh_.uvs[v][axis]; };
  long m = 0, k = 0;
  while (m < E || k < K - 1) {
    if (m == E) {
      Tri(outer[m], inner[k + 1], inner[k]);
      ++k;
    } else if (k == K - 1) {
      Tri(outer[m], outer[m + 1], inner[k]);
      ++m;
    } else {
      double a = along(outer[m + 1]), b = along(inner[k + 1]);
      if (std::abs(a - b) <= 1e-12) {
        Quad(outer[m], outer[m + 1], inner[k + 1], inner[k], parity + static_cast<int>(m));
        ++m;
        ++k;
      } else if (a < b) {
        Tri(outer[m], outer[m + 1], inner[k]);
        ++m;
      } else {
        Tri(outer[m], inner[k + 1], inner[k]);
        ++k;
      }
    }
  }
}

double MeshBuilder::GroundArea(uint32_t a, uint32_t b, uint32_t c) const {
  const glm::dvec3 &P = mesh_.positions[a], &Q = mesh_.positions[b], &R = mesh_.positions[c];
  return (Q.x - P.x) * (R.y - P.y) - (Q.y - P.y) * (R.x - P.x);
}

BlockMesher::BlockMesher(const terrain::BSplineSurface& surface, const BlockLayout& layout,
                         double jitter, int threads, SurfaceMesh& mesh)
    : surface_(surface),
      layout_(layout),
      jitter_(jitter),
      threads_(threads),
      mesh_(mesh),
      builder_(mesh),
      nodeId_(static_cast<size_t>(layout.PU + 1) * (layout.PV + 1), kNone),
      uEdgeFirst_(layout.uEdgeCount.size(), kNone),
      vEdgeFirst_(layout.vEdgeCount.size(), kNone) {}

uint32_t BlockMesher::NodeId(int a, int b) {
  uint32_t& id = nodeId_[layout_.Node(a, b)];
  if (id == kNone) {
    id = builder_.AddAt(a, b);
    sidePoints_.push_back(id);
  }
  return id;
}

// The interior points of a unit patch edge, created once and shared by both
// sides: from node (a, b) along u (axis 0) or v (axis 1), its count of steps,
// each point sliding along the edge by up to `jitter` of a step.
uint32_t BlockMesher::EdgePoints(int axis, int a, int b) {
  const size_t e = axis == 0 ? layout_.UEdge(a, b) : layout_.VEdge(a, b);
  uint32_t& first = (axis == 0 ? uEdgeFirst_ : vEdgeFirst_)[e];
  if (first == kNone) {
    const int n = (axis == 0 ? layout_.uEdgeCount : layout_.vEdgeCount)[e];
    first = static_cast<uint32_t>(mesh_.positions.size());
    for (int k = 1; k < n; ++k) {
      double j = jitter_ > 0
                     ? jitter_ * JitterOf(JitterKey(axis + 1, e, static_cast<uint64_t>(k), 0)).x
                     : 0.0;
      double t = (k + j) / n;
      double u = axis == 0 ? a + t : a, v = axis == 0 ? b : b + t;
      sidePoints_.push_back(builder_.AddAt(u, v));
    }
  }
  return first;
}

// A block side from its low corner to its high one: the corners, the nodes
// between them that other blocks need, and every unit edge's points.
// Appended to sides_; returns where it starts.
uint32_t BlockMesher::Side(const Block& bk, int axis, int fixed) {
  const uint32_t start = static_cast<uint32_t>(sides_.size());
  sides_.push_back(axis == 0 ? NodeId(bk.pu, fixed) : NodeId(fixed, bk.pv));
  for (int k = 0; k < bk.size; ++k) {
    int a = axis == 0 ? bk.pu + k : fixed, b = axis == 0 ? fixed : bk.pv + k;
    int count = axis == 0 ? layout_.uEdgeCount[layout_.UEdge(a, b)]
                          : layout_.vEdgeCount[layout_.VEdge(a, b)];
    if (count > 1) {
      uint32_t first = EdgePoints(axis, a, b);
      for (int q = 1; q < count; ++q) sides_.push_back(first + static_cast<uint32_t>(q - 1));
    }
    int na = axis == 0 ? a + 1 : a, nb = axis == 0 ? b : b + 1;
    if (k + 1 == bk.size || layout_.CornerAt(na, nb)) sides_.push_back(NodeId(na, nb));
  }
  return start;
}

// The interior points of a block with at least two cells a side, row by row.
// The interior points of a block with at least two cells a side, row by row,
// into the vertices from `first` on (their room is made already).
void BlockMesher::SampleInterior(const Block& bk, uint32_t first, GridScratch& g) {
  const PatchPlan& plan = bk.plan;
  uint32_t id = first;
  const int pu = bk.pu, pv = bk.pv;
  const double sz = bk.size;
  const size_t pi = static_cast<size_t>(pv) * layout_.PU + pu;
  if (jitter_ > 0) {
    // Jittered interior samples, each evaluated on its own. The offset is
    // isotropic on the ground, a share of the shorter step, so rows of
    // long thin cells do not tilt far enough to fold their zips.
    const double step = jitter_ * sz * std::min(1.0 / plan.nu, 1.0 / plan.nv);
    for (int l = 1; l < plan.nv; ++l)
      for (int k = 1; k < plan.nu; ++k) {
        // The four inner corners stay put: each is shared by two strips
        // whose facets must stay on their own sides of it.
        const bool innerCorner = (k == 1 || k == plan.nu - 1) && (l == 1 || l == plan.nv - 1);
        glm::dvec2 j = innerCorner ? glm::dvec2(0.0)
                                   : step * JitterOf(JitterKey(3, pi, static_cast<uint64_t>(k),
                                                               static_cast<uint64_t>(l)));
        double u = pu + sz * k / plan.nu + j.x;
        double v = pv + sz * l / plan.nv + j.y;
        builder_.Set(id++, surface_.Evaluate(u, v), u, v);
      }
    return;
  }
  g.us.resize(plan.nu - 1);
  g.vs.resize(plan.nv - 1);
  for (int k = 1; k < plan.nu; ++k) g.us[k - 1] = pu + sz * k / plan.nu;
  for (int l = 1; l < plan.nv; ++l) g.vs[l - 1] = pv + sz * l / plan.nv;
  g.grid.resize(g.us.size() * g.vs.size());
  surface_.EvaluateGrid(g.us, g.vs, g.grid);
  for (size_t l = 0; l < g.vs.size(); ++l)
    for (size_t k = 0; k < g.us.size(); ++k)
      builder_.Set(id++, g.grid[l * g.us.size() + k], g.us[k], g.vs[l]);
}

void BlockMesher::Sample() {
  const std::vector<Block>& blocks = layout_.blocks;
  size_t estimate = 0;
  for (const Block& bk : blocks) estimate += static_cast<size_t>(bk.plan.nu + 1) * (bk.plan.nv + 1);
  if (estimate > kMaxVertices)
    ThrowUsage("the tessellation would need " + std::to_string(estimate) + " vertices, more than " +
               std::to_string(kMaxVertices) +
               "; lower tessellation.facets_per_pixel or max_subdivisions, or the image size");
  // Vertices on shared edges are counted twice above; a block has about nu nv
  // vertices of its own and twice that many facets.
  size_t own = 0;
  for (const Block& bk : blocks) own += static_cast<size_t>(bk.plan.nu) * bk.plan.nv;
  mesh_.positions.reserve(own + own / 16);
  mesh_.normals.reserve(own + own / 16);
  mesh_.uvs.reserve(own + own / 16);
  mesh_.triangles.reserve(2 * own + own / 8);
  sides_.reserve(4 * blocks.size() + blocks.size() / 2);
  vertices_.resize(blocks.size());
  for (size_t bi = 0; bi < blocks.size(); ++bi) {
    const Block& bk = blocks[bi];
    BlockVertices& bv = vertices_[bi];
    bv.side[0] = Side(bk, 0, bk.pv);
    bv.side[1] = Side(bk, 0, bk.pv + bk.size);
    bv.side[2] = Side(bk, 1, bk.pu);
    bv.side[3] = Side(bk, 1, bk.pu + bk.size);
    bv.side[4] = static_cast<uint32_t>(sides_.size());
    bv.interiorFirst = static_cast<uint32_t>(mesh_.positions.size());
    if (bk.plan.nu >= 2 && bk.plan.nv >= 2) {
      const size_t n =
          mesh_.positions.size() + static_cast<size_t>(bk.plan.nu - 1) * (bk.plan.nv - 1);
      mesh_.positions.resize(n);
      mesh_.normals.resize(n);
      mesh_.uvs.resize(n);
    }
  }
  // Then the surface under them (the sides' points placed in order, the
  // interiors each on its own), on the stage's threads.
  ForEachChunk(sidePoints_.size(), threads_, [&](size_t, size_t begin, size_t end) {
    for (size_t k = begin; k < end; ++k) {
      const uint32_t id = sidePoints_[k];
      const glm::dvec2 uv = mesh_.uvs[id];
      builder_.Set(id, surface_.Evaluate(uv.x, uv.y), uv.x, uv.y);
    }
  });
  BigVector<uint32_t>().swap(sidePoints_);
  // Interiors in runs of blocks with about equal points (near blocks are
  // large): equal counts of blocks took 20 and 11 ms on Figure 13.
  const std::vector<size_t> cut = RunsOfBlocks();
  const size_t runs = cut.size() - 1;
  ForEachChunk(runs, static_cast<int>(runs), [&](size_t k, size_t, size_t) {
    GridScratch g;
    for (size_t bi = cut[k]; bi < cut[k + 1]; ++bi)
      if (blocks[bi].plan.nu >= 2 && blocks[bi].plan.nv >= 2)
        SampleInterior(blocks[bi], vertices_[bi].interiorFirst, g);
  });
}

size_t BlockMesher::VerticesBefore(size_t bi) const {
  return bi < vertices_.size() ? vertices_[bi].interiorFirst : mesh_.positions.size();
}

std::vector<size_t> BlockMesher::RunsOfBlocks() const {
  const size_t blocks = layout_.blocks.size();
  const size_t runs =
      std::clamp<size_t>(static_cast<size_t>(threads_), 1, std::max<size_t>(blocks, 1));
  return EqualRuns(blocks, runs, [&](size_t bi) { return VerticesBefore(bi); });
}

std::span<const uint32_t> BlockMesher::SideOf(const BlockVertices& bv, int k) const {
  return std::span<const uint32_t>(sides_.data() + bv.side[k], bv.side[k + 1] - bv.side[k]);
}

// Blocks begin..end - 1 into the share's facets, each block's culled and its
// edges added before the next is connected.
void BlockMesher::ConnectBlocks(size_t begin, size_t end, FacetCull& cull, Share& share) {
  Facets& facets = share.builder.facets();
  for (size_t bi = begin; bi < end; ++bi) {
    const size_t settled = facets.size();
    ConnectBlock(bi, cull, share);
    cull.From(facets, settled, share.stats);
    share.edges.AddFacets(facets, settled, facets.size(), mesh_.positions.size());
    // A vertex on a block side may be marked by two threads: the same byte, the same value.
    for (size_t f = settled; f < facets.size(); ++f)
      for (uint32_t v : facets[f])
        std::atomic_ref<uint8_t>(used_[v]).store(1, std::memory_order_relaxed);
  }
}

BigVector<MeshEdge> BlockMesher::Connect(FacetCull& cull, TessellationStats& stats) {
  cull.CodeVertices(mesh_, 0, mesh_.positions.size());
  used_.assign(mesh_.positions.size(), 0);
  // Runs of blocks with about equal samples each, one a thread.
  const std::vector<size_t> cut = RunsOfBlocks();
  const size_t parts = cut.size() - 1;
  std::vector<std::unique_ptr<Share>> shares;
  for (size_t k = 0; k < parts; ++k) {
    const size_t samples = VerticesBefore(cut[k + 1]) - VerticesBefore(cut[k]);
    shares.push_back(std::make_unique<Share>(mesh_, k == 0));
    if (k > 0) shares.back()->own.reserve(2 * samples + samples / 8);
    shares.back()->edges.Reserve(2 * samples);
  }
  ForEachChunk(parts, static_cast<int>(parts), [&](size_t k, size_t, size_t) {
    ConnectBlocks(cut[k], cut[k + 1], cull, *shares[k]);
  });
  // The later runs join in order: their edges on this thread, their facets
  // copied in after the first run's on another.
  std::vector<uint32_t> facetsBefore(parts, static_cast<uint32_t>(mesh_.triangles.size()));
  for (size_t k = 2; k < parts; ++k)
    facetsBefore[k] = facetsBefore[k - 1] + static_cast<uint32_t>(shares[k - 1]->own.size());
  EdgeBuilder& edges = shares[0]->edges;
  BothOf(
      static_cast<int>(parts),
      [&] {
        for (size_t k = 1; k < parts; ++k)
          edges.Append(std::move(shares[k]->edges), facetsBefore[k]);
      },
      [&] {
        for (size_t k = 1; k < parts; ++k) {
          Facets& own = shares[k]->own;
          mesh_.triangles.insert(mesh_.triangles.end(), own.begin(), own.end());
          Facets().swap(own);
        }
      });
  for (size_t k = 0; k < parts; ++k) {
    stats.facetsCulled += shares[k]->stats.facetsCulled;
    stats.facetsHidden += shares[k]->stats.facetsHidden;
    stats.patchesUnjittered += shares[k]->stats.patchesUnjittered;
  }
  return edges.Take();
}

// The outline counter-clockwise from the south-west corner, then a fan from the apex.
void BlockMesher::Fan(const Block& bk, std::span<const uint32_t> south,
                      std::span<const uint32_t> north, std::span<const uint32_t> west,
                      std::span<const uint32_t> east, Share& share) {
  std::vector<uint32_t>& ring = share.ring;
  ring.assign(south.begin(), south.end() - 1);
  ring.insert(ring.end(), east.begin(), east.end() - 1);
  ring.insert(ring.end(), north.rbegin(), north.rend() - 1);
  ring.insert(ring.end(), west.rbegin(), west.rend() - 1);
  const uint32_t ends[4] = {south.front(), south.back(), north.back(), north.front()};
  const size_t k = ring.size();
  const size_t a =
      static_cast<size_t>(std::find(ring.begin(), ring.end(), ends[bk.apex]) - ring.begin());
  for (size_t i = 1; i + 1 < k; ++i)
    share.builder.Tri(ring[a], ring[(a + i) % k], ring[(a + i + 1) % k]);
}

// A block with interior points: quads between them, and each side zipped to
// the facing row of interior points.
void BlockMesher::ConnectInterior(const Block& bk, const BlockVertices& bv, Share& share) {
  MeshBuilder& builder = share.builder;
  std::vector<uint32_t>& row = share.row;
  const int nu = bk.plan.nu, nv = bk.plan.nv, parity = bk.pu + bk.pv;
  auto inner = [&](int k, int l) {
    return bv.interiorFirst + static_cast<uint32_t>((l - 1) * (nu - 1) + (k - 1));
  };
  for (int l = 1; l + 1 < nv; ++l)
    for (int k = 1; k + 1 < nu; ++k)
      builder.Quad(inner(k, l), inner(k + 1, l), inner(k + 1, l + 1), inner(k, l + 1),
                   parity + k + l);
  row.clear();
  for (int k = 1; k < nu; ++k) row.push_back(inner(k, 1));
  builder.Zip(SideOf(bv, 0), row, 0, parity);
  row.clear();
  for (int k = 1; k < nu; ++k) row.push_back(inner(k, nv - 1));
  builder.Zip(SideOf(bv, 1), row, 0, parity + nv);
  row.clear();
  for (int l = 1; l < nv; ++l) row.push_back(inner(1, l));
  builder.Zip(SideOf(bv, 2), row, 1, parity);
  row.clear();
  for (int l = 1; l < nv; ++l) row.push_back(inner(nu - 1, l));
  builder.Zip(SideOf(bv, 3), row, 1, parity + nu);
}

void BlockMesher::ConnectBlock(size_t bi, FacetCull& cull, Share& share) {
  MeshBuilder& builder = share.builder;
  const Block& bk = layout_.blocks[bi];
  const BlockVertices& bv = vertices_[bi];
  const std::span<const uint32_t> south = SideOf(bv, 0), north = SideOf(bv, 1),
                                  west = SideOf(bv, 2), east = SideOf(bv, 3);
  const int parity = bk.pu + bk.pv;
  switch (bk.ring) {
    case Ring::ZipSouthNorth:
      return builder.Zip(south, north, 0, parity);
    case Ring::ZipWestEast:
      return builder.Zip(west, east, 1, parity);
    case Ring::Fan:
      return Fan(bk, south, north, west, east, share);
    case Ring::Grid:
      break;
  }
  if (bk.plan.nu == 1 && bk.plan.nv == 1)
    return builder.Quad(south[0], south[1], north[1], north[0], parity);
  const size_t firstFacet = builder.facets().size();
  ConnectInterior(bk, bv, share);
  // Jitter can, rarely, fold a facet over its neighbour in a long thin
  // strip. The block's facets must tile its outline exactly once; when
  // they do not, its interior goes back to the regular grid, which
  // always tiles (its edges keep their jitter, which only slides along them).
  if (jitter_ > 0 && !builder.TilesOutline(firstFacet, south, east, north, west)) {
    builder.facets().resize(firstFacet);
    const int nu = bk.plan.nu, nv = bk.plan.nv;
    for (int l = 1; l < nv; ++l)
      for (int k = 1; k < nu; ++k) {
        double u = bk.pu + static_cast<double>(bk.size) * k / nu;
        double v = bk.pv + static_cast<double>(bk.size) * l / nv;
        builder.Set(bv.interiorFirst + static_cast<uint32_t>((l - 1) * (nu - 1) + (k - 1)),
                    surface_.Evaluate(u, v), u, v);
      }
    cull.CodeVertices(mesh_, bv.interiorFirst,
                      bv.interiorFirst + static_cast<size_t>(nu - 1) * (nv - 1));
    ConnectInterior(bk, bv, share);
    ++share.stats.patchesUnjittered;
  }
}

}  // namespace penrelief::mesh
