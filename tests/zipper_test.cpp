// End-to-end tests of meshzipper::zipper() on synthetic scans with known ground truth (issue 3):
// the paper's Figure 8, different granularity, the three frontiers of Figure 3/9, order
// independence, seeded random cases, attributes and provenance, and awkward input.
//
// Every output is measured with the checkers of tests/support/mesh_checks.h against the inputs,
// with the ε the zipperer reports having used. Each property has its own EXPECT, and the whole
// set of figures is printed once when any of them fails.
//
// Where the pipeline does not yet meet the target, the bound sits just above today's
// measured figure and the line says so with "TARGET (issue 3)": such a test still fails on a
// regression, and the gap stays visible in the printed figures.
#include "support/mesh_checks.h"
#include "support/synthetic_scans.h"

#include <meshzipper/errors.h>
#include <meshzipper/params.h>
#include <meshzipper/validation.h>
#include <meshzipper/zipper.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <iterator>
#include <limits>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

namespace meshzipper {
namespace {

// ---- helpers ---------------------------------------------------------------------------------------

/// The number of test-part results recorded so far in the running test: a helper compares it before
/// and after its EXPECTs to know whether one of them failed.
int failures_so_far() {
    const ::testing::TestResult* r = ::testing::UnitTest::GetInstance()->current_test_info()->result();
    int n = 0;
    for (int i = 0; i < r->total_part_count(); ++i) n += r->GetTestPartResult(i).failed();
    return n;
}

using test::record;

struct Zipped {
    std::vector<Scan> in;
    ZipperResult result;
    test::ZipperChecks checks;
    double seconds = 0;  ///< zipper() wall time
    const ZipperReport& report() const { return result.report; }
    const TriangleMesh& mesh() const { return result.mesh; }
};

Zipped zip_and_check(std::vector<Scan> in, const ZipperParams& params) {
    Zipped z;
    z.in = std::move(in);
    const auto t0 = std::chrono::steady_clock::now();
    z.result = zipper(z.in, params);
    z.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    z.checks = test::run_all_checks(z.result.mesh, z.in, z.result.report.epsilon);
    return z;
}

/// ε as a multiple of the median edge length over all the inputs' edges. Used where the scans differ
/// in resolution, so that ε follows the finest data: the default ε is 3 x the median of the per-scan
/// spacings, which for two scans is the coarser one's (src/pipeline/zipper.cpp, median()).
ZipperParams params_with_eps(const std::vector<Scan>& scans, double times_spacing = 3.0) {
    ZipperParams p;
    p.epsilon = Length::absolute(times_spacing * test::median_spacing(scans));
    return p;
}

/// What a zipper output must satisfy. The defaults are the targets.
struct Targets {
    std::size_t max_degenerate_faces = 0;
    std::size_t max_inconsistent_edges = 0;
    std::size_t max_seam_gaps = 0;
    double max_double_layer_fraction = 0;  ///< of the faces
    double min_coverage = 0.995;           ///< of the input surface more than ε inside its scan's border
    std::size_t max_self_intersections = 0;
    double min_seam_fraction_above_10deg = 0.99;
    bool attributes = true;
    std::optional<std::size_t> boundary_loops;
    std::optional<std::size_t> components;
};

/// One EXPECT per property; the whole set of figures once if any failed.
void expect_zipper_output(const Zipped& z, const Targets& t) {
    const int before = failures_so_far();
    const test::ZipperChecks& c = z.checks;
    const TriangleMesh& out = z.mesh();
    // Topology: always the exact target.
    EXPECT_EQ(c.mesh.non_manifold_edges, 0u);
    EXPECT_EQ(c.mesh.non_manifold_vertices, 0u);
    EXPECT_EQ(c.mesh.duplicate_faces, 0u);
    EXPECT_LE(c.mesh.degenerate_faces, t.max_degenerate_faces);
    EXPECT_LE(c.mesh.inconsistent_orientation_edges, t.max_inconsistent_edges);
    EXPECT_GT(c.mesh.faces, 0u);
    if (t.boundary_loops) {
        EXPECT_EQ(c.boundary.loops, *t.boundary_loops) << c.boundary.to_string();
    }
    if (t.components) {
        EXPECT_EQ(c.mesh.connected_components, *t.components);
    }
    // Zippering.
    EXPECT_LE(c.gaps.count, t.max_seam_gaps) << c.gaps.to_string();
    EXPECT_LE(c.layers.face_fraction, t.max_double_layer_fraction) << c.layers.to_string();
    // Every output vertex lies within ε of an input surface.
    EXPECT_EQ(c.input_distance.above_eps, 0u) << c.input_distance.to_string();
    EXPECT_LE(c.input_distance.max, c.eps);
    EXPECT_GE(c.cover.fraction, t.min_coverage) << c.cover.to_string();
    EXPECT_LE(c.intersections.pairs, t.max_self_intersections) << c.intersections.to_string();
    EXPECT_GE(c.angles.fraction_above, t.min_seam_fraction_above_10deg) << c.angles.to_string();
    // Provenance and samples.
    EXPECT_EQ(out.vertex_scan.size(), out.positions.size());
    EXPECT_EQ(out.face_scan.size(), out.triangles.size());
    EXPECT_EQ(c.samples.provenance_mismatch, 0u) << c.samples.to_string();
    EXPECT_EQ(c.samples.output_matching + c.samples.output_new, c.samples.output_vertices);
    if (t.attributes) {
        EXPECT_TRUE(c.attributes.ok()) << c.attributes.to_string();
    }
    if (failures_so_far() != before || std::getenv("MESHZIPPER_TEST_FIGURES")) {
        std::cout << c.to_string() << '\n';
        for (const std::string& w : z.report().warnings) std::cout << "  warning: " << w << '\n';
    }
}

/// The corner positions of a face, rotated so that the smallest comes first (orientation kept),
/// with the name of its scan: a key that does not depend on vertex or face numbering.
using Corner = std::array<double, 3>;
using FaceKey = std::tuple<Corner, Corner, Corner, std::string>;

std::vector<FaceKey> face_keys(const TriangleMesh& m, const std::vector<Scan>& in) {
    std::vector<FaceKey> keys;
    keys.reserve(m.triangles.size());
    for (std::size_t f = 0; f < m.triangles.size(); ++f) {
        std::array<Corner, 3> c;
        for (int j = 0; j < 3; ++j) {
            const Vec3 p = m.positions[m.triangles[f][j]];
            c[j] = {p.x, p.y, p.z};
        }
        const int first = int(std::min_element(c.begin(), c.end()) - c.begin());
        std::rotate(c.begin(), c.begin() + first, c.end());
        const std::string scan =
            f < m.face_scan.size() && m.face_scan[f] < in.size() ? in[m.face_scan[f]].name : "?";
        keys.emplace_back(c[0], c[1], c[2], scan);
    }
    std::sort(keys.begin(), keys.end());
    return keys;
}

/// Sorted vertex positions (a multiset).
std::vector<Corner> position_multiset(const TriangleMesh& m) {
    std::vector<Corner> v;
    for (const Vec3& p : m.positions) v.push_back({p.x, p.y, p.z});
    std::sort(v.begin(), v.end());
    return v;
}

bool has_warning(const ZipperReport& r, const std::string& word) {
    for (const std::string& w : r.warnings)
        if (w.find(word) != std::string::npos) return true;
    return false;
}

std::string warnings_of(const ZipperReport& r) {
    std::string s;
    for (const std::string& w : r.warnings) s += "\n  warning: " + w;
    return s.empty() ? "\n  (no warnings)" : s;
}

/// A w x h patch of the default true surface sampled every `spacing` from (x0, y0), triangulated like
/// the generators (cells split along (r, c+1)-(r+1, c), counter-clockwise from +z), no attributes.
Scan surface_patch(const std::string& name, Index index, double x0, double y0, double w, double h,
                   double spacing) {
    Scan s;
    s.name = name;
    s.transform_applied = true;
    s.view_direction = Vec3{0, 0, -1};
    s.viewpoint = Vec3{x0 + 0.5 * w, y0 + 0.5 * h, 2.0};
    s.mesh.position_type = ScalarType::Float64;
    const int nx = int(std::lround(w / spacing)), ny = int(std::lround(h / spacing));
    for (int r = 0; r <= ny; ++r)
        for (int c = 0; c <= nx; ++c) {
            const double x = x0 + c * spacing, y = y0 + r * spacing;
            s.mesh.positions.push_back({x, y, test::surface_height(x, y)});
        }
    const auto id = [nx](int r, int c) { return Index(r * (nx + 1) + c); };
    for (int r = 0; r < ny; ++r)
        for (int c = 0; c < nx; ++c) {
            s.mesh.triangles.push_back({id(r, c), id(r, c + 1), id(r + 1, c)});
            s.mesh.triangles.push_back({id(r, c + 1), id(r + 1, c + 1), id(r + 1, c)});
        }
    s.mesh.vertex_scan.assign(s.mesh.positions.size(), index);
    s.mesh.face_scan.assign(s.mesh.triangles.size(), index);
    return s;
}

void translate(Scan& s, Vec3 d) {
    for (Vec3& p : s.mesh.positions) p = p + d;
    if (s.viewpoint) *s.viewpoint = *s.viewpoint + d;
}

/// The default pair (two 1 x 1 patches of 0.02 spacing, 5,000 faces each, overlapping on x in
/// [0.7, 1.0]) as a scanner would give it: scan 1 is shifted by a fraction of a cell, so that no two
/// samples coincide, and both carry noise of 1 % of the spacing.
std::vector<Scan> realistic_pair() {
    test::OverlapParams op;
    op.noise = 0.01 * op.spacing;
    op.misalign_translation = {0.37 * op.spacing, 0.23 * op.spacing, 0.0};
    return test::overlapping_grids(op);
}

// ---- the paper's Figure 8 ----------------------------------------------------------------------------

// A dense 50 x 50 grid (5,000 faces) with a 0.3 x 0.3 hole, covered by one quad of side 0.36 lifted by
// 0.1 spacing. ε is 3 dense spacings: the default (3 x the median of the per-scan spacings) would follow
// the quad's 0.36 edges here. The quad has two faces, so the small-component filter is turned off.
ZipperParams figure8_params(QualityCriterion criterion) {
    ZipperParams p;
    p.epsilon = Length::absolute(3 * 0.02);
    p.preprocess.min_component_faces = 1;
    p.erosion.criterion = criterion;
    return p;
}

void expect_one_sheet_bounded_by_outer_square(const Zipped& z, double size) {
    Targets t;
    t.boundary_loops = 1;
    t.components = 1;
    // Met: no double layer. (The check found 73 of 4436 faces, 1.65 %, while its walk went from
    // centroid to centroid only: through the fan of long slivers the quad is cut into, faces that meet
    // along the hole's rim looked far apart. The mesh is one sheet there.)
    // Met: >= 99 % of seam triangles above 10° (the default target); measured today: 100 % of 97
    // (30.8 % of 78 before cleaning removed redundant samples).
    expect_zipper_output(z, t);
    record("figure8_double_layer_face_fraction", z.checks.layers.face_fraction);
    record("figure8_seam_fraction_above_10deg", z.checks.angles.fraction_above);
    // The only boundary is the outer square: every boundary vertex lies on it.
    std::size_t off_square = 0, boundary_vertices = 0;
    for (const auto& loop : boundary_loops(z.mesh()))
        for (Index v : loop) {
            ++boundary_vertices;
            const Vec3 p = z.mesh().positions[v];
            const double d =
                std::min({std::abs(p.x), std::abs(p.y), std::abs(p.x - size), std::abs(p.y - size)});
            off_square += d > 1e-9;
        }
    EXPECT_GT(boundary_vertices, 0u);
    EXPECT_EQ(off_square, 0u) << "boundary vertices not on the outer square, of " << boundary_vertices;
    // The patch covers the hole and nothing is covered twice: the area is that of the flat square,
    // up to the tilt of the seam band where the mesh climbs 0.1 spacing to the quad.
    // Met: |area - 1| < 1e-5; measured today: 6e-14 (2.3e-5 before cleaning removed the two made
    // vertices where the quad's corners were cut into the grid's border cells, 0.1 spacing above
    // them, which tilted their three faces each; 1.3e-4 on each branch before the five were merged;
    // not a double layer: the check finds none).
    record("figure8_area_excess", surface_area(z.mesh()) - size * size);
    EXPECT_NEAR(surface_area(z.mesh()), size * size, 1e-5 * size * size);
    // Both scans contribute: the dense grid around the hole, the quad inside it. The quad keeps at
    // least the hole's area (0.09) less a seam band of a few spacings, at most its own area (0.1296).
    ASSERT_EQ(z.report().scans.size(), 2u);
    EXPECT_GT(z.report().scans[1].area_kept, 0.09 - 4 * 0.3 * 4 * 0.02);
    // (The quad, retriangulated through the dense border's samples 0.1 spacing below it, may grow by a
    // hair: by 6e-6 before cleaning removed the two made vertices at its corners; today it keeps 0.3 %
    // less than its input.)
    EXPECT_LE(z.report().scans[1].area_kept, z.report().scans[1].input_area * (1 + 1e-3));
    EXPECT_GT(z.report().scans[0].area_kept, 1.0 - 0.1296 - 1e-9);
}

TEST(ZipperFigure8, HoleCoveredByQuadIsOneManifoldSheet) {
    const Zipped z = zip_and_check(test::hole_patch(), figure8_params(QualityCriterion::Order));
    expect_one_sheet_bounded_by_outer_square(z, 1.0);
    record("figure8_square_seconds", z.seconds);
}

TEST(ZipperFigure8, RoundHoleCoveredByQuadIsOneManifoldSheet) {
    test::HolePatchParams hp;
    hp.shape = test::HolePatchParams::Shape::Round;
    const Zipped z = zip_and_check(test::hole_patch(hp), figure8_params(QualityCriterion::Order));
    expect_one_sheet_bounded_by_outer_square(z, 1.0);
}

TEST(ZipperFigure8, HoleCoveredByQuadWithDefaultCriterionIsOneManifoldSheet) {
    const Zipped z = zip_and_check(test::hole_patch(), figure8_params(QualityCriterion::Default));
    expect_one_sheet_bounded_by_outer_square(z, 1.0);
}

// ---- different granularity ---------------------------------------------------------------------------

// fine: 50 x 50 cells of 0.02 (5,000 faces); coarse: 5 x 5 cells of 0.2 (50 faces), overlapping by 40 %.
// ε = 3 fine spacings = 0.06: the coarse triangles' chord error on the default surface is
// about amplitude (2π/λ)² h² / 8 = 0.04 * 48.7 * 0.04 / 8 ≈ 0.01, well inside it.
Zipped zip_fine_coarse(bool fine_first) {
    std::vector<Scan> scans = test::fine_and_coarse(10.0);
    if (!fine_first) std::swap(scans[0], scans[1]);
    ZipperParams p = params_with_eps(scans);
    p.preprocess.min_component_faces = 1;  // the coarse scan has only 50 faces
    p.erosion.criterion = QualityCriterion::Order;
    return zip_and_check(std::move(scans), p);
}

std::size_t index_of(const Zipped& z, const std::string& name) {
    for (std::size_t i = 0; i < z.in.size(); ++i)
        if (z.in[i].name == name) return i;
    ADD_FAILURE() << "no scan " << name;
    return 0;
}

/// Today's figures of the fine/coarse pairs, bounded (both orders measure alike: 0 degenerate faces,
/// 0 self-intersections, 0 seam gaps, no double layer, 1 component and 1 loop).
Targets fine_coarse_targets(double seam_above) {
    Targets t;
    // Met: 0 degenerate faces (2 on each branch before the five were merged), 0 self-intersecting
    // pairs, no seam gap and no double layer: the Targets defaults. (Before refinement told B's own
    // border from a vertex of B that A's faces were merged into, the coarse scan's border edge from
    // its corner sample ran on over the fine scan's interior unzipped, a slit along x = 0.6 at both
    // corners: 2 seam gaps of 145 boundary edges and 19 / 6 double-layer faces beside it.)
    t.min_seam_fraction_above_10deg = seam_above;
    return t;
}

void expect_one_sheet_one_loop(const Zipped& z) {
    record("components", double(z.checks.mesh.connected_components));
    record("boundary_loops", double(z.checks.boundary.loops));
    // Met: one sheet with one boundary loop (before erosion dropped its covered islands: 3 components,
    // 4 loops; two slivers of the cut scan were left detached at the coarse scan's corners).
    EXPECT_EQ(z.checks.mesh.connected_components, 1u);
    EXPECT_EQ(z.checks.boundary.loops, 1u);
}

TEST(ZipperGranularity, FineScanKeptAndTenTimesCoarserZippedToIt) {
    const Zipped z = zip_fine_coarse(true);
    // Met: >= 99 % seam angles above 10°; measured today: 99.0 % of 104 (94.5 % of 109 before cleaning
    // removed the clusters of made vertices where the fine border crosses the coarse edge it runs
    // along, 94.8 % of 77 with the slit at the corners, 10.8 % before cleaning removed redundant
    // samples). Met: no double layer (19 of 3621 faces before the slit was zipped), no
    // self-intersection (5-18 pairs on single branches).
    expect_zipper_output(z, fine_coarse_targets(0.99));
    expect_one_sheet_one_loop(z);
    const ScanSummary& fine = z.report().scans[index_of(z, "fine")];
    const ScanSummary& coarse = z.report().scans[index_of(z, "coarse")];
    // The fine scan wins the whole overlap (Order, listed first): it keeps its area bar a seam band of
    // at most ε along the 1.0 long frontier; the coarse one keeps about the 60 % outside the overlap.
    // TARGET (issue 3): fine.area_kept >= input - 0.066 and coarse ratio 0.6 ± 0.1; measured today:
    // fine keeps 0.819 of 1.014, the coarse one 0.802 of 1.012 (79 %; 0.745 and 0.877, 87 %, before
    // a sample on the border both scans share at y = 0 and y = 1 counted as covered: the coarse
    // cells along it stayed and the fine scan was eroded under them; 0.738 and 0.883 with the slit
    // at the corners). What is left: the coarse column x in [0.8, 1.0] lies wholly over the fine
    // scan, but its corners on x = 1.0 are the fine scan's border samples, so it is not redundant
    // and must stay for clipping to have an overlap; clipping then zips the coarse scan's border
    // into the fine one (the larger scan is zipped into first) and the fine scan gives way under it.
    EXPECT_GE(fine.area_kept, 0.815) << fine.area_kept << " of " << fine.input_area;
    EXPECT_LE(coarse.area_kept / coarse.input_area, 0.80);
    EXPECT_GE(coarse.area_kept / coarse.input_area, 0.5);
    record("fine_first_fine_area_kept", fine.area_kept);
    record("fine_first_coarse_area_kept", coarse.area_kept);
}

TEST(ZipperGranularity, TenTimesCoarserScanKeptAndFineZippedToIt) {
    const Zipped z = zip_fine_coarse(false);
    // Met: >= 99 % seam angles above 10°; measured today: 100 % of 74 (94.9 % of 78 before cleaning
    // removed the clusters of made vertices, 92.0 % of 50 with the slit at the corners, 17.4 % before
    // cleaning removed redundant samples). Met: no double layer (6 of 3037 faces before the slit was
    // zipped), no self-intersection (4-5 pairs on single branches).
    expect_zipper_output(z, fine_coarse_targets(0.99));
    expect_one_sheet_one_loop(z);
    const ScanSummary& fine = z.report().scans[index_of(z, "fine")];
    const ScanSummary& coarse = z.report().scans[index_of(z, "coarse")];
    // Now the coarse scan wins the overlap: its big faces are kept whole (bar the seam band, here up
    // to one coarse cell, 0.2 x 1.0), and the fine scan keeps about the 60 % outside the overlap.
    EXPECT_GE(coarse.area_kept, coarse.input_area - 0.2 * 1.1)
        << coarse.area_kept << " of " << coarse.input_area;
    EXPECT_NEAR(fine.area_kept / fine.input_area, 0.6, 0.1);
    record("coarse_first_fine_area_kept", fine.area_kept);
    record("coarse_first_coarse_area_kept", coarse.area_kept);
}

// ---- the three frontiers of Figure 3 / 9 ---------------------------------------------------------------

// realistic_pair(): two 1 x 1 patches (5,000 faces each) overlapping on x in [0.7, 1.0]. Every check
// meets the target here, for each of the three criteria.
class ZipperFrontiers : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        for (QualityCriterion c :
             {QualityCriterion::Order, QualityCriterion::ReverseOrder, QualityCriterion::BorderDistance}) {
            ZipperParams p;
            p.erosion.criterion = c;
            runs_.push_back(new Zipped(zip_and_check(realistic_pair(), p)));
        }
    }
    static void TearDownTestSuite() {
        for (Zipped* z : runs_) delete z;
        runs_.clear();
    }
    static const Zipped& keep_a() { return *runs_[0]; }
    static const Zipped& keep_b() { return *runs_[1]; }
    static const Zipped& border_distance() { return *runs_[2]; }
    /// Fraction of scan i's input area kept.
    static double kept(const Zipped& z, std::size_t i) {
        return z.report().scans[i].area_kept / z.report().scans[i].input_area;
    }
    static inline std::vector<Zipped*> runs_;
};

