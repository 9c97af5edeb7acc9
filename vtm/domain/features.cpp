// Compiled as part of vtm.cpp. Sharp features: creases, polylines, corners.
#include "features.h"

#include <algorithm>
#include <cmath>

#include "../util/kdtree.h"
#include "../util/parallel.h"
#include "../util/vec3.h"

namespace vtm {

EdgeAdjacency edge_adjacency(const Surface& s) {
  const size_t nt = s.num_triangles();
  // Half-edges keyed by (min, max) vertex, sorted: the triangles of one edge
  // become neighbours. The key's low bits carry nothing, so pair it with the
  // half-edge number (triangle * 3 + k) for a deterministic order.
  std::vector<std::pair<uint64_t, uint32_t>> half(3 * nt);
  for (size_t f = 0; f < nt; ++f)
    for (int k = 0; k < 3; ++k) {
      uint32_t a = s.triangles[3 * f + k], b = s.triangles[3 * f + (k + 1) % 3];
      if (a > b) std::swap(a, b);
      half[3 * f + k] = {(uint64_t(a) << 32) | b, uint32_t(3 * f + k)};
    }
  std::sort(half.begin(), half.end());

  EdgeAdjacency adj;
  adj.face_edges.resize(3 * nt);
  for (size_t i = 0; i < half.size();) {
    size_t j = i + 1;
    while (j < half.size() && half[j].first == half[i].first) ++j;
    const uint32_t e = uint32_t(adj.num_edges());
    adj.edges.push_back(uint32_t(half[i].first >> 32));
    adj.edges.push_back(uint32_t(half[i].first & 0xFFFFFFFFu));
    adj.edge_faces.push_back(half[i].second / 3);
    adj.edge_faces.push_back(j - i >= 2 ? half[i + 1].second / 3 : kNoFace);
    adj.manifold.push_back(j - i == 2 ? 1 : 0);
    for (size_t h = i; h < j; ++h) adj.face_edges[half[h].second] = e;
    i = j;
  }
  return adj;
}

std::vector<uint32_t> edge_indices(const EdgeAdjacency& adj, const std::vector<uint32_t>& pairs) {
  std::vector<uint32_t> out;
  out.reserve(pairs.size() / 2);
  const size_t ne = adj.num_edges();
  for (size_t i = 0; 2 * i + 1 < pairs.size(); ++i) {
    const uint32_t a = pairs[2 * i], b = pairs[2 * i + 1];
    // adj.edges is sorted by (a, b): binary search over the edge indices.
    size_t lo = 0, hi = ne;
    while (lo < hi) {
      const size_t mid = (lo + hi) / 2;
      const uint32_t ma = adj.edges[2 * mid], mb = adj.edges[2 * mid + 1];
      if (ma < a || (ma == a && mb < b))
        lo = mid + 1;
      else
        hi = mid;
    }
    if (lo < ne && adj.edges[2 * lo] == a && adj.edges[2 * lo + 1] == b)
      out.push_back(uint32_t(lo));
  }
  return out;
}

namespace features_detail {

// detect_features without the filters; crease edges listed in `dropped`
// (pairs a < b, sorted) are left out.
Features detect_creases(const Surface& s, const EdgeAdjacency& adj, double angle_degrees,
                        const std::vector<std::pair<uint32_t, uint32_t>>& dropped) {
  Features out;
  if (!(angle_degrees > 0)) return out;

  const size_t nt = s.num_triangles();
  std::vector<double> normal(3 * nt);
  for (size_t f = 0; f < nt; ++f) {
    const double* a = &s.points[3 * s.triangles[3 * f]];
    const double* b = &s.points[3 * s.triangles[3 * f + 1]];
    const double* c = &s.points[3 * s.triangles[3 * f + 2]];
    const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    normal[3 * f] = u[1] * v[2] - u[2] * v[1];
    normal[3 * f + 1] = u[2] * v[0] - u[0] * v[2];
    normal[3 * f + 2] = u[0] * v[1] - u[1] * v[0];
  }
  const double threshold = angle_degrees * 3.141592653589793 / 180.0;

  // Crease edges, already sorted since adj.edges is.
  for (size_t e = 0; e < adj.num_edges(); ++e) {
    bool crease;
    if (!adj.manifold[e]) {
      crease = true;
    } else {
      const double* n = &normal[3 * adj.edge_faces[2 * e]];
      const double* m = &normal[3 * adj.edge_faces[2 * e + 1]];
      const double c[3] = {n[1] * m[2] - n[2] * m[1], n[2] * m[0] - n[0] * m[2],
                           n[0] * m[1] - n[1] * m[0]};
      const double sine = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
      const double cosine = n[0] * m[0] + n[1] * m[1] + n[2] * m[2];
      // atan2 stays accurate for angles near 0 and pi, where acos does not;
      // a zero normal gives atan2(0, 0) = 0: not a crease.
      crease = std::atan2(sine, cosine) > threshold;
    }
    if (crease && !dropped.empty() &&
        std::binary_search(dropped.begin(), dropped.end(),
                           std::make_pair(adj.edges[2 * e], adj.edges[2 * e + 1])))
      crease = false;
    if (crease) {
      out.edges.push_back(adj.edges[2 * e]);
      out.edges.push_back(adj.edges[2 * e + 1]);
    }
  }
  const size_t ne = out.num_edges();
  if (ne == 0) {
    out.polyline_offsets.push_back(0);
    return out;
  }

  // Crease graph in compressed rows: the crease edges at each vertex, in
  // increasing edge order (so walks are deterministic).
  const size_t nv = s.num_vertices();
  std::vector<uint32_t> start(nv + 1, 0);
  for (uint32_t v : out.edges) ++start[v + 1];
  for (size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  std::vector<uint32_t> incident(2 * ne), fill(start.begin(), start.end() - 1);
  for (uint32_t e = 0; e < ne; ++e) {
    incident[fill[out.edges[2 * e]]++] = e;
    incident[fill[out.edges[2 * e + 1]]++] = e;
  }
  auto degree = [&](uint32_t v) { return start[v + 1] - start[v]; };
  auto other = [&](uint32_t e, uint32_t v) {
    return out.edges[2 * e] == v ? out.edges[2 * e + 1] : out.edges[2 * e];
  };

  for (uint32_t v = 0; v < nv; ++v)
    if (degree(v) == 1 || degree(v) >= 3) out.corners.push_back(v);
  std::vector<uint8_t> is_corner(nv, 0);
  for (uint32_t v : out.corners) is_corner[v] = 1;

  std::vector<uint8_t> used(ne, 0);
  out.polyline_offsets.push_back(0);
  // Walks from v along edge e until a corner or back at the start.
  auto walk = [&](uint32_t v, uint32_t e) {
    const uint32_t first = v;
    out.polyline_vertices.push_back(v);
    for (;;) {
      used[e] = 1;
      out.polyline_edges.push_back(e);
      v = other(e, v);
      out.polyline_vertices.push_back(v);
      if (is_corner[v] || v == first) break;
      // An inner vertex has exactly two crease edges: leave by the other one.
      const uint32_t* inc = &incident[start[v]];
      e = inc[0] == e ? inc[1] : inc[0];
      if (used[e]) break;  // cannot happen on degree-2 chains; guards loops
    }
    out.polyline_offsets.push_back(uint32_t(out.polyline_vertices.size()));
  };
  for (uint32_t c : out.corners)
    for (uint32_t i = start[c]; i < start[c + 1]; ++i)
      if (!used[incident[i]]) walk(c, incident[i]);
  // What is left are closed loops through no corner.
  for (uint32_t v = 0; v < nv; ++v)
    for (uint32_t i = start[v]; i < start[v + 1]; ++i)
      if (!used[incident[i]]) walk(v, incident[i]);
  return out;
}

// Length of the polyline p of f.
double polyline_length(const Surface& s, const Features& f, size_t p) {
  double length = 0;
  for (size_t i = f.polyline_offsets[p]; i + 1 < f.polyline_offsets[p + 1]; ++i) {
    const double* a = &s.points[3 * size_t(f.polyline_vertices[i])];
    const double* b = &s.points[3 * size_t(f.polyline_vertices[i + 1])];
    length += std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                        (a[2] - b[2]) * (a[2] - b[2]));
  }
  return length;
}

// The crease edges (as vertex pairs a < b) of the crowded polylines of f.
// Two creases closer than r are one fold at the mesh's scale (a chamfer
// narrower than the tets, the facets of a thin faceted tube): one of them
// is kept, longest first. A polyline is dropped when it runs closer than r
// to a kept one over at least kCrowdedShare of its length, not counting 2r
// at each end of an open one (where creases meet at corners). Samples
// every r/2 along the polylines, in a kd-tree.
std::vector<std::pair<uint32_t, uint32_t>> crowded_creases(const Surface& s, const Features& f,
                                                           double r, double* keep_radius) {
  *keep_radius = 0;
  std::vector<double> xyz, arc, lengths(f.num_polylines(), 0.0);
  std::vector<uint32_t> owner;
  for (size_t p = 0; p < f.num_polylines(); ++p) {
    double along = 0;
    for (size_t i = f.polyline_offsets[p]; i + 1 < f.polyline_offsets[p + 1]; ++i) {
      const double* a = &s.points[3 * size_t(f.polyline_vertices[i])];
      const double* b = &s.points[3 * size_t(f.polyline_vertices[i + 1])];
      double d[3];
      vec3::sub(b, a, d);
      const double length = vec3::norm(d);
      const double steps = std::max(1.0, std::ceil(length / (0.5 * r)));
      // Creases far longer than the mesh's edges: no crowding judged.
      if (!(double(arc.size()) + steps <= double(kMaxCrowdingSamples))) return {};
      for (size_t k = 0; k < size_t(steps); ++k) {
        const double t = (double(k) + 0.5) / steps;
        for (int c = 0; c < 3; ++c) xyz.push_back(a[c] + t * d[c]);
        arc.push_back(along + t * length);
        owner.push_back(uint32_t(p));
      }
      along += length;
    }
    lengths[p] = along;
  }
  const PointTree tree(xyz.data(), arc.size());
  std::vector<uint32_t> first(f.num_polylines() + 1, 0);  // samples of each polyline
  for (uint32_t p : owner) ++first[p + 1];
  for (size_t p = 0; p < f.num_polylines(); ++p) first[p + 1] += first[p];
  std::vector<uint32_t> order(f.num_polylines());
  for (uint32_t p = 0; p < order.size(); ++p) order[p] = p;
  std::stable_sort(order.begin(), order.end(),
                   [&lengths](uint32_t x, uint32_t y) { return lengths[x] > lengths[y]; });
  std::vector<uint8_t> kept(f.num_polylines(), 0);
  std::vector<std::pair<uint32_t, double>> near;
  std::vector<std::pair<uint32_t, uint32_t>> out;
  std::vector<double> gaps;  // per crowded sample, the distance to the nearest kept crease
  double keep = INFINITY;
  for (uint32_t p : order) {
    size_t judged = 0;
    gaps.clear();
    for (uint32_t i = first[p]; i < first[p + 1]; ++i) {
      if (!f.polyline_closed(p) && (arc[i] < 2 * r || arc[i] > lengths[p] - 2 * r)) continue;
      ++judged;
      tree.within(&xyz[3 * i], r * r, near);
      double gap2 = INFINITY;
      for (const auto& hit : near)
        if (kept[owner[hit.first]]) gap2 = std::min(gap2, hit.second);
      if (gap2 < INFINITY) gaps.push_back(std::sqrt(gap2));
    }
    if (judged == 0 || double(gaps.size()) < kCrowdedShare * double(judged)) {
      kept[p] = 1;
      continue;
    }
    // Below this radius, fewer than kCrowdedShare of its samples would
    // have a kept crease near: the polyline would stay.
    const size_t at = size_t(std::ceil(kCrowdedShare * double(judged))) - 1;
    std::nth_element(gaps.begin(), gaps.begin() + std::ptrdiff_t(at), gaps.end());
    keep = std::min(keep, gaps[at]);
    const uint32_t* v = &f.polyline_vertices[f.polyline_offsets[p]];
    for (size_t i = 0; i + 1 < f.polyline_offsets[p + 1] - f.polyline_offsets[p]; ++i)
      out.emplace_back(std::min(v[i], v[i + 1]), std::max(v[i], v[i + 1]));
  }
  std::sort(out.begin(), out.end());
  if (!out.empty()) *keep_radius = keep;
  return out;
}

}  // namespace features_detail

namespace features_detail {

ScaleAngles crease_at_scale(const Surface& s, const EdgeAdjacency& adj, const FaceFrames& frames,
                            uint32_t e, double radius, std::vector<uint32_t>& stamp, uint32_t mark,
                            std::vector<uint32_t>& queue) {
  ScaleAngles out;
  const uint32_t f1 = adj.edge_faces[2 * e], f2 = adj.edge_faces[2 * e + 1];
  const uint32_t a = adj.edges[2 * e], b = adj.edges[2 * e + 1];
  const double* pa = &s.points[3 * size_t(a)];
  const double* pb = &s.points[3 * size_t(b)];
  const double m[3] = {0.5 * (pa[0] + pb[0]), 0.5 * (pa[1] + pb[1]), 0.5 * (pa[2] + pb[2])};
  double d[3] = {pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2]};
  const double dl = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  if (!(dl > 0)) return out;
  for (double& x : d) x /= dl;
  // The direction into each face, perpendicular to the edge: faces lie on
  // the side of the bisecting plane (normal s1 - s2) of their own triangle.
  auto into = [&](uint32_t f, double* dir) {
    const double* c = &frames.centroid[3 * size_t(f)];
    double v[3] = {c[0] - m[0], c[1] - m[1], c[2] - m[2]};
    const double t = v[0] * d[0] + v[1] * d[1] + v[2] * d[2];
    for (int k = 0; k < 3; ++k) v[k] -= t * d[k];
    const double l = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int k = 0; k < 3; ++k) dir[k] = l > 0 ? v[k] / l : 0.0;
  };
  double s1[3], s2[3];
  into(f1, s1);
  into(f2, s2);
  double split[3] = {s1[0] - s2[0], s1[1] - s2[1], s1[2] - s2[2]};
  if (split[0] * split[0] + split[1] * split[1] + split[2] * split[2] < 1e-12)
    for (int k = 0; k < 3; ++k) split[k] = s1[k];

