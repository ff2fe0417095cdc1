// The search for crossing faces near the seam: which pairs of faces cross, found with a hash grid of
// boxes and decided by the exact test of patches.h (triangles_cross). Relaxation, untangling and the
// patch tests of repair ask it; each asks about a band of faces, never the whole mesh.
#pragma once

#include "core/geometry.h"
#include "core/zip_mesh.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <optional>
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
/// (Inline: the searches take the box of every face near a band, tens of thousands per search, and
/// an out-of-line call each was 7 % of the relaxation in perf.)
inline FaceBox face_box(const ZipMesh& mesh, const Triangle& t) {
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

/// True when triangles_cross(mesh, f, g) is false for certain, told in floating point: the corners
/// of one that the other does not have lie strictly on one side of the other's plane, by a margin
/// far above the rounding. (triangles_cross asks it first: its exact predicates cost several times
/// as much, and most pairs of faces with overlapping boxes are neighbours on one sheet.)
bool certainly_apart(const ZipMesh& mesh, const Triangle& f, const Triangle& g);

/// Whether one of `tris` crosses one of the mesh's `faces` (triangles_cross, where the boxes overlap).
bool crosses_any(const ZipMesh& mesh, const std::vector<Triangle>& tris, const std::vector<Index>& faces);

class FaceGrid;

/// Pairs of faces (f < g) that cross, f or g one of `faces`, at least one of them a seam face (or, with
/// `input_pairs_of_two_scans`, two input faces of different scans). Every alive face whose box overlaps
/// the box of one of `faces` is tested with triangles_cross. With a grid that lists every alive face
/// where it is now, only the faces in the grid's blocks around `faces` are looked at, not the whole mesh.
std::vector<std::pair<Index, Index>> crossings_of(const ZipMesh& mesh, const std::vector<Index>& faces,
                                                  bool input_pairs_of_two_scans = false,
                                                  const FaceGrid* grid = nullptr);

/// The faces of a mesh by the blocks of a uniform grid their boxes overlap, kept while a stage adds
/// and removes faces (vertices must not move): what a face that a stage would make may cross. Dead
/// faces stay listed and are skipped by the caller; faces added later are listed by insert() or
/// index_new_faces().
///
/// A grid is made over the whole mesh for a few dozen to a few hundred queries, so it is made for a
/// cheap build: blocks of a few cells (most faces in one block), counted into one array over the
/// mesh's box, where a hash map of per-cell lists cost more to fill and free than the queries it
/// served. A query then sorts out the faces of its blocks by their boxes.
class FaceGrid {
public:
    /// Every alive face; `cell` is about twice the typical face size.
    FaceGrid(const ZipMesh& mesh, double cell);

    void insert(Index f);

    /// Lists the faces added to the mesh since the grid was built or last brought up to date (alive
    /// or not: a face removed now may be restored later).
    void index_new_faces() {
        for (Index f = indexed_up_to_; f < mesh_.face_count(); ++f) insert(f);
        indexed_up_to_ = static_cast<Index>(mesh_.face_count());
    }

    /// The alive listed faces whose boxes overlap the box of (a, b, c), sorted, unique: every face
    /// that a triangle (a, b, c) could cross.
    void near(Vec3 a, Vec3 b, Vec3 c, std::vector<Index>& out) const;

    /// The alive listed faces in the blocks that one of `boxes` spans, each once, in no particular
    /// order: every alive listed face whose box overlaps one of them.
    std::vector<Index> listed_in_blocks_of(const std::vector<FaceBox>& boxes) const;

private:
    /// The block of p on an axis, clamped to the grid (so a box outside it gets the border blocks).
    long long index(Vec3 p, int axis) const {
        const double at = (p[axis] - bounds_.min[axis]) * per_block_;
        const auto last = static_cast<double>(dims_[axis] - 1);
        if (!(at > 0)) return 0;
        return at >= last ? dims_[axis] - 1 : static_cast<long long>(at);
    }
    /// Calls fn(block) for every block that `box` spans.
    template <class Fn>
    void for_each_block(const FaceBox& box, Fn&& fn) const {
        const long long x0 = index(box.min, 0), x1 = index(box.max, 0), y0 = index(box.min, 1),
                        y1 = index(box.max, 1), z0 = index(box.min, 2), z1 = index(box.max, 2);
        for (long long z = z0; z <= z1; ++z)
            for (long long y = y0; y <= y1; ++y)
                for (long long x = x0; x <= x1; ++x)
                    fn(static_cast<std::size_t>((z * dims_[1] + y) * dims_[0] + x));
    }

    const ZipMesh& mesh_;
    Index indexed_up_to_ = 0;
    FaceBox bounds_{};      ///< of the faces alive when the grid was made
    double per_block_ = 1;  ///< 1 / the blocks' edge
    std::array<long long, 3> dims_{1, 1, 1};
    std::vector<Index>
        first_;  ///< block k's faces (listed at construction) are entries_[first_[k], first_[k+1])
    std::vector<Index> entries_;
    std::vector<std::vector<Index>> added_;  ///< per block, the faces inserted later
};

/// The seam band that untangling searches for crossings, ascending: the seam faces and every face
/// with a corner of one. With `in_band`: also a flag per face.
std::vector<Index> seam_band(const ZipMesh& mesh, std::vector<std::uint8_t>* in_band = nullptr);

/// The crossing pairs of the seam band, crossings_of(mesh, seam_band(mesh), true, grid), found once
/// and kept with the faces that were alive and in the band then, so that a later search looks only
/// at what changed: the relaxation searches the whole band once, where it searched the faces it
/// moved (its pairs are among the band's), and the search of untangling, after the cleaning in
/// between made a few hundred faces (the pair: 465 of 15.4 k in the band), then looks at those only.
///
/// It relies on what a face's crossings depend on: its corners' positions and the set of its corners
/// (orient_seam_faces turns faces in place, which changes neither), its seam flag and scan (set when
/// it is made). A pair of faces alive then and now, neither moved, crosses now as it did then; every
/// other pair has a face made or restored since, moved, or new in the band, and is searched for. So
/// the second untangling of all ten scans, after the first one's remakes, the vertices split and the
/// faces turned, searches what changed since the first one too.
class BandCrossings {
public:
    /// The search of the whole band as it is now; `grid` must list every alive face where it is.
    BandCrossings(const ZipMesh& mesh, const FaceGrid& grid);

    const std::vector<std::pair<Index, Index>>& pairs() const { return pairs_; }

    /// After vertices moved: `changed` (sorted) are all the faces of the moved vertices, whose pairs
    /// are searched again. Returns that search, crossings_of(mesh, changed, true, &grid).
    std::vector<std::pair<Index, Index>> refresh_moved(const ZipMesh& mesh, const std::vector<Index>& changed,
                                                       const FaceGrid& grid);

    /// crossings_of(mesh, seam_band(mesh), true, &grid) as the mesh is now, where faces were made,
    /// removed, restored and turned since, but no vertex moved (but through refresh_moved).
    std::vector<std::pair<Index, Index>> now(const ZipMesh& mesh, const FaceGrid& grid) const;

    /// now(), kept from then on as the pairs of the band as it is.
    const std::vector<std::pair<Index, Index>>& update(const ZipMesh& mesh, const FaceGrid& grid);

private:
    /// now(), with the band's flags as they are now.
    std::vector<std::pair<Index, Index>> now(const ZipMesh& mesh, const FaceGrid& grid,
                                             std::vector<std::uint8_t>& in_band) const;

    std::vector<std::pair<Index, Index>> pairs_;
    std::vector<std::uint8_t> alive_, in_band_;  ///< per face, when the pairs were found
};

/// A FaceGrid of the whole mesh, made when first asked for and from then on listing the faces made
/// since: what the stages after clipping check the faces they would make against. One grid serves
/// them all (a grid costs a pass over the whole mesh, the checks of one stage a few hundred queries),
/// since none of them moves a vertex except the relaxation, which lists the faces of the vertices it
/// moved again where they are now (relist_faces_of).
class MeshFaceGrid {
public:
    /// `cell` about twice the typical face size; 0: twice the median face extent of the mesh.
    MeshFaceGrid(const ZipMesh& mesh, double cell) : mesh_(mesh), cell_(cell) {}

    /// The grid, listing every face alive when it was made and every face made since.
    const FaceGrid& grid();

    /// After v moved: its alive faces are listed where they are now (an entry where a face was is
    /// only a candidate that FaceGrid::near sorts out by the face's box).
    void relist_faces_of(Index v);

    /// The band's crossings as the relaxation or the last untangling found them, for the search of
    /// the untangling after it (which brings them up to date); whatever moves a vertex must reset
    /// them or keep them up to date (the relaxation does).
    std::optional<BandCrossings> band_crossings;

private:
    const ZipMesh& mesh_;
    double cell_;
    std::optional<FaceGrid> grid_;
};

/// The median over the alive faces of their boxes' largest extent: the typical face size, for a
/// FaceGrid's cell.
double median_face_extent(const ZipMesh& mesh);

/// Whether one of `faces` crosses an alive face listed in `grid` (the same pairs as crossings_of:
/// one of the two a seam face). For a few faces in a big mesh, where crossings_of would look at every
/// face of the mesh; the grid must list every face that is alive now.
bool crosses_listed(const ZipMesh& mesh, const FaceGrid& grid, const std::vector<Index>& faces);

}  // namespace meshzipper::zip