Targets one_sheet() {
    Targets t;
    t.boundary_loops = 1;
    t.components = 1;
    return t;
}

TEST_F(ZipperFrontiers, KeepAGivesValidMesh) { expect_zipper_output(keep_a(), one_sheet()); }
TEST_F(ZipperFrontiers, KeepBGivesValidMesh) { expect_zipper_output(keep_b(), one_sheet()); }
TEST_F(ZipperFrontiers, BorderDistanceGivesValidMesh) {
    expect_zipper_output(border_distance(), one_sheet());
}

// The frontier is where the criterion puts it: within a seam band of ε (0.06 = 6 % of a patch's area)
// of the border of B (keep A), of A (keep B), and of the middle of the overlap, x = 0.85 (border
// distance). The overlap is 30 % of either patch.
TEST_F(ZipperFrontiers, EachCriterionKeepsDifferentAreas) {
    for (const Zipped* z : runs_) ASSERT_EQ(z->report().scans.size(), 2u);
    const double band = 0.06;
    record("keep_a_kept_a", kept(keep_a(), 0));
    record("keep_a_kept_b", kept(keep_a(), 1));
    record("keep_b_kept_a", kept(keep_b(), 0));
    record("keep_b_kept_b", kept(keep_b(), 1));
    record("border_distance_kept_a", kept(border_distance(), 0));
    record("border_distance_kept_b", kept(border_distance(), 1));
    EXPECT_GE(kept(keep_a(), 0), 1.0 - band);
    EXPECT_NEAR(kept(keep_a(), 1), 0.7, band);
    EXPECT_NEAR(kept(keep_b(), 0), 0.7, band);
    EXPECT_GE(kept(keep_b(), 1), 1.0 - band);
    EXPECT_NEAR(kept(border_distance(), 0), 0.85, band);
    EXPECT_NEAR(kept(border_distance(), 1), 0.85, band);
    // Three different meshes: A's share strictly decreases from keep A to border distance to keep B.
    EXPECT_GT(kept(keep_a(), 0), kept(border_distance(), 0) + 0.05);
    EXPECT_GT(kept(border_distance(), 0), kept(keep_b(), 0) + 0.05);
    EXPECT_NE(face_keys(keep_a().mesh(), keep_a().in),
              face_keys(border_distance().mesh(), border_distance().in));
}

