// Seam cleaning (Marras et al. 2010, §2.3). The paper's observation is that the zippered mesh is a
// constrained triangulation whose poor faces are all in one known place: the band that refinement
// and clipping made ("almost planar subdivision" and "planar retriangulations"). So this stage
// never looks at the rest of the mesh; it works on the faces ZipMesh::face_seam marks and, only
// when a bad seam face needs it, on their edge-neighbours.
//
// Three local operations, all checked before they are applied so that the mesh stays
// edge-manifold, consistently oriented and without degenerate faces:
//  * collapse of a short edge onto the end that is kept. The kept end keeps its exact position, so
//    no input sample ever moves. The removed end is a vertex made by refinement or clipping
//    (vertex_original == 0), or, for a bad face nothing else repairs, a redundant input sample: one
//    that the faces after the collapse pass within a small fraction of ε of (Turk & Levoy's
//    zippering also removed the vertices of small triangles in its cleanup). Clipping leaves such
//    slivers where one scan's border samples, a few tenths of a millimetre off the other scan, were
//    stitched into the other scan's faces: only the sample's removal opens them.
//  * flip of the diagonal of two nearly coplanar faces when that raises the smaller of their
//    minimum angles (the max-min angle criterion, which on a plane is Lawson's Delaunay flip).
//  * removal of a vertex whose star no collapse improves, its star polygon triangulated anew by
//    the max-min angle triangulation (the same vertices may go, under the same rules), or of a
//    cluster of made vertices a few hundredths of ε apart, their common star triangulated anew.
//  * last, removal of a border vertex that sticks out of the border by a hair, with its fan.
#include "cleaning/clean_seam.h"

#include "cleaning/crossing_search.h"
#include "cleaning/patches.h"
#include "core/geometry.h"
#include "spatial/closest_point.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <iterator>
#include <limits>
#include <optional>
#include <unordered_map>
#include <utility>
#include <vector>

namespace meshzipper::zip {
namespace {

constexpr double kPi = 3.14159265358979323846;
/// Edges shorter than this fraction of the spacing are "tiny" (clipping's vertex next to a vertex).
constexpr double kTinyEdgeFraction = 0.1;
/// A collapse or flip must not turn any face by more than this (cos 60°).
constexpr double kMinNormalAgreement = 0.5;
/// An operation chosen for quality must raise the local minimum angle by at least this (degrees):
/// it keeps ties from flipping back and forth and so bounds the number of operations.
constexpr double kMinGainDeg = 1e-3;
/// 2·area / longest_edge² below this is a degenerate face (its height is ~1e-9 of its length).
constexpr double kDegenerateShape = 1e-9;
/// A face with a smaller minimum angle has no trustworthy normal: its height is under ~5 % of its
/// length, so depth noise of a few percent of the spacing turns it by tens of degrees.
constexpr double kSliverNormalDeg = 3.0;
/// An input sample is only removed when the faces that replace its fan pass this close to it (a
/// fraction of ε): its surface stays covered to well within ε, as the other scan covers it there.
constexpr double kMaxRemovedSampleOffset = 0.2;
/// A face that replaces part of a removed sample's fan must not turn by more than this (cos 30°)
/// from the face it replaces (from the fan's mean normal where that face was bad, its normal noise).
constexpr double kMinSampleNormalAgreement = 0.866;
/// Made vertices joined by an edge shorter than this fraction of ε (or than a tiny edge) are one
/// cluster, removed together when that repairs a bad face (plan_cluster).
constexpr double kClusterEdgeFraction = 0.1;
/// Rounds of (tiny collapses, flips, quality collapses): the second cleaning of the bunny pair still
/// found work in its eighth round, and none after its fifteenth.
constexpr int kMaxRounds = 16;
constexpr int kMaxFlipPasses = 64;

/// Whether some corner of (a, b, c) has atan2 * 180 / π below a positive threshold (0 for a zero-length
/// edge): the smallest such value is at a corner that may be the smallest angle (corner_angles), so
/// only those are measured. When not, `min_deg` gets min_angle_deg(a, b, c), from the same atan2 calls
/// (a flip that passes the test needs it next).
bool min_angle_below(Vec3 a, Vec3 b, Vec3 c, double threshold, double& min_deg) {
    double sine = 0, cosine = 0;
    if (smallest_corner(a, b, c, sine, cosine)) {
        // The other corners' angles are larger (rounding keeps their order): only this one counts.
        // Most candidates are far below the threshold, told without atan2: tan θ < T ≤ tan T.
        const double t = threshold * (kPi / 180);
        if (cosine > 0 && sine < cosine * t * (1 - 1e-8)) return true;
        const double angle = std::atan2(sine, cosine);
        if (angle * 180 / kPi < threshold) return true;
        min_deg = angle * 57.29577951308232;  // as min_angle_deg
        return false;
    }
    CornerAngles k;
    if (!corner_angles(a, b, c, k)) return true;  // min_angle_deg gives 0
    double smallest = 180;
    for (int j = 0; j < 3; ++j) {
        if (!k.may_be_smallest[j]) continue;
        const double angle = std::atan2(k.sine[j], k.cosine[j]);
        if (angle * 180 / kPi < threshold) return true;
        smallest = std::min(smallest, angle * 57.29577951308232);  // as min_angle_deg
    }
    min_deg = smallest;
    return false;
}

bool is_degenerate(Vec3 a, Vec3 b, Vec3 c) {
    const double longest = std::max({squared_norm(b - a), squared_norm(c - b), squared_norm(a - c)});
    return !(norm(cross(b - a, c - a)) > kDegenerateShape * longest);
}

Vec3 triangle_normal(Vec3 a, Vec3 b, Vec3 c) { return normalized(cross(b - a, c - a)); }

enum class FlipGeometry { Ok, Creased, Degenerate, Folded };

/// Bounds on tan T for an angle T in [0, 60.01°] (radians), from the alternating Taylor series of
/// sin and cos (T − T³/6 ≤ sin T ≤ T − T³/6 + T⁵/120, 1 − T²/2 + T⁴/24 − T⁶/720 ≤ cos T ≤
/// 1 − T²/2 + T⁴/24): within 3e-4 of it, without a call to tan.
struct TangentBounds {
    double low, high;
    explicit TangentBounds(double t) {
        const double t2 = t * t;
        const double sin_low = t * (1 - t2 / 6), sin_high = t * (1 - t2 / 6 + t2 * t2 / 120);
        const double cos_high = 1 - t2 / 2 + t2 * t2 / 24, cos_low = cos_high - t2 * t2 * t2 / 720;
        low = sin_low / cos_high;
        high = sin_high / cos_low;
    }
};

/// How the smallest angle of a triangle compares with a threshold, where that is told without atan2.
enum class AngleVersus { Below, NotBelow, Unsure };

/// The smallest angle θ of (a, b, c) against a threshold T in (0°, 60.01°] with tan T in `tan`:
/// Below or NotBelow where the smallest corner (smallest_corner, whose |u x v| and u . v are left in
/// `sine`, `cosine`) has tan θ = sine / cosine below tan.low or above tan.high by more than 1e-8 of
/// them, or θ ≥ 90°. θ is then off T by 1e-8 sin T cos T at least, far beyond the rounding of atan2,
/// of the bounds and of the conversion to degrees: what min_angle_below(T) would say.
AngleVersus compare_min_angle(Vec3 a, Vec3 b, Vec3 c, const TangentBounds& tan, double& sine,
                              double& cosine) {
    if (!smallest_corner(a, b, c, sine, cosine)) return AngleVersus::Unsure;
    if (cosine <= 0) return AngleVersus::NotBelow;
    if (sine < cosine * tan.low * (1 - 1e-8)) return AngleVersus::Below;
    if (sine > cosine * tan.high * (1 + 1e-8)) return AngleVersus::NotBelow;
    return AngleVersus::Unsure;
}

/// Whether the quad a-d-b-c, split now by a-b into (a,b,c), (b,a,d), may be split by c-d into
/// (a,d,c), (d,b,c) instead. `judge_new`: the current split has a sliver and the new one is better
/// shaped (see below).
FlipGeometry flip_geometry(Vec3 pa, Vec3 pb, Vec3 pc, Vec3 pd, double cos_max_dihedral, bool judge_new) {
    if (is_degenerate(pa, pd, pc) || is_degenerate(pd, pb, pc)) return FlipGeometry::Degenerate;
    const Vec3 old1 = cross(pb - pa, pc - pa), old2 = cross(pa - pb, pd - pb);  // twice the area vectors
    const Vec3 new1 = cross(pd - pa, pc - pa), new2 = cross(pb - pd, pc - pd);
    // The flip must not change the shape: only two nearly coplanar faces are flipped (§2.3 improves
    // the faces, it does not remesh the surface across a crease). But a sliver's normal is noise
    // (lift a vertex lying near the opposite edge by a hair and it turns by any angle), so when the
    // current split has such a face, the new split, if better shaped, judges the coplanarity of
    // the four points instead.
    const double cos_dihedral =
        judge_new ? dot(normalized(new1), normalized(new2)) : dot(normalized(old1), normalized(old2));
    if (cos_dihedral < cos_max_dihedral) return FlipGeometry::Creased;
    // A non-convex quad split the other way folds one face back over the other. The quad's vector
    // area (the same for both splits) is the area-weighted mean of the old normals.
    const Vec3 quad = normalized(old1 + old2);
    if (dot(normalized(new1), quad) < kMinNormalAgreement ||
        dot(normalized(new2), quad) < kMinNormalAgreement)
        return FlipGeometry::Folded;
    return FlipGeometry::Ok;
}

bool contains(const Triangle& t, Index v) { return t[0] == v || t[1] == v || t[2] == v; }

/// The vertex of t that is neither u nor v.
Index third_vertex(const Triangle& t, Index u, Index v) {
    for (Index w : t)
        if (w != u && w != v) return w;
    return kInvalidIndex;
}

/// True when t traverses the edge u -> v (rather than v -> u).
bool traverses(const Triangle& t, Index u, Index v) {
    for (int j = 0; j < 3; ++j)
        if (t[j] == u && t[(j + 1) % 3] == v) return true;
    return false;
}

/// The cleaner's working state: the band of faces it may touch and the counts for the report.
/// Chains directed edges (a, b, face) into one closed cycle from the first edge's start: `cycle`
/// gets the vertices in order, `faces_on` the face of each edge (cycle[i], cycle[i+1]). False when
/// the chain breaks (a border, or an inconsistently oriented face), does not close after every edge,
/// or passes a vertex twice (two discs touching, not one).
bool simple_cycle_of(const std::vector<std::array<Index, 3>>& edges, std::vector<Index>& cycle,
                     std::vector<Index>& faces_on) {
    cycle.clear();
    faces_on.clear();
    Index at = edges.front()[0];
    for (std::size_t step = 0; step < edges.size(); ++step) {
        const auto it = std::find_if(edges.begin(), edges.end(), [&](const auto& e) { return e[0] == at; });
        if (it == edges.end()) return false;
        cycle.push_back(at);
        faces_on.push_back((*it)[2]);
        at = (*it)[1];
    }
    if (at != cycle.front()) return false;
    std::vector<Index> sorted = cycle;
    std::sort(sorted.begin(), sorted.end());
    return std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end();
}

class SeamCleaner {
public:
    /// `band`: the alive seam faces, ascending (seam_faces_of).
    SeamCleaner(ZipMesh& mesh, const SeamCleaningParams& params, double spacing, double epsilon,
                bool final_pass, MeshFaceGrid* near, std::vector<Index> band)
        : mesh_(mesh),
          final_pass_(final_pass),
          params_(params),
          spacing_(spacing),
          tiny_length_(kTinyEdgeFraction * spacing),
          max_sample_offset_(params.remove_redundant_samples && epsilon > 0 && std::isfinite(epsilon)
                                 ? kMaxRemovedSampleOffset * epsilon
                                 : 0),
          cluster_length_(std::isfinite(epsilon) ? std::max(tiny_length_, kClusterEdgeFraction * epsilon)
                                                 : 0),
          cluster_offset_(std::isfinite(epsilon) ? kMaxRemovedSampleOffset * epsilon : 0),
          cos_max_dihedral_(std::cos(params.max_flip_dihedral_deg * kPi / 180)) {
        if (!near) near = &own_near_.emplace(mesh_, 2 * spacing_);
        near_ = near;
        changed_.assign(mesh_.vertex_count(), 0);
        band_ = std::move(band);
        // Per-face arrays from the band's first face on (the seam faces are the newest, and the
        // mesh's dead faces before them are most of its face ids). They grow with every face made
        // (thousands): room for as many faces again is reserved (untouched memory costs nothing), so
        // that they are not copied when they grow.
        first_band_face_ = band_.empty() ? static_cast<Index>(mesh_.face_count()) : band_.front();
        const std::size_t per_face = mesh_.face_count() - first_band_face_;
        min_angle_.reserve(2 * per_face);
        min_angle_.assign(per_face, kUnknownAngle);
        for (auto& v : nothing_at_) {
            v.reserve(2 * per_face);
            v.assign(per_face, kNever);
        }
        flip_failed_.reserve(2 * per_face);
        flip_failed_.assign(per_face, kNoFailedFlips);
        if (final_pass_) keep_band_around_bad_faces();
        // The one ring of non-seam faces around the band as found: the only faces outside it that a
        // flip may consume. Faces made by cleaning are seam faces, so without this fixed ring a
        // chain of flips could walk out into the untouched scan. It is found from the band's
        // vertices, each once: a non-seam face of v is on the ring when a band face of v has one of
        // its other corners too (the two then share that edge).
        ring_.assign(mesh_.face_count(), 0);
        constexpr std::uint8_t kInBand = 2;  // while the ring is found: a face of band_ (a seam face)
        for (Index f : band_) ring_[f] = kInBand;
        std::vector<std::uint8_t> visited(mesh_.vertex_count(), 0);
        for (Index f : band_)
            for (Index v : mesh_.triangles[f]) {
                if (visited[v]) continue;
                visited[v] = 1;
                // Every plan walks the fans of the band's vertices, and the stages before leave
                // thousands of dead faces in them: they go first (the alive faces keep their order).
                FaceList& fan = mesh_.vertex_faces[v];
                fan.erase_if([&](Index g) { return !mesh_.face_alive[g]; });
                for (Index g : fan) {
                    if (mesh_.face_seam[g]) continue;
                    const Triangle& tg = mesh_.triangles[g];
                    for (Index h : fan) {
                        if (ring_[h] != kInBand) continue;
                        const Triangle& th = mesh_.triangles[h];
                        if (std::any_of(tg.begin(), tg.end(),
                                        [&](Index w) { return w != v && contains(th, w); })) {
                            ring_[g] = 1;
                            break;
                        }
                    }
                }
            }
        for (Index f : band_) ring_[f] = 0;
        for (Index f : band_)
            if (is_bad(f)) bad_.push_back(f);
    }

