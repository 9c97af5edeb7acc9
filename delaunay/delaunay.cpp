#include "delaunay.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <functional>
#include <thread>
#include <utility>

#include "atomic_view.h"
#include "predicates.h"
#include "predicates_filter.h"
#include "spatial_sort.h"
#include "split_run.h"

// Full unrolling of the short fixed-count loops of the cavity search: no
// loop branches, and the per-facet arrays stay in registers.
#if defined(__GNUC__) && !defined(__clang__)
#define VTM_UNROLL4 _Pragma("GCC unroll 4")
#else
#define VTM_UNROLL4
#endif

namespace vtm_delaunay {

namespace {

// Facet f of a tetrahedron is the triangle of its other three vertices.
// kFacetVertices[f] lists them so that, seen from outside the tetrahedron,
// they are counterclockwise when the tetrahedron is positively oriented:
// putting a point p in place of vertex f then gives orient3d < 0 exactly when
// p is strictly beyond facet f.
constexpr int kOtherSlots[4][3] = {{1, 2, 3}, {0, 2, 3}, {0, 1, 3}, {0, 1, 2}};

using detail::run_split;

bool same_point(const double* a, const double* b) {
  return a[0] == b[0] && a[1] == b[1] && a[2] == b[2];
}

// Lexicographic order on coordinates: the order of the symbolic perturbation.
bool lex_less(const double* a, const double* b) {
  if (a[0] != b[0]) return a[0] < b[0];
  if (a[1] != b[1]) return a[1] < b[1];
  return a[2] < b[2];
}

bool collinear(const double* a, const double* b, const double* c) {
  // Three points are collinear iff their three axis projections are.
  const double axy[2] = {a[0], a[1]}, bxy[2] = {b[0], b[1]}, cxy[2] = {c[0], c[1]};
  const double ayz[2] = {a[1], a[2]}, byz[2] = {b[1], b[2]}, cyz[2] = {c[1], c[2]};
  const double axz[2] = {a[0], a[2]}, bxz[2] = {b[0], b[2]}, cxz[2] = {c[0], c[2]};
  return orient2d(axy, bxy, cxy) == 0 && orient2d(ayz, byz, cyz) == 0 &&
         orient2d(axz, bxz, cxz) == 0;
}

// Grows a scratch buffer to at least need elements, at least doubling it.
template <class Buffer>
void grow(Buffer& buffer, size_t need) {
  if (buffer.size() < need) buffer.resize(std::max(need, 2 * buffer.size()));
}

uint64_t xorshift(uint64_t& s) {
  s ^= s << 13;
  s ^= s >> 7;
  s ^= s << 17;
  return s;
}

// Distinct points among n, point i at xyz + stride * i.
size_t count_distinct(const double* xyz, size_t n, size_t stride) {
  std::vector<uint32_t> idx(n);
  for (size_t i = 0; i < n; ++i) idx[i] = uint32_t(i);
  std::sort(idx.begin(), idx.end(),
            [&](uint32_t a, uint32_t b) { return lex_less(xyz + stride * a, xyz + stride * b); });
  size_t distinct = n > 0 ? 1 : 0;
  for (size_t i = 1; i < n; ++i)
    if (!same_point(xyz + stride * idx[i - 1], xyz + stride * idx[i])) ++distinct;
  return distinct;
}

void check_finite(const double* xyz, size_t first, size_t n) {
  for (size_t i = first; i < n; ++i)
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(xyz[3 * i + k]))
        throw Error("point " + std::to_string(i) + " has a non-finite coordinate");
}

}  // namespace

bool Delaunay::is_ghost(uint32_t t) const { return !is_free(t) && has_infinite(t); }

bool Delaunay::has_infinite(uint32_t t) const {
  const uint32_t* v = &tets_[8 * size_t(t)];
  return (v[0] == kInfinite) | (v[1] == kInfinite) | (v[2] == kInfinite) | (v[3] == kInfinite);
}

// ---------------------------------------------------------------------------
// Building

void Delaunay::clear_tets() {
  tets_.clear();
  mark_.clear();
  seq_.free.clear();
  num_finite_ = 0;
  num_duplicates_ = 0;
  seq_.last_tet = 0;
}

void Delaunay::build(const double* xyz, size_t n, const Options& options) {
  if (n >= size_t(kFreeMark)) throw Error("too many points: " + std::to_string(n));
  check_finite(xyz, 0, n);
  options_ = options;
  verts_.resize(n);
  triangulate(xyz, true, nullptr);
}

unsigned Delaunay::thread_count() const {
  const unsigned threads =
      options_.threads ? options_.threads : std::thread::hardware_concurrency();
  return std::max(1u, std::min(threads, 8u));
}

bool Delaunay::rebuild_keeps_order() const {
  // The previous insertion order is kept when it is still a spatial sort of
  // the points: no insert() since it was computed, and point location still
  // as short as right after the sort (points that moved a lot make the walks
  // longer; then the order is recomputed). Either way the set of tets is the
  // same; only their numbering and the speed depend on the order.
  return sorted_n_ == num_vertices() && sorted_n_ > 0 &&
         double(seq_.walk_steps) <= 1.25 * sorted_walk_steps_ + double(sorted_n_);
}

void Delaunay::sort_for_rebuild(const double* xyz) {
  const size_t n = num_vertices();
  if (n == 0) throw Error("sort_for_rebuild: the triangulation is empty; call build first");
  check_finite(xyz, 0, n);
  brio_hilbert_order(xyz, n, options_.seed, order_, &round_ends_, &keys_, thread_count());
  ids_.assign(order_.begin(), order_.end());
  sorted_n_ = n;
  seq_.walk_steps = 0;  // kept by the next rebuild, whose walks become the reference
  fresh_order_ = true;
}

void Delaunay::rebuild(const double* xyz) {
  check_finite(xyz, 0, num_vertices());
  triangulate(xyz, !rebuild_keeps_order(), nullptr);
}

void Delaunay::rebuild(const double* xyz, const std::function<void(size_t)>& wait_for) {
  triangulate(xyz, !rebuild_keeps_order(), &wait_for);
}