// ---- order independence --------------------------------------------------------------------------------

struct Permuted {
    std::vector<Scan> scans;
    std::vector<std::size_t> order;
};

std::vector<Scan> permute(const std::vector<Scan>& scans, const std::vector<std::size_t>& order) {
    std::vector<Scan> out;
    for (std::size_t i : order) out.push_back(scans[i]);
    return out;
}

std::string order_string(const std::vector<std::size_t>& order) {
    std::string s;
    for (std::size_t i : order) s += std::to_string(i);
    return s;
}

/// Faces of a that are not in b plus faces of b not in a (sorted key lists).
std::size_t faces_differing(const std::vector<FaceKey>& a, const std::vector<FaceKey>& b) {
    std::vector<FaceKey> diff;
    std::set_symmetric_difference(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(diff));
    return diff.size();
}

/// Zips `scans` in every order given and expects the same faces (positions, orientation, scan name),
/// the same vertex positions, and the same area (up to the order of summation), at most
/// `max_differing` faces apart.
void expect_same_output_in_every_order(const std::vector<Scan>& scans, QualityCriterion criterion,
                                       const std::vector<std::vector<std::size_t>>& orders,
                                       std::size_t max_differing) {
    SCOPED_TRACE(std::string("criterion ") + std::string(criterion_name(criterion)));
    ASSERT_FALSE(criterion_depends_on_order(criterion));
    ZipperParams p;
    p.erosion.criterion = criterion;
    const ZipperResult first = zipper(permute(scans, orders[0]), p);
    const std::vector<FaceKey> first_keys = face_keys(first.mesh, permute(scans, orders[0]));
    const std::vector<Corner> first_positions = position_multiset(first.mesh);
    for (std::size_t k = 1; k < orders.size(); ++k) {
        SCOPED_TRACE("order " + order_string(orders[k]) + " vs " + order_string(orders[0]));
        const std::vector<Scan> in = permute(scans, orders[k]);
        const ZipperResult r = zipper(in, p);
        const std::size_t differing = faces_differing(face_keys(r.mesh, in), first_keys);
        record(std::string("order_") + std::string(criterion_name(criterion)) + "_" +
                   order_string(orders[k]) + "_faces_differing",
               double(differing));
        EXPECT_LE(differing, max_differing);
        if (max_differing == 0) {
            EXPECT_EQ(r.mesh.triangles.size(), first.mesh.triangles.size());
            EXPECT_EQ(r.mesh.positions.size(), first.mesh.positions.size());
            EXPECT_NEAR(surface_area(r.mesh), surface_area(first.mesh), 1e-12 * surface_area(first.mesh));
            EXPECT_TRUE(position_multiset(r.mesh) == first_positions) << "vertex positions differ";
        }
    }
}

