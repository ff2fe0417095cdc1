// The search for crossing faces near the seam (see crossing_search.h).
#include "cleaning/crossing_search.h"

#include "cleaning/patches.h"
#include "core/geometry.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

namespace meshzipper::zip {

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

namespace {

/// Flags on the faces (or blocks) of a mesh for one search, set without a pass over them all: a
/// flag is the number of the search that set it, so a new search starts with nothing set and clears
/// nothing. Relaxation and untangling search a band of a few thousand faces in a mesh of a hundred
/// thousand, several times per merge, where a fresh array of flags per search cost a memset of the
/// whole mesh and the page faults of a fresh mapping. Kept per thread, one per use (the searches do
/// not nest, but one search uses two at once).
class SearchFlags {
public:
    /// A new search over items 0..n-1, none set.
    void start(std::size_t n) {
        if (++search_ == 0) {  // wrapped around: the old numbers must not come back
            std::fill(flags_.begin(), flags_.end(), 0);
            search_ = 1;
        }
        if (flags_.size() < n) flags_.resize(n, 0);
    }
    bool is_set(std::size_t i) const { return flags_[i] == search_; }
    /// Sets item i; false when it was set already.
    bool set(std::size_t i) {
        if (flags_[i] == search_) return false;
        flags_[i] = search_;
        return true;
    }

private:
    std::vector<std::uint32_t> flags_;
    std::uint32_t search_ = 0;
};

/// The plane of a face, to show cheaply that most faces near it cannot cross it: a triangle whose
/// corners that are not corners of the face all lie strictly on one side of the face's plane meets
/// the face at their common corners only, and triangles_cross says no (sharing no corner or one, one
/// side of a plane; sharing an edge, not coplanar). The side is the sign of the orientation
/// determinant in floating point, trusted only where it exceeds an error bound far above the
/// rounding of its evaluation (Shewchuk's bound for orient3d is 7.8e-16 times the permanent; 1e-13
/// here): then it is the exact sign, and the pair is left to the exact test otherwise. The corners'
/// positions are kept with the plane: the test of a pair reads no position of this face again.
struct FacePlane {
    std::array<Vec3, 3> positions;
    Vec3 normal, permanent_terms;
    Triangle corners;

    FacePlane(const ZipMesh& mesh, const Triangle& t)
        : positions{mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]]}, corners(t) {
        const Vec3 a = positions[1] - positions[0], b = positions[2] - positions[0];
        normal = cross(a, b);
        permanent_terms = {std::abs(a.y * b.z) + std::abs(a.z * b.y),
                           std::abs(a.z * b.x) + std::abs(a.x * b.z),
                           std::abs(a.x * b.y) + std::abs(a.y * b.x)};
    }

    /// +1 or -1 when p lies strictly on that side of the plane for certain, 0 when unsure.
    int side(Vec3 p) const {
        constexpr double kErrorBound = 1e-13;
        const Vec3 c = p - positions[0];
        const double det = c.x * normal.x + c.y * normal.y + c.z * normal.z;
        const double bound =
            kErrorBound * (std::abs(c.x) * permanent_terms.x + std::abs(c.y) * permanent_terms.y +
                           std::abs(c.z) * permanent_terms.z);
        return det > bound ? 1 : (det < -bound ? -1 : 0);
    }

    /// Whether the given corners of another face, those not marked shared, all lie strictly on one
    /// side (none left: the same triangle, left to the exact test).
    bool strictly_on_one_side(const std::array<Vec3, 3>& points, const std::array<bool, 3>& shared) const {
        int first = 0;
        for (int k = 0; k < 3; ++k) {
            if (shared[k]) continue;
            const int s = side(points[k]);
            if (s == 0 || (first != 0 && s != first)) return false;
            first = s;
        }
        return first != 0;
    }
};

