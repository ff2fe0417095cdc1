// End-to-end tests of meshzipper::zipper() on the real Stanford bunny scans (issue 3): the pair
// bun000 + bun045, and all ten scans through bun.conf, measured with the checkers of
// tests/support/mesh_checks.h against the inputs, and compared with Turk & Levoy's bun_zipper.ply.
//
// The pipeline does not yet meet every target of the issue on the real scans. Where it does not, the
// bound sits just above today's measured figure and the line is marked "TARGET (issue 3)"; every
// figure is printed (and recorded as a test property), so a regression fails and the gap stays
// visible. Where the target is met, it is asserted exactly.
//
// Each fixture zips (and checks) once per process and every test of it reads that one result. Note that
// ctest runs each discovered gtest in its own process, so there the pair is zipped once per pair test;
// the ten-scan merge therefore is one test with one EXPECT per property.
#include "support/mesh_checks.h"
#include "support/test_data.h"

#include <meshzipper/io.h>
#include <meshzipper/params.h>
#include <meshzipper/validation.h>
#include <meshzipper/zipper.h>

#include <gtest/gtest.h>

#include <chrono>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

namespace meshzipper {
namespace {

using test::record;

struct Zipped {
    std::vector<Scan> in;
    ZipperResult result;
    test::ZipperChecks checks;
    test::SymmetricDistance to_reference;
    double zip_seconds = 0;

    const ZipperReport& report() const { return result.report; }
    const TriangleMesh& mesh() const { return result.mesh; }
    double eps() const { return result.report.epsilon; }
};

std::unique_ptr<Zipped> zip_bunny(const std::vector<std::string>& names) {
    auto z = std::make_unique<Zipped>();
    using Clock = std::chrono::steady_clock;
    const auto seconds_since = [](Clock::time_point t) {
        return std::chrono::duration<double>(Clock::now() - t).count();
    };
    const auto t_load = Clock::now();
    std::vector<Scan> all = load_project(test::bunny_conf());
    const double load_seconds = seconds_since(t_load);
    if (names.empty()) {
        z->in = std::move(all);
    } else {
        for (const std::string& n : names)
            for (Scan& s : all)
                if (s.name == n) z->in.push_back(std::move(s));
    }
    if (z->in.size() != (names.empty() ? 10u : names.size())) {
        ADD_FAILURE() << "bun.conf did not give the scans asked for (" << z->in.size() << ")";
        return z;
    }
    const auto t0 = Clock::now();
    z->result = zipper(z->in, ZipperParams{});
    z->zip_seconds = seconds_since(t0);
    const auto t_checks = Clock::now();
    z->checks = test::run_all_checks(z->result.mesh, z->in, z->result.report.epsilon);
    const double check_seconds = seconds_since(t_checks);
    const auto t_reference = Clock::now();
    z->to_reference = test::symmetric_distance(z->result.mesh, read_mesh(test::bunny_reference()));
    const double reference_seconds = seconds_since(t_reference);
    std::cout << "  wall seconds: load_project " << load_seconds << ", zipper " << z->zip_seconds
              << ", checks " << check_seconds << ", distance to bun_zipper.ply " << reference_seconds << '\n';
    std::cout << z->checks.to_string() << '\n'
              << "  to bun_zipper.ply: " << z->to_reference.to_string() << '\n'
              << "  zipper(): " << z->zip_seconds << " s; stages:";
    for (const StageTime& t : z->report().times) std::cout << ' ' << t.stage << ' ' << t.seconds;
    std::cout << '\n';
    const SeamRepairReport& rep = z->report().repair;
    std::cout << "  preprocess: " << z->report().preprocess.bowtie_wedges_filled << " bowtie wedges filled, "
              << z->report().preprocess.split_vertices
              << " bowtie vertices split; untangle: " << rep.faces_untangled << " faces remade, "
              << rep.fans_removed << " fans removed, " << rep.holes_left << " seam holes left; "
              << rep.borders_joined << " border strips joined (" << rep.join_triangles << " faces)\n";
    for (const std::string& w : z->report().warnings) std::cout << "  warning: " << w << '\n';
    return z;
}

// ---- bun000 + bun045 -------------------------------------------------------------------------------

class StanfordZipper : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        if (!pair_) pair_ = zip_bunny({"bun000.ply", "bun045.ply"});
    }
    static void TearDownTestSuite() { pair_.reset(); }
    void SetUp() override {
        ASSERT_TRUE(pair_);
        ASSERT_EQ(pair_->in.size(), 2u);
        ASSERT_GT(pair_->mesh().triangles.size(), 0u);
    }
    static const Zipped& pair() { return *pair_; }
    static const test::ZipperChecks& checks() { return pair_->checks; }
    /// The whole set of figures, for failure messages.
    static std::string all() { return pair_->checks.to_string(); }
    static inline std::unique_ptr<Zipped> pair_;
};

