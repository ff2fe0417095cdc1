// Malformed PLY input: every case is an InvalidInput that names the file and the line (ASCII, and
// the header) or the byte offset (binary body). None may crash, hang or allocate what the file
// cannot hold.
#include <meshzipper/errors.h>
#include <meshzipper/io.h>

#include "io/formats.h"
#include "support/test_data.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>

namespace meshzipper {
namespace {

const std::string kXyz = "property float x\nproperty float y\nproperty float z\n";
const std::string kAscii = "ply\nformat ascii 1.0\n";
const std::string kBinary = "ply\nformat binary_little_endian 1.0\n";
const std::string kFace = "element face 1\nproperty list uchar int vertex_indices\n";

template <typename T>
std::string le(T v) {  // tests run on little-endian hosts (x86-64, arm64)
    std::string s(sizeof(T), '\0');
    std::memcpy(s.data(), &v, sizeof(T));
    return s;
}

std::string floats(std::initializer_list<float> v) {
    std::string s;
    for (float f : v) s += le(f);
    return s;
}

/// Expects InvalidInput whose message names bad.ply and contains `location` (e.g. "line 5").
void expect_bad(const std::string& content, const std::string& location, const ReadOptions& o = {}) {
    try {
        read_ply_buffer(content.data(), content.size(), "bad.ply", o);
        ADD_FAILURE() << "no error for a file expected to fail at " << location;
    } catch (const InvalidInput& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("bad.ply"), std::string::npos) << msg;
        EXPECT_NE(msg.find(location), std::string::npos) << "expected '" << location << "' in: " << msg;
    }
}

TEST(PlyBadInput, EmptyFile) { expect_bad("", "line 1"); }

TEST(PlyBadInput, WrongMagic) { expect_bad("plyx\nformat ascii 1.0\nend_header\n", "line 1"); }

TEST(PlyBadInput, BinaryGarbage) { expect_bad(std::string("\x89PNG\r\n\x1a\n\0\0", 10), "line 1"); }

TEST(PlyBadInput, TruncatedHeader) {
    expect_bad(kAscii + "element vertex 1\n" + kXyz, "line 6: truncated header");
}

TEST(PlyBadInput, TruncatedHeaderInsideALine) { expect_bad(kAscii + "element vert", "line 3"); }

TEST(PlyBadInput, UnknownFormat) {
    expect_bad("ply\nformat binary_middle_endian 1.0\nend_header\n", "line 2");
}

TEST(PlyBadInput, BadFormatVersion) { expect_bad("ply\nformat ascii 2.0\nend_header\n", "line 2"); }

TEST(PlyBadInput, MissingFormat) { expect_bad("ply\nelement vertex 0\n" + kXyz + "end_header\n", "line 2"); }

TEST(PlyBadInput, PropertyBeforeAnyElement) {
    expect_bad(kAscii + "property float x\nelement vertex 0\nend_header\n", "line 3");
}

TEST(PlyBadInput, UnknownKeyword) { expect_bad(kAscii + "elephant vertex 1\nend_header\n", "line 3"); }

TEST(PlyBadInput, UnknownPropertyType) {
    expect_bad(kAscii + "element vertex 1\nproperty float x\nproperty real y\nend_header\n", "line 5");
}

TEST(PlyBadInput, FloatListCount) {
    expect_bad(kAscii + "element vertex 0\n" + kXyz +
                   "element face 0\nproperty list float int vertex_indices\nend_header\n",
               "line 8");
}

TEST(PlyBadInput, NegativeElementCount) {
    expect_bad(kAscii + "element vertex -1\n" + kXyz + "end_header\n", "line 3");
}

TEST(PlyBadInput, DuplicateElement) {
    expect_bad(kAscii + "element vertex 0\n" + kXyz + "element vertex 0\nend_header\n", "line 7");
}

TEST(PlyBadInput, DuplicateProperty) {
    expect_bad(kAscii + "element vertex 0\n" + kXyz + "property float x\nend_header\n", "line 7");
}

TEST(PlyBadInput, MissingCoordinate) {
    expect_bad(kAscii + "element vertex 1\nproperty float x\nproperty float y\nend_header\n0 0\n", "line 3");
}

TEST(PlyBadInput, NoVertexElement) { expect_bad(kAscii + "element thing 0\nend_header\n", "bad.ply: line"); }

TEST(PlyBadInput, FaceWithoutIndexList) {
    expect_bad(kAscii + "element vertex 0\n" + kXyz + "element face 0\nproperty int a\nend_header\n",
               "line 7");
}

TEST(PlyBadInput, CountLargerThanTheFileAscii) {
    expect_bad(kAscii + "element vertex 4000000000\n" + kXyz + "end_header\n0 0 0\n", "line 3");
}

TEST(PlyBadInput, CountLargerThanTheFileBinary) {
    const std::string body = floats({0, 0, 0});
    const std::string file = kBinary + "element vertex 18446744073709551615\n" + kXyz + "end_header\n" + body;
    expect_bad(file, "byte offset " + std::to_string(file.size()));
}

TEST(PlyBadInput, HugeFaceCountBinary) {
    const std::string file = kBinary + "element vertex 1\n" + kXyz + "element face 1000000000\n" +
                             "property list uint int vertex_indices\nend_header\n" + floats({0, 0, 0});
    expect_bad(file, "byte offset " + std::to_string(file.size()));
}

TEST(PlyBadInput, TruncatedBodyAscii) {
    expect_bad(
        kAscii + "element vertex 3\n" + kXyz + "end_header\n0.000000 0.000000 0.000000\n0.000000 0 0\n",
        "line 10: truncated body");
}

TEST(PlyBadInput, TruncatedBodyBinaryVertices) {
    const std::string head = kBinary + "element vertex 2\n" + kXyz + "end_header\n";
    const std::string file = head + floats({0, 0, 0, 1, 1});
    expect_bad(file, "byte offset " + std::to_string(file.size()));
}

TEST(PlyBadInput, TruncatedBodyBinaryFaces) {
    const std::string head = kBinary + "element vertex 3\n" + kXyz + "element face 2\n" +
                             "property list uchar int vertex_indices\nend_header\n";
    const std::string body = floats({0, 0, 0, 1, 0, 0, 0, 1, 0}) + le<std::uint8_t>(3) + le(0) + le(1) +
                             le(2) + le<std::uint8_t>(3) + le(0) + le<std::int16_t>(1);
    expect_bad(head + body, "byte offset " + std::to_string(head.size() + 36 + 13 + 1));
}

TEST(PlyBadInput, BinaryListLongerThanTheFile) {
    const std::string head = kBinary + "element vertex 3\n" + kXyz + "element face 1\n" +
                             "property list uint int vertex_indices\nend_header\n";
    const std::string body =
        floats({0, 0, 0, 1, 0, 0, 0, 1, 0}) + le<std::uint32_t>(4000000000u) + le(0) + le(1) + le(2);
    expect_bad(head + body, "byte offset " + std::to_string(head.size() + 36 + 4));
}

TEST(PlyBadInput, NegativeIndexAscii) {
    expect_bad(kAscii + "element vertex 3\n" + kXyz + kFace + "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n",
               "line 13");
}

TEST(PlyBadInput, IndexOutOfRangeAscii) {
    expect_bad(kAscii + "element vertex 3\n" + kXyz + kFace + "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n",
               "line 13");
}

TEST(PlyBadInput, NegativeIndexBinary) {
    const std::string head = kBinary + "element vertex 3\n" + kXyz + kFace + "end_header\n";
    const std::string body =
        floats({0, 0, 0, 1, 0, 0, 0, 1, 0}) + le<std::uint8_t>(3) + le(0) + le(-5) + le(2);
    expect_bad(head + body, "byte offset " + std::to_string(head.size() + 36 + 1 + 4));
}

TEST(PlyBadInput, IndexOutOfRangeBinary) {
    const std::string head = kBinary + "element vertex 3\n" + kXyz + kFace + "end_header\n";
    const std::string body =
        floats({0, 0, 0, 1, 0, 0, 0, 1, 0}) + le<std::uint8_t>(3) + le(0) + le(1) + le(2000000);
    expect_bad(head + body, "byte offset " + std::to_string(head.size() + 36 + 1 + 8));
}

// Indices of a float type that no integer holds: the message quotes the value as read (the fuzzer
// found the cast to an integer for that message to be undefined behaviour).
TEST(PlyBadInput, HugeFloatIndexBinary) {
    const std::string head = kBinary + "element vertex 3\n" + kXyz +
                             "element face 1\nproperty list uchar double vertex_indices\nend_header\n";
    const std::string body =
        floats({0, 0, 0, 1, 0, 0, 0, 1, 0}) + le<std::uint8_t>(3) + le(0.0) + le(2.84916e154) + le(2.0);
    expect_bad(head + body, "byte offset " + std::to_string(head.size() + 36 + 1 + 8) +
                                ": face vertex index 2.84916e+154");
}

TEST(PlyBadInput, NanIndexBinary) {
    const std::string head = kBinary + "element vertex 3\n" + kXyz +
                             "element face 1\nproperty list uchar float vertex_indices\nend_header\n";
    const std::string body = floats({0, 0, 0, 1, 0, 0, 0, 1, 0}) + le<std::uint8_t>(3) + floats({0, NAN, 2});
    expect_bad(head + body, "face vertex index nan");
}

TEST(PlyBadInput, HugeFloatIndexAscii) {
    expect_bad(
        kAscii + "element vertex 3\n" + kXyz +
            "element face 1\nproperty list uchar double vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n"
            "3 0 -1e300 2\n",
        "line 13");
}

TEST(PlyBadInput, HugeScanProperty) {
    expect_bad(kAscii + "element vertex 1\n" + kXyz + "property double scan\nend_header\n0 0 0 1e300\n",
               "= 1e+300");
}

TEST(PlyBadInput, FaceWithTwoCornersAscii) {
    expect_bad(kAscii + "element vertex 3\n" + kXyz + kFace + "end_header\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n",
               "line 13");
}

TEST(PlyBadInput, FaceWithZeroCornersBinary) {
    const std::string head = kBinary + "element vertex 3\n" + kXyz + kFace + "end_header\n";
    const std::string body = floats({0, 0, 0, 1, 0, 0, 0, 1, 0}) + le<std::uint8_t>(0);
    expect_bad(head + body, "byte offset " + std::to_string(head.size() + 36 + 1));
}

TEST(PlyBadInput, NanCoordinateAscii) {
    expect_bad(kAscii + "element vertex 3\n" + kXyz + "end_header\n0 0 0\n1 nan 0\n0 1 0\n",
               "line 9: vertex 1");
}

TEST(PlyBadInput, InfCoordinateBinary) {
    const std::string head = kBinary + "element vertex 3\n" + kXyz + "end_header\n";
    const std::string body = floats({0, 0, 0, 1, 0, 0, 0, 1, std::numeric_limits<float>::infinity()});
    expect_bad(head + body, "byte offset " + std::to_string(head.size() + 24) + ": vertex 2");
}

TEST(PlyBadInput, NanCoordinateDroppedOnRequest) {
    const std::string file =
        kAscii + "element vertex 3\n" + kXyz + kFace + "end_header\n0 0 0\n1 inf 0\n0 1 0\n3 0 1 2\n";
    ReadOptions o;
    o.non_finite = NonFinitePolicy::Drop;
    ReadReport r;
    const Scan s = read_ply_buffer(file.data(), file.size(), "bad.ply", o, &r);
    EXPECT_EQ(s.mesh.positions.size(), 2u);
    EXPECT_TRUE(s.mesh.triangles.empty());
    EXPECT_EQ(r.dropped_non_finite_vertices, 1u);
    EXPECT_EQ(r.dropped_faces, 1u);
    ASSERT_FALSE(r.warnings.empty());
    EXPECT_NE(r.warnings.back().find("bad.ply"), std::string::npos);
}

TEST(PlyBadInput, NonNumericToken) {
    expect_bad(kAscii + "element vertex 2\n" + kXyz + "end_header\n0 0 0\n1 zero 0\n", "line 9");
}

TEST(PlyBadInput, NumberWithGarbageSuffix) {
    expect_bad(kAscii + "element vertex 2\n" + kXyz + "end_header\n0 0 0\n1 2.5x 0\n", "line 9");
}

TEST(PlyBadInput, FloatWhereAnIntIsExpected) {
    expect_bad(kAscii + "element vertex 1\n" + kXyz + "property uchar red\nend_header\n0 0 0 1.5\n",
               "line 9");
}

TEST(PlyBadInput, IntegerOutOfRangeForItsType) {
    expect_bad(kAscii + "element vertex 1\n" + kXyz + "property uchar red\nend_header\n0 0 0 256\n",
               "line 9");
}

TEST(PlyBadInput, TooManyValuesOnALine) {
    expect_bad(kAscii + "element vertex 2\n" + kXyz + "end_header\n0 0 0\n1 1 1 1\n", "line 9");
}

TEST(PlyBadInput, TooFewValuesOnALine) {
    expect_bad(kAscii + "element vertex 2\n" + kXyz + "end_header\n0 0\n1 1 1\n1 1 1\n", "line 8");
}

TEST(PlyBadInput, FaceLineWithTooFewIndices) {
    expect_bad(kAscii + "element vertex 3\n" + kXyz + kFace + "end_header\n0 0 0\n1 0 0\n0 1 0\n4 0 1 2\n",
               "line 13");
}

TEST(PlyBadInput, NegativeScanProperty) {
    expect_bad(kAscii + "element vertex 1\n" + kXyz + "property int scan\nend_header\n0 0 0 -1\n",
               "vertex 0");
}

std::string grid_file(int cols, int rows, int entries, const std::string& cells) {
    return kAscii + "obj_info num_cols " + std::to_string(cols) + "\nobj_info num_rows " +
           std::to_string(rows) + "\nelement vertex 2\n" + kXyz + "element range_grid " +
           std::to_string(entries) + "\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n" +
           cells;
}

TEST(PlyBadInput, RangeGridSizeDisagreesWithColsTimesRows) {
    expect_bad(grid_file(2, 2, 3, "1 0\n1 1\n0\n"), "line 9");
}

TEST(PlyBadInput, RangeGridWithoutColsAndRows) {
    const std::string f = kAscii + "element vertex 0\n" + kXyz + "element range_grid 0\n" +
                          "property list uchar int vertex_indices\nend_header\n";
    expect_bad(f, "line 7");
}

TEST(PlyBadInput, RangeGridEntryWithTwoVertices) {
    expect_bad(grid_file(2, 1, 2, "1 0\n2 0 1\n"), "line 15");
}

TEST(PlyBadInput, RangeGridIndexOutOfRange) { expect_bad(grid_file(2, 1, 2, "1 0\n1 2\n"), "line 15"); }

TEST(PlyBadInput, ErrorNamesThePathWhenReadFromAFile) {
    const std::string path = test::temp_path("bad_body.ply");
    {
        std::ofstream out(path, std::ios::binary);
        out << kAscii << "element vertex 1\n" << kXyz << "end_header\n0 0 x\n";
    }
    try {
        io::read_ply(path, {}, nullptr);
        ADD_FAILURE() << "no error";
    } catch (const InvalidInput& e) {
        EXPECT_NE(std::string(e.what()).find(path + ": line 8"), std::string::npos) << e.what();
    }
}

TEST(PlyBadInput, MissingFileIsAnIoError) {
    EXPECT_THROW(io::read_ply(test::temp_path("does_not_exist.ply"), {}, nullptr), IoError);
}

}  // namespace
}  // namespace meshzipper