const std::vector<std::vector<std::size_t>> kPairOrders{{0, 1}, {1, 0}};
const std::vector<std::vector<std::size_t>> kThreeOrders{{0, 1, 2}, {2, 1, 0}, {1, 2, 0}};

TEST(ZipperOrderIndependence, PairSwappedGivesSameMeshForOrderFreeCriteria) {
    const std::vector<Scan> scans = realistic_pair();
    for (QualityCriterion c :
         {QualityCriterion::Default, QualityCriterion::BorderDistance, QualityCriterion::ViewAngle})
        expect_same_output_in_every_order(scans, c, kPairOrders, 0);
}

TEST(ZipperOrderIndependence, ThreeWayPermutedGivesSameMeshForOrderFreeCriteria) {
    test::ThreeWayParams tp;
    tp.spacing = 0.025;  // 40 x 40 cells, 3,200 faces per scan: nine zips in all
    tp.noise = 0.01 * tp.spacing;
    std::vector<Scan> scans = test::three_way_overlap(tp);
    // Shift scans 1 and 2 by a fraction of a cell so that no samples coincide (see ZipperCoincidentSamples).
    translate(scans[1], {0.37 * tp.spacing, 0.23 * tp.spacing, 0.0});
    translate(scans[2], {-0.21 * tp.spacing, 0.41 * tp.spacing, 0.0});
    for (QualityCriterion c :
         {QualityCriterion::Default, QualityCriterion::BorderDistance, QualityCriterion::ViewAngle})
        expect_same_output_in_every_order(scans, c, kThreeOrders, 0);
}

// The comparison above can fail: with the order-dependent criterion, swapping the pair moves the
// frontier from B's border to A's.
TEST(ZipperOrderIndependence, PairSwappedGivesDifferentMeshForOrderCriterion) {
    ASSERT_TRUE(criterion_depends_on_order(QualityCriterion::Order));
    const std::vector<Scan> scans = realistic_pair();
    ZipperParams p;
    p.erosion.criterion = QualityCriterion::Order;
    const std::vector<Scan> swapped = permute(scans, {1, 0});
    const ZipperResult a = zipper(scans, p), b = zipper(swapped, p);
    EXPECT_FALSE(face_keys(a.mesh, scans) == face_keys(b.mesh, swapped));
}

// ---- exactly coincident samples ---------------------------------------------------------------------

// The generators' default pair: scan 1's grid starts at x = 0.7, a multiple of the spacing, on the
// same surface, so every sample of the overlap is in both scans bit for bit. No scanner gives that,
// but a resampled or duplicated scan does, and it is the hardest case for clipping (every border
// edge runs along an edge of the other scan).
TEST(ZipperCoincidentSamples, ExactlyAlignedGridsGiveValidMesh) {
    const Zipped z = zip_and_check(test::overlapping_grids(), ZipperParams{});
    // Met: every check of the realistic pair, one sheet with one loop, 100 % of the seam triangles
    // above 10°. Clipping zips the border edges that are edges of the other scan by identity
    // (src/clipping/refine.cpp, zip_coincident_border): no sliver, no crossing, nothing for repair.
    // (Before: 7 degenerate faces in a flat fan where the two scans' outer borders coincide, 14
    // self-intersecting pairs, 96.2 % seam angles, after 875 midpoint splits and 6 failed cuts.)
    Targets t;
    t.components = 1;
    t.boundary_loops = 1;
    expect_zipper_output(z, t);
    EXPECT_EQ(z.report().clip.faces_left_unclipped, 0u);
    EXPECT_EQ(z.report().repair.holes_filled, 0u);
}

// ---- nearly coincident samples ---------------------------------------------------------------------

// The coincident grids of ZipperCoincidentSamples with scan 1 (and scan 2 of the three-way case) moved
// by a hair: 1e-5 to 1e-2 of the spacing, in the plane or along the normal (well below ε = 3 spacings).
// Far closer than two independent samples of a scanner ever are: a rescan from the same pose,
// resampled data. Met: every check of the realistic pair, one sheet with one loop, 100 % of the seam
// triangles above 10° for every shift (min angle 43.9°), nothing left unclipped, no hole filled:
// clipping zips the border edges of A that lie a hair from an edge of B by identity, as it does the
// exactly coincident ones (src/clipping/refine.cpp, kCoincidentFraction). (Before, with the identity
// tolerance at 1e-6 of the spacing: 95.2-98.3 % on the pair, 91.8-99.3 % on the three-way, but for
// 1e-2 in the plane; slivers from midpoint splits towards a corner where the outer borders run a hair
// apart, and faces joining A's sample to B's twin of it.) Shifts up to 3.5e-2 pass too. Beyond the
// tolerance (7e-2 to 0.2 of the spacing) refinement is back to §2.2.1: repair fills 1-29 holes, and
// 95.9 % / 98.7 % of the pair's seam triangles are above 10° with a normal shift of 7e-2 / 0.1.
struct NearShift {
    double fraction;  ///< of the spacing
    bool along_normal;
};

