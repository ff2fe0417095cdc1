// Tests of the test-support library: the synthetic scans are what they claim to be, and every checker
// reports the defect it exists for (and stays quiet on the clean counterpart). A checker that cannot
// fail would make every zipper test that relies on it meaningless.
#include "support/mesh_checks.h"
#include "support/synthetic_scans.h"
#include "support/test_data.h"

#include <meshzipper/io.h>
#include <meshzipper/validation.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <map>
#include <tuple>

namespace meshzipper::test {
namespace {

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif
#else
constexpr bool kSanitized = false;
#endif

TriangleMesh concatenate(const std::vector<Scan>& scans) {
    TriangleMesh out;
    for (const Scan& s : scans) append_mesh(out, s.mesh);
    return out;
}

/// Merges vertices whose positions agree to 1e-9 (the first one stays), then drops unused vertices.
void weld(TriangleMesh& m) {
    std::map<std::tuple<long long, long long, long long>, Index> first;
    std::vector<Index> to(m.positions.size());
    for (std::size_t v = 0; v < m.positions.size(); ++v) {
        const Vec3 p = m.positions[v];
        const auto key =
            std::make_tuple(std::llround(p.x * 1e9), std::llround(p.y * 1e9), std::llround(p.z * 1e9));
        to[v] = first.emplace(key, Index(v)).first->second;
    }
    for (Triangle& t : m.triangles)
        for (Index& v : t) v = to[v];
    remove_unreferenced_vertices(m);
}

/// What a perfect zipper would make of two noise-free, grid-aligned scans: scan 0's faces left of
/// cut_x, scan 1's faces right of it, welded into one conforming sheet.
TriangleMesh stitched_union(const std::vector<Scan>& in, double cut_x) {
    TriangleMesh out;
    for (std::size_t s = 0; s < 2; ++s) {
        TriangleMesh part = in[s].mesh;
        std::vector<bool> keep(part.triangles.size());
        for (std::size_t f = 0; f < keep.size(); ++f) {
            const Triangle& t = part.triangles[f];
            const double x = (part.positions[t[0]].x + part.positions[t[1]].x + part.positions[t[2]].x) / 3;
            keep[f] = (s == 0) == (x < cut_x);
        }
        filter_faces(part, keep);
        remove_unreferenced_vertices(part);
        append_mesh(out, part);
    }
    weld(out);
    return out;
}

/// Two aligned scans with coinciding grid lines: overlap 0.5 of a unit patch at spacing 0.02.
std::vector<Scan> aligned_pair() {
    OverlapParams p;
    p.overlap = 0.5;
    p.spacing = 0.02;
    return overlapping_grids(p);
}

TriangleMesh single_triangle_mesh(std::vector<Vec3> positions, std::vector<Triangle> triangles) {
    TriangleMesh m;
    m.positions = std::move(positions);
    m.triangles = std::move(triangles);
    m.vertex_scan.assign(m.positions.size(), 0);
    m.face_scan.assign(m.triangles.size(), 0);
    return m;
}

/// Removes the faces of `m` with a vertex within `radius` of (cx, cy) in the plane.
void cut_hole(TriangleMesh& m, double cx, double cy, double radius) {
    std::vector<bool> keep(m.triangles.size(), true);
    for (std::size_t f = 0; f < keep.size(); ++f)
        for (Index v : m.triangles[f]) {
            const Vec3 p = m.positions[v];
            if ((p.x - cx) * (p.x - cx) + (p.y - cy) * (p.y - cy) < radius * radius) keep[f] = false;
        }
    filter_faces(m, keep);
    remove_unreferenced_vertices(m);
}

// ---- Generators --------------------------------------------------------------------------------------

void expect_clean_scan(const Scan& s, std::size_t index, std::size_t boundary_loops) {
    SCOPED_TRACE(s.name);
    const MeshCheck c = check_mesh(s.mesh);
    EXPECT_TRUE(c.is_clean()) << to_string(c);
    EXPECT_EQ(c.inconsistent_orientation_edges, 0u);
    EXPECT_EQ(c.unreferenced_vertices, 0u);
    EXPECT_EQ(c.connected_components, 1u);
    EXPECT_EQ(c.boundary_loops, boundary_loops);
    EXPECT_TRUE(s.transform_applied);
    ASSERT_TRUE(s.view_direction.has_value());
    ASSERT_TRUE(s.viewpoint.has_value());
    ASSERT_TRUE(s.grid.has_value());
    EXPECT_EQ(s.mesh.vertex_scan, std::vector<Index>(s.mesh.positions.size(), Index(index)));
    EXPECT_EQ(s.mesh.face_scan, std::vector<Index>(s.mesh.triangles.size(), Index(index)));
    // Counter-clockwise seen from the scanner: every face normal points against the view direction.
    for (const Triangle& t : s.mesh.triangles) {
        const Vec3 n = cross(s.mesh.positions[t[1]] - s.mesh.positions[t[0]],
                             s.mesh.positions[t[2]] - s.mesh.positions[t[0]]);
        ASSERT_LT(dot(n, *s.view_direction), 0);
    }
    // The grid names every vertex exactly once.
    std::vector<int> seen(s.mesh.positions.size(), 0);
    for (std::int32_t cell : s.grid->cells)
        if (cell >= 0) ++seen[std::size_t(cell)];
    EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), std::ptrdiff_t(seen.size()));
}

