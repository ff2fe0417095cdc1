// Border erosion (Marras et al. 2010, §2.1): one priority queue over the border faces of all scans,
// lowest quality first; a face is removed when every point of a uniform sampling of it projects on
// another scan (closer than ε, closest point not on that scan's border, as that scan is now).
#pragma once

#include "core/zip_mesh.h"
#include "spatial/face_index.h"

#include <meshzipper/params.h>
#include <meshzipper/zipper.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

namespace meshzipper::zip {

/// Per-face quality under the criterion (higher survives). One small function per criterion in
/// src/erosion/quality.cpp. `eps` is the projection distance.
std::vector<double> face_quality(const ZipMesh& mesh, QualityCriterion criterion, const ErosionParams& params,
                                 double eps);
/// The same, with border_vertices(mesh) given (erosion needs it for its first queue too).
std::vector<double> face_quality(const ZipMesh& mesh, QualityCriterion criterion, const ErosionParams& params,
                                 double eps, const std::vector<std::int8_t>& border);

/// Whether the criterion gives every face of a scan one quality, its scan's (Order, ReverseOrder,
/// Resolution): it ranks whole scans, and the scan it ranks higher wins every overlap with a lower one.
bool ranks_whole_scans(QualityCriterion criterion);
/// Per scan, the quality such a criterion gives all its faces (higher wins); 0 for every scan under a
/// criterion that ranks faces, not scans.
std::vector<double> scan_rank(const ZipMesh& mesh, QualityCriterion criterion);

/// Per vertex: 1 where ZipMesh::is_border_vertex holds (an alive face and a border edge), else 0.
/// These are exactly the ends of the alive faces' border edges, found with one look at each fan.
std::vector<std::int8_t> border_vertices(const ZipMesh& mesh);

/// The samples of face f: a barycentric grid of n+1 points per edge (n = number of segments),
/// n chosen so that neighbouring samples are at most `max_gap` apart.
std::vector<Vec3> face_samples(const ZipMesh& mesh, Index f, double max_gap);

/// What the redundancy tests of one erosion have learnt about the closest faces of the other scans,
/// per sample point and other scan. Neighbouring faces share most of their samples (a corner is a
/// sample of every face around it, an edge point of both faces of the edge when they cut the edge
/// in as many pieces) and a face is tested again in each confirming pass, so most closest-point
/// queries would repeat one already made. The faces of the other scans are only removed while a
/// memo lives and no position moves, so the closest face of a point, while it is alive, stays the
/// closest one (the minimum over a subset that contains it), and a radius within which nothing was
/// found stays empty. Only when the remembered face died is a new query needed. Whether the closest
/// point is on the border is not remembered: it is read from the mesh at every use.
///
/// Samples are named by the mesh (vertex; edge and position along it; face and grid position), not
/// by coordinates, so that the records of neighbouring samples sit next to each other in memory. An
/// edge point is shared only when both faces cut the edge in the same number of pieces: then both
/// compute it from the same two products, bit for bit (see visit_samples).
/// Valid for one mesh while its faces are only removed; not thread-safe.
class ClosestFaceMemo {
public:
    /// What is known of one (sample, other scan).
    struct Slot {
        Index face = kInvalidIndex;    ///< the closest face when last queried; may have died since
        Index next = kInvalidIndex;    ///< the slot of the same sample for another scan
        std::uint16_t scan = kNoScan;  ///< kNoScan: a record's first slot, not used yet
        spatial::Feature feature = spatial::Feature::Interior;  ///< where on `face` the closest point is
        /// 1: no face of the scan within the small radius; 2: none within ε; kNearOnly: `face` is
        /// not the closest face, only one within the small radius (a start for the next test),
        /// and `feature` holds no feature but a bound on the distance to it (see near_bound)
        std::uint8_t empty = 0;
    };
    /// Scan ids are kept in 16 bits (12-byte slots: with ten scans the memo holds millions); a mesh
    /// with more scans than this is eroded without a memo.
    static constexpr std::uint16_t kNoScan = 0xffff;
    static constexpr std::size_t kMaxScans = kNoScan;
    static constexpr std::uint8_t kNearOnly = 4;
    /// The distance bound of a kNearOnly slot, in 255ths of a little more than the small radius.
    static std::uint8_t near_bound(const Slot& e) { return static_cast<std::uint8_t>(e.feature); }