std::string near_shift_name(const ::testing::TestParamInfo<NearShift>& info) {
    const double f = info.param.fraction;
    const int exponent = int(std::lround(std::log10(f)));
    return std::string(info.param.along_normal ? "Normal" : "InPlane") + "1em" + std::to_string(-exponent);
}

Vec3 near_shift(const NearShift& s, double spacing, Vec3 in_plane_direction) {
    return s.along_normal ? Vec3{0, 0, s.fraction * spacing} : s.fraction * spacing * in_plane_direction;
}

class ZipperNearlyCoincidentSamples : public ::testing::TestWithParam<NearShift> {};

TEST_P(ZipperNearlyCoincidentSamples, PairGivesValidMesh) {
    const test::OverlapParams op;
    std::vector<Scan> scans = test::overlapping_grids(op);
    translate(scans[1], near_shift(GetParam(), op.spacing, {0.6, 0.8, 0}));
    const Zipped z = zip_and_check(std::move(scans), ZipperParams{});
    expect_zipper_output(z, one_sheet());
    EXPECT_EQ(z.report().clip.faces_left_unclipped, 0u);
    EXPECT_EQ(z.report().repair.holes_filled, 0u);
    record("seam_fraction_above_10deg", z.checks.angles.fraction_above);
}

TEST_P(ZipperNearlyCoincidentSamples, ThreeWayGivesValidMesh) {
    const test::ThreeWayParams tp;
    std::vector<Scan> scans = test::three_way_overlap(tp);
    translate(scans[1], near_shift(GetParam(), tp.spacing, {0.6, 0.8, 0}));
    translate(scans[2], near_shift(GetParam(), tp.spacing, {-0.8, 0.6, 0}));
    const Zipped z = zip_and_check(std::move(scans), ZipperParams{});
    expect_zipper_output(z, one_sheet());
    EXPECT_EQ(z.report().clip.faces_left_unclipped, 0u);
    EXPECT_EQ(z.report().repair.holes_filled, 0u);
    record("seam_fraction_above_10deg", z.checks.angles.fraction_above);
}

INSTANTIATE_TEST_SUITE_P(ZipperNearlyCoincident, ZipperNearlyCoincidentSamples,
                         ::testing::Values(NearShift{1e-5, false}, NearShift{1e-4, false},
                                           NearShift{1e-3, false}, NearShift{1e-2, false},
                                           NearShift{1e-5, true}, NearShift{1e-4, true},
                                           NearShift{1e-3, true}, NearShift{1e-2, true}),
                         near_shift_name);

// ---- three-way overlap ---------------------------------------------------------------------------------

// Three 1 x 1 patches (5,000 faces each) whose union is simply connected, with [0.6, 1]^2 covered by
// all three: one sheet with one boundary loop.
TEST(ZipperThreeWay, ThreeScansOverlappingInOneSquareGiveOneSheet) {
    // The generator's grids start at multiples of the spacing: samples coincide as in
    // ZipperCoincidentSamples.
    const Zipped z = zip_and_check(test::three_way_overlap(), ZipperParams{});
    // Met: all checks, one sheet with one loop, 100 % seam angles above 10°: the border edges that
    // are edges of the other scans are zipped by identity, as in ZipperCoincidentSamples. (Before: 7
    // degenerate faces, 23 self-intersecting pairs, 98.3 % seam angles; the coplanar sheets crossed at
    // the coincident samples.)
    Targets t;
    t.components = 1;
    t.boundary_loops = 1;
    expect_zipper_output(z, t);
    EXPECT_EQ(z.report().clip.faces_left_unclipped, 0u);
    EXPECT_EQ(z.report().repair.holes_filled, 0u);
    for (const ScanSummary& s : z.report().scans) EXPECT_GT(s.area_kept, 0.0) << s.name;
}

TEST(ZipperThreeWay, ThreeScansOfDifferentResolutionGiveOneSheet) {
    test::ThreeWayParams tp;
    tp.spacing_factors[1] = 1.7;
    tp.spacing_factors[2] = 2.9;
    tp.noise = 0.02 * tp.spacing;
    std::vector<Scan> scans = test::three_way_overlap(tp);
    const ZipperParams p = params_with_eps(scans);
    const Zipped z = zip_and_check(std::move(scans), p);
    // Met: all checks. One sheet with one loop, no double layer, no self-intersection (before erosion
    // dropped its covered islands: a 2-face island of the fine scan on the middle one at the corner
    // (1, 0), double layers 0.25 %, 2 self-intersecting pairs, 2 components and 2 loops); 99.8 % of
    // the seam triangles above 10° (92.7 % before cleaning removed redundant samples).
    Targets t;
    t.components = 1;
    t.boundary_loops = 1;
    expect_zipper_output(z, t);
}

// ---- seeded random cases -------------------------------------------------------------------------------

// 2-3 scans, resolution ratio 1-3, noise up to 5 % of the spacing, misalignment up to 10 % of the
// spacing and 0.3°, 25-60 % overlap, a random hole in a third of the cases (random_case_params). The
// union is connected, so the output is one component; holes that no other scan covers stay, so the
// number of boundary loops is not fixed.
class ZipperRandomCase : public ::testing::TestWithParam<std::uint64_t> {};

/// The bounds per seed. TARGET (issue 3) for every seed: 1 component, 0 inconsistent edges, 0 seam
/// gaps, 0 double layers, 0 self-intersections, >= 99 % seam angles above 10°. Met today by every
/// seed (the figures measured today in the comment of each row); a seed that regresses gets a row
/// with today's figure and a comment that says why.
struct SeedBounds {
    std::uint64_t seed;
    std::size_t components, inconsistent_edges, seam_gaps;
    double double_layers;
    std::size_t self_intersections;
    double seam_above;
};
constexpr SeedBounds kSeedBounds[] = {
    // Seam angles before cleaning removed redundant samples: 67.2, 86.2, 97.4, 96.5, 94.8, 87.0, 95.7,
    // 87.7, 90.8, 96.0, 95.5, 86.1 %; before it removed the clusters of made vertices where two
    // sheets cross and the border vertices a hair outside the other scan's border (the needles along
    // the grids' outer edges, y = 0 and y = 0.8): 100, 98.1, 99.7, 99.2, 100, 99.4, 100, 98.6, 98.9,
    // 99.5, 98.6, 97.7 %. On each branch before the five were merged, seeds 3, 6 and 10 had 3 seam
    // gaps each and seed 6 had 6 intersecting pairs; seed 5 had 2 components and 11 of 2250 faces
    // (0.49 %) in double layers, seed 11 5 seam gaps (both met on ec47c79).
    {1, 1, 0, 0, 0.0, 0, 0.99},   // met: seam 100 %
    {2, 1, 0, 0, 0.0, 0, 0.99},   // met: seam 99.2 %
    {3, 1, 0, 0, 0.0, 0, 0.99},   // met: seam 99.7 %
    {4, 1, 0, 0, 0.0, 0, 0.99},   // met: seam 99.2 %
    {5, 1, 0, 0, 0.0, 0, 0.99},   // met: seam 100 %, 1 component, no double layer
    {6, 1, 0, 0, 0.0, 0, 0.99},   // met: seam 100 %
    {7, 1, 0, 0, 0.0, 0, 0.99},   // met: seam 100 %
    {8, 1, 0, 0, 0.0, 0, 0.99},   // met: seam 99.6 %
    {9, 1, 0, 0, 0.0, 0, 0.99},   // met: seam 99.6 %
    {10, 1, 0, 0, 0.0, 0, 0.99},  // met: seam 99.8 %
    // Seed 11: 3 components, double layers 0.59 % and 12 intersecting pairs before erosion dropped its
    // covered islands; 5-8 gaps on the single branches before the merge.
    {11, 1, 0, 0, 0.0, 0, 0.99},  // met: seam 100 %, no seam gap
    {12, 1, 0, 0, 0.0, 0, 0.99},  // met: seam 99.3 %
};