TEST(SyntheticScans, OverlappingGridsAreCleanScansInOneFrame) {
    OverlapParams p;
    p.count = 3;
    p.noise = 0.002;
    p.misalign_translation = {0.001, -0.002, 0.0005};
    p.misalign_rotation_deg = 0.5;
    const auto scans = overlapping_grids(p);
    ASSERT_EQ(scans.size(), 3u);
    for (std::size_t k = 0; k < scans.size(); ++k) {
        expect_clean_scan(scans[k], k, 1);
        EXPECT_EQ(scans[k].name, "grid" + std::to_string(k));
    }
    EXPECT_TRUE(scans[0].to_world.is_identity());
    EXPECT_FALSE(scans[1].to_world.is_identity());
    EXPECT_TRUE(scans[1].to_world.is_rigid());
    EXPECT_TRUE(scans[2].to_world.is_identity());
    for (const char* name : {"nx", "ny", "nz", "confidence", "red", "green", "blue"})
        EXPECT_NE(find_property(scans[0].mesh.vertex_properties, name), nullptr) << name;
}

TEST(SyntheticScans, NoiseFreeSamplesLieOnTheTrueSurface) {
    OverlapParams p;
    p.surface.amplitude = 0.05;
    for (const Scan& s : overlapping_grids(p))
        for (const Vec3& v : s.mesh.positions) ASSERT_NEAR(v.z, surface_height(v.x, v.y, p.surface), 1e-15);
}

TEST(SyntheticScans, OverlapIsTheRequestedFraction) {
    for (double overlap : {0.2, 0.3, 0.6}) {
        OverlapParams p;
        p.overlap = overlap;
        const auto scans = overlapping_grids(p);
        double min_x1 = 1e9;
        for (const Vec3& v : scans[1].mesh.positions) min_x1 = std::min(min_x1, v.x);
        EXPECT_NEAR(min_x1, 1.0 - overlap, 1e-12);
        // The share of scan 0's faces that scan 1 lies under, measured by coverage of scan 0 by scan 1.
        std::size_t under = 0;
        for (const Triangle& t : scans[0].mesh.triangles) {
            const double x = (scans[0].mesh.positions[t[0]].x + scans[0].mesh.positions[t[1]].x +
                              scans[0].mesh.positions[t[2]].x) /
                             3;
            if (x > min_x1) ++under;
        }
        EXPECT_NEAR(double(under) / double(scans[0].mesh.triangles.size()), overlap, 0.011) << overlap;
    }
}

TEST(SyntheticScans, ResolutionRatioSetsTheSpacing) {
    OverlapParams p;
    p.resolution_ratio = 3.0;
    const auto scans = overlapping_grids(p);
    const double s0 = median_edge_length(scans[0].mesh), s1 = median_edge_length(scans[1].mesh);
    EXPECT_NEAR(s0, 0.02, 1e-3);
    EXPECT_NEAR(s1 / s0, 3.0, 0.1);
    const auto fc = fine_and_coarse(5.0);
    EXPECT_EQ(fc[0].name, "fine");
    EXPECT_EQ(fc[1].name, "coarse");
    EXPECT_NEAR(median_edge_length(fc[1].mesh) / median_edge_length(fc[0].mesh), 5.0, 0.3);
}

TEST(SyntheticScans, SeedsReproduceBitExactlyAndNoiseChangesTheSamples) {
    OverlapParams p;
    p.noise = 0.001;
    p.random_holes_per_scan = 2;
    const auto a = overlapping_grids(p), b = overlapping_grids(p);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k) {
        EXPECT_EQ(a[k].mesh.positions, b[k].mesh.positions);  // operator== on doubles: bit-exact here
        EXPECT_EQ(a[k].mesh.triangles, b[k].mesh.triangles);
    }
    OverlapParams q = p;
    q.seed = 2;
    EXPECT_NE(overlapping_grids(q)[0].mesh.positions, a[0].mesh.positions);

    OverlapParams clean = p;
    clean.noise = 0;
    const auto c = overlapping_grids(clean);
    ASSERT_EQ(c[0].mesh.positions.size(), a[0].mesh.positions.size());
    double sum2 = 0;
    for (std::size_t v = 0; v < c[0].mesh.positions.size(); ++v) {
        const Vec3 d = a[0].mesh.positions[v] - c[0].mesh.positions[v];
        EXPECT_EQ(d.x, 0);
        EXPECT_EQ(d.y, 0);
        sum2 += d.z * d.z;
    }
    EXPECT_NEAR(std::sqrt(sum2 / double(c[0].mesh.positions.size())), p.noise, 0.1 * p.noise);
}

