// PLY reading and writing: every encoding, scalar type, face layout and header line, and round trips
// that keep positions bit-exact and every property.
#include <meshzipper/errors.h>
#include <meshzipper/io.h>

#include "io/formats.h"
#include "support/test_data.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

namespace meshzipper {
namespace {

/// Builds a binary PLY body value by value in either byte order.
class Bytes {
public:
    explicit Bytes(bool big_endian) : big_(big_endian) {}
    template <typename T>
    Bytes& put(T v) {
        char b[sizeof(T)];
        std::memcpy(b, &v, sizeof(T));
        if (big_ != (std::endian::native == std::endian::big))
            for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
        data_.append(b, sizeof(T));
        return *this;
    }
    const std::string& str() const { return data_; }

private:
    bool big_;
    std::string data_;
};

Scan read_string(const std::string& s, const ReadOptions& options = {}, ReadReport* report = nullptr) {
    return read_ply_buffer(s.data(), s.size(), "test.ply", options, report);
}

std::string write_string(const TriangleMesh& m, PlyEncoding e) {
    std::ostringstream out(std::ios::binary);
    io::write_ply(out, m, e);
    return out.str();
}

std::uint64_t bits(double v) { return std::bit_cast<std::uint64_t>(v); }

TEST(PlyRead, AsciiTriangleWithCommentsAndObjInfo) {
    const Scan s = read_string(
        "ply\nformat ascii 1.0\ncomment made by hand\nobj_info num_cols 2\nelement vertex 3\n"
        "property float x\nproperty float y\nproperty float z\nelement face 1\n"
        "property list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0.5\n3 0 1 2\n");
    ASSERT_EQ(s.mesh.positions.size(), 3u);
    EXPECT_EQ(s.mesh.positions[2], (Vec3{0, 1, 0.5}));
    ASSERT_EQ(s.mesh.triangles.size(), 1u);
    EXPECT_EQ(s.mesh.triangles[0], (Triangle{0, 1, 2}));
    EXPECT_EQ(s.mesh.comments, std::vector<std::string>{"made by hand"});
    EXPECT_EQ(s.mesh.obj_info, std::vector<std::string>{"num_cols 2"});
    EXPECT_EQ(s.mesh.position_type, ScalarType::Float32);
    EXPECT_FALSE(s.grid.has_value());
    EXPECT_FALSE(s.view_direction.has_value());
}

TEST(PlyRead, AsciiFloatIsRoundedToFloat) {
    const Scan s = read_string(
        "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty double z\n"
        "end_header\n0.1 0.1 0.1\n");
    EXPECT_EQ(s.mesh.positions[0].x, double(0.1f));
    EXPECT_EQ(s.mesh.positions[0].z, 0.1);
    EXPECT_EQ(s.mesh.position_type, ScalarType::Float64);  // mixed: the wider type
}

TEST(PlyRead, CrLfLineEndings) {
    const Scan s = read_string(
        "ply\r\nformat ascii 1.0\r\ncomment hi\r\nelement vertex 3\r\nproperty float x\r\nproperty float y\r\n"
        "property float z\r\nelement face 1\r\nproperty list uchar int vertex_index\r\nend_header\r\n"
        "0 0 0\r\n1 0 0\r\n0 1 0\r\n3 0 1 2\r\n");
    EXPECT_EQ(s.mesh.triangles.size(), 1u);
    EXPECT_EQ(s.mesh.comments, std::vector<std::string>{"hi"});
}

// Every scalar type and every alias, in both binary byte orders, with exact values.
void check_all_types(bool big, bool aliases) {
    const char* names[8][2] = {{"char", "int8"},     {"uchar", "uint8"},   {"short", "int16"},
                               {"ushort", "uint16"}, {"int", "int32"},     {"uint", "uint32"},
                               {"float", "float32"}, {"double", "float64"}};
    std::string h = std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
                    " 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n";
    for (auto& n : names) h += std::string("property ") + n[aliases ? 1 : 0] + " p_" + n[0] + "\n";
    h += "end_header\n";
    Bytes b(big);
    for (int v = 0; v < 2; ++v) {
        b.put(1.5f * float(v)).put(-2.0f).put(3.25f);
        b.put(std::int8_t(v ? -128 : 127)).put(std::uint8_t(v ? 255 : 0)).put(std::int16_t(v ? -32768 : 32767));
        b.put(std::uint16_t(v ? 65535 : 1)).put(std::int32_t(v ? -2147483647 - 1 : 2147483647));
        b.put(std::uint32_t(v ? 4294967295u : 7u)).put(v ? 0.1f : -1e-30f).put(v ? 1e300 : -0.1);
    }
    const Scan s = read_string(h + b.str());
    const auto& props = s.mesh.vertex_properties;
    ASSERT_EQ(props.size(), 8u);
    EXPECT_EQ(s.mesh.positions[1], (Vec3{1.5, -2, 3.25}));
    const ScalarType types[8] = {ScalarType::Int8,  ScalarType::UInt8,  ScalarType::Int16,   ScalarType::UInt16,
                                 ScalarType::Int32, ScalarType::UInt32, ScalarType::Float32, ScalarType::Float64};
    for (int k = 0; k < 8; ++k) {
        EXPECT_EQ(props[std::size_t(k)].name, std::string("p_") + names[k][0]);
        EXPECT_EQ(props[std::size_t(k)].type, types[k]);
    }
    EXPECT_EQ(props[0].values, (std::vector<double>{127, -128}));
    EXPECT_EQ(props[1].values, (std::vector<double>{0, 255}));
    EXPECT_EQ(props[2].values, (std::vector<double>{32767, -32768}));
    EXPECT_EQ(props[3].values, (std::vector<double>{1, 65535}));
    EXPECT_EQ(props[4].values, (std::vector<double>{2147483647, -2147483648.0}));
    EXPECT_EQ(props[5].values, (std::vector<double>{7, 4294967295.0}));
    EXPECT_EQ(props[6].values, (std::vector<double>{double(-1e-30f), double(0.1f)}));
    EXPECT_EQ(props[7].values, (std::vector<double>{-0.1, 1e300}));
}

TEST(PlyRead, EveryScalarTypeLittleEndian) { check_all_types(false, false); }
TEST(PlyRead, EveryScalarTypeBigEndian) { check_all_types(true, false); }
TEST(PlyRead, EveryTypeAliasLittleEndian) { check_all_types(false, true); }
TEST(PlyRead, EveryTypeAliasBigEndian) { check_all_types(true, true); }

TEST(PlyRead, AsciiEveryScalarType) {
    const Scan s = read_string(
        "ply\nformat ascii 1.0\nelement vertex 1\nproperty double x\nproperty double y\nproperty double z\n"
        "property int8 a\nproperty uint8 b\nproperty int16 c\nproperty uint16 d\nproperty int32 e\n"
        "property uint32 f\nproperty float32 g\nproperty float64 h\nend_header\n"
        "1e-300 2 3 -128 255 -32768 65535 -2147483648 4294967295 0.3 0.3\n");
    EXPECT_EQ(s.mesh.position_type, ScalarType::Float64);
    EXPECT_EQ(s.mesh.positions[0].x, 1e-300);
    const auto& p = s.mesh.vertex_properties;
    ASSERT_EQ(p.size(), 8u);
    EXPECT_EQ(p[0].values[0], -128);
    EXPECT_EQ(p[5].values[0], 4294967295.0);
    EXPECT_EQ(p[6].values[0], double(0.3f));
    EXPECT_EQ(p[7].values[0], 0.3);
}

// Face lists with every count type and index type, both names, both byte orders.
TEST(PlyRead, FaceListsWithAnyCountAndIndexType) {
    const char* count_types[] = {"uchar", "char", "ushort", "short", "uint", "int", "uint8", "int32"};
    const char* index_types[] = {"int", "uint", "short", "ushort", "uchar", "char", "int32", "uint32"};
    for (bool big : {false, true})
        for (const char* ct : count_types)
            for (const char* it : index_types) {
                const std::string list_name = std::string(it)[0] == 'u' ? "vertex_index" : "vertex_indices";
                const std::string h = std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
                                      " 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
                                      "element face 1\nproperty list " +
                                      ct + " " + it + " " + list_name + "\nend_header\n";
                Bytes b(big);
                for (int v = 0; v < 4; ++v) b.put(float(v & 1)).put(float(v >> 1)).put(0.0f);
                const auto put_as = [&b](const char* type, int value) {
                    const std::string t = type;
                    if (t == "uchar" || t == "uint8") b.put(std::uint8_t(value));
                    else if (t == "char") b.put(std::int8_t(value));
                    else if (t == "ushort") b.put(std::uint16_t(value));
                    else if (t == "short") b.put(std::int16_t(value));
                    else if (t == "uint" || t == "uint32") b.put(std::uint32_t(value));
                    else b.put(std::int32_t(value));
                };
                put_as(ct, 4);
                for (int v : {0, 1, 3, 2}) put_as(it, v);
                ReadReport report;
                const Scan s = read_string(h + b.str(), {}, &report);
                ASSERT_EQ(s.mesh.triangles.size(), 2u) << ct << " " << it;
                EXPECT_EQ(s.mesh.triangles[0], (Triangle{0, 1, 3}));
                EXPECT_EQ(s.mesh.triangles[1], (Triangle{0, 3, 2}));
                EXPECT_EQ(report.triangulated_polygons, 1u);
            }
}

TEST(PlyRead, PolygonsAreFannedAndFacePropertiesFollow) {
    ReadReport report;
    const Scan s = read_string(
        "ply\nformat ascii 1.0\nelement vertex 6\nproperty float x\nproperty float y\nproperty float z\n"
        "element face 3\nproperty list uchar int vertex_indices\nproperty uchar red\nproperty int scan\nend_header\n"
        "0 0 0\n1 0 0\n2 1 0\n1 2 0\n0 1 0\n3 3 0\n"
        "5 0 1 2 3 4 10 7\n3 0 4 5 20 8\n4 1 2 3 4 30 9\n",
        {}, &report);
    ASSERT_EQ(s.mesh.triangles.size(), 3u + 1u + 2u);
    EXPECT_EQ(s.mesh.triangles[0], (Triangle{0, 1, 2}));
    EXPECT_EQ(s.mesh.triangles[1], (Triangle{0, 2, 3}));
    EXPECT_EQ(s.mesh.triangles[2], (Triangle{0, 3, 4}));
    EXPECT_EQ(s.mesh.triangles[3], (Triangle{0, 4, 5}));
    EXPECT_EQ(s.mesh.triangles[5], (Triangle{1, 3, 4}));
    EXPECT_EQ(report.triangulated_polygons, 2u);
    ASSERT_EQ(s.mesh.face_properties.size(), 1u);
    EXPECT_EQ(s.mesh.face_properties[0].name, "red");
    EXPECT_EQ(s.mesh.face_properties[0].values, (std::vector<double>{10, 10, 10, 20, 30, 30}));
    EXPECT_EQ(s.mesh.face_scan, (std::vector<Index>{7, 7, 7, 8, 9, 9}));
}

TEST(PlyRead, VertexScanAndNamedPropertiesKept) {
    const Scan s = read_string(
        "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
        "property float nx\nproperty uchar red\nproperty ushort scan\nproperty float confidence\nend_header\n"
        "0 0 0 0.5 200 3 0.25\n1 1 1 -0.5 17 4 1\n");
    EXPECT_EQ(s.mesh.vertex_scan, (std::vector<Index>{3, 4}));
    ASSERT_EQ(s.mesh.vertex_properties.size(), 3u);
    EXPECT_EQ(s.mesh.vertex_properties[0].name, "nx");
    EXPECT_EQ(s.mesh.vertex_properties[1].name, "red");
    EXPECT_EQ(s.mesh.vertex_properties[1].type, ScalarType::UInt8);
    EXPECT_EQ(s.mesh.vertex_properties[1].values, (std::vector<double>{200, 17}));
    EXPECT_EQ(s.mesh.vertex_properties[2].name, "confidence");
    EXPECT_EQ(find_property(s.mesh.vertex_properties, "scan"), nullptr);
}

// Unknown elements, with and without lists, before and after the known ones, in every format.
std::string unknown_elements_file(PlyEncoding e) {
    const bool ascii = e == PlyEncoding::Ascii, big = e == PlyEncoding::BinaryBigEndian;
    std::string h = std::string("ply\nformat ") +
                    (ascii ? "ascii" : big ? "binary_big_endian" : "binary_little_endian") +
                    " 1.0\nelement camera 1\nproperty float view_px\nproperty double focal\n"
                    "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                    "property list uchar float weird\n"
                    "element tristrips 2\nproperty list int int vertex_indices\nproperty short flag\n"
                    "element face 1\nproperty list uchar int vertex_indices\nproperty list uchar float texcoord\n"
                    "element material 2\nproperty uchar ambient\nend_header\n";
    if (ascii)
        return h + "1.5 2.5\n0 0 0 2 1 2\n1 0 0 0\n0 1 0 1 7\n3 0 1 2 -1\n1 5 6\n3 0 1 2 6 0 0 1 0 0 1\n"
                   "7\n8\n";
    Bytes b(big);
    b.put(1.5f).put(2.5);
    b.put(0.f).put(0.f).put(0.f).put(std::uint8_t(2)).put(1.f).put(2.f);
    b.put(1.f).put(0.f).put(0.f).put(std::uint8_t(0));
    b.put(0.f).put(1.f).put(0.f).put(std::uint8_t(1)).put(7.f);
    b.put(std::int32_t(3)).put(std::int32_t(0)).put(std::int32_t(1)).put(std::int32_t(2)).put(std::int16_t(-1));
    b.put(std::int32_t(1)).put(std::int32_t(5)).put(std::int16_t(6));
    b.put(std::uint8_t(3)).put(std::int32_t(0)).put(std::int32_t(1)).put(std::int32_t(2));
    b.put(std::uint8_t(6));
    for (float f : {0.f, 0.f, 1.f, 0.f, 0.f, 1.f}) b.put(f);
    b.put(std::uint8_t(7)).put(std::uint8_t(8));
    return h + b.str();
}

TEST(PlyRead, UnknownElementsSkippedInEveryFormat) {
    for (PlyEncoding e : {PlyEncoding::Ascii, PlyEncoding::BinaryLittleEndian, PlyEncoding::BinaryBigEndian}) {
        ReadReport report;
        const Scan s = read_string(unknown_elements_file(e), {}, &report);
        ASSERT_EQ(s.mesh.positions.size(), 3u);
        EXPECT_EQ(s.mesh.positions[2], (Vec3{0, 1, 0}));
        ASSERT_EQ(s.mesh.triangles.size(), 1u);
        EXPECT_EQ(s.mesh.triangles[0], (Triangle{0, 1, 2}));
        EXPECT_TRUE(s.mesh.vertex_properties.empty());
        // camera, tristrips, material skipped; the vertex list and texcoord noted
        EXPECT_GE(report.warnings.size(), 5u);
        bool no_trailing = true;
        for (const auto& w : report.warnings) no_trailing = no_trailing && w.find("after the last") == std::string::npos;
        EXPECT_TRUE(no_trailing);
    }
}

TEST(PlyRead, EmptyMesh) {
    const Scan s = read_string(
        "ply\nformat binary_little_endian 1.0\nelement vertex 0\nproperty float x\nproperty float y\n"
        "property float z\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n");
    EXPECT_TRUE(s.mesh.positions.empty());
    EXPECT_TRUE(s.mesh.triangles.empty());
}

TEST(PlyRead, NonFiniteDroppedWithTheirFaces) {
    ReadOptions o;
    o.non_finite = NonFinitePolicy::Drop;
    ReadReport report;
    const Scan s = read_string(
        "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
        "property float confidence\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n"
        "0 0 0 0.1\nnan 0 0 0.2\n1 0 0 0.3\n0 1 0 0.4\n3 0 1 2\n3 0 2 3\n",
        o, &report);
    EXPECT_EQ(report.dropped_non_finite_vertices, 1u);
    EXPECT_EQ(report.dropped_faces, 1u);
    ASSERT_EQ(s.mesh.positions.size(), 3u);
    ASSERT_EQ(s.mesh.triangles.size(), 1u);
    EXPECT_EQ(s.mesh.triangles[0], (Triangle{0, 1, 2}));
    EXPECT_EQ(find_property(s.mesh.vertex_properties, "confidence")->values,
              (std::vector<double>{double(0.1f), double(0.3f), double(0.4f)}));
}

// ---------------------------------------------------------------------------------------------
// Writing and round trips.

TriangleMesh sample_mesh(ScalarType position_type) {
    TriangleMesh m;
    m.position_type = position_type;
    for (int i = 0; i < 5; ++i) {
        const double x = 0.1 * i + 1e-9 * i * i, y = std::sqrt(2.0) * i, z = -1.0 / (i + 3);
        m.positions.push_back(position_type == ScalarType::Float32
                                  ? Vec3{double(float(x)), double(float(y)), double(float(z))}
                                  : Vec3{x, y, z});
    }
    m.triangles = {{0, 1, 2}, {0, 2, 3}, {3, 2, 4}};
    add_property(m.vertex_properties, "nx", ScalarType::Float32, 5, double(0.7f));
    add_property(m.vertex_properties, "red", ScalarType::UInt8, 5, 255);
    add_property(m.vertex_properties, "c", ScalarType::Int8, 5, -128);
    add_property(m.vertex_properties, "s", ScalarType::Int16, 5, -300);
    add_property(m.vertex_properties, "us", ScalarType::UInt16, 5, 65535);
    add_property(m.vertex_properties, "i", ScalarType::Int32, 5, -2147483648.0);
    add_property(m.vertex_properties, "ui", ScalarType::UInt32, 5, 4294967295.0);
    add_property(m.vertex_properties, "d", ScalarType::Float64, 5, 0.1);
    for (int i = 0; i < 5; ++i) m.vertex_properties.back().values[std::size_t(i)] = std::nextafter(1.0 / 3, 1.0) * i;
    add_property(m.face_properties, "quality", ScalarType::Float32, 3, double(0.3f));
    add_property(m.face_properties, "flags", ScalarType::UInt8, 3, 9);
    m.vertex_scan = {0, 0, 1, 1, 2};
    m.face_scan = {0, 1, 2};
    m.comments = {"zipper output", ""};
    m.obj_info = {"num_cols 2"};
    return m;
}

void expect_same_mesh(const TriangleMesh& a, const TriangleMesh& b) {
    ASSERT_EQ(a.positions.size(), b.positions.size());
    for (std::size_t i = 0; i < a.positions.size(); ++i)
        for (int k = 0; k < 3; ++k) EXPECT_EQ(bits(a.positions[i][k]), bits(b.positions[i][k])) << i << " " << k;
    EXPECT_EQ(a.position_type, b.position_type);
    EXPECT_EQ(a.triangles, b.triangles);
    ASSERT_EQ(a.vertex_properties.size(), b.vertex_properties.size());
    for (std::size_t k = 0; k < a.vertex_properties.size(); ++k) {
        EXPECT_EQ(a.vertex_properties[k].name, b.vertex_properties[k].name);
        EXPECT_EQ(a.vertex_properties[k].type, b.vertex_properties[k].type);
        EXPECT_EQ(a.vertex_properties[k].values, b.vertex_properties[k].values) << a.vertex_properties[k].name;
    }
    ASSERT_EQ(a.face_properties.size(), b.face_properties.size());
    for (std::size_t k = 0; k < a.face_properties.size(); ++k) {
        EXPECT_EQ(a.face_properties[k].name, b.face_properties[k].name);
        EXPECT_EQ(a.face_properties[k].type, b.face_properties[k].type);
        EXPECT_EQ(a.face_properties[k].values, b.face_properties[k].values);
    }
    EXPECT_EQ(a.vertex_scan, b.vertex_scan);
    EXPECT_EQ(a.face_scan, b.face_scan);
    EXPECT_EQ(a.comments, b.comments);
    EXPECT_EQ(a.obj_info, b.obj_info);
}

class PlyRoundTrip : public ::testing::TestWithParam<std::tuple<PlyEncoding, ScalarType>> {};

TEST_P(PlyRoundTrip, KeepsPositionsBitExactAndEveryProperty) {
    const auto [encoding, position_type] = GetParam();
    const TriangleMesh m = sample_mesh(position_type);
    const std::string bytes = write_string(m, encoding);
    const Scan back = read_string(bytes);
    expect_same_mesh(m, back.mesh);
    // And again, through the file-level API with its atomic write.
    const std::string path = test::temp_path("roundtrip.ply");
    WriteOptions w;
    w.ply_encoding = encoding;
    write_mesh(path, m, w);
    expect_same_mesh(m, io::read_ply(path, {}, nullptr).mesh);
}

INSTANTIATE_TEST_SUITE_P(AllEncodings, PlyRoundTrip,
                         ::testing::Combine(::testing::Values(PlyEncoding::Ascii, PlyEncoding::BinaryLittleEndian,
                                                              PlyEncoding::BinaryBigEndian),
                                            ::testing::Values(ScalarType::Float32, ScalarType::Float64)));

TEST(PlyWrite, HeaderLayout) {
    const std::string s = write_string(sample_mesh(ScalarType::Float32), PlyEncoding::BinaryLittleEndian);
    const std::string head = s.substr(0, s.find("end_header\n") + 11);
    EXPECT_EQ(head.rfind("ply\nformat binary_little_endian 1.0\ncomment zipper output\ncomment \nobj_info num_cols 2\n"
                         "element vertex 5\nproperty float x\nproperty float y\nproperty float z\n",
                         0),
              0u);
    EXPECT_NE(head.find("property double d\nproperty int scan\nelement face 3\n"
                        "property list uchar int vertex_indices\nproperty float quality\nproperty uchar flags\n"
                        "property int scan\nend_header\n"),
              std::string::npos);
    // 5 vertices x (3 float + 8 properties + scan) and 3 faces x (1 + 12 + 4 + 1 + 4).
    const std::size_t vertex_bytes = 3 * 4 + 4 + 1 + 1 + 2 + 2 + 4 + 4 + 8 + 4;
    EXPECT_EQ(s.size() - head.size(), 5 * vertex_bytes + 3 * (1 + 12 + 4 + 1 + 4));
}

TEST(PlyWrite, DefaultEncodingIsBinaryLittleEndian) {
    const std::string path = test::temp_path("default.ply");
    write_mesh(path, sample_mesh(ScalarType::Float32));
    std::ifstream in(path, std::ios::binary);
    std::string first, second;
    std::getline(in, first);
    std::getline(in, second);
    EXPECT_EQ(second, "format binary_little_endian 1.0");
}

TEST(PlyWrite, AsciiUsesShortestFloats) {
    TriangleMesh m;
    m.positions = {{double(0.1f), double(1e-7f), 3}};
    const std::string s = write_string(m, PlyEncoding::Ascii);
    EXPECT_NE(s.find("end_header\n0.1 1e-07 3\n"), std::string::npos) << s;
}

TEST(PlyWrite, RejectsNamesThatBreakTheHeader) {
    TriangleMesh m = sample_mesh(ScalarType::Float32);
    add_property(m.vertex_properties, "two words", ScalarType::Float32, 5);
    EXPECT_THROW(write_string(m, PlyEncoding::Ascii), InvalidInput);
    TriangleMesh m2 = sample_mesh(ScalarType::Float32);
    add_property(m2.vertex_properties, "x", ScalarType::Float32, 5);
    EXPECT_THROW(write_string(m2, PlyEncoding::Ascii), InvalidInput);
}

}  // namespace
}  // namespace meshzipper
