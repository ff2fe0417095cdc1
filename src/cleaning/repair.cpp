#include "cleaning/repair.h"

#include "cleaning/patches.h"
#include "core/geometry.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <unordered_map>
#include <unordered_set>

namespace meshzipper::zip {

namespace {

/// The fans of vertex v: its alive faces grouped by the edges at v they share.
std::vector<std::vector<Index>> fans_of(const ZipMesh& mesh, Index v) {
    // A vertex has a handful of faces: small vectors and linear searches beat hashing here (this runs
    // for every vertex of the mesh, see split_nonmanifold_vertices).
    std::vector<Index> faces;
    mesh.for_each_face_of_vertex(v, [&](Index f) { faces.push_back(f); });
    std::vector<std::size_t> parent(faces.size());
    std::iota(parent.begin(), parent.end(), 0);
    const auto find = [&](std::size_t x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    };
    std::vector<std::pair<Index, std::size_t>> first_with;  // other vertex -> a face holding edge (v, other)
    first_with.reserve(2 * faces.size());
    for (std::size_t i = 0; i < faces.size(); ++i)
        for (Index x : mesh.triangles[faces[i]]) {
            if (x == v) continue;
            const auto it = std::find_if(first_with.begin(), first_with.end(),
                                         [x](const auto& e) { return e.first == x; });
            if (it == first_with.end())
                first_with.emplace_back(x, i);
            else
                parent[find(i)] = find(it->second);
        }
    std::vector<std::vector<Index>> fans;
    std::vector<std::size_t> root_of_fan;
    for (std::size_t i = 0; i < faces.size(); ++i) {
        const std::size_t r = find(i);
        const auto it = std::find(root_of_fan.begin(), root_of_fan.end(), r);
        if (it == root_of_fan.end()) {
            root_of_fan.push_back(r);
            fans.push_back({faces[i]});
        } else {
            fans[static_cast<std::size_t>(it - root_of_fan.begin())].push_back(faces[i]);
        }
    }
    std::sort(fans.begin(), fans.end(), [](const auto& a, const auto& b) {
        return a.size() != b.size() ? a.size() > b.size() : a.front() < b.front();
    });
    return fans;
}

/// Whether v's alive faces form at most one fan: the answer for nearly every vertex, told with the
/// grouping of fans_of on small local arrays, without allocating. False (fans_of decides) also when v
/// has too many faces for the arrays.
bool has_at_most_one_fan(const ZipMesh& mesh, Index v) {
    constexpr std::size_t kMaxFaces = 32;
    std::array<std::uint8_t, kMaxFaces> parent{};
    std::array<std::pair<Index, std::uint8_t>, 2 * kMaxFaces> first_with{};
    std::size_t faces = 0, edges = 0;
    const auto find = [&](std::uint8_t x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    };
    for (Index f : mesh.vertex_faces[v]) {
        if (!mesh.face_alive[f]) continue;
        if (faces == kMaxFaces) return false;
        const auto i = static_cast<std::uint8_t>(faces++);
        parent[i] = i;
        for (Index x : mesh.triangles[f]) {
            if (x == v) continue;
            std::size_t k = 0;
            while (k < edges && first_with[k].first != x) ++k;
            if (k == edges)
                first_with[edges++] = {x, i};
            else
                parent[find(i)] = find(first_with[k].second);
        }
    }
    std::size_t roots = 0;
    for (std::size_t i = 0; i < faces; ++i) roots += find(static_cast<std::uint8_t>(i)) == i;
    return roots <= 1;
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
        if (mesh.vertex_faces[v].size() < 2 || has_at_most_one_fan(mesh, v)) continue;
        const std::vector<std::vector<Index>> fans = fans_of(mesh, v);
        for (std::size_t k = 1; k < fans.size(); ++k) {
            const bool all_seam =
                std::all_of(fans[k].begin(), fans[k].end(), [&](Index f) { return mesh.face_seam[f]; });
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

/// The boundary loops of at most `max_edges` edges that pass the seam band, each in the direction the faces
/// traverse their border edges. A pinch vertex (where two fans meet) is on one loop per gap between its fans;
/// the loop through it follows next_on_border.
std::vector<std::vector<Index>> border_loops(const ZipMesh& mesh, std::size_t max_edges) {
    // Only loops that touch the seam are wanted (touches_seam): such a loop has a corner with a seam
    // face, so the walks start from the faces around the seam band, not from every face.
    std::vector<std::uint8_t> near_seam(mesh.vertex_count(), 0);
    for (Index f = 0; f < mesh.face_count(); ++f)
        if (mesh.alive(f) && mesh.face_seam[f])
            for (Index v : mesh.triangles[f]) near_seam[v] = 1;
    for (Index v = 0; v < mesh.vertex_count(); ++v)
        if (!mesh.vertex_original[v]) near_seam[v] = 1;
    // Edge (a, b) is a border edge when b is a corner of one alive face of a only. Each vertex is
    // asked about once per face of its fan: its fan's other corners are gathered once.
    std::vector<std::pair<Index, Index>> fan_corners(mesh.vertex_count(), {0, 0});  // [begin, end) in pool
    std::vector<Index> pool;
    const auto is_border_edge = [&](Index a, Index b) {
        auto& [begin, end] = fan_corners[a];
        if (begin == end) {
            begin = static_cast<Index>(pool.size());
            mesh.for_each_face_of_vertex(a, [&](Index f) {
                for (Index x : mesh.triangles[f])
                    if (x != a) pool.push_back(x);
            });
            end = static_cast<Index>(pool.size());
        }
        return std::count(pool.begin() + begin, pool.begin() + end, b) == 1;
    };
    std::vector<std::pair<Index, Index>> starts;
    for (Index f = 0; f < mesh.face_count(); ++f) {
        if (!mesh.alive(f)) continue;
        const Triangle& t = mesh.triangles[f];
        if (!near_seam[t[0]] && !near_seam[t[1]] && !near_seam[t[2]]) continue;
        for (int j = 0; j < 3; ++j)
            if (is_border_edge(t[j], t[(j + 1) % 3])) starts.emplace_back(t[j], t[(j + 1) % 3]);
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
    std::unordered_map<Index, std::pair<int, int>>
        at_to;  // other end -> (faces leaving to, faces entering to)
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
    std::vector<Index> around = faces_around(mesh, {from, to}, 3);
    std::erase_if(around, [&](Index f) { return std::find(moved.begin(), moved.end(), f) != moved.end(); });
    if (crosses_any(mesh, made, around)) return false;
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
    const auto cell_of = [&](Vec3 p) { return grid_cell(p, tolerance); };
    std::unordered_map<GridCell, std::vector<Index>, GridCellHash> grid;
    for (Index v : border) grid[cell_of(mesh.positions[v])].push_back(v);
    std::size_t welded = 0;
    for (Index v : border) {
        if (mesh.vertex_original[v] || mesh.vertex_faces[v].empty() || !mesh.is_border_vertex(v)) continue;
        const GridCell c = cell_of(mesh.positions[v]);
        Index best = kInvalidIndex;
        double best_d = tolerance;
        for (long long dx = -1; dx <= 1; ++dx)
            for (long long dy = -1; dy <= 1; ++dy)
                for (long long dz = -1; dz <= 1; ++dz) {
                    const auto it = grid.find(GridCell{c.x + dx, c.y + dy, c.z + dz});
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
            if (!fill_hole(mesh, loop, report) && !fan_from_corner(mesh, loop, report) &&
                !fan_hole(mesh, loop, report) && count_left)
                ++report.holes_left;
        }
    };
    fill_all(false);
    fix_vertices(mesh, 6, report);
    fill_all(true);
    return report;
}

std::vector<std::vector<Index>> seam_holes(const ZipMesh& mesh, std::size_t max_edges) {
    std::vector<std::vector<Index>> loops = border_loops(mesh, max_edges);
    loops.erase(std::remove_if(loops.begin(), loops.end(),
                               [&](const std::vector<Index>& loop) { return !touches_seam(mesh, loop); }),
                loops.end());
    return loops;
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

namespace {

/// Whether face t traverses its edge from a to b (rather than from b to a).
bool traverses(const Triangle& t, Index a, Index b) {
    for (int j = 0; j < 3; ++j)
        if (t[j] == a && t[(j + 1) % 3] == b) return true;
    return false;
}

}  // namespace

std::size_t orient_seam_faces(ZipMesh& mesh, std::size_t max_region_faces) {
    std::size_t reversed = 0;
    // Each reversal lowers the number of inconsistent edges, so the passes end; one or two suffice.
    constexpr int kMaxPasses = 8;
    // Per face: seen in this pass, and in the region being grown (flags, not hash sets: the pass
    // looks at every seam face).
    std::vector<std::uint8_t> seen(mesh.face_count()), in_region(mesh.face_count());
    for (int pass = 0; pass < kMaxPasses; ++pass) {
        std::size_t reversed_in_pass = 0;
        std::fill(seen.begin(), seen.end(), 0);
        for (Index f = 0; f < mesh.face_count(); ++f) {
            if (!mesh.alive(f) || !mesh.face_seam[f] || seen[f]) continue;
            // The region: seam faces reached from f across consistently oriented edges. Its border
            // edges then lead to input faces or to seam faces that disagree with it.
            std::vector<Index> region{f};
            in_region[f] = 1;
            bool too_large = false;
            for (std::size_t i = 0; i < region.size() && !too_large; ++i) {
                const Triangle t = mesh.triangles[region[i]];
                for (int j = 0; j < 3 && !too_large; ++j) {
                    const Index a = t[j], b = t[(j + 1) % 3];
                    const Index g = mesh.opposite_face(region[i], a, b);
                    if (g == kInvalidIndex || in_region[g] || !mesh.face_seam[g] ||
                        !traverses(mesh.triangles[g], b, a))
                        continue;
                    too_large = region.size() == max_region_faces;
                    region.push_back(g);
                    in_region[g] = 1;
                }
            }
            for (Index r : region) seen[r] = 1;
            const auto leave_region = [&] {
                for (Index r : region) in_region[r] = 0;
            };
            if (too_large) {
                leave_region();
                continue;
            }
            // Reversing the region turns every edge between it and the rest: worth it when more of
            // those disagree than agree (edges inside it stay as they are).
            std::size_t agree = 0, disagree = 0;
            for (Index r : region) {
                const Triangle& t = mesh.triangles[r];
                for (int j = 0; j < 3; ++j) {
                    const Index a = t[j], b = t[(j + 1) % 3];
                    const Index g = mesh.opposite_face(r, a, b);
                    if (g == kInvalidIndex || in_region[g]) continue;
                    ++(traverses(mesh.triangles[g], b, a) ? agree : disagree);
                }
            }
            leave_region();
            if (disagree <= agree) continue;
            for (Index r : region) std::swap(mesh.triangles[r][1], mesh.triangles[r][2]);
            reversed_in_pass += region.size();
        }
        reversed += reversed_in_pass;
        if (reversed_in_pass == 0) break;
    }
    return reversed;
}

}  // namespace meshzipper::zip