TEST_F(StanfordZipper, PairBun000Bun045IsManifoldWithoutDuplicateOrDegenerateFaces) {
    const MeshCheck& m = checks().mesh;
    EXPECT_EQ(m.non_manifold_edges, 0u) << all();
    EXPECT_EQ(m.non_manifold_vertices, 0u) << all();
    EXPECT_EQ(m.duplicate_faces, 0u) << all();
    EXPECT_EQ(m.degenerate_faces, 0u) << all();
    // The report's own check of the output agrees with the checker's.
    EXPECT_EQ(pair().report().output_check.non_manifold_edges, m.non_manifold_edges);
    EXPECT_EQ(pair().report().output_check.faces, m.faces);
}

TEST_F(StanfordZipper, PairBun000Bun045IsConsistentlyOriented) {
    const std::size_t n = checks().mesh.inconsistent_orientation_edges;
    record("pair_inconsistent_orientation_edges", double(n));
    // Met: 0 inconsistently oriented edges, and orient_seam_faces turns no face over (1 edge, where
    // the seam joined the two sheets with opposite sides, before clipping kept the pieces of B on
    // the right of A's directed border always, also where that border runs along an edge of B).
    EXPECT_EQ(n, 0u) << all();
}

TEST_F(StanfordZipper, PairBun000Bun045HasNoSeamGap) {
    const test::SeamGaps& g = checks().gaps;
    record("pair_seam_gap_edges", double(g.count));
    record("pair_boundary_edges", double(g.boundary_edges));
    record("pair_seam_gap_length", g.length);
    // Met: no seam gap (0 of 2040 boundary edges over another scan's interior; 3 before untangling
    // closed the seam holes repair had left, 157 before repair welded clipping's near-coincident
    // border vertices and refilled the seam's tangles).
    EXPECT_EQ(g.count, 0u) << all();
}

TEST_F(StanfordZipper, PairBun000Bun045HasNoDoubleLayer) {
    const test::DoubleLayers& d = checks().layers;
    record("pair_double_layer_face_fraction", d.face_fraction);
    // Met: no double layer (0 faces; 21 of 102511, 0.020 %, before preprocessing closed bowtie wedges
    // instead of splitting them: 9 faces of bun045 on both sides of the notch a split bowtie left
    // where one copy lost its fan, and 12 seam faces near (-0.061, 0.154, 0.030) beyond the tip of a
    // bun045 face whose apex was a split bowtie's copy; before that, 48).
    EXPECT_EQ(d.affected_faces, 0u) << all();
}

TEST_F(StanfordZipper, PairBun000Bun045StaysWithinEpsilonOfInputs) {
    const test::InputDistance& d = checks().input_distance;
    record("pair_max_distance_to_inputs", d.max);
    record("pair_epsilon", pair().eps());
    EXPECT_EQ(d.above_eps, 0u) << all();
    EXPECT_LE(d.max, pair().eps()) << all();
}

TEST_F(StanfordZipper, PairBun000Bun045CoversInputs) {
    const test::Coverage& c = checks().cover;
    record("pair_coverage", c.fraction);
    EXPECT_GT(c.interior_samples, 10000u) << all();
    EXPECT_GE(c.fraction, 0.995) << all();
}

TEST_F(StanfordZipper, PairBun000Bun045HasNoSelfIntersection) {
    const test::SelfIntersections& s = checks().intersections;
    record("pair_self_intersecting_pairs", double(s.pairs));
    record("pair_crossing_pairs", double(s.crossings()));
    record("pair_split_vertex_contacts", double(s.vertex_contacts));
    // Met: no self-intersection, 0 pairs CGAL reports (42 before untangling ended regions at the scans'
    // borders and removed the fans that touch the surface at a split bowtie: 9 crossing and 33
    // touching; 85 before the seam was untangled at all).
    EXPECT_EQ(s.crossings(), 0u) << all();
    EXPECT_EQ(s.pairs, 0u) << all();
}

