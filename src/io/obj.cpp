// Wavefront OBJ: v [rgb], vt, vn and f lines. OBJ indexes positions, texture coordinates and normals
// separately per corner; TriangleMesh has one index per vertex, so normals and texture coordinates
// are kept only when every vertex is always used with the same one.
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

constexpr std::int64_t kNoRef = -1;   // corner without a vt/vn
constexpr std::int64_t kUnseen = -2;  // vertex used by no corner yet

struct Corner {
    Index v = 0;
    std::int64_t vt = kNoRef;
    std::int64_t vn = kNoRef;
};

struct ObjData {
    std::vector<Vec3> positions;
    std::vector<std::array<double, 3>> colours;
    std::size_t vertices_without_colour = 0;
    std::vector<std::array<double, 2>> texcoords;
    std::vector<Vec3> normals;
    std::vector<Triangle> triangles;
    // Per vertex: the vt / vn index its corners use, kUnseen, or kNoRef.
    std::vector<std::int64_t> vertex_vt, vertex_vn;
    bool vt_conflict = false, vn_conflict = false;
    bool any_vt_ref = false, any_vn_ref = false;
    std::size_t ignored_elements = 0;  // l, p, curv, ... lines
};

double number_or_throw(std::string_view token, const std::string& where, const char* what) {
    const auto v = parse_double(token);
    if (!v) throw InvalidInput(where + ": " + what + " '" + std::string(token) + "' is not a number");
    return *v;
}

/// Reads up to `max` numbers of a v/vt/vn line; throws if fewer than `min` or a token is no number.
std::vector<double> read_numbers(std::string_view rest, std::size_t min, std::size_t max,
                                 const std::string& where, std::string_view keyword) {
    std::vector<double> out;
    std::string_view token;
    while (next_token(rest, token)) {
        if (out.size() == max)
            throw InvalidInput(where + ": '" + std::string(keyword) + "' has more than " +
                               std::to_string(max) + " values");
        out.push_back(number_or_throw(token, where, "value"));
    }
    if (out.size() < min)
        throw InvalidInput(where + ": '" + std::string(keyword) + "' needs at least " + std::to_string(min) +
                           " values, found " + std::to_string(out.size()));
    return out;
}

/// An OBJ reference (1-based; negative counts back from the last element defined so far) as a
/// 0-based index into `count` elements.
std::int64_t resolve_index(std::string_view token, std::size_t count, const char* what,
                           const std::string& where) {
    const auto i = parse_int(token);
    if (!i) throw InvalidInput(where + ": " + what + " index '" + std::string(token) + "' is not an integer");
    if (*i == 0) throw InvalidInput(where + ": " + what + " index 0 is invalid (OBJ indices start at 1)");
    const std::int64_t n = static_cast<std::int64_t>(count);
    const std::int64_t resolved = *i > 0 ? *i - 1 : n + *i;
    if (resolved < 0 || resolved >= n)
        throw InvalidInput(where + ": " + what + " index " + std::to_string(*i) + " is out of range (" +
                           std::to_string(count) + " defined so far)");
    return resolved;
}

Corner parse_corner(std::string_view token, const ObjData& d, const std::string& where) {
    const std::size_t s1 = token.find('/');
    Corner c;
    c.v = static_cast<Index>(resolve_index(token.substr(0, s1), d.positions.size(), "vertex", where));
    if (s1 == std::string_view::npos) return c;
    const std::string_view after = token.substr(s1 + 1);
    const std::size_t s2 = after.find('/');
    const std::string_view vt = after.substr(0, s2);
    if (!vt.empty()) c.vt = resolve_index(vt, d.texcoords.size(), "texture coordinate", where);
    if (s2 != std::string_view::npos) {
        const std::string_view vn = after.substr(s2 + 1);
        if (vn.empty() || vn.find('/') != std::string_view::npos)
            throw InvalidInput(where + ": malformed face corner '" + std::string(token) + "'");
        c.vn = resolve_index(vn, d.normals.size(), "normal", where);
    }
    return c;
}

/// Records which vt/vn vertex v is used with; a second, different one makes the attribute
/// per-corner, which this mesh model cannot hold.
void note_reference(std::vector<std::int64_t>& per_vertex, Index v, std::int64_t ref, bool& conflict,
                    bool& any) {
    if (ref != kNoRef) any = true;
    std::int64_t& slot = per_vertex[v];
    if (slot == kUnseen)
        slot = ref;
    else if (slot != ref)
        conflict = true;
}