// Sorts the input points into insertion order (the internal numbering),
// unless resort is false (then ids_ already holds an order), then inserts
// them round by round: one by one, or the large rounds in parallel. With
// wait_for, the points are read in insertion order as they are needed,
// after wait_for(k) has said the first k are final.
void Delaunay::triangulate(const double* input_xyz, bool resort,
                           const std::function<void(size_t)>* wait_for) {
  const size_t n = num_vertices();
  const unsigned threads = thread_count();
  clear_tets();
  if (resort) {
    sorted_n_ = 0;
    if (wait_for) {  // the sort needs every point
      (*wait_for)(n);
      check_finite(input_xyz, 0, n);
      wait_for = nullptr;
    }
    brio_hilbert_order(input_xyz, n, options_.seed, order_, &round_ends_, &keys_, threads);
    ids_.assign(order_.begin(), order_.end());
  }
  slot_.resize(n);
  source_ = input_xyz;
  wait_for_ = wait_for;
  fetched_ = 0;
  // The vertex records, with their points unless they are streamed.
  const unsigned setup_threads = n < 65536 ? 1u : threads;
  run_split(setup_threads, [&](unsigned k) {
    for (size_t u = n * k / setup_threads; u < n * (k + 1) / setup_threads; ++u) {
      slot_[ids_[u]] = uint32_t(u);
      Vertex& vx = verts_[u];
      vx.tet = kNone;
      vx.local_id = kNone;
      if (!wait_for)
        std::copy(input_xyz + 3 * size_t(ids_[u]), input_xyz + 3 * size_t(ids_[u]) + 3, vx.p);
    }
  });
  if (!wait_for) fetched_ = n;
  dup_.resize(n);
  for (size_t i = 0; i < n; ++i) dup_[i] = uint32_t(i);
  seq_.rng = options_.seed * 0x9E3779B97F4A7C15ull + 0x2545F4914F6CDD1Dull;
  seq_.walk_steps = 0;
  // About 6.5 tetrahedra per vertex for well-spread points; reserving avoids
  // the doubling peaks of vector growth.
  // (7.03 for jittered grids, so 7.3 leaves room.)
  const size_t expect = std::max(num_tets_hint_, 73 * n / 10 + 64);
  tets_.reserve(8 * expect);
  mark_.reserve(expect);

  size_t u = start(), previous = 0;
  for (size_t r = 0; r < round_ends_.size(); ++r) {
    const size_t begin = r ? round_ends_[r - 1] : 0, end = round_ends_[r];
    const bool big = end - begin >= kParallelRound;
    if (big && !options_.check_each_insertion && u < end) {
      insert_round_in_zones(u, end, previous, threads);
      u = end;
    }
    for (; u < end; ++u) {
      if (u >= fetched_) fetch(u + 1);  // a batch at a time
      if ((u & 4095) == 0 && interrupt_) interrupt_();
      insert_vertex(uint32_t(u));
      if (options_.check_each_insertion) {
        std::string problem = check(true);
        if (!problem.empty())
          throw Error("internal error after inserting point " + std::to_string(ids_[u]) + ": " +
                      problem);
      }
    }
    previous = begin;
  }
  // A twin that handed its place to a smaller index may have twins of its
  // own pointing at it: point every duplicate at the kept vertex.
  for (size_t v = 0; v < n; ++v) {
    uint32_t kept = dup_[v];
    while (dup_[kept] != kept) kept = dup_[kept];
    dup_[v] = kept;
  }
  num_tets_hint_ = std::max(num_tets_hint_, num_tet_slots());
  if (resort || fresh_order_) {
    sorted_n_ = n;
    sorted_walk_steps_ = double(seq_.walk_steps);
    fresh_order_ = false;
  }
  source_ = nullptr;
  wait_for_ = nullptr;
}

void Delaunay::fetch(size_t end) { fetch_run(&fetched_, end, num_vertices()); }

void Delaunay::fetch_run(size_t* cursor, size_t end, size_t limit) {
  if (end <= *cursor) return;
  // In batches: one wait per 256 points keeps the waiting cheap.
  end = std::min(limit, std::max(end, *cursor + 256));
  if (wait_for_) (*wait_for_)(end);
  for (size_t u = *cursor; u < end; ++u) {
    const double* p = source_ + 3 * size_t(ids_[u]);
    if (wait_for_ && !(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2])))
      throw Error("point " + std::to_string(ids_[u]) + " has a non-finite coordinate");
    std::copy(p, p + 3, verts_[u].p);
  }
  *cursor = end;
}

