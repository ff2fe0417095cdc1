#include <meshzipper/errors.h>
#include <meshzipper/mesh.h>
#include <meshzipper/scan.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace meshzipper {

std::string_view scalar_type_name(ScalarType t) {
    switch (t) {
        case ScalarType::Int8:
            return "char";
        case ScalarType::UInt8:
            return "uchar";
        case ScalarType::Int16:
            return "short";
        case ScalarType::UInt16:
            return "ushort";
        case ScalarType::Int32:
            return "int";
        case ScalarType::UInt32:
            return "uint";
        case ScalarType::Float32:
            return "float";
        case ScalarType::Float64:
            return "double";
    }
    return "?";
}

int scalar_type_size(ScalarType t) {
    switch (t) {
        case ScalarType::Int8:
        case ScalarType::UInt8:
            return 1;
        case ScalarType::Int16:
        case ScalarType::UInt16:
            return 2;
        case ScalarType::Int32:
        case ScalarType::UInt32:
        case ScalarType::Float32:
            return 4;
        case ScalarType::Float64:
            return 8;
    }
    return 0;
}

bool is_integer_type(ScalarType t) { return t != ScalarType::Float32 && t != ScalarType::Float64; }

double cast_to_type(double v, ScalarType t) {
    const auto clamp_round = [v](double lo, double hi) {
        if (std::isnan(v)) return 0.0;
        return std::clamp(std::round(v), lo, hi);
    };
    switch (t) {
        case ScalarType::Int8:
            return clamp_round(-128, 127);
        case ScalarType::UInt8:
            return clamp_round(0, 255);
        case ScalarType::Int16:
            return clamp_round(-32768, 32767);
        case ScalarType::UInt16:
            return clamp_round(0, 65535);
        case ScalarType::Int32:
            return clamp_round(-2147483648.0, 2147483647.0);
        case ScalarType::UInt32:
            return clamp_round(0, 4294967295.0);
        case ScalarType::Float32:
            return static_cast<double>(static_cast<float>(v));
        case ScalarType::Float64:
            return v;
    }
    return v;
}

const PropertyArray* find_property(const std::vector<PropertyArray>& props, std::string_view name) {
    for (const auto& p : props)
        if (p.name == name) return &p;
    return nullptr;
}

PropertyArray* find_property(std::vector<PropertyArray>& props, std::string_view name) {
    for (auto& p : props)
        if (p.name == name) return &p;
    return nullptr;
}

PropertyArray& add_property(std::vector<PropertyArray>& props, std::string_view name, ScalarType type,
                            std::size_t n, double fill) {
    if (PropertyArray* p = find_property(props, name)) {
        p->values.resize(n, fill);
        return *p;
    }
    props.push_back(PropertyArray{std::string(name), type, std::vector<double>(n, fill)});
    return props.back();
}

bool has_normals(const TriangleMesh& mesh) {
    return find_property(mesh.vertex_properties, "nx") && find_property(mesh.vertex_properties, "ny") &&
           find_property(mesh.vertex_properties, "nz");
}

Vec3 vertex_normal(const TriangleMesh& mesh, Index v) {
    return {find_property(mesh.vertex_properties, "nx")->values[v],
            find_property(mesh.vertex_properties, "ny")->values[v],
            find_property(mesh.vertex_properties, "nz")->values[v]};
}

void set_vertex_normals(TriangleMesh& mesh, const std::vector<Vec3>& normals) {
    const std::size_t n = mesh.positions.size();
    const char* names[3] = {"nx", "ny", "nz"};
    for (int k = 0; k < 3; ++k) {
        PropertyArray& p = add_property(mesh.vertex_properties, names[k], ScalarType::Float32, n);
        for (std::size_t i = 0; i < n && i < normals.size(); ++i)
            p.values[i] = cast_to_type(normals[i][k], p.type);
    }
}

std::vector<Vec3> compute_vertex_normals(const TriangleMesh& mesh) {
    std::vector<Vec3> normals(mesh.positions.size());
    for (const Triangle& t : mesh.triangles) {
        const Vec3 n =
            cross(mesh.positions[t[1]] - mesh.positions[t[0]], mesh.positions[t[2]] - mesh.positions[t[0]]);
        for (Index v : t) normals[v] += n;  // |n| = 2 * area: area weighting
    }
    for (Vec3& n : normals) n = normalized(n);
    return normals;
}

const PropertyArray* confidence_property(const TriangleMesh& mesh) {
    if (const PropertyArray* p = find_property(mesh.vertex_properties, "confidence")) return p;
    return find_property(mesh.vertex_properties, "quality");
}

void validate_layout(const TriangleMesh& mesh) {
    const std::size_t nv = mesh.positions.size(), nf = mesh.triangles.size();
    for (const auto& p : mesh.vertex_properties)
        if (p.values.size() != nv)
            throw InvalidInput("vertex property '" + p.name + "' has " + std::to_string(p.values.size()) +
                               " values for " + std::to_string(nv) + " vertices");
    for (const auto& p : mesh.face_properties)
        if (p.values.size() != nf)
            throw InvalidInput("face property '" + p.name + "' has " + std::to_string(p.values.size()) +
                               " values for " + std::to_string(nf) + " faces");
    if (!mesh.vertex_scan.empty() && mesh.vertex_scan.size() != nv)
        throw InvalidInput("vertex_scan has the wrong size");
    if (!mesh.face_scan.empty() && mesh.face_scan.size() != nf)
        throw InvalidInput("face_scan has the wrong size");
    for (std::size_t f = 0; f < nf; ++f)
        for (Index v : mesh.triangles[f])
            if (v >= nv)
                throw InvalidInput("face " + std::to_string(f) + " uses vertex " + std::to_string(v) +
                                   " of " + std::to_string(nv));
}

