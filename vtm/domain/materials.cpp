// Compiled as part of vtm.cpp. The complex of several materials
// (materials.h): surfaces checked one by one, welded into one vertex set,
// coinciding triangles merged, crossings refused, each triangle's two
// labels found by the inside tests of the surfaces, smallest first.
#include "materials.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <map>
#include <numeric>

#include "inside.h"
#include "../util/format.h"
#include "../util/parallel.h"

namespace vtm {

namespace materials_detail {

// The order in which the surfaces decide a label: the smallest enclosed
// volume first; on a tie (the same surface twice) a void first, then the
// input order.
std::vector<size_t> innermost_first(const std::vector<int>& labels,
                                    const std::vector<double>& volumes) {
  std::vector<size_t> order(labels.size());
  std::iota(order.begin(), order.end(), size_t(0));
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    const double va = std::fabs(volumes[a]), vb = std::fabs(volumes[b]);
    if (va != vb) return va < vb;
    return (labels[a] == 0) > (labels[b] == 0);
  });
  return order;
}

}  // namespace materials_detail

void MaterialLabeler::build(const std::vector<Surface>& surfaces, const std::vector<int>& labels,
                            const std::vector<double>& volumes) {
  const std::vector<size_t> order = materials_detail::innermost_first(labels, volumes);
  trees_.assign(surfaces.size(), AabbTree());
  labels_.assign(surfaces.size(), 0);
  position_.assign(surfaces.size(), 0);
  for (size_t i = 0; i < order.size(); ++i) {
    trees_[i].build(surfaces[order[i]]);
    labels_[i] = labels[order[i]];
    position_[order[i]] = i;
  }
}

bool MaterialLabeler::inside_surface(size_t i, const double p[3]) const {
  return inside(trees_[position_[i]], p);
}

int MaterialLabeler::label(const double p[3]) const {
  for (size_t i = 0; i < trees_.size(); ++i)
    if (inside(trees_[i], p)) return labels_[i];
  return 0;
}