    explicit ClosestFaceMemo(const ZipMesh& mesh);
    /// The records of face f's samples in visit order (corners first), made if new; n = segments per edge.
    const Index* records(Index f, std::size_t n);
    /// The records of face f's corners (the first three of records(f, n)), made if new.
    void corner_records(Index f, Index* out);
    /// The records of a face whose records were made; valid until records() makes new ones.
    const Index* records_of(Index f) const { return &block_records_[face_block_[f]]; }
    /// The slot of (record, scan), made if new. The reference is valid until the next call.
    Slot& slot(Index record, Index scan);
    Slot& operator[](Index i) { return slots_[i]; }

    /// Per scan, the last closest face seen on it: a hint that bounds the next query's radius.
    std::vector<Index> last;
    /// What a look-ahead found for one (record, scan).
    struct Answer {
        Index record, scan;
        Slot slot;
    };
    /// The slot of (record, scan) if there is one. Safe on several threads while nobody writes.
    const Slot* find(Index record, Index scan) const;
    /// Asks the cache for the first slot of a record that a test is about to read.
    void prefetch(Index record) const { __builtin_prefetch(&slots_[record]); }
    /// Keeps what a look-ahead found (see look_ahead_redundant).
    void store(const Answer& answer);

    /// Scratch space for is_redundant.
    struct Scratch {
        /// The scans a sample still has to query, with what is known.
        std::vector<std::pair<Index, Slot>> open;
        /// An edge that may be on the border (see BorderFaces::for_each_flagged_edge), whether it is
        /// looked at only when a sample comes near it.
        struct NearEdge {
            Vec3 u, w;
            Index ui, wi;
            std::int8_t border = -1;  ///< 1 a border edge, 0 not, -1 not looked at yet
        };
        /// Per scan of `others`, the edges of that scan near the tested face that may be on its border.
        struct NearBorder {
            bool gathered = false;
            std::vector<NearEdge> edges;
        };
        std::vector<NearBorder> near_border;
    } scratch;

private:
    Index new_record();
    Index edge_run(Index u, Index v, std::size_t n);

    const ZipMesh& mesh_;
    /// Per vertex, the record of the corner sample and the first of the runs of edge points listed
    /// there (see edge_run); side by side, as records() reads both for every corner.
    struct VertexRecords {
        Index corner = kInvalidIndex;
        Index runs = kInvalidIndex;
    };
    /// The records of the points inside an edge (u < v) for one number of pieces n.
    struct EdgeRun {
        Index other;             ///< v
        std::uint32_t segments;  ///< n
        Index first;             ///< the record of the point next to u; the rest follow
        Index next;              ///< the next run listed at u
    };
    std::vector<VertexRecords> vertices_;
    std::vector<EdgeRun> runs_;
    std::vector<Index> face_block_;             ///< per face, where its records start in block_records_
    std::vector<std::uint32_t> face_segments_;  ///< per face, the n its block was made for
    std::vector<Index> block_records_;
    std::vector<Slot> slots_;
};

/// The faces that may touch the border of their scan as erosion goes: those with a corner whose
/// `flags` entry is not 0 (a border vertex, or one whose fan lost a face since it was looked at).
/// Per scan, a grid of cells (of about the given size) with each face's box, so that a redundancy test
/// can find the border-touching faces of another scan near a point, and show that the point's
/// closest point there is not on the border without a closest-face query. A face that died is
/// taken out; one that stopped touching the border stays in and is skipped on use.
/// For a mesh whose faces' corners are of the face's scan (erosion makes it only for such).
class BorderFaces {
public:
    BorderFaces(const ZipMesh& mesh, const std::vector<std::int8_t>& flags, double cell);
    /// Adds face f (again: nothing). Inline: erosion asks this for every face around every removed
    /// face, and mostly the face is in already.
    void add(Index f) {
        if (!added_[f]) add_new(f);
    }
    /// Takes f out (a face that died: it holds no closest point any more). Its entries stay in the
    /// lists, skipped by the look-ups, until a sweep.
    void remove(Index f);
    /// Whether f has a corner that may be a border vertex now.
    bool touches(Index f) const {
        const Triangle& t = mesh_.triangles[f];
        return flags_[t[0]] != 0 || flags_[t[1]] != 0 || flags_[t[2]] != 0;
    }
    /// spatial::is_on_border(mesh, f, feature), skipping the fan walks where the flags settle it:
    /// a corner whose flag is 0 is no border vertex, and a border edge has border vertices at both
    /// ends.
    bool on_border(Index f, spatial::Feature feature) const {
        if (feature == spatial::Feature::Interior) return false;
        const Triangle& t = mesh_.triangles[f];
        if (spatial::is_vertex(feature)) {
            const Index v = t[spatial::vertex_index(feature)];
            return flags_[v] != 0 && mesh_.is_border_vertex(v);
        }
        const int j = spatial::edge_index(feature);
        const Index u = t[j], w = t[(j + 1) % 3];
        return flags_[u] != 0 && flags_[w] != 0 && mesh_.is_border_edge(u, w);
    }
    /// Calls fn(u, w) for each edge (u, w) of face f that may be a border edge: both ends flagged
    /// (a border edge has border vertices at both ends). is_border_edge tells.
    template <class Fn>
    void for_each_flagged_edge(Index f, Fn&& fn) const {
        const Triangle& t = mesh_.triangles[f];
        for (int j = 0; j < 3; ++j) {
            const Index u = t[j], w = t[(j + 1) % 3];
            if (flags_[u] != 0 && flags_[w] != 0) fn(u, w);
        }
    }
    struct Entry {
        Index face;
        Box3 box;
    };
    /// Calls fn(entry) for every added face of `scan` whose box overlaps `box` (some more than once).
    template <class Fn>
    void for_each_in(Index scan, const Box3& box, Fn&& fn) const {
        if (scan >= grids_.size()) return;
        // Box3::overlaps(box) without its margin (0 here, but under -frounding-math the compiler
        // keeps adding it) and with box's emptiness looked at once: the same answer, fewer flops in
        // the loop that runs over every entry.
        if (box.empty()) return;
        const Grid& g = grids_[scan];
        const auto visit = [&](const std::vector<Entry>& list) {
            for (const Entry& e : list)
                if (!(e.box.min.x > box.max.x) && !(box.min.x > e.box.max.x) && !(e.box.min.y > box.max.y) &&
                    !(box.min.y > e.box.max.y) && !(e.box.min.z > box.max.z) && !(box.min.z > e.box.max.z) &&
                    !e.box.empty())
                    fn(e);
        };
        visit(g.big);
        if (g.cells.empty()) return;
        std::array<std::size_t, 3> lo{}, hi{};
        for (int i = 0; i < 3; ++i) {
            // Clamped to the grid: every face of the scan lies inside it.
            const double l = cell_floor((box.min[i] - g.origin[i]) * g.inv_cell);
            const double h = cell_floor((box.max[i] - g.origin[i]) * g.inv_cell);
            const auto top = static_cast<double>(g.dims[i] - 1);
            if (!(h >= 0) || !(l <= top)) return;
            lo[i] = static_cast<std::size_t>(std::max(l, 0.0));
            hi[i] = static_cast<std::size_t>(std::min(h, top));
        }
        for (std::size_t x = lo[0]; x <= hi[0]; ++x)
            for (std::size_t y = lo[1]; y <= hi[1]; ++y)
                for (std::size_t z = lo[2]; z <= hi[2]; ++z)
                    if (const std::uint32_t list = g.cells[(x * g.dims[1] + y) * g.dims[2] + z];
                        list != kNoList)
                        visit(lists_[list]);
    }