    std::size_t band_size() const { return band_.size(); }
    std::size_t flips() const { return flips_; }
    std::size_t collapses() const { return collapses_; }
    std::size_t samples_removed() const { return samples_removed_; }

    void run() {
        // Tiny edges first: the slivers they make cannot be flipped into anything good, and
        // removing the vertex is what the clipping would have done had it snapped. Then flips, which
        // handle bad diagonals and caps without touching vertices. What is still bad after that may
        // be fixed by removing one of its made vertices if the neighbourhood gets better.
        for (int round = 0; round < kMaxRounds; ++round) {
            std::size_t done = collapse_tiny_edges();
            done += flip_to_fixpoint();
            done += collapse_for_quality(false);
            // Last, and only where no made vertex could go: a redundant input sample.
            if (done == 0 && max_sample_offset_ > 0) done += collapse_for_quality(true);
            // Then, in the final pass only, the stars that no collapse could simplify, triangulated
            // anew without the vertex. Before untangling they change the seam it is given, and on the
            // ten bunny scans it then left more crossings and seam gaps (209 CGAL pairs instead of
            // 203, 108 gap edges instead of 105).
            if (final_pass_ && done == 0) done += remove_vertices_for_quality(false);
            if (final_pass_ && done == 0 && max_sample_offset_ > 0) done += remove_vertices_for_quality(true);
            // Last, a border vertex that sticks out of the border by a hair, with its fan.
            if (final_pass_ && done == 0) done += remove_border_fans_for_quality();
            if (final_pass_ && done == 0) done += remove_lone_made_vertices();
            if (done == 0) break;
        }
    }

private:
    /// The final pass only works where a seam face is still bad: on the seam faces within two
    /// vertex rings of one (the rest of the band was settled by the cleaning before untangling).
    void keep_band_around_bad_faces() {
        std::vector<std::uint8_t> near(mesh_.vertex_count(), 0);
        std::vector<Index> ring;
        for (Index f : band_)
            if (is_bad(f))
                for (Index v : mesh_.triangles[f]) near[v] = 1;
        for (Index f : band_)
            if (is_bad(f))
                for (Index v : mesh_.triangles[f])
                    mesh_.for_each_face_of_vertex(v, [&](Index g) {
                        for (Index w : mesh_.triangles[g]) ring.push_back(w);
                    });
        for (Index w : ring) near[w] = 1;
        std::erase_if(band_, [&](Index f) {
            const Triangle& t = mesh_.triangles[f];
            return !near[t[0]] && !near[t[1]] && !near[t[2]];
        });
    }

    bool in_band(Index f) const { return mesh_.face_alive[f] && mesh_.face_seam[f]; }

    // A face's vertices never move here (a collapse keeps the kept end where it is), so its minimum
    // angle is computed once per face id. min_angle_deg of a rotation of the corners is the same
    // number (the same atan2 calls), so the cache also serves (b, a, d) for a face (a, d, b).
    double face_min_angle(Index f) const {
        if (f < first_band_face_) {  // a face outside the band (a flip's or a sample's): not cached
            const Triangle& t = mesh_.triangles[f];
            return min_angle_deg(mesh_.positions[t[0]], mesh_.positions[t[1]], mesh_.positions[t[2]]);
        }
        double& a = min_angle_[f - first_band_face_];
        if (std::isnan(a)) {
            const Triangle& t = mesh_.triangles[f];
            a = min_angle_deg(mesh_.positions[t[0]], mesh_.positions[t[1]], mesh_.positions[t[2]]);
        }
        return a;
    }
    bool is_bad(Index f) const { return face_min_angle(f) < params_.min_angle_deg; }

    /// Drops faces that died from the band list (between passes, never during one).
    void compact_band() {
        if (!removed_since_compact_) return;  // a pass that changed nothing leaves nothing to drop
        removed_since_compact_ = false;
        band_.erase(std::remove_if(band_.begin(), band_.end(), [&](Index f) { return !in_band(f); }),
                    band_.end());
        std::erase_if(bad_, [&](Index f) { return !in_band(f); });
    }

    Index replace_face(Triangle t, Index scan, double min_angle = kUnknownAngle) {
        const Index f = mesh_.add_face(t, scan, true);
        band_.push_back(f);
        min_angle_.push_back(min_angle);
        if (is_bad(f)) bad_.push_back(f);
        for (auto& v : nothing_at_) v.push_back(kNever);
        flip_failed_.push_back(kNoFailedFlips);
        touch(t);
        return f;
    }

