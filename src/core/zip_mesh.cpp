#include "core/zip_mesh.h"

#include "core/median.h"

#include <meshzipper/errors.h>
#include <meshzipper/validation.h>

#include <algorithm>
#include <cmath>

namespace meshzipper::zip {

Index ZipMesh::add_vertex(Vec3 p, Index scan, std::span<const std::pair<Index, double>> blend) {
    const auto v = static_cast<Index>(positions.size());
    positions.push_back(p);
    vertex_scan.push_back(scan);
    vertex_original.push_back(0);
    vertex_faces.emplace_back();
    fans_changed.push_back(0);  // no face yet: one fan at most
    for (PropertyArray& prop : vertex_properties) {
        double value = 0;
        for (auto [u, w] : blend) value += w * prop.values[u];
        prop.values.push_back(value);
    }
    // Normals are blended component-wise above; renormalise them as one vector.
    PropertyArray* nx = find_property(vertex_properties, "nx");
    PropertyArray* ny = find_property(vertex_properties, "ny");
    PropertyArray* nz = find_property(vertex_properties, "nz");
    if (nx && ny && nz) {
        const Vec3 n = normalized({nx->values[v], ny->values[v], nz->values[v]});
        nx->values[v] = n.x;
        ny->values[v] = n.y;
        nz->values[v] = n.z;
    }
    for (PropertyArray& prop : vertex_properties) prop.values[v] = cast_to_type(prop.values[v], prop.type);
    return v;
}

Index ZipMesh::add_face(Triangle t, Index scan, bool seam) {
    const auto f = static_cast<Index>(triangles.size());
    MZ_CHECK(t[0] != t[1] && t[1] != t[2] && t[0] != t[2], "add_face: repeated vertex");
    triangles.push_back(t);
    face_scan.push_back(scan);
    face_alive.push_back(1);
    face_seam.push_back(seam ? 1 : 0);
    for (Index v : t) {
        vertex_faces[v].push_back(f);
        fans_changed[v] = 1;
    }
    ++alive_faces;
    return f;
}

void ZipMesh::remove_face(Index f) {
    if (!face_alive[f]) return;
    face_alive[f] = 0;
    for (Index v : triangles[f]) fans_changed[v] = 1;
    --alive_faces;
}

void ZipMesh::restore_face(Index f) {
    if (face_alive[f]) return;
    face_alive[f] = 1;
    for (Index v : triangles[f]) fans_changed[v] = 1;
    ++alive_faces;
}

std::vector<Index> ZipMesh::edge_faces(Index u, Index v) const {
    std::vector<Index> out;
    for_each_face_of_vertex(u, [&](Index f) {
        const Triangle& t = triangles[f];
        if (t[0] == v || t[1] == v || t[2] == v) out.push_back(f);
    });
    return out;
}

std::size_t ZipMesh::edge_face_count(Index u, Index v) const {
    std::size_t n = 0;
    for_each_face_of_vertex(u, [&](Index f) {
        const Triangle& t = triangles[f];
        if (t[0] == v || t[1] == v || t[2] == v) ++n;
    });
    return n;
}

Index ZipMesh::opposite_face(Index f, Index u, Index v) const {
    // The last such face in u's list (the one a walk in order would keep, where an edge has more
    // than two): looked for from the end, where the walk can stop at the first.
    const FaceList& fan = vertex_faces[u];
    for (const Index* it = fan.end(); it != fan.begin();) {
        const Index g = *--it;
        if (g == f || !face_alive[g]) continue;
        const Triangle& t = triangles[g];
        if (t[0] == v || t[1] == v || t[2] == v) return g;
    }
    return kInvalidIndex;
}

bool ZipMesh::is_border_vertex(Index v) const {
    // The answer of the loop below with the fan read once instead of once per edge: edge (v, w) is a
    // border edge when exactly one alive face of v's fan contains w, i.e. when w is, once only, one
    // of the two other corners of the fan's faces. Erosion asks this for nearly every sample whose
    // closest point is a vertex of the other scan. (Only when every face of the fan contains v, as
    // add_face makes it; else the loop below.)
    constexpr std::size_t kLocal = 64;  // other corners: two per face
    Index corners[kLocal];
    std::size_t n = 0;
    bool fits = true;
    for (Index f : vertex_faces[v]) {
        if (!face_alive[f]) continue;
        const Triangle& t = triangles[f];
        const int j = t[0] == v ? 0 : (t[1] == v ? 1 : (t[2] == v ? 2 : -1));
        if (j < 0 || n + 2 > kLocal) {
            fits = false;
            break;
        }
        corners[n++] = t[(j + 1) % 3];
        corners[n++] = t[(j + 2) % 3];
    }
    if (fits) {
        std::sort(corners, corners + n);
        for (std::size_t i = 0; i < n;) {
            std::size_t k = i + 1;
            while (k < n && corners[k] == corners[i]) ++k;
            if (k - i == 1) return true;
            i = k;
        }
        return false;
    }
    bool border = false;
    for_each_face_of_vertex(v, [&](Index f) {
        if (border) return;
        const Triangle& t = triangles[f];
        for (int j = 0; j < 3; ++j)
            if (t[j] == v && (is_border_edge(v, t[(j + 1) % 3]) || is_border_edge(v, t[(j + 2) % 3])))
                border = true;
    });
    return border;
}

std::vector<Index> ZipMesh::border_faces(Index scan) const {
    // One pass over the scan's edges marks the border vertices; testing each face's corners with
    // is_border_vertex instead would walk every fan many times.
    std::vector<std::uint8_t> border(positions.size(), 0);
    for (Index f = 0; f < triangles.size(); ++f) {
        if (!face_alive[f] || face_scan[f] != scan) continue;
        const Triangle& t = triangles[f];
        for (int j = 0; j < 3; ++j)
            if (is_border_edge(t[j], t[(j + 1) % 3])) border[t[j]] = border[t[(j + 1) % 3]] = 1;
    }
    std::vector<Index> out;
    for (Index f = 0; f < triangles.size(); ++f) {
        if (!face_alive[f] || face_scan[f] != scan) continue;
        const Triangle& t = triangles[f];
        if (border[t[0]] || border[t[1]] || border[t[2]]) out.push_back(f);
    }
    return out;
}

std::vector<std::pair<Index, Index>> ZipMesh::border_edges(Index scan) const {
    std::vector<std::pair<Index, Index>> out;
    for (Index f = 0; f < triangles.size(); ++f) {
        if (!face_alive[f] || face_scan[f] != scan) continue;
        const Triangle& t = triangles[f];
        for (int j = 0; j < 3; ++j)
            if (is_border_edge(t[j], t[(j + 1) % 3])) out.emplace_back(t[j], t[(j + 1) % 3]);
    }
    return out;
}

Vec3 ZipMesh::face_normal(Index f) const {
    const Triangle& t = triangles[f];
    return normalized(cross(positions[t[1]] - positions[t[0]], positions[t[2]] - positions[t[0]]));
}

double ZipMesh::face_area(Index f) const {
    const Triangle& t = triangles[f];
    return 0.5 * norm(cross(positions[t[1]] - positions[t[0]], positions[t[2]] - positions[t[0]]));
}

void ZipMesh::compact_adjacency() {
    for (FaceList& faces : vertex_faces) faces.erase_if([&](Index f) { return !face_alive[f]; });
}

namespace {

/// median_edge_length of the faces [first_face, face_count()), all alive and without a repeated
/// vertex, read from the fans the mesh has (faces listed in ascending order) instead of sorting the
/// scan's half-edges again: each edge counts once, from the first face that has it.
double median_edge_of_faces(const ZipMesh& zm, Index first_face) {
    std::vector<double> squares;  // of the edges' lengths
    squares.reserve(2 * (zm.face_count() - first_face));
    for (Index f = first_face; f < zm.face_count(); ++f) {
        const Triangle& t = zm.triangles[f];
        for (int j = 0; j < 3; ++j) {
            const Index u = t[j], v = t[(j + 1) % 3];
            bool first = true;
            for (Index g : zm.vertex_faces[u]) {
                if (g >= f) break;
                const Triangle& o = zm.triangles[g];
                if (o[0] == v || o[1] == v || o[2] == v) {
                    first = false;
                    break;
                }
            }
            if (first) squares.push_back(squared_norm(zm.positions[u] - zm.positions[v]));
        }
    }
    // The same median as validation's median_edge_length (core/median.h).
    return median_of_roots(squares);
}

}  // namespace

ZipMesh build_zip_mesh(const std::vector<Scan>& scans) {
    ZipMesh zm;
    std::size_t nv = 0, nf = 0;
    for (const Scan& s : scans) {
        nv += s.mesh.positions.size();
        nf += s.mesh.triangles.size();
    }
    // Clipping, repair and cleaning add vertices and faces (pair: +7 % and +21 %, all ten scans +14 %
    // and +38 %): room for them from the start, so that no array moves to fresh memory on the way
    // (each move copied the whole array into fresh pages: ~700 page faults in clipping on the pair).
    // Capacity never used costs address space only.
    const std::size_t vertex_room = nv + nv / 4 + 1024, face_room = nf + nf / 2 + 1024;
    zm.positions.reserve(vertex_room);
    zm.vertex_scan.reserve(vertex_room);
    zm.vertex_original.reserve(vertex_room);
    zm.vertex_faces.reserve(vertex_room);
    zm.fans_changed.reserve(vertex_room);
    zm.triangles.reserve(face_room);
    zm.face_scan.reserve(face_room);
    zm.face_alive.reserve(face_room);
    zm.face_seam.reserve(face_room);
    // United property list: every name any scan has, with the widest type seen first.
    for (const Scan& s : scans)
        for (const PropertyArray& p : s.mesh.vertex_properties)
            if (!find_property(zm.vertex_properties, p.name))
                zm.vertex_properties.push_back({p.name, p.type, {}});
    for (PropertyArray& p : zm.vertex_properties) p.values.reserve(vertex_room);

    for (std::size_t si = 0; si < scans.size(); ++si) {
        const Scan& s = scans[si];
        const auto scan_id = static_cast<Index>(si);
        const auto offset = static_cast<Index>(zm.positions.size());
        zm.positions.insert(zm.positions.end(), s.mesh.positions.begin(), s.mesh.positions.end());
        zm.vertex_scan.insert(zm.vertex_scan.end(), s.mesh.positions.size(), scan_id);
        zm.vertex_original.insert(zm.vertex_original.end(), s.mesh.positions.size(), 1);
        for (PropertyArray& p : zm.vertex_properties) {
            if (const PropertyArray* sp = find_property(s.mesh.vertex_properties, p.name))
                p.values.insert(p.values.end(), sp->values.begin(), sp->values.end());
            else
                p.values.insert(p.values.end(), s.mesh.positions.size(), 0.0);
        }
        zm.vertex_faces.resize(zm.positions.size());
        // Nobody has looked at the scans' fans here: all of them are to be checked (zipper() clears
        // the flags when preprocessing has split every bowtie).
        zm.fans_changed.resize(zm.positions.size(), 1);
        // The fans' lists are not sized beforehand: most hold their faces inline (FaceList), and
        // the few longer ones move to the heap once.
        // add_face for the whole scan at once: the per-face arrays filled in one go each.
        const auto first_face = static_cast<Index>(zm.triangles.size());
        for (const Triangle& t : s.mesh.triangles) {
            MZ_CHECK(t[0] != t[1] && t[1] != t[2] && t[0] != t[2], "add_face: repeated vertex");
            const Triangle shifted{t[0] + offset, t[1] + offset, t[2] + offset};
            const auto f = static_cast<Index>(zm.triangles.size());
            zm.triangles.push_back(shifted);
            for (Index v : shifted) zm.vertex_faces[v].push_back(f);
        }
        const std::size_t added = s.mesh.triangles.size();
        zm.face_scan.insert(zm.face_scan.end(), added, scan_id);
        zm.face_alive.insert(zm.face_alive.end(), added, 1);
        zm.face_seam.insert(zm.face_seam.end(), added, 0);
        zm.alive_faces += added;

        ScanInfo info;
        info.name = s.name;
        info.view_direction = s.view_direction;
        info.viewpoint = s.viewpoint;
        info.spacing = median_edge_of_faces(zm, first_face);  // = median_edge_length(s.mesh)
        info.input_order = si;
        // Box3::add's fmin and fmax are libm calls; for the finite coordinates zipper() admits, these
        // comparisons pick the same values (on ties the new one, as fmin and fmax do here).
        for (const Vec3& p : s.mesh.positions)
            for (int i = 0; i < 3; ++i) {
                info.bbox.min[i] = info.bbox.min[i] < p[i] ? info.bbox.min[i] : p[i];
                info.bbox.max[i] = info.bbox.max[i] > p[i] ? info.bbox.max[i] : p[i];
            }
        zm.scans.push_back(std::move(info));
    }
    return zm;
}

TriangleMesh to_triangle_mesh(const ZipMesh& zm, bool keep_unused_samples) {
    TriangleMesh out;
    const std::size_t nv = zm.positions.size();
    // Bytes, not vector<bool>: the marking is a random write per corner.
    std::vector<std::uint8_t> used(nv, 0);
    for (Index f = 0; f < zm.triangles.size(); ++f)
        if (zm.face_alive[f])
            for (Index v : zm.triangles[f]) used[v] = 1;
    std::vector<Index> remap(nv, kInvalidIndex);
    Index kept = 0;
    for (std::size_t v = 0; v < nv; ++v)
        if (used[v] || (keep_unused_samples && zm.vertex_original[v])) remap[v] = kept++;
    out.positions.reserve(kept);
    out.vertex_scan.reserve(kept);
    out.triangles.reserve(zm.alive_faces);
    out.face_scan.reserve(zm.alive_faces);
    for (std::size_t v = 0; v < nv; ++v) {
        if (remap[v] == kInvalidIndex) continue;
        out.positions.push_back(zm.positions[v]);
        out.vertex_scan.push_back(zm.vertex_scan[v]);
    }
    for (const PropertyArray& p : zm.vertex_properties) {
        PropertyArray q{p.name, p.type, {}};
        q.values.reserve(out.positions.size());
        for (std::size_t v = 0; v < nv; ++v)
            if (remap[v] != kInvalidIndex) q.values.push_back(p.values[v]);
        out.vertex_properties.push_back(std::move(q));
    }
    for (Index f = 0; f < zm.triangles.size(); ++f) {
        if (!zm.face_alive[f]) continue;
        const Triangle& t = zm.triangles[f];
        out.triangles.push_back({remap[t[0]], remap[t[1]], remap[t[2]]});
        out.face_scan.push_back(zm.face_scan[f]);
    }
    // Written as double: the new seam vertices are computed in double and lie on the other scan's
    // edges; rounding them to float would move them off it. (Input samples are exact either way.)
    out.position_type = ScalarType::Float64;
    return out;
}

}  // namespace meshzipper::zip