// Finds four affinely independent points, early in the insertion order,
// moves them to the front (renumbering them 0..3), and builds their
// tetrahedron and its four ghosts. Returns the first vertex left to insert.
size_t Delaunay::start() {
  const size_t n = num_vertices();
  if (n == 0) throw Error("fewer than 4 distinct points (0 given)");
  const size_t none = n;
  size_t ib = none, ic = none, id = none;
  fetch(1);
  const double* a = at(0);
  for (size_t i = 1; i < n && ib == none; ++i)
    if (fetch(i + 1), !same_point(a, at(uint32_t(i)))) ib = i;
  for (size_t i = ib + 1; ib != none && i < n && ic == none; ++i)
    if (fetch(i + 1), !collinear(a, at(uint32_t(ib)), at(uint32_t(i)))) ic = i;
  for (size_t i = ic + 1; ic != none && i < n && id == none; ++i)
    if (fetch(i + 1), orient3d(a, at(uint32_t(ib)), at(uint32_t(ic)), at(uint32_t(i))) != 0) id = i;
  if (id == none) {
    fetch(n);
    static_assert(sizeof(Vertex) == 4 * sizeof(double), "vertex records are 4 doubles");
    size_t distinct = count_distinct(verts_[0].p, n, 4);
    if (distinct < 4)
      throw Error("fewer than 4 distinct points (" + std::to_string(n) + " given, " +
                  std::to_string(distinct) + " distinct)");
    throw Error(std::string("all ") + std::to_string(n) + " points are " +
                (ic == none ? "collinear" : "coplanar"));
  }
  // Rotate the chosen ones to internal numbers 1, 2, 3 (0 is already first),
  // keeping the others in order.
  const size_t chosen[3] = {ib, ic, id};
  for (int k = 0; k < 3; ++k) {
    for (size_t i = chosen[k]; i > size_t(k + 1); --i) {
      std::swap(ids_[i], ids_[i - 1]);
      std::swap(verts_[i], verts_[i - 1]);
    }
  }
  for (size_t i = 0; i <= id; ++i) slot_[ids_[i]] = uint32_t(i);

  uint32_t v[4] = {0, 1, 2, 3};
  if (orient3d(at(0), at(1), at(2), at(3)) < 0) std::swap(v[0], v[1]);
  uint32_t t0 = new_tet();
  std::copy(v, v + 4, &tets_[8 * size_t(t0)]);
  uint32_t ghosts[4];
  for (int f = 0; f < 4; ++f) {
    // The ghost on facet f: the infinite vertex in slot f and two other
    // vertices swapped, so the ghost has the orientation of the outside.
    uint32_t g = new_tet();
    ghosts[f] = g;
    uint32_t* gv = &tets_[8 * size_t(g)];
    std::copy(v, v + 4, gv);
    gv[f] = kInfinite;
    const int* o = kOtherSlots[f];
    std::swap(gv[o[0]], gv[o[1]]);
    set_neighbors(4 * t0 + f, 4 * g + f);
    mark_[g] = kGhostFlag;
  }
  // Ghosts f and h share the facet made of the infinite vertex and the edge
  // of t0 that misses v[f] and v[h]: in ghost f it is the facet opposite
  // v[h], in ghost h the one opposite v[f].
  auto slot_of = [&](uint32_t g, uint32_t vertex) {
    int s = 0;
    while (tets_[8 * size_t(g) + s] != vertex) ++s;
    return s;
  };
  for (int f = 0; f < 4; ++f)
    for (int h = f + 1; h < 4; ++h)
      set_neighbors(4 * ghosts[f] + slot_of(ghosts[f], v[h]),
                    4 * ghosts[h] + slot_of(ghosts[h], v[f]));
  for (int k = 0; k < 4; ++k) verts_[v[k]].tet = t0;
  num_finite_ = 1;
  seq_.last_tet = t0;
  return 4;
}

uint32_t Delaunay::new_tet() {
  uint32_t t;
  if (!seq_.free.empty()) {
    t = seq_.free.back();
    seq_.free.pop_back();
  } else {
    t = uint32_t(mark_.size());
    tets_.resize(tets_.size() + 8);
    mark_.push_back(0);
  }
  mark_[t] = 0;
  return t;
}

// ---------------------------------------------------------------------------
// Predicates on vertex indices

// insphere under the symbolic perturbation: the lifted coordinate |p|^2 of
// every point is raised by an infinitesimal, larger for lexicographically
// larger points. The 5x5 determinant with rows (x, y, z, |p|^2 + d_p, 1) is
// linear in each d_p, whose coefficient is (up to a sign fixed by the row)
// the orientation of the other four points; so when the unperturbed sign is
// zero, the first of those orientations that is nonzero, taking the points
// from the largest perturbation down, gives the sign. The tetrahedron a, b,
// c, d is never flat, so the last candidate, e, always decides.
int Delaunay::insphere_perturbed(uint32_t a, uint32_t b, uint32_t c, uint32_t d, uint32_t e) const {
  const double* p[5] = {at(a), at(b), at(c), at(d), at(e)};
  int s = insphere(p[0], p[1], p[2], p[3], p[4]);
  if (s != 0) return s;
  int rank[5] = {0, 1, 2, 3, 4};  // sorted by decreasing lexicographic order
  for (int i = 1; i < 5; ++i)
    for (int j = i; j > 0 && lex_less(p[rank[j - 1]], p[rank[j]]); --j)
      std::swap(rank[j - 1], rank[j]);
  for (int k = 0; k < 5; ++k) {
    const int i = rank[k];
    const double* q[4];
    for (int j = 0, m = 0; j < 5; ++j)
      if (j != i) q[m++] = p[j];
    int o = orient3d(q[0], q[1], q[2], q[3]);
    if (o != 0) return (i & 1) ? o : -o;  // the cofactor sign (-1)^(i+1)
  }
  return 0;  // unreachable for a non-flat a, b, c, d
}

// Is the circumsphere of finite tet tv (its 4 vertices) in conflict with
// vertex v at p, under the perturbation? The inline filter answers almost
// every call; the exact predicate and then the perturbation decide the rest.
#if defined(__GNUC__) || defined(__clang__)
__attribute__((always_inline))
#endif
inline bool
Delaunay::finite_conflict(const uint32_t* tv, uint32_t v, const double* p) const {
  const double *a = at(tv[0]), *b = at(tv[1]), *c = at(tv[2]), *d = at(tv[3]);
  int s = detail::insphere_filter(a, b, c, d, p);
  if (s == 0) {
    s = insphere(a, b, c, d, p);
    if (s == 0) s = insphere_perturbed(tv[0], tv[1], tv[2], tv[3], v);
  }
  return s > 0;
}

// The same for a ghost: the half-space beyond its hull facet.
bool Delaunay::ghost_conflict(uint32_t t, uint32_t v) const {
  const uint32_t* tv = &tets_[8 * size_t(t)];
  const double* p = at(v);
  int inf = 0;
  while (tv[inf] != kInfinite) ++inf;
  const double* q[4];
  for (int s = 0; s < 4; ++s) q[s] = s == inf ? p : at(tv[s]);
  int o = orient3d(q[0], q[1], q[2], q[3]);
  if (o != 0) return o > 0;
  // On the hull facet's plane: in conflict iff inside the facet's circle,
  // which is where the circumsphere of the finite tet behind the facet
  // meets the plane. Testing that sphere also makes the ghost agree with
  // its finite neighbour in the perturbed cases.
  uint32_t n = tet_neighbor(t, inf);
  const uint32_t* nv = &tets_[8 * size_t(n)];
  return insphere_perturbed(nv[0], nv[1], nv[2], nv[3], v) > 0;
}

