// Seam cleaning (Marras et al. 2010, §2.3) on hand-built working meshes: planar lattices whose
// seam band is damaged the way refinement and clipping damage it (a vertex made next to a sample,
// on an edge near its end, inside a face near an edge; bad retriangulation diagonals), then
// cleaned. Every case checks the same invariants: samples never move, the mesh stays
// edge-manifold and consistently oriented with the same boundary and area, no normal flips, and
// faces away from the seam are untouched.
#include "cleaning/clean_seam.h"
#include "core/geometry.h"

#include <meshzipper/validation.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <random>
#include <set>
#include <utility>
#include <vector>

namespace meshzipper::zip {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// An n x n lattice of cells p(i,j) = i·e1 + j·e2 (z = 0 when e1, e2 are), each cell split along
/// its shorter diagonal, counter-clockwise seen from +z when e1 × e2 points to +z.
TriangleMesh lattice(std::uint32_t n, Vec3 e1, Vec3 e2, double jitter = 0, unsigned seed = 1) {
    TriangleMesh m;
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-jitter, jitter);
    for (std::uint32_t j = 0; j <= n; ++j)
        for (std::uint32_t i = 0; i <= n; ++i) {
            Vec3 p = double(i) * e1 + double(j) * e2;
            if (jitter > 0) p += Vec3{u(rng), u(rng), 0};
            m.positions.push_back(p);
        }
    auto at = [&](std::uint32_t i, std::uint32_t j) { return Index(j * (n + 1) + i); };
    for (std::uint32_t j = 0; j < n; ++j)
        for (std::uint32_t i = 0; i < n; ++i) {
            const Index a = at(i, j), b = at(i + 1, j), c = at(i + 1, j + 1), d = at(i, j + 1);
            if (distance(m.positions[a], m.positions[c]) <= distance(m.positions[b], m.positions[d])) {
                m.triangles.push_back({a, b, c});
                m.triangles.push_back({a, c, d});
            } else {
                m.triangles.push_back({a, b, d});
                m.triangles.push_back({b, c, d});
            }
        }
    return m;
}

TriangleMesh unit_grid(std::uint32_t n) { return lattice(n, {1, 0, 0}, {0, 1, 0}); }

Index grid_vertex(std::uint32_t n, std::uint32_t i, std::uint32_t j) { return Index(j * (n + 1) + i); }

ZipMesh zip_of(const TriangleMesh& m) {
    Scan s;
    s.mesh = m;
    s.name = "plane";
    s.view_direction = Vec3{0, 0, -1};
    return build_zip_mesh({s});
}

/// The alive face with these three vertices (in any order), or kInvalidIndex.
Index find_face(const ZipMesh& m, Index a, Index b, Index c) {
    Index found = kInvalidIndex;
    m.for_each_face_of_vertex(a, [&](Index f) {
        const Triangle& t = m.triangles[f];
        if (std::find(t.begin(), t.end(), b) != t.end() && std::find(t.begin(), t.end(), c) != t.end())
            found = f;
    });
    return found;
}

/// What clipping does to a face: a new vertex at p and a fan of three seam faces to it.
Index split_face(ZipMesh& m, Index f, Vec3 p) {
    const Triangle t = m.triangles[f];
    const Index scan = m.face_scan[f];
    const std::array<std::pair<Index, double>, 3> blend{{{t[0], 1 / 3.0}, {t[1], 1 / 3.0}, {t[2], 1 / 3.0}}};
    const Index w = m.add_vertex(p, scan, blend);
    m.remove_face(f);
    for (int j = 0; j < 3; ++j) m.add_face({t[j], t[(j + 1) % 3], w}, scan, true);
    return w;
}

/// What refinement does to an edge: a new vertex at (1-s)·u + s·v, each face on the edge split in two.
Index split_edge(ZipMesh& m, Index u, Index v, double s) {
    const std::array<std::pair<Index, double>, 2> blend{{{u, 1 - s}, {v, s}}};
    const Index w = m.add_vertex((1 - s) * m.positions[u] + s * m.positions[v], m.vertex_scan[u], blend);
    for (Index f : m.edge_faces(u, v)) {
        Triangle t = m.triangles[f];
        while (!((t[0] == u && t[1] == v) || (t[0] == v && t[1] == u))) t = {t[1], t[2], t[0]};
        m.remove_face(f);
        m.add_face({t[0], w, t[2]}, m.face_scan[f], true);
        m.add_face({w, t[1], t[2]}, m.face_scan[f], true);
    }
    return w;
}

/// A face as its vertex cycle started at the smallest index (orientation kept).
Triangle canonical(Triangle t) {
    while (t[0] > t[1] || t[0] > t[2]) t = {t[1], t[2], t[0]};
    return t;
}

std::set<Triangle> faces_where(const ZipMesh& m, bool seam) {
    std::set<Triangle> out;
    for (Index f = 0; f < m.face_count(); ++f)
        if (m.alive(f) && (m.face_seam[f] != 0) == seam) out.insert(canonical(m.triangles[f]));
    return out;
}

double boundary_length(const TriangleMesh& tm) {
    double length = 0;
    for (const auto& loop : boundary_loops(tm))
        for (std::size_t k = 0; k < loop.size(); ++k)
            length += distance(tm.positions[loop[k]], tm.positions[loop[(k + 1) % loop.size()]]);
    return length;
}

double alive_min_angle(const ZipMesh& m, Index f) {
    const Triangle& t = m.triangles[f];
    double smallest = 180;
    for (int j = 0; j < 3; ++j) {
        const Vec3 a = m.positions[t[(j + 1) % 3]] - m.positions[t[j]],
                   b = m.positions[t[(j + 2) % 3]] - m.positions[t[j]];
        smallest = std::min(smallest, std::atan2(norm(cross(a, b)), dot(a, b)) * 180 / kPi);
    }
    return smallest;
}

/// What must hold after cleaning, captured before it.
struct Snapshot {
    std::vector<std::pair<Index, std::array<std::uint64_t, 3>>> samples;  ///< original vertices, bit patterns
    std::set<Triangle> far_faces;  ///< non-seam faces not sharing an edge with a seam face
    std::size_t boundary_edges = 0, boundary_loops = 0;
    double boundary_length = 0, area = 0;