    /// Removes f and drops it from its corners' fans at once (the alive faces keep their order):
    /// every plan walks the fans around a face, and each flip or collapse would leave dead faces in
    /// them. Nothing here restores a removed face.
    void remove_face(Index f) {
        mesh_.remove_face(f);
        removed_since_compact_ = true;
        for (Index v : mesh_.triangles[f]) mesh_.vertex_faces[v].erase(f);
        touch(mesh_.triangles[f]);
    }

    // --- what is known not to change ------------------------------------------------------------
    //
    // Every plan below (flip of an edge of f, collapse of an edge of f) reads only static data
    // (positions, face_seam, ring_, the triangles of face ids) and the alive faces around f's three
    // corners: the faces of f's edges, the other diagonal's faces (around f's third corner), the
    // fans and neighbours of the ends of f's edges. So a face for which a kind of plan found
    // nothing finds nothing again as long as no alive face around its corners came or went. The
    // passes still walk the band in the same order and apply the same operations; they only skip
    // the evaluations whose answer is known to be "nothing", so the result is unchanged.

    enum Kind {
        kFlipInside,
        kFlipOutside,
        kCollapseTiny,
        kCollapseQuality,
        kRemoveSample,
        kStarMade,
        kStarSample,
        kKinds
    };

    /// Marks the corners of a face that came or went.
    void touch(const Triangle& t) {
        ++clock_;
        for (Index v : t) changed_[v] = clock_;
    }
    /// True when a plan of this kind found nothing for f and nothing around f changed since.
    bool known_nothing(Kind kind, Index f) const {
        const std::uint32_t at = nothing_at_[kind][f - first_band_face_];
        if (at == kNever) return false;
        if (at == kForever) return true;
        const Triangle& t = mesh_.triangles[f];
        return changed_[t[0]] <= at && changed_[t[1]] <= at && changed_[t[2]] <= at;
    }
    void found_nothing(Kind kind, Index f) { nothing_at_[kind][f - first_band_face_] = clock_; }
    /// A plan of this kind finds nothing for f whatever changes around it.
    void never_anything(Kind kind, Index f) { nothing_at_[kind][f - first_band_face_] = kForever; }

    // --- flips ---------------------------------------------------------------------------------

    struct FlipPlan {
        Index f = kInvalidIndex, g = kInvalidIndex;
        Triangle t1{}, t2{};
        double gain = 0;            ///< new min angle − old min angle, degrees
        double min1 = 0, min2 = 0;  ///< the minimum angles of t1 and t2
    };

    /// The flip of edge (t[j], t[j+1]) of face f, if it is allowed and raises the pair's minimum
    /// angle. `allow_outside` lets the other face be a non-seam face (only for a bad seam face).
    bool plan_flip(Index f, int j, bool allow_outside, FlipPlan& plan) const {
        // Known to fail while the face it failed with is alive: that face still has the edge, so
        // it is still the other face of the edge (or the edge has more than two, and fails anyway).
        const Index failed_with = flip_failed_[f - first_band_face_][j];
        if (failed_with != kInvalidIndex && mesh_.face_alive[failed_with]) return false;
        const Triangle& tf = mesh_.triangles[f];
        const Index a = tf[j], b = tf[(j + 1) % 3], c = tf[(j + 2) % 3];
        // A border edge (one face) is never flipped: that would change the boundary. An edge with
        // more than two faces is not ours to repair.
        // mesh_.edge_faces(a, b) without the vector: its size and first two faces.
        std::size_t count = 0;
        Index faces[2] = {kInvalidIndex, kInvalidIndex};
        mesh_.for_each_face_of_vertex(a, [&](Index h) {
            if (contains(mesh_.triangles[h], b)) {
                if (count < 2) faces[count] = h;
                ++count;
            }
        });
        if (count != 2) return false;
        const Index g = faces[0] == f ? faces[1] : faces[0];
        if (!mesh_.face_seam[g]) {
            const bool on_ring = g < ring_.size() && ring_[g];
            if (!on_ring) flip_fails(f, j, g);  // in either kind of pass
            if (!on_ring || !allow_outside) return false;
        }
        const Triangle& tg = mesh_.triangles[g];
        const Index d = third_vertex(tg, a, b);
        // Inconsistent orientation: leave it alone.
        if (!traverses(tg, b, a) || d == c) {
            flip_fails(f, j, g);
            return false;
        }

        const Vec3 pa = mesh_.positions[a], pb = mesh_.positions[b], pc = mesh_.positions[c],
                   pd = mesh_.positions[d];
        const Triangle t1{a, d, c}, t2{d, b, c};
        // (a, b, c) is a rotation of f and (b, a, d) of g (g traverses b -> a).
        const double old_min = std::min(face_min_angle(f), face_min_angle(g));
        // The gain test first (a flip needs both it, a new diagonal and an Ok geometry, and the tests
        // only read the mesh): most candidates fail it at their first small corner.
        const double needed = old_min + kMinGainDeg;
        // Most new faces are told below or above the needed angle by bounds on its tangent, and
        // the atan2 of their angles waits until the flip passed every other test.
        const TangentBounds tan_needed(needed * (kPi / 180));
        double s1 = 0, c1 = 0, s2 = 0, c2 = 0;
        // (The second face is not looked at when the first one is below: the flip fails either way.)
        const AngleVersus v1 = compare_min_angle(pa, pd, pc, tan_needed, s1, c1);
        const AngleVersus v2 =
            v1 == AngleVersus::Below ? AngleVersus::Below : compare_min_angle(pd, pb, pc, tan_needed, s2, c2);
        double min1 = 0, min2 = 0;
        const bool measured = v1 == AngleVersus::Unsure || v2 == AngleVersus::Unsure;
        bool below = v1 == AngleVersus::Below || v2 == AngleVersus::Below;
        if (!below && measured)
            below = min_angle_below(pa, pd, pc, needed, min1) || min_angle_below(pd, pb, pc, needed, min2);
        if (below) {
            // The same test of the same quad from g's side (its edge b -> a) gives the same answer:
            // the two new faces are rotations of these two, with the same corners, and old_min is
            // symmetric.
            flip_fails(f, j, g);
            int k = 0;
            while (tg[k] != b) ++k;
            flip_fails(g, k, f);
            return false;
        }
        if (mesh_.edge_face_count(c, d) != 0) return false;  // the new diagonal exists
        // Both new faces reach the needed angle (which is above old_min), so the new split is the
        // better shaped one.
        if (flip_geometry(pa, pb, pc, pd, cos_max_dihedral_, old_min < kSliverNormalDeg) !=
            FlipGeometry::Ok) {
            flip_fails(f, j, g);  // (the geometry is judged from f's side: its rounding is not symmetric)
            return false;
        }
        if (!measured) {  // as min_angle_below gives them
            min1 = std::atan2(s1, c1) * 57.29577951308232;
            min2 = std::atan2(s2, c2) * 57.29577951308232;
        }
        const double new_min = std::min(min1, min2);
        if (new_min < needed) {
            flip_fails(f, j, g);
            return false;
        }
        if (final_pass_ && new_faces_cross(std::vector<Triangle>{t1, t2}, std::vector<Index>{f, g}))
            return false;
        plan = {f, g, t1, t2, new_min - old_min, min1, min2};
        return true;
    }

    /// The flip of edge j of f with the face g across it fails by the geometry of their quad alone
    /// (the gain, the new faces' angles, the crease and fold tests read only positions and the
    /// faces' fixed minimum angles) or by what g is (outside the band and its ring, or oriented the
    /// other way): plan_flip says so at once while g is alive.
    void flip_fails(Index f, int j, Index g) const {
        if (f >= first_band_face_) flip_failed_[f - first_band_face_][j] = g;
    }

    void apply_flip(const FlipPlan& p) {
        const Index scan_f = mesh_.face_scan[p.f], scan_g = mesh_.face_scan[p.g];
        remove_face(p.f);
        remove_face(p.g);
        replace_face(p.t1, scan_f, p.min1);
        replace_face(p.t2, scan_g, p.min2);
        ++flips_;
    }

    /// One pass over the band: each face takes its best improving flip. Only faces with an id from
    /// `first_face` on are looked at: a pair that did not improve before still does not unless one of
    /// its faces is new (the criterion is symmetric), and face ids only grow. Returns the flips made.
    std::size_t flip_pass(bool allow_outside, Index first_face) {
        std::size_t done = 0;
        // Only bad faces flip outside the band. Both lists are in ascending face id order.
        const std::vector<Index>& faces = allow_outside ? bad_ : band_;
        const std::size_t n = faces.size();  // faces made during the pass wait for the next one
        const auto first = std::lower_bound(faces.begin(), faces.end(), first_face) - faces.begin();
        for (auto i = static_cast<std::size_t>(first); i < n; ++i) {
            const Index f = faces[i];
            if (!in_band(f)) continue;
            const Kind kind = allow_outside ? kFlipOutside : kFlipInside;
            if (known_nothing(kind, f)) continue;
            FlipPlan best, plan;
            for (int j = 0; j < 3; ++j)
                if (plan_flip(f, j, allow_outside, plan) && plan.gain > best.gain) best = plan;
            if (best.f == kInvalidIndex) {
                found_nothing(kind, f);
                continue;
            }
            apply_flip(best);
            ++done;
        }
        compact_band();
        return done;
    }

    Index next_face_id() const { return static_cast<Index>(mesh_.face_count()); }

