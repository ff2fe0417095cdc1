// zipper(): the one call most users need. Merges aligned, partially overlapping scans into one
// conforming triangle mesh that keeps the original samples, by the extended zippering of
// Marras, Ganovelli, Cignoni, Scateni, Scopigno, "Controlled and adaptive mesh zippering" (GRAPP 2010),
// after Turk & Levoy, "Zippered polygon meshes from range images" (SIGGRAPH 1994):
//   preprocess -> erode borders (§2.1) -> refine borders (§2.2.1) -> clip and retriangulate (§2.2.2)
//   -> clean the seam (§2.3) -> compact.
#pragma once

#include <meshzipper/mesh.h>
#include <meshzipper/params.h>
#include <meshzipper/scan.h>
#include <meshzipper/validation.h>

#include <map>
#include <string>
#include <vector>

namespace meshzipper {

struct StageTime {
    std::string stage;
    double seconds = 0;
};

struct ScanSummary {
    std::string name;
    std::size_t input_faces = 0;
    std::size_t faces_after_preprocess = 0;
    std::size_t faces_kept = 0;  ///< original faces of this scan in the output (unclipped)
    double input_area = 0;
    double area_kept = 0;       ///< area of the output faces whose provenance is this scan
    double spacing = 0;         ///< median edge length
    bool overlaps_any = false;  ///< false: the scan was passed through untouched
};

struct PreprocessReport {
    std::size_t split_vertices = 0;
    std::size_t bowtie_wedges_filled = 0;  ///< bowties closed by one new face instead of a split
    std::size_t removed_nonmanifold_edge_faces = 0;
    std::size_t removed_small_component_faces = 0;
    std::size_t removed_small_components = 0;
    std::size_t removed_degenerate_faces = 0;
    std::size_t removed_duplicate_faces = 0;
    std::size_t removed_isolated_vertices = 0;  ///< samples no face uses (kept in nothing)
};

struct ErosionReport {
    std::size_t faces_tested = 0;
    std::size_t faces_removed = 0;
    std::size_t samples_tested = 0;
    /// Faces of the small islands erosion left on other scans, removed after it (not in faces_removed).
    std::size_t island_faces_removed = 0;
    /// Holes opened in a scan over another that lies wholly inside it and wins by the criterion
    /// (their faces are not in faces_removed).
    std::size_t seed_holes_opened = 0;
};

struct ClipReport {
    std::size_t pairs_clipped = 0;
    std::size_t border_edges = 0;
    std::size_t vertices_inserted = 0;     ///< new vertices of refinement (on the other scan's edges)
    std::size_t edges_split_midpoint = 0;  ///< non-adjacent case splits
    std::size_t faces_clipped = 0;         ///< faces of the cut scan that were retriangulated
    std::size_t faces_discarded = 0;       ///< faces of the cut scan under the other one
    std::size_t faces_left_unclipped = 0;  ///< faces whose cut could not be made (kept whole)
    std::size_t triangles_created = 0;
    std::size_t vertex_snaps = 0;      ///< border edges split at a vertex of B they pass through
    std::size_t samples_merged = 0;    ///< A border samples right above a B vertex, merged into it
    std::size_t extended_ends = 0;     ///< A's border ending inside a face of B, joined to a corner
    std::size_t unassigned_edges = 0;  ///< border edges over B left unzipped (too short to split)
    std::map<std::string, std::size_t> refinement_cases;  ///< how often each case of §2.2.1 was met
    std::map<std::string, std::size_t> cut_failures;      ///< why faces were left unclipped
    std::vector<std::string> order;                       ///< "A -> B" per clipping step, in order
};

struct SeamCleaningReport {
    std::size_t seam_faces = 0;
    std::size_t flips = 0;
    std::size_t collapses = 0;         ///< made vertices removed by an edge collapse
    std::size_t samples_removed = 0;   ///< redundant input samples removed by an edge collapse
    std::size_t vertices_relaxed = 0;  ///< moves of made seam vertices in their tangent plane
    /// Fraction of seam triangles with a minimum angle above 10°, before and after cleaning.
    double fraction_above_10deg_before = 0;
    double fraction_above_10deg_after = 0;
    /// Histogram of seam minimum angles in 10° bins [0,10), [10,20), ..., [50,60].
    std::vector<std::size_t> min_angle_histogram_before;
    std::vector<std::size_t> min_angle_histogram_after;
};

/// What the seam repair had to do where clipping could not cut exactly.
struct SeamRepairReport {
    std::size_t holes_filled = 0;
    std::size_t hole_triangles = 0;
    std::size_t holes_left = 0;          ///< seam holes too large to fill, or whose filling failed
    std::size_t fans_removed = 0;        ///< small seam fans detached from a non-manifold vertex
    std::size_t faces_reoriented = 0;    ///< seam faces turned over to agree with the faces around them
    std::size_t vertices_split = 0;      ///< non-manifold vertices given one copy per extra fan
    std::size_t vertices_welded = 0;     ///< clipping's border vertices merged into one a rounding away
    std::size_t borders_joined = 0;      ///< strips joining two scans' borders that ran side by side
    std::size_t join_triangles = 0;      ///< the faces of those strips
    std::size_t duplicates_removed = 0;  ///< made faces that repeated another face's corners
    std::size_t crossings_found = 0;     ///< seam face pairs that crossed the surface before untangling
    std::size_t faces_untangled = 0;     ///< seam faces removed around crossings (their holes refilled)
    std::size_t samples_dropped = 0;     ///< input samples inside such a tangle, left unused (in the overlap)
    std::size_t loose_pieces_removed =
        0;  ///< faces of small pieces left loose on the surface (within ε of it)
};

struct ZipperReport {
    double epsilon = 0;  ///< the ε used, absolute
    double spacing = 0;  ///< median edge length of the inputs
    std::vector<ScanSummary> scans;
    std::vector<std::pair<std::size_t, std::size_t>> overlapping_pairs;
    PreprocessReport preprocess;
    ErosionReport erosion;
    ClipReport clip;
    SeamCleaningReport cleaning;
    SeamRepairReport repair;
    std::vector<StageTime> times;
    MeshCheck output_check;
    std::vector<std::string> warnings;

    /// The report as a JSON document (what `meshzipper merge --report` writes).
    std::string to_json() const;
};

struct ZipperResult {
    TriangleMesh mesh;
    ZipperReport report;
};

/// Zippers the scans into one mesh. Scans must be in one frame (apply_transform, or load_project).
/// Every output vertex and face carries its source scan (vertex_scan, face_scan; seam vertices carry
/// the scan whose border they refine), original samples keep their exact coordinates, and every
/// per-vertex property survives (new seam vertices get interpolated values).
/// \throw InvalidInput for unusable input (no scans, a scan whose transform is not applied, ε <= 0).
ZipperResult zipper(std::vector<Scan> scans, const ZipperParams& params = {});

}  // namespace meshzipper
