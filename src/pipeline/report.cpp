// Criterion names and the JSON form of the zipper report (what `meshzipper merge --report` writes).
#include <meshzipper/params.h>
#include <meshzipper/zipper.h>

#include <nlohmann/json.hpp>

#include <array>
#include <utility>

namespace meshzipper {
namespace {

constexpr std::array<std::pair<QualityCriterion, std::string_view>, 8> kCriteria{{
    {QualityCriterion::Default, "default"},
    {QualityCriterion::Order, "order"},
    {QualityCriterion::ReverseOrder, "reverse-order"},
    {QualityCriterion::BorderDistance, "border-distance"},
    {QualityCriterion::Confidence, "confidence"},
    {QualityCriterion::ViewAngle, "view-angle"},
    {QualityCriterion::AspectRatio, "aspect-ratio"},
    {QualityCriterion::Resolution, "resolution"},
}};

nlohmann::json check_json(const MeshCheck& c) {
    return {{"vertices", c.vertices},
            {"faces", c.faces},
            {"unreferenced_vertices", c.unreferenced_vertices},
            {"median_edge", c.median_edge},
            {"boundary_edges", c.boundary_edges},
            {"boundary_loops", c.boundary_loops},
            {"connected_components", c.connected_components},
            {"non_manifold_edges", c.non_manifold_edges},
            {"non_manifold_vertices", c.non_manifold_vertices},
            {"duplicate_faces", c.duplicate_faces},
            {"degenerate_faces", c.degenerate_faces},
            {"inconsistent_orientation_edges", c.inconsistent_orientation_edges},
            {"bbox_min", {c.bbox.min.x, c.bbox.min.y, c.bbox.min.z}},
            {"bbox_max", {c.bbox.max.x, c.bbox.max.y, c.bbox.max.z}}};
}

}  // namespace

std::string_view criterion_name(QualityCriterion c) {
    for (const auto& [value, name] : kCriteria)
        if (value == c) return name;
    return "?";
}

std::optional<QualityCriterion> parse_criterion(std::string_view name) {
    for (const auto& [value, n] : kCriteria)
        if (n == name) return value;
    return std::nullopt;
}

bool criterion_depends_on_order(QualityCriterion c) {
    return c == QualityCriterion::Order || c == QualityCriterion::ReverseOrder;
}

std::string ZipperReport::to_json() const {
    nlohmann::json j;
    j["epsilon"] = epsilon;
    j["spacing"] = spacing;
    nlohmann::json times_json = nlohmann::json::object();
    double total = 0;
    for (const StageTime& t : times) {
        times_json[t.stage] = t.seconds;
        total += t.seconds;
    }
    times_json["total"] = total;
    j["seconds"] = times_json;
    for (const ScanSummary& s : scans)
        j["scans"].push_back({{"name", s.name},
                              {"input_faces", s.input_faces},
                              {"faces_after_preprocess", s.faces_after_preprocess},
                              {"original_faces_kept", s.faces_kept},
                              {"input_area", s.input_area},
                              {"area_kept", s.area_kept},
                              {"spacing", s.spacing},
                              {"overlaps_any", s.overlaps_any}});
    j["overlapping_pairs"] = overlapping_pairs;
    j["preprocess"] = {{"split_vertices", preprocess.split_vertices},
                       {"bowtie_wedges_filled", preprocess.bowtie_wedges_filled},
                       {"removed_nonmanifold_edge_faces", preprocess.removed_nonmanifold_edge_faces},
                       {"removed_small_components", preprocess.removed_small_components},
                       {"removed_small_component_faces", preprocess.removed_small_component_faces},
                       {"removed_degenerate_faces", preprocess.removed_degenerate_faces},
                       {"removed_duplicate_faces", preprocess.removed_duplicate_faces},
                       {"removed_isolated_vertices", preprocess.removed_isolated_vertices}};
    j["erosion"] = {{"faces_tested", erosion.faces_tested},
                    {"faces_removed", erosion.faces_removed},
                    {"samples_tested", erosion.samples_tested},
                    {"island_faces_removed", erosion.island_faces_removed},
                    {"seed_holes_opened", erosion.seed_holes_opened}};
    j["clipping"] = {{"order", clip.order},
                     {"pairs_clipped", clip.pairs_clipped},
                     {"border_edges", clip.border_edges},
                     {"vertices_inserted", clip.vertices_inserted},
                     {"edges_split_midpoint", clip.edges_split_midpoint},
                     {"faces_clipped", clip.faces_clipped},
                     {"faces_discarded", clip.faces_discarded},
                     {"faces_left_unclipped", clip.faces_left_unclipped},
                     {"triangles_created", clip.triangles_created},
                     {"vertex_snaps", clip.vertex_snaps},
                     {"samples_merged", clip.samples_merged},
                     {"extended_ends", clip.extended_ends},
                     {"unassigned_edges", clip.unassigned_edges},
                     {"refinement_cases", clip.refinement_cases},
                     {"cut_failures", clip.cut_failures}};
    j["cleaning"] = {{"seam_faces", cleaning.seam_faces},
                     {"flips", cleaning.flips},
                     {"collapses", cleaning.collapses},
                     {"samples_removed", cleaning.samples_removed},
                     {"vertices_relaxed", cleaning.vertices_relaxed},
                     {"fraction_min_angle_above_10deg_before", cleaning.fraction_above_10deg_before},
                     {"fraction_min_angle_above_10deg_after", cleaning.fraction_above_10deg_after},
                     {"min_angle_histogram_before", cleaning.min_angle_histogram_before},
                     {"min_angle_histogram_after", cleaning.min_angle_histogram_after}};
    j["repair"] = {{"holes_filled", repair.holes_filled},
                   {"hole_triangles", repair.hole_triangles},
                   {"holes_left", repair.holes_left},
                   {"fans_removed", repair.fans_removed},
                   {"faces_reoriented", repair.faces_reoriented},
                   {"vertices_split", repair.vertices_split},
                   {"vertices_welded", repair.vertices_welded},
                   {"borders_joined", repair.borders_joined},
                   {"join_triangles", repair.join_triangles},
                   {"duplicates_removed", repair.duplicates_removed},
                   {"crossings_found", repair.crossings_found},
                   {"faces_untangled", repair.faces_untangled},
                   {"samples_dropped", repair.samples_dropped},
                   {"loose_pieces_removed", repair.loose_pieces_removed}};
    j["output"] = check_json(output_check);
    j["warnings"] = warnings;
    return j.dump(2);
}

}  // namespace meshzipper
