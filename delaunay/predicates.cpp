// Exact, adaptive geometric predicates: orient2d, orient3d, insphere.
//
// Written from the mathematics of J. R. Shewchuk, "Adaptive Precision
// Floating-Point Arithmetic and Fast Robust Geometric Predicates", Discrete &
// Computational Geometry 18 (1997), with a semi-static first filter in the
// manner of A. Meyer and S. Pion's FPG filters. Sign conventions are those of
// predicates.h (CGAL's orientation / side_of_oriented_sphere).
//
// Notation: u = 2^-53 is the unit roundoff of IEEE double (half of
// numeric_limits<double>::epsilon()). With round to nearest, a computed
// operation fl(a op b) differs from a op b by at most u |a op b| when the
// result is normal; a sum or difference whose result is subnormal is exact.
//
// Stages of every predicate
// -------------------------
// A. (hot path, inline in predicates_filter.h for orient3d and insphere,
//    where SSE2 evaluates two lanes of the same operations at once; in the
//    public function for orient2d) Coordinate differences and the
//    determinant in plain floating point, certified by a semi-static bound
//    C * m_x * m_y * m_z (* (m_x^2 + m_y^2 + m_z^2) for insphere), where m_c
//    is the largest |difference| in coordinate c. Underflow and overflow
//    are accounted for (an absolute floor term and a NaN trap for orient2d
//    and orient3d, a range guard on the m_c for insphere); anything not
//    certified falls through to the slow path.
// Slow path (separate, non-inlined functions):
//    0. Scale all coordinates by one power of two so that the largest
//       |coordinate| lies just below a fixed exponent. This changes no sign,
//       is exact, and keeps every later intermediate inside the double range.
//    1. The determinant of the rounded differences ("heads") again, now with
//       Shewchuk's permanent-based bound: tighter than stage A when the
//       differences have very different sizes (flat or needle tetrahedra),
//       and it catches inputs that stage A left for range reasons.
//    2. Each difference is split exactly into head + tail (Two-Diff). If all
//       tails are zero (integer or grid coordinates, differences exact by
//       Sterbenz' lemma) and a bit count shows that the stage-1 evaluation
//       made no rounding error, its sign is exact, zero included.
//    3. The same determinant in double-double arithmetic on the exact
//       differences head + tail, with a certified O(u^2) error bound. This
//       takes the place of Shewchuk's tail-correction stage: it has the same
//       accuracy and, being a fixed sequence of error-free transformations
//       with no loops over expansions, measured several times faster.
//    4. Exact evaluation with expansion arithmetic: of the heads' determinant
//       if the differences are exact, else of the determinant of the raw
//       (scaled) coordinates.

// Exactness (the range promised by predicates.h, made precise)
// -----------------------------------------------------------
// Let M be the largest |coordinate| of the input points and w the weight of
// the lowest set bit among all their coordinates (so every coordinate is an
// integer multiple of w). After the scaling of step 0 every degree-k quantity
// computed exactly is an integer multiple of w'^k (w' the scaled w); if
// w'^k >= 2^-1074 for the predicate's degree k, then no operation of the
// slow path loses a bit to underflow (a subnormal multiple of 2^-1074 is
// representable), and the scaling prevents overflow. The condition is:
//   orient2d (k = 2):  M / w <= 2^1036
//   orient3d (k = 3):  M / w <= 2^687
//   insphere (k = 5):  M / w <= 2^413
// For coordinates with full 53-bit significands this means, e.g., that all
// coordinates may share any single magnitude in the double range, and that
// coordinates of mixed magnitudes are exact while the largest is at most
// 2^983 (orient2d), 2^634 (orient3d) or 2^360 (insphere) times the smallest
// nonzero one. This covers the header's nominal ranges (1e-100..1e100 for
// orient3d, 1e-60..1e60 at one scale for insphere).
//
// The arithmetic below relies on IEEE double with round-to-nearest-even, no
// extended precision and no contraction of a*b+c into a fused multiply-add.

#include "predicates.h"
#include "predicates_filter.h"

#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#if defined(__FAST_MATH__)
#error "delaunay/predicates.cpp must not be compiled with -ffast-math"
#endif
#if defined(FLT_EVAL_METHOD) && FLT_EVAL_METHOD != 0
#error "delaunay/predicates.cpp needs double evaluation in double (SSE2, not x87)"
#endif
#if defined(__clang__)
#pragma STDC FP_CONTRACT OFF
#endif

#if defined(__GNUC__) || defined(__clang__)
#define VTM_NOINLINE __attribute__((noinline))
#define VTM_INLINE inline __attribute__((always_inline))
#elif defined(_MSC_VER)
#define VTM_NOINLINE __declspec(noinline)
#define VTM_INLINE __forceinline
#else
#define VTM_NOINLINE
#define VTM_INLINE inline
#endif

