// The crossing search of relaxation / untangling / repair, crossings_of(mesh, band) (a hand-written
// hash grid of the band's boxes, src/cleaning/crossing_search.cpp), against what it replaced in
// 7a5141c: CGAL's box_intersection_d (CGAL 5.5) of the band's boxes with other faces' boxes,
// followed by the same exact test (triangles_cross of src/cleaning/patches.h). All return the same
// pairs (checked before any timing; the benchmarks SkipWithError on a mismatch).
//
// Two inputs, both from the bunny pair bun000 + bun045 (MESHZIPPER_DATA_DIR/bunny/data/bun.conf):
//   case 0  zipper() on the pair (default parameters), its output (~103k faces) rebuilt as a
//           ZipMesh. The band, marked face_seam and asked about, is the faces with a vertex that is
//           not an original sample (made by refinement / clipping / repair, found by exact position)
//           or with vertices of both scans (zipped faces): ~9.4k faces. (It would be grown by vertex
//           rings to 2000 faces if smaller.) Untangling already removed the crossings, so none are
//           found, but the box stage and the exact tests it leads to are those of a seam query.
//   case 1  the two scans as read, overlapping and not zippered (~156k faces). The band is the faces
//           of bun045 within about two spacings of bun000's border (~14k faces): there the two
//           surfaces interleave, so thousands of pairs cross, as before untangling.
// Searches, side by side in one run:
//   grid_with_exact         crossings_of(mesh, band) as the library does it today;
//   cgal_with_exact         box_intersection_d of the band against every alive face, + triangles_cross;
//   cgal_near_with_exact    the same against only the faces in a hash-grid cell that a band box
//                           spans (how crossings_of called box_intersection_d before 7a5141c);
//   cgal_boxes_only, cgal_near_boxes_only   the box stage alone (candidates counted, no exact test);
//   exact_only              triangles_cross over the candidate pairs, listed beforehand: the exact
//                           stage all searches share. grid_with_exact - exact_only is the grid's
//                           box stage, which cannot be called on its own from outside src/.
// Counters: pairs (crossing pairs found; candidates for the box-only cases), band_boxes, all_boxes
// (alive faces), candidates. The ratios (CPU time, medians when repeated) are printed at the end.
#include "cleaning/crossing_search.h"
#include "cleaning/patches.h"
#include "core/zip_mesh.h"

#include <meshzipper/io.h>
#include <meshzipper/zipper.h>

#include <CGAL/box_intersection_d.h>
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <unordered_set>
#include <utility>
#include <vector>

