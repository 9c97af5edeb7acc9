// vtm's 3D Delaunay kernel: incremental Bowyer-Watson insertion on exact
// predicates. Self-contained: needs only this folder and the C++17 standard
// library (no Eigen, no vtm.h), so it can be dropped into other projects.
//
// Algorithm, in the spirit of Shewchuk's Triangle notes:
//  1. The points are put in a spatial order: biased randomized insertion
//     order (BRIO: rounds of geometrically growing size, each sorted along a
//     Hilbert curve), deterministic for a fixed seed. Consecutive points are
//     then close, so each point location walk is short.
//  2. Each point is located by a remembering stochastic walk from the last
//     tetrahedron created, using orient3d.
//  3. The cavity, the set of tetrahedra whose circumsphere contains the point,
//     is collected by a breadth-first search over neighbours using the exact
//     insphere predicate, then replaced by the tetrahedra joining the point
//     to the cavity boundary. Freed slots are reused.
//  4. The convex hull is closed by one infinite vertex: every hull facet is
//     shared by a finite tetrahedron and a "ghost" tetrahedron holding the
//     infinite vertex, so every facet has exactly two tetrahedra. A point is
//     in conflict with a ghost when it lies strictly outside its hull facet,
//     or on the facet's plane and inside the facet's circumcircle.
//  5. Degeneracies (five or more cospherical points, coplanar hull points)
//     are resolved by one symbolic perturbation of the lifted coordinate
//     |p|^2, ordered by the lexicographic order of the coordinates: the
//     result is a valid Delaunay tetrahedralization with no flat tetrahedron,
//     and it does not depend on the insertion order or on the input indices.
//  6. Zones (parallel_insert.cpp): each BRIO round of at least
//     kParallelRound points is cut into zones, runs of the Hilbert curve;
//     at the start of the round every tet is given the zone of its first
//     vertex. A zone's points are inserted touching only the zone's tets,
//     and a point whose walk or cavity meets another zone's tet is put
//     aside; so the tets along the zones' borders do not change during the
//     round, and each zone's insertions do not depend on the others'. The
//     zones run on as many threads as there are (Options::threads), then
//     the points put aside are inserted one by one. The zones depend on the
//     points only, never on the thread count: the tets and their numbering
//     are the same on any count.
//
// Data layout: flat arrays. Tetrahedron t has vertices tet_vertex(t, 0..3),
// positively oriented (orient3d > 0 for finite ones, see predicates.h), and
// neighbours tet_neighbor(t, f) across the facet opposite vertex f. A
// neighbour reference encodes tet * 4 + facet-index-in-that-tet. Each tet is
// one 32-byte record (4 vertices, 4 neighbours) plus one byte of flags.
// Internally the vertices are renumbered in insertion order, so that the
// points and per-vertex data touched by consecutive insertions are close in
// memory; the API speaks input indices only.
#pragma once