// Is the circumsphere of tet t (the half-space beyond the hull facet, for a
// ghost) in conflict with vertex v, under the perturbation?
bool Delaunay::in_conflict(uint32_t t, uint32_t v) const {
  if (has_infinite(t)) return ghost_conflict(t, v);
  return finite_conflict(&tets_[8 * size_t(t)], v, at(v));
}

// ---------------------------------------------------------------------------
// Point location: a remembering stochastic walk (Devillers, Pion, Teillaud
// 2002). From a finite tet, cross a facet that has the point strictly beyond
// it, trying the facets from a random one and never the one just crossed.
// Stops in the finite tet whose closure contains the point, or in a ghost
// when the point is outside the convex hull.
uint32_t Delaunay::locate(uint32_t v, uint32_t t) {
  const double* p = at(v);
  const uint32_t* const T = tets_.data();
  const uint8_t* const mark = mark_.data();
  if (is_free(t)) {  // the hint was freed: any live tet will do
    t = 0;
    while (is_free(t)) ++t;
  }
  if (mark[t] & kGhostFlag) {  // start from the finite tet behind the hull facet
    int s = 0;
    while (T[8 * size_t(t) + s] != kInfinite) ++s;
    t = T[8 * size_t(t) + 4 + s] >> 2;
  }
  uint32_t came_from = kNone;
  for (;;) {
    const uint32_t next = walk_step(t, p, came_from, seq_.rng);
    ++seq_.walk_steps;
    if (next == kNone) return t;
    if (mark[next] & kGhostFlag) return next;
    came_from = t;
    t = next;
  }
}

// One step of the walk from finite tet t toward p, never back to
// came_from: the neighbour across the first facet, from a random one, that
// has p strictly beyond it; kNone when p is in the closure of t.
uint32_t Delaunay::walk_step(uint32_t t, const double* p, uint32_t came_from, uint64_t& rng) const {
  const uint32_t* tv = tets_.data() + 8 * size_t(t);
  const double* q[4] = {at(tv[0]), at(tv[1]), at(tv[2]), at(tv[3])};
  const int first = int(xorshift(rng) & 3);
  for (int k = 0; k < 4; ++k) {
    const int f = (first + k) & 3;
    const uint32_t n = tv[4 + f] >> 2;
    if (n == came_from) continue;
    const double* saved = q[f];
    q[f] = p;
    int o = detail::orient3d_filter(q[0], q[1], q[2], q[3]);
    if (o == 0) o = orient3d(q[0], q[1], q[2], q[3]);
    q[f] = saved;
    if (o < 0) return n;
  }
  return kNone;
}

// ---------------------------------------------------------------------------
// Insertion

uint32_t Delaunay::insert(const double p[3]) {
  if (num_finite_ == 0) throw Error("insert: the triangulation is empty; call build first");
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(p[k])) throw Error("insert: the point has a non-finite coordinate");
  if (num_vertices() + 1 >= size_t(kFreeMark)) throw Error("insert: too many points");
  const uint32_t v = uint32_t(num_vertices());  // the same number inside and out
  verts_.push_back(Vertex{{p[0], p[1], p[2]}, kNone, kNone});
  ids_.push_back(v);
  slot_.push_back(v);
  dup_.push_back(v);
  insert_vertex(v);
  return v;
}

// Inserts vertex v (its point already in verts_). Returns false when v
// duplicates a vertex, which is then recorded in dup_. The steps: locate
// v, find the cavity of the tets in conflict with it and its boundary,
// choose slots for the new tets, and make them, glued to the outside and to
// each other.
bool Delaunay::insert_vertex(uint32_t v) {
  const uint32_t t0 = locate(v, seq_.last_tet);
  if (!(mark_[t0] & kGhostFlag) && merge_duplicate(v, t0)) return false;
  const Cavity cavity = find_cavity<false>(seq_, v, t0);
  const uint32_t* const made = slots_for_new_tets<false>(seq_, cavity);
  release_cavity_vertices<false>(seq_, cavity.vertices, made);
  const size_t finite_made = make_new_tets<false>(seq_, v, made, cavity);
  num_finite_ = num_finite_ + finite_made - (cavity.tets - cavity.ghosts);
  return true;
}

// When v has the point of a vertex of the finite tet t0 (where it was
// located), records v as a duplicate and returns true.
bool Delaunay::merge_duplicate(uint32_t v, uint32_t t0) {
  const uint32_t* tv = &tets_[8 * size_t(t0)];
  for (int s = 0; s < 4; ++s)
    if (same_point(at(tv[s]), at(v))) {
      uint32_t kept = tv[s];
      if (ids_[v] < ids_[kept]) {
        // Keep the smaller input index, whatever the insertion order: v
        // takes the place of its twin in the twin's tets.
        ring(kept, ring_);
        for (uint32_t t : ring_)
          for (int k = 0; k < 4; ++k)
            if (tets_[8 * size_t(t) + k] == kept) tets_[8 * size_t(t) + k] = v;
        verts_[v].tet = verts_[kept].tet;
        verts_[kept].tet = kNone;
        std::swap(v, kept);
      }
      dup_[ids_[v]] = ids_[kept];
      ++num_duplicates_;
      return true;
    }
  return false;
}

namespace {

// Room in an inserter's scratch buffers of the cavity search for the given
// counts of cavity tets, boundary facets and local vertices.
template <class Inserter>
void reserve_cavity(Inserter& w, size_t tets, size_t facets, size_t vertices) {
  grow(w.cavity, tets);
  grow(w.boundary, facets);
  grow(w.local_verts, vertices);
  grow(w.first_facet, vertices);
}

// A flag byte or a vertex's tet hint, read or written by its owner:
// atomically in a round in zones (another zone may read the zone bits of a
// border tet, or a hint, meanwhile), plainly otherwise.
template <bool kParallel, class T>
T get_shared(T& x) {
  if constexpr (kParallel) return detail::load_relaxed(x);
  return x;
}
template <bool kParallel, class T>
void set_shared(T& x, T value) {
  if constexpr (kParallel)
    detail::store_relaxed(x, value);
  else
    x = value;
}

}  // namespace

