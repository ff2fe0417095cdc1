// PLY reader: ASCII and binary (both byte orders), every scalar type, any element layout.
//
// The whole file is read into memory once and parsed from the buffer. The header is compiled into
// one Slot per property (where its values go); the body is then decoded without iostreams or
// virtual calls: fixed-size binary elements (the vertex element, nearly always) are decoded in
// blocks, one tight loop per property and type; elements with lists go instance by instance.
// Every count in the header is checked against the bytes left before anything is allocated.
#include <meshzipper/errors.h>
#include <meshzipper/io.h>

#include "io/file_util.h"
#include "io/formats.h"
#include "io/ply_format.h"

#include <fast_float/fast_float.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

namespace meshzipper {
namespace {

using io::ply::visit_type;

enum class Format { Ascii, BinaryLittleEndian, BinaryBigEndian };

struct Property {
    std::string name;
    bool is_list = false;
    ScalarType count_type = ScalarType::UInt8;
    ScalarType type = ScalarType::Float32;
};

struct Element {
    std::string name;
    std::uint64_t count = 0;
    std::vector<Property> props;
    std::size_t line = 0;  ///< header line of its "element" keyword
};

struct Header {
    Format format = Format::Ascii;
    std::vector<Element> elements;
    std::vector<std::string> comments;
    std::vector<std::string> obj_info;
    std::size_t body_offset = 0;  ///< first byte after end_header's newline
    std::size_t body_line = 0;    ///< line number of the first body line (ASCII)
};

[[noreturn]] void fail_at_line(const std::string& name, std::size_t line, const std::string& what) {
    throw InvalidInput(name + ": line " + std::to_string(line) + ": " + what);
}

[[noreturn]] void fail_at_byte(const std::string& name, std::size_t offset, const std::string& what) {
    throw InvalidInput(name + ": byte offset " + std::to_string(offset) + ": " + what);
}

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

/// A value read from the file, for an error message. Not a cast to an integer type: the value that
/// is wrong may be NaN or far outside every integer range, and that cast is undefined.
std::string value_text(double v) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

std::vector<std::string_view> split_words(std::string_view line) {
    std::vector<std::string_view> words;
    std::size_t i = 0;
    while (i < line.size()) {
        while (i < line.size() && is_blank(line[i])) ++i;
        const std::size_t start = i;
        while (i < line.size() && !is_blank(line[i])) ++i;
        if (i > start) words.push_back(line.substr(start, i - start));
    }
    return words;
}

/// The text after the keyword of a comment / obj_info line, without the one separating space and
/// without a trailing CR, so that writing it back gives the same line.
std::string rest_after_keyword(std::string_view line, std::size_t keyword_length) {
    std::string_view rest = line.substr(std::min(keyword_length, line.size()));
    if (!rest.empty() && (rest.front() == ' ' || rest.front() == '\t')) rest.remove_prefix(1);
    while (!rest.empty() && rest.back() == '\r') rest.remove_suffix(1);
    return std::string(rest);
}

template <typename T>
bool parse_unsigned(std::string_view s, T& out) {
    const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
    return ec == std::errc() && ptr == s.data() + s.size();
}

Header parse_header(const char* data, std::size_t size, const std::string& name) {
    if (size == 0) fail_at_line(name, 1, "empty file (expected the PLY magic line 'ply')");
    Header h;
    bool have_format = false;
    std::size_t pos = 0, line_no = 0;
    while (true) {
        if (pos >= size) fail_at_line(name, line_no, "truncated header: no 'end_header' line");
        const char* nl = static_cast<const char*>(std::memchr(data + pos, '\n', size - pos));
        const std::size_t line_end = nl ? std::size_t(nl - data) : size;
        std::string_view line(data + pos, line_end - pos);
        while (!line.empty() && line.back() == '\r') line.remove_suffix(1);
        pos = nl ? line_end + 1 : size;
        ++line_no;
        const std::vector<std::string_view> w = split_words(line);
        if (line_no == 1) {
            if (line != "ply") fail_at_line(name, 1, "not a PLY file: the first line must be 'ply'");
            continue;
        }
        if (w.empty()) continue;  // tolerated: some writers leave blank header lines
        const std::string_view key = w[0];
        if (key == "comment") {
            h.comments.push_back(rest_after_keyword(line, 7));
        } else if (key == "obj_info") {
            h.obj_info.push_back(rest_after_keyword(line, 8));
        } else if (key == "format") {
            if (have_format) fail_at_line(name, line_no, "a second 'format' line");
            if (w.size() != 3 || (w[2] != "1.0" && w[2] != "1"))
                fail_at_line(name, line_no, "bad format line (expected 'format <encoding> 1.0')");
            if (w[1] == "ascii")
                h.format = Format::Ascii;
            else if (w[1] == "binary_little_endian")
                h.format = Format::BinaryLittleEndian;
            else if (w[1] == "binary_big_endian")
                h.format = Format::BinaryBigEndian;
            else
                fail_at_line(name, line_no,
                             "unknown format '" + std::string(w[1]) +
                                 "' (expected ascii, binary_little_endian or binary_big_endian)");
            have_format = true;
        } else if (key == "element") {
            if (!have_format) fail_at_line(name, line_no, "'element' before the 'format' line");
            Element e;
            if (w.size() != 3 || !parse_unsigned(w[2], e.count))
                fail_at_line(name, line_no,
                             "bad element line (expected 'element <name> <count>', count >= 0)");
            e.name = std::string(w[1]);
            e.line = line_no;
            for (const Element& other : h.elements)
                if (other.name == e.name)
                    fail_at_line(name, line_no, "element '" + e.name + "' declared twice");
            h.elements.push_back(std::move(e));
        } else if (key == "property") {
            if (h.elements.empty()) fail_at_line(name, line_no, "'property' before any 'element'");
            Property p;
            if (w.size() == 5 && w[1] == "list") {
                const auto ct = io::ply::parse_scalar_type(w[2]);
                const auto it = io::ply::parse_scalar_type(w[3]);
                if (!ct || !it) fail_at_line(name, line_no, "unknown type in list property");
                if (!is_integer_type(*ct))
                    fail_at_line(name, line_no, "the count type of a list must be an integer type");
                p.is_list = true;
                p.count_type = *ct;
                p.type = *it;
                p.name = std::string(w[4]);
            } else if (w.size() == 3 && w[1] != "list") {
                const auto t = io::ply::parse_scalar_type(w[1]);
                if (!t) fail_at_line(name, line_no, "unknown property type '" + std::string(w[1]) + "'");
                p.type = *t;
                p.name = std::string(w[2]);
            } else {
                fail_at_line(
                    name, line_no,
                    "bad property line (expected 'property <type> <name>' or 'property list <count type> "
                    "<type> <name>')");
            }
            Element& e = h.elements.back();
            for (const Property& q : e.props)
                if (q.name == p.name)
                    fail_at_line(name, line_no,
                                 "property '" + p.name + "' declared twice in element '" + e.name + "'");
            e.props.push_back(std::move(p));
        } else if (key == "end_header") {
            if (!have_format) fail_at_line(name, line_no, "no 'format' line before 'end_header'");
            h.body_offset = pos;
            h.body_line = line_no + 1;
            return h;
        } else {
            fail_at_line(name, line_no, "unknown header keyword '" + std::string(key) + "'");
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Where each property's values go.

enum class SlotKind : std::uint8_t {
    Skip,         ///< parsed (ASCII: validated as a number) and dropped
    Position,     ///< positions[i].*member
    Column,       ///< column[i]
    FaceValue,    ///< one value per face instance, copied to every triangle of the fan
    FaceIndices,  ///< the polygon's vertex list
    GridCell,     ///< a range_grid entry: a list of 0 or 1 vertex index
};

struct Slot {
    SlotKind kind = SlotKind::Skip;
    Scalar Vec3::*member = nullptr;
    double* column = nullptr;
    std::size_t face_value = 0;
};

/// Everything the body parser fills in, with the element-independent checks.
struct Builder {
    Builder(const std::string& file_name, TriangleMesh& m) : name(file_name), mesh(m) {}

    const std::string& name;
    TriangleMesh& mesh;
    std::uint64_t vertex_count = 0;
    std::vector<double> face_values;  // this face instance's scalar values
    std::vector<Index> polygon;       // this face instance's corners
    std::vector<std::int32_t>* grid = nullptr;
    std::size_t triangulated_polygons = 0;
    // Where the vertex element starts, so that a bad vertex found later can be located in the file.
    bool ascii = false;
    std::size_t vertex_first_line = 0;
    std::size_t vertex_first_offset = 0;
    std::size_t vertex_stride = 0;  ///< 0 when vertices differ in size (list properties)

    /// "name: line L" or "name: byte offset B" of vertex v.
    std::string vertex_location(std::size_t v) const {
        if (ascii) return name + ": line " + std::to_string(vertex_first_line + v);
        return name + ": byte offset " + std::to_string(vertex_first_offset + v * vertex_stride);
    }
};

/// Cursor over an ASCII body: one element instance per line.
class AsciiSource {
public:
    AsciiSource(const char* begin, const char* end, std::size_t first_line, const std::string& name)
        : p_(begin), end_(end), line_(first_line), name_(name) {}

    void begin_instance(const Element& e, std::uint64_t i) {
        if (p_ >= end_)
            fail("truncated body: the file ends before instance " + std::to_string(i) + " of element '" +
                 e.name + "' (" + std::to_string(e.count) + " declared)");
        const void* nl = std::memchr(p_, '\n', std::size_t(end_ - p_));
        line_end_ = nl ? static_cast<const char*>(nl) : end_;
        element_ = &e;
    }
    void end_instance() {
        skip_blanks();
        if (p_ != line_end_) fail("too many values on the line for element '" + element_->name + "'");
        p_ = line_end_ < end_ ? line_end_ + 1 : end_;
        ++line_;
    }
    /// The next value, as the double a binary file of that type would give.
    double scalar(ScalarType t) {
        skip_blanks();
        if (p_ == line_end_) fail("too few values on the line for element '" + element_->name + "'");
        const char* start = p_;
        double v = 0;
        bool ok = false;
        if (t == ScalarType::Float32) {
            float f = 0;
            const auto r = fast_float::from_chars(p_, line_end_, f);
            ok = r.ec == std::errc();
            p_ = r.ptr;
            v = f;
        } else if (t == ScalarType::Float64) {
            const auto r = fast_float::from_chars(p_, line_end_, v);
            ok = r.ec == std::errc();
            p_ = r.ptr;
        } else {
            std::int64_t n = 0;
            const auto r = std::from_chars(p_, line_end_, n);
            ok = r.ec == std::errc();
            p_ = r.ptr;
            if (ok && (n != static_cast<std::int64_t>(cast_to_type(double(n), t))))
                fail("value " + std::to_string(n) + " is out of range for type " +
                     std::string(scalar_type_name(t)));
            v = double(n);
        }
        if (!ok || (p_ != line_end_ && !is_blank(*p_))) {
            const char* tok_end = start;
            while (tok_end != line_end_ && !is_blank(*tok_end)) ++tok_end;
            fail("'" + std::string(start, std::size_t(std::min<std::ptrdiff_t>(tok_end - start, 40))) +
                 "' is not a valid " + std::string(scalar_type_name(t)) + " value");
        }
        return v;
    }
    std::uint64_t list_count(ScalarType t, ScalarType /*item*/) {
        const double c = scalar(t);
        if (c < 0) fail("negative list count " + value_text(c));
        return static_cast<std::uint64_t>(c);
    }
    void skip_items(std::uint64_t n, ScalarType t) {
        for (std::uint64_t k = 0; k < n; ++k) scalar(t);
    }
    /// Whatever follows the last element; only blank space is expected.
    bool trailing_data() {
        while (p_ < end_ && (is_blank(*p_) || *p_ == '\n')) ++p_;
        return p_ < end_;
    }
    std::size_t line() const { return line_; }
    /// A location to report later: the line.
    std::size_t here() const { return line_; }
    [[noreturn]] void fail(const std::string& what) const { fail_at_line(name_, line_, what); }
    [[noreturn]] void fail_at(std::size_t where, const std::string& what) const {
        fail_at_line(name_, where, what);
    }

private:
    void skip_blanks() {
        while (p_ != line_end_ && is_blank(*p_)) ++p_;
    }

    const char* p_;
    const char* end_;
    const char* line_end_ = nullptr;
    std::size_t line_;
    const std::string& name_;
    const Element* element_ = nullptr;
};

/// Cursor over a binary body in the file's byte order (Swap when it is not the host's).
template <bool Swap>
class BinarySource {
public:
    BinarySource(const char* file_begin, std::size_t body_offset, std::size_t size, const std::string& name)
        : begin_(file_begin), p_(file_begin + body_offset), end_(file_begin + size), name_(name) {}

    void begin_instance(const Element& e, std::uint64_t i) {
        element_ = &e;
        instance_ = i;
    }
    void end_instance() {}
    double scalar(ScalarType t) {
        need(std::size_t(scalar_type_size(t)));
        const double v =
            visit_type(t, [this](auto tag) { return double(io::ply::load<decltype(tag), Swap>(p_)); });
        p_ += scalar_type_size(t);
        return v;
    }
    std::uint64_t list_count(ScalarType t, ScalarType item) {
        const double c = scalar(t);
        if (c < 0) fail("negative list count " + value_text(c));
        const auto n = static_cast<std::uint64_t>(c);
        if (n > remaining() / std::size_t(scalar_type_size(item)))
            fail("truncated body: a list of " + std::to_string(n) + " values does not fit in the " +
                 std::to_string(remaining()) + " bytes left");
        return n;
    }
    void skip_items(std::uint64_t n, ScalarType t) { p_ += n * std::uint64_t(scalar_type_size(t)); }
    bool trailing_data() const { return p_ < end_; }
    std::size_t remaining() const { return std::size_t(end_ - p_); }
    std::size_t offset() const { return std::size_t(p_ - begin_); }
    const char* cursor() const { return p_; }
    void advance(std::size_t n) { p_ += n; }
    /// A location to report later: the byte offset.
    std::size_t here() const { return offset(); }
    [[noreturn]] void fail(const std::string& what) const { fail_at_byte(name_, offset(), what); }
    [[noreturn]] void fail_at(std::size_t where, const std::string& what) const {
        fail_at_byte(name_, where, what);
    }

private:
    void need(std::size_t n) const {
        if (remaining() < n)
            fail("truncated body: the file ends inside instance " + std::to_string(instance_) +
                 " of element '" + element_->name + "'");
    }

    const char* begin_;
    const char* p_;
    const char* end_;
    const std::string& name_;
    const Element* element_ = nullptr;
    std::uint64_t instance_ = 0;
};

/// A vertex index read from a face or grid list: an integer in [0, vertex_count).
template <class Source>
Index checked_vertex_index(Source& src, ScalarType t, const Builder& b, const char* what) {
    const std::size_t where = src.here();
    const double v = src.scalar(t);
    if (!(v >= 0) || v >= double(b.vertex_count) || v != std::floor(v))
        src.fail_at(where, std::string(what) + " vertex index " + value_text(v) +
                               " is out of range (the file has " + std::to_string(b.vertex_count) +
                               " vertices)");
    return static_cast<Index>(v);
}

template <class Source>
void emit_polygon(Source& src, Builder& b) {
    const std::size_t n = b.polygon.size();
    if (n < 3) src.fail("a face with " + std::to_string(n) + " corners (at least 3 are needed)");
    if (n > 3) ++b.triangulated_polygons;
    for (std::size_t k = 1; k + 1 < n; ++k) {  // fan around the first corner keeps the orientation
        b.mesh.triangles.push_back({b.polygon[0], b.polygon[k], b.polygon[k + 1]});
        for (std::size_t j = 0; j < b.face_values.size(); ++j)
            b.mesh.face_properties[j].values.push_back(b.face_values[j]);
    }
}

/// Reads every instance of one element, value by value (ASCII, and binary elements with lists).
template <class Source>
void read_instances(Source& src, const Element& e, const std::vector<Slot>& slots, Builder& b) {
    for (std::uint64_t i = 0; i < e.count; ++i) {
        src.begin_instance(e, i);
        b.polygon.clear();
        for (std::size_t k = 0; k < e.props.size(); ++k) {
            const Property& p = e.props[k];
            const Slot& s = slots[k];
            if (!p.is_list) {
                const double v = src.scalar(p.type);
                switch (s.kind) {
                    case SlotKind::Position:
                        b.mesh.positions[i].*s.member = v;
                        break;
                    case SlotKind::Column:
                        s.column[i] = v;
                        break;
                    case SlotKind::FaceValue:
                        b.face_values[s.face_value] = v;
                        break;
                    default:
                        break;
                }
                continue;
            }
            const std::uint64_t n = src.list_count(p.count_type, p.type);
            if (s.kind == SlotKind::FaceIndices) {
                if (n < 3) src.fail("a face with " + std::to_string(n) + " corners (at least 3 are needed)");
                for (std::uint64_t j = 0; j < n; ++j)
                    b.polygon.push_back(checked_vertex_index(src, p.type, b, "face"));
            } else if (s.kind == SlotKind::GridCell) {
                if (n > 1)
                    src.fail("a range_grid entry with " + std::to_string(n) + " vertices (0 or 1 expected)");
                (*b.grid)[i] = n == 1 ? std::int32_t(checked_vertex_index(src, p.type, b, "range_grid")) : -1;
            } else {
                src.skip_items(n, p.type);
            }
        }
        src.end_instance();
        if (!b.polygon.empty()) emit_polygon(src, b);
    }
}

/// Decodes `n` values of one scalar property, `stride` bytes apart, into its slot from instance
/// `first` on. One instantiation per type and byte order: no dispatch inside the loop.
template <typename T, bool Swap>
void decode_column(const char* p, std::size_t stride, std::size_t n, const Slot& s,
                   std::vector<Vec3>& positions, std::size_t first) {
    if (s.kind == SlotKind::Position) {
        Vec3* out = positions.data() + first;
        for (std::size_t i = 0; i < n; ++i, p += stride) out[i].*s.member = double(io::ply::load<T, Swap>(p));
    } else if (s.kind == SlotKind::Column) {
        double* out = s.column + first;
        for (std::size_t i = 0; i < n; ++i, p += stride) out[i] = double(io::ply::load<T, Swap>(p));
    }
}

/// An element of scalars only: every instance has the same size, so the whole element is one
/// bounds check and then blocks small enough to stay in cache, decoded property by property.
template <bool Swap>
void read_fixed_binary(BinarySource<Swap>& src, const Element& e, const std::vector<Slot>& slots,
                       Builder& b) {
    std::size_t stride = 0;
    std::vector<std::size_t> offsets;
    for (const Property& p : e.props) {
        offsets.push_back(stride);
        stride += std::size_t(scalar_type_size(p.type));
    }
    if (stride == 0) return;
    if (e.count > src.remaining() / stride)
        src.fail("truncated body: element '" + e.name + "' needs " + std::to_string(e.count) + " x " +
                 std::to_string(stride) + " bytes, only " + std::to_string(src.remaining()) + " are left");
    const std::size_t count = std::size_t(e.count);
    constexpr std::size_t kBlockBytes = 32 * 1024;
    const std::size_t block = std::max<std::size_t>(1, kBlockBytes / stride);
    const char* base = src.cursor();
    for (std::size_t first = 0; first < count; first += block) {
        const std::size_t n = std::min(block, count - first);
        for (std::size_t k = 0; k < e.props.size(); ++k) {
            if (slots[k].kind == SlotKind::Skip) continue;
            const char* p = base + first * stride + offsets[k];
            visit_type(e.props[k].type, [&](auto tag) {
                decode_column<decltype(tag), Swap>(p, stride, n, slots[k], b.mesh.positions, first);
            });
        }
    }
    src.advance(count * stride);
}

/// The usual face element, a single list of integer indices: one loop per (count type, index type)
/// pair, with the bounds checked once per face instead of once per value.
template <typename C, typename I, bool Swap>
void decode_faces(BinarySource<Swap>& src, const Element& e, Builder& b) {
    const char* p = src.cursor();
    const char* const end = p + src.remaining();
    const std::uint64_t nv = b.vertex_count;
    std::vector<Triangle>& tris = b.mesh.triangles;
    const auto fail_here = [&](const char* at, const std::string& what) {
        src.advance(std::size_t(at - src.cursor()));
        src.fail(what);
    };
    for (std::uint64_t i = 0; i < e.count; ++i) {
        if (std::size_t(end - p) < sizeof(C))
            fail_here(p, "truncated body: the file ends inside instance " + std::to_string(i) +
                             " of element 'face'");
        const C count = io::ply::load<C, Swap>(p);
        const char* items = p + sizeof(C);
        if (!(count >= C(3)))
            fail_here(p + sizeof(C),
                      "a face with " + std::to_string(count) + " corners (at least 3 are needed)");
        const auto n = std::uint64_t(count);
        if (n > std::size_t(end - items) / sizeof(I))
            fail_here(items, "truncated body: a list of " + std::to_string(n) +
                                 " values does not fit in the " + std::to_string(end - items) +
                                 " bytes left");
        b.polygon.resize(std::size_t(n));
        for (std::size_t j = 0; j < n; ++j) {
            const I v = io::ply::load<I, Swap>(items + j * sizeof(I));
            if (v < I(0) || std::uint64_t(v) >= nv)
                fail_here(items + j * sizeof(I), "face vertex index " + std::to_string(v) +
                                                     " is out of range (the file has " + std::to_string(nv) +
                                                     " vertices)");
            b.polygon[j] = Index(v);
        }
        if (n == 3) {
            tris.push_back({b.polygon[0], b.polygon[1], b.polygon[2]});
        } else {
            ++b.triangulated_polygons;
            for (std::size_t k = 1; k + 1 < n; ++k)
                tris.push_back({b.polygon[0], b.polygon[k], b.polygon[k + 1]});
        }
        p = items + n * sizeof(I);
    }
    src.advance(std::size_t(p - src.cursor()));
    b.polygon.clear();
}

/// Whether decode_faces applies: a face element made of one integer index list only.
bool is_plain_face_element(const Element& e, const std::vector<Slot>& slots) {
    return e.props.size() == 1 && slots[0].kind == SlotKind::FaceIndices && is_integer_type(e.props[0].type);
}

template <bool Swap>
void read_plain_faces(BinarySource<Swap>& src, const Element& e, Builder& b) {
    visit_type(e.props[0].count_type, [&](auto count_tag) {
        visit_type(e.props[0].type, [&](auto index_tag) {
            using C = decltype(count_tag);
            using I = decltype(index_tag);
            if constexpr (std::is_integral_v<C> && std::is_integral_v<I>) decode_faces<C, I, Swap>(src, e, b);
        });
    });
}

/// The smallest number of bytes one instance can take: in binary, its scalars plus the list counts;
/// in ASCII, a digit and a separator per property (a newline for an empty instance).
std::size_t min_instance_bytes(const Element& e, Format f) {
    if (f == Format::Ascii) return std::max<std::size_t>(1, 2 * e.props.size());
    std::size_t n = 0;
    for (const Property& p : e.props) n += std::size_t(scalar_type_size(p.is_list ? p.count_type : p.type));
    return n;
}

bool has_list(const Element& e) {
    return std::any_of(e.props.begin(), e.props.end(), [](const Property& p) { return p.is_list; });
}

const Property* find_prop(const Element& e, std::string_view name) {
    for (const Property& p : e.props)
        if (p.name == name) return &p;
    return nullptr;
}

struct GridShape {
    std::uint64_t cols = 0, rows = 0;
    bool have_cols = false, have_rows = false;
};

GridShape grid_shape(const Header& h) {
    GridShape g;
    for (const std::string& info : h.obj_info) {
        const std::vector<std::string_view> w = split_words(info);
        if (w.size() != 2) continue;
        if (w[0] == "num_cols") g.have_cols = parse_unsigned(w[1], g.cols);
        if (w[0] == "num_rows") g.have_rows = parse_unsigned(w[1], g.rows);
    }
    return g;
}

/// Prepares the mesh arrays an element fills and returns one slot per property. Counts were checked
/// against the bytes left before this is called, so the sizes are bounded by the file.
std::vector<Slot> plan_element(const Element& e, Builder& b, RangeGrid* grid, ReadReport& report) {
    std::vector<Slot> slots(e.props.size());
    TriangleMesh& mesh = b.mesh;
    if (e.name == "vertex") {
        // Room for the few copies of bowtie vertices that preprocessing appends (zip::preprocess_mesh):
        // without it the first copy moves the whole array to fresh memory (page faults and a copy).
        mesh.positions.reserve(std::size_t(e.count) + std::size_t(e.count) / 256 + 16);
        mesh.positions.resize(std::size_t(e.count));
        for (std::size_t k = 0; k < e.props.size(); ++k) {
            const Property& p = e.props[k];
            if (p.is_list) {
                report.warnings.push_back(b.name + ": skipped the vertex list property '" + p.name + "'");
                continue;
            }
            if (p.name == "x" || p.name == "y" || p.name == "z") {
                slots[k].kind = SlotKind::Position;
                slots[k].member = p.name == "x" ? &Vec3::x : p.name == "y" ? &Vec3::y : &Vec3::z;
            } else {
                mesh.vertex_properties.push_back(
                    PropertyArray{p.name, p.type, std::vector<double>(std::size_t(e.count))});
            }
        }
        // Pointers are taken once the vector of properties has stopped growing.
        for (std::size_t k = 0, col = 0; k < e.props.size(); ++k) {
            const Property& p = e.props[k];
            if (p.is_list || slots[k].kind == SlotKind::Position) continue;
            slots[k].kind = SlotKind::Column;
            slots[k].column = mesh.vertex_properties[col++].values.data();
        }
    } else if (e.name == "face") {
        bool have_indices = false;
        for (std::size_t k = 0; k < e.props.size(); ++k) {
            const Property& p = e.props[k];
            if (p.is_list && !have_indices && (p.name == "vertex_indices" || p.name == "vertex_index")) {
                slots[k].kind = SlotKind::FaceIndices;
                have_indices = true;
            } else if (p.is_list) {
                report.warnings.push_back(b.name + ": skipped the face list property '" + p.name + "'");
            } else {
                slots[k].kind = SlotKind::FaceValue;
                slots[k].face_value = mesh.face_properties.size();
                mesh.face_properties.push_back(PropertyArray{p.name, p.type, {}});
                mesh.face_properties.back().values.reserve(std::size_t(e.count));
            }
        }
        b.face_values.assign(mesh.face_properties.size(), 0.0);
        mesh.triangles.reserve(std::size_t(e.count));
        if (!have_indices)
            fail_at_line(b.name, e.line,
                         "element 'face' has no list property 'vertex_indices' or 'vertex_index'");
    } else if (e.name == "range_grid" && grid) {
        for (std::size_t k = 0; k < e.props.size(); ++k)
            if (e.props[k].is_list && e.props[k].name == "vertex_indices") slots[k].kind = SlotKind::GridCell;
        grid->cells.assign(std::size_t(e.count), -1);
        b.grid = &grid->cells;
    } else {
        report.warnings.push_back(b.name + ": skipped element '" + e.name + "' (" + std::to_string(e.count) +
                                  " instances)");
    }
    return slots;
}

/// Checks the header's promises that do not need the body: required properties, the range grid's
/// shape, and that each element fits in what is left of the file.
void check_layout(const Header& h, std::size_t size, const std::string& name, RangeGrid* grid) {
    const Element* vertex = nullptr;
    for (const Element& e : h.elements) {
        if (e.name == "vertex") vertex = &e;
        if (e.name == "vertex") {
            for (const char* axis : {"x", "y", "z"}) {
                const Property* p = find_prop(e, axis);
                if (!p)
                    fail_at_line(name, e.line,
                                 std::string("element 'vertex' has no property '") + axis + "'");
                if (p->is_list)
                    fail_at_line(name, e.line, std::string("vertex property '") + axis + "' is a list");
            }
        }
        if (e.name == "range_grid") {
            const Property* p = find_prop(e, "vertex_indices");
            if (!p || !p->is_list)
                fail_at_line(name, e.line, "element 'range_grid' has no list property 'vertex_indices'");
            const GridShape g = grid_shape(h);
            if (!g.have_cols || !g.have_rows)
                fail_at_line(name, e.line,
                             "a range_grid needs 'obj_info num_cols' and 'obj_info num_rows' lines");
            if (g.cols > std::numeric_limits<std::uint32_t>::max() ||
                g.rows > std::numeric_limits<std::uint32_t>::max() || g.cols * g.rows != e.count)
                fail_at_line(name, e.line,
                             "range_grid has " + std::to_string(e.count) +
                                 " entries but num_cols x num_rows = " + std::to_string(g.cols) + " x " +
                                 std::to_string(g.rows));
            grid->cols = std::uint32_t(g.cols);
            grid->rows = std::uint32_t(g.rows);
        }
    }
    if (!vertex) fail_at_line(name, h.body_line - 1, "the file has no 'vertex' element");
    // Every element's smallest possible size, summed, must fit: this bounds every allocation below.
    const std::size_t body = size - h.body_offset;
    std::size_t need = 0;
    for (const Element& e : h.elements) {
        const std::size_t min = min_instance_bytes(e, h.format);
        const std::size_t slack = h.format == Format::Ascii ? 1 : 0;  // the last line may lack its newline
        // Binary: reported at the end of the file, where the data runs out; ASCII: at the header line.
        const auto too_big = [&](const std::string& what) {
            const std::string msg =
                what + " (element '" + e.name + "' on header line " + std::to_string(e.line) + ")";
            if (h.format == Format::Ascii) fail_at_line(name, e.line, msg);
            fail_at_byte(name, size, "truncated body: " + msg);
        };
        if (min > 0 && e.count > (body + slack) / min)
            too_big(std::to_string(e.count) + " instances declared, more than the " + std::to_string(body) +
                    " bytes of the body can hold");
        need += std::size_t(e.count) * min;
        if (need > body + slack)
            too_big("the elements up to this one need at least " + std::to_string(need) +
                    " bytes, the body has " + std::to_string(body));
    }
    // Vertex indices are int in every writer, and Index must hold them with room for kInvalidIndex.
    if (vertex->count > std::uint64_t(std::numeric_limits<std::int32_t>::max()))
        fail_at_line(name, vertex->line, "too many vertices (" + std::to_string(vertex->count) + ")");
}

template <class Source>
void read_body(Source& src, const Header& h, Builder& b, RangeGrid* grid, ReadReport& report) {
    for (const Element& e : h.elements) {
        const std::vector<Slot> slots = plan_element(e, b, grid, report);
        if (e.name == "vertex") {
            if constexpr (std::is_same_v<Source, AsciiSource>) {
                b.ascii = true;
                b.vertex_first_line = src.line();
            } else {
                b.vertex_first_offset = src.offset();
                b.vertex_stride = has_list(e) ? 0 : min_instance_bytes(e, h.format);
            }
        }
        if constexpr (!std::is_same_v<Source, AsciiSource>) {
            if (!has_list(e)) {
                read_fixed_binary(src, e, slots, b);
                continue;
            }
            if (is_plain_face_element(e, slots)) {
                read_plain_faces(src, e, b);
                continue;
            }
        }
        read_instances(src, e, slots, b);
    }
    if (src.trailing_data()) report.warnings.push_back(b.name + ": ignored data after the last element");
}

/// Moves a "scan" property out of the named properties into the provenance array.
void take_scan_property(std::vector<PropertyArray>& props, std::vector<Index>& out, const std::string& name,
                        const char* what) {
    auto it =
        std::find_if(props.begin(), props.end(), [](const PropertyArray& p) { return p.name == "scan"; });
    if (it == props.end()) return;
    out.resize(it->values.size());
    for (std::size_t i = 0; i < it->values.size(); ++i) {
        const double v = it->values[i];
        if (!(v >= 0) || v > double(std::numeric_limits<Index>::max() - 1) || v != std::floor(v))
            throw InvalidInput(name + ": " + what + " " + std::to_string(i) +
                               ": property 'scan' = " + value_text(v) + " is not a scan index");
        out[i] = static_cast<Index>(v);
    }
    props.erase(it);
}

ScalarType position_type_of(const Header& h) {
    for (const Element& e : h.elements) {
        if (e.name != "vertex") continue;
        const ScalarType x = find_prop(e, "x")->type;
        if (find_prop(e, "y")->type == x && find_prop(e, "z")->type == x) return x;
        return ScalarType::Float64;
    }
    return ScalarType::Float32;
}

/// The NaN/Inf policy for a grid scan: vertices are dropped before triangulating, and the grid
/// cells follow the renumbering apply_non_finite_policy does (kept vertices keep their order).
/// The shared NaN/Inf policy; an error names the line or byte offset of the first bad vertex.
void apply_policy(TriangleMesh& mesh, NonFinitePolicy policy, const Builder& b, ReadReport& report) {
    std::string where = b.name;
    if (policy == NonFinitePolicy::Error) {
        const auto bad =
            std::find_if(mesh.positions.begin(), mesh.positions.end(), [](Vec3 p) { return !is_finite(p); });
        if (bad != mesh.positions.end()) where = b.vertex_location(std::size_t(bad - mesh.positions.begin()));
    }
    io::apply_non_finite_policy(mesh, policy, where, &report);
}

void apply_policy_to_grid_scan(TriangleMesh& mesh, RangeGrid& grid, NonFinitePolicy policy, const Builder& b,
                               ReadReport& report) {
    std::vector<std::int32_t> remap(mesh.positions.size());
    std::int32_t next = 0;
    for (std::size_t v = 0; v < mesh.positions.size(); ++v)
        remap[v] = is_finite(mesh.positions[v]) ? next++ : -1;
    apply_policy(mesh, policy, b, report);
    if (std::size_t(next) == remap.size()) return;
    for (std::int32_t& c : grid.cells)
        if (c >= 0) c = remap[std::size_t(c)];
}

}  // namespace

Scan read_ply_buffer(const char* data, std::size_t size, const std::string& name, const ReadOptions& options,
                     ReadReport* report) {
    ReadReport local;
    ReadReport& rep = report ? *report : local;
    const Header h = parse_header(data, size, name);
    RangeGrid grid;
    check_layout(h, size, name, &grid);
    const bool has_grid = std::any_of(h.elements.begin(), h.elements.end(),
                                      [](const Element& e) { return e.name == "range_grid"; });
    const bool has_faces =
        std::any_of(h.elements.begin(), h.elements.end(), [](const Element& e) { return e.name == "face"; });

    Scan scan;
    TriangleMesh& mesh = scan.mesh;
    mesh.comments = h.comments;
    mesh.obj_info = h.obj_info;
    mesh.position_type = position_type_of(h);
    Builder b(name, mesh);
    for (const Element& e : h.elements)
        if (e.name == "vertex") b.vertex_count = e.count;

    if (h.format == Format::Ascii) {
        AsciiSource src(data + h.body_offset, data + size, h.body_line, name);
        read_body(src, h, b, &grid, rep);
    } else if ((h.format == Format::BinaryBigEndian) != io::ply::kHostIsBigEndian) {
        BinarySource<true> src(data, h.body_offset, size, name);
        read_body(src, h, b, &grid, rep);
    } else {
        BinarySource<false> src(data, h.body_offset, size, name);
        read_body(src, h, b, &grid, rep);
    }
    rep.triangulated_polygons += b.triangulated_polygons;
    take_scan_property(mesh.vertex_properties, mesh.vertex_scan, name, "vertex");
    take_scan_property(mesh.face_properties, mesh.face_scan, name, "face");

    if (has_grid) {
        // The policy runs before triangulating, and the grid follows the renumbering, so that it
        // stays valid whether or not it is triangulated.
        apply_policy_to_grid_scan(mesh, grid, options.non_finite, b, rep);
        if (!has_faces) {
            mesh.triangles = triangulate_range_grid(grid, mesh.positions, options.range_grid);
            rep.grid_triangles_dropped += max_grid_triangles(grid) - mesh.triangles.size();
            scan.view_direction = Vec3{0, 0, -1};
        }
        scan.grid = std::move(grid);
    } else {
        apply_policy(mesh, options.non_finite, b, rep);
    }
    scan.name = std::filesystem::path(name).filename().string();
    return scan;
}

namespace io {

Scan read_ply(const std::string& path, const ReadOptions& options, ReadReport* report) {
    const std::string data = read_file(path);
    Scan scan = read_ply_buffer(data.data(), data.size(), path, options, report);
    scan.source_path = path;
    return scan;
}

}  // namespace io
}  // namespace meshzipper