TEST_F(StanfordZipper, PairBun000Bun045SeamTrianglesAreWellShaped) {
    const test::SeamAngles& a = checks().angles;
    record("pair_seam_faces", double(a.faces));
    record("pair_seam_fraction_above_10deg", a.fraction_above);
    record("pair_report_fraction_above_10deg_after", pair().report().cleaning.fraction_above_10deg_after);
    record("pair_samples_removed_by_cleaning", double(pair().report().cleaning.samples_removed));
    EXPECT_GT(a.faces, 0u) << all();
    // Met: >= 99 % of the seam triangles with a minimum angle above 10° after cleaning; measured
    // today: 99.64 % of 9285 (99.42 % before cleaning removed clusters of made vertices, 99.04 % of
    // 9493 before the last cleaning after untangling, 97.4 % before
    // cleaning removed redundant samples, 95.6 % before the made vertices were relaxed).
    EXPECT_GE(a.fraction_above, 0.99) << all();
}

TEST_F(StanfordZipper, PairBun000Bun045KeepsSamplesAttributesAndProvenance) {
    const TriangleMesh& out = pair().mesh();
    EXPECT_EQ(out.vertex_scan.size(), out.positions.size());
    EXPECT_EQ(out.face_scan.size(), out.triangles.size());
    const test::SamplePreservation& s = checks().samples;
    EXPECT_EQ(s.provenance_mismatch, 0u) << all();
    EXPECT_EQ(s.output_matching + s.output_new, s.output_vertices) << all();
    EXPECT_TRUE(checks().attributes.ok()) << all();
    // Both scans contribute most of their samples (they overlap by about a third).
    ASSERT_EQ(s.per_scan_found.size(), 2u);
    for (std::size_t i = 0; i < 2; ++i)
        EXPECT_GT(double(s.per_scan_found[i]), 0.5 * double(pair().in[i].mesh.positions.size()))
            << pair().in[i].name;
}

// Turk & Levoy's zippered bunny is the reference: the figures are printed. The pair covers only part of
// it, so only the direction output -> reference is bounded: our mesh lies on the bunny, within ε.
TEST_F(StanfordZipper, PairBun000Bun045ReportsDistanceToTurkLevoyZipper) {
    const test::SymmetricDistance& d = pair().to_reference;
    record("pair_to_bun_zipper_mean", d.a_to_b.mean);
    record("pair_to_bun_zipper_p95", d.a_to_b.p95);
    record("pair_to_bun_zipper_max", d.a_to_b.max);
    record("bun_zipper_to_pair_mean", d.b_to_a.mean);
    record("bun_zipper_to_pair_max", d.b_to_a.max);
    std::cout << d.to_string() << '\n';
    EXPECT_GT(d.a_to_b.samples, 0u);
    EXPECT_LT(d.a_to_b.p95, pair().eps()) << d.to_string();
}

// Speed is shown by bench/ (pipeline_bench, run_pipeline_bench.sh), not asserted here: a shared
// machine's timings say nothing about the code. The figures are recorded with the others.
TEST_F(StanfordZipper, PairBun000Bun045RecordsStageTimes) {
    record("pair_zip_seconds", pair().zip_seconds);
    for (const StageTime& t : pair().report().times) record("pair_stage_seconds_" + t.stage, t.seconds);
    std::vector<std::string> stages;
    for (const StageTime& t : pair().report().times) {
        stages.push_back(t.stage);
        EXPECT_GE(t.seconds, 0.0) << t.stage;
    }
    EXPECT_EQ(stages, (std::vector<std::string>{"preprocess", "index", "erosion", "clipping", "repair",
                                                "cleaning", "untangle", "output"}));
}

// The same input twice gives the same mesh, bit for bit: an earlier build differed by a few faces
// between runs (a ring summed in hash-set order), and the BVHs are built on several threads, so ties
// must not depend on the build. The second zip uses two worker threads whatever the machine has.
TEST_F(StanfordZipper, PairBun000Bun045IsReproducible) {
    ZipperParams params;
    params.threads = 2;
    const ZipperResult again = zipper(pair().in, params);
    const TriangleMesh& a = pair().mesh();
    const TriangleMesh& b = again.mesh;
    ASSERT_EQ(a.positions.size(), b.positions.size());
    ASSERT_EQ(a.triangles.size(), b.triangles.size());
    std::size_t positions_differ = 0, triangles_differ = 0;
    for (std::size_t i = 0; i < a.positions.size(); ++i)
        positions_differ += (a.positions[i].x != b.positions[i].x || a.positions[i].y != b.positions[i].y ||
                             a.positions[i].z != b.positions[i].z)
                                ? 1
                                : 0;
    for (std::size_t i = 0; i < a.triangles.size(); ++i) triangles_differ += a.triangles[i] != b.triangles[i];
    EXPECT_EQ(positions_differ, 0u);
    EXPECT_EQ(triangles_differ, 0u);
    EXPECT_EQ(a.vertex_scan, b.vertex_scan);
    EXPECT_EQ(a.face_scan, b.face_scan);
}

