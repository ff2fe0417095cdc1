// Border erosion (Marras et al. 2010, §2.1, Figure 4): one queue over the border faces of all scans,
// lowest quality first. The face at the front is tested once; if it is redundant it is removed and
// the faces around it, now on the border, join the queue. The queue runs until it is empty.
//
// Within one pass of the queue a face is tested at most once: the other scans only lose faces, so a
// sample that did not project mostly cannot project later. "Mostly": on a curved surface, removing the
// face of B that held a sample's closest point (on B's border) can hand the sample to another part of
// B, inside it and still within ε (on bun000+bun045 this happens to about one face per scan). So when
// the queue runs dry, the faces then on the border are queued once more, and the passes repeat until
// one removes nothing: at the end no border face is redundant, which clipping relies on (§2.2: "every
// face on the border of a patch is only partially overlapping the other patch").
// A face whose test failed is not tested again while no face within ε of it has died since: its
// answer cannot have changed (see Eroder::fails_as_before).
//
// The redundancy test reads the mesh and the indices only, so a batch of equal-priority tests could
// run in parallel; the queue itself stays sequential, because each removal changes what the next test
// sees.
#include "erosion/erosion.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <queue>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace meshzipper::zip {

namespace {

// Ties in quality go to the lower scan id, then the lower face id, so the result is deterministic.
struct Entry {
    double quality;
    Index scan, face;
};
// The order of (quality, scan, face) as a tuple's, spelled out: std::tuple's comparison went through
// three-way compares that the heap's sift loops did not inline.
struct LaterInQueue {
    bool operator()(const Entry& x, const Entry& y) const {
        if (x.quality != y.quality) return x.quality > y.quality;
        if (x.scan != y.scan) return x.scan > y.scan;
        return x.face > y.face;
    }
};
using MinQueue = std::priority_queue<Entry, std::vector<Entry>, LaterInQueue>;

/// Fewer faces than this waiting are tested in turn: a parallel look-ahead costs more than it saves.
constexpr std::size_t kMinLookAhead = 64;

// The sample gap for the faces of scan s: a fraction of ε and of the finest spacing among the scans
// it is tested against, so that a hole in the other scan larger than its own faces is seen (Figure 1).
double max_gap_for(const ZipMesh& mesh, const std::vector<Index>& others, double eps,
                   const ErosionParams& params) {
    double finest = eps;
    for (Index o : others)
        if (mesh.scans[o].spacing > 0) finest = std::min(finest, mesh.scans[o].spacing);
    return params.sample_spacing_factor * finest;
}

std::vector<Entry> queue_entries(const ZipMesh& mesh, const std::vector<double>& quality) {
    std::vector<Entry> entries(mesh.face_count());
    for (Index f = 0; f < mesh.face_count(); ++f) entries[f] = {quality[f], mesh.face_scan[f], f};
    return entries;
}

// The scans each scan's faces may be redundant on. With a criterion that ranks whole scans, a scan
// never gives way to one it ranks lower: only the scans it ranks at least as high are kept. The
// queue erodes the lower scan first, but it stops where that scan's samples lie over the higher
// scan's border (Figure 2's P1: they do not project), so where the higher scan ends inside the
// lower one, a band of the lower one stays over the higher one's border; the higher scan's faces
// under that band were redundant on it and were eaten away (a fine scan ending inside a ten times
// coarser one lost the faces under a whole coarse cell: tests/erosion_test.cpp,
// ScanRankedHigherNeverGivesWay). With a per-face criterion every scan keeps all its partners.
std::vector<std::vector<Index>> scans_to_give_way_to(const ZipMesh& mesh,
                                                     const std::vector<std::vector<Index>>& overlaps,
                                                     QualityCriterion criterion) {
    std::vector<std::vector<Index>> partners = overlaps;
    if (!ranks_whole_scans(criterion)) return partners;
    const std::vector<double> rank = scan_rank(mesh, criterion);
    for (Index s = 0; s < partners.size(); ++s)
        std::erase_if(partners[s], [&](Index t) { return rank[t] < rank[s]; });
    return partners;
}

// Whether every face's corners belong to the face's scan (as build_zip_mesh makes them): then each
// vertex's fan is of one scan.
bool corners_of_own_scan(const ZipMesh& mesh) {
    for (Index f = 0; f < mesh.face_count(); ++f)
        for (Index v : mesh.triangles[f])
            if (mesh.vertex_scan[v] != mesh.face_scan[f]) return false;
    return true;
}

struct Eroder {
    ZipMesh& mesh;
    const std::vector<spatial::FaceIndex>& indices;
    const std::vector<std::vector<Index>>& overlaps;
    double eps;
    std::vector<double> max_gap;  ///< per scan
    /// Per face, its queue entry, made once: the fields a push reads side by side, since the faces
    /// pushed are mostly new to the cache.
    std::vector<Entry> entries;
    std::vector<std::uint8_t> queued;  ///< per face: pushed once, so tested at most once
    MinQueue queue;
    ClosestFaceMemo memo;  ///< closest faces found so far, per sample point and other scan
    ErosionReport report;