TEST(SyntheticScans, HolesAreCutAndStayManifold) {
    OverlapParams p;
    p.holes = {{0, 0.3, 0.5, 0.1}, {1, 1.2, 0.3, 0.05}};
    p.random_holes_per_scan = 2;
    p.random_hole_radius = 0.06;
    const auto scans = overlapping_grids(p);
    // One outer loop plus one per hole (scan 0: one explicit and two random ones, scan 1 likewise);
    // random holes may overlap each other, which gives fewer loops, never a non-manifold spot.
    for (std::size_t k = 0; k < 2; ++k) {
        const MeshCheck c = check_mesh(scans[k].mesh);
        EXPECT_TRUE(c.is_clean()) << to_string(c);
        EXPECT_GE(c.boundary_loops, 2u);
        EXPECT_LE(c.boundary_loops, 4u);
    }
    for (const Vec3& v : scans[0].mesh.positions) ASSERT_GE(std::hypot(v.x - 0.3, v.y - 0.5), 0.1);
}

TEST(SyntheticScans, HolePatchIsFigureEight) {
    for (auto shape : {HolePatchParams::Shape::Square, HolePatchParams::Shape::Round}) {
        HolePatchParams p;
        p.shape = shape;
        const auto scans = hole_patch(p);
        ASSERT_EQ(scans.size(), 2u);
        expect_clean_scan(scans[0], 0, 2);  // outer border and the hole
        expect_clean_scan(scans[1], 1, 1);
        EXPECT_EQ(scans[1].mesh.triangles.size(), 2u);
        EXPECT_EQ(scans[1].mesh.positions.size(), 4u);
        for (const Vec3& v : scans[1].mesh.positions) EXPECT_DOUBLE_EQ(v.z, 0.1 * p.spacing);
        // The patch covers the hole: every vertex of the hole's border lies inside the patch's square.
        const auto loops = boundary_loops(scans[0].mesh);
        ASSERT_EQ(loops.size(), 2u);
        const auto& hole = loops[0].size() < loops[1].size() ? loops[0] : loops[1];
        const double half = 0.5 * p.hole_size * p.patch_scale;
        for (Index v : hole) {
            const Vec3 q = scans[0].mesh.positions[v];
            EXPECT_LT(std::abs(q.x - 0.5), half);
            EXPECT_LT(std::abs(q.y - 0.5), half);
        }
    }
}

TEST(SyntheticScans, ThreeWayOverlapHasATripleRegion) {
    const auto scans = three_way_overlap();
    ASSERT_EQ(scans.size(), 3u);
    for (std::size_t k = 0; k < 3; ++k) expect_clean_scan(scans[k], k, 1);
    // (0.8, 0.8) lies inside all three rectangles, (0.2, 0.2) only in scan 0, (1.2, 1.2) only in scan 2.
    auto covers = [](const Scan& s, double x, double y) {
        Box3 b;
        for (const Vec3& v : s.mesh.positions) b.add(v);
        return x > b.min.x && x < b.max.x && y > b.min.y && y < b.max.y;
    };
    for (const Scan& s : scans) EXPECT_TRUE(covers(s, 0.8, 0.8)) << s.name;
    EXPECT_TRUE(covers(scans[0], 0.2, 0.2) && !covers(scans[1], 0.2, 0.2) && !covers(scans[2], 0.2, 0.2));
    EXPECT_TRUE(!covers(scans[0], 1.2, 1.2) && !covers(scans[1], 1.2, 1.2) && covers(scans[2], 1.2, 1.2));
}

TEST(SyntheticScans, RandomCasesAreReproducibleAndClean) {
    for (std::uint64_t seed = 1; seed <= 12; ++seed) {
        const OverlapParams p = random_case_params(seed);
        SCOPED_TRACE(describe(p));
        const auto a = random_case(seed), b = random_case(seed);
        ASSERT_GE(a.size(), 2u);
        ASSERT_LE(a.size(), 3u);
        for (std::size_t k = 0; k < a.size(); ++k) {
            EXPECT_EQ(a[k].mesh.positions, b[k].mesh.positions);
            const MeshCheck c = check_mesh(a[k].mesh);
            EXPECT_TRUE(c.is_clean()) << to_string(c);
            EXPECT_EQ(c.inconsistent_orientation_edges, 0u);
        }
    }
    EXPECT_NE(describe(random_case_params(1)), describe(random_case_params(2)));
}

// ---- 1-2. Topology and boundary ----------------------------------------------------------------------

TEST(Checks, TopologyFlagsABowtieADuplicateAndADegenerateFace) {
    const auto scans = aligned_pair();
    EXPECT_TRUE(topology_ok(scans[0].mesh));
    EXPECT_TRUE(orientation_ok(scans[0].mesh));

    const TriangleMesh bowtie = single_triangle_mesh(
        {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}}, {{0, 1, 2}, {0, 3, 4}});
    const auto r = topology_ok(bowtie);
    EXPECT_FALSE(r);
    EXPECT_NE(std::string(r.message()).find("non_manifold_vertices=1"), std::string::npos) << r.message();

    TriangleMesh dup = scans[0].mesh;
    dup.triangles.push_back(dup.triangles[10]);
    dup.face_scan.push_back(0);
    EXPECT_FALSE(topology_ok(dup));

    TriangleMesh degenerate = single_triangle_mesh({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}, {{0, 1, 2}});
    EXPECT_FALSE(topology_ok(degenerate));

    TriangleMesh flipped = scans[0].mesh;
    std::swap(flipped.triangles[100][0], flipped.triangles[100][1]);
    EXPECT_TRUE(topology_ok(flipped));
    EXPECT_FALSE(orientation_ok(flipped));
}