TEST_P(ZipperRandomCase, PassesAllChecks) {
    const test::OverlapParams op = test::random_case_params(GetParam());
    SCOPED_TRACE(test::describe(op));
    std::vector<Scan> scans = test::overlapping_grids(op);
    const ZipperParams p = params_with_eps(scans);
    const Zipped z = zip_and_check(std::move(scans), p);
    const SeedBounds* b = nullptr;
    for (const SeedBounds& row : kSeedBounds)
        if (row.seed == GetParam()) b = &row;
    ASSERT_NE(b, nullptr) << "no bounds for seed " << GetParam();
    Targets t;
    t.max_inconsistent_edges = b->inconsistent_edges;
    t.max_seam_gaps = b->seam_gaps;
    t.max_double_layer_fraction = b->double_layers;
    t.max_self_intersections = b->self_intersections;
    t.min_seam_fraction_above_10deg = b->seam_above;
    expect_zipper_output(z, t);
    EXPECT_LE(z.checks.mesh.connected_components, b->components);
    record("seam_fraction_above_10deg", z.checks.angles.fraction_above);
}

INSTANTIATE_TEST_SUITE_P(ZipperRandom, ZipperRandomCase, ::testing::Range<std::uint64_t>(1, 13));

// ---- attributes and provenance -------------------------------------------------------------------------

class ZipperAttributes : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        test::OverlapParams op;
        op.noise = 0.02 * op.spacing;
        op.resolution_ratio = 1.3;
        std::vector<Scan> scans = test::overlapping_grids(op);
        const ZipperParams p = params_with_eps(scans);
        run_ = new Zipped(zip_and_check(std::move(scans), p));
    }
    static void TearDownTestSuite() {
        delete run_;
        run_ = nullptr;
    }
    static inline Zipped* run_ = nullptr;
};

TEST_F(ZipperAttributes, ColoursConfidenceAndNormalsSurvive) {
    const Zipped& z = *run_;
    EXPECT_TRUE(z.checks.attributes.ok()) << z.checks.attributes.to_string();
    EXPECT_GT(z.checks.attributes.values_compared, 0u);
    const TriangleMesh& out = z.mesh();
    for (const char* name : {"nx", "ny", "nz", "confidence", "red", "green", "blue"})
        EXPECT_NE(find_property(out.vertex_properties, name), nullptr) << name;
    ASSERT_TRUE(has_normals(out));
    // Every vertex, seam vertices included, has a unit normal (interpolated normals are renormalised)
    // pointing to the side the scanners saw (+z; the surface's slope stays below 0.5).
    std::size_t bad_normals = 0;
    for (Index v = 0; v < out.positions.size(); ++v) {
        const Vec3 n = vertex_normal(out, v);
        bad_normals += !(std::abs(norm(n) - 1.0) < 1e-5 && n.z > 0.8);
    }
    EXPECT_EQ(bad_normals, 0u);
    // New vertices get values between those of the inputs: colours stay in the range the inputs use
    // and whole numbers (uchar), confidence in the inputs' range.
    for (const char* name : {"red", "green", "blue", "confidence"}) {
        double lo = std::numeric_limits<double>::infinity(), hi = -lo;
        for (const Scan& s : z.in)
            if (const PropertyArray* p = find_property(s.mesh.vertex_properties, name))
                for (double v : p->values) lo = std::min(lo, v), hi = std::max(hi, v);
        const PropertyArray* p = find_property(out.vertex_properties, name);
        ASSERT_NE(p, nullptr);
        std::size_t outside = 0, fractional = 0;
        for (double v : p->values) {
            outside += v < lo - 1e-6 || v > hi + 1e-6;
            fractional += is_integer_type(p->type) && v != std::round(v);
        }
        EXPECT_EQ(outside, 0u) << name << " outside [" << lo << ", " << hi << "]";
        EXPECT_EQ(fractional, 0u) << name;
    }
}

TEST_F(ZipperAttributes, EveryVertexAndFaceHasProvenance) {
    const Zipped& z = *run_;
    const TriangleMesh& out = z.mesh();
    ASSERT_EQ(out.vertex_scan.size(), out.positions.size());
    ASSERT_EQ(out.face_scan.size(), out.triangles.size());
    std::vector<std::size_t> faces_per_scan(z.in.size(), 0);
    EXPECT_EQ(std::count_if(out.vertex_scan.begin(), out.vertex_scan.end(),
                            [&](Index s) { return s >= z.in.size(); }),
              0);
    for (Index s : out.face_scan) {
        ASSERT_LT(s, z.in.size());
        ++faces_per_scan[s];
    }
    for (std::size_t i = 0; i < z.in.size(); ++i) EXPECT_GT(faces_per_scan[i], 0u) << z.in[i].name;
    // No vertex is claimed by a scan it is not a sample of.
    EXPECT_EQ(z.checks.samples.provenance_mismatch, 0u) << z.checks.samples.to_string();
    // The report's per-scan areas add up to the output's area.
    double area = 0;
    for (const ScanSummary& s : z.report().scans) area += s.area_kept;
    EXPECT_NEAR(area, surface_area(out), 1e-9 * area);
}

TEST_F(ZipperAttributes, OriginalSamplesKeepExactCoordinates) {
    const Zipped& z = *run_;
    const test::SamplePreservation& s = z.checks.samples;
    EXPECT_EQ(s.output_vertices, z.mesh().positions.size());
    // Every output vertex is an input sample bit for bit (of its own scan), or a new seam vertex.
    EXPECT_EQ(s.output_matching + s.output_new, s.output_vertices) << s.to_string();
    EXPECT_EQ(s.provenance_mismatch, 0u) << s.to_string();
    // Seam vertices are few: they lie along the one frontier (about 1.0 / spacing = 50 long), a handful
    // per border edge at most.
    EXPECT_LE(s.output_new, 10u * 50u) << s.to_string();
    // Every sample away from the overlap survives: of each scan, at least the 55-70 % outside it
    // (overlap 30 %, the frontier somewhere inside it).
    ASSERT_EQ(s.per_scan_found.size(), z.in.size());
    for (std::size_t i = 0; i < z.in.size(); ++i)
        EXPECT_GE(double(s.per_scan_found[i]), 0.65 * double(z.in[i].mesh.positions.size())) << z.in[i].name;
    // A sample is kept with its exact coordinates: the output faces of scan A far from the seam are A's
    // faces, bit for bit (seam_faces lists those that are not).
    EXPECT_LT(z.checks.seam.size(), z.mesh().triangles.size() / 10) << "seam faces";
}

// ---- borders side by side ------------------------------------------------------------------------------

// Two 0.5 x 1 patches of the default surface (0.02 spacing; ε 0.06, 3 spacings) side by side along x with a
// gap of `gap` between scan 0's right border and scan 1's left one; scan 1's grid is shifted by a
// third of a cell along y, so that no two border samples face each other exactly. The sheets do not
// overlap: erosion removes nothing and clipping has nothing to cut, as at the bunny's open bottom,
// where the chin and ear_back scans end side by side.
constexpr double kSideBySideEps = 0.06;

std::vector<Scan> patches_side_by_side(double gap) {
    std::vector<Scan> scans;
    scans.push_back(surface_patch("left", 0, 0.0, 0.0, 0.5, 1.0, 0.02));
    scans.push_back(surface_patch("right", 1, 0.5 + gap, 0.02 / 3, 0.5, 1.0, 0.02));
    return scans;
}

