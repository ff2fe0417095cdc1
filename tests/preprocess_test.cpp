// Preprocessing of raw triangulations: after it, check_mesh finds a manifold, clean mesh.
#include "pipeline/preprocess.h"

#include <meshzipper/validation.h>

#include <gtest/gtest.h>

#include <algorithm>

namespace meshzipper {
namespace {

// An (nx+1) x (ny+1) grid of unit spacing in z = 0, starting at `origin`, appended to mesh.
void add_grid(TriangleMesh& m, int nx, int ny, Vec3 origin = {}) {
    const auto base = static_cast<Index>(m.positions.size());
    for (int j = 0; j <= ny; ++j)
        for (int i = 0; i <= nx; ++i) m.positions.push_back(origin + Vec3{double(i), double(j), 0});
    const auto id = [&](int i, int j) { return base + static_cast<Index>(j * (nx + 1) + i); };
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
            m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
            m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
        }
}

/// A 4 x 4 grid with the two diagonal cells (1, 1) and (2, 2) removed: two fans meet at vertex (2, 2).
TriangleMesh grid_with_bowtie() {
    TriangleMesh m;
    add_grid(m, 4, 4);
    std::vector<bool> keep(m.triangles.size(), true);
    const auto cell = [](int i, int j) { return static_cast<std::size_t>(2 * (j * 4 + i)); };
    for (auto c : {cell(1, 1), cell(2, 2)}) keep[c] = keep[c + 1] = false;
    filter_faces(m, keep);
    return m;
}

PreprocessParams keep_small() {
    PreprocessParams p;
    p.min_component_faces = 0;
    return p;
}

TEST(Preprocess, CleanGridIsUntouched) {
    TriangleMesh m;
    add_grid(m, 8, 8);
    const TriangleMesh before = m;
    PreprocessReport r;
    zip::preprocess_mesh(m, {}, r);
    EXPECT_EQ(m.triangles, before.triangles);
    EXPECT_EQ(m.positions, before.positions);
    EXPECT_EQ(r.split_vertices + r.removed_nonmanifold_edge_faces + r.removed_small_component_faces +
                  r.removed_degenerate_faces + r.removed_duplicate_faces + r.removed_isolated_vertices,
              0u);
}

TEST(Preprocess, SplitsBowtieAndCopiesVertexData) {
    // Two triangles meeting only at vertex 0: the raw grid's diagonal-cell bowtie.
    TriangleMesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}};
    m.triangles = {{0, 1, 2}, {0, 3, 4}};
    m.vertex_scan = {7, 7, 7, 7, 7};
    add_property(m.vertex_properties, "confidence", ScalarType::Float32, 5, 0.5).values[0] = 0.25;
    ASSERT_EQ(check_mesh(m).non_manifold_vertices, 1u);

    PreprocessReport r;
    zip::preprocess_mesh(m, keep_small(), r);
    EXPECT_EQ(r.split_vertices, 1u);
    ASSERT_EQ(m.positions.size(), 6u);
    EXPECT_EQ(m.positions[5], m.positions[0]);
    EXPECT_EQ(m.vertex_scan[5], 7u);
    EXPECT_EQ(find_property(m.vertex_properties, "confidence")->values[5], 0.25);
    EXPECT_EQ(m.triangles[0], (Triangle{0, 1, 2}));  // the first fan keeps the vertex
    EXPECT_EQ(m.triangles[1], (Triangle{5, 3, 4}));
    const MeshCheck c = check_mesh(m);
    EXPECT_EQ(c.non_manifold_vertices, 0u);
    EXPECT_TRUE(c.is_clean());
}

TEST(Preprocess, SplitsGridBowtie) {
    // A grid with two diagonal cells removed around vertex (2,2): two fans meet there.
    TriangleMesh m = grid_with_bowtie();
    const std::size_t bowties = check_mesh(m).non_manifold_vertices;
    ASSERT_GE(bowties, 1u);
    PreprocessReport r;
    PreprocessParams p = keep_small();
    p.fill_bowtie_wedges = false;
    zip::preprocess_mesh(m, p, r);
    EXPECT_EQ(r.split_vertices, bowties);
    EXPECT_EQ(r.bowtie_wedges_filled, 0u);
    EXPECT_TRUE(check_mesh(m).is_clean());
    EXPECT_EQ(m.triangles.size(), 32u - 4u);
}