TEST(Checks, BoundaryLoopsAreCounted) {
    TriangleMesh m = aligned_pair()[0].mesh;
    EXPECT_TRUE(boundary_loops_are(m, 1));
    cut_hole(m, 0.5, 0.5, 0.1);
    EXPECT_TRUE(boundary_loops_are(m, 2));
    EXPECT_FALSE(boundary_loops_are(m, 1));
    EXPECT_TRUE(no_new_boundary(m, 2));
    EXPECT_FALSE(no_new_boundary(m, 1));
    const BoundaryFigures b = boundary_figures(m);
    ASSERT_EQ(b.loop_lengths.size(), 2u);
    EXPECT_EQ(b.loop_lengths[0], 200u);  // the outer border of a 50 x 50 grid
}

// ---- 3. Seam gaps ------------------------------------------------------------------------------------

TEST(Checks, SeamGapsFindAHoleOverAnotherScan) {
    const auto in = aligned_pair();
    const double eps = 0.06;
    const TriangleMesh good = stitched_union(in, 0.75);
    EXPECT_TRUE(no_seam_gaps(good, in, eps));

    // A hole in the overlap, over the interior of both scans: every edge of its border is a gap.
    TriangleMesh holed = good;
    cut_hole(holed, 0.75, 0.5, 0.06);
    const BoundaryFigures b = boundary_figures(holed);
    ASSERT_EQ(b.loops, 2u);
    const SeamGaps g = seam_gaps(holed, in, eps);
    EXPECT_EQ(g.count, b.loop_lengths[1]) << g.to_string();
    EXPECT_FALSE(no_seam_gaps(holed, in, eps));

    // The same hole in a part covered by one scan only is a hole of the input, not a gap.
    TriangleMesh own = in[0].mesh;
    cut_hole(own, 0.25, 0.5, 0.06);
    std::vector<Scan> own_in{in[0]};
    own_in[0].mesh = own;
    EXPECT_TRUE(no_seam_gaps(own, own_in, eps));

    // A border on a crease: sheet A ends at x = 0.5 on the middle of a perpendicular wall W. The wall is
    // under the edges, but it does not continue A: no gap.
    OverlapParams flat;
    flat.surface.amplitude = 0;
    flat.attributes = false;
    std::vector<Scan> crease = overlapping_grids(flat);
    for (Vec3& q : crease[1].mesh.positions)
        q = {0.5, q.y, q.x - 1.2};  // x in [0.7, 1.7] -> z in [-0.5, 0.5]
    TriangleMesh a = crease[0].mesh;
    std::vector<bool> keep(a.triangles.size());
    for (std::size_t f = 0; f < keep.size(); ++f)
        keep[f] = a.positions[a.triangles[f][0]].x < 0.5 - 1e-9 ||
                  a.positions[a.triangles[f][1]].x < 0.5 - 1e-9 ||
                  a.positions[a.triangles[f][2]].x < 0.5 - 1e-9;
    filter_faces(a, keep);
    remove_unreferenced_vertices(a);
    crease[0].mesh = a;
    const SeamGaps along = seam_gaps(a, crease, eps);
    EXPECT_EQ(along.count, 0u) << along.to_string();
    // ...while the same border over a sheet that continues A is one.
    std::vector<Scan> continued = crease;
    OverlapParams wide = flat;
    wide.overlap = 0.7;
    continued[1] = overlapping_grids(wide)[1];  // flat, on [0.3, 1.3] x [0, 1]
    const SeamGaps across = seam_gaps(a, continued, eps);
    EXPECT_GT(across.count, 40u) << across.to_string();

    // Scans merely put side by side: scan 0's border at x = 1 runs over scan 1's interior.
    const SeamGaps side = seam_gaps(concatenate(in), in, eps);
    EXPECT_GT(side.count, 40u) << side.to_string();
}

// ---- 4. Double layers --------------------------------------------------------------------------------

TEST(Checks, DoubleLayersFindStackedSheets) {
    const auto in = aligned_pair();
    const double eps = 0.06;
    EXPECT_TRUE(no_double_layers(stitched_union(in, 0.75), eps));
    EXPECT_TRUE(no_double_layers(in[0].mesh, eps));

    // The unzipped overlap: half of each scan lies on the other.
    const DoubleLayers both = double_layers(concatenate(in), eps);
    EXPECT_NEAR(both.face_fraction, 0.5, 0.08) << both.to_string();
    EXPECT_NEAR(both.area_fraction, 0.5, 0.08) << both.to_string();

    // A copy lifted by a tenth of the spacing: everything is doubled.
    TriangleMesh stacked = in[0].mesh, lifted = in[0].mesh;
    for (Vec3& p : lifted.positions) p.z += 0.002;
    append_mesh(stacked, lifted);
    const DoubleLayers all = double_layers(stacked, eps);
    EXPECT_GT(all.face_fraction, 0.98) << all.to_string();
    EXPECT_FALSE(no_double_layers(stacked, eps));

    // Facing the other way (the two sides of a thin plate) is no double layer.
    TriangleMesh plate = in[0].mesh, back = in[0].mesh;
    for (Vec3& p : back.positions) p.z -= 0.002;
    for (Triangle& t : back.triangles) std::swap(t[1], t[2]);
    append_mesh(plate, back);
    EXPECT_TRUE(no_double_layers(plate, eps));
}