    /// Passes inside the band until no flip improves, looking first at the faces from `first_face`
    /// on and then only at the ones each pass made. Returns the flips made.
    std::size_t flip_band_to_fixpoint(Index first_face) {
        std::size_t done = 0;
        for (int pass = 0; pass < kMaxFlipPasses; ++pass) {
            const Index next = next_face_id();
            const std::size_t n = flip_pass(false, first_face);
            first_face = next;
            done += n;
            if (n == 0) break;
        }
        return done;
    }

    /// Flips inside the band first; only the faces still bad then flip with a neighbour outside
    /// the band (which becomes a seam face), and the band is settled again after each such pass.
    std::size_t flip_to_fixpoint() {
        std::size_t done = flip_band_to_fixpoint(0);
        for (int pass = 0; pass < kMaxFlipPasses; ++pass) {
            const Index next = next_face_id();
            const std::size_t n = flip_pass(true, 0);
            if (n == 0) break;
            done += n + flip_band_to_fixpoint(next);
        }
        return done;
    }

    // --- collapses -----------------------------------------------------------------------------

    struct CollapsePlan {
        Index removed = kInvalidIndex, kept = kInvalidIndex;
        std::vector<Index> old_faces;                       ///< every alive face of `removed`
        std::vector<std::pair<Triangle, Index>> new_faces;  ///< with the scan of the face replaced
        double new_min = 0, old_min = 0;
    };

    /// The neighbours of v (the other vertices of its alive faces), sorted, unique. Returns the border
    /// edges at v (edges of v's faces that only one face has): the neighbours that one face of v has,
    /// i.e. that are listed once before the duplicates go (a face holds a vertex once).
    std::size_t neighbours(Index v, std::vector<Index>& out) const {
        out.clear();
        mesh_.for_each_face_of_vertex(v, [&](Index f) {
            for (Index w : mesh_.triangles[f])
                if (w != v) out.push_back(w);
        });
        std::sort(out.begin(), out.end());
        std::size_t border_edges = 0;
        for (std::size_t i = 0; i < out.size();) {
            std::size_t j = i + 1;
            while (j < out.size() && out[j] == out[i]) ++j;
            border_edges += j - i == 1;
            i = j;
        }
        out.erase(std::unique(out.begin(), out.end()), out.end());
        return border_edges;
    }

    /// Merging `removed` into `kept` along their edge, if that is allowed. An input sample is only
    /// removed with `allow_sample`, and then only when it is redundant (sample_removal_fits).
    bool plan_collapse(Index removed, Index kept, bool allow_sample, CollapsePlan& plan) const {
        const bool sample = mesh_.vertex_original[removed] != 0;
        if (sample && !allow_sample) return false;
        // Scratch buffers (plans are made by the thousand): the mesh does not change during one.
        std::vector<Index>& old_faces = scratch_old_;
        old_faces.clear();
        bool all_seam = true;
        mesh_.for_each_face_of_vertex(removed, [&](Index f) {
            old_faces.push_back(f);
            all_seam = all_seam && mesh_.face_seam[f];
        });
        // Every face the collapse of a made vertex changes must be in the band. A redundant sample's
        // fan may reach into its scan's untouched faces (a border sample of one scan stitched into
        // the other's faces is a corner of both): those faces are remade too, as seam faces.
        if (!all_seam && !sample) return false;
        std::vector<Index>& edge = scratch_edge_;  // mesh_.edge_faces(removed, kept)
        edge.clear();
        mesh_.for_each_face_of_vertex(removed, [&](Index f) {
            if (contains(mesh_.triangles[f], kept)) edge.push_back(f);
        });
        if (edge.empty() || edge.size() > 2) return false;
        if (old_faces.size() <= edge.size()) return false;  // the fan would vanish entirely

        // Border rules: a border vertex may only slide along its own border (a border edge), and
        // only when it is a plain border vertex (one fan, two border edges); an interior edge
        // between a border vertex and anything would pinch the boundary.
        // (neighbours(removed) and its border edges, with the removed end's neighbours marked by a
        // stamp so that the link condition below needs no sorted lists: plans come by the ten
        // thousand.)
        const bool border_edge = edge.size() == 1;
        if (link_stamp_.empty()) {
            link_stamp_.assign(mesh_.vertex_count(), 0);
            link_count_.assign(mesh_.vertex_count(), 0);
        }
        const std::uint32_t stamp = ++link_clock_;
        std::vector<Index>& nr = scratch_nr_;
        nr.clear();
        for (Index f : old_faces)
            for (Index w : mesh_.triangles[f]) {
                if (w == removed) continue;
                if (link_stamp_[w] != stamp) {
                    link_stamp_[w] = stamp;
                    link_count_[w] = 0;
                    nr.push_back(w);
                }
                ++link_count_[w];
            }
        // The edges at `removed` that one of its faces has.
        const auto removed_border_edges =
            std::count_if(nr.begin(), nr.end(), [&](Index w) { return link_count_[w] == 1; });
        if (border_edge ? removed_border_edges != 2 : removed_border_edges != 0) return false;

        // Link condition: the two ends share exactly the vertices opposite the edge, else the
        // collapse would make an edge with three faces or a duplicate face.
        Index opposite[2];
        for (std::size_t k = 0; k < edge.size(); ++k)
            opposite[k] = third_vertex(mesh_.triangles[edge[k]], removed, kept);
        if (edge.size() == 2 && opposite[1] < opposite[0]) std::swap(opposite[0], opposite[1]);
        // The common neighbours, each counted once (its stamp moves on when it is met).
        const std::uint32_t met = ++link_clock_;
        std::size_t common_count = 0;
        Index common[2] = {kInvalidIndex, kInvalidIndex};
        mesh_.for_each_face_of_vertex(kept, [&](Index f) {
            for (Index w : mesh_.triangles[f]) {
                if (w == kept || link_stamp_[w] != stamp) continue;
                link_stamp_[w] = met;
                if (common_count < 2) common[common_count] = w;
                ++common_count;
            }
        });
        if (common_count != edge.size()) return false;
        if (common_count == 2 && common[1] < common[0]) std::swap(common[0], common[1]);
        if (!std::equal(common, common + common_count, opposite)) return false;

        plan.removed = removed;
        plan.kept = kept;
        plan.old_min = 180;
        plan.new_min = 180;
        plan.new_faces.clear();
        const Vec3 pk = mesh_.positions[kept];
        // A degenerate old face has no normal to keep; the fan's area-weighted normal stands in.
        Vec3 fan_normal{};
        for (Index f : old_faces) {
            const Triangle& t = mesh_.triangles[f];
            fan_normal += cross(mesh_.positions[t[1]] - mesh_.positions[t[0]],
                                mesh_.positions[t[2]] - mesh_.positions[t[0]]);
        }
        fan_normal = normalized(fan_normal);
        for (Index f : old_faces) {
            const Triangle& t = mesh_.triangles[f];
            plan.old_min = std::min(plan.old_min, face_min_angle(f));
            if (contains(t, kept)) continue;  // the faces on the edge disappear
            Triangle nt = t;
            for (Index& w : nt)
                if (w == removed) w = kept;
            const Vec3 p0 = nt[0] == kept ? pk : mesh_.positions[nt[0]];
            const Vec3 p1 = nt[1] == kept ? pk : mesh_.positions[nt[1]];
            const Vec3 p2 = nt[2] == kept ? pk : mesh_.positions[nt[2]];
            if (is_degenerate(p0, p1, p2)) return false;
            // A bad face's normal is noise too when a sample is removed (the stricter test of
            // sample_removal_fits judges it by the fan's).
            Vec3 old_normal = sample && is_bad(f) ? fan_normal : mesh_.face_normal(f);
            if (squared_norm(old_normal) == 0) old_normal = fan_normal;
            if (dot(triangle_normal(p0, p1, p2), old_normal) < kMinNormalAgreement) return false;
            plan.new_min = std::min(plan.new_min, min_angle_deg(p0, p1, p2));
            plan.new_faces.emplace_back(nt, mesh_.face_scan[f]);
        }
        plan.old_faces = old_faces;
        return !sample || sample_removal_fits(plan, fan_normal);
    }

    /// Whether the new faces of a collapse plan cross the mesh: for a removed sample always checked
    /// (sample_removal_fits' last rule), for a made vertex in the final pass. plan_collapse leaves
    /// this, the costly check, to the caller, for the plan it would pick.
    bool collapse_crosses(const CollapsePlan& plan) const {
        if (mesh_.vertex_original[plan.removed]) {
            std::vector<Triangle>& tris = scratch_tris_;
            tris.clear();
            for (const auto& [t, scan] : plan.new_faces) tris.push_back(t);
            return crosses_near(
                tris, [&](Index g) { return contains(mesh_.triangles[g], plan.removed); },
                [&](const Triangle& t, const Triangle& g) { return triangles_cross(mesh_, t, g); });
        }
        return final_pass_ && new_faces_cross(plan.new_faces, plan.old_faces);
    }

    /// The stricter rules for removing an input sample: its surface must stay where it was (the new
    /// faces pass within max_sample_offset_ of it and turn little) and the new faces must cross
    /// nothing (collapse_crosses, checked by the caller). Only an interior sample is removed (a border
    /// sample shapes the seam's boundary).
    bool sample_removal_fits(const CollapsePlan& plan, Vec3 fan_normal) const {
        if (plan.new_faces.size() + 2 != plan.old_faces.size()) return false;  // not interior
        if (plan.new_min < plan.old_min + kMinGainDeg) return false;           // it is only done for quality
        const Vec3 p = mesh_.positions[plan.removed];
        double nearest = std::numeric_limits<double>::infinity();
        std::size_t k = 0;
        for (Index f : plan.old_faces) {
            const Triangle& t = mesh_.triangles[f];
            if (contains(t, plan.kept)) continue;
            const Triangle& nt = plan.new_faces[k++].first;
            const Vec3 a = mesh_.positions[nt[0]], b = mesh_.positions[nt[1]], c = mesh_.positions[nt[2]];
            const Vec3 old_normal = is_bad(f) ? fan_normal : mesh_.face_normal(f);
            if (dot(triangle_normal(a, b, c), old_normal) < kMinSampleNormalAgreement) return false;
            nearest = std::min(nearest, spatial::closest_point_on_triangle(p, a, b, c).squared_distance);
        }
        return nearest <= max_sample_offset_ * max_sample_offset_;
    }