  // The patch: faces reachable from f1 and f2 through faces with a corner
  // within `radius` of the edge's midpoint (at least 3/4 of the edge's own
  // length, so that a coarse input still has neighbours to compare), never
  // across e itself nor across a hard crease (a fold no tessellation of a
  // smooth surface or noise makes at the mesh's scale).
  const double reach = std::max(radius, 0.75 * dl);
  const double r2 = reach * reach;
  auto within = [&](uint32_t f) {
    for (int k = 0; k < 3; ++k) {
      const double* p = &s.points[3 * size_t(s.triangles[3 * size_t(f) + size_t(k)])];
      const double q[3] = {p[0] - m[0], p[1] - m[1], p[2] - m[2]};
      if (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] < r2) return true;
    }
    return false;
  };
  queue.clear();
  queue.push_back(f1);
  queue.push_back(f2);
  stamp[f1] = stamp[f2] = mark;
  for (size_t i = 0; i < queue.size() && queue.size() < kMaxPatchFaces; ++i) {
    const uint32_t f = queue[i];
    for (int k = 0; k < 3; ++k) {
      const uint32_t g_e = adj.face_edges[3 * size_t(f) + size_t(k)];
      if (g_e == e || !adj.manifold[g_e] || frames.edge_angle[g_e] > kHardAngle) continue;
      const uint32_t g =
          adj.edge_faces[2 * g_e] == f ? adj.edge_faces[2 * g_e + 1] : adj.edge_faces[2 * g_e];
      if (stamp[g] == mark || !within(g)) continue;
      stamp[g] = mark;
      queue.push_back(g);
    }
  }
  // Mean normals of the two sides, weighted by area (capped at radius^2 so
  // that one large face does not outweigh the patch).
  double n[2][3] = {{0, 0, 0}, {0, 0, 0}}, wsum[2] = {0, 0};
  std::vector<uint8_t> side_of(queue.size());
  for (size_t i = 0; i < queue.size(); ++i) {
    const uint32_t f = queue[i];
    const double* c = &frames.centroid[3 * size_t(f)];
    const double t = (c[0] - m[0]) * split[0] + (c[1] - m[1]) * split[1] + (c[2] - m[2]) * split[2];
    const int side = f == f1 ? 0 : f == f2 ? 1 : (t >= 0 ? 0 : 1);
    side_of[i] = uint8_t(side);
    const double w = std::min(frames.area[f], r2);
    for (int k = 0; k < 3; ++k) n[side][k] += w * frames.normal[3 * size_t(f) + size_t(k)];
    wsum[side] += w;
  }
  auto angle = [](const double* u, const double* v) {
    double c[3];
    vec3::cross(u, v, c);
    return std::atan2(vec3::norm(c), vec3::dot(u, v));
  };
  out.jump = angle(n[0], n[1]);
  // The spread of each side: the mean angle of its faces' normals to the
  // side's mean normal, the bending the surface has anyway at this scale.
  // (A weighted median ignores the faces of a third surface near a corner
  // better, but lets more noise through on scans: the sweep's organic
  // models kept up to twice as many crease edges.)
  double spread[2] = {0, 0};
  for (size_t i = 0; i < queue.size(); ++i) {
    const uint32_t f = queue[i];
    const int side = side_of[i];
    spread[side] += std::min(frames.area[f], r2) * angle(&frames.normal[3 * size_t(f)], n[side]);
  }
  for (int k = 0; k < 2; ++k) spread[k] = wsum[k] > 0 ? spread[k] / wsum[k] : 0.0;
  out.spread = std::max(spread[0], spread[1]);
  out.faces = queue.size();
  return out;
}

