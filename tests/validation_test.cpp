// The named checks of validation.h on hand-built meshes, one per configuration, and on the real
// zippered bunny (whose topology the data README states).
#include "core/fans.h"
#include "core/median.h"

#include <meshzipper/errors.h>
#include <meshzipper/io.h>
#include <meshzipper/validation.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "support/test_data.h"

namespace meshzipper {
namespace {

TriangleMesh make_mesh(std::vector<Vec3> positions, std::vector<Triangle> triangles) {
    TriangleMesh m;
    m.positions = std::move(positions);
    m.triangles = std::move(triangles);
    return m;
}

TriangleMesh single_triangle() { return make_mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}}); }

TriangleMesh tetrahedron() {
    return make_mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}},
                     {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}});
}

/// The unit square as two triangles sharing the diagonal 1-2.
TriangleMesh two_triangles() {
    return make_mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}}, {{0, 1, 2}, {1, 3, 2}});
}

/// An n x n grid of unit cells in the plane z = 0, two counter-clockwise triangles per cell; cells
/// for which `skip(i, j)` is true are left out.
template <class Skip>
TriangleMesh grid(std::uint32_t n, Skip skip) {
    TriangleMesh m;
    for (std::uint32_t j = 0; j <= n; ++j)
        for (std::uint32_t i = 0; i <= n; ++i) m.positions.push_back({double(i), double(j), 0});
    const auto at = [n](std::uint32_t i, std::uint32_t j) { return Index(j * (n + 1) + i); };
    for (std::uint32_t j = 0; j < n; ++j)
        for (std::uint32_t i = 0; i < n; ++i) {
            if (skip(i, j)) continue;
            m.triangles.push_back({at(i, j), at(i + 1, j), at(i, j + 1)});
            m.triangles.push_back({at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)});
        }
    return m;
}
TriangleMesh full_grid(std::uint32_t n) {
    return grid(n, [](std::uint32_t, std::uint32_t) { return false; });
}

std::size_t total_length(const std::vector<std::vector<Index>>& loops) {
    std::size_t n = 0;
    for (const auto& l : loops) n += l.size();
    return n;
}

TEST(CheckMesh, SingleTriangle) {
    const MeshCheck c = check_mesh(single_triangle());
    EXPECT_EQ(c.vertices, 3u);
    EXPECT_EQ(c.faces, 1u);
    EXPECT_EQ(c.unreferenced_vertices, 0u);
    EXPECT_EQ(c.boundary_edges, 3u);
    EXPECT_EQ(c.boundary_loops, 1u);
    EXPECT_EQ(c.connected_components, 1u);
    EXPECT_EQ(c.non_manifold_edges, 0u);
    EXPECT_EQ(c.non_manifold_vertices, 0u);
    EXPECT_EQ(c.duplicate_faces, 0u);
    EXPECT_EQ(c.degenerate_faces, 0u);
    EXPECT_EQ(c.inconsistent_orientation_edges, 0u);
    EXPECT_TRUE(c.is_clean());
    EXPECT_EQ(c.median_edge, 1.0);  // edges 1, 1, sqrt 2
    EXPECT_EQ(c.bbox.min, (Vec3{0, 0, 0}));
    EXPECT_EQ(c.bbox.max, (Vec3{1, 1, 0}));
}

TEST(CheckMesh, ClosedTetrahedronHasNoBoundary) {
    const TriangleMesh m = tetrahedron();
    const MeshCheck c = check_mesh(m);
    EXPECT_EQ(c.boundary_edges, 0u);
    EXPECT_EQ(c.boundary_loops, 0u);
    EXPECT_EQ(c.connected_components, 1u);
    EXPECT_EQ(c.inconsistent_orientation_edges, 0u);
    EXPECT_TRUE(c.is_clean());
    EXPECT_TRUE(boundary_loops(m).empty());
    EXPECT_NEAR(surface_area(m), 1.5 + std::sqrt(3.0) / 2, 1e-12);
}