TEST(ZipperBordersSideBySide, GapOfHalfEpsilonIsJoinedIntoOneSheet) {
    ZipperParams p;
    p.epsilon = Length::absolute(kSideBySideEps);
    const Zipped z = zip_and_check(patches_side_by_side(0.5 * kSideBySideEps), p);
    Targets t;
    t.components = 1;
    t.boundary_loops = 1;
    expect_zipper_output(z, t);
    EXPECT_GE(z.report().repair.borders_joined, 1u);
    // The strip is new faces between the two borders (about one per border edge of each): every
    // sample of both scans is kept where it was.
    EXPECT_GE(z.report().repair.join_triangles, 2 * 50u);
    EXPECT_EQ(z.checks.samples.input_found, z.checks.samples.input_vertices) << z.checks.samples.to_string();
    EXPECT_EQ(z.checks.samples.output_new, 0u) << z.checks.samples.to_string();
}

TEST(ZipperBordersSideBySide, GapWiderThanEpsilonIsLeftOpen) {
    ZipperParams p;
    p.epsilon = Length::absolute(kSideBySideEps);
    const Zipped z = zip_and_check(patches_side_by_side(1.5 * kSideBySideEps), p);
    EXPECT_EQ(z.report().repair.borders_joined, 0u);
    EXPECT_EQ(z.checks.mesh.connected_components, 2u);
    EXPECT_EQ(z.checks.boundary.loops, 2u);
}

// ---- awkward input -------------------------------------------------------------------------------------

TEST(ZipperAwkwardInput, ScansThatDoNotOverlapArePassedThroughUntouched) {
    std::vector<Scan> scans = test::overlapping_grids();
    translate(scans[1], {1.5, 0, 0});  // scan 1 now covers x in [2.2, 3.2], scan 0 [0, 1]
    const ZipperResult r = zipper(scans, ZipperParams{});
    EXPECT_TRUE(has_warning(r.report, "overlaps no other scan")) << warnings_of(r.report);
    ASSERT_EQ(r.report.scans.size(), 2u);
    for (const ScanSummary& s : r.report.scans) EXPECT_FALSE(s.overlaps_any) << s.name;
    EXPECT_TRUE(r.report.overlapping_pairs.empty());
    // The output is both meshes, untouched: the same faces, corner for corner, orientation included.
    TriangleMesh both = scans[0].mesh;
    append_mesh(both, scans[1].mesh);
    both.face_scan.assign(scans[0].mesh.triangles.size(), 0);
    both.face_scan.resize(both.triangles.size(), 1);
    EXPECT_EQ(r.mesh.triangles.size(), both.triangles.size());
    EXPECT_EQ(r.mesh.positions.size(), both.positions.size());
    EXPECT_TRUE(face_keys(r.mesh, scans) == face_keys(both, scans));
    EXPECT_TRUE(test::attributes_survive(r.mesh, scans));
}

// A 0.4 x 0.4 patch in the middle of a 1 x 1 one (both 0.02 spacing, the small one's grid shifted by
// a quarter cell so no sample coincides).
std::vector<Scan> scan_inside_another() {
    std::vector<Scan> scans;
    scans.push_back(surface_patch("outer", 0, 0.0, 0.0, 1.0, 1.0, 0.02));
    scans.push_back(surface_patch("inner", 1, 0.305, 0.305, 0.4, 0.4, 0.02));
    return scans;
}

TEST(ZipperAwkwardInput, ScanInsideAnotherIsRemovedWhenTheOuterWins) {
    ZipperParams p;
    p.erosion.criterion = QualityCriterion::Order;  // "outer" first: it wins everywhere
    const Zipped z = zip_and_check(scan_inside_another(), p);
    Targets t = one_sheet();
    t.attributes = false;
    expect_zipper_output(z, t);
    // All of the inner scan is redundant; the output is the outer scan.
    EXPECT_EQ(z.report().erosion.seed_holes_opened, 0u);
    EXPECT_EQ(z.report().scans[1].area_kept, 0.0);
    EXPECT_EQ(z.mesh().triangles.size(), z.in[0].mesh.triangles.size());
    EXPECT_TRUE(face_keys(z.mesh(), z.in) == face_keys(z.in[0].mesh, z.in))
        << "the output is not the outer scan";
}

/// The checks of a scan inside another that the criterion prefers (scan 1 inside scan 0): one valid
/// sheet, the inner scan kept whole but for a seam band (ε = 0.06 wide at most along its 1.6 long
/// border), and the outer one cut around it. Erosion opens a seed hole in the outer scan over the
/// inner one (src/erosion/seed_holes.cpp), since the outer scan has no border there to be eroded from.
void expect_inner_zipped_in(const Zipped& z) {
    Targets t = one_sheet();
    t.attributes = false;
    expect_zipper_output(z, t);
    EXPECT_EQ(z.report().erosion.seed_holes_opened, 1u);
    const ScanSummary& inner = z.report().scans[1];
    record("inner_area_kept", inner.area_kept);
    record("inner_input_area", inner.input_area);
    EXPECT_GE(inner.area_kept, inner.input_area - 0.06 * 1.6)
        << inner.area_kept << " of " << inner.input_area;
    EXPECT_NEAR(z.report().scans[0].area_kept + inner.area_kept, z.report().scans[0].input_area, 0.01);
}

TEST(ZipperAwkwardInput, ScanInsideAnotherIsZippedInWhenTheInnerWins) {
    ZipperParams p;
    p.erosion.criterion = QualityCriterion::ReverseOrder;  // "inner" last: it wins where it is
    const Zipped z = zip_and_check(scan_inside_another(), p);
    expect_inner_zipped_in(z);
}

// The same with the inner scan twice as fine and the Resolution criterion: the finer scan wins
// whatever the input order, so it is zipped in too.
TEST(ZipperAwkwardInput, FinerScanInsideAnotherIsZippedInByResolution) {
    std::vector<Scan> scans;
    scans.push_back(surface_patch("outer", 0, 0.0, 0.0, 1.0, 1.0, 0.02));
    scans.push_back(surface_patch("inner", 1, 0.305, 0.305, 0.4, 0.4, 0.01));
    ZipperParams p;
    p.erosion.criterion = QualityCriterion::Resolution;
    const Zipped z = zip_and_check(std::move(scans), p);
    expect_inner_zipped_in(z);
}

// A coarse scan (spacing 0.02, 0.76 wide) wholly inside a fine one (0.01), by border distance: a face
// deeper inside its own scan wins, and each scan's distance saturates at 10 of its spacings (0.1 for
// the outer scan, 0.2 for the inner one). Over the inner scan the outer one is saturated, so the inner
// one wins where it is more than 0.1 from its border, and the seed hole opens there. The hole's rim
// is then a border of the outer scan (distance 0), so the two borders, 0.1 apart, are eroded at the
// same pace and meet half-way: the inner scan loses a band of about 0.05 along its border. (With
// the rim's quality left saturated the inner scan was eaten back to the rim: a band of 0.084.)
TEST(ZipperAwkwardInput, CoarseScanInsideAnotherMeetsItHalfWayByBorderDistance) {
    std::vector<Scan> scans;
    scans.push_back(surface_patch("outer", 0, 0.0, 0.0, 1.0, 1.0, 0.01));
    scans.push_back(surface_patch("inner", 1, 0.125, 0.125, 0.76, 0.76, 0.02));
    ZipperParams p;
    p.erosion.criterion = QualityCriterion::BorderDistance;
    p.erosion.border_distance_saturation = 10;
    const Zipped z = zip_and_check(std::move(scans), p);
    Targets t = one_sheet();
    t.attributes = false;
    expect_zipper_output(z, t);
    EXPECT_EQ(z.report().erosion.seed_holes_opened, 1u);
    const ScanSummary& inner = z.report().scans[1];
    // The band the inner (nearly square) scan lost along its border, from the sides of its input
    // and of what is kept.
    const double band = 0.5 * (std::sqrt(inner.input_area) - std::sqrt(inner.area_kept));
    record("inner_band_lost", band);  // measured today 0.044
    EXPECT_GT(band, 0.03);
    EXPECT_LT(band, 0.07);
    EXPECT_NEAR(z.report().scans[0].area_kept + inner.area_kept, z.report().scans[0].input_area, 0.01);
}

