// Covered islands: the small pieces of a scan that erosion leaves on top of another scan.
//
// Where two scans end along the same line (both borders on one crease or silhouette), erosion can
// cut a scan's strip there into a few faces cut off from the rest. Their samples lie on the other
// scan, but those right over its border project on its border, so by §2.1's test the faces are not
// redundant and stay: a double layer of a few faces that clipping does not settle. An island is
// dropped when every one of its samples either projects on another scan or lies over that scan's
// border line (its foot on the scan is the border point itself, to within a hair): the other scan
// covers all of it. An island over a hole of the other scan, or beyond its border, has samples that
// do neither, and stays (the quad over the hole of the paper's Figure 8 is one). So does an island
// where a third scan comes within ε of such a border sample: there the borders of several scans
// meet and clipping zips them through the island (on the ten bunny scans, removing those opened
// seam gaps and crossings). A lone face (an island of one face) is no such strip: clipping has no
// border of its scan to zip beside it, and it stays a loose triangle on top of the other scans, so it
// goes when every sample of it comes within ε of another scan, border or not (all ten: a bun045
// face left over the bun090/top3 seam was 3 of the 4 seam-gap edges and, with the faces under it,
// 53 of the 228 double-layer faces).
#include "erosion/erosion.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace meshzipper::zip {

namespace {

/// Components of at most this many faces are islands. Preprocessing drops the scans' own
/// components below 50 faces, so a smaller one here was mostly cut off by erosion.
constexpr std::size_t kMaxIslandFaces = 50;
/// The faces ZipMesh::opposite_face gives across g's edges (t0 t1), (t1 t2), (t2 t0), mostly with two
/// fan walks instead of three: t0's fan holds the faces across both edges at t0. Across (t2 t0),
/// opposite_face takes the last face of t2's fan; t0's fan lists the same faces (every fan lists the
/// alive faces that hold its vertex, see ZipMesh::add_face), in another order, so where it holds
/// more than one of them t2's fan is walked as before.
std::array<Index, 3> opposite_faces(const ZipMesh& mesh, Index g) {
    const Triangle& t = mesh.triangles[g];
    std::array<Index, 3> across{kInvalidIndex, kInvalidIndex, kInvalidIndex};
    int at_t2 = 0;
    mesh.for_each_face_of_vertex(t[0], [&](Index h) {
        if (h == g) return;
        const Triangle& u = mesh.triangles[h];
        if (u[0] == t[1] || u[1] == t[1] || u[2] == t[1]) across[0] = h;
        if (u[0] == t[2] || u[1] == t[2] || u[2] == t[2]) {
            across[2] = h;
            ++at_t2;
        }
    });
    across[1] = mesh.opposite_face(g, t[1], t[2]);
    if (at_t2 > 1) across[2] = mesh.opposite_face(g, t[2], t[0]);
    return across;
}

/// The alive faces of f's scan edge-connected to f; `seen` marks them.
std::vector<Index> component_of(const ZipMesh& mesh, Index f, std::vector<std::uint8_t>& seen) {
    std::vector<Index> faces{f}, stack{f};
    seen[f] = 1;
    while (!stack.empty()) {
        const Index g = stack.back();
        stack.pop_back();
        for (const Index h : opposite_faces(mesh, g)) {
            if (h == kInvalidIndex || seen[h] || mesh.face_scan[h] != mesh.face_scan[f]) continue;
            seen[h] = 1;
            faces.push_back(h);
            stack.push_back(h);
        }
    }
    return faces;
}

/// Whether p lies on another scan of `others`: it projects, or its closest point is on that scan's
/// border and p lies over it (beside it by at most `beside` in that scan's tangent plane). For a
/// sample of a lone face, any scan within ε covers it.
bool covered(const ZipMesh& mesh, const std::vector<spatial::FaceIndex>& indices,
             const std::vector<Index>& others, Index own, Vec3 p, double eps, double beside, bool lone) {
    for (Index s : others) {
        if (s == own) continue;
        const spatial::Projection q = spatial::project(mesh, indices[s], p, eps);
        if (!q.closest.found()) continue;
        if (!q.on_border || lone) return true;
        if (!over_border_line(mesh, q.closest.face, q.closest.where.point, p, beside)) continue;
        // Over s's border line. Where a third scan comes within ε too, the island is where the
        // borders of several scans meet, and clipping zips them through it: it stays.
        for (Index t : others)
            if (t != own && t != s && spatial::project(mesh, indices[t], p, eps).closest.found())
                return false;
        return true;
    }
    return false;
}

}  // namespace

std::size_t remove_covered_islands(ZipMesh& mesh, const std::vector<spatial::FaceIndex>& indices,
                                   const std::vector<std::vector<Index>>& overlaps, double eps,
                                   const std::vector<double>& max_gap) {
    std::vector<std::uint8_t> seen(mesh.face_count(), 0);
    std::size_t removed = 0;
    // In face order, so that the result is deterministic; each island is tested against the other
    // scans as they are then, so two islands on each other cannot both go.
    for (Index f = 0; f < mesh.face_count(); ++f) {
        if (!mesh.alive(f) || seen[f]) continue;
        const Index s = mesh.face_scan[f];
        const std::vector<Index> island = component_of(mesh, f, seen);
        if (island.size() > kMaxIslandFaces || s >= overlaps.size() || overlaps[s].empty()) continue;
        const double gap = max_gap[s], beside = kOverBorderFraction * gap;
        const bool all_covered = std::all_of(island.begin(), island.end(), [&](Index g) {
            const std::vector<Vec3> samples = face_samples(mesh, g, gap);
            return std::all_of(samples.begin(), samples.end(), [&](Vec3 p) {
                return covered(mesh, indices, overlaps[s], s, p, eps, beside, island.size() == 1);
            });
        });
        if (!all_covered) continue;
        for (Index g : island) mesh.remove_face(g);
        removed += island.size();
    }
    return removed;
}

}  // namespace meshzipper::zip