TEST(CheckMesh, TwoTrianglesSharingAnEdge) {
    const TriangleMesh m = two_triangles();
    const MeshCheck c = check_mesh(m);
    EXPECT_EQ(c.boundary_edges, 4u);
    EXPECT_EQ(c.boundary_loops, 1u);
    EXPECT_EQ(c.connected_components, 1u);
    EXPECT_EQ(c.inconsistent_orientation_edges, 0u);
    EXPECT_TRUE(c.is_clean());
    const auto loops = boundary_loops(m);
    ASSERT_EQ(loops.size(), 1u);
    EXPECT_EQ(loops[0].size(), 4u);
    EXPECT_EQ(median_edge_length(m), 1.0);  // 1, 1, 1, 1, sqrt 2
    EXPECT_DOUBLE_EQ(surface_area(m), 1.0);
}

TEST(CheckMesh, BoundaryLoopFollowsFaceOrientation) {
    const auto loops = boundary_loops(single_triangle());
    ASSERT_EQ(loops.size(), 1u);
    std::vector<Index> loop = loops[0];
    std::rotate(loop.begin(), std::min_element(loop.begin(), loop.end()), loop.end());
    EXPECT_EQ(loop, (std::vector<Index>{0, 1, 2}));
}

TEST(CheckMesh, BowtieVertexIsNonManifold) {
    // Two triangles meeting only at vertex 0.
    const TriangleMesh m =
        make_mesh({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}}, {{0, 1, 2}, {0, 3, 4}});
    const MeshCheck c = check_mesh(m);
    EXPECT_EQ(c.non_manifold_vertices, 1u);
    EXPECT_EQ(c.non_manifold_edges, 0u);
    EXPECT_FALSE(c.is_manifold());
    EXPECT_EQ(c.connected_components, 2u);  // edge-connected: the shared vertex does not join them
    EXPECT_EQ(c.boundary_edges, 6u);
    const auto loops = boundary_loops(m);
    EXPECT_EQ(total_length(loops), 6u);  // every boundary edge in exactly one loop
}

TEST(CheckMesh, FanAroundAVertexIsManifold) {
    // A closed fan (the interior vertex of a grid) and an open fan (a boundary vertex) are one fan.
    const MeshCheck c = check_mesh(full_grid(3));
    EXPECT_EQ(c.non_manifold_vertices, 0u);
    EXPECT_EQ(c.boundary_loops, 1u);
    EXPECT_EQ(c.boundary_edges, 12u);
}

/// The bowtie count the slow way: per vertex, its faces (without a repeated index) joined while two
/// of them share an edge at it, and the vertices left with more than one group.
std::size_t bowties_by_brute_force(const TriangleMesh& m) {
    std::size_t bowties = 0;
    for (Index v = 0; v < m.positions.size(); ++v) {
        std::vector<Triangle> faces;
        for (const Triangle& t : m.triangles)
            if (std::count(t.begin(), t.end(), v) == 1 && t[0] != t[1] && t[1] != t[2] && t[2] != t[0])
                faces.push_back(t);
        if (faces.empty()) continue;
        std::vector<bool> reached(faces.size(), false);
        std::vector<std::size_t> todo{0};
        reached[0] = true;
        while (!todo.empty()) {
            const Triangle a = faces[todo.back()];
            todo.pop_back();
            for (std::size_t k = 0; k < faces.size(); ++k)
                for (Index w : a)
                    if (!reached[k] && w != v && std::count(faces[k].begin(), faces[k].end(), w)) {
                        reached[k] = true;
                        todo.push_back(k);
                    }
        }
        bowties += std::count(reached.begin(), reached.end(), false) > 0;
    }
    return bowties;
}