#include <atomic>
#include <cstddef>
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace vtm_delaunay {

// The vertex index of the infinite vertex, in ghost tetrahedra.
constexpr uint32_t kInfinite = 0xFFFFFFFFu;
// "No such element" for tet and vertex indices.
constexpr uint32_t kNone = 0xFFFFFFFFu;

// The one exception type of the kernel. what() says what went wrong and, for
// bad input, at which point index.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

struct Options {
  // Seed of the BRIO shuffle. The triangulation itself is unique up to the
  // symbolic perturbation, so the seed changes only the speed and the tet
  // numbering, never the set of tetrahedra.
  uint64_t seed = 0;
  // Check the data structure's invariants (symmetric adjacency, positive
  // orientation, conflict-free cavities) after every insertion. Very slow:
  // for tests on small inputs (it makes the insertion sequential).
  bool check_each_insertion = false;
  // Threads that insert the large insertion rounds together (at most 8; 0:
  // as many as the hardware runs). The result does not depend on it: the
  // same tets, numbered the same, on any count (step 6 above: zones).
  unsigned threads = 1;
};

// The circumcenter of the tetrahedron (a, b, c, d), 3 doubles each, in
// floating point (not exact). Returns six times its signed volume (0 for a
// flat tet: the center is then not finite).
double circumcenter(const double* a, const double* b, const double* c, const double* d,
                    double out[3]);

class Delaunay {
 public:
  Delaunay() = default;

  // Builds the Delaunay tetrahedralization of n points.
  // Inputs:  xyz  3n doubles, point i at xyz[3i..3i+2] (copied).
  //          n    number of points.
  // Output:  the tetrahedralization; vertex i is input point i. Points equal
  //          to an earlier point (exact coordinates) are duplicates: they are
  //          not inserted, have no incident tetrahedron, and duplicate_of(i)
  //          names the kept twin.
  // Errors:  throws Error for a non-finite coordinate (naming its index), for
  //          fewer than 4 distinct points, and when all points are coplanar.
  // Complexity: O(n log n) expected for well-distributed points; memory about
  //          6.5 tetrahedra per vertex, ~33 bytes each.
  void build(const double* xyz, size_t n, const Options& options = {});

  // Rebuilds after the points moved: same n, new coordinates. Reuses the
  // buffers (no reallocation when the tet count does not grow) and, while it
  // stays a good spatial order for the moved points (no insert() since, and
  // point location not much slower than after the sort), the previous
  // insertion order, which saves the spatial sort. Same errors as build();
  // the set of tets does not depend on the order, only their numbering.
  void rebuild(const double* xyz);
  // The same, overlapped with whatever computes the points: they are read in
  // the order insertion_order() gives, and before reading the first k of
  // them the kernel calls wait_for(k), which must return once those k points
  // are final (in batches; k = n at once when the order is recomputed, see
  // rebuild_keeps_order). Same result as rebuild(xyz); a non-finite point
  // throws when it is read, leaving the triangulation to be built again.
  void rebuild(const double* xyz, const std::function<void(size_t)>& wait_for);
  // A function build() and rebuild() call every few thousand insertions
  // (empty: none). It may throw to abandon the build (to cancel a long
  // one): the exception passes through, and the triangulation must then be
  // built again before any other use.
  void set_interrupt(std::function<void()> interrupt) { interrupt_ = std::move(interrupt); }
  // Whether the next rebuild() keeps the current insertion order, and that
  // order: input indices, the order in which rebuild() reads the points. A
  // streamed rebuild's producer must work from a copy: the kernel reorders
  // its own during the build.
  bool rebuild_keeps_order() const;
  const std::vector<uint32_t>& insertion_order() const { return ids_; }
  // Sorts the insertion order anew from positions xyz (same n) near those
  // the next rebuild will get, for instance the points before a move whose
  // far jumps are known: the next rebuild then keeps this order, so a
  // streamed one starts at once instead of waiting for every point. The
  // tets do not depend on it, only their numbering. Throws Error for a
  // non-finite coordinate.
  void sort_for_rebuild(const double* xyz);

  // Inserts one more point and returns its vertex index (= the previous
  // vertex count). A duplicate of an existing vertex is kept as an unused
  // vertex (duplicate_of tells its twin). Throws Error for a non-finite point.
  // Expected O(1) for a point near the last insertion, O(n^(1/3)) walk at worst
  // for random points.
  uint32_t insert(const double p[3]);

  // Counts.
  size_t num_vertices() const { return verts_.size(); }
  size_t num_finite_tets() const { return num_finite_; }
  // Number of tet slots: valid indices are 0..num_tet_slots()-1; some slots
  // are free (is_free) and some are ghosts (is_ghost).
  size_t num_tet_slots() const { return mark_.size(); }
  size_t num_duplicates() const { return num_duplicates_; }

  // Elements. Vertices are input indices; kInfinite in ghost tets.
  const double* point(uint32_t v) const { return at(slot_[v]); }
  uint32_t tet_vertex(uint32_t t, int i) const { return input_id(tets_[8 * size_t(t) + i]); }
  std::array<uint32_t, 4> tet_vertices(uint32_t t) const {
    const uint32_t* v = &tets_[8 * size_t(t)];
    return {input_id(v[0]), input_id(v[1]), input_id(v[2]), input_id(v[3])};
  }
  // Reference (tet * 4 + facet) of the facet glued to facet f of tet t.
  uint32_t tet_neighbor_ref(uint32_t t, int f) const { return tets_[8 * size_t(t) + 4 + f]; }
  uint32_t tet_neighbor(uint32_t t, int f) const { return tet_neighbor_ref(t, f) >> 2; }
  bool is_free(uint32_t t) const { return tets_[8 * size_t(t)] == kFreeMark; }
  bool is_ghost(uint32_t t) const;
  bool is_finite(uint32_t t) const { return !is_free(t) && !has_infinite(t); }

  // Twin kept for vertex v: v itself when v is not a duplicate.
  uint32_t duplicate_of(uint32_t v) const { return dup_[v]; }
  // One tetrahedron (finite or ghost) incident to vertex v; kNone for a
  // duplicate.
  uint32_t vertex_tet(uint32_t v) const { return verts_[slot_[v]].tet; }

  // Calls f(t) for every tetrahedron (finite and ghost) incident to vertex v,
  // each once. Uses an internal scratch buffer: not reentrant.
  template <class F>
  void for_each_tet_around_vertex(uint32_t v, F&& f) const;
  // The tetrahedra incident to v, appended to out (cleared first).
  void tets_around_vertex(uint32_t v, std::vector<uint32_t>& out) const;

  // The finite tetrahedra as 4 vertex indices each, positively oriented.
  std::vector<uint32_t> finite_tets() const;

  // Circumcenter of finite tet t (floating point, not exact).
  void circumcenter(uint32_t t, double out[3]) const;

  // The vertex graph (the Delaunay edges) in compressed rows: vertex v's
  // neighbours, sorted, are adj[start[v] .. start[v + 1]). Input indices.
  // threads: how many threads build it (at most 8; small graphs use one);
  // the graph is the same on any count. scratch: its work arrays, for a
  // caller that builds the graph again and again (fresh ones, 12 bytes per
  // graph entry, cost page faults at every call); null: its own.
  struct GraphScratch {
    std::vector<uint32_t> row, near, count;
    std::vector<std::vector<uint32_t>> stamp;  // one per thread
  };
  void vertex_graph(std::vector<uint32_t>& start, std::vector<uint32_t>& adj, unsigned threads = 1,
                    GraphScratch* scratch = nullptr) const;

  // Checks every invariant (adjacency symmetry, orientation with exact
  // predicates, vertex-tet links, and, if delaunay is true, the local
  // Delaunay property of every facet under the perturbation). Returns an
  // empty string when all hold, else a description of the first violation.
  std::string check(bool delaunay = true) const;

 private:
  static constexpr uint32_t kFreeMark = 0xFFFFFFFEu;
  // Rounds of at least this many points are inserted in zones.
  static constexpr size_t kParallelRound = 16384;

  // In the private part, vertex numbers are internal (insertion order).
  void clear_tets();
  bool has_infinite(uint32_t t) const;  // for live tets: is_ghost without the free check
  const double* at(uint32_t u) const { return verts_[u].p; }
  uint32_t input_id(uint32_t u) const { return u == kInfinite ? kInfinite : ids_[u]; }
  unsigned thread_count() const;  // of Options::threads: 0 is all cores, at most 8
  void triangulate(const double* input_xyz, bool resort,
                   const std::function<void(size_t)>* wait_for);
  // Copies the input points of insertion positions [fetched_, end) and
  // more (a batch) into verts_, after waiting for them when streamed.
  void fetch(size_t end);
  // The same for positions [*cursor, end) of a run that ends at limit.
  void fetch_run(size_t* cursor, size_t end, size_t limit);
  size_t start();
  void ring(uint32_t u, std::vector<uint32_t>& out) const;

  // A cavity boundary facet as the new tet it carries: its three vertices
  // (then the new vertex in slot 3) and the outside tet's facet reference.
  struct Facet {
    uint32_t v[3];
    uint32_t out;
    uint32_t local[3];  // local numbers of v[], then edge-table entries
  };
  // What a sequence of insertions owns (the sequential one, or a zone's):
  // the scratch buffers of one insertion, kept to avoid reallocation (used
  // through raw pointers and counts: their sizes are capacities, grown by
  // doubling), its free slots and its walk.
  struct Inserter {
    std::vector<uint32_t> cavity;  // the tets in conflict
    std::vector<Facet> boundary;
    std::vector<uint32_t> created;      // the new tets' slots
    std::vector<uint32_t> local_verts;  // the cavity's vertices
    std::vector<uint32_t> first_facet;  // per cavity vertex: the first boundary facet holding it
    std::vector<uint32_t> edge_table;   // XOR of the 2 facet refs per local edge, 0 when unused
    std::vector<uint32_t> free;         // free tet slots
    uint32_t infinite_local_id = kNone;
    uint32_t last_tet = 0;    // where the next walk starts
    uint64_t rng = 0;         // state of the walk's coin
    uint64_t walk_steps = 0;  // this triangulation's (seq_: all of them; rebuild_keeps_order)
    // Zones only (an inserter per zone). The cavity vertices' local
    // numbers (the sequential insertion keeps them in the vertex records,
    // which zones share), the zone's bits in the flag bytes, the points put
    // aside, its fresh slots [next_slot, end_slot), and its points.
    std::vector<uint32_t> local_id;
    uint8_t zone = 0;
    std::vector<uint32_t> deferred;
    uint32_t next_slot = 0, end_slot = 0;
    bool full = false;          // no slot left: the zone's other points wait too
    size_t begin = 0, end = 0;  // positions of its points
    size_t fetched = 0;         // its points copied before this position
    int64_t finite_change = 0;
  };
  uint32_t locate(uint32_t u, uint32_t start);
  uint32_t walk_step(uint32_t t, const double* p, uint32_t came_from, uint64_t& rng) const;
  bool insert_vertex(uint32_t u);
  // The steps of insert_vertex (delaunay.cpp says what each does), alone
  // (kParallel false) or in a zone, beside other zones.
  struct Cavity {
    size_t tets, ghosts;  // in cavity, and how many of them are ghosts
    size_t facets;        // boundary facets, in boundary
    size_t vertices;      // boundary vertices, in local_verts
    bool blocked;         // in a zone: a tet of another zone was met
  };
  bool merge_duplicate(uint32_t u, uint32_t t0);
  template <bool kParallel>
  uint32_t& local_id(Inserter& w, uint32_t u) {
    if (u == kInfinite) return w.infinite_local_id;
    return kParallel ? w.local_id[u] : verts_[u].local_id;
  }
  template <bool kParallel>
  Cavity find_cavity(Inserter& w, uint32_t u, uint32_t t0);
  template <bool kParallel>
  uint32_t* slots_for_new_tets(Inserter& w, const Cavity& cavity);
  template <bool kParallel>
  void release_cavity_vertices(Inserter& w, size_t m, const uint32_t* made);
  template <bool kParallel>
  size_t make_new_tets(Inserter& w, uint32_t u, const uint32_t* made, const Cavity& cavity);
  bool in_conflict(uint32_t t, uint32_t u) const;
  bool finite_conflict(const uint32_t* tv, uint32_t u, const double* p) const;
  bool ghost_conflict(uint32_t t, uint32_t u) const;
  int insphere_perturbed(uint32_t a, uint32_t b, uint32_t c, uint32_t d, uint32_t e) const;
  uint32_t new_tet();
  // Zones (parallel_insert.cpp). Positions [lo, hi) of one round, after
  // the round [prev_lo, lo): the walks start near the previous round's
  // points at the same place on the curve.
  void insert_round_in_zones(size_t lo, size_t hi, size_t prev_lo, unsigned threads);
  void assign_zones(unsigned zones);
  void insert_zone(Inserter& w, size_t lo, size_t prev_lo, size_t hi);
  int insert_in_zone(Inserter& w, uint32_t u, uint32_t start);
  uint32_t locate_in_zone(Inserter& w, uint32_t u, uint32_t start);
  void abandon(Inserter& w, const Cavity& cavity);

  // The neighbour slot of facet reference r (tet * 4 + facet), and the
  // vertex opposite that facet.
  uint32_t& neighbor_slot(uint32_t r) { return tets_[8 * size_t(r >> 2) + 4 + (r & 3)]; }
  uint32_t opposite_vertex(uint32_t r) const { return tets_[8 * size_t(r >> 2) + (r & 3)]; }
  void set_neighbors(uint32_t ref_a, uint32_t ref_b) {
    neighbor_slot(ref_a) = ref_b;
    neighbor_slot(ref_b) = ref_a;
  }

  // A vertex's point and the per-vertex fields the insertion touches, in
  // one 32-byte record: one cache line access instead of three.
  struct Vertex {
    double p[3];
    uint32_t tet;       // an incident tet, kNone for duplicates and points not yet inserted
    uint32_t local_id;  // kNone, or its number among the current cavity's vertices
  };
  std::vector<Vertex> verts_;   // internal order
  std::vector<uint32_t> ids_;   // internal -> input index
  std::vector<uint32_t> slot_;  // input index -> internal
  // A vector that leaves new elements uninitialised, for the tet records: a
  // round in zones sizes the array for the whole round at once, and zeroing
  // it would touch every page twice.
  template <class T>
  struct NoInit : std::allocator<T> {
    template <class U>
    struct rebind {
      using other = NoInit<U>;
    };
    NoInit() = default;
    template <class U>
    NoInit(const NoInit<U>&) {}
    template <class U>
    void construct(U* p) {
      ::new (static_cast<void*>(p)) U;
    }
    template <class U, class... Args>
    void construct(U* p, Args&&... args) {
      ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
  };
  // 8 per tet: 4 vertex indices, then 4 neighbour references; one 32-byte
  // record, so a tet's vertices and neighbours share a cache line.
  std::vector<uint32_t, NoInit<uint32_t>> tets_;
  // 1 flag byte per tet: kGhostFlag for ghosts, and during an insertion
  // kInCavity / kOutside for the tets the cavity search has tested; in a
  // round in zones, the tet's zone + 1 in the high 4 bits (left over after
  // it, and ignored).
  static constexpr uint8_t kInCavity = 1, kOutside = 2, kGhostFlag = 4;
  static constexpr uint8_t kZoneBits = 0xF0;
  static constexpr int kZoneShift = 4;
  std::vector<uint8_t> mark_;
  std::vector<uint32_t> dup_;  // kept twin per input index (input index)
  size_t num_finite_ = 0;
  size_t num_duplicates_ = 0;
  Options options_;

  Inserter seq_;                 // the sequential insertion's
  std::vector<Inserter> zones_;  // a round's, one per zone
  // Per input index: its Hilbert key at the last sort (zones are runs of
  // keys), and during a round in zones, whether a thread failed.
  std::vector<uint32_t> keys_;
  std::atomic<bool>* abort_ = nullptr;
  // Largest cavity vertex count paired with the edge table (2048 << 11
  // entries, 16 MB); larger cavities are paired by sorting.
  static constexpr size_t kTableMaxVertices = 2048;
  void pair_by_sorting(const uint32_t* made, const Facet* bnd, size_t nb);
  std::vector<uint32_t> order_;
  std::vector<size_t> round_ends_;  // of the insertion order's BRIO rounds
  mutable std::vector<uint32_t> ring_;
  size_t num_tets_hint_ = 0;  // largest slot count seen, to size the reserve
  // Reuse of the insertion order by rebuild(): the vertex count when ids_
  // was last sorted (0: not reusable) and the walk steps of that
  // triangulation; those of the last one are seq_.walk_steps, all walks
  // counted: the zones' and those of the points they put aside too.
  size_t sorted_n_ = 0;
  double sorted_walk_steps_ = 0;
  bool fresh_order_ = false;  // sorted by sort_for_rebuild, not yet built
  // The points being triangulated and how many of them (in insertion
  // order) have been copied; set only during build() and rebuild().
  const double* source_ = nullptr;
  const std::function<void(size_t)>* wait_for_ = nullptr;
  size_t fetched_ = 0;
  std::function<void()> interrupt_;
};

template <class F>
void Delaunay::for_each_tet_around_vertex(uint32_t v, F&& f) const {
  tets_around_vertex(v, ring_);
  for (uint32_t t : ring_) f(t);
}

}  // namespace vtm_delaunay