TEST(Checks, DoubleLayersJoinedAtAFoldStillCount) {
    // Sheet A on [0,1]^2, sheet B on [0.5,1.5]x[0,1] lifted by 0.005, joined along y = 0 by a wall of
    // faces: one connected surface, but B lies on A over the overlap. Far enough from the wall (more than
    // about 1.5 eps of walk) it must count as a double layer; right next to the wall it may not.
    OverlapParams p;
    p.spacing = 0.05;
    p.overlap = 0.5;
    p.surface.amplitude = 0;
    p.attributes = false;
    const auto in = overlapping_grids(p);
    TriangleMesh m = in[0].mesh;
    TriangleMesh b = in[1].mesh;
    for (Vec3& q : b.positions) q.z += 0.005;
    const Index na = Index(m.positions.size());
    append_mesh(m, b);
    // Row 0 of A holds vertices 0..20 (x = 0.05 c); row 0 of B holds na + 0..20 (x = 0.5 + 0.05 c).
    for (Index c = 0; c < 10; ++c) {
        const Index a0 = c + 10, a1 = c + 11, b0 = na + c, b1 = na + c + 1;
        m.triangles.push_back({a1, a0, b0});
        m.triangles.push_back({a1, b0, b1});
        m.face_scan.push_back(0);
        m.face_scan.push_back(0);
    }
    std::size_t components = 0;
    face_components(m, &components);
    ASSERT_EQ(components, 1u);
    const double eps = 0.15;
    const DoubleLayers d = double_layers(m, eps);
    std::vector<bool> affected(m.triangles.size(), false);
    for (Index f : d.affected) affected[f] = true;
    std::size_t far = 0, far_hit = 0, near = 0, near_hit = 0;
    for (std::size_t f = 0; f < m.triangles.size(); ++f) {
        const Triangle& t = m.triangles[f];
        const Vec3 c = (m.positions[t[0]] + m.positions[t[1]] + m.positions[t[2]]) / 3.0;
        if (c.x < 0.55 || c.x > 0.95) continue;  // inside the overlap
        if (c.y > 0.4) {  // a walk over the wall to the other layer is longer than 3 eps = 0.45
            ++far;
            far_hit += affected[f];
        } else if (c.y < 0.04) {  // the first row of faces next to the wall
            ++near;
            near_hit += affected[f];
        }
    }
    EXPECT_EQ(far, 2u * 2 * 8 * 12);  // both sheets, 8 columns of cells, 12 rows above y = 0.4
    EXPECT_EQ(far_hit, far) << d.to_string();
    EXPECT_GT(near, 0u);
    EXPECT_EQ(near_hit, 0u) << d.to_string();
}

TEST(Checks, DoubleLayersSeeOneSheetThroughAFanOfSlivers) {
    // One flat sheet: two dense grids (0.02 cells) on y in [-0.2, 0] and [0.4, 0.6], joined by one row
    // of slivers 0.02 wide and 0.4 long (as clipping leaves where a big face is retriangulated through
    // a dense border). Slivers a few columns over lie within ε/2 of a sample, and the faces between
    // pass right by it, but a walk from centroid to centroid zigzags 0.13 per sliver: the check must
    // still see one sheet, not two layers.
    const std::vector<double> ys = {-0.2, -0.18, -0.16, -0.14, -0.12, -0.1, -0.08, -0.06, -0.04, -0.02, 0.0,
                                    0.4,  0.42,  0.44,  0.46,  0.48,  0.5,  0.52,  0.54,  0.56,  0.58,  0.6};
    constexpr Index columns = 51;  // x = 0.02 c on [0, 1]
    TriangleMesh m;
    for (double y : ys)
        for (Index c = 0; c < columns; ++c) m.positions.push_back({0.02 * c, y, 0.0});
    const auto id = [&](std::size_t r, Index c) { return Index(r * columns + c); };
    for (std::size_t r = 0; r + 1 < ys.size(); ++r)
        for (Index c = 0; c + 1 < columns; ++c) {
            m.triangles.push_back({id(r, c), id(r, c + 1), id(r + 1, c)});
            m.triangles.push_back({id(r, c + 1), id(r + 1, c + 1), id(r + 1, c)});
        }
    const double eps = 0.06;
    EXPECT_TRUE(no_double_layers(m, eps));

    // The same sheet with a copy of the lower grid lifted by 0.002 on top: that is two layers.
    TriangleMesh lifted;
    for (std::size_t v = 0; v < 11 * columns; ++v)
        lifted.positions.push_back(m.positions[v] + Vec3{0, 0, 0.002});
    for (std::size_t f = 0; f < 2 * 10 * (columns - 1); ++f) lifted.triangles.push_back(m.triangles[f]);
    TriangleMesh stacked = m;
    append_mesh(stacked, lifted);
    const DoubleLayers d = double_layers(stacked, eps);
    EXPECT_GE(d.affected_faces, 2 * lifted.triangles.size()) << d.to_string();
}

// ---- 5. Distance to the inputs -----------------------------------------------------------------------

