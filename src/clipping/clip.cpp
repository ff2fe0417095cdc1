// One clipping step: A's border zipped into the group B (refine, then cut and retriangulate).
#include "clipping/clipping.h"

#include <algorithm>
#include <cmath>

namespace meshzipper::zip {

BorderBandIndex::BorderBandIndex(const ZipMesh& mesh, std::vector<Index> faces,
                                 const std::vector<Vec3>& seeds, double eps)
    : mesh_(mesh), faces_(std::move(faces)), eps_(eps) {
    // Cells of ε/2 around the seeds and the cells next to them are covered (the points refinement
    // adds lie on A's border edges, sampled below at every cell, or beside them).
    cell_ = 0.5 * eps;
    Box3 box;
    for (const Vec3& p : seeds) box.add(p);
    if (!(cell_ > 0) || !std::isfinite(cell_) || box.empty()) return;
    constexpr double kMaxCells = 1 << 26;
    double cells = 1;
    for (int i = 0; i < 3; ++i) {
        origin_[i] = box.min[i] - 2 * cell_;
        dims_[i] = cell(box.max[i], i) + 3;
        cells *= static_cast<double>(dims_[i]);
    }
    if (!(cells <= kMaxCells)) return;  // no band: every query goes to the index of all faces
    covered_.assign(static_cast<std::size_t>(cells), 0);
    const auto at = [&](long long x, long long y, long long z) {
        return static_cast<std::size_t>((z * dims_[1] + y) * dims_[0] + x);
    };
    // The same cells in blocks of kBlock³, so that a face far from every seed is told by a few tests.
    constexpr long long kBlock = 8;
    std::array<long long, 3> blocks{};
    for (int i = 0; i < 3; ++i) blocks[i] = dims_[i] / kBlock + 1;
    std::vector<std::uint8_t> near_block(static_cast<std::size_t>(blocks[0] * blocks[1] * blocks[2]), 0);
    for (const Vec3& p : seeds) {
        const long long x = cell(p.x, 0), y = cell(p.y, 1), z = cell(p.z, 2);
        for (long long dz = -1; dz <= 1; ++dz)
            for (long long dy = -1; dy <= 1; ++dy)
                for (long long dx = -1; dx <= 1; ++dx) {
                    covered_[at(x + dx, y + dy, z + dz)] = 1;
                    near_block[static_cast<std::size_t>(
                        (((z + dz) / kBlock) * blocks[1] + (y + dy) / kBlock) * blocks[0] +
                        (x + dx) / kBlock)] = 1;
                }
    }
    // A face within ε of a point has its box within ε of it on every axis; the margin covers the
    // rounding of the box's bounds (and of the distance that FaceIndex compares with ε).
    const double pad = eps * (1 + 1e-6);
    std::vector<Index> band;
    for (Index f : faces_) {
        const Triangle& t = mesh.triangles[f];
        long long lo[3], hi[3];
        bool outside = false;
        for (int i = 0; i < 3; ++i) {
            const double a = mesh.positions[t[0]][i], b = mesh.positions[t[1]][i],
                         c = mesh.positions[t[2]][i];
            lo[i] = std::max(0LL, cell(std::min({a, b, c}) - pad, i));
            hi[i] = std::min(dims_[i] - 1, cell(std::max({a, b, c}) + pad, i));
            outside |= lo[i] > hi[i];
        }
        if (outside) continue;
        bool near = false;
        for (long long z = lo[2] / kBlock; z <= hi[2] / kBlock && !near; ++z)
            for (long long y = lo[1] / kBlock; y <= hi[1] / kBlock && !near; ++y)
                for (long long x = lo[0] / kBlock; x <= hi[0] / kBlock && !near; ++x)
                    near = near_block[static_cast<std::size_t>((z * blocks[1] + y) * blocks[0] + x)] != 0;
        if (!near) continue;
        near = false;
        for (long long z = lo[2]; z <= hi[2] && !near; ++z)
            for (long long y = lo[1]; y <= hi[1] && !near; ++y)
                for (long long x = lo[0]; x <= hi[0] && !near; ++x) near = covered_[at(x, y, z)] != 0;
        if (near) band.push_back(f);
    }
    band_.emplace(mesh, std::move(band));
}

bool BorderBandIndex::covered(Vec3 p) const {
    if (!band_) return false;
    long long c[3];
    for (int i = 0; i < 3; ++i) {
        c[i] = cell(p[i], i);
        if (!(c[i] >= 0 && c[i] < dims_[i])) return false;
    }
    return covered_[static_cast<std::size_t>((c[2] * dims_[1] + c[1]) * dims_[0] + c[0])] != 0;
}

spatial::ClosestPoint BorderBandIndex::closest(Vec3 p, double max_distance) const {
    if (max_distance <= eps_ && is_finite(p) && covered(p)) return band_->closest(p, max_distance);
    if (!all_) all_.emplace(mesh_, faces_);
    return all_->closest(p, max_distance);
}

spatial::Projection project(const ZipMesh& mesh, const BorderBandIndex& index, Vec3 p, double eps) {
    spatial::Projection out;
    out.closest = index.closest(p, eps);
    if (out.closest.found())
        out.on_border = spatial::is_on_border(mesh, out.closest.face, out.closest.where.feature);
    return out;
}

void clip_group_into(ZipMesh& mesh, const std::vector<std::uint8_t>& group_a,
                     const std::vector<std::uint8_t>& group_b, double eps, const ClipParams& params,
                     ClipReport& report) {
    std::vector<Index> b_faces, a_faces;
    std::size_t a_count = 0;
    for (Index f = 0; f < mesh.face_count(); ++f) {
        if (!mesh.alive(f)) continue;
        if (group_b[mesh.face_scan[f]]) b_faces.push_back(f);
        if (group_a[mesh.face_scan[f]]) ++a_count;
    }
    if (b_faces.empty()) return;
    // B's faces were changed by the previous steps: index them as they are now, those along A's
    // border (where refinement projects) first. The seeds: A's border, a point at least every cell.
    // That pays where B, the scans zipped so far, is much larger than A (all ten: clipping 0.92 ->
    // 0.77 s); for B one scan like A, finding A's border and B's faces along it costs what indexing
    // the rest of B saves, and B is indexed whole.
    std::vector<Vec3> seeds;
    for (Index s = 0; s < group_a.size() && b_faces.size() >= 2 * a_count; ++s)
        if (group_a[s])
            for (const auto& [u, v] : mesh.border_edges(s)) {
                const Vec3 a = mesh.positions[u], b = mesh.positions[v];
                const auto steps = static_cast<int>(std::min(1e4, std::ceil(distance(a, b) / (0.5 * eps))));
                for (int k = 0; k <= steps; ++k)
                    seeds.push_back(a + (static_cast<double>(k) / std::max(steps, 1)) * (b - a));
            }
    const BorderBandIndex b_index(mesh, std::move(b_faces), seeds, eps);
    ClipTarget target{&b_index, group_b};
    Refinement refinement = refine_border(mesh, group_a, target, eps, params);
    report.extended_ends += extend_dangling_ends(mesh, refinement);

    for (Index f = 0; f < mesh.face_count(); ++f)
        if (mesh.alive(f) && group_a[mesh.face_scan[f]]) a_faces.push_back(f);
    const spatial::FaceIndex a_index(mesh, std::move(a_faces));
    const RetriangulationResult r = retriangulate(mesh, target, refinement, a_index, eps);

    ++report.pairs_clipped;
    report.border_edges += refinement.border_edges;
    report.vertices_inserted += refinement.vertices_inserted;
    report.edges_split_midpoint += refinement.midpoint_splits;
    report.faces_clipped += r.faces_clipped;
    report.faces_discarded += r.faces_discarded;
    report.faces_left_unclipped += r.faces_failed;
    report.triangles_created += r.triangles_created;
    for (std::size_t i = 0; i < r.failures.size(); ++i)
        if (r.failures[i])
            report.cut_failures[std::string(cut_failure_name(static_cast<CutFailure>(i)))] += r.failures[i];
    for (std::size_t i = 0; i < refinement.case_counts.size(); ++i)
        report.refinement_cases[std::string(projection_case_name(static_cast<ProjectionCase>(i)))] +=
            refinement.case_counts[i];
    report.vertex_snaps += refinement.vertex_snaps;
    report.samples_merged += refinement.samples_merged;
    report.unassigned_edges += refinement.unassigned_edges;
}

}  // namespace meshzipper::zip