    explicit Snapshot(const ZipMesh& m) {
        for (Index v = 0; v < m.vertex_count(); ++v)
            if (m.vertex_original[v])
                samples.emplace_back(v, std::bit_cast<std::array<std::uint64_t, 3>>(m.positions[v]));
        for (Index f = 0; f < m.face_count(); ++f) {
            if (!m.alive(f) || m.face_seam[f]) continue;
            const Triangle& t = m.triangles[f];
            bool near_seam = false;
            for (int j = 0; j < 3; ++j)
                for (Index g : m.edge_faces(t[j], t[(j + 1) % 3])) near_seam = near_seam || m.face_seam[g];
            if (!near_seam) far_faces.insert(canonical(t));
        }
        const TriangleMesh tm = to_triangle_mesh(m);
        const MeshCheck c = check_mesh(tm);
        boundary_edges = c.boundary_edges;
        boundary_loops = c.boundary_loops;
        boundary_length = meshzipper::zip::boundary_length(tm);
        area = surface_area(tm);
    }
};

/// The invariants of every case. `same_boundary_edges`: no border vertex may have been removed.
void expect_sound(const Snapshot& before, const ZipMesh& m, bool same_boundary_edges = true) {
    for (const auto& [v, bits] : before.samples) {
        const auto now = std::bit_cast<std::array<std::uint64_t, 3>>(m.positions[v]);
        EXPECT_EQ(now, bits) << "sample " << v << " moved";
    }
    const std::set<Triangle> non_seam = faces_where(m, false);
    for (const Triangle& t : before.far_faces)
        EXPECT_TRUE(non_seam.count(t))
            << "non-seam face " << t[0] << " " << t[1] << " " << t[2] << " changed";
    const TriangleMesh tm = to_triangle_mesh(m);
    const MeshCheck c = check_mesh(tm);
    EXPECT_EQ(c.non_manifold_edges, 0u);
    EXPECT_EQ(c.non_manifold_vertices, 0u);
    EXPECT_EQ(c.duplicate_faces, 0u);
    EXPECT_EQ(c.degenerate_faces, 0u);
    EXPECT_EQ(c.inconsistent_orientation_edges, 0u);
    EXPECT_EQ(c.boundary_loops, before.boundary_loops);
    if (same_boundary_edges) {
        EXPECT_EQ(c.boundary_edges, before.boundary_edges);
    }
    EXPECT_NEAR(boundary_length(tm), before.boundary_length, 1e-9 * before.boundary_length);
    EXPECT_NEAR(surface_area(tm), before.area, 1e-9 * before.area);
    for (Index f = 0; f < m.face_count(); ++f) {
        if (m.alive(f)) {
            EXPECT_GT(m.face_normal(f).z, 0) << "face " << f << " flipped";
        }
    }
    EXPECT_EQ(m.alive_faces, tm.triangles.size());
}

SeamCleaningReport clean(ZipMesh& m, double spacing = 1.0) {
    return clean_seam(m, SeamCleaningParams{}, spacing, 3 * spacing);
}

TEST(CleanSeam, CollapsesFanToVertexMadeNextToSample) {
    ZipMesh m = zip_of(unit_grid(6));
    const Index p22 = grid_vertex(6, 2, 2), p33 = grid_vertex(6, 3, 3);
    // Cell (2,2) is split along 22-33; clipping put a vertex 0.036 from sample 33 inside it.
    const Index f = find_face(m, p22, grid_vertex(6, 3, 2), p33);
    ASSERT_NE(f, kInvalidIndex);
    const Index w = split_face(m, f, m.positions[p33] + Vec3{-0.02, -0.03, 0});
    const Snapshot before(m);

    const SeamCleaningReport r = clean(m);
    EXPECT_EQ(r.seam_faces, 3u);
    EXPECT_LT(r.fraction_above_10deg_before, 1.0);
    EXPECT_EQ(r.collapses, 1u);
    EXPECT_DOUBLE_EQ(r.fraction_above_10deg_after, 1.0);
    m.for_each_face_of_vertex(w, [&](Index) { ADD_FAILURE() << "the made vertex is still used"; });
    EXPECT_NE(find_face(m, p22, grid_vertex(6, 3, 2), p33), kInvalidIndex);
    expect_sound(before, m);
}

TEST(CleanSeam, CollapsesEdgeSplitNearItsEnd) {
    ZipMesh m = zip_of(unit_grid(6));
    const Index a = grid_vertex(6, 2, 3), b = grid_vertex(6, 3, 3);
    const Index w = split_edge(m, a, b, 0.97);
    const Snapshot before(m);

    const SeamCleaningReport r = clean(m);
    EXPECT_EQ(r.seam_faces, 4u);
    EXPECT_EQ(r.collapses, 1u);
    EXPECT_DOUBLE_EQ(r.fraction_above_10deg_after, 1.0);
    EXPECT_EQ(m.edge_face_count(a, w), 0u);
    EXPECT_EQ(m.edge_face_count(a, b), 2u);
    expect_sound(before, m);
}

TEST(CleanSeam, CollapsesAlongBorderEdge) {
    ZipMesh m = zip_of(unit_grid(6));
    const Index a = grid_vertex(6, 2, 0), b = grid_vertex(6, 3, 0);
    ASSERT_TRUE(m.is_border_edge(a, b));
    const Index w = split_edge(m, a, b, 0.04);
    const Snapshot before(m);

    const SeamCleaningReport r = clean(m);
    EXPECT_EQ(r.collapses, 1u);
    EXPECT_DOUBLE_EQ(r.fraction_above_10deg_after, 1.0);
    EXPECT_TRUE(m.is_border_edge(a, b));
    EXPECT_EQ(m.edge_face_count(a, w) + m.edge_face_count(w, b), 0u);
    // w lay on the border segment: one border edge fewer, the same border line.
    expect_sound(before, m, false);
    EXPECT_EQ(check_mesh(to_triangle_mesh(m)).boundary_edges, before.boundary_edges - 1);
}

