// Internal to vtm's Delaunay kernel: the floating-point formulas of the
// predicates and their first, semi-static filter stage ("stage A", see
// predicates.cpp for the error analysis behind every constant here), as
// inline functions, so that the kernel's hot loops (point location and the
// cavity search in delaunay.cpp) run the filter without a call, and fall
// back to the exact predicates of predicates.h only when it is uncertain.
//
// Not a public header. Include it only from translation units compiled with
// IEEE double semantics, as predicates.cpp is (-ffp-contract=off, never
// -ffast-math, SSE2 rather than x87 on x86): the error bounds hold only for
// these operations evaluated exactly in the order written.
#pragma once

#include <cfloat>
#include <cmath>
#include <limits>

// SSE2 (every x86-64 CPU has it) evaluates two lanes of the same formulas at
// once. Each lane performs exactly the IEEE operations of the scalar code
// (negating a factor first, a*(-b) for -(a*b), is exact), so the error
// analysis is the same.
#if defined(__SSE2__) || defined(_M_X64) || (defined(_M_IX86_FP) && _M_IX86_FP >= 2)
#include <emmintrin.h>
#define VTM_PF_SSE2 1
#else
#define VTM_PF_SSE2 0
#endif

#if defined(__FAST_MATH__)
#error "delaunay/predicates_filter.h must not be compiled with -ffast-math"
#endif
#if defined(FLT_EVAL_METHOD) && FLT_EVAL_METHOD != 0
#error "delaunay/predicates_filter.h needs double evaluation in double (SSE2, not x87)"
#endif
#if defined(__clang__)
#pragma STDC FP_CONTRACT OFF
#endif

#if defined(__GNUC__) || defined(__clang__)
#define VTM_PF_INLINE inline __attribute__((always_inline))
#elif defined(_MSC_VER)
#define VTM_PF_INLINE __forceinline
#else
#define VTM_PF_INLINE inline
#endif

