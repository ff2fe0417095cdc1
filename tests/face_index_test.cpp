// FaceIndex (Embree point queries with exact double distances) and project(), the test of Figure 2
// of Marras et al. 2010.
#include "spatial/face_index.h"
#include "core/zip_mesh.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <thread>
#include <vector>

namespace meshzipper {
namespace {

using spatial::FaceIndex;

// A (nx+1) x (ny+1) vertex grid of spacing h in the plane z = height(x, y), counter-clockwise
// seen from +z.
template <class Height>
Scan grid_scan(int nx, int ny, double h, Vec3 origin, Height height) {
    Scan s;
    for (int j = 0; j <= ny; ++j)
        for (int i = 0; i <= nx; ++i) {
            const double x = origin.x + i * h, y = origin.y + j * h;
            s.mesh.positions.push_back({x, y, origin.z + height(x, y)});
        }
    const auto id = [&](int i, int j) { return static_cast<Index>(j * (nx + 1) + i); };
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
            s.mesh.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
            s.mesh.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
        }
    s.name = "grid";
    return s;
}

Scan flat_grid(int nx, int ny, double h, Vec3 origin = {}) {
    return grid_scan(nx, ny, h, origin, [](double, double) { return 0.0; });
}

std::vector<Index> all_faces(const zip::ZipMesh& zm) {
    std::vector<Index> f(zm.face_count());
    for (Index i = 0; i < f.size(); ++i) f[i] = i;
    return f;
}

spatial::ClosestPoint brute_force(const zip::ZipMesh& zm, Vec3 p) {
    spatial::ClosestPoint best;
    for (Index f = 0; f < zm.face_count(); ++f) {
        if (!zm.alive(f)) continue;
        const Triangle& t = zm.triangles[f];
        const auto tp =
            spatial::closest_point_on_triangle(p, zm.positions[t[0]], zm.positions[t[1]], zm.positions[t[2]]);
        if (tp.squared_distance < best.where.squared_distance) {
            best.face = f;
            best.where = tp;
        }
    }
    return best;
}

// A wavy surface far from the origin: float rounding of Embree's bounds matters there.
zip::ZipMesh wavy_mesh() {
    std::vector<Scan> scans{grid_scan(40, 30, 0.5, {1000.0, -2000.0, 50.0}, [](double x, double y) {
        return 0.7 * std::sin(0.3 * x) * std::cos(0.2 * y);
    })};
    return zip::build_zip_mesh(scans);
}

TEST(FaceIndex, MatchesBruteForceOnRandomQueries) {
    const zip::ZipMesh zm = wavy_mesh();
    const FaceIndex index(zm, all_faces(zm));
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> ux(995.0, 1025.0), uy(-2005.0, -1980.0), uz(45.0, 55.0);
    for (int i = 0; i < 2000; ++i) {
        const Vec3 p{ux(rng), uy(rng), uz(rng)};
        const auto got = index.closest(p, std::numeric_limits<double>::infinity());
        const auto want = brute_force(zm, p);
        ASSERT_TRUE(got.found());
        // Exactly the same double distance: Embree only prunes, the distance is ours.
        EXPECT_EQ(got.where.squared_distance, want.where.squared_distance) << "query " << i;
    }
}

TEST(FaceIndex, RespectsMaxDistance) {
    const zip::ZipMesh zm = wavy_mesh();
    const FaceIndex index(zm, all_faces(zm));
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> ux(995.0, 1025.0), uy(-2005.0, -1980.0), uz(45.0, 55.0);
    for (int i = 0; i < 1000; ++i) {
        const Vec3 p{ux(rng), uy(rng), uz(rng)};
        const double r = 1.5;
        const auto got = index.closest(p, r);
        const auto want = brute_force(zm, p);
        EXPECT_EQ(index.has_face_within(p, r), got.found());
        if (want.distance() <= r) {
            ASSERT_TRUE(got.found());
            EXPECT_EQ(got.where.squared_distance, want.where.squared_distance);
        } else {
            EXPECT_FALSE(got.found());
        }
    }
}

// A query that starts from a known face (erosion's hint) gives the answer of the plain query: the
// same face, the same double distance and feature, whether the known face is the closest, a
// neighbour, or farther than the radius (then it is ignored). On the flat grid many points have
// several faces at exactly the same distance: the lowest face id must win either way.
TEST(FaceIndex, StartingFromAKnownFaceChangesNothing) {
    for (const bool flat : {false, true}) {
        const zip::ZipMesh zm =
            flat ? zip::build_zip_mesh({flat_grid(30, 30, 0.5, {1000.0, -2000.0, 50.0})}) : wavy_mesh();
        const FaceIndex index(zm, all_faces(zm));
        std::mt19937 rng(flat ? 5 : 13);
        std::uniform_real_distribution<double> ux(995.0, 1025.0), uy(-2005.0, -1980.0), uz(45.0, 55.0);
        std::uniform_int_distribution<Index> any_face(0, static_cast<Index>(zm.face_count() - 1));
        for (int i = 0; i < 2000; ++i) {
            // On the flat grid, points above grid vertices and edge midpoints: ties everywhere.
            Vec3 p{ux(rng), uy(rng), uz(rng)};
            if (flat)
                p = {1000.0 + 0.25 * std::floor(4 * (p.x - 1000.0)),
                     -2000.0 + 0.25 * std::floor(4 * (p.y + 2000.0)), p.z};
            const double r = i % 3 == 0 ? std::numeric_limits<double>::infinity() : 2.0;
            const auto want = index.closest(p, r);
            // The closest face itself, or a random face (mostly farther than r).
            for (const Index g : {want.found() ? want.face : any_face(rng), any_face(rng)}) {
                spatial::ClosestPoint known;
                known.face = g;
                const Triangle& t = zm.triangles[g];
                known.where = spatial::closest_point_on_triangle(p, zm.positions[t[0]], zm.positions[t[1]],
                                                                 zm.positions[t[2]]);
                const auto got = index.closest(p, r, known);
                ASSERT_EQ(got.found(), want.found()) << "query " << i;
                if (!want.found()) continue;
                EXPECT_EQ(got.face, want.face) << "query " << i;
                EXPECT_EQ(got.where.squared_distance, want.where.squared_distance) << "query " << i;
                EXPECT_EQ(got.where.feature, want.where.feature) << "query " << i;
            }
        }
    }
}

TEST(FaceIndex, SkipsRemovedFaces) {
    zip::ZipMesh zm = zip::build_zip_mesh({flat_grid(10, 10, 1.0)});
    const FaceIndex index(zm, all_faces(zm));
    const Vec3 p{4.3, 4.6, 0.2};
    const auto before = index.closest(p, 10);
    ASSERT_TRUE(before.found());
    EXPECT_NEAR(before.distance(), 0.2, 1e-12);
    zm.remove_face(before.face);
    const auto after = index.closest(p, 10);
    ASSERT_TRUE(after.found());
    EXPECT_NE(after.face, before.face);
    EXPECT_EQ(after.where.squared_distance, brute_force(zm, p).where.squared_distance);
    // Remove everything: nothing is found.
    EXPECT_TRUE(index.has_face_within(p, 10));
    for (Index f = 0; f < zm.face_count(); ++f) zm.remove_face(f);
    EXPECT_FALSE(index.closest(p, 10).found());
    EXPECT_FALSE(index.has_face_within(p, 10));
}

TEST(FaceIndex, IndexesOnlyTheGivenFaces) {
    const zip::ZipMesh zm = zip::build_zip_mesh({flat_grid(4, 4, 1.0), flat_grid(4, 4, 1.0, {0, 0, 1})});
    std::vector<Index> scan1;
    for (Index f = 0; f < zm.face_count(); ++f)
        if (zm.face_scan[f] == 1) scan1.push_back(f);
    const FaceIndex index(zm, scan1);
    const auto c = index.closest({2.2, 2.3, 0.1}, 10);
    ASSERT_TRUE(c.found());
    EXPECT_EQ(zm.face_scan[c.face], 1u);
    EXPECT_NEAR(c.distance(), 0.9, 1e-12);
}

TEST(FaceIndex, EmptyIndexFindsNothing) {
    const zip::ZipMesh zm = zip::build_zip_mesh({flat_grid(2, 2, 1.0)});
    const FaceIndex index(zm, {});
    EXPECT_FALSE(index.closest({0.5, 0.5, 0}, 10).found());
}

TEST(FaceIndex, ConcurrentQueriesAgree) {
    const zip::ZipMesh zm = wavy_mesh();
    const FaceIndex index(zm, all_faces(zm));
    std::vector<Vec3> points;
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> ux(995.0, 1025.0), uy(-2005.0, -1980.0), uz(45.0, 55.0);
    for (int i = 0; i < 4000; ++i) points.push_back({ux(rng), uy(rng), uz(rng)});
    std::vector<double> serial(points.size()), parallel(points.size());
    for (std::size_t i = 0; i < points.size(); ++i)
        serial[i] = index.closest(points[i], 3.0).where.squared_distance;
    std::vector<std::thread> threads;
    for (int t = 0; t < 4; ++t)
        threads.emplace_back([&, t] {
            for (std::size_t i = t; i < points.size(); i += 4)
                parallel[i] = index.closest(points[i], 3.0).where.squared_distance;
        });
    for (auto& th : threads) th.join();
    EXPECT_EQ(serial, parallel);
}

TEST(FaceIndex, MovedIndexStillWorks) {
    const zip::ZipMesh zm = zip::build_zip_mesh({flat_grid(6, 6, 1.0)});
    FaceIndex a(zm, all_faces(zm));
    FaceIndex b = std::move(a);
    EXPECT_TRUE(b.closest({3.1, 2.2, 0.5}, 1).found());
    EXPECT_EQ(b.faces().size(), zm.face_count());
}

// Figure 2: P0 farther than ε does not project; P1 within ε but nearest to a border edge does not;
// P2 above the interior does.
TEST(FaceIndex, ProjectFigure2ThreePoints) {
    zip::ZipMesh zm = zip::build_zip_mesh({flat_grid(10, 10, 1.0)});
    const FaceIndex index(zm, all_faces(zm));
    const double eps = 0.5;

    const auto p0 = spatial::project(zm, index, {5.2, 5.3, 0.8}, eps);
    EXPECT_FALSE(p0.closest.found());
    EXPECT_FALSE(p0.projects());

    const auto p1 = spatial::project(zm, index, {10.2, 5.3, 0.1}, eps);  // beyond the border edge x = 10
    ASSERT_TRUE(p1.closest.found());
    EXPECT_TRUE(p1.on_border);
    EXPECT_FALSE(p1.projects());

    const auto p1corner = spatial::project(zm, index, {-0.2, -0.1, 0.1}, eps);  // beyond the corner
    ASSERT_TRUE(p1corner.closest.found());
    EXPECT_TRUE(spatial::is_vertex(p1corner.closest.where.feature));
    EXPECT_TRUE(p1corner.on_border);

    const auto p2 = spatial::project(zm, index, {5.2, 5.3, 0.3}, eps);
    ASSERT_TRUE(p2.closest.found());
    EXPECT_FALSE(p2.on_border);
    EXPECT_TRUE(p2.projects());

    // A point exactly above an interior edge or vertex projects too: those are not border features.
    EXPECT_TRUE(spatial::project(zm, index, {5.0, 5.0, 0.3}, eps).projects());
    EXPECT_TRUE(spatial::project(zm, index, {5.5, 5.0, 0.3}, eps).projects());

    // The border moves with erosion: remove the faces of one cell and the point above it now lands
    // on the new border of the hole.
    for (Index f = 0; f < zm.face_count(); ++f) {
        const Triangle& t = zm.triangles[f];
        Vec3 c = (zm.positions[t[0]] + zm.positions[t[1]] + zm.positions[t[2]]) / 3.0;
        if (c.x > 5 && c.x < 6 && c.y > 5 && c.y < 6) zm.remove_face(f);
    }
    const auto hole = spatial::project(zm, index, {5.5, 5.2, 0.1}, eps);
    ASSERT_TRUE(hole.closest.found());
    EXPECT_TRUE(hole.on_border);
    EXPECT_FALSE(hole.projects());
}

}  // namespace
}  // namespace meshzipper