TEST(CheckMesh, BowtiesOfEveryKindAreCountedOnce) {
    // Vertex 0: a closed fan of 40 faces (more than a small vertex's) and an open fan of 3 touching
    // it; vertex 1 (on the closed fan's rim): also the corner of a lone face; a vertex in three fans
    // (c); a face with a repeated index at vertex 3. Every edge has one face or two traversing it
    // both ways (check_mesh walks around the vertices); then with three faces on edge 2-3 and with
    // a face turned (it joins corners instead): the same bowties.
    TriangleMesh m;
    m.positions.push_back({0, 0, 0});
    constexpr Index kRim = 40;
    for (Index i = 0; i < kRim; ++i) {
        const double a = 2 * 3.14159265358979 * i / kRim;
        m.positions.push_back({std::cos(a), std::sin(a), 0});
    }
    for (Index i = 0; i < kRim; ++i) m.triangles.push_back({0, 1 + i, 1 + (i + 1) % kRim});
    const auto add = [&](Vec3 p) {
        m.positions.push_back(p);
        return static_cast<Index>(m.positions.size() - 1);
    };
    const Index p = add({0, 0, 1}), q = add({0.5, 0, 1}), r = add({0, 0.5, 1}), s = add({-0.5, 0, 1});
    m.triangles.push_back({0, p, q});
    m.triangles.push_back({0, q, r});
    m.triangles.push_back({0, r, s});
    m.triangles.push_back({1, add({2, 0, 1}), add({2, 1, 1})});  // vertex 1 in a second fan
    m.triangles.push_back({3, 3, 4});                            // repeated index: no fan
    const Index c = add({5, 5, 5});
    for (int k = 0; k < 3; ++k) m.triangles.push_back({c, add({6.0 + k, 5, 5}), add({6.0 + k, 6, 5})});
    const std::size_t expected = bowties_by_brute_force(m);
    EXPECT_EQ(expected, 3u);  // 0, 1 and c; the repeated index makes none
    MeshCheck check = check_mesh(m);
    EXPECT_EQ(check.non_manifold_edges + check.inconsistent_orientation_edges, 0u);
    EXPECT_EQ(check.non_manifold_vertices, expected);

    TriangleMesh three_on_an_edge = m;  // rim edge 2-3 gets two more faces
    const auto n = static_cast<Index>(m.positions.size());
    three_on_an_edge.positions.push_back({1, 1, 2});
    three_on_an_edge.positions.push_back({1, 1, -2});
    three_on_an_edge.triangles.push_back({2, 3, n});
    three_on_an_edge.triangles.push_back({3, 2, n + 1});
    check = check_mesh(three_on_an_edge);
    EXPECT_EQ(check.non_manifold_edges, 1u);
    EXPECT_EQ(bowties_by_brute_force(three_on_an_edge), expected);
    EXPECT_EQ(check.non_manifold_vertices, expected);

    TriangleMesh turned = m;
    std::swap(turned.triangles[kRim + 1][1], turned.triangles[kRim + 1][2]);  // (0, q, r) -> (0, r, q)
    check = check_mesh(turned);
    EXPECT_GT(check.inconsistent_orientation_edges, 0u);
    EXPECT_EQ(bowties_by_brute_force(turned), expected);
    EXPECT_EQ(check.non_manifold_vertices, expected);

    // And on grids with random cells removed (many bowties where cells touch at a corner), as they
    // are and with random faces turned.
    std::mt19937 rng(12);
    for (int trial = 0; trial < 4; ++trial) {
        TriangleMesh holes = grid(30, [&](std::uint32_t, std::uint32_t) { return rng() % 3 == 0; });
        if (trial % 2)
            for (Triangle& t : holes.triangles)
                if (rng() % 10 == 0) std::swap(t[1], t[2]);
        const std::size_t holes_expected = bowties_by_brute_force(holes);
        EXPECT_GT(holes_expected, 10u);
        EXPECT_EQ(check_mesh(holes).non_manifold_vertices, holes_expected) << "trial " << trial;
    }
}

