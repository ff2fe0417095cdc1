// One clipping step: A's border zipped into the group B (refine, then cut and retriangulate).
#include "clipping/clipping.h"

#include <optional>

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

}  // namespace meshzipper::zip