TEST(Preprocess, FillsGridBowtieWedgeInsteadOfSplitting) {
    // The same grid bowtie: the two fans leave two right-angled wedges, and one triangle closes one of
    // them in the grid's plane. The vertex becomes one fan, no sample moves, no vertex is added.
    TriangleMesh m = grid_with_bowtie();
    const std::vector<Vec3> positions = m.positions;
    ASSERT_EQ(check_mesh(m).non_manifold_vertices, 1u);
    PreprocessReport r;
    zip::preprocess_mesh(m, keep_small(), r);
    EXPECT_EQ(r.bowtie_wedges_filled, 1u);
    EXPECT_EQ(r.split_vertices, 0u);
    EXPECT_EQ(m.positions, positions);
    ASSERT_EQ(m.triangles.size(), 32u - 4u + 1u);
    const MeshCheck c = check_mesh(m);
    EXPECT_TRUE(c.is_clean());
    EXPECT_EQ(c.non_manifold_vertices, 0u);
    EXPECT_EQ(c.inconsistent_orientation_edges, 0u);
    // The new face uses the bowtie vertex (2, 2) and lies in the grid's plane, facing as the grid does.
    const Triangle& t = m.triangles.back();
    EXPECT_NE(std::find(t.begin(), t.end(), Index(2 * 5 + 2)), t.end());
    const Vec3 n = cross(m.positions[t[1]] - m.positions[t[0]], m.positions[t[2]] - m.positions[t[0]]);
    EXPECT_GT(n.z, 0);
    EXPECT_EQ(n.x, 0);
    EXPECT_EQ(n.y, 0);
}

TEST(Preprocess, SplitsBowtieWhoseWedgesEndAtBowties) {
    // Four cells of a 3 x 3 grid that touch only at corners: (0,0), (1,1), (2,0), (0,2). Vertex (1,1)
    // is a bowtie whose two wedges both end at another bowtie, (2,1) or (1,2): a run of pinches one
    // triangle does not mend, so it is split. (2,1) closes its wedge towards cell (2,1); (1,2) then
    // finds its wedges end at a corner just used or at (1,1), and is split too.
    TriangleMesh m;
    add_grid(m, 3, 3);
    std::vector<bool> keep(m.triangles.size(), false);
    const auto cell = [](int i, int j) { return static_cast<std::size_t>(2 * (j * 3 + i)); };
    for (auto c : {cell(0, 0), cell(1, 1), cell(2, 0), cell(0, 2)}) keep[c] = keep[c + 1] = true;
    filter_faces(m, keep);
    ASSERT_EQ(check_mesh(m).non_manifold_vertices, 3u);
    PreprocessReport r;
    zip::preprocess_mesh(m, keep_small(), r);
    EXPECT_EQ(r.bowtie_wedges_filled, 1u);
    EXPECT_EQ(r.split_vertices, 2u);
    ASSERT_EQ(m.triangles.size(), 9u);
    const Triangle& t = m.triangles.back();
    const auto id = [](int i, int j) { return static_cast<Index>(j * 4 + i); };
    for (Index v : {id(2, 1), id(2, 2), id(3, 1)}) EXPECT_NE(std::find(t.begin(), t.end(), v), t.end()) << v;
    EXPECT_TRUE(check_mesh(m).is_clean());
}

TEST(Preprocess, SplitsBowtieWhoseWedgeWouldFold) {
    // Two fans meeting at vertex 0 at a right angle (one in z = 0, one in x = 0): a triangle between
    // them would continue neither, so the vertex is split.
    TriangleMesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, -1, 0}, {0, -1, -1}, {0, 0, -1}};
    m.triangles = {{0, 1, 2}, {0, 3, 4}, {0, 4, 5}};
    PreprocessReport r;
    zip::preprocess_mesh(m, keep_small(), r);
    EXPECT_EQ(r.bowtie_wedges_filled, 0u);
    EXPECT_EQ(r.split_vertices, 1u);
    EXPECT_EQ(m.triangles.size(), 3u);
    EXPECT_TRUE(check_mesh(m).is_clean());
}

TEST(Preprocess, DropsSmallComponent) {
    TriangleMesh m;
    add_grid(m, 6, 6);              // 72 faces
    add_grid(m, 1, 1, {20, 0, 0});  // 2 faces
    const auto b = static_cast<Index>(m.positions.size());
    m.positions.push_back({30, 0, 0});
    m.positions.push_back({31, 0, 0});
    m.positions.push_back({31, 1, 0});
    m.positions.push_back({30, 1, 0});
    m.positions.push_back({29, 1, 0});
    m.triangles.push_back({b, b + 1, b + 2});  // a 3-face fan: one more component
    m.triangles.push_back({b, b + 2, b + 3});
    m.triangles.push_back({b, b + 3, b + 4});
    PreprocessReport r;
    PreprocessParams p;
    p.min_component_faces = 50;
    zip::preprocess_mesh(m, p, r);
    EXPECT_EQ(m.triangles.size(), 72u);
    EXPECT_EQ(r.removed_small_components, 2u);
    EXPECT_EQ(r.removed_small_component_faces, 5u);
    EXPECT_EQ(r.removed_isolated_vertices, 9u);  // left in the mesh, counted
    EXPECT_EQ(check_mesh(m).connected_components, 1u);
}

