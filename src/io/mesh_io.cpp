// Format dispatch by extension, and the rules every reader shares.
#include <meshzipper/errors.h>
#include <meshzipper/io.h>

#include "io/file_util.h"
#include "io/formats.h"

#include <filesystem>

namespace meshzipper {

Scan read_scan(const std::string& path, const ReadOptions& options, ReadReport* report) {
    const std::string ext = io::lower_extension(path);
    Scan scan;
    if (ext == ".ply") {
        scan = io::read_ply(path, options, report);
    } else if (ext == ".obj") {
        scan.mesh = io::read_obj(path, options, report);
    } else if (ext == ".off") {
        scan.mesh = io::read_off(path, options, report);
    } else if (ext == ".stl") {
        scan.mesh = io::read_stl(path, options, report);
    } else {
        throw InvalidInput(path + ": unknown mesh format '" + ext + "' (expected .ply, .obj, .off or .stl)");
    }
    scan.name = std::filesystem::path(path).filename().string();
    scan.source_path = path;
    return scan;
}

TriangleMesh read_mesh(const std::string& path, const ReadOptions& options, ReadReport* report) {
    return read_scan(path, options, report).mesh;
}

void write_mesh(const std::string& path, const TriangleMesh& mesh, const WriteOptions& options) {
    validate_layout(mesh);
    const std::string ext = io::lower_extension(path);
    if (ext != ".ply" && ext != ".obj" && ext != ".off" && ext != ".stl")
        throw InvalidInput(path + ": unknown mesh format '" + ext + "' (expected .ply, .obj, .off or .stl)");
    io::AtomicFile file(path);
    if (ext == ".ply")
        io::write_ply(file.stream(), mesh, options.ply_encoding);
    else if (ext == ".obj")
        io::write_obj(file.stream(), mesh);
    else if (ext == ".off")
        io::write_off(file.stream(), mesh);
    else
        io::write_stl(file.stream(), mesh, options.stl_binary);
    file.commit();
}

namespace io {

void apply_non_finite_policy(TriangleMesh& mesh, NonFinitePolicy policy, const std::string& where,
                             ReadReport* report) {
    std::vector<bool> bad(mesh.positions.size(), false);
    std::size_t bad_count = 0;
    for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
        if (is_finite(mesh.positions[v])) continue;
        if (policy == NonFinitePolicy::Error)
            throw InvalidInput(
                where + ": vertex " + std::to_string(v) +
                " has a non-finite coordinate (NaN or Inf); use the drop option to remove such vertices");
        bad[v] = true;
        ++bad_count;
    }
    if (bad_count == 0) return;
    std::vector<bool> keep(mesh.triangles.size(), true);
    std::size_t dropped_faces = 0;
    for (std::size_t f = 0; f < mesh.triangles.size(); ++f)
        for (Index v : mesh.triangles[f])
            if (bad[v]) keep[f] = false;
    for (bool k : keep) dropped_faces += k ? 0 : 1;
    filter_faces(mesh, keep);
    // Renumber without the bad vertices (unreferenced good vertices stay: nothing read is lost).
    std::vector<bool> good(bad.size());
    for (std::size_t v = 0; v < bad.size(); ++v) good[v] = !bad[v];
    keep_vertices(mesh, good);
    if (report) {
        report->dropped_non_finite_vertices += bad_count;
        report->dropped_faces += dropped_faces;
        report->warnings.push_back(where + ": dropped " + std::to_string(bad_count) +
                                   " vertices with non-finite coordinates and " +
                                   std::to_string(dropped_faces) + " faces using them");
    }
}

}  // namespace io
}  // namespace meshzipper