TEST(CleanSeam, BorderVertexOnlySlidesAlongTheBorder) {
    ZipMesh m = zip_of(unit_grid(6));
    const Index a = grid_vertex(6, 2, 0), b = grid_vertex(6, 3, 0);
    // A made vertex in the middle of a border edge (not tiny), and a second one just inside it.
    const Index w = split_edge(m, a, b, 0.5);
    const Index f = find_face(m, w, b, grid_vertex(6, 3, 1)) != kInvalidIndex
                        ? find_face(m, w, b, grid_vertex(6, 3, 1))
                        : find_face(m, a, w, grid_vertex(6, 3, 1));
    ASSERT_NE(f, kInvalidIndex);
    const Index z = split_face(m, f, m.positions[w] + Vec3{0.02, 0.01, 0});
    const Snapshot before(m);

    const SeamCleaningReport r = clean(m);
    EXPECT_GE(r.collapses, 1u);
    // z merged into w, not w into z: w still sits on the border at its place.
    m.for_each_face_of_vertex(z, [&](Index) { ADD_FAILURE() << "the inner made vertex is still used"; });
    EXPECT_TRUE(m.is_border_edge(a, w));
    EXPECT_TRUE(m.is_border_edge(w, b));
    EXPECT_DOUBLE_EQ(r.fraction_above_10deg_after, 1.0);
    expect_sound(before, m);
}

/// A 6 x 6 grid whose cell (2,2)-(3,3) has an extra input sample s at `p` inside its face
/// (22, 32, 33), that face replaced by a fan of three seam faces to s: a sample one scan's border
/// left in the other's faces.
ZipMesh grid_with_sample_in_face(Vec3 offset_from_33, Index& s) {
    TriangleMesh grid = unit_grid(6);
    const Index c = grid_vertex(6, 3, 3);
    grid.positions.push_back(grid.positions[c] + offset_from_33);
    s = Index(grid.positions.size() - 1);
    ZipMesh m = zip_of(grid);
    const Index f = find_face(m, grid_vertex(6, 2, 2), grid_vertex(6, 3, 2), c);
    EXPECT_NE(f, kInvalidIndex);
    const Triangle t = m.triangles[f];
    m.remove_face(f);
    for (int j = 0; j < 3; ++j) m.add_face({t[j], t[(j + 1) % 3], s}, 0, true);
    return m;
}

bool used(const ZipMesh& m, Index v) {
    bool any = false;
    m.for_each_face_of_vertex(v, [&](Index) { any = true; });
    return any;
}

TEST(CleanSeam, KeepsSamplesWhenTheirRemovalIsOff) {
    // Two samples 0.03 apart (a tiny edge between originals) in the seam band.
    Index s = kInvalidIndex;
    ZipMesh m = grid_with_sample_in_face({-0.02, -0.02, 0}, s);
    const Snapshot before(m);
    const std::size_t used_before = to_triangle_mesh(m).positions.size();

    SeamCleaningParams p;
    p.remove_redundant_samples = false;
    const SeamCleaningReport r = clean_seam(m, p, 1.0, 3.0);
    EXPECT_EQ(r.collapses + r.samples_removed, 0u);
    EXPECT_EQ(to_triangle_mesh(m).positions.size(), used_before);
    EXPECT_LT(r.fraction_above_10deg_after, 1.0);  // honestly not repairable without losing the sample
    expect_sound(before, m);
}

TEST(CleanSeam, RemovesRedundantSampleOfSliver) {
    // The same two samples: s lies on the surface the cell's face spans, so it is redundant.
    Index s = kInvalidIndex;
    ZipMesh m = grid_with_sample_in_face({-0.02, -0.02, 0}, s);
    const Snapshot before(m);
    const std::size_t used_before = to_triangle_mesh(m).positions.size();

    const SeamCleaningReport r = clean(m);
    EXPECT_LT(r.fraction_above_10deg_before, 1.0);
    EXPECT_EQ(r.samples_removed, 1u);
    EXPECT_EQ(r.collapses, 0u);
    EXPECT_DOUBLE_EQ(r.fraction_above_10deg_after, 1.0);
    EXPECT_FALSE(used(m, s));
    EXPECT_EQ(to_triangle_mesh(m).positions.size(), used_before - 1);
    // Every other sample is still in the output, bit for bit (expect_sound checks they did not move).
    const TriangleMesh out = to_triangle_mesh(m);
    std::set<std::array<std::uint64_t, 3>> written;
    for (const Vec3& q : out.positions) written.insert(std::bit_cast<std::array<std::uint64_t, 3>>(q));
    for (const auto& [v, bits] : before.samples)
        if (v != s) {
            EXPECT_TRUE(written.count(bits)) << "sample " << v << " lost";
        }
    expect_sound(before, m);
}

/// A sample s of another scan stitched into the diagonal 22-33 near 33, `lift` above the grid's
/// plane: the faces on the diagonal are split at s, two of the four are slivers (3° at 32 and 23).
ZipMesh grid_with_lifted_sample_on_diagonal(double lift, Index& s) {
    TriangleMesh grid = unit_grid(6);
    const Index a = grid_vertex(6, 2, 2), b = grid_vertex(6, 3, 3);
    grid.positions.push_back(0.05 * grid.positions[a] + 0.95 * grid.positions[b] + Vec3{0, 0, lift});
    s = Index(grid.positions.size() - 1);
    ZipMesh m = zip_of(grid);
    for (Index f : m.edge_faces(a, b)) {
        Triangle t = m.triangles[f];
        while (!((t[0] == a && t[1] == b) || (t[0] == b && t[1] == a))) t = {t[1], t[2], t[0]};
        m.remove_face(f);
        m.add_face({t[0], s, t[2]}, 0, true);
        m.add_face({s, t[1], t[2]}, 0, true);
    }
    return m;
}

