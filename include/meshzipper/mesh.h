// TriangleMesh: the flat interchange mesh of meshzipper, a struct of arrays that maps one to one
// onto a PLY file and onto numpy arrays.
//
// Conventions, stated once here and referred to everywhere else:
// - Triangle t = {v0, v1, v2} is counter-clockwise seen from the side its normal points to; the
//   outward side of a scan is the side the scanner saw it from.
// - Corner j of triangle t is triangles[t][j]; edge j of t joins corner j and corner (j+1)%3, so edge
//   j is opposite corner (j+2)%3.
// - Every per-vertex array is either empty or has positions.size() entries; every per-face array is
//   either empty or has triangles.size() entries. validate_layout() checks this.
// - All other vertex attributes are named scalar properties (PropertyArray), kept with the name and
//   type they had in the file, so that nothing read is lost. The names below have a meaning that the
//   library knows (transforms rotate normals; interpolation renormalises them):
//     normals          "nx" "ny" "nz"
//     colour           "red" "green" "blue" ["alpha"]  (uint8 in 0..255; float colours keep their type)
//     confidence       "confidence" or "quality"
//     texture coords   "texture_u" "texture_v"  (also "u" "v", "s" "t" as read)
#pragma once

#include <meshzipper/types.h>

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace meshzipper {

using Triangle = std::array<Index, 3>;

/// The scalar types of PLY properties. Values of every type are stored as double, which holds
/// all of them exactly (up to 32-bit integers, and float32/float64).
enum class ScalarType : std::uint8_t { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

/// PLY's name for the type ("char", "uchar", ..., "float", "double").
std::string_view scalar_type_name(ScalarType t);
/// Size in bytes of one value of type t in a binary PLY.
int scalar_type_size(ScalarType t);
bool is_integer_type(ScalarType t);
/// Rounds and clamps v to the range of an integer type t; returns v unchanged for float types
/// (rounded to float precision for Float32).
double cast_to_type(double v, ScalarType t);

/// One named per-element property, e.g. "confidence" (float) or "red" (uchar).
struct PropertyArray {
    std::string name;
    ScalarType type = ScalarType::Float32;
    std::vector<double> values;
};

struct TriangleMesh {
    std::vector<Vec3> positions;
    /// The type x, y, z had in the file; a writer uses it, so float data stays float.
    ScalarType position_type = ScalarType::Float32;
    std::vector<Triangle> triangles;

    /// All other per-vertex and per-face properties (see the names above).
    std::vector<PropertyArray> vertex_properties;
    std::vector<PropertyArray> face_properties;

    /// Provenance: the scan each vertex / face came from. Empty or full size. The PLY writer writes
    /// them as the property "scan" (int) of vertex and face; the reader reads "scan" back into them.
    std::vector<Index> vertex_scan;
    std::vector<Index> face_scan;

    /// Header lines kept from the file it was read from ("comment ..." and "obj_info ..." without
    /// the keyword), written back by the PLY writer.
    std::vector<std::string> comments;
    std::vector<std::string> obj_info;

    std::size_t vertex_count() const { return positions.size(); }
    std::size_t face_count() const { return triangles.size(); }
};

/// The property with that name, or nullptr.
const PropertyArray* find_property(const std::vector<PropertyArray>& props, std::string_view name);
PropertyArray* find_property(std::vector<PropertyArray>& props, std::string_view name);
/// Adds (or returns the existing) property of that name, sized to n values of `fill`.
PropertyArray& add_property(std::vector<PropertyArray>& props, std::string_view name, ScalarType type,
                            std::size_t n, double fill = 0);

bool has_normals(const TriangleMesh& mesh);
/// The normal of vertex v; requires has_normals(mesh).
Vec3 vertex_normal(const TriangleMesh& mesh, Index v);
/// Sets (adding the properties "nx" "ny" "nz" as float when missing) per-vertex normals.
void set_vertex_normals(TriangleMesh& mesh, const std::vector<Vec3>& normals);
/// Area-weighted vertex normals computed from the triangles (zero for unreferenced vertices).
std::vector<Vec3> compute_vertex_normals(const TriangleMesh& mesh);
/// The confidence property ("confidence", else "quality"), or nullptr.
const PropertyArray* confidence_property(const TriangleMesh& mesh);

/// Throws InvalidInput when an array has the wrong size or a triangle index is out of range.
void validate_layout(const TriangleMesh& mesh);

/// Applies t to positions and (through apply_normal) to the normals "nx" "ny" "nz".
void transform_mesh(TriangleMesh& mesh, const Transform& t);

/// Appends b to a (vertex indices of b shifted); properties are matched by name, and a property that
/// only one side has is filled with 0 on the other. Provenance arrays are concatenated (a side that
/// has none is filled with scan 0).
void append_mesh(TriangleMesh& a, const TriangleMesh& b);

/// Keeps only the vertices with keep[v] true and renumbers (all per-vertex arrays and the triangles
/// follow). No triangle may use a removed vertex. Returns the number removed.
std::size_t keep_vertices(TriangleMesh& mesh, const std::vector<bool>& keep);

/// Removes vertices no triangle uses and renumbers (all per-vertex arrays follow).
/// Returns the number removed.
std::size_t remove_unreferenced_vertices(TriangleMesh& mesh);

/// Keeps only the faces with keep[f] true (per-face arrays follow); vertices are left as they are.
void filter_faces(TriangleMesh& mesh, const std::vector<bool>& keep);

}  // namespace meshzipper
