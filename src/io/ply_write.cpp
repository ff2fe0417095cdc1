// PLY writer: every property under its own name and type, positions in mesh.position_type, faces
// as `list uchar int vertex_indices`, provenance as int `scan`. ASCII numbers use std::to_chars'
// shortest form, which reads back to the same bits.
#include <meshzipper/errors.h>
#include <meshzipper/io.h>

#include "io/formats.h"
#include "io/ply_format.h"

#include <charconv>
#include <cstdint>
#include <limits>
#include <ostream>
#include <string>
#include <vector>

namespace meshzipper::io {
namespace {

using ply::visit_type;

/// One column of the body: either a property, one coordinate of the positions, or a provenance array.
struct Column {
    ScalarType type = ScalarType::Float32;
    const std::vector<double>* values = nullptr;
    const std::vector<Vec3>* positions = nullptr;
    int axis = 0;
    const std::vector<Index>* scan = nullptr;

    double at(std::size_t i) const {
        if (values) return (*values)[i];
        if (positions) return (*positions)[i][axis];
        return double((*scan)[i]);
    }
};

void check_name(const std::string& name, const char* element) {
    if (name.empty() || name.find_first_of(" \t\r\n") != std::string::npos)
        throw InvalidInput(std::string("PLY writer: ") + element + " property name '" + name +
                           "' is empty or contains white space");
}

void check_header_text(const std::string& text) {
    if (text.find_first_of("\r\n") != std::string::npos)
        throw InvalidInput("PLY writer: a comment or obj_info line contains a line break");
}

std::vector<Column> vertex_columns(const TriangleMesh& mesh) {
    std::vector<Column> cols;
    for (int axis = 0; axis < 3; ++axis) cols.push_back({mesh.position_type, nullptr, &mesh.positions, axis, nullptr});
    for (const PropertyArray& p : mesh.vertex_properties) {
        check_name(p.name, "vertex");
        if (p.name == "x" || p.name == "y" || p.name == "z" || (p.name == "scan" && !mesh.vertex_scan.empty()))
            throw InvalidInput("PLY writer: vertex property '" + p.name + "' clashes with a built-in vertex property");
        cols.push_back({p.type, &p.values, nullptr, 0, nullptr});
    }
    if (!mesh.vertex_scan.empty()) cols.push_back({ScalarType::Int32, nullptr, nullptr, 0, &mesh.vertex_scan});
    return cols;
}

std::vector<Column> face_columns(const TriangleMesh& mesh) {
    std::vector<Column> cols;
    for (const PropertyArray& p : mesh.face_properties) {
        check_name(p.name, "face");
        if (p.name == "vertex_indices" || (p.name == "scan" && !mesh.face_scan.empty()))
            throw InvalidInput("PLY writer: face property '" + p.name + "' clashes with a built-in face property");
        cols.push_back({p.type, &p.values, nullptr, 0, nullptr});
    }
    if (!mesh.face_scan.empty()) cols.push_back({ScalarType::Int32, nullptr, nullptr, 0, &mesh.face_scan});
    return cols;
}

std::string header(const TriangleMesh& mesh, PlyEncoding encoding) {
    std::string h = "ply\nformat ";
    h += encoding == PlyEncoding::Ascii                ? "ascii"
         : encoding == PlyEncoding::BinaryBigEndian    ? "binary_big_endian"
                                                       : "binary_little_endian";
    h += " 1.0\n";
    for (const std::string& c : mesh.comments) {
        check_header_text(c);
        h += "comment " + c + "\n";
    }
    for (const std::string& c : mesh.obj_info) {
        check_header_text(c);
        h += "obj_info " + c + "\n";
    }
    const auto property = [&h](ScalarType t, const std::string& name) {
        h += "property ";
        h += scalar_type_name(t);
        h += " " + name + "\n";
    };
    h += "element vertex " + std::to_string(mesh.positions.size()) + "\n";
    const char* axes[3] = {"x", "y", "z"};
    for (int a = 0; a < 3; ++a) property(mesh.position_type, axes[a]);
    for (const PropertyArray& p : mesh.vertex_properties) property(p.type, p.name);
    if (!mesh.vertex_scan.empty()) property(ScalarType::Int32, "scan");
    h += "element face " + std::to_string(mesh.triangles.size()) + "\n";
    h += "property list uchar int vertex_indices\n";
    for (const PropertyArray& p : mesh.face_properties) property(p.type, p.name);
    if (!mesh.face_scan.empty()) property(ScalarType::Int32, "scan");
    h += "end_header\n";
    return h;
}

/// Collects the body in a buffer and hands it to the stream in large pieces.
class BodyWriter {
public:
    explicit BodyWriter(std::ostream& out) : out_(out) { buf_.reserve(kChunk + 256); }
    ~BodyWriter() = default;
    BodyWriter(const BodyWriter&) = delete;
    BodyWriter& operator=(const BodyWriter&) = delete;

