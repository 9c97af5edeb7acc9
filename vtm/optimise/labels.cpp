// Compiled as part of vtm.cpp. The tets labelled by material and the
// materials' sub-meshes made valid (labels.h).
#include "labels.h"

#include <algorithm>
#include <array>
#include <functional>
#include <map>
#include <numeric>

#include "../report/quality.h"
#include "../util/parallel.h"

namespace vtm {

namespace labels_detail {

constexpr uint32_t kNoNeighbour = 0xffffffffu;
constexpr int kRounds = 8;

// The tets, their face neighbours and the tets of every vertex.
struct TetGraph {
  const TetMesh& m;
  std::vector<uint32_t> neighbour;  // 4 per tet: across the face opposite corner k
  std::vector<uint32_t> star_first, star;

  explicit TetGraph(const TetMesh& mesh) : m(mesh) {
    const size_t nt = m.num_tets(), nv = m.num_vertices();
    std::vector<std::pair<std::array<uint32_t, 3>, uint32_t>> faces(4 * nt);
    for (size_t t = 0; t < nt; ++t)
      for (int k = 0; k < 4; ++k) {
        std::array<uint32_t, 3> f;
        for (int j = 0, i = 0; j < 4; ++j)
          if (j != k) f[size_t(i++)] = m.tets[4 * t + size_t(j)];
        std::sort(f.begin(), f.end());
        faces[4 * t + size_t(k)] = {f, uint32_t(4 * t + size_t(k))};
      }
    std::sort(faces.begin(), faces.end());
    neighbour.assign(4 * nt, kNoNeighbour);
    for (size_t i = 0; i + 1 < faces.size(); ++i)
      if (faces[i].first == faces[i + 1].first) {
        neighbour[faces[i].second] = faces[i + 1].second / 4;
        neighbour[faces[i + 1].second] = faces[i].second / 4;
        ++i;
      }
    star_first.assign(nv + 1, 0);
    for (uint32_t v : m.tets) ++star_first[v + 1];
    for (size_t v = 0; v < nv; ++v) star_first[v + 1] += star_first[v];
    star.resize(m.tets.size());
    std::vector<uint32_t> fill(star_first.begin(), star_first.end() - 1);
    for (size_t i = 0; i < m.tets.size(); ++i) star[fill[m.tets[i]]++] = uint32_t(i / 4);
  }
  const uint32_t* corners(uint32_t t) const { return &m.tets[4 * size_t(t)]; }
  bool has(uint32_t t, uint32_t v) const {
    const uint32_t* q = corners(t);
    return q[0] == v || q[1] == v || q[2] == v || q[3] == v;
  }
};

// The tets around an element (an edge ab, or a vertex a when b == kNoNeighbour)
// in groups: face-connected through faces that contain the element, tets
// of the same label "is m" together.
struct Groups {
  std::vector<uint32_t> tets;   // around the element
  std::vector<uint32_t> group;  // per tet of tets
  size_t count = 0;
};

Groups groups_around(const TetGraph& g, const std::vector<int>& label, uint32_t a, uint32_t b,
                     int m) {
  Groups out;
  for (uint32_t i = g.star_first[a]; i < g.star_first[a + 1]; ++i)
    if (b == kNoNeighbour || g.has(g.star[i], b)) out.tets.push_back(g.star[i]);
  std::vector<uint32_t> root(out.tets.size());
  std::iota(root.begin(), root.end(), 0u);
  auto find = [&](uint32_t x) {
    while (root[x] != x) x = root[x] = root[root[x]];
    return x;
  };
  for (size_t i = 0; i < out.tets.size(); ++i) {
    const uint32_t t = out.tets[i];
    const uint32_t* q = g.corners(t);
    for (int k = 0; k < 4; ++k) {
      // The face opposite corner k contains the element?
      if (q[k] == a || q[k] == b) continue;
      const uint32_t u = g.neighbour[4 * size_t(t) + size_t(k)];
      if (u == kNoNeighbour || (label[u] == m) != (label[t] == m)) continue;
      const size_t j = size_t(std::find(out.tets.begin(), out.tets.end(), u) - out.tets.begin());
      if (j == out.tets.size()) continue;
      const uint32_t x = find(uint32_t(i)), y = find(uint32_t(j));
      if (x != y) root[std::max(x, y)] = std::min(x, y);
    }
  }
  out.group.resize(out.tets.size());
  std::vector<uint32_t> id(out.tets.size(), kNoNeighbour);
  for (size_t i = 0; i < out.tets.size(); ++i) {
    const uint32_t r = find(uint32_t(i));
    if (id[r] == kNoNeighbour) id[r] = uint32_t(out.count++);
    out.group[i] = id[r];
  }
  return out;
}

// The boundary faces of label m around the element, as fans: the number
// of connected pieces of their link edges (2 per face).
size_t fans_around(const TetGraph& g, const std::vector<int>& label, uint32_t a, uint32_t b,
                   int m) {
  std::vector<std::pair<uint32_t, uint32_t>> links;
  size_t edge_faces = 0;
  for (uint32_t i = g.star_first[a]; i < g.star_first[a + 1]; ++i) {
    const uint32_t t = g.star[i];
    if (label[t] != m || (b != kNoNeighbour && !g.has(t, b))) continue;
    const uint32_t* q = g.corners(t);
    for (int k = 0; k < 4; ++k) {
      if (q[k] == a || q[k] == b) continue;
      const uint32_t u = g.neighbour[4 * size_t(t) + size_t(k)];
      if (u != kNoNeighbour && label[u] == m) continue;
      if (b != kNoNeighbour) {  // an edge: its boundary faces, two per fan
        ++edge_faces;
        continue;
      }
      uint32_t other[2], n = 0;
      for (int j = 0; j < 4; ++j)
        if (j != k && q[j] != a) other[n++] = q[j];
      links.emplace_back(other[0], other[1]);
    }
  }
  if (b != kNoNeighbour) return edge_faces / 2;
  std::map<uint32_t, uint32_t> root;
  std::function<uint32_t(uint32_t)> find = [&](uint32_t x) {
    auto it = root.find(x);
    if (it == root.end()) return root[x] = x;
    return it->second == x ? x : it->second = find(it->second);
  };
  for (const auto& l : links) {
    const uint32_t x = find(l.first), y = find(l.second);
    if (x != y) root[std::max(x, y)] = std::min(x, y);
  }
  size_t pieces = 0;
  for (const auto& r : root) pieces += find(r.first) == r.first;
  return pieces;
}

// Repairs the element (edge ab, or vertex a) of label m by the smallest
// relabelling (labels.h); false if none applies.
bool repair_element(const TetGraph& g, std::vector<int>& label, uint32_t a, uint32_t b, int m,
                    size_t& relabelled) {
  const Groups gr = groups_around(g, label, a, b, m);
  // Per group: its size, whether it is of m, the labels next to it and
  // the m-groups next to it.
  std::vector<size_t> size(gr.count, 0);
  std::vector<uint8_t> is_m(gr.count, 0);
  std::vector<std::map<int, size_t>> next_labels(gr.count);
  std::vector<std::vector<uint32_t>> next_groups(gr.count);
  for (size_t i = 0; i < gr.tets.size(); ++i) {
    const uint32_t t = gr.tets[i];
    ++size[gr.group[i]];
    is_m[gr.group[i]] = label[t] == m;
    const uint32_t* q = g.corners(t);
    for (int k = 0; k < 4; ++k) {
      if (q[k] == a || q[k] == b) continue;
      const uint32_t u = g.neighbour[4 * size_t(t) + size_t(k)];
      if (u == kNoNeighbour) continue;
      const size_t j = size_t(std::find(gr.tets.begin(), gr.tets.end(), u) - gr.tets.begin());
      if (j == gr.tets.size() || gr.group[j] == gr.group[i]) continue;
      ++next_labels[gr.group[i]][label[u]];
      std::vector<uint32_t>& ng = next_groups[gr.group[i]];
      if (std::find(ng.begin(), ng.end(), gr.group[j]) == ng.end()) ng.push_back(gr.group[j]);
    }
  }
  size_t best = SIZE_MAX, best_group = 0;
  int best_label = 0;
  for (size_t c = 0; c < gr.count; ++c) {
    if (size[c] >= best) continue;
    if (is_m[c]) {
      // Given to the material most of its neighbours have.
      int to = 0;
      size_t most = 0;
      for (const auto& [l, n] : next_labels[c])
        if (l != m && n > most) to = l, most = n;
      if (to == 0) continue;
      best = size[c], best_group = c, best_label = to;
    } else {
      size_t m_next = 0;
      for (uint32_t o : next_groups[c]) m_next += is_m[o];
      if (m_next < 2) continue;
      best = size[c], best_group = c, best_label = m;
    }
  }
  if (best == SIZE_MAX) return false;
  for (size_t i = 0; i < gr.tets.size(); ++i)
    if (gr.group[i] == best_group) label[gr.tets[i]] = best_label, ++relabelled;
  return true;
}

}  // namespace labels_detail

LabelStats label_materials(TetMesh& mesh, const MaterialLabeler& labeler, int threads,
                           const Canceller* cancel) {
  using namespace labels_detail;
  LabelStats stats;
  const size_t nt = mesh.num_tets(), nv = mesh.num_vertices();
  std::vector<int> label(nt, 0);
  const double* P = mesh.points.data();
  parallel_for(nt, threads_or_all(threads), 512, [&](size_t lo, size_t hi) {
    for (size_t t = lo; t < hi; ++t) {
      const uint32_t* q = &mesh.tets[4 * t];
      double c[3];
      for (int k = 0; k < 3; ++k)
        c[k] = (P[3 * size_t(q[0]) + size_t(k)] + P[3 * size_t(q[1]) + size_t(k)] +
                P[3 * size_t(q[2]) + size_t(k)] + P[3 * size_t(q[3]) + size_t(k)]) /
               4;
      label[t] = labeler.label(c);
    }
  });
  poll(cancel);
  const TetGraph g(mesh);
  // Outside every material: the label most face neighbours have, spread
  // inward from the labelled tets, in tet order, round after round.
  for (bool changed = true; changed;) {
    changed = false;
    std::vector<int> next = label;
    for (size_t t = 0; t < nt; ++t) {
      if (label[t] != 0) continue;
      std::map<int, int> count;
      for (int k = 0; k < 4; ++k) {
        const uint32_t u = g.neighbour[4 * t + size_t(k)];
        if (u != kNoNeighbour && label[u] != 0) ++count[label[u]];
      }
      int best = 0, most = 0;
      for (const auto& [l, n] : count)
        if (n > most) best = l, most = n;
      if (best != 0) next[t] = best, changed = true, ++stats.by_neighbours;
    }
    label = std::move(next);
  }
  for (int& l : label)
    if (l == 0) l = 1;  // a piece with no labelled tet at all (cannot happen on a valid run)

  // The pinched edges and vertices of every label, repaired round by round.
  for (int round = 0; round < kRounds; ++round) {
    poll(cancel);
    size_t found = 0;
    // Edges: those in more than two boundary faces of a label.
    std::map<std::pair<uint64_t, int>, int> faces_on;
    for (size_t t = 0; t < nt; ++t) {
      const uint32_t* q = &mesh.tets[4 * t];
      for (int k = 0; k < 4; ++k) {
        const uint32_t u = g.neighbour[4 * t + size_t(k)];
        if (u != kNoNeighbour && label[u] == label[t]) continue;
        uint32_t f[3], n = 0;
        for (int j = 0; j < 4; ++j)
          if (j != k) f[n++] = q[j];
        for (int e = 0; e < 3; ++e) {
          const uint32_t x = std::min(f[e], f[(e + 1) % 3]), y = std::max(f[e], f[(e + 1) % 3]);
          ++faces_on[{(uint64_t(x) << 32) | y, label[t]}];
        }
      }
    }
    for (const auto& [key, count] : faces_on) {
      if (count <= 2) continue;
      const uint32_t a = uint32_t(key.first >> 32), b = uint32_t(key.first & 0xffffffffu);
      if (fans_around(g, label, a, b, key.second) <= 1) continue;  // repaired meanwhile
      ++found;
      if (repair_element(g, label, a, b, key.second, stats.relabelled)) ++stats.edges_repaired;
    }
    // Vertices: boundary faces of a label in more than one fan.
    for (uint32_t v = 0; v < nv; ++v) {
      std::vector<int> here;
      for (uint32_t i = g.star_first[v]; i < g.star_first[v + 1]; ++i)
        if (std::find(here.begin(), here.end(), label[g.star[i]]) == here.end())
          here.push_back(label[g.star[i]]);
      for (int m : here) {
        if (fans_around(g, label, v, kNoNeighbour, m) <= 1) continue;
        ++found;
        if (repair_element(g, label, v, kNoNeighbour, m, stats.relabelled))
          ++stats.vertices_repaired;
      }
    }
    if (found == 0) break;
  }
  mesh.tet_refs = std::move(label);
  mesh.triangles = region_triangles(mesh, &mesh.triangle_refs);
  return stats;
}

}  // namespace vtm
