// Reading and writing meshes (PLY, OBJ, OFF, STL) and alignment files (Stanford .conf, MeshLab
// .aln, per-scan .xf). Every reader throws InvalidInput naming the file and the line or byte offset,
// or IoError when the file cannot be opened; none crashes, hangs or allocates in proportion to a
// count the file cannot hold.
#pragma once

#include <meshzipper/mesh.h>
#include <meshzipper/scan.h>
#include <meshzipper/types.h>

#include <string>
#include <vector>

namespace meshzipper {

enum class NonFinitePolicy {
    Error,  ///< a NaN or Inf coordinate is an InvalidInput error naming the vertex
    Drop,   ///< such vertices are removed with the faces that use them (counted in ReadReport)
};

struct ReadOptions {
    NonFinitePolicy non_finite = NonFinitePolicy::Error;
    /// How a PLY range_grid is triangulated (when the file has no faces of its own).
    RangeGridOptions range_grid;
    /// STL has no shared vertices; identical positions are welded into one vertex.
    bool weld_stl = true;
};

/// What a reader did besides reading: dropped vertices, triangulated polygons, warnings.
struct ReadReport {
    std::size_t dropped_non_finite_vertices = 0;
    std::size_t dropped_faces = 0;         ///< faces that used a dropped vertex
    std::size_t triangulated_polygons = 0;  ///< faces with more than 3 corners, fanned
    std::size_t grid_triangles_dropped = 0;  ///< range-grid triangles over the edge limit
    std::vector<std::string> warnings;
};

enum class PlyEncoding { BinaryLittleEndian, BinaryBigEndian, Ascii };

struct WriteOptions {
    PlyEncoding ply_encoding = PlyEncoding::BinaryLittleEndian;
    /// STL only: binary (default) or ASCII.
    bool stl_binary = true;
};

/// Reads a scan from PLY, OBJ, OFF or STL, chosen by the file's extension (case-insensitive).
/// A PLY with a range_grid and no faces is triangulated (options.range_grid), and the grid is kept
/// in Scan::grid; such a scan's view_direction is set to -z (Stanford's scanners look along -z).
/// Scan::name is the file name; the transform is identity and not applied.
Scan read_scan(const std::string& path, const ReadOptions& options = {}, ReadReport* report = nullptr);

/// Reads only the mesh (see read_scan).
TriangleMesh read_mesh(const std::string& path, const ReadOptions& options = {}, ReadReport* report = nullptr);

/// Writes a mesh by the file's extension. Every property is kept under its own name and type (PLY);
/// formats that cannot hold a property drop it. The data goes to a temporary file in the same folder
/// that is renamed over `path` only when complete, so a failed write never leaves a half file.
void write_mesh(const std::string& path, const TriangleMesh& mesh, const WriteOptions& options = {});

// Lower-level PLY entry points (also used by the fuzzer): parse from memory. `name` is used in
// messages. The grid, if any, is returned through `grid`.
Scan read_ply_buffer(const char* data, std::size_t size, const std::string& name, const ReadOptions& options = {},
                     ReadReport* report = nullptr);

/// One scan named by an alignment file, with its pose.
struct AlignedFile {
    std::string path;  ///< resolved against the alignment file's folder
    Transform to_world;
    double weight = 1.0;  ///< .aln "W:" weight (1 when absent)
    std::size_t line = 0;  ///< line of the alignment file naming it, for messages
};

/// Parses a Stanford .conf (bmesh lines; camera and unknown keywords skipped), a MeshLab .aln, chosen
/// by extension. Errors name the file and line. A file named twice is an error.
std::vector<AlignedFile> read_alignment(const std::string& path);
/// Reads a 4x4 row-major .xf file (Scanalyze).
Transform read_xf(const std::string& path);

/// Reads every scan an alignment file names and applies its transform once (positions, normals,
/// view direction). A `<name>.xf` beside a scan is not applied here (the alignment file wins);
/// load_scans applies .xf files for plain lists of files.
std::vector<Scan> load_project(const std::string& alignment_path, const ReadOptions& options = {});

/// Reads plain files that are already in one frame, applying a `<file>.xf` (same base name) when one
/// exists beside a file.
std::vector<Scan> load_scans(const std::vector<std::string>& paths, const ReadOptions& options = {});

}  // namespace meshzipper
