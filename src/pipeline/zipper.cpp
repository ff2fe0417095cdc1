// The orchestrator: validate -> preprocess -> index -> erode -> clip (refine + retriangulate)
// -> clean -> compact, with per-stage timing. Each stage lives in its own folder; this file only
// decides the order and what each stage is given.
#include <meshzipper/errors.h>
#include <meshzipper/validation.h>
#include <meshzipper/zipper.h>

#include "cleaning/clean_seam.h"
#include "cleaning/crossing_search.h"
#include "cleaning/relax_seam.h"
#include "cleaning/repair.h"
#include "cleaning/untangle.h"
#include "clipping/clipping.h"
#include "core/zip_mesh.h"
#include "erosion/erosion.h"
#include "pipeline/preprocess.h"
#include "spatial/face_index.h"

#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <optional>
#include <sstream>

namespace meshzipper {
namespace {

// Holes that clipping leaves where it cannot cut exactly are a few faces across; a loop of at most
// this many edges that touches the seam is closed by the repair. The scans' own holes are larger or
// do not touch the seam.
constexpr std::size_t kMaxRepairHoleEdges = 48;
/// Pieces of at most this many faces that clipping cut off on top of the rest are removed (see
/// zip::remove_cut_off_pieces); the scans' own small components went in preprocessing (50 faces).
constexpr std::size_t kMaxCutOffPieceFaces = 50;
// Clipping's border vertices closer than this fraction of the spacing to another border vertex are
// welded to it: a crack that narrow has no well-shaped triangulation.
constexpr double kWeldFraction = 0.05;
// A made seam vertex moves at most this fraction of the spacing per relaxation step (five steps): far
// enough to open a sliver, never far from the surface it lay on.
constexpr double kMaxRelaxStep = 0.3;
// A group of seam faces that disagrees in orientation with the faces around it is a cut or patch
// read the wrong way round: a few faces. A larger group is a sheet of its own and keeps its side.
constexpr std::size_t kMaxReorientedFaces = 64;

class StageClock {
public:
    explicit StageClock(ZipperReport& report, const ZipperParams& params)
        : report_(report), params_(params) {}
    void start(std::string stage) {
        stage_ = std::move(stage);
        if (params_.progress) params_.progress(stage_, 0.0);
        begin_ = std::chrono::steady_clock::now();
    }
    void stop() {
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin_).count();
        report_.times.push_back({stage_, s});
        if (params_.progress) params_.progress(stage_, 1.0);
    }

private:
    ZipperReport& report_;
    const ZipperParams& params_;
    std::string stage_;
    std::chrono::steady_clock::time_point begin_;
};

void validate_scans(const std::vector<Scan>& scans) {
    if (scans.empty()) throw InvalidInput("zipper: no scans given");
    for (std::size_t i = 0; i < scans.size(); ++i) {
        const Scan& s = scans[i];
        if (!s.transform_applied && !s.to_world.is_identity())
            throw InvalidInput("zipper: scan " + std::to_string(i) + " (" + s.name +
                               ") has a pose that was not applied; call apply_transform() or load_project()");
        validate_layout(s.mesh);
        for (std::size_t v = 0; v < s.mesh.positions.size(); ++v)
            if (!is_finite(s.mesh.positions[v]))
                throw InvalidInput("zipper: scan " + s.name + ": vertex " + std::to_string(v) +
                                   " has a non-finite coordinate");
    }
}

/// A key that depends on the content of a scan only, so that the zipping order (and with an
/// order-free criterion, the output) does not depend on the order of the inputs.
struct ContentKey {
    std::size_t faces;
    double cx, cy, cz;
    auto operator<=>(const ContentKey&) const = default;
};

ContentKey content_key(const zip::ZipMesh& mesh, Index s) {
    std::size_t faces = 0;
    Vec3 sum{};
    for (Index f = 0; f < mesh.face_count(); ++f)
        if (mesh.alive(f) && mesh.face_scan[f] == s) {
            ++faces;
            const Triangle& t = mesh.triangles[f];
            sum += (mesh.positions[t[0]] + mesh.positions[t[1]] + mesh.positions[t[2]]) / 3.0;
        }
    if (faces) sum = sum / static_cast<double>(faces);
    return {faces, sum.x, sum.y, sum.z};
}

double box_overlap_volume(const Box3& a, const Box3& b, double margin) {
    double v = 1;
    for (int i = 0; i < 3; ++i) {
        const double lo = std::max(a.min[i], b.min[i]) - margin, hi = std::min(a.max[i], b.max[i]) + margin;
        if (hi <= lo) return 0;
        v *= hi - lo;
    }
    return v;
}

/// The order in which scans are zipped into the growing mesh: the largest scan first, then always
/// the remaining scan whose box overlaps the merged ones most (content ties broken by ContentKey).
std::vector<Index> zipping_order(const zip::ZipMesh& mesh, double eps) {
    const std::size_t n = mesh.scans.size();
    std::vector<ContentKey> keys(n);
    for (Index s = 0; s < n; ++s) keys[s] = content_key(mesh, s);
    std::vector<Index> order;
    std::vector<bool> used(n, false);
    Index first = 0;
    for (Index s = 1; s < n; ++s)
        if (keys[s] > keys[first]) first = s;
    order.push_back(first);
    used[first] = true;
    while (order.size() < n) {
        Index best = kInvalidIndex;
        double best_overlap = -1;
        for (Index s = 0; s < n; ++s) {
            if (used[s]) continue;
            double overlap = 0;
            for (Index g : order) overlap += box_overlap_volume(mesh.scans[s].bbox, mesh.scans[g].bbox, eps);
            if (overlap > best_overlap || (overlap == best_overlap && keys[s] > keys[best])) {
                best = s;
                best_overlap = overlap;
            }
        }
        order.push_back(best);
        used[best] = true;
    }
    return order;
}

/// For each ordered pair of scans whose boxes overlap: the fraction of the first scan's vertices near
/// the second's box that lie within ε of it (a sample of at most 400 of them; -1 where no pair or
/// fewer than 50 such vertices). It says which partners really share surface with a scan.
std::vector<std::vector<double>> surface_affinity(
    const zip::ZipMesh& mesh, const std::vector<spatial::FaceIndex>& indices,
    const std::vector<std::pair<std::size_t, std::size_t>>& pairs, double eps) {
    constexpr std::size_t kSamples = 400;
    const std::size_t n = mesh.scans.size();
    // The lists at their final size at once, rather than grown (and copied over) vertex by vertex.
    std::vector<std::size_t> count(n, 0);
    for (Index v = 0; v < mesh.vertex_count(); ++v)
        if (!mesh.vertex_faces[v].empty()) ++count[mesh.vertex_scan[v]];
    std::vector<std::vector<Index>> vertices_of(n);
    for (std::size_t s = 0; s < n; ++s) vertices_of[s].reserve(count[s]);
    for (Index v = 0; v < mesh.vertex_count(); ++v)
        if (!mesh.vertex_faces[v].empty()) vertices_of[mesh.vertex_scan[v]].push_back(v);
    const auto near_box = [eps](Vec3 p, const Box3& box) {
        for (int i = 0; i < 3; ++i)
            if (p[i] < box.min[i] - eps || p[i] > box.max[i] + eps) return false;
        return true;
    };
    std::vector<std::vector<double>> affinity(n, std::vector<double>(n, -1.0));
    for (const auto& [a, b] : pairs) {
        for (const auto& [s, t] : {std::pair{a, b}, std::pair{b, a}}) {
            std::vector<Index> inside;
            inside.reserve(vertices_of[s].size());
            for (Index v : vertices_of[s])
                if (near_box(mesh.positions[v], mesh.scans[t].bbox)) inside.push_back(v);
            if (inside.size() < 50) continue;
            std::size_t projecting = 0, tried = 0;
            const std::size_t step = std::max<std::size_t>(1, inside.size() / kSamples);
            for (std::size_t i = 0; i < inside.size(); i += step, ++tried)
                if (indices[t].has_face_within(mesh.positions[inside[i]], eps)) ++projecting;
            affinity[s][t] = static_cast<double>(projecting) / static_cast<double>(tried);
        }
    }
    return affinity;
}

/// Warns about scans whose boxes overlap other scans but whose surfaces meet none of them. Opposite
/// sides of an object also look like that pairwise, so a scan is only reported when no partner at all
/// is close: that is a misalignment (or an ε far too small), and zippering it does nothing.
void warn_misaligned(const zip::ZipMesh& mesh, const std::vector<std::vector<double>>& affinity,
                     std::vector<std::string>& warnings) {
    for (std::size_t s = 0; s < affinity.size(); ++s) {
        double best = -1;
        std::size_t partner = 0;
        for (std::size_t t = 0; t < affinity.size(); ++t)
            if (affinity[s][t] > best) {
                best = affinity[s][t];
                partner = t;
            }
        if (best >= 0 && best < 0.05)
            warnings.push_back("scan " + mesh.scans[s].name + " overlaps other scans in space, but at most " +
                               std::to_string(static_cast<int>(100 * best + 0.5)) +
                               " % of its vertices there lie " + "within epsilon of one (" +
                               mesh.scans[partner].name + "): misaligned, or epsilon too small?");
    }
}

/// The scans' indices sorted by their content (sizes, then the sums of their coordinates, then
/// their first vertices): a permutation that does not depend on the order the scans came in.
std::vector<std::size_t> canonical_order(const std::vector<Scan>& scans) {
    struct Key {
        std::size_t faces, vertices;
        double sx, sy, sz;
        Vec3 first;
    };
    std::vector<Key> keys;
    for (const Scan& s : scans) {
        Key k{s.mesh.triangles.size(), s.mesh.positions.size(), 0, 0, 0, {}};
        for (const Vec3& p : s.mesh.positions) {
            k.sx += p.x;
            k.sy += p.y;
            k.sz += p.z;
        }
        if (!s.mesh.positions.empty()) k.first = s.mesh.positions.front();
        keys.push_back(k);
    }
    std::vector<std::size_t> order(scans.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        const Key &ka = keys[a], &kb = keys[b];
        if (ka.faces != kb.faces) return ka.faces > kb.faces;
        if (ka.vertices != kb.vertices) return ka.vertices > kb.vertices;
        if (ka.sx != kb.sx) return ka.sx < kb.sx;
        if (ka.sy != kb.sy) return ka.sy < kb.sy;
        if (ka.sz != kb.sz) return ka.sz < kb.sz;
        if (ka.first.x != kb.first.x) return ka.first.x < kb.first.x;
        if (ka.first.y != kb.first.y) return ka.first.y < kb.first.y;
        return ka.first.z < kb.first.z;
    });
    return order;
}