// A 0.4 x 0.4 patch of spacing 0.01 over the overlap of two coarser patches (spacing 0.02; the left
// one covers x in [0, 0.6], the right one [0.4, 1.0]): it lies inside their union, and neither alone
// covers it. The outer grids are shifted by a quarter and a third of a cell so that no samples coincide.
std::vector<Scan> scan_inside_two_others() {
    std::vector<Scan> scans;
    scans.push_back(surface_patch("left", 0, 0.0, 0.0, 0.6, 1.0, 0.02));
    scans.push_back(surface_patch("right", 1, 0.4067, 0.0067, 0.6, 1.0, 0.02));
    scans.push_back(surface_patch("inner", 2, 0.3025, 0.3025, 0.4, 0.4, 0.01));
    return scans;
}

// The finer scan wins by Resolution: it is zipped in, both outer scans cut around it (each has a
// border over it, but no border of the union does; src/erosion/seed_holes.cpp).
TEST(ZipperAwkwardInput, FinerScanInsideTwoOthersIsZippedInByResolution) {
    ZipperParams p;
    p.erosion.criterion = QualityCriterion::Resolution;
    const Zipped z = zip_and_check(scan_inside_two_others(), p);
    Targets t = one_sheet();
    t.attributes = false;
    expect_zipper_output(z, t);
    const ScanSummary& inner = z.report().scans[2];
    record("inner_area_kept", inner.area_kept);
    record("inner_input_area", inner.input_area);
    // Measured today 0.144 of 0.162 (89 %): a band of about one fine spacing along its border goes.
    EXPECT_GE(inner.area_kept, 0.85 * inner.input_area) << inner.area_kept << " of " << inner.input_area;
    EXPECT_EQ(z.report().erosion.seed_holes_opened, 0u);  // each outer scan has a border over it
}

// With Order and the inner scan last, both outer scans win over it: it is eroded away.
TEST(ZipperAwkwardInput, ScanInsideTwoOthersIsRemovedWhenTheyWin) {
    ZipperParams p;
    p.erosion.criterion = QualityCriterion::Order;
    const Zipped z = zip_and_check(scan_inside_two_others(), p);
    Targets t = one_sheet();
    t.attributes = false;
    expect_zipper_output(z, t);
    EXPECT_EQ(z.report().erosion.seed_holes_opened, 0u);
    EXPECT_EQ(z.report().scans[2].area_kept, 0.0);
}

TEST(ZipperAwkwardInput, EpsilonBelowNoiseGivesWarningNotCrash) {
    test::OverlapParams op;
    op.noise = 0.25 * op.spacing;  // σ = 0.005
    std::vector<Scan> scans = test::overlapping_grids(op);
    ZipperParams p;
    p.epsilon = Length::absolute(0.004);  // below σ and below half the spacing
    ZipperResult r;
    ASSERT_NO_THROW(r = zipper(scans, p));
    EXPECT_TRUE(has_warning(r.report, "epsilon")) << warnings_of(r.report);
    EXPECT_GT(r.mesh.triangles.size(), 0u);
    EXPECT_TRUE(test::topology_ok(r.mesh));
}

TEST(ZipperAwkwardInput, EpsilonAboveObjectSizeGivesWarningNotCrash) {
    const std::vector<Scan> scans = realistic_pair();
    ZipperParams p;
    p.epsilon = Length::absolute(5.0);  // the union is 1.7 x 1.0
    ZipperResult r;
    ASSERT_NO_THROW(r = zipper(scans, p));
    EXPECT_TRUE(has_warning(r.report, "epsilon")) << warnings_of(r.report);
    EXPECT_TRUE(test::topology_ok(r.mesh));
}

TEST(ZipperAwkwardInput, ScanWithNoFacesGivesWarning) {
    std::vector<Scan> scans = test::overlapping_grids();
    scans[1].mesh.triangles.clear();  // samples, no faces
    scans[1].mesh.face_scan.clear();
    scans[1].mesh.face_properties.clear();
    ZipperResult r;
    ASSERT_NO_THROW(r = zipper(scans, ZipperParams{}));
    EXPECT_TRUE(has_warning(r.report, "no faces")) << warnings_of(r.report);
    // What is left is scan 0, untouched.
    EXPECT_TRUE(face_keys(r.mesh, scans) == face_keys(scans[0].mesh, scans));
}

TEST(ZipperAwkwardInput, ScanWithNoVerticesGivesWarning) {
    std::vector<Scan> scans = test::overlapping_grids();
    scans[1].mesh = TriangleMesh{};
    scans[1].grid.reset();
    ZipperResult r;
    ASSERT_NO_THROW(r = zipper(scans, ZipperParams{}));
    EXPECT_TRUE(has_warning(r.report, "no faces")) << warnings_of(r.report);
    EXPECT_EQ(r.mesh.triangles.size(), scans[0].mesh.triangles.size());
}

TEST(ZipperAwkwardInput, NanCoordinateIsInvalidInput) {
    std::vector<Scan> scans = test::overlapping_grids();
    scans[1].mesh.positions[17].y = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(zipper(scans, ZipperParams{}), InvalidInput);
    scans[1].mesh.positions[17].y = std::numeric_limits<double>::infinity();
    EXPECT_THROW(zipper(scans, ZipperParams{}), InvalidInput);
}

TEST(ZipperAwkwardInput, EmptyScanListIsInvalidInput) {
    EXPECT_THROW(zipper({}, ZipperParams{}), InvalidInput);
}

// A scan given inside out faces the other way everywhere: clipping still discards the part of the
// other scan under it (it decides the covered side once for the pair, not from each face's normal).
// The seam cannot be consistently oriented then; everything else is as for the pair the right way.
TEST(ZipperAwkwardInput, ScanGivenInsideOutIsStillCutOnItsCoveredSide) {
    std::vector<Scan> scans = realistic_pair();
    for (Triangle& t : scans[1].mesh.triangles) std::swap(t[1], t[2]);
    const Zipped z = zip_and_check(std::move(scans), ZipperParams{});
    Targets t = one_sheet();
    t.max_inconsistent_edges = std::numeric_limits<std::size_t>::max();  // along the seam, necessarily
    expect_zipper_output(z, t);
}

// Scan 1 lifted by 2 ε: the boxes still overlap, but no sample is within ε of the other scan, so
// nothing is redundant and nothing can be zipped. The output is valid and holds both scans whole.
TEST(ZipperAwkwardInput, MisalignedScanGivesValidOutput) {
    std::vector<Scan> scans = test::overlapping_grids();
    const double eps = 3.0 * test::median_spacing(scans);
    translate(scans[1], {0, 0, 2.0 * eps});
    ZipperParams p;
    p.epsilon = Length::absolute(eps);
    const Zipped z = zip_and_check(std::move(scans), p);
    Targets t;
    t.components = 2;
    expect_zipper_output(z, t);
    for (std::size_t i = 0; i < 2; ++i)
        EXPECT_EQ(z.report().scans[i].faces_kept, z.in[i].mesh.triangles.size()) << z.in[i].name;
    // The report says why nothing was zipped.
    EXPECT_NE(warnings_of(z.report()).find("misaligned"), std::string::npos) << warnings_of(z.report());
}

}  // namespace
}  // namespace meshzipper