FaceFrames face_frames(const Surface& s, const EdgeAdjacency& adj) {
  const size_t nt = s.num_triangles();
  FaceFrames fr;
  fr.normal.resize(3 * nt);
  fr.centroid.resize(3 * nt);
  fr.area.resize(nt);
  for (size_t f = 0; f < nt; ++f) {
    const double* a = &s.points[3 * size_t(s.triangles[3 * f])];
    const double* b = &s.points[3 * size_t(s.triangles[3 * f + 1])];
    const double* c = &s.points[3 * size_t(s.triangles[3 * f + 2])];
    const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    double n[3];
    vec3::cross(u, v, n);
    const double l = vec3::norm(n);
    for (int k = 0; k < 3; ++k) {
      fr.normal[3 * f + size_t(k)] = l > 0 ? n[k] / l : 0.0;
      fr.centroid[3 * f + size_t(k)] = (a[k] + b[k] + c[k]) / 3;
    }
    fr.area[f] = 0.5 * l;
  }
  fr.edge_angle.assign(adj.num_edges(), 0.0);
  for (size_t e = 0; e < adj.num_edges(); ++e) {
    if (!adj.manifold[e]) continue;
    const double* n = &fr.normal[3 * size_t(adj.edge_faces[2 * e])];
    const double* m = &fr.normal[3 * size_t(adj.edge_faces[2 * e + 1])];
    double c[3];
    vec3::cross(n, m, c);
    fr.edge_angle[e] = std::atan2(vec3::norm(c), vec3::dot(n, m));
  }
  return fr;
}

}  // namespace features_detail