void transform_mesh(TriangleMesh& mesh, const Transform& t) {
    for (Vec3& p : mesh.positions) p = t.apply_point(p);
    if (has_normals(mesh)) {
        PropertyArray* nx = find_property(mesh.vertex_properties, "nx");
        PropertyArray* ny = find_property(mesh.vertex_properties, "ny");
        PropertyArray* nz = find_property(mesh.vertex_properties, "nz");
        for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
            const Vec3 n = t.apply_normal({nx->values[i], ny->values[i], nz->values[i]});
            nx->values[i] = cast_to_type(n.x, nx->type);
            ny->values[i] = cast_to_type(n.y, ny->type);
            nz->values[i] = cast_to_type(n.z, nz->type);
        }
    }
}

namespace {
void append_properties(std::vector<PropertyArray>& a, std::size_t na, const std::vector<PropertyArray>& b,
                       std::size_t nb) {
    for (const PropertyArray& pb : b) {
        PropertyArray& pa = add_property(a, pb.name, pb.type, na, 0);
        pa.values.insert(pa.values.end(), pb.values.begin(), pb.values.end());
    }
    for (PropertyArray& pa : a) pa.values.resize(na + nb, 0);  // properties b lacks
}
}  // namespace

void append_mesh(TriangleMesh& a, const TriangleMesh& b) {
    const std::size_t na = a.positions.size(), nfa = a.triangles.size();
    const auto offset = static_cast<Index>(na);
    append_properties(a.vertex_properties, na, b.vertex_properties, b.positions.size());
    append_properties(a.face_properties, nfa, b.face_properties, b.triangles.size());
    a.positions.insert(a.positions.end(), b.positions.begin(), b.positions.end());
    for (Triangle t : b.triangles) a.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
    if (!a.vertex_scan.empty() || !b.vertex_scan.empty()) {
        a.vertex_scan.resize(na, 0);
        if (b.vertex_scan.empty())
            a.vertex_scan.resize(a.positions.size(), 0);
        else
            a.vertex_scan.insert(a.vertex_scan.end(), b.vertex_scan.begin(), b.vertex_scan.end());
    }
    if (!a.face_scan.empty() || !b.face_scan.empty()) {
        a.face_scan.resize(nfa, 0);
        if (b.face_scan.empty())
            a.face_scan.resize(a.triangles.size(), 0);
        else
            a.face_scan.insert(a.face_scan.end(), b.face_scan.begin(), b.face_scan.end());
    }
    if (a.position_type != b.position_type) a.position_type = ScalarType::Float64;
}

std::size_t keep_vertices(TriangleMesh& mesh, const std::vector<bool>& keep) {
    const std::size_t n = mesh.positions.size();
    std::vector<Index> remap(n, kInvalidIndex);
    Index next = 0;
    for (std::size_t i = 0; i < n; ++i)
        if (keep[i]) remap[i] = next++;
    if (next == n) return 0;
    const auto compact = [&](auto& values) {
        if (values.empty()) return;
        for (std::size_t i = 0; i < n; ++i)
            if (remap[i] != kInvalidIndex) values[remap[i]] = values[i];
        values.resize(next);
    };
    compact(mesh.positions);
    compact(mesh.vertex_scan);
    for (auto& p : mesh.vertex_properties) compact(p.values);
    for (Triangle& t : mesh.triangles)
        for (Index& v : t) {
            MZ_CHECK(remap[v] != kInvalidIndex, "keep_vertices: a kept face uses a removed vertex");
            v = remap[v];
        }
    return n - next;
}

std::size_t remove_unreferenced_vertices(TriangleMesh& mesh) {
    std::vector<bool> used(mesh.positions.size(), false);
    for (const Triangle& t : mesh.triangles)
        for (Index v : t) used[v] = true;
    return keep_vertices(mesh, used);
}

void filter_faces(TriangleMesh& mesh, const std::vector<bool>& keep) {
    std::size_t out = 0;
    const std::size_t nf = mesh.triangles.size();
    for (std::size_t f = 0; f < nf; ++f) {
        if (!keep[f]) continue;
        mesh.triangles[out] = mesh.triangles[f];
        if (!mesh.face_scan.empty()) mesh.face_scan[out] = mesh.face_scan[f];
        for (auto& p : mesh.face_properties) p.values[out] = p.values[f];
        ++out;
    }
    mesh.triangles.resize(out);
    if (!mesh.face_scan.empty()) mesh.face_scan.resize(out);
    for (auto& p : mesh.face_properties) p.values.resize(out);
}

void apply_transform(Scan& scan) {
    if (scan.transform_applied) return;
    transform_mesh(scan.mesh, scan.to_world);
    if (scan.viewpoint) scan.viewpoint = scan.to_world.apply_point(*scan.viewpoint);
    if (scan.view_direction)
        scan.view_direction = normalized(scan.to_world.apply_vector(*scan.view_direction));
    scan.transform_applied = true;
}

}  // namespace meshzipper
