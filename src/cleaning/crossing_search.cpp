// The search for crossing faces near the seam (see crossing_search.h).
#include "cleaning/crossing_search.h"

#include "cleaning/patches.h"
#include "core/geometry.h"

#include <algorithm>
#include <cstdint>
#include <unordered_map>

namespace meshzipper::zip {

FaceBox face_box(const ZipMesh& mesh, const Triangle& t) {
    FaceBox b{mesh.positions[t[0]], mesh.positions[t[0]]};
    for (int j = 1; j < 3; ++j) {
        const Vec3 p = mesh.positions[t[j]];
        for (int i = 0; i < 3; ++i) {
            b.min[i] = std::min(b.min[i], p[i]);
            b.max[i] = std::max(b.max[i], p[i]);
        }
    }
    return b;
}

bool crosses_any(const ZipMesh& mesh, const std::vector<Triangle>& tris, const std::vector<Index>& faces) {
    // Two triangles that cross have a point in common (a shared corner included), so their closed
    // boxes overlap: the exact test is only needed where they do.
    std::vector<FaceBox> boxes;
    boxes.reserve(faces.size());
    for (Index f : faces) boxes.push_back(face_box(mesh, mesh.triangles[f]));
    for (const Triangle& t : tris) {
        const FaceBox box = face_box(mesh, t);
        for (std::size_t i = 0; i < faces.size(); ++i)
            if (box.overlaps(boxes[i]) && triangles_cross(mesh, t, mesh.triangles[faces[i]])) return true;
    }
    return false;
}

std::vector<std::pair<Index, Index>> crossings_of(const ZipMesh& mesh, const std::vector<Index>& faces) {
    // The given faces against every face near them: pairs of two input faces are the scans' own
    // folds, kept as they came, and are not looked for. The given faces' boxes go into a hash grid
    // whose cell is their largest extent (so a box spans at most two cells per axis); every alive face
    // then looks up the cells its box spans. A sweep over the band (CGAL's box_intersection_d) cost
    // ten times more than the exact tests it led to, over the mesh size of the bunny.
    std::vector<Index> query;
    std::vector<FaceBox> query_box;
    std::vector<std::uint8_t> is_query(mesh.face_count(), 0);
    double extent = 0;
    for (Index f : faces) {
        if (!mesh.alive(f) || is_query[f]) continue;
        is_query[f] = 1;
        query.push_back(f);
        const FaceBox& b = query_box.emplace_back(face_box(mesh, mesh.triangles[f]));
        extent = std::max({extent, b.max.x - b.min.x, b.max.y - b.min.y, b.max.z - b.min.z});
    }
    std::vector<std::pair<Index, Index>> out;
    if (query.empty()) return out;
    const double cell = std::max(extent, 1e-12);
    const auto key = [&](Vec3 p) { return grid_cell(p, cell); };
    // Cell -> the first of its entries; entries chain (query face, next entry).
    constexpr Index kEnd = kInvalidIndex;
    std::unordered_map<GridCell, Index, GridCellHash> first;
    first.reserve(4 * query.size());
    std::vector<std::pair<Index, Index>> entries;
    entries.reserve(4 * query.size());
    for (Index q = 0; q < query.size(); ++q) {
        const GridCell lo = key(query_box[q].min), hi = key(query_box[q].max);
        for (long long x = lo.x; x <= hi.x; ++x)
            for (long long y = lo.y; y <= hi.y; ++y)
                for (long long z = lo.z; z <= hi.z; ++z) {
                    auto [it, fresh] = first.try_emplace(GridCell{x, y, z}, kEnd);
                    entries.emplace_back(q, it->second);
                    it->second = static_cast<Index>(entries.size() - 1);
                }
    }
    for (Index g = 0; g < mesh.face_count(); ++g) {
        if (!mesh.alive(g)) continue;
        const FaceBox gb = face_box(mesh, mesh.triangles[g]);
        const GridCell lo = key(gb.min), hi = key(gb.max);
        for (long long x = lo.x; x <= hi.x; ++x)
            for (long long y = lo.y; y <= hi.y; ++y)
                for (long long z = lo.z; z <= hi.z; ++z) {
                    const auto it = first.find(GridCell{x, y, z});
                    if (it == first.end()) continue;
                    for (Index e = it->second; e != kEnd; e = entries[e].second) {
                        const Index q = entries[e].first, f = query[q];
                        const FaceBox& fb = query_box[q];
                        if (f == g || !fb.overlaps(gb) || (!mesh.face_seam[f] && !mesh.face_seam[g]))
                            continue;
                        // Each pair once: in the cell of the low corner of the boxes' intersection
                        // (it lies in both boxes, so both span that cell) ...
                        const GridCell meet = key({std::max(fb.min.x, gb.min.x), std::max(fb.min.y, gb.min.y),
                                                   std::max(fb.min.z, gb.min.z)});
                        if (meet.x != x || meet.y != y || meet.z != z) continue;
                        // ... and, when both are given faces, from the lower one only (the test is
                        // symmetric).
                        if (is_query[g] && g < f) continue;
                        if (triangles_cross(mesh, mesh.triangles[f], mesh.triangles[g]))
                            out.emplace_back(std::min(f, g), std::max(f, g));
                    }
                }
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

}  // namespace meshzipper::zip