TEST(Checks, DistanceFindsAVertexMovedOffTheInputs) {
    const auto in = aligned_pair();
    const double eps = 0.06;
    TriangleMesh out = stitched_union(in, 0.75);
    EXPECT_TRUE(close_to_inputs(out, in, eps));
    const InputDistance clean = max_distance_to_inputs(out, in, eps);
    EXPECT_EQ(clean.max, 0);
    EXPECT_EQ(clean.exact_input_vertices, out.positions.size());

    // Move the vertex nearest (0.25, 0.5) up by 2 eps: only scan 0 is there, and its surface is flat to
    // within the wave's curvature over a few spacings.
    Index moved = 0;
    for (Index v = 0; v < out.positions.size(); ++v)
        if (std::hypot(out.positions[v].x - 0.25, out.positions[v].y - 0.5) <
            std::hypot(out.positions[moved].x - 0.25, out.positions[moved].y - 0.5))
            moved = v;
    out.positions[moved].z += 2 * eps;
    const InputDistance d = max_distance_to_inputs(out, in, eps);
    EXPECT_EQ(d.above_eps, 1u) << d.to_string();
    EXPECT_EQ(d.worst_vertex, moved);
    EXPECT_NEAR(d.max, 2 * eps, 0.1 * eps);
    EXPECT_FALSE(close_to_inputs(out, in, eps));

    // A new vertex slightly off the surface (not an input sample) is measured, not skipped.
    out.positions[moved].z -= 2 * eps - 0.001;
    const InputDistance small = max_distance_to_inputs(out, in, eps);
    EXPECT_EQ(small.above_eps, 0u);
    EXPECT_NEAR(small.max, 0.001, 2e-4) << small.to_string();
}

// ---- 6. Coverage -------------------------------------------------------------------------------------

TEST(Checks, CoverageFindsAMissingPart) {
    const auto in = aligned_pair();
    const double eps = 0.06;
    const TriangleMesh out = stitched_union(in, 0.75);
    const Coverage full = coverage(in, out, eps);
    EXPECT_EQ(full.fraction, 1.0) << full.to_string();
    EXPECT_GT(full.interior_samples, 3000u);
    EXPECT_TRUE(covers_inputs(in, out, eps));

    // Scan 0 alone leaves most of scan 1 uncovered.
    const Coverage half = coverage(in, in[0].mesh, eps);
    EXPECT_LT(half.fraction, 0.8) << half.to_string();
    EXPECT_FALSE(covers_inputs(in, in[0].mesh, eps));

    // A small hole of radius 2 eps in the output: a little below 100 %, found.
    TriangleMesh holed = out;
    cut_hole(holed, 0.3, 0.5, 2 * eps);
    const Coverage some = coverage(in, holed, eps);
    EXPECT_LT(some.fraction, 1.0) << some.to_string();
    EXPECT_GT(some.fraction, 0.97) << some.to_string();
}

// ---- 7. Self-intersections ---------------------------------------------------------------------------

TEST(Checks, SelfIntersectionsFindCrossingTriangles) {
    const TriangleMesh crossing = single_triangle_mesh(
        {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.2, 0.2, -0.5}, {0.3, 0.2, 0.5}, {0.2, 0.3, 0.5}},
        {{0, 1, 2}, {3, 4, 5}});
    const SelfIntersections s = self_intersections(crossing);
    EXPECT_EQ(s.pairs, 1u) << s.to_string();
    EXPECT_FALSE(no_self_intersections(crossing));

    const auto in = aligned_pair();
    EXPECT_TRUE(no_self_intersections(in[0].mesh));
    EXPECT_TRUE(no_self_intersections(stitched_union(in, 0.75)));

    // Stacked but apart: no intersection.
    TriangleMesh stacked = in[0].mesh, lifted = in[0].mesh;
    for (Vec3& p : lifted.positions) p.z += 0.002;
    append_mesh(stacked, lifted);
    EXPECT_TRUE(no_self_intersections(stacked));

    // A bowtie shares a vertex only: no intersection (though it is not manifold).
    const TriangleMesh bowtie = single_triangle_mesh(
        {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}}, {{0, 1, 2}, {0, 3, 4}});
    EXPECT_TRUE(no_self_intersections(bowtie));

    // Two faces on one edge, folded flat onto each other (the second is flipped, so it cannot join a
    // manifold halfedge mesh): they overlap.
    const TriangleMesh folded =
        single_triangle_mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.5, 0.6, 0}}, {{0, 1, 2}, {0, 1, 3}});
    EXPECT_EQ(self_intersections(folded).pairs, 1u);
    // The same edge with the second face on the other side: a flat sheet, no overlap.
    const TriangleMesh flat =
        single_triangle_mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.5, -0.6, 0}}, {{0, 1, 2}, {1, 0, 3}});
    EXPECT_EQ(self_intersections(flat).pairs, 0u);

    // A grid pierced by a perpendicular one: many pairs.
    TriangleMesh pierced = in[0].mesh, wall = in[0].mesh;
    for (Vec3& p : wall.positions) p = {0.5, p.y, p.x - 0.5};
    append_mesh(pierced, wall);
    EXPECT_GT(self_intersections(pierced).pairs, 50u);
    EXPECT_EQ(self_intersections(pierced).vertex_contacts, 0u);
}

