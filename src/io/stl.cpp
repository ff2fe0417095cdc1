// STL, binary and ASCII. STL is a triangle soup; identical positions are welded into one vertex
// (ReadOptions::weld_stl) so that the mesh has its topology back. Facet normals are not kept: they
// follow from the vertex order.
#include <meshzipper/errors.h>
#include <meshzipper/io.h>

#include "io/file_util.h"
#include "io/formats.h"
#include "io/text_scan.h"

#include <bit>
#include <cstdint>
#include <cstring>
#include <functional>
#include <ostream>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace meshzipper::io {
namespace {

constexpr std::size_t kHeaderBytes = 84;  // 80-byte header + uint32 triangle count
constexpr std::size_t kFacetBytes = 50;   // normal, 3 vertices (12 float32) + uint16 attribute

struct PositionHash {
    std::size_t operator()(const Vec3& p) const {
        const std::hash<double> h;
        std::size_t s = h(p.x);
        s ^= h(p.y) + 0x9e3779b97f4a7c15ull + (s << 6) + (s >> 2);
        s ^= h(p.z) + 0x9e3779b97f4a7c15ull + (s << 6) + (s >> 2);
        return s;
    }
};

/// Collects the corners of a triangle soup as vertices, welding equal positions when asked.
class SoupBuilder {
public:
    SoupBuilder(bool weld, std::size_t triangles_hint) : weld_(weld) {
        mesh_.triangles.reserve(triangles_hint);
        if (weld_) index_.reserve(triangles_hint);
    }

    Index add_vertex(Vec3 p) {
        float_exact_ = float_exact_ && is_float_exact(p.x) && is_float_exact(p.y) && is_float_exact(p.z);
        // NaN never equals itself, so a non-finite corner always gets its own vertex (and the
        // non-finite policy then drops it); -0 and +0 are the same point and weld.
        if (weld_ && is_finite(p)) {
            const Vec3 key{p.x + 0.0, p.y + 0.0, p.z + 0.0};
            const auto [it, inserted] = index_.try_emplace(key, static_cast<Index>(mesh_.positions.size()));
            if (!inserted) return it->second;
        }
        mesh_.positions.push_back(p);
        return static_cast<Index>(mesh_.positions.size() - 1);
    }
    void add_triangle(const Triangle& t) { mesh_.triangles.push_back(t); }

