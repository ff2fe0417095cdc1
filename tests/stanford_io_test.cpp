// The real Stanford bunny scans: ASCII PLY with obj_info lines and a range_grid, no faces.
#include <meshzipper/io.h>

#include "support/test_data.h"

#include <gtest/gtest.h>

#include <sstream>

#include "io/file_util.h"
#include "io/formats.h"

namespace meshzipper {
namespace {

struct ScanFacts {
    const char* file;
    std::size_t vertices;
    std::size_t max_triangles;  // "max grid triangles" of the data README
};

// From /work/shared/data/README.md.
constexpr ScanFacts kScans[] = {
    {"bun000.ply", 40256, 79312}, {"bun045.ply", 40097, 79057}, {"bun090.ply", 30379, 59629},
    {"bun180.ply", 40251, 79284}, {"bun270.ply", 31701, 62335}, {"top2.ply", 38298, 75530},
    {"top3.ply", 36023, 70926},   {"bun315.ply", 35336, 69664}, {"chin.ply", 37738, 74369},
    {"ear_back.ply", 32193, 63369},
};

TEST(StanfordIo, AllTenScansReadWithTheirGrids) {
    std::size_t total = 0;
    for (const ScanFacts& f : kScans) {
        ReadReport report;
        const Scan s = read_scan(test::bunny_scan(f.file), {}, &report);
        EXPECT_EQ(s.name, f.file);
        EXPECT_EQ(s.mesh.positions.size(), f.vertices) << f.file;
        EXPECT_EQ(s.mesh.position_type, ScalarType::Float32);
        EXPECT_TRUE(s.mesh.vertex_properties.empty());
        ASSERT_TRUE(s.grid.has_value()) << f.file;
        EXPECT_EQ(s.grid->cols, 512u);
        EXPECT_EQ(s.grid->rows, 400u);
        EXPECT_EQ(max_grid_triangles(*s.grid), f.max_triangles) << f.file;
        ASSERT_TRUE(s.view_direction.has_value());
        EXPECT_EQ(*s.view_direction, (Vec3{0, 0, -1}));
        EXPECT_EQ(s.mesh.obj_info.size(), 15u);  // lines 3-17 of the header
        EXPECT_EQ(s.mesh.obj_info[4], "num_cols 512");
        // The default limit (4 x the median grid step) drops 1-4 % of the triangles.
        const std::size_t n = s.mesh.triangles.size();
        EXPECT_EQ(n + report.grid_triangles_dropped, f.max_triangles) << f.file;
        EXPECT_LE(double(n), 0.99 * double(f.max_triangles)) << f.file;
        EXPECT_GE(double(n), 0.96 * double(f.max_triangles)) << f.file;
        total += s.mesh.positions.size();
    }
    EXPECT_EQ(total, 362272u);
}

TEST(StanfordIo, WithoutAnEdgeLimitTheTriangleCountIsTheReadmeCount) {
    ReadOptions o;
    o.range_grid.max_edge_factor = 0;
    for (const ScanFacts& f : kScans) {
        ReadReport report;
        const Scan s = read_scan(test::bunny_scan(f.file), o, &report);
        EXPECT_EQ(s.mesh.triangles.size(), f.max_triangles) << f.file;
        EXPECT_EQ(report.grid_triangles_dropped, 0u) << f.file;
    }
}

TEST(StanfordIo, Bun000WithTheDefaultLimitIsCloseToTheReadme) {
    const Scan s = read_scan(test::bunny_scan("bun000.ply"));
    // README: 78,336 of 79,312 with 4 x the median step.
    EXPECT_NEAR(double(s.mesh.triangles.size()), 78336.0, 300.0);
    RecordProperty("bun000_triangles", std::to_string(s.mesh.triangles.size()));
}

TEST(StanfordIo, GridTrianglesFaceTheScanner) {
    for (const ScanFacts& f : kScans) {
        const Scan s = read_scan(test::bunny_scan(f.file));
        std::size_t up = 0;
        for (const Triangle& t : s.mesh.triangles) {
            const Vec3 n = cross(s.mesh.positions[t[1]] - s.mesh.positions[t[0]],
                                 s.mesh.positions[t[2]] - s.mesh.positions[t[0]]);
            up += n.z > 0 ? 1 : 0;
        }
        // README: 77-97 % of the outward normals have +z components.
        EXPECT_GT(double(up), 0.7 * double(s.mesh.triangles.size())) << f.file;
    }
}

TEST(StanfordIo, GridReferencesEveryVertexOnceInRasterOrder) {
    const Scan s = read_scan(test::bunny_scan("bun045.ply"));
    std::int32_t next = 0;
    for (std::int32_t c : s.grid->cells) {
        if (c >= 0) {
            EXPECT_EQ(c, next++);
        }
    }
    EXPECT_EQ(std::size_t(next), s.mesh.positions.size());
    EXPECT_EQ(s.mesh.positions[0], (Vec3{double(-0.0075f), double(0.0342091f), double(0.0703997f)}));
}

TEST(StanfordIo, ScanRoundTripsThroughBinary) {
    const Scan s = read_scan(test::bunny_scan("ear_back.ply"));
    for (PlyEncoding e : {PlyEncoding::BinaryLittleEndian, PlyEncoding::BinaryBigEndian, PlyEncoding::Ascii}) {
        std::ostringstream out(std::ios::binary);
        io::write_ply(out, s.mesh, e);
        const std::string bytes = out.str();
        const Scan back = read_ply_buffer(bytes.data(), bytes.size(), "ear_back_copy.ply");
        EXPECT_EQ(back.mesh.positions, s.mesh.positions);
        EXPECT_EQ(back.mesh.triangles, s.mesh.triangles);
        EXPECT_EQ(back.mesh.obj_info, s.mesh.obj_info);
        EXPECT_FALSE(back.grid.has_value());  // the writer keeps the triangles, not the grid
    }
}

TEST(StanfordIo, DroppingNanVerticesRemapsTheGrid) {
    // bun000 with one coordinate of vertex 5 replaced by nan, read with the Drop policy.
    std::string text = io::read_file(test::bunny_scan("bun000.ply"));
    const std::size_t body = text.find("end_header\n") + 11;
    std::size_t line = body;
    for (int i = 0; i < 5; ++i) line = text.find('\n', line) + 1;
    const std::size_t space = text.find(' ', line);
    text.replace(line, space - line, "nan");
    ReadOptions o;
    o.non_finite = NonFinitePolicy::Drop;
    ReadReport report;
    const Scan s = read_ply_buffer(text.data(), text.size(), "bun000_nan.ply", o, &report);
    EXPECT_EQ(report.dropped_non_finite_vertices, 1u);
    EXPECT_EQ(s.mesh.positions.size(), 40255u);
    std::size_t samples = 0;
    for (std::int32_t c : s.grid->cells) {
        ASSERT_LT(c, std::int32_t(s.mesh.positions.size()));
        samples += c >= 0 ? 1 : 0;
    }
    EXPECT_EQ(samples, 40255u);
    const Scan original = read_scan(test::bunny_scan("bun000.ply"));
    EXPECT_EQ(s.mesh.positions[5], original.mesh.positions[6]);
    EXPECT_LT(s.mesh.triangles.size(), original.mesh.triangles.size());
    EXPECT_GT(s.mesh.triangles.size(), original.mesh.triangles.size() - 7);
}

}  // namespace
}  // namespace meshzipper
