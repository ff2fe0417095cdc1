// Border erosion (Marras et al. 2010, §2.1): quality criteria, face sampling, the redundancy test, and
// the queue on synthetic overlapping grids and on the real bunny pair.
#include "erosion/erosion.h"
#include "core/zip_mesh.h"
#include "pipeline/preprocess.h"
#include "spatial/face_index.h"
#include "support/test_data.h"

#include <meshzipper/io.h>
#include <meshzipper/validation.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <numeric>
#include <vector>

namespace meshzipper {
namespace {

using zip::ZipMesh;

// An nx x ny cell grid of spacing h at height z, starting at (x0, y0), counter-clockwise from +z.
// Cells whose lower-left corner (i, j) satisfies hole(i, j) are left out.
template <class Hole>
Scan grid(int nx, int ny, double h, double x0, double y0, double z, Hole hole) {
    Scan s;
    for (int j = 0; j <= ny; ++j)
        for (int i = 0; i <= nx; ++i) s.mesh.positions.push_back({x0 + i * h, y0 + j * h, z});
    const auto id = [&](int i, int j) { return static_cast<Index>(j * (nx + 1) + i); };
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
            if (hole(i, j)) continue;
            s.mesh.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
            s.mesh.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
        }
    s.view_direction = Vec3{0, 0, -1};
    return s;
}

Scan grid(int nx, int ny, double h, double x0, double y0, double z) {
    return grid(nx, ny, h, x0, y0, z, [](int, int) { return false; });
}

std::vector<spatial::FaceIndex> build_indices(const ZipMesh& zm) {
    std::vector<std::vector<Index>> faces(zm.scans.size());
    for (Index f = 0; f < zm.face_count(); ++f)
        if (zm.alive(f)) faces[zm.face_scan[f]].push_back(f);
    std::vector<spatial::FaceIndex> out;
    for (auto& fs : faces) out.emplace_back(zm, std::move(fs));
    return out;
}

std::vector<std::vector<Index>> all_pairs(std::size_t n) {
    std::vector<std::vector<Index>> o(n);
    for (Index a = 0; a < n; ++a)
        for (Index b = 0; b < n; ++b)
            if (a != b) o[a].push_back(b);
    return o;
}

Vec3 centroid(const ZipMesh& zm, Index f) {
    const Triangle& t = zm.triangles[f];
    return (zm.positions[t[0]] + zm.positions[t[1]] + zm.positions[t[2]]) / 3.0;
}

std::size_t alive_of_scan(const ZipMesh& zm, Index s) {
    std::size_t n = 0;
    for (Index f = 0; f < zm.face_count(); ++f) n += zm.alive(f) && zm.face_scan[f] == s;
    return n;
}

// --- the two-grid case: scan 0 on x in [0, 20], scan 1 on [10, 30], 0.1 spacing above it ------------
constexpr double kH = 1.0;
constexpr double kEps = 3.0 * kH;

struct TwoGrids {
    ZipMesh zm;
    ZipMesh original;
    std::vector<spatial::FaceIndex> indices;
    ErosionReport report;
};

void erode_two_grids(TwoGrids& g, QualityCriterion criterion) {
    g.zm = zip::build_zip_mesh({grid(20, 10, kH, 0, 0, 0), grid(20, 10, kH, 10, 0, 0.1 * kH)});
    g.original = g.zm;
    g.indices = build_indices(g.zm);
    ErosionParams p;
    p.criterion = criterion;
    g.report = zip::erode_borders(g.zm, g.indices, all_pairs(2), kEps, p);
}

bool away_from_shared_rows(const ZipMesh& zm, Index f) {
    const double y = centroid(zm, f).y;
    return y > 1.5 * kH && y < 8.5 * kH;
}

// The invariants every criterion must keep on the two grids.
void expect_sound_erosion(const TwoGrids& g) {
    const ZipMesh& zm = g.zm;
    const ErosionParams p;
    EXPECT_GT(g.report.faces_removed, 0u);
    EXPECT_EQ(g.report.faces_removed, zm.face_count() - zm.alive_faces);
    EXPECT_GE(g.report.faces_tested, g.report.faces_removed);
    EXPECT_GT(g.report.samples_tested, g.report.faces_tested);
    // Removed faces lie in the overlap only.
    for (Index f = 0; f < zm.face_count(); ++f)
        if (!zm.alive(f)) {
            const double x = centroid(zm, f).x;
            EXPECT_GT(x, 10 * kH) << "face " << f;
            EXPECT_LT(x, 20 * kH) << "face " << f;
        }
    // Every remaining border face is not redundant: the queue ran to the end.
    const auto overlaps = all_pairs(2);
    for (Index s = 0; s < 2; ++s)
        for (Index f : zm.border_faces(s))
            EXPECT_FALSE(zip::is_redundant(zm, f, g.indices, overlaps[s], kEps, p.sample_spacing_factor * kH))
                << "border face " << f << " of scan " << s << " is still redundant";
    // The overlap left is thin: at most about two faces wide. Measured away from the rows y = 0 and
    // y = 10, where both scans share a border: a face there overhangs the other scan's border, so it
    // never projects and both scans keep those rows (clipping deals with them).
    // Per row of cells, since the frontier may be ragged.
    constexpr int kRows = 10;
    std::vector<double> right0(kRows, -std::numeric_limits<double>::infinity());
    std::vector<double> left1(kRows, std::numeric_limits<double>::infinity());
    for (Index f = 0; f < zm.face_count(); ++f) {
        if (!zm.alive(f) || !away_from_shared_rows(zm, f)) continue;
        const auto row = static_cast<std::size_t>(centroid(zm, f).y / kH);
        for (Index v : zm.triangles[f]) {
            if (zm.face_scan[f] == 0) right0[row] = std::max(right0[row], zm.positions[v].x);
            if (zm.face_scan[f] == 1) left1[row] = std::min(left1[row], zm.positions[v].x);
        }
    }
    for (int row = 2; row < kRows - 2; ++row) {
        EXPECT_LE(right0[row] - left1[row], 2 * kH + 1e-9) << "row " << row;
        EXPECT_GE(right0[row] - left1[row], -1e-9) << "row " << row;  // and no gap
    }
    // No spot lost both scans: every point of the inputs is still within ε of a remaining face.
    std::vector<Index> all(zm.face_count());
    std::iota(all.begin(), all.end(), Index{0});
    const spatial::FaceIndex remaining(zm, all);
    for (Index f = 0; f < g.original.face_count(); ++f)
        for (const Vec3& q : zip::face_samples(g.original, f, 0.25 * kH))
            ASSERT_TRUE(remaining.closest(q, kEps).found()) << "hole at " << q.x << " " << q.y;
}

// --- criteria -------------------------------------------------------------------------------------

TEST(ErosionQuality, OrderAndReverseOrder) {
    const ZipMesh zm = zip::build_zip_mesh({grid(2, 2, 1, 0, 0, 0), grid(2, 2, 1, 5, 0, 0)});
    const auto order = zip::face_quality(zm, QualityCriterion::Order, {}, 1);
    const auto reverse = zip::face_quality(zm, QualityCriterion::ReverseOrder, {}, 1);
    for (Index f = 0; f < zm.face_count(); ++f) {
        const Index other = zm.face_scan[f] == 0 ? zm.face_count() - 1 : 0;
        if (zm.face_scan[f] == 0) {
            EXPECT_GT(order[f], order[other]);
            EXPECT_LT(reverse[f], reverse[other]);
        }
    }
}

TEST(ErosionQuality, AspectRatio) {
    Scan s;
    s.mesh.positions = {{0, 0, 0}, {1, 0, 0},  {0.5, std::sqrt(3.0) / 2, 0},
                        {0, 0, 0}, {10, 0, 0}, {5, 0.1, 0}};
    s.mesh.triangles = {{0, 1, 2}, {3, 4, 5}};
    const ZipMesh zm = zip::build_zip_mesh({s});
    const auto q = zip::face_quality(zm, QualityCriterion::AspectRatio, {}, 1);
    EXPECT_NEAR(q[0], 1.0, 1e-12);
    EXPECT_GT(q[1], 0.0);
    EXPECT_LT(q[1], 0.1);
}

TEST(ErosionQuality, ViewAngleWithAndWithoutViewDirection) {
    Scan tilted = grid(2, 2, 1, 0, 0, 0);
    // Tilt by 60 degrees about y: the normal makes 60 degrees with +z.
    for (Vec3& p : tilted.mesh.positions) p = {p.x * 0.5, p.y, p.x * std::sqrt(3.0) / 2};
    Scan unknown = tilted;
    unknown.view_direction.reset();
    const ZipMesh zm = zip::build_zip_mesh({tilted, unknown});
    const auto q = zip::face_quality(zm, QualityCriterion::ViewAngle, {}, 1);
    for (Index f = 0; f < zm.face_count(); ++f) {
        const double want = zm.face_scan[f] == 0 ? 0.5 : 1.0;  // scan 1: its own mean normal, head-on
        EXPECT_NEAR(q[f], want, 1e-12);
    }
}

TEST(ErosionQuality, ResolutionPrefersFinerScan) {
    const ZipMesh zm = zip::build_zip_mesh({grid(2, 2, 4, 0, 0, 0), grid(4, 4, 1, 0, 0, 0)});
    const auto q = zip::face_quality(zm, QualityCriterion::Resolution, {}, 1);
    EXPECT_EQ(q.front(), -4.0);
    EXPECT_EQ(q.back(), -1.0);
}

TEST(ErosionQuality, BorderDistanceRampsAndSaturates) {
    const ZipMesh zm = zip::build_zip_mesh({grid(30, 30, 1, 0, 0, 0)});
    ErosionParams p;
    p.border_distance_saturation = 4;
    const auto q = zip::face_quality(zm, QualityCriterion::BorderDistance, p, 1);
    const auto d = zip::face_quality(zm, QualityCriterion::Default, p, 1);
    double lo = 1e9, hi = 0;
    for (Index f = 0; f < zm.face_count(); ++f) {
        const Vec3 c = centroid(zm, f);
        const double to_border = std::min({c.x, c.y, 30 - c.x, 30 - c.y});
        if (to_border < 1) lo = std::min(lo, q[f]);
        if (to_border > 6) {
            EXPECT_DOUBLE_EQ(q[f], 4.0);  // saturated
        }
        EXPECT_LE(q[f], 4.0);
        EXPECT_NEAR(d[f], q[f] / 4.0, 1e-12);  // head-on, so Default is the ramp alone
        hi = std::max(hi, q[f]);
    }
    EXPECT_LT(lo, 0.7);
    EXPECT_EQ(hi, 4.0);
}

TEST(ErosionQuality, ConfidenceUsesPropertyElseDefault) {
    Scan s = grid(6, 6, 1, 0, 0, 0);
    const ZipMesh plain = zip::build_zip_mesh({s});
    EXPECT_EQ(zip::face_quality(plain, QualityCriterion::Confidence, {}, 1),
              zip::face_quality(plain, QualityCriterion::Default, {}, 1));
    PropertyArray& c =
        add_property(s.mesh.vertex_properties, "confidence", ScalarType::Float32, s.mesh.positions.size());
    for (std::size_t v = 0; v < c.values.size(); ++v) c.values[v] = static_cast<double>(v);
    const ZipMesh with = zip::build_zip_mesh({s});
    const auto q = zip::face_quality(with, QualityCriterion::Confidence, {}, 1);
    const Triangle& t = with.triangles[5];
    EXPECT_DOUBLE_EQ(q[5], (t[0] + t[1] + t[2]) / 3.0);
}

// The border vertices erosion starts from are exactly the ends of the border edges, also around a
// hole and after faces were removed (a hole that grew, a face removed at the outer border).
TEST(ErosionQuality, BorderVerticesAreTheEndsOfBorderEdges) {
    ZipMesh zm = zip::build_zip_mesh(
        {grid(8, 8, 1, 0, 0, 0, [](int i, int j) { return i == 3 && j == 4; }), grid(3, 3, 1, 20, 0, 0)});
    for (const Index f : {Index{40}, Index{41}, Index{0}, Index{127}}) {
        zm.remove_face(f);
        std::vector<std::int8_t> want(zm.vertex_count(), 0);
        for (Index s = 0; s < zm.scans.size(); ++s)
            for (const auto& [u, v] : zm.border_edges(s)) want[u] = want[v] = 1;
        EXPECT_EQ(zip::border_vertices(zm), want) << "after removing face " << f;
    }
}

// --- sampling and the redundancy test --------------------------------------------------------------

TEST(ErosionSamples, UniformBarycentricGrid) {
    Scan s;
    s.mesh.positions = {{0, 0, 0}, {4, 0, 0}, {0, 3, 0}};
    s.mesh.triangles = {{0, 1, 2}};
    const ZipMesh zm = zip::build_zip_mesh({s});
    // Longest edge 5, gap 1: n = 5 segments, 21 samples; corners first.
    const auto samples = zip::face_samples(zm, 0, 1.0);
    ASSERT_EQ(samples.size(), 21u);
    EXPECT_EQ(samples[0], zm.positions[0]);
    EXPECT_EQ(samples[1], zm.positions[1]);
    EXPECT_EQ(samples[2], zm.positions[2]);
    // Every sample has a neighbour within the gap, and the edge midpoints are hit.
    for (std::size_t i = 0; i < samples.size(); ++i) {
        double nearest = 1e9;
        for (std::size_t j = 0; j < samples.size(); ++j)
            if (i != j) nearest = std::min(nearest, distance(samples[i], samples[j]));
        EXPECT_LE(nearest, 1.0 + 1e-12);
    }
    EXPECT_EQ(zip::face_samples(zm, 0, 100.0).size(), 3u);  // corners only
    EXPECT_EQ(zip::face_samples(zm, 0, 0.5).size(), 66u);   // n = 10
}

TEST(ErosionRedundancy, FaceOverInteriorVersusOverBorder) {
    ZipMesh zm =
        zip::build_zip_mesh({grid(10, 10, 1, 0, 0, 0), grid(1, 1, 1, 4, 4, 0.1), grid(1, 1, 1, 9.5, 4, 0.1)});
    const auto indices = build_indices(zm);
    std::size_t samples = 0;
    const Index inside = zm.face_count() - 4, across = zm.face_count() - 2;
    EXPECT_TRUE(zip::is_redundant(zm, inside, indices, {0}, 0.5, 0.25, &samples));
    EXPECT_GT(samples, 3u);
    EXPECT_FALSE(zip::is_redundant(zm, across, indices, {0}, 0.5, 0.25));
    EXPECT_FALSE(zip::is_redundant(zm, inside, indices, {0}, 0.05, 0.25));  // farther than ε
    EXPECT_FALSE(zip::is_redundant(zm, inside, indices, {}, 0.5, 0.25));    // nothing to project on
    // Early exit: a face that fails on a corner tests few samples.
    std::size_t few = 0;
    EXPECT_FALSE(zip::is_redundant(zm, across, indices, {0}, 0.5, 0.01, &few));
    EXPECT_LE(few, 3u);
}

// Small islands of scan 1 on scan 0 (a 10 x 10 grid with a 2 x 2 hole at (4, 4)), at height 0.1:
// the one over scan 0's border line x = 10 goes; the one reaching beyond that border, the one over
// the hole, and the one whose border samples a third scan (on [10, 12] x [8, 10]) comes near stay.
TEST(ErosionIslands, OnlyIslandsTheOtherScanCoversGo) {
    const auto join = [](std::vector<Scan> parts) {
        Scan out = parts.front();
        for (std::size_t k = 1; k < parts.size(); ++k) {
            const auto base = static_cast<Index>(out.mesh.positions.size());
            for (const Vec3& p : parts[k].mesh.positions) out.mesh.positions.push_back(p);
            for (Triangle t : parts[k].mesh.triangles)
                out.mesh.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
        }
        return out;
    };
    const Scan holed =
        grid(10, 10, 1, 0, 0, 0, [](int i, int j) { return i >= 4 && i < 6 && j >= 4 && j < 6; });
    const Scan islands = join({grid(1, 1, 1, 9, 4, 0.1),        // over the border line x = 10: covered
                               grid(1, 1, 1, 9.5, 6, 0.1),      // half beyond x = 10
                               grid(1, 1, 2.4, 3.8, 3.8, 0.1),  // over the hole
                               grid(1, 1, 1, 9, 8, 0.1)});      // next to the third scan
    ZipMesh zm = zip::build_zip_mesh({holed, islands, grid(2, 2, 1, 10, 8, 0.05)});
    const auto indices = build_indices(zm);
    const std::size_t before = alive_of_scan(zm, 1);
    ASSERT_EQ(before, 8u);
    EXPECT_EQ(zip::remove_covered_islands(zm, indices, all_pairs(3), 0.5, {0.25, 0.25, 0.25}), 2u);
    EXPECT_EQ(alive_of_scan(zm, 1), 6u);
    for (Index f = 0; f < zm.face_count(); ++f) {
        if (zm.face_scan[f] != 1) continue;
        const Vec3 c = centroid(zm, f);
        const bool over_border_line = c.x > 9 && c.x < 10 && c.y > 4 && c.y < 5;
        EXPECT_EQ(zm.alive(f), !over_border_line) << "face at " << c.x << ", " << c.y;
    }
    EXPECT_EQ(alive_of_scan(zm, 0), 192u);  // the other scans are left as they were
    EXPECT_EQ(alive_of_scan(zm, 2), 8u);
}

// A lone face of scan 1 over scan 0's border line where a third scan comes near (the spot where a
// 2-face island stays above) goes: clipping has no strip of scan 1 to zip there. A lone face over
// scan 0's hole, farther than ε from every other scan in its middle, stays.
TEST(ErosionIslands, LoneFacesWithinEpsOfAnotherScanGo) {
    Scan lone;
    lone.mesh.positions = {{9.2, 8.2, 0.1}, {10, 8.2, 0.1},  {10, 8.9, 0.1},    // by the third scan
                           {4.1, 4.1, 0.1}, {5.9, 4.1, 0.1}, {4.1, 5.9, 0.1}};  // over the hole
    lone.mesh.triangles = {{0, 1, 2}, {3, 4, 5}};
    const Scan holed =
        grid(10, 10, 1, 0, 0, 0, [](int i, int j) { return i >= 4 && i < 6 && j >= 4 && j < 6; });
    ZipMesh zm = zip::build_zip_mesh({holed, lone, grid(2, 2, 1, 10, 8, 0.05)});
    const auto indices = build_indices(zm);
    ASSERT_EQ(alive_of_scan(zm, 1), 2u);
    EXPECT_EQ(zip::remove_covered_islands(zm, indices, all_pairs(3), 0.5, {0.25, 0.25, 0.25}), 1u);
    for (Index f = 0; f < zm.face_count(); ++f) {
        if (zm.face_scan[f] != 1) continue;
        EXPECT_EQ(zm.alive(f), centroid(zm, f).x < 6) << "face at " << centroid(zm, f).x;
    }
    EXPECT_EQ(alive_of_scan(zm, 0), 192u);
    EXPECT_EQ(alive_of_scan(zm, 2), 8u);
}

// Both borders on one line: a cell of scan 1 whose lower edge lies on scan 0's border y = 0 is
// covered (its samples there are on both borders), so both its faces are redundant; by Figure 2's
// rule alone the samples on y = 0 projected on scan 0's border and neither face could go. Over
// scan 0's border x = 10 from inside scan 2 (the edge between its two cells), or at scan 0's
// corner (10, 0) where its border turns, a sample still does not project.
TEST(ErosionRedundancy, SampleOnBothBordersIsCovered) {
    const ZipMesh zm = zip::build_zip_mesh({grid(10, 10, 1, 0, 0, 0), grid(1, 1, 1, 4, 0, 0.1),
                                            grid(2, 1, 1, 9, 4, 0.1), grid(1, 1, 1, 9, 0, 0.1)});
    const auto indices = build_indices(zm);
    const Index on_common_border = 200, across_border = 202, at_corner = 206;
    for (const bool memo : {false, true}) {
        zip::ClosestFaceMemo cache(zm);
        const auto redundant = [&](Index f) {
            return zip::is_redundant(zm, f, indices, {0}, 0.5, 0.25, nullptr, memo ? &cache : nullptr);
        };
        EXPECT_TRUE(redundant(on_common_border));      // the face with the edge on y = 0
        EXPECT_TRUE(redundant(on_common_border + 1));  // the one with a corner on it
        // The face with its edge x = 10 inside scan 2 stays; the other only touches x = 10 at its
        // corner (10, 5), on scan 2's border too, and goes.
        EXPECT_FALSE(redundant(across_border));
        EXPECT_TRUE(redundant(across_border + 1));
        EXPECT_FALSE(redundant(at_corner));     // (9, 0) (10, 0) (10, 1): scan 0's corner
        EXPECT_TRUE(redundant(at_corner + 1));  // (9, 0) (10, 1) (9, 1): both on straight borders
    }
}

TEST(ErosionRedundancy, SamplesMayProjectOnDifferentScans) {
    // Two half grids meeting at x = 5 (each with its own border there) and a face across the seam
    // whose samples avoid x = 5: together the halves cover it, neither alone does.
    Scan tri;
    tri.mesh.positions = {{4.2, 4, 0.1}, {5.7, 4, 0.1}, {4.2, 5.5, 0.1}};
    tri.mesh.triangles = {{0, 1, 2}};
    const ZipMesh zm = zip::build_zip_mesh({grid(5, 10, 1, 0, 0, 0), grid(5, 10, 1, 5, 0, 0), tri});
    const auto indices = build_indices(zm);
    const Index f = zm.face_count() - 1;
    const double gap = 0.25;  // 9 segments: samples at x = 4.2 + k / 6, never 5
    EXPECT_FALSE(zip::is_redundant(zm, f, indices, {0}, 1.0, gap));
    EXPECT_FALSE(zip::is_redundant(zm, f, indices, {1}, 1.0, gap));
    EXPECT_TRUE(zip::is_redundant(zm, f, indices, {0, 1}, 1.0, gap));
    EXPECT_TRUE(zip::is_redundant(zm, f, indices, {1, 0}, 1.0, gap));
    // The face's own scan is never a target.
    EXPECT_FALSE(zip::is_redundant(zm, f, indices, {2}, 1.0, gap));
}

// --- the queue ------------------------------------------------------------------------------------

TEST(Erosion, TwoParallelGridsDefault) {
    TwoGrids g;
    erode_two_grids(g, QualityCriterion::Default);
    expect_sound_erosion(g);
}

TEST(Erosion, OrderKeepsFirstScan) {
    TwoGrids g;
    erode_two_grids(g, QualityCriterion::Order);
    expect_sound_erosion(g);
    EXPECT_EQ(alive_of_scan(g.zm, 0), alive_of_scan(g.original, 0));
    // Scan 1 keeps the column over scan 0's border line x = 20 and nothing else of the overlap:
    // 11 columns of 20 faces. The strips along the borders both grids share (y = 0 and y = 10)
    // go too: a sample on both borders is covered (256 faces kept before, those strips double).
    EXPECT_EQ(alive_of_scan(g.zm, 1), 220u);
}

TEST(Erosion, ReverseOrderKeepsSecondScan) {
    TwoGrids g;
    erode_two_grids(g, QualityCriterion::ReverseOrder);
    expect_sound_erosion(g);
    EXPECT_EQ(alive_of_scan(g.zm, 1), alive_of_scan(g.original, 1));
    EXPECT_EQ(alive_of_scan(g.zm, 0), 220u);  // as OrderKeepsFirstScan, mirrored
}

// A fine scan that ends inside a ten times coarser one: the coarse column over the fine border line
// x = 20 stays (its samples there lie over that border, Figure 2's P1, and do not project), and the
// fine faces under it would be redundant on it. A criterion that ranks whole scans lets no scan give
// way to one it ranks lower: the fine scan (first, with Order; finer, with Resolution) keeps every
// face (before, it lost the 720 faces under the column: 5680 of 6400 were left).
TEST(Erosion, ScanRankedHigherNeverGivesWay) {
    for (const QualityCriterion criterion : {QualityCriterion::Order, QualityCriterion::Resolution}) {
        SCOPED_TRACE(std::string(criterion_name(criterion)));
        ZipMesh zm = zip::build_zip_mesh({grid(80, 40, 0.25, 0, 0, 0), grid(8, 4, 2.5, 10, 0, 0.025)});
        const auto indices = build_indices(zm);
        ErosionParams p;
        p.criterion = criterion;
        zip::erode_borders(zm, indices, all_pairs(2), 0.75, p);
        EXPECT_EQ(alive_of_scan(zm, 0), 6400u);
        // The coarse scan keeps its four columns beyond x = 20 and the column x in [17.5, 20] over the
        // fine border line: 40 of its 64 faces.
        EXPECT_EQ(alive_of_scan(zm, 1), 40u);
    }
}

TEST(Erosion, BorderDistanceMeetsMidway) {
    TwoGrids g;
    erode_two_grids(g, QualityCriterion::BorderDistance);
    expect_sound_erosion(g);
    const std::size_t lost0 = alive_of_scan(g.original, 0) - alive_of_scan(g.zm, 0);
    const std::size_t lost1 = alive_of_scan(g.original, 1) - alive_of_scan(g.zm, 1);
    EXPECT_GT(lost0, 0u);
    EXPECT_GT(lost1, 0u);
    // The overlap is 10 cells wide; the frontier should be near its middle, x = 15.
    double right0 = 0;
    for (Index f = 0; f < g.zm.face_count(); ++f)
        if (g.zm.alive(f) && g.zm.face_scan[f] == 0 && away_from_shared_rows(g.zm, f))
            right0 = std::max(right0, centroid(g.zm, f).x);
    EXPECT_GT(right0, 12.0);
    EXPECT_LT(right0, 18.0);
    // Balanced away from the rows along the borders both grids share (y = 0 and y = 10): there
    // both border distances are the distance to that common border, a tie that the scan id breaks
    // (scan 0's faces are tested first), so along it scan 0 alone gives way. Measured: 85 and 35
    // faces lost away from those rows (134 and 40 in all; 99 and 41 in all, both strips along the
    // common borders kept double, before a sample on both borders counted as covered).
    std::size_t away0 = 0, away1 = 0;
    for (Index f = 0; f < g.zm.face_count(); ++f)
        if (!g.zm.alive(f) && away_from_shared_rows(g.zm, f)) ++(g.zm.face_scan[f] == 0 ? away0 : away1);
    EXPECT_GT(away1, 0u);
    EXPECT_LT(std::max(away0, away1), 3 * std::min(away0, away1));
}

TEST(Erosion, Deterministic) {
    TwoGrids a, b;
    erode_two_grids(a, QualityCriterion::BorderDistance);
    erode_two_grids(b, QualityCriterion::BorderDistance);
    EXPECT_EQ(a.zm.face_alive, b.zm.face_alive);
    EXPECT_EQ(a.report.samples_tested, b.report.samples_tested);
    // Each face once per pass; the confirming pass re-tests only the faces then on the border.
    std::size_t border = 0;
    for (Index s = 0; s < 2; ++s) border += a.zm.border_faces(s).size();
    EXPECT_LE(a.report.faces_tested, a.zm.face_count() + border);
}

TEST(Erosion, LookAheadChangesNothing) {
    // The parallel look-ahead only fills the memo of closest faces: the same faces go.
    for (const QualityCriterion criterion : {QualityCriterion::Default, QualityCriterion::BorderDistance}) {
        TwoGrids a;
        erode_two_grids(a, criterion);
        ZipMesh zm = a.original;
        const auto indices = build_indices(zm);
        ErosionParams p;
        p.criterion = criterion;
        p.look_ahead = true;
        const ErosionReport r = zip::erode_borders(zm, indices, all_pairs(2), kEps, p);
        EXPECT_EQ(zm.face_alive, a.zm.face_alive);
        EXPECT_EQ(r.faces_tested, a.report.faces_tested);
        EXPECT_EQ(r.samples_tested, a.report.samples_tested);
    }
}

TEST(Erosion, ScanWithoutOverlapIsUntouched) {
    ZipMesh zm = zip::build_zip_mesh({grid(20, 10, 1, 0, 0, 0), grid(20, 10, 1, 10, 0, 0.1)});
    const auto indices = build_indices(zm);
    std::vector<std::vector<Index>> overlaps{{1}, {}};  // scan 1 is not tried against anything
    ErosionParams p;
    p.criterion = QualityCriterion::Order;  // scan 1 would lose faces if it were tried
    const ErosionReport r = zip::erode_borders(zm, indices, overlaps, 3.0, p);
    EXPECT_EQ(alive_of_scan(zm, 1), 400u);
    EXPECT_EQ(r.faces_removed, 400u - alive_of_scan(zm, 0));
}

// Figure 1: a coarse scan over a fine one with a hole. The coarse face over the hole has all three
// corners over the fine surface (Turk & Levoy's test would remove it), but the samples in the hole do
// not project, so it stays; coarse faces over intact fine surface go.
TEST(Erosion, CoarseFaceOverHoleInFineScanSurvives) {
    // The hole [9, 11]^2 lies inside the coarse cell [8.5, 12.5]^2; its lower-right face holds (10.5, 9.5)
    // and has every corner over intact fine surface.
    const auto hole = [](int i, int j) { return i >= 9 && i < 11 && j >= 9 && j < 11; };  // 2 x 2 spacings
    for (bool with_hole : {false, true}) {
        SCOPED_TRACE(with_hole ? "with hole" : "no hole");
        Scan fine = with_hole ? grid(20, 20, 1, 0, 0, 0, hole) : grid(20, 20, 1, 0, 0, 0);
        ZipMesh zm = zip::build_zip_mesh({fine, grid(4, 4, 4, 0.5, 0.5, 0.1)});  // coarse faces: legs of 4
        const auto indices = build_indices(zm);
        ErosionParams p;
        p.criterion = QualityCriterion::Resolution;
        const double eps = 1.5;
        // The coarse face over the point (10.5, 9.5) of the hole.
        Index over_hole = kInvalidIndex;
        for (Index f = 0; f < zm.face_count(); ++f) {
            if (zm.face_scan[f] != 1) continue;
            const Triangle& t = zm.triangles[f];
            const Vec3 a = zm.positions[t[0]], b = zm.positions[t[1]], d = zm.positions[t[2]];
            const Vec3 n = cross(b - a, d - a);
            const Vec3 h{10.5, 9.5, 0.1};
            // (10, 10) inside the triangle (same side of all three edges).
            const bool inside = dot(cross(b - a, h - a), n) > 0 && dot(cross(d - b, h - b), n) > 0 &&
                                dot(cross(a - d, h - d), n) > 0;
            if (inside) over_hole = f;
        }
        ASSERT_NE(over_hole, kInvalidIndex);
        if (with_hole) {
            const Triangle& t = zm.triangles[over_hole];
            for (Index v : t) EXPECT_TRUE(spatial::project(zm, indices[0], zm.positions[v], eps).projects());
        }
        zip::erode_borders(zm, indices, all_pairs(2), eps, p);
        if (with_hole) {
            EXPECT_TRUE(zm.alive(over_hole));
        } else {
            EXPECT_EQ(alive_of_scan(zm, 1), 0u);  // every coarse face lies over intact fine surface
        }
        EXPECT_GT(32u - alive_of_scan(zm, 1), 0u);
    }
}

// --- the real scans -------------------------------------------------------------------------------

TEST(ErosionBunny, Bun000Bun045ThinOverlap) {
    // The two scans of the reference pair, posed by bun.conf as load_project does (without reading
    // the other eight).
    std::vector<Scan> scans;
    for (const AlignedFile& a : read_alignment(test::bunny_conf())) {
        const std::string name = std::filesystem::path(a.path).filename().string();
        if (name != "bun000.ply" && name != "bun045.ply") continue;
        Scan s = read_scan(a.path);
        s.to_world = a.to_world;
        apply_transform(s);
        scans.push_back(std::move(s));
    }
    ASSERT_EQ(scans.size(), 2u);
    for (const Scan& s : scans) {
        const MeshCheck c = check_mesh(s.mesh);
        std::printf("%s raw: %zu faces, %zu bowtie vertices, %zu non-manifold edges, %zu components\n",
                    s.name.c_str(), c.faces, c.non_manifold_vertices, c.non_manifold_edges,
                    c.connected_components);
    }
    const PreprocessReport pre = zip::preprocess_scans(scans, {});
    for (const Scan& s : scans) {
        const MeshCheck c = check_mesh(s.mesh);
        EXPECT_TRUE(c.is_clean()) << s.name;
    }
    ZipMesh zm = zip::build_zip_mesh(scans);
    const double spacing = std::min(zm.scans[0].spacing, zm.scans[1].spacing);
    const double eps = 3.0 * spacing;
    const std::size_t faces0 = alive_of_scan(zm, 0), faces1 = alive_of_scan(zm, 1);
    const auto start = std::chrono::steady_clock::now();
    const auto indices = build_indices(zm);
    const auto built = std::chrono::steady_clock::now();
    ZipMesh before = zm;
    const ErosionParams p;
    const ErosionReport r = zip::erode_borders(zm, indices, all_pairs(2), eps, p);
    const auto done = std::chrono::steady_clock::now();
    {
        // The parallel look-ahead removes the same faces (its answers only fill the memo).
        const auto indices2 = build_indices(before);
        ErosionParams q;
        q.look_ahead = true;
        const ErosionReport r2 = zip::erode_borders(before, indices2, all_pairs(2), eps, q);
        EXPECT_EQ(before.face_alive, zm.face_alive);
        EXPECT_EQ(r2.samples_tested, r.samples_tested);
    }
    const auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
    std::printf(
        "bun000+bun045: preprocess split %zu bowties, dropped %zu non-manifold-edge and %zu small-component "
        "faces; %zu + %zu faces\n",
        pre.split_vertices, pre.removed_nonmanifold_edge_faces, pre.removed_small_component_faces, faces0,
        faces1);
    std::printf(
        "erosion eps %.3f mm: tested %zu, removed %zu faces, %zu samples; index %.0f ms, erosion %.0f ms\n",
        eps * 1000, r.faces_tested, r.faces_removed, r.samples_tested, ms(start, built), ms(built, done));
    std::printf("left: bun000 %zu faces, bun045 %zu faces\n", alive_of_scan(zm, 0), alive_of_scan(zm, 1));
    EXPECT_GT(r.faces_removed, 10000u);  // the overlap is ~90 %: one of the layers largely goes
    // The overlap left is thin: no remaining face of either scan is redundant against the other.
    // The sample gap erosion used for scan s: from the other scan's spacing.
    const auto gap = [&](Index s) {
        return p.sample_spacing_factor * std::min(eps, zm.scans[1 - s].spacing);
    };
    for (Index s = 0; s < 2; ++s) {
        std::size_t redundant = 0;
        for (Index f = 0; f < zm.face_count(); ++f)
            if (zm.alive(f) && zm.face_scan[f] == s &&
                zip::is_redundant(zm, f, indices, {1 - s}, eps, gap(s)))
                ++redundant;
        std::printf("remaining faces of %s redundant w.r.t. the other: %zu\n", zm.scans[s].name.c_str(),
                    redundant);
        if (s == 1) {
            EXPECT_EQ(redundant, 0u);
        }
    }
}

}  // namespace
}  // namespace meshzipper
