// Checkers for the output of the zipperer. Each measures one property of an output mesh `out`
// (a TriangleMesh with vertex_scan / face_scan) against the input scans `in` (world frame) and returns
// a plain struct of figures; each has a gtest AssertionResult wrapper whose failure message prints
// those figures, so that a failing test says how far off the output is, not just that it is.
//
// ε (`eps`) is an absolute length, normally the ε the zipperer used (ZipperReport::epsilon).
// Every checker is deterministic (sampling is seeded). The spatial queries use CGAL's AABB tree,
// built once per mesh (run_all_checks shares one set of trees between all checks); CGAL stays in
// mesh_checks.cpp.
//
// Degenerate faces (zero area, or a repeated index) take no part in the distance queries: they have
// no surface, and CGAL's box tests need a supporting plane. topology_ok counts them.
#pragma once

#include <meshzipper/mesh.h>
#include <meshzipper/scan.h>
#include <meshzipper/types.h>
#include <meshzipper/validation.h>

#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace meshzipper::test {

// ---- 1. Topology ---------------------------------------------------------------------------------

/// Zero non-manifold edges and vertices, zero duplicate and degenerate faces (check_mesh); the
/// message lists every count of check_mesh.
::testing::AssertionResult topology_ok(const TriangleMesh& out);
/// Zero edges whose two faces traverse it the same way (a consistently oriented output).
::testing::AssertionResult orientation_ok(const TriangleMesh& out);
/// check_mesh's counts on one line.
std::string to_string(const MeshCheck& check);

// ---- 2. Boundary ---------------------------------------------------------------------------------

struct BoundaryFigures {
    std::size_t boundary_edges = 0;
    std::size_t loops = 0;
    std::vector<std::size_t> loop_lengths;  ///< edges per loop, longest first
    std::string to_string() const;
};
BoundaryFigures boundary_figures(const TriangleMesh& mesh);
/// Exactly `expected` boundary loops.
::testing::AssertionResult boundary_loops_are(const TriangleMesh& out, std::size_t expected);
/// At most `expected` boundary loops: the zipperer opened no hole beyond those the caller knows of
/// (e.g. the outer border of the union plus the holes of the inputs that no other scan covers).
::testing::AssertionResult no_new_boundary(const TriangleMesh& out, std::size_t expected_loops);

// ---- 3. Seam gaps --------------------------------------------------------------------------------

/// An output boundary edge whose midpoint lies over the interior of another input scan.
struct SeamGap {
    Index face = kInvalidIndex;  ///< the output face of the edge
    int edge = 0;                ///< edge j of that face (corner j to corner j+1)
    Vec3 midpoint;
    Index over_scan = kInvalidIndex;  ///< the input scan under the midpoint
    double distance = 0;              ///< midpoint to that scan
    double border_distance = 0;       ///< that scan's closest point to its own border (> ε)
};

struct SeamGaps {
    double eps = 0;
    std::size_t boundary_edges = 0;
    std::size_t count = 0;  ///< gaps.size()
    double length = 0;      ///< total length of the gap edges
    std::vector<SeamGap> gaps;
    std::string to_string() const;
};

/// Output boundary edges e (of face f) whose midpoint m has, on some input scan t != face_scan[f],
/// a closest point q with |m - q| < ε and q farther than ε from t's own border, and where t continues
/// across e (the point ε beyond m, in f's plane and away from f, is within ε/2 of t too): a border of
/// the output where an input surface goes on, i.e. a crack or hole the zipper left. Edges ending where
/// t ends are not counted, nor edges that merely lie on a scan running alongside them (the rim of a hole
/// at a crease, on another scan's wall). Without face_scan, every scan is a candidate t.
SeamGaps seam_gaps(const TriangleMesh& out, const std::vector<Scan>& in, double eps);
::testing::AssertionResult no_seam_gaps(const TriangleMesh& out, const std::vector<Scan>& in, double eps,
                                        std::size_t allowed = 0);

// ---- 4. Double layers ----------------------------------------------------------------------------

struct DoubleLayerOptions {
    /// A sample counts when another face lies within distance_factor * ε of it...
    double distance_factor = 0.5;
    /// ...facing the same way (dot of the unit face normals above this)...
    double min_normal_dot = 0.5;
    /// ...and that face is not reachable from the sample within geodesic_factor * ε over the mesh
    /// (by a walk between edge-adjacent faces, centroid to centroid, or along the mesh's edges from
    /// the sample's face's corners), nor through edge-adjacent faces that all pass within half that
    /// of the sample (the same sheet around it, however long its faces). So neighbours on the same
    /// sheet never count, and two sheets joined only at a fold count wherever they are more than
    /// about 1.5 ε from the fold.
    double geodesic_factor = 3.0;
    /// Faces bigger than the sample spacing (distance_factor * ε) get a barycentric grid of samples
    /// instead of their centroid alone, at most this many per face.
    std::size_t max_samples_per_face = 400;
};

