// Seed holes for scans lying wholly inside another one (issue 3: "a scan entirely inside another
// follows the criterion"). Erosion (§2.1) only works inwards from borders: when scan i lies inside
// scan j, j has no border over i, so only i's border faces are ever tested, they are all redundant
// on j, and i is eaten away whatever the criterion says. When the criterion prefers i, j is given
// the border it lacks instead: its faces that are redundant on i (the same test erosion makes) and
// of lower quality than i's face under them are removed before the queue starts, and the queue then
// works on the two borders as on any overlap.
//
// The qualities that depend on a scan's border (border distance, and the Default criterion's ramp)
// are then computed again for the scans that got a hole: the hole's rim is a border of j now, as
// untrustworthy as any other, and with its old "deep inside" quality the queue would eat i back to
// the rim instead of meeting j half-way, where their border distances are equal.
//
// A scan inside the union of several others, none of which covers it alone, needs nothing here:
// each of them has a border over it (the line where it stops covering it), and erosion works from
// there as on any overlap (tests/zipper_test.cpp, FinerScanInsideTwoOthersIsZippedInByResolution).
//
// Only such nested pairs are touched: when no scan lies inside another, nothing here changes the
// mesh or the qualities (the tests only read them).
#include "erosion/erosion.h"

#include <algorithm>
#include <limits>

namespace meshzipper::zip {

namespace {

bool box_inside(const Box3& inner, const Box3& outer, double margin) {
    for (int k = 0; k < 3; ++k)
        if (inner.min[k] < outer.min[k] - margin || inner.max[k] > outer.max[k] + margin) return false;
    return !inner.empty() && !outer.empty();
}

Box3 face_box(const ZipMesh& mesh, Index f) {
    Box3 b;
    for (Index v : mesh.triangles[f]) b.add(mesh.positions[v]);
    return b;
}

// The median of the criterion's quality over the given faces (the upper one of an even count).
double median_quality(const std::vector<double>& quality, const std::vector<Index>& faces) {
    std::vector<double> q;
    q.reserve(faces.size());
    for (Index f : faces) q.push_back(quality[f]);
    const auto mid = q.begin() + static_cast<std::ptrdiff_t>(q.size() / 2);
    std::nth_element(q.begin(), mid, q.end());
    return *mid;
}

// ZipMesh::border_faces(scan), read off the border flags of the mesh as it is (see open_seed_holes).
std::vector<Index> border_faces_by_flags(const ZipMesh& mesh, Index scan,
                                         const std::vector<std::int8_t>& flags) {
    std::vector<Index> out;
    for (Index f = 0; f < mesh.face_count(); ++f) {
        if (!mesh.alive(f) || mesh.face_scan[f] != scan) continue;
        const Triangle& t = mesh.triangles[f];
        if (flags[t[0]] || flags[t[1]] || flags[t[2]]) out.push_back(f);
    }
    return out;
}

// Whether scan i lies wholly inside scan j: it has a border, and every border face of it is
// redundant on j alone (every sample within ε of j, its closest point not on j's border).
bool lies_inside(const ZipMesh& mesh, Index i, Index j, const std::vector<spatial::FaceIndex>& indices,
                 double eps, double max_gap, const std::vector<std::int8_t>* flags) {
    if (!box_inside(mesh.scans[i].bbox, mesh.scans[j].bbox, eps))
        return false;  // cheap: most pairs stop here
    const std::vector<Index> border = flags ? border_faces_by_flags(mesh, i, *flags) : mesh.border_faces(i);
    if (border.empty()) return false;
    const std::vector<Index> only_j{j};
    // Spread out first: a scan that is not inside j usually has a long stretch of border off j, but
    // the faces of one stretch are neighbours in face order, so testing in order may pass many first.
    const std::size_t step = std::max<std::size_t>(1, border.size() / 64);
    for (std::size_t start = 0; start < step; ++start)
        for (std::size_t k = start; k < border.size(); k += step)
            if (!is_redundant(mesh, border[k], indices, only_j, eps, max_gap)) return false;
    return true;
}

// Whether the criterion's quality of a face depends on where its scan's border is (see quality.cpp).
bool depends_on_border(QualityCriterion criterion) {
    return criterion == QualityCriterion::BorderDistance || criterion == QualityCriterion::Default ||
           criterion == QualityCriterion::Confidence;
}

// The quality of scan i's face under face f (of another scan): the closest face of i to f's centre.
// -infinity when i has no face within ε (then f is not redundant on i anyway).
double quality_under(const ZipMesh& mesh, Index f, const spatial::FaceIndex& index_i, double eps,
                     const std::vector<double>& quality) {
    const Triangle& t = mesh.triangles[f];
    const Vec3 centre = (1.0 / 3.0) * (mesh.positions[t[0]] + mesh.positions[t[1]] + mesh.positions[t[2]]);
    const spatial::ClosestPoint c = index_i.closest(centre, eps);
    return c.found() ? quality[c.face] : -std::numeric_limits<double>::infinity();
}

}  // namespace

std::size_t open_seed_holes(ZipMesh& mesh, const std::vector<spatial::FaceIndex>& indices,
                            const std::vector<std::vector<Index>>& overlaps, double eps,
                            const ErosionParams& params, std::vector<double>& quality,
                            std::vector<std::int8_t>& border, const std::vector<double>& max_gap,
                            bool own_vertices) {
    // The flags say where the border is until the first hole is cut.
    bool flags_current = own_vertices;
    std::size_t holes = 0;
    std::vector<std::uint8_t> holed(mesh.scans.size(), 0);
    for (Index i = 0; i < mesh.scans.size() && i < overlaps.size(); ++i)
        for (Index j : overlaps[i]) {
            if (!lies_inside(mesh, i, j, indices, eps, max_gap[i], flags_current ? &border : nullptr))
                continue;
            // j's faces over i: those redundant on i alone (near i's box first, to test few).
            Box3 around = mesh.scans[i].bbox;
            around.min -= Vec3{eps, eps, eps};
            around.max += Vec3{eps, eps, eps};
            const std::vector<Index> only_i{i};
            std::vector<Index> under, inner;
            for (Index f = 0; f < mesh.face_count(); ++f) {
                if (!mesh.alive(f)) continue;
                if (mesh.face_scan[f] == i) inner.push_back(f);
                if (mesh.face_scan[f] == j && face_box(mesh, f).overlaps(around) &&
                    is_redundant(mesh, f, indices, only_i, eps, max_gap[j]))
                    under.push_back(f);
            }
            // Ties go to j: then nothing changes, as for a scan that is not inside another.
            if (under.empty() || !(median_quality(quality, inner) > median_quality(quality, under))) continue;
            // The hole is where i's face is the better one (all of j over i when the quality is one
            // per scan, as with Order or Resolution; with border distance, where i is deeper inside
            // than j's faces are, which are all saturated).
            std::size_t removed = 0;
            for (Index f : under)
                if (quality[f] < quality_under(mesh, f, indices[i], eps, quality)) {
                    mesh.remove_face(f);
                    ++removed;
                }
            if (removed == 0) continue;
            flags_current = false;
            holed[j] = 1;
            ++holes;
        }
    if (holes == 0) return 0;
    border = border_vertices(mesh);
    if (depends_on_border(params.criterion)) {
        const std::vector<double> now = face_quality(mesh, params.criterion, params, eps, border);
        for (Index f = 0; f < mesh.face_count(); ++f)
            if (holed[mesh.face_scan[f]]) quality[f] = now[f];
    }
    return holes;
}

}  // namespace meshzipper::zip
