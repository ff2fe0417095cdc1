#include "cleaning/repair.h"

#include <meshzipper/errors.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/intersections.h>
#include <CGAL/box_intersection_d.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>
#include <unordered_set>

namespace meshzipper::zip {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;

/// The fans of vertex v: its alive faces grouped by the edges at v they share.
std::vector<std::vector<Index>> fans_of(const ZipMesh& mesh, Index v) {
    std::vector<Index> faces;
    mesh.for_each_face_of_vertex(v, [&](Index f) { faces.push_back(f); });
    std::vector<std::size_t> parent(faces.size());
    std::iota(parent.begin(), parent.end(), 0);
    const auto find = [&](std::size_t x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    };
    std::unordered_map<Index, std::size_t> first_with;  // other vertex -> a face holding edge (v, other)
    for (std::size_t i = 0; i < faces.size(); ++i)
        for (Index x : mesh.triangles[faces[i]]) {
            if (x == v) continue;
            const auto [it, fresh] = first_with.emplace(x, i);
            if (!fresh) parent[find(i)] = find(it->second);
        }
    std::unordered_map<std::size_t, std::vector<Index>> groups;
    for (std::size_t i = 0; i < faces.size(); ++i) groups[find(i)].push_back(faces[i]);
    std::vector<std::vector<Index>> fans;
    for (auto& [root, g] : groups) fans.push_back(std::move(g));
    std::sort(fans.begin(), fans.end(), [](const auto& a, const auto& b) {
        return a.size() != b.size() ? a.size() > b.size() : a.front() < b.front();
    });
    return fans;
}

void replace_vertex(ZipMesh& mesh, const std::vector<Index>& faces, Index from, Index to) {
    for (Index f : faces) {
        Triangle t = mesh.triangles[f];
        for (Index& c : t)
            if (c == from) c = to;
        const Index scan = mesh.face_scan[f];
        const bool seam = mesh.face_seam[f] != 0;
        mesh.remove_face(f);
        mesh.add_face(t, scan, seam);
    }
}

/// Fixes the non-manifold vertices: fans of at most `max_removable` seam faces are removed (the hole
/// they leave is filled later), other extra fans get their own copy of the vertex.
void fix_vertices(ZipMesh& mesh, std::size_t max_removable, SeamRepairReport& report) {
    const auto n = static_cast<Index>(mesh.vertex_count());
    for (Index v = 0; v < n; ++v) {
        if (mesh.vertex_faces[v].size() < 2) continue;
        const std::vector<std::vector<Index>> fans = fans_of(mesh, v);
        for (std::size_t k = 1; k < fans.size(); ++k) {
            const bool all_seam = std::all_of(fans[k].begin(), fans[k].end(), [&](Index f) { return mesh.face_seam[f]; });
            if (all_seam && fans[k].size() <= max_removable) {
                for (Index f : fans[k]) mesh.remove_face(f);
                ++report.fans_removed;
            } else {
                const std::pair<Index, double> same[1] = {{v, 1.0}};
                const Index w = mesh.add_vertex(mesh.positions[v], mesh.vertex_scan[v], same);
                mesh.vertex_original[w] = mesh.vertex_original[v];
                replace_vertex(mesh, fans[k], v, w);
                ++report.vertices_split;
            }
        }
    }
}

bool touches_seam(const ZipMesh& mesh, const std::vector<Index>& loop) {
    for (Index v : loop) {
        if (!mesh.vertex_original[v]) return true;
        bool seam = false;
        mesh.for_each_face_of_vertex(v, [&](Index f) { seam |= mesh.face_seam[f] != 0; });
        if (seam) return true;
    }
    return false;
}

/// The border vertex after v along the border, coming from `prev` (the face on the left traverses
/// v -> next), or kInvalidIndex when v has no outgoing border edge. Where v is a pinch (two or more
/// fans, so several outgoing border edges), the hole that arrives along prev -> v leaves by the
/// first outgoing edge met turning counter-clockwise from v -> prev (about the vertex normal): the
/// faces of the arriving fan lie clockwise of it.
Index next_on_border(const ZipMesh& mesh, Index v, Index prev) {
    std::vector<Index> out;
    Vec3 normal{};
    mesh.for_each_face_of_vertex(v, [&](Index f) {
        const Triangle& t = mesh.triangles[f];
        normal += cross(mesh.positions[t[1]] - mesh.positions[t[0]], mesh.positions[t[2]] - mesh.positions[t[0]]);
        for (int j = 0; j < 3; ++j)
            if (t[j] == v && mesh.edge_face_count(v, t[(j + 1) % 3]) == 1) out.push_back(t[(j + 1) % 3]);
    });
    if (out.size() <= 1 || prev == kInvalidIndex) return out.size() == 1 ? out.front() : kInvalidIndex;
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

/// The boundary loops of at most `max_edges` edges, each in the direction the faces traverse their
/// border edges. A pinch vertex (where two fans meet) is on one loop per gap between its fans; the
/// loop through it follows next_on_border.
std::vector<std::vector<Index>> border_loops(const ZipMesh& mesh, std::size_t max_edges) {
    std::vector<std::pair<Index, Index>> starts;
    for (Index f = 0; f < mesh.face_count(); ++f) {
        if (!mesh.alive(f)) continue;
        const Triangle& t = mesh.triangles[f];
        for (int j = 0; j < 3; ++j)
            if (mesh.edge_face_count(t[j], t[(j + 1) % 3]) == 1) starts.emplace_back(t[j], t[(j + 1) % 3]);
    }
    const auto key = [](Index a, Index b) { return (static_cast<std::uint64_t>(a) << 32) | b; };
    std::unordered_set<std::uint64_t> walked;
    std::vector<std::vector<Index>> loops;
    for (const auto& [a, b] : starts) {
        if (!walked.insert(key(a, b)).second) continue;
        std::vector<Index> loop{a};
        std::unordered_set<Index> seen{a};
        bool ok = true;
        for (Index prev = a, v = b; v != a;) {
            if (loop.size() > max_edges || !seen.insert(v).second) {
                ok = false;
                break;
            }
            loop.push_back(v);
            const Index next = next_on_border(mesh, v, prev);
            if (next == kInvalidIndex) {
                ok = false;
                break;
            }
            walked.insert(key(v, next));
            prev = v;
            v = next;
        }
        if (ok && loop.size() >= 3) loops.push_back(std::move(loop));
    }
    return loops;
}

/// True when an alive face has the vertices of t (in any order).
bool face_exists(const ZipMesh& mesh, const Triangle& t) {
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

Kernel::Point_3 point_of(const ZipMesh& mesh, Index v) {
    const Vec3 p = mesh.positions[v];
    return {p.x, p.y, p.z};
}

/// Whether two triangles of the mesh cross, judged with exact predicates. Triangles that share an edge
/// cross only when they fold onto each other (coplanar, on the same side of the edge); triangles that
/// share a corner cross when an edge of one opposite that corner passes through the other.
bool triangles_cross(const ZipMesh& mesh, const Triangle& f, const Triangle& g) {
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
    if (n == 1)
        return CGAL::do_intersect(tf, Kernel::Segment_3(P(og[0]), P(og[1]))) ||
               CGAL::do_intersect(tg, Kernel::Segment_3(P(of[0]), P(of[1])));
    return CGAL::do_intersect(tf, tg);
}

/// The alive faces within `rings` vertex rings of the loop: where the two sheets of a seam that a
/// patch could run into are (they are joined to the loop within a few faces).
std::vector<Index> faces_around(const ZipMesh& mesh, const std::vector<Index>& loop, int rings) {
    std::unordered_set<Index> vertices(loop.begin(), loop.end()), faces;
    std::vector<Index> frontier = loop;
    for (int r = 0; r < rings; ++r) {
        std::vector<Index> next;
        for (Index v : frontier)
            mesh.for_each_face_of_vertex(v, [&](Index f) {
                faces.insert(f);
                for (Index x : mesh.triangles[f])
                    if (vertices.insert(x).second) next.push_back(x);
            });
        frontier = std::move(next);
    }
    std::vector<Index> out(faces.begin(), faces.end());
    std::sort(out.begin(), out.end());
    return out;
}

/// A patch must not pass through the surface around the hole: where the two sheets of the seam cross,
/// a triangulation of the crack can cut through one of them, which trades a hole for a
/// self-intersection.
bool patch_crosses_mesh(const ZipMesh& mesh, const std::vector<Index>& loop, const std::vector<Triangle>& tris) {
    const std::vector<Index> around = faces_around(mesh, loop, 3);
    for (const Triangle& t : tris)
        for (Index f : around)
            if (triangles_cross(mesh, t, mesh.triangles[f])) return true;
    return false;
}

/// Whether `tris` may close the hole bounded by `loop`: no triangle degenerate or already present,
/// and no edge between two loop vertices that the mesh already has elsewhere (it would get a third face).
bool patch_fits(const ZipMesh& mesh, const std::vector<Index>& loop, const std::vector<Triangle>& tris, bool allow_flat) {
    const auto n = loop.size();
    const auto on_loop = [&](Index a, Index b) {
        for (std::size_t i = 0; i < n; ++i)
            if ((loop[i] == a && loop[(i + 1) % n] == b) || (loop[i] == b && loop[(i + 1) % n] == a)) return true;
        return false;
    };
    for (const Triangle& t : tris) {
        if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) return false;
        // A zero-area triangle closes a crack whose sides are collinear (planar inputs give those):
        // better than the crack, and check_mesh counts it.
        const Vec3 a = mesh.positions[t[0]], b = mesh.positions[t[1]], c = mesh.positions[t[2]];
        if (!(squared_norm(cross(b - a, c - a)) > 0) || (!allow_flat && is_sliver(mesh, t))) return false;
        for (int j = 0; j < 3; ++j)
            if (!on_loop(t[j], t[(j + 1) % 3]) && mesh.edge_face_count(t[j], t[(j + 1) % 3]) > 0) return false;
        if (face_exists(mesh, t)) return false;
    }
    return !patch_crosses_mesh(mesh, loop, tris);
}

void add_patch(ZipMesh& mesh, const std::vector<Index>& loop, const std::vector<Triangle>& tris,
               SeamRepairReport& report) {
    const std::vector<Index> around = mesh.edge_faces(loop[0], loop[1]);
    const Index scan = around.empty() ? mesh.vertex_scan[loop[0]] : mesh.face_scan[around.front()];
    for (const Triangle& t : tris) mesh.add_face(t, scan, true);
    ++report.holes_filled;
    report.hole_triangles += tris.size();
}

/// Fills one hole with CGAL's minimum-weight triangulation of the polyline; false when that would
/// make an edge that already exists or a degenerate triangle.
bool fill_hole(ZipMesh& mesh, const std::vector<Index>& loop, SeamRepairReport& report, bool allow_flat = true) {
    std::vector<Kernel::Point_3> points;
    for (Index v : loop) points.emplace_back(mesh.positions[v].x, mesh.positions[v].y, mesh.positions[v].z);
    std::vector<CGAL::Triple<int, int, int>> patch;
    CGAL::Polygon_mesh_processing::triangulate_hole_polyline(points, std::back_inserter(patch));
    if (patch.size() != loop.size() - 2) return false;
    std::vector<Triangle> tris;
    for (const auto& t : patch) tris.push_back({loop[t.first], loop[t.second], loop[t.third]});
    // The faces around traverse loop[i] -> loop[i+1]; the patch must traverse it the other way.
    for (const Triangle& t : tris)
        for (int j = 0; j < 3; ++j)
            if (t[j] == loop[0] && t[(j + 1) % 3] == loop[1])
                for (Triangle& u : tris) std::swap(u[1], u[2]);
    if (!patch_fits(mesh, loop, tris, allow_flat)) return false;
    add_patch(mesh, loop, tris, report);
    return true;
}

/// The first fallback: a fan from one of the loop's own vertices. Where the minimum-weight
/// triangulation picks a diagonal the mesh already has (the crack between the two sheets of a seam
/// is often spanned by an edge outside it), a fan from another corner uses other diagonals. The apex
/// whose fan has the largest smallest angle wins.
bool fan_from_corner(ZipMesh& mesh, const std::vector<Index>& loop, SeamRepairReport& report, bool allow_flat = true) {
    const std::size_t n = loop.size();
    std::vector<Triangle> best;
    double best_angle = -1;
    for (std::size_t apex = 0; apex < n; ++apex) {
        std::vector<Triangle> tris;
        // The faces around traverse loop[i] -> loop[i+1]; the fan traverses it the other way.
        for (std::size_t k = 1; k + 1 < n; ++k)
            tris.push_back({loop[apex], loop[(apex + k + 1) % n], loop[(apex + k) % n]});
        if (!patch_fits(mesh, loop, tris, allow_flat)) continue;
        double smallest = 180;
        for (const Triangle& t : tris) {
            const Vec3 p[3] = {mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]]};
            for (int j = 0; j < 3; ++j) {
                const Vec3 u = p[(j + 1) % 3] - p[j], v = p[(j + 2) % 3] - p[j];
                smallest = std::min(smallest, std::atan2(norm(cross(u, v)), dot(u, v)) * 57.29577951308232);
            }
        }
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
bool fan_hole(ZipMesh& mesh, const std::vector<Index>& loop, SeamRepairReport& report) {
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
    // A refused fan leaves c unused; unused made vertices are not written out.
    if (patch_crosses_mesh(mesh, loop, tris)) return false;
    for (const Triangle& t : tris) mesh.add_face(t, scan, true);
    ++report.holes_filled;
    report.hole_triangles += n;
    return true;
}

/// Merges vertex `from` into `to` (an edge collapse along the border when they share a face), when
/// that keeps the mesh edge-manifold, consistently oriented, free of duplicate faces, and turns no
/// face over. Faces that held both vertices vanish with the merge.
bool weld(ZipMesh& mesh, Index from, Index to) {
    std::vector<Index> moved, kept;
    mesh.for_each_face_of_vertex(from, [&](Index f) { moved.push_back(f); });
    mesh.for_each_face_of_vertex(to, [&](Index f) {
        if (std::find(moved.begin(), moved.end(), f) == moved.end()) kept.push_back(f);
    });
    std::vector<Triangle> made;
    std::vector<Index> made_from;
    for (Index f : moved) {
        Triangle t = mesh.triangles[f];
        if (t[0] == to || t[1] == to || t[2] == to) continue;  // collapses to nothing
        const Vec3 n_before = mesh.face_normal(f);
        for (Index& c : t)
            if (c == from) c = to;
        const Vec3 a = mesh.positions[t[0]], b = mesh.positions[t[1]], c = mesh.positions[t[2]];
        if (is_sliver(mesh, t) || dot(n_before, normalized(cross(b - a, c - a))) <= 0) return false;
        made.push_back(t);
        made_from.push_back(f);
    }
    // Every edge at `to` afterwards: at most two faces, traversing it in opposite directions.
    std::unordered_map<Index, std::pair<int, int>> at_to;  // other end -> (faces leaving to, faces entering to)
    const auto count = [&](const Triangle& t) {
        for (int j = 0; j < 3; ++j) {
            if (t[j] == to) ++at_to[t[(j + 1) % 3]].first;
            if (t[(j + 1) % 3] == to) ++at_to[t[j]].second;
        }
    };
    for (Index f : kept) count(mesh.triangles[f]);
    for (const Triangle& t : made) count(t);
    for (const auto& [other, dirs] : at_to)
        if (dirs.first > 1 || dirs.second > 1) return false;
    // No face twice.
    const auto same = [](Triangle x, Triangle y) {
        std::sort(x.begin(), x.end());
        std::sort(y.begin(), y.end());
        return x == y;
    };
    for (std::size_t i = 0; i < made.size(); ++i) {
        for (Index f : kept)
            if (same(made[i], mesh.triangles[f])) return false;
        for (std::size_t j = 0; j < i; ++j)
            if (same(made[i], made[j])) return false;
    }
    // Nor may a moved face pass through the surface around (the weld moves it by a rounding, but at a
    // seam where the sheets cross, that can be enough).
    for (Index f : faces_around(mesh, {from, to}, 3)) {
        if (std::find(moved.begin(), moved.end(), f) != moved.end()) continue;
        for (const Triangle& t : made)
            if (triangles_cross(mesh, t, mesh.triangles[f])) return false;
    }
    for (Index f : moved) mesh.remove_face(f);
    for (std::size_t i = 0; i < made.size(); ++i)
        mesh.add_face(made[i], mesh.face_scan[made_from[i]], mesh.face_seam[made_from[i]] != 0);
    return true;
}

/// Border vertices made by clipping that lie within `tolerance` of another border vertex: where the
/// projected border met itself or B's border at one point, clipping can leave two vertices a rounding
/// apart with a crack between them that no triangulation fills without slivers (and often none at
/// all, since the crack's diagonal already exists). Welding them closes the crack. Only a vertex made
/// here (not an input sample) is ever merged away; two input samples are left alone.
std::size_t weld_border_vertices(ZipMesh& mesh, double tolerance) {
    if (!(tolerance > 0)) return 0;
    std::vector<Index> border;
    for (Index v = 0; v < mesh.vertex_count(); ++v)
        if (!mesh.vertex_faces[v].empty() && mesh.is_border_vertex(v)) border.push_back(v);
    // A hash grid of cell `tolerance`: neighbours are in the 27 cells around.
    struct Cell {
        long long x, y, z;
        bool operator==(const Cell&) const = default;
    };
    struct CellHash {
        std::size_t operator()(const Cell& c) const {
            return static_cast<std::size_t>(c.x * 73856093LL ^ c.y * 19349663LL ^ c.z * 83492791LL);
        }
    };
    const auto cell_of = [&](Vec3 p) {
        return Cell{static_cast<long long>(std::floor(p.x / tolerance)), static_cast<long long>(std::floor(p.y / tolerance)),
                    static_cast<long long>(std::floor(p.z / tolerance))};
    };
    std::unordered_map<Cell, std::vector<Index>, CellHash> grid;
    for (Index v : border) grid[cell_of(mesh.positions[v])].push_back(v);
    std::size_t welded = 0;
    for (Index v : border) {
        if (mesh.vertex_original[v] || mesh.vertex_faces[v].empty() || !mesh.is_border_vertex(v)) continue;
        const Cell c = cell_of(mesh.positions[v]);
        Index best = kInvalidIndex;
        double best_d = tolerance;
        for (long long dx = -1; dx <= 1; ++dx)
            for (long long dy = -1; dy <= 1; ++dy)
                for (long long dz = -1; dz <= 1; ++dz) {
                    const auto it = grid.find(Cell{c.x + dx, c.y + dy, c.z + dz});
                    if (it == grid.end()) continue;
                    for (Index w : it->second) {
                        if (w == v || !mesh.is_border_vertex(w)) continue;
                        // Two made vertices: the lower index stays, so the result does not depend
                        // on the order of the visit.
                        if (!mesh.vertex_original[w] && w > v) continue;
                        const double d = distance(mesh.positions[v], mesh.positions[w]);
                        if (d < best_d) {
                            best_d = d;
                            best = w;
                        }
                    }
                }
        if (best != kInvalidIndex && weld(mesh, v, best)) ++welded;
    }
    return welded;
}

}  // namespace

SeamRepairReport repair_seam(ZipMesh& mesh, std::size_t max_hole_edges, double weld_tolerance) {
    SeamRepairReport report;
    report.vertices_welded = weld_border_vertices(mesh, weld_tolerance);
    // Holes first, pinches included (a patch in the gap between two fans joins them), then the
    // vertices still pinched are fixed, then the holes that left.
    const auto fill_all = [&](bool count_left) {
        for (const std::vector<Index>& loop : border_loops(mesh, max_hole_edges)) {
            if (!touches_seam(mesh, loop)) continue;
            if (!fill_hole(mesh, loop, report) && !fan_from_corner(mesh, loop, report) && !fan_hole(mesh, loop, report) &&
                count_left)
                ++report.holes_left;
        }
    };
    fill_all(false);
    fix_vertices(mesh, 6, report);
    fill_all(true);
    return report;
}

std::vector<std::pair<Index, Index>> seam_crossings(const ZipMesh& mesh, Index first_face) {
    std::vector<Index> seam;
    for (Index f = first_face; f < mesh.face_count(); ++f)
        if (mesh.alive(f) && mesh.face_seam[f]) seam.push_back(f);
    return crossings_of(mesh, seam);
}

std::vector<std::pair<Index, Index>> crossings_of(const ZipMesh& mesh, const std::vector<Index>& faces) {
    // The given faces against every face near them: pairs of two input faces are the scans' own
    // folds, kept as they came, and are not looked for. "Near" is a hash grid of the given faces'
    // boxes, so that the box intersection sees a band around them, not the whole mesh.
    using Box = CGAL::Box_intersection_d::Box_with_info_d<double, 3, Index>;
    const auto box_of = [&](Index f) {
        const Triangle& t = mesh.triangles[f];
        return point_of(mesh, t[0]).bbox() + point_of(mesh, t[1]).bbox() + point_of(mesh, t[2]).bbox();
    };
    std::vector<Box> seam;
    double extent = 0;
    for (Index f : faces)
        if (mesh.alive(f)) {
            seam.emplace_back(box_of(f), f);
            const CGAL::Bbox_3& b = seam.back().bbox();
            extent = std::max({extent, b.xmax() - b.xmin(), b.ymax() - b.ymin(), b.zmax() - b.zmin()});
        }
    std::vector<std::pair<Index, Index>> out;
    if (seam.empty()) return out;
    const double cell = std::max(extent, 1e-12);
    struct Key {
        long long x, y, z;
        bool operator==(const Key&) const = default;
    };
    struct KeyHash {
        std::size_t operator()(const Key& k) const {
            return static_cast<std::size_t>(k.x * 73856093LL ^ k.y * 19349663LL ^ k.z * 83492791LL);
        }
    };
    const auto key = [&](double x, double y, double z) {
        return Key{static_cast<long long>(std::floor(x / cell)), static_cast<long long>(std::floor(y / cell)),
                   static_cast<long long>(std::floor(z / cell))};
    };
    std::unordered_set<Key, KeyHash> occupied;
    for (const Box& b : seam) {
        const CGAL::Bbox_3& bb = b.bbox();
        const Key lo = key(bb.xmin(), bb.ymin(), bb.zmin()), hi = key(bb.xmax(), bb.ymax(), bb.zmax());
        for (long long x = lo.x; x <= hi.x; ++x)
            for (long long y = lo.y; y <= hi.y; ++y)
                for (long long z = lo.z; z <= hi.z; ++z) occupied.insert({x, y, z});
    }
    std::vector<Box> near;
    for (Index f = 0; f < mesh.face_count(); ++f) {
        if (!mesh.alive(f)) continue;
        const CGAL::Bbox_3 bb = box_of(f);
        const Key lo = key(bb.xmin(), bb.ymin(), bb.zmin()), hi = key(bb.xmax(), bb.ymax(), bb.zmax());
        bool hit = false;
        for (long long x = lo.x; x <= hi.x && !hit; ++x)
            for (long long y = lo.y; y <= hi.y && !hit; ++y)
                for (long long z = lo.z; z <= hi.z && !hit; ++z) hit = occupied.count({x, y, z}) != 0;
        if (hit) near.emplace_back(bb, f);
    }
    CGAL::box_intersection_d(seam.begin(), seam.end(), near.begin(), near.end(), [&](const Box& a, const Box& b) {
        const Index f = a.info(), g = b.info();
        if (f == g || (!mesh.face_seam[f] && !mesh.face_seam[g])) return;
        if (triangles_cross(mesh, mesh.triangles[f], mesh.triangles[g])) out.emplace_back(std::min(f, g), std::max(f, g));
    });
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

namespace {

/// Removes `faces` (alive) and closes the hole(s) they leave with patches that cross nothing; when some hole
/// cannot be closed that way (too long, pinched, or every patch would cross), everything is put back
/// as it was. Returns whether the faces were remade.
bool remake_region(ZipMesh& mesh, const std::vector<Index>& faces, std::size_t max_hole_edges, SeamRepairReport& report) {
    std::unordered_set<Index> corners;
    std::unordered_set<std::uint64_t> removed_edges;  // undirected, (min << 32) | max
    const auto edge_key = [](Index a, Index b) {
        return (static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
    };
    for (Index f : faces) {
        const Triangle& t = mesh.triangles[f];
        for (int j = 0; j < 3; ++j) {
            corners.insert(t[j]);
            removed_edges.insert(edge_key(t[j], t[(j + 1) % 3]));
        }
        mesh.remove_face(f);
    }
    const std::size_t first_new_face = mesh.face_count();
    SeamRepairReport local;
    bool ok = true;
    std::unordered_set<Index> started;  // loop vertices seen so far (a pinch is never a start)
    std::vector<Index> sorted_corners(corners.begin(), corners.end());
    std::sort(sorted_corners.begin(), sorted_corners.end());
    for (Index start : sorted_corners) {
        if (!ok) break;
        if (started.count(start) || mesh.vertex_faces[start].empty() || !mesh.is_border_vertex(start)) continue;
        // Started at a pinch, the loop would not know which way its hole goes: it starts elsewhere.
        const Index first = next_on_border(mesh, start, kInvalidIndex);
        if (first == kInvalidIndex) continue;
        std::vector<Index> loop{start};
        std::unordered_set<Index> in_loop{start};
        for (Index v = first, prev = start;;) {
            if (v == kInvalidIndex || loop.size() > max_hole_edges) {
                ok = false;
                break;
            }
            if (v == start) break;
            if (!in_loop.insert(v).second) {  // through one vertex twice: a figure of eight
                ok = false;
                break;
            }
            loop.push_back(v);
            const Index next = next_on_border(mesh, v, prev);
            prev = v;
            v = next;
        }
        started.insert(loop.begin(), loop.end());
        // Only a loop that the removal opened is closed (it may run on along a small hole the seam had
        // before, which closes with it); a patch that would fold onto a piece left on its own is
        // refused by the crossing test.
        bool opened = false;
        for (std::size_t k = 0; k < loop.size(); ++k)
            opened |= removed_edges.count(edge_key(loop[k], loop[(k + 1) % loop.size()])) != 0;
        if (!opened) continue;
        if (!ok) break;
        // Remade faces must be proper triangles: the hole had faces before, unlike a collinear crack.
        if (loop.size() < 3 || !(fill_hole(mesh, loop, local, false) || fan_from_corner(mesh, loop, local, false) || fan_hole(mesh, loop, local)))
            ok = false;
    }
    if (!ok) {
        for (Index f = static_cast<Index>(first_new_face); f < mesh.face_count(); ++f)
            if (mesh.alive(f)) mesh.remove_face(f);
        for (Index f : faces) mesh.restore_face(f);
        return false;
    }
    report.faces_untangled += faces.size();
    // Input samples inside the tangle are no longer used: the region lies in the overlap, where the
    // other scan's surface stands for them (as erosion and clipping drop the samples under a scan).
    for (Index v : sorted_corners) {
        if (!mesh.vertex_original[v]) continue;
        bool used = false;
        mesh.for_each_face_of_vertex(v, [&](Index) { used = true; });
        if (!used) ++report.samples_dropped;
    }
    return true;
}

}  // namespace

std::size_t untangle_seam(ZipMesh& mesh, std::size_t max_hole_edges, SeamRepairReport& report) {
    std::size_t crossings = 0;
    // The first round looks at the whole seam; later rounds only at the patches the round before
    // made (a pair that could not be remade with two rings around it is not tried again).
    Index first_face = 0;
    for (int round = 0; round < 3; ++round) {
        const std::vector<std::pair<Index, Index>> pairs = seam_crossings(mesh, first_face);
        first_face = static_cast<Index>(mesh.face_count());
        if (round == 0) crossings = pairs.size();
        if (pairs.empty()) break;
        std::size_t remade = 0;
        for (const auto& [f, g] : pairs) {
            if (!mesh.alive(f) || !mesh.alive(g)) continue;  // remade with an earlier pair
            // The crossing seam faces and the seam faces around them (one vertex ring, or two on a
            // second try), so that the hole is bounded by faces that cross nothing.
            for (int rings = 1; rings <= 2; ++rings) {
                std::unordered_set<Index> region;
                // On the second try the input faces of the pair and around go too: the crossing is
                // then between an input face and a seam face that cannot be remade around it.
                for (Index x : {f, g})
                    if (mesh.face_seam[x] || rings == 2) region.insert(x);
                for (int r = 0; r < rings; ++r) {
                    std::vector<Index> grow;
                    for (Index h : region)
                        for (Index v : mesh.triangles[h])
                            mesh.for_each_face_of_vertex(v, [&](Index k) {
                                if (mesh.face_seam[k] || rings == 2) grow.push_back(k);
                            });
                    region.insert(grow.begin(), grow.end());
                }
                std::vector<Index> faces(region.begin(), region.end());
                std::sort(faces.begin(), faces.end());
                if (remake_region(mesh, faces, max_hole_edges, report)) {
                    ++remade;
                    break;
                }
            }
        }
        if (remade == 0) break;
    }
    return crossings;
}

std::size_t remove_duplicate_faces(ZipMesh& mesh) {
    std::size_t removed = 0;
    for (Index f = 0; f < mesh.face_count(); ++f) {
        if (!mesh.alive(f) || !mesh.face_seam[f]) continue;
        const Triangle& t = mesh.triangles[f];
        Index twin = kInvalidIndex;
        mesh.for_each_face_of_vertex(t[0], [&](Index g) {
            if (g == f) return;
            const Triangle& u = mesh.triangles[g];
            const auto has = [&](Index x) { return u[0] == x || u[1] == x || u[2] == x; };
            if (has(t[1]) && has(t[2])) twin = g;
        });
        if (twin == kInvalidIndex) continue;
        bool pillow = true;
        for (int j = 0; j < 3; ++j) pillow = pillow && mesh.edge_face_count(t[j], t[(j + 1) % 3]) == 2;
        mesh.remove_face(f);
        ++removed;
        if (pillow) {
            mesh.remove_face(twin);
            ++removed;
        }
    }
    return removed;
}

std::size_t split_nonmanifold_vertices(ZipMesh& mesh) {
    SeamRepairReport report;
    fix_vertices(mesh, 0, report);
    return report.vertices_split;
}

}  // namespace meshzipper::zip
