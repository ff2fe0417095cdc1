// One clipping step: A's border zipped into the group B (refine, then cut and retriangulate).
#include "clipping/clipping.h"

namespace meshzipper::zip {

void clip_group_into(ZipMesh& mesh, const std::vector<std::uint8_t>& group_a, const std::vector<std::uint8_t>& group_b,
                     double eps, const ClipParams& params, ClipReport& report) {
    std::vector<Index> b_faces, a_faces;
    for (Index f = 0; f < mesh.face_count(); ++f) {
        if (!mesh.alive(f)) continue;
        if (group_b[mesh.face_scan[f]]) b_faces.push_back(f);
    }
    if (b_faces.empty()) return;
    // B's faces were changed by the previous steps: index them as they are now.
    const spatial::FaceIndex b_index(mesh, std::move(b_faces));
    ClipTarget target{&b_index, group_b};
    Refinement refinement = refine_border(mesh, group_a, target, eps, params);
    report.extended_ends += extend_dangling_ends(mesh, refinement);

    for (Index f = 0; f < mesh.face_count(); ++f)
        if (mesh.alive(f) && group_a[mesh.face_scan[f]]) a_faces.push_back(f);
    const spatial::FaceIndex a_index(mesh, std::move(a_faces));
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
        if (r.failures[i]) report.cut_failures[std::string(cut_failure_name(static_cast<CutFailure>(i)))] += r.failures[i];
    for (std::size_t i = 0; i < refinement.case_counts.size(); ++i)
        report.refinement_cases[std::string(projection_case_name(static_cast<ProjectionCase>(i)))] +=
            refinement.case_counts[i];
    report.vertex_snaps += refinement.vertex_snaps;
    report.samples_merged += refinement.samples_merged;
    report.unassigned_edges += refinement.unassigned_edges;
}

}  // namespace meshzipper::zip
