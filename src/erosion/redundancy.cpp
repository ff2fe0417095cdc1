

// The redundancy test of border erosion (Marras et al. 2010, §2.1). Turk & Levoy call a face
// redundant when its three corners project on the other scan, which lets a big face over a fine scan
// with a hole go, leaving a hole of the size of the face (the false positive of Figure 1). Here every
// point of a uniform sampling of the face must project, with samples closer than the other scan's
// spacing, so a hole bigger than the sample gap is always seen.
#include "erosion/erosion.h"

#include <algorithm>
#include <cmath>

namespace meshzipper::zip {
namespace {

// Segments per edge so that neighbouring grid samples are at most max_gap apart: the longest edge
// divided into pieces of at most max_gap (every other grid step is shorter).
std::size_t segments(Vec3 a, Vec3 b, Vec3 c, double max_gap) {
    const double longest =
        std::sqrt(std::max({squared_norm(b - a), squared_norm(c - b), squared_norm(a - c)}));
    if (!(max_gap > 0) || !std::isfinite(longest)) return 1;
    return std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(longest / max_gap)));
}

// Visits the samples of triangle (a, b, c) on the barycentric grid with n segments per edge: the three
// corners first (a border face's corners are the samples that fail most often: they are nearest to
// the other scan's border), then the rest row by row. fn gets the point and its number in this order.
// Stops as soon as fn returns false; returns whether every call returned true.
//
// A point on an edge is the sum of two products (weight times end) and a zero, so the two faces of
// an edge that cut it in the same number of pieces compute it bit for bit alike, whichever way round
// they hold the edge: ClosestFaceMemo relies on it.
//
// visit_samples is visit_corners, then visit_inner: the samples other than the corners (numbers 3 on).
template <class Fn>
bool visit_corners(Vec3 a, Vec3 b, Vec3 c, Fn&& fn) {
    return fn(a, 0) && fn(b, 1) && fn(c, 2);
}

template <class Fn>
bool visit_inner(Vec3 a, Vec3 b, Vec3 c, std::size_t n, Fn&& fn) {
    const double inv = 1.0 / static_cast<double>(n);
    std::size_t m = 3;
    for (std::size_t i = 0; i <= n; ++i)
        for (std::size_t j = 0; i + j <= n; ++j) {
            const std::size_t k = n - i - j;
            if (i == n || j == n || k == n) continue;  // a corner, already visited
            const Vec3 p = (static_cast<double>(i) * inv) * a + (static_cast<double>(j) * inv) * b +
                           (static_cast<double>(k) * inv) * c;
            if (!fn(p, m++)) return false;
        }
    return true;
}

template <class Fn>
bool visit_samples(Vec3 a, Vec3 b, Vec3 c, std::size_t n, Fn&& fn) {
    return visit_corners(a, b, c, fn) && visit_inner(a, b, c, n, fn);
}

}  // namespace

std::vector<Vec3> face_samples(const ZipMesh& mesh, Index f, double max_gap) {
    const Triangle& t = mesh.triangles[f];
    const Vec3 a = mesh.positions[t[0]], b = mesh.positions[t[1]], c = mesh.positions[t[2]];
    const std::size_t n = segments(a, b, c, max_gap);
    std::vector<Vec3> out;
    out.reserve((n + 1) * (n + 2) / 2);
    visit_samples(a, b, c, n, [&](Vec3 p, std::size_t) {
        out.push_back(p);
        return true;
    });
    return out;
}

static_assert(sizeof(ClosestFaceMemo::Slot) == 12, "a slot per sample and scan: keep it small");

ClosestFaceMemo::ClosestFaceMemo(const ZipMesh& mesh)
    : mesh_(mesh),
      vertices_(mesh.vertex_count()),
      face_block_(mesh.face_count(), kInvalidIndex),
      face_segments_(mesh.face_count(), 0) {
    // Room for what erosion makes when it tests every sample one by one (bun000+bun045: 5 block
    // entries, 3 slots and 0.8 edge runs per face of the mesh; with most faces shown redundant at
    // once, see proves_face, a tenth of that), so that the memo grows without copying itself over
    // and over; pages not written to cost nothing.
    block_records_.reserve(6 * mesh.face_count());
    slots_.reserve(4 * mesh.face_count());
    runs_.reserve(mesh.face_count());
}

// A record is the number of its first slot, so that the slot of the first scan asked costs one look.
Index ClosestFaceMemo::new_record() {
    slots_.emplace_back();  // unclaimed: scan is kInvalidIndex
    return static_cast<Index>(slots_.size() - 1);
}

