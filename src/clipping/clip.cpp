// One clipping step: A's border zipped into the group B (refine, then cut and retriangulate).
#include "clipping/clipping.h"
#include "erosion/erosion.h"

#include <algorithm>
#include <numeric>
#include <optional>
#include <unordered_map>

namespace meshzipper::zip {

void clip_group_into(ZipMesh& mesh, const std::vector<std::uint8_t>& group_a,
                     const std::vector<std::uint8_t>& group_b, double eps, const ClipParams& params,
                     ClipReport& report, const ScanIndices& built) {
    std::vector<Index> b_faces, a_faces;
    bool b_is_built = built.of_scan != nullptr;  // one scan, all of whose alive faces `built` holds
    Index b_scan = kInvalidIndex;
    for (Index f = 0; f < mesh.face_count(); ++f) {
        if (!mesh.alive(f) || !group_b[mesh.face_scan[f]]) continue;
        b_faces.push_back(f);
        if (b_scan == kInvalidIndex) b_scan = mesh.face_scan[f];
        b_is_built &= f < built.face_count && mesh.face_scan[f] == b_scan;
    }
    if (b_faces.empty()) return;
    // B's faces were changed by the previous steps: index them as they are now (unless erosion's index
    // of B's scan holds them all still).
    std::optional<spatial::FaceIndex> b_own;
    if (!b_is_built) b_own.emplace(mesh, std::move(b_faces));
    ClipTarget target{b_is_built ? &(*built.of_scan)[b_scan] : &*b_own, group_b};
    Refinement refinement = refine_border(mesh, group_a, target, eps, params);
    report.extended_ends += extend_dangling_ends(mesh, refinement);

    // A's faces as refinement left them: when A is one scan, erosion's index holds those made before
    // it, and only the faces made since (refinement's) need an index of their own.
    std::vector<Index> a_made;
    bool a_is_built = built.of_scan != nullptr;
    Index a_scan = kInvalidIndex;
    for (Index f = 0; f < mesh.face_count(); ++f) {
        if (!mesh.alive(f) || !group_a[mesh.face_scan[f]]) continue;
        if (a_scan == kInvalidIndex) a_scan = mesh.face_scan[f];
        a_is_built &= mesh.face_scan[f] == a_scan;
        (f < built.face_count ? a_faces : a_made).push_back(f);
    }
    std::optional<spatial::FaceIndex> a_own, a_made_index;
    IndexOfA a_index;
    if (a_is_built && a_scan != kInvalidIndex) {
        a_index.built = &(*built.of_scan)[a_scan];
        if (!a_made.empty()) a_index.made = &a_made_index.emplace(mesh, std::move(a_made));
    } else {
        a_faces.insert(a_faces.end(), a_made.begin(), a_made.end());
        a_index.built = &a_own.emplace(mesh, std::move(a_faces));
    }
    const RetriangulationResult r = retriangulate(mesh, target, refinement, a_index, eps);

    ++report.pairs_clipped;
    report.border_edges += refinement.border_edges;
    report.vertices_inserted += refinement.vertices_inserted;
    report.edges_split_midpoint += refinement.midpoint_splits;
    report.faces_clipped += r.faces_clipped;
    report.faces_discarded += r.faces_discarded;
    report.faces_left_unclipped += r.faces_failed;
    report.triangles_created += r.triangles_created;
    for (std::size_t i = 0; i < r.failures.size(); ++i)
        if (r.failures[i])
            report.cut_failures[std::string(cut_failure_name(static_cast<CutFailure>(i)))] += r.failures[i];
    for (std::size_t i = 0; i < refinement.case_counts.size(); ++i)
        report.refinement_cases[std::string(projection_case_name(static_cast<ProjectionCase>(i)))] +=
            refinement.case_counts[i];
    report.vertex_snaps += refinement.vertex_snaps;
    report.samples_merged += refinement.samples_merged;
    report.unassigned_edges += refinement.unassigned_edges;
}

std::size_t remove_cut_off_pieces(ZipMesh& mesh, double eps, double sample_gap, std::size_t max_faces) {
    // The components, joined through shared vertices (a union-find over the vertices: no fan walks;
    // a piece touching the rest at one vertex only is kept, as part of the rest).
    std::vector<Index> parent(mesh.vertex_count());
    std::iota(parent.begin(), parent.end(), Index{0});
    const auto root = [&](Index v) {
        while (parent[v] != v) v = parent[v] = parent[parent[v]];
        return v;
    };
    const auto unite = [&](Index a, Index b) {
        a = root(a);
        b = root(b);
        if (a != b) parent[std::max(a, b)] = std::min(a, b);
    };
    for (Index f = 0; f < mesh.face_count(); ++f) {
        if (!mesh.alive(f)) continue;
        const Triangle& t = mesh.triangles[f];
        unite(t[0], t[1]);
        unite(t[0], t[2]);
    }
    std::vector<Index> faces_of_root(mesh.vertex_count(), 0);
    for (Index f = 0; f < mesh.face_count(); ++f)
        if (mesh.alive(f)) ++faces_of_root[root(mesh.triangles[f][0])];
    std::unordered_map<Index, std::vector<Index>> small;
    for (Index f = 0; f < mesh.face_count(); ++f)
        if (mesh.alive(f) && faces_of_root[root(mesh.triangles[f][0])] <= max_faces)
            small[root(mesh.triangles[f][0])].push_back(f);
    std::vector<std::vector<Index>> pieces;
    for (auto& [r, faces] : small) pieces.push_back(std::move(faces));
    // In the order of their first face, so that the result does not depend on the hash map.
    std::sort(pieces.begin(), pieces.end(),
              [](const std::vector<Index>& x, const std::vector<Index>& y) { return x.front() < y.front(); });
    if (pieces.empty()) return 0;
    std::vector<std::uint8_t> in_piece(mesh.face_count(), 0);
    for (const std::vector<Index>& piece : pieces)
        for (Index f : piece) in_piece[f] = 1;
    std::vector<Index> rest;
    for (Index f = 0; f < mesh.face_count(); ++f)
        if (mesh.alive(f) && !in_piece[f]) rest.push_back(f);
    if (rest.empty()) return 0;
    const spatial::FaceIndex rest_index(mesh, std::move(rest));
    std::size_t removed = 0;
    for (const std::vector<Index>& piece : pieces) {
        const bool covered = std::all_of(piece.begin(), piece.end(), [&](Index f) {
            const std::vector<Vec3> samples = face_samples(mesh, f, sample_gap);
            return std::all_of(samples.begin(), samples.end(),
                               [&](Vec3 p) { return rest_index.closest(p, eps).found(); });
        });
        if (!covered) continue;
        for (Index f : piece) mesh.remove_face(f);
        removed += piece.size();
    }
    return removed;
}

}  // namespace meshzipper::zip
