// Compiled as part of vtm.cpp. Tetrahedron shape measures, mesh validity and
// the quality report (quality.h).
#include "quality.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <map>

#include "../../delaunay/predicates.h"
#include "../domain/aabb_tree.h"
#include "../util/vec3.h"
#include "../util/format.h"

namespace vtm {

// A named namespace: vtm.cpp is one translation unit, and the anonymous
// namespaces of its included files would be shared.
namespace quality_detail {

constexpr double kPi = 3.14159265358979323846;

using vec3::cross;
using vec3::dot;
using vec3::norm;
using vec3::sub;

// The outward facets of a positively oriented tet (v0, v1, v2, v3): facet k
// is opposite vertex k, counterclockwise seen from outside.
constexpr int kFacet[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};

// Twice the area of the triangle (a, b, c).
inline double twice_area(const double* a, const double* b, const double* c) {
  double u[3], v[3], n[3];
  sub(b, a, u);
  sub(c, a, v);
  cross(u, v, n);
  return norm(n);
}

// A facet of a tet, keyed by its sorted vertices. `odd` is the parity of the
// permutation from the outward order to the sorted one, so the two tets of
// an interior facet have different parities exactly when they lie on
// opposite sides of it.
struct FacetKey {
  uint32_t v[3];
  uint32_t tet;
  uint8_t facet;  // 0..3, the local facet (opposite vertex)
  uint8_t odd;
};

inline bool facet_less(const FacetKey& a, const FacetKey& b) {
  if (a.v[0] != b.v[0]) return a.v[0] < b.v[0];
  if (a.v[1] != b.v[1]) return a.v[1] < b.v[1];
  if (a.v[2] != b.v[2]) return a.v[2] < b.v[2];
  if (a.tet != b.tet) return a.tet < b.tet;
  return a.facet < b.facet;  // only for tets with a repeated vertex
}
inline bool same_facet(const FacetKey& a, const FacetKey& b) {
  return a.v[0] == b.v[0] && a.v[1] == b.v[1] && a.v[2] == b.v[2];
}

// Sorts 3 indices; returns the parity of the permutation (1 when odd).
inline uint8_t sort3(uint32_t* v) {
  uint8_t odd = 0;
  if (v[0] > v[1]) std::swap(v[0], v[1]), odd ^= 1;
  if (v[1] > v[2]) std::swap(v[1], v[2]), odd ^= 1;
  if (v[0] > v[1]) std::swap(v[0], v[1]), odd ^= 1;
  return odd;
}

// All 4 facets of every tet in facet_less order, so that equal facets are
// adjacent: a counting sort on the smallest vertex, then a sort of each
// (small) bucket. Requires valid vertex indices.
std::vector<FacetKey> sorted_facets(const TetMesh& m) {
  const size_t nt = m.num_tets(), nv = m.num_vertices();
  std::vector<FacetKey> keys(4 * nt);
  std::vector<size_t> start(nv + 1, 0);
  for (size_t t = 0; t < nt; ++t)
    for (int k = 0; k < 4; ++k) {
      FacetKey& key = keys[4 * t + k];
      for (int i = 0; i < 3; ++i) key.v[i] = m.tets[4 * t + kFacet[k][i]];
      key.tet = uint32_t(t);
      key.facet = uint8_t(k);
      key.odd = sort3(key.v);
      ++start[size_t(key.v[0]) + 1];
    }
  for (size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  std::vector<FacetKey> f(keys.size());
  for (const FacetKey& key : keys) f[start[key.v[0]]++] = key;  // start[v] ends at bucket v's end
  size_t begin = 0;
  for (size_t v = 0; v < nv; ++v) {
    std::sort(f.begin() + begin, f.begin() + start[v], facet_less);
    begin = start[v];
  }
  return f;
}

// The boundary from sorted facets: the outward triangles of the facets in
// exactly one tet, ordered by (tet, local facet).
std::vector<uint32_t> boundary_from(const TetMesh& m, const std::vector<FacetKey>& f) {
  std::vector<uint32_t> codes;  // 4 * tet + facet
  for (size_t i = 0; i < f.size();) {
    size_t j = i + 1;
    while (j < f.size() && same_facet(f[i], f[j])) ++j;
    if (j - i == 1) codes.push_back(4 * f[i].tet + f[i].facet);
    i = j;
  }
  std::sort(codes.begin(), codes.end());
  std::vector<uint32_t> tris(3 * codes.size());
  for (size_t i = 0; i < codes.size(); ++i) {
    const size_t t = codes[i] / 4;
    const int k = int(codes[i] % 4);
    for (int c = 0; c < 3; ++c) tris[3 * i + c] = m.tets[4 * t + kFacet[k][c]];
  }
  return tris;
}

// The label of tet t (0 when tet_refs is empty or of the wrong size).
inline int tet_label(const TetMesh& m, size_t t) {
  return m.tet_refs.size() == m.num_tets() ? m.tet_refs[t] : 0;
}

// True when tet_refs gives the tets two or more distinct labels: the mesh
// has several materials (regions).
bool several_labels(const TetMesh& m) {
  if (m.tet_refs.size() != m.num_tets()) return false;
  for (int r : m.tet_refs)
    if (r != m.tet_refs[0]) return true;
  return false;
}

// A region triangle: the facet code 4 * tet + local facet, its ref, and the
// labels on its two sides (`outside` for a boundary facet).
struct RegionFacet {
  uint32_t code;
  int ref, label, other;
  bool outside;
};

// The region triangles from sorted facets: the facets in exactly one tet
// (outward of it, ref boundary_ref of its label) and those of two tets of
// different labels (a face of the tet of the larger label, ref
// interface_ref), ordered by (tet, local facet). Facets in more than two
// tets are left out. both_sides: each interface facet once per side, as a
// face of each of its two tets (the regions' own boundaries).
std::vector<RegionFacet> region_facets(const TetMesh& m, const std::vector<FacetKey>& f,
                                       bool both_sides = false) {
  std::vector<RegionFacet> r;
  for (size_t i = 0; i < f.size();) {
    size_t j = i + 1;
    while (j < f.size() && same_facet(f[i], f[j])) ++j;
    if (j - i == 1) {
      const int a = tet_label(m, f[i].tet);
      r.push_back({4 * f[i].tet + f[i].facet, boundary_ref(a), a, 0, true});
    } else if (j - i == 2) {
      const int a = tet_label(m, f[i].tet), b = tet_label(m, f[i + 1].tet);
      for (int side = 0; side < 2 && a != b; ++side) {
        const FacetKey& k = f[i + size_t(side)];
        const int own = side ? b : a, other = side ? a : b;
        if (both_sides || own > other)
          r.push_back({4 * k.tet + k.facet, interface_ref(a, b), own, other, false});
      }
    }
    i = j;
  }
  std::sort(r.begin(), r.end(),
            [](const RegionFacet& x, const RegionFacet& y) { return x.code < y.code; });
  return r;
}

// The 3 vertex indices of a facet code, outward of its tet.
inline void facet_vertices(const TetMesh& m, uint32_t code, uint32_t* v) {
  const size_t t = code / 4;
  const int k = int(code % 4);
  for (int c = 0; c < 3; ++c) v[c] = m.tets[4 * t + kFacet[k][c]];
}

std::vector<uint32_t> triangles_of(const TetMesh& m, const std::vector<RegionFacet>& r) {
  std::vector<uint32_t> tris(3 * r.size());
  for (size_t i = 0; i < r.size(); ++i) facet_vertices(m, r[i].code, &tris[3 * i]);
  return tris;
}

// What a region facet separates, for messages: "the boundary of material
// 2", "the interface between materials 1 and 2".
std::string region_facet_name(const RegionFacet& r) {
  if (r.outside) return format("the boundary of material %d", r.label);
  return format("the interface between materials %d and %d", std::min(r.label, r.other),
                std::max(r.label, r.other));
}

// Problems grouped by kind: at most `max` messages of each kind are kept,
// the rest counted.
class Problems {
 public:
  explicit Problems(size_t max) : max_(max) {}
  void add(const std::string& kind, const std::string& message) {
    size_t& n = count_[kind];
    if (n++ < max_) list_.push_back(message);
  }
  size_t count(const char* kind) const {
    auto it = count_.find(kind);
    return it == count_.end() ? 0 : it->second;
  }
  std::vector<std::string> finish() {
    for (const auto& kc : count_)
      if (kc.second > max_)
        list_.push_back(
            format("... and %zu more of the kind: %s", kc.second - max_, kc.first.c_str()));
    return std::move(list_);
  }

 private:
  size_t max_;
  std::map<std::string, size_t> count_;
  std::vector<std::string> list_;
};

// Array sizes and indices; returns false when an index is out of range (or
// an array has a wrong size), so geometry must not be looked at.
bool check_indices(const TetMesh& m, Problems& p) {
  bool ok = true;
  if (m.points.size() % 3 != 0) {
    p.add("array size", format("points has %zu doubles, not a multiple of 3", m.points.size()));
    ok = false;
  }
  if (m.tets.size() % 4 != 0) {
    p.add("array size", format("tets has %zu indices, not a multiple of 4", m.tets.size()));
    ok = false;
  }
  if (m.triangles.size() % 3 != 0) {
    p.add("array size",
          format("triangles has %zu indices, not a multiple of 3", m.triangles.size()));
    ok = false;
  }
  if (!m.tet_refs.empty() && m.tet_refs.size() != m.num_tets())
    p.add("array size",
          format("tet_refs has %zu entries for %zu tets", m.tet_refs.size(), m.num_tets()));
  if (!m.triangle_refs.empty() && m.triangle_refs.size() != m.triangles.size() / 3)
    p.add("array size", format("triangle_refs has %zu entries for %zu triangles",
                               m.triangle_refs.size(), m.triangles.size() / 3));
  if (!ok) return false;
  const size_t nv = m.num_vertices();
  for (size_t i = 0; i < m.tets.size(); ++i)
    if (m.tets[i] >= nv) {
      p.add("index",
            format("tet %zu: vertex index %u out of range (%zu vertices)", i / 4, m.tets[i], nv));
      ok = false;
    }
  for (size_t i = 0; i < m.triangles.size(); ++i)
    if (m.triangles[i] >= nv) {
      p.add("index", format("triangle %zu: vertex index %u out of range (%zu vertices)", i / 3,
                            m.triangles[i], nv));
      ok = false;
    }
  return ok;
}

bool indices_valid(const TetMesh& m) {
  Problems p(0);
  return check_indices(m, p);
}

// Oriented triangle with its smallest index first (same orientation).
struct Tri {
  uint32_t v[3];
  uint32_t index;
};
inline Tri canonical(uint32_t a, uint32_t b, uint32_t c, uint32_t index) {
  if (b < a && b < c) return {{b, c, a}, index};
  if (c < a && c < b) return {{c, a, b}, index};
  return {{a, b, c}, index};
}
inline bool tri_less(const Tri& x, const Tri& y) {
  return std::lexicographical_compare(x.v, x.v + 3, y.v, y.v + 3);
}
inline bool tri_equal(const Tri& x, const Tri& y) {
  return x.v[0] == y.v[0] && x.v[1] == y.v[1] && x.v[2] == y.v[2];
}
// The entry of `sorted` equal to t, or null.
inline const Tri* find_tri(const std::vector<Tri>& sorted, const Tri& t) {
  auto it = std::lower_bound(sorted.begin(), sorted.end(), t, tri_less);
  return it != sorted.end() && tri_equal(*it, t) ? &*it : nullptr;
}
inline bool contains(const std::vector<Tri>& sorted, const Tri& t) {
  return find_tri(sorted, t) != nullptr;
}

// The boundary must be a closed, consistently oriented 2-manifold: edges
// and vertex fans. `who`, when not empty, names a material ("material 2")
// whose own boundary bd is: its messages start with it and are counted as
// kinds of their own.
void check_boundary(const std::vector<uint32_t>& bd, Problems& p, const std::string& who = "") {
  const std::string kind = who.empty() ? "" : "material ", say = who.empty() ? "" : who + ": ";
  const size_t nb = bd.size() / 3;
  // Edges: (lo, hi, forward) for each directed edge of each triangle.
  struct Edge {
    uint32_t lo, hi;
    uint8_t forward;
  };
  std::vector<Edge> edges(3 * nb);
  for (size_t t = 0; t < nb; ++t)
    for (int i = 0; i < 3; ++i) {
      const uint32_t a = bd[3 * t + i], b = bd[3 * t + (i + 1) % 3];
      edges[3 * t + i] = {std::min(a, b), std::max(a, b), uint8_t(a < b)};
    }
  std::sort(edges.begin(), edges.end(), [](const Edge& x, const Edge& y) {
    return x.lo != y.lo ? x.lo < y.lo : (x.hi != y.hi ? x.hi < y.hi : x.forward < y.forward);
  });
  for (size_t i = 0; i < edges.size();) {
    size_t j = i + 1;
    while (j < edges.size() && edges[j].lo == edges[i].lo && edges[j].hi == edges[i].hi) ++j;
    if (j - i != 2)
      p.add(kind + "boundary edge",
            say + format("boundary edge (%u, %u) is in %zu boundary triangles (must be 2)",
                         edges[i].lo, edges[i].hi, j - i));
    else if (edges[i].forward == edges[i + 1].forward)
      p.add(kind + "boundary orientation",
            say + format("boundary edge (%u, %u) has the same direction in its two boundary "
                         "triangles",
                         edges[i].lo, edges[i].hi));
    i = j;
  }

  // Fans: around each boundary vertex, triangles sharing a link vertex are
  // joined (union-find); more than one component is a non-manifold vertex.
  struct Corner {
    uint32_t center, link, tri;
  };
  std::vector<Corner> corners(6 * nb);
  for (size_t t = 0; t < nb; ++t)
    for (int i = 0; i < 3; ++i) {
      const uint32_t c = bd[3 * t + i];
      corners[6 * t + 2 * i] = {c, bd[3 * t + (i + 1) % 3], uint32_t(t)};
      corners[6 * t + 2 * i + 1] = {c, bd[3 * t + (i + 2) % 3], uint32_t(t)};
    }
  std::sort(corners.begin(), corners.end(), [](const Corner& x, const Corner& y) {
    return x.center != y.center ? x.center < y.center
                                : (x.link != y.link ? x.link < y.link : x.tri < y.tri);
  });
  std::vector<uint32_t> parent(nb);
  auto find = [&](uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (size_t i = 0; i < corners.size();) {
    size_t j = i;
    while (j < corners.size() && corners[j].center == corners[i].center) ++j;
    for (size_t k = i; k < j; ++k) parent[corners[k].tri] = corners[k].tri;
    // Each triangle has two corners entries in the group.
    const size_t tris = (j - i) / 2;
    size_t merges = 0;
    for (size_t k = i + 1; k < j; ++k)
      if (corners[k].link == corners[k - 1].link) {
        const uint32_t a = find(corners[k].tri), b = find(corners[k - 1].tri);
        if (a != b) {
          parent[a] = b;
          ++merges;
        }
      }
    const size_t components = tris - merges;
    if (components > 1)
      p.add(kind + "boundary vertex",
            say + format("boundary vertex %u: its boundary triangles form %zu separate fans (must "
                         "be one disk: the boundary is not a manifold there)",
                         corners[i].center, components));
    i = j;
  }
}

// The listed triangles must be the computed boundary, each once, outward.
// With regions (one per triangle of bd, which is then the region triangles
// of a mesh of several materials), the interfaces are named as such, and
// with refs the triangle_refs must be the region refs.
void check_triangles(const TetMesh& m, const std::vector<uint32_t>& bd, Problems& p,
                     const std::vector<RegionFacet>* regions = nullptr, bool refs = false) {
  std::vector<Tri> computed, given;
  for (size_t i = 0; i < bd.size() / 3; ++i)
    computed.push_back(canonical(bd[3 * i], bd[3 * i + 1], bd[3 * i + 2], uint32_t(i)));
  std::sort(computed.begin(), computed.end(), tri_less);
  for (size_t i = 0; i < m.triangles.size() / 3; ++i)
    given.push_back(
        canonical(m.triangles[3 * i], m.triangles[3 * i + 1], m.triangles[3 * i + 2], uint32_t(i)));
  std::vector<Tri> sorted_given = given;
  std::stable_sort(sorted_given.begin(), sorted_given.end(), tri_less);
  for (size_t i = 1; i < sorted_given.size(); ++i)
    if (tri_equal(sorted_given[i], sorted_given[i - 1]))
      p.add("triangles", format("triangle %u (%u, %u, %u) is listed twice (also as triangle %u)",
                                sorted_given[i].index, sorted_given[i].v[0], sorted_given[i].v[1],
                                sorted_given[i].v[2], sorted_given[i - 1].index));
  refs = refs && regions && m.triangle_refs.size() == given.size();
  for (const Tri& t : given) {
    const uint32_t i = t.index;
    const uint32_t* v = &m.triangles[3 * size_t(i)];
    if (const Tri* c = find_tri(computed, t)) {
      const RegionFacet* r = regions ? &(*regions)[c->index] : nullptr;
      if (refs && m.triangle_refs[i] != r->ref)
        p.add("triangle refs",
              format("triangle %u (%u, %u, %u) has ref %d, must be %d (%s)", i, v[0], v[1], v[2],
                     m.triangle_refs[i], r->ref, region_facet_name(*r).c_str()));
      continue;
    }
    const Tri reversed = canonical(t.v[0], t.v[2], t.v[1], t.index);
    const Tri* c = find_tri(computed, reversed);
    if (c && regions && !(*regions)[c->index].outside)
      p.add("triangles",
            format("triangle %u (%u, %u, %u) is a facet of %s with the wrong orientation (must "
                   "be a face of the tet of the larger material, counterclockwise seen from "
                   "outside it)",
                   i, v[0], v[1], v[2], region_facet_name((*regions)[c->index]).c_str()));
    else if (c)
      p.add("triangles", format("triangle %u (%u, %u, %u) is a boundary facet with the wrong "
                                "orientation (must be counterclockwise seen from outside)",
                                i, v[0], v[1], v[2]));
    else if (regions)
      p.add("triangles", format("triangle %u (%u, %u, %u) is neither a boundary facet of the tets "
                                "nor a facet between tets of different materials",
                                i, v[0], v[1], v[2]));
    else
      p.add("triangles", format("triangle %u (%u, %u, %u) is not a boundary facet of the tets", i,
                                v[0], v[1], v[2]));
  }
  for (const Tri& t : computed) {
    const Tri reversed = canonical(t.v[0], t.v[2], t.v[1], t.index);
    if (!contains(sorted_given, t) && !contains(sorted_given, reversed)) {
      const uint32_t* v = &bd[3 * size_t(t.index)];
      const RegionFacet* r = regions ? &(*regions)[t.index] : nullptr;
      if (r && !r->outside)
        p.add("triangles", format("interface facet (%u, %u, %u), %s, is missing from the triangles",
                                  v[0], v[1], v[2], region_facet_name(*r).c_str()));
      else
        p.add("triangles", format("boundary facet (%u, %u, %u) is missing from the triangles", v[0],
                                  v[1], v[2]));
    }
  }
}

// The own boundary of every material (the facets of exactly one of its
// tets within its sub-mesh: the mesh's boundary and both sides of every
// interface) must be a closed 2-manifold, as the whole mesh's; materials in
// label order.
void check_materials(const TetMesh& m, const std::vector<FacetKey>& f, Problems& p) {
  std::map<int, std::vector<RegionFacet>> by_label;
  for (const RegionFacet& r : region_facets(m, f, true)) by_label[r.label].push_back(r);
  for (const auto& lr : by_label)
    check_boundary(triangles_of(m, lr.second), p, format("material %d", lr.first));
}

// Sampled one-sided distances from the triangles (pts, tris) to `tree`:
// adds the area-weighted mean numerator and the area to *sum and *area, and
// raises *max.
void sample_distances(const double* pts, const uint32_t* tris, size_t nt, const AabbTree& tree,
                      double* sum, double* area, double* max) {
  uint32_t hint = AabbTree::kNone;
  for (size_t t = 0; t < nt; ++t) {
    const double* a = pts + 3 * size_t(tris[3 * t]);
    const double* b = pts + 3 * size_t(tris[3 * t + 1]);
    const double* c = pts + 3 * size_t(tris[3 * t + 2]);
    double s[7][3];
    for (int k = 0; k < 3; ++k) {
      s[0][k] = a[k];
      s[1][k] = b[k];
      s[2][k] = c[k];
      s[3][k] = 0.5 * (a[k] + b[k]);
      s[4][k] = 0.5 * (b[k] + c[k]);
      s[5][k] = 0.5 * (c[k] + a[k]);
      s[6][k] = (a[k] + b[k] + c[k]) / 3.0;
    }
    double d[7];
    for (int i = 0; i < 7; ++i) {
      const AabbTree::Closest q = tree.closest(s[i], std::numeric_limits<double>::infinity(), hint);
      hint = q.triangle;
      d[i] = q.distance;
      *max = std::max(*max, d[i]);
    }
    const double w = 0.5 * twice_area(a, b, c);
    const double mean =
        (d[0] + d[1] + d[2]) / 20.0 + (d[3] + d[4] + d[5]) * (2.0 / 15.0) + d[6] * 0.45;
    *sum += w * mean;
    *area += w;
  }
}

void json_string(std::string& out, const std::string& s) {
  out += '"';
  for (unsigned char ch : s) {
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += char(ch);
    } else if (ch < 0x20) {
      out += format("\\u%04x", ch);
    } else {
      out += char(ch);
    }
  }
  out += '"';
}

void json_number(std::string& out, double x) {
  if (std::isfinite(x))
    out += format("%.17g", x);
  else
    out += "null";
}

// "{\"min\": min, \"mean\": mean" (the object left open).
void json_min_mean(std::string& out, double min, double mean) {
  out += "{\"min\": ";
  json_number(out, min);
  out += ", \"mean\": ";
  json_number(out, mean);
}

template <size_t N>
void json_histogram(std::string& out, const std::array<size_t, N>& h) {
  out += '[';
  for (size_t i = 0; i < N; ++i) out += format(i ? ", %zu" : "%zu", h[i]);
  out += ']';
}

// Rows "[lo, hi)  count  ####" scaled to the largest count.
template <size_t N>
void print_histogram(FILE* out, const std::array<size_t, N>& h, double width, bool degrees) {
  size_t largest = 0;
  for (size_t c : h) largest = std::max(largest, c);
  const int digits = std::max(5, int(std::to_string(largest).size()));
  constexpr int kBar = 40;
  for (size_t i = 0; i < N; ++i) {
    const double lo = width * double(i), hi = width * double(i + 1);
    const char close = i + 1 == N ? ']' : ')';
    if (degrees)
      std::fprintf(out, "  [%3.0f, %3.0f%c  %*zu  ", lo, hi, close, digits, h[i]);
    else
      std::fprintf(out, "  [%.2f, %.2f%c  %*zu  ", lo, hi, close, digits, h[i]);
    const int bar = largest == 0 ? 0 : int((h[i] * kBar + largest - 1) / largest);
    for (int k = 0; k < bar; ++k) std::fputc('#', out);
    std::fputc('\n', out);
  }
}

}  // namespace quality_detail

double tet_volume(const double* a, const double* b, const double* c, const double* d) {
  using namespace quality_detail;
  double u[3], v[3], w[3], n[3];
  sub(b, a, u);
  sub(c, a, v);
  sub(d, a, w);
  cross(v, w, n);
  return dot(u, n) / 6.0;
}

double tet_radius_ratio(const double* a, const double* b, const double* c, const double* d) {
  using namespace quality_detail;
  // With u, v, w the edges from a: the circumcentre is a + N / (2 det),
  // N = |u|^2 (v x w) + |v|^2 (w x u) + |w|^2 (u x v), and the inradius
  // 3 V / area. So 3 r / R = 6 det^2 / (S |N|), S the sum of twice the
  // face areas: no division by a vanishing volume.
  double u[3], v[3], w[3], vw[3], wu[3], uv[3];
  sub(b, a, u);
  sub(c, a, v);
  sub(d, a, w);
  cross(v, w, vw);
  cross(w, u, wu);
  cross(u, v, uv);
  const double det = dot(u, vw);
  const double uu = dot(u, u), vv = dot(v, v), ww = dot(w, w);
  double n[3];
  for (int k = 0; k < 3; ++k) n[k] = uu * vw[k] + vv * wu[k] + ww * uv[k];
  const double s =
      twice_area(a, b, c) + twice_area(a, b, d) + twice_area(a, c, d) + twice_area(b, c, d);
  const double denominator = s * norm(n);
  if (!(denominator > 0)) return 0;
  const double ratio = 6.0 * det * det / denominator;
  return std::isfinite(ratio) ? std::min(ratio, 1.0) : 0.0;
}

void tet_dihedral_angles(const double* a, const double* b, const double* c, const double* d,
                         double degrees[6]) {
  using namespace quality_detail;
  const double* p[4] = {a, b, c, d};
  // Outward normals (for a positive tet) of the facets opposite each vertex;
  // an inverted tet flips all four, which leaves the angles unchanged.
  double n[4][3];
  for (int k = 0; k < 4; ++k) {
    double u[3], v[3];
    sub(p[kFacet[k][1]], p[kFacet[k][0]], u);
    sub(p[kFacet[k][2]], p[kFacet[k][0]], v);
    cross(u, v, n[k]);
  }
  // Edge (i, j) lies on the facets opposite the two other vertices (k, l);
  // the dihedral angle is pi minus the angle between their normals.
  static const int kOther[6][2] = {{2, 3}, {1, 3}, {1, 2}, {0, 3}, {0, 2}, {0, 1}};
  for (int e = 0; e < 6; ++e) {
    const double* nk = n[kOther[e][0]];
    const double* nl = n[kOther[e][1]];
    double x[3];
    cross(nk, nl, x);
    degrees[e] = (kPi - std::atan2(norm(x), dot(nk, nl))) * (180.0 / kPi);
  }
}

TetShape tet_shape(const double* a, const double* b, const double* c, const double* d) {
  TetShape s;
  s.volume = tet_volume(a, b, c, d);
  s.radius_ratio = tet_radius_ratio(a, b, c, d);
  tet_dihedral_angles(a, b, c, d, s.dihedral);
  s.min_dihedral = *std::min_element(s.dihedral, s.dihedral + 6);
  s.max_dihedral = *std::max_element(s.dihedral, s.dihedral + 6);
  return s;
}

std::vector<uint32_t> boundary_triangles(const TetMesh& mesh) {
  return quality_detail::boundary_from(mesh, quality_detail::sorted_facets(mesh));
}

std::vector<uint32_t> region_triangles(const TetMesh& mesh, std::vector<int>* refs) {
  using namespace quality_detail;
  const std::vector<RegionFacet> r = region_facets(mesh, sorted_facets(mesh));
  if (refs) {
    refs->resize(r.size());
    for (size_t i = 0; i < r.size(); ++i) (*refs)[i] = r[i].ref;
  }
  return triangles_of(mesh, r);
}

std::vector<uint32_t> triangle_tets(const TetMesh& mesh) {
  using namespace quality_detail;
  const std::vector<FacetKey> f = sorted_facets(mesh);
  const size_t nf = mesh.triangles.size() / 3;
  std::vector<uint32_t> tets(nf, kNoTet);
  for (size_t i = 0; i < nf; ++i) {
    FacetKey key{};
    for (int c = 0; c < 3; ++c) key.v[c] = mesh.triangles[3 * i + size_t(c)];
    key.odd = sort3(key.v);
    key.tet = 0;
    auto it = std::lower_bound(f.begin(), f.end(), key, facet_less);
    for (; it != f.end() && same_facet(*it, key); ++it) {
      if (tets[i] == kNoTet) tets[i] = it->tet;
      if (it->odd == key.odd) {  // the same orientation as the tet's outward facet
        tets[i] = it->tet;
        break;
      }
    }
  }
  return tets;
}

namespace quality_detail {

// check_mesh, with or without the comparison of mesh.triangles to the
// boundary.
// When boundary is given and the indices are valid, it receives
// boundary_triangles(m).
std::vector<std::string> check_mesh_with(const TetMesh& m, size_t max_per_kind, bool triangles,
                                         std::vector<uint32_t>* boundary = nullptr) {
  Problems p(max_per_kind);
  const size_t nv = m.num_vertices(), nt = m.num_tets();
  if (!check_indices(m, p)) return p.finish();

  for (size_t i = 0; i < nv; ++i)
    if (!std::isfinite(m.points[3 * i]) || !std::isfinite(m.points[3 * i + 1]) ||
        !std::isfinite(m.points[3 * i + 2]))
      p.add("coordinates", format("vertex %zu has a coordinate that is not a finite number", i));
  const bool finite = p.count("coordinates") == 0;

  for (size_t t = 0; t < nt; ++t) {
    const uint32_t* v = &m.tets[4 * t];
    if (v[0] == v[1] || v[0] == v[2] || v[0] == v[3] || v[1] == v[2] || v[1] == v[3] ||
        v[2] == v[3]) {
      p.add("orientation",
            format("tet %zu (%u, %u, %u, %u) has a repeated vertex", t, v[0], v[1], v[2], v[3]));
      continue;
    }
    if (!finite) continue;
    const int o = vtm_delaunay::orient3d(&m.points[3 * size_t(v[0])], &m.points[3 * size_t(v[1])],
                                         &m.points[3 * size_t(v[2])], &m.points[3 * size_t(v[3])]);
    if (o == 0)
      p.add("orientation", format("tet %zu (%u, %u, %u, %u) is flat: its 4 vertices are coplanar",
                                  t, v[0], v[1], v[2], v[3]));
    else if (o < 0)
      p.add("orientation", format("tet %zu (%u, %u, %u, %u) is inverted (negatively oriented)", t,
                                  v[0], v[1], v[2], v[3]));
  }

  const std::vector<FacetKey> f = sorted_facets(m);
  for (size_t i = 0; i < f.size();) {
    size_t j = i + 1;
    while (j < f.size() && same_facet(f[i], f[j])) ++j;
    if (j - i > 2) {
      std::string tets;
      for (size_t k = i; k < j && k < i + 6; ++k) tets += format(k > i ? ", %u" : "%u", f[k].tet);
      if (j - i > 6) tets += ", ...";
      p.add("facet",
            format("facet (%u, %u, %u) is shared by %zu tets (%s); at most 2 may share a facet",
                   f[i].v[0], f[i].v[1], f[i].v[2], j - i, tets.c_str()));
    } else if (j - i == 2 && f[i].odd == f[i + 1].odd) {
      p.add("facet",
            format("tets %u and %u lie on the same side of their common facet (%u, %u, %u): "
                   "they overlap",
                   f[i].tet, f[i + 1].tet, f[i].v[0], f[i].v[1], f[i].v[2]));
    }
    i = j;
  }
  std::vector<uint32_t> bd = boundary_from(m, f);
  check_boundary(bd, p);
  const bool several = several_labels(m);
  if (several) check_materials(m, f, p);

  std::vector<char> used(nv, 0);
  for (uint32_t v : m.tets) used[v] = 1;
  for (size_t i = 0; i < nv; ++i)
    if (!used[i]) p.add("unused vertex", format("vertex %zu is not used by any tet", i));

  if (triangles && !m.triangles.empty()) {
    if (several) {
      const std::vector<RegionFacet> r = region_facets(m, f);
      check_triangles(m, triangles_of(m, r), p, &r, true);
    } else {
      check_triangles(m, bd, p);
    }
  }
  if (boundary) *boundary = std::move(bd);
  return p.finish();
}

}  // namespace quality_detail

std::vector<std::string> check_mesh(const TetMesh& m, size_t max_per_kind) {
  return quality_detail::check_mesh_with(m, max_per_kind, true);
}

QualityReport quality_report(const TetMesh& mesh, const Surface* input) {
  return quality_report(mesh, input, QualityOptions());
}

QualityReport quality_report(const TetMesh& mesh, const Surface* input,
                             const QualityOptions& options) {
  using namespace quality_detail;
  QualityReport r;
  r.vertices = mesh.num_vertices();
  r.tets = mesh.num_tets();
  std::vector<uint32_t> bd;
  r.problems = check_mesh_with(mesh, 10, options.triangles_must_be_boundary, &bd);
  if (!indices_valid(mesh)) return r;

  r.boundary_triangles = bd.size() / 3;
  if (!options.triangles_must_be_boundary && !mesh.triangles.empty()) {
    Problems notes(10);
    if (several_labels(mesh)) {
      // Several materials: the boundary and the interfaces.
      const std::vector<RegionFacet> regions = region_facets(mesh, sorted_facets(mesh));
      check_triangles(mesh, triangles_of(mesh, regions), notes, &regions);
      r.notes = notes.finish();
      if (!r.notes.empty())
        r.notes.insert(r.notes.begin(),
                       format("the %zu triangles listed in the mesh are not exactly its %zu "
                              "boundary facets, outward, and interface facets, each a face of "
                              "the tet of the larger material:",
                              mesh.triangles.size() / 3, regions.size()));
    } else {
      check_triangles(mesh, bd, notes);
      r.notes = notes.finish();
      if (!r.notes.empty())
        r.notes.insert(r.notes.begin(),
                       format("the %zu triangles listed in the mesh are not exactly its %zu "
                              "boundary facets, outward:",
                              mesh.triangles.size() / 3, bd.size() / 3));
    }
  }
  // Per material: the figures, the radius ratio sums for the means.
  std::map<int, std::pair<QualityReport::RegionQuality, double>> regions;
  const bool by_region =
      mesh.tet_refs.size() == r.tets &&
      std::any_of(mesh.tet_refs.begin(), mesh.tet_refs.end(), [](int x) { return x != 0; });
  double rr_sum = 0;
  r.radius_ratio_min = r.tets ? 1.0 : 0.0;
  r.dihedral_min = r.tets ? 180.0 : 0.0;
  r.dihedral_max = 0;
  for (size_t t = 0; t < r.tets; ++t) {
    const double* p[4];
    for (int k = 0; k < 4; ++k) p[k] = &mesh.points[3 * size_t(mesh.tets[4 * t + k])];
    const TetShape s = tet_shape(p[0], p[1], p[2], p[3]);
    r.volume += s.volume;
    rr_sum += s.radius_ratio;
    r.radius_ratio_min = std::min(r.radius_ratio_min, s.radius_ratio);
    if (s.radius_ratio < QualityReport::kSliverRadiusRatio) ++r.slivers;
    const int bin = std::min(QualityReport::kRadiusRatioBins - 1,
                             std::max(0, int(s.radius_ratio * QualityReport::kRadiusRatioBins)));
    ++r.radius_ratio_histogram[bin];
    for (double angle : s.dihedral) {
      r.dihedral_min = std::min(r.dihedral_min, angle);
      r.dihedral_max = std::max(r.dihedral_max, angle);
      const int b = std::min(QualityReport::kDihedralBins - 1, std::max(0, int(angle / 10.0)));
      ++r.dihedral_histogram[b];
    }
    if (vtm_delaunay::orient3d(p[0], p[1], p[2], p[3]) <= 0) ++r.inverted;
    if (by_region) {
      auto it = regions.find(mesh.tet_refs[t]);
      if (it == regions.end()) {
        QualityReport::RegionQuality q;
        q.label = mesh.tet_refs[t];
        q.radius_ratio_min = 1.0;
        q.dihedral_min = 180.0;
        it = regions.emplace(q.label, std::make_pair(q, 0.0)).first;
      }
      QualityReport::RegionQuality& q = it->second.first;
      ++q.tets;
      q.volume += s.volume;
      it->second.second += s.radius_ratio;
      q.radius_ratio_min = std::min(q.radius_ratio_min, s.radius_ratio);
      q.dihedral_min = std::min(q.dihedral_min, s.min_dihedral);
      if (s.radius_ratio < QualityReport::kSliverRadiusRatio) ++q.slivers;
    }
  }
  r.radius_ratio_mean = r.tets ? rr_sum / double(r.tets) : 0.0;
  for (auto& lq : regions) {
    QualityReport::RegionQuality q = lq.second.first;
    q.radius_ratio_mean = lq.second.second / double(q.tets);
    r.regions.push_back(q);
  }

  if (input && input->num_triangles() > 0 && !bd.empty()) {
    const size_t n_in = input->num_vertices();
    if (input->points.size() % 3 != 0 || input->triangles.size() % 3 != 0)
      throw Error(Error::Code::BadInput, "input surface: array sizes are not multiples of 3");
    for (size_t i = 0; i < input->triangles.size(); ++i)
      if (input->triangles[i] >= n_in)
        throw Error(
            Error::Code::BadInput,
            format("input surface: triangle %zu: vertex index %u out of range (%zu vertices)",
                   i / 3, input->triangles[i], n_in));
    double lo[3], hi[3];
    for (int k = 0; k < 3; ++k) lo[k] = hi[k] = input->points[k];
    for (size_t i = 0; i < n_in; ++i)
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], input->points[3 * i + k]);
        hi[k] = std::max(hi[k], input->points[3 * i + k]);
      }
    double diag[3];
    sub(hi, lo, diag);
    const double diagonal = norm(diag);

