// Validation and repair of an input boundary surface (paper §3.1: the
// domain boundary must be a closed, manifold, intersection-free triangle
// surface; any number of components and voids).
//
// check_surface(s) works on a copy and writes s back only on success, so a
// refused surface is left as it was. In order:
//  1. refuses malformed arrays, vertex indices out of range, non-finite
//     coordinates;
//  2. repairs: welds vertices with exactly equal coordinates (keeping the
//     first), drops vertices no triangle uses (keeping the order of the
//     others);
//  3. refuses (Error::Code::BadInput, naming the first offending element in
//     input triangle order, with input vertex indices): fewer than 4
//     vertices; zero-area triangles (exact: all three coordinate-plane
//     projections collinear); two triangles on the same three vertices; open
//     boundary edges (one triangle) and non-manifold edges (more than two);
//     non-manifold vertices (the triangles around a vertex form more than one
//     fan); shells that cannot be oriented consistently (Möbius-like);
//     self-intersections, decided exactly (two triangles sharing nothing must
//     be disjoint, two sharing a vertex or an edge must meet only there);
//     this last test is skipped with allow_self_intersections;
//  4. repairs orientation: each shell (edge-connected piece) is made
//     consistent by a breadth-first walk over its edges, then faces away
//     from the domain: a shell nested in an even number of other shells
//     (exact ray parity) is an outer boundary and gets outward normals
//     (positive signed volume); one nested in an odd number is a void and
//     gets normals pointing into the void (negative signed volume).
// Afterwards every triangle is counterclockwise seen from outside the
// domain, as vtm.h promises for a validated surface.
#pragma once

#include <string>
#include <vector>

#include "../../vtm.h"

namespace vtm {

struct SurfaceCheckOptions {
  // Skip the self-intersection test, at the user's own risk: the mesher's
  // inside/outside answers are meaningless where the surface crosses itself.
  bool allow_self_intersections = false;
  // Threads of the self-intersection test (0: the hardware's, at most 8);
  // the answer, and the pair a refusal names, do not depend on it.
  int threads = 0;
};

struct SurfaceShell {
  size_t triangles = 0, vertices = 0;
  int depth = 0;        // number of other shells containing this one
  long long euler = 0;  // V - E + F of this shell (2 - 2 genus)
  double volume = 0;    // signed, after orientation (negative for voids)
};

struct SurfaceReport {
  size_t vertices = 0, edges = 0, triangles = 0;
  size_t shells = 0;      // edge-connected pieces of the surface
  size_t components = 0;  // connected pieces of the domain: shells at even depth
  size_t voids = 0;       // shells at odd depth
  long long euler = 0;    // V - E + F
  double volume = 0;      // enclosed volume: outer shells minus voids
  double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};  // bounding box
  std::vector<SurfaceShell> shell;              // per shell, in order of first triangle
  std::vector<std::string> repairs;             // e.g. "welded 12 duplicate vertices"
  // A few lines for a log: counts, box, volume, repairs.
  std::string summary() const;
};

// Ends the message of every refusal of step 3, which Options::repair meshes.
constexpr const char* kRepairHint =
    " (vtm mesh --repair meshes such a surface as the solid its winding number defines)";

// Validates and repairs s in place (see above). Throws Error(BadInput).
SurfaceReport check_surface(Surface& s, const SurfaceCheckOptions& options = {});

// The weld of exact duplicates: for every vertex, the index of its first
// copy (the lowest index with the same three coordinates; itself when it
// has none), and in *welded (if given) how many vertices are later copies.
std::vector<uint32_t> first_copies(const Surface& s, size_t* welded = nullptr);

// Exact tests used by check_surface, exposed for tests. Points are 3 doubles.
namespace surface_check_detail {
// Do the closed triangles (a, b, c) and (d, e, f), which must share no
// vertex, intersect?
bool triangles_intersect(const double* a, const double* b, const double* c, const double* d,
                         const double* e, const double* f);
// Triangles (v, b, c) and (v, e, f) share the vertex v: do they meet
// anywhere else?
bool triangles_overlap_at_vertex(const double* v, const double* b, const double* c, const double* e,
                                 const double* f);
// Triangles (u, v, c) and (u, v, f) share the edge uv: do they meet
// anywhere off it?
bool triangles_overlap_at_edge(const double* u, const double* v, const double* c, const double* f);
// Are a, b, c collinear (exactly)?
bool collinear(const double* a, const double* b, const double* c);
}  // namespace surface_check_detail

}  // namespace vtm