    /// std::floor(x) as the cell arithmetic uses it (at most a zero's sign differs, which no
    /// comparison or cast sees): inline, where std::floor is a call into libm without SSE4.1, and
    /// each look-up takes six.
    static double cell_floor(double x) {
        if (!(x > -kExactFloorBelow && x < kExactFloorBelow)) return std::floor(x);  // NaN, huge
        const auto t = static_cast<double>(static_cast<std::int64_t>(x));
        return t > x ? t - 1 : t;
    }

private:
    static constexpr double kExactFloorBelow = 0x1p52;  ///< every double this small has an integer part
    /// One scan's cells over the box of its faces; a cell holds the number of its list in lists_.
    struct Grid {
        Vec3 origin;
        double inv_cell = 0;
        std::array<std::size_t, 3> dims{};
        std::vector<std::uint32_t> cells;
        std::vector<Entry> big;  ///< faces over more than kMaxCellsPerFace cells
    };
    static constexpr std::uint32_t kNoList = 0xffffffffu;
    static constexpr double kMaxCellsPerFace = 64;
    /// remove() sweeps the dead out of the lists after this many deaths.
    static constexpr std::size_t kSweepEvery = 4096;
    std::size_t dead_ = 0;  ///< deaths since the last sweep
    void add_new(Index f);
    template <class Fn>
    void for_each_list_of(const Entry& e, bool make, Fn&& fn);