    const AabbTree to_input(*input);
    AabbTree to_mesh;
    to_mesh.build(mesh.points.data(), mesh.num_vertices(), bd.data(), bd.size() / 3);
    double sum = 0, area = 0, max = 0;
    sample_distances(mesh.points.data(), bd.data(), bd.size() / 3, to_input, &sum, &area, &max);
    sample_distances(input->points.data(), input->triangles.data(), input->num_triangles(), to_mesh,
                     &sum, &area, &max);
    const double mean = area > 0 ? sum / area : 0.0;
    r.has_surface_distance = true;
    r.distance_mean_percent = diagonal > 0 ? 100.0 * mean / diagonal : 0.0;
    r.distance_max_percent = diagonal > 0 ? 100.0 * max / diagonal : 0.0;
  }
  return r;
}

void print_quality_report(FILE* out, const QualityReport& r) {
  using namespace quality_detail;
  std::fprintf(out, "Mesh quality%s%s\n\n", r.name.empty() ? "" : ": ", r.name.c_str());
  std::fprintf(out, "  vertices                      %12zu\n", r.vertices);
  std::fprintf(out, "  tetrahedra                    %12zu\n", r.tets);
  std::fprintf(out, "  boundary triangles            %12zu\n", r.boundary_triangles);
  std::fprintf(out, "  volume                        %12.6g\n", r.volume);
  std::fprintf(out, "  radius ratio (3 r / R)   min  %12.6f   mean %.6f\n", r.radius_ratio_min,
               r.radius_ratio_mean);
  std::fprintf(out, "  dihedral angle (degrees) min  %12.4f   max  %.4f\n", r.dihedral_min,
               r.dihedral_max);
  std::fprintf(out, "  slivers (radius ratio < %.2f) %12zu\n", QualityReport::kSliverRadiusRatio,
               r.slivers);
  std::fprintf(out, "  inverted or flat tets         %12zu\n", r.inverted);

  std::fprintf(out, "\nRadius ratio histogram (1 = regular tetrahedron)\n");
  print_histogram(out, r.radius_ratio_histogram, 1.0 / QualityReport::kRadiusRatioBins, false);
  std::fprintf(out, "\nDihedral angle histogram (degrees; 6 angles per tetrahedron)\n");
  print_histogram(out, r.dihedral_histogram, 10.0, true);

  if (r.regions.size() > 1) {
    std::fprintf(out, "\nMaterials (tet refs)\n");
    std::fprintf(out, "  %6s  %12s  %12s  %9s  %9s  %12s  %8s\n", "label", "tetrahedra", "volume",
                 "rr min", "rr mean", "dihedral min", "slivers");
    for (const QualityReport::RegionQuality& q : r.regions)
      std::fprintf(out, "  %6d  %12zu  %12.6g  %9.6f  %9.6f  %12.4f  %8zu\n", q.label, q.tets,
                   q.volume, q.radius_ratio_min, q.radius_ratio_mean, q.dihedral_min, q.slivers);
  }

  if (r.has_surface_distance) {
    std::fprintf(out, "\nDistance between the mesh boundary and the input surface\n");
    std::fprintf(out, "(in %% of the input's bounding-box diagonal, both directions)\n");
    std::fprintf(out, "  mean                          %12.6f %%\n", r.distance_mean_percent);
    std::fprintf(out, "  max (Hausdorff)               %12.6f %%\n", r.distance_max_percent);
  }

  if (!r.notes.empty()) {
    std::fprintf(out, "\nNotes\n");
    for (const std::string& s : r.notes) std::fprintf(out, "  - %s\n", s.c_str());
  }

  if (r.problems.empty()) {
    std::fprintf(out, "\nValidity: ok (oriented tets, manifold closed boundary)\n");
  } else {
    std::fprintf(out, "\nValidity: INVALID\n");
    for (const std::string& s : r.problems) std::fprintf(out, "  - %s\n", s.c_str());
  }

  if (!r.times.empty()) {
    std::fprintf(out, "\nTime\n");
    double total = 0;
    for (const auto& t : r.times) {
      std::fprintf(out, "  %-28s  %12.3f s\n", t.first.c_str(), t.second);
      total += t.second;
    }
    if (r.times.size() > 1) std::fprintf(out, "  %-28s  %12.3f s\n", "total", total);
  }
}