namespace {

using namespace meshzipper;
using Pairs = std::vector<std::pair<Index, Index>>;
using Box = CGAL::Box_intersection_d::Box_with_info_d<double, 3, Index>;

struct Fixture {
    std::string name;
    std::string error;      // non-empty: the data is missing or the two searches disagree
    std::size_t seeds = 0;  // band faces before growing it
    zip::ZipMesh mesh;
    std::vector<Index> band;
    Pairs candidates;  // box-overlapping pairs (f < g), one a band face, one a seam face
    Pairs crossings;   // what both searches return
};

struct PositionHash {
    std::size_t operator()(const Vec3& p) const {
        std::uint64_t h = 0;
        for (int i = 0; i < 3; ++i) h = (h ^ std::bit_cast<std::uint64_t>(p[i])) * 0x9E3779B97F4A7C15ull;
        return static_cast<std::size_t>(h);
    }
};
struct PositionEqual {
    bool operator()(const Vec3& a, const Vec3& b) const { return a.x == b.x && a.y == b.y && a.z == b.z; }
};

CGAL::Bbox_3 bbox_of(const zip::ZipMesh& mesh, Index f) {
    const zip::FaceBox b = zip::face_box(mesh, mesh.triangles[f]);
    return {b.min.x, b.min.y, b.min.z, b.max.x, b.max.y, b.max.z};
}

/// Which faces box_intersection_d gets as the second sequence.
enum class Others {
    all,   // every alive face
    near,  // the alive faces in a grid cell that a band face's box spans (the code before 7a5141c)
};

/// The alive faces whose boxes span a cell of a hash grid that a band box spans, the cell being
/// the largest extent of the band's boxes: what crossings_of gave box_intersection_d before 7a5141c.
std::vector<Box> near_boxes(const zip::ZipMesh& mesh, const std::vector<Box>& query) {
    double extent = 0;
    for (const Box& b : query)
        for (int i = 0; i < 3; ++i) extent = std::max(extent, b.bbox().max(i) - b.bbox().min(i));
    const double cell = std::max(extent, 1e-12);
    const auto lo = [&](const CGAL::Bbox_3& b) { return zip::grid_cell(b.xmin(), b.ymin(), b.zmin(), cell); };
    const auto hi = [&](const CGAL::Bbox_3& b) { return zip::grid_cell(b.xmax(), b.ymax(), b.zmax(), cell); };
    std::unordered_set<zip::GridCell, zip::GridCellHash> occupied;
    for (const Box& b : query) {
        const zip::GridCell l = lo(b.bbox()), h = hi(b.bbox());
        for (long long x = l.x; x <= h.x; ++x)
            for (long long y = l.y; y <= h.y; ++y)
                for (long long z = l.z; z <= h.z; ++z) occupied.insert({x, y, z});
    }
    std::vector<Box> near;
    for (Index g = 0; g < mesh.face_count(); ++g) {
        if (!mesh.alive(g)) continue;
        const CGAL::Bbox_3 bb = bbox_of(mesh, g);
        const zip::GridCell l = lo(bb), h = hi(bb);
        bool hit = false;
        for (long long x = l.x; x <= h.x && !hit; ++x)
            for (long long y = l.y; y <= h.y && !hit; ++y)
                for (long long z = l.z; z <= h.z && !hit; ++z) hit = occupied.count({x, y, z}) != 0;
        if (hit) near.emplace_back(bb, g);
    }
    return near;
}

/// Calls fn(f, g) for every pair of a band face and an alive face whose closed boxes overlap, each
/// unordered pair once, at least one of the two a seam face: the candidates of the exact test.
template <class Fn>
void cgal_candidates(const zip::ZipMesh& mesh, const std::vector<Index>& band, Others others, Fn&& fn) {
    std::vector<Box> query, all;
    std::vector<std::uint8_t> in_band(mesh.face_count(), 0);
    query.reserve(band.size());
    for (Index f : band) {
        in_band[f] = 1;
        query.emplace_back(bbox_of(mesh, f), f);
    }
    if (others == Others::near) {
        all = near_boxes(mesh, query);
    } else {
        all.reserve(mesh.alive_faces);
        for (Index g = 0; g < mesh.face_count(); ++g)
            if (mesh.alive(g)) all.emplace_back(bbox_of(mesh, g), g);
    }
    CGAL::box_intersection_d(
        query.begin(), query.end(), all.begin(), all.end(), [&](const Box& a, const Box& b) {
            const Index f = a.info(), g = b.info();
            // A pair of two band faces is met from both sides: keep it from the lower one.
            if (f == g || (in_band[g] && g < f) || (!mesh.face_seam[f] && !mesh.face_seam[g])) return;
            fn(f, g);
        });
}

Pairs cgal_crossings(const zip::ZipMesh& mesh, const std::vector<Index>& band, Others others) {
    Pairs out;
    cgal_candidates(mesh, band, others, [&](Index f, Index g) {
        if (zip::triangles_cross(mesh, mesh.triangles[f], mesh.triangles[g]))
            out.emplace_back(std::min(f, g), std::max(f, g));
    });
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

/// The bunny pair, bun000 and bun045, read once.
const std::vector<Scan>& bunny_pair() {
    static const std::vector<Scan> scans = [] {
        const std::filesystem::path conf = std::filesystem::path(MESHZIPPER_DATA_DIR) / "bunny/data/bun.conf";
        std::vector<Scan> all =
            std::filesystem::exists(conf) ? load_project(conf.string()) : std::vector<Scan>{};
        if (all.size() > 2) all.resize(2);
        return all;
    }();
    return scans;
}

/// Case 0: the zippered pair, the band around its seam (see the header comment).
void make_zippered(Fixture& fx, const std::vector<Scan>& scans) {
    std::unordered_set<Vec3, PositionHash, PositionEqual> samples;
    for (const Scan& s : scans) samples.insert(s.mesh.positions.begin(), s.mesh.positions.end());
    const ZipperResult zipped = zipper(scans);
    // The output as a one-scan ZipMesh, with the provenance zipper() wrote.
    Scan out;
    out.mesh = zipped.mesh;
    out.name = "bun000+bun045 zippered";
    fx.mesh = zip::build_zip_mesh({out});
    zip::ZipMesh& m = fx.mesh;
    for (Index v = 0; v < m.vertex_count(); ++v) {
        m.vertex_original[v] = samples.count(m.positions[v]) ? 1 : 0;
        if (!zipped.mesh.vertex_scan.empty()) m.vertex_scan[v] = zipped.mesh.vertex_scan[v];
    }
    std::vector<std::uint8_t> seam(m.face_count(), 0);
    for (Index f = 0; f < m.face_count(); ++f) {
        const Triangle& t = m.triangles[f];
        const bool made = !m.vertex_original[t[0]] || !m.vertex_original[t[1]] || !m.vertex_original[t[2]];
        const bool mixed =
            m.vertex_scan[t[0]] != m.vertex_scan[t[1]] || m.vertex_scan[t[1]] != m.vertex_scan[t[2]];
        seam[f] = made || mixed;
    }
    fx.seeds = static_cast<std::size_t>(std::count(seam.begin(), seam.end(), 1));
    // Grown by vertex rings to a band of a few thousand faces, the size of the seam queries.
    for (;;) {
        const auto count = static_cast<std::size_t>(std::count(seam.begin(), seam.end(), 1));
        if (count >= 2000 || count == 0) break;
        std::vector<std::uint8_t> touched(m.vertex_count(), 0);
        for (Index f = 0; f < m.face_count(); ++f)
            if (seam[f])
                for (Index v : m.triangles[f]) touched[v] = 1;
        for (Index f = 0; f < m.face_count(); ++f)
            for (Index v : m.triangles[f]) seam[f] |= touched[v];
    }
    for (Index f = 0; f < m.face_count(); ++f) {
        m.face_seam[f] = seam[f];
        if (seam[f]) fx.band.push_back(f);
    }
}

/// Case 1: the two scans as read (overlapping, not zippered), the band the faces of bun045 within
/// about two spacings of bun000's border: where the two surfaces interleave and many faces cross.
void make_overlap(Fixture& fx, const std::vector<Scan>& scans) {
    fx.mesh = zip::build_zip_mesh(scans);
    zip::ZipMesh& m = fx.mesh;
    const double cell = 2 * m.scans[0].spacing;
    std::unordered_set<zip::GridCell, zip::GridCellHash> near_border;
    for (auto [u, v] : m.border_edges(0)) {
        (void)v;
        const zip::GridCell c = zip::grid_cell(m.positions[u], cell);
        for (long long x = -1; x <= 1; ++x)
            for (long long y = -1; y <= 1; ++y)
                for (long long z = -1; z <= 1; ++z) near_border.insert({c.x + x, c.y + y, c.z + z});
    }
    for (Index f = 0; f < m.face_count(); ++f) {
        if (!m.alive(f) || m.face_scan[f] != 1) continue;
        bool near = false;
        for (Index v : m.triangles[f]) near |= near_border.count(zip::grid_cell(m.positions[v], cell)) != 0;
        if (near) {
            m.face_seam[f] = 1;
            fx.band.push_back(f);
        }
    }
    fx.seeds = fx.band.size();
}

const std::vector<Fixture>& fixtures() {
    static const std::vector<Fixture> fixed = [] {
        std::vector<Fixture> all(2);
        const std::vector<Scan>& scans = bunny_pair();
        all[0].name = "zippered pair, seam band";
        all[1].name = "raw overlapping pair, band of bun045 along bun000's border";
        for (std::size_t k = 0; k < all.size(); ++k) {
            Fixture& fx = all[k];
            if (scans.size() < 2) {
                fx.error = "bunny/data/bun.conf not found under MESHZIPPER_DATA_DIR";
                continue;
            }
            if (k == 0)
                make_zippered(fx, scans);
            else
                make_overlap(fx, scans);
            const zip::ZipMesh& m = fx.mesh;
            cgal_candidates(m, fx.band, Others::all, [&](Index f, Index g) {
                fx.candidates.emplace_back(std::min(f, g), std::max(f, g));
            });
            std::sort(fx.candidates.begin(), fx.candidates.end());
            const Pairs grid = zip::crossings_of(m, fx.band);
            const Pairs cgal = cgal_crossings(m, fx.band, Others::all);
            const Pairs cgal_near = cgal_crossings(m, fx.band, Others::near);
            std::printf(
                "case %zu (%s): %zu alive faces, %zu band faces (%zu before growing), %zu candidate pairs, "
                "crossing pairs: grid %zu, CGAL %zu, CGAL near %zu\n",
                k, fx.name.c_str(), m.alive_faces, fx.band.size(), fx.seeds, fx.candidates.size(),
                grid.size(), cgal.size(), cgal_near.size());
            if (fx.band.empty())
                fx.error = "empty band";
            else if (grid != cgal)
                fx.error = "crossings_of and box_intersection_d + triangles_cross disagree";
            fx.crossings = grid;
        }
        return all;
    }();
    return fixed;
}

bool ready(benchmark::State& state, const Fixture& fx) {
    if (fx.error.empty()) return true;
    state.SkipWithError(fx.error.c_str());
    return false;
}

void counters(benchmark::State& state, const Fixture& fx, std::size_t pairs) {
    state.SetLabel(fx.name);
    state.counters["pairs"] = static_cast<double>(pairs);
    state.counters["band_boxes"] = static_cast<double>(fx.band.size());
    state.counters["all_boxes"] = static_cast<double>(fx.mesh.alive_faces);
    state.counters["candidates"] = static_cast<double>(fx.candidates.size());
}

void BM_grid_with_exact(benchmark::State& state) {
    const Fixture& fx = fixtures()[static_cast<std::size_t>(state.range(0))];
    if (!ready(state, fx)) return;
    std::size_t pairs = 0;
    for (auto _ : state) {
        const Pairs p = zip::crossings_of(fx.mesh, fx.band);
        pairs = p.size();
        benchmark::DoNotOptimize(p.data());
    }
    counters(state, fx, pairs);
}

void cgal_with_exact(benchmark::State& state, Others others) {
    const Fixture& fx = fixtures()[static_cast<std::size_t>(state.range(0))];
    if (!ready(state, fx)) return;
    std::size_t pairs = 0;
    for (auto _ : state) {
        const Pairs p = cgal_crossings(fx.mesh, fx.band, others);
        pairs = p.size();
        benchmark::DoNotOptimize(p.data());
    }
    counters(state, fx, pairs);
}

void cgal_boxes_only(benchmark::State& state, Others others) {
    const Fixture& fx = fixtures()[static_cast<std::size_t>(state.range(0))];
    if (!ready(state, fx)) return;
    std::size_t found = 0;
    for (auto _ : state) {
        std::size_t n = 0;
        cgal_candidates(fx.mesh, fx.band, others, [&](Index, Index) { ++n; });
        found = n;
        benchmark::DoNotOptimize(n);
    }
    counters(state, fx, found);
    if (found != fx.candidates.size()) state.SkipWithError("box stage found another number of candidates");
}

void BM_cgal_with_exact(benchmark::State& state) { cgal_with_exact(state, Others::all); }
void BM_cgal_near_with_exact(benchmark::State& state) { cgal_with_exact(state, Others::near); }
void BM_cgal_boxes_only(benchmark::State& state) { cgal_boxes_only(state, Others::all); }
void BM_cgal_near_boxes_only(benchmark::State& state) { cgal_boxes_only(state, Others::near); }

void BM_exact_only(benchmark::State& state) {
    const Fixture& fx = fixtures()[static_cast<std::size_t>(state.range(0))];
    if (!ready(state, fx)) return;
    std::size_t pairs = 0;
    for (auto _ : state) {
        std::size_t n = 0;
        for (auto [f, g] : fx.candidates)
            n += zip::triangles_cross(fx.mesh, fx.mesh.triangles[f], fx.mesh.triangles[g]);
        pairs = n;
        benchmark::DoNotOptimize(n);
    }
    counters(state, fx, pairs);
    if (pairs != fx.crossings.size()) state.SkipWithError("exact tests found another number of crossings");
}

BENCHMARK(BM_grid_with_exact)->ArgName("case")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_cgal_with_exact)->ArgName("case")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_cgal_near_with_exact)->ArgName("case")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_cgal_boxes_only)->ArgName("case")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_cgal_near_boxes_only)->ArgName("case")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_exact_only)->ArgName("case")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

