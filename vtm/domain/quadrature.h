// Quadrature samples of the boundary (§3.2 "Boundary Supersampling"): three
// separate sets, on the surface, on the crease polylines and at the corners.
// Each sample stands for the area ds (surface) or length dl (crease) around
// it; the sizing-field weights ds/mu^4 and dl/mu^3 are applied by the user of
// these samples, not here.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "../../vtm.h"
#include "../util/cancel.h"
#include "features.h"

namespace vtm {

// The weight of a corner sample: infinite density, so that a mesh vertex is
// pinned there (the paper's "infinite density"). Test with is_pinned(), never
// multiply it into sums.
constexpr double kPinned = std::numeric_limits<double>::infinity();
inline bool is_pinned(double weight) { return weight == kPinned; }

// One set of samples in flat arrays.
struct SampleSet {
  std::vector<double> points;      // 3 per sample: x, y, z
  std::vector<double> weights;     // 1 per sample: ds, dl, or kPinned
  std::vector<uint32_t> elements;  // 1 per sample: its triangle (surface), crease
                                   // edge index into Features::edges (crease), or
                                   // surface vertex (corner)
  size_t size() const { return weights.size(); }
};

struct Quadrature {
  SampleSet surface;  // inside the triangles; never on a crease
  SampleSet crease;   // on the crease polylines
  SampleSet corners;  // one per corner, weight kPinned
};

struct QuadratureCounts {
  size_t surface = 0;  // total surface samples
  size_t crease = 0;   // total crease samples (before the one-per-polyline minimum)
};

// The default sample counts for a budget of N mesh vertices.
// Inputs:  s         the surface
//          features  its sharp features (detect_features)
//          budget    the vertex budget N
// Output:  surface = 100 N up to N = 1000 (the paper spread 100K samples
//          for 1K vertices), then 100K (N / 1000)^(2/3), as the boundary
//          vertices grow; clamped to [20,000, 5,000,000]; and at least
//          kSamplesPerBoundaryVertex per boundary vertex expected (boundary_vertices,
//          0 if unknown), up to kMaxSurfaceSamples. crease = ceil(L / h) where L is the total
//          crease length and h = sqrt(A / surface) the mean spacing of the
//          surface samples over the area A: creases are sampled at the same
//          spacing as the surface, i.e. in proportion to L / sqrt(A); at
//          most surface (a needle-like surface would ask for more).
QuadratureCounts default_quadrature_counts(const Surface& s, const Features& features,
                                           size_t budget, double boundary_vertices = 0);

// Below some 50 samples per boundary vertex the CCVT centroids get too noisy
// and the boundary layer fills with slivers (bunny00 at 2e5 vertices, K = 1:
// 2.8K tets below 0.4 before sliver removal with ~70 samples per boundary
// vertex, 39K with ~20).
constexpr double kSamplesPerBoundaryVertex = 50;
constexpr double kMaxSurfaceSamples = 2e7;  // about 2 GB with everything kept per sample

// Generates the quadrature samples.
// Inputs:  s         a closed surface
//          features  its sharp features (detect_features on s)
//          counts    how many samples (default_quadrature_counts)
//          seed      the random seed; the same inputs and seed give the same
//                    samples on every platform (own generator, no std
//                    distributions)
// Output:  surface: counts.surface samples (give or take one), spread over the
//          triangles in proportion to their area by systematic sampling along
//          the triangle order (a triangle gets floor or ceil of
//          counts.surface * area / A), stratified inside each triangle (the
//          triangle is cut into k^2 similar cells, k = ceil(sqrt(m)) for m
//          samples, visited in a serpentine order, and sampled
//          systematically along that order, one uniform point per stratum);
//          every weight is ds = A / count, so the weights sum to A. Each
//          triangle's samples are consecutive, the triangles laid out along
//          a Hilbert curve through their centroids (near in space, near in
//          memory: the optimiser's walks and sums over the samples then stay
//          in cache).
//          crease: each polyline of length L_p gets n_p = max(1,
//          round(counts.crease * L_p / L)) samples stratified uniformly in arc
//          length (one uniform point in each of n_p equal pieces), weight
//          dl = L_p / n_p, so the weights sum to L; element = the crease edge
//          the sample is on.
//          corners: the corner vertices, weight kPinned.
//          cancel, if given, is polled every few thousand triangles.
//          threads: how many threads sample the triangles (the samples are
//          the same on any count).
Quadrature make_quadrature(const Surface& s, const Features& features,
                           const QuadratureCounts& counts, uint64_t seed = 1,
                           const Canceller* cancel = nullptr, unsigned threads = 1);

}  // namespace vtm