std::string quality_report_json(const QualityReport& r) {
  using namespace quality_detail;
  std::string s = "{";
  s += format("\"vertices\": %zu, \"tets\": %zu, \"boundary_triangles\": %zu, \"volume\": ",
              r.vertices, r.tets, r.boundary_triangles);
  json_number(s, r.volume);
  s += ",\n \"radius_ratio\": ";
  json_min_mean(s, r.radius_ratio_min, r.radius_ratio_mean);
  s += ", \"histogram\": ";
  json_histogram(s, r.radius_ratio_histogram);
  s += format("},\n \"slivers\": %zu,\n \"dihedral\": {\"min\": ", r.slivers);
  json_number(s, r.dihedral_min);
  s += ", \"max\": ";
  json_number(s, r.dihedral_max);
  s += ", \"histogram\": ";
  json_histogram(s, r.dihedral_histogram);
  s += format("},\n \"inverted\": %zu,\n \"valid\": %s,\n \"problems\": [", r.inverted,
              r.problems.empty() ? "true" : "false");
  for (size_t i = 0; i < r.problems.size(); ++i) {
    if (i) s += ", ";
    json_string(s, r.problems[i]);
  }
  s += "]";
  if (!r.notes.empty()) {
    s += ",\n \"notes\": [";
    for (size_t i = 0; i < r.notes.size(); ++i) {
      if (i) s += ", ";
      json_string(s, r.notes[i]);
    }
    s += "]";
  }
  if (r.regions.size() > 1) {
    s += ",\n \"materials\": [";
    for (size_t i = 0; i < r.regions.size(); ++i) {
      const QualityReport::RegionQuality& q = r.regions[i];
      s += format("%s{\"label\": %d, \"tets\": %zu, \"volume\": ", i ? ",\n  " : "", q.label,
                  q.tets);
      json_number(s, q.volume);
      s += ", \"radius_ratio\": ";
      json_min_mean(s, q.radius_ratio_min, q.radius_ratio_mean);
      s += "}, \"dihedral_min\": ";
      json_number(s, q.dihedral_min);
      s += format(", \"slivers\": %zu}", q.slivers);
    }
    s += "]";
  }
  if (r.has_surface_distance) {
    s += ",\n \"surface_distance\": {\"mean_percent\": ";
    json_number(s, r.distance_mean_percent);
    s += ", \"max_percent\": ";
    json_number(s, r.distance_max_percent);
    s += "}";
  }
  if (!r.times.empty()) {
    s += ",\n \"time\": {";
    for (size_t i = 0; i < r.times.size(); ++i) {
      if (i) s += ", ";
      json_string(s, r.times[i].first);
      s += ": ";
      json_number(s, r.times[i].second);
    }
    s += "}";
  }
  s += "}\n";
  return s;
}