void parse_face(std::string_view rest, ObjData& d, const std::string& where, ReadReport* report) {
    std::vector<Corner> corners;
    std::string_view token;
    while (next_token(rest, token)) corners.push_back(parse_corner(token, d, where));
    if (corners.size() < 3)
        throw InvalidInput(where + ": a face needs at least 3 corners, found " +
                           std::to_string(corners.size()));
    d.vertex_vt.resize(d.positions.size(), kUnseen);
    d.vertex_vn.resize(d.positions.size(), kUnseen);
    for (const Corner& c : corners) {
        note_reference(d.vertex_vt, c.v, c.vt, d.vt_conflict, d.any_vt_ref);
        note_reference(d.vertex_vn, c.v, c.vn, d.vn_conflict, d.any_vn_ref);
    }
    // A fan from the first corner: exact for the convex polygons OBJ writers produce.
    for (std::size_t i = 1; i + 1 < corners.size(); ++i)
        d.triangles.push_back({corners[0].v, corners[i].v, corners[i + 1].v});
    if (corners.size() > 3 && report) ++report->triangulated_polygons;
}

void parse_vertex(std::string_view rest, ObjData& d, const std::string& where, const ReadOptions& options) {
    const std::vector<double> values = read_numbers(rest, 3, 7, where, "v");
    const Vec3 p{values[0], values[1], values[2]};
    if (options.non_finite == NonFinitePolicy::Error && !is_finite(p))
        throw InvalidInput(
            where + ": vertex " + std::to_string(d.positions.size()) +
            " has a non-finite coordinate (NaN or Inf); use the drop option to remove such vertices");
    d.positions.push_back(p);
    // "v x y z w" (4 values) is a rational weight, not a colour; 6 or 7 values carry a colour.
    if (values.size() >= 6)
        d.colours.push_back({cast_to_type(values[3], ScalarType::Float32),
                             cast_to_type(values[4], ScalarType::Float32),
                             cast_to_type(values[5], ScalarType::Float32)});
    else
        ++d.vertices_without_colour;
}

/// Moves a per-vertex attribute into the mesh when it is consistent; warns otherwise.
template <class Store>
void resolve_attribute(const std::vector<std::int64_t>& per_vertex, bool conflict, bool any_ref,
                       std::size_t defined, std::size_t vertex_count, const std::string& path,
                       const char* what, ReadReport* report, Store store) {
    if (defined == 0) return;
    const auto warn = [&](const std::string& why) {
        if (report) report->warnings.push_back(path + ": " + what + " dropped: " + why);
    };
    if (!any_ref) {
        // Point clouds often list one vn per v and no faces: pair them by index.
        if (defined == vertex_count) {
            std::vector<std::int64_t> identity(vertex_count);
            for (std::size_t i = 0; i < vertex_count; ++i) identity[i] = static_cast<std::int64_t>(i);
            store(identity);
        } else {
            warn("no face refers to them");
        }
        return;
    }
    if (conflict) {
        warn("a vertex is used with different ones (per-corner data)");
        return;
    }
    std::vector<std::int64_t> refs(per_vertex);
    refs.resize(vertex_count, kUnseen);
    for (std::int64_t r : refs)
        if (r == kNoRef) {
            warn("some face corners have none");
            return;
        }
    store(refs);  // vertices no face uses (kUnseen) get zeros
}

TriangleMesh to_mesh(ObjData& d, const std::string& path, ReadReport* report) {
    TriangleMesh mesh;
    const std::size_t n = d.positions.size();
    mesh.position_type = ScalarType::Float32;
    for (const Vec3& p : d.positions)
        if (!is_float_exact(p.x) || !is_float_exact(p.y) || !is_float_exact(p.z)) {
            mesh.position_type = ScalarType::Float64;
            break;
        }
    mesh.positions = std::move(d.positions);
    mesh.triangles = std::move(d.triangles);
    if (!d.colours.empty()) {
        if (d.vertices_without_colour == 0) {
            const char* names[3] = {"red", "green", "blue"};
            for (int c = 0; c < 3; ++c) {
                PropertyArray& prop = add_property(mesh.vertex_properties, names[c], ScalarType::Float32, n);
                for (std::size_t v = 0; v < n; ++v) prop.values[v] = d.colours[v][c];
            }
        } else if (report) {
            report->warnings.push_back(path + ": vertex colours dropped: only some vertices have one");
        }
    }
    resolve_attribute(d.vertex_vn, d.vn_conflict, d.any_vn_ref, d.normals.size(), n, path, "normals", report,
                      [&](const std::vector<std::int64_t>& refs) {
                          std::vector<Vec3> normals(n);
                          for (std::size_t v = 0; v < n; ++v)
                              if (refs[v] >= 0) normals[v] = d.normals[static_cast<std::size_t>(refs[v])];
                          set_vertex_normals(mesh, normals);
                      });
    resolve_attribute(d.vertex_vt, d.vt_conflict, d.any_vt_ref, d.texcoords.size(), n, path,
                      "texture coordinates", report, [&](const std::vector<std::int64_t>& refs) {
                          // Both added before either is used: a second add may move the first.
                          add_property(mesh.vertex_properties, "texture_u", ScalarType::Float32, n);
                          add_property(mesh.vertex_properties, "texture_v", ScalarType::Float32, n);
                          PropertyArray& u = *find_property(mesh.vertex_properties, "texture_u");
                          PropertyArray& w = *find_property(mesh.vertex_properties, "texture_v");
                          for (std::size_t v = 0; v < n; ++v)
                              if (refs[v] >= 0) {
                                  const auto& uv = d.texcoords[static_cast<std::size_t>(refs[v])];
                                  u.values[v] = cast_to_type(uv[0], ScalarType::Float32);
                                  w.values[v] = cast_to_type(uv[1], ScalarType::Float32);
                              }
                      });
    return mesh;
}

}  // namespace

