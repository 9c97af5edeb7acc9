// Rounds in zones: the large BRIO rounds of the Delaunay kernel, inserted by
// several threads at once with a result that does not depend on how many
// (delaunay.h, step 6).
//
// Zones. A round's points are sorted along a Hilbert curve; zone z is the
// z-th run of that order, and every point of the triangulation (inserted in
// earlier rounds too) belongs to the zone whose run of curve keys holds its
// own key. At the start of the round each tet is given the zone of its
// first vertex, in the high bits of its flag byte, and each free slot the
// zone that will reuse it; each zone also gets its own run of fresh slots.
//
// The rule. An insertion of zone z may read and change only tets of zone z:
// its walk stops at another zone's tet, and its cavity search stops when a
// cavity tet has a neighbour of another zone (it would have to change it,
// or the cavity would have to grow into it). Such a point is put aside.
// So every tet with a neighbour in another zone stays as it was for the
// whole round, and what zone z does depends only on zone z's tets: the
// zones can run at once, on any number of threads, in any order, and the
// result is the same. The points put aside are inserted at the end, one by
// one, zone after zone.
//
// Shared data. Flag bytes are read and written atomically (another zone
// may read the zone bits of a border tet while its owner marks it); the
// border tets' records are only read. A vertex's incident-tet hint is kept
// up to date by the zone that owns the tet it names, the only zone that can
// destroy that tet.
#include <algorithm>
#include <atomic>

#include "atomic_view.h"
#include "delaunay.h"
#include "split_run.h"