namespace materials_detail {

// One input surface, checked: its name for messages, its label (0 for a
// void), its enclosed volume.
struct Part {
  Surface surface;
  std::string name;
  int label = 0;
  double volume = 0;
};

// A triangle of the complex before the labels: its welded corners in the
// orientation of its first occurrence, and where it occurs.
struct Occurrence {
  uint32_t part, triangle;
  bool reversed;  // against the first occurrence's orientation
};
struct Entry {
  std::array<uint32_t, 3> v;
  std::vector<Occurrence> at;
};

std::string triangle_name(const Part& part, uint32_t t) {
  const uint32_t* q = &part.surface.triangles[3 * size_t(t)];
  return format("triangle %u (vertices %u, %u, %u) of %s", t, q[0], q[1], q[2], part.name.c_str());
}

// Do the distinct complex triangles a and b meet anywhere but at the
// vertices they share? Exact.
bool triangles_meet(const std::vector<double>& P, const std::array<uint32_t, 3>& a,
                    const std::array<uint32_t, 3>& b) {
  using namespace surface_check_detail;
  auto V = [&](uint32_t v) { return &P[3 * size_t(v)]; };
  int n = 0, sa[3] = {0, 0, 0}, sb[3] = {0, 0, 0};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (a[size_t(i)] == b[size_t(j)]) sa[n] = i, sb[n] = j, ++n;
  auto A = [&](int i) { return V(a[size_t(i % 3)]); };
  auto B = [&](int j) { return V(b[size_t(j % 3)]); };
  if (n == 0) return triangles_intersect(A(0), A(1), A(2), B(0), B(1), B(2));
  if (n == 1)
    return triangles_overlap_at_vertex(A(sa[0]), A(sa[0] + 1), A(sa[0] + 2), B(sb[0] + 1),
                                       B(sb[0] + 2));
  return triangles_overlap_at_edge(A(sa[0]), A(sa[1]), A(3 - sa[0] - sa[1]), B(3 - sb[0] - sb[1]));
}

// Refuses two triangles of different surfaces that meet off their shared
// vertices (each surface on its own was checked already); the first pair
// in complex order is named.
void refuse_crossings(const std::vector<double>& P, const std::vector<Entry>& entries,
                      const std::vector<Part>& parts, int threads) {
  std::vector<uint32_t> flat;
  flat.reserve(3 * entries.size());
  for (const Entry& e : entries) flat.insert(flat.end(), e.v.begin(), e.v.end());
  AabbTree tree;
  tree.build(P.data(), P.size() / 3, flat.data(), entries.size());
  auto share_a_part = [&](const Entry& x, const Entry& y) {
    for (const Occurrence& a : x.at)
      for (const Occurrence& b : y.at)
        if (a.part == b.part) return true;
    return false;
  };
  const size_t none = SIZE_MAX;
  std::vector<size_t> partner(entries.size(), none);
  std::atomic<size_t> first{none};
  parallel_for(entries.size(), threads_or_all(threads), 256, [&](size_t lo, size_t hi) {
    for (size_t i = lo; i < hi && i < first.load(); ++i) {
      const std::array<uint32_t, 3>& t = entries[i].v;
      double blo[3], bhi[3];
      for (int k = 0; k < 3; ++k) {
        blo[k] = std::min({P[3 * t[0] + k], P[3 * t[1] + k], P[3 * t[2] + k]});
        bhi[k] = std::max({P[3 * t[0] + k], P[3 * t[1] + k], P[3 * t[2] + k]});
      }
      size_t best = none;
      tree.for_each_in_box(blo, bhi, [&](uint32_t j, const double*) {
        if (j <= i || j >= best || share_a_part(entries[i], entries[j])) return;
        if (triangles_meet(P, t, entries[j].v)) best = j;
      });
      if (best == none) continue;
      partner[i] = best;
      size_t seen = first.load();
      while (i < seen && !first.compare_exchange_weak(seen, i)) {
      }
    }
  });
  const size_t i = first.load();
  if (i == none) return;
  const Occurrence& a = entries[i].at.front();
  const Occurrence& b = entries[partner[i]].at.front();
  throw Error(Error::Code::BadInput,
              format("%s and %s cross or overlap: %s meets %s (surfaces may touch only along "
                     "triangles with the same three vertex positions)",
                     parts[a.part].name.c_str(), parts[b.part].name.c_str(),
                     triangle_name(parts[a.part], a.triangle).c_str(),
                     triangle_name(parts[b.part], b.triangle).c_str()));
}

// Refuses two surfaces that overlap without one containing the other: one
// with triangles both inside and outside the other (off it), which the
// crossing test misses when they meet only along shared edges.
void refuse_overlaps(const std::vector<Entry>& entries, const std::vector<uint8_t>& where,
                     const std::vector<Part>& parts) {
  const size_t np = parts.size();
  const size_t none = SIZE_MAX;
  // Per ordered pair (i, j): the first triangle of i inside j, outside j.
  std::vector<size_t> first_in(np * np, none), first_out(np * np, none);
  for (size_t e = 0; e < entries.size(); ++e)
    for (const Occurrence& o : entries[e].at)
      for (size_t j = 0; j < np; ++j) {
        const uint8_t w = where[e * np + j];
        if (j == o.part || w > 1) continue;
        size_t& first = (w == 1 ? first_in : first_out)[o.part * np + j];
        if (first == none) first = e;
      }
  for (size_t i = 0; i < np; ++i)
    for (size_t j = 0; j < np; ++j) {
      const size_t in = first_in[i * np + j], out = first_out[i * np + j];
      if (in == none || out == none) continue;
      auto of = [&](size_t part, size_t e) {
        for (const Occurrence& o : entries[e].at)
          if (o.part == part) return triangle_name(parts[part], o.triangle);
        return std::string();
      };
      const size_t back = first_in[j * np + i];  // of j inside i
      throw Error(Error::Code::BadInput,
                  format("%s and %s overlap without one containing the other: %s is inside %s "
                         "and %s %s",
                         parts[i].name.c_str(), parts[j].name.c_str(), of(i, in).c_str(),
                         parts[j].name.c_str(), (back != none ? of(j, back) : of(i, out)).c_str(),
                         back != none ? ("inside " + parts[i].name).c_str() : "outside it"));
    }
}

}  // namespace materials_detail