Features detect_features(const Surface& s, double angle_degrees, double min_isolated_length) {
  FeatureOptions o;
  o.angle_degrees = angle_degrees;
  o.min_isolated_length = min_isolated_length;
  return detect_features(s, o);
}

Features detect_features(const Surface& s, const FeatureOptions& options) {
  using namespace features_detail;
  const EdgeAdjacency adj = edge_adjacency(s);
  const double angle_degrees = options.angle_degrees;
  // The edges of made-up triangles are never creases.
  std::vector<std::pair<uint32_t, uint32_t>> made_up;
  for (size_t t = options.smooth_from; t < s.num_triangles(); ++t)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = s.triangles[3 * t + k], b = s.triangles[3 * t + (k + 1) % 3];
      made_up.emplace_back(std::min(a, b), std::max(a, b));
    }
  if (!options.border_creases)
    for (size_t e = 0; e < adj.num_edges(); ++e)
      if (adj.edge_faces[2 * e + 1] == kNoFace)
        made_up.emplace_back(adj.edges[2 * e], adj.edges[2 * e + 1]);
  auto creases_without = [&](std::vector<std::pair<uint32_t, uint32_t>> d) {
    d.insert(d.end(), made_up.begin(), made_up.end());
    std::sort(d.begin(), d.end());
    return detect_creases(s, adj, angle_degrees, d);
  };
  Features f = made_up.empty() ? detect_creases(s, adj, angle_degrees, {}) : creases_without({});
  f.candidate_edges = f.num_edges();
  if (f.num_edges() == 0) return f;
  std::vector<std::pair<uint32_t, uint32_t>> dropped;

  // At the mesh's scale: a candidate stays a crease only if the surface
  // folds there by more than the angle over a patch about one target edge
  // wide, and by more than the bending its two sides already have.
  if (options.scale > 0) {
    const FaceFrames frames = face_frames(s, adj);
    // Candidate edges in adjacency numbering (f.edges is a sorted subset).
    const std::vector<uint32_t> cand = edge_indices(adj, f.edges);
    const double threshold = angle_degrees * 3.141592653589793 / 180.0;
    std::vector<uint8_t> keep(cand.size(), 1);
    const unsigned threads = threads_or_all(options.threads);
    parallel_for(cand.size(), threads, 256, [&](size_t begin, size_t end) {
      std::vector<uint32_t> stamp(s.num_triangles(), 0), queue;
      uint32_t mark = 0;
      for (size_t i = begin; i < end; ++i) {
        const uint32_t e = cand[i];
        if (!adj.manifold[e]) continue;  // borders and non-manifold edges stay
        const ScaleAngles sa =
            crease_at_scale(s, adj, frames, e, options.scale, stamp, ++mark, queue);
        // A hard fold between the edge's own triangles is judged against
        // its sides' spread once, not twice: near a corner the patch takes
        // in faces of the other creases, whose spread says little about it.
        const bool hard = frames.edge_angle[e] > kHardAngle;
        keep[i] = sa.jump - (hard ? 1.0 : kSpreadWeight) * sa.spread > threshold;
      }
    });
    for (size_t i = 0; i < cand.size(); ++i)
      if (!keep[i]) dropped.emplace_back(adj.edges[2 * cand[i]], adj.edges[2 * cand[i] + 1]);
    if (!dropped.empty())
      f = made_up.empty() ? detect_creases(s, adj, angle_degrees, dropped)
                          : creases_without(dropped);
    f.smooth_at_scale = dropped.size();
  }

  // The creases again without the dropped edges, keeping what the filters
  // counted so far.
  auto redetect = [&]() {
    std::sort(dropped.begin(), dropped.end());
    const Features counts = f;
    f = made_up.empty() ? detect_creases(s, adj, angle_degrees, dropped) : creases_without(dropped);
    f.smooth_at_scale = counts.smooth_at_scale;
    f.crowded_dropped = counts.crowded_dropped;
    f.crowded_keep_scale = counts.crowded_keep_scale;
  };

  // Crowded creases: where two creases run closer than a fraction of a
  // target edge, no mesh can follow both without slivers between them (the
  // ledges of thin blades, a chamfer narrower than the tets).
  if (options.scale > 0 && f.num_edges() > 0) {
    double keep_radius = 0;
    std::vector<std::pair<uint32_t, uint32_t>> crowded =
        crowded_creases(s, f, kCrowdedDistance * options.scale, &keep_radius);
    if (!crowded.empty()) {
      f.crowded_dropped = crowded.size();
      f.crowded_keep_scale = keep_radius / kCrowdedDistance;
      dropped.insert(dropped.end(), crowded.begin(), crowded.end());
      redetect();
    }
  }

  // Short isolated creases: open polylines whose two ends touch no other
  // crease, shorter than min_isolated_length times the bounding-box
  // diagonal or than two target edges (no mesh edge can follow them).
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (size_t v = 0; v < s.num_vertices(); ++v)
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], s.points[3 * v + size_t(k)]);
      hi[k] = std::max(hi[k], s.points[3 * v + size_t(k)]);
    }
  const double diagonal =
      std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                (hi[2] - lo[2]) * (hi[2] - lo[2]));
  const double shortest =
      std::max((options.min_isolated_length > 0 ? options.min_isolated_length : 0.0) * diagonal,
               options.scale > 0 ? 2 * options.scale : 0.0);
  const size_t before_short = dropped.size();
  if (shortest > 0 && f.num_edges() > 0) {
    std::vector<uint32_t> degree(s.num_vertices(), 0);
    for (uint32_t v : f.edges) ++degree[v];
    for (size_t p = 0; p < f.num_polylines(); ++p) {
      const uint32_t* v = &f.polyline_vertices[f.polyline_offsets[p]];
      const size_t m = f.polyline_offsets[p + 1] - f.polyline_offsets[p];
      if (f.polyline_closed(p) || degree[v[0]] != 1 || degree[v[m - 1]] != 1) continue;
      if (!(polyline_length(s, f, p) < shortest)) continue;
      for (size_t i = 0; i + 1 < m; ++i)
        dropped.emplace_back(std::min(v[i], v[i + 1]), std::max(v[i], v[i + 1]));
    }
  }
  const size_t short_dropped = dropped.size() - before_short;
  if (short_dropped > 0) {
    redetect();
  }
  f.candidate_edges = f.num_edges() + dropped.size();
  f.short_dropped = short_dropped;
  return f;
}

}  // namespace vtm