struct DoubleLayers {
    double eps = 0;
    std::size_t faces = 0;
    std::size_t samples = 0;  ///< samples tested (a face's are tested until one is affected)
    std::size_t affected_faces = 0;
    double face_fraction = 0;  ///< affected_faces / faces
    double total_area = 0;
    double affected_area = 0;  ///< area of the affected faces
    double area_fraction = 0;
    std::vector<Index> affected;  ///< all affected faces, ascending
    std::string to_string() const;
};

/// Places where the output has two layers of surface on top of each other (overlap left unzippered).
DoubleLayers double_layers(const TriangleMesh& out, double eps, const DoubleLayerOptions& options = {});
::testing::AssertionResult no_double_layers(const TriangleMesh& out, double eps, double max_face_fraction = 0,
                                            const DoubleLayerOptions& options = {});

// ---- 5. Distance of the output to the inputs -----------------------------------------------------

struct InputDistance {
    double eps = 0;
    std::size_t vertices = 0;
    double max = 0;
    double mean = 0;
    std::size_t above_eps = 0;  ///< vertices farther than ε from every input surface
    Index worst_vertex = kInvalidIndex;
    std::size_t exact_input_vertices = 0;  ///< vertices that are an input sample (distance 0, not queried)
    std::string to_string() const;
};

/// For every output vertex, the distance to the nearest input surface (all scans' faces).
InputDistance max_distance_to_inputs(const TriangleMesh& out, const std::vector<Scan>& in, double eps);
/// Every output vertex within ε of the inputs.
::testing::AssertionResult close_to_inputs(const TriangleMesh& out, const std::vector<Scan>& in, double eps);

// ---- 6. Coverage ---------------------------------------------------------------------------------

struct CoverageOptions {
    /// Samples drawn, uniform by area over all input faces: samples_per_face times the number of input
    /// faces, at most max_samples. (A face gets its share of the area, rounded at random, so a small face
    /// may get none.)
    double samples_per_face = 1.0;
    std::size_t max_samples = 400000;
    std::uint64_t seed = 1;
};

struct Coverage {
    double eps = 0;
    std::size_t samples = 0;
    std::size_t interior_samples = 0;  ///< samples farther than ε from their scan's own border
    std::size_t covered = 0;           ///< interior samples within ε of the output
    double fraction = 1;               ///< covered / interior_samples (1 when there are none)
    std::vector<std::size_t> per_scan_interior;
    std::vector<std::size_t> per_scan_covered;
    std::vector<Vec3> uncovered_examples;  ///< up to 20
    std::string to_string() const;
};

/// The fraction of the input surface (away from the scans' borders) that the output lies on, within ε.
Coverage coverage(const std::vector<Scan>& in, const TriangleMesh& out, double eps,
                  const CoverageOptions& options = {});
/// coverage >= min_fraction (the issue asks for 99.5 %).
::testing::AssertionResult covers_inputs(const std::vector<Scan>& in, const TriangleMesh& out, double eps,
                                         double min_fraction = 0.995, const CoverageOptions& options = {});

// ---- 7. Self-intersections -----------------------------------------------------------------------

struct SelfIntersections {
    std::size_t pairs = 0;  ///< intersecting face pairs (sharing a vertex or an edge is no intersection)
    /// Of those, pairs that only touch at one point where two distinct vertices sit at the same
    /// position (the two fans of a split non-manifold vertex, e.g. a scan's own bowtie): judged with
    /// that point as a shared corner, they do not intersect. The surface touches itself there.
    std::size_t vertex_contacts = 0;
    std::size_t crossings() const { return pairs - vertex_contacts; }
    std::size_t faces_involved = 0;
    std::size_t skipped_degenerate = 0;             ///< degenerate faces, not tested
    std::vector<std::pair<Index, Index>> examples;  ///< ascending, up to 100000
    std::string to_string() const;
};

/// CGAL Polygon Mesh Processing's self_intersections on a Surface_mesh of `out`. Faces that do not fit a
/// manifold Surface_mesh (non-manifold or inconsistently oriented spots) are tested on their own copy of
/// their vertices, and a pair of them that shares vertices in `out` is judged the way CGAL judges
/// adjacent faces (shared edge: coplanar and overlapping; shared vertex: an opposite edge pierces the
/// other face).
SelfIntersections self_intersections(const TriangleMesh& out);
::testing::AssertionResult no_self_intersections(const TriangleMesh& out);

// ---- 8. Seam quality and preserved samples -------------------------------------------------------

/// Output faces that are not a face of their input scan (face_scan) with the same three corners, bit
/// for bit: the triangles that clipping and retriangulation made. Without face_scan, a face is original
/// when it is a face of any scan.
std::vector<Index> seam_faces(const TriangleMesh& out, const std::vector<Scan>& in);

struct SeamAngles {
    std::size_t faces = 0;
    double min_angle_deg = 0;  ///< smallest over the faces (0 when there are none)
    double threshold_deg = 10;
    double fraction_above = 1;  ///< faces with a minimum angle above threshold_deg (1 when none)
    /// Minimum angles in 10° bins [0,10), [10,20), ..., [50,60] (60 is the most a minimum angle can be).
    std::vector<std::size_t> histogram;
    std::string to_string() const;
};

