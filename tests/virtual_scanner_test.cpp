// The virtual scanner: its scans must look like real Stanford scans (grid layout, orientation, a
// pose that is not applied) and lie on the surface they scan.
#include <meshzipper/errors.h>
#include <meshzipper/validation.h>
#include <meshzipper/virtual_scanner.h>

#include <gtest/gtest.h>

#include <cmath>

namespace meshzipper {
namespace {

constexpr double kPi = 3.14159265358979323846;

VirtualScanParams sphere_view(Vec3 viewpoint, double noise = 0) {
    VirtualScanParams p;
    p.viewpoint = viewpoint;
    p.look_at = {0, 0, 0};
    p.up = std::fabs(viewpoint.y) > 0.9 * norm(viewpoint) ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    p.width = p.height = 2.4;
    p.cols = p.rows = 64;
    p.noise = noise;
    p.max_view_angle_deg = 70;
    return p;
}

Vec3 face_normal(const TriangleMesh& m, const Triangle& t) {
    return cross(m.positions[t[1]] - m.positions[t[0]], m.positions[t[2]] - m.positions[t[0]]);
}
Vec3 centroid(const TriangleMesh& m, const Triangle& t) {
    return (m.positions[t[0]] + m.positions[t[1]] + m.positions[t[2]]) / 3.0;
}

/// Fraction of the faces whose normal points away from `center`.
double outward_fraction(const TriangleMesh& m, Vec3 center) {
    std::size_t out = 0;
    for (const Triangle& t : m.triangles)
        if (dot(face_normal(m, t), centroid(m, t) - center) > 0) ++out;
    return m.triangles.empty() ? 0 : double(out) / double(m.triangles.size());
}

TEST(VirtualSurface, SphereIntersection) {
    const VirtualSurface s = make_sphere({0, 0, 0}, 1);
    EXPECT_NEAR(*s.intersect({0, 0, 3}, {0, 0, -1}), 2.0, 1e-12);
    EXPECT_NEAR(*s.intersect({0, 0, 0}, {1, 0, 0}), 1.0, 1e-12);  // from inside: the wall
    EXPECT_FALSE(s.intersect({0, 2, 3}, {0, 0, -1}));
    EXPECT_FALSE(s.intersect({0, 0, 3}, {0, 0, 1}));  // behind the origin
    EXPECT_THROW(make_sphere({}, 0), InvalidInput);
}

TEST(VirtualSurface, BlobIsStarShapedWithinItsBounds) {
    const double radius = 1, bumps = 0.2;
    const VirtualSurface s = make_blob({1, 2, 3}, radius, bumps);
    int hits = 0;
    for (int i = 0; i < 50; ++i) {
        // Rays through the centre from all around: every one hits, between the inner and outer radius.
        const double a = 0.4 * i, b = 0.13 * i;
        const Vec3 d{std::cos(a) * std::cos(b), std::sin(a) * std::cos(b), std::sin(b)};
        const auto t = s.intersect(Vec3{1, 2, 3} + 3.0 * d, -d);
        ASSERT_TRUE(t);
        EXPECT_GE(3 - *t, radius * (1 - bumps) - 1e-9);
        EXPECT_LE(3 - *t, radius * (1 + bumps) + 1e-9);
        ++hits;
    }
    EXPECT_EQ(hits, 50);
    EXPECT_THROW(make_blob({}, 1, 1.0), InvalidInput);
}

TEST(VirtualScan, SphereFromAboveIsAnOrientedManifoldPatch) {
    const double noise = 1e-3;
    Scan scan = virtual_scan(make_sphere({0, 0, 0}, 1), sphere_view({0, 0, 3}, noise), "sphere_top");
    EXPECT_EQ(scan.name, "sphere_top");
    ASSERT_TRUE(scan.grid);
    EXPECT_EQ(scan.grid->cols, 64u);
    EXPECT_EQ(scan.grid->rows, 64u);
    EXPECT_GT(scan.mesh.positions.size(), 1800u);
    EXPECT_GT(scan.mesh.triangles.size(), 3000u);

    const MeshCheck c = check_mesh(scan.mesh);
    EXPECT_TRUE(c.is_clean());
    EXPECT_EQ(c.boundary_loops, 1u);
    EXPECT_EQ(c.connected_components, 1u);
    EXPECT_EQ(c.inconsistent_orientation_edges, 0u);
    EXPECT_EQ(c.unreferenced_vertices, 0u);

    // In the scanner frame: in front of the scanner (z < 0), looking along -z from the origin.
    for (const Vec3& p : scan.mesh.positions) EXPECT_LT(p.z, 0);
    EXPECT_EQ(*scan.viewpoint, (Vec3{0, 0, 0}));
    EXPECT_EQ(*scan.view_direction, (Vec3{0, 0, -1}));
    EXPECT_FALSE(scan.transform_applied);

    apply_transform(scan);
    double worst = 0;
    for (const Vec3& p : scan.mesh.positions) worst = std::max(worst, std::fabs(norm(p) - 1));
    EXPECT_LT(worst, 6 * noise);
    EXPECT_GT(outward_fraction(scan.mesh, {0, 0, 0}), 0.99);
    EXPECT_NEAR(scan.viewpoint->z, 3, 1e-12);
}

TEST(VirtualScan, GridFollowsTheStanfordLayout) {
    // Rows along +y, columns along +x of the scanner frame, vertices in raster order.
    const Scan scan = virtual_scan(make_sphere({0, 0, 0}, 1), sphere_view({0, 0, 3}), "s");
    const RangeGrid& g = *scan.grid;
    std::int32_t expected = 0;
    for (std::uint32_t r = 0; r < g.rows; ++r)
        for (std::uint32_t c = 0; c < g.cols; ++c) {
            const std::int32_t v = g.at(r, c);
            if (v < 0) continue;
            EXPECT_EQ(v, expected++);
            const Vec3 p = scan.mesh.positions[std::size_t(v)];
            if (c + 1 < g.cols && g.at(r, c + 1) >= 0) {
                EXPECT_GT(scan.mesh.positions[std::size_t(g.at(r, c + 1))].x, p.x);
            }
            if (r + 1 < g.rows && g.at(r + 1, c) >= 0) {
                EXPECT_GT(scan.mesh.positions[std::size_t(g.at(r + 1, c))].y, p.y);
            }
        }
    EXPECT_EQ(std::size_t(expected), scan.mesh.positions.size());
    // Seen from the scanner (+z), the faces are counter-clockwise: normals towards +z.
    for (const Triangle& t : scan.mesh.triangles) EXPECT_GT(face_normal(scan.mesh, t).z, 0);
}

TEST(VirtualScan, PoseBringsASideViewOntoTheSphere) {
    Scan scan = virtual_scan(make_sphere({0, 0, 0}, 1), sphere_view({3, 0.5, -1}), "side");
    EXPECT_TRUE(scan.to_world.is_rigid());
    apply_transform(scan);
    for (const Vec3& p : scan.mesh.positions) ASSERT_NEAR(norm(p), 1, 1e-9);
    EXPECT_GT(outward_fraction(scan.mesh, {0, 0, 0}), 0.99);
    const Vec3 towards = normalized(Vec3{0, 0, 0} - Vec3{3, 0.5, -1});
    EXPECT_NEAR(dot(*scan.view_direction, towards), 1, 1e-12);
}

TEST(VirtualScan, HoleAddsABoundaryLoop) {
    VirtualScanParams p = sphere_view({0, 0, 3});
    const Scan plain = virtual_scan(make_sphere({0, 0, 0}, 1), p, "plain");
    p.holes.push_back({0.5, 0.5, 0.1});
    const Scan holed = virtual_scan(make_sphere({0, 0, 0}, 1), p, "holed");
    EXPECT_EQ(check_mesh(plain.mesh).boundary_loops, 1u);
    const MeshCheck c = check_mesh(holed.mesh);
    EXPECT_EQ(c.boundary_loops, 2u);
    EXPECT_TRUE(c.is_clean());
    EXPECT_LT(holed.mesh.positions.size(), plain.mesh.positions.size());
}

TEST(VirtualScan, SeedMakesItReproducibleAndNoiseChangesIt) {
    const VirtualSurface s = make_blob({0, 0, 0}, 1, 0.15);
    VirtualScanParams p = sphere_view({0, 0, 3}, 1e-3);
    p.cols = p.rows = 32;
    const Scan a = virtual_scan(s, p, "a"), b = virtual_scan(s, p, "b");
    EXPECT_EQ(a.mesh.positions, b.mesh.positions);
    EXPECT_EQ(a.mesh.triangles, b.mesh.triangles);
    EXPECT_EQ(a.grid->cells, b.grid->cells);

    p.seed = 2;
    const Scan other_seed = virtual_scan(s, p, "c");
    EXPECT_NE(a.mesh.positions, other_seed.mesh.positions);
    p.noise = 0;
    const Scan clean = virtual_scan(s, p, "d");
    ASSERT_EQ(clean.mesh.positions.size(), a.mesh.positions.size());
    EXPECT_NE(clean.mesh.positions, a.mesh.positions);
    // Noise is along the ray: x and y stay on the grid.
    for (std::size_t i = 0; i < clean.mesh.positions.size(); ++i) {
        EXPECT_EQ(clean.mesh.positions[i].x, a.mesh.positions[i].x);
        EXPECT_EQ(clean.mesh.positions[i].y, a.mesh.positions[i].y);
    }
}

TEST(VirtualScan, GrazingSamplesAreDropped) {
    VirtualScanParams p = sphere_view({0, 0, 3});
    p.max_view_angle_deg = 30;
    Scan scan = virtual_scan(make_sphere({0, 0, 0}, 1), p, "narrow");
    ASSERT_FALSE(scan.mesh.positions.empty());
    apply_transform(scan);
    // On the unit sphere the normal is the position: its angle to the ray (-z) is at most 30 degrees.
    for (const Vec3& q : scan.mesh.positions) EXPECT_GE(q.z, std::cos(30 * kPi / 180) - 1e-3);
    // ... and nearly the whole cap within that angle is there: its radius is sin 30 = 0.5.
    const double cell = (2.4 / 64) * (2.4 / 64);
    EXPECT_NEAR(double(scan.mesh.positions.size()) * cell, kPi * 0.25, 0.05);
}

TEST(VirtualScan, BlobFromSixSidesIsOrientedOutward) {
    const VirtualSurface s = make_blob({0, 0, 0}, 1, 0.15);
    const Vec3 views[] = {{0, 0, 3}, {0, 0, -3}, {3, 0, 0}, {-3, 0, 0}, {0, 3, 0}, {0, -3, 0}};
    for (const Vec3& v : views) {
        VirtualScanParams p = sphere_view(v, 2e-4);
        p.width = p.height = 2.8;
        Scan scan = virtual_scan(s, p, "blob");
        const MeshCheck c = check_mesh(scan.mesh);
        EXPECT_TRUE(c.is_manifold());
        EXPECT_EQ(c.inconsistent_orientation_edges, 0u);
        EXPECT_GE(c.boundary_loops, 1u);
        apply_transform(scan);
        for (const Vec3& q : scan.mesh.positions) {
            EXPECT_GE(norm(q), 0.85 - 1e-3);
            EXPECT_LE(norm(q), 1.15 + 1e-3);
        }
        EXPECT_GT(outward_fraction(scan.mesh, {0, 0, 0}), 0.97);
    }
}

TEST(VirtualScan, HeightFieldFromAbove) {
    const auto h = [](double x, double y) { return 0.1 * std::sin(3 * x) * std::cos(2 * y); };
    const VirtualSurface s = make_height_field(h, -1, 1, -1, 1);
    VirtualScanParams p;
    p.viewpoint = {0, 0, 2};
    p.width = p.height = 1.8;
    p.cols = p.rows = 40;
    Scan scan = virtual_scan(s, p, "terrain");
    EXPECT_EQ(scan.mesh.positions.size(), 1600u);  // nothing grazing, nothing outside
    const MeshCheck c = check_mesh(scan.mesh);
    EXPECT_TRUE(c.is_clean());
    EXPECT_EQ(c.boundary_loops, 1u);
    apply_transform(scan);
    for (const Vec3& q : scan.mesh.positions) EXPECT_NEAR(q.z, h(q.x, q.y), 1e-9);
    for (const Triangle& t : scan.mesh.triangles) EXPECT_GT(face_normal(scan.mesh, t).z, 0);
}

TEST(VirtualScan, BadParametersAreInvalidInput) {
    const VirtualSurface s = make_sphere({}, 1);
    VirtualScanParams p;
    p.cols = 0;
    EXPECT_THROW(virtual_scan(s, p, "x"), InvalidInput);
    p = {};
    p.look_at = p.viewpoint;
    EXPECT_THROW(virtual_scan(s, p, "x"), InvalidInput);
    p = {};
    p.up = {0, 0, 5};  // along the view
    EXPECT_THROW(virtual_scan(s, p, "x"), InvalidInput);
    p = {};
    p.noise = -1;
    EXPECT_THROW(virtual_scan(s, p, "x"), InvalidInput);
    p = {};
    p.width = 0;
    EXPECT_THROW(virtual_scan(s, p, "x"), InvalidInput);
}

}  // namespace
}  // namespace meshzipper