std::vector<Surface> split_shells(const Surface& s) {
  const size_t nv = s.num_vertices(), nt = s.num_triangles();
  for (uint32_t v : s.triangles)
    if (v >= nv)
      throw Error(Error::Code::BadInput,
                  format("split_shells: vertex index %u out of range (%zu vertices)", v, nv));
  // Shells by union-find over the triangles' vertices (edge-connected and
  // vertex-connected pieces agree on a manifold surface).
  std::vector<uint32_t> root(nv);
  std::iota(root.begin(), root.end(), 0u);
  auto find = [&](uint32_t v) {
    while (root[v] != v) v = root[v] = root[root[v]];
    return v;
  };
  for (size_t t = 0; t < nt; ++t)
    for (int k = 1; k < 3; ++k) {
      const uint32_t a = find(s.triangles[3 * t]), b = find(s.triangles[3 * t + size_t(k)]);
      if (a != b) root[std::max(a, b)] = std::min(a, b);
    }
  std::map<uint32_t, size_t> shell_of;  // root -> shell, in order of first triangle
  std::vector<Surface> out;
  std::vector<uint32_t> local(nv, 0xffffffffu);
  for (size_t t = 0; t < nt; ++t) {
    const uint32_t r = find(s.triangles[3 * t]);
    auto it = shell_of.find(r);
    if (it == shell_of.end()) {
      it = shell_of.emplace(r, out.size()).first;
      out.emplace_back();
    }
    Surface& shell = out[it->second];
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = s.triangles[3 * t + size_t(k)];
      if (local[v] == 0xffffffffu) {
        local[v] = uint32_t(shell.num_vertices());
        shell.points.insert(shell.points.end(), &s.points[3 * size_t(v)],
                            &s.points[3 * size_t(v)] + 3);
      }
      shell.triangles.push_back(local[v]);
    }
  }
  return out;
}