/// True when triangles_cross(mesh, f, g) is false for certain: the corners of one face that the other
/// does not have lie strictly on one side of the other's plane. triangles_cross tests both planes
/// first too: the pairs that one plane leaves are faces of two sheets lying over each other, whose
/// corners straddle one plane but rarely both.
///
/// Corners are matched by index only, where triangles_cross also matches copies of a vertex by
/// position: a copy at one of the plane's corners lies on the plane (its determinant is exactly zero,
/// so within the bound) and is never strictly on a side, so the pair is left to the exact test. The
/// 27 comparisons of coordinates per pair were a third of the plane tests.
bool planes_rule_out(const FacePlane& f, const FacePlane& g) {
    std::array<bool, 3> f_shared{}, g_shared{};
    for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 3; ++j)
            if (g.corners[k] == f.corners[j]) f_shared[j] = g_shared[k] = true;
    return f.strictly_on_one_side(g.positions, g_shared) || g.strictly_on_one_side(f.positions, f_shared);
}

}  // namespace

bool certainly_apart(const ZipMesh& mesh, const Triangle& f, const Triangle& g) {
    return planes_rule_out(FacePlane(mesh, f), FacePlane(mesh, g));
}

namespace {

/// A uniform grid over the box of the given faces: each cell lists the faces whose boxes span it
/// (their boxes stay in the caller's array, by the faces' places), in one array (cell by cell), found through
/// an open-addressing table of the cells in use (the band around a seam fills a small part of its box). The
/// cell is twice the median extent of the boxes: a few large faces span many cells, where the largest extent
/// as the cell put hundreds of faces into each. A coarse dense bitmap of the cells in use answers first, so
/// that the faces far from every given one cost a few bit tests. The faces must be given in ascending order:
/// each cell lists them so, and a lookup can stop at a bound.
class QueryGrid {
public:
    /// The axes (bit i: axis i) on which a cell is the first that a box spans. Two boxes that both
    /// span a cell have the low corner of their intersection there when, on every axis, the cell is
    /// the first of one of them (the cell of a maximum is the larger of the two cells): the one cell
    /// where a pair is looked at, told without placing the corner.
    using FirstOnAxes = std::uint8_t;
    static constexpr FirstOnAxes kFirstOnAllAxes = 7;

    /// A given face in a cell. Its box is not kept here but in the caller's array, read only for
    /// the entries that pass the test of the first cell: the walk over a cell's entries then reads
    /// 12 bytes an entry instead of 64 (the search's hottest loop: 0.3 to 0.9 million entries a search).
    struct Entry {
        Index face;
        Index at;                   ///< the face's place among the given faces
        Index scan;                 ///< the face's scan
        FirstOnAxes first_on_axes;  ///< of this entry's cell, for the face's box
        bool seam;                  ///< whether the face is a seam face
    };