/// The console output, plus the medians (or the single runs) kept for the ratios printed at the end.
class RatioReporter : public benchmark::ConsoleReporter {
public:
    RatioReporter() : ConsoleReporter(isatty(STDOUT_FILENO) ? OO_ColorTabular : OO_Tabular) {}
    void ReportRuns(const std::vector<Run>& runs) override {
        ConsoleReporter::ReportRuns(runs);
        for (const Run& r : runs) {
            const bool median = r.run_type == Run::RT_Aggregate && r.aggregate_name == "median";
            if (!median && r.run_type != Run::RT_Iteration) continue;
            const std::string key = r.run_name.function_name + "/" + r.run_name.args;
            if (!median && medians_.count(key)) continue;
            ms_[key] = r.GetAdjustedCPUTime() * seconds(r.time_unit) * 1e3;
            if (median) medians_.insert(key);
        }
    }

    void print_ratios() const {
        for (std::size_t k = 0; k < fixtures().size(); ++k) {
            const auto get = [&](const char* name) {
                const auto it = ms_.find(std::string(name) + "/case:" + std::to_string(k));
                return it == ms_.end() ? 0.0 : it->second;
            };
            const double grid = get("BM_grid_with_exact"), cgal = get("BM_cgal_with_exact");
            const double cgal_boxes = get("BM_cgal_boxes_only"), exact = get("BM_exact_only");
            const double near = get("BM_cgal_near_with_exact"), near_boxes = get("BM_cgal_near_boxes_only");
            if (grid <= 0 || cgal <= 0 || cgal_boxes <= 0 || exact <= 0 || near <= 0 || near_boxes <= 0)
                continue;
            std::printf("\ncase %zu, %s (CPU ms%s):\n", k, fixtures()[k].name.c_str(),
                        medians_.empty() ? "" : ", medians");
            std::printf("  grid + exact %.2f, CGAL box_intersection_d + exact %.2f: CGAL/grid = %.2f\n", grid,
                        cgal, cgal / grid);
            std::printf(
                "  CGAL on the faces near the band (as before 7a5141c) + exact %.2f: CGAL near/grid = %.2f\n",
                near, near / grid);
            std::printf("  box stage: CGAL near %.2f = %.2f x the exact tests\n", near_boxes,
                        near_boxes / exact);
            std::printf(
                "  box stage: CGAL %.2f = %.2f x the exact tests (%.2f); grid ~%.2f (grid + exact - exact) "
                "= %.2f x the exact tests\n",
                cgal_boxes, cgal_boxes / exact, exact, grid - exact, (grid - exact) / exact);
        }
    }

private:
    static double seconds(benchmark::TimeUnit unit) {
        switch (unit) {
            case benchmark::kNanosecond:
                return 1e-9;
            case benchmark::kMicrosecond:
                return 1e-6;
            case benchmark::kMillisecond:
                return 1e-3;
            case benchmark::kSecond:
                return 1.0;
        }
        return 1.0;
    }
    std::map<std::string, double> ms_;
    std::unordered_set<std::string> medians_;
};

}  // namespace

int main(int argc, char** argv) {
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    fixtures();  // the zippering and the agreement check, before any timing
    RatioReporter reporter;
    benchmark::RunSpecifiedBenchmarks(&reporter);
    reporter.print_ratios();
    benchmark::Shutdown();
    return 0;
}
