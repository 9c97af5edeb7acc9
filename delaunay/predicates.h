// Exact, adaptive geometric predicates on double-precision points.
//
// Each predicate returns the sign of a polynomial determinant of its inputs:
// +1, 0 or -1, computed exactly. Evaluation is adaptive in the manner of
// J. R. Shewchuk, "Adaptive Precision Floating-Point Arithmetic and Fast Robust
// Geometric Predicates" (1997): a plain floating-point evaluation with a
// certified forward error bound answers almost every call; only when the
// result is too close to zero for that bound do the later stages run, in
// double-double arithmetic and then on floating-point expansions (sums of
// non-overlapping doubles), ending with an exact evaluation. The stages and
// the derivation of every error bound are documented in predicates.cpp.
//
// What "exact" covers: let M be the largest |coordinate| among the input
// points and w the weight of the lowest set bit among all their coordinates
// (every coordinate is an integer multiple of w). The sign is exact whenever
//   orient2d: M / w <= 2^1036,  orient3d: M / w <= 2^687,
//   insphere: M / w <= 2^413.
// The predicates rescale their input by a power of two internally, so the
// overall magnitude does not matter: all coordinates of one order of
// magnitude anywhere in the finite double range (subnormals included) are
// always exact. With full 53-bit significands, coordinates of mixed
// magnitudes are exact while the largest is at most about 2^983 (orient2d),
// 2^634 (about 1e190, orient3d) or 2^360 (about 1e108, insphere) times the
// smallest nonzero one; this covers, e.g., any mix of |coordinates| within
// 1e-100..1e90 for orient3d and 1e-54..1e54 for insphere. Outside that range
// the result is the sign of a floating-point evaluation and may be wrong
// (tiny intermediate terms may underflow), but the call is still safe.
// Inputs with NaN or infinity give an unspecified sign; callers must reject
// them first.
//
// The functions are pure (no state; safe to call from any number of
// threads) and allocate nothing. The rare exact stages use stack buffers:
// up to about 100 KB for insphere's last resort, under 25 KB otherwise.
//
// The translation unit must be compiled with IEEE double semantics: no fused
// multiply-add contraction (-ffp-contract=off) and never -ffast-math. On x86
// this also requires SSE2 arithmetic (the default on x86-64), not the x87 FPU.
#pragma once

namespace vtm_delaunay {

// orient2d(a, b, c): sign of the determinant
//   | ax-cx  ay-cy |
//   | bx-cx  by-cy |
// +1 when a, b, c are in counterclockwise order seen from +z (c to the left of
// the directed line a->b), -1 when clockwise, 0 when collinear. Each point is
// 2 doubles (x, y).
int orient2d(const double* a, const double* b, const double* c);

// orient3d(a, b, c, d): sign of the right-handed signed volume of the
// tetrahedron (a, b, c, d), i.e. of the determinant
//   | bx-ax  by-ay  bz-az |
//   | cx-ax  cy-ay  cz-az |
//   | dx-ax  dy-ay  dz-az |
// +1 when d lies on the side of the plane through a, b, c from which a, b, c
// appear counterclockwise, -1 on the other side, 0 when the four points are
// coplanar. This is CGAL's orientation(a, b, c, d) and the opposite of the sign
// of Shewchuk's orient3d. A tetrahedron is positively oriented when
// orient3d(a, b, c, d) > 0; this is the orientation Medit and VTK expect.
// Each point is 3 doubles (x, y, z).
int orient3d(const double* a, const double* b, const double* c, const double* d);

// insphere(a, b, c, d, e): for a positively oriented tetrahedron (a, b, c, d)
// (orient3d > 0), +1 when e lies strictly inside the sphere through a, b, c, d,
// -1 when strictly outside, 0 when the five points are cospherical. In general
// the sign of minus the 4x4 determinant with rows
//   ( px-ex, py-ey, pz-ez, |p-e|^2 )  for p = a, b, c, d,
// so it flips with the orientation of (a, b, c, d). This is CGAL's
// side_of_oriented_sphere(a, b, c, d, e) and the opposite of the sign of
// Shewchuk's insphere.
int insphere(const double* a, const double* b, const double* c, const double* d, const double* e);

// The same determinants evaluated in plain floating point, with the same
// signs as above: for benchmarks and quick rejections. Not exact.
double orient3d_fast(const double* a, const double* b, const double* c, const double* d);
double insphere_fast(const double* a, const double* b, const double* c, const double* d,
                     const double* e);

}  // namespace vtm_delaunay
