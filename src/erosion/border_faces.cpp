// BorderFaces: the faces erosion may find on the border of their scan, in a hash grid (see
// erosion.h). Embree's BVH answers closest-face queries on a scan whose faces only die; the faces
// touching the border are a set that grows as erosion goes, a few per removal, which a BVH would
// have to be rebuilt for.
#include "erosion/erosion.h"

#include <algorithm>

namespace meshzipper::zip {

namespace {

Box3 face_box(const ZipMesh& mesh, Index f) {
    const Triangle& t = mesh.triangles[f];
    const Vec3 a = mesh.positions[t[0]], b = mesh.positions[t[1]], c = mesh.positions[t[2]];
    Box3 box;
    box.min = {std::min({a.x, b.x, c.x}), std::min({a.y, b.y, c.y}), std::min({a.z, b.z, c.z})};
    box.max = {std::max({a.x, b.x, c.x}), std::max({a.y, b.y, c.y}), std::max({a.z, b.z, c.z})};
    return box;
}

/// Fewer cells than this per scan (4 bytes each); a scan larger than that many cells of the given
/// size gets larger cells.
constexpr double kMaxCells = 1 << 22;

}  // namespace

BorderFaces::BorderFaces(const ZipMesh& mesh, const std::vector<std::int8_t>& flags, double cell)
    : mesh_(mesh), flags_(flags), added_(mesh.face_count(), 0), grids_(mesh.scans.size()) {
    // The box of each scan's faces, dead ones too, is that of the vertices with a face in their fan
    // (a fan lists every face ever added at its vertex, see ZipMesh::remove_face), each of its own
    // scan: one look per vertex instead of three per face.
    std::vector<Box3> boxes(mesh.scans.size());
    for (Index v = 0; v < mesh.vertex_count(); ++v) {
        if (mesh.vertex_faces[v].empty() || mesh.vertex_scan[v] >= boxes.size()) continue;
        const Vec3 p = mesh.positions[v];
        Box3& into = boxes[mesh.vertex_scan[v]];
        for (int i = 0; i < 3; ++i) {
            into.min[i] = std::min(into.min[i], p[i]);
            into.max[i] = std::max(into.max[i], p[i]);
        }
    }
    for (std::size_t s = 0; s < grids_.size(); ++s) {
        const Box3& box = boxes[s];
        if (box.empty() || !(cell > 0)) continue;
        const Vec3 size = box.max - box.min;
        double c = cell;
        const auto count = [&](double w) { return std::floor(w / c) + 1; };
        while (count(size.x) * count(size.y) * count(size.z) > kMaxCells) c *= 2;
        Grid& g = grids_[s];
        g.origin = box.min;
        g.inv_cell = 1 / c;
        for (int i = 0; i < 3; ++i) g.dims[i] = static_cast<std::size_t>(count(size[i]));
        g.cells.assign(g.dims[0] * g.dims[1] * g.dims[2], kNoList);
    }
}

// Calls fn(list) for each list e's box overlaps (making them if `make`).
template <class Fn>
void BorderFaces::for_each_list_of(const Entry& e, bool make, Fn&& fn) {
    Grid& g = grids_[mesh_.face_scan[e.face]];
    std::array<std::size_t, 3> lo{}, hi{};
    double cells = 1;
    for (int i = 0; i < 3; ++i) {
        const auto top = static_cast<double>(g.dims[i]) - 1;
        lo[i] = static_cast<std::size_t>(
            std::clamp(cell_floor((e.box.min[i] - g.origin[i]) * g.inv_cell), 0.0, top));
        hi[i] = static_cast<std::size_t>(
            std::clamp(cell_floor((e.box.max[i] - g.origin[i]) * g.inv_cell), 0.0, top));
        cells *= static_cast<double>(hi[i] - lo[i] + 1);
    }
    // A face over many cells (a long sliver, a face far larger than the cells) is kept aside and
    // visited by every look-up instead.
    if (g.cells.empty() || cells > kMaxCellsPerFace) {
        fn(g.big);
        return;
    }
    for (std::size_t x = lo[0]; x <= hi[0]; ++x)
        for (std::size_t y = lo[1]; y <= hi[1]; ++y)
            for (std::size_t z = lo[2]; z <= hi[2]; ++z) {
                std::uint32_t& list = g.cells[(x * g.dims[1] + y) * g.dims[2] + z];
                if (list == kNoList) {
                    if (!make) continue;
                    list = static_cast<std::uint32_t>(lists_.size());
                    lists_.emplace_back();
                }
                fn(lists_[list]);
            }
}

void BorderFaces::add_new(Index f) {
    if (mesh_.face_scan[f] >= grids_.size()) return;
    added_[f] = 1;
    const Entry e{f, face_box(mesh_, f)};
    for_each_list_of(e, true, [&](std::vector<Entry>& list) { list.push_back(e); });
}

// A face that died is only forgotten here; the look-ups skip dead faces anyway. Taking each one out
// of its lists at once cost a search of every list it was in (3 % of erosion's instructions on
// bun000+bun045); sweeping the dead out of all lists every few thousand deaths keeps the lists as
// short at a fraction of that.
void BorderFaces::remove(Index f) {
    if (!added_[f]) return;
    added_[f] = 0;
    if (++dead_ < kSweepEvery) return;
    dead_ = 0;
    const auto dead = [&](const Entry& e) { return !mesh_.alive(e.face); };
    for (std::vector<Entry>& list : lists_) std::erase_if(list, dead);
    for (Grid& g : grids_) std::erase_if(g.big, dead);
}

}  // namespace meshzipper::zip
