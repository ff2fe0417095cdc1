// The mesh model (src/core/mesh.cpp) and the transform maths (src/core/types.cpp).
#include <meshzipper/errors.h>
#include <meshzipper/mesh.h>
#include <meshzipper/scan.h>
#include <meshzipper/types.h>

#include <gtest/gtest.h>

#include <cmath>

namespace meshzipper {
namespace {

constexpr double kPi = 3.14159265358979323846;

void expect_near(Vec3 a, Vec3 b, double tol = 1e-12) {
    EXPECT_NEAR(a.x, b.x, tol);
    EXPECT_NEAR(a.y, b.y, tol);
    EXPECT_NEAR(a.z, b.z, tol);
}

TriangleMesh quad() {
    TriangleMesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
    m.triangles = {{0, 1, 2}, {1, 3, 2}};
    return m;
}

TEST(Transform, PointVectorAndComposition) {
    const Transform t = Transform::from_rotation_translation({0, -1, 0, 1, 0, 0, 0, 0, 1}, {1, 2, 3});
    expect_near(t.apply_point({1, 0, 0}), {1, 3, 3});
    expect_near(t.apply_vector({1, 0, 0}), {0, 1, 0});  // no translation for directions
    EXPECT_TRUE(t.is_rigid());
    EXPECT_FALSE(t.is_identity());
    EXPECT_TRUE(Transform::identity().is_identity());
    // (a * b) applies b first.
    const Transform shift = Transform::from_rotation_translation({1, 0, 0, 0, 1, 0, 0, 0, 1}, {10, 0, 0});
    expect_near((t * shift).apply_point({0, 0, 0}), t.apply_point({10, 0, 0}));
    expect_near((shift * t).apply_point({0, 0, 0}), {11, 2, 3});
}

TEST(Transform, QuaternionIsHamiltonAndNormalised) {
    // 90 degrees about z: x goes to y.
    const double h = std::sqrt(0.5);
    const Transform r = Transform::from_quaternion(h, 0, 0, h, {0, 0, 1});
    expect_near(r.apply_point({1, 0, 0}), {0, 1, 1});
    EXPECT_TRUE(r.is_rigid());
    // A non-unit quaternion gives the same rotation.
    const Transform s = Transform::from_quaternion(3 * h, 0, 0, 3 * h);
    expect_near(s.apply_vector({1, 0, 0}), {0, 1, 0});
    EXPECT_TRUE(s.is_rigid());
    // The data README's worked example: bun045 reads (x,y,z,w) and conjugates.
    const Transform bun045 = Transform::from_quaternion(0.955586, -0.00548449, 0.294635, 0.0038555,
                                                        {-0.0520211, -0.000383981, -0.0109223});
    expect_near(bun045.apply_point({-0.0075, 0.0342091, 0.0703997}), {-0.018942368, 0.034688879, 0.051193095},
                1e-6);
}

TEST(Transform, ApplyNormalUsesInverseTranspose) {
    // A non-uniform scale: the plane x + y = 1 has normal (1,1,0)/sqrt2; after scaling x by 2 the
    // plane is x/2 + y = 1, normal (1,2,0)/sqrt5 -- not the scaled normal (2,1,0).
    const Transform scale = Transform::from_rotation_translation({2, 0, 0, 0, 1, 0, 0, 0, 1}, {5, 5, 5});
    EXPECT_FALSE(scale.is_rigid());
    expect_near(scale.apply_normal(normalized({1, 1, 0})), normalized({1, 2, 0}));
    // A mirror: still the inverse transpose; the negative determinant does not flip the result.
    const Transform mirror = Transform::from_rotation_translation({-1, 0, 0, 0, 1, 0, 0, 0, 1}, {});
    expect_near(mirror.apply_normal({0, 0, 1}), {0, 0, 1});
    EXPECT_FALSE(mirror.is_rigid());
    // For a rotation it equals apply_vector.
    const Transform rot = Transform::from_quaternion(std::cos(0.3), std::sin(0.3), 0, 0);
    expect_near(rot.apply_normal({0, 1, 0}), rot.apply_vector({0, 1, 0}));
}

TEST(ScalarTypes, NamesSizesAndCasts) {
    EXPECT_EQ(scalar_type_name(ScalarType::UInt8), "uchar");
    EXPECT_EQ(scalar_type_name(ScalarType::Float32), "float");
    EXPECT_EQ(scalar_type_size(ScalarType::Int16), 2);
    EXPECT_EQ(scalar_type_size(ScalarType::Float64), 8);
    EXPECT_TRUE(is_integer_type(ScalarType::Int32));
    EXPECT_FALSE(is_integer_type(ScalarType::Float32));
    EXPECT_EQ(cast_to_type(300.4, ScalarType::UInt8), 255);
    EXPECT_EQ(cast_to_type(-3.6, ScalarType::Int8), -4);
    EXPECT_EQ(cast_to_type(0.1, ScalarType::Float32), double(0.1f));
    EXPECT_EQ(cast_to_type(0.1, ScalarType::Float64), 0.1);
}

TEST(Mesh, PropertiesAndNormals) {
    TriangleMesh m = quad();
    EXPECT_FALSE(has_normals(m));
    set_vertex_normals(m, compute_vertex_normals(m));
    ASSERT_TRUE(has_normals(m));
    expect_near(vertex_normal(m, 3), {0, 0, 1});
    PropertyArray& c = add_property(m.vertex_properties, "confidence", ScalarType::Float32, 4, 0.5);
    EXPECT_EQ(c.values.size(), 4u);
    EXPECT_EQ(confidence_property(m), find_property(m.vertex_properties, "confidence"));
    EXPECT_EQ(&add_property(m.vertex_properties, "confidence", ScalarType::Float32, 4),
              confidence_property(m));
    EXPECT_NO_THROW(validate_layout(m));
}

TEST(Mesh, ValidateLayoutRejectsBadArrays) {
    TriangleMesh m = quad();
    m.triangles.push_back({0, 1, 9});
    EXPECT_THROW(validate_layout(m), InvalidInput);
    m = quad();
    add_property(m.vertex_properties, "red", ScalarType::UInt8, 3);
    EXPECT_THROW(validate_layout(m), InvalidInput);
    m = quad();
    add_property(m.face_properties, "q", ScalarType::Float32, 1);
    EXPECT_THROW(validate_layout(m), InvalidInput);
    m = quad();
    m.vertex_scan = {0, 0};
    EXPECT_THROW(validate_layout(m), InvalidInput);
    m = quad();
    m.face_scan = {0};
    EXPECT_THROW(validate_layout(m), InvalidInput);
}

TEST(Mesh, TransformMeshRotatesNormals) {
    TriangleMesh m = quad();
    set_vertex_normals(m, std::vector<Vec3>(4, {0, 0, 1}));
    const Transform t = Transform::from_quaternion(std::cos(kPi / 4), std::sin(kPi / 4), 0, 0, {0, 0, 2});
    transform_mesh(m, t);  // 90 degrees about x: +z goes to -y
    expect_near(m.positions[2], {0, 0, 3});
    expect_near(vertex_normal(m, 0), {0, -1, 0}, 1e-7);  // stored as float
}

TEST(Mesh, AppendMatchesPropertiesByName) {
    TriangleMesh a = quad(), b = quad();
    add_property(a.vertex_properties, "red", ScalarType::UInt8, 4, 200);
    add_property(b.vertex_properties, "confidence", ScalarType::Float32, 4, 0.5);
    a.vertex_scan.assign(4, 0);
    a.face_scan.assign(2, 0);
    b.vertex_scan.assign(4, 1);
    b.face_scan.assign(2, 1);
    b.position_type = ScalarType::Float64;
    append_mesh(a, b);
    ASSERT_EQ(a.positions.size(), 8u);
    ASSERT_EQ(a.triangles.size(), 4u);
    EXPECT_EQ(a.triangles[2], (Triangle{4, 5, 6}));  // b's indices shifted
    const PropertyArray* red = find_property(a.vertex_properties, "red");
    const PropertyArray* conf = find_property(a.vertex_properties, "confidence");
    ASSERT_TRUE(red && conf);
    EXPECT_EQ(red->values, (std::vector<double>{200, 200, 200, 200, 0, 0, 0, 0}));
    EXPECT_EQ(conf->values, (std::vector<double>{0, 0, 0, 0, 0.5, 0.5, 0.5, 0.5}));
    EXPECT_EQ(a.vertex_scan, (std::vector<Index>{0, 0, 0, 0, 1, 1, 1, 1}));
    EXPECT_EQ(a.face_scan, (std::vector<Index>{0, 0, 1, 1}));
    EXPECT_EQ(a.position_type, ScalarType::Float64);
    EXPECT_NO_THROW(validate_layout(a));
}

TEST(Mesh, AppendFillsMissingProvenanceWithZero) {
    TriangleMesh a = quad(), b = quad();
    b.vertex_scan.assign(4, 3);
    append_mesh(a, b);
    EXPECT_EQ(a.vertex_scan, (std::vector<Index>{0, 0, 0, 0, 3, 3, 3, 3}));
    EXPECT_TRUE(a.face_scan.empty());
    EXPECT_NO_THROW(validate_layout(a));
}

TEST(Mesh, RemoveUnreferencedVerticesRenumbers) {
    TriangleMesh m;
    m.positions = {{9, 9, 9}, {0, 0, 0}, {1, 0, 0}, {8, 8, 8}, {0, 1, 0}};
    m.triangles = {{1, 2, 4}};
    m.vertex_scan = {5, 6, 7, 8, 9};
    add_property(m.vertex_properties, "confidence", ScalarType::Float32, 5);
    find_property(m.vertex_properties, "confidence")->values = {0, 1, 2, 3, 4};
    EXPECT_EQ(remove_unreferenced_vertices(m), 2u);
    EXPECT_EQ(m.positions, (std::vector<Vec3>{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}));
    EXPECT_EQ(m.triangles[0], (Triangle{0, 1, 2}));
    EXPECT_EQ(m.vertex_scan, (std::vector<Index>{6, 7, 9}));
    EXPECT_EQ(find_property(m.vertex_properties, "confidence")->values, (std::vector<double>{1, 2, 4}));
    EXPECT_EQ(remove_unreferenced_vertices(m), 0u);
}

TEST(Mesh, FilterFacesKeepsPerFaceArraysInStep) {
    TriangleMesh m = quad();
    m.triangles.push_back({0, 3, 2});
    m.face_scan = {0, 1, 2};
    add_property(m.face_properties, "q", ScalarType::Float32, 3);
    find_property(m.face_properties, "q")->values = {10, 11, 12};
    filter_faces(m, {true, false, true});
    EXPECT_EQ(m.triangles, (std::vector<Triangle>{{0, 1, 2}, {0, 3, 2}}));
    EXPECT_EQ(m.face_scan, (std::vector<Index>{0, 2}));
    EXPECT_EQ(find_property(m.face_properties, "q")->values, (std::vector<double>{10, 12}));
    EXPECT_EQ(m.positions.size(), 4u);  // vertices stay
}

TEST(Scan, ApplyTransformOnce) {
    Scan s;
    s.mesh = quad();
    s.to_world = Transform::from_rotation_translation({1, 0, 0, 0, 1, 0, 0, 0, 1}, {0, 0, 1});
    s.viewpoint = Vec3{0, 0, 0};
    s.view_direction = Vec3{0, 0, -2};
    apply_transform(s);
    apply_transform(s);
    EXPECT_TRUE(s.transform_applied);
    expect_near(s.mesh.positions[3], {1, 1, 1});
    expect_near(*s.viewpoint, {0, 0, 1});
    expect_near(*s.view_direction, {0, 0, -1});  // a direction: not translated, renormalised
}

}  // namespace
}  // namespace meshzipper