TEST(CleanSeam, RemovesSampleNearTheSurfaceOnly) {
    // 0.1 above the plane: within 0.2 ε for ε = 3 (the sample is removed), not for ε = 0.4 (0.08).
    for (const double eps : {3.0, 0.4}) {
        SCOPED_TRACE(eps);
        Index s = kInvalidIndex;
        ZipMesh m = grid_with_lifted_sample_on_diagonal(0.1, s);
        const Index a = grid_vertex(6, 2, 2), b = grid_vertex(6, 3, 3);
        const std::vector<std::pair<Index, Vec3>> samples = [&] {
            std::vector<std::pair<Index, Vec3>> out;
            for (Index v = 0; v < m.vertex_count(); ++v) out.emplace_back(v, m.positions[v]);
            return out;
        }();
        const SeamCleaningReport r = clean_seam(m, SeamCleaningParams{}, 1.0, eps);
        EXPECT_LT(r.fraction_above_10deg_before, 1.0);
        using Bits = std::array<std::uint64_t, 3>;
        for (const auto& [v, p] : samples) {
            EXPECT_EQ(std::bit_cast<Bits>(m.positions[v]), std::bit_cast<Bits>(p))
                << "sample " << v << " moved";
        }
        const MeshCheck c = check_mesh(to_triangle_mesh(m));
        EXPECT_EQ(c.non_manifold_edges + c.non_manifold_vertices + c.duplicate_faces + c.degenerate_faces +
                      c.inconsistent_orientation_edges,
                  0u);
        for (Index f = 0; f < m.face_count(); ++f)
            if (m.alive(f)) {
                EXPECT_GT(m.face_normal(f).z, 0) << "face " << f << " flipped";
            }
        if (eps == 3.0) {
            EXPECT_EQ(r.samples_removed, 1u);
            EXPECT_FALSE(used(m, s));
            EXPECT_EQ(m.edge_face_count(a, b), 2u);  // the grid's own cell again
            EXPECT_DOUBLE_EQ(r.fraction_above_10deg_after, 1.0);
        } else {
            EXPECT_EQ(r.samples_removed, 0u);
            EXPECT_TRUE(used(m, s));
            EXPECT_LT(r.fraction_above_10deg_after, 1.0);
        }
    }
}

TEST(CleanSeam, FlipsBadDiagonalsBack) {
    // Sheared cells: the short diagonal gives min angle 18.4°, the long one 9°.
    const TriangleMesh good = lattice(8, {1, 0, 0}, {0.9, 0.3, 0});
    ZipMesh m = zip_of(good);
    const std::set<Triangle> good_faces = faces_where(m, false);
    // Retriangulate the cells of a band with the long diagonal, as a careless clipper might.
    const std::uint32_t n = 8;
    std::size_t bad_cells = 0;
    for (std::uint32_t j = 0; j < n; ++j)
        for (std::uint32_t i = 3; i < 5; ++i) {
            const Index a = grid_vertex(n, i, j), b = grid_vertex(n, i + 1, j),
                        c = grid_vertex(n, i + 1, j + 1), d = grid_vertex(n, i, j + 1);
            const Index f = find_face(m, a, b, d), g = find_face(m, b, c, d);
            ASSERT_NE(f, kInvalidIndex);
            ASSERT_NE(g, kInvalidIndex);
            m.remove_face(f);
            m.remove_face(g);
            m.add_face({a, b, c}, 0, true);
            m.add_face({a, c, d}, 0, true);
            ++bad_cells;
        }
    const Snapshot before(m);

    const SeamCleaningReport r = clean(m);
    EXPECT_EQ(r.seam_faces, 2 * bad_cells);
    EXPECT_DOUBLE_EQ(r.fraction_above_10deg_before, 0.0);
    EXPECT_EQ(r.flips, bad_cells);
    EXPECT_EQ(r.collapses, 0u);
    EXPECT_DOUBLE_EQ(r.fraction_above_10deg_after, 1.0);
    std::set<Triangle> now = faces_where(m, false);
    const std::set<Triangle> seam = faces_where(m, true);
    now.insert(seam.begin(), seam.end());
    EXPECT_EQ(now, good_faces);  // exactly the good triangulation again
    expect_sound(before, m);
    EXPECT_EQ(r.min_angle_histogram_before, (std::vector<std::size_t>{2 * bad_cells, 0, 0, 0, 0, 0}));
    EXPECT_EQ(r.min_angle_histogram_after, (std::vector<std::size_t>{0, 2 * bad_cells, 0, 0, 0, 0}));
}

TEST(CleanSeam, FlipsCapWithNeighbourOutsideBand) {
    ZipMesh m = zip_of(unit_grid(6));
    const Index p22 = grid_vertex(6, 2, 2), p32 = grid_vertex(6, 3, 2), p33 = grid_vertex(6, 3, 3),
                p23 = grid_vertex(6, 2, 3);
    // A made vertex 0.02 off the diagonal 22-33, in the middle: a cap that only a flip repairs.
    const Index f = find_face(m, p22, p32, p33);
    ASSERT_NE(f, kInvalidIndex);
    const Index w = split_face(m, f, {2.51, 2.49, 0});
    const std::size_t non_seam_before = faces_where(m, false).size();
    const Snapshot before(m);

    const SeamCleaningReport r = clean(m);
    EXPECT_EQ(r.collapses, 0u);
    EXPECT_GE(r.flips, 1u);
    EXPECT_DOUBLE_EQ(r.fraction_above_10deg_after, 1.0);
    // The neighbour 22-33-23 across the diagonal was needed and joined the band; nothing else did.
    EXPECT_EQ(find_face(m, p22, p33, p23), kInvalidIndex);
    EXPECT_EQ(faces_where(m, false).size(), non_seam_before - 1);
    EXPECT_EQ(m.edge_face_count(w, p23), 2u);
    expect_sound(before, m);
}