    /// The candidate collapses of one face: its edges' allowed directions (at most two each), in the
    /// order planned. The plans are kept from face to face, so that their buffers are reused (plans
    /// are made by the ten thousand; allocating each one's faces cost more than planning them).
    struct CollapseCandidates {
        static constexpr std::size_t kMax = 6;
        std::vector<CollapsePlan> plans;  ///< the first `count` are this face's
        std::size_t count = 0;
    };

    /// The allowed directions of edge (u, v), u -> v first, appended to `out` as plans whose
    /// crossings are not checked yet (pick_uncrossed does); with `need_gain`, only a direction that
    /// raises the minimum angle around the removed vertex counts.
    void edge_collapse_candidates(Index u, Index v, bool need_gain, bool allow_sample,
                                  CollapseCandidates& out) const {
        for (auto [removed, kept] : {std::pair{u, v}, std::pair{v, u}}) {
            // A pass that may remove samples only looks at them (the made vertices had their turn).
            if (allow_sample && !mesh_.vertex_original[removed]) continue;
            if (out.count == out.plans.size()) out.plans.emplace_back();
            CollapsePlan& candidate = out.plans[out.count];
            if (!plan_collapse(removed, kept, allow_sample, candidate)) continue;
            if (need_gain && candidate.new_min < candidate.old_min + kMinGainDeg) continue;
            ++out.count;
        }
    }

    /// Of `candidates` (in the order they were planned), the first of those with the largest new
    /// minimum angle whose new faces cross nothing: the one that checking every candidate's crossings
    /// and keeping the first best would pick, with the crossing checks made for as few as that needs.
    /// (nullptr when every candidate crosses.)
    const CollapsePlan* pick_uncrossed(const CollapseCandidates& candidates) const {
        std::array<bool, CollapseCandidates::kMax> crossed{};
        for (;;) {
            std::size_t best = candidates.count;
            for (std::size_t i = 0; i < candidates.count; ++i)
                if (!crossed[i] && (best == candidates.count ||
                                    candidates.plans[i].new_min > candidates.plans[best].new_min))
                    best = i;
            if (best == candidates.count) return nullptr;
            if (!collapse_crosses(candidates.plans[best])) return &candidates.plans[best];
            crossed[best] = true;
        }
    }

    void apply_collapse(const CollapsePlan& p) {
        for (Index f : p.old_faces) remove_face(f);
        for (const auto& [t, scan] : p.new_faces) replace_face(t, scan);
        if (mesh_.vertex_original[p.removed])
            ++samples_removed_;
        else
            ++collapses_;
    }

    /// Collapses every seam edge shorter than the tiny length that may be collapsed.
    std::size_t collapse_tiny_edges() {
        std::size_t done = 0;
        if (!(tiny_length_ > 0)) return 0;
        const std::size_t n = band_.size();
        for (std::size_t i = 0; i < n; ++i) {
            const Index f = band_[i];
            if (!in_band(f) || known_nothing(kCollapseTiny, f)) continue;
            // Shortest edge first: that is the one making the sliver.
            const Triangle t = mesh_.triangles[f];
            std::array<int, 3> order{0, 1, 2};
            std::array<double, 3> len{};
            for (int j = 0; j < 3; ++j)
                len[j] = distance(mesh_.positions[t[j]], mesh_.positions[t[(j + 1) % 3]]);
            std::sort(order.begin(), order.end(), [&](int x, int y) { return len[x] < len[y]; });
            if (len[order[0]] >= tiny_length_) {
                never_anything(kCollapseTiny, f);  // no tiny edge (a face's edges keep their length)
                continue;
            }
            bool collapsed = false;
            for (int j : order) {
                if (len[j] >= tiny_length_) break;
                // The better direction of the edge (the larger minimum angle of its new faces).
                CollapseCandidates& candidates = scratch_plans_;
                candidates.count = 0;
                edge_collapse_candidates(t[j], t[(j + 1) % 3], false, false, candidates);
                const CollapsePlan* plan = pick_uncrossed(candidates);
                if (!plan) continue;
                apply_collapse(*plan);
                ++done;
                collapsed = true;
                break;  // f is gone
            }
            if (!collapsed) found_nothing(kCollapseTiny, f);
        }
        compact_band();
        return done;
    }

    /// For a seam face still below the angle threshold, removes one of its made vertices when that
    /// raises the minimum angle around it (a needle whose short edge is not tiny, a cap on a border
    /// edge that no flip can reach); with `samples`, one of its redundant input samples instead.
    std::size_t collapse_for_quality(bool samples) {
        std::size_t done = 0;
        const Kind kind = samples ? kRemoveSample : kCollapseQuality;
        const std::size_t n = bad_.size();
        for (std::size_t i = 0; i < n; ++i) {
            const Index f = bad_[i];
            if (!in_band(f) || known_nothing(kind, f)) continue;
            const Triangle t = mesh_.triangles[f];
            // The best of the directions of its three edges.
            CollapseCandidates& candidates = scratch_plans_;
            candidates.count = 0;
            for (int j = 0; j < 3; ++j)
                edge_collapse_candidates(t[j], t[(j + 1) % 3], true, samples, candidates);
            const CollapsePlan* best = pick_uncrossed(candidates);
            if (!best) {
                found_nothing(kind, f);
                continue;
            }
            apply_collapse(*best);
            ++done;
        }
        compact_band();
        return done;
    }

    // --- removal of a vertex, its star triangulated anew ----------------------------------------
    //
    // A half-edge collapse is one triangulation of the removed vertex's star: the fan from the kept
    // end. Around a needle or a cap at the seam every such fan may fold a face or make another
    // sliver while a different triangulation of the same star polygon is well shaped. So, for a face
    // still bad after flips and collapses, one of its interior vertices may be removed and its star
    // polygon triangulated by the max-min angle triangulation (a dynamic programme over the polygon,
    // which has a handful of corners). The same rules hold as for a collapse: a made vertex, or a
    // redundant input sample under the stricter rules of sample_removal_fits; no face turns over,
    // the local minimum angle rises, and the new faces cross nothing. A face for which no star
    // plan was found is skipped like the other kinds while nothing around its corners changes (the
    // plan also reads edges between the link vertices and the faces nearby: a change there is only
    // seen once something around the face changes too; that can cost a repair, never validity).

    struct StarPlan {
        Index removed = kInvalidIndex;    ///< the vertex whose star is remade (kInvalidIndex: no plan)
        std::vector<Index> also_removed;  ///< for a cluster: the other made vertices removed with it
        std::vector<Index> old_faces;
        std::vector<std::pair<Triangle, Index>> new_faces;
        double old_min = 0, new_min = 0;
    };

    /// The link of v as one closed cycle, in the order v's faces traverse it, and for each link
    /// edge (cycle[i], cycle[i+1]) the face of v on it. False when v is on a border or its faces are
    /// not one disc around it.
    bool star_cycle(Index v, std::vector<Index>& cycle, std::vector<Index>& faces_on) const {
        std::vector<Index>& fan = scratch_old_;
        fan.clear();
        mesh_.for_each_face_of_vertex(v, [&](Index f) { fan.push_back(f); });
        if (fan.size() < 3) return false;
        // For each face (v, a, b): the link edge a -> b.
        std::vector<std::array<Index, 3>> edges;  // a, b, face
        for (Index f : fan) {
            const Triangle& t = mesh_.triangles[f];
            int k = 0;
            while (t[k] != v) ++k;
            edges.push_back({t[(k + 1) % 3], t[(k + 2) % 3], f});
        }
        return simple_cycle_of(edges, cycle, faces_on);
    }

    /// Removing v and triangulating its star polygon anew, if that is allowed and raises the minimum
    /// angle of the star.
    bool plan_star(Index v, StarPlan& plan) const {
        std::vector<Index> cycle, faces_on;
        if (!star_cycle(v, cycle, faces_on)) return false;
        plan.also_removed.clear();
        return plan_polygon(v, cycle, faces_on, faces_on, plan);
    }