// The records of the n - 1 points inside edge (u, v) cut in n pieces, consecutive from the edge's
// lower-numbered end; made if new. The runs of an edge are listed at its lower end, next to the
// vertex's corner record, so that finding the run a neighbouring face made costs a look at a few
// entries, not a walk over the faces around the edge.
Index ClosestFaceMemo::edge_run(Index u, Index v, std::size_t n) {
    const Index lo = std::min(u, v), hi = std::max(u, v);
    for (Index r = vertices_[lo].runs; r != kInvalidIndex; r = runs_[r].next)
        if (runs_[r].other == hi && runs_[r].segments == n) return runs_[r].first;
    const auto first = static_cast<Index>(slots_.size());
    slots_.resize(slots_.size() + (n - 1));
    runs_.push_back({hi, static_cast<std::uint32_t>(n), first, vertices_[lo].runs});
    vertices_[lo].runs = static_cast<Index>(runs_.size() - 1);
    return first;
}

void ClosestFaceMemo::corner_records(Index f, Index* out) {
    const Triangle& t = mesh_.triangles[f];
    for (int c = 0; c < 3; ++c) {
        if (vertices_[t[c]].corner == kInvalidIndex) vertices_[t[c]].corner = new_record();
        out[c] = vertices_[t[c]].corner;
    }
}

const Index* ClosestFaceMemo::records(Index f, std::size_t n) {
    if (face_block_[f] != kInvalidIndex && face_segments_[f] == n) return &block_records_[face_block_[f]];
    const Triangle& t = mesh_.triangles[f];
    const std::size_t count = (n + 1) * (n + 2) / 2;
    const auto start = static_cast<Index>(block_records_.size());
    block_records_.resize(start + count, kInvalidIndex);
    Index* block = &block_records_[start];
    corner_records(f, block);
    // Edge e runs from t[e] to t[e + 1]; its runs count from the lower-numbered end.
    Index run[3];
    bool from_first[3];
    if (n > 1)
        for (int e = 0; e < 3; ++e) {
            run[e] = edge_run(t[e], t[(e + 1) % 3], n);
            from_first[e] = t[e] < t[(e + 1) % 3];
        }
    const auto on_edge = [&](int e, std::size_t steps) {  // steps from t[e]
        return run[e] + static_cast<Index>((from_first[e] ? steps : n - steps) - 1);
    };
    // The points inside the face are f's own, one consecutive run. The entries follow
    // visit_samples' order row by row (weights (i, j, k) on (t0, t1, t2)), written in turn: row 0 is edge 1
    // (k steps from t1); every further row starts on edge 2 (i steps from t2), crosses the inside and ends on
    // edge 0 (j = n - i steps from t0).
    auto inside = static_cast<Index>(slots_.size());
    if (n > 2) slots_.resize(slots_.size() + (n - 1) * (n - 2) / 2);
    Index* out = block + 3;
    for (std::size_t j = 1; j < n; ++j) *out++ = on_edge(1, n - j);
    for (std::size_t i = 1; i < n; ++i) {
        *out++ = on_edge(2, i);
        for (std::size_t j = 1; j + i < n; ++j) *out++ = inside++;
        *out++ = on_edge(0, n - i);
    }
    face_block_[f] = start;
    face_segments_[f] = static_cast<std::uint32_t>(n);
    return block;
}

ClosestFaceMemo::Slot& ClosestFaceMemo::slot(Index record, Index scan) {
    Index i = record;
    for (;;) {
        Slot& e = slots_[i];
        if (e.scan == scan) return e;
        if (e.scan == kNoScan) {  // the record's first slot, not claimed yet
            e.scan = static_cast<std::uint16_t>(scan);
            return e;
        }
        if (e.next == kInvalidIndex) break;
        i = e.next;
    }
    const auto added = static_cast<Index>(slots_.size());
    slots_[i].next = added;  // before the emplace_back, which may move the slots
    slots_.emplace_back();
    slots_.back().scan = static_cast<std::uint16_t>(scan);
    return slots_.back();
}

bool over_border_line(const ZipMesh& mesh, Index g, Vec3 foot, Vec3 p, double beside) {
    const Vec3 n = mesh.face_normal(g);
    const Vec3 d = p - foot;
    const Vec3 tangential = d - dot(d, n) * n;
    return dot(tangential, tangential) <= beside * beside;
}