/// The median edge length of all the scans together, each scan's median weighted by its number of
/// faces: with a fine and a coarse scan, ε follows the fine one, which has most of the samples.
double pooled_median_spacing(const zip::ZipMesh& mesh) {
    std::vector<std::pair<double, std::size_t>> weighted(mesh.scans.size(), {0.0, 0});
    std::size_t total = 0;
    for (std::size_t s = 0; s < mesh.scans.size(); ++s) weighted[s].first = mesh.scans[s].spacing;
    for (Index f = 0; f < mesh.face_count(); ++f)
        if (mesh.alive(f)) ++weighted[mesh.face_scan[f]].second;
    std::erase_if(weighted, [](const auto& w) { return !(w.first > 0) || w.second == 0; });
    for (const auto& w : weighted) total += w.second;
    std::sort(weighted.begin(), weighted.end());
    std::size_t seen = 0;
    for (const auto& [spacing, faces] : weighted) {
        seen += faces;
        if (2 * seen >= total) return spacing;
    }
    return 0;
}

}  // namespace

ZipperResult zipper(std::vector<Scan> scans, const ZipperParams& params) {
    // The parallel parts (today: the BVH builds, which Embree runs on TBB) follow params.threads.
    std::optional<tbb::global_control> thread_limit;
    if (params.threads > 0)
        thread_limit.emplace(tbb::global_control::max_allowed_parallelism,
                             static_cast<std::size_t>(params.threads));
    ZipperResult result;
    ZipperReport& report = result.report;
    StageClock clock(report, params);
    validate_scans(scans);

    for (const Scan& s : scans) {
        ScanSummary summary;
        summary.name = s.name;
        summary.input_faces = s.mesh.triangles.size();
        summary.input_area = surface_area(s.mesh);
        report.scans.push_back(summary);
    }

    // Work on the scans in an order that depends on their content only: then every tie anywhere in
    // the pipeline (equal qualities in the erosion queue, the zipping order, the order of cuts) is
    // broken the same way whatever order the caller gave, and with an order-free criterion the output
    // does not depend on the input order. Provenance and the report are mapped back at the end.
    const std::vector<std::size_t> canonical = canonical_order(scans);
    {
        std::vector<Scan> sorted;
        sorted.reserve(scans.size());
        for (std::size_t i : canonical) sorted.push_back(std::move(scans[i]));
        scans = std::move(sorted);
    }

    clock.start("preprocess");
    report.preprocess = zip::preprocess_scans(scans, params.preprocess);
    for (std::size_t i = 0; i < scans.size(); ++i) {
        report.scans[canonical[i]].faces_after_preprocess = scans[i].mesh.triangles.size();
        if (scans[i].mesh.triangles.empty())
            report.warnings.push_back("scan " + scans[i].name +
                                      " has no faces (after preprocessing); it is left out");
    }
    zip::ZipMesh mesh = zip::build_zip_mesh(scans);
    // Bowties split, every vertex is one fan: fix_vertices need look only where the stages change faces.
    // This holds because preprocess groups a vertex's faces into fans as has_at_most_one_fan does (faces
    // sharing an edge at the vertex); if either rule changes, this reset must go.
    if (params.preprocess.split_nonmanifold_vertices)
        std::fill(mesh.fans_changed.begin(), mesh.fans_changed.end(), 0);
    for (std::size_t i = 0; i < scans.size(); ++i) mesh.scans[i].input_order = canonical[i];
    scans.clear();  // the working mesh holds everything from here on
    clock.stop();

    // ε: a multiple of the sample spacing by default, so that it follows the scanner's resolution.
    Box3 all;
    for (const zip::ScanInfo& info : mesh.scans) {
        if (!info.bbox.empty()) {
            all.add(info.bbox.min);
            all.add(info.bbox.max);
        }
    }
    report.spacing = pooled_median_spacing(mesh);
    for (std::size_t i = 0; i < mesh.scans.size(); ++i)
        report.scans[canonical[i]].spacing = mesh.scans[i].spacing;
    const double diagonal = all.diagonal();
    const double eps = params.epsilon.resolve(diagonal, report.spacing);
    report.epsilon = eps;
    if (!(eps > 0) || !std::isfinite(eps))
        throw InvalidInput("zipper: epsilon must be positive (got " + std::to_string(eps) + ")");
    if (report.spacing > 0 && eps < 0.5 * report.spacing)
        report.warnings.push_back("epsilon " + std::to_string(eps) + " is below half the sample spacing (" +
                                  std::to_string(report.spacing) +
                                  "): noise and alignment error will stop most faces from projecting");
    if (diagonal > 0 && eps > 0.2 * diagonal)
        report.warnings.push_back("epsilon " + std::to_string(eps) +
                                  " is over 20% of the bounding-box diagonal (" + std::to_string(diagonal) +
                                  "): distinct parts of the object may be merged");

    clock.start("index");
    const std::size_t n = mesh.scans.size();
    std::vector<spatial::FaceIndex> indices;
    indices.reserve(n);
    {
        std::vector<std::size_t> count(n, 0);  // the lists at their final size at once
        for (Index f = 0; f < mesh.face_count(); ++f) ++count[mesh.face_scan[f]];
        std::vector<std::vector<Index>> faces_of(n);
        for (std::size_t s = 0; s < n; ++s) faces_of[s].reserve(count[s]);
        for (Index f = 0; f < mesh.face_count(); ++f) faces_of[mesh.face_scan[f]].push_back(f);
        for (std::size_t s = 0; s < n; ++s) indices.emplace_back(mesh, std::move(faces_of[s]));
    }
    const auto indexed_faces = static_cast<Index>(mesh.face_count());
    std::vector<std::vector<Index>> overlaps(n);
    for (Index a = 0; a < n; ++a)
        for (Index b = a + 1; b < n; ++b)
            if (mesh.scans[a].bbox.overlaps(mesh.scans[b].bbox, eps)) {
                overlaps[a].push_back(b);
                overlaps[b].push_back(a);
                report.overlapping_pairs.emplace_back(a, b);
            }
    const std::vector<std::vector<double>> affinity =
        surface_affinity(mesh, indices, report.overlapping_pairs, eps);
    warn_misaligned(mesh, affinity, report.warnings);
    // Erosion tries the partners in this order for every sample: the ones sharing most surface first,
    // so that most samples are settled by the first query.
    for (Index s = 0; s < n; ++s)
        std::stable_sort(overlaps[s].begin(), overlaps[s].end(),
                         [&](Index x, Index y) { return affinity[s][x] > affinity[s][y]; });
    clock.stop();

    clock.start("erosion");
    report.erosion = zip::erode_borders(mesh, indices, overlaps, eps, params.erosion);
    mesh.compact_adjacency();
    clock.stop();

    clock.start("clipping");
    const std::vector<Index> order = zipping_order(mesh, eps);
    std::vector<std::uint8_t> group(n, 0);
    group[order.front()] = 1;
    for (std::size_t k = 1; k < order.size(); ++k) {
        const Index s = order[k];
        bool touches = false;
        for (Index g : overlaps[s]) touches |= group[g] != 0;
        if (touches && params.clip.enabled) {
            std::string into;
            for (std::size_t j = 0; j < k; ++j) into += (j ? "+" : "") + mesh.scans[order[j]].name;
            report.clip.order.push_back(mesh.scans[s].name + " -> " + into);
            std::vector<std::uint8_t> single(n, 0);
            single[s] = 1;
            zip::clip_group_into(mesh, single, group, eps, params.clip, report.clip,
                                 {&indices, indexed_faces});
        }
        group[s] = 1;
    }
    indices.clear();
    // Clipping remade the seam band's faces, some several times: the fans there list more dead faces
    // than alive ones, and repair walks them ring by ring.
    mesh.compact_adjacency();
    clock.stop();

    clock.start("repair");
    // Where a cut could not be made exactly, close the small holes it left and separate fans; join
    // the borders that erosion left side by side within ε.
    // The join of repair, the cleanings and untangling check the faces they would make against the
    // faces near them: one grid of the mesh's faces serves them all (made when first needed, kept up
    // to date by each).
    zip::MeshFaceGrid near_faces(mesh, 2 * report.spacing);
    report.repair =
        zip::repair_seam(mesh, kMaxRepairHoleEdges, kWeldFraction * report.spacing, eps, &near_faces);
    clock.stop();

    clock.start("cleaning");
    // The seam as clipping and repair left it is the "before" of the cleanings; the seam as written
    // out their "after" (measured below). The cleanings in between measure nothing themselves.
    zip::seam_angle_statistics(mesh, report.cleaning.min_angle_histogram_before,
                               report.cleaning.fraction_above_10deg_before);
    if (params.cleaning.enabled) {
        const SeamCleaningReport first =
            zip::clean_seam_unmeasured(mesh, params.cleaning, report.spacing, eps, false, &near_faces);
        report.cleaning.seam_faces = first.seam_faces;
        report.cleaning.flips = first.flips;
        report.cleaning.collapses = first.collapses;
        report.cleaning.samples_removed = first.samples_removed;
        if (params.cleaning.relax_made_vertices) {
            // Slide the made vertices off their slivers, then let flips and collapses use the room.
            report.cleaning.vertices_relaxed =
                zip::relax_made_vertices(mesh, kMaxRelaxStep * report.spacing, 5, &near_faces);
            const SeamCleaningReport again =
                zip::clean_seam_unmeasured(mesh, params.cleaning, report.spacing, eps, false, &near_faces);
            report.cleaning.flips += again.flips;
            report.cleaning.collapses += again.collapses;
            report.cleaning.samples_removed += again.samples_removed;
        }
    }
    clock.stop();

    clock.start("untangle");
    // Cleaning moves no vertex but changes connectivity, and clipping's cuts run through two sheets
    // that interpenetrate by their noise: wherever a seam face now crosses the surface, the faces
    // around are remade (after cleaning, so that nothing moves them again).
    report.repair.crossings_found = zip::untangle_seam(mesh, kMaxRepairHoleEdges, report.repair, &near_faces);
    // The guarantee: no face twice and every vertex with one fan, whatever the stages above left.
    report.repair.duplicates_removed += zip::remove_duplicate_faces(mesh);
    const std::size_t split = zip::split_nonmanifold_vertices(mesh);
    report.repair.vertices_split += split;
    if (split > 0) {
        // A split vertex leaves two fans touching at one point, which is a self-intersection: the
        // smaller fans are remade away, and whatever that leaves non-manifold is split once more.
        report.repair.fans_removed +=
            zip::remove_touching_fans(mesh, kMaxRepairHoleEdges, report.repair, &near_faces);
        report.repair.duplicates_removed += zip::remove_duplicate_faces(mesh);
        report.repair.vertices_split += zip::split_nonmanifold_vertices(mesh);
    }
    // After the stages that remake faces regardless of their neighbours' orientation: seam faces
    // that the faces around them traverse the other way are reversed. A safety net: clipping keeps
    // B's pieces on the right of A's directed border (clipping/retriangulate.cpp), so on the Stanford
    // scans it turns none.
    report.repair.faces_reoriented = zip::orient_seam_faces(mesh, kMaxReorientedFaces);
    // Folds come from clipping a scan into a group that already has a seam: where three or four
    // scans meet, the new scan's border can land on one layer of a seam that is already folded, and
    // leave a flap, or a patch over one, that crosses nothing (all ten: 102 -> 0 double-layer faces).
    // With one clipping step there is no such seam, so the pair pays nothing.
    const bool clipped_into_a_seam = report.clip.order.size() >= 2;
    if (report.repair.holes_left > 0 || clipped_into_a_seam) {
        // Untangling once more closes some of the seam holes it had to leave: the regions the first
        // pass remade changed the loops around them (all ten: 2 -> 1 seam holes left, 644 -> 603
        // boundary edges, 228 -> 227 double-layer faces; on c51d1e0 82 -> 64 seam-gap edges).
        // Oriented by now, the seam can still lie over itself without crossing: this pass also remakes
        // the regions around seam faces lying over another sheet. In the first pass the same remakes
        // break seams that the passes after would mend (all ten: 3 seam-gap edges by bun315 and
        // bun270).
        zip::untangle_seam(mesh, kMaxRepairHoleEdges, report.repair, &near_faces, eps);
        report.repair.faces_reoriented += zip::orient_seam_faces(mesh, kMaxReorientedFaces);
    }
    if (params.cleaning.enabled) {
        // Untangling and the fan removal remade seam faces without regard to their shape, and left
        // slivers that cleaning could not open before: a last cleaning, each of whose flips and
        // collapses is checked to make no crossing. It may come after the orientation: it flips no
        // inconsistently oriented pair and its new faces keep the orientation of those they replace.
        const SeamCleaningReport last =
            zip::clean_seam_unmeasured(mesh, params.cleaning, report.spacing, eps, true, &near_faces);
        report.cleaning.flips += last.flips;
        report.cleaning.collapses += last.collapses;
        report.cleaning.samples_removed += last.samples_removed;
    }
    // A cut can leave a few faces of the cut scan on the far side of A's border, separated from the
    // rest and lying on it, and the remakes of repair, cleaning and untangling can cut off more: the
    // pieces still loose now are double layers (bun000 + bun045 with bun045 winning, as under
    // resolution and reverse-order: three pieces of 4, 6 and 14 faces, 105 double-layer faces).
    // Only now: right after clipping, all ten scans have 20 small pieces that repair joins back.
    report.repair.loose_pieces_removed =
        zip::remove_cut_off_pieces(mesh, eps, 0.5 * report.spacing, kMaxCutOffPieceFaces);
    // The seam as it is written out.
    zip::seam_angle_statistics(mesh, report.cleaning.min_angle_histogram_after,
                               report.cleaning.fraction_above_10deg_after);
    clock.stop();

    clock.start("output");
    for (Index f = 0; f < mesh.face_count(); ++f) {
        if (!mesh.alive(f)) continue;
        ScanSummary& s = report.scans[canonical[mesh.face_scan[f]]];
        s.area_kept += mesh.face_area(f);
        if (!mesh.face_seam[f]) ++s.faces_kept;
    }
    for (Index a = 0; a < n; ++a) report.scans[canonical[a]].overlaps_any = !overlaps[a].empty();
    for (auto& [a, b] : report.overlapping_pairs) {
        a = canonical[a];
        b = canonical[b];
        if (a > b) std::swap(a, b);
    }
    std::sort(report.overlapping_pairs.begin(), report.overlapping_pairs.end());
    for (Index a = 0; a < n; ++a)
        if (overlaps[a].empty() && n > 1)
            report.warnings.push_back("scan " + mesh.scans[a].name +
                                      " overlaps no other scan; passed through unchanged");
    result.mesh = zip::to_triangle_mesh(mesh);
    for (Index& s : result.mesh.vertex_scan) s = static_cast<Index>(canonical[s]);
    for (Index& s : result.mesh.face_scan) s = static_cast<Index>(canonical[s]);
    report.output_check = check_mesh(result.mesh);
    clock.stop();
    return result;
}

}  // namespace meshzipper