// The cavity of v: breadth-first search from t0 over tets in conflict,
// marked kInCavity, into w.cavity; neighbours found not in conflict are
// marked kOutside (so that a second cavity facet against them needs no
// second test). Each facet of a cavity tet whose other side is not in
// conflict is a boundary facet; it is recorded right away, in w.boundary,
// as the new tet it will carry: the cavity tet's vertices with v in place
// of the vertex opposite the facet, permuted evenly so that v is in slot 3
// and the facet opposite v (slot 3) faces the outside tet, whose facet
// reference is kept too. The boundary's vertices get local numbers, listed
// in w.local_verts with their first facet in w.first_facet. In a zone (t0
// in it), a cavity tet with a neighbour of another zone stops the search,
// blocked, before any test.
template <bool kParallel>
Delaunay::Cavity Delaunay::find_cavity(Inserter& w, uint32_t v, uint32_t t0) {
  // The even permutations taking slot f to slot 3: swap(f, 3) then swap
  // two of the remaining slots. New slot j takes old slot kToBack[f][j].
  static constexpr int kToBack[4][3] = {{3, 2, 1}, {2, 3, 0}, {1, 0, 3}, {0, 1, 2}};
  const double* const p = at(v);
  const uint32_t* const T = tets_.data();
  uint8_t* const mark = mark_.data();
  // The buffers are used through raw pointers and counts, grown (rarely)
  // before each cavity tet is processed, which adds at most 4 cavity tets,
  // 4 boundary facets and 12 local vertices.
  reserve_cavity(w, 64, 64, 64);
  uint32_t* cav = w.cavity.data();
  Facet* bnd = w.boundary.data();
  uint32_t* loc = w.local_verts.data();
  uint32_t* first_of = w.first_facet.data();
  size_t nc = 0, nb = 0, m = 0;
  cav[nc++] = t0;
  set_shared<kParallel>(mark[t0], uint8_t(get_shared<kParallel>(mark[t0]) | kInCavity));
  size_t cav_cap = w.cavity.size(), bnd_cap = w.boundary.size(), loc_cap = w.local_verts.size();
  for (size_t i = 0; i < nc; ++i) {
    if (cav_cap < nc + 4 || bnd_cap < nb + 4 || loc_cap < m + 12) {
      reserve_cavity(w, nc + 4, nb + 4, m + 12);
      cav = w.cavity.data();
      bnd = w.boundary.data();
      loc = w.local_verts.data();
      first_of = w.first_facet.data();
      cav_cap = w.cavity.size(), bnd_cap = w.boundary.size(), loc_cap = w.local_verts.size();
    }
    const uint32_t t = cav[i];
    const uint32_t* tv = T + 8 * size_t(t);
    // First the conflict tests of the (at most 4) untested neighbours, then
    // the decisions: the tests are independent, and not branching on one
    // result before the next test starts lets the processor overlap them.
    // (The four neighbours of a tet are distinct tets.)
    uint8_t mk[4];
    bool conflict[4];
    if constexpr (kParallel) {  // another zone's tet: put the point aside
      for (int f = 0; f < 4; ++f) {
        mk[f] = detail::load_relaxed(mark[tv[4 + f] >> 2]);
        if ((mk[f] & kZoneBits) != w.zone) return Cavity{nc, 0, nb, m, true};
      }
    }
    VTM_UNROLL4
    for (int f = 0; f < 4; ++f) {
      const uint32_t n = tv[4 + f] >> 2;
      if constexpr (!kParallel) mk[f] = mark[n];
      conflict[f] = false;
      if (!(mk[f] & (kInCavity | kOutside)))
        conflict[f] =
            (mk[f] & kGhostFlag) ? ghost_conflict(n, v) : finite_conflict(T + 8 * size_t(n), v, p);
    }
    // Then, for each facet: a new cavity tet, or a boundary facet (unless
    // the other side is already in the cavity). Written with one branch,
    // on "boundary facet", instead of three: they would mispredict often.
    VTM_UNROLL4
    for (int f = 0; f < 4; ++f) {
      const uint32_t r = tv[4 + f];
      const uint32_t n = r >> 2;
      const bool untested = !(mk[f] & (kInCavity | kOutside));
      const bool joins = untested & conflict[f];
      const bool boundary = !(mk[f] & kInCavity) & !joins;
      // Tested now: kInCavity (1) if in conflict, else kOutside (2).
      set_shared<kParallel>(mark[n], uint8_t(mk[f] | (untested * (2 - int(conflict[f])))));
      cav[nc] = n;
      nc += joins;
      if (!boundary) continue;
      // A boundary facet. Its vertices get local numbers, in order of
      // first appearance, for pairing the new tets (branch-free: a vertex
      // is new about one time in six).
      const int* perm = kToBack[f];
      Facet& F = bnd[nb];
      F.out = r;
      VTM_UNROLL4
      for (int j = 0; j < 3; ++j) {
        const uint32_t x = tv[perm[j]];
        F.v[j] = x;
        uint32_t& id = local_id<kParallel>(w, x);
        const bool fresh = id == kNone;
        const uint32_t number = fresh ? uint32_t(m) : id;
        id = number;
        loc[m] = x;
        first_of[m] = uint32_t(nb);
        m += fresh;
        F.local[j] = number;
      }
      ++nb;
    }
  }
  size_t ghosts = 0;
  for (size_t i = 0; i < nc; ++i) ghosts += (get_shared<kParallel>(mark[cav[i]]) & kGhostFlag) != 0;
  return Cavity{nc, ghosts, nb, m, false};
}