TEST(SeveralFans, AgreesWithJoiningEveryPairOfFacesThatShareAnEdge) {
    // Random faces around a vertex: each the pair of its edges' other ends, turned either way, with
    // fans open and closed, bowties, edges with three faces and the largest small count.
    std::mt19937 rng(7);
    std::size_t several = 0, one = 0;
    for (int trial = 0; trial < 20000; ++trial) {
        const Index n = trial == 0 ? kSmallFanFaces : 2 + static_cast<Index>(rng() % 11);
        const Index ring = 2 + static_cast<Index>(rng() % (trial % 2 ? n + 2 : 2 * n));
        std::vector<std::pair<Index, Index>> keys;
        for (Index i = 0; i < n; ++i) {
            // Mostly consecutive ring vertices (fans), now and then any two, now and then turned.
            const Index a = static_cast<Index>(rng() % ring);
            Index b = rng() % 4 ? (a + 1) % ring : static_cast<Index>(rng() % ring);
            if (b == a) b = (a + 1) % ring;
            keys.push_back(rng() % 8 ? std::pair{a, b} : std::pair{b, a});
        }
        std::vector<Index> root(n);
        std::iota(root.begin(), root.end(), Index{0});
        const auto find = [&](Index x) {
            while (root[x] != x) x = root[x];
            return x;
        };
        for (Index i = 0; i < n; ++i)
            for (Index j = 0; j < i; ++j)
                for (Index k : {keys[i].first, keys[i].second})
                    if (k == keys[j].first || k == keys[j].second) root[find(i)] = find(j);
        std::size_t fans = 0;
        for (Index i = 0; i < n; ++i) fans += find(i) == i;
        const bool expected = fans > 1;
        ASSERT_EQ(has_several_fans_small(n, [&](Index i) { return keys[i]; }), expected) << "trial " << trial;
        (expected ? several : one) += 1;
    }
    EXPECT_GT(several, 1000u);  // both answers well represented
    EXPECT_GT(one, 1000u);
    // Whole fans, listed in any order: closed, open, with a face turned, and two touching.
    for (Index n = 3; n <= kSmallFanFaces; ++n) {
        std::vector<std::pair<Index, Index>> fan;
        for (Index i = 0; i < n; ++i) fan.emplace_back(i, (i + 1) % n);
        std::shuffle(fan.begin(), fan.end(), rng);
        const auto keys = [&](Index i) { return fan[i]; };
        EXPECT_FALSE(has_several_fans_small(n, keys)) << "closed, " << n;
        EXPECT_FALSE(has_several_fans_small(n - 1, keys)) << "open, " << n;
        std::swap(fan[n / 2].first, fan[n / 2].second);
        EXPECT_FALSE(has_several_fans_small(n, keys)) << "a face turned, " << n;
        if (2 * n > kSmallFanFaces) continue;
        for (Index i = 0; i < n; ++i) fan.emplace_back(n + i, n + (i + 1) % n);
        EXPECT_TRUE(has_several_fans_small(2 * n, keys)) << "two fans, " << n;
    }
}

TEST(CheckMesh, ThreeFacesOnOneEdge) {
    const TriangleMesh m = make_mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}},
                                     {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}});
    const MeshCheck c = check_mesh(m);
    EXPECT_EQ(c.non_manifold_edges, 1u);
    EXPECT_EQ(c.non_manifold_vertices, 0u);
    EXPECT_EQ(c.boundary_edges, 6u);
    EXPECT_EQ(c.connected_components, 1u);
    EXPECT_FALSE(c.is_manifold());
}

TEST(CheckMesh, DuplicateFace) {
    TriangleMesh m = two_triangles();
    m.triangles.push_back({2, 0, 1});  // the first face again, rotated
    m.triangles.push_back({0, 2, 1});  // and once more, flipped
    const MeshCheck c = check_mesh(m);
    EXPECT_EQ(c.duplicate_faces, 2u);
    EXPECT_FALSE(c.is_clean());
}

// Faces with a repeated index have no edges to meet their duplicates on: they are compared apart,
// and never with a proper face.
TEST(CheckMesh, DuplicateFacesWithRepeatedIndex) {
    TriangleMesh m = two_triangles();
    m.triangles.push_back({0, 0, 1});
    m.triangles.push_back({1, 0, 0});  // the same vertex set again
    m.triangles.push_back({0, 1, 1});  // another set
    m.triangles.push_back({1, 2, 0});  // the first face again
    const MeshCheck c = check_mesh(m);
    EXPECT_EQ(c.duplicate_faces, 2u);
}

TEST(CheckMesh, DegenerateFaces) {
    TriangleMesh m = two_triangles();
    m.positions.push_back({2, 0, 0});
    m.triangles.push_back({0, 0, 1});  // a repeated index
    m.triangles.push_back({0, 1, 4});  // collinear: zero area
    const MeshCheck c = check_mesh(m);
    EXPECT_EQ(c.degenerate_faces, 2u);
    EXPECT_FALSE(c.is_clean());
    EXPECT_EQ(min_angle_degrees(m, 2), 0.0);
    EXPECT_NEAR(min_angle_degrees(m, 3), 0.0, 1e-9);
}

