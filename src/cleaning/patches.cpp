// Patches for holes in the working mesh, and the exact crossing tests they are checked with: shared
// by seam repair (cracks clipping left) and untangling (regions remade around a crossing).
#include "cleaning/patches.h"

#include "core/geometry.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/intersections.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <optional>

namespace meshzipper::zip {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;

Kernel::Point_3 point_of(const ZipMesh& mesh, Index v) {
    const Vec3 p = mesh.positions[v];
    return {p.x, p.y, p.z};
}

/// CGAL::do_intersect of triangle (a, b, c) (not degenerate) and segment (p, q), told by orientations
/// alone where none of them is zero: then the segment crosses the plane strictly inside it and the
/// line through it passes strictly inside or outside each edge, and the answer is that of any exact
/// test. nullopt in a degenerate position, for do_intersect to decide. (do_intersect filters its
/// whole construction with interval arithmetic; these are the statically filtered predicates, several
/// times cheaper, and most crossing tests are between neighbours whose other corners straddle the
/// plane through noise.)
std::optional<bool> segment_meets_triangle(const Kernel::Point_3& a, const Kernel::Point_3& b,
                                           const Kernel::Point_3& c, const Kernel::Point_3& p,
                                           const Kernel::Point_3& q) {
    const CGAL::Orientation op = CGAL::orientation(a, b, c, p), oq = CGAL::orientation(a, b, c, q);
    if (op == CGAL::COPLANAR || oq == CGAL::COPLANAR) return std::nullopt;
    if (op == oq) return false;
    const CGAL::Orientation s1 = CGAL::orientation(p, q, a, b), s2 = CGAL::orientation(p, q, b, c),
                            s3 = CGAL::orientation(p, q, c, a);
    if (s1 == CGAL::COPLANAR || s2 == CGAL::COPLANAR || s3 == CGAL::COPLANAR) return std::nullopt;
    return s1 == s2 && s2 == s3;
}

/// do_intersect(triangle, segment), through segment_meets_triangle where that decides.
bool meets(const Kernel::Triangle_3& t, const Kernel::Point_3& p, const Kernel::Point_3& q) {
    if (const std::optional<bool> r = segment_meets_triangle(t[0], t[1], t[2], p, q)) return *r;
    return CGAL::do_intersect(t, Kernel::Segment_3(p, q));
}

/// do_intersect of two triangles (not degenerate, not sharing a corner): two triangles that are not
/// coplanar meet exactly when an edge of one meets the other (an end of the segment they share lies
/// on an edge of one of them), which segment_meets_triangle tells where no orientation is zero.
bool triangles_meet(const Kernel::Triangle_3& f, const Kernel::Triangle_3& g) {
    bool undecided = false;
    for (const auto& [t, u] : {std::pair{&f, &g}, std::pair{&g, &f}})
        for (int j = 0; j < 3; ++j) {
            const std::optional<bool> r =
                segment_meets_triangle((*u)[0], (*u)[1], (*u)[2], (*t)[j], (*t)[(j + 1) % 3]);
            if (!r)
                undecided = true;
            else if (*r)
                return true;
        }
    return undecided && CGAL::do_intersect(f, g);
}

}  // namespace