    QueryGrid(const ZipMesh& mesh, const std::vector<Index>& faces, const std::vector<FaceBox>& boxes) {
        std::vector<double> extents;
        extents.reserve(boxes.size());
        for (const FaceBox& b : boxes) {
            for (int i = 0; i < 3; ++i) {
                bounds_.min[i] = std::min(bounds_.min[i], b.min[i]);
                bounds_.max[i] = std::max(bounds_.max[i], b.max[i]);
            }
            extents.push_back(std::max({b.max.x - b.min.x, b.max.y - b.min.y, b.max.z - b.min.z}));
        }
        const auto middle = extents.begin() + static_cast<std::ptrdiff_t>(extents.size() / 2);
        std::nth_element(extents.begin(), middle, extents.end());
        double size = 0;
        for (int i = 0; i < 3; ++i) size = std::max(size, bounds_.max[i] - bounds_.min[i]);
        // At most a million cells per axis, so that packed cell numbers fit in 64 bits.
        fine_.size = std::max({2 * *middle, 1e-12, size / 1e6});
        // Where many given faces are far larger than the median (a few dozen cells each on average),
        // larger cells: the grid's size follows the number of faces, whatever their shapes.
        double spans = 0;  // the cells spanned, summed over the boxes
        for (;;) {
            fine_.set_dims(bounds_);
            spans = 0;
            for (const FaceBox& b : boxes) spans += fine_.range(bounds_, b).cells();
            if (spans <= 32.0 * static_cast<double>(boxes.size()) + 4096) break;
            fine_.size *= 2;
        }
        coarse_.size = std::max(fine_.size, size / kCoarseCells);
        coarse_.set_dims(bounds_);
        used_.assign(static_cast<std::size_t>(coarse_.dims[0] * coarse_.dims[1] * coarse_.dims[2]), 0);
        // Count the faces of each cell, then place them: cell k's faces are entries_[begin, end).
        // The table starts at a guess from the cells spanned, a few times the cells in use (the band
        // of the pair: 39 k spans of 3.6 k cells), and doubles whenever they would fill an eighth of
        // it (the cell numbers are their own hash: rows fill runs of slots). Sized for twice every
        // span, it took 2 MB for the band, cleared per search (the pair: 60 fewer page faults, the
        // cleaning ~1 ms less CPU, within the noise).
        capacity_ = 16;
        while (static_cast<double>(capacity_) < spans / 2) capacity_ *= 2;
        slots_.assign(capacity_, Slot{});
        std::size_t in_use = 0;
        for (const FaceBox& b : boxes) {
            coarse_.for_each_cell(coarse_.range(bounds_, b),
                                  [&](std::uint64_t c, FirstOnAxes) { used_[c] = 1; });
            fine_.for_each_cell(fine_.range(bounds_, b), [&](std::uint64_t c, FirstOnAxes) {
                Slot& k = slot(c);
                if (k.end++ == 0 && 8 * ++in_use > capacity_) grow();
            });
        }
        Index placed = 0;
        for (Slot& k : slots_)
            if (k.cell != kNoCell) {
                k.begin = placed;
                placed += k.end;
                k.end = k.begin;
            }
        entries_.resize(placed);
        for (std::size_t q = 0; q < boxes.size(); ++q)
            fine_.for_each_cell(fine_.range(bounds_, boxes[q]), [&](std::uint64_t c, FirstOnAxes first) {
                entries_[slot(c).end++] = {faces[q], static_cast<Index>(q), mesh.face_scan[faces[q]], first,
                                           mesh.face_seam[faces[q]] != 0};
            });
    }

    /// False when no given face's box can overlap `box`: it spans no coarse cell that one spans.
    bool may_meet(const FaceBox& box) const {
        if (!box.overlaps(bounds_)) return false;
        bool near = false;
        coarse_.for_each_cell(coarse_.range(bounds_, box),
                              [&](std::uint64_t c, FirstOnAxes) { near |= used_[c] != 0; });
        return near;
    }

    /// Calls fn(first_on_axes, first, last) for every cell that `box` spans where given faces are,
    /// for a box that may_meet them: [first, last) are the cell's entries, by ascending face;
    /// first_on_axes is the cell's for `box`. (One call per cell, not per entry: the loop over a
    /// cell's entries is the caller's, and stays in one function.)
    template <class Fn>
    void for_each_cell_near(const FaceBox& box, Fn&& fn) const {
        const CellRange spanned = fine_.range(bounds_, box);
        // A box larger than the given ones together looks at every cell in use instead of every cell
        // it spans.
        if (spanned.cells() > static_cast<double>(entries_.size())) {
            for (const Slot& k : slots_) {
                if (k.cell == kNoCell) continue;
                const std::array<long long, 3> at = fine_.unpack(k.cell);
                FirstOnAxes first = 0;
                bool inside = true;
                for (int i = 0; i < 3; ++i) {
                    inside &= spanned.lo[i] <= at[i] && at[i] <= spanned.hi[i];
                    first |= static_cast<FirstOnAxes>((at[i] == spanned.lo[i]) << i);
                }
                if (inside) fn(first, entries_.data() + k.begin, entries_.data() + k.end);
            }
            return;
        }
        fine_.for_each_cell(spanned, [&](std::uint64_t c, FirstOnAxes first) {
            if (const Slot* k = find(c)) fn(first, entries_.data() + k->begin, entries_.data() + k->end);
        });
    }

private:
    static constexpr double kCoarseCells = 64;
    static constexpr double kInf = std::numeric_limits<double>::infinity();
    static constexpr std::uint64_t kNoCell = ~std::uint64_t{0};