SeamAngles seam_min_angles(const TriangleMesh& out, const std::vector<Index>& faces,
                           double threshold_deg = 10);

struct SamplePreservation {
    std::size_t input_vertices = 0;
    std::size_t input_found = 0;  ///< input vertices whose position is in the output bit for bit
    std::vector<std::size_t> per_scan_found;
    std::size_t output_vertices = 0;
    std::size_t output_matching = 0;  ///< output vertices equal to a vertex of their vertex_scan
    std::size_t output_new = 0;       ///< output vertices equal to no input vertex: seam vertices
    /// Output vertices equal to a vertex of some input scan, but not of the scan vertex_scan names.
    std::size_t provenance_mismatch = 0;
    std::string to_string() const;
};

/// Exact coordinate matches between output vertices and input samples (a hash map of bit patterns).
SamplePreservation original_samples_preserved(const TriangleMesh& out, const std::vector<Scan>& in);

// ---- 9. Attributes -------------------------------------------------------------------------------

struct AttributeSurvival {
    std::vector<std::string> missing;        ///< input vertex properties the output lacks
    std::vector<std::string> type_mismatch;  ///< "name: uchar -> float"
    std::size_t values_compared = 0;  ///< (vertex, property) pairs of output vertices that are input samples
    std::size_t values_different = 0;
    std::vector<std::string> different;  ///< names with at least one differing value
    bool ok() const { return missing.empty() && type_mismatch.empty() && values_different == 0; }
    std::string to_string() const;
};

/// Every vertex property of every input exists in the output with the same type, and output vertices
/// that are input samples (exact position, in their vertex_scan) carry the input's values exactly.
AttributeSurvival attribute_survival(const TriangleMesh& out, const std::vector<Scan>& in);
::testing::AssertionResult attributes_survive(const TriangleMesh& out, const std::vector<Scan>& in);

// ---- 10. Distance between two meshes -------------------------------------------------------------

struct OneSidedDistance {
    std::size_t samples = 0;
    double mean = 0, rms = 0, max = 0, p95 = 0;
};

struct SymmetricDistance {
    OneSidedDistance a_to_b, b_to_a;
    double hausdorff() const { return a_to_b.max > b_to_a.max ? a_to_b.max : b_to_a.max; }
    std::string to_string() const;
};

struct DistanceOptions {
    std::size_t samples = 200000;  ///< per direction, uniform by area
    std::uint64_t seed = 1;
};

/// Sampled one-sided distances a -> b and b -> a (points on a's faces to b's surface and back): the
/// comparison with Turk & Levoy's bun_zipper.ply.
SymmetricDistance symmetric_distance(const TriangleMesh& a, const TriangleMesh& b,
                                     const DistanceOptions& options = {});

// ---- Figures -------------------------------------------------------------------------------------

/// Prints a measured figure ("[ figure   ] key = value") and records it as a property of the running
/// test, so that it shows in the XML/JSON report beside the pass or fail.
void record(const std::string& key, double value);

// ---- 11. Everything at once ----------------------------------------------------------------------

struct CheckOptions {
    DoubleLayerOptions double_layers;
    CoverageOptions coverage;
    double seam_angle_threshold_deg = 10;
};

struct ZipperChecks {
    double eps = 0;
    MeshCheck mesh;
    BoundaryFigures boundary;
    SeamGaps gaps;
    DoubleLayers layers;
    InputDistance input_distance;
    Coverage cover;
    SelfIntersections intersections;
    std::vector<Index> seam;  ///< seam_faces(out, in)
    SeamAngles angles;        ///< of the seam faces
    SamplePreservation samples;
    AttributeSurvival attributes;
    struct Time {
        std::string check;
        double wall = 0;  ///< seconds
        double cpu = 0;   ///< seconds of processor time (the checks are single-threaded)
    };
    std::vector<Time> times;
    std::string to_string() const;
};

/// All the checks above on one output, sharing the spatial trees.
ZipperChecks run_all_checks(const TriangleMesh& out, const std::vector<Scan>& in, double eps,
                            const CheckOptions& options = {});

/// Thresholds for zipper_output_ok; the defaults are what the issue asks of a correct zippering.
struct Expectations {
    bool topology = true;  ///< topology_ok
    bool oriented = true;  ///< no inconsistently oriented edges
    std::size_t max_seam_gaps = 0;
    double max_double_layer_fraction = 0;  ///< of the faces
    std::size_t max_far_vertices = 0;      ///< vertices farther than ε from the inputs
    double min_coverage = 0.995;
    std::size_t max_self_intersections = 0;
    double min_seam_fraction_above = 0;  ///< of seam faces above the angle threshold (0: not checked)
    bool attributes = true;              ///< attribute_survival().ok()
    std::size_t max_provenance_mismatch = 0;
};

/// Every expectation met; the message is the whole to_string() plus the list of failed expectations.
::testing::AssertionResult zipper_output_ok(const ZipperChecks& checks, const Expectations& expect = {});

}  // namespace meshzipper::test