namespace {

using RedundancyScratch = ClosestFaceMemo::Scratch;

// Where two scans A and B end along the same line (grids cut to one edge, both borders on one
// silhouette), the samples on A's border there have their closest point on B's border, so by
// Figure 2's rule they project on neither scan, and no face of either along the line is ever
// redundant: the faces of the scan tested first stay over the other, which is then eroded under
// them instead (the ten times coarser scan's cells along the fine scan's y = 0 and y = 1 borders,
// ZipperGranularity: the fine scan, listed first, lost 0.06 of its area there). The line is no
// frontier between them but the end of both, and B covers such a sample as far as A goes: it
// counts as projecting on B when it lies on the border of f's scan (a border vertex, or on a
// border edge of f) and over B's border line where that line runs straight on. A sample over B's
// border line from inside A still does not project (there B ends and A must stay), nor one where
// B's border turns (the corner where B's frontier meets the common line).
class SharedBorder {
public:
    /// `border` (may be null) saves fan walks where its flags settle that a corner is no border
    /// vertex (see BorderFaces::on_border).
    SharedBorder(const ZipMesh& mesh, Index f, double max_gap, const BorderFaces* border)
        : mesh_(mesh),
          f_(f),
          t_(mesh.triangles[f]),
          beside_(kOverBorderFraction * max_gap),
          border_(border) {}
    /// Whether p, a sample of f whose closest point on g's scan lies on a border feature of g, is
    /// covered by that scan all the same (see above). m: the sample's number (corners 0, 1, 2).
    bool covers(Vec3 p, std::size_t m, Index g) {
        if (!on_own_border(p, m)) return false;
        const Triangle& q = mesh_.triangles[g];
        const spatial::TrianglePoint foot = spatial::closest_point_on_triangle(
            p, mesh_.positions[q[0]], mesh_.positions[q[1]], mesh_.positions[q[2]]);
        if (!over_border_line(mesh_, g, foot.point, p, beside_)) return false;
        if (!spatial::is_vertex(foot.feature)) return true;  // inside a border edge: the line runs on
        // At a vertex of B's border: its border edges there must run one way.
        const Index v = q[spatial::vertex_index(foot.feature)];
        Vec3 first{};
        bool straight = true, any = false;
        mesh_.for_each_face_of_vertex(v, [&](Index h) {
            for (const Index w : mesh_.triangles[h]) {
                if (w == v || !straight || !mesh_.is_border_edge(v, w)) continue;
                const Vec3 along = mesh_.positions[w] - mesh_.positions[v];
                if (!any) first = along, any = true;
                // Within about 25 degrees of one line (either way along it).
                const double c = dot(first, along);
                straight = c * c >= 0.8 * squared_norm(first) * squared_norm(along);
            }
        });
        return any && straight;
    }

private:
    bool on_own(spatial::Feature feature) const {
        return border_ ? border_->on_border(f_, feature) : spatial::is_on_border(mesh_, f_, feature);
    }
    bool on_own_border(Vec3 p, std::size_t m) {
        constexpr spatial::Feature corner[3] = {spatial::Feature::Vertex0, spatial::Feature::Vertex1,
                                                spatial::Feature::Vertex2};
        constexpr spatial::Feature edge[3] = {spatial::Feature::Edge0, spatial::Feature::Edge1,
                                              spatial::Feature::Edge2};
        if (m < 3) return on_own(corner[m]);
        if (border_edges_ < 0) {
            border_edges_ = 0;
            for (int e = 0; e < 3; ++e)
                if (on_own(edge[e])) border_edges_ |= 1 << e;
        }
        for (int e = 0; e < 3; ++e) {
            if (!(border_edges_ & (1 << e))) continue;
            // An edge sample is a weighted sum of the edge's two ends: on the segment to rounding.
            const Vec3 u = mesh_.positions[t_[e]], along = mesh_.positions[t_[(e + 1) % 3]] - u;
            const Vec3 off = cross(along, p - u);
            if (dot(off, off) <= 1e-18 * squared_norm(along) * squared_norm(along)) return true;
        }
        return false;
    }
    const ZipMesh& mesh_;
    Index f_;
    const Triangle& t_;
    double beside_;
    const BorderFaces* border_;
    int border_edges_ = -1;  ///< bit e: edge (t[e], t[e + 1]) is a border edge of f's scan; -1: not looked at
};

/// The distance bounds a memo keeps with a proof's face: 0 .. kNearSteps - 1 steps of
/// near_radius / (kNearSteps - 1).
constexpr int kNearSteps = 256;
/// A proof walks its hint only from within this many small radii.
constexpr double kWalkReach = 4;

// Whether the squared distance from p to the box (0 inside), a lower bound of the distance to what it
// holds, is at most d2. Inlined into the proofs' loop over the faces near the border (GCC left it a call
// there).
[[gnu::always_inline]] inline bool box_within(const Box3& box, Vec3 p, double d2) {
    // Stops at the first axis that takes the sum past d2: the terms are not negative, so the
    // rounded sum only grows, and the answer is that of the whole sum.
    double sum = 0;
    for (int i = 0; i < 3; ++i) {
        const double below = box.min[i] - p[i], above = p[i] - box.max[i];
        if (below > 0)
            sum += below * below;
        else if (above > 0)
            sum += above * above;
        else
            continue;
        if (!(sum <= d2)) return false;
    }
    return true;
}

// The squared distance from p to segment (u, w).
[[gnu::always_inline]] inline double segment_squared_distance(Vec3 p, Vec3 u, Vec3 w) {
    const Vec3 e = w - u, up = p - u;
    const double len2 = squared_norm(e);
    const double t = len2 > 0 ? std::clamp(dot(up, e) / len2, 0.0, 1.0) : 0.0;
    return squared_norm(up - t * e);
}

/// A border edge within this of a bound d (plus d's own margin) counts as within d: it covers the
/// rounding of the segment distances, which a tiny d (a sample on the other scan) does not.
constexpr double kEdgeMargin = 1e-9;
/// The factors that grow a computed distance over its rounding, folded once: under -frounding-math
/// the compiler adds 1 + 1e-9 at every use (the same value as here, in the default rounding mode).
constexpr double kDistanceMargin = 1 + 1e-9;
constexpr double kBoundMargin = 1 + 1e-12;

// Starts each scan's hint at a face the memo holds for one of f's corners, if it is alive. The hint
// is the last face seen on the scan, which after a jump of the queue lies far from f, so that the
// first proofs of f would fail (too far to walk) and query the BVH instead; the corners of f
// mostly were samples of a face removed just before, whose proofs left a face near them. The hint
// only changes what the test costs, never its answer.
template <class Memo>
void seed_hints(const ZipMesh& mesh, const std::vector<Index>& others, Index own, const Index* records,
                Memo& memo) {
    for (const Index s : others) {
        if (s == own) continue;
        for (int c = 0; c < 3; ++c) {
            const ClosestFaceMemo::Slot e = memo.get(records[c], s);
            if (e.face != kInvalidIndex && mesh.alive(e.face)) {
                memo.hint(s) = e.face;
                break;
            }
        }
    }
}

// Whether every point of triangle (a, b, c) projects on one scan of `others`, shown at once: the
// distance to a face h of the scan is convex over the triangle, so its largest value D is at a
// corner, and every sample p (within `reach` of `centre`) has the scan's closest point within D.
// If no border edge of the scan comes within D of the ball that holds the samples (looked for
// among the faces whose boxes come within D of f's box, which hold every edge within D of a
// sample), no sample's closest point is on the border, and with D <= eps every sample projects:
// the answer of the test one sample at a time, with three distances and one look-up instead of a
// proof per sample. h is the scan's hint (seeded from f's corners). False says nothing.
template <class Memo>
bool proves_face(const ZipMesh& mesh, const std::vector<Index>& others, Index own, double eps, Vec3 a, Vec3 b,
                 Vec3 c, Vec3 centre, double reach, Memo& memo, const BorderFaces& border) {
    for (const Index s : others) {
        if (s == own) continue;
        const Index h = memo.hint(s);
        if (h == kInvalidIndex || !mesh.alive(h)) continue;
        const Triangle& q = mesh.triangles[h];
        const Vec3 qa = mesh.positions[q[0]], qb = mesh.positions[q[1]], qc = mesh.positions[q[2]];
        double d2 = 0;
        for (const Vec3 corner : {a, b, c})
            d2 = std::max(d2, spatial::closest_point_on_triangle(corner, qa, qb, qc).squared_distance);
        // The margin covers the rounding of the distances and of the samples' coordinates.
        const double d = std::sqrt(d2) * kDistanceMargin;
        if (!(d <= eps)) continue;
        const double r = reach + d + kEdgeMargin * eps;
        // A border edge within D of a sample has its face's box within D of f's box: f's box grown
        // by D (and the margins) is looked in, mostly a third of the cube around the ball (a face
        // is thin along its normal). An edge found must also come within D of the ball.
        const double grow = d + 2 * kEdgeMargin * eps;
        Box3 box;
        box.min = Vec3{std::min({a.x, b.x, c.x}), std::min({a.y, b.y, c.y}), std::min({a.z, b.z, c.z})} -
                  Vec3{grow, grow, grow};
        box.max = Vec3{std::max({a.x, b.x, c.x}), std::max({a.y, b.y, c.y}), std::max({a.z, b.z, c.z})} +
                  Vec3{grow, grow, grow};
        bool clear = true;
        border.for_each_in(s, box, [&](const BorderFaces::Entry& g) {
            if (clear && box_within(g.box, centre, r * r) && mesh.alive(g.face) && border.touches(g.face))
                border.for_each_flagged_edge(g.face, [&](Index u, Index w) {
                    if (clear &&
                        segment_squared_distance(centre, mesh.positions[u], mesh.positions[w]) <= r * r &&
                        mesh.is_border_edge(u, w))
                        clear = false;
                });
        });
        if (clear) return true;
    }
    return false;
}

// The redundancy test of one face with what `memo` knows (a policy: get(record, scan) gives a copy of
// the slot, put(record, scan, slot) stores what a query found, hint(scan) is the last face seen on
// the scan, corners(f, out) gives the records of f's corners and records(f, n) those of all its
// samples). The answer is that of the test without memo (see is_redundant); `tested` counts the
// samples looked at.
template <class Memo>
bool test_face(const ZipMesh& mesh, Index f, const std::vector<spatial::FaceIndex>& indices,
               const std::vector<Index>& others, double eps, double max_gap, Memo& memo,
               RedundancyScratch& scratch, const BorderFaces* border, std::size_t& tested) {
    const Index own = mesh.face_scan[f];
    const Triangle& t = mesh.triangles[f];
    const Vec3 a = mesh.positions[t[0]], b = mesh.positions[t[1]], c = mesh.positions[t[2]];
    const double small = std::min(eps, max_gap);
    const Index* records = nullptr;  // of the samples visited: the corners', then all (see the end)
    // The scans a sample still has to query, in the caller's scratch space (made once, not per face).
    std::vector<std::pair<Index, ClosestFaceMemo::Slot>>& open = scratch.open;
    if (open.size() < others.size()) open.resize(others.size());
    std::pair<Index, ClosestFaceMemo::Slot>* const open_begin = open.data();
    if (scratch.near_border.size() < others.size()) scratch.near_border.resize(others.size());
    for (std::size_t k = 0; k < others.size(); ++k) scratch.near_border[k].gathered = false;
    // The ball around f that holds every sample of f (their rounding included).
    const Vec3 centre = (a + b + c) / 3.0;
    const double reach =
        std::sqrt(std::max({squared_norm(a - centre), squared_norm(b - centre), squared_norm(c - centre)})) *
        kDistanceMargin;
    // Whether p projects on others[k], shown without a closest-face query. Any alive face h of s
    // bounds the distance d to s's closest point x; if no border edge of s comes within d of p
    // (a border vertex is the end of one), x is not on the border, so p projects when d <= ε: the
    // query's answer, without knowing which face holds x. The border edges of s near f are found
    // once per test: those of the faces that touch the border (have a corner that is, or may have
    // become, a border vertex) whose boxes come within a little more than the small radius of f's
    // box, which hold every border edge within d <= small of a sample. h is the sample's own from an earlier
    // proof (with its bound on d), else the last face seen on s walked downhill across the edge or around the
    // corner the closest point is at, so that d is nearly the distance to s. On success `near` and `bound`
    // are what the memo keeps for the next test of the sample.
    const double near_radius = small * kNearSteps / (kNearSteps - 1);  // the largest bound kept
    const auto proves = [&](Vec3 p, std::size_t k, const ClosestFaceMemo::Slot& known, Index& near,
                            std::uint8_t& bound) {
        const Index s = others[k];
        const auto measure = [&](Index g) {
            const Triangle& q = mesh.triangles[g];
            return spatial::closest_point_on_triangle(p, mesh.positions[q[0]], mesh.positions[q[1]],
                                                      mesh.positions[q[2]]);
        };
        double d = 0;
        if (known.empty == ClosestFaceMemo::kNearOnly && mesh.alive(known.face)) {
            near = known.face;
            bound = ClosestFaceMemo::near_bound(known);
            d = near_radius * bound / (kNearSteps - 1) * kBoundMargin;
        } else {
            Index h = memo.hint(s);
            if (h == kInvalidIndex || !mesh.alive(h)) return false;
            spatial::TrianglePoint at = measure(h);
            // A hint from far away (the last face seen on s may be anywhere) is not walked: a few
            // steps of about a face each would not bring it within the small radius.
            if (!(at.squared_distance <= kWalkReach * kWalkReach * small * small)) return false;
            for (int step = 0; step < 4 && at.feature != spatial::Feature::Interior &&
                               !(at.squared_distance <= small * small);
                 ++step) {
                Index best = h;
                spatial::TrianglePoint best_at = at;
                // The faces around a corner or across an edge of h are of h's scan s: with `border`,
                // which the proofs need, every vertex's fan is of one scan (see BorderFaces), so the
                // scan is not looked up (a miss per face walked).
                const auto consider = [&](Index g) {
                    if (g == kInvalidIndex || g == h) return;
                    const spatial::TrianglePoint tg = measure(g);
                    if (tg.squared_distance < best_at.squared_distance) best = g, best_at = tg;
                };
                const Triangle& th = mesh.triangles[h];
                if (spatial::is_edge(at.feature)) {
                    const int j = spatial::edge_index(at.feature);
                    consider(mesh.opposite_face(h, th[j], th[(j + 1) % 3]));
                } else {
                    mesh.for_each_face_of_vertex(th[spatial::vertex_index(at.feature)], consider);
                }
                if (best == h) break;
                h = best;
                at = best_at;
            }
            memo.hint(s) = h;
            // The margin covers the rounding of the distances (the query's closest face is at
            // most d away as the query computes it).
            d = std::sqrt(at.squared_distance) * kDistanceMargin;
            if (!(d <= small)) return false;
            near = h;
            bound = static_cast<std::uint8_t>(std::min<double>(
                kNearSteps - 1, std::ceil(d / near_radius * (kNearSteps - 1) * kDistanceMargin)));
        }
        RedundancyScratch::NearBorder& around = scratch.near_border[k];
        if (!around.gathered) {
            around.gathered = true;
            around.edges.clear();
            // f's box grown by a little more than the largest d (near_radius, with its margins):
            // it holds every point within d of a sample, and is mostly a third of the cube
            // around f's ball (a face is thin along its normal).
            const double r = near_radius * (1 + 1e-9) + 2 * kEdgeMargin * eps;
            Box3 box;
            box.min = Vec3{std::min({a.x, b.x, c.x}), std::min({a.y, b.y, c.y}), std::min({a.z, b.z, c.z})} -
                      Vec3{r, r, r};
            box.max = Vec3{std::max({a.x, b.x, c.x}), std::max({a.y, b.y, c.y}), std::max({a.z, b.z, c.z})} +
                      Vec3{r, r, r};
            border->for_each_in(s, box, [&](const BorderFaces::Entry& g) {
                if (mesh.alive(g.face) && border->touches(g.face))
                    border->for_each_flagged_edge(g.face, [&](Index u, Index w) {
                        around.edges.push_back({mesh.positions[u], mesh.positions[w], u, w});
                    });
            });
        }
        const double within = d + kEdgeMargin * eps;
        for (RedundancyScratch::NearEdge& e : around.edges)
            if (segment_squared_distance(p, e.u, e.w) <= within * within) {
                if (e.border < 0) e.border = mesh.is_border_edge(e.ui, e.wi) ? 1 : 0;
                if (e.border) return false;
            }
        return true;
    };
    // Whether a closest point on `feature` of g is on the border of g's scan now.
    const auto on_border = [&](Index g, spatial::Feature feature) {
        return border ? border->on_border(g, feature) : spatial::is_on_border(mesh, g, feature);
    };
    SharedBorder shared(mesh, f, max_gap, border);
    const auto sample = [&](Vec3 p, std::size_t m) {
        ++tested;
        std::size_t open_count = 0;
        // First what is known: a remembered closest face that is still alive is the answer for s.
        for (std::size_t k = 0; k < others.size(); ++k) {
            const Index s = others[k];
            if (s == own) continue;
            ClosestFaceMemo::Slot e = memo.get(records[m], s);
            if (e.empty == ClosestFaceMemo::kNearOnly) {  // a proof's face: a start, not an answer
                open_begin[open_count++] = {static_cast<Index>(k), e};
                continue;
            }
            if (e.face != kInvalidIndex && mesh.alive(e.face)) {
                memo.hint(s) = e.face;
                if (!on_border(e.face, e.feature) || shared.covers(p, m, e.face)) return true;
                continue;  // s's closest point is on its border: p does not project on s
            }
            if (e.empty >= 2) continue;  // nothing of s within ε
            open_begin[open_count++] = {static_cast<Index>(k), e};
        }
        // Then the proofs, where the borders of the other scans are known.
        if (border)
            for (std::size_t o = 0; o < open_count; ++o) {
                const auto& [k, e] = open_begin[o];
                Index near = kInvalidIndex;
                std::uint8_t bound = 0;
                if ((e.empty == 0 || e.empty == ClosestFaceMemo::kNearOnly) && proves(p, k, e, near, bound)) {
                    // A proof from the slot's own face and bound (most) would write them back as
                    // they are: the slot is not looked for again.
                    if (e.empty != ClosestFaceMemo::kNearOnly || e.face != near ||
                        ClosestFaceMemo::near_bound(e) != bound)
                        memo.put_near(records[m], others[k], near, bound);
                    return true;
                }
            }
        // Then the queries, the small radius first for every scan, as without the memo.
        for (const std::uint8_t level : {std::uint8_t{1}, std::uint8_t{2}}) {
            const double radius = level == 1 ? small : eps;
            for (std::size_t o = 0; o < open_count; ++o) {
                auto& [k, e] = open_begin[o];
                if (k == kInvalidIndex) continue;                        // settled by the small query
                if (e.empty == ClosestFaceMemo::kNearOnly) e.empty = 0;  // known to be within small
                if (e.empty >= level) continue;
                const Index s = others[k];
                // Any alive face of s bounds the distance to the closest one. The last face seen on
                // s, mostly that of a neighbouring sample, is within a hair of the closest: a radius
                // just above its distance gives the same answer as `radius` (the closest face within
                // `radius`, or none) and lets the BVH prune more.
                double r = radius;
                // The query starts from the hint, which it then need not measure again.
                spatial::ClosestPoint known;
                const Index hint = memo.hint(s);
                if (hint != kInvalidIndex && mesh.alive(hint)) {
                    const Triangle& h = mesh.triangles[hint];
                    known.face = hint;
                    known.where = spatial::closest_point_on_triangle(
                        p, mesh.positions[h[0]], mesh.positions[h[1]], mesh.positions[h[2]]);
                    // The margin keeps the hint's own distance inside the radius despite rounding.
                    r = std::min(r, std::sqrt(known.where.squared_distance) * kDistanceMargin);
                }
                const spatial::ClosestPoint cp = indices[s].closest(p, r, known);
                if (!cp.found()) {
                    e.face = kInvalidIndex;
                    e.empty = level;
                    memo.put(records[m], s, e);
                    continue;
                }
                e.face = cp.face;
                e.feature = cp.where.feature;
                memo.put(records[m], s, e);
                memo.hint(s) = cp.face;
                if (!on_border(e.face, e.feature) || shared.covers(p, m, e.face)) return true;
                k = kInvalidIndex;  // the closest face of s is known and p does not project on it
            }
        }
        return false;
    };
    // The corners first, one by one, as visit_samples takes them: on a border face they fail most
    // often, and when they pass, their proofs leave the hint next to f for proves_face. Only when
    // that fails are the other samples' records needed (made, for a face seen first).
    Index corners[3];
    memo.corners(f, corners);
    records = corners;
    for (const Index r : corners) memo.prefetch(r);
    seed_hints(mesh, others, own, records, memo);
    if (!visit_corners(a, b, c, sample)) return false;
    const std::size_t n = segments(a, b, c, max_gap);
    if (border && proves_face(mesh, others, own, eps, a, b, c, centre, reach, memo, *border)) {
        tested += (n + 1) * (n + 2) / 2 - 3;  // every other sample projects too, as one by one would find
        return true;
    }
    records = memo.records(f, n);
    // The slots of f's samples lie all over the memo: asking for them all at once lets the memory
    // fetch them side by side instead of one miss per sample in turn.
    for (std::size_t m = 3; m < (n + 1) * (n + 2) / 2; ++m) memo.prefetch(records[m]);
    return visit_inner(a, b, c, n, sample);
}

// The memo itself: what the queries find is kept at once.
struct WritingMemo {
    ClosestFaceMemo& memo;
    // No slot is made for a mere look: a sample is mostly settled by its first scan, and a slot per
    // other scan and sample would be most of the memo with ten scans.
    ClosestFaceMemo::Slot get(Index record, Index scan) const {
        const ClosestFaceMemo::Slot* e = memo.find(record, scan);
        return e ? *e : ClosestFaceMemo::Slot{};
    }
    void put(Index record, Index scan, const ClosestFaceMemo::Slot& e) {
        ClosestFaceMemo::Slot& into = memo.slot(record, scan);
        into.face = e.face;
        into.feature = e.feature;
        into.empty = e.empty;
    }
    Index& hint(Index scan) { return memo.last[scan]; }
    void prefetch(Index record) const { memo.prefetch(record); }
    void corners(Index f, Index* out) { memo.corner_records(f, out); }
    const Index* records(Index f, std::size_t n) { return memo.records(f, n); }
    // A face of the scan within the small radius of the sample, which a proof found: the next
    // test of the sample starts from it. Only where nothing better is known.
    void put_near(Index record, Index scan, Index face, std::uint8_t bound) {
        ClosestFaceMemo::Slot& into = memo.slot(record, scan);
        if (into.empty != 0 && into.empty != ClosestFaceMemo::kNearOnly) return;
        if (into.face != kInvalidIndex && into.empty == 0 && mesh.alive(into.face)) return;
        into.face = face;
        into.empty = ClosestFaceMemo::kNearOnly;
        into.feature = static_cast<spatial::Feature>(bound);
    }
    const ZipMesh& mesh;
};

// For a look-ahead on another thread: reads the memo, which nobody writes meanwhile, and collects
// what the queries find, for ClosestFaceMemo::store to keep afterwards.
struct ReadingMemo {
    const ClosestFaceMemo& memo;
    std::vector<ClosestFaceMemo::Answer>& found;
    std::vector<Index>& hints;
    const Index* made;  ///< the records of the face's samples, made before the look-ahead
    ClosestFaceMemo::Slot get(Index record, Index scan) const {
        const ClosestFaceMemo::Slot* e = memo.find(record, scan);
        return e ? *e : ClosestFaceMemo::Slot{};
    }
    void put(Index record, Index scan, const ClosestFaceMemo::Slot& e) { found.push_back({record, scan, e}); }
    Index& hint(Index scan) { return hints[scan]; }
    void prefetch(Index record) const { memo.prefetch(record); }
    void corners(Index, Index* out) const { std::copy(made, made + 3, out); }
    const Index* records(Index, std::size_t) const { return made; }
    void put_near(Index, Index, Index, std::uint8_t) {}  // a hint only: not worth a place in `found`
};

}  // namespace

