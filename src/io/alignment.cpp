// Alignment files: Stanford .conf, MeshLab .aln and Scanalyze .xf. See /work/shared/data/README.md
// for the .conf convention (verified on the bunny) and ECOSYSTEM.md §3 for .aln.
#include <meshzipper/errors.h>
#include <meshzipper/io.h>

#include "io/file_util.h"
#include "io/text_scan.h"

#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace meshzipper {
namespace {

namespace fs = std::filesystem;

/// Quaternions in .conf files are written to about 7 digits (norm 1 +- 4e-7 in bun.conf); a norm
/// further from 1 than this means a damaged or misread line rather than rounding.
constexpr double kQuaternionNormTolerance = 1e-3;

std::string resolve(const std::string& alignment_path, std::string_view name) {
    const fs::path file(name);
    if (file.is_absolute()) return file.lexically_normal().string();
    return (fs::path(alignment_path).parent_path() / file).lexically_normal().string();
}

double finite_number(std::string_view token, const std::string& where, const std::string& what) {
    const auto v = io::parse_double(token);
    if (!v || !std::isfinite(*v))
        throw InvalidInput(where + ": " + what + " '" + std::string(token) + "' is not a finite number");
    return *v;
}

/// Rejects a file named twice: zipping a scan with itself would make every point redundant.
void check_unique(const std::vector<AlignedFile>& files, const AlignedFile& added,
                  const std::string& alignment_path) {
    for (const AlignedFile& f : files)
        if (f.path == added.path)
            throw InvalidInput(io::at_line(alignment_path, added.line) + ": '" + added.path +
                               "' is already named on line " + std::to_string(f.line));
}

/// The affine part of a row-major 4x4; the last row must be 0 0 0 1 (no projective maps).
Transform affine_from_rows(const std::array<double, 16>& m, const std::string& where) {
    const double tol = 1e-6;
    if (std::fabs(m[12]) > tol || std::fabs(m[13]) > tol || std::fabs(m[14]) > tol ||
        std::fabs(m[15] - 1) > tol)
        throw InvalidInput(
            where + ": the last matrix row is not '0 0 0 1' (projective transforms are not supported)");
    Transform t;
    for (int i = 0; i < 12; ++i) t.m[static_cast<std::size_t>(i)] = m[static_cast<std::size_t>(i)];
    return t;
}

std::vector<AlignedFile> read_conf(const std::string& path, const std::string& data) {
    std::vector<AlignedFile> files;
    io::LineCursor lines(data);
    std::string_view line;
    while (lines.next(line)) {
        std::string_view rest = line, keyword;
        if (!io::next_token(rest, keyword) || keyword.front() == '#') continue;
        // camera (a viewer's suggestion, not a pose), mesh (cylindrical scans) and any other
        // keyword do not name a range scan to zipper.
        if (keyword != "bmesh") continue;
        const std::string where = io::at_line(path, lines.line());
        std::vector<std::string_view> fields;
        std::string_view token;
        while (io::next_token(rest, token)) fields.push_back(token);
        if (fields.size() != 8)
            throw InvalidInput(where +
                               ": 'bmesh' needs a file name and 7 numbers (tx ty tz qx qy qz qw), found " +
                               std::to_string(fields.size()) + " fields");
        const char* names[7] = {"tx", "ty", "tz", "qx", "qy", "qz", "qw"};
        double v[7];
        for (int i = 0; i < 7; ++i) v[i] = finite_number(fields[std::size_t(i) + 1], where, names[i]);
        const double qnorm = std::sqrt(v[3] * v[3] + v[4] * v[4] + v[5] * v[5] + v[6] * v[6]);
        if (std::fabs(qnorm - 1) > kQuaternionNormTolerance)
            throw InvalidInput(where + ": the quaternion (" + std::string(fields[4]) + " " +
                               std::string(fields[5]) + " " + std::string(fields[6]) + " " +
                               std::string(fields[7]) + ") has norm " + std::to_string(qnorm) + ", not 1");
        AlignedFile f;
        f.path = resolve(path, fields[0]);
        // The file stores the conjugate of the pose's rotation, vector part first (Scanalyze
        // writes -x -y -z w): p_world = R(w, -x, -y, -z) p + t, see the data README.
        f.to_world = Transform::from_quaternion(v[6], -v[3], -v[4], -v[5], {v[0], v[1], v[2]});
        f.line = lines.line();
        check_unique(files, f, path);
        files.push_back(std::move(f));
    }
    if (files.empty()) throw InvalidInput(path + ": no 'bmesh' lines, so no scans to load");
    return files;
}

/// The next line that is not blank, or false at the end.
bool next_nonblank(io::LineCursor& lines, std::string_view& line) {
    while (lines.next(line))
        if (!io::trim(line).empty()) return true;
    return false;
}

/// The "W: <weight>" of a .aln comment line, 1 without one.
double aln_weight(std::string_view comment, const std::string& where) {
    const std::size_t w = comment.find("W:");
    if (w == std::string_view::npos) return 1.0;
    std::string_view rest = comment.substr(w + 2), token;
    if (!io::next_token(rest, token)) throw InvalidInput(where + ": 'W:' without a weight");
    const double weight = finite_number(token, where, "weight");
    if (weight < 0) throw InvalidInput(where + ": the weight " + std::string(token) + " is negative");
    return weight;
}

std::vector<AlignedFile> read_aln(const std::string& path, const std::string& data) {
    io::LineCursor lines(data);
    std::string_view line;
    if (!next_nonblank(lines, line))
        throw InvalidInput(path + ": empty file (expected the number of meshes)");
    const auto count = io::parse_int(io::trim(line));
    if (!count || *count < 1)
        throw InvalidInput(io::at_line(path, lines.line()) +
                           ": expected the number of meshes (>= 1), found '" + std::string(io::trim(line)) +
                           "'");
    std::vector<AlignedFile> files;
    for (std::int64_t i = 0; i < *count; ++i) {
        const std::string which = "mesh " + std::to_string(i + 1) + " of " + std::to_string(*count);
        if (!next_nonblank(lines, line))
            throw InvalidInput(io::at_line(path, lines.line()) + ": the file ends before " + which +
                               " (the first line announces " + std::to_string(*count) + " meshes)");
        AlignedFile f;
        f.line = lines.line();
        // The whole line is the name: names may contain spaces.
        const std::string_view name = io::trim(line);
        f.path = resolve(path, name);
        if (!next_nonblank(lines, line) || io::trim(line).front() != '#')
            throw InvalidInput(io::at_line(path, lines.line()) +
                               ": expected a comment line starting with '#' after "
                               "the file name of " +
                               which + " ('" + std::string(name) + "')");
        f.weight = aln_weight(line, io::at_line(path, lines.line()));
        std::array<double, 16> m{};
        for (int row = 0; row < 4; ++row) {
            if (!next_nonblank(lines, line))
                throw InvalidInput(io::at_line(path, lines.line()) + ": the file ends in the matrix of " +
                                   which);
            const std::string where = io::at_line(path, lines.line());
            std::string_view rest = line, token;
            int col = 0;
            while (io::next_token(rest, token)) {
                if (col == 4)
                    throw InvalidInput(where + ": row " + std::to_string(row + 1) + " of the matrix of " +
                                       which + " has more than 4 values");
                m[std::size_t(row * 4 + col)] = finite_number(token, where, "matrix value");
                ++col;
            }
            if (col != 4)
                throw InvalidInput(where + ": row " + std::to_string(row + 1) + " of the matrix of " + which +
                                   " has " + std::to_string(col) + " values, expected 4");
        }
        f.to_world = affine_from_rows(m, io::at_line(path, lines.line()));
        check_unique(files, f, path);
        files.push_back(std::move(f));
    }
    // What follows (MeshLab's trailing "0") is ignored, as MeshLab's parser does.
    return files;
}

}  // namespace

std::vector<AlignedFile> read_alignment(const std::string& path) {
    const std::string ext = io::lower_extension(path);
    if (ext != ".conf" && ext != ".aln")
        throw InvalidInput(path + ": unknown alignment format '" + ext + "' (expected .conf or .aln)");
    const std::string data = io::read_file(path);
    return ext == ".conf" ? read_conf(path, data) : read_aln(path, data);
}

Transform read_xf(const std::string& path) {
    const std::string data = io::read_file(path);
    io::LineCursor lines(data);
    std::string_view line;
    std::array<double, 16> m{};
    std::size_t n = 0;
    while (lines.next(line)) {
        std::string_view rest = line, token;
        while (io::next_token(rest, token)) {
            const std::string where = io::at_line(path, lines.line());
            if (n == 16) throw InvalidInput(where + ": more than 16 numbers (an .xf holds one 4x4 matrix)");
            m[n++] = finite_number(token, where, "matrix value");
        }
    }
    if (n != 16)
        throw InvalidInput(io::at_line(path, lines.line()) + ": expected 16 numbers (a 4x4 matrix), found " +
                           std::to_string(n));
    return affine_from_rows(m, io::at_line(path, lines.line()));
}

}  // namespace meshzipper