TEST(CleanSeam, CapOnBorderEdgeRemovesTheMadeVertex) {
    ZipMesh m = zip_of(unit_grid(6));
    const Index a = grid_vertex(6, 2, 0), b = grid_vertex(6, 3, 0);
    Index f = kInvalidIndex;
    m.for_each_face_of_vertex(a, [&](Index g) {
        const Triangle& t = m.triangles[g];
        if (std::find(t.begin(), t.end(), b) != t.end()) f = g;
    });
    ASSERT_NE(f, kInvalidIndex);
    // 0.05 above the border edge, in its middle: not a tiny edge, and the border cannot be flipped.
    const Index w = split_face(m, f, {2.5, 0.05, 0});
    const Snapshot before(m);

    const SeamCleaningReport r = clean(m);
    EXPECT_LT(r.fraction_above_10deg_before, 1.0);
    EXPECT_DOUBLE_EQ(r.fraction_above_10deg_after, 1.0);
    EXPECT_TRUE(m.is_border_edge(a, b));
    EXPECT_EQ(r.collapses, 1u);
    m.for_each_face_of_vertex(w, [&](Index) { ADD_FAILURE() << "the made vertex is still used"; });
    expect_sound(before, m);
}

// Where one scan's border runs along an edge of the other, clipping leaves made vertices a few
// hundredths of ε apart next to a sample: here b 0.02 beside sample s and a 0.12 below it, each a
// corner of the other's slivers. No collapse of one of them opens the others' slivers (b-s fails
// the link condition through a, a-s leaves the sliver c-b-s); the final pass removes both at once.
TEST(CleanSeam, FinalPassRemovesClusterOfMadeVertices) {
    ZipMesh m = zip_of(unit_grid(6));
    const Index s = grid_vertex(6, 3, 3), c = grid_vertex(6, 4, 3), e = grid_vertex(6, 4, 4);
    const Index f = find_face(m, s, c, e);
    ASSERT_NE(f, kInvalidIndex);
    const Vec3 ps = m.positions[s];
    const Index b = split_face(m, f, ps + Vec3{0.02, 0.01, 0});
    const Index g = find_face(m, s, c, b);
    ASSERT_NE(g, kInvalidIndex);
    const Index a = split_face(m, g, ps + Vec3{0.004, 0.001, -0.12});
    const std::vector<Vec3> positions = m.positions;

    const SeamCleaningReport r = clean_seam(m, SeamCleaningParams{}, 1.0, 3.0, true);
    EXPECT_LT(r.fraction_above_10deg_before, 1.0);
    EXPECT_DOUBLE_EQ(r.fraction_above_10deg_after, 1.0);
    for (Index w : {a, b})
        m.for_each_face_of_vertex(w, [&](Index) { ADD_FAILURE() << w << " is still used"; });
    // (Not expect_sound, which also wants the area kept: a's faces stood steep on the plane, whose
    // area the mesh has again.)
    EXPECT_EQ(m.positions, positions);
    const TriangleMesh tm = to_triangle_mesh(m);
    const MeshCheck check = check_mesh(tm);
    EXPECT_EQ(check.non_manifold_edges + check.non_manifold_vertices + check.duplicate_faces, 0u);
    EXPECT_EQ(check.degenerate_faces + check.inconsistent_orientation_edges, 0u);
    EXPECT_EQ(check.boundary_loops, 1u);
    EXPECT_NEAR(surface_area(tm), 36.0, 1e-9);
}

// A made vertex with three faces, 0.1 above the plane of the samples around it (clipping cut the
// other scan's corner into this face): its faces are well shaped, but tilted. The final pass
// removes it, the one face left is the sample's face again, and the area is the plane's.
TEST(CleanSeam, FinalPassRemovesLoneMadeVertexOffThePlane) {
    ZipMesh m = zip_of(unit_grid(6));
    const Index p22 = grid_vertex(6, 2, 2), p32 = grid_vertex(6, 3, 2), p33 = grid_vertex(6, 3, 3);
    const double flat_area = surface_area(to_triangle_mesh(m));
    const Index f = find_face(m, p22, p32, p33);
    ASSERT_NE(f, kInvalidIndex);
    const Index w =
        split_face(m, f, (m.positions[p22] + m.positions[p32] + m.positions[p33]) / 3.0 + Vec3{0, 0, 0.1});

    const SeamCleaningReport r = clean_seam(m, SeamCleaningParams{}, 1.0, 3.0, true);
    EXPECT_DOUBLE_EQ(r.fraction_above_10deg_before, 1.0);
    EXPECT_EQ(r.collapses, 1u);
    m.for_each_face_of_vertex(w, [&](Index) { ADD_FAILURE() << "the made vertex is still used"; });
    EXPECT_NE(find_face(m, p22, p32, p33), kInvalidIndex);
    EXPECT_NEAR(surface_area(to_triangle_mesh(m)), flat_area, 1e-12);
    // The first cleaning leaves it: it repairs bad faces only.
    ZipMesh again = zip_of(unit_grid(6));
    split_face(again, find_face(again, p22, p32, p33),
               (again.positions[p22] + again.positions[p32] + again.positions[p33]) / 3.0 + Vec3{0, 0, 0.1});
    EXPECT_EQ(clean(again).collapses, 0u);
}

// Where two scans' outer borders run side by side, a border vertex of one sticks out of the
// other's border by a hair: an ear, one needle face on the border edge a-b, its corner 0.1 beyond b
// and 0.01 outside (no flip reaches it: the quad a-w-b-c folds). The final pass removes it with
// its face: the border is a-b again.
TEST(CleanSeam, FinalPassRemovesEarJustOutsideTheBorder) {
    ZipMesh m = zip_of(unit_grid(6));
    const Index a = grid_vertex(6, 2, 0), b = grid_vertex(6, 3, 0);
    const double flat_area = surface_area(to_triangle_mesh(m));
    const std::array<std::pair<Index, double>, 2> blend{{{a, 0.5}, {b, 0.5}}};
    const Index w = m.add_vertex(Vec3{3.1, -0.01, 0}, 0, blend);
    m.add_face({a, w, b}, 0, true);  // below the border edge a -> b of face (a, b, ...)
    ASSERT_EQ(m.edge_face_count(a, w), 1u);

    const SeamCleaningReport r = clean_seam(m, SeamCleaningParams{}, 1.0, 3.0, true);
    EXPECT_LT(r.fraction_above_10deg_before, 1.0);
    EXPECT_DOUBLE_EQ(r.fraction_above_10deg_after, 1.0);
    m.for_each_face_of_vertex(w, [&](Index) { ADD_FAILURE() << "the ear is still there"; });
    EXPECT_TRUE(m.is_border_edge(a, b));
    EXPECT_NEAR(surface_area(to_triangle_mesh(m)), flat_area, 1e-12);
    const MeshCheck c = check_mesh(to_triangle_mesh(m));
    EXPECT_EQ(c.non_manifold_vertices, 0u);
    EXPECT_EQ(c.boundary_loops, 1u);
}