    template <typename T, bool Swap>
    void binary(T v) {
        char bytes[sizeof(T)];
        ply::store<T, Swap>(bytes, v);
        buf_.append(bytes, sizeof(T));
    }
    /// The value as text in the type's own precision: floats in their shortest round-trip form.
    void text(double v, ScalarType t) {
        char tmp[64];
        std::to_chars_result r{};
        if (t == ScalarType::Float32)
            r = std::to_chars(tmp, tmp + sizeof tmp, static_cast<float>(v));
        else if (t == ScalarType::Float64)
            r = std::to_chars(tmp, tmp + sizeof tmp, v);
        else
            r = std::to_chars(tmp, tmp + sizeof tmp, static_cast<std::int64_t>(cast_to_type(v, t)));
        buf_.append(tmp, r.ptr);
    }
    void put(char c) { buf_.push_back(c); }
    void maybe_flush() {
        if (buf_.size() >= kChunk) flush();
    }
    void flush() {
        out_.write(buf_.data(), std::streamsize(buf_.size()));
        buf_.clear();
    }

private:
    static constexpr std::size_t kChunk = 1 << 20;
    std::ostream& out_;
    std::string buf_;
};

template <bool Swap>
void write_binary_value(BodyWriter& w, double v, ScalarType t) {
    visit_type(t, [&](auto tag) {
        using T = decltype(tag);
        if constexpr (std::is_integral_v<T>)
            w.binary<T, Swap>(static_cast<T>(cast_to_type(v, t)));
        else
            w.binary<T, Swap>(static_cast<T>(v));
    });
}

template <bool Swap>
void write_binary_body(BodyWriter& w, const TriangleMesh& mesh, const std::vector<Column>& vcols,
                       const std::vector<Column>& fcols) {
    for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
        for (const Column& c : vcols) write_binary_value<Swap>(w, c.at(i), c.type);
        w.maybe_flush();
    }
    for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
        w.binary<std::uint8_t, Swap>(3);
        for (Index v : mesh.triangles[f]) w.binary<std::int32_t, Swap>(static_cast<std::int32_t>(v));
        for (const Column& c : fcols) write_binary_value<Swap>(w, c.at(f), c.type);
        w.maybe_flush();
    }
}

void write_ascii_body(BodyWriter& w, const TriangleMesh& mesh, const std::vector<Column>& vcols,
                      const std::vector<Column>& fcols) {
    for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
        for (std::size_t k = 0; k < vcols.size(); ++k) {
            if (k) w.put(' ');
            w.text(vcols[k].at(i), vcols[k].type);
        }
        w.put('\n');
        w.maybe_flush();
    }
    for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
        w.put('3');
        for (Index v : mesh.triangles[f]) {
            w.put(' ');
            w.text(double(v), ScalarType::Int32);
        }
        for (const Column& c : fcols) {
            w.put(' ');
            w.text(c.at(f), c.type);
        }
        w.put('\n');
        w.maybe_flush();
    }
}

}  // namespace

void write_ply(std::ostream& out, const TriangleMesh& mesh, PlyEncoding encoding) {
    validate_layout(mesh);
    if (mesh.positions.size() > std::size_t(std::numeric_limits<std::int32_t>::max()))
        throw InvalidInput("PLY writer: more vertices than an int vertex index can address");
    const std::vector<Column> vcols = vertex_columns(mesh);
    const std::vector<Column> fcols = face_columns(mesh);
    const std::string head = header(mesh, encoding);
    out.write(head.data(), std::streamsize(head.size()));
    BodyWriter w(out);
    if (encoding == PlyEncoding::Ascii)
        write_ascii_body(w, mesh, vcols, fcols);
    else if ((encoding == PlyEncoding::BinaryBigEndian) != ply::kHostIsBigEndian)
        write_binary_body<true>(w, mesh, vcols, fcols);
    else
        write_binary_body<false>(w, mesh, vcols, fcols);
    w.flush();
    if (!out) throw IoError("PLY writer: the stream failed");
}

}  // namespace meshzipper::io
