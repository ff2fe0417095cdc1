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
/// What a face is to the search for islands.
enum class Mark : std::uint8_t {
    Unseen,
    Small,    ///< in a component of at most kMaxIslandFaces faces, found whole
    Large,    ///< in a component of more
    Flooded,  ///< in the flood under way
};

/// The faces ZipMesh::opposite_face gives across g's edges (t0 t1), (t1 t2), (t2 t0), mostly with two
/// fan walks instead of three: t0's fan holds the faces across both edges at t0. Across (t2 t0),
/// opposite_face takes the last face of t2's fan; t0's fan lists the same faces (every fan lists the
/// alive faces that hold its vertex, see ZipMesh::add_face), in another order, so where it holds
/// more than one of them t2's fan is walked as before. Empty (all kInvalidIndex) when a face of
/// `scan` found in t0's fan is marked Large: then so is g, and the other fan need not be walked.
std::array<Index, 3> opposite_faces(const ZipMesh& mesh, Index g, Index scan, const std::vector<Mark>& mark,
                                    bool& large) {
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
    const auto is_large = [&](Index h) {
        return h != kInvalidIndex && mesh.face_scan[h] == scan && mark[h] == Mark::Large;
    };
    if (is_large(across[0]) || (at_t2 == 1 && is_large(across[2]))) {
        large = true;
        return {kInvalidIndex, kInvalidIndex, kInvalidIndex};
    }
    across[1] = mesh.opposite_face(g, t[1], t[2]);
    if (at_t2 > 1) across[2] = mesh.opposite_face(g, t[2], t[0]);
    return across;
}

/// Whether the alive faces of f's scan edge-connected to f are at most kMaxIslandFaces; if so they
/// are `faces`, found in the order of a depth-first flood from f, and marked Small. If not, the
/// flood stops as soon as it knows (it reached more faces, or one marked Large: of a larger
/// component, so f's), and every face it reached is marked Large. So the faces of a large
/// component cost about one look each, one fan mostly, where a whole flood of it walked two or three
/// fans per face (the edges give the same adjacency both ways, as the scans' faces meet along
/// manifold edges).
bool small_component_of(const ZipMesh& mesh, Index f, std::vector<Mark>& mark, std::vector<Index>& faces,
                        std::vector<Index>& stack) {
    const Index scan = mesh.face_scan[f];
    faces.assign(1, f);
    stack.assign(1, f);
    mark[f] = Mark::Flooded;
    bool large = false;
    while (!stack.empty() && !large) {
        const Index g = stack.back();
        stack.pop_back();
        for (const Index h : opposite_faces(mesh, g, scan, mark, large)) {
            if (h == kInvalidIndex || mesh.face_scan[h] != scan || mark[h] == Mark::Flooded ||
                mark[h] == Mark::Small)
                continue;
            if (mark[h] == Mark::Large || faces.size() == kMaxIslandFaces) {
                large = true;
                break;
            }
            mark[h] = Mark::Flooded;
            faces.push_back(h);
            stack.push_back(h);
        }
    }
    for (const Index g : faces) mark[g] = large ? Mark::Large : Mark::Small;
    return !large;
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
    std::vector<Mark> mark(mesh.face_count(), Mark::Unseen);
    std::vector<Index> island, stack;
    std::size_t removed = 0;
    // In face order, so that the result is deterministic; each island is tested against the other
    // scans as they are then, so two islands on each other cannot both go.
    for (Index f = 0; f < mesh.face_count(); ++f) {
        if (!mesh.alive(f) || mark[f] != Mark::Unseen) continue;
        const Index s = mesh.face_scan[f];
        if (!small_component_of(mesh, f, mark, island, stack) || s >= overlaps.size() || overlaps[s].empty())
            continue;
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
