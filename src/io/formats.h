// The per-format readers and writers behind io.h's read_scan / write_mesh. Internal.
#pragma once

#include <meshzipper/io.h>

#include <ostream>
#include <string>

namespace meshzipper::io {

// PLY (src/io/ply_read.cpp, src/io/ply_write.cpp)
Scan read_ply(const std::string& path, const ReadOptions& options, ReadReport* report);
void write_ply(std::ostream& out, const TriangleMesh& mesh, PlyEncoding encoding);

// OBJ, OFF, STL (src/io/obj.cpp, off.cpp, stl.cpp). Only positions, triangles and, where the
// format has them, normals / colours / texture coordinates.
TriangleMesh read_obj(const std::string& path, const ReadOptions& options, ReadReport* report);
void write_obj(std::ostream& out, const TriangleMesh& mesh);
TriangleMesh read_off(const std::string& path, const ReadOptions& options, ReadReport* report);
void write_off(std::ostream& out, const TriangleMesh& mesh);
TriangleMesh read_stl(const std::string& path, const ReadOptions& options, ReadReport* report);
void write_stl(std::ostream& out, const TriangleMesh& mesh, bool binary);

/// The NaN/Inf policy, in one place for every reader: with Error, throws InvalidInput naming `where`
/// and the first bad vertex; with Drop, removes such vertices and the faces using them, renumbers,
/// and counts both in the report.
void apply_non_finite_policy(TriangleMesh& mesh, NonFinitePolicy policy, const std::string& where,
                             ReadReport* report);

}  // namespace meshzipper::io