TEST(CleanSeam, GoodSeamIsLeftAlone) {
    ZipMesh m = zip_of(lattice(8, {1, 0, 0}, {0.5, 0.8, 0}));
    for (Index f = 0; f < m.face_count(); f += 3) m.face_seam[f] = 1;
    const std::vector<Triangle> triangles = m.triangles;
    const std::vector<Vec3> positions = m.positions;

    const SeamCleaningReport r = clean(m);
    EXPECT_EQ(r.flips, 0u);
    EXPECT_EQ(r.collapses, 0u);
    EXPECT_EQ(r.seam_faces, (m.face_count() + 2) / 3);
    EXPECT_DOUBLE_EQ(r.fraction_above_10deg_before, 1.0);
    EXPECT_DOUBLE_EQ(r.fraction_above_10deg_after, 1.0);
    EXPECT_EQ(r.min_angle_histogram_before, r.min_angle_histogram_after);
    EXPECT_EQ(m.triangles, triangles);
    EXPECT_EQ(m.positions, positions);
    EXPECT_EQ(m.alive_faces, m.face_count());
}

/// Two seam faces on the sheared bad diagonal a-c of quad a b c d, with d lifted so that the
/// faces meet at `dihedral_deg`.
ZipMesh bent_quad(double dihedral_deg, Index& a, Index& c) {
    TriangleMesh q;
    q.positions = {{0, 0, 0}, {1, 0, 0}, {1.9, 0.3, 0}, {0.9, 0.3, 0}};
    q.triangles = {{0, 1, 2}, {0, 2, 3}};
    // Rotate d about the line a-c (the crease) by the dihedral angle.
    const Vec3 axis = normalized(q.positions[2] - q.positions[0]);
    const Vec3 r = q.positions[3] - q.positions[0];
    const Vec3 along = dot(r, axis) * axis, perp = r - along;
    const double t = dihedral_deg * kPi / 180;
    q.positions[3] = q.positions[0] + along + std::cos(t) * perp + std::sin(t) * cross(axis, perp);
    ZipMesh m = zip_of(q);
    for (Index f = 0; f < m.face_count(); ++f) m.face_seam[f] = 1;
    a = 0;
    c = 2;
    return m;
}

TEST(CleanSeam, DoesNotFlipAcrossCrease) {
    Index a = 0, c = 0;
    ZipMesh creased = bent_quad(40, a, c);
    ASSERT_LT(dot(creased.face_normal(0), creased.face_normal(1)), std::cos(30 * kPi / 180));
    SeamCleaningReport r = clean(creased);
    EXPECT_EQ(r.flips, 0u);
    EXPECT_EQ(creased.edge_face_count(a, c), 2u);

    ZipMesh gentle = bent_quad(15, a, c);
    ASSERT_GT(dot(gentle.face_normal(0), gentle.face_normal(1)), std::cos(30 * kPi / 180));
    r = clean(gentle);
    EXPECT_EQ(r.flips, 1u);
    EXPECT_EQ(gentle.edge_face_count(a, c), 0u);
    EXPECT_EQ(gentle.edge_face_count(1, 3), 2u);

    // A tighter guard keeps the gentle crease too.
    ZipMesh guarded = bent_quad(15, a, c);
    SeamCleaningParams p;
    p.max_flip_dihedral_deg = 10;
    r = clean_seam(guarded, p, 1.0, 3.0);
    EXPECT_EQ(r.flips, 0u);
}

TEST(CleanSeam, SliverNormalDoesNotBlockItsFlip) {
    // A made vertex 0.007 beside the diagonal 22-33 and 0.02 above the plane: the cap's normal is
    // tilted ~70°, but only because it is a sliver; the four points are nearly coplanar.
    ZipMesh m = zip_of(unit_grid(6));
    const Index p22 = grid_vertex(6, 2, 2), p32 = grid_vertex(6, 3, 2), p33 = grid_vertex(6, 3, 3),
                p23 = grid_vertex(6, 2, 3);
    const Index f = find_face(m, p22, p32, p33);
    ASSERT_NE(f, kInvalidIndex);
    const Index w = split_face(m, f, {2.505, 2.495, 0.02});
    const Index cap = find_face(m, p33, p22, w);
    ASSERT_NE(cap, kInvalidIndex);
    ASSERT_LT(alive_min_angle(m, cap), 3.0);
    ASSERT_LT(dot(m.face_normal(cap), m.face_normal(find_face(m, p22, p33, p23))), std::cos(30 * kPi / 180));
    const Snapshot before(m);

    const SeamCleaningReport r = clean(m);
    EXPECT_EQ(r.flips, 1u);
    EXPECT_DOUBLE_EQ(r.fraction_above_10deg_after, 1.0);
    EXPECT_EQ(m.edge_face_count(w, p23), 2u);
    for (const auto& [v, bits] : before.samples) {
        const auto now = std::bit_cast<std::array<std::uint64_t, 3>>(m.positions[v]);
        EXPECT_EQ(now, bits);
    }
    const MeshCheck c = check_mesh(to_triangle_mesh(m));
    EXPECT_TRUE(c.is_clean());
    EXPECT_EQ(c.inconsistent_orientation_edges, 0u);
    EXPECT_EQ(c.boundary_edges, before.boundary_edges);
}