    /// The max-min angle triangulation of the polygon `cycle` around the removed vertex v (and
    /// plan.also_removed), whose faces are `old_faces`; faces_on[i] is the old face on the polygon
    /// edge (cycle[i], cycle[i+1]). True when it is allowed and raises the minimum angle.
    bool plan_polygon(Index v, const std::vector<Index>& cycle, const std::vector<Index>& faces_on,
                      const std::vector<Index>& old_faces, StarPlan& plan) const {
        const bool sample = mesh_.vertex_original[v] != 0;
        const std::size_t k = cycle.size();
        constexpr std::size_t kMaxStar = 16;
        if (k > kMaxStar) return false;
        if (k == 3) {
            // The one new face would be (a copy of) a face already on the other side: the link
            // condition of a collapse.
            bool exists = false;
            mesh_.for_each_face_of_vertex(cycle[0], [&](Index f) {
                const Triangle& t = mesh_.triangles[f];
                exists = exists || (!contains(t, v) && contains(t, cycle[1]) && contains(t, cycle[2]));
            });
            if (exists) return false;
        }
        Vec3 fan_normal{};
        double old_min = 180;
        for (Index f : old_faces) {
            // A made vertex's faces are all in the band; a sample's may reach into its scan (as for a
            // collapse, those faces are remade as seam faces).
            if (!sample && !mesh_.face_seam[f]) return false;
            const Triangle& t = mesh_.triangles[f];
            fan_normal += cross(mesh_.positions[t[1]] - mesh_.positions[t[0]],
                                mesh_.positions[t[2]] - mesh_.positions[t[0]]);
            old_min = std::min(old_min, face_min_angle(f));
        }
        fan_normal = normalized(fan_normal);
        if (squared_norm(fan_normal) == 0) return false;
        const double min_agreement = sample ? kMinSampleNormalAgreement : kMinNormalAgreement;
        // The quality of triangle (cycle[i], cycle[m], cycle[j]), i < m < j, or -1 where it may not
        // be made: degenerate, or turned from the star's mean normal by more than a collapse may
        // turn a face (for a sample also from the good old faces on its link edges: the 30° rule of
        // sample_removal_fits); a diagonal that is already an edge of the mesh is never made.
        // (Comparing a made vertex's new faces with the old ones on the link edges too halves what
        // this step repairs on the bunny: around a needle those faces are creased by the noise.)
        const auto diagonal_free = [&](std::size_t i, std::size_t j) {
            return j == i + 1 || (i == 0 && j == k - 1) || mesh_.edge_face_count(cycle[i], cycle[j]) == 0;
        };
        const auto quality = [&](std::size_t i, std::size_t m, std::size_t j) {
            const Vec3 a = mesh_.positions[cycle[i]], b = mesh_.positions[cycle[m]],
                       c = mesh_.positions[cycle[j]];
            if (is_degenerate(a, b, c)) return -1.0;
            const Vec3 n = triangle_normal(a, b, c);
            if (dot(n, fan_normal) < min_agreement) return -1.0;
            for (const auto& [x, y] : {std::pair{i, m}, std::pair{m, j}, std::pair{i, j}}) {
                const bool link_edge = y == x + 1 || (x == 0 && y == k - 1);
                if (!sample || !link_edge) continue;
                const Index f = faces_on[y == x + 1 ? x : k - 1];
                if (!is_bad(f) && dot(n, mesh_.face_normal(f)) < min_agreement) return -1.0;
            }
            return min_angle_deg(a, b, c);
        };
        // best[i][j]: the max-min angle triangulation of the sub-polygon cycle[i..j] (its closing
        // edge i-j a diagonal or the link edge k-1 -> 0), -1 where there is none.
        std::vector<double> best(k * k, -1.0);
        std::vector<std::size_t> split(k * k, 0);
        for (std::size_t i = 0; i + 1 < k; ++i) best[i * k + i + 1] = 180;  // an edge: nothing to make
        for (std::size_t len = 2; len < k; ++len)
            for (std::size_t i = 0; i + len < k; ++i) {
                const std::size_t j = i + len;
                if (!diagonal_free(i, j)) continue;
                for (std::size_t m = i + 1; m < j; ++m) {
                    const double sub = std::min(best[i * k + m], best[m * k + j]);
                    if (!(sub > best[i * k + j])) continue;
                    const double q = quality(i, m, j);
                    if (std::min(sub, q) > best[i * k + j]) {
                        best[i * k + j] = std::min(sub, q);
                        split[i * k + j] = m;
                    }
                }
            }
        const double new_min = best[0 * k + k - 1];
        if (!(new_min >= old_min + kMinGainDeg)) return false;
        plan.removed = v;
        plan.old_faces = old_faces;
        plan.old_min = old_min;
        plan.new_min = new_min;
        plan.new_faces.clear();
        std::vector<std::pair<std::size_t, std::size_t>> todo{{0, k - 1}};
        while (!todo.empty()) {
            const auto [i, j] = todo.back();
            todo.pop_back();
            if (j <= i + 1) continue;
            const std::size_t m = split[i * k + j];
            // The new face takes the scan of the old face on its first link edge.
            const std::size_t on = m == i + 1 ? i : (j == m + 1 ? m : i);
            plan.new_faces.emplace_back(Triangle{cycle[i], cycle[m], cycle[j]},
                                        mesh_.face_scan[faces_on[on]]);
            todo.push_back({i, m});
            todo.push_back({m, j});
        }
        if (sample) {
            const Vec3 p = mesh_.positions[v];
            double nearest = std::numeric_limits<double>::infinity();
            for (const auto& [t, scan] : plan.new_faces)
                nearest = std::min(
                    nearest, spatial::closest_point_on_triangle(p, mesh_.positions[t[0]],
                                                                mesh_.positions[t[1]], mesh_.positions[t[2]])
                                 .squared_distance);
            if (!(nearest <= max_sample_offset_ * max_sample_offset_)) return false;
        }
        for (Index u : plan.also_removed) {
            // A cluster's made vertices too stay covered: the new faces pass near each of them.
            double nearest = std::numeric_limits<double>::infinity();
            for (const auto& [t, scan] : plan.new_faces)
                nearest = std::min(
                    nearest, spatial::closest_point_on_triangle(mesh_.positions[u], mesh_.positions[t[0]],
                                                                mesh_.positions[t[1]], mesh_.positions[t[2]])
                                 .squared_distance);
            if (!(nearest <= cluster_offset_ * cluster_offset_)) return false;
        }
        return !new_faces_cross(plan.new_faces, plan.old_faces);
    }

    /// Removing the made vertex v together with the made vertices joined to it by edges shorter
    /// than cluster_length_ (clipping's vertices where the two sheets cross, a few hundredths of ε
    /// apart), their common star triangulated anew. No single collapse or star removal opens such a
    /// cluster: each vertex of it is a corner of the others' slivers, so every collapse of one edge
    /// fails the link condition or leaves a sliver of the rest (three made vertices within 0.004 of
    /// each other on the fine/coarse pair, each pair of them joined).
    bool plan_cluster(Index v, StarPlan& plan) const {
        if (mesh_.vertex_original[v] != 0 || !(cluster_length_ > 0)) return false;
        constexpr std::size_t kMaxCluster = 4;
        std::vector<Index> cluster{v}, nv;
        for (std::size_t i = 0; i < cluster.size() && cluster.size() < kMaxCluster; ++i) {
            neighbours(cluster[i], nv);
            for (Index u : nv)
                if (mesh_.vertex_original[u] == 0 &&
                    distance(mesh_.positions[u], mesh_.positions[cluster[i]]) < cluster_length_ &&
                    std::find(cluster.begin(), cluster.end(), u) == cluster.end() &&
                    cluster.size() < kMaxCluster)
                    cluster.push_back(u);
        }
        if (cluster.size() < 2) return false;
        const auto in_cluster = [&](Index u) {
            return std::find(cluster.begin(), cluster.end(), u) != cluster.end();
        };
        std::vector<Index> old_faces;
        for (Index c : cluster)
            mesh_.for_each_face_of_vertex(c, [&](Index f) {
                if (std::find(old_faces.begin(), old_faces.end(), f) == old_faces.end())
                    old_faces.push_back(f);
            });
        // The polygon around the cluster: the edges of its faces with no end in it, in the order
        // the faces traverse them. It must be one simple cycle with every cluster vertex inside
        // (a triangulated disc with I inner vertices and B boundary edges has B + 2 I - 2 faces).
        std::vector<std::array<Index, 3>> edges;  // a, b, face
        for (Index f : old_faces) {
            const Triangle& t = mesh_.triangles[f];
            for (int j = 0; j < 3; ++j)
                if (!in_cluster(t[j]) && !in_cluster(t[(j + 1) % 3]))
                    edges.push_back({t[j], t[(j + 1) % 3], f});
        }
        if (edges.empty() || old_faces.size() + 2 != edges.size() + 2 * cluster.size()) return false;
        std::vector<Index> cycle, faces_on;
        if (!simple_cycle_of(edges, cycle, faces_on)) return false;
        plan.also_removed.assign(cluster.begin() + 1, cluster.end());
        return plan_polygon(v, cycle, faces_on, old_faces, plan);
    }

    /// Whether one of `faces` (made to replace the alive faces `old_faces`) crosses another of them
    /// or an alive face of the mesh other than those it replaces.
    bool new_faces_cross(const std::vector<Triangle>& faces, const std::vector<Index>& old_faces) const {
        return crosses_near(
            faces,
            [&](Index g) { return std::find(old_faces.begin(), old_faces.end(), g) != old_faces.end(); },
            [&](const Triangle& t, const Triangle& g) {
                return triangles_cross(mesh_, t, g) || touches_at_copy(t, g);
            });
    }