    bool erodible(Index scan) const { return scan < overlaps.size() && !overlaps[scan].empty(); }

    // --- the repeated tests of the confirming passes ----------------------------------------------
    // A test reads the mesh within ε of the face's samples only (the faces of the other scans there
    // and whether their edges and corners are on the border, which the faces holding them tell, all
    // within ε too) and the face's own fan: its answer changes only when a face within ε of it dies.
    // So a face that was not redundant, and near which no face died since, is not redundant now:
    // a confirming pass need not test it again (bun000+bun045: the last pass re-tests 9 210 faces
    // after the one before removed a single face).
    /// A face with more deaths than this since its last test is tested again (looking at them all
    /// would cost more than the test).
    static constexpr std::size_t kMaxDeathsToCheck = 16;

    // Whether f's last test failed and every face that died since lies farther than ε from f (with
    // a margin far above the rounding of the boxes and of the samples): then it fails again.
    bool fails_as_before(Index f) const {
        if (failed_after[f] == 0) return false;
        const std::size_t since = failed_after[f] - 1;
        if (deaths.size() - since > kMaxDeathsToCheck) return false;
        const double reach = eps * (1 + 1e-3);
        for (std::size_t i = since; i < deaths.size(); ++i)
            if (!farther_than(f, deaths[i], reach)) return false;
        return true;
    }

    // Whether the boxes of faces f and g are farther apart than d (false with a coordinate that is
    // not finite: no promise then).
    bool farther_than(Index f, Index g, double d) const {
        const Triangle& t = mesh.triangles[f];
        const Triangle& u = mesh.triangles[g];
        double sum = 0;
        for (int k = 0; k < 3; ++k) {
            const double a0 = mesh.positions[t[0]][k], a1 = mesh.positions[t[1]][k],
                         a2 = mesh.positions[t[2]][k];
            const double b0 = mesh.positions[u[0]][k], b1 = mesh.positions[u[1]][k],
                         b2 = mesh.positions[u[2]][k];
            if (!std::isfinite(a0 + a1 + a2 + b0 + b1 + b2)) return false;
            const double gap = std::max({std::min({b0, b1, b2}) - std::max({a0, a1, a2}),
                                         std::min({a0, a1, a2}) - std::max({b0, b1, b2}), 0.0});
            sum += gap * gap;
        }
        return sum > d * d;
    }

    void push(Index f) {
        if (queued[f]) return;
        queued[f] = 1;
        queue.push(entries[f]);
        if (parallel) pending.push_back(f);
    }

    // --- the look-ahead -----------------------------------------------------------------------
    // Every queued face is tested (a face only dies by its own test), so the tests of the faces
    // waiting in the queue can be run ahead, in parallel, on the mesh as it is: they only read.
    // What their queries find goes into the memo, where the sequential test finds it. An answer
    // stays true while its face is alive, and the memo checks that, so the look-ahead changes what
    // the sequential test has to query, never what it decides.
    bool parallel = false;
    std::vector<Index> pending;        ///< queued since the last look-ahead
    std::vector<std::uint8_t> looked;  ///< per face: its test was run ahead in this pass

