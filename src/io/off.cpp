// Geomview OFF, ASCII: the headers OFF, COFF (vertex colours), NOFF (vertex normals) and CNOFF/NCOFF;
// one vertex or face per line, '#' comments. The counts of the header are checked against the
// size of the file before anything is reserved, so a lying header cannot cause a huge allocation.
#include <meshzipper/errors.h>
#include <meshzipper/io.h>

#include "io/file_util.h"
#include "io/formats.h"
#include "io/text_scan.h"

#include <array>
#include <cstdint>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

namespace meshzipper::io {
namespace {

struct OffHeader {
    bool colours = false;
    bool normals = false;
};

/// The next line with content, comments removed; false at the end of the file.
bool next_content_line(LineCursor& lines, std::string_view& line) {
    while (lines.next(line)) {
        const std::size_t hash = line.find('#');
        if (hash != std::string_view::npos) line = line.substr(0, hash);
        line = trim(line);
        if (!line.empty()) return true;
    }
    return false;
}

OffHeader parse_keyword(std::string_view keyword, const std::string& where) {
    OffHeader h;
    std::string_view k = keyword;
    // Geomview's prefixes come in any order before "OFF" here: C (colour) and N (normal).
    if (k.size() < 3 || k.substr(k.size() - 3) != "OFF")
        throw InvalidInput(where + ": not an OFF file (the first line is '" + std::string(keyword) + "')");
    for (char c : k.substr(0, k.size() - 3)) {
        if (c == 'C' && !h.colours)
            h.colours = true;
        else if (c == 'N' && !h.normals)
            h.normals = true;
        else
            throw InvalidInput(where + ": unsupported OFF variant '" + std::string(keyword) +
                               "' (supported: OFF, COFF, NOFF, CNOFF)");
    }
    return h;
}

std::size_t parse_count(std::string_view token, const std::string& where, const char* what) {
    const auto v = parse_int(token);
    if (!v || *v < 0)
        throw InvalidInput(where + ": the " + std::string(what) + " count '" + std::string(token) +
                           "' is not a non-negative integer");
    return static_cast<std::size_t>(*v);
}

/// True when the token is written as a float: OFF colours are 0..1 floats or 0..255 integers.
bool looks_like_float(std::string_view token) {
    return token.find_first_of(".eEnN") != std::string_view::npos;
}

}  // namespace

TriangleMesh read_off(const std::string& path, const ReadOptions& options, ReadReport* report) {
    const std::string data = read_file(path);
    LineCursor lines(data);
    std::string_view line;
    if (!next_content_line(lines, line)) throw InvalidInput(path + ": empty file (expected an OFF header)");
    std::string_view rest = line, token;
    next_token(rest, token);
    const OffHeader header = parse_keyword(token, at_line(path, lines.line()));
    // The counts may follow the keyword on the same line or come on the next one.
    if (trim(rest).empty()) {
        if (!next_content_line(lines, line))
            throw InvalidInput(at_line(path, lines.line()) + ": missing the counts line");
        rest = line;
    }
    std::string where = at_line(path, lines.line());
    std::string_view tv, tf, te;
    if (!next_token(rest, tv) || !next_token(rest, tf))
        throw InvalidInput(where + ": expected 'vertex_count face_count [edge_count]'");
    const std::size_t nv = parse_count(tv, where, "vertex");
    const std::size_t nf = parse_count(tf, where, "face");
    if (next_token(rest, te)) parse_count(te, where, "edge");
    // Each vertex line needs at least "0 0 0\n" and each face "3 0 0 0\n" (the last line may lack
    // its line end).
    const std::size_t remaining = lines.remaining();
    if (nv > (remaining + 1) / 6 || nf > (remaining + 1) / 8 || nv * 6 + nf * 8 > remaining + 1)
        throw InvalidInput(where + ": the header announces " + std::to_string(nv) + " vertices and " +
                           std::to_string(nf) + " faces, more than the " + std::to_string(remaining) +
                           " remaining bytes can hold");

    TriangleMesh mesh;
    mesh.positions.reserve(nv);
    mesh.triangles.reserve(nf);
    std::vector<Vec3> normals;
    std::vector<std::array<double, 4>> colours;
    std::size_t colour_channels = 0;
    bool float_colours = false;
    bool float_exact = true;
    const std::size_t min_values = 3 + (header.normals ? 3 : 0) + (header.colours ? 3 : 0);
    for (std::size_t v = 0; v < nv; ++v) {
        if (!next_content_line(lines, line))
            throw InvalidInput(at_line(path, lines.line()) + ": the file ends at vertex " +
                               std::to_string(v) + " of " + std::to_string(nv));
        where = at_line(path, lines.line());
        std::vector<double> values;
        rest = line;
        while (next_token(rest, token)) {
            const auto x = parse_double(token);
            if (!x)
                throw InvalidInput(where + ": '" + std::string(token) + "' is not a number (vertex " +
                                   std::to_string(v) + ")");
            if (header.colours && values.size() >= min_values - 3) float_colours |= looks_like_float(token);
            values.push_back(*x);
        }
        if (values.size() < min_values || values.size() > min_values + 1)
            throw InvalidInput(where + ": vertex " + std::to_string(v) + " has " +
                               std::to_string(values.size()) + " values, expected " +
                               std::to_string(min_values) +
                               (header.colours ? " or " + std::to_string(min_values + 1) : std::string()));
        const Vec3 p{values[0], values[1], values[2]};
        if (options.non_finite == NonFinitePolicy::Error && !is_finite(p))
            throw InvalidInput(
                where + ": vertex " + std::to_string(v) +
                " has a non-finite coordinate (NaN or Inf); use the drop option to remove such vertices");
        float_exact = float_exact && is_float_exact(p.x) && is_float_exact(p.y) && is_float_exact(p.z);
        mesh.positions.push_back(p);
        std::size_t k = 3;
        if (header.normals) {
            normals.push_back({values[k], values[k + 1], values[k + 2]});
            k += 3;
        }
        if (header.colours) {
            const std::size_t channels = values.size() - k;
            if (v > 0 && channels != colour_channels)
                throw InvalidInput(where + ": vertex " + std::to_string(v) + " has " +
                                   std::to_string(channels) + " colour values, the vertices before it " +
                                   std::to_string(colour_channels));
            colour_channels = channels;
            colours.push_back({values[k], values[k + 1], values[k + 2], channels == 4 ? values[k + 3] : 1.0});
        } else if (values.size() != min_values) {
            throw InvalidInput(where + ": vertex " + std::to_string(v) + " has " +
                               std::to_string(values.size()) + " values, expected " +
                               std::to_string(min_values));
        }
    }
    std::size_t ignored_face_values = 0;
    for (std::size_t f = 0; f < nf; ++f) {
        if (!next_content_line(lines, line))
            throw InvalidInput(at_line(path, lines.line()) + ": the file ends at face " + std::to_string(f) +
                               " of " + std::to_string(nf));
        where = at_line(path, lines.line());
        rest = line;
        next_token(rest, token);
        const auto corners = parse_int(token);
        if (!corners || *corners < 3)
            throw InvalidInput(where + ": face " + std::to_string(f) + ": corner count '" +
                               std::string(token) + "' is not an integer >= 3");
        std::vector<Index> poly;
        for (std::int64_t c = 0; c < *corners; ++c) {
            if (!next_token(rest, token))
                throw InvalidInput(where + ": face " + std::to_string(f) + " announces " +
                                   std::to_string(*corners) + " corners but has " + std::to_string(c));
            const auto i = parse_int(token);
            if (!i)
                throw InvalidInput(where + ": face " + std::to_string(f) + ": index '" + std::string(token) +
                                   "' is not an integer");
            if (*i < 0 || static_cast<std::uint64_t>(*i) >= nv)
                throw InvalidInput(where + ": face " + std::to_string(f) + ": vertex index " +
                                   std::to_string(*i) + " is out of range (0.." + std::to_string(nv) + ")");
            poly.push_back(static_cast<Index>(*i));
        }
        if (next_token(rest, token)) ++ignored_face_values;  // a face colour: not kept
        for (std::size_t i = 1; i + 1 < poly.size(); ++i)
            mesh.triangles.push_back({poly[0], poly[i], poly[i + 1]});
        if (poly.size() > 3 && report) ++report->triangulated_polygons;
    }
    if (nv == 0) throw InvalidInput(path + ": the header announces no vertices");
    if (report && ignored_face_values > 0)
        report->warnings.push_back(path + ": ignored the colours of " + std::to_string(ignored_face_values) +
                                   " faces");

    mesh.position_type = float_exact ? ScalarType::Float32 : ScalarType::Float64;
    if (header.normals) set_vertex_normals(mesh, normals);
    if (header.colours) {
        // Integer colours are 0..255 (uchar, as PLY has them); float colours stay 0..1 floats.
        const ScalarType type = float_colours ? ScalarType::Float32 : ScalarType::UInt8;
        const char* names[4] = {"red", "green", "blue", "alpha"};
        for (std::size_t c = 0; c < colour_channels; ++c) {
            PropertyArray& p = add_property(mesh.vertex_properties, names[c], type, nv);
            for (std::size_t v = 0; v < nv; ++v) p.values[v] = cast_to_type(colours[v][c], type);
        }
    }
    apply_non_finite_policy(mesh, options.non_finite, path, report);
    return mesh;
}

void write_off(std::ostream& out, const TriangleMesh& mesh) {
    const bool normals = has_normals(mesh);
    const PropertyArray* rgba[4] = {
        find_property(mesh.vertex_properties, "red"), find_property(mesh.vertex_properties, "green"),
        find_property(mesh.vertex_properties, "blue"), find_property(mesh.vertex_properties, "alpha")};
    const bool colours = rgba[0] && rgba[1] && rgba[2];
    std::string buf = std::string(colours ? "C" : "") + (normals ? "N" : "") + "OFF\n";
    buf += std::to_string(mesh.positions.size()) + " " + std::to_string(mesh.triangles.size()) + " 0\n";
    const auto flush = [&](bool force) {
        if (force || buf.size() > (1u << 20)) {
            out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
            buf.clear();
        }
    };
    for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
        const Vec3 p = mesh.positions[v];
        append_double(buf, p.x);
        buf += ' ';
        append_double(buf, p.y);
        buf += ' ';
        append_double(buf, p.z);
        if (normals) {
            const Vec3 n = vertex_normal(mesh, static_cast<Index>(v));
            for (double x : {n.x, n.y, n.z}) {
                buf += ' ';
                append_double(buf, x);
            }
        }
        if (colours) {
            // OFF cannot mix: every channel is written in the type of red, 0..255 or 0..1.
            const bool integer = is_integer_type(rgba[0]->type);
            for (int c = 0; c < 4; ++c) {
                double x = rgba[c] ? rgba[c]->values[v] : (integer ? 255.0 : 1.0);
                if (rgba[c] && is_integer_type(rgba[c]->type) != integer) x = integer ? x * 255.0 : x / 255.0;
                buf += ' ';
                if (integer)
                    buf += std::to_string(static_cast<long>(cast_to_type(x, ScalarType::UInt8)));
                else
                    append_double(buf, x);
            }
        }
        buf += '\n';
        flush(false);
    }
    for (const Triangle& t : mesh.triangles) {
        buf += "3 " + std::to_string(t[0]) + " " + std::to_string(t[1]) + " " + std::to_string(t[2]) + "\n";
        flush(false);
    }
    flush(true);
}

}  // namespace meshzipper::io