namespace vtm_delaunay {

namespace {

constexpr size_t kMaxWalk = 1u << 14;  // a longer walk gives up (the point waits)

// Zones of a round of the given size: each border costs points put aside,
// so few, enough for 2 to 4 cores. A function of the size only, never of the
// thread count.
unsigned zone_count(size_t round_size) { return round_size >= (size_t(1) << 19) ? 4 : 2; }

enum Outcome { kInserted, kWalkLeftZone, kPutAside };

}  // namespace

// Gives every tet slot below the round's fresh ones its zone, and shares
// the free slots out among the zones.
void Delaunay::assign_zones(unsigned zones) {
  // Zone z's run of keys starts at the key of its first point.
  uint32_t first_key[8];
  for (unsigned z = 1; z < zones; ++z) first_key[z] = keys_[ids_[zones_[z].begin]];
  auto zone_of = [&](uint32_t u) {
    const uint32_t key = keys_[ids_[u]];
    unsigned z = 0;
    while (z + 1 < zones && key >= first_key[z + 1]) ++z;
    return z;
  };
  const size_t slots = zones_[0].next_slot;  // the old slots end where the fresh ones begin
  for (size_t t = 0; t < slots; ++t) {
    const uint32_t* tv = &tets_[8 * t];
    if (tv[0] == kFreeMark) continue;
    const uint32_t u = tv[0] != kInfinite ? tv[0] : tv[1];
    mark_[t] = uint8_t((mark_[t] & kGhostFlag) | zones_[zone_of(u)].zone);
  }
  const size_t free_count = seq_.free.size();
  for (unsigned z = 0; z < zones; ++z) {
    Inserter& w = zones_[z];
    w.free.assign(seq_.free.begin() + ptrdiff_t(free_count * z / zones),
                  seq_.free.begin() + ptrdiff_t(free_count * (z + 1) / zones));
    for (uint32_t t : w.free) mark_[t] = w.zone;
  }
  seq_.free.clear();
}

// Clears the marks an insertion abandoned midway left on its cavity tets
// and the outside tets it tested, and the local numbers it gave.
void Delaunay::abandon(Inserter& w, const Cavity& cavity) {
  for (size_t j = 0; j < cavity.vertices; ++j) local_id<true>(w, w.local_verts[j]) = kNone;
  auto clear = [&](uint32_t t) {
    uint8_t& flag = mark_[t];
    detail::store_relaxed(flag, uint8_t(detail::load_relaxed(flag) & (kGhostFlag | kZoneBits)));
  };
  for (size_t i = 0; i < cavity.tets; ++i) clear(w.cavity[i]);
  for (size_t i = 0; i < cavity.facets; ++i) clear(w.boundary[i].out >> 2);
}

// The walk of locate() inside w's zone, from tet start (kNone, or another
// zone's tet: no walk). Returns the tet found, or kNone when the walk would
// leave the zone.
uint32_t Delaunay::locate_in_zone(Inserter& w, uint32_t u, uint32_t start) {
  auto zone_of = [&](uint32_t t) { return uint8_t(detail::load_relaxed(mark_[t]) & kZoneBits); };
  if (start == kNone || start >= num_tet_slots() || zone_of(start) != w.zone || is_free(start))
    return kNone;
  const double* p = at(u);
  uint32_t t = start;
  if (mark_[t] & kGhostFlag) {  // start from the finite tet behind the hull facet
    int s = 0;
    while (tets_[8 * size_t(t) + s] != kInfinite) ++s;
    t = tets_[8 * size_t(t) + 4 + s] >> 2;
    if (zone_of(t) != w.zone) return kNone;
  }
  uint32_t came_from = kNone;
  for (size_t steps = 0; steps < kMaxWalk; ++steps) {
    const uint32_t next = walk_step(t, p, came_from, w.rng);
    ++w.walk_steps;
    if (next == kNone) return t;
    if (zone_of(next) != w.zone) return kNone;
    if (detail::load_relaxed(mark_[next]) & kGhostFlag) return next;
    came_from = t;
    t = next;
  }
  return kNone;
}

// Inserts vertex u in w's zone, the walk starting at tet start. A point
// that would touch another zone's tet is left as it was, and so is a
// duplicate (merging twins rewrites the twin's tets: left to the end) and
// a point for which the zone has no slot left.
int Delaunay::insert_in_zone(Inserter& w, uint32_t u, uint32_t start) {
  const uint32_t t0 = locate_in_zone(w, u, start);
  if (t0 == kNone) return kWalkLeftZone;
  if (!(mark_[t0] & kGhostFlag)) {
    const uint32_t* tv = &tets_[8 * size_t(t0)];
    const double* p = at(u);
    for (int s = 0; s < 4; ++s) {
      const double* q = at(tv[s]);
      if (q[0] == p[0] && q[1] == p[1] && q[2] == p[2]) return kPutAside;
    }
  }
  const Cavity cavity = find_cavity<true>(w, u, t0);
  const uint32_t* made = cavity.blocked ? nullptr : slots_for_new_tets<true>(w, cavity);
  if (!made) {
    abandon(w, cavity);
    return kPutAside;
  }
  release_cavity_vertices<true>(w, cavity.vertices, made);
  const size_t finite_made = make_new_tets<true>(w, u, made, cavity);
  w.finite_change += int64_t(finite_made) - int64_t(cavity.tets - cavity.ghosts);
  return kInserted;
}

// Zone w's points, read as they come when streamed; the round is [lo, hi),
// after the round that begins at prev_lo. Each walk starts from the last
// tet the zone made; when it would leave the zone, it starts again from the
// tet of the previous round's point at the same place on the curve.
void Delaunay::insert_zone(Inserter& w, size_t lo, size_t prev_lo, size_t hi) {
  auto near_tet = [&](size_t u) {
    const size_t near = prev_lo + (lo - prev_lo) * (u - lo) / (hi - lo);
    return detail::load_relaxed(verts_[near].tet);
  };
  const bool polls = &w == &zones_[0];
  size_t u = w.begin;
  for (; u < w.end && !w.full; ++u) {
    if (abort_->load(std::memory_order_relaxed)) return;
    if (u >= w.fetched) fetch_run(&w.fetched, u + 1, w.end);
    if (polls && ((u - w.begin) & 4095) == 0 && interrupt_) interrupt_();
    int outcome =
        w.last_tet == kNone ? int(kWalkLeftZone) : insert_in_zone(w, uint32_t(u), w.last_tet);
    if (outcome == kWalkLeftZone) outcome = insert_in_zone(w, uint32_t(u), near_tet(u));
    if (outcome != kInserted) w.deferred.push_back(uint32_t(u));
  }
  for (; u < w.end; ++u) w.deferred.push_back(uint32_t(u));  // a zone out of slots
}

// Inserts positions [lo, hi), a large round after the round that begins at
// prev_lo, in zones, on at most the given number of threads.
void Delaunay::insert_round_in_zones(size_t lo, size_t hi, size_t prev_lo, unsigned threads) {
  const size_t n = num_vertices();
  const unsigned zones = zone_count(hi - lo);
  zones_.resize(zones);
  // Each zone's fresh slots: a point adds about 6.7 tets; a zone that runs
  // out puts its other points aside.
  size_t slot = num_tet_slots();
  for (unsigned z = 0; z < zones; ++z) {
    Inserter& w = zones_[z];
    w.begin = lo + (hi - lo) * z / zones;
    w.end = lo + (hi - lo) * (z + 1) / zones;
    w.zone = uint8_t((z + 1) << kZoneShift);
    w.next_slot = uint32_t(slot);
    slot = std::min(size_t(kFreeMark) - 1, slot + 7 * (w.end - w.begin) + 4096);
    w.end_slot = uint32_t(slot);
    if (w.local_id.size() != n) w.local_id.assign(n, kNone);
    w.deferred.clear();
    w.full = false;
    w.finite_change = 0;
    w.rng = (options_.seed + 0x9E3779B97F4A7C15ull * (z + 1)) ^ (0xD1B54A32D192ED03ull * lo);
    if (w.rng == 0) w.rng = 1;
    w.last_tet = kNone;
    w.walk_steps = 0;
    w.fetched = std::max(w.begin, std::min(fetched_, w.end));
  }
  if (tets_.capacity() < 8 * slot) tets_.reserve(8 * slot);
  tets_.resize(8 * slot);
  mark_.resize(slot, 0);
  assign_zones(zones);

  threads = std::max(1u, std::min(threads, zones));
  std::atomic<bool> abort{false};
  abort_ = &abort;
  try {
    detail::run_split(threads, [&](unsigned k) {
      try {
        for (unsigned z = k; z < zones; z += threads) insert_zone(zones_[z], lo, prev_lo, hi);
      } catch (...) {
        abort.store(true, std::memory_order_relaxed);  // the other zones stop too
        throw;
      }
    });
  } catch (...) {
    abort_ = nullptr;
    throw;
  }
  abort_ = nullptr;

  // Back to one thread: the fresh slots the zones did not use are free
  // (after the last zone's, the array ends), then the points put aside.
  for (unsigned z = 0; z < zones; ++z) {
    Inserter& w = zones_[z];
    seq_.free.insert(seq_.free.end(), w.free.begin(), w.free.end());
    if (z + 1 < zones) {
      for (uint32_t t = w.next_slot; t < w.end_slot; ++t) {
        tets_[8 * size_t(t)] = kFreeMark;
        seq_.free.push_back(t);
      }
    }
    num_finite_ = size_t(int64_t(num_finite_) + w.finite_change);
    // Every walk counts for rebuild_keeps_order: a zone's walks depend only
    // on its own tets, so the sum is the same on any number of threads.
    seq_.walk_steps += w.walk_steps;
    if (w.fetched < w.end) fetch_run(&w.fetched, w.end, w.end);
  }
  for (uint32_t t : seq_.free) mark_[t] = 0;
  tets_.resize(8 * size_t(zones_.back().next_slot));
  mark_.resize(zones_.back().next_slot);
  fetched_ = std::max(fetched_, hi);
  for (unsigned z = zones; z-- > 0;)
    if (zones_[z].last_tet != kNone) {
      seq_.last_tet = zones_[z].last_tet;
      break;
    }
  for (unsigned z = 0; z < zones; ++z)
    for (uint32_t u : zones_[z].deferred) insert_vertex(u);
}

}  // namespace vtm_delaunay
