// The search for crossing faces near the seam: which pairs of faces cross, found with a hash grid of
// boxes and decided by the exact test of patches.h (triangles_cross). Relaxation, untangling and the
// patch tests of repair ask it; each asks about a band of faces, never the whole mesh.
#pragma once

#include "core/geometry.h"
#include "core/zip_mesh.h"

#include <algorithm>
#include <unordered_map>

#include <utility>
#include <vector>

namespace meshzipper::zip {

/// The closed box of a triangle's corners.
struct FaceBox {
    Vec3 min, max;
    bool overlaps(const FaceBox& o) const {
        return min.x <= o.max.x && o.min.x <= max.x && min.y <= o.max.y && o.min.y <= max.y &&
               min.z <= o.max.z && o.min.z <= max.z;
    }
};
FaceBox face_box(const ZipMesh& mesh, const Triangle& t);

/// Whether one of `tris` crosses one of the mesh's `faces` (triangles_cross, where the boxes overlap).
bool crosses_any(const ZipMesh& mesh, const std::vector<Triangle>& tris, const std::vector<Index>& faces);

/// Pairs of faces (f < g) that cross, f or g one of `faces`, at least one of them a seam face. Every
/// alive face whose box overlaps the box of one of `faces` is tested with triangles_cross.
std::vector<std::pair<Index, Index>> crossings_of(const ZipMesh& mesh, const std::vector<Index>& faces);

/// The faces of a mesh by the hash-grid cells their boxes overlap, kept while a stage adds and
/// removes faces (vertices must not move): what a face that a stage would make may cross. Dead faces
/// stay listed and are skipped by the caller; faces added later are listed by insert() or
/// index_new_faces().
class FaceGrid {
public:
    /// Every alive face; `cell` is the cell's edge (about twice the typical face size).
    FaceGrid(const ZipMesh& mesh, double cell) : mesh_(mesh), cell_(cell) {
        for (Index f = 0; f < mesh.face_count(); ++f)
            if (mesh.alive(f)) insert(f);
        indexed_up_to_ = mesh.face_count();
    }

    void insert(Index f) {
        const Triangle& t = mesh_.triangles[f];
        for_each_cell(mesh_.positions[t[0]], mesh_.positions[t[1]], mesh_.positions[t[2]],
                      [&](const GridCell& c) { cells_[c].push_back(f); });
    }

    /// Lists the faces added to the mesh since the grid was built or last brought up to date (alive
    /// or not: a face removed now may be restored later).
    void index_new_faces() {
        for (Index f = indexed_up_to_; f < mesh_.face_count(); ++f) insert(f);
        indexed_up_to_ = mesh_.face_count();
    }

    /// The faces listed in a cell that the box of (a, b, c) overlaps, sorted, unique.
    void near(Vec3 a, Vec3 b, Vec3 c, std::vector<Index>& out) const {
        out.clear();
        for_each_cell(a, b, c, [&](const GridCell& cell) {
            const auto it = cells_.find(cell);
            if (it != cells_.end()) out.insert(out.end(), it->second.begin(), it->second.end());
        });
        std::sort(out.begin(), out.end());
        out.erase(std::unique(out.begin(), out.end()), out.end());
    }

private:
    template <class Fn>
    void for_each_cell(Vec3 a, Vec3 b, Vec3 c, Fn&& fn) const {
        const GridCell lo =
            grid_cell(std::min({a.x, b.x, c.x}), std::min({a.y, b.y, c.y}), std::min({a.z, b.z, c.z}), cell_);
        const GridCell hi =
            grid_cell(std::max({a.x, b.x, c.x}), std::max({a.y, b.y, c.y}), std::max({a.z, b.z, c.z}), cell_);
        for (long long x = lo.x; x <= hi.x; ++x)
            for (long long y = lo.y; y <= hi.y; ++y)
                for (long long z = lo.z; z <= hi.z; ++z) fn(GridCell{x, y, z});
    }

    const ZipMesh& mesh_;
    double cell_;
    Index indexed_up_to_ = 0;
    std::unordered_map<GridCell, std::vector<Index>, GridCellHash> cells_;
};

/// The median over the alive faces of their boxes' largest extent: the typical face size, for a
/// FaceGrid's cell.
double median_face_extent(const ZipMesh& mesh);

/// Whether one of `faces` crosses an alive face listed in `grid` (the same pairs as crossings_of:
/// one of the two a seam face). For a few faces in a big mesh, where crossings_of would look at every
/// face of the mesh; the grid must list every face that is alive now.
bool crosses_listed(const ZipMesh& mesh, const FaceGrid& grid, const std::vector<Index>& faces);

}  // namespace meshzipper::zip
