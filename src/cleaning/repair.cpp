#include "cleaning/repair.h"

#include <meshzipper/errors.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>

#include <algorithm>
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

/// The boundary loops, each in the direction the faces traverse their border edges.
std::vector<std::vector<Index>> border_loops(const ZipMesh& mesh, std::size_t max_edges) {
    std::unordered_map<Index, Index> next;
    std::unordered_set<Index> ambiguous;
    for (Index f = 0; f < mesh.face_count(); ++f) {
        if (!mesh.alive(f)) continue;
        const Triangle& t = mesh.triangles[f];
        for (int j = 0; j < 3; ++j) {
            const Index a = t[j], b = t[(j + 1) % 3];
            if (mesh.edge_face_count(a, b) != 1) continue;
            if (!next.emplace(a, b).second) ambiguous.insert(a);
        }
    }
    std::vector<std::vector<Index>> loops;
    std::unordered_set<Index> done;
    for (const auto& [start, unused] : next) {
        if (done.count(start)) continue;
        std::vector<Index> loop;
        Index v = start;
        bool ok = true;
        while (true) {
            if (ambiguous.count(v) || loop.size() > max_edges) ok = false;
            loop.push_back(v);
            done.insert(v);
            const auto it = next.find(v);
            if (it == next.end()) {
                ok = false;
                break;
            }
            v = it->second;
            if (v == start) break;
            if (done.count(v)) {
                ok = false;
                break;
            }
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

/// Fills one hole with CGAL's minimum-weight triangulation of the polyline; false when that would
/// make an edge that already exists or a degenerate triangle.
bool fill_hole(ZipMesh& mesh, const std::vector<Index>& loop, SeamRepairReport& report) {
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
    const auto n = loop.size();
    const auto on_loop = [&](Index a, Index b) {
        for (std::size_t i = 0; i < n; ++i)
            if ((loop[i] == a && loop[(i + 1) % n] == b) || (loop[i] == b && loop[(i + 1) % n] == a)) return true;
        return false;
    };
    for (const Triangle& t : tris) {
        if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) return false;
        const Vec3 a = mesh.positions[t[0]], b = mesh.positions[t[1]], c = mesh.positions[t[2]];
        if (!(squared_norm(cross(b - a, c - a)) > 0)) return false;
        for (int j = 0; j < 3; ++j)
            if (!on_loop(t[j], t[(j + 1) % 3]) && mesh.edge_face_count(t[j], t[(j + 1) % 3]) > 0) return false;
        if (face_exists(mesh, t)) return false;
    }
    const std::vector<Index> around = mesh.edge_faces(loop[0], loop[1]);
    const Index scan = around.empty() ? mesh.vertex_scan[loop[0]] : mesh.face_scan[around.front()];
    for (const Triangle& t : tris) mesh.add_face(t, scan, true);
    ++report.holes_filled;
    report.hole_triangles += tris.size();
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
    for (std::size_t i = 0; i < n; ++i) mesh.add_face({loop[(i + 1) % n], loop[i], c}, scan, true);
    ++report.holes_filled;
    report.hole_triangles += n;
    return true;
}

}  // namespace

SeamRepairReport repair_seam(ZipMesh& mesh, std::size_t max_hole_edges) {
    SeamRepairReport report;
    fix_vertices(mesh, 6, report);
    for (const std::vector<Index>& loop : border_loops(mesh, max_hole_edges)) {
        if (!touches_seam(mesh, loop)) continue;
        if (!fill_hole(mesh, loop, report) && !fan_hole(mesh, loop, report)) ++report.holes_left;
    }
    return report;
}

std::size_t split_nonmanifold_vertices(ZipMesh& mesh) {
    SeamRepairReport report;
    fix_vertices(mesh, 0, report);
    return report.vertices_split;
}

}  // namespace meshzipper::zip