// Slots for the new tets, one per boundary facet, into w.created: the
// cavity's own first (the nearest in memory), then free ones, then new ones
// at the end (in a parallel round, from the thread's run of fresh slots;
// null when the round has none left). Left-over cavity slots are freed.
template <bool kParallel>
uint32_t* Delaunay::slots_for_new_tets(Inserter& w, const Cavity& cavity) {
  const size_t nc = cavity.tets, nb = cavity.facets;
  const uint32_t* const cav = w.cavity.data();
  grow(w.created, nb);
  uint32_t* const made = w.created.data();
  size_t k = 0;
  for (; k < nb && k < nc; ++k) made[k] = cav[k];
  if constexpr (kParallel) {  // the zone's free slots, then its fresh ones
    if (k < nb && w.free.size() + (w.end_slot - w.next_slot) < nb - k) {
      w.full = true;
      return nullptr;
    }
    for (; k < nb && !w.free.empty(); ++k) {
      made[k] = w.free.back();
      w.free.pop_back();
    }
    for (; k < nb; ++k) made[k] = w.next_slot++;
  } else {
    for (; k < nb && !w.free.empty(); ++k) {
      made[k] = w.free.back();
      w.free.pop_back();
    }
    if (k < nb) {
      const size_t first = mark_.size();
      tets_.resize(tets_.size() + 8 * (nb - k));
      mark_.resize(first + (nb - k));
      for (size_t s = first; k < nb; ++k, ++s) made[k] = uint32_t(s);
    }
  }
  for (size_t i = nb; i < nc; ++i) {
    const uint32_t t = cav[i];
    tets_[8 * size_t(t)] = kFreeMark;
    set_shared<kParallel>(mark_[t], uint8_t(kParallel ? w.zone : 0));
    w.free.push_back(t);
  }
  return made;
}

// Each of the m cavity boundary vertices now points at a new tet (its old
// tets may be gone), and gives up its local number. In a zone, only a
// vertex whose tet is the zone's: the zone that has a vertex's tet is the
// only one that can destroy it, so it alone keeps it up to date.
template <bool kParallel>
void Delaunay::release_cavity_vertices(Inserter& w, size_t m, const uint32_t* made) {
  const uint32_t* const loc = w.local_verts.data();
  const uint32_t* const first_of = w.first_facet.data();
  for (size_t j = 0; j < m; ++j) {
    const uint32_t x = loc[j];
    local_id<kParallel>(w, x) = kNone;
    if (x == kInfinite) continue;
    if constexpr (kParallel) {
      const uint32_t old = detail::load_relaxed(verts_[x].tet);
      if ((detail::load_relaxed(mark_[old]) & kZoneBits) != w.zone) continue;
    }
    set_shared<kParallel>(verts_[x].tet, made[first_of[j]]);
  }
}

// Makes the new tets made[i], one per boundary facet: v on the facet, glued
// to the outside tet across it and to each other. Returns how many are
// finite. Facet g < 3 of a new tet holds v and the edge of its two other
// boundary vertices; the cavity boundary is a closed surface, so exactly
// one other new tet has a facet on that edge. Both facet references are
// XORed into the table entry of the edge (by local vertex numbers, row
// stride 2^shift >= m; the table is all zero between insertions), which
// then yields either one from the other. No branch: which of the two comes
// first is a coin flip to a branch predictor. A cavity with very many
// vertices (a point seeing much of a large hull, or the centre of many
// cospherical points) would need a huge table; it is paired by sorting
// instead (pair_by_sorting).
template <bool kParallel>
size_t Delaunay::make_new_tets(Inserter& w, uint32_t v, const uint32_t* made,
                               const Cavity& cavity) {
  const size_t nb = cavity.facets, m = cavity.vertices;
  uint32_t* const T = tets_.data();
  uint8_t* const mark = mark_.data();
  Facet* const bnd = w.boundary.data();
  const bool use_table = m <= kTableMaxVertices;
  int shift = 0;
  while (use_table && (size_t(1) << shift) < m) ++shift;
  const size_t table_size = use_table ? m << shift : 0;
  if (w.edge_table.size() < table_size) w.edge_table.resize(table_size, 0u);
  uint32_t* const table = w.edge_table.data();
  auto edge = [shift](uint32_t a, uint32_t b) {
    const uint32_t swap = (a ^ b) & (0u - uint32_t(b < a));  // min, max without a branch
    return ((a ^ swap) << shift) | (b ^ swap);
  };
  // In a zone, the tets keep their zone bits.
  const uint8_t keep = kParallel ? uint8_t(kGhostFlag | kZoneBits) : kGhostFlag;
  const uint8_t zone = kParallel ? w.zone : 0;
  size_t finite_made = 0;
  uint32_t last = made[0];
  for (size_t i = 0; i < nb; ++i) {
    const uint32_t t = made[i];
    Facet& F = bnd[i];
    uint32_t* tv = T + 8 * size_t(t);
    tv[0] = F.v[0];
    tv[1] = F.v[1];
    tv[2] = F.v[2];
    tv[3] = v;
    tv[7] = F.out;
    T[8 * size_t(F.out >> 2) + 4 + (F.out & 3)] = 4 * t + 3;
    uint8_t& outside = mark[F.out >> 2];  // the outside tet: done with it
    set_shared<kParallel>(outside, uint8_t(get_shared<kParallel>(outside) & keep));
    const bool ghost = (F.v[0] == kInfinite) | (F.v[1] == kInfinite) | (F.v[2] == kInfinite);
    set_shared<kParallel>(mark[t], uint8_t((ghost ? kGhostFlag : 0) | zone));
    finite_made += !ghost;
    last = ghost ? last : t;
    if (!use_table) continue;
    const uint32_t a = F.local[0], b = F.local[1], c = F.local[2];
    F.local[0] = edge(b, c);  // from here on: the table entries of facets 0, 1, 2
    F.local[1] = edge(a, c);
    F.local[2] = edge(a, b);
    table[F.local[0]] ^= 4 * t + 0;
    table[F.local[1]] ^= 4 * t + 1;
    table[F.local[2]] ^= 4 * t + 2;
  }
  if (!use_table) pair_by_sorting(made, bnd, nb);
  for (size_t i = 0; use_table && i < nb; ++i) {
    const uint32_t t = made[i];
    const Facet& F = bnd[i];
    uint32_t* tv = T + 8 * size_t(t);
    tv[4] = table[F.local[0]] ^ (4 * t + 0);
    tv[5] = table[F.local[1]] ^ (4 * t + 1);
    tv[6] = table[F.local[2]] ^ (4 * t + 2);
  }
  for (size_t i = 0; use_table && i < nb; ++i) {  // back to all zero
    const Facet& F = bnd[i];
    table[F.local[0]] = 0;
    table[F.local[1]] = 0;
    table[F.local[2]] = 0;
  }
  w.last_tet = last;
  set_shared<kParallel>(verts_[v].tet, last);
  return finite_made;
}