    const ZipMesh& mesh_;
    const std::vector<std::int8_t>& flags_;
    std::vector<std::uint8_t> added_;  ///< per face
    std::vector<Grid> grids_;          ///< per scan
    std::vector<std::vector<Entry>> lists_;
};

/// A sample "over the border line" of another scan lies at most this fraction of the sample gap
/// beside the border point its closest point is, measured in that scan's tangent plane.
inline constexpr double kOverBorderFraction = 0.05;

/// Whether p, whose closest point `foot` on face g lies on the border of g's scan, lies over that
/// border line rather than beyond it: at most `beside` from the foot in g's tangent plane.
bool over_border_line(const ZipMesh& mesh, Index g, Vec3 foot, Vec3 p, double beside);

/// True when every sample of face f projects on one of the scans in `others` (each sample may use a
/// different scan). `indices[s]` indexes scan s. With a memo, the answer is the same and most
/// queries are answered from it (see ClosestFaceMemo).
///
/// A sample whose closest point on a scan s is on s's border does not project on s (Figure 2's P1),
/// except where both scans end along the same line: a sample on the border of f's own scan that lies
/// over s's border line is covered by s as far as f's scan goes (see SharedBorder in redundancy.cpp).
///
/// With `border` (and a memo), which holds every face of the other scans that may touch their
/// border now, most samples are shown to project without a closest-face query (same answer).
/// `border` requires that every vertex's fan is of one scan, as its flags do.
bool is_redundant(const ZipMesh& mesh, Index f, const std::vector<spatial::FaceIndex>& indices,
                  const std::vector<Index>& others, double eps, double max_gap,
                  std::size_t* samples_tested = nullptr, ClosestFaceMemo* memo = nullptr,
                  const BorderFaces* border = nullptr);

/// Makes the memo's records of face f's samples (before a look-ahead, which may not make them); the
/// pointer is valid until the next records are made.
const Index* prepare_redundancy_test(const ZipMesh& mesh, Index f, double max_gap, ClosestFaceMemo& memo);

/// The redundancy test of f as the mesh is now, reading the memo without writing it and appending
/// what its queries find to `found` (for ClosestFaceMemo::store); `hints` is the caller's own
/// last-face-per-scan. Safe on several threads at once while nobody writes the mesh or the memo,
/// so that the tests of the faces waiting in the erosion queue can run in parallel ahead of the
/// sequential queue, which then finds their answers in the memo.
bool look_ahead_redundant(const ZipMesh& mesh, Index f, const std::vector<spatial::FaceIndex>& indices,
                          const std::vector<Index>& others, double eps, double max_gap, const Index* records,
                          const ClosestFaceMemo& memo, std::vector<ClosestFaceMemo::Answer>& found,
                          std::vector<Index>& hints, const BorderFaces* border = nullptr);

/// Removes the islands erosion leaves on top of other scans: alive components of a scan of a few
/// faces whose every sample (sampled `max_gap[scan]` apart) projects on another scan of
/// `overlaps[scan]` or lies over that scan's border line (and no third scan is near such a
/// sample). Returns the number of faces removed.
/// See src/erosion/islands.cpp.
std::size_t remove_covered_islands(ZipMesh& mesh, const std::vector<spatial::FaceIndex>& indices,
                                   const std::vector<std::vector<Index>>& overlaps, double eps,
                                   const std::vector<double>& max_gap);

/// For each scan i that lies wholly inside another scan j of overlaps[i] (every border face of i
/// redundant on j) and whose faces the criterion prefers to j's under them (median of `quality`),
/// removes j's faces that are redundant on i and of lower quality than i's face under them, so that
/// erosion finds a border of j there and works on the pair as on any overlap. Then `border` is
/// made again (border_vertices) and, when the criterion depends on the border, the qualities of
/// the scans that got a hole are computed again. Returns the number of holes opened (0: the mesh,
/// `quality` and `border` are unchanged). `border` is border_vertices(mesh) on entry; when every
/// face's corners are of its own scan (`own_vertices`), a scan's border faces are its faces with a
/// flagged corner, read off it without walking the fans again. See src/erosion/seed_holes.cpp.
std::size_t open_seed_holes(ZipMesh& mesh, const std::vector<spatial::FaceIndex>& indices,
                            const std::vector<std::vector<Index>>& overlaps, double eps,
                            const ErosionParams& params, std::vector<double>& quality,
                            std::vector<std::int8_t>& border, const std::vector<double>& max_gap,
                            bool own_vertices = false);

/// Runs the erosion. `overlaps[s]` lists the scans whose bounding boxes (grown by ε) overlap scan s.
/// Ties in quality are broken by scan id then face id, so the result is deterministic. With a
/// criterion that ranks whole scans, a face is not redundant on a scan ranked lower than its own.
ErosionReport erode_borders(ZipMesh& mesh, const std::vector<spatial::FaceIndex>& indices,
                            const std::vector<std::vector<Index>>& overlaps, double eps,
                            const ErosionParams& params);

}  // namespace meshzipper::zip