TEST(CleanSeam, StatisticsBinMinimumAngles) {
    TriangleMesh q;
    // Min angles: 45° (right isosceles), 60° (equilateral), ~5.7° (a needle).
    q.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0},   {3, 0, 0}, {4, 0, 0}, {3.5, std::sqrt(3.0) / 2, 0},
                   {6, 0, 0}, {7, 0, 0}, {6.5, 10, 0}};
    q.triangles = {{0, 1, 2}, {3, 4, 5}, {6, 7, 8}};
    ZipMesh m = zip_of(q);
    std::vector<std::size_t> h;
    double above = -1;
    seam_angle_statistics(m, h, above);
    EXPECT_EQ(h, (std::vector<std::size_t>(6, 0)));
    EXPECT_DOUBLE_EQ(above, 1.0);  // no seam, nothing bad
    for (Index f = 0; f < 3; ++f) m.face_seam[f] = 1;
    seam_angle_statistics(m, h, above);
    EXPECT_EQ(h, (std::vector<std::size_t>{1, 0, 0, 0, 1, 1}));
    EXPECT_DOUBLE_EQ(above, 2.0 / 3.0);
    m.remove_face(1);
    seam_angle_statistics(m, h, above);
    EXPECT_EQ(h, (std::vector<std::size_t>{1, 0, 0, 0, 1, 0}));
}

TEST(CleanSeam, DisabledOnlyMeasures) {
    ZipMesh m = zip_of(unit_grid(4));
    const Index f = find_face(m, grid_vertex(4, 1, 1), grid_vertex(4, 2, 1), grid_vertex(4, 2, 2));
    ASSERT_NE(f, kInvalidIndex);
    split_face(m, f, m.positions[grid_vertex(4, 2, 2)] + Vec3{-0.01, -0.02, 0});
    const std::vector<Triangle> triangles = m.triangles;
    SeamCleaningParams p;
    p.enabled = false;
    const SeamCleaningReport r = clean_seam(m, p, 1.0, 3.0);
    EXPECT_EQ(r.flips + r.collapses, 0u);
    EXPECT_EQ(m.triangles, triangles);
    EXPECT_LT(r.fraction_above_10deg_before, 1.0);
    EXPECT_EQ(r.fraction_above_10deg_before, r.fraction_above_10deg_after);
    EXPECT_EQ(r.min_angle_histogram_before, r.min_angle_histogram_after);
}

/// Damage like clipping's, at random, in a strip of a jittered lattice that reaches both borders.
ZipMesh damaged_strip(unsigned seed, std::size_t operations) {
    const std::uint32_t n = 16;
    ZipMesh m = zip_of(lattice(n, {1, 0, 0}, {0, 1, 0}, 0.15, seed));
    for (Index f = 0; f < m.face_count(); ++f) {
        double cx = 0;
        for (Index v : m.triangles[f]) cx += m.positions[v].x / 3;
        if (cx > 5 && cx < 11) m.face_seam[f] = 1;
    }
    std::mt19937 rng(seed * 7919u + 3u);
    std::uniform_real_distribution<double> unit(0, 1);
    for (std::size_t k = 0; k < operations; ++k) {
        std::vector<Index> band;
        for (Index f = 0; f < m.face_count(); ++f)
            if (m.alive(f) && m.face_seam[f]) band.push_back(f);
        const Index f = band[std::uniform_int_distribution<std::size_t>(0, band.size() - 1)(rng)];
        const Triangle t = m.triangles[f];
        const Vec3 p0 = m.positions[t[0]], p1 = m.positions[t[1]], p2 = m.positions[t[2]];
        const int kind = std::uniform_int_distribution<int>(0, 4)(rng);
        const double e = 0.01 + 0.04 * unit(rng);
        // A face holding a new vertex stays seam; only refine faces bigger than a sliver.
        if (m.face_area(f) < 0.05) continue;
        switch (kind) {
            case 0:
                split_face(m, f, (1 - 2 * e) * p0 + e * p1 + e * p2);
                break;  // near a vertex
            case 1:
                split_face(m, f, (0.5 - e / 2) * p0 + (0.5 - e / 2) * p1 + e * p2);
                break;  // near an edge
            case 2:
                split_face(m, f, (p0 + p1 + p2) / 3.0);
                break;  // harmless
            case 3:
                split_edge(m, t[0], t[1], e);
                break;  // near an end
            default:
                split_edge(m, t[1], t[2], 0.3 + 0.4 * unit(rng));
                break;
        }
    }
    return m;
}

/// Damages, cleans and checks; also that a second cleaning finds nothing left to do.
void expect_random_repair(unsigned seed, std::size_t operations) {
    SCOPED_TRACE(testing::Message() << "seed " << seed << ", " << operations << " operations");
    ZipMesh m = damaged_strip(seed, operations);
    const Snapshot before(m);
    const SeamCleaningReport r = clean(m);
    EXPECT_LT(r.fraction_above_10deg_before, 0.9);
    EXPECT_GE(r.fraction_above_10deg_after, 0.99)
        << "before " << r.fraction_above_10deg_before << " flips " << r.flips << " collapses " << r.collapses;
    EXPECT_GT(r.collapses, 0u);
    EXPECT_GT(r.flips, 0u);
    expect_sound(before, m, false);
    const SeamCleaningReport again = clean(m);
    EXPECT_EQ(again.flips + again.collapses, 0u);
    for (Index f = 0; f < m.face_count(); ++f) {
        if (m.alive(f) && m.face_seam[f]) {
            EXPECT_GT(alive_min_angle(m, f), 0);
        }
    }
}

TEST(CleanSeam, RepairsRandomClippingDamage) {
    for (unsigned seed = 1; seed <= 12; ++seed) expect_random_repair(seed, 80);
}

TEST(CleanSeam, RepairsHeavyRandomClippingDamage) {
    // Several made vertices per original face, many of them near samples, edges and each other.
    for (unsigned seed = 1; seed <= 4; ++seed) expect_random_repair(seed, 600);
}