TEST(Preprocess, FixesNonManifoldEdgeKeepingConsistentPair) {
    TriangleMesh m;
    add_grid(m, 4, 4);
    // Interior edge (1,1)-(2,2) = vertices 6-12 has two faces: 10 runs 12 -> 6, 11 runs 6 -> 12.
    // A fin that also runs 6 -> 12 makes it non-manifold; 10 and 11 are the consistent pair.
    const auto apex = static_cast<Index>(m.positions.size());
    m.positions.push_back({1.5, 1.5, 1.0});
    m.triangles.push_back({6, 12, apex});
    ASSERT_EQ(check_mesh(m).non_manifold_edges, 1u);
    PreprocessReport r;
    zip::preprocess_mesh(m, keep_small(), r);
    EXPECT_EQ(r.removed_nonmanifold_edge_faces, 1u);
    EXPECT_EQ(m.triangles.size(), 32u);  // the fin went: it is the one that breaks orientation
    const MeshCheck c = check_mesh(m);
    EXPECT_TRUE(c.is_clean());
    EXPECT_EQ(c.inconsistent_orientation_edges, 0u);
}

TEST(Preprocess, RemovesDegenerateAndDuplicateFaces) {
    TriangleMesh m;
    add_grid(m, 3, 3);                   // 18 faces
    m.triangles.push_back({0, 0, 1});    // repeated index
    m.positions.push_back({0.5, 0, 0});  // collinear with vertices 0 and 1
    m.triangles.push_back({0, 1, static_cast<Index>(m.positions.size() - 1)});
    m.triangles.push_back(m.triangles[3]);                                             // exact duplicate
    m.triangles.push_back({m.triangles[4][2], m.triangles[4][1], m.triangles[4][0]});  // flipped duplicate
    PreprocessReport r;
    zip::preprocess_mesh(m, keep_small(), r);
    EXPECT_EQ(r.removed_degenerate_faces, 2u);
    EXPECT_EQ(r.removed_duplicate_faces, 2u);
    EXPECT_EQ(m.triangles.size(), 18u);
    EXPECT_TRUE(check_mesh(m).is_clean());
}

TEST(Preprocess, RemovesDuplicatesWithDegenerateFacesKept) {
    // With degenerate faces kept, faces with a repeated index are duplicates of each other by their
    // vertex sets too (found apart from the others, which have no edges in common with them); of
    // each set the lowest face stays.
    TriangleMesh m;
    add_grid(m, 3, 3);  // 18 faces
    m.face_scan.assign(m.triangles.size(), 0);
    const std::vector<Triangle> extra = {{0, 0, 1},
                                         {m.triangles[7][1], m.triangles[7][0], m.triangles[7][2]},
                                         {1, 0, 0},
                                         {0, 1, 1},
                                         m.triangles[7]};
    for (std::size_t i = 0; i < extra.size(); ++i) {
        m.triangles.push_back(extra[i]);
        m.face_scan.push_back(static_cast<Index>(i + 1));
    }
    PreprocessParams p = keep_small();
    p.remove_degenerate_faces = false;
    PreprocessReport r;
    zip::preprocess_mesh(m, p, r);
    EXPECT_EQ(r.removed_degenerate_faces, 0u);
    EXPECT_EQ(r.removed_duplicate_faces, 3u);  // {1, 0, 0}, and the two copies of face 7
    ASSERT_EQ(m.triangles.size(), 20u);
    EXPECT_EQ(m.face_scan[7], 0u);  // face 7 itself stays
    EXPECT_EQ(m.triangles[18], (Triangle{0, 0, 1}));
    EXPECT_EQ(m.triangles[19], (Triangle{0, 1, 1}));
}

TEST(Preprocess, KeepsFacePropertiesAligned) {
    TriangleMesh m;
    add_grid(m, 2, 2);  // 8 faces
    m.face_scan.assign(m.triangles.size(), 3);
    m.triangles.push_back({0, 0, 1});
    m.face_scan.push_back(99);
    PreprocessReport r;
    zip::preprocess_mesh(m, keep_small(), r);
    ASSERT_EQ(m.face_scan.size(), m.triangles.size());
    EXPECT_TRUE(std::all_of(m.face_scan.begin(), m.face_scan.end(), [](Index s) { return s == 3; }));
}

TEST(Preprocess, ScansAccumulateOneReport) {
    std::vector<Scan> scans(2);
    for (Scan& s : scans) {
        add_grid(s.mesh, 10, 10);
        add_grid(s.mesh, 1, 1, {50, 0, 0});
    }
    const PreprocessReport r = zip::preprocess_scans(scans, {});
    EXPECT_EQ(r.removed_small_components, 2u);
    EXPECT_EQ(r.removed_small_component_faces, 4u);
    for (const Scan& s : scans) EXPECT_EQ(s.mesh.triangles.size(), 200u);
}

}  // namespace
}  // namespace meshzipper