/// The border vertex after v along the border, coming from `prev` (the face on the left traverses
/// v -> next), or kInvalidIndex when v has no outgoing border edge. Where v is a pinch (two or more
/// fans, so several outgoing border edges), the hole that arrives along prev -> v leaves by the
/// first outgoing edge met turning counter-clockwise from v -> prev (about the vertex normal): the
/// faces of the arriving fan lie clockwise of it.
Index next_on_border(const ZipMesh& mesh, Index v, Index prev) {
    // Border walks call this for every vertex of loops that can be long: the fan is read once, and
    // an edge v -> w is a border edge when one face of that fan has w (edge_face_count, on the fan
    // already in hand). Buffers are reused, not allocated per call.
    thread_local std::vector<Index> fan, out;
    fan.clear();
    out.clear();
    mesh.for_each_face_of_vertex(v, [&](Index f) { fan.push_back(f); });
    for (Index f : fan) {
        const Triangle& t = mesh.triangles[f];
        for (int j = 0; j < 3; ++j) {
            if (t[j] != v) continue;
            const Index w = t[(j + 1) % 3];
            std::size_t with_w = 0;
            for (Index g : fan) {
                const Triangle& u = mesh.triangles[g];
                with_w += (u[0] == w || u[1] == w || u[2] == w) ? 1 : 0;
            }
            if (with_w == 1) out.push_back(w);
        }
    }
    if (out.size() <= 1 || prev == kInvalidIndex) return out.size() == 1 ? out.front() : kInvalidIndex;
    // A pinch: the vertex normal, summed in the fan's order as always (only pinches need it).
    Vec3 normal{};
    for (Index f : fan) {
        const Triangle& t = mesh.triangles[f];
        normal +=
            cross(mesh.positions[t[1]] - mesh.positions[t[0]], mesh.positions[t[2]] - mesh.positions[t[0]]);
    }
    const Vec3 n = normalized(normal), back = mesh.positions[prev] - mesh.positions[v];
    Index best = kInvalidIndex;
    double best_angle = 10;
    for (Index w : out) {
        const Vec3 d = mesh.positions[w] - mesh.positions[v];
        double a = std::atan2(dot(n, cross(back, d)), dot(back, d));
        if (a <= 0) a += 2 * 3.14159265358979323846;
        if (a < best_angle) {
            best_angle = a;
            best = w;
        }
    }
    return best;
}

/// True when an alive face has the vertices of t (in any order).
static bool face_exists(const ZipMesh& mesh, const Triangle& t) {
    bool found = false;
    mesh.for_each_face_of_vertex(t[0], [&](Index f) {
        const Triangle& u = mesh.triangles[f];
        const auto has = [&](Index x) { return u[0] == x || u[1] == x || u[2] == x; };
        found |= has(t[1]) && has(t[2]);
    });
    return found;
}

/// A triangle whose area is zero up to rounding (against its longest edge squared, as check_mesh
/// judges it, with a margin): repair must not make one.
bool is_sliver(const ZipMesh& mesh, const Triangle& t) {
    const Vec3 a = mesh.positions[t[0]], b = mesh.positions[t[1]], c = mesh.positions[t[2]];
    const double longest = std::max({squared_norm(b - a), squared_norm(c - b), squared_norm(a - c)});
    return !(norm(cross(b - a, c - a)) > 1e-9 * longest);
}

