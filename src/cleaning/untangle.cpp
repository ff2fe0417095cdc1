// Untangling: after cleaning, wherever a seam face crosses the surface, the seam faces around the
// crossing are removed and the hole closed again by a patch that crosses nothing (see untangle.h).
#include "cleaning/untangle.h"

#include "cleaning/patches.h"

#include <algorithm>
#include <cstdint>
#include <unordered_set>

namespace meshzipper::zip {

std::vector<std::pair<Index, Index>> seam_crossings(const ZipMesh& mesh, Index first_face) {
    std::vector<Index> seam;
    for (Index f = first_face; f < mesh.face_count(); ++f)
        if (mesh.alive(f) && mesh.face_seam[f]) seam.push_back(f);
    return crossings_of(mesh, seam);
}

namespace {

/// Removes `faces` (alive) and closes the hole(s) they leave with patches that cross nothing; when some hole
/// cannot be closed that way (too long, pinched, or every patch would cross), everything is put back
/// as it was. Returns whether the faces were remade.
bool remake_region(ZipMesh& mesh, const std::vector<Index>& faces, std::size_t max_hole_edges,
                   SeamRepairReport& report) {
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
        if (started.count(start) || mesh.vertex_faces[start].empty() || !mesh.is_border_vertex(start))
            continue;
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
        if (loop.size() < 3 || !(fill_hole(mesh, loop, local, false) ||
                                 fan_from_corner(mesh, loop, local, false) || fan_hole(mesh, loop, local)))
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

}  // namespace meshzipper::zip
