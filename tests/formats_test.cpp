// OBJ, OFF and STL: what each reader accepts, bit-exact round trips, and the bad inputs each must
// reject with a message naming the file and the line (ASCII) or byte offset (binary).
#include <meshzipper/errors.h>
#include <meshzipper/io.h>
#include <meshzipper/mesh.h>

#include "support/test_data.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

namespace meshzipper {
namespace {

using ::testing::HasSubstr;

std::string write_text(const std::string& name, const std::string& content) {
    const std::string path = test::temp_path(name);
    std::ofstream(path, std::ios::binary) << content;
    return path;
}

/// Runs f, expects InvalidInput, and returns its message for further checks.
template <class F>
std::string invalid_input_message(F f) {
    try {
        f();
    } catch (const InvalidInput& e) {
        return e.what();
    } catch (const std::exception& e) {
        ADD_FAILURE() << "expected InvalidInput, got: " << e.what();
        return {};
    }
    ADD_FAILURE() << "expected InvalidInput, nothing was thrown";
    return {};
}

/// Writes `content` to a file `name`, reads it, and expects InvalidInput whose message names the file
/// followed by `where` (":line" or ": byte offset N") and contains `what`.
void expect_rejected(const std::string& name, const std::string& content, const std::string& where,
                     const std::string& what) {
    const std::string path = write_text(name, content);
    const std::string msg = invalid_input_message([&] { read_mesh(path); });
    EXPECT_THAT(msg, HasSubstr(path + where)) << name;
    EXPECT_THAT(msg, HasSubstr(what)) << name;
}

/// A closed tetrahedron with coordinates that are awkward in decimal (1/3, 0.1, tiny, huge).
TriangleMesh awkward_tetrahedron() {
    TriangleMesh m;
    m.position_type = ScalarType::Float64;
    m.positions = {
        {1.0 / 3, 0.1, -0.0}, {1e-300, 2.0 / 3, 123456.789}, {-7.25e10, 1.0 / 7, 0.2}, {5e-324, -1.1, 3.3}};
    m.triangles = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};
    return m;
}

/// A unit cube of float-representable coordinates, 12 triangles sharing 8 corners.
TriangleMesh float_cube() {
    TriangleMesh m;
    for (int i = 0; i < 8; ++i)
        m.positions.push_back({(i & 1) ? 1.5 : -0.25, (i & 2) ? 0.125 : -3.0, (i & 4) ? 1e-3f : 7.0f});
    m.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                   {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
    return m;
}

void expect_bit_exact_positions(const TriangleMesh& a, const TriangleMesh& b) {
    ASSERT_EQ(a.positions.size(), b.positions.size());
    for (std::size_t v = 0; v < a.positions.size(); ++v)
        for (int i = 0; i < 3; ++i)
            EXPECT_EQ(std::bit_cast<std::uint64_t>(a.positions[v][i]),
                      std::bit_cast<std::uint64_t>(b.positions[v][i]))
                << "vertex " << v << " coordinate " << i;
}

// ---------------------------------------------------------------------------------------------- OBJ

TEST(Obj, ReadsEveryFaceCornerForm) {
    const std::string path = write_text("forms.obj",
                                        "# comment\nmtllib x.mtl\no thing\ng group\ns 1\nusemtl red\n"
                                        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
                                        "vt 0 0\nvt 1 0\nvt 0 1\nvt 1 1\n"
                                        "vn 0 0 1\nvn 1 0 0\nvn 0 1 0\nvn 1 1 1\n"
                                        "f 1 2 3\nf 1/1 2/2 4/4\nf 1//1 3//3 4//4\nf 2/2/2 3/3/3 4/4/4\n");
    ReadReport report;
    const TriangleMesh m = read_mesh(path, {}, &report);
    ASSERT_EQ(m.positions.size(), 4u);
    EXPECT_EQ(m.positions[1], (Vec3{1, 0, 0}));
    ASSERT_EQ(m.triangles.size(), 4u);
    EXPECT_EQ(m.triangles[0], (Triangle{0, 1, 2}));
    EXPECT_EQ(m.triangles[1], (Triangle{0, 1, 3}));
    EXPECT_EQ(m.triangles[2], (Triangle{0, 2, 3}));
    EXPECT_EQ(m.triangles[3], (Triangle{1, 2, 3}));
    // "f 1 2 3" has corners without vt/vn, so neither attribute is per vertex: both dropped, with
    // a warning each.
    EXPECT_FALSE(has_normals(m));
    EXPECT_EQ(find_property(m.vertex_properties, "texture_u"), nullptr);
    EXPECT_EQ(report.warnings.size(), 2u);
    EXPECT_EQ(report.triangulated_polygons, 0u);
}

TEST(Obj, KeepsConsistentNormalsAndTexcoords) {
    const std::string path = write_text("consistent.obj",
                                        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 9 9 9\n"
                                        "vt 0.5 0.25\nvt 1 0\nvt 0 1\nvt 1 1\n"
                                        "vn 0 0 1\nvn 0 0 -1\nvn 0 1 0\nvn 1 0 0\n"
                                        "f 1/1/1 2/2/2 3/3/3\nf 2/2/2 4/4/4 3/3/3\n");
    ReadReport report;
    const TriangleMesh m = read_mesh(path, {}, &report);
    EXPECT_TRUE(report.warnings.empty()) << report.warnings.front();
    ASSERT_TRUE(has_normals(m));
    EXPECT_EQ(vertex_normal(m, 1), (Vec3{0, 0, -1}));
    EXPECT_EQ(vertex_normal(m, 3), (Vec3{1, 0, 0}));
    EXPECT_EQ(vertex_normal(m, 4), (Vec3{0, 0, 0}));  // vertex 5 is in no face
    const PropertyArray* u = find_property(m.vertex_properties, "texture_u");
    const PropertyArray* v = find_property(m.vertex_properties, "texture_v");
    ASSERT_TRUE(u && v);
    EXPECT_EQ(u->values[0], 0.5);
    EXPECT_EQ(v->values[0], 0.25);
}

TEST(Obj, DropsPerCornerNormalsWithAWarning) {
    const std::string path = write_text("conflict.obj",
                                        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvn 0 0 1\nvn 0 0 -1\n"
                                        "f 1//1 2//1 3//1\nf 2//2 4//2 3//2\n");
    ReadReport report;
    const TriangleMesh m = read_mesh(path, {}, &report);
    EXPECT_FALSE(has_normals(m));
    ASSERT_EQ(report.warnings.size(), 1u);
    EXPECT_THAT(report.warnings[0], HasSubstr("normals"));
    EXPECT_EQ(m.triangles.size(), 2u);
}

TEST(Obj, NegativeIndicesAreRelativeAndPolygonsFanned) {
    const std::string path = write_text("relative.obj",
                                        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf -4 -3 -2 -1\n"
                                        "v 2 0 0\nv 2 1 0\nf -5 -2 -1 -4\n");
    ReadReport report;
    const TriangleMesh m = read_mesh(path, {}, &report);
    ASSERT_EQ(m.triangles.size(), 4u);
    EXPECT_EQ(m.triangles[0], (Triangle{0, 1, 2}));
    EXPECT_EQ(m.triangles[1], (Triangle{0, 2, 3}));
    EXPECT_EQ(m.triangles[2], (Triangle{1, 4, 5}));
    EXPECT_EQ(m.triangles[3], (Triangle{1, 5, 2}));
    EXPECT_EQ(report.triangulated_polygons, 2u);
}

TEST(Obj, VertexColoursBecomeFloatProperties) {
    const std::string path =
        write_text("colour.obj", "v 0 0 0 1 0.5 0\nv 1 0 0 0 0 1\nv 0 1 0 0.25 0.75 1\nf 1 2 3\n");
    const TriangleMesh m = read_mesh(path);
    const PropertyArray* g = find_property(m.vertex_properties, "green");
    ASSERT_NE(g, nullptr);
    EXPECT_EQ(g->type, ScalarType::Float32);
    EXPECT_EQ(g->values, (std::vector<double>{0.5, 0, 0.75}));
    ASSERT_NE(find_property(m.vertex_properties, "red"), nullptr);
    ASSERT_NE(find_property(m.vertex_properties, "blue"), nullptr);
}

TEST(Obj, RoundTripIsBitExactWithNormalsAndColours) {
    TriangleMesh m = awkward_tetrahedron();
    set_vertex_normals(m, {{0, 0, 1}, {0.6, 0.8, 0}, {1, 0, 0}, {0, -1, 0}});
    add_property(m.vertex_properties, "red", ScalarType::Float32, 4);
    add_property(m.vertex_properties, "green", ScalarType::Float32, 4, 0.125);
    add_property(m.vertex_properties, "blue", ScalarType::Float32, 4, 1);
    const std::vector<double> red = {0.25, 0.5, 1, 0};
    find_property(m.vertex_properties, "red")->values = red;
    add_property(m.vertex_properties, "texture_u", ScalarType::Float32, 4, 0.75);
    add_property(m.vertex_properties, "texture_v", ScalarType::Float32, 4, 0.375);
    const std::string path = test::temp_path("roundtrip.obj");
    write_mesh(path, m);
    ReadReport report;
    const TriangleMesh back = read_mesh(path, {}, &report);
    EXPECT_TRUE(report.warnings.empty());
    expect_bit_exact_positions(m, back);
    EXPECT_EQ(back.position_type, ScalarType::Float64);
    EXPECT_EQ(back.triangles, m.triangles);
    ASSERT_TRUE(has_normals(back));
    for (Index v = 0; v < 4; ++v) EXPECT_EQ(vertex_normal(back, v), vertex_normal(m, v));
    EXPECT_EQ(find_property(back.vertex_properties, "red")->values, red);
    ASSERT_NE(find_property(back.vertex_properties, "texture_v"), nullptr);
    EXPECT_EQ(find_property(back.vertex_properties, "texture_v")->values, std::vector<double>(4, 0.375));
}

TEST(Obj, FloatDataStaysFloat) {
    const std::string path = test::temp_path("float.obj");
    write_mesh(path, float_cube());
    EXPECT_EQ(read_mesh(path).position_type, ScalarType::Float32);
}

TEST(Obj, RejectsBadInput) {
    expect_rejected("empty.obj", "", "", "no vertices");
    expect_rejected("truncated.obj", "v 0 0 0\nv 1 0 0\nv 0 1", ":3", "at least 3");
    expect_rejected("short_face.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", ":4", "at least 3 corners");
    expect_rejected("out_of_range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", ":4", "out of range");
    expect_rejected("zero_index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", ":4", "index 0");
    expect_rejected("negative_index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -4\n", ":4", "out of range");
    expect_rejected("forward_index.obj", "v 0 0 0\nv 1 0 0\nf 1 2 3\nv 0 1 0\n", ":3", "out of range");
    expect_rejected("bad_normal_index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//2 3//1\n", ":5",
                    "normal");
    expect_rejected("non_numeric.obj", "v 0 0 0\nv 1 zero 0\n", ":2", "'zero'");
    expect_rejected("non_numeric_index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n", ":4", "'x'");
    expect_rejected("trailing_garbage.obj", "v 0 0 0.5x\n", ":1", "'0.5x'");
    expect_rejected("nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n", ":2", "non-finite");
}

TEST(Obj, DropPolicyRemovesNonFiniteVertices) {
    const std::string path =
        write_text("nan_drop.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 1 3 4\n");
    ReadOptions options;
    options.non_finite = NonFinitePolicy::Drop;
    ReadReport report;
    const TriangleMesh m = read_mesh(path, options, &report);
    EXPECT_EQ(m.positions.size(), 3u);
    ASSERT_EQ(m.triangles.size(), 1u);
    EXPECT_EQ(m.triangles[0], (Triangle{0, 1, 2}));
    EXPECT_EQ(report.dropped_non_finite_vertices, 1u);
    EXPECT_EQ(report.dropped_faces, 1u);
}

// ---------------------------------------------------------------------------------------------- OFF

TEST(Off, ReadsHeaderVariantsCommentsAndPolygons) {
    const std::string path = write_text("quad.off",
                                        "OFF # a square and a triangle\n# comment line\n\n5 2 0\n"
                                        "0 0 0\n1 0 0\n1 1 0 # trailing comment\n0 1 0\n2 0 0\n"
                                        "4 0 1 2 3\n3 1 4 2 0.5 0.5 0.5\n");
    ReadReport report;
    const TriangleMesh m = read_mesh(path, {}, &report);
    EXPECT_EQ(m.positions.size(), 5u);
    ASSERT_EQ(m.triangles.size(), 3u);
    EXPECT_EQ(m.triangles[1], (Triangle{0, 2, 3}));
    EXPECT_EQ(report.triangulated_polygons, 1u);
    EXPECT_EQ(report.warnings.size(), 1u);  // the face colour was not kept

    const TriangleMesh same_line =
        read_mesh(write_text("inline.off", "OFF 3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"));
    EXPECT_EQ(same_line.triangles.size(), 1u);
}

TEST(Off, ReadsColoursAndNormals) {
    const TriangleMesh c = read_mesh(write_text("c.off",
                                                "COFF\n3 1 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n"
                                                "0 1 0 0 0 255 128\n3 0 1 2\n"));
    const PropertyArray* red = find_property(c.vertex_properties, "red");
    ASSERT_NE(red, nullptr);
    EXPECT_EQ(red->type, ScalarType::UInt8);
    EXPECT_EQ(red->values, (std::vector<double>{255, 0, 0}));
    EXPECT_EQ(find_property(c.vertex_properties, "alpha")->values[2], 128);

    const TriangleMesh n =
        read_mesh(write_text("n.off", "NOFF\n3 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 1 0\n3 0 1 2\n"));
    ASSERT_TRUE(has_normals(n));
    EXPECT_EQ(vertex_normal(n, 2), (Vec3{0, 1, 0}));
}

TEST(Off, RoundTripIsBitExact) {
    TriangleMesh m = awkward_tetrahedron();
    set_vertex_normals(m, {{0, 0, 1}, {0.6, 0.8, 0}, {1, 0, 0}, {0, -1, 0}});
    add_property(m.vertex_properties, "red", ScalarType::UInt8, 4, 200);
    add_property(m.vertex_properties, "green", ScalarType::UInt8, 4, 10);
    add_property(m.vertex_properties, "blue", ScalarType::UInt8, 4, 0);
    const std::string path = test::temp_path("roundtrip.off");
    write_mesh(path, m);
    const TriangleMesh back = read_mesh(path);
    expect_bit_exact_positions(m, back);
    EXPECT_EQ(back.triangles, m.triangles);
    ASSERT_TRUE(has_normals(back));
    EXPECT_EQ(vertex_normal(back, 1), vertex_normal(m, 1));
    EXPECT_EQ(find_property(back.vertex_properties, "red")->values, (std::vector<double>(4, 200)));
}

TEST(Off, RejectsBadInput) {
    expect_rejected("empty.off", "", "", "empty");
    expect_rejected("not_off.off", "PLY\n3 1 0\n", ":1", "not an OFF");
    expect_rejected("truncated.off", "OFF\n3 1 0\n0.0 0.0 0.0\n1.0 0.0 0.0\n0.0 1.0 0.0\n3 0 1", ":6",
                    "face 0");
    expect_rejected("missing_face.off",
                    "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 # and nothing else, padded to size\n", ":6",
                    "ends at face 1");
    expect_rejected("out_of_range.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", ":6", "out of range");
    expect_rejected("negative.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n", ":6", "out of range");
    expect_rejected("two_corners.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1 # padding\n", ":6", ">= 3");
    expect_rejected("non_numeric.off", "OFF\n3 1 0\n0 0 0\n1 a 0\n0 1 0\n3 0 1 2\n", ":4", "'a'");
    expect_rejected("bad_count.off", "OFF\nthree 1 0\n", ":2", "'three'");
    expect_rejected("nan.off", "OFF\n3 1 0\n0 0 0\n1 0 inf\n0 1 0\n3 0 1 2\n", ":4", "non-finite");
    // A header announcing more than the file can hold is refused before anything is reserved.
    expect_rejected("huge.off", "OFF\n4000000000 4000000000 0\n0 0 0\n", ":2", "more than");
}

TEST(Off, DropPolicyRemovesNonFiniteVertices) {
    ReadOptions options;
    options.non_finite = NonFinitePolicy::Drop;
    ReadReport report;
    const TriangleMesh m =
        read_mesh(write_text("nan_drop.off", "OFF\n4 2 0\n0 0 0\nnan 0 0\n0 1 0\n1 1 0\n3 0 1 2\n3 0 2 3\n"),
                  options, &report);
    EXPECT_EQ(m.positions.size(), 3u);
    EXPECT_EQ(m.triangles, (std::vector<Triangle>{{0, 1, 2}}));
    EXPECT_EQ(report.dropped_non_finite_vertices, 1u);
}

// ---------------------------------------------------------------------------------------------- STL

TEST(Stl, BinaryAndAsciiRoundTripsAreBitExactAndWelded) {
    const TriangleMesh cube = float_cube();
    for (bool binary : {true, false}) {
        const std::string path = test::temp_path(binary ? "cube_bin.stl" : "cube_ascii.stl");
        WriteOptions wo;
        wo.stl_binary = binary;
        write_mesh(path, cube, wo);
        const TriangleMesh back = read_mesh(path);
        // Welding gives the shared corners back, in first-use order.
        ASSERT_EQ(back.positions.size(), 8u) << binary;
        ASSERT_EQ(back.triangles.size(), 12u);
        EXPECT_EQ(back.position_type, ScalarType::Float32);
        for (std::size_t f = 0; f < 12; ++f)
            for (int c = 0; c < 3; ++c)
                EXPECT_EQ(back.positions[back.triangles[f][c]], cube.positions[cube.triangles[f][c]]);

        ReadOptions soup;
        soup.weld_stl = false;
        EXPECT_EQ(read_mesh(path, soup).positions.size(), 36u);
    }
}

TEST(Stl, AsciiKeepsDoublesBitExact) {
    const TriangleMesh m = awkward_tetrahedron();
    const std::string path = test::temp_path("doubles.stl");
    WriteOptions wo;
    wo.stl_binary = false;
    write_mesh(path, m, wo);
    const TriangleMesh back = read_mesh(path);
    // Welding numbers the vertices in first-use order, so compare corner by corner.
    ASSERT_EQ(back.positions.size(), m.positions.size());
    ASSERT_EQ(back.triangles.size(), m.triangles.size());
    for (std::size_t f = 0; f < m.triangles.size(); ++f)
        for (int c = 0; c < 3; ++c)
            for (int i = 0; i < 3; ++i)
                EXPECT_EQ(std::bit_cast<std::uint64_t>(back.positions[back.triangles[f][c]][i]),
                          std::bit_cast<std::uint64_t>(m.positions[m.triangles[f][c]][i]));
}

std::string binary_stl(const std::string& header80, const std::vector<std::array<float, 9>>& facets) {
    std::string s = header80;
    s.resize(80, ' ');
    const auto put32 = [&](std::uint32_t v) {
        for (int i = 0; i < 4; ++i) s += static_cast<char>((v >> (8 * i)) & 0xff);
    };
    put32(static_cast<std::uint32_t>(facets.size()));
    for (const auto& f : facets) {
        for (int i = 0; i < 3; ++i) put32(0);
        for (float x : f) put32(std::bit_cast<std::uint32_t>(x));
        s += std::string(2, '\0');
    }
    return s;
}

TEST(Stl, BinaryWhoseHeaderSaysSolidIsReadAsBinary) {
    const std::string path = write_text(
        "solid_header.stl", binary_stl("solid exported by a CAD tool",
                                       {{0, 0, 0, 1, 0, 0, 0, 1, 0}, {1, 0, 0, 1, 1, 0, 0, 1, 0}}));
    const TriangleMesh m = read_mesh(path);
    EXPECT_EQ(m.positions.size(), 4u);
    EXPECT_EQ(m.triangles, (std::vector<Triangle>{{0, 1, 2}, {1, 3, 2}}));
}

TEST(Stl, RejectsBadInput) {
    const std::string facet =
        "facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n";
    expect_rejected("empty.stl", "", "", "empty");
    expect_rejected("short.stl", "not an stl", ": byte offset 0", "too short");
    // Binary, cut in the middle of the second facet: the size rule fails and there is no "solid".
    std::string cut =
        binary_stl("meshzipper test", {{0, 0, 0, 1, 0, 0, 0, 1, 0}, {1, 0, 0, 1, 1, 0, 0, 1, 0}});
    cut.resize(cut.size() - 20);
    expect_rejected("truncated_binary.stl", cut, ": byte offset 80", "announces 2 triangles");
    // A count far larger than the file: refused from the size, nothing reserved.
    std::string huge = binary_stl("meshzipper test", {{0, 0, 0, 1, 0, 0, 0, 1, 0}});
    huge[80] = huge[81] = huge[82] = huge[83] = '\xff';
    expect_rejected("huge_count.stl", huge, ": byte offset 80", "announces 4294967295 triangles");
    expect_rejected("truncated_ascii.stl",
                    "solid t\n" + facet + "facet normal 0 0 1\nouter loop\nvertex 0 0 0\n", ":11",
                    "ends inside");
    expect_rejected("two_vertices.stl",
                    "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\n", ":6",
                    "2 vertices");
    expect_rejected("non_numeric.stl",
                    "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 O 0\n", ":5", "'O'");
    expect_rejected("garbage.stl", "solid t\n" + facet + "hello\n", ":9", "'hello'");
    expect_rejected("nan_ascii.stl",
                    "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex nan 0 0\n", ":5",
                    "non-finite");
    expect_rejected("nan_binary.stl",
                    binary_stl("x", {{0, 0, 0, 1, 0, 0, 0, 1, 0},
                                     {1, 0, 0, std::numeric_limits<float>::quiet_NaN(), 1, 0, 0, 1, 0}}),
                    ": byte offset 158", "triangle 1");
}

TEST(Stl, DropPolicyRemovesNonFiniteCorners) {
    const std::string path = write_text(
        "nan_drop.stl", binary_stl("x", {{0, 0, 0, 1, 0, 0, 0, 1, 0},
                                         {1, 0, 0, std::numeric_limits<float>::infinity(), 1, 0, 0, 1, 0}}));
    ReadOptions options;
    options.non_finite = NonFinitePolicy::Drop;
    ReadReport report;
    const TriangleMesh m = read_mesh(path, options, &report);
    EXPECT_EQ(m.positions.size(), 3u);
    EXPECT_EQ(m.triangles, (std::vector<Triangle>{{0, 1, 2}}));
    EXPECT_EQ(report.dropped_non_finite_vertices, 1u);
    EXPECT_EQ(report.dropped_faces, 1u);
}

// ------------------------------------------------------------------------------ every truncation

/// Every prefix of a valid file either reads or throws InvalidInput: no crash, no other exception
/// (run under ASan/UBSan this also checks that no prefix reads out of bounds).
void expect_every_prefix_reads_or_fails_cleanly(const std::string& name, const std::string& content) {
    const std::string path = test::temp_path(name);
    for (std::size_t n = 0; n <= content.size(); ++n) {
        std::ofstream(path, std::ios::binary | std::ios::trunc) << content.substr(0, n);
        try {
            const TriangleMesh m = read_mesh(path);
            validate_layout(m);
        } catch (const InvalidInput&) {
        } catch (const std::exception& e) {
            ADD_FAILURE() << name << " cut at " << n << " bytes: " << e.what();
        }
    }
}

TEST(AllFormats, EveryPrefixReadsOrFailsCleanly) {
    TriangleMesh m = awkward_tetrahedron();
    set_vertex_normals(m, {{0, 0, 1}, {0.6, 0.8, 0}, {1, 0, 0}, {0, -1, 0}});
    for (const std::string ext : {".obj", ".off", ".stl"}) {
        for (bool binary : {false, true}) {
            if (binary && ext != ".stl") continue;
            const std::string path = test::temp_path("prefix_source" + ext);
            WriteOptions wo;
            wo.stl_binary = binary;
            write_mesh(path, m, wo);
            std::ifstream in(path, std::ios::binary);
            const std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
            expect_every_prefix_reads_or_fails_cleanly("prefix" + ext, content);
        }
    }
}

}  // namespace
}  // namespace meshzipper