// ---- bun000 + bun045 under every other criterion ----------------------------------------------------

// Users pick the criterion by name (`meshzipper merge --criterion`, listed by --help), so each must give
// a mesh that passes the checks, not only the default one. The scans are loaded once per
// process; each criterion zips the pair once (about 0.5 s) and runs the checks once.
struct CriterionCase {
    QualityCriterion criterion;
    /// Today's figures where a criterion does not yet meet the target of 0 (TARGET (issue 3)).
    std::size_t double_layer_faces = 0;
    std::size_t self_intersecting_pairs = 0;
};

class StanfordZipperCriterion : public ::testing::TestWithParam<CriterionCase> {
protected:
    static const std::vector<Scan>& pair_scans() {
        static const std::vector<Scan> scans = [] {
            std::vector<Scan> all = load_project(test::bunny_conf());
            std::vector<Scan> pair;
            for (const char* n : {"bun000.ply", "bun045.ply"})
                for (Scan& s : all)
                    if (s.name == n) pair.push_back(std::move(s));
            return pair;
        }();
        return scans;
    }
};

TEST_P(StanfordZipperCriterion, PairBun000Bun045PassesChecks) {
    const CriterionCase& want = GetParam();
    const std::string name(criterion_name(want.criterion));
    const std::vector<Scan>& in = pair_scans();
    ASSERT_EQ(in.size(), 2u);
    ZipperParams params;
    params.erosion.criterion = want.criterion;
    const ZipperResult result = zipper(in, params);
    ASSERT_GT(result.mesh.triangles.size(), 0u);
    const test::ZipperChecks c = test::run_all_checks(result.mesh, in, result.report.epsilon);
    std::cout << "criterion " << name << ":\n" << c.to_string() << '\n';
    const std::string all = "criterion " + name + " (figures above)";
    record("pair_" + name + "_double_layer_faces", double(c.layers.affected_faces));
    record("pair_" + name + "_self_intersecting_pairs", double(c.intersections.pairs));
    record("pair_" + name + "_seam_gap_edges", double(c.gaps.count));
    record("pair_" + name + "_seam_fraction_above_10deg", c.angles.fraction_above);
    record("pair_" + name + "_components", double(c.mesh.connected_components));

    EXPECT_EQ(c.mesh.non_manifold_edges, 0u) << all;
    EXPECT_EQ(c.mesh.non_manifold_vertices, 0u) << all;
    EXPECT_EQ(c.mesh.duplicate_faces, 0u) << all;
    EXPECT_EQ(c.mesh.degenerate_faces, 0u) << all;
    EXPECT_EQ(c.mesh.inconsistent_orientation_edges, 0u) << all;
    EXPECT_EQ(c.gaps.count, 0u) << all;
    EXPECT_LE(c.layers.affected_faces, want.double_layer_faces) << all;  // TARGET (issue 3): 0, see the table
    EXPECT_EQ(c.input_distance.above_eps, 0u) << all;
    EXPECT_LE(c.input_distance.max, result.report.epsilon) << all;
    EXPECT_GE(c.cover.fraction, 0.995) << all;
    EXPECT_LE(c.intersections.pairs, want.self_intersecting_pairs) << all;  // TARGET (issue 3): 0
    EXPECT_GT(c.angles.faces, 0u) << all;
    EXPECT_GE(c.angles.fraction_above, 0.99) << all;
    EXPECT_EQ(c.samples.provenance_mismatch, 0u) << all;
    EXPECT_EQ(c.samples.output_matching + c.samples.output_new, c.samples.output_vertices) << all;
    EXPECT_TRUE(c.attributes.ok()) << all;
    // Both scans contribute.
    for (const ScanSummary& s : result.report.scans) EXPECT_GT(s.area_kept, 0.0) << s.name;
}