namespace vtm_delaunay {
namespace detail {

// 2^k as a constant expression (exact: only doubling or halving).
constexpr double pow2c(int k) {
  double r = 1.0;
  for (; k > 0; --k) r *= 2.0;
  for (; k < 0; ++k) r *= 0.5;
  return r;
}

constexpr double kU = std::numeric_limits<double>::epsilon() / 2;  // unit roundoff 2^-53
constexpr double kInf = std::numeric_limits<double>::infinity();
// Slack added to every derived error coefficient (predicates.cpp, "Error
// bounds").
constexpr double kSlack = pow2c(-30);
// Stage-A coefficients (predicates.cpp, "Error bounds"): orient3d 46 u and
// insphere 376 u, times the products of the per-axis largest |difference|.
constexpr double kO3BoundA = (46 + kSlack) * kU;
constexpr double kIsBoundA = (376 + kSlack) * kU;
// orient3d's absolute floor for underflow (predicates.cpp, after the
// coefficients) and insphere's range guard on the m_c.
constexpr double kAbsFloor = pow2c(-1020);
constexpr double kIsLo = pow2c(-190), kIsHi = pow2c(200);

// -------------------------------------------------- floating-point formulas
// Shared by stage A, the *_fast functions and slow-path stages 1-3 of
// predicates.cpp (with T = double, or its double-double type in stage 3).
// The error bounds are derived for exactly these operation orders.

template <class T>
struct Vec3T {
  T x, y, z;
};
using Vec3 = Vec3T<double>;

VTM_PF_INLINE Vec3 minus(const double* p, const double* q) {
  return {p[0] - q[0], p[1] - q[1], p[2] - q[2]};
}

// orient2d on differences a-c = (acx, acy), b-c = (bcx, bcy).
template <class T>
VTM_PF_INLINE T o2_det(const T& acx, const T& acy, const T& bcx, const T& bcy) {
  return acx * bcy - acy * bcx;
}
VTM_PF_INLINE double o2_perm(double acx, double acy, double bcx, double bcy) {
  return std::fabs(acx * bcy) + std::fabs(acy * bcx);
}

// det[u; v; w] expanded along the z column with the xy minors.
template <class T>
VTM_PF_INLINE T o3_det(const Vec3T<T>& u, const Vec3T<T>& v, const Vec3T<T>& w) {
  const T m_vw = v.x * w.y - v.y * w.x;
  const T m_wu = w.x * u.y - w.y * u.x;
  const T m_uv = u.x * v.y - u.y * v.x;
  return (u.z * m_vw + v.z * m_wu) + w.z * m_uv;
}
VTM_PF_INLINE double o3_perm(const Vec3& u, const Vec3& v, const Vec3& w) {
  const double p_vw = std::fabs(v.x * w.y) + std::fabs(v.y * w.x);
  const double p_wu = std::fabs(w.x * u.y) + std::fabs(w.y * u.x);
  const double p_uv = std::fabs(u.x * v.y) + std::fabs(u.y * v.x);
  return (std::fabs(u.z) * p_vw + std::fabs(v.z) * p_wu) + std::fabs(w.z) * p_uv;
}

// The 4x4 determinant with rows (p, |p|^2) for p = a, b, c, d (points
// already taken relative to e), expanded along the lift column:
//   det = (Ld*abc - Lc*dab) + (Lb*cda - La*bcd)
// with abc = det[a; b; c] etc. expanded along z with the xy minors.
// insphere is the sign of minus this determinant.
template <class T>
VTM_PF_INLINE T lift(const Vec3T<T>& p) {
  return (p.x * p.x + p.y * p.y) + p.z * p.z;
}

template <class T>
VTM_PF_INLINE T is_det(const Vec3T<T>& a, const Vec3T<T>& b, const Vec3T<T>& c, const Vec3T<T>& d) {
  const T ab = a.x * b.y - b.x * a.y;
  const T bc = b.x * c.y - c.x * b.y;
  const T cd = c.x * d.y - d.x * c.y;
  const T da = d.x * a.y - a.x * d.y;
  const T ac = a.x * c.y - c.x * a.y;
  const T bd = b.x * d.y - d.x * b.y;
  const T abc = (a.z * bc - b.z * ac) + c.z * ab;
  const T bcd = (b.z * cd - c.z * bd) + d.z * bc;
  const T cda = (c.z * da + d.z * ac) + a.z * cd;
  const T dab = (d.z * ab + a.z * bd) + b.z * da;
  return (lift(d) * abc - lift(c) * dab) + (lift(b) * cda - lift(a) * bcd);
}

VTM_PF_INLINE double is_perm(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  using std::fabs;
  const double ab = fabs(a.x * b.y) + fabs(b.x * a.y);
  const double bc = fabs(b.x * c.y) + fabs(c.x * b.y);
  const double cd = fabs(c.x * d.y) + fabs(d.x * c.y);
  const double da = fabs(d.x * a.y) + fabs(a.x * d.y);
  const double ac = fabs(a.x * c.y) + fabs(c.x * a.y);
  const double bd = fabs(b.x * d.y) + fabs(d.x * b.y);
  const double abc = (fabs(a.z) * bc + fabs(b.z) * ac) + fabs(c.z) * ab;
  const double bcd = (fabs(b.z) * cd + fabs(c.z) * bd) + fabs(d.z) * bc;
  const double cda = (fabs(c.z) * da + fabs(d.z) * ac) + fabs(a.z) * cd;
  const double dab = (fabs(d.z) * ab + fabs(a.z) * bd) + fabs(b.z) * da;
  return (lift(d) * abc + lift(c) * dab) + (lift(b) * cda + lift(a) * bcd);
}

VTM_PF_INLINE double max2(double a, double b) { return a > b ? a : b; }
VTM_PF_INLINE double max3(double a, double b, double c) {
  const double m = a > b ? a : b;
  return m > c ? m : c;
}
VTM_PF_INLINE double min3(double a, double b, double c) {
  const double m = a < b ? a : b;
  return m < c ? m : c;
}
VTM_PF_INLINE double max4(double a, double b, double c, double d) {
  const double m = a > b ? a : b;
  const double n = c > d ? c : d;
  return m > n ? m : n;
}

// Sign of a floating-point value that is certified when |det| > bound; 0
// means "not certified" (the caller then goes on). A NaN bound or value is
// never certified. Computed without branches: on random inputs the sign is
// a coin flip, and a mispredicted branch would cost more than the filter.
VTM_PF_INLINE int certified_sign(double det, double bound) {
  return static_cast<int>(det > bound) - static_cast<int>(-det > bound);
}

// Stage A of orient3d (predicates.h's sign convention): +1 or -1 when the
// floating-point determinant is certified, 0 when it is not (then call
// orient3d). Inputs: four points of 3 doubles, finite.
VTM_PF_INLINE int orient3d_filter_scalar(const double* a, const double* b, const double* c,
                                         const double* d) {
  const Vec3 u = minus(b, a), v = minus(c, a), w = minus(d, a);
  const double det = o3_det(u, v, w);
  const double mx = max3(std::fabs(u.x), std::fabs(v.x), std::fabs(w.x));
  const double my = max3(std::fabs(u.y), std::fabs(v.y), std::fabs(w.y));
  const double mz = max3(std::fabs(u.z), std::fabs(v.z), std::fabs(w.z));
  double bound = ((mx * my) * mz) * kO3BoundA + kAbsFloor * (mz + 1.0);
  bound += 0.0 * det;  // NaN unless det is finite
  return certified_sign(det, bound);
}

#if VTM_PF_SSE2
VTM_PF_INLINE __m128d pf_swap(__m128d v) { return _mm_shuffle_pd(v, v, 1); }
VTM_PF_INLINE double pf_lo(__m128d v) { return _mm_cvtsd_f64(v); }
VTM_PF_INLINE double pf_hi(__m128d v) { return _mm_cvtsd_f64(_mm_unpackhi_pd(v, v)); }
VTM_PF_INLINE __m128d pf_abs(__m128d v) {
  return _mm_and_pd(v, _mm_castsi128_pd(_mm_set1_epi64x(0x7FFFFFFFFFFFFFFFLL)));
}

// o3_det(b - a, c - a, d - a) with the operations of o3_det, two lanes at a
// time; also returns the per-axis largest |difference|.
VTM_PF_INLINE double o3_det_sse2(const double* a, const double* b, const double* c, const double* d,
                                 double& mx, double& my, double& mz) {
  const __m128d axy = _mm_loadu_pd(a);
  const __m128d U = _mm_sub_pd(_mm_loadu_pd(b), axy);  // (u.x, u.y)
  const __m128d V = _mm_sub_pd(_mm_loadu_pd(c), axy);
  const __m128d W = _mm_sub_pd(_mm_loadu_pd(d), axy);
  const __m128d Zuv = _mm_sub_pd(_mm_set_pd(c[2], b[2]), _mm_set1_pd(a[2]));  // (u.z, v.z)
  const double wz = d[2] - a[2];
  // (m_vw, m_wu) = (v.x w.y - v.y w.x, w.x u.y - w.y u.x)
  const __m128d M = _mm_sub_pd(_mm_mul_pd(_mm_unpacklo_pd(V, W), _mm_unpackhi_pd(W, U)),
                               _mm_mul_pd(_mm_unpackhi_pd(V, W), _mm_unpacklo_pd(W, U)));
  // m_uv = u.x v.y - u.y v.x
  const __m128d P = _mm_mul_pd(U, pf_swap(V));  // (u.x v.y, u.y v.x)
  const double m_uv = pf_lo(P) - pf_hi(P);
  const __m128d S = _mm_mul_pd(Zuv, M);  // (u.z m_vw, v.z m_wu)
  const __m128d mxy = _mm_max_pd(_mm_max_pd(pf_abs(U), pf_abs(V)), pf_abs(W));
  const __m128d mzz = pf_abs(Zuv);
  mx = pf_lo(mxy);
  my = pf_hi(mxy);
  mz = max3(pf_lo(mzz), pf_hi(mzz), std::fabs(wz));
  return (pf_lo(S) + pf_hi(S)) + wz * m_uv;
}
#endif

VTM_PF_INLINE int orient3d_filter(const double* a, const double* b, const double* c,
                                  const double* d) {
#if VTM_PF_SSE2
  double mx, my, mz;
  const double det = o3_det_sse2(a, b, c, d, mx, my, mz);
  // Overflow, without the "0 * det" trap of the scalar version: every
  // intermediate of o3_det is at most 6 (1 + u)^4 m_x m_y m_z < 8 P in
  // magnitude, P = fl(fl(m_x m_y) m_z) (fl rounds monotonically, and
  // P >= (1 - u)^2 m_x m_y m_z); so if 8 P is finite, det was computed
  // without overflow, and if it is not, the bound is inf or NaN and
  // certifies nothing. Scaling by 8 and then by kO3BoundA / 8 is exact, so
  // the bound is the scalar version's, bit for bit, whenever both certify.
  const double bound = (((mx * my) * mz) * 8.0) * (kO3BoundA / 8.0) + kAbsFloor * (mz + 1.0);
  return certified_sign(det, bound);
#else
  return orient3d_filter_scalar(a, b, c, d);
#endif
}

// Stage A of insphere (predicates.h's sign convention): +1 or -1 when
// certified, 0 when not (then call insphere).
VTM_PF_INLINE int insphere_filter_scalar(const double* a, const double* b, const double* c,
                                         const double* d, const double* e) {
  const Vec3 pa = minus(a, e), pb = minus(b, e), pc = minus(c, e), pd = minus(d, e);
  const double det = is_det(pa, pb, pc, pd);
  using std::fabs;
  const double mx = max4(fabs(pa.x), fabs(pb.x), fabs(pc.x), fabs(pd.x));
  const double my = max4(fabs(pa.y), fabs(pb.y), fabs(pc.y), fabs(pd.y));
  const double mz = max4(fabs(pa.z), fabs(pb.z), fabs(pc.z), fabs(pd.z));
  const bool in_range = min3(mx, my, mz) >= kIsLo && max3(mx, my, mz) <= kIsHi;
  const double bound = in_range ? kIsBoundA * mx * my * mz * ((mx * mx + my * my) + mz * mz) : kInf;
  return -certified_sign(det, bound);
}

#if VTM_PF_SSE2
// is_det(a - e, b - e, c - e, d - e) with the operations of is_det, two
// lanes at a time; also returns the per-axis largest |difference|.
VTM_PF_INLINE double is_det_sse2(const double* a, const double* b, const double* c, const double* d,
                                 const double* e, double& mx, double& my, double& mz) {
  const __m128d exy = _mm_loadu_pd(e);
  const __m128d A = _mm_sub_pd(_mm_loadu_pd(a), exy);  // (a.x, a.y)
  const __m128d B = _mm_sub_pd(_mm_loadu_pd(b), exy);
  const __m128d C = _mm_sub_pd(_mm_loadu_pd(c), exy);
  const __m128d D = _mm_sub_pd(_mm_loadu_pd(d), exy);
  const __m128d ez = _mm_set1_pd(e[2]);
  const __m128d Zac = _mm_sub_pd(_mm_set_pd(c[2], a[2]), ez);              // (a.z, c.z)
  const __m128d Zbd = _mm_sub_pd(_mm_set_pd(d[2], b[2]), ez);              // (b.z, d.z)
  const __m128d Xac = _mm_unpacklo_pd(A, C), Yac = _mm_unpackhi_pd(A, C);  // (a.x, c.x) ...
  const __m128d Xbd = _mm_unpacklo_pd(B, D), Ybd = _mm_unpackhi_pd(B, D);
  const __m128d Xab = _mm_unpacklo_pd(A, B), Yab = _mm_unpackhi_pd(A, B);
  const __m128d Xcd = _mm_unpacklo_pd(C, D), Ycd = _mm_unpackhi_pd(C, D);
  // The xy minors: (ab, cd), (bc, da), (ac, bd).
  const __m128d M_ab_cd = _mm_sub_pd(_mm_mul_pd(Xac, Ybd), _mm_mul_pd(Xbd, Yac));
  const __m128d M_bc_da = _mm_sub_pd(_mm_mul_pd(Xbd, pf_swap(Yac)), _mm_mul_pd(pf_swap(Xac), Ybd));
  const __m128d M_ac_bd = _mm_sub_pd(_mm_mul_pd(Xab, Ycd), _mm_mul_pd(Xcd, Yab));
  const __m128d ac = _mm_unpacklo_pd(M_ac_bd, M_ac_bd), bd = _mm_unpackhi_pd(M_ac_bd, M_ac_bd);
  const __m128d neg_lo = _mm_set_pd(0.0, -0.0);  // flips the sign of lane 0
  // (abc, cda) = ((a.z bc - b.z ac) + c.z ab, (c.z da + d.z ac) + a.z cd)
  const __m128d P_abc_cda =
      _mm_add_pd(_mm_add_pd(_mm_mul_pd(Zac, M_bc_da), _mm_mul_pd(_mm_xor_pd(Zbd, neg_lo), ac)),
                 _mm_mul_pd(pf_swap(Zac), M_ab_cd));
  // (bcd, dab) = ((b.z cd - c.z bd) + d.z bc, (d.z ab + a.z bd) + b.z da)
  const __m128d P_bcd_dab = _mm_add_pd(_mm_add_pd(_mm_mul_pd(Zbd, pf_swap(M_ab_cd)),
                                                  _mm_mul_pd(_mm_xor_pd(pf_swap(Zac), neg_lo), bd)),
                                       _mm_mul_pd(pf_swap(Zbd), M_bc_da));
  // Lifts (La, Lc) and (Lb, Ld).
  const __m128d L_ac =
      _mm_add_pd(_mm_add_pd(_mm_mul_pd(Xac, Xac), _mm_mul_pd(Yac, Yac)), _mm_mul_pd(Zac, Zac));
  const __m128d L_bd =
      _mm_add_pd(_mm_add_pd(_mm_mul_pd(Xbd, Xbd), _mm_mul_pd(Ybd, Ybd)), _mm_mul_pd(Zbd, Zbd));
  // (Ld abc - Lc dab, Lb cda - La bcd), then the sum of the two lanes.
  const __m128d Q = _mm_sub_pd(_mm_mul_pd(pf_swap(L_bd), P_abc_cda),
                               _mm_mul_pd(pf_swap(L_ac), pf_swap(P_bcd_dab)));
  // Largest |difference| per axis.
  const __m128d abs_mask = _mm_castsi128_pd(_mm_set1_epi64x(0x7FFFFFFFFFFFFFFFLL));
  const __m128d mxy = _mm_max_pd(_mm_max_pd(_mm_and_pd(A, abs_mask), _mm_and_pd(B, abs_mask)),
                                 _mm_max_pd(_mm_and_pd(C, abs_mask), _mm_and_pd(D, abs_mask)));
  const __m128d mzz = _mm_max_pd(_mm_and_pd(Zac, abs_mask), _mm_and_pd(Zbd, abs_mask));
  mx = pf_lo(mxy);
  my = pf_hi(mxy);
  mz = max2(pf_lo(mzz), pf_hi(mzz));
  return pf_lo(Q) + pf_hi(Q);
}
#endif

VTM_PF_INLINE int insphere_filter(const double* a, const double* b, const double* c,
                                  const double* d, const double* e) {
#if VTM_PF_SSE2
  double mx, my, mz;
  const double det = is_det_sse2(a, b, c, d, e, mx, my, mz);
  const bool in_range = min3(mx, my, mz) >= kIsLo && max3(mx, my, mz) <= kIsHi;
  const double bound = in_range ? kIsBoundA * mx * my * mz * ((mx * mx + my * my) + mz * mz) : kInf;
  return -certified_sign(det, bound);
#else
  return insphere_filter_scalar(a, b, c, d, e);
#endif
}

}  // namespace detail
}  // namespace vtm_delaunay
