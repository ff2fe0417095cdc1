// The whole pipeline, zipper(), on the real bunny: the pair bun000 + bun045 and all ten scans of
// bun.conf. Per-stage seconds (from ZipperReport::times), faces in and out, and the process's peak
// RSS are reported as counters, so one run shows where the time goes. The baseline it is compared
// with (Open3D's screened Poisson on the same points) is in bench/run_pipeline_bench.sh, because it
// runs in another process; see bench/README.md.
//
// Each case runs once per repetition (a run takes seconds); quote the median of the repetitions.
#include <meshzipper/io.h>
#include <meshzipper/zipper.h>

#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <filesystem>
#include <string>
#include <vector>

namespace {

using namespace meshzipper;

/// The ten aligned scans, read once: reading ASCII PLY is not what this bench measures.
const std::vector<Scan>& bunny_scans() {
    static const std::vector<Scan> scans = [] {
        const std::filesystem::path conf = std::filesystem::path(MESHZIPPER_DATA_DIR) / "bunny/data/bun.conf";
        return std::filesystem::exists(conf) ? load_project(conf.string()) : std::vector<Scan>{};
    }();
    return scans;
}

/// Peak resident set of this process so far, in MB (Linux reports ru_maxrss in KiB). It only grows,
/// so it includes the loaded scans and every earlier case.
double peak_rss_mb() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

void report_counters(benchmark::State& state, const ZipperReport& report) {
    std::size_t faces_in = 0;
    for (const ScanSummary& s : report.scans) faces_in += s.input_faces;
    state.counters["faces_in"] = static_cast<double>(faces_in);
    state.counters["faces_out"] = static_cast<double>(report.output_check.faces);
    state.counters["non_manifold_edges"] = static_cast<double>(report.output_check.non_manifold_edges);
    for (const StageTime& t : report.times) state.counters["s_" + t.stage] = t.seconds;
    state.counters["peak_rss_MB"] = peak_rss_mb();
}

/// zipper() on the first `count` scans of bun.conf (bun000 and bun045 come first), with `threads`
/// worker threads (ZipperParams::threads; 0 = all cores). Issue 3 asks for the pair's time on one
/// core, so each case runs with threads:1 next to the default.
void BM_zipper_bunny(benchmark::State& state) {
    const std::vector<Scan>& all = bunny_scans();
    const auto count = static_cast<std::size_t>(state.range(0));
    ZipperParams params;
    params.threads = static_cast<int>(state.range(1));
    if (all.size() < count) {
        state.SkipWithError("bunny/data/bun.conf not found under MESHZIPPER_DATA_DIR");
        return;
    }
    ZipperReport last;
    for (auto _ : state) {
        state.PauseTiming();  // the copy is setup: zipper() takes its scans by value
        std::vector<Scan> scans(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(count));
        state.ResumeTiming();
        ZipperResult result = zipper(std::move(scans), params);
        benchmark::DoNotOptimize(result.mesh.triangles.data());
        state.PauseTiming();
        last = std::move(result.report);  // destroying the mesh is not part of the zipper either
        result = {};
        state.ResumeTiming();
    }
    report_counters(state, last);
}

BENCHMARK(BM_zipper_bunny)
    ->ArgNames({"scans", "threads"})
    ->Args({2, 0})
    ->Args({2, 1})
    ->Args({10, 0})
    ->Args({10, 1})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->Repetitions(3)
    ->ReportAggregatesOnly(true);

}  // namespace

BENCHMARK_MAIN();