const ClosestFaceMemo::Slot* ClosestFaceMemo::find(Index record, Index scan) const {
    for (Index i = record; i != kInvalidIndex; i = slots_[i].next)
        if (slots_[i].scan == scan) return &slots_[i];
    return nullptr;
}

void ClosestFaceMemo::store(const Answer& answer) {
    Slot& e = slot(answer.record, answer.scan);
    // Answers of one look-ahead were all found on the same mesh, and each is true from then on: a
    // found face is the closest one, an empty radius stays empty. Keep both kinds.
    if (answer.slot.face != kInvalidIndex) {
        e.face = answer.slot.face;
        e.feature = answer.slot.feature;
    }
    const std::uint8_t known = e.empty == kNearOnly ? std::uint8_t{0} : e.empty;
    e.empty = std::max(known, answer.slot.empty);
}

const Index* prepare_redundancy_test(const ZipMesh& mesh, Index f, double max_gap, ClosestFaceMemo& memo) {
    const Triangle& t = mesh.triangles[f];
    return memo.records(f,
                        segments(mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]], max_gap));
}

bool look_ahead_redundant(const ZipMesh& mesh, Index f, const std::vector<spatial::FaceIndex>& indices,
                          const std::vector<Index>& others, double eps, double max_gap, const Index* records,
                          const ClosestFaceMemo& memo, std::vector<ClosestFaceMemo::Answer>& found,
                          std::vector<Index>& hints, const BorderFaces* border) {
    ReadingMemo reader{memo, found, hints, records};
    RedundancyScratch scratch;
    std::size_t tested = 0;
    if (hints.size() < indices.size()) hints.resize(indices.size(), kInvalidIndex);
    return test_face(mesh, f, indices, others, eps, max_gap, reader, scratch, border, tested);
}