TEST(CheckMesh, NearlyFlatButValidFaceIsNotDegenerate) {
    const TriangleMesh m = make_mesh({{0, 0, 0}, {1, 0, 0}, {0.5, 1e-6, 0}}, {{0, 1, 2}});
    EXPECT_EQ(check_mesh(m).degenerate_faces, 0u);
}

TEST(CheckMesh, GridWithAHoleHasTwoLoops) {
    const TriangleMesh m =
        grid(6, [](std::uint32_t i, std::uint32_t j) { return i >= 2 && i <= 3 && j >= 2 && j <= 3; });
    const MeshCheck c = check_mesh(m);
    EXPECT_EQ(c.boundary_loops, 2u);
    EXPECT_EQ(c.boundary_edges, 24u + 8u);
    EXPECT_EQ(c.connected_components, 1u);
    EXPECT_EQ(c.unreferenced_vertices, 1u);  // the vertex in the middle of the hole
    EXPECT_TRUE(c.is_clean());
    auto loops = boundary_loops(m);
    ASSERT_EQ(loops.size(), 2u);
    std::vector<std::size_t> sizes{loops[0].size(), loops[1].size()};
    std::sort(sizes.begin(), sizes.end());
    EXPECT_EQ(sizes, (std::vector<std::size_t>{8, 24}));
}

TEST(CheckMesh, FlippedFace) {
    TriangleMesh m = two_triangles();
    std::swap(m.triangles[1][0], m.triangles[1][1]);
    EXPECT_EQ(check_mesh(m).inconsistent_orientation_edges, 1u);

    // An interior face of a grid flipped: all three of its edges disagree with the neighbours.
    TriangleMesh g = full_grid(4);
    std::swap(g.triangles[9][1], g.triangles[9][2]);
    const MeshCheck c = check_mesh(g);
    EXPECT_EQ(c.inconsistent_orientation_edges, 3u);
    EXPECT_EQ(c.boundary_loops, 1u);
    EXPECT_TRUE(c.is_manifold());
}

TEST(CheckMesh, UnreferencedVerticesAndEmptyMesh) {
    TriangleMesh m = single_triangle();
    m.positions.push_back({5, 5, 5});
    const MeshCheck c = check_mesh(m);
    EXPECT_EQ(c.unreferenced_vertices, 1u);
    EXPECT_EQ(c.bbox.max, (Vec3{5, 5, 5}));

    const MeshCheck empty = check_mesh(TriangleMesh{});
    EXPECT_EQ(empty.faces, 0u);
    EXPECT_EQ(empty.median_edge, 0.0);
    EXPECT_EQ(empty.connected_components, 0u);
    EXPECT_TRUE(empty.bbox.empty());
}

TEST(CheckMesh, IndexOutOfRangeIsInvalidInput) {
    TriangleMesh m = single_triangle();
    m.triangles.push_back({0, 1, 7});
    EXPECT_THROW(check_mesh(m), InvalidInput);
    EXPECT_THROW(boundary_loops(m), InvalidInput);
    EXPECT_THROW(surface_area(m), InvalidInput);
    EXPECT_THROW(min_angle_degrees(m, 1), InvalidInput);
    EXPECT_THROW(min_angle_degrees(m, 2), InvalidInput);
}

TEST(FaceComponents, LabelsInOrderOfFirstFace) {
    // The square of two_triangles() and a separate triangle, which comes first.
    const TriangleMesh m =
        make_mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {5, 0, 0}, {6, 0, 0}, {5, 1, 0}},
                  {{4, 5, 6}, {0, 1, 2}, {1, 3, 2}});
    std::size_t count = 0;
    const std::vector<Index> label = face_components(m, &count);
    EXPECT_EQ(count, 2u);
    EXPECT_EQ(label, (std::vector<Index>{0, 1, 1}));
    EXPECT_EQ(check_mesh(m).connected_components, 2u);
}