    struct Slot {
        std::uint64_t cell = kNoCell;
        Index begin = 0, end = 0;
    };
    /// The cell number itself: the cells of a row get neighbouring slots, so the lookups of faces
    /// that come block by block (FaceGrid::listed_in_blocks_of) mostly hit cache lines just read,
    /// where a multiplicative hash scattered them (the pair: 7 % of the search). The cells in use
    /// are at most half the slots, so the runs that linear probing walks stay short.
    static std::size_t hash(std::uint64_t c) { return static_cast<std::size_t>(c); }
    /// The slot of cell c, taken when c had none.
    Slot& slot(std::uint64_t c) {
        for (std::size_t i = hash(c) & (capacity_ - 1);; i = (i + 1) & (capacity_ - 1)) {
            if (slots_[i].cell == c) return slots_[i];
            if (slots_[i].cell == kNoCell) {
                slots_[i].cell = c;
                return slots_[i];
            }
        }
    }
    /// Twice the slots, the cells in use placed again.
    void grow() {
        std::vector<Slot> old(2 * capacity_, Slot{});
        old.swap(slots_);
        capacity_ *= 2;
        for (const Slot& k : old)
            if (k.cell != kNoCell) slot(k.cell) = k;
    }
    const Slot* find(std::uint64_t c) const {
        for (std::size_t i = hash(c) & (capacity_ - 1);; i = (i + 1) & (capacity_ - 1)) {
            if (slots_[i].cell == c) return &slots_[i];
            if (slots_[i].cell == kNoCell) return nullptr;
        }
    }

    /// The cells a box spans: lo[i] to hi[i] on axis i.
    struct CellRange {
        std::array<long long, 3> lo, hi;
        double cells() const {
            double n = 1;
            for (int i = 0; i < 3; ++i) n *= static_cast<double>(hi[i] - lo[i] + 1);
            return n;
        }
    };

    struct Layout {
        double size = 1;
        double per_size = 1;  ///< 1 / size (set_dims)
        std::array<long long, 3> dims{};
        /// floor((p - bounds.min) / size) on the axis (up to rounding, by a product: any function that
        /// grows with p would do, as long as every box is placed by the same one), clamped to the
        /// grid. The quotient is clamped first and then truncated: the same for the grid's cells,
        /// without a call to floor.
        long long index(const FaceBox& bounds, Vec3 p, int axis) const {
            const double at = (p[axis] - bounds.min[axis]) * per_size;
            const auto last = static_cast<double>(dims[axis] - 1);
            if (!(at > 0)) return 0;
            return at >= last ? dims[axis] - 1 : static_cast<long long>(at);
        }
        void set_dims(const FaceBox& bounds) {
            per_size = 1 / size;
            for (int i = 0; i < 3; ++i)
                dims[i] = static_cast<long long>(std::floor((bounds.max[i] - bounds.min[i]) / size)) + 1;
        }
        CellRange range(const FaceBox& bounds, const FaceBox& box) const {
            return {{index(bounds, box.min, 0), index(bounds, box.min, 1), index(bounds, box.min, 2)},
                    {index(bounds, box.max, 0), index(bounds, box.max, 1), index(bounds, box.max, 2)}};
        }
        std::uint64_t pack(long long x, long long y, long long z) const {
            return static_cast<std::uint64_t>((z * dims[1] + y) * dims[0] + x);
        }
        std::array<long long, 3> unpack(std::uint64_t cell) const {
            const auto c = static_cast<long long>(cell);
            return {c % dims[0], (c / dims[0]) % dims[1], c / (dims[0] * dims[1])};
        }
        /// Calls fn(cell, first_on_axes) for every cell of the range.
        template <class Fn>
        void for_each_cell(const CellRange& r, Fn&& fn) const {
            for (long long z = r.lo[2]; z <= r.hi[2]; ++z)
                for (long long y = r.lo[1]; y <= r.hi[1]; ++y)
                    for (long long x = r.lo[0]; x <= r.hi[0]; ++x)
                        fn(pack(x, y, z), static_cast<FirstOnAxes>((x == r.lo[0]) | (y == r.lo[1]) << 1 |
                                                                   (z == r.lo[2]) << 2));
        }
    };

