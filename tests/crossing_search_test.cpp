// The crossing search against brute force: a flat sheet, a jagged sheet of finer faces through it
// and one large face through both. Every pair that crosses (triangles_cross, one of them a seam face,
// one of them asked about) must be found, once, whatever the sizes of the faces and the cells of the
// search's grid; and the box-filtered patch test must agree with testing every face.
#include "cleaning/crossing_search.h"
#include "cleaning/patches.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/intersections.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <random>
#include <utility>
#include <vector>

namespace meshzipper::zip {
namespace {

/// An n x n grid of cells of size `cell` from `origin`, with heights z(i, j).
template <class Height>
TriangleMesh sheet(std::uint32_t n, Vec3 origin, double cell, Height z) {
    TriangleMesh m;
    for (std::uint32_t j = 0; j <= n; ++j)
        for (std::uint32_t i = 0; i <= n; ++i)
            m.positions.push_back(origin + Vec3{cell * i, cell * j, z(i, j)});
    const auto at = [&](std::uint32_t i, std::uint32_t j) { return Index(j * (n + 1) + i); };
    for (std::uint32_t j = 0; j < n; ++j)
        for (std::uint32_t i = 0; i < n; ++i) {
            m.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
            m.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
        }
    return m;
}

Scan scan_of(TriangleMesh m) {
    Scan s;
    s.mesh = std::move(m);
    return s;
}

ZipMesh tangle() {
    TriangleMesh big;
    big.positions = {{-1, -1, 0.05}, {9, -0.5, 0.15}, {-0.5, 9, -0.1}};
    big.triangles = {{0, 1, 2}};
    ZipMesh m = build_zip_mesh({scan_of(sheet(8, {0, 0, 0}, 1.0, [](auto, auto) { return 0.0; })),
                                scan_of(sheet(13, {0.3, 0.2, 0}, 0.45,
                                              [](std::uint32_t i, std::uint32_t j) {
                                                  return 0.3 * (static_cast<double>((i * 7 + j * 3) % 5) - 2);
                                              })),
                                scan_of(big)});
    for (Index f = 0; f < m.face_count(); ++f) m.face_seam[f] = m.face_scan[f] != 0;
    // A face removed must be neither asked about nor found.
    m.remove_face(5);
    return m;
}

std::vector<std::pair<Index, Index>> brute_force(const ZipMesh& m, const std::vector<Index>& asked,
                                                 bool input_pairs_of_two_scans = false) {
    std::vector<bool> is_asked(m.face_count(), false);
    for (Index f : asked) is_asked[f] = true;
    std::vector<std::pair<Index, Index>> out;
    for (Index f = 0; f < m.face_count(); ++f)
        for (Index g = f + 1; g < m.face_count(); ++g)
            if (m.alive(f) && m.alive(g) && (is_asked[f] || is_asked[g]) &&
                (m.face_seam[f] || m.face_seam[g] ||
                 (input_pairs_of_two_scans && m.face_scan[f] != m.face_scan[g])) &&
                triangles_cross(m, m.triangles[f], m.triangles[g]))
                out.emplace_back(f, g);
    return out;
}

/// triangles_cross as it was decided with CGAL's do_intersect alone (for triangles not flat): the
/// oracle for the orientation-only paths.
bool crosses_by_do_intersect(const ZipMesh& mesh, const Triangle& f, const Triangle& g) {
    using K = CGAL::Exact_predicates_inexact_constructions_kernel;
    const auto P = [&](Index v) {
        const Vec3 p = mesh.positions[v];
        return K::Point_3(p.x, p.y, p.z);
    };
    std::array<bool, 3> f_shared{}, g_shared{};
    std::size_t n = 0;
    for (int i = 0; i < 3; ++i)
        for (int k = 0; k < 3; ++k)
            if (!g_shared[k] && (f[i] == g[k] || mesh.positions[f[i]] == mesh.positions[g[k]])) {
                f_shared[i] = g_shared[k] = true;
                ++n;
                break;
            }
    const K::Triangle_3 tf(P(f[0]), P(f[1]), P(f[2])), tg(P(g[0]), P(g[1]), P(g[2]));
    std::vector<Index> of, og;
    for (int i = 0; i < 3; ++i) {
        if (!f_shared[i]) of.push_back(f[i]);
        if (!g_shared[i]) og.push_back(g[i]);
    }
    if (n == 1)
        return CGAL::do_intersect(tf, K::Segment_3(P(og[0]), P(og[1]))) ||
               CGAL::do_intersect(tg, K::Segment_3(P(of[0]), P(of[1])));
    return CGAL::do_intersect(tf, tg);
}

TEST(CrossingSearch, TrianglesCrossAgreesWithDoIntersect) {
    // Corners on a coarse lattice (coplanar, collinear and touching configurations by the thousand)
    // and jittered off it (general position), pairs sharing no corner or one.
    std::mt19937 rng(7);
    std::uniform_int_distribution<int> lattice(-2, 2);
    std::uniform_real_distribution<double> jitter(-0.3, 0.3);
    std::size_t crossing = 0, tested = 0;
    for (int round = 0; round < 20000; ++round) {
        ZipMesh mesh;
        const bool off_lattice = round % 2 == 1;
        for (int k = 0; k < 6; ++k) {
            Vec3 p{double(lattice(rng)), double(lattice(rng)), double(lattice(rng))};
            if (off_lattice) p += Vec3{jitter(rng), jitter(rng), jitter(rng)};
            mesh.positions.push_back(p);
        }
        const Triangle f{0, 1, 2};
        const Triangle g = round % 3 == 0 ? Triangle{0, 3, 4} : Triangle{3, 4, 5};
        const auto flat = [&](const Triangle& t) {
            const Vec3 a = mesh.positions[t[0]], b = mesh.positions[t[1]], c = mesh.positions[t[2]];
            return squared_norm(cross(b - a, c - a)) == 0;
        };
        if (flat(f) || flat(g)) continue;
        // Corners at one position count as shared; only the cases of one shared corner or none here.
        std::size_t same = 0;
        for (Index a : f)
            for (Index b : g) same += mesh.positions[a] == mesh.positions[b];
        if (same != (g[0] == 0 ? 1u : 0u)) continue;
        ++tested;
        const bool expected = crosses_by_do_intersect(mesh, f, g);
        crossing += expected;
        ASSERT_EQ(triangles_cross(mesh, f, g), expected) << "round " << round;
        ASSERT_EQ(triangles_cross(mesh, g, f), expected) << "round " << round;
    }
    EXPECT_GT(tested, 5000u);
    EXPECT_GT(crossing, 500u);
    EXPECT_LT(crossing, tested);
}

TEST(CrossingSearch, FindsWhatTestingEveryPairFinds) {
    const ZipMesh m = tangle();
    std::vector<Index> seam, some;
    for (Index f = 0; f < m.face_count(); ++f) {
        if (m.face_seam[f]) seam.push_back(f);
        if (f % 3 == 0) some.push_back(f);  // seam and input faces, the removed one among them
    }
    some.push_back(some.front());  // asked twice: found once
    for (const std::vector<Index>* asked : {&seam, &some}) {
        const auto expected = brute_force(m, *asked);
        ASSERT_GT(expected.size(), 20u);
        EXPECT_EQ(crossings_of(m, *asked), expected);
    }
    // A few small faces: the large face spans more cells than they fill, and is looked up another way.
    const std::vector<Index> few{140, 440};
    const auto expected = brute_force(m, few);
    ASSERT_FALSE(expected.empty());
    EXPECT_EQ(crossings_of(m, few), expected);
    EXPECT_TRUE(crossings_of(m, {}).empty());
}

TEST(CrossingSearch, FindsInputFacesOfTwoScansOnlyWhenAsked) {
    // The jagged sheet as input too: its faces cross the flat sheet's, both input faces of two scans
    // (the big face stays a seam face).
    ZipMesh m = tangle();
    for (Index f = 0; f < m.face_count(); ++f) m.face_seam[f] = m.face_scan[f] == 2;
    std::vector<Index> some;
    for (Index f = 0; f < m.face_count(); ++f)
        if (f % 3 == 0) some.push_back(f);
    const auto seam_only = brute_force(m, some), with_inputs = brute_force(m, some, true);
    ASSERT_GT(with_inputs.size(), seam_only.size() + 20);
    EXPECT_EQ(crossings_of(m, some), seam_only);
    EXPECT_EQ(crossings_of(m, some, true), with_inputs);
}

TEST(CrossingSearch, BandCrossingsFollowMovesAndNewFaces) {
    // The jagged sheet as input, crossing the flat one, but for the faces of its first rows, which
    // are seam faces with the big face: the band is those and the input faces at their corners.
    ZipMesh m = tangle();
    constexpr Index kFlatFaces = 128, kSeamRows = 40;
    for (Index f = 0; f < m.face_count(); ++f)
        m.face_seam[f] = m.face_scan[f] == 2 || (f >= kFlatFaces && f < kFlatFaces + kSeamRows);
    constexpr Index kRestored = kFlatFaces + kSeamRows + 2;  // an input face in the band
    m.remove_face(kRestored);
    MeshFaceGrid near(m, 1.0);
    const auto band_now = [&] { return brute_force(m, seam_band(m), true); };
    BandCrossings band(m, near.grid());
    ASSERT_GT(band.pairs().size(), 10u);
    ASSERT_EQ(band.pairs(), band_now());

    // A vertex of the jagged sheet moves through the flat one: the pairs of its faces change, and
    // some of its faces are in the band and some not.
    const Index moved = 81 + 3 * 14 + 3;
    m.positions[moved].z = 0.6;
    near.relist_faces_of(moved);
    std::vector<Index> changed;
    m.for_each_face_of_vertex(moved, [&](Index f) { changed.push_back(f); });
    std::sort(changed.begin(), changed.end());
    const auto before = band.pairs();
    EXPECT_EQ(band.refresh_moved(m, changed, near.grid()), brute_force(m, changed, true));
    EXPECT_EQ(band.pairs(), band_now());
    EXPECT_NE(band.pairs(), before);

    // Faces made, removed and restored, no vertex moved: a seam face at a vertex of the flat sheet far
    // from the band brings the input faces there into it, with their pairs with the jagged sheet.
    const Index at = 5 * 9 + 5;
    const std::pair<Index, double> same[1] = {{at, 1.0}};
    const Index w1 = m.add_vertex({5.5, 5.2, 0.3}, 0, same), w2 = m.add_vertex({5.2, 5.5, 0.3}, 0, same);
    m.add_face({at, w1, w2}, 0, true);
    m.restore_face(kRestored);
    m.remove_face(band.pairs().front().first);
    const auto expected = band_now();
    const bool joined = std::any_of(expected.begin(), expected.end(), [&](const auto& p) {
        return p.first < kFlatFaces && !m.face_seam[p.second] &&
               std::find(m.triangles[p.first].begin(), m.triangles[p.first].end(), at) !=
                   m.triangles[p.first].end();
    });
    ASSERT_TRUE(joined);
    EXPECT_EQ(band.now(m, near.grid()), expected);

    // Kept as they are now, then more faces made and removed, and faces turned in place (as
    // orient_seam_faces does): the pairs follow again.
    EXPECT_EQ(band.update(m, near.grid()), expected);
    const Index w3 = m.add_vertex({2.5, 2.4, -0.4}, 0, same);
    m.add_face({at, w2, w3}, 0, true);
    m.remove_face(expected.back().second);
    for (Index f = kFlatFaces; f < kFlatFaces + kSeamRows; ++f)
        std::swap(m.triangles[f][1], m.triangles[f][2]);
    const auto after = band_now();
    EXPECT_NE(after, expected);
    EXPECT_EQ(band.update(m, near.grid()), after);
}

TEST(CrossingSearch, PatchTestAgreesWithTestingEveryFace) {
    const ZipMesh m = tangle();
    std::vector<Index> all;
    for (Index f = 0; f < m.face_count(); ++f)
        if (m.alive(f)) all.push_back(f);
    std::size_t crossing = 0;
    for (Index f = 0; f < m.face_count(); ++f) {
        const std::vector<Triangle> tris{m.triangles[f]};
        std::vector<Index> others;
        for (Index g : all)
            if (g != f) others.push_back(g);
        bool expected = false;
        for (Index g : others) expected |= triangles_cross(m, tris[0], m.triangles[g]);
        EXPECT_EQ(crosses_any(m, tris, others), expected) << "face " << f;
        crossing += expected;
    }
    EXPECT_GT(crossing, 20u);
}

}  // namespace
}  // namespace meshzipper::zip