// Measured today: every criterion meets every check (confidence gives the default's mesh: the bunny
// scans carry no confidence). No double layer under any (before zipper() removed the pieces
// that the cuts leave loose on the surface: reverse-order and resolution 105 faces, view-angle 34,
// aspect-ratio 23).
INSTANTIATE_TEST_SUITE_P(
    EveryCriterion, StanfordZipperCriterion,
    ::testing::Values(CriterionCase{QualityCriterion::Order},
                      // 0 self-intersections (the same mesh as resolution: bun045 is the finer scan); 1
                      // crossing pair until untangling took the face a region's removal left alone.
                      CriterionCase{QualityCriterion::ReverseOrder, 0, 0},
                      CriterionCase{QualityCriterion::BorderDistance},
                      CriterionCase{QualityCriterion::Confidence}, CriterionCase{QualityCriterion::ViewAngle},
                      CriterionCase{QualityCriterion::AspectRatio},
                      // 0 self-intersections, as reverse-order.
                      CriterionCase{QualityCriterion::Resolution, 0, 0}),
    [](const ::testing::TestParamInfo<CriterionCase>& param) {
        std::string n(criterion_name(param.param.criterion));
        for (char& ch : n)
            if (ch == '-') ch = '_';
        return n;
    });

// ---- all ten scans through bun.conf ----------------------------------------------------------------