    void look_ahead() {
        std::vector<Index> batch;
        batch.reserve(pending.size());
        for (Index f : pending)
            if (mesh.alive(f) && !looked[f]) batch.push_back(f);
        pending.clear();
        for (Index f : batch) {
            looked[f] = 1;
            prepare_redundancy_test(mesh, f, max_gap[mesh.face_scan[f]], memo);
        }
        // Taken after all are made: making records moves the earlier ones.
        std::vector<const Index*> records(batch.size());
        for (std::size_t i = 0; i < batch.size(); ++i) records[i] = memo.records_of(batch[i]);
        std::vector<std::vector<ClosestFaceMemo::Answer>> found(batch.size());
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, batch.size(), 16),
                          [&](const tbb::blocked_range<std::size_t>& r) {
                              std::vector<Index> hints;
                              for (std::size_t i = r.begin(); i != r.end(); ++i) {
                                  const Index f = batch[i], s = mesh.face_scan[f];
                                  look_ahead_redundant(mesh, f, indices, overlaps[s], eps, max_gap[s],
                                                       records[i], memo, found[i], hints, proof_border());
                              }
                          });
        for (const auto& answers : found)  // in batch order: the memo does not depend on the threads
            for (const ClosestFaceMemo::Answer& a : answers) memo.store(a);
    }

    // The faces of mesh.border_faces(s) for every erodible scan s, in one pass: the alive faces with
    // a border vertex. When every face's corners are of its own scan (as build_zip_mesh makes them),
    // a vertex's fan is of one scan and is_border_vertex is border_faces' own test; the queue's
    // order does not depend on the order of the pushes. One look per vertex instead of three fan
    // walks per face and scan.
    //
    // A vertex's answer depends on the alive faces of its fan only, so it is kept from pass to pass
    // and looked at again only when a face of its fan was removed (drain forgets it then).
    bool own_vertices = true;         ///< every face's corners belong to the face's scan
    bool use_memo = true;             ///< false with more scans than ClosestFaceMemo can name
    std::vector<std::int8_t> border;  ///< per vertex: 1 border, 0 not, -1 to look at again (its fan changed)

    // The border flags the redundancy test may rely on: 0 means "not a border vertex", which holds
    // only when each vertex's fan is of one scan (then drain marks every corner of a removed face).
    const BorderFaces* proof_border() const { return own_vertices ? border_faces.get() : nullptr; }
    std::unique_ptr<BorderFaces> border_faces;  ///< the faces with a corner whose `border` is not 0
    std::vector<Index> deaths;                  ///< the faces that died, in order (see fails_as_before)
    /// Per face: 1 + deaths.size() when its last test failed; 0 when it never did.
    std::vector<std::uint32_t> failed_after;

    void push_border_faces() {
        if (!own_vertices) {
            for (Index s = 0; s < mesh.scans.size(); ++s)
                if (erodible(s))
                    for (Index f : mesh.border_faces(s)) push(f);
            return;
        }
        // By vertex: most vertices are flagged 0 and cost one look, and only the border vertices'
        // fans are walked (a look at every corner of every face before).
        for (Index v = 0; v < mesh.vertex_count(); ++v) {
            if (border[v] == 0) continue;
            if (border[v] < 0) border[v] = mesh.is_border_vertex(v) ? 1 : 0;
            if (border[v])
                mesh.for_each_face_of_vertex(v, [&](Index f) {
                    if (erodible(mesh.face_scan[f])) push(f);
                });
        }
    }

    void run() {
        push_border_faces();
        drain();
        for (;;) {  // the confirming passes (see the top of the file)
            const std::size_t removed = report.faces_removed;
            std::fill(queued.begin(), queued.end(), std::uint8_t{0});
            std::fill(looked.begin(), looked.end(), std::uint8_t{0});
            push_border_faces();
            drain();
            if (report.faces_removed == removed) break;
        }
    }

    void drain() {
        while (!queue.empty()) {
            const Index f = queue.top().face;
            if (parallel && !looked[f] && pending.size() >= kMinLookAhead) look_ahead();
            queue.pop();
            // The face tested next is mostly the one at the front now (unless f goes and a face
            // around it comes before): its corners are asked for while f is tested (see below).
            const Index next = queue.empty() ? kInvalidIndex : queue.top().face;
            if (next != kInvalidIndex) {
                __builtin_prefetch(&mesh.triangles[next]);
                __builtin_prefetch(&mesh.face_alive[next]);
                __builtin_prefetch(&failed_after[next]);
            }
            if (!mesh.alive(f) || fails_as_before(f)) continue;
            const Index s = mesh.face_scan[f];
            ++report.faces_tested;
            // Most tested faces go (bun000+bun045: 58 619 of 77 034), and then the fans of their
            // corners are walked at once: asking the memory for the fans now lets them arrive while
            // the test runs, where the walks below mostly waited for them. Their headers were asked
            // for during the test before (see the end of the loop).
            for (Index v : mesh.triangles[f]) __builtin_prefetch(mesh.vertex_faces[v].data());
            const bool redundant =
                is_redundant(mesh, f, indices, overlaps[s], eps, max_gap[s], &report.samples_tested,
                             use_memo ? &memo : nullptr, proof_border());
            // The corners of the face at the front have arrived meanwhile: ask for their fans' headers,
            // so that the next test finds where its fans are without waiting for each in turn.
            if (next != kInvalidIndex)
                for (Index v : mesh.triangles[next]) {
                    __builtin_prefetch(&mesh.vertex_faces[v]);
                    __builtin_prefetch(&mesh.positions[v]);
                }
            if (!redundant) {
                failed_after[f] = static_cast<std::uint32_t>(deaths.size() + 1);
                continue;
            }
            mesh.remove_face(f);
            deaths.push_back(f);
            if (border_faces) border_faces->remove(f);
            ++report.faces_removed;
            // Removing f puts every face that shares a vertex with it on the border: each corner of f
            // now has a border edge (an edge of f lost a face).
            for (Index v : mesh.triangles[f]) {
                border[v] = -1;
                mesh.for_each_face_of_vertex(v, [&](Index g) {
                    if (border_faces) border_faces->add(g);
                    if (!queued[g] && erodible(mesh.face_scan[g])) push(g);
                });
            }
        }
    }
};

}  // namespace