TEST(Checks, SelfIntersectionsTellSplitVertexContactsFromCrossings) {
    // A bowtie whose centre was split into two vertices at one position: CGAL sees two faces touching
    // at a point (an intersection); the checker counts it, as a contact, not as a crossing.
    const TriangleMesh split_bowtie = single_triangle_mesh(
        {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 0}, {-1, 0, 0}, {0, -1, 0}}, {{0, 1, 2}, {3, 4, 5}});
    const SelfIntersections touch = self_intersections(split_bowtie);
    EXPECT_EQ(touch.pairs, 1u) << touch.to_string();
    EXPECT_EQ(touch.vertex_contacts, 1u) << touch.to_string();
    EXPECT_EQ(touch.crossings(), 0u);
    // The same split corner, but the second face swung through the first: a crossing.
    const TriangleMesh split_crossing =
        single_triangle_mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 0}, {0.5, 0.4, -0.5}, {0.4, 0.5, 0.5}},
                             {{0, 1, 2}, {3, 4, 5}});
    const SelfIntersections cross = self_intersections(split_crossing);
    EXPECT_EQ(cross.pairs, 1u) << cross.to_string();
    EXPECT_EQ(cross.vertex_contacts, 0u) << cross.to_string();
    EXPECT_EQ(cross.crossings(), 1u);
}

// ---- 8. Seam faces, angles, samples ------------------------------------------------------------------

TEST(Checks, SeamFacesAreTheNewTrianglesAndSamplesAreMatchedExactly) {
    const auto in = aligned_pair();
    TriangleMesh out = in[0].mesh;
    EXPECT_TRUE(seam_faces(out, in).empty());
    SamplePreservation same = original_samples_preserved(out, in);
    EXPECT_EQ(same.output_matching, out.positions.size()) << same.to_string();
    EXPECT_EQ(same.output_new, 0u);
    EXPECT_EQ(same.per_scan_found[0], in[0].mesh.positions.size());

    // Split face 7 at its centroid: three seam faces and one new vertex.
    const Triangle t = out.triangles[7];
    const Index c = Index(out.positions.size());
    out.positions.push_back((out.positions[t[0]] + out.positions[t[1]] + out.positions[t[2]]) / 3.0);
    out.vertex_scan.push_back(0);
    for (PropertyArray& p : out.vertex_properties) p.values.push_back(p.values[t[0]]);
    out.triangles[7] = {t[0], t[1], c};
    out.triangles.push_back({t[1], t[2], c});
    out.triangles.push_back({t[2], t[0], c});
    out.face_scan.push_back(0);
    out.face_scan.push_back(0);
    const auto seam = seam_faces(out, in);
    EXPECT_EQ(seam,
              (std::vector<Index>{7, Index(out.triangles.size() - 2), Index(out.triangles.size() - 1)}));
    const SeamAngles angles = seam_min_angles(out, seam);
    EXPECT_EQ(angles.faces, 3u);
    EXPECT_GT(angles.min_angle_deg, 10.0);
    EXPECT_EQ(angles.fraction_above, 1.0);
    const SamplePreservation split = original_samples_preserved(out, in);
    EXPECT_EQ(split.output_new, 1u) << split.to_string();

    // A vertex whose provenance names the wrong scan.
    out.vertex_scan[3] = 1;
    EXPECT_EQ(original_samples_preserved(out, in).provenance_mismatch, 1u);

    // A sliver is below 10 degrees.
    const TriangleMesh sliver = single_triangle_mesh({{0, 0, 0}, {1, 0, 0}, {0.5, 0.02, 0}}, {{0, 1, 2}});
    const SeamAngles bad = seam_min_angles(sliver, {0});
    EXPECT_LT(bad.min_angle_deg, 10.0);
    EXPECT_EQ(bad.fraction_above, 0.0);
    EXPECT_EQ(bad.histogram[0], 1u);
}

// ---- 9. Attributes -----------------------------------------------------------------------------------

TEST(Checks, AttributesMustSurviveByNameTypeAndValue) {
    const auto in = aligned_pair();
    const TriangleMesh good = stitched_union(in, 0.75);
    EXPECT_TRUE(attributes_survive(good, in));
    const AttributeSurvival a = attribute_survival(good, in);
    EXPECT_EQ(a.values_compared, 7 * good.positions.size()) << a.to_string();

    TriangleMesh missing = good;
    missing.vertex_properties.erase(missing.vertex_properties.begin());
    EXPECT_FALSE(attributes_survive(missing, in));
    EXPECT_EQ(attribute_survival(missing, in).missing.size(), 1u);

    TriangleMesh retyped = good;
    find_property(retyped.vertex_properties, "red")->type = ScalarType::Float32;
    EXPECT_EQ(attribute_survival(retyped, in).type_mismatch, std::vector<std::string>{"red: uchar -> float"});

    TriangleMesh changed = good;
    find_property(changed.vertex_properties, "confidence")->values[5] += 0.25;
    const AttributeSurvival c = attribute_survival(changed, in);
    EXPECT_EQ(c.values_different, 1u) << c.to_string();
    EXPECT_EQ(c.different, std::vector<std::string>{"confidence"});
}

// ---- 10. Symmetric distance --------------------------------------------------------------------------