// One test, one zip: the merge of all ten takes tens of seconds today, and ctest would repeat it for
// every test of a fixture. Each property still has its own EXPECT.
TEST(StanfordZipperAllTen, AllTenScansThroughBunConfPassChecks) {
    const std::unique_ptr<Zipped> z = zip_bunny({});
    ASSERT_EQ(z->in.size(), 10u);
    const test::ZipperChecks& c = z->checks;
    const std::string all = c.to_string();
    record("ten_faces", double(c.mesh.faces));
    record("ten_zip_seconds", z->zip_seconds);
    record("ten_duplicate_faces", double(c.mesh.duplicate_faces));
    record("ten_degenerate_faces", double(c.mesh.degenerate_faces));
    record("ten_inconsistent_orientation_edges", double(c.mesh.inconsistent_orientation_edges));
    record("ten_seam_gap_edges", double(c.gaps.count));
    record("ten_boundary_edges", double(c.gaps.boundary_edges));
    record("ten_double_layer_face_fraction", c.layers.face_fraction);
    record("ten_max_distance_to_inputs", c.input_distance.max);
    record("ten_epsilon", z->eps());
    record("ten_coverage", c.cover.fraction);
    record("ten_self_intersecting_pairs", double(c.intersections.pairs));
    record("ten_crossing_pairs", double(c.intersections.crossings()));
    record("ten_seam_fraction_above_10deg", c.angles.fraction_above);
    record("ten_to_bun_zipper_mean", z->to_reference.a_to_b.mean);
    record("ten_to_bun_zipper_max", z->to_reference.a_to_b.max);
    record("bun_zipper_to_ten_mean", z->to_reference.b_to_a.mean);
    record("bun_zipper_to_ten_max", z->to_reference.b_to_a.max);
    record("ten_to_bun_zipper_hausdorff", z->to_reference.hausdorff());

    // Topology.
    EXPECT_EQ(c.mesh.non_manifold_edges, 0u) << all;
    EXPECT_EQ(c.mesh.non_manifold_vertices, 0u) << all;
    // Met today: 0 duplicate faces.
    EXPECT_EQ(c.mesh.duplicate_faces, 0u) << all;
    // Met today: 0 degenerate faces (1 before untangling remade the seam's tangles).
    EXPECT_EQ(c.mesh.degenerate_faces, 0u) << all;
    // Met: a consistently oriented mesh, and orient_seam_faces turns no face over (30 inconsistent
    // edges before clipping kept the pieces of B on the right of A's directed border always instead
    // of reading the side from two face normals, and also where that border runs along an edge of B;
    // 36 before untangling remade the tangles left as one region; 61 before orient_seam_faces
    // reversed the small seam groups read the wrong way round; 66 before untangling tried a third
    // ring; 126).
    EXPECT_EQ(c.mesh.inconsistent_orientation_edges, 0u) << all;
    // Met: no seam gap (0 of 635 boundary edges; 4 of 658 before erosion dropped lone faces within ε of
    // another scan and untangling lone seam faces: 3 were the edges of a lone bun045 face; 97 of 894 before
    // clipping read the covered side as above; 105 before untangling checked every patch against
    // everything near it; 252 before untangling closed the seam holes repair had left; 2002 of 4754 before
    // repair).
    EXPECT_EQ(c.gaps.count, 0u) << all;
    // Met: no double layer (102 of 326597 faces, 0.031 %, before the second untangling, which remakes the
    // regions around seam faces lying over another sheet, ran whenever a scan was clipped into a group
    // with a seam: those were folds where three or four scans meet, near (-0.071, 0.070, -0.006) and
    // (-0.009, 0.035, -0.025); 142 of 327488, 0.043 %, before repair joined the borders that run side by
    // side within ε: 40 of them were the chin and ear_back border strips at the open bottom, 0.3-0.9 ε
    // apart and never zipped; 148, 0.045 %, before clipping discarded the seam faces of the group under
    // a scan that are joined to the faces it cuts only at a corner; 228, 0.070 %, before erosion dropped
    // lone faces within ε of another scan and untangling lone seam faces; 307, 0.093 %, before clipping
    // read the covered side as above; 0.156 % before untangling checked every patch against everything
    // near it, 0.171 % before it remade the tangles left as one region and removed touching fans with the
    // faces around; 675, 0.204 %, on the double-layers branch before the merge; 0.218 % before the check
    // saw one sheet through long faces).
    EXPECT_EQ(c.layers.affected_faces, 0u) << all;
    // Met: every output vertex within ε of an input.
    EXPECT_EQ(c.input_distance.above_eps, 0u) << all;
    EXPECT_LE(c.input_distance.max, z->eps()) << all;
    // Met: >= 99.5 % of the input surface away from the borders within ε of the output.
    EXPECT_GE(c.cover.fraction, 0.995) << all;
    // Met today: no self-intersection (1 crossing pair CGAL reported, of input faces of two scans beside
    // the seam, before untangling looked for those too; 8, all crossing, before clipping read the covered
    // side as above, most between input faces of two scans or of seam faces where every remade region
    // still crosses; 12 before untangling checked every patch
    // against everything near it, 3 of them of an input face with a patch; 203: 98 crossing and 105
    // touching at a vertex split into two copies, before untangling remade the tangles that pair by
    // pair it could not as one region, walked borders across faces oriented against the rim, and
    // removed the touching fans it could not alone with the faces around them;
    // 313: 208 and 105, before untangling remade a third vertex ring around a crossing it could not
    // remake with two; 151 before the fans that the last split leaves touching were remade away; 550:
    // 260 and 290, before untangling ended regions at the scans' borders, closed pinched holes as two
    // and removed fans touching at a point; 2222 before the seam was untangled at all).
    EXPECT_EQ(c.intersections.crossings(), 0u) << all;
    EXPECT_EQ(c.intersections.pairs, 0u) << all;
    // Met: >= 99 % of seam triangles above 10°; measured today: 99.51 % (99.59 % before erosion let cells on
    // a common border of two scans go; 99.56 % earlier; 99.33 % before cleaning removed
    // clusters of made vertices; 99.29 % before refinement zipped a
    // coarse corner edge running on over a finer scan; 99.20 % before erosion dropped lone faces within ε of
    // another scan; 99.02 % before clipping read the covered side as above; 98.4 % before the last cleaning
    // after untangling, which also removes vertices with their stars triangulated anew; 98.3 % before
    // untangling tried a third ring; 96.9 % before cleaning removed redundant samples, 93.8 % before the made
    // vertices were relaxed).
    EXPECT_GE(c.angles.fraction_above, 0.99) << all;
    // Provenance, samples, attributes.
    EXPECT_EQ(z->mesh().vertex_scan.size(), z->mesh().positions.size());
    EXPECT_EQ(z->mesh().face_scan.size(), z->mesh().triangles.size());
    EXPECT_EQ(c.samples.provenance_mismatch, 0u) << all;
    EXPECT_EQ(c.samples.output_matching + c.samples.output_new, c.samples.output_vertices) << all;
    EXPECT_TRUE(c.attributes.ok()) << all;
    // Every scan contributes.
    for (const ScanSummary& s : z->report().scans) EXPECT_GT(s.area_kept, 0.0) << s.name;
    // The reference: both directions are printed; ours lies on the bunny (within ε almost everywhere),
    // and Turk & Levoy's covers the same object, so the bulk of it is near ours too.
    EXPECT_LT(z->to_reference.a_to_b.p95, z->eps()) << z->to_reference.to_string();
    EXPECT_LT(z->to_reference.b_to_a.p95, z->eps()) << z->to_reference.to_string();
    record("ten_zip_seconds", z->zip_seconds);  // speed: see bench/
}

}  // namespace
}  // namespace meshzipper
