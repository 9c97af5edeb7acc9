// Compiled as part of vtm.cpp. Quadrature samples on the surface, the
// creases and the corners.
#include "quadrature.h"
#include "../util/parallel.h"
#include "../util/random.h"
#include "../util/vec3.h"
#include "../../delaunay/spatial_sort.h"  // hilbert_keys

#include <algorithm>
#include <cmath>

namespace vtm {

namespace quadrature_detail {

using SampleRng = SplitMix64;

// The triangles in the order of the Delaunay kernel's Hilbert curve through
// their centroids (ties by index). The optimiser walks each sample to its
// nearest vertex from the last one and adds it to that vertex's sums: laid
// out in this order, consecutive samples are near in space, so they touch
// the same few vertices while those are in cache, whatever order the input
// lists its triangles in.
std::vector<uint32_t> triangles_along_curve(const Surface& s) {
  const size_t nt = s.num_triangles();
  std::vector<double> centroid(3 * nt);
  for (size_t f = 0; f < nt; ++f)
    for (size_t d = 0; d < 3; ++d) {
      double x = 0;
      for (size_t k = 0; k < 3; ++k) x += s.points[3 * size_t(s.triangles[3 * f + k]) + d];
      centroid[3 * f + d] = x / 3;
    }
  std::vector<uint32_t> key;
  vtm_delaunay::hilbert_keys(centroid.data(), nt, key);
  std::vector<uint32_t> order(nt);
  for (size_t f = 0; f < nt; ++f) order[f] = uint32_t(f);
  std::sort(order.begin(), order.end(),
            [&](uint32_t a, uint32_t b) { return key[a] != key[b] ? key[a] < key[b] : a < b; });
  return order;
}

// A stream per element (triangle, polyline): the samples of one element do
// not depend on how many the others drew.
uint64_t stream_seed(uint64_t seed, uint64_t salt, uint64_t element) {
  SampleRng r(seed ^ (salt * 0xD1B54A32D192ED03ull));
  r.state ^= element * 0x9E3779B97F4A7C15ull;
  r.next();
  return r.next();
}

double triangle_area(const double* a, const double* b, const double* c) {
  const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  double n[3];
  vec3::cross(u, v, n);
  return 0.5 * std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
}

using vec3::distance;

// Places m stratified samples in triangle abc, appending to out.
// The triangle is cut into k^2 similar cells (k = ceil(sqrt(m))) on the
// barycentric grid P(i, j) = a + (i/k)(b - a) + (j/k)(c - a). Row r (the strip
// r <= j <= r + 1) holds 2(k - r) - 1 cells, alternately upright and upside
// down; rows are visited in a serpentine order so that consecutive cells
// touch. Sample s covers the stretch [s, s + 1) * k^2 / m of that order: it
// takes one uniform position x in it, and a uniform point in cell floor(x).
void sample_triangle(const double* a, const double* b, const double* c, size_t m, SampleRng& rng,
                     double* out) {
  const size_t k = size_t(std::ceil(std::sqrt(double(m))));
  const double cells = double(k * k);
  size_t row = 0, row_begin = 0;  // the row holding the current cell, and its first cell
  for (size_t s = 0; s < m; ++s) {
    size_t cell = size_t((double(s) + rng.uniform()) * cells / double(m));
    cell = std::min(cell, k * k - 1);
    while (cell >= row_begin + 2 * (k - row) - 1) {
      row_begin += 2 * (k - row) - 1;
      ++row;
    }
    size_t q = cell - row_begin;
    if (row % 2 == 1) q = 2 * (k - row) - 2 - q;  // serpentine
    const double i = double(q / 2), r = double(row);
    // Uniform point (u, v) in the unit right triangle, by folding the square.
    double u = rng.uniform(), v = rng.uniform();
    if (u + v > 1) {
      u = 1 - u;
      v = 1 - v;
    }
    double gi, gj;     // grid coordinates of the point
    if (q % 2 == 0) {  // upright: (i, r), (i+1, r), (i, r+1)
      gi = i + u;
      gj = r + v;
    } else {  // upside down: (i+1, r), (i+1, r+1), (i, r+1)
      gi = i + 1 - v;
      gj = r + u + v;
    }
    const double wb = gi / double(k), wc = gj / double(k), wa = 1 - wb - wc;
    for (int d = 0; d < 3; ++d) *out++ = wa * a[d] + wb * b[d] + wc * c[d];
  }
}

}  // namespace quadrature_detail

QuadratureCounts default_quadrature_counts(const Surface& s, const Features& features,
                                           size_t budget, double boundary_vertices) {
  using namespace quadrature_detail;
  QuadratureCounts counts;
  // The paper's 100 per vertex at 1K vertices; beyond, the boundary
  // vertices (which the samples serve) grow as N^(2/3), and so do the samples.
  const double n = double(budget);
  const double wanted = n <= 1000 ? 100.0 * n : 1.0e5 * std::pow(n / 1000.0, 2.0 / 3.0);
  const double floor =
      std::min(kMaxSurfaceSamples, kSamplesPerBoundaryVertex * std::max(0.0, boundary_vertices));
  counts.surface = size_t(std::llround(std::max(floor, std::min(5.0e6, std::max(2.0e4, wanted)))));
  double area = 0, length = 0;
  for (size_t f = 0; f < s.num_triangles(); ++f)
    area += triangle_area(&s.points[3 * s.triangles[3 * f]], &s.points[3 * s.triangles[3 * f + 1]],
                          &s.points[3 * s.triangles[3 * f + 2]]);
  for (size_t e = 0; e < features.num_edges(); ++e)
    length +=
        distance(&s.points[3 * features.edges[2 * e]], &s.points[3 * features.edges[2 * e + 1]]);
  // At most as many as on the surface: only a needle (creases much longer
  // than the surface is wide, e.g. one far vertex) would ask for more.
  if (area > 0 && length > 0)
    counts.crease = size_t(std::min(double(counts.surface),
                                    std::ceil(length * std::sqrt(double(counts.surface) / area))));
  return counts;
}

Quadrature make_quadrature(const Surface& s, const Features& features,
                           const QuadratureCounts& counts, uint64_t seed, const Canceller* cancel,
                           unsigned threads) {
  using namespace quadrature_detail;
  Quadrature q;
  const size_t nt = s.num_triangles();
  auto P = [&](uint32_t v) { return &s.points[3 * size_t(v)]; };

  // Surface: systematic allocation along the triangle order. With the
  // cumulative area C_t scaled to [offset, offset + count), triangle t gets
  // floor(C_{t+1}) - floor(C_t) samples: floor or ceil of its share, total
  // exact, and no triangle's share depends on the others' rounding. The
  // samples are then laid out triangle by triangle along a Hilbert curve
  // (triangles_along_curve); each triangle's are the same as in any layout.
  std::vector<double> area(nt);
  double total = 0;
  for (size_t f = 0; f < nt; ++f) {
    area[f] =
        triangle_area(P(s.triangles[3 * f]), P(s.triangles[3 * f + 1]), P(s.triangles[3 * f + 2]));
    total += area[f];
  }
  if (counts.surface > 0 && total > 0) {
    SampleRng top(stream_seed(seed, 1, 0));
    const double offset = top.uniform();
    const double scale = double(counts.surface) / total;
    // Each triangle's count, where its samples start in the layout, then
    // the triangles in parallel: each draws from its own stream, so the
    // samples are the same on any thread count.
    std::vector<size_t> count(nt, 0);
    double cumulative = 0;
    double before = std::floor(offset);
    for (size_t f = 0; f < nt; ++f) {
      cumulative += area[f];
      const double after = std::floor(offset + cumulative * scale);
      count[f] = size_t(after - before);
      before = after;
    }
    const std::vector<uint32_t> layout = triangles_along_curve(s);
    std::vector<size_t> first(nt + 1, 0);  // where the k-th triangle of the layout starts
    for (size_t k = 0; k < nt; ++k) first[k + 1] = first[k] + count[layout[k]];
    q.surface.points.resize(3 * first[nt]);
    q.surface.elements.resize(first[nt]);
    parallel_for(nt, threads, 4096, [&](size_t begin, size_t end) {
      for (size_t k = begin; k < end; ++k) {
        if ((k & 4095) == 0) poll(cancel);
        const size_t f = layout[k];
        const size_t m = first[k + 1] - first[k];
        if (m == 0) continue;
        SampleRng rng(stream_seed(seed, 2, f));
        sample_triangle(P(s.triangles[3 * f]), P(s.triangles[3 * f + 1]), P(s.triangles[3 * f + 2]),
                        m, rng, &q.surface.points[3 * first[k]]);
        std::fill_n(&q.surface.elements[first[k]], m, uint32_t(f));
      }
    });
    // Every sample stands for the same area, so the weights sum to the area
    // whatever the rounding of the count.
    const size_t n = q.surface.elements.size();
    if (n > 0) q.surface.weights.assign(n, total / double(n));
  }

  // Creases: per polyline, n_p equal pieces of arc length, one uniform
  // sample in each.
  const size_t np = features.num_polylines();
  std::vector<double> edge_length(features.num_edges());
  for (size_t e = 0; e < features.num_edges(); ++e)
    edge_length[e] = distance(P(features.edges[2 * e]), P(features.edges[2 * e + 1]));
  double crease_total = 0;
  for (double l : edge_length) crease_total += l;
  if (np > 0 && crease_total > 0) {
    for (size_t p = 0; p < np; ++p) {
      const size_t eb = features.polyline_edge_begin(p), ee = features.polyline_edge_end(p);
      double length = 0;
      for (size_t i = eb; i < ee; ++i) length += edge_length[features.polyline_edges[i]];
      if (!(length > 0)) continue;
      const size_t n =
          std::max<size_t>(1, size_t(std::llround(double(counts.crease) * length / crease_total)));
      const double piece = length / double(n);
      SampleRng rng(stream_seed(seed, 3, p));
      size_t i = eb;          // current edge (position in polyline_edges)
      double edge_start = 0;  // arc length at the start of edge i
      const uint32_t* verts = &features.polyline_vertices[features.polyline_offsets[p]];
      for (size_t j = 0; j < n; ++j) {
        const double at = (double(j) + rng.uniform()) * piece;
        while (i + 1 < ee && edge_start + edge_length[features.polyline_edges[i]] <= at) {
          edge_start += edge_length[features.polyline_edges[i]];
          ++i;
        }
        const uint32_t e = features.polyline_edges[i];
        const double* from = P(verts[i - eb]);
        const double* to = P(verts[i - eb + 1]);
        const double t = edge_length[e] > 0
                             ? std::min(1.0, std::max(0.0, (at - edge_start) / edge_length[e]))
                             : 0.0;
        for (int d = 0; d < 3; ++d) q.crease.points.push_back(from[d] + t * (to[d] - from[d]));
        q.crease.weights.push_back(piece);
        q.crease.elements.push_back(e);
      }
    }
  }

  // Corners: pinned.
  for (uint32_t v : features.corners) {
    q.corners.points.insert(q.corners.points.end(), P(v), P(v) + 3);
    q.corners.weights.push_back(kPinned);
    q.corners.elements.push_back(v);
  }
  return q;
}

}  // namespace vtm