// The last cleaning after untangling (final_pass) on random damage: every flip and collapse is
// checked for crossings (on a plane, where every face touches its neighbours, the hardest case for
// that test) and vertices may go with their stars triangulated anew. It repairs what the first
// cleaning repairs, keeps every invariant and leaves nothing for a second final pass.
TEST(CleanSeam, FinalPassRepairsRandomClippingDamage) {
    for (unsigned seed = 1; seed <= 6; ++seed) {
        SCOPED_TRACE(testing::Message() << "seed " << seed);
        ZipMesh m = damaged_strip(seed, 300);
        const Snapshot before(m);
        const SeamCleaningReport r = clean_seam(m, SeamCleaningParams{}, 1.0, 3.0, true);
        EXPECT_LT(r.fraction_above_10deg_before, 0.9);
        EXPECT_GE(r.fraction_above_10deg_after, 0.99);
        expect_sound(before, m, false);
        const SeamCleaningReport again = clean_seam(m, SeamCleaningParams{}, 1.0, 3.0, true);
        EXPECT_EQ(again.flips + again.collapses + again.samples_removed, 0u);
    }
}

TEST(MinAngle, SeamStatisticsBinLikeMinAngleDeg) {
    // seam_angle_statistics bins most faces by tangents, without atan2: the bins and the fraction
    // must be those of min_angle_deg, also for faces a hair off a bin's bound and random ones.
    TriangleMesh tris;
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-1, 1);
    std::uniform_int_distribution<int> pick(0, 5);
    const auto add = [&](Vec3 a, Vec3 b, Vec3 c) {
        const auto base = static_cast<Index>(tris.positions.size());
        tris.positions.insert(tris.positions.end(), {a, b, c});
        tris.triangles.push_back({base, base + 1, base + 2});
    };
    for (int i = 0; i < 60000; ++i) {
        if (i % 2 == 0) {
            add({u(rng), u(rng), u(rng)}, {u(rng), u(rng), u(rng)}, {u(rng), u(rng), u(rng)});
            continue;
        }
        // Isosceles, its smallest angle at the apex, within ~1e-15 ... 1e-5 of 10°, 20°, ... 50°.
        const double bound = 10.0 * (1 + pick(rng) % 5);
        const double theta = (bound + std::ldexp(u(rng), -pick(rng) * 10 - 16)) * kPi / 180;
        add({0, 0, 0}, {1, 0, 0}, {std::cos(theta), std::sin(theta), 0});
    }
    ZipMesh m = zip_of(tris);
    std::fill(m.face_seam.begin(), m.face_seam.end(), std::uint8_t{1});
    std::vector<std::size_t> expected(6, 0);
    std::size_t above = 0;
    for (const Triangle& t : m.triangles) {
        const double a = min_angle_deg(m.positions[t[0]], m.positions[t[1]], m.positions[t[2]]);
        ++expected[std::min<std::size_t>(5, static_cast<std::size_t>(std::max(0.0, a) / 10))];
        above += a > 10;
    }
    std::vector<std::size_t> histogram;
    double fraction = 0;
    seam_angle_statistics(m, histogram, fraction);
    EXPECT_EQ(histogram, expected);
    EXPECT_EQ(fraction, static_cast<double>(above) / static_cast<double>(m.triangles.size()));
}

TEST(MinAngle, IsTheSmallestAtan2OfTheThreeCorners) {
    // min_angle_deg measures only the corners that may be the smallest (most often the one opposite
    // the shortest edge alone): the number must be the one the three atan2 calls give, to the bit,
    // for slivers, needles, near-ties and degenerate faces.
    const auto three_atan2 = [](Vec3 a, Vec3 b, Vec3 c) {
        const std::array<Vec3, 3> p{a, b, c};
        double smallest = 180;
        for (int j = 0; j < 3; ++j) {
            const Vec3 u = p[(j + 1) % 3] - p[j], v = p[(j + 2) % 3] - p[j];
            if (squared_norm(u) == 0 || squared_norm(v) == 0) return 0.0;
            smallest = std::min(smallest, std::atan2(norm(cross(u, v)), dot(u, v)) * 57.29577951308232);
        }
        return smallest;
    };
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-1, 1);
    std::uniform_int_distribution<int> pick(0, 5);
    for (int i = 0; i < 240000; ++i) {
        Vec3 a{u(rng), u(rng), u(rng)}, b{u(rng), u(rng), u(rng)}, c{u(rng), u(rng), u(rng)};
        const double t = std::ldexp(u(rng), -pick(rng) * 10);  // down to ~1e-15
        switch (i % 8) {
            case 0:
                break;  // general
            case 1:
                c = a + 0.5 * (b - a) + t * Vec3{u(rng), u(rng), u(rng)};
                break;  // cap
            case 2:
                c = b + t * Vec3{u(rng), u(rng), u(rng)};
                break;  // needle
            case 3:
                c = a + (b - a) * (1 + t);
                break;  // collinear-ish
            case 4: {   // near equilateral
                const Vec3 e1{1, 0, 0}, e2{0.5, std::sqrt(0.75), 0};
                b = a + e1 + t * Vec3{u(rng), u(rng), u(rng)};
                c = a + e2;
                break;
            }
            case 5:
                c = pick(rng) < 2 ? a : b;
                break;  // repeated corner
            case 6: {   // a range grid's right isosceles half-cell, legs equal to within t
                const Vec3 e1 = normalized(b - a), e2 = normalized(cross(b - a, c - a));
                b = a + (1 + t) * e1;
                c = a + cross(e2, e1);
                break;
            }
            case 7:  // two corners equal to within t, the third a sliver's or not
                c = a + 0.5 * (b - a) + std::ldexp(1.0, -pick(rng) * 4) * normalized(cross(b - a, c - a)) +
                    t * Vec3{u(rng), u(rng), u(rng)};
                break;
        }
        const double expected = three_atan2(a, b, c);
        ASSERT_EQ(std::bit_cast<std::uint64_t>(min_angle_deg(a, b, c)),
                  std::bit_cast<std::uint64_t>(expected))
            << "triangle " << i;
    }
    const Vec3 o{0, 0, 0};
    EXPECT_NEAR(min_angle_deg(o, {1, 0, 0}, {0.5, std::sqrt(0.75), 0}), 60.0, 1e-12);
    EXPECT_EQ(min_angle_deg(o, o, {1, 0, 0}), 0.0);
}

}  // namespace
}  // namespace meshzipper::zip