    /// Whether one of `faces` crosses another of them (triangles_cross) or `hits` an alive face of
    /// the mesh whose box overlaps its own, other than those `replaced` names. The grid is asked
    /// once for the box of all of them (a star's faces overlap each other's boxes, and a query walks
    /// every listed face of its blocks); each face then takes the faces of that answer whose boxes
    /// overlap its own: what asking for each face alone would list.
    template <class Replaced, class Hits>
    bool crosses_near(const std::vector<Triangle>& faces, Replaced&& replaced, Hits&& hits) const {
        if (faces.empty()) return false;
        const FaceGrid& grid = near_->grid();
        std::vector<FaceBox>& boxes = scratch_boxes_;
        boxes.clear();
        FaceBox all = face_box(mesh_, faces.front());
        for (const Triangle& t : faces) {
            boxes.push_back(face_box(mesh_, t));
            for (int i = 0; i < 3; ++i) {
                all.min[i] = std::min(all.min[i], boxes.back().min[i]);
                all.max[i] = std::max(all.max[i], boxes.back().max[i]);
            }
        }
        std::vector<Index>& near = scratch_near_;
        grid.near(all.min, all.max, all.min, near);
        std::vector<std::pair<Index, FaceBox>>& listed = scratch_listed_;
        listed.clear();
        for (Index g : near)
            if (mesh_.alive(g) && !replaced(g)) listed.emplace_back(g, face_box(mesh_, mesh_.triangles[g]));
        for (std::size_t i = 0; i < faces.size(); ++i) {
            const Triangle& nt = faces[i];
            for (std::size_t j = 0; j < i; ++j)
                if (triangles_cross(mesh_, nt, faces[j])) return true;
            for (const auto& [g, box] : listed)
                if (boxes[i].overlaps(box) && hits(nt, mesh_.triangles[g])) return true;
        }
        return false;
    }
    /// Whether t has a corner at the position of a different vertex of g: a copy that splitting a
    /// non-manifold vertex made. triangles_cross lets faces meet there, but the faces of the two
    /// copies touch at a point, which is a self-intersection: a new face adds no such contact.
    bool touches_at_copy(const Triangle& t, const Triangle& g) const {
        for (Index a : t)
            for (Index b : g)
                if (a != b && mesh_.positions[a] == mesh_.positions[b]) return true;
        return false;
    }
    bool new_faces_cross(const std::vector<std::pair<Triangle, Index>>& faces,
                         const std::vector<Index>& old_faces) const {
        std::vector<Triangle> tris;
        for (const auto& [t, scan] : faces) tris.push_back(t);
        return new_faces_cross(tris, old_faces);
    }

    /// For each seam face still bad, removes the one of its vertices (made ones, or with `samples`
    /// redundant input samples) whose new star is best shaped, where that raises the minimum angle.
    std::size_t remove_vertices_for_quality(bool samples) {
        std::size_t done = 0;
        const Kind kind = samples ? kStarSample : kStarMade;
        const std::size_t n = bad_.size();
        for (std::size_t i = 0; i < n; ++i) {
            const Index f = bad_[i];
            if (!in_band(f) || known_nothing(kind, f)) continue;
            const Triangle t = mesh_.triangles[f];
            StarPlan best, plan;
            for (Index v : t) {
                if ((mesh_.vertex_original[v] != 0) != samples) continue;
                if (plan_unless_failed(star_failed_at_, v, [&] { return plan_star(v, plan); }) &&
                    (best.removed == kInvalidIndex || plan.new_min > best.new_min))
                    best = std::move(plan);
                if (!samples &&
                    plan_unless_failed(cluster_failed_at_, v, [&] { return plan_cluster(v, plan); }) &&
                    (best.removed == kInvalidIndex || plan.new_min > best.new_min))
                    best = std::move(plan);
            }
            if (best.removed == kInvalidIndex) {
                found_nothing(kind, f);
                continue;
            }
            for (Index g : best.old_faces) remove_face(g);
            for (const auto& [nt, scan] : best.new_faces) replace_face(nt, scan);
            if (samples)
                ++samples_removed_;
            else
                collapses_ += 1 + best.also_removed.size();
            ++done;
        }
        compact_band();
        return done;
    }

    /// make() (a plan for v), unless it was false for v when the clock was where it is now: a plan
    /// reads only the mesh, and no face came or went since.
    template <class Plan>
    bool plan_unless_failed(std::unordered_map<Index, std::uint32_t>& failed_at, Index v, Plan&& make) {
        const auto it = failed_at.find(v);
        if (it != failed_at.end() && it->second == clock_) return false;
        if (make()) return true;
        failed_at[v] = clock_;
        return false;
    }

    /// Removes the made vertices with three faces whose one face left is better shaped than the
    /// three (whether or not any of them is below the angle threshold) and passes within
    /// cluster_offset_ of the vertex. Such a vertex is a point where clipping cut a face of the other
    /// scan inside one triangle of samples: it shapes nothing, and off the samples' plane by the
    /// scans' offset it tilts its three faces (Figure 8: the quad's two corners cut into the grid's
    /// border cells, 0.1 spacing above them, made 2.3e-5 of excess area).
    std::size_t remove_lone_made_vertices() {
        std::size_t done = 0;
        std::vector<Index> fan;
        StarPlan plan;
        // Over every seam face, not only the final pass's band around the bad ones: these vertices
        // are found in well-shaped faces too.
        const auto n = static_cast<Index>(mesh_.face_count());
        const auto lone = [&](Index v) {
            fan.clear();
            mesh_.for_each_face_of_vertex(v, [&](Index g) { fan.push_back(g); });
            if (fan.size() != 3 || !plan_star(v, plan)) return false;
            const Triangle& t = plan.new_faces.front().first;
            const double offset =
                spatial::closest_point_on_triangle(mesh_.positions[v], mesh_.positions[t[0]],
                                                   mesh_.positions[t[1]], mesh_.positions[t[2]])
                    .squared_distance;
            return offset <= cluster_offset_ * cluster_offset_;
        };
        // (From the band's first face on: no alive seam face is older.)
        for (Index f = first_band_face_; f < n; ++f) {
            if (!in_band(f)) continue;
            for (Index v : mesh_.triangles[f]) {
                // A vertex is met once per face: the second time, nothing changed since the first.
                if (mesh_.vertex_original[v] != 0 ||
                    !plan_unless_failed(lone_failed_at_, v, [&] { return lone(v); }))
                    continue;
                for (Index g : plan.old_faces) remove_face(g);
                for (const auto& [nt, scan] : plan.new_faces) replace_face(nt, scan);
                ++collapses_;
                ++done;
                break;  // f is gone
            }
        }
        compact_band();
        return done;
    }

    // --- removal of a border vertex with its fan ---------------------------------------------------
    //
    // Where two scans' outer borders run side by side (the edge of the scanned region), clipping
    // leaves border vertices of one scan a hair outside the other's border: an ear (one face) or a
    // fan of two or three faces whose outer corner is that vertex, needles that no flip reaches (a
    // border edge is never flipped) and no collapse opens (every fan from a border neighbour lays
    // the rest of the border vertices on one line). Removing the vertex with its fan moves the
    // border by that hair: the fan's link becomes the border.

    /// The faces of border vertex v, if removing them is allowed: v's fan is one disc sector whose
    /// link edges are interior edges (they become the border), whose inner link vertices are
    /// interior (they become plain border vertices), whose faces are a flap in the plane of the
    /// faces across the link (within 30°; on the bunny pair, the fan of a made vertex on a steep
    /// silhouette was folded against them, and its removal left 3 double-layer faces there), and v
    /// lies within the offset allowed for its kind (a sample: max_sample_offset_; a made vertex:
    /// cluster_offset_) of the link.
    bool plan_border_fan(Index v, std::vector<Index>& fan) const {
        constexpr std::size_t kMaxFan = 3;
        fan.clear();
        mesh_.for_each_face_of_vertex(v, [&](Index f) { fan.push_back(f); });
        if (fan.empty() || fan.size() > kMaxFan) return false;
        for (Index f : fan)
            if (!mesh_.face_seam[f]) return false;
        Vec3 fan_normal{};
        for (Index f : fan) {
            const Triangle& t = mesh_.triangles[f];
            fan_normal += cross(mesh_.positions[t[1]] - mesh_.positions[t[0]],
                                mesh_.positions[t[2]] - mesh_.positions[t[0]]);
        }
        fan_normal = normalized(fan_normal);
        std::vector<std::array<Index, 2>> link;
        for (Index f : fan) {
            const Triangle& t = mesh_.triangles[f];
            int k = 0;
            while (t[k] != v) ++k;
            link.push_back({t[(k + 1) % 3], t[(k + 2) % 3]});
        }
        // The path's first vertex is the link vertex no link edge ends at.
        Index at = kInvalidIndex;
        for (const auto& e : link)
            if (std::none_of(link.begin(), link.end(), [&](const auto& g) { return g[1] == e[0]; }))
                at = e[0];
        if (at == kInvalidIndex) return false;  // v is interior
        std::vector<Index> path{at};
        for (std::size_t step = 0; step < link.size(); ++step) {
            const auto it = std::find_if(link.begin(), link.end(), [&](const auto& e) { return e[0] == at; });
            if (it == link.end()) return false;
            if (mesh_.edge_face_count((*it)[0], (*it)[1]) != 2) return false;
            // The fan is a flap in the surface's plane, not a fold: its face on the link edge agrees
            // with the face across it (a bad face's normal is noise: its fan's stands in).
            {
                const Index own = fan[static_cast<std::size_t>(it - link.begin())];
                const Index across = mesh_.opposite_face(own, (*it)[0], (*it)[1]);
                const Vec3 n_own = is_bad(own) ? fan_normal : mesh_.face_normal(own);
                if (across == kInvalidIndex ||
                    dot(n_own, mesh_.face_normal(across)) < kMinSampleNormalAgreement)
                    return false;
            }
            at = (*it)[1];
            path.push_back(at);
        }
        std::vector<Index> sorted = path;
        std::sort(sorted.begin(), sorted.end());
        if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) return false;
        for (std::size_t i = 1; i + 1 < path.size(); ++i)
            if (mesh_.is_border_vertex(path[i])) return false;
        if (mesh_.edge_face_count(v, path.front()) != 1 || mesh_.edge_face_count(v, path.back()) != 1)
            return false;
        const double limit = mesh_.vertex_original[v] ? max_sample_offset_ : cluster_offset_;
        if (!(limit > 0)) return false;  // no sample is removed
        const Vec3 p = mesh_.positions[v];
        double nearest = std::numeric_limits<double>::infinity();
        for (std::size_t i = 0; i + 1 < path.size(); ++i) {
            const Vec3 a = mesh_.positions[path[i]], b = mesh_.positions[path[i + 1]];
            const double t = std::clamp(dot(p - a, b - a) / squared_norm(b - a), 0.0, 1.0);
            nearest = std::min(nearest, squared_norm(p - (a + t * (b - a))));
        }
        return nearest <= limit * limit;
    }

