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
template <class Fn>
bool visit_samples(Vec3 a, Vec3 b, Vec3 c, std::size_t n, Fn&& fn) {
    if (!fn(a, 0) || !fn(b, 1) || !fn(c, 2)) return false;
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

/// The number visit_samples gives the grid point (i, j, n - i - j), which is not a corner.
std::size_t sample_number(std::size_t n, std::size_t i, std::size_t j) {
    if (i == 0) return 3 + (j - 1);  // row 0 lacks its two corners (0, 0, n) and (0, n, 0)
    // Row 0 has n - 1 points, row r (0 < r < n) has n - r + 1.
    return 3 + (n - 1) + (i - 1) * (n + 1) - (i - 1) * i / 2 + j;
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
      vertex_record_(mesh.vertex_count(), kInvalidIndex),
      face_block_(mesh.face_count(), kInvalidIndex),
      face_segments_(mesh.face_count(), 0) {}

// A record is the number of its first slot, so that the slot of the first scan asked costs one look.
Index ClosestFaceMemo::new_record() {
    slots_.emplace_back();  // unclaimed: scan is kInvalidIndex
    return static_cast<Index>(slots_.size() - 1);
}

// Another face g of edge (u, v) (alive or not: its records stay valid) that cut the edge in n pieces
// too, with the number of g's edge that is (u, v) and whether g holds it as u -> v; or kInvalidIndex.
ClosestFaceMemo::Twin ClosestFaceMemo::twin(Index f, std::size_t n, Index u, Index v) const {
    for (Index g : mesh_.vertex_faces[u]) {
        if (g == f || face_block_[g] == kInvalidIndex || face_segments_[g] != n) continue;
        const Triangle& t = mesh_.triangles[g];
        for (int e = 0; e < 3; ++e) {
            const Index p = t[e], q = t[(e + 1) % 3];
            if ((p == u && q == v) || (p == v && q == u)) return {g, e, p == u};
        }
    }
    return {};
}

// The record of twin's face for the point `steps` of n pieces from u along (u, v).
Index ClosestFaceMemo::twin_record(const Twin& tw, std::size_t n, std::size_t steps_from_u) const {
    const std::size_t steps = tw.forward ? steps_from_u : n - steps_from_u;  // from the edge's first end in g
    // Edge e of (t0, t1, t2) holds the points with weights (n - steps, steps) on (t[e], t[e+1]).
    std::size_t i = 0, j = 0;
    if (tw.edge == 0)
        i = n - steps, j = steps;
    else if (tw.edge == 1)
        i = 0, j = n - steps;
    else
        i = steps, j = 0;
    return block_records_[face_block_[tw.face] + sample_number(n, i, j)];
}

const Index* ClosestFaceMemo::records(Index f, std::size_t n) {
    if (face_block_[f] != kInvalidIndex && face_segments_[f] == n) return &block_records_[face_block_[f]];
    const Triangle& t = mesh_.triangles[f];
    const std::size_t count = (n + 1) * (n + 2) / 2;
    const auto start = static_cast<Index>(block_records_.size());
    block_records_.resize(start + count, kInvalidIndex);
    Index* block = &block_records_[start];
    for (int c = 0; c < 3; ++c) {
        if (vertex_record_[t[c]] == kInvalidIndex) vertex_record_[t[c]] = new_record();
        block[c] = vertex_record_[t[c]];
    }
    // The twins of edge 0 (t0 t1), 1 (t1 t2), 2 (t2 t0), looked up before f's block is registered.
    const Twin twins[3] = {twin(f, n, t[0], t[1]), twin(f, n, t[1], t[2]), twin(f, n, t[2], t[0])};
    for (std::size_t i = 0; i <= n; ++i)
        for (std::size_t j = 0; i + j <= n; ++j) {
            const std::size_t k = n - i - j;
            if (i == n || j == n || k == n) continue;
            // Weights (i, j, k) on (t0, t1, t2): k == 0 is edge 0, i == 0 edge 1, j == 0 edge 2; the
            // steps count from the edge's first end.
            Index shared = kInvalidIndex;
            if (k == 0 && twins[0].face != kInvalidIndex)
                shared = twin_record(twins[0], n, j);
            else if (i == 0 && twins[1].face != kInvalidIndex)
                shared = twin_record(twins[1], n, k);
            else if (j == 0 && twins[2].face != kInvalidIndex)
                shared = twin_record(twins[2], n, i);
            block[sample_number(n, i, j)] = shared != kInvalidIndex ? shared : new_record();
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

namespace {

// The redundancy test of one face with what `memo` knows (a policy: get(record, scan) gives a copy of
// the slot, put(record, scan, slot) stores what a query found, hint(scan) is the last face seen on
// the scan). The answer is that of the test without memo (see is_redundant); `tested` counts the
// samples looked at.
template <class Memo>
bool test_face(const ZipMesh& mesh, Index f, const std::vector<spatial::FaceIndex>& indices,
               const std::vector<Index>& others, double eps, double max_gap, const Index* records, Memo& memo,
               std::vector<std::pair<Index, ClosestFaceMemo::Slot>>& open, std::size_t& tested) {
    const Index own = mesh.face_scan[f];
    const Triangle& t = mesh.triangles[f];
    const Vec3 a = mesh.positions[t[0]], b = mesh.positions[t[1]], c = mesh.positions[t[2]];
    const double small = std::min(eps, max_gap);
    // The scans a sample still has to query, in the caller's scratch space (made once, not per face).
    if (open.size() < others.size()) open.resize(others.size());
    std::pair<Index, ClosestFaceMemo::Slot>* const open_begin = open.data();
    const auto sample = [&](Vec3 p, std::size_t m) {
        ++tested;
        std::size_t open_count = 0;
        // First what is known: a remembered closest face that is still alive is the answer for s.
        for (std::size_t k = 0; k < others.size(); ++k) {
            const Index s = others[k];
            if (s == own) continue;
            const ClosestFaceMemo::Slot e = memo.get(records[m], s);
            if (e.face != kInvalidIndex && mesh.alive(e.face)) {
                memo.hint(s) = e.face;
                if (!spatial::is_on_border(mesh, e.face, e.feature)) return true;
                continue;  // s's closest point is on its border: p does not project on s
            }
            if (e.empty >= 2) continue;  // nothing of s within ε
            open_begin[open_count++] = {static_cast<Index>(k), e};
        }
        // Then the queries, the small radius first for every scan, as without the memo.
        for (const std::uint8_t level : {std::uint8_t{1}, std::uint8_t{2}}) {
            const double radius = level == 1 ? small : eps;
            for (std::size_t o = 0; o < open_count; ++o) {
                auto& [k, e] = open_begin[o];
                if (k == kInvalidIndex) continue;  // settled by the small query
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
                    r = std::min(r, std::sqrt(known.where.squared_distance) * (1 + 1e-9));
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
                if (!spatial::is_on_border(mesh, e.face, e.feature)) return true;
                k = kInvalidIndex;  // the closest face of s is known and p does not project on it
            }
        }
        return false;
    };
    return visit_samples(a, b, c, segments(a, b, c, max_gap), sample);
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
};

// For a look-ahead on another thread: reads the memo, which nobody writes meanwhile, and collects
// what the queries find, for ClosestFaceMemo::store to keep afterwards.
struct ReadingMemo {
    const ClosestFaceMemo& memo;
    std::vector<ClosestFaceMemo::Answer>& found;
    std::vector<Index>& hints;
    ClosestFaceMemo::Slot get(Index record, Index scan) const {
        const ClosestFaceMemo::Slot* e = memo.find(record, scan);
        return e ? *e : ClosestFaceMemo::Slot{};
    }
    void put(Index record, Index scan, const ClosestFaceMemo::Slot& e) { found.push_back({record, scan, e}); }
    Index& hint(Index scan) { return hints[scan]; }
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
    e.empty = std::max(e.empty, answer.slot.empty);
}

const Index* prepare_redundancy_test(const ZipMesh& mesh, Index f, double max_gap, ClosestFaceMemo& memo) {
    const Triangle& t = mesh.triangles[f];
    return memo.records(f,
                        segments(mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]], max_gap));
}

bool look_ahead_redundant(const ZipMesh& mesh, Index f, const std::vector<spatial::FaceIndex>& indices,
                          const std::vector<Index>& others, double eps, double max_gap, const Index* records,
                          const ClosestFaceMemo& memo, std::vector<ClosestFaceMemo::Answer>& found,
                          std::vector<Index>& hints) {
    ReadingMemo reader{memo, found, hints};
    std::vector<std::pair<Index, ClosestFaceMemo::Slot>> open;
    std::size_t tested = 0;
    if (hints.size() < indices.size()) hints.resize(indices.size(), kInvalidIndex);
    return test_face(mesh, f, indices, others, eps, max_gap, records, reader, open, tested);
}

bool is_redundant(const ZipMesh& mesh, Index f, const std::vector<spatial::FaceIndex>& indices,
                  const std::vector<Index>& others, double eps, double max_gap, std::size_t* samples_tested,
                  ClosestFaceMemo* memo) {
    const Index own = mesh.face_scan[f];
    const Triangle& t = mesh.triangles[f];
    const Vec3 a = mesh.positions[t[0]], b = mesh.positions[t[1]], c = mesh.positions[t[2]];
    std::size_t tested = 0;
    if (memo) {
        // The same answer, with the queries the memo settles left out (see ClosestFaceMemo).
        if (memo->last.size() < indices.size()) memo->last.resize(indices.size(), kInvalidIndex);
        const Index* records = prepare_redundancy_test(mesh, f, max_gap, *memo);
        WritingMemo writer{*memo};
        const bool redundant =
            test_face(mesh, f, indices, others, eps, max_gap, records, writer, memo->open, tested);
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
    const bool redundant = visit_samples(a, b, c, segments(a, b, c, max_gap), [&](Vec3 p, std::size_t) {
        ++tested;
        for (Index s : others)
            if (s != own && spatial::project(mesh, indices[s], p, small).projects()) return true;
        for (Index s : others)
            if (s != own && spatial::project(mesh, indices[s], p, eps).projects()) return true;
        return false;
    });
    if (samples_tested) *samples_tested += tested;
    return redundant;
}

}  // namespace meshzipper::zip