/// Whether two triangles of the mesh cross, judged with exact predicates. Triangles that share an edge
/// cross only when they fold onto each other (coplanar, on the same side of the edge); triangles that
/// share a corner cross when an edge of one opposite that corner passes through the other.
bool triangles_cross(const ZipMesh& mesh, const Triangle& f, const Triangle& g) {
    if (certainly_apart(mesh, f, g)) return false;
    // Corners are compared by position: repair gives the fans of a non-manifold vertex copies of it,
    // and faces meeting at such copies touch there without crossing.
    const auto same = [&](Index a, Index b) { return a == b || mesh.positions[a] == mesh.positions[b]; };
    std::array<bool, 3> f_shared{}, g_shared{};
    std::size_t n = 0;
    for (int i = 0; i < 3; ++i)
        for (int k = 0; k < 3; ++k)
            if (!g_shared[k] && same(f[i], g[k])) {
                f_shared[i] = g_shared[k] = true;
                ++n;
                break;
            }
    const auto P = [&](Index v) { return point_of(mesh, v); };
    // A zero-area face crosses nothing (and CGAL's triangle tests need a plane); the exact degeneracy
    // test is only needed when the rounded cross product says zero.
    const auto flat = [&](const Triangle& t) {
        const Vec3 a = mesh.positions[t[0]], b = mesh.positions[t[1]], c = mesh.positions[t[2]];
        return !(squared_norm(cross(b - a, c - a)) > 0) && CGAL::collinear(P(t[0]), P(t[1]), P(t[2]));
    };
    if (flat(f) || flat(g)) return false;
    if (n == 3) return true;
    const Kernel::Triangle_3 tf(P(f[0]), P(f[1]), P(f[2])), tg(P(g[0]), P(g[1]), P(g[2]));
    // The corners of each triangle that the other does not have.
    std::array<Index, 3> of{}, og{};
    std::size_t nf = 0, ng = 0;
    for (int i = 0; i < 3; ++i) {
        if (!f_shared[i]) of[nf++] = f[i];
        if (!g_shared[i]) og[ng++] = g[i];
    }
    if (n == 2) {
        Index a = kInvalidIndex, b = kInvalidIndex;
        for (int i = 0; i < 3; ++i)
            if (f_shared[i]) (a == kInvalidIndex ? a : b) = f[i];
        return CGAL::coplanar(P(a), P(b), P(of[0]), P(og[0])) &&
               CGAL::coplanar_orientation(P(a), P(b), P(of[0]), P(og[0])) == CGAL::POSITIVE;
    }
    // Corners strictly on one side of the other triangle's plane cannot meet it. The statically
    // filtered orientation says so for most pairs of neighbours at a small part of the cost of
    // do_intersect, which filters its whole construction with interval arithmetic.
    const auto one_side = [&](const Triangle& t, std::initializer_list<Index> corners) {
        CGAL::Orientation first = CGAL::COPLANAR;
        for (Index c : corners) {
            const CGAL::Orientation o = CGAL::orientation(P(t[0]), P(t[1]), P(t[2]), P(c));
            if (o == CGAL::COPLANAR || (first != CGAL::COPLANAR && o != first)) return false;
            first = o;
        }
        return true;
    };
    // Sharing a corner s: when the rest of one triangle lies strictly on one side of the other's plane,
    // they meet at s only (the other's edge opposite s lies in that plane and misses s), so neither
    // edge opposite s meets the other triangle.
    if (n == 1)
        return !one_side(f, {og[0], og[1]}) && !one_side(g, {of[0], of[1]}) &&
               (meets(tf, P(og[0]), P(og[1])) || meets(tg, P(of[0]), P(of[1])));
    if (one_side(f, {g[0], g[1], g[2]}) || one_side(g, {f[0], f[1], f[2]})) return false;
    return triangles_meet(tf, tg);
}

/// The alive faces within `rings` vertex rings of the loop: where the two sheets of a seam that a
/// patch could run into are (they are joined to the loop within a few faces).
std::vector<Index> faces_around(const ZipMesh& mesh, const std::vector<Index>& loop, int rings) {
    // A few hundred faces at most, asked for every patch repair tries and every weld: the vertices
    // reached and the faces listed so far are marked in per-vertex and per-face arrays (cleared again
    // before returning), not searched for or sorted out as duplicates. The set does not depend on the
    // order of the visit, and it is returned sorted.
    thread_local std::vector<std::uint8_t> reached, listed;
    if (reached.size() < mesh.vertex_count()) reached.resize(mesh.vertex_count(), 0);
    if (listed.size() < mesh.face_count()) listed.resize(mesh.face_count(), 0);
    thread_local std::vector<Index> vertices, frontier, next;
    vertices.clear();
    for (Index v : loop)
        if (!reached[v]) {
            reached[v] = 1;
            vertices.push_back(v);
        }
    frontier = vertices;
    std::vector<Index> faces;
    for (int r = 0; r < rings; ++r) {
        next.clear();
        for (Index v : frontier)
            mesh.for_each_face_of_vertex(v, [&](Index f) {
                if (listed[f]) return;
                listed[f] = 1;
                faces.push_back(f);
                for (Index x : mesh.triangles[f])
                    if (!reached[x]) {
                        reached[x] = 1;
                        next.push_back(x);
                    }
            });
        vertices.insert(vertices.end(), next.begin(), next.end());
        std::swap(frontier, next);
    }
    for (Index v : vertices) reached[v] = 0;
    for (Index f : faces) listed[f] = 0;
    std::sort(faces.begin(), faces.end());
    return faces;
}