    /// For each seam face still bad, removes the first of its corners that is a border vertex whose
    /// fan may go, with that fan.
    std::size_t remove_border_fans_for_quality() {
        std::size_t done = 0;
        std::vector<Index> fan;
        const std::size_t n = bad_.size();
        for (std::size_t i = 0; i < n; ++i) {
            const Index f = bad_[i];
            if (!in_band(f)) continue;
            for (Index v : mesh_.triangles[f]) {
                if (!plan_border_fan(v, fan)) continue;
                for (Index g : fan) remove_face(g);
                if (mesh_.vertex_original[v])
                    ++samples_removed_;
                else
                    ++collapses_;
                ++done;
                break;  // f is gone
            }
        }
        compact_band();
        return done;
    }

    ZipMesh& mesh_;
    /// After untangling: every flip and collapse is also checked to make no crossing face, and
    /// vertices may be removed with their stars triangulated anew.
    bool final_pass_;
    const SeamCleaningParams& params_;
    double spacing_;
    double tiny_length_;
    double max_sample_offset_;  ///< 0: no input sample is removed
    double cluster_length_;     ///< made vertices closer than this form a cluster
    double cluster_offset_;     ///< how far a cluster's new faces may pass from its vertices
    /// The faces a new face may cross (its grid is made when a sample removal or, in the final pass,
    /// an operation is first checked): the caller's, or own_near_.
    std::optional<MeshFaceGrid> own_near_;
    MeshFaceGrid* near_ = nullptr;
    double cos_max_dihedral_;
    std::vector<Index> band_;            ///< seam faces, alive ones and (until compacted) dead ones
    std::vector<Index> bad_;             ///< the faces of band_ below the angle threshold (is_bad)
    bool removed_since_compact_ = true;  ///< a face died since compact_band last ran
    std::vector<std::uint8_t> ring_;     ///< per face as found: 1 for a non-seam neighbour of the band
    static constexpr double kUnknownAngle = std::numeric_limits<double>::quiet_NaN();
    // 32 bits: the clock counts faces made and removed (tens of thousands), and the six per-face
    // and per-vertex arrays of it are most of the memory a cleaner touches.
    static constexpr std::uint32_t kNever = std::numeric_limits<std::uint32_t>::max();
    static constexpr std::uint32_t kForever = kNever - 1;  ///< "found nothing", whatever the clock
    Index first_band_face_ = 0;  ///< the per-face arrays below start at this face (the band's first)
    /// per face from first_band_face_ on, its minimum angle (NaN: not computed yet)
    mutable std::vector<double> min_angle_;
    mutable std::vector<Index> scratch_old_, scratch_edge_, scratch_nr_, scratch_near_;
    mutable std::vector<Triangle> scratch_tris_;
    CollapseCandidates scratch_plans_;
    mutable std::vector<FaceBox> scratch_boxes_;
    mutable std::vector<std::pair<Index, FaceBox>> scratch_listed_;
    /// per vertex, for plan_collapse's link condition: the stamp of the plan that last met it as a
    /// neighbour of the removed end (link_clock_ counts the stamps), and in how many of its faces
    mutable std::vector<std::uint32_t> link_stamp_, link_count_;
    mutable std::uint32_t link_clock_ = 0;
    std::uint32_t clock_ = 0;  ///< counts the faces that came or went
    /// by vertex, the clock when a star plan, a cluster plan or the lone vertex test last found
    /// nothing for it (a few hundred vertices: the final pass only)
    std::unordered_map<Index, std::uint32_t> star_failed_at_, cluster_failed_at_, lone_failed_at_;
    std::vector<std::uint32_t> changed_;  ///< per vertex, the clock when a face around it came or went
    std::array<std::vector<std::uint32_t>, kKinds>
        nothing_at_;  ///< per kind and face (from first_band_face_ on): clock of "found nothing"
    static constexpr std::array<Index, 3> kNoFailedFlips{kInvalidIndex, kInvalidIndex, kInvalidIndex};
    /// per face from first_band_face_ on and edge j (t[j], t[j+1]): the face across it with which
    /// the flip of that edge fails by geometry (flip_fails), or kInvalidIndex
    mutable std::vector<std::array<Index, 3>> flip_failed_;
    std::size_t flips_ = 0;
    std::size_t collapses_ = 0;
    std::size_t samples_removed_ = 0;
};

/// Median edge length of the alive seam faces: the spacing to use when the caller has none.
double median_seam_edge(const ZipMesh& mesh) {
    std::vector<double> lengths;
    for (Index f = 0; f < mesh.face_count(); ++f) {
        if (!mesh.face_alive[f] || !mesh.face_seam[f]) continue;
        const Triangle& t = mesh.triangles[f];
        for (int j = 0; j < 3; ++j)
            lengths.push_back(distance(mesh.positions[t[j]], mesh.positions[t[(j + 1) % 3]]));
    }
    if (lengths.empty()) return 0;
    auto mid = lengths.begin() + static_cast<std::ptrdiff_t>(lengths.size() / 2);
    std::nth_element(lengths.begin(), mid, lengths.end());
    return *mid;
}

/// The alive seam faces, ascending.
std::vector<Index> seam_faces_of(const ZipMesh& mesh) {
    std::vector<Index> faces;
    for (Index f = 0; f < mesh.face_count(); ++f)
        if (mesh.face_alive[f] && mesh.face_seam[f]) faces.push_back(f);
    return faces;
}

}  // namespace

void seam_angle_statistics(const ZipMesh& mesh, std::vector<std::size_t>& histogram,
                           double& fraction_above_10) {
    histogram.assign(6, 0);
    std::size_t total = 0, above = 0;
    // Most faces are binned without atan2: their smallest corner's tangent (smallest_corner) is
    // compared with the tangents of the bins' bounds, and only a face within 1e-8 of a bound (or one
    // smallest_corner leaves to corner_angles) is measured. Off a bound by that much, the angle is
    // off by 1e-8 sin θ cos θ, far beyond the rounding of atan2 and of the tangents: the same bin.
    std::array<double, 5> tan_bound{};
    for (std::size_t k = 0; k < tan_bound.size(); ++k)
        tan_bound[k] = std::tan(10.0 * static_cast<double>(k + 1) * (kPi / 180));
    for (Index f = 0; f < mesh.face_count(); ++f) {
        if (!mesh.face_alive[f] || !mesh.face_seam[f]) continue;
        const Triangle& t = mesh.triangles[f];
        const Vec3 p0 = mesh.positions[t[0]], p1 = mesh.positions[t[1]], p2 = mesh.positions[t[2]];
        double sine = 0, cosine = 0;
        bool told = smallest_corner(p0, p1, p2, sine, cosine);
        std::size_t bin = 0;  // the bounds known to be below the angle
        while (told && bin < tan_bound.size()) {
            if (cosine <= 0 || sine > cosine * tan_bound[bin] * (1 + 1e-8))
                ++bin;
            else if (sine < cosine * tan_bound[bin] * (1 - 1e-8))
                break;
            else
                told = false;
        }
        bool above_10 = bin >= 1;
        if (!told) {
            const double a = min_angle_deg(p0, p1, p2);
            // The minimum angle of a triangle is at most 60°, so the last bin is closed: [50,60].
            bin = std::min<std::size_t>(5, static_cast<std::size_t>(std::max(0.0, a) / 10));
            above_10 = a > 10;
        }
        ++histogram[bin];
        ++total;
        if (above_10) ++above;
    }
    // No seam at all has nothing badly shaped in it.
    fraction_above_10 = total == 0 ? 1.0 : static_cast<double>(above) / static_cast<double>(total);
}

SeamCleaningReport clean_seam_unmeasured(ZipMesh& mesh, const SeamCleaningParams& params, double spacing,
                                         double epsilon, bool final_pass, MeshFaceGrid* near) {
    SeamCleaningReport report;
    std::vector<Index> band = seam_faces_of(mesh);  // the cleaner's band (one pass over the faces)
    report.seam_faces = band.size();
    if (params.enabled && report.seam_faces > 0) {
        if (!(spacing > 0) || !std::isfinite(spacing)) spacing = median_seam_edge(mesh);
        SeamCleaner cleaner(mesh, params, spacing, epsilon, final_pass, near, std::move(band));
        cleaner.run();
        report.flips = cleaner.flips();
        report.collapses = cleaner.collapses();
        report.samples_removed = cleaner.samples_removed();
    }
    return report;
}

SeamCleaningReport clean_seam(ZipMesh& mesh, const SeamCleaningParams& params, double spacing, double epsilon,
                              bool final_pass) {
    std::vector<std::size_t> histogram_before;
    double fraction_before = 0;
    seam_angle_statistics(mesh, histogram_before, fraction_before);
    SeamCleaningReport report = clean_seam_unmeasured(mesh, params, spacing, epsilon, final_pass);
    report.min_angle_histogram_before = std::move(histogram_before);
    report.fraction_above_10deg_before = fraction_before;
    seam_angle_statistics(mesh, report.min_angle_histogram_after, report.fraction_above_10deg_after);
    return report;
}

}  // namespace meshzipper::zip