bool is_redundant(const ZipMesh& mesh, Index f, const std::vector<spatial::FaceIndex>& indices,
                  const std::vector<Index>& others, double eps, double max_gap, std::size_t* samples_tested,
                  ClosestFaceMemo* memo, const BorderFaces* border) {
    const Index own = mesh.face_scan[f];
    const Triangle& t = mesh.triangles[f];
    const Vec3 a = mesh.positions[t[0]], b = mesh.positions[t[1]], c = mesh.positions[t[2]];
    std::size_t tested = 0;
    if (memo) {
        // The same answer, with the queries the memo settles left out (see ClosestFaceMemo).
        if (memo->last.size() < indices.size()) memo->last.resize(indices.size(), kInvalidIndex);
        WritingMemo writer{*memo, mesh};
        const bool redundant =
            test_face(mesh, f, indices, others, eps, max_gap, writer, memo->scratch, border, tested);
        if (samples_tested) *samples_tested += tested;
        return redundant;
    }
    // Nearly every sample of a redundant face lies a fraction of a spacing from the other scan, so
    // a first query with a small radius settles most of them; the BVH then visits far fewer faces
    // than a query over the whole ε-ball would. A face found within the small radius is the closest
    // one within ε too, so a sample projects on s exactly when the closest face of s within ε
    // exists and its closest point is not on s's border: the order of the queries changes their
    // cost, never the answer (test_face relies on it).
    const double small = std::min(eps, max_gap);
    // Each sample may project on a different scan: a face under two others is redundant when they
    // cover it together.
    SharedBorder shared(mesh, f, max_gap, nullptr);
    const auto projects = [&](Vec3 p, std::size_t m, Index s, double radius) {
        const spatial::Projection q = spatial::project(mesh, indices[s], p, radius);
        return q.projects() || (q.closest.found() && shared.covers(p, m, q.closest.face));
    };
    const bool redundant = visit_samples(a, b, c, segments(a, b, c, max_gap), [&](Vec3 p, std::size_t m) {
        ++tested;
        for (Index s : others)
            if (s != own && projects(p, m, s, small)) return true;
        for (Index s : others)
            if (s != own && projects(p, m, s, eps)) return true;
        return false;
    });
    if (samples_tested) *samples_tested += tested;
    return redundant;
}

}  // namespace meshzipper::zip