ErosionReport erode_borders(ZipMesh& mesh, const std::vector<spatial::FaceIndex>& indices,
                            const std::vector<std::vector<Index>>& overlaps, double eps,
                            const ErosionParams& params) {
    std::vector<std::int8_t> border = border_vertices(mesh);
    std::vector<double> quality = face_quality(mesh, params.criterion, params, eps, border);
    std::vector<double> max_gap(mesh.scans.size(), 0);
    for (Index s = 0; s < mesh.scans.size() && s < overlaps.size(); ++s)
        max_gap[s] = max_gap_for(mesh, overlaps[s], eps, params);
    // A scan wholly inside another has no border to be eroded from; see seed_holes.cpp.
    const bool own_vertices = corners_of_own_scan(mesh);
    const std::size_t seed_holes =
        open_seed_holes(mesh, indices, overlaps, eps, params, quality, border, max_gap, own_vertices);
    const std::vector<std::vector<Index>> partners = scans_to_give_way_to(mesh, overlaps, params.criterion);
    Eroder e{mesh,
             indices,
             partners,
             eps,
             std::move(max_gap),
             queue_entries(mesh, quality),
             {},
             {},
             ClosestFaceMemo(mesh),
             {},
             false,
             {},
             {},
             true,
             true,
             std::move(border),
             nullptr,
             {},
             {}};
    e.report.seed_holes_opened = seed_holes;
    e.queued.assign(mesh.face_count(), 0);
    e.failed_after.assign(mesh.face_count(), 0);
    e.use_memo = mesh.scans.size() < ClosestFaceMemo::kMaxScans;
    // See ErosionParams::look_ahead (ZipperParams::threads limits TBB's threads).
    e.parallel = params.look_ahead && e.use_memo;
    e.looked.assign(mesh.face_count(), 0);
    e.own_vertices = own_vertices;
    if (e.own_vertices && e.use_memo) {
        // Cells of 2.5ε: a test's look-up (a face and the small radius around it) mostly falls in
        // one or two per axis, and a face in one or two. (On bun000+bun045, against 2.5ε, erosion
        // takes 1 % more instructions and 2 % more CPU time with cells of 2ε, 0.5 % more
        // instructions with 3ε, 8 % more with ε; before, 2.5 % more with 4ε, 12 % more with ε/2
        // than with 2ε.)
        e.border_faces = std::make_unique<BorderFaces>(mesh, e.border, 2.5 * eps);
        for (Index f = 0; f < mesh.face_count(); ++f)
            if (mesh.alive(f) && e.border_faces->touches(f)) e.border_faces->add(f);
    }
    e.run();
    e.report.island_faces_removed = remove_covered_islands(mesh, indices, partners, eps, e.max_gap);
    return e.report;
}

}  // namespace meshzipper::zip