size_t connected_pieces(const TetMesh& mesh, const Canceller* cancel) {
  const size_t nt = mesh.num_tets(), nv = mesh.num_vertices();
  // Union-find over the tets, joined through their facets. The facets
  // (sorted vertices a < b < c) are bucketed by a, in linear time; the two
  // tets of a facet meet in the small bucket of its a.
  std::vector<uint32_t> parent(nt);
  for (size_t t = 0; t < nt; ++t) parent[t] = uint32_t(t);
  auto find = [&](uint32_t t) {
    while (parent[t] != t) t = parent[t] = parent[parent[t]];
    return t;
  };
  auto facet = [&](size_t t, int k, uint32_t f[3]) {
    for (int j = 0, m = 0; j < 4; ++j)
      if (j != k) f[m++] = mesh.tets[4 * t + size_t(j)];
    std::sort(f, f + 3);
  };
  std::vector<uint32_t> first(nv + 1, 0);
  for (size_t t = 0; t < nt; ++t)
    for (int k = 0; k < 4; ++k) {
      uint32_t f[3];
      facet(t, k, f);
      ++first[f[0] + 1];
    }
  for (size_t v = 0; v < nv; ++v) first[v + 1] += first[v];
  std::vector<std::pair<uint64_t, uint32_t>> rest(4 * nt);  // (b, c) and the tet
  std::vector<uint32_t> fill(first.begin(), first.end() - 1);
  for (size_t t = 0; t < nt; ++t) {
    if ((t & 65535) == 0) poll(cancel);
    for (int k = 0; k < 4; ++k) {
      uint32_t f[3];
      facet(t, k, f);
      rest[fill[f[0]]++] = {uint64_t(f[1]) << 32 | f[2], uint32_t(t)};
    }
  }
  for (size_t v = 0; v < nv; ++v) {
    if ((v & 16383) == 0) poll(cancel);
    const auto begin = rest.begin() + ptrdiff_t(first[v]),
               end = rest.begin() + ptrdiff_t(first[v + 1]);
    std::sort(begin, end);
    for (auto i = begin; i != end && i + 1 != end; ++i)
      if (i->first == (i + 1)->first) parent[find(i->second)] = find((i + 1)->second);
  }
  size_t pieces = 0;
  for (size_t t = 0; t < nt; ++t) pieces += find(uint32_t(t)) == t;
  return pieces;
}

}  // namespace vtm