/// A patch must not pass through the surface around the hole: where the two sheets of the seam cross,
/// a triangulation of the crack can cut through one of them, which trades a hole for a
/// self-intersection. crosses_any on the faces around the loop (found on first use), with their boxes
/// made once for all the patches tried (fan_from_corner tries one per corner).
static bool patch_crosses_mesh(const ZipMesh& mesh, const std::vector<Index>& loop,
                               const std::vector<Triangle>& tris, FacesAroundHole& around) {
    if (!around.found) {
        around.faces = faces_around(mesh, loop, 3);
        around.boxes.clear();
        for (Index f : around.faces) around.boxes.push_back(face_box(mesh, mesh.triangles[f]));
        around.found = true;
    }
    for (const Triangle& t : tris) {
        const FaceBox box = face_box(mesh, t);
        for (std::size_t i = 0; i < around.faces.size(); ++i)
            if (box.overlaps(around.boxes[i]) && triangles_cross(mesh, t, mesh.triangles[around.faces[i]]))
                return true;
    }
    return false;
}

/// Whether `tris` may close the hole bounded by `loop`: no triangle degenerate or already present,
/// and no edge between two loop vertices that the mesh already has elsewhere (it would get a third face).
/// `around`: the faces around the loop, found on first use (fan_from_corner asks for every corner).
static bool patch_fits(const ZipMesh& mesh, const std::vector<Index>& loop, const std::vector<Triangle>& tris,
                       bool allow_flat, FacesAroundHole& around) {
    const auto n = loop.size();
    const auto on_loop = [&](Index a, Index b) {
        for (std::size_t i = 0; i < n; ++i)
            if ((loop[i] == a && loop[(i + 1) % n] == b) || (loop[i] == b && loop[(i + 1) % n] == a))
                return true;
        return false;
    };
    for (const Triangle& t : tris) {
        if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) return false;
        // A zero-area triangle closes a crack whose sides are collinear (planar inputs give those):
        // better than the crack, and check_mesh counts it.
        const Vec3 a = mesh.positions[t[0]], b = mesh.positions[t[1]], c = mesh.positions[t[2]];
        if (!(squared_norm(cross(b - a, c - a)) > 0) || (!allow_flat && is_sliver(mesh, t))) return false;
        for (int j = 0; j < 3; ++j)
            if (!on_loop(t[j], t[(j + 1) % 3]) && mesh.edge_face_count(t[j], t[(j + 1) % 3]) > 0)
                return false;
        if (face_exists(mesh, t)) return false;
    }
    return !patch_crosses_mesh(mesh, loop, tris, around);
}

static void add_patch(ZipMesh& mesh, const std::vector<Index>& loop, const std::vector<Triangle>& tris,
                      SeamRepairReport& report) {
    const std::vector<Index> around = mesh.edge_faces(loop[0], loop[1]);
    const Index scan = around.empty() ? mesh.vertex_scan[loop[0]] : mesh.face_scan[around.front()];
    for (const Triangle& t : tris) mesh.add_face(t, scan, true);
    ++report.holes_filled;
    report.hole_triangles += tris.size();
}

/// Fills one hole with CGAL's minimum-weight triangulation of the polyline; false when that would
/// make an edge that already exists or a degenerate triangle.
bool fill_hole(ZipMesh& mesh, const std::vector<Index>& loop, SeamRepairReport& report, bool allow_flat,
               FacesAroundHole* around) {
    std::vector<Kernel::Point_3> points;
    for (Index v : loop) points.emplace_back(mesh.positions[v].x, mesh.positions[v].y, mesh.positions[v].z);
    std::vector<CGAL::Triple<int, int, int>> patch;
    if (loop.size() == 3) {
        // Half the holes are triangles: the one triangulation, which CGAL gives as (0, 1, 2) unless
        // the corners are collinear (exactly; then none), told without building the 3-D Delaunay
        // triangulation of the corners that CGAL searches first.
        if (!CGAL::collinear(points[0], points[1], points[2])) patch.emplace_back(0, 1, 2);
    } else {
        CGAL::Polygon_mesh_processing::triangulate_hole_polyline(points, std::back_inserter(patch));
    }
    if (patch.size() != loop.size() - 2) return false;
    std::vector<Triangle> tris;
    for (const auto& t : patch) tris.push_back({loop[t.first], loop[t.second], loop[t.third]});
    // The faces around traverse loop[i] -> loop[i+1]; the patch must traverse it the other way.
    for (const Triangle& t : tris)
        for (int j = 0; j < 3; ++j)
            if (t[j] == loop[0] && t[(j + 1) % 3] == loop[1])
                for (Triangle& u : tris) std::swap(u[1], u[2]);
    FacesAroundHole own;
    if (!patch_fits(mesh, loop, tris, allow_flat, around ? *around : own)) return false;
    add_patch(mesh, loop, tris, report);
    return true;
}