TriangleMesh read_obj(const std::string& path, const ReadOptions& options, ReadReport* report) {
    const std::string data = read_file(path);
    ObjData d;
    LineCursor lines(data);
    std::string_view line;
    while (lines.next(line)) {
        std::string_view rest = line;
        std::string_view keyword;
        if (!next_token(rest, keyword) || keyword.front() == '#') continue;
        const std::string where = at_line(path, lines.line());
        if (keyword == "v") {
            parse_vertex(rest, d, where, options);
        } else if (keyword == "vn") {
            const std::vector<double> n = read_numbers(rest, 3, 3, where, "vn");
            d.normals.push_back({n[0], n[1], n[2]});
        } else if (keyword == "vt") {
            const std::vector<double> t = read_numbers(rest, 1, 3, where, "vt");
            d.texcoords.push_back({t[0], t.size() > 1 ? t[1] : 0.0});
        } else if (keyword == "f") {
            parse_face(rest, d, where, report);
        } else if (keyword == "o" || keyword == "g" || keyword == "s" || keyword == "usemtl" ||
                   keyword == "mtllib") {
            // Grouping and materials do not change the geometry.
        } else {
            ++d.ignored_elements;  // lines, points, free-form geometry, unknown keywords
        }
    }
    if (d.positions.empty()) throw InvalidInput(path + ": no vertices (empty or not an OBJ file)");
    if (d.ignored_elements > 0 && report)
        report->warnings.push_back(
            path + ": ignored " + std::to_string(d.ignored_elements) +
            " lines that are not v, vt, vn or f (lines, points, curves, unknown keywords)");
    TriangleMesh mesh = to_mesh(d, path, report);
    apply_non_finite_policy(mesh, options.non_finite, path, report);
    return mesh;
}

namespace {

/// Colour channel as OBJ's 0..1 float: integer PLY colours are 0..255.
double unit_colour(const PropertyArray& p, std::size_t v) {
    return is_integer_type(p.type) ? p.values[v] / 255.0 : p.values[v];
}

const PropertyArray* first_property(const TriangleMesh& mesh, std::string_view a, std::string_view b,
                                    std::string_view c) {
    for (std::string_view name : {a, b, c})
        if (const PropertyArray* p = find_property(mesh.vertex_properties, name)) return p;
    return nullptr;
}

}  // namespace

void write_obj(std::ostream& out, const TriangleMesh& mesh) {
    const std::size_t n = mesh.positions.size();
    const PropertyArray* red = find_property(mesh.vertex_properties, "red");
    const PropertyArray* green = find_property(mesh.vertex_properties, "green");
    const PropertyArray* blue = find_property(mesh.vertex_properties, "blue");
    const bool colours = red && green && blue;
    const bool normals = has_normals(mesh);
    const PropertyArray* tu = first_property(mesh, "texture_u", "u", "s");
    const PropertyArray* tv = first_property(mesh, "texture_v", "v", "t");
    const bool texcoords = tu && tv;

    std::string buf = "# written by meshzipper\n";
    // Written in chunks so a large mesh never needs its whole text in memory at once.
    const auto flush = [&](bool force) {
        if (force || buf.size() > (1u << 20)) {
            out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
            buf.clear();
        }
    };
    const auto append_values = [&](const char* keyword, std::initializer_list<double> values) {
        buf += keyword;
        for (double v : values) {
            buf += ' ';
            append_double(buf, v);
        }
        buf += '\n';
        flush(false);
    };
    for (std::size_t v = 0; v < n; ++v) {
        const Vec3 p = mesh.positions[v];
        if (colours)
            append_values(
                "v", {p.x, p.y, p.z, unit_colour(*red, v), unit_colour(*green, v), unit_colour(*blue, v)});
        else
            append_values("v", {p.x, p.y, p.z});
    }
    if (texcoords)
        for (std::size_t v = 0; v < n; ++v) append_values("vt", {tu->values[v], tv->values[v]});
    if (normals)
        for (std::size_t v = 0; v < n; ++v) {
            const Vec3 nv = vertex_normal(mesh, static_cast<Index>(v));
            append_values("vn", {nv.x, nv.y, nv.z});
        }
    for (const Triangle& t : mesh.triangles) {
        buf += 'f';
        for (Index v : t) {
            const std::string i = std::to_string(std::uint64_t(v) + 1);
            buf += ' ';
            buf += i;
            if (texcoords || normals) {
                buf += '/';
                if (texcoords) buf += i;
                if (normals) {
                    buf += '/';
                    buf += i;
                }
            }
        }
        buf += '\n';
        flush(false);
    }
    flush(true);
}

}  // namespace meshzipper::io