template Delaunay::Cavity Delaunay::find_cavity<true>(Inserter&, uint32_t, uint32_t);
template uint32_t* Delaunay::slots_for_new_tets<true>(Inserter&, const Cavity&);
template void Delaunay::release_cavity_vertices<true>(Inserter&, size_t, const uint32_t*);
template size_t Delaunay::make_new_tets<true>(Inserter&, uint32_t, const uint32_t*, const Cavity&);

// Glues facets 0, 1, 2 of the nb new tets made[i] (vertices bnd[i].v, the
// new vertex in slot 3) to each other: the two facets on each edge of the
// cavity boundary, found by sorting (edge, facet reference) pairs. O(nb log
// nb), for the rare cavities too large for the edge table.
void Delaunay::pair_by_sorting(const uint32_t* made, const Facet* bnd, size_t nb) {
  std::vector<std::pair<uint64_t, uint32_t>> sides;
  sides.reserve(3 * nb);
  auto key = [](uint32_t a, uint32_t b) {
    return a < b ? (uint64_t(a) << 32) | b : (uint64_t(b) << 32) | a;
  };
  for (size_t i = 0; i < nb; ++i) {
    const uint32_t* w = bnd[i].v;
    sides.emplace_back(key(w[1], w[2]), 4 * made[i] + 0);
    sides.emplace_back(key(w[0], w[2]), 4 * made[i] + 1);
    sides.emplace_back(key(w[0], w[1]), 4 * made[i] + 2);
  }
  std::sort(sides.begin(), sides.end());
  for (size_t k = 0; k + 1 < sides.size(); k += 2) {
    if (sides[k].first != sides[k + 1].first)
      throw Error("internal error: the cavity boundary is not a closed surface");
    set_neighbors(sides[k].second, sides[k + 1].second);
  }
}

// ---------------------------------------------------------------------------
// Queries

void Delaunay::ring(uint32_t u, std::vector<uint32_t>& out) const {
  out.clear();
  if (verts_[u].tet == kNone) return;
  out.push_back(verts_[u].tet);
  for (size_t i = 0; i < out.size(); ++i) {
    const uint32_t t = out[i];
    for (int f = 0; f < 4; ++f) {
      if (tets_[8 * size_t(t) + f] == u) continue;  // the facet opposite u does not hold u
      const uint32_t n = tet_neighbor(t, f);
      if (std::find(out.begin(), out.end(), n) == out.end()) out.push_back(n);
    }
  }
}

void Delaunay::tets_around_vertex(uint32_t v, std::vector<uint32_t>& out) const {
  ring(slot_[v], out);
}

std::vector<uint32_t> Delaunay::finite_tets() const {
  std::vector<uint32_t> out;
  out.reserve(4 * num_finite_);
  for (uint32_t t = 0; t < uint32_t(num_tet_slots()); ++t)
    if (is_finite(t))
      for (int k = 0; k < 4; ++k) out.push_back(ids_[tets_[8 * size_t(t) + k]]);
  return out;
}

double circumcenter(const double* a, const double* b, const double* c, const double* d,
                    double out[3]) {
  double e[3][3];
  for (int k = 0; k < 3; ++k) {
    e[0][k] = b[k] - a[k];
    e[1][k] = c[k] - a[k];
    e[2][k] = d[k] - a[k];
  }
  auto cross = [](const double* u, const double* w, double* r) {
    r[0] = u[1] * w[2] - u[2] * w[1];
    r[1] = u[2] * w[0] - u[0] * w[2];
    r[2] = u[0] * w[1] - u[1] * w[0];
  };
  double c12[3], c20[3], c01[3];
  cross(e[1], e[2], c12);
  cross(e[2], e[0], c20);
  cross(e[0], e[1], c01);
  double l[3];
  for (int i = 0; i < 3; ++i) l[i] = e[i][0] * e[i][0] + e[i][1] * e[i][1] + e[i][2] * e[i][2];
  const double six_volume = e[0][0] * c12[0] + e[0][1] * c12[1] + e[0][2] * c12[2];
  for (int k = 0; k < 3; ++k)
    out[k] = a[k] + (l[0] * c12[k] + l[1] * c20[k] + l[2] * c01[k]) / (2 * six_volume);
  return six_volume;
}

void Delaunay::circumcenter(uint32_t t, double out[3]) const {
  const uint32_t* tv = &tets_[8 * size_t(t)];
  vtm_delaunay::circumcenter(at(tv[0]), at(tv[1]), at(tv[2]), at(tv[3]), out);
}