/// The first fallback: a fan from one of the loop's own vertices. Where the minimum-weight
/// triangulation picks a diagonal the mesh already has (the crack between the two sheets of a seam
/// is often spanned by an edge outside it), a fan from another corner uses other diagonals. The apex
/// whose fan has the largest smallest angle wins.
bool fan_from_corner(ZipMesh& mesh, const std::vector<Index>& loop, SeamRepairReport& report, bool allow_flat,
                     FacesAroundHole* around_given) {
    const std::size_t n = loop.size();
    std::vector<Triangle> best;
    double best_angle = -1;
    FacesAroundHole own;  // the mesh does not change until the best fan is added
    FacesAroundHole& around = around_given ? *around_given : own;
    for (std::size_t apex = 0; apex < n; ++apex) {
        std::vector<Triangle> tris;
        // The faces around traverse loop[i] -> loop[i+1]; the fan traverses it the other way.
        for (std::size_t k = 1; k + 1 < n; ++k)
            tris.push_back({loop[apex], loop[(apex + k + 1) % n], loop[(apex + k) % n]});
        if (!patch_fits(mesh, loop, tris, allow_flat, around)) continue;
        double smallest = 180;
        for (const Triangle& t : tris)
            smallest = std::min(
                smallest, min_angle_deg(mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]]));
        if (smallest > best_angle) {
            best_angle = smallest;
            best = std::move(tris);
        }
    }
    if (best.empty()) return false;
    add_patch(mesh, loop, best, report);
    return true;
}

/// The fallback when the minimum-weight triangulation would reuse an edge that already joins two of
/// the hole's vertices outside it: a fan around a new vertex at the loop's centroid, which makes no
/// edge between two loop vertices. Its properties are the loop's average.
bool fan_hole(ZipMesh& mesh, const std::vector<Index>& loop, SeamRepairReport& report,
              FacesAroundHole* around_given) {
    Vec3 centroid{};
    std::vector<std::pair<Index, double>> blend;
    for (Index v : loop) {
        centroid += mesh.positions[v];
        blend.emplace_back(v, 1.0 / static_cast<double>(loop.size()));
    }
    centroid = centroid / static_cast<double>(loop.size());
    const std::size_t n = loop.size();
    for (std::size_t i = 0; i < n; ++i) {
        const Vec3 a = mesh.positions[loop[(i + 1) % n]], b = mesh.positions[loop[i]];
        if (!(squared_norm(cross(b - a, centroid - a)) > 0)) return false;
        // A fan only suits a hole it can cover without folding: every triangle must face like the rim.
        const Vec3 n_fan = normalized(cross(b - a, centroid - a));
        const std::vector<Index> rim = mesh.edge_faces(loop[i], loop[(i + 1) % n]);
        if (!rim.empty() && dot(n_fan, mesh.face_normal(rim.front())) <= 0) return false;
    }
    const std::vector<Index> around = mesh.edge_faces(loop[0], loop[1]);
    const Index scan = around.empty() ? mesh.vertex_scan[loop[0]] : mesh.face_scan[around.front()];
    const Index c = mesh.add_vertex(centroid, scan, blend);
    // The faces around traverse loop[i] -> loop[i+1]; the fan traverses it the other way.
    std::vector<Triangle> tris;
    for (std::size_t i = 0; i < n; ++i) tris.push_back({loop[(i + 1) % n], loop[i], c});
    // A refused fan leaves c unused; unused made vertices are not written out. (A new vertex changes
    // no face: the faces around the loop are those the other patches were checked against.)
    FacesAroundHole own;
    if (patch_crosses_mesh(mesh, loop, tris, around_given ? *around_given : own)) return false;
    for (const Triangle& t : tris) mesh.add_face(t, scan, true);
    ++report.holes_filled;
    report.hole_triangles += n;
    return true;
}

}  // namespace meshzipper::zip