TEST(Checks, SymmetricDistanceMeasuresAnOffset) {
    const auto in = aligned_pair();
    TriangleMesh a = in[0].mesh;
    a.vertex_properties.clear();
    const SymmetricDistance zero = symmetric_distance(a, a, {20000, 3});
    EXPECT_LT(zero.hausdorff(), 1e-12) << zero.to_string();

    TriangleMesh flat = a;
    for (Vec3& p : flat.positions) p.z = 0;
    TriangleMesh up = flat;
    for (Vec3& p : up.positions) p.z = 0.003;
    const SymmetricDistance d = symmetric_distance(flat, up, {20000, 3});
    EXPECT_NEAR(d.a_to_b.mean, 0.003, 1e-12) << d.to_string();
    EXPECT_NEAR(d.b_to_a.p95, 0.003, 1e-12);
    EXPECT_NEAR(d.hausdorff(), 0.003, 1e-12);
    EXPECT_GT(d.a_to_b.samples, 19000u);

    // A bump on one side shows in its max, and in the other direction hardly at all.
    TriangleMesh bumped = flat;
    bumped.positions[1300].z = 0.05;
    const SymmetricDistance bump = symmetric_distance(bumped, flat, {50000, 3});
    EXPECT_GT(bump.a_to_b.max, 0.02) << bump.to_string();
    EXPECT_LT(bump.a_to_b.p95, 1e-9);
}

// ---- 11. Everything at once --------------------------------------------------------------------------

TEST(Checks, RunAllChecksPassesAPerfectZipperAndFailsAConcatenation) {
    const auto in = aligned_pair();
    const double eps = 3 * median_spacing(in);
    const ZipperChecks good = run_all_checks(stitched_union(in, 0.75), in, eps);
    EXPECT_TRUE(zipper_output_ok(good));
    EXPECT_EQ(good.boundary.loops, 1u);
    EXPECT_NE(good.to_string().find("seconds (cpu/wall):"), std::string::npos);

    const ZipperChecks bad = run_all_checks(concatenate(in), in, eps);
    const auto r = zipper_output_ok(bad);
    EXPECT_FALSE(r);
    const std::string message = r.message();
    EXPECT_NE(message.find("seam gaps"), std::string::npos) << message;
    EXPECT_NE(message.find("double layers"), std::string::npos) << message;
}

TEST(Checks, RunAllChecksOnABigCaseLikeTheTenBunnyScans) {
    // About 720k input faces in two scans, like the ten bunny scans together, and an output of ~540k
    // (under the sanitizers, which are 10-20 times slower, a sixth of that).
    OverlapParams p;
    p.overlap = 0.5;
    p.spacing = kSanitized ? 1.0 / 160 : 1.0 / 424;  // an even number of cells: the grids of both scans align
    const auto in = overlapping_grids(p);
    const TriangleMesh out = stitched_union(in, 0.75);
    const double eps = 3 * median_spacing(in);
    const ZipperChecks c = run_all_checks(out, in, eps);
    double cpu = 0;
    for (const ZipperChecks::Time& t : c.times) cpu += t.cpu;
    std::printf("%zu input faces, %zu output faces\n%s\n",
                in[0].mesh.triangles.size() + in[1].mesh.triangles.size(), out.triangles.size(),
                c.to_string().c_str());
    EXPECT_TRUE(zipper_output_ok(c));

    // The failing case must not be slow either: the two scans concatenated, half of it doubled.
    const std::clock_t before = std::clock();
    const DoubleLayers d = double_layers(concatenate(in), eps);
    const double cpu_layers = double(std::clock() - before) / CLOCKS_PER_SEC;
    std::printf("concatenation: %s\n  %.2f s cpu\n", d.to_string().c_str(), cpu_layers);
    EXPECT_NEAR(d.face_fraction, 0.5, 0.01);
    // The processor times are printed, not asserted: timed assertions fail on a shared machine, and
    // speed is shown by bench/ (the checks' own cost is in the figures test_stanford_zipper prints).
    std::printf("checks: %.2f s cpu\n", cpu);
}

// On demand (--gtest_also_run_disabled_tests): the checks on Turk & Levoy's own zipper of the bunny,
// against the ten aligned scans, with figures and times. Not a pass/fail test of anyone's code.
TEST(Checks, DISABLED_TurkLevoyBunnyFigures) {
    const auto in = load_project(bunny_conf());
    const TriangleMesh reference = read_mesh(bunny_reference());
    const double eps = 3 * median_spacing(in);
    auto start = std::chrono::steady_clock::now();
    const ZipperChecks c = run_all_checks(reference, in, eps);
    std::printf("bun_zipper.ply: %.2f s\n%s\n",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
                c.to_string().c_str());
    const TriangleMesh all = concatenate(in);
    start = std::chrono::steady_clock::now();
    const ZipperChecks d = run_all_checks(all, in, eps);
    std::printf("all scans concatenated: %.2f s\n%s\n",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
                d.to_string().c_str());
    start = std::chrono::steady_clock::now();
    const SymmetricDistance s = symmetric_distance(all, reference);
    std::printf("concatenation vs bun_zipper: %.2f s\n%s\n",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
                s.to_string().c_str());
}

}  // namespace
}  // namespace meshzipper::test