void Delaunay::vertex_graph(std::vector<uint32_t>& start, std::vector<uint32_t>& adj,
                            unsigned threads, GraphScratch* scratch) const {
  // Built first in the internal (insertion, spatially sorted) numbering:
  // the tets of nearby slots have vertices close in memory, so the 12
  // entries each tet scatters stay in cache. Then renumbered row by row.
  // In parallel, each thread owns a contiguous range of rows and scans all
  // tets for the entries of its rows: a row lists its entries in tet order
  // whatever the thread count, so the graph is the same on any count.
  const size_t n = num_vertices();
  const uint32_t slots = uint32_t(num_tet_slots());
  threads = std::max(1u, std::min(threads, 8u));
  if (n < 4096) threads = 1;
  auto rows_of = [&](unsigned k) { return std::make_pair(n * k / threads, n * (k + 1) / threads); };
  GraphScratch own;
  GraphScratch& w = scratch ? *scratch : own;
  std::vector<uint32_t>& row = w.row;
  row.assign(n + 1, 0);
  run_split(threads, [&](unsigned k) {
    const auto [lo, hi] = rows_of(k);
    for (uint32_t t = 0; t < slots; ++t) {
      if (!is_finite(t)) continue;
      const uint32_t* v = &tets_[8 * size_t(t)];
      for (int i = 0; i < 4; ++i)
        if (v[i] >= lo && v[i] < hi) row[v[i] + 1] += 3;
    }
  });
  for (size_t u = 0; u < n; ++u) row[u + 1] += row[u];
  std::vector<uint32_t>& near = w.near;
  near.resize(row[n]);
  std::vector<uint32_t>& count = w.count;
  count.resize(n);
  w.stamp.resize(threads);
  run_split(threads, [&](unsigned k) {
    const auto [lo, hi] = rows_of(k);
    std::vector<uint32_t> fill(row.begin() + ptrdiff_t(lo), row.begin() + ptrdiff_t(hi));
    for (uint32_t t = 0; t < slots; ++t) {
      if (!is_finite(t)) continue;
      const uint32_t* v = &tets_[8 * size_t(t)];
      for (int i = 0; i < 4; ++i) {
        if (v[i] < lo || v[i] >= hi) continue;
        uint32_t& f = fill[v[i] - lo];
        for (int j = 0; j < 4; ++j)
          if (i != j) near[f++] = v[j];
      }
    }
    // Each edge was listed once per tet around it (some 5 times): keep the
    // first copy (a stamp per neighbour), compacting each row in place.
    std::vector<uint32_t>& stamp = w.stamp[k];
    stamp.assign(n, kNone);
    for (size_t u = lo; u < hi; ++u) {
      uint32_t* r = near.data() + row[u];
      const uint32_t len = row[u + 1] - row[u];
      uint32_t out = 0;
      for (uint32_t i = 0; i < len; ++i) {
        const uint32_t w = r[i];
        if (stamp[w] == uint32_t(u)) continue;
        stamp[w] = uint32_t(u);
        r[out++] = w;
      }
      count[u] = out;
    }
  });
  // Input numbering: rows in input order, each sorted.
  start.assign(n + 1, 0);
  for (size_t u = 0; u < n; ++u) start[size_t(ids_[u]) + 1] = count[u];
  for (size_t v = 0; v < n; ++v) start[v + 1] += start[v];
  adj.resize(start[n]);
  run_split(threads, [&](unsigned k) {
    const auto [lo, hi] = rows_of(k);
    for (size_t u = lo; u < hi; ++u) {
      uint32_t* dst = adj.data() + start[ids_[u]];
      const uint32_t* r = near.data() + row[u];
      for (uint32_t i = 0; i < count[u]; ++i) dst[i] = ids_[r[i]];
      std::sort(dst, dst + count[u]);
    }
  });
}

std::string Delaunay::check(bool delaunay) const {
  auto tet_name = [](uint32_t t) { return "tet " + std::to_string(t); };
  const uint32_t slots = uint32_t(num_tet_slots());
  size_t finite = 0;
  for (uint32_t t = 0; t < slots; ++t) {
    if (is_free(t)) continue;
    const uint32_t* tv = &tets_[8 * size_t(t)];
    int infinite = 0;
    for (int s = 0; s < 4; ++s) {
      if (tv[s] == kInfinite) {
        ++infinite;
      } else if (tv[s] >= num_vertices()) {
        return tet_name(t) + " has an out-of-range vertex";
      }
    }
    if (infinite > 1) return tet_name(t) + " has several infinite vertices";
    if (infinite == 0) {
      ++finite;
      if (orient3d(at(tv[0]), at(tv[1]), at(tv[2]), at(tv[3])) <= 0)
        return tet_name(t) + " is flat or inverted";
    }
    for (int f = 0; f < 4; ++f) {
      const uint32_t ref = tet_neighbor_ref(t, f);
      const uint32_t n = ref >> 2;
      if (n >= slots || is_free(n)) return tet_name(t) + " has a missing neighbour";
      if (tet_neighbor_ref(n, int(ref & 3)) != 4 * t + uint32_t(f))
        return tet_name(t) + " has an asymmetric neighbour";
      // The shared facet must hold the same three vertices.
      uint32_t mine[3], theirs[3];
      for (int k = 0; k < 3; ++k) {
        mine[k] = tv[kOtherSlots[f][k]];
        theirs[k] = tets_[8 * size_t(n) + kOtherSlots[ref & 3][k]];
      }
      std::sort(mine, mine + 3);
      std::sort(theirs, theirs + 3);
      if (!std::equal(mine, mine + 3, theirs))
        return tet_name(t) + " and its neighbour disagree on their facet";
      if (delaunay) {
        const uint32_t opposite = opposite_vertex(ref);
        if (opposite != kInfinite && in_conflict(t, opposite))
          return tet_name(t) + " is not locally Delaunay (vertex " +
                 std::to_string(ids_[opposite]) + " in conflict)";
      }
    }
  }
  if (finite != num_finite_) return "finite tet count is off";
  for (uint32_t u = 0; u < uint32_t(num_vertices()); ++u) {
    const uint32_t v = ids_[u];
    if (slot_[v] != u) return "vertex numbering is inconsistent at " + std::to_string(v);
    const uint32_t t = verts_[u].tet;
    if (dup_[v] != v) {
      if (t != kNone) return "duplicate vertex " + std::to_string(v) + " has a tet";
      if (dup_[v] > v || !same_point(point(v), point(dup_[v])))
        return "bad duplicate link of " + std::to_string(v);
      continue;
    }
    if (t == kNone) continue;  // legal only for points not inserted yet (during a build)
    const uint32_t* tv = &tets_[8 * size_t(t)];
    if (is_free(t) || std::find(tv, tv + 4, u) == tv + 4)
      return "vertex " + std::to_string(v) + " is not in its tet";
  }
  return std::string();
}

}  // namespace vtm_delaunay