    TriangleMesh finish() {
        mesh_.position_type = float_exact_ ? ScalarType::Float32 : ScalarType::Float64;
        return std::move(mesh_);
    }

private:
    bool weld_;
    bool float_exact_ = true;
    TriangleMesh mesh_;
    std::unordered_map<Vec3, Index, PositionHash> index_;
};

std::uint32_t read_u32_le(const char* p) {
    std::uint32_t v = 0;
    for (int i = 3; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(p[i]);
    return v;
}

float read_f32_le(const char* p) { return std::bit_cast<float>(read_u32_le(p)); }

/// Binary STL, whose size was checked to be exactly 84 + 50 n.
TriangleMesh read_binary(const std::string& data, const std::string& path, const ReadOptions& options) {
    const std::size_t n = read_u32_le(data.data() + 80);
    SoupBuilder soup(options.weld_stl, n);
    for (std::size_t f = 0; f < n; ++f) {
        const std::size_t offset = kHeaderBytes + f * kFacetBytes;
        Triangle t{};
        for (int c = 0; c < 3; ++c) {
            const std::size_t at = offset + 12 + 12 * std::size_t(c);
            const char* p = data.data() + at;
            const Vec3 v{read_f32_le(p), read_f32_le(p + 4), read_f32_le(p + 8)};
            if (options.non_finite == NonFinitePolicy::Error && !is_finite(v))
                throw InvalidInput(
                    path + ": byte offset " + std::to_string(at) + ": triangle " + std::to_string(f) +
                    " has a non-finite coordinate (NaN or Inf); use the drop option to remove such vertices");
            t[c] = soup.add_vertex(v);
        }
        soup.add_triangle(t);
    }
    return soup.finish();
}

/// Expects the next token to be `word` (case-insensitive, as some exporters write upper case).
bool token_is(std::string_view token, std::string_view word) {
    if (token.size() != word.size()) return false;
    for (std::size_t i = 0; i < word.size(); ++i)
        if ((token[i] | 0x20) != word[i]) return false;
    return true;
}

TriangleMesh read_ascii(const std::string& data, const std::string& path, const ReadOptions& options,
                        ReadReport* report) {
    LineCursor lines(data);
    std::string_view line, token;
    // A facet is "facet normal ..", "outer loop", "vertex" x3 (or more: fanned), "endloop", "endfacet".
    // Only the vertex lines carry data; the others are checked for order so that truncation and
    // garbage are reported instead of silently yielding a partial mesh.
    SoupBuilder soup(options.weld_stl, 0);
    std::vector<Index> loop;
    enum class State { BeforeSolid, Solid, Facet, Loop, EndLoop, Done } state = State::BeforeSolid;
    std::size_t facet_line = 0;
    while (lines.next(line)) {
        std::string_view rest = line;
        if (!next_token(rest, token)) continue;
        const std::string where = at_line(path, lines.line());
        const auto unexpected = [&](const char* wanted) {
            return InvalidInput(where + ": expected " + std::string(wanted) + ", found '" +
                                std::string(trim(line)) + "'");
        };
        switch (state) {
            case State::BeforeSolid:
                if (!token_is(token, "solid")) throw unexpected("'solid'");
                state = State::Solid;
                break;
            case State::Solid:
                if (token_is(token, "endsolid")) {
                    state = State::Done;
                } else if (token_is(token, "facet")) {
                    facet_line = lines.line();
                    state = State::Facet;
                } else {
                    throw unexpected("'facet' or 'endsolid'");
                }
                break;
            case State::Facet:
                if (!token_is(token, "outer")) throw unexpected("'outer loop'");
                loop.clear();
                state = State::Loop;
                break;
            case State::Loop:
                if (token_is(token, "vertex")) {
                    double xyz[3];
                    for (double& x : xyz) {
                        if (!next_token(rest, token))
                            throw InvalidInput(where + ": a vertex needs 3 coordinates");
                        const auto v = parse_double(token);
                        if (!v) throw InvalidInput(where + ": '" + std::string(token) + "' is not a number");
                        x = *v;
                    }
                    if (next_token(rest, token))
                        throw InvalidInput(where + ": a vertex has more than 3 coordinates");
                    const Vec3 p{xyz[0], xyz[1], xyz[2]};
                    if (options.non_finite == NonFinitePolicy::Error && !is_finite(p))
                        throw InvalidInput(where +
                                           ": non-finite coordinate (NaN or Inf); use the drop option to "
                                           "remove such vertices");
                    loop.push_back(soup.add_vertex(p));
                } else if (token_is(token, "endloop")) {
                    if (loop.size() < 3)
                        throw InvalidInput(where + ": the facet of line " + std::to_string(facet_line) +
                                           " has " + std::to_string(loop.size()) +
                                           " vertices, at least 3 are needed");
                    for (std::size_t i = 1; i + 1 < loop.size(); ++i)
                        soup.add_triangle({loop[0], loop[i], loop[i + 1]});
                    if (loop.size() > 3 && report) ++report->triangulated_polygons;
                    state = State::EndLoop;
                } else {
                    throw unexpected("'vertex' or 'endloop'");
                }
                break;
            case State::EndLoop:
                if (!token_is(token, "endfacet")) throw unexpected("'endfacet'");
                state = State::Solid;
                break;
            case State::Done:
                // Some exporters concatenate several solids in one file.
                if (!token_is(token, "solid")) throw unexpected("'solid' or the end of the file");
                state = State::Solid;
                break;
        }
    }
    if (state != State::Done)
        throw InvalidInput(at_line(path, lines.line()) +
                           ": the file ends inside a solid (truncated ASCII STL?)");
    return soup.finish();
}

bool starts_with_solid(const std::string& data) {
    std::size_t i = 0;
    while (i < data.size() && (is_space(data[i]) || data[i] == '\n')) ++i;
    return data.compare(i, 5, "solid") == 0;
}

void put_u32_le(std::string& out, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) out += static_cast<char>((v >> (8 * i)) & 0xff);
}

void put_f32_le(std::string& out, double v) {
    put_u32_le(out, std::bit_cast<std::uint32_t>(static_cast<float>(v)));
}

Vec3 facet_normal(const TriangleMesh& mesh, const Triangle& t) {
    const Vec3 a = mesh.positions[t[0]], b = mesh.positions[t[1]], c = mesh.positions[t[2]];
    return normalized(cross(b - a, c - a));
}

}  // namespace