    FaceBox bounds_{{kInf, kInf, kInf}, {-kInf, -kInf, -kInf}};
    Layout fine_, coarse_;
    std::vector<std::uint8_t> used_;  // coarse cells spanned by a given box
    std::size_t capacity_ = 0;        // a power of two, at least 8 times the cells in use
    std::vector<Slot> slots_;
    std::vector<Entry> entries_;
};

}  // namespace

std::vector<std::pair<Index, Index>> crossings_of(const ZipMesh& mesh, const std::vector<Index>& faces,
                                                  bool input_pairs_of_two_scans, const FaceGrid* near) {
    // The given faces against every face near them: pairs of two input faces of one scan are its
    // own folds, kept as they came, and are not looked for; of two scans, only when asked. The given
    // faces' boxes go into a grid, and every alive face looks up the cells its box spans. (CGAL's
    // box_intersection_d over the band cost more than the exact tests it led to.)
    // The given faces in ascending order, so that a given face g looks only at the given faces below
    // it (each pair of given faces once) and stops early in every cell.
    std::vector<Index> query;
    thread_local SearchFlags is_query;
    is_query.start(mesh.face_count());
    for (Index f : faces)
        if (mesh.alive(f) && is_query.set(f)) query.push_back(f);
    if (!std::is_sorted(query.begin(), query.end())) std::sort(query.begin(), query.end());
    std::vector<FaceBox> query_box;
    std::vector<FacePlane> query_plane;
    query_box.reserve(query.size());
    query_plane.reserve(query.size());
    for (Index f : query) {
        query_box.push_back(face_box(mesh, mesh.triangles[f]));
        query_plane.emplace_back(mesh, mesh.triangles[f]);
    }
    std::vector<std::pair<Index, Index>> out;
    if (query.empty()) return out;
    const QueryGrid grid(mesh, query, query_box);
    // The faces to look up: every face, or those in the blocks of the mesh's grid around the given
    // faces (a small part of the mesh: the band around a seam).
    std::vector<Index> nearby, meeting;
    if (near) nearby = near->listed_in_blocks_of(query_box);
    const std::size_t looked_up = near ? nearby.size() : mesh.face_count();
    for (std::size_t i = 0; i < looked_up; ++i) {
        const Index g = near ? nearby[i] : static_cast<Index>(i);
        if (!mesh.alive(g)) continue;
        const Triangle& gt = mesh.triangles[g];
        const FaceBox gb = face_box(mesh, gt);
        // (Most faces of the blocks around are far from every given face: their flags are not read.)
        if (!grid.may_meet(gb)) continue;
        const bool g_given = is_query.is_set(g), g_seam = mesh.face_seam[g] != 0;
        const Index g_scan = mesh.face_scan[g];
        // Each pair once: when both are given faces, from the higher one only (the test is
        // symmetric) ...
        const Index below = g_given ? g : std::numeric_limits<Index>::max();
        // The given faces whose boxes meet g's, gathered first so that the walk over the cells stays
        // a tight loop and the planes are tested after it.
        meeting.clear();
        grid.for_each_cell_near(
            gb, [&](QueryGrid::FirstOnAxes g_first, const QueryGrid::Entry* e, const QueryGrid::Entry* last) {
                for (; e != last && e->face < below; ++e) {
                    // ... and in the cell of the low corner of the boxes' intersection.
                    if ((e->first_on_axes | g_first) != QueryGrid::kFirstOnAllAxes) continue;
                    if (!e->seam && !g_seam && (!input_pairs_of_two_scans || e->scan == g_scan)) continue;
                    if (!query_box[e->at].overlaps(gb)) continue;
                    meeting.push_back(e->at);
                }
            });
        if (meeting.empty()) continue;
        const FacePlane g_plane(mesh, gt);
        for (Index at : meeting) {
            const Index f = query[at];
            if (!planes_rule_out(query_plane[at], g_plane) && triangles_cross(mesh, mesh.triangles[f], gt))
                out.emplace_back(std::min(f, g), std::max(f, g));
        }
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

std::vector<Index> seam_band(const ZipMesh& mesh, std::vector<std::uint8_t>* in_band) {
    std::vector<std::uint8_t> on_seam(mesh.vertex_count(), 0);
    for (Index f = 0; f < mesh.face_count(); ++f)
        if (mesh.alive(f) && mesh.face_seam[f])
            for (Index v : mesh.triangles[f]) on_seam[v] = 1;
    if (in_band) in_band->assign(mesh.face_count(), 0);
    std::vector<Index> faces;
    for (Index f = 0; f < mesh.face_count(); ++f) {
        if (!mesh.alive(f)) continue;
        const Triangle& t = mesh.triangles[f];
        if (mesh.face_seam[f] || on_seam[t[0]] || on_seam[t[1]] || on_seam[t[2]]) {
            faces.push_back(f);
            if (in_band) (*in_band)[f] = 1;
        }
    }
    return faces;
}

BandCrossings::BandCrossings(const ZipMesh& mesh, const FaceGrid& grid) : alive_(mesh.face_alive) {
    pairs_ = crossings_of(mesh, seam_band(mesh, &in_band_), true, &grid);
}

std::vector<std::pair<Index, Index>> BandCrossings::refresh_moved(const ZipMesh& mesh,
                                                                  const std::vector<Index>& changed,
                                                                  const FaceGrid& grid) {
    const auto is_changed = [&](Index f) { return std::binary_search(changed.begin(), changed.end(), f); };
    std::erase_if(pairs_, [&](const auto& p) { return is_changed(p.first) || is_changed(p.second); });
    std::vector<std::pair<Index, Index>> found = crossings_of(mesh, changed, true, &grid);
    // Moving changes no face's place in the band; a pair of two faces outside it was never kept.
    for (const auto& p : found)
        if (in_band_[p.first] || in_band_[p.second]) pairs_.push_back(p);
    std::sort(pairs_.begin(), pairs_.end());
    pairs_.erase(std::unique(pairs_.begin(), pairs_.end()), pairs_.end());
    return found;
}

std::vector<std::pair<Index, Index>> BandCrossings::now(const ZipMesh& mesh, const FaceGrid& grid) const {
    std::vector<std::uint8_t> in_band;
    return now(mesh, grid, in_band);
}

const std::vector<std::pair<Index, Index>>& BandCrossings::update(const ZipMesh& mesh, const FaceGrid& grid) {
    std::vector<std::uint8_t> in_band;
    pairs_ = now(mesh, grid, in_band);
    alive_ = mesh.face_alive;
    in_band_ = std::move(in_band);
    return pairs_;
}

std::vector<std::pair<Index, Index>> BandCrossings::now(const ZipMesh& mesh, const FaceGrid& grid,
                                                        std::vector<std::uint8_t>& in_band) const {
    seam_band(mesh, &in_band);
    // The faces whose pairs may differ from those kept: made or restored since, or new in the band
    // (an input face at a corner of a new seam face, whose pairs with faces outside the band then
    // were not looked for).
    std::vector<Index> changed;
    for (Index f = 0; f < mesh.face_count(); ++f)
        if (mesh.alive(f) && (f >= alive_.size() || !alive_[f] || (in_band[f] && !in_band_[f])))
            changed.push_back(f);
    const auto still = [&](const std::pair<Index, Index>& p) {
        return mesh.alive(p.first) && mesh.alive(p.second) && (in_band[p.first] || in_band[p.second]);
    };
    std::vector<std::pair<Index, Index>> out;
    for (const auto& p : pairs_)
        if (still(p)) out.push_back(p);
    for (const auto& p : crossings_of(mesh, changed, true, &grid))
        if (in_band[p.first] || in_band[p.second]) out.push_back(p);
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

FaceGrid::FaceGrid(const ZipMesh& mesh, double cell) : mesh_(mesh) {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    // A block of 4 x 4 x 4 cells holds a few hundred faces of a sheet; at most 64 blocks a side, so
    // that the counts stay small for any box.
    constexpr double kCellsPerBlock = 4, kMaxBlocksPerSide = 64;
    // The box of every vertex, used or not (one pass over the positions rather than the faces): the
    // grid's layout only, since a face outside it is listed in the border blocks.
    bounds_ = {{kInf, kInf, kInf}, {-kInf, -kInf, -kInf}};
    for (const Vec3& p : mesh.positions)
        for (int i = 0; i < 3; ++i) {
            bounds_.min[i] = std::min(bounds_.min[i], p[i]);
            bounds_.max[i] = std::max(bounds_.max[i], p[i]);
        }
    if (!(bounds_.min.x <= bounds_.max.x)) bounds_ = {};  // no vertex: one block at the origin
    double size = 0;
    for (int i = 0; i < 3; ++i) size = std::max(size, bounds_.max[i] - bounds_.min[i]);
    double block = std::max({kCellsPerBlock * cell, size / kMaxBlocksPerSide, 1e-12});
    if (!std::isfinite(block)) block = std::max(size, 1.0);
    per_block_ = 1 / block;
    for (int i = 0; i < 3; ++i)
        dims_[i] = std::min(static_cast<long long>(kMaxBlocksPerSide),
                            static_cast<long long>((bounds_.max[i] - bounds_.min[i]) * per_block_) + 1);
    const auto blocks = static_cast<std::size_t>(dims_[0] * dims_[1] * dims_[2]);
    // Count the faces of each block, then place them: block k's faces are entries_[first_[k], first_[k+1]).
    // Most faces lie in one block: the counting pass keeps it, so that placing them reads no corner
    // again (the other faces' boxes are made anew).
    constexpr Index kDead = std::numeric_limits<Index>::max(), kSeveral = kDead - 1;
    std::vector<Index> only_block(mesh.face_count(), kDead);
    first_.assign(blocks + 1, 0);
    for (Index f = 0; f < mesh.face_count(); ++f) {
        if (!mesh.alive(f)) continue;
        std::size_t spanned = 0, last = 0;
        for_each_block(face_box(mesh, mesh.triangles[f]), [&](std::size_t k) {
            ++first_[k + 1];
            ++spanned;
            last = k;
        });
        only_block[f] = spanned == 1 ? static_cast<Index>(last) : kSeveral;
    }
    for (std::size_t k = 0; k < blocks; ++k) first_[k + 1] += first_[k];
    entries_.resize(first_[blocks]);
    std::vector<Index> next(first_.begin(), first_.end() - 1);
    for (Index f = 0; f < mesh.face_count(); ++f) {
        if (only_block[f] == kDead) continue;
        if (only_block[f] != kSeveral)
            entries_[next[only_block[f]]++] = f;
        else
            for_each_block(face_box(mesh, mesh.triangles[f]),
                           [&](std::size_t k) { entries_[next[k]++] = f; });
    }
    added_.resize(blocks);
    indexed_up_to_ = static_cast<Index>(mesh.face_count());
}

void FaceGrid::insert(Index f) {
    for_each_block(face_box(mesh_, mesh_.triangles[f]), [&](std::size_t k) { added_[k].push_back(f); });
}

void FaceGrid::near(Vec3 a, Vec3 b, Vec3 c, std::vector<Index>& out) const {
    out.clear();
    const FaceBox box{{std::min({a.x, b.x, c.x}), std::min({a.y, b.y, c.y}), std::min({a.z, b.z, c.z})},
                      {std::max({a.x, b.x, c.x}), std::max({a.y, b.y, c.y}), std::max({a.z, b.z, c.z})}};
    // A removed face stays listed in its blocks; every caller skips it, so it is left out before its
    // box is read (the cleanings add thousands of faces to the seam's blocks and remove most of them).
    const auto take = [&](Index g) {
        if (mesh_.alive(g) && box.overlaps(face_box(mesh_, mesh_.triangles[g]))) out.push_back(g);
    };
    for_each_block(box, [&](std::size_t k) {
        for (Index e = first_[k]; e < first_[k + 1]; ++e) take(entries_[e]);
        for (Index g : added_[k]) take(g);
    });
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
}

std::vector<Index> FaceGrid::listed_in_blocks_of(const std::vector<FaceBox>& boxes) const {
    thread_local SearchFlags block_taken, face_taken;
    block_taken.start(added_.size());
    face_taken.start(mesh_.face_count());
    std::vector<Index> out;
    // (A third or more of the entries around the seam are faces removed since: left out here.)
    const auto take = [&](Index f) {
        if (mesh_.alive(f) && face_taken.set(f)) out.push_back(f);
    };
    for (const FaceBox& box : boxes)
        for_each_block(box, [&](std::size_t k) {
            if (!block_taken.set(k)) return;
            for (Index e = first_[k]; e < first_[k + 1]; ++e) take(entries_[e]);
            for (Index g : added_[k]) take(g);
        });
    return out;
}

const FaceGrid& MeshFaceGrid::grid() {
    if (!grid_) grid_.emplace(mesh_, cell_ > 0 ? cell_ : 2 * median_face_extent(mesh_));
    grid_->index_new_faces();
    return *grid_;
}

void MeshFaceGrid::relist_faces_of(Index v) {
    if (grid_) mesh_.for_each_face_of_vertex(v, [&](Index f) { grid_->insert(f); });
}

double median_face_extent(const ZipMesh& mesh) {
    std::vector<double> extents;
    for (Index f = 0; f < mesh.face_count(); ++f) {
        if (!mesh.alive(f)) continue;
        const FaceBox b = face_box(mesh, mesh.triangles[f]);
        extents.push_back(std::max({b.max.x - b.min.x, b.max.y - b.min.y, b.max.z - b.min.z}));
    }
    if (extents.empty()) return 0;
    const auto mid = extents.begin() + static_cast<std::ptrdiff_t>(extents.size() / 2);
    std::nth_element(extents.begin(), mid, extents.end());
    return *mid;
}

bool crosses_listed(const ZipMesh& mesh, const FaceGrid& grid, const std::vector<Index>& faces) {
    std::vector<Index> near;
    for (Index f : faces) {
        if (!mesh.alive(f)) continue;
        const Triangle& t = mesh.triangles[f];
        const FaceBox fb = face_box(mesh, t);
        grid.near(mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]], near);
        for (Index g : near) {
            if (g == f || !mesh.alive(g) || (!mesh.face_seam[f] && !mesh.face_seam[g])) continue;
            if (fb.overlaps(face_box(mesh, mesh.triangles[g])) && triangles_cross(mesh, t, mesh.triangles[g]))
                return true;
        }
    }
    return false;
}

}  // namespace meshzipper::zip
