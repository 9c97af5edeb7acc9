// Compiled as part of vtm.cpp. Local feature size from the poles of the
// control mesh.
#include "lfs.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <nanoflann.hpp>
#include <string>

#include "features.h"
#include "../util/format.h"
#include "../util/parallel.h"
#include "../util/vec3.h"

namespace vtm {

namespace lfs_detail {

using vtm_delaunay::kInfinite;
using vtm_delaunay::kNone;

constexpr double kInf = std::numeric_limits<double>::infinity();
// Memory per control sample: its point, the Delaunay (about 6.5 tets per
// point), poles and lfs values; for the error message only.
constexpr double kBytesPerControlSample = 400;

using vec3::cross;
using vec3::dot;

// Circumcenter of tet abcd, or false when the tet is too flat for it to mean
// anything. The centre is a + (|d0|^2 (d1 x d2) + |d1|^2 (d2 x d0) +
// |d2|^2 (d0 x d1)) / (2 d0 . (d1 x d2)) with d_i the edges from a. The
// rounding of the differences d_i is about eps * M / |d_i| relative (M the
// largest coordinate), and it moves the denominator by about that much
// times |d0||d1||d2|: when the denominator is not 10^4 times above that,
// the tet is flat up to rounding (e.g. four cocircular samples on a plane)
// and its centre is noise, or inf/NaN when exactly flat.
bool reliable_circumcenter(const double* a, const double* b, const double* c, const double* d,
                           double out[3]) {
  const double d0[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const double d1[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  const double d2[3] = {d[0] - a[0], d[1] - a[1], d[2] - a[2]};
  double c12[3], c20[3], c01[3];
  cross(d1, d2, c12);
  cross(d2, d0, c20);
  cross(d0, d1, c01);
  const double l0 = dot(d0, d0), l1 = dot(d1, d1), l2 = dot(d2, d2);
  const double den = 2 * dot(d0, c12);
  double m = 0;
  for (int k = 0; k < 3; ++k)
    m = std::max({m, std::abs(a[k]), std::abs(b[k]), std::abs(c[k]), std::abs(d[k])});
  const double shortest = std::sqrt(std::min({l0, l1, l2}));
  const double eps = std::numeric_limits<double>::epsilon();
  const double noise = 8 * eps * (1 + m / shortest) * std::sqrt(l0 * l1 * l2);
  if (!(std::abs(den) > 1e4 * 2 * noise)) return false;  // also catches NaN
  for (int k = 0; k < 3; ++k) out[k] = a[k] + (l0 * c12[k] + l1 * c20[k] + l2 * c01[k]) / den;
  return std::isfinite(out[0]) && std::isfinite(out[1]) && std::isfinite(out[2]);
}

}  // namespace lfs_detail

// Named (not anonymous) because LocalFeatureSize::Tree holds them.
namespace lfs_detail {

// The kd-tree's view of the poles: a raw buffer, so that moving the owning
// vector (which keeps its buffer) leaves the tree valid.
struct PoleCloud {
  const double* xyz = nullptr;
  size_t n = 0;
  size_t kdtree_get_point_count() const { return n; }
  double kdtree_get_pt(uint32_t i, size_t d) const { return xyz[3 * size_t(i) + d]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};
using PoleTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PoleCloud>, PoleCloud,
                                        3, uint32_t>;

}  // namespace lfs_detail

std::vector<double> compute_poles(const vtm_delaunay::Delaunay& dt, const double* xyz,
                                  const std::function<bool(const uint32_t*)>& keep) {
  using namespace lfs_detail;
  const size_t nv = dt.num_vertices();
  const uint32_t slots = uint32_t(dt.num_tet_slots());
  auto P = [&](uint32_t v) { return xyz + 3 * size_t(v); };

  // Pass 1, over all tets at once (cheaper than one ring walk per vertex):
  // each vertex's farthest circumcenter, and the outward normals of the hull
  // facets around hull vertices.
  std::vector<double> far2(nv, -1.0);
  std::vector<uint32_t> first(nv, kNone);
  std::vector<double> hull_normal(3 * nv, 0.0);
  std::vector<uint8_t> on_hull(nv, 0);
  double centroid[3] = {0, 0, 0};
  size_t used = 0;
  for (uint32_t x = 0; x < nv; ++x)
    if (dt.duplicate_of(x) == x) {
      for (int d = 0; d < 3; ++d) centroid[d] += P(x)[d];
      ++used;
    }
  for (double& c : centroid) c /= double(std::max<size_t>(used, 1));
  double cc[3];
  for (uint32_t t = 0; t < slots; ++t) {
    if (dt.is_free(t)) continue;
    const auto v = dt.tet_vertices(t);
    int inf = -1;
    for (int i = 0; i < 4; ++i)
      if (v[i] == kInfinite) inf = i;
    if (inf >= 0) {
      // Ghost tet: its finite facet is a hull facet. Orient its normal away
      // from the finite tet behind it, whatever the kernel's convention.
      uint32_t f[3], k = 0;
      for (int i = 0; i < 4; ++i)
        if (i != inf) f[k++] = v[i];
      const double u[3] = {P(f[1])[0] - P(f[0])[0], P(f[1])[1] - P(f[0])[1],
                           P(f[1])[2] - P(f[0])[2]};
      const double w[3] = {P(f[2])[0] - P(f[0])[0], P(f[2])[1] - P(f[0])[1],
                           P(f[2])[2] - P(f[0])[2]};
      double n[3];
      cross(u, w, n);
      const uint32_t ref = dt.tet_neighbor_ref(t, inf);
      const uint32_t behind = dt.tet_vertex(ref >> 2, int(ref & 3));
      const double back[3] = {P(behind)[0] - P(f[0])[0], P(behind)[1] - P(f[0])[1],
                              P(behind)[2] - P(f[0])[2]};
      const double sign = dot(n, back) > 0 ? -1.0 : 1.0;
      for (uint32_t x : f) {
        on_hull[x] = 1;
        for (int d = 0; d < 3; ++d) hull_normal[3 * x + d] += sign * n[d];
      }
      continue;
    }
    if (!reliable_circumcenter(P(v[0]), P(v[1]), P(v[2]), P(v[3]), cc)) {
      // Flat up to rounding. The kernel makes no flat tet, so the exact
      // circumsphere is huge and empty: nearly a half-space with every sample
      // on one side. The tet lies on the convex hull up to rounding, and so
      // do its vertices: their first pole is at infinity, away from the rest
      // of the samples. (Counting them as ordinary vertices would make the
      // small circumcenters near the surface their "farthest" pole.)
      double n[3] = {0, 0, 0}, best = -1;
      for (int i = 0; i < 4; ++i) {
        const double* a = P(v[i]);
        const double* b = P(v[(i + 1) % 4]);
        const double* c = P(v[(i + 2) % 4]);
        const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
        const double w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
        double m[3];
        cross(u, w, m);
        if (dot(m, m) > best) {
          best = dot(m, m);
          std::copy(m, m + 3, n);
        }
      }
      const double out[3] = {P(v[0])[0] - centroid[0], P(v[0])[1] - centroid[1],
                             P(v[0])[2] - centroid[2]};
      const double sign = dot(n, out) < 0 ? -1.0 : 1.0;
      for (uint32_t x : v) {
        on_hull[x] = 1;
        for (int d = 0; d < 3; ++d) hull_normal[3 * x + d] += sign * n[d];
      }
      continue;
    }
    for (uint32_t x : v) {
      const double* p = P(x);
      const double r[3] = {cc[0] - p[0], cc[1] - p[1], cc[2] - p[2]};
      const double r2 = dot(r, r);
      if (r2 > far2[x]) {
        far2[x] = r2;
        first[x] = t;
      }
    }
  }

  // The first pole's direction: the hull normal (pole at infinity), else
  // towards the farthest circumcenter.
  std::vector<double> dir(3 * nv, 0.0);
  for (uint32_t x = 0; x < nv; ++x) {
    if (on_hull[x]) {
      for (int d = 0; d < 3; ++d) dir[3 * x + d] = hull_normal[3 * x + d];
      first[x] = kNone;  // at infinity: not stored
    } else if (first[x] != kNone) {
      const auto v = dt.tet_vertices(first[x]);
      reliable_circumcenter(P(v[0]), P(v[1]), P(v[2]), P(v[3]), cc);
      for (int d = 0; d < 3; ++d) dir[3 * x + d] = cc[d] - P(x)[d];
    }
  }

  // Pass 2: the farthest circumcenter on the other side of the tangent plane.
  std::vector<double> far2b(nv, -1.0);
  std::vector<uint32_t> second(nv, kNone);
  for (uint32_t t = 0; t < slots; ++t) {
    if (!dt.is_finite(t)) continue;
    const auto v = dt.tet_vertices(t);
    if (!reliable_circumcenter(P(v[0]), P(v[1]), P(v[2]), P(v[3]), cc)) continue;
    for (uint32_t x : v) {
      const double* p = P(x);
      const double r[3] = {cc[0] - p[0], cc[1] - p[1], cc[2] - p[2]};
      if (!(dot(r, &dir[3 * x]) < 0)) continue;
      const double r2 = dot(r, r);
      if (r2 > far2b[x]) {
        far2b[x] = r2;
        second[x] = t;
      }
    }
  }

  // Each pole tet once, in slot order.
  std::vector<uint8_t> is_pole(slots, 0);
  for (uint32_t x = 0; x < nv; ++x) {
    if (first[x] != kNone) is_pole[first[x]] = 1;
    if (second[x] != kNone) is_pole[second[x]] = 1;
  }
  std::vector<double> poles;
  for (uint32_t t = 0; t < slots; ++t) {
    if (!is_pole[t]) continue;
    const auto v = dt.tet_vertices(t);
    if (keep && !keep(v.data())) continue;
    reliable_circumcenter(P(v[0]), P(v[1]), P(v[2]), P(v[3]), cc);
    poles.insert(poles.end(), cc, cc + 3);
  }
  return poles;
}

struct LocalFeatureSize::Tree {
  lfs_detail::PoleCloud cloud;
  lfs_detail::PoleTree index;
  Tree(const double* xyz, size_t n)
      : cloud{xyz, n}, index(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(12)) {}
};

LocalFeatureSize::LocalFeatureSize() = default;
LocalFeatureSize::~LocalFeatureSize() = default;
LocalFeatureSize::LocalFeatureSize(LocalFeatureSize&&) noexcept = default;
LocalFeatureSize& LocalFeatureSize::operator=(LocalFeatureSize&&) noexcept = default;

double LocalFeatureSize::operator()(const double p[3]) const {
  if (!tree_ || tree_->cloud.n == 0) return fallback_;
  uint32_t index;
  double d2;
  nanoflann::KNNResultSet<double, uint32_t> result(1);
  result.init(&index, &d2);
  tree_->index.findNeighbors(result, p, nanoflann::SearchParams());
  return std::sqrt(d2);
}

void LocalFeatureSize::evaluate(const double* xyz, size_t n, double* out, int threads) const {
  // Independent queries, each writing its own output.
  parallel_for(n, threads_or_all(threads), 4096, [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) out[i] = (*this)(xyz + 3 * i);
  });
}

namespace lfs_detail {

// The control samples for given per-triangle spacings (kInf = none), with
// the ranges that say which samples belong to which edge and triangle.
struct ControlSamples {
  std::vector<double> xyz;
  std::vector<size_t> edge_begin, tri_begin;  // num_edges + 1, num_triangles + 1
};

// A deterministic offset in [-1/4, 1/4) for sample i of element e: regular
// grids of coplanar samples are cocircular everywhere, which makes the
// Delaunay kernel fall back to exact arithmetic and symbolic perturbation
// (5x slower on a planar grid) and gives only flat tets there. Moving each
// sample by up to a quarter of its piece, within its edge or triangle,
// removes that at no cost in quality.
double jitter(uint64_t salt, uint64_t e, uint64_t i) {
  uint64_t z = salt * 0x9E3779B97F4A7C15ull + e * 0xBF58476D1CE4E5B9ull + i * 0x94D049BB133111EBull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return double(z >> 11) * 0x1.0p-53 * 0.5 - 0.25;
}

// The spacing of edge e: the finer of its sides' (kInf = none).
double edge_spacing(const EdgeAdjacency& adj, const std::vector<double>& spacing, size_t e) {
  double h = spacing[adj.edge_faces[2 * e]];
  if (adj.edge_faces[2 * e + 1] != kNoFace) h = std::min(h, spacing[adj.edge_faces[2 * e + 1]]);
  return h;
}

// An upper bound of the samples make_control_samples would add for these
// spacings (in double: a bad coordinate can make it astronomic), and the
// triangle adding the most (its edges' samples counted on both sides).
double projected_samples(const Surface& s, const EdgeAdjacency& adj,
                         const std::vector<double>& spacing, size_t& worst) {
  std::vector<double> per_face(s.num_triangles(), 0.0);
  double total = 0;
  for (size_t e = 0; e < adj.num_edges(); ++e) {
    const double h = edge_spacing(adj, spacing, e);
    if (h == kInf) continue;
    const double k = std::ceil(vec3::distance(&s.points[3 * size_t(adj.edges[2 * e])],
                                              &s.points[3 * size_t(adj.edges[2 * e + 1])]) /
                               h);
    total += k;
    for (int side = 0; side < 2; ++side)
      if (adj.edge_faces[2 * e + side] != kNoFace) per_face[adj.edge_faces[2 * e + side]] += k;
  }
  auto P = [&](uint32_t v) { return &s.points[3 * size_t(v)]; };
  for (size_t f = 0; f < s.num_triangles(); ++f) {
    if (spacing[f] == kInf) continue;
    const uint32_t* tv = &s.triangles[3 * f];
    double n[3], u[3], w[3];
    vec3::sub(P(tv[1]), P(tv[0]), u);
    vec3::sub(P(tv[2]), P(tv[0]), w);
    cross(u, w, n);
    const double base =
        std::max({vec3::distance(P(tv[0]), P(tv[1])), vec3::distance(P(tv[1]), P(tv[2])),
                  vec3::distance(P(tv[2]), P(tv[0]))});
    // Rows times pieces per row is at most (height / h + 1)(base / h + 1),
    // and height * base is |n|, twice the area.
    const double h = spacing[f];
    const double inside = vec3::norm(n) / (h * h) + 2 * base / h + 1;
    total += inside;
    per_face[f] += inside;
  }
  worst = size_t(std::max_element(per_face.begin(), per_face.end()) - per_face.begin());
  return total;
}

// Error(BadInput) for a sampling over the cap: says how many samples, how
// much memory, and which triangle asks for them, against the median edge.
[[noreturn]] void refuse_samples(const Surface& s, const EdgeAdjacency& adj, double projected,
                                 size_t cap, size_t worst) {
  std::vector<double> lengths(adj.num_edges());
  for (size_t e = 0; e < adj.num_edges(); ++e)
    lengths[e] = vec3::distance(&s.points[3 * size_t(adj.edges[2 * e])],
                                &s.points[3 * size_t(adj.edges[2 * e + 1])]);
  std::nth_element(lengths.begin(), lengths.begin() + lengths.size() / 2, lengths.end());
  const double median = lengths.empty() ? 0 : lengths[lengths.size() / 2];
  const uint32_t* tv = &s.triangles[3 * worst];
  double longest = 0;
  uint32_t far = tv[0];  // the corner farthest from the others
  double far_sum = -1;
  for (int k = 0; k < 3; ++k) {
    const double* p = &s.points[3 * size_t(tv[k])];
    const double d1 = vec3::distance(p, &s.points[3 * size_t(tv[(k + 1) % 3])]);
    const double d2 = vec3::distance(p, &s.points[3 * size_t(tv[(k + 2) % 3])]);
    longest = std::max(longest, d1);
    if (d1 + d2 > far_sum) {
      far_sum = d1 + d2;
      far = tv[k];
    }
  }
  const double* p = &s.points[3 * size_t(far)];
  throw Error(Error::Code::BadInput,
              format("local feature size: the surface would need about %.3g control samples "
                     "(about %.3g GB), more than the cap of %zu: its triangles differ too much "
                     "in size (triangle %zu has an edge of length %.6g, the median edge is "
                     "%.6g); is a coordinate wrong? (vertex %u of that triangle is at "
                     "%.17g %.17g %.17g)",
                     projected, projected * kBytesPerControlSample * 1e-9, cap, worst, longest,
                     median, far, p[0], p[1], p[2]));
}

void make_control_samples(const Surface& s, const EdgeAdjacency& adj,
                          const std::vector<double>& spacing, ControlSamples& out) {
  const size_t ne = adj.num_edges(), nt = s.num_triangles();
  out.xyz.assign(s.points.begin(), s.points.end());
  auto P = [&](uint32_t v) { return &s.points[3 * size_t(v)]; };
  // Edges: k pieces at most h apart, h the finer spacing of the two sides,
  // from the smaller vertex index so that both sides agree.
  out.edge_begin.resize(ne + 1);
  for (size_t e = 0; e < ne; ++e) {
    out.edge_begin[e] = out.xyz.size() / 3;
    const double h = edge_spacing(adj, spacing, e);
    if (h == kInf) continue;
    const double* a = P(adj.edges[2 * e]);
    const double* b = P(adj.edges[2 * e + 1]);
    const double len = std::sqrt((b[0] - a[0]) * (b[0] - a[0]) + (b[1] - a[1]) * (b[1] - a[1]) +
                                 (b[2] - a[2]) * (b[2] - a[2]));
    const size_t k = size_t(std::ceil(len / h));
    for (size_t i = 1; i < k; ++i) {
      const double t = (double(i) + jitter(1, e, i)) / double(k);
      for (int d = 0; d < 3; ++d) out.xyz.push_back(a[d] + t * (b[d] - a[d]));
    }
  }
  out.edge_begin[ne] = out.xyz.size() / 3;
  // Insides: rows parallel to the longest edge bc, from bc towards a, each
  // cut into pieces at most h long; the row ends lie on the other two edges,
  // which have their own samples.
  out.tri_begin.resize(nt + 1);
  for (size_t f = 0; f < nt; ++f) {
    out.tri_begin[f] = out.xyz.size() / 3;
    const double h = spacing[f];
    if (h == kInf) continue;
    const uint32_t* tv = &s.triangles[3 * f];
    double len2[3];
    for (int k = 0; k < 3; ++k) {
      const double* p = P(tv[(k + 1) % 3]);
      const double* q = P(tv[(k + 2) % 3]);
      len2[k] = (q[0] - p[0]) * (q[0] - p[0]) + (q[1] - p[1]) * (q[1] - p[1]) +
                (q[2] - p[2]) * (q[2] - p[2]);
    }
    const int ka =
        int(std::max_element(len2, len2 + 3) - len2);  // the corner opposite the longest edge
    const double* a = P(tv[ka]);
    const double* b = P(tv[(ka + 1) % 3]);
    const double* c = P(tv[(ka + 2) % 3]);
    const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    double n[3];
    cross(u, w, n);
    const double base = std::sqrt(len2[ka]);
    if (!(base > 0)) continue;
    const double height = std::sqrt(dot(n, n)) / base;
    const size_t rows = size_t(std::ceil(height / h));
    for (size_t r = 1; r < rows; ++r) {
      const double tau = (double(r) + jitter(2, f, r)) / double(rows);  // 0 at bc, 1 at a
      double p[3], q[3];
      for (int d = 0; d < 3; ++d) {
        p[d] = b[d] + tau * (a[d] - b[d]);
        q[d] = c[d] + tau * (a[d] - c[d]);
      }
      const size_t m = size_t(std::ceil((1 - tau) * base / h));
      for (size_t j = 1; j < m; ++j) {
        const double t = (double(j) + jitter(3, f, r * m + j)) / double(m);
        for (int d = 0; d < 3; ++d) out.xyz.push_back(p[d] + t * (q[d] - p[d]));
      }
    }
  }
  out.tri_begin[nt] = out.xyz.size() / 3;
}

// The medial sheets of the creases (see LocalFeatureSize::build): which
// smooth patch each face is on, which patches share a vertex, and the
// faces each control sample lies on.
class CreaseSheets {
 public:
  CreaseSheets(const Surface& s, const EdgeAdjacency& adj, const std::vector<uint8_t>& is_crease,
               const std::vector<double>& normal)
      : s_(s), adj_(adj), patch_(s.num_triangles(), kNone) {
    const size_t nt = s.num_triangles(), nv = s.num_vertices();
    // Patches: faces flooded across the manifold edges that are no crease.
    std::vector<uint32_t> stack;
    uint32_t patches = 0;
    for (size_t f0 = 0; f0 < nt; ++f0) {
      if (patch_[f0] != kNone) continue;
      patch_[f0] = patches;
      stack.assign(1, uint32_t(f0));
      while (!stack.empty()) {
        const uint32_t f = stack.back();
        stack.pop_back();
        for (int k = 0; k < 3; ++k) {
          const uint32_t e = adj.face_edges[3 * size_t(f) + size_t(k)];
          if (!adj.manifold[e] || is_crease[e]) continue;
          const uint32_t g =
              adj.edge_faces[2 * e] == f ? adj.edge_faces[2 * e + 1] : adj.edge_faces[2 * e];
          if (patch_[g] == kNone) {
            patch_[g] = patches;
            stack.push_back(g);
          }
        }
      }
      ++patches;
    }
    // Faces around each vertex, as compressed rows.
    vertex_first_.assign(nv + 1, 0);
    for (uint32_t v : s.triangles) ++vertex_first_[v + 1];
    for (size_t v = 0; v < nv; ++v) vertex_first_[v + 1] += vertex_first_[v];
    vertex_faces_.resize(s.triangles.size());
    std::vector<uint32_t> fill(vertex_first_.begin(), vertex_first_.end() - 1);
    for (size_t f = 0; f < nt; ++f)
      for (int k = 0; k < 3; ++k)
        vertex_faces_[fill[s.triangles[3 * f + size_t(k)]]++] = uint32_t(f);
    // Patches that share a vertex, as sorted keys (p << 32 | q, p < q).
    std::vector<uint32_t> around;
    for (size_t v = 0; v < nv; ++v) {
      around.clear();
      for (uint32_t i = vertex_first_[v]; i < vertex_first_[v + 1]; ++i)
        around.push_back(patch_[vertex_faces_[i]]);
      std::sort(around.begin(), around.end());
      around.erase(std::unique(around.begin(), around.end()), around.end());
      for (size_t i = 0; i < around.size(); ++i)
        for (size_t j = i + 1; j < around.size(); ++j)
          touching_.push_back(uint64_t(around[i]) << 32 | around[j]);
    }
    std::sort(touching_.begin(), touching_.end());
    touching_.erase(std::unique(touching_.begin(), touching_.end()), touching_.end());
    unit_normal_.resize(normal.size());
    for (size_t f = 0; f < nt; ++f) {
      const double* n = &normal[3 * f];
      const double l = std::sqrt(dot(n, n));
      for (int k = 0; k < 3; ++k) unit_normal_[3 * f + size_t(k)] = l > 0 ? n[k] / l : 0.0;
    }
  }

  // True unless the tet of control samples v (indices into cs) is a ball
  // that only the creases make: its samples on two or more patches, all
  // sharing a vertex, none of their faces facing another.
  bool keep(const uint32_t* v, const ControlSamples& cs) const {
    uint32_t faces[64];
    size_t count = 0;
    for (int i = 0; i < 4; ++i) count = faces_of(v[i], cs, faces, count, 64);
    bool several = false;
    for (size_t i = 1; i < count && !several; ++i) several = patch_[faces[i]] != patch_[faces[0]];
    if (!several) return true;
    for (size_t i = 0; i < count; ++i)
      for (size_t j = i + 1; j < count; ++j) {
        const uint32_t p = patch_[faces[i]], q = patch_[faces[j]];
        if (p == q) continue;
        const uint64_t key = p < q ? uint64_t(p) << 32 | q : uint64_t(q) << 32 | p;
        if (!std::binary_search(touching_.begin(), touching_.end(), key)) return true;
        if (dot(&unit_normal_[3 * size_t(faces[i])], &unit_normal_[3 * size_t(faces[j])]) <=
            kFacing)
          return true;
      }
    return false;
  }

 private:
  // Faces facing each other: normals at least 120 degrees apart.
  static constexpr double kFacing = -0.5;

  // Appends the faces sample i lies on (a vertex's, an edge's two, or one
  // triangle) to out[count ..), at most `room` in all; the new count.
  size_t faces_of(uint32_t i, const ControlSamples& cs, uint32_t* out, size_t count,
                  size_t room) const {
    const size_t nv = s_.num_vertices();
    if (i < nv) {
      for (uint32_t k = vertex_first_[i]; k < vertex_first_[i + 1] && count < room; ++k)
        out[count++] = vertex_faces_[k];
      return count;
    }
    if (i < cs.edge_begin.back()) {
      const size_t e =
          size_t(std::upper_bound(cs.edge_begin.begin(), cs.edge_begin.end(), size_t(i)) -
                 cs.edge_begin.begin()) -
          1;
      for (int k = 0; k < 2 && count < room; ++k)
        if (adj_.edge_faces[2 * e + size_t(k)] != kNoFace)
          out[count++] = adj_.edge_faces[2 * e + size_t(k)];
      return count;
    }
    const size_t f = size_t(std::upper_bound(cs.tri_begin.begin(), cs.tri_begin.end(), size_t(i)) -
                            cs.tri_begin.begin()) -
                     1;
    if (count < room) out[count++] = uint32_t(f);
    return count;
  }

  const Surface& s_;
  const EdgeAdjacency& adj_;
  std::vector<uint32_t> patch_, vertex_first_, vertex_faces_;
  std::vector<uint64_t> touching_;
  std::vector<double> unit_normal_;
};

}  // namespace lfs_detail

void LocalFeatureSize::build(const Surface& s, const LfsOptions& options) {
  using namespace lfs_detail;
  const size_t nt = s.num_triangles(), nv = s.num_vertices();
  double lo[3] = {kInf, kInf, kInf}, hi[3] = {-kInf, -kInf, -kInf};
  for (size_t i = 0; i < nv; ++i)
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], s.points[3 * i + d]);
      hi[d] = std::max(hi[d], s.points[3 * i + d]);
    }
  fallback_ = nv ? std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                             (hi[2] - lo[2]) * (hi[2] - lo[2]))
                 : 0.0;

  const EdgeAdjacency adj = edge_adjacency(s);
  std::vector<double> longest(nt, 0.0), normal(3 * nt);
  double area = 0;
  for (size_t f = 0; f < nt; ++f) {
    const uint32_t* tv = &s.triangles[3 * f];
    const double* a = &s.points[3 * size_t(tv[0])];
    const double* b = &s.points[3 * size_t(tv[1])];
    const double* c = &s.points[3 * size_t(tv[2])];
    const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const double x[3] = {c[0] - b[0], c[1] - b[1], c[2] - b[2]};
    double n[3];
    cross(u, w, n);
    area += 0.5 * std::sqrt(dot(n, n));
    longest[f] = std::sqrt(std::max({dot(u, u), dot(w, w), dot(x, x)}));
    std::copy(n, n + 3, &normal[3 * f]);
  }
  // The largest dihedral angle (between face normals) over each triangle's
  // smooth edges, those that are not creases. Sampling a triangle at h
  // finer than 2 * angle * lfs would resolve its facet edges instead of the
  // smooth shape they approximate: the poles of samples near an edge of
  // angle theta lie ~h / theta deep, so the rule below keeps them >= 2 lfs.
  // The sharp edges: the given creases, else those above the angle.
  const double crease_angle = options.feature_angle_degrees * 3.141592653589793 / 180.0;
  std::vector<uint8_t> is_crease(adj.num_edges(), 0);
  if (options.creases)
    for (uint32_t e : edge_indices(adj, *options.creases)) is_crease[e] = 1;
  std::vector<double> bend(nt, 0.0);
  for (size_t e = 0; e < adj.num_edges(); ++e) {
    if (!adj.manifold[e]) continue;
    const uint32_t f = adj.edge_faces[2 * e], g = adj.edge_faces[2 * e + 1];
    double c[3];
    cross(&normal[3 * f], &normal[3 * g], c);
    const double angle = std::atan2(std::sqrt(dot(c, c)), dot(&normal[3 * f], &normal[3 * g]));
    if (options.creases ? is_crease[e] != 0 : crease_angle > 0 && angle > crease_angle) continue;
    bend[f] = std::max(bend[f], angle);
    bend[g] = std::max(bend[g], angle);
  }
  const double floor_spacing =
      options.max_samples > 0 ? std::sqrt(area / double(options.max_samples)) : 0.0;

  std::unique_ptr<CreaseSheets> sheets;
  if (options.creases && !options.creases->empty())
    sheets.reset(new CreaseSheets(s, adj, is_crease, normal));

  std::vector<double> spacing(nt, kInf);
  ControlSamples cs, last;
  std::vector<double> values;
  rounds_ = 0;
  if (options.cancel) control_.set_interrupt([c = options.cancel] { c->poll(); });
  for (int round = 0;; ++round) {
    poll(options.cancel);
    size_t worst = 0;
    const double projected = projected_samples(s, adj, spacing, worst);
    if (!(projected <= double(options.max_control_samples)))
      refuse_samples(s, adj, projected, options.max_control_samples, worst);
    make_control_samples(s, adj, spacing, cs);
    // The samples of the last round again (the new spacings were too close
    // to the old to change them): the same lfs, so the same spacings, and
    // that round would end the loop having changed nothing. (bunny00: its
    // 4th round, 0.16 s.)
    if (round > 0 && cs.xyz == last.xyz && cs.tri_begin == last.tri_begin &&
        cs.edge_begin == last.edge_begin)
      break;
    const size_t n = cs.xyz.size() / 3;
    try {
      vtm_delaunay::Options o;
      o.threads = threads_or_all(options.threads);  // the same tets on any count
      control_.build(cs.xyz.data(), n, o);
    } catch (const vtm_delaunay::Error& e) {
      throw Error(Error::Code::BadInput, std::string("local feature size: ") + e.what());
    }
    poll(options.cancel);
    poles_ = sheets ? compute_poles(control_, cs.xyz.data(),
                                    [&](const uint32_t* v) { return sheets->keep(v, cs); })
                    : compute_poles(control_, cs.xyz.data());
    poll(options.cancel);
    tree_.reset(new Tree(poles_.data(), poles_.size() / 3));
    sample_lfs_.resize(n);
    evaluate(cs.xyz.data(), n, sample_lfs_.data(), options.threads);
    rounds_ = round + 1;
    if (round >= options.max_rounds) break;
    last = cs;

    // The next spacing of each triangle, from the median lfs at its samples.
    bool changed = false;
    for (size_t f = 0; f < nt; ++f) {
      values.clear();
      for (int k = 0; k < 3; ++k) {
        values.push_back(sample_lfs_[s.triangles[3 * f + k]]);
        const uint32_t e = adj.face_edges[3 * f + k];
        for (size_t i = cs.edge_begin[e]; i < cs.edge_begin[e + 1]; ++i)
          values.push_back(sample_lfs_[i]);
      }
      for (size_t i = cs.tri_begin[f]; i < cs.tri_begin[f + 1]; ++i)
        values.push_back(sample_lfs_[i]);
      auto mid = values.begin() + values.size() / 2;
      std::nth_element(values.begin(), mid, values.end());
      const double h = std::max({options.kappa * *mid, 6 * bend[f] * *mid, floor_spacing});
      if (longest[f] > h && h < 0.8 * spacing[f]) {
        spacing[f] = h;
        changed = true;
      }
    }
    if (!changed) break;
  }
  control_.set_interrupt(nullptr);  // the Canceller lives no longer than the build
  samples_.swap(cs.xyz);
}

}  // namespace vtm
