// Loading a set of scans into one frame: from an alignment file (load_project) or from plain files
// with optional per-scan .xf poses (load_scans).
#include <meshzipper/errors.h>
#include <meshzipper/io.h>

#include "io/text_scan.h"

#include <filesystem>
#include <string>
#include <vector>

namespace meshzipper {
namespace {

/// Moves the scan into the world frame once and stamps its provenance with its index.
void place_scan(Scan& scan, const Transform& to_world, std::size_t index) {
    scan.to_world = to_world;
    apply_transform(scan);
    const Index id = static_cast<Index>(index);
    scan.mesh.vertex_scan.assign(scan.mesh.positions.size(), id);
    scan.mesh.face_scan.assign(scan.mesh.triangles.size(), id);
}

}  // namespace

std::vector<Scan> load_project(const std::string& alignment_path, const ReadOptions& options) {
    const std::vector<AlignedFile> files = read_alignment(alignment_path);
    std::vector<Scan> scans;
    scans.reserve(files.size());
    for (std::size_t i = 0; i < files.size(); ++i) {
        const AlignedFile& f = files[i];
        // Checked here so that the message says which line of the alignment file is wrong, not
        // only that some mesh cannot be opened.
        std::error_code ec;
        if (!std::filesystem::is_regular_file(f.path, ec))
            throw IoError(io::at_line(alignment_path, f.line) + ": mesh file '" + f.path +
                          "' does not exist");
        Scan scan = read_scan(f.path, options);
        place_scan(scan, f.to_world, i);
        scans.push_back(std::move(scan));
    }
    return scans;
}

std::vector<Scan> load_scans(const std::vector<std::string>& paths, const ReadOptions& options) {
    std::vector<Scan> scans;
    scans.reserve(paths.size());
    for (std::size_t i = 0; i < paths.size(); ++i) {
        Scan scan = read_scan(paths[i], options);
        // Scanalyze keeps a scan's pose beside it: bun000.ply -> bun000.xf.
        const std::filesystem::path xf = std::filesystem::path(paths[i]).replace_extension(".xf");
        std::error_code ec;
        const Transform pose =
            std::filesystem::is_regular_file(xf, ec) ? read_xf(xf.string()) : Transform::identity();
        place_scan(scan, pose, i);
        scans.push_back(std::move(scan));
    }
    return scans;
}

}  // namespace meshzipper