TEST(Measures, MinAngleAndArea) {
    const TriangleMesh eq = make_mesh({{0, 0, 0}, {1, 0, 0}, {0.5, std::sqrt(3.0) / 2, 0}}, {{0, 1, 2}});
    EXPECT_NEAR(min_angle_degrees(eq, 0), 60.0, 1e-9);
    EXPECT_NEAR(min_angle_degrees(single_triangle(), 0), 45.0, 1e-9);
    EXPECT_NEAR(surface_area(eq), std::sqrt(3.0) / 4, 1e-12);
}

TEST(CheckMesh, MillionFaceGrid) {
    // 1000 x 500 cells: 1,000,000 faces. Also the size the "well under a second" target is about.
    TriangleMesh m;
    const std::uint32_t nx = 1000, ny = 500;
    for (std::uint32_t j = 0; j <= ny; ++j)
        for (std::uint32_t i = 0; i <= nx; ++i) m.positions.push_back({double(i), double(j), 0});
    for (std::uint32_t j = 0; j < ny; ++j)
        for (std::uint32_t i = 0; i < nx; ++i) {
            const Index a = j * (nx + 1) + i;
            m.triangles.push_back({a, a + 1, a + nx + 1});
            m.triangles.push_back({a + 1, a + nx + 2, a + nx + 1});
        }
    const MeshCheck c = check_mesh(m);
    EXPECT_EQ(c.faces, 1000000u);
    EXPECT_EQ(c.boundary_edges, 2u * (nx + ny));
    EXPECT_EQ(c.boundary_loops, 1u);
    EXPECT_EQ(c.connected_components, 1u);
    EXPECT_TRUE(c.is_clean());
    EXPECT_EQ(c.median_edge, 1.0);
}

TEST(CheckMesh, BunnyReference) {
    const TriangleMesh m = read_mesh(test::bunny_reference());
    const MeshCheck c = check_mesh(m);
    EXPECT_EQ(c.vertices, 35947u);
    EXPECT_EQ(c.faces, 69451u);
    EXPECT_EQ(c.boundary_loops, 5u);
    EXPECT_EQ(c.non_manifold_edges, 0u);
    EXPECT_EQ(c.connected_components, 1u);
    EXPECT_EQ(c.unreferenced_vertices, 1113u);
    EXPECT_NEAR(c.median_edge, 1.47e-3, 0.01e-3);
    // The README's loop sizes: 80, 42, 40, 39 and 22 edges (the holes in the bottom).
    auto loops = boundary_loops(m);
    std::vector<std::size_t> sizes;
    for (const auto& l : loops) sizes.push_back(l.size());
    std::sort(sizes.begin(), sizes.end());
    EXPECT_EQ(sizes, (std::vector<std::size_t>{22, 39, 40, 42, 80}));
}

// median_of_roots selects among the squares (a list, or a function that gives them), and in a band
// of them for long lists: it must give median_of of the roots exactly, for odd and even counts,
// short and long lists, narrow and wide spreads, many ties, sorted input and a median at the edge of
// the band.
TEST(MedianOfRoots, EqualsTheMedianOfTheRoots) {
    std::mt19937_64 rng(7);
    for (int trial = 0; trial < 60; ++trial) {
        const std::size_t n = trial % 4 == 0 ? rng() % 64 : 16384 + rng() % 150000;
        std::lognormal_distribution<double> spread(-14, trial % 5 == 0 ? 0.001 : 0.3);
        std::vector<double> squares(n);
        for (double& x : squares) x = trial % 6 == 1 ? static_cast<double>(rng() % 4) : spread(rng);
        if (trial % 7 == 2) std::sort(squares.begin(), squares.end());
        if (trial % 9 == 3)  // half the values at the largest: the median is the band's last value
            std::fill(squares.begin() + static_cast<std::ptrdiff_t>(n / 2), squares.end(), 1.0);
        std::vector<double> roots(n);
        std::transform(squares.begin(), squares.end(), roots.begin(), [](double x) { return std::sqrt(x); });
        const std::vector<double> given = squares;
        const double expected = median_of(roots);
        EXPECT_EQ(median_of_roots(squares), expected) << "trial " << trial << ", " << n << " values";
        EXPECT_EQ(median_of_roots(n, [&](std::size_t i) { return given[i]; }), expected) << "trial " << trial;
    }
}

}  // namespace
}  // namespace meshzipper
