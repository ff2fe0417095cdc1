// Clipping (Marras et al. 2010, §2.2; src/clipping/refine.cpp and retriangulate.cpp): one fixture
// per refinement case of §2.2.1 and per retriangulation case of §2.2.2, named after the case, plus
// invariants of a whole clipping step.
#include "cleaning/repair.h"
#include "clipping/clipping.h"
#include "core/zip_mesh.h"
#include "spatial/face_index.h"

#include <meshzipper/validation.h>

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <iostream>
#include <tuple>

namespace meshzipper::zip {
namespace {

/// A planar grid scan z = height over [x0, x0 + nx*step] x [y0, y0 + ny*step], counter-clockwise
/// seen from +z, with a confidence property so attribute interpolation can be checked.
Scan grid_scan(const std::string& name, double x0, double y0, int nx, int ny, double step, double height,
               const std::function<bool(double, double)>& keep_cell = {}) {
    Scan s;
    s.name = name;
    s.view_direction = Vec3{0, 0, -1};
    s.transform_applied = true;
    for (int j = 0; j <= ny; ++j)
        for (int i = 0; i <= nx; ++i) s.mesh.positions.push_back({x0 + i * step, y0 + j * step, height});
    const auto id = [&](int i, int j) { return static_cast<Index>(j * (nx + 1) + i); };
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
            if (keep_cell && !keep_cell(x0 + (i + 0.5) * step, y0 + (j + 0.5) * step)) continue;
            s.mesh.triangles.push_back({id(i, j), id(i + 1, j), id(i, j + 1)});
            s.mesh.triangles.push_back({id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
        }
    PropertyArray& conf =
        add_property(s.mesh.vertex_properties, "confidence", ScalarType::Float32, s.mesh.positions.size());
    for (std::size_t v = 0; v < conf.values.size(); ++v)
        conf.values[v] = static_cast<float>(s.mesh.positions[v].x);
    return s;
}

Scan triangle_scan(const std::string& name, Vec3 a, Vec3 b, Vec3 c) {
    Scan s;
    s.name = name;
    s.transform_applied = true;
    s.mesh.positions = {a, b, c};
    s.mesh.triangles = {{0, 1, 2}};
    return s;
}

struct Pair {
    ZipMesh mesh;
    std::vector<std::uint8_t> group_b;
    std::unique_ptr<spatial::FaceIndex> b_index;
    ClipTarget target;
};

/// A is scan 0, B is scan 1; B is indexed.
Pair make_pair(const Scan& a, const Scan& b) {
    Pair p;
    p.mesh = build_zip_mesh({a, b});
    p.group_b = {0, 1};
    std::vector<Index> faces;
    for (Index f = 0; f < p.mesh.face_count(); ++f)
        if (p.mesh.face_scan[f] == 1) faces.push_back(f);
    p.b_index = std::make_unique<spatial::FaceIndex>(p.mesh, faces);
    p.target = ClipTarget{p.b_index.get(), p.group_b};
    return p;
}

ProjectionCase case_of_edge(Pair& p, Index u, Index v, double eps) {
    const Anchor au = anchor_on(p.mesh, p.target, u, eps), av = anchor_on(p.mesh, p.target, v, eps);
    return classify_edge(p.mesh, p.target, au, av);
}

// B: one big quad (two triangles) over [0,1]^2, split along the diagonal (1,0)-(0,1).
Scan coarse_quad() { return grid_scan("B", 0, 0, 1, 1, 1.0, 0.0); }

constexpr double kEps = 0.05;

TEST(RefineCase, SameFace) {
    // Both ends of A's edge lie above the lower-left triangle of B.
    Pair p =
        make_pair(triangle_scan("A", {0.1, 0.1, 0.01}, {0.3, 0.1, 0.01}, {0.1, 0.3, 0.01}), coarse_quad());
    EXPECT_EQ(case_of_edge(p, 0, 1, kEps), ProjectionCase::SameFace);
    const Refinement r = refine_border(p.mesh, {1, 0}, p.target, kEps, {});
    EXPECT_EQ(r.vertices_inserted, 0u);
    EXPECT_EQ(r.midpoint_splits, 0u);
    ASSERT_EQ(r.segments_by_face.size(), 1u);  // all three edges in the same face of B
    EXPECT_EQ(r.segments_by_face.begin()->second.size(), 3u);
}

TEST(RefineCase, AdjacentFaces) {
    // The edge from (0.2,0.2) to (0.8,0.8) crosses B's diagonal once: a vertex is made on it.
    Pair p =
        make_pair(triangle_scan("A", {0.2, 0.2, 0.01}, {0.8, 0.8, 0.01}, {0.2, 0.7, 0.01}), coarse_quad());
    EXPECT_EQ(case_of_edge(p, 0, 1, kEps), ProjectionCase::AdjacentFaces);
    const Refinement r = refine_border(p.mesh, {1, 0}, p.target, kEps, {});
    EXPECT_GE(r.vertices_inserted, 1u);
    // The new vertex lies on B's diagonal x + y = 1, at B's height, and got blended attributes.
    bool found = false;
    const PropertyArray* conf = find_property(p.mesh.vertex_properties, "confidence");
    for (const auto& [edge, verts] : r.on_edge_vertices)
        for (Index w : verts) {
            const Vec3 x = p.mesh.positions[w];
            EXPECT_NEAR(x.x + x.y, 1.0, 1e-12);
            EXPECT_NEAR(x.z, 0.0, 1e-12);
            EXPECT_EQ(p.mesh.vertex_original[w], 0);
            EXPECT_NEAR(conf->values[w], 0.0, 1e-6);  // A has no confidence: blended zeros
            found = true;
        }
    EXPECT_TRUE(found);
    // Every border edge is now associated with one face of B: the edge was split, not left.
    for (const auto& [f, segs] : r.segments_by_face)
        for (const auto& [u, v] : segs) EXPECT_EQ(case_of_edge(p, u, v, kEps), ProjectionCase::SameFace);
}

TEST(RefineCase, NonAdjacentFaces) {
    // A long edge over a fine B crosses many faces: it is split at midpoints until each piece lies in
    // one face or two adjacent faces.
    Pair p = make_pair(triangle_scan("A", {0.05, 0.23, 0.01}, {0.95, 0.27, 0.01}, {0.5, 0.9, 0.01}),
                       grid_scan("B", 0, 0, 10, 10, 0.1, 0.0));
    EXPECT_EQ(case_of_edge(p, 0, 1, kEps), ProjectionCase::NonAdjacentFaces);
    const Refinement r = refine_border(p.mesh, {1, 0}, p.target, kEps, {});
    EXPECT_GT(r.midpoint_splits, 0u);
    EXPECT_EQ(r.unassigned_edges, 0u);
    std::size_t pieces = 0;
    for (const auto& [f, segs] : r.segments_by_face) pieces += segs.size();
    EXPECT_GT(pieces, 10u);
}

TEST(RefineCase, OneEndProjects) {
    // A's edge runs from above B to beyond B's border at x = 1: it is cut where it crosses that border,
    // and the piece beyond stays a border edge of A.
    Pair p =
        make_pair(triangle_scan("A", {0.6, 0.3, 0.01}, {1.4, 0.35, 0.01}, {0.6, 0.7, 0.01}), coarse_quad());
    EXPECT_EQ(case_of_edge(p, 0, 1, kEps), ProjectionCase::OneEndProjects);
    const Refinement r = refine_border(p.mesh, {1, 0}, p.target, kEps, {});
    bool on_border = false;
    for (const auto& [edge, verts] : r.on_edge_vertices)
        for (Index w : verts)
            if (std::fabs(p.mesh.positions[w].x - 1.0) < 1e-12) on_border = true;
    EXPECT_TRUE(on_border) << "no vertex was put on B's border edge x = 1";
    EXPECT_GE(r.case_counts[static_cast<int>(ProjectionCase::OneEndProjects)], 1u);
}

TEST(RefineCase, NoEndProjects) {
    // A lies far above B (beyond eps): nothing projects, nothing changes.
    Pair p = make_pair(triangle_scan("A", {0.2, 0.2, 0.5}, {0.8, 0.2, 0.5}, {0.2, 0.8, 0.5}), coarse_quad());
    EXPECT_EQ(case_of_edge(p, 0, 1, kEps), ProjectionCase::NoEndProjects);
    const std::size_t faces_before = p.mesh.face_count();
    const Refinement r = refine_border(p.mesh, {1, 0}, p.target, kEps, {});
    EXPECT_EQ(p.mesh.face_count(), faces_before);
    EXPECT_TRUE(r.segments_by_face.empty());
}

/// Clips A into B and returns the output mesh.
TriangleMesh clip_and_export(const Scan& a, const Scan& b, double eps, ClipReport& report) {
    ZipMesh mesh = build_zip_mesh({a, b});
    clip_group_into(mesh, {1, 0}, {0, 1}, eps, {}, report);
    for (const auto& [why, n] : report.cut_failures)
        std::cerr << "  cut failure " << why << ": " << n << "\n";
    for (const auto& [c, n] : report.refinement_cases) std::cerr << "  case " << c << ": " << n << "\n";
    return to_triangle_mesh(mesh);
}

/// What every clipped pair below must be: one conforming manifold sheet with one boundary loop, and
/// no face of A left unclipped.
void expect_one_clean_sheet(const TriangleMesh& out, const ClipReport& report) {
    const MeshCheck c = check_mesh(out);
    EXPECT_TRUE(c.is_clean()) << "non-manifold edges " << c.non_manifold_edges << ", vertices "
                              << c.non_manifold_vertices << ", degenerate " << c.degenerate_faces
                              << ", duplicate " << c.duplicate_faces;
    EXPECT_EQ(c.boundary_loops, 1u);
    EXPECT_EQ(c.connected_components, 1u);
    EXPECT_EQ(report.faces_left_unclipped, 0u);
}

TEST(RetriangulateCase, PolylineAcrossFaces) {
    // A covers x < 1.02, B covers x > 0.9 (one face of overlap). After clipping: one conforming sheet.
    const Scan a = grid_scan("A", 0, 0, 10, 10, 0.102, 0.002);
    const Scan b = grid_scan("B", 0.9, 0, 10, 10, 0.1, 0.0);
    ClipReport report;
    const TriangleMesh out = clip_and_export(a, b, 0.05, report);
    expect_one_clean_sheet(out, report);
    EXPECT_GT(report.faces_clipped, 0u);
    EXPECT_GT(report.faces_discarded + report.faces_clipped, 0u);
}

TEST(RetriangulateCase, SeamFaceJoinedAtACornerUnderA) {
    // Where three or four scans meet, an earlier clipping step can leave a seam face of the group B
    // joined to the rest of B only at a corner (all ten: faces of bun180, chin and ear_back, then
    // covered by bun270). A later scan A that covers it must discard it like the faces under A that
    // share edges, or it stays under A's seam as a second layer. B covers x > 0.9, A x < 1.02; the
    // seam face hangs off B's corner (0.9, 0.5), under A.
    const Scan a = grid_scan("A", 0, 0, 10, 10, 0.102, 0.002);
    const Scan b = grid_scan("B", 0.9, 0, 10, 10, 0.1, 0.0);
    ZipMesh mesh = build_zip_mesh({a, b});
    Index corner = kInvalidIndex;
    for (Index v = 0; v < mesh.vertex_count(); ++v)
        if (mesh.vertex_scan[v] == 1 && distance(mesh.positions[v], Vec3{0.9, 0.5, 0}) < 1e-12) corner = v;
    ASSERT_NE(corner, kInvalidIndex);
    const std::pair<Index, double> blend[1] = {{corner, 1.0}};
    const Index p = mesh.add_vertex({0.8, 0.55, 0}, 1, blend), q = mesh.add_vertex({0.8, 0.45, 0}, 1, blend);
    const Index hanging = mesh.add_face({corner, p, q}, 1, true);
    ClipReport report;
    clip_group_into(mesh, {1, 0}, {0, 1}, 0.05, {}, report);
    EXPECT_FALSE(mesh.alive(hanging)) << "the seam face joined at a corner was kept under A";
    // Nothing of B is left under A away from A's border (x < 1.02).
    for (Index f = 0; f < mesh.face_count(); ++f) {
        if (!mesh.alive(f) || mesh.face_scan[f] != 1) continue;
        const Triangle& t = mesh.triangles[f];
        const double cx = (mesh.positions[t[0]].x + mesh.positions[t[1]].x + mesh.positions[t[2]].x) / 3;
        EXPECT_GT(cx, 0.95) << "face " << f << " of B kept under A";
    }
    const MeshCheck c = check_mesh(to_triangle_mesh(mesh));
    EXPECT_TRUE(c.is_clean());
    EXPECT_EQ(c.connected_components, 1u);
}

TEST(RetriangulateCase, TwoRemainingPolygons) {
    // Figure 7c: a narrow strip of A crosses one big face of B; the face keeps two polygons, one on
    // each side of the strip.
    const Scan a = grid_scan("A", 0.45, -0.5, 1, 20, 0.1, 0.001);
    const Scan b = triangle_scan("B", {0, 0, 0}, {1, 0, 0}, {0.5, 1, 0});
    ClipReport report;
    const TriangleMesh out = clip_and_export(a, b, 0.05, report);
    const MeshCheck c = check_mesh(out);
    EXPECT_TRUE(c.is_clean());
    EXPECT_EQ(report.faces_clipped, 1u);
    EXPECT_EQ(report.faces_left_unclipped, 0u);
    // B's triangles on the left (x < 0.45) and on the right (x > 0.55) both survive.
    bool left = false, right = false;
    for (std::size_t f = 0; f < out.triangles.size(); ++f) {
        if (out.face_scan[f] != 1) continue;
        const Triangle& t = out.triangles[f];
        const double cx = (out.positions[t[0]].x + out.positions[t[1]].x + out.positions[t[2]].x) / 3;
        left |= cx < 0.45;
        right |= cx > 0.55;
        EXPECT_FALSE(cx > 0.46 && cx < 0.54) << "a piece of B was kept under A";
    }
    EXPECT_TRUE(left);
    EXPECT_TRUE(right);
    EXPECT_EQ(c.connected_components, 1u);
}

TEST(RetriangulateCase, HoleCoveredByQuad) {
    // The paper's Figure 8: a dense grid with a hole, covered by a single quad: one conforming
    // manifold mesh whose only boundary is the outer square.
    const Scan dense = grid_scan("dense", 0, 0, 20, 20, 0.05, 0.0, [](double x, double y) {
        return std::fabs(x - 0.5) > 0.16 || std::fabs(y - 0.5) > 0.16;
    });
    const Scan quad = grid_scan("quad", 0.3113, 0.3071, 1, 1, 0.3817, 0.003);
    // The quad is A (its border is clipped into the dense scan around the hole).
    ClipReport report;
    const TriangleMesh out = clip_and_export(quad, dense, 0.02, report);
    expect_one_clean_sheet(out, report);
    // The outer boundary is the square of side 1: its length is 4.
    double boundary_length = 0;
    for (const auto& loop : boundary_loops(out))
        for (std::size_t i = 0; i < loop.size(); ++i)
            boundary_length += distance(out.positions[loop[i]], out.positions[loop[(i + 1) % loop.size()]]);
    EXPECT_NEAR(boundary_length, 4.0, 1e-9);  // the dense grid is 20 x 0.05 = 1 wide
}

TEST(RetriangulateCase, CoincidentGridsShareTheirSamples) {
    // A and B are grids on one lattice, split along the same diagonals: every border edge of A over B
    // is an edge of B, inside B (x = 1 and the staircase) or along B's own border (y = 0). The cut
    // is made by identity: A's border vertices are B's, B's faces under A (which repeat A's) are
    // discarded whole, the others kept whole; no vertex is made, no face fails.
    const auto a_keeps = [](double x, double y) { return x + y < 1.5; };
    const Scan a = grid_scan("A", 0, 0, 10, 10, 0.1, 0.0, a_keeps);
    const Scan b = grid_scan("B", 0.5, 0, 10, 10, 0.1, 0.0);
    {
        Pair p = make_pair(a, b);
        const Refinement r = refine_border(p.mesh, {1, 0}, p.target, kEps, {});
        EXPECT_GT(r.coincident_edges, 10u);
        EXPECT_EQ(r.vertices_inserted, 0u);
        EXPECT_EQ(r.midpoint_splits, 0u);
        EXPECT_EQ(r.vertex_snaps, 0u);
    }
    ClipReport report;
    const TriangleMesh out = clip_and_export(a, b, kEps, report);
    expect_one_clean_sheet(out, report);
    const MeshCheck c = check_mesh(out);
    EXPECT_EQ(report.vertices_inserted + report.edges_split_midpoint, 0u);
    // The output is the union of the two grids' cells, each once, on the union's lattice points.
    std::size_t cells = 0, points = 0;
    for (int j = 0; j < 10; ++j)
        for (int i = 0; i < 15; ++i) cells += (i >= 5 || a_keeps((i + 0.5) * 0.1, (j + 0.5) * 0.1)) ? 1 : 0;
    for (int j = 0; j <= 10; ++j)
        for (int i = 0; i <= 15; ++i) {
            bool used = false;  // a corner of a cell of the union
            for (int dj = -1; dj <= 0; ++dj)
                for (int di = -1; di <= 0; ++di) {
                    const int ci = i + di, cj = j + dj;
                    if (ci < 0 || cj < 0 || ci >= 15 || cj >= 10) continue;
                    used |= ci >= 5 || a_keeps((ci + 0.5) * 0.1, (cj + 0.5) * 0.1);
                }
            points += used ? 1 : 0;
        }
    EXPECT_EQ(out.triangles.size(), 2 * cells);
    EXPECT_EQ(c.vertices - c.unreferenced_vertices, points);
}

TEST(RetriangulateCase, NearlyCoincidentGridsShareTheirSamples) {
    // The grids of CoincidentGridsShareTheirSamples with B moved by 1 % of the spacing, in the plane
    // and off it: each border vertex of A is still B's sample at its point (within kCoincidentFraction
    // of the spacing), so the cut is still made by identity, without a vertex made or a sliver.
    const auto a_keeps = [](double x, double y) { return x + y < 1.5; };
    const Scan a = grid_scan("A", 0, 0, 10, 10, 0.1, 0.0, a_keeps);
    for (const Vec3 shift : {Vec3{6e-4, 8e-4, 0}, Vec3{0, 0, 1e-3}}) {
        Scan b = grid_scan("B", 0.5, 0, 10, 10, 0.1, 0.0);
        for (Vec3& x : b.mesh.positions) x = x + shift;
        Pair p = make_pair(a, b);
        const Refinement r = refine_border(p.mesh, {1, 0}, p.target, kEps, {});
        EXPECT_GT(r.coincident_edges, 10u);
        EXPECT_EQ(r.vertices_inserted + r.midpoint_splits + r.vertex_snaps, 0u);
        ClipReport report;
        const TriangleMesh out = clip_and_export(a, b, kEps, report);
        const MeshCheck c = check_mesh(out);
        EXPECT_TRUE(c.is_clean()) << "degenerate " << c.degenerate_faces << ", non-manifold edges "
                                  << c.non_manifold_edges;
        EXPECT_EQ(c.connected_components, 1u);
        EXPECT_EQ(report.faces_left_unclipped, 0u);
    }
}

TEST(RetriangulateCase, TwoBorderVerticesNearOneSampleAreNotBothMergedIntoIt) {
    // A's border runs along B's grid line y = 0.3 through B's samples, but for a short edge x1 x2
    // (0.002, 2 % of B's spacing) near B's sample (0.6, 0.3): both ends lie within the coincidence
    // tolerance of that one sample, and merging both into it would collapse A's face x1 x2 t1 (refine
    // threw on that). The nearest, x1 at the sample's very point, is merged; x2 is left to §2.2.1.
    Scan a;
    a.name = "A";
    a.view_direction = Vec3{0, 0, -1};
    a.transform_applied = true;
    a.mesh.positions = {{0.5, 0.3, 0}, {0.6, 0.3, 0}, {0.602, 0.3, 0}, {0.7, 0.3, 0},
                        {0.5, 0.4, 0}, {0.6, 0.4, 0}, {0.7, 0.4, 0}};
    a.mesh.triangles = {{0, 1, 4}, {1, 5, 4}, {1, 2, 5}, {2, 3, 5}, {3, 6, 5}};
    const Scan b = grid_scan("B", 0.4, 0.2, 4, 3, 0.1, 0.0);
    Pair p = make_pair(a, b);
    Refinement r;
    ASSERT_NO_THROW(r = refine_border(p.mesh, {1, 0}, p.target, kEps, {}));
    ClipReport report;
    const TriangleMesh out = clip_and_export(a, b, kEps, report);
    const MeshCheck c = check_mesh(out);
    EXPECT_EQ(c.degenerate_faces, 0u);
    EXPECT_EQ(c.non_manifold_edges, 0u);
    EXPECT_EQ(c.duplicate_faces, 0u);
    // x2 is kept, at its exact coordinates.
    bool x2_kept = false;
    for (const Vec3& x : out.positions) x2_kept |= x == Vec3{0.602, 0.3, 0};
    EXPECT_TRUE(x2_kept);
}

TEST(ClipStep, ErosionIndicesGiveTheSameClip) {
    // The pipeline hands clipping the per-scan indices erosion used (built before faces were removed;
    // B's scan whole, A's faces made by refinement in an index of their own): the clip must be the
    // one made with fresh indices of the alive faces. Faces are removed from both scans first, as
    // erosion does, among them faces near the seam.
    const Scan a = grid_scan("A", 0, 0, 10, 10, 0.102, 0.002);
    const Scan b = grid_scan("B", 0.9, 0, 10, 10, 0.1, 0.0);
    const auto clipped = [&](bool reuse) {
        ZipMesh mesh = build_zip_mesh({a, b});
        std::vector<std::vector<Index>> faces_of(2);
        for (Index f = 0; f < mesh.face_count(); ++f) faces_of[mesh.face_scan[f]].push_back(f);
        std::vector<spatial::FaceIndex> indices;
        for (auto& faces : faces_of) indices.emplace_back(mesh, std::move(faces));
        const auto indexed = static_cast<Index>(mesh.face_count());
        for (Index f = 0; f < mesh.face_count(); f += 7) mesh.remove_face(f);
        ClipReport report;
        clip_group_into(mesh, {1, 0}, {0, 1}, 0.05, {}, report,
                        reuse ? ScanIndices{&indices, indexed} : ScanIndices{});
        EXPECT_GT(report.faces_clipped, 0u);
        EXPECT_GT(report.vertices_inserted, 0u);
        return to_triangle_mesh(mesh);
    };
    const TriangleMesh fresh = clipped(false), reused = clipped(true);
    EXPECT_EQ(reused.triangles, fresh.triangles);
    EXPECT_EQ(reused.positions, fresh.positions);
}

// ---- remove_cut_off_pieces (cleaning/repair.h; here for the grid scans above) ---------------------

// A small piece lying on a big sheet is removed; one off the sheet (farther than eps), or over a hole
// of it, stays; the sheet itself, bigger than max_faces, is never a piece.
TEST(RemoveCutOffPieces, RemovesASmallPieceLyingOnTheRestOnly) {
    const Scan sheet = grid_scan("sheet", 0, 0, 20, 20, 1.0, 0.0, [](double x, double y) {
        return !(x > 14 && x < 18 && y > 14 && y < 18);  // a 4 x 4 hole
    });
    const double eps = 0.5;
    for (const auto& [what, x0, height, removed] :
         {std::tuple{"on the sheet", 5.0, 0.1, true}, std::tuple{"off the sheet", 5.0, 2.0, false},
          std::tuple{"over the hole", 15.0, 0.1, false}}) {
        ZipMesh mesh = build_zip_mesh({sheet, grid_scan("piece", x0, 15.0, 2, 1, 1.0, height)});
        const std::size_t sheet_faces = mesh.face_count() - 4;
        EXPECT_EQ(remove_cut_off_pieces(mesh, eps, 0.25, 50), removed ? 4u : 0u) << what;
        std::size_t alive = 0;
        for (Index f = 0; f < mesh.face_count(); ++f) alive += mesh.alive(f);
        EXPECT_EQ(alive, sheet_faces + (removed ? 0 : 4)) << what;
    }
}

}  // namespace
}  // namespace meshzipper::zip