MaterialComplex build_material_complex(const std::vector<Surface>& materials,
                                       const std::vector<Surface>& voids, int threads) {
  using namespace materials_detail;
  if (materials.empty()) throw Error(Error::Code::Usage, "no material to mesh");
  if (materials.size() > size_t(kMaxMaterials))
    throw Error(Error::Code::Usage,
                format("%zu materials: at most %d", materials.size(), kMaxMaterials));
  MaterialComplex mc;
  std::vector<Part> parts;
  for (size_t i = 0; i < materials.size() + voids.size(); ++i) {
    const bool is_void = i >= materials.size();
    Part part;
    part.surface = is_void ? voids[i - materials.size()] : materials[i];
    part.name =
        is_void ? format("void %zu", i - materials.size() + 1) : format("material %zu", i + 1);
    part.label = is_void ? 0 : int(i + 1);
    try {
      const SurfaceReport r = check_surface(part.surface);
      part.volume = r.volume;
      for (const std::string& what : r.repairs) mc.repairs.push_back(part.name + ": " + what);
    } catch (const Error& e) {
      throw Error(e.code(), part.name + ": " + e.what());
    }
    parts.push_back(std::move(part));
  }

  // One vertex per distinct position, in order of first appearance.
  std::vector<double>& P = mc.surface.points;
  std::map<std::array<double, 3>, uint32_t> welded;
  std::vector<std::vector<uint32_t>> global(parts.size());
  for (size_t i = 0; i < parts.size(); ++i) {
    const Surface& s = parts[i].surface;
    global[i].resize(s.num_vertices());
    for (size_t v = 0; v < s.num_vertices(); ++v) {
      const std::array<double, 3> x{s.points[3 * v], s.points[3 * v + 1], s.points[3 * v + 2]};
      auto it = welded.emplace(x, uint32_t(P.size() / 3)).first;
      if (it->second == P.size() / 3) P.insert(P.end(), x.begin(), x.end());
      global[i][v] = it->second;
    }
  }
  // Triangles on the same three vertices are one.
  std::vector<Entry> entries;
  std::map<std::array<uint32_t, 3>, size_t> entry_of;
  for (size_t i = 0; i < parts.size(); ++i) {
    const Surface& s = parts[i].surface;
    for (size_t t = 0; t < s.num_triangles(); ++t) {
      const std::array<uint32_t, 3> v{global[i][s.triangles[3 * t]],
                                      global[i][s.triangles[3 * t + 1]],
                                      global[i][s.triangles[3 * t + 2]]};
      std::array<uint32_t, 3> key = v;
      std::sort(key.begin(), key.end());
      auto it = entry_of.emplace(key, entries.size()).first;
      if (it->second == entries.size()) entries.push_back(Entry{v, {}});
      Entry& e = entries[it->second];
      // Same orientation iff v is a rotation of e.v.
      const bool same = (v[0] == e.v[0] && v[1] == e.v[1]) || (v[0] == e.v[1] && v[1] == e.v[2]) ||
                        (v[0] == e.v[2] && v[1] == e.v[0]);
      e.at.push_back(Occurrence{uint32_t(i), uint32_t(t), !same});
    }
  }
  refuse_crossings(P, entries, parts, threads);

  // The labeler: every surface, smallest first; its trees answer the
  // inside tests below too.
  std::vector<int> part_labels;
  std::vector<double> part_volumes;
  {
    std::vector<Surface> surfaces;
    for (const Part& p : parts) {
      surfaces.push_back(p.surface);
      part_labels.push_back(p.label);
      part_volumes.push_back(p.volume);
    }
    mc.labeler.build(surfaces, part_labels, part_volumes);
  }
  const std::vector<size_t> order = innermost_first(part_labels, part_volumes);

  // Where each triangle is for each surface: on it (its normal pointing
  // away from the surface's inside, as check_surface orients it), inside
  // or outside it (its centroid's exact ray parity).
  enum : uint8_t { kOut = 0, kIn = 1, kOnFacing = 2, kOnAgainst = 3 };
  const size_t np = parts.size();
  std::vector<uint8_t> where(entries.size() * np);
  parallel_for(entries.size(), threads_or_all(threads), 256, [&](size_t lo, size_t hi) {
    for (size_t e = lo; e < hi; ++e) {
      const Entry& en = entries[e];
      double c[3];
      for (int k = 0; k < 3; ++k)
        c[k] = (P[3 * en.v[0] + k] + P[3 * en.v[1] + k] + P[3 * en.v[2] + k]) / 3;
      uint8_t* w = &where[e * np];
      for (size_t i = 0; i < np; ++i) w[i] = mc.labeler.inside_surface(i, c) ? kIn : kOut;
      for (const Occurrence& o : en.at) w[o.part] = o.reversed ? kOnAgainst : kOnFacing;
    }
  });
  refuse_overlaps(entries, where, parts);

  // The labels in front of (the side of the first occurrence's normal) and
  // behind each triangle: the innermost surface containing that side. A
  // surface through the triangle contains the side its normal does not
  // point to.
  std::vector<int> in_front(entries.size()), in_back(entries.size());
  for (size_t e = 0; e < entries.size(); ++e) {
    const uint8_t* w = &where[e * np];
    int found[2] = {-1, -1};  // front, back
    for (size_t i : order) {
      const bool side[2] = {w[i] == kIn || w[i] == kOnAgainst, w[i] == kIn || w[i] == kOnFacing};
      for (int k = 0; k < 2; ++k)
        if (found[k] < 0 && side[k]) found[k] = parts[i].label;
    }
    in_front[e] = std::max(found[0], 0);
    in_back[e] = std::max(found[1], 0);
  }

  // Boundary triangles first, then the interfaces; each facing its smaller
  // label.
  std::vector<uint32_t> kept_vertex(P.size() / 3, 0);
  for (int pass = 0; pass < 2; ++pass)
    for (size_t e = 0; e < entries.size(); ++e) {
      const int f = in_front[e], b = in_back[e];
      if (f == b || ((std::min(f, b) == 0) != (pass == 0))) continue;
      std::array<uint32_t, 3> v = entries[e].v;
      if (f > b) std::swap(v[1], v[2]);
      mc.surface.triangles.insert(mc.surface.triangles.end(), v.begin(), v.end());
      mc.behind.push_back(std::max(f, b));
      mc.front.push_back(std::min(f, b));
      mc.refs.push_back(std::min(f, b) == 0 ? boundary_ref(std::max(f, b)) : interface_ref(f, b));
      if (pass == 0) ++mc.boundary_triangles;
    }
  if (mc.boundary_triangles == 0)
    throw Error(Error::Code::BadInput, "no material is left: every region is inside a void");

  // Drop the vertices of dropped triangles, keeping the order.
  for (uint32_t v : mc.surface.triangles) kept_vertex[v] = 1;
  std::vector<uint32_t> renumber(P.size() / 3, 0);
  std::vector<double> points;
  for (size_t v = 0; v < kept_vertex.size(); ++v)
    if (kept_vertex[v]) {
      renumber[v] = uint32_t(points.size() / 3);
      points.insert(points.end(), &P[3 * v], &P[3 * v] + 3);
    }
  for (uint32_t& v : mc.surface.triangles) v = renumber[v];
  mc.surface.points = std::move(points);

  // The outer boundary as a closed surface of its own: its report.
  Surface outer;
  outer.points = mc.surface.points;
  outer.triangles.assign(mc.surface.triangles.begin(),
                         mc.surface.triangles.begin() + 3 * mc.boundary_triangles);
  try {
    mc.report = check_surface(outer);
  } catch (const Error& e) {
    throw Error(e.code(), std::string("the outer boundary of the materials: ") + e.what());
  }
  mc.report.repairs = mc.repairs;

  // Per material: the volume of its region (divergence theorem over the
  // triangles it is behind, outward, and in front of, inward) and counts.
  mc.materials.resize(materials.size());
  for (size_t m = 0; m < materials.size(); ++m) mc.materials[m].label = int(m + 1);
  const std::vector<double>& Q = mc.surface.points;
  for (size_t t = 0; t < mc.behind.size(); ++t) {
    const uint32_t* q = &mc.surface.triangles[3 * t];
    const double *a = &Q[3 * size_t(q[0])], *b = &Q[3 * size_t(q[1])], *c = &Q[3 * size_t(q[2])];
    const double v = (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
                      a[2] * (b[0] * c[1] - b[1] * c[0])) /
                     6;
    MaterialInfo& back = mc.materials[size_t(mc.behind[t] - 1)];
    back.input_volume += v;
    if (mc.front[t] == 0) {
      ++back.boundary_triangles;
    } else {
      ++back.interface_triangles;
      MaterialInfo& fr = mc.materials[size_t(mc.front[t] - 1)];
      fr.input_volume -= v;
      ++fr.interface_triangles;
    }
  }
  for (const MaterialInfo& m : mc.materials)
    if (m.boundary_triangles + m.interface_triangles == 0)
      throw Error(Error::Code::BadInput,
                  format("material %d has no region of its own: other surfaces or voids cover "
                         "all of it (the same surface twice?)",
                         m.label));
  return mc;
}

}  // namespace vtm