TriangleMesh read_stl(const std::string& path, const ReadOptions& options, ReadReport* report) {
    const std::string data = read_file(path);
    if (data.empty()) throw InvalidInput(path + ": empty file");
    TriangleMesh mesh;
    // Binary files may also begin with "solid" (many exporters put it in the header), so the exact
    // binary size is the test that decides; only then the keyword.
    const bool sized_binary = data.size() >= kHeaderBytes &&
                              (data.size() - kHeaderBytes) % kFacetBytes == 0 &&
                              (data.size() - kHeaderBytes) / kFacetBytes == read_u32_le(data.data() + 80);
    if (sized_binary) {
        mesh = read_binary(data, path, options);
    } else if (starts_with_solid(data)) {
        mesh = read_ascii(data, path, options, report);
    } else if (data.size() >= kHeaderBytes) {
        const std::uint64_t n = read_u32_le(data.data() + 80);
        throw InvalidInput(path + ": byte offset 80: binary STL announces " + std::to_string(n) +
                           " triangles (" + std::to_string(kHeaderBytes + n * kFacetBytes) +
                           " bytes) but the file has " + std::to_string(data.size()) +
                           " bytes (truncated or not an STL file)");
    } else {
        throw InvalidInput(path + ": byte offset 0: " + std::to_string(data.size()) +
                           " bytes are too short for a binary STL and there is no 'solid' keyword");
    }
    if (mesh.positions.empty()) throw InvalidInput(path + ": no triangles");
    apply_non_finite_policy(mesh, options.non_finite, path, report);
    return mesh;
}

void write_stl(std::ostream& out, const TriangleMesh& mesh, bool binary) {
    std::string buf;
    const auto flush = [&](bool force) {
        if (force || buf.size() > (1u << 20)) {
            out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
            buf.clear();
        }
    };
    if (binary) {
        if (mesh.triangles.size() > 0xffffffffu)
            throw InvalidInput("binary STL holds at most 2^32-1 triangles");
        // The header must not begin with "solid", or ASCII-first readers would misread the file.
        std::string header = "binary STL written by meshzipper";
        header.resize(80, ' ');
        buf = header;
        put_u32_le(buf, static_cast<std::uint32_t>(mesh.triangles.size()));
        for (const Triangle& t : mesh.triangles) {
            const Vec3 n = facet_normal(mesh, t);
            for (double x : {n.x, n.y, n.z}) put_f32_le(buf, x);
            for (Index v : t)
                for (int i = 0; i < 3; ++i) put_f32_le(buf, mesh.positions[v][i]);
            buf += '\0';
            buf += '\0';
            flush(false);
        }
    } else {
        buf = "solid meshzipper\n";
        for (const Triangle& t : mesh.triangles) {
            const Vec3 n = facet_normal(mesh, t);
            buf += "facet normal";
            for (double x : {n.x, n.y, n.z}) {
                buf += ' ';
                append_double(buf, x);
            }
            buf += "\nouter loop\n";
            for (Index v : t) {
                buf += "vertex";
                for (int i = 0; i < 3; ++i) {
                    buf += ' ';
                    append_double(buf, mesh.positions[v][i]);
                }
                buf += '\n';
            }
            buf += "endloop\nendfacet\n";
            flush(false);
        }
        buf += "endsolid meshzipper\n";
    }
    flush(true);
}

}  // namespace meshzipper::io
