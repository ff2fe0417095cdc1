// Seam repair, untangling and relaxation on hand-built working meshes: a crack between two made
// vertices a rounding apart, a notch between two scans' borders side by side, a seam fan pushed
// through another sheet, a pillow of two faces, and a made vertex next to a corner. Each case checks what the
// stage promises (the crack closed, the crossing gone without a new hole, the pillow gone, the sliver opened)
// and what it must keep (manifold, samples where they were).
#include "cleaning/repair.h"
#include "cleaning/patches.h"
#include "cleaning/relax_seam.h"
#include "cleaning/untangle.h"

#include <meshzipper/validation.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <random>
#include <set>
#include <tuple>
#include <utility>
#include <vector>

namespace meshzipper::zip {
namespace {

/// An n x n grid of unit cells from `origin` in the xy plane, counter-clockwise from +z.
TriangleMesh grid(std::uint32_t n, Vec3 origin, double cell = 1.0) {
    TriangleMesh m;
    for (std::uint32_t j = 0; j <= n; ++j)
        for (std::uint32_t i = 0; i <= n; ++i) m.positions.push_back(origin + Vec3{cell * i, cell * j, 0});
    const auto at = [&](std::uint32_t i, std::uint32_t j) { return Index(j * (n + 1) + i); };
    for (std::uint32_t j = 0; j < n; ++j)
        for (std::uint32_t i = 0; i < n; ++i) {
            m.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
            m.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
        }
    return m;
}

Scan scan_of(TriangleMesh m, std::string name) {
    Scan s;
    s.mesh = std::move(m);
    s.name = std::move(name);
    return s;
}

/// Marks every alive face of `scan` as made by clipping (the seam band).
void mark_seam(ZipMesh& m, Index scan) {
    for (Index f = 0; f < m.face_count(); ++f)
        if (m.alive(f) && m.face_scan[f] == scan) m.face_seam[f] = 1;
}

std::size_t loops_of(const ZipMesh& m) { return check_mesh(to_triangle_mesh(m)).boundary_loops; }

/// What CGAL's minimum-weight triangulation gives for the hole bounded by the loop's vertices.
std::vector<CGAL::Triple<int, int, int>> cgal_patch(const ZipMesh& m, const std::vector<Index>& loop) {
    std::vector<CGAL::Epick::Point_3> points;
    for (Index v : loop) points.emplace_back(m.positions[v].x, m.positions[v].y, m.positions[v].z);
    std::vector<CGAL::Triple<int, int, int>> patch;
    CGAL::Polygon_mesh_processing::triangulate_hole_polyline(points, std::back_inserter(patch));
    return patch;
}

TEST(ZipMeshAdjacency, OppositeFaceIsTheLastOtherAliveFaceOnTheEdge) {
    // Edge 0-1 of a 2 x 2 grid's first face, then two more faces on it and one of them removed: the
    // answer is the last alive face other than f in 0's list (ascending ids), as a walk keeps it.
    ZipMesh m = build_zip_mesh({scan_of(grid(2, {0, 0, 0}), "a")});
    const Index f = 0;
    const Index a = m.triangles[f][0], b = m.triangles[f][1];
    EXPECT_EQ(m.opposite_face(f, a, b), kInvalidIndex);  // a border edge of the grid
    const Index up = m.add_vertex({0.5, 0, 1}, 0, {}), down = m.add_vertex({0.5, 0, -1}, 0, {});
    const Index g = m.add_face({b, a, up}, 0, true), h = m.add_face({a, b, down}, 0, true);
    EXPECT_EQ(m.opposite_face(f, a, b), h);
    EXPECT_EQ(m.opposite_face(f, b, a), h);
    EXPECT_EQ(m.opposite_face(h, a, b), g);
    m.remove_face(h);
    EXPECT_EQ(m.opposite_face(f, a, b), g);
    EXPECT_EQ(m.opposite_face(g, a, b), f);
    m.remove_face(f);
    EXPECT_EQ(m.opposite_face(g, a, b), kInvalidIndex);
}

TEST(ZipMeshAdjacency, FaceListKeepsItsOrderInlineAndOnTheHeap) {
    // A vertex's face list holds FaceList::kInline entries in itself and moves to the heap past
    // them: every step (growth, copies, moves, erasing) must keep the entries and their order, as a
    // std::vector does (the output depends on fan order).
    FaceList list;
    std::vector<Index> expected;
    for (Index f = 0; f < 3 * FaceList::kInline; ++f) {
        list.push_back(10 * f + 7);
        expected.push_back(10 * f + 7);
        ASSERT_EQ(std::vector<Index>(list.begin(), list.end()), expected);
        const FaceList copy = list;
        FaceList taken = copy;
        const FaceList moved = std::move(taken);
        EXPECT_EQ(std::vector<Index>(moved.begin(), moved.end()), expected);
        EXPECT_EQ(copy.size(), list.size());
    }
    list.erase(10 * 4 + 7);
    std::erase(expected, 10 * 4 + 7);
    list.erase_if([](Index f) { return f % 20 == 7; });
    std::erase_if(expected, [](Index f) { return f % 20 == 7; });
    EXPECT_EQ(std::vector<Index>(list.begin(), list.end()), expected);
    EXPECT_EQ(list.front(), expected.front());
    EXPECT_EQ(list.back(), expected.back());
    FaceList small;
    small.reserve(2);  // within the inline room: stays inline
    small.push_back(3);
    small.push_back(1);
    small = list;  // an inline list assigned a heap one, and back
    EXPECT_EQ(std::vector<Index>(small.begin(), small.end()), expected);
    // Erasing down to a short list and growing again.
    list.erase_if([](Index f) { return f > 50; });
    std::erase_if(expected, [](Index f) { return f > 50; });
    ASSERT_LE(list.size(), FaceList::kInline);
    EXPECT_EQ(std::vector<Index>(list.begin(), list.end()), expected);
    for (Index f = 0; f < 2 * FaceList::kInline; ++f) {
        list.push_back(1000 + f);
        expected.push_back(1000 + f);
    }
    EXPECT_EQ(std::vector<Index>(list.begin(), list.end()), expected);
    FaceList inline_again;
    inline_again.push_back(5);
    small = std::move(inline_again);
    EXPECT_EQ(std::vector<Index>(small.begin(), small.end()), std::vector<Index>{5});
}

TEST(FillHole, TriangularHoleGetsTheTriangleCgalGivesAndCollinearCornersNone) {
    // fill_hole closes a hole of three edges without asking CGAL (half the holes repair meets); the
    // answer must be CGAL's: the triangle (0, 1, 2), or nothing for collinear corners.
    ZipMesh m = build_zip_mesh({scan_of(grid(2, {0, 0, 0}), "plane")});
    const Triangle removed = m.triangles[3];
    m.remove_face(3);
    // The faces around traverse the hole's edges against the removed face.
    const std::vector<Index> hole{removed[1], removed[0], removed[2]};
    const auto patch = cgal_patch(m, hole);
    ASSERT_EQ(patch.size(), 1u);
    EXPECT_EQ(std::tie(patch[0].first, patch[0].second, patch[0].third), std::make_tuple(0, 1, 2));
    SeamRepairReport report;
    ASSERT_TRUE(fill_hole(m, hole, report));
    EXPECT_EQ(m.triangles.back(), (Triangle{removed[1], removed[2], removed[0]}));  // the removed face's turn
    EXPECT_EQ(loops_of(m), 1u);  // the grid's outer border only

    // Three vertices along the grid's bottom row: no triangle from CGAL, none from fill_hole.
    const std::vector<Index> flat{0, 1, 2};
    EXPECT_TRUE(cgal_patch(m, flat).empty());
    const std::size_t faces = m.face_count();
    EXPECT_FALSE(fill_hole(m, flat, report));
    EXPECT_EQ(m.face_count(), faces);
}

TEST(RepairWeld, CrackBetweenTwoMadeVerticesARoundingApartIsClosed) {
    ZipMesh m = build_zip_mesh({scan_of(grid(4, {0, 0, 0}), "plane")});
    mark_seam(m, 0);
    // Vertex (2,2) is a made vertex; the faces on one side of the line x = 2 get a copy of it 1e-7
    // away: a crack of four edges and no area, whose diagonals already exist outside it.
    const Index w = 2 * 5 + 2;
    m.vertex_original[w] = 0;
    const std::pair<Index, double> same[1] = {{w, 1.0}};
    const Index copy = m.add_vertex(m.positions[w] + Vec3{0, 1e-7, 0}, 0, same);
    std::vector<Index> right;
    m.for_each_face_of_vertex(w, [&](Index f) {
        const Triangle& t = m.triangles[f];
        double cx = 0;
        for (Index x : t) cx += m.positions[x].x;
        if (cx / 3 > 2) right.push_back(f);
    });
    for (Index f : right) {
        Triangle t = m.triangles[f];
        for (Index& x : t)
            if (x == w) x = copy;
        m.remove_face(f);
        m.add_face(t, 0, true);
    }
    ASSERT_EQ(loops_of(m), 2u);  // the outer square and the crack

    const SeamRepairReport r = repair_seam(m, 48, 1e-3);
    EXPECT_EQ(r.vertices_welded, 1u);
    const MeshCheck c = check_mesh(to_triangle_mesh(m));
    EXPECT_EQ(c.boundary_loops, 1u);
    EXPECT_EQ(c.non_manifold_edges, 0u);
    EXPECT_EQ(c.non_manifold_vertices, 0u);
    EXPECT_EQ(c.faces, 32u);
    EXPECT_EQ(c.inconsistent_orientation_edges, 0u);
}

/// A w x h grid of unit cells from the origin in the xy plane, counter-clockwise from +z; vertex
/// (i, j) is at index j * (w + 1) + i.
TriangleMesh rectangle(std::uint32_t w, std::uint32_t h) {
    TriangleMesh m;
    for (std::uint32_t j = 0; j <= h; ++j)
        for (std::uint32_t i = 0; i <= w; ++i) m.positions.push_back(Vec3{double(i), double(j), 0});
    const auto at = [&](std::uint32_t i, std::uint32_t j) { return Index(j * (w + 1) + i); };
    for (std::uint32_t j = 0; j < h; ++j)
        for (std::uint32_t i = 0; i < w; ++i) {
            m.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
            m.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
        }
    return m;
}

TEST(RepairJoin, NotchBetweenTwoScansIsClosedWithNewFacesOnly) {
    // Two 4 x 8 sheets side by side: "left" on x in [0, 4], "right" on [4, 8]. Along x = 4 they are
    // zipped (share vertices) from y = 4 up; below it right's border is moved 0.4 away (its first
    // column of samples at x = 4.4), a notch four cells deep whose sides belong to different scans,
    // with its tip at (4, 4). Neither sheet overlaps the other.
    TriangleMesh right = rectangle(4, 8);
    for (Vec3& p : right.positions) p.x += 4;
    for (std::uint32_t j = 0; j < 4; ++j) right.positions[j * 5].x = 4.4;
    ZipMesh m = build_zip_mesh({scan_of(rectangle(4, 8), "left"), scan_of(right, "right")});
    const Index right_first = 5 * 9;
    std::vector<Index> faces;
    for (Index f = 0; f < m.face_count(); ++f)
        if (m.face_scan[f] == 1) faces.push_back(f);
    for (Index f : faces) {
        Triangle t = m.triangles[f];
        bool zipped = false;
        for (Index& x : t) {
            const Index local = x - right_first;
            if (local % 5 == 0 && local / 5 >= 4) {  // right's (0, j >= 4) is left's (4, j)
                x = (local / 5) * 5 + 4;
                zipped = true;
            }
        }
        if (!zipped) continue;
        m.remove_face(f);
        m.add_face(t, 1, false);
    }
    const std::vector<Vec3> before = m.positions;
    const MeshCheck notched = check_mesh(to_triangle_mesh(m));
    ASSERT_EQ(notched.boundary_loops, 1u);
    ASSERT_EQ(notched.boundary_edges, 32u + 8u);  // the outer square but the notch's mouth, its two sides

    SeamRepairReport r;
    const std::size_t added = join_parallel_borders(m, 1.0, r);
    EXPECT_EQ(r.borders_joined, 1u);
    // The notch's four edges a side and its mouth bound a 9-gon: seven faces, the last of them at the
    // tip, across the last edge of each side.
    EXPECT_EQ(added, 7u);
    EXPECT_EQ(r.join_triangles, 7u);
    const MeshCheck c = check_mesh(to_triangle_mesh(m));
    EXPECT_EQ(c.boundary_loops, 1u);
    EXPECT_EQ(c.boundary_edges, 33u);  // the outer border, now across the notch's mouth
    EXPECT_EQ(c.non_manifold_edges, 0u);
    EXPECT_EQ(c.non_manifold_vertices, 0u);
    EXPECT_EQ(c.degenerate_faces, 0u);
    EXPECT_EQ(c.inconsistent_orientation_edges, 0u);
    EXPECT_EQ(c.faces, 2u * 64u + 7u);
    EXPECT_TRUE(m.positions == before);  // new faces only: no vertex moved, none made
    // Nothing is left to join: a second pass adds nothing.
    EXPECT_EQ(join_parallel_borders(m, 1.0, r), 0u);
}

TEST(RepairJoin, NotchWiderThanTheGapIsLeftOpen) {
    TriangleMesh right = rectangle(4, 8);
    for (Vec3& p : right.positions) p.x += 5.5;  // 1.5 away from left, nothing zipped
    ZipMesh m = build_zip_mesh({scan_of(rectangle(4, 8), "left"), scan_of(right, "right")});
    SeamRepairReport r;
    EXPECT_EQ(join_parallel_borders(m, 1.0, r), 0u);
    EXPECT_EQ(check_mesh(to_triangle_mesh(m)).connected_components, 2u);
}

TEST(Untangle, SeamFanPushedThroughTheOtherSheetIsRemadeWithoutANewHole) {
    // Sheet A: 6 x 6 cells at z = 0 (input faces). Sheet B: 5 x 5 cells 0.05 above it, all seam
    // faces, with a vertex in its middle (made) pushed 0.2 below A: its fan pierces A.
    ZipMesh m = build_zip_mesh({scan_of(grid(6, {0, 0, 0}), "A"), scan_of(grid(5, {0.5, 0.5, 0.05}), "B")});
    mark_seam(m, 1);
    const Index middle = 49 + 2 * 6 + 2;  // B's vertex (2,2), after A's 49 vertices
    m.vertex_original[middle] = 0;
    m.positions[middle].z = -0.2;
    ASSERT_GT(seam_crossings(m).size(), 0u);
    ASSERT_EQ(loops_of(m), 2u);

    SeamRepairReport r;
    const std::size_t found = untangle_seam(m, 48, r);
    EXPECT_GT(found, 0u);
    EXPECT_GT(r.faces_untangled, 0u);
    // The fan's own corners are inside the removed region (the hole's rim is one ring further out):
    // they are reported, and the patch does not use them.
    EXPECT_LE(r.samples_dropped, 6u);
    EXPECT_TRUE(seam_crossings(m).empty());
    const MeshCheck c = check_mesh(to_triangle_mesh(m));
    EXPECT_EQ(c.boundary_loops, 2u);  // A's border and B's border: no hole where B's fan was
    EXPECT_EQ(c.non_manifold_edges, 0u);
    EXPECT_EQ(c.inconsistent_orientation_edges, 0u);
    EXPECT_EQ(c.degenerate_faces, 0u);
    // A is untouched: only seam faces are remade when that suffices.
    std::size_t a_faces = 0;
    for (Index f = 0; f < m.face_count(); ++f) a_faces += m.alive(f) && m.face_scan[f] == 0;
    EXPECT_EQ(a_faces, 72u);
}

TEST(Untangle, LoneMadeFaceThroughASheetIsRemoved) {
    // A single seam triangle piercing A, joined to nothing: removing it leaves no hole to close.
    ZipMesh m = build_zip_mesh({scan_of(grid(4, {0, 0, 0}), "A")});
    const std::pair<Index, double> none[1] = {{0, 1.0}};
    const Index a = m.add_vertex({1.2, 1.2, -0.5}, 0, none), b = m.add_vertex({2.7, 1.4, 0.5}, 0, none),
                c = m.add_vertex({1.4, 2.7, 0.5}, 0, none);
    m.add_face({a, b, c}, 0, true);
    ASSERT_GT(seam_crossings(m).size(), 0u);
    SeamRepairReport r;
    EXPECT_GT(untangle_seam(m, 48, r), 0u);
    EXPECT_TRUE(seam_crossings(m).empty());
    EXPECT_EQ(m.alive_faces, 32u);
    EXPECT_EQ(loops_of(m), 1u);
}

TEST(Untangle, CornerThroughTheOtherSheetIsCutOffAtTheScansBorder) {
    // B's corner dips through A: every region around it reaches B's own border, so no patch closes
    // the loop the removal opens (it runs on along B's border, and a patch of all of it would fold
    // over B). The region is remade to end at that border instead: the stretch the removal opened is
    // closed by a patch whose last edge is B's new border, and the dipping corner is left out.
    ZipMesh m = build_zip_mesh({scan_of(grid(6, {0, 0, 0}), "A"), scan_of(grid(3, {1.5, 1.5, 0.05}), "B")});
    mark_seam(m, 1);
    const Index corner = 49;  // B's corner (0,0)
    m.vertex_original[corner] = 0;
    m.positions[corner].z = -0.3;
    ASSERT_GT(seam_crossings(m).size(), 0u);
    SeamRepairReport r;
    EXPECT_GT(untangle_seam(m, 48, r), 0u);
    EXPECT_GT(r.faces_untangled, 0u);
    EXPECT_TRUE(seam_crossings(m).empty());
    bool corner_used = false;
    m.for_each_face_of_vertex(corner, [&](Index) { corner_used = true; });
    EXPECT_FALSE(corner_used);
    const MeshCheck c = check_mesh(to_triangle_mesh(m));
    EXPECT_EQ(c.boundary_loops, 2u);  // A's border and B's (cut) border: no hole
    EXPECT_EQ(c.non_manifold_edges, 0u);
    EXPECT_EQ(c.non_manifold_vertices, 0u);
    EXPECT_EQ(c.inconsistent_orientation_edges, 0u);
    EXPECT_EQ(c.degenerate_faces, 0u);
    // Only the corner's neighbourhood is cut: most of B's 9 unit cells stay, none doubled.
    double b_area = 0;
    for (Index f = 0; f < m.face_count(); ++f)
        if (m.alive(f) && m.face_scan[f] == 1) b_area += m.face_area(f);
    EXPECT_GT(b_area, 6.0);
    EXPECT_LT(b_area, 9.0);
}

TEST(Untangle, FanTouchingTheSurfaceAtOnePointIsRemoved) {
    // A face with a corner of its own at exactly the position of A's vertex (2,2), hanging below A:
    // the surface touches itself at that point (what a split bowtie leaves). The vertex with the
    // bigger fan keeps it; the other fan goes, and nothing else changes.
    ZipMesh m = build_zip_mesh({scan_of(grid(4, {0, 0, 0}), "A")});
    const Index centre = 2 * 5 + 2;
    const std::pair<Index, double> same[1] = {{centre, 1.0}};
    const Index copy = m.add_vertex(m.positions[centre], 0, same), b = m.add_vertex({2.5, 2, -1}, 0, same),
                c = m.add_vertex({2, 2.5, -1}, 0, same);
    const Index hanging = m.add_face({copy, b, c}, 0, false);
    ASSERT_TRUE(seam_crossings(m).empty());  // it touches, it does not cross
    SeamRepairReport r;
    untangle_seam(m, 48, r);
    EXPECT_FALSE(m.alive(hanging));
    EXPECT_EQ(r.fans_removed, 1u);
    EXPECT_EQ(m.alive_faces, 32u);
    EXPECT_EQ(loops_of(m), 1u);
}

TEST(RemoveDuplicateFaces, PillowOfTwoMadeFacesGoesAndTheSheetStays) {
    ZipMesh m = build_zip_mesh({scan_of(grid(2, {0, 0, 0}), "A")});
    const std::pair<Index, double> none[1] = {{0, 1.0}};
    const Index a = m.add_vertex({5, 5, 0}, 0, none), b = m.add_vertex({6, 5, 0}, 0, none),
                c = m.add_vertex({5, 6, 0}, 0, none);
    m.add_face({a, b, c}, 0, true);
    m.add_face({a, c, b}, 0, true);
    EXPECT_EQ(remove_duplicate_faces(m), 2u);
    EXPECT_EQ(m.alive_faces, 8u);
    EXPECT_EQ(check_mesh(to_triangle_mesh(m)).duplicate_faces, 0u);
}

TEST(RelaxMadeVertices, VertexNextToACornerSlidesOffItsSliversAndSamplesStay) {
    ZipMesh m = build_zip_mesh({scan_of(grid(4, {0, 0, 0}), "plane")});
    // Refinement's vertex on the diagonal (1,1)-(2,2), 2 % of the way from (1,1): four slivers.
    const Index u = 1 * 5 + 1, v = 2 * 5 + 2;
    const std::array<std::pair<Index, double>, 2> blend{{{u, 0.98}, {v, 0.02}}};
    const Index w = m.add_vertex(0.98 * m.positions[u] + 0.02 * m.positions[v], 0, blend);
    for (Index f : m.edge_faces(u, v)) {
        Triangle t = m.triangles[f];
        while (!((t[0] == u && t[1] == v) || (t[0] == v && t[1] == u))) t = {t[1], t[2], t[0]};
        m.remove_face(f);
        m.add_face({t[0], w, t[2]}, 0, true);
        m.add_face({w, t[1], t[2]}, 0, true);
    }
    const std::vector<Vec3> samples(m.positions.begin(), m.positions.begin() + 25);
    const auto worst_at_w = [&] {
        double smallest = 180;
        m.for_each_face_of_vertex(w, [&](Index f) {
            const Triangle& t = m.triangles[f];
            for (int j = 0; j < 3; ++j) {
                const Vec3 a = m.positions[t[(j + 1) % 3]] - m.positions[t[j]],
                           b = m.positions[t[(j + 2) % 3]] - m.positions[t[j]];
                smallest = std::min(smallest, std::atan2(norm(cross(a, b)), dot(a, b)) * 57.29577951308232);
            }
        });
        return smallest;
    };
    const double before = worst_at_w();
    ASSERT_LT(before, 5.0);
    EXPECT_GT(relax_made_vertices(m, 0.3, 5), 0u);
    EXPECT_GT(worst_at_w(), 15.0);
    EXPECT_EQ(m.positions[w].z, 0.0);  // in the plane it lay in
    for (Index s = 0; s < 25; ++s) EXPECT_EQ(m.positions[s], samples[s]) << "sample " << s;
    const MeshCheck c = check_mesh(to_triangle_mesh(m));
    EXPECT_EQ(c.inconsistent_orientation_edges, 0u);
    EXPECT_EQ(c.degenerate_faces, 0u);
}

/// Reverses the corners of face f (what a cut or patch that read the side wrongly makes).
void reverse_face(ZipMesh& m, Index f) { std::swap(m.triangles[f][1], m.triangles[f][2]); }

std::size_t inconsistent_edges(const ZipMesh& m) {
    return check_mesh(to_triangle_mesh(m)).inconsistent_orientation_edges;
}

TEST(OrientSeamFaces, ReversedSeamFaceAndReversedPairAreTurnedBack) {
    ZipMesh m = build_zip_mesh({scan_of(grid(6, {0, 0, 0}), "plane")});
    mark_seam(m, 0);
    // Face 0 of cell (1,1) alone, and both faces of cell (4,3) (a pair that agree with each other).
    const Index single = 2 * (1 * 6 + 1), pair = 2 * (3 * 6 + 4);
    const std::vector<Triangle> before(m.triangles.begin(), m.triangles.end());
    reverse_face(m, single);
    reverse_face(m, pair);
    reverse_face(m, pair + 1);
    ASSERT_EQ(inconsistent_edges(m), 3u + 4u);

    EXPECT_EQ(orient_seam_faces(m, 64), 3u);
    EXPECT_EQ(inconsistent_edges(m), 0u);
    for (Index f = 0; f < m.face_count(); ++f) {
        // The same corners in the same cyclic order as the grid had them: the same faces.
        Triangle t = m.triangles[f];
        std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
        Triangle u = before[f];
        std::rotate(u.begin(), std::min_element(u.begin(), u.end()), u.end());
        EXPECT_EQ(t, u) << "face " << f;
    }
}

TEST(OrientSeamFaces, InputFacesAndLargeGroupsKeepTheirSide) {
    ZipMesh m = build_zip_mesh({scan_of(grid(6, {0, 0, 0}), "plane")});
    // A reversed input face inside a ring of seam faces: the ring agrees with the input faces around
    // it, and an input face is never reversed, so nothing changes.
    const Index input = 2 * (2 * 6 + 2);
    for (Index f = 0; f < m.face_count(); ++f) {
        const Index i = (f / 2) % 6, j = (f / 2) / 6;
        m.face_seam[f] = i >= 1 && i <= 3 && j >= 1 && j <= 3 && f != input;
    }
    reverse_face(m, input);
    ASSERT_EQ(inconsistent_edges(m), 3u);
    EXPECT_EQ(orient_seam_faces(m, 64), 0u);
    EXPECT_EQ(inconsistent_edges(m), 3u);

    // The left three columns of cells reversed: a sheet of 36 faces that only its border with the
    // other half disputes. With a cap below its size it keeps its side; with a cap above, it turns.
    ZipMesh half = build_zip_mesh({scan_of(grid(6, {0, 0, 0}), "plane")});
    mark_seam(half, 0);
    for (Index f = 0; f < half.face_count(); ++f)
        if ((f / 2) % 6 < 3) reverse_face(half, f);
    const std::size_t disputed = inconsistent_edges(half);
    ASSERT_GT(disputed, 0u);
    EXPECT_EQ(orient_seam_faces(half, 16), 0u);
    EXPECT_EQ(inconsistent_edges(half), disputed);
}

TEST(OrientSeamFaces, ReversedFaceBeyondLargeRegionsIsTurnedBack) {
    // A cap of 8 faces: the consistent sheet is met as many regions too large to turn, most of which
    // stop at a face of one grown before; a reversed face past them, in face order and in the
    // sheet, is still a region of its own that turns.
    ZipMesh m = build_zip_mesh({scan_of(grid(6, {0, 0, 0}), "plane")});
    mark_seam(m, 0);
    const Index deep = 2 * (4 * 6 + 4) + 1;
    reverse_face(m, deep);
    ASSERT_EQ(inconsistent_edges(m), 3u);
    EXPECT_EQ(orient_seam_faces(m, 8), 1u);
    EXPECT_EQ(inconsistent_edges(m), 0u);
}

/// The fans of v's alive faces (faces in one fan when they share an edge at v), counted afresh.
std::size_t fan_count(const ZipMesh& m, Index v) {
    std::vector<Index> faces;
    m.for_each_face_of_vertex(v, [&](Index f) { faces.push_back(f); });
    std::vector<std::size_t> fan(faces.size());
    std::iota(fan.begin(), fan.end(), 0);
    // Relabel until no two faces that share an edge at v have different labels.
    for (bool changed = true; changed;) {
        changed = false;
        for (std::size_t i = 0; i < faces.size(); ++i)
            for (std::size_t k = 0; k < faces.size(); ++k) {
                int shared = 0;
                for (Index x : m.triangles[faces[i]])
                    for (Index y : m.triangles[faces[k]]) shared += x == y;
                if (shared >= 2 && fan[k] > fan[i]) {
                    fan[k] = fan[i];
                    changed = true;
                }
            }
    }
    std::sort(fan.begin(), fan.end());
    return static_cast<std::size_t>(std::unique(fan.begin(), fan.end()) - fan.begin());
}

/// The journal's promise: every vertex fix_vertices would skip has at most one fan.
void expect_journal_complete(const ZipMesh& m) {
    for (Index v = 0; v < m.vertex_count(); ++v) {
        if (!m.fans_changed[v]) {
            EXPECT_LE(fan_count(m, v), 1u) << "vertex " << v << " is left out";
        }
    }
}

/// A plane grid (vertices already checked) and, added to it face by face, a vertex v with a fan of
/// three input faces and a second fan of two seam faces (v a u), (v u b), whose other corner u has
/// one more face on each side, (u a x) and (b u y): one fan around u while the seam fan is there,
/// two once fix_vertices removes it. u is made before v when `u_first`.
ZipMesh cascade(bool u_first, Index& v, Index& u) {
    ZipMesh m = build_zip_mesh({scan_of(grid(3, {0, 0, 0}), "plane")});
    std::fill(m.fans_changed.begin(), m.fans_changed.end(), 0);
    const auto vertex = [&](double x, double y) { return m.add_vertex({x, y, 0}, 0, {}); };
    u = u_first ? vertex(10, 0) : kInvalidIndex;
    v = vertex(5, 0);
    if (!u_first) u = vertex(10, 0);
    const Index a = vertex(7, 2), b = vertex(7, -2), x = vertex(12, 2), y = vertex(12, -2);
    const Index p = vertex(4, 1), q = vertex(3, 0), r = vertex(4, -1), s = vertex(5, -2);
    m.add_face({v, p, q}, 0, false);
    m.add_face({v, q, r}, 0, false);
    m.add_face({v, r, s}, 0, false);
    m.add_face({v, a, u}, 0, true);
    m.add_face({v, u, b}, 0, true);
    m.add_face({u, a, x}, 0, false);
    m.add_face({b, u, y}, 0, false);
    return m;
}

/// fix_vertices as it was before the journal: every vertex looked at.
void fix_all_vertices(ZipMesh& m, std::size_t max_removable, SeamRepairReport& report) {
    std::fill(m.fans_changed.begin(), m.fans_changed.end(), 1);
    fix_vertices(m, max_removable, report);
}

void expect_same_mesh(const ZipMesh& a, const ZipMesh& b) {
    EXPECT_EQ(a.positions.size(), b.positions.size());
    EXPECT_EQ(a.triangles, b.triangles);
    EXPECT_EQ(a.face_alive, b.face_alive);
}

TEST(FixVertices, JournalPassVisitsAFanARemovalSplitsAboveInThePassAndBelowInTheNext) {
    for (const bool u_first : {false, true}) {
        SCOPED_TRACE(u_first ? "u below v" : "u above v");
        Index v = 0, u = 0;
        ZipMesh m = cascade(u_first, v, u);
        ZipMesh full = cascade(u_first, v, u);
        ASSERT_EQ(fan_count(m, v), 2u);
        ASSERT_EQ(fan_count(m, u), 1u);
        expect_journal_complete(m);

        SeamRepairReport journal_report, full_report;
        fix_vertices(m, 6, journal_report);
        fix_all_vertices(full, 6, full_report);
        expect_same_mesh(m, full);
        expect_journal_complete(m);
        EXPECT_EQ(journal_report.fans_removed, 1u);
        EXPECT_EQ(full_report.fans_removed, 1u);
        EXPECT_EQ(fan_count(m, v), 1u);
        // u lost the seam fan between its two faces: a vertex above v is split in the same pass, one
        // below it only in the next (as the pass over all vertices in ascending order does).
        EXPECT_EQ(journal_report.vertices_split, u_first ? 0u : 1u);
        EXPECT_EQ(full_report.vertices_split, journal_report.vertices_split);
        EXPECT_EQ(fan_count(m, u), u_first ? 2u : 1u);

        fix_vertices(m, 6, journal_report);
        fix_all_vertices(full, 6, full_report);
        expect_same_mesh(m, full);
        expect_journal_complete(m);
        EXPECT_EQ(journal_report.vertices_split, 1u);
        EXPECT_EQ(full_report.vertices_split, 1u);
        for (Index w = 0; w < m.vertex_count(); ++w) EXPECT_LE(fan_count(m, w), 1u) << "vertex " << w;
        // The grid's vertices, untouched, never entered the journal.
        for (Index w = 0; w < 16; ++w) EXPECT_EQ(m.fans_changed[w], 0) << "vertex " << w;
    }
}

/// seam_holes as plainly as it is specified: the border edges (one alive face) of the alive faces
/// with a corner in the band (a seam face's corner or a made vertex), in face order, start the walks
/// along next_on_border unless walked before; the loops of 3..max_edges edges that touch the seam.
std::vector<std::vector<Index>> plain_seam_holes(const ZipMesh& m, std::size_t max_edges) {
    std::vector<std::uint8_t> band(m.vertex_count(), 0);
    for (Index f = 0; f < m.face_count(); ++f)
        if (m.alive(f) && m.face_seam[f])
            for (Index v : m.triangles[f]) band[v] = 1;
    for (Index v = 0; v < m.vertex_count(); ++v)
        if (!m.vertex_original[v]) band[v] = 1;
    std::vector<std::pair<Index, Index>> starts;
    for (Index f = 0; f < m.face_count(); ++f) {
        const Triangle& t = m.triangles[f];
        if (!m.alive(f) || !(band[t[0]] || band[t[1]] || band[t[2]])) continue;
        for (int j = 0; j < 3; ++j)
            if (m.is_border_edge(t[j], t[(j + 1) % 3])) starts.emplace_back(t[j], t[(j + 1) % 3]);
    }
    const auto touches_seam = [&](const std::vector<Index>& loop) {
        for (Index v : loop) {
            bool seam = !m.vertex_original[v];
            m.for_each_face_of_vertex(v, [&](Index f) { seam |= m.face_seam[f] != 0; });
            if (seam) return true;
        }
        return false;
    };
    std::set<std::pair<Index, Index>> walked;
    std::vector<std::vector<Index>> loops;
    for (const auto& [a, b] : starts) {
        if (!walked.insert({a, b}).second) continue;
        std::vector<Index> loop{a};
        bool ok = true;
        for (Index prev = a, v = b; v != a;) {
            if (loop.size() > max_edges || std::find(loop.begin(), loop.end(), v) != loop.end()) {
                ok = false;
                break;
            }
            loop.push_back(v);
            const Index next = next_on_border(m, v, prev);
            if (next == kInvalidIndex) {
                ok = false;
                break;
            }
            walked.insert({v, next});
            prev = v;
            v = next;
        }
        if (ok && loop.size() >= 3 && touches_seam(loop)) loops.push_back(loop);
    }
    return loops;
}

TEST(SeamHoles, SameLoopsFromTheSameStartsAsThePlainWalkOnGridsWithRandomHoles) {
    // A grid whose cell columns 5..7 are the seam band, one made vertex splitting a face beside it,
    // and a sixth of the faces removed at random: holes inside the band, beside it (border edges of
    // band faces with no end in the band), across the grid's own border, pinches where two holes meet
    // at a vertex, and loops too long to be holes.
    constexpr std::uint32_t n = 16;
    std::size_t holes = 0, pinches = 0;
    for (std::uint32_t seed = 1; seed <= 30; ++seed) {
        ZipMesh m = build_zip_mesh({scan_of(grid(n, {0, 0, 0}), "a")});
        for (Index f = 0; f < m.face_count(); ++f)
            if (const std::uint32_t column = (f / 2) % n; column >= 5 && column <= 7) m.face_seam[f] = 1;
        const Index split = 2 * (3 * n + 9);  // a face of cell (9, 3), outside the band
        const Triangle t = m.triangles[split];
        const std::pair<Index, double> blend[3] = {{t[0], 1.0 / 3}, {t[1], 1.0 / 3}, {t[2], 1.0 / 3}};
        const Index c =
            m.add_vertex((m.positions[t[0]] + m.positions[t[1]] + m.positions[t[2]]) / 3.0, 0, blend);
        m.remove_face(split);
        for (int j = 0; j < 3; ++j) m.add_face({t[j], t[(j + 1) % 3], c}, 0, true);
        std::mt19937 random(seed);
        for (Index f = 0; f < m.face_count(); ++f)
            if (random() % 6 == 0) m.remove_face(f);
        for (std::size_t max_edges : {4, 12, 48}) {
            const std::vector<std::vector<Index>> expected = plain_seam_holes(m, max_edges);
            EXPECT_EQ(seam_holes(m, max_edges), expected) << "seed " << seed << ", max_edges " << max_edges;
            holes += expected.size();
        }
        for (Index v = 0; v < m.vertex_count(); ++v) {
            std::size_t border = 0;
            m.for_each_face_of_vertex(v, [&](Index f) {
                const Triangle& u = m.triangles[f];
                for (int j = 0; j < 3; ++j)
                    if (u[j] == v) border += m.is_border_edge(v, u[(j + 1) % 3]);
            });
            pinches += border >= 2;
        }
    }
    // The cases above occur: holes found, and pinches among the vertices.
    EXPECT_GT(holes, 30u);
    EXPECT_GT(pinches, 30u);
}

}  // namespace
}  // namespace meshzipper::zip