namespace vtm_delaunay {
namespace {

using namespace detail;
using Limits = std::numeric_limits<double>;
static_assert(Limits::is_iec559 && Limits::digits == 53 && Limits::radix == 2,
              "IEEE 754 binary64 doubles are required");
static_assert(Limits::round_style == std::round_to_nearest, "round to nearest is required");

// ---------------------------------------------------------------- constants

// pow2c, kU (the unit roundoff u = 2^-53), kInf, kSlack and the stage-A
// constants live in predicates_filter.h.
constexpr double kTiny = Limits::denorm_min();  // 2^-1074

// Veltkamp's splitter 2^ceil(53/2) + 1: a * kSplitter splits a into two
// halves of at most 26 significant bits each (the sign absorbs the 53rd).
constexpr double kSplitter = pow2c(27) + 1.0;

// Slack added to every derived error coefficient. The derivation (see
// "Error bounds" below) gives c*u plus O(u^2) terms that are at most about
// 10^6 u^2 for the stage-A bounds, plus the rounding of the bound's own
// evaluation (a few u relative). 2^-30 u = 2^23 u^2 covers all of it.
// constexpr double kSlack = 2^-30: in predicates_filter.h.

// Error bounds
// ------------
// The coefficients were derived by a forward error calculus applied to the
// exact operation sequences of the *_det functions below (a small script
// tracks, for each computed quantity q, a polynomial bound B on |fl(q)| and
// a polynomial bound E on |fl(q) - q|, with rational coefficients in u):
//   product: B = (1+u) Ba Bb,   E = u Ba Bb + Ba Eb + Ea (Bb + Eb)
//   sum:     B = (1+u)(Ba+Bb),  E = u (Ba + Bb) + Ea + Eb
//   input difference d = fl(p - q):  B = |d|, E = u |d|
//     (round to nearest gives |fl(x) - x| <= u |fl(x)|).
// The error E is then compared, monomial by monomial, with the bound used:
//
// Stage A, semi-static: every |difference| of coordinate c is replaced by its
// maximum m_c. The result (coefficient of u, rounded up):
//   orient2d   8 u m_x m_y                  (exactly 8u + 16388 u^2)
//   orient3d  46 u m_x m_y m_z              (46u + 98398 u^2; the same
//                                            constant as in CGAL's filters)
//   insphere 376 u m_x m_y m_z (m_x^2 + m_y^2 + m_z^2)
//             (per monomial 376u for m_x^2 and m_y^2, 352u for m_z^2)
// (These include u (1 + 2^-40) per product instead of u, for the underflow
// argument of insphere's guard below; for orient2d/orient3d that is only
// extra margin.) Underflow and overflow are handled below.
//
// Slow path, stage 1 (permanent): relative to the "permanent" P, the same
// expression evaluated on |heads| with every subtraction made an addition
// (no underflow errors arise there, see "Exactness" above):
//   orient2d 4u P,  orient3d 8u P,  insphere 16u P.
// Stage 3 (double-double evaluation of the same expression on the exact
// differences h + t, |h + t| <= (1+u) |h|): the same calculus with the
// per-operation errors of the double-double add (4 u^2 (Bx + By)) and
// multiply (9 u^2 Bx By) derived at struct DD gives
//   orient2d 13 u^2 P,  orient3d 30 u^2 P,  insphere 64 u^2 P,
// and since |lo| <= u |hi|, |hi| above that bound (with the slack) fixes the
// sign.
constexpr double kO2BoundA = (8 + kSlack) * kU;
// kO3BoundA = (46 + kSlack) u and kIsBoundA = (376 + kSlack) u: in
// predicates_filter.h, with the stage-A filters that use them.
constexpr double kO2BoundPerm = (4 + kSlack) * kU;
constexpr double kO3BoundPerm = (8 + kSlack) * kU;
constexpr double kIsBoundPerm = (16 + kSlack) * kU;
constexpr double kO2BoundDD = (13 + kSlack) * kU * kU;
constexpr double kO3BoundDD = (30 + kSlack) * kU * kU;
constexpr double kIsBoundDD = (64 + kSlack) * kU * kU;

// Stage A of orient2d and orient3d needs no range test. Underflow: the
// same calculus with an absolute error eta = 2^-1075 per product (sums are
// exact when they underflow) adds at most 2 eta (orient2d) and
// (6 m_z + 3) eta (orient3d) to the error. The term kAbsFloor * (m_z + 1)
// (kAbsFloor alone for orient2d) covers this with a wide margin, and so
// covers the error of the bound's own product (m_x m_y) m_z C when a partial
// product underflows: that error is at most eta times the factors still to
// come, i.e. eta m_z C or eta C. kAbsFloor is normal on purpose: subnormal
// operands cost a microcode assist on x86. Overflow: an intermediate that
// overflows makes the determinant inf or NaN, and "bound += 0 * det" then
// turns the bound into NaN, which certifies nothing. (The SSE2 version of
// orient3d's stage A in predicates_filter.h uses an equivalent, cheaper
// test: it scales the product of the m_c by 8, see there.)
// kAbsFloor = 2^-1020: in predicates_filter.h.

// Stage A of insphere uses a range guard instead (it measured faster here):
// every m_c in [kIsLo, kIsHi]. Then every product bound Ba Bb is at least
// kIsLo^5 = 2^-950, so its underflow error is below 2^-40 u Ba Bb (included
// in the constant above), and every B stays below 2^1012.
// kIsLo = 2^-190, kIsHi = 2^200: in predicates_filter.h.

// Slow-path scaling targets: the largest |coordinate| is scaled into
// [2^(T-1), 2^T). Differences are then below 2^(T+1), and the largest
// quantity of any stage is below 2^1013 (orient2d: 2^(2T+3); orient3d:
// 48 * 2^(3T+3); insphere: 2304 * 2^(5T+5) for the difference determinant,
// 360 * 2^(5T) for the raw one). Splitting (which multiplies by 2^27) is
// applied only to values of degree <= 1 (orient2d), <= 2 (orient3d) or
// <= 3 (insphere), all below 2^700.
constexpr int kO2Target = 500;
constexpr int kO3Target = 330;
constexpr int kIsTarget = 200;

// ------------------------------------------------- error-free transformations
// Each writes a + b (or a - b, a * b) exactly as hi + lo with hi the rounded
// result. They need no overflow; Two-Product also needs no underflow (see
// "Exactness").

// Dekker's Fast-Two-Sum: exact when |a| >= |b| (or a == 0).
VTM_INLINE void fast_two_sum(double a, double b, double& hi, double& lo) {
  hi = a + b;
  const double b_virtual = hi - a;  // exact under the precondition
  lo = b - b_virtual;
}

// Knuth's Two-Sum: exact for any a, b. The rounding error of hi is
// recovered by reconstructing the parts of a and b that made it into hi.
VTM_INLINE void two_sum(double a, double b, double& hi, double& lo) {
  hi = a + b;
  const double b_virtual = hi - a;
  const double a_virtual = hi - b_virtual;
  const double b_round = b - b_virtual;
  const double a_round = a - a_virtual;
  lo = a_round + b_round;
}

VTM_INLINE void two_diff(double a, double b, double& hi, double& lo) {
  hi = a - b;
  const double b_virtual = a - hi;
  const double a_virtual = hi + b_virtual;
  const double b_round = b_virtual - b;
  const double a_round = a - a_virtual;
  lo = a_round + b_round;
}

// Veltkamp split: a == hi + lo with both halves of <= 26 significant bits,
// so that products of halves are exact.
VTM_INLINE void split(double a, double& hi, double& lo) {
  const double c = kSplitter * a;
  const double big = c - a;
  hi = c - big;
  lo = a - hi;
}

// Dekker's Two-Product with b already split: the exact a*b minus its
// rounding is rebuilt from the four exact partial products.
VTM_INLINE void two_product_presplit(double a, double b, double b_hi, double b_lo, double& hi,
                                     double& lo) {
  hi = a * b;
  double a_hi, a_lo;
  split(a, a_hi, a_lo);
  const double err1 = hi - a_hi * b_hi;
  const double err2 = err1 - a_lo * b_hi;
  const double err3 = err2 - a_hi * b_lo;
  lo = a_lo * b_lo - err3;
}

VTM_INLINE void two_product(double a, double b, double& hi, double& lo) {
  double b_hi, b_lo;
  split(b, b_hi, b_lo);
  two_product_presplit(a, b, b_hi, b_lo, hi, lo);
}

// ---------------------------------------------------------------- expansions
// An expansion is a sum of doubles, stored in increasing order of magnitude,
// nonoverlapping (the lowest set bit of each component lies above the
// highest set bit of the one below), with zero components removed. Its sign
// is the sign of its largest component, because the others sum to less than
// that component's lowest set bit. The capacity N is a compile-time worst
// case, so the stack buffers can never overflow, whatever the input.

template <int N>
struct Expansion {
  int n = 0;
  double c[N];
};

template <int N>
int sign_of(const Expansion<N>& e) {
  if (e.n == 0) return 0;
  return e.c[e.n - 1] > 0 ? 1 : -1;
}

// Receives the components of a result as they are produced (increasing
// magnitude) and drops zeros ("zero elimination"). Branch-free: every value
// is stored and the count advances only past nonzero ones. That never
// writes beyond the capacity, since each routine below makes at most as many
// put() calls as its result's worst-case size.
struct StoreSink {
  double* out;
  int n = 0;
  void put(double v) {
    out[n] = v;
    n += v != 0.0;
  }
};

// Keeps only the most significant nonzero component: enough for a sign,
// without storing a long result.
struct TopSink {
  double top = 0.0;
  void put(double v) { top = v != 0.0 ? v : top; }
  int sign() const { return (top > 0) - (top < 0); }
};

// e + s*f (s = +1 or -1) by Shewchuk's Fast-Expansion-Sum: merge the
// components of both by magnitude into one sequence, then sweep it,
// accumulating with Two-Sum and emitting each rounding error. With round to
// nearest even the output is nonoverlapping and increasing. (Shewchuk may
// use Fast-Two-Sum for the first step; Two-Sum returns the same pair.) The
// merge picks its next element without a branch: the comparison is a coin
// flip that a branch predictor cannot learn.
template <class Sink>
void expansion_sum(const double* e, int en, const double* f, int fn, double s, Sink& out) {
  if (en + fn == 0) return;
  int i = 0, j = 0;
  double q;
  if (fn == 0 || (en > 0 && std::fabs(e[0]) <= std::fabs(f[0])))
    q = e[i++];
  else
    q = s * f[j++];
  double err;
  while (i < en && j < fn) {
    const double ev = e[i], fv = s * f[j];
    const bool take_e = std::fabs(ev) <= std::fabs(fv);
    const double g = take_e ? ev : fv;
    i += take_e;
    j += !take_e;
    two_sum(q, g, q, err);
    out.put(err);
  }
  for (; i < en; ++i) {
    two_sum(q, e[i], q, err);
    out.put(err);
  }
  for (; j < fn; ++j) {
    two_sum(q, s * f[j], q, err);
    out.put(err);
  }
  out.put(q);
}

// e + b by Grow-Expansion: b is carried up through the components.
template <class Sink>
void grow_expansion(const double* e, int en, double b, Sink& out) {
  double q = b, err;
  for (int i = 0; i < en; ++i) {
    two_sum(q, e[i], q, err);
    out.put(err);
  }
  out.put(q);
}

// e * b by Shewchuk's Scale-Expansion: each component times b exactly
// (Two-Product), with the running sum carried upward; at most 2 en outputs.
template <class Sink>
void scale_expansion(const double* e, int en, double b, Sink& out) {
  if (en == 0 || b == 0.0) return;
  double b_hi, b_lo;
  split(b, b_hi, b_lo);
  double q, err;
  two_product_presplit(e[0], b, b_hi, b_lo, q, err);
  out.put(err);
  for (int i = 1; i < en; ++i) {
    double p_hi, p_lo, sum;
    two_product_presplit(e[i], b, b_hi, b_lo, p_hi, p_lo);
    two_sum(q, p_lo, sum, err);
    out.put(err);
    fast_two_sum(p_hi, sum, q, err);  // |p_hi| >= |sum| by construction
    out.put(err);
  }
  out.put(q);
}

// Shewchuk's Compress: the same value with fewer components. A downward
// sweep adds the components into a running sum with Fast-Two-Sum (the sum
// so far dominates the next, smaller, component), starting a new output
// component whenever a nonzero error appears; an upward sweep then merges
// those the same way. Applied in place; the result is nonoverlapping and
// its largest component approximates the value to about one ulp. Long
// expansions of short values (the usual case) shrink to a few components,
// which makes every later product cheaper.
inline int compress(double* e, int n) {
  if (n <= 1) return n;
  int bottom = n - 1;
  double q = e[n - 1];
  for (int i = n - 2; i >= 0; --i) {
    double sum, err;
    fast_two_sum(q, e[i], sum, err);
    if (err != 0.0) {
      e[bottom--] = sum;
      q = err;
    } else {
      q = sum;
    }
  }
  e[bottom] = q;
  int top = 0;
  for (int i = bottom + 1; i < n; ++i) {
    double sum, err;
    fast_two_sum(e[i], q, sum, err);
    if (err != 0.0) e[top++] = err;
    q = sum;
  }
  if (q != 0.0) e[top++] = q;
  return top;
}

template <int N>
void compress(Expansion<N>& e) {
  e.n = compress(e.c, e.n);
}

// Typed wrappers: the capacity of each result is the worst case.
template <int A, int B>
Expansion<A + B> add(const Expansion<A>& e, const Expansion<B>& f) {
  Expansion<A + B> r;
  StoreSink sink{r.c};
  expansion_sum(e.c, e.n, f.c, f.n, 1.0, sink);
  r.n = sink.n;
  return r;
}

template <int A, int B>
Expansion<A + B> sub(const Expansion<A>& e, const Expansion<B>& f) {
  Expansion<A + B> r;
  StoreSink sink{r.c};
  expansion_sum(e.c, e.n, f.c, f.n, -1.0, sink);
  r.n = sink.n;
  return r;
}

template <int A>
Expansion<2 * A> scale(const Expansion<A>& e, double b) {
  Expansion<2 * A> r;
  StoreSink sink{r.c};
  scale_expansion(e.c, e.n, b, sink);
  r.n = sink.n;
  return r;
}

template <int A>
Expansion<A + 1> grow(const Expansion<A>& e, double b) {
  Expansion<A + 1> r;
  StoreSink sink{r.c};
  grow_expansion(e.c, e.n, b, sink);
  r.n = sink.n;
  return r;
}

template <int A, int B>
int sign_of_sum(const Expansion<A>& e, const Expansion<B>& f) {
  TopSink sink;
  expansion_sum(e.c, e.n, f.c, f.n, 1.0, sink);
  return sink.sign();
}

template <int A>
int sign_of_grow(const Expansion<A>& e, double b) {
  TopSink sink;
  grow_expansion(e.c, e.n, b, sink);
  return sink.sign();
}

// p*q exactly, as a two-component expansion.
inline Expansion<2> product(double p, double q) {
  Expansion<2> r;
  double hi, lo;
  two_product(p, q, hi, lo);
  StoreSink sink{r.c};
  sink.put(lo);
  sink.put(hi);
  r.n = sink.n;
  return r;
}

// px*qy - qx*py exactly: the 2x2 "cross" minor, 4 components.
inline Expansion<4> cross(double px, double py, double qx, double qy) {
  return sub(product(px, qy), product(qx, py));
}

// e * f exactly: the sum of e scaled by each component of f, accumulated in
// two alternating buffers. Cheap when f is short (a compressed factor).
template <int A, int B>
Expansion<2 * A * B> multiply(const Expansion<A>& e, const Expansion<B>& f) {
  Expansion<2 * A * B> r;
  double other[2 * A * B], scaled[2 * A];
  double* acc = r.c;
  double* next = other;
  int n = 0;
  for (int j = 0; j < f.n; ++j) {
    StoreSink s{scaled};
    scale_expansion(e.c, e.n, f.c[j], s);
    StoreSink sum{next};
    expansion_sum(acc, n, scaled, s.n, 1.0, sum);
    n = sum.n;
    double* t = acc;
    acc = next;
    next = t;
  }
  if (acc != r.c)
    for (int i = 0; i < n; ++i) r.c[i] = acc[i];
  r.n = n;
  return r;
}

// p_x^2 + p_y^2 + p_z^2 exactly, compressed (at most 6 components).
inline Expansion<6> exact_lift(const double* p) {
  Expansion<6> l = add(add(product(p[0], p[0]), product(p[1], p[1])), product(p[2], p[2]));
  compress(l);
  return l;
}

// ------------------------------------------------------- double-double numbers
// A value hi + lo with |lo| <= u |hi| (hi is the value rounded). Used by
// stage 3 on the exact differences. Each operation returns a normalized
// pair (renormalized by Two-Sum) and errs by at most (x = xh + xl, y = ...):
//  add: (sh, sl) = Two-Sum(xh, yh); t = fl(xl + yl); v = fl(sl + t).
//       The result is sh + v exactly, so the error is the rounding of t
//       (<= u |xl + yl| <= u^2 (|xh| + |yh|)) plus that of v (<= u (|sl| +
//       |t|) <= 2 u^2 (1+u) (|xh| + |yh|)): in all (3 + 2u) u^2 (|xh| + |yh|)
//       <= 4 u^2 (|x| + |y|), using |xh| <= |x| / (1 - u).
//  mul: (ph, pl) = Two-Product(xh, yh) exactly; c = fl(fl(xh yl) + fl(xl yh));
//       v = fl(pl + c). The result is ph + v; it omits xl yl (<= u^2 |xh yh|)
//       and the three roundings of c (<= 2u^2 + 2u^2 (1+u)) and the one of v
//       (<= u^2 (1+u)(3+2u)), all times |xh yh|: below 9 u^2 |x| |y|.
struct DD {
  double hi, lo;
};

VTM_INLINE DD dd_add(DD x, DD y) {
  double sh, sl;
  two_sum(x.hi, y.hi, sh, sl);
  const double v = sl + (x.lo + y.lo);
  DD r;
  two_sum(sh, v, r.hi, r.lo);
  return r;
}
VTM_INLINE DD operator+(DD x, DD y) { return dd_add(x, y); }
VTM_INLINE DD operator-(DD x, DD y) { return dd_add(x, DD{-y.hi, -y.lo}); }
VTM_INLINE DD operator*(DD x, DD y) {
  double ph, pl;
  two_product(x.hi, y.hi, ph, pl);
  const double v = pl + (x.hi * y.lo + x.lo * y.hi);
  DD r;
  two_sum(ph, v, r.hi, r.lo);
  return r;
}

// -------------------------------------------------- floating-point formulas
// Shared by stage A, the *_fast functions and slow-path stages 1-3 (with
// T = double, or DD in stage 3). The error bounds above are derived for
// exactly these operation orders.

// Vec3T, minus, o3_det, is_det, lift, the max/min helpers and
// certified_sign are in predicates_filter.h (shared with the kernel).

// --------------------------------------------------------- slow-path scaling

// 2^k for k in the normal exponent range [-1022, 1023], built from its bits.
inline double pow2(int k) {
  const std::uint64_t bits = static_cast<std::uint64_t>(k + 1023) << 52;
  double r;
  std::memcpy(&r, &bits, sizeof r);
  return r;
}

// Copies `count` points of `dim` coordinates into `out`, scaled by a power
// of two so that the largest |coordinate| lies in [2^(target-1), 2^target).
// Returns false when the points are all zero or some coordinate is not
// finite (the caller then answers without the exact stages).
template <int Dim, int Count>
bool load_scaled(const double* const (&pts)[Count], int target, double (&out)[Count][Dim]) {
  double m = 0.0;
  for (int i = 0; i < Count; ++i)
    for (int k = 0; k < Dim; ++k) {
      const double v = std::fabs(pts[i][k]);
      m = v > m ? v : m;
    }
  if (!(m > 0.0 && m <= Limits::max())) return false;
  const int shift = target - 1 - std::ilogb(m);  // in [target-1024, target+1073]
  // An upward shift beyond 2^1023 (tiny inputs) is done in two exact steps;
  // a downward shift always fits one factor.
  const int first = shift > 1023 ? shift / 2 : shift;
  const double f1 = pow2(first), f2 = pow2(shift - first);
  for (int i = 0; i < Count; ++i)
    for (int k = 0; k < Dim; ++k) out[i][k] = (pts[i][k] * f1) * f2;
  return true;
}

// Exact differences p - q as heads (rounded) and tails (errors).
struct Diff3 {
  Vec3 h, t;
};
inline Diff3 exact_minus(const double* p, const double* q) {
  Diff3 d;
  two_diff(p[0], q[0], d.h.x, d.t.x);
  two_diff(p[1], q[1], d.h.y, d.t.y);
  two_diff(p[2], q[2], d.h.z, d.t.z);
  return d;
}
inline bool has_tail(const Vec3& t) { return t.x != 0.0 || t.y != 0.0 || t.z != 0.0; }
inline Vec3T<DD> dd_of(const Diff3& d) { return {{d.h.x, d.t.x}, {d.h.y, d.t.y}, {d.h.z, d.t.z}}; }

// Exponent of the lowest set bit of a nonzero finite x: x is an odd
// multiple of 2^result.
inline int low_bit_exponent(double x) {
  std::uint64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  const int biased = static_cast<int>((bits >> 52) & 0x7ff);
  std::uint64_t mant = bits & ((std::uint64_t(1) << 52) - 1);
  if (biased != 0) mant |= std::uint64_t(1) << 52;  // normal: implicit bit
#if defined(__GNUC__) || defined(__clang__)
  const int tz = __builtin_ctzll(mant);  // mant != 0 since x != 0
#else
  int tz = 0;
  while ((mant & 1) == 0) mant >>= 1, ++tz;
#endif
  return (biased != 0 ? biased - 1075 : -1074) + tz;
}

// Stage 2. With exact differences (no tails) the plain floating-point
// evaluation is itself exact when every intermediate fits in 53 bits, which
// is typical of integer and grid inputs, including exactly degenerate ones.
// All n heads are integer multiples of W = 2^w (w the lowest set bit among
// them), so an intermediate of degree j is a multiple of W^j, and such a
// value is representable when it is below 2^53 W^j and W^j >= 2^-1074.
// Every operation is then exact by induction. The magnitudes:
//  - H / W < 2^16 (H = max |head|) bounds all intermediates of degree <= 3
//    (at most 6 H^3 < 2^53 W^3): all of orient2d and orient3d;
//  - insphere's degree-5 intermediates are bounded by its permanent, so it
//    also needs perm < 2^52 W^5 (the factor 2 covers perm's own rounding).
bool plain_is_exact(const double* h, int n, int degree, double perm) {
  int w = 2000;
  double hmax = 0.0;
  for (int i = 0; i < n; ++i) {
    if (h[i] == 0.0) continue;
    const int lb = low_bit_exponent(h[i]);
    w = lb < w ? lb : w;
    const double a = std::fabs(h[i]);
    hmax = a > hmax ? a : hmax;
  }
  if (hmax == 0.0) return true;  // all differences zero: det is exactly 0
  if (std::ilogb(hmax) + 1 - w > 16 || degree * w < -1074) return false;
  return degree <= 3 || perm == 0.0 || std::ilogb(perm) < 52 + degree * w;
}

// ------------------------------------------------------------------ orient2d

// Exact det[a 1; b 1; c 1] (x, y columns first) from raw coordinates:
// the sum of the cyclic cross minors ab + bc + ca. It equals the header's
// determinant. At most 12 components.
Expansion<12> o2_exact_raw(const double* a, const double* b, const double* c) {
  return add(add(cross(a[0], a[1], b[0], b[1]), cross(b[0], b[1], c[0], c[1])),
             cross(c[0], c[1], a[0], a[1]));
}

VTM_NOINLINE int orient2d_slow(const double* a0, const double* b0, const double* c0) {
  double p[3][2];
  const double* in[3] = {a0, b0, c0};
  if (!load_scaled<2>(in, kO2Target, p)) {
    const double det = o2_det(a0[0] - c0[0], a0[1] - c0[1], b0[0] - c0[0], b0[1] - c0[1]);
    return det > 0 ? 1 : (det < 0 ? -1 : 0);  // all zero, or unspecified
  }
  const double *a = p[0], *b = p[1], *c = p[2];
  double acx, acy, bcx, bcy, acx_t, acy_t, bcx_t, bcy_t;
  two_diff(a[0], c[0], acx, acx_t);
  two_diff(a[1], c[1], acy, acy_t);
  two_diff(b[0], c[0], bcx, bcx_t);
  two_diff(b[1], c[1], bcy, bcy_t);

  // Stage 1: permanent bound.
  const double perm = o2_perm(acx, acy, bcx, bcy);
  const double det = o2_det(acx, acy, bcx, bcy);
  int s = certified_sign(det, kO2BoundPerm * perm + kTiny);
  if (s != 0) return s;

  // Stage 2: with exact differences, the plain value when it is exact.
  const bool exact_diffs = acx_t == 0.0 && acy_t == 0.0 && bcx_t == 0.0 && bcy_t == 0.0;
  const double hs[4] = {acx, acy, bcx, bcy};
  if (exact_diffs && plain_is_exact(hs, 4, 2, perm)) return (det > 0) - (det < 0);

  // Stage 3: double-double evaluation on the exact differences.
  const DD dd = o2_det(DD{acx, acx_t}, DD{acy, acy_t}, DD{bcx, bcx_t}, DD{bcy, bcy_t});
  s = certified_sign(dd.hi, kO2BoundDD * perm + kTiny);
  if (s != 0) return s;

  // Stage 4: exact, from the heads when they are the differences.
  if (exact_diffs) return sign_of(sub(product(acx, bcy), product(acy, bcx)));
  return sign_of(o2_exact_raw(a, b, c));
}

// ------------------------------------------------------------------ orient3d

// Exact det[x y z 1] of four points (rows p0..p3) from raw coordinates, by
// Laplace expansion along z of the orient2d-like 3x3 minors:
//   det = z0 T(1,2,3) - z1 T(0,2,3) + z2 T(0,1,3) - z3 T(0,1,2),
// T(i,j,k) = m(i,j) + m(j,k) - m(i,k), m the xy cross minors. 96 components.
struct CrossMinors {
  Expansion<4> m[5][5];  // m[i][j] for i < j
};

inline Expansion<12> triple(const CrossMinors& cm, int i, int j, int k) {
  return sub(add(cm.m[i][j], cm.m[j][k]), cm.m[i][k]);
}

Expansion<96> det4_xyz1(const CrossMinors& cm, const double (*pts)[3], const int (&id)[4]) {
  const int i = id[0], j = id[1], k = id[2], l = id[3];
  const Expansion<48> first =
      sub(scale(triple(cm, j, k, l), pts[i][2]), scale(triple(cm, i, k, l), pts[j][2]));
  const Expansion<48> second =
      sub(scale(triple(cm, i, j, l), pts[k][2]), scale(triple(cm, i, j, k), pts[l][2]));
  return add(first, second);
}

void fill_cross_minors(CrossMinors& cm, const double (*pts)[3], int count) {
  for (int i = 0; i < count; ++i)
    for (int j = i + 1; j < count; ++j)
      cm.m[i][j] = cross(pts[i][0], pts[i][1], pts[j][0], pts[j][1]);
}

// det[b-a; c-a; d-a] = -det[x y z 1](a, b, c, d).
VTM_NOINLINE int o3_exact_raw(const double (*p)[3]) {
  CrossMinors cm;
  fill_cross_minors(cm, p, 4);
  return -sign_of(det4_xyz1(cm, p, {0, 1, 2, 3}));
}

// Exact determinant of the heads: sum of z * (exact xy minor). 24 components.
Expansion<24> o3_heads_exact(const Vec3& u, const Vec3& v, const Vec3& w) {
  const Expansion<4> m_vw = cross(v.x, v.y, w.x, w.y);
  const Expansion<4> m_wu = cross(w.x, w.y, u.x, u.y);
  const Expansion<4> m_uv = cross(u.x, u.y, v.x, v.y);
  return add(add(scale(m_vw, u.z), scale(m_wu, v.z)), scale(m_uv, w.z));
}

VTM_NOINLINE int orient3d_slow(const double* a0, const double* b0, const double* c0,
                               const double* d0) {
  double p[4][3];
  const double* in[4] = {a0, b0, c0, d0};
  if (!load_scaled<3>(in, kO3Target, p)) {
    const double det = o3_det(minus(b0, a0), minus(c0, a0), minus(d0, a0));
    return det > 0 ? 1 : (det < 0 ? -1 : 0);
  }
  const Diff3 u = exact_minus(p[1], p[0]);
  const Diff3 v = exact_minus(p[2], p[0]);
  const Diff3 w = exact_minus(p[3], p[0]);

  // Stage 1: permanent bound.
  const double perm = o3_perm(u.h, v.h, w.h);
  const double det = o3_det(u.h, v.h, w.h);
  int s = certified_sign(det, kO3BoundPerm * perm + kTiny);
  if (s != 0) return s;

  // Stage 2: with exact differences, the plain value when it is exact.
  const bool exact_diffs = !has_tail(u.t) && !has_tail(v.t) && !has_tail(w.t);
  const double hs[9] = {u.h.x, u.h.y, u.h.z, v.h.x, v.h.y, v.h.z, w.h.x, w.h.y, w.h.z};
  if (exact_diffs && plain_is_exact(hs, 9, 3, perm)) return (det > 0) - (det < 0);

  // Stage 3: double-double evaluation on the exact differences.
  s = certified_sign(o3_det(dd_of(u), dd_of(v), dd_of(w)).hi, kO3BoundDD * perm + kTiny);
  if (s != 0) return s;

  // Stage 4: exact, from the heads when they are the differences.
  if (exact_diffs) return sign_of(o3_heads_exact(u.h, v.h, w.h));
  return o3_exact_raw(p);
}

// ------------------------------------------------------------------ insphere

// Exact sign of minus det[x y z (x^2+y^2+z^2) 1] over a, b, c, d, e (raw,
// scaled coordinates), which equals minus the header's 4x4 determinant
// (subtract row e from the others, expand along the 1 column, then remove
// 2 e.(p-e) from the lift column). Expanded along the lift column:
//   -det5 = sum_i (-1)^i |p_i|^2 det[x y z 1](the other four points).
// Each term (the compressed 4x4 minor times the exact lift) has at most
// 1152 components, the full sum at most 5760; it is
// accumulated as ((t0 - t1) + t2) + (t4 - t3) in four fixed buffers and only
// the sign of the last sum is kept. This is the deepest path of the file:
// about 100 KB of stack (measured with -fstack-usage), the rest needs less
// than 25 KB.
VTM_NOINLINE int is_raw_term(const CrossMinors& cm, const double (*p)[3], int skip, double* out) {
  int id[4], n = 0;
  for (int i = 0; i < 5; ++i)
    if (i != skip) id[n++] = i;
  Expansion<96> minor = det4_xyz1(cm, p, {id[0], id[1], id[2], id[3]});
  compress(minor);
  const Expansion<1152> term = multiply(minor, exact_lift(p[skip]));
  std::memcpy(out, term.c, sizeof(double) * term.n);
  return term.n;
}

VTM_NOINLINE int is_exact_raw(const double (*p)[3]) {
  CrossMinors cm;
  fill_cross_minors(cm, p, 5);
  double s012[3456], pair[2304], t1[1152], t2[1152];
  int n1 = is_raw_term(cm, p, 0, t1);
  int n2 = is_raw_term(cm, p, 1, t2);
  StoreSink s01{pair};
  expansion_sum(t1, n1, t2, n2, -1.0, s01);
  n1 = is_raw_term(cm, p, 2, t1);
  StoreSink s012_sink{s012};
  expansion_sum(pair, s01.n, t1, n1, 1.0, s012_sink);
  n1 = is_raw_term(cm, p, 3, t1);
  n2 = is_raw_term(cm, p, 4, t2);
  StoreSink s43{pair};
  expansion_sum(t2, n2, t1, n1, -1.0, s43);
  TopSink total;
  expansion_sum(s012, s012_sink.n, pair, s43.n, 1.0, total);
  return total.sign();
}

// Exact 4x4 determinant of the heads (rows relative to e), the same
// expansion as is_det, as two sums of at most 576 components each.
struct HeadMinors3 {
  Expansion<24> abc, bcd, cda, dab;
};

VTM_NOINLINE HeadMinors3 is_head_minors(const Vec3& a, const Vec3& b, const Vec3& c,
                                        const Vec3& d) {
  const Expansion<4> ab = cross(a.x, a.y, b.x, b.y);
  const Expansion<4> bc = cross(b.x, b.y, c.x, c.y);
  const Expansion<4> cd = cross(c.x, c.y, d.x, d.y);
  const Expansion<4> da = cross(d.x, d.y, a.x, a.y);
  const Expansion<4> ac = cross(a.x, a.y, c.x, c.y);
  const Expansion<4> bd = cross(b.x, b.y, d.x, d.y);
  HeadMinors3 m;
  m.abc = add(sub(scale(bc, a.z), scale(ac, b.z)), scale(ab, c.z));
  m.bcd = add(sub(scale(cd, b.z), scale(bd, c.z)), scale(bc, d.z));
  m.cda = add(add(scale(da, c.z), scale(ac, d.z)), scale(cd, a.z));
  m.dab = add(add(scale(ab, d.z), scale(bd, a.z)), scale(da, b.z));
  compress(m.abc);  // before the expensive products with the lifts
  compress(m.bcd);
  compress(m.cda);
  compress(m.dab);
  return m;
}

VTM_NOINLINE int is_heads_exact_sign(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const HeadMinors3 m = is_head_minors(a, b, c, d);
  const double pa[3] = {a.x, a.y, a.z}, pb[3] = {b.x, b.y, b.z};
  const double pc[3] = {c.x, c.y, c.z}, pd[3] = {d.x, d.y, d.z};
  return sign_of_sum(sub(multiply(m.abc, exact_lift(pd)), multiply(m.dab, exact_lift(pc))),
                     sub(multiply(m.cda, exact_lift(pb)), multiply(m.bcd, exact_lift(pa))));
}

VTM_NOINLINE int insphere_slow(const double* a0, const double* b0, const double* c0,
                               const double* d0, const double* e0) {
  double p[5][3];
  const double* in[5] = {a0, b0, c0, d0, e0};
  if (!load_scaled<3>(in, kIsTarget, p)) {
    const double det = is_det(minus(a0, e0), minus(b0, e0), minus(c0, e0), minus(d0, e0));
    return det < 0 ? 1 : (det > 0 ? -1 : 0);
  }
  const Diff3 a = exact_minus(p[0], p[4]);
  const Diff3 b = exact_minus(p[1], p[4]);
  const Diff3 c = exact_minus(p[2], p[4]);
  const Diff3 d = exact_minus(p[3], p[4]);

  // Stage 1: permanent bound. (Signs below are of the 4x4 determinant;
  // insphere is its negation.)
  const double perm = is_perm(a.h, b.h, c.h, d.h);
  const double det = is_det(a.h, b.h, c.h, d.h);
  int s = certified_sign(det, kIsBoundPerm * perm + kTiny);
  if (s != 0) return -s;

  // Stage 2: with exact differences, the plain value when it is exact.
  const bool exact_diffs = !has_tail(a.t) && !has_tail(b.t) && !has_tail(c.t) && !has_tail(d.t);
  const double hs[12] = {a.h.x, a.h.y, a.h.z, b.h.x, b.h.y, b.h.z,
                         c.h.x, c.h.y, c.h.z, d.h.x, d.h.y, d.h.z};
  if (exact_diffs && plain_is_exact(hs, 12, 5, perm)) return (det < 0) - (det > 0);

  // Stage 3: double-double evaluation on the exact differences.
  const DD dd = is_det(dd_of(a), dd_of(b), dd_of(c), dd_of(d));
  s = certified_sign(dd.hi, kIsBoundDD * perm + kTiny);
  if (s != 0) return -s;

  // Stage 4: exact, from the heads when they are the differences.
  if (exact_diffs) return -is_heads_exact_sign(a.h, b.h, c.h, d.h);
  return is_exact_raw(p);
}

}  // namespace

// ------------------------------------------------------------ public entry
// Stage A (orient3d_filter and insphere_filter in predicates_filter.h, and
// orient2d's below): a handful of operations beyond the plain determinant
// (absolute values, maxima, a few products for the bound, two comparisons,
// no data-dependent branch until the rare fall-through).

int orient2d(const double* a, const double* b, const double* c) {
  const double acx = a[0] - c[0], acy = a[1] - c[1];
  const double bcx = b[0] - c[0], bcy = b[1] - c[1];
  const double det = o2_det(acx, acy, bcx, bcy);
  const double mx = max2(std::fabs(acx), std::fabs(bcx));
  const double my = max2(std::fabs(acy), std::fabs(bcy));
  double bound = (mx * my) * kO2BoundA + kAbsFloor;
  bound += 0.0 * det;  // NaN unless det is finite
  const int s = certified_sign(det, bound);
  return s != 0 ? s : orient2d_slow(a, b, c);
}

int orient3d(const double* a, const double* b, const double* c, const double* d) {
  const int s = orient3d_filter(a, b, c, d);
  return s != 0 ? s : orient3d_slow(a, b, c, d);
}

int insphere(const double* a, const double* b, const double* c, const double* d, const double* e) {
  const int s = insphere_filter(a, b, c, d, e);
  return s != 0 ? s : insphere_slow(a, b, c, d, e);
}

// The plain determinants: the same code as stage A (two SIMD lanes where
// available), without the bound.
double orient3d_fast(const double* a, const double* b, const double* c, const double* d) {
#if VTM_PF_SSE2
  double mx, my, mz;
  return o3_det_sse2(a, b, c, d, mx, my, mz);
#else
  return o3_det(minus(b, a), minus(c, a), minus(d, a));
#endif
}

double insphere_fast(const double* a, const double* b, const double* c, const double* d,
                     const double* e) {
#if VTM_PF_SSE2
  double mx, my, mz;
  return -is_det_sse2(a, b, c, d, e, mx, my, mz);
#else
  return -is_det(minus(a, e), minus(b, e), minus(c, e), minus(d, e));
#endif
}

}  // namespace vtm_delaunay
