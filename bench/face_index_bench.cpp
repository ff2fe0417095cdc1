// FaceIndex (Embree 3 point queries, exact double distances) against CGAL's AABB tree, the usual
// choice for closest-point queries on triangles: build time and query throughput on one scan, with
// the ratio printed at the end.
//
// The mesh is the real bun000.ply (40k vertices, 78k faces) when ../shared/data is there, else a
// synthetic 80k-face wavy grid of the same sampling. Queries are erosion-like: points near the
// surface (a vertex moved by up to one spacing), 100k of them, the same for both indices.
#include "core/zip_mesh.h"
#include "spatial/face_index.h"

#include <meshzipper/io.h>
#include <meshzipper/validation.h>

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <random>
#include <string>
#include <vector>

namespace {

using namespace meshzipper;

using K = CGAL::Simple_cartesian<double>;
using CgalTriangles = std::vector<K::Triangle_3>;
using Primitive = CGAL::AABB_triangle_primitive<K, CgalTriangles::const_iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

struct Fixture {
    std::string source;
    zip::ZipMesh mesh;
    std::vector<Index> faces;
    CgalTriangles triangles;
    std::vector<Vec3> queries;
    double spacing = 0;
};

Scan synthetic_scan() {
    // 200 x 200 cells = 80k faces, 0.5 mm spacing, gently curved like a scan.
    constexpr int n = 200;
    constexpr double h = 0.0005;
    Scan s;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
            const double x = i * h, y = j * h;
            s.mesh.positions.push_back({x, y, 0.01 * std::sin(40 * x) * std::cos(30 * y)});
        }
    const auto id = [](int i, int j) { return static_cast<Index>(j * (n + 1) + i); };
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            s.mesh.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
            s.mesh.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
        }
    s.name = "synthetic 200x200 grid";
    return s;
}

const Fixture& fixture() {
    static const Fixture fx = [] {
        Fixture f;
        const std::filesystem::path bunny = std::filesystem::path(MESHZIPPER_BENCH_DATA) / "bunny/data/bun000.ply";
        Scan scan = std::filesystem::exists(bunny) ? read_scan(bunny.string()) : synthetic_scan();
        f.source = scan.name + " (" + std::to_string(scan.mesh.triangles.size()) + " faces)";
        f.mesh = zip::build_zip_mesh({scan});
        f.spacing = f.mesh.scans[0].spacing;
        for (Index i = 0; i < f.mesh.face_count(); ++i) {
            f.faces.push_back(i);
            const Triangle& t = f.mesh.triangles[i];
            const auto p = [&](int j) {
                const Vec3 v = f.mesh.positions[t[j]];
                return K::Point_3(v.x, v.y, v.z);
            };
            f.triangles.emplace_back(p(0), p(1), p(2));
        }
        std::mt19937 rng(1234);
        std::uniform_int_distribution<std::size_t> pick(0, f.mesh.vertex_count() - 1);
        std::uniform_real_distribution<double> offset(-f.spacing, f.spacing);
        for (int i = 0; i < 100000; ++i) {
            const Vec3 v = f.mesh.positions[pick(rng)];
            f.queries.push_back({v.x + offset(rng), v.y + offset(rng), v.z + offset(rng)});
        }
        return f;
    }();
    return fx;
}

Tree build_cgal(const Fixture& f) {
    Tree tree(f.triangles.cbegin(), f.triangles.cend());
    tree.build();
    tree.accelerate_distance_queries();
    return tree;
}

void BM_BuildEmbree(benchmark::State& state) {
    const Fixture& f = fixture();
    for (auto _ : state) {
        spatial::FaceIndex index(f.mesh, f.faces);
        benchmark::DoNotOptimize(index);
    }
    state.SetLabel(f.source);
}

void BM_BuildCgal(benchmark::State& state) {
    const Fixture& f = fixture();
    for (auto _ : state) {
        Tree tree = build_cgal(f);
        benchmark::DoNotOptimize(tree);
    }
    state.SetLabel(f.source);
}

// Unbounded closest point: what CGAL's closest_point answers. Erosion's queries are bounded by ε,
// which only helps Embree (the query sphere starts small), so this is the conservative comparison.
void BM_QueryEmbree(benchmark::State& state) {
    const Fixture& f = fixture();
    const spatial::FaceIndex index(f.mesh, f.faces);
    std::size_t i = 0;
    for (auto _ : state) {
        benchmark::DoNotOptimize(index.closest(f.queries[i], std::numeric_limits<double>::infinity()));
        if (++i == f.queries.size()) i = 0;
    }
    state.SetItemsProcessed(state.iterations());
}

// Bounded by ε = 3 spacings, as erosion queries are.
void BM_QueryEmbreeEps(benchmark::State& state) {
    const Fixture& f = fixture();
    const spatial::FaceIndex index(f.mesh, f.faces);
    const double eps = 3 * f.spacing;
    std::size_t i = 0;
    for (auto _ : state) {
        benchmark::DoNotOptimize(index.closest(f.queries[i], eps));
        if (++i == f.queries.size()) i = 0;
    }
    state.SetItemsProcessed(state.iterations());
}

void BM_QueryCgal(benchmark::State& state) {
    const Fixture& f = fixture();
    const Tree tree = build_cgal(f);
    std::size_t i = 0;
    for (auto _ : state) {
        const Vec3 q = f.queries[i];
        benchmark::DoNotOptimize(tree.closest_point_and_primitive(K::Point_3(q.x, q.y, q.z)));
        if (++i == f.queries.size()) i = 0;
    }
    state.SetItemsProcessed(state.iterations());
}

BENCHMARK(BM_BuildEmbree)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BuildCgal)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_QueryEmbree);
BENCHMARK(BM_QueryEmbreeEps);
BENCHMARK(BM_QueryCgal);

// The console output plus the figures kept for the ratios printed at the end.
class RatioReporter : public benchmark::ConsoleReporter {
public:
    void ReportRuns(const std::vector<Run>& runs) override {
        ConsoleReporter::ReportRuns(runs);
        for (const Run& r : runs) {
            if (r.run_type != Run::RT_Iteration) continue;
            Figures& fig = figures_[r.run_name.function_name];
            fig.ms = r.GetAdjustedRealTime() * multiplier(r.time_unit) * 1e3;
            if (auto it = r.counters.find("items_per_second"); it != r.counters.end()) fig.per_second = it->second;
        }
    }

    void print_ratios() const {
        const auto get = [&](const char* name) {
            const auto it = figures_.find(name);
            return it == figures_.end() ? Figures{} : it->second;
        };
        const Figures be = get("BM_BuildEmbree"), bc = get("BM_BuildCgal");
        const Figures qe = get("BM_QueryEmbree"), qee = get("BM_QueryEmbreeEps"), qc = get("BM_QueryCgal");
        std::printf("\nFaceIndex (Embree 3) vs CGAL AABB tree on %s\n", fixture().source.c_str());
        if (be.ms > 0 && bc.ms > 0)
            std::printf("  build:  Embree %.1f ms, CGAL %.1f ms (with accelerate_distance_queries): CGAL/Embree = %.2f\n",
                        be.ms, bc.ms, bc.ms / be.ms);
        if (qe.per_second > 0 && qc.per_second > 0)
            std::printf("  query:  Embree %.0f /s, CGAL %.0f /s: Embree/CGAL = %.2f\n", qe.per_second, qc.per_second,
                        qe.per_second / qc.per_second);
        if (qee.per_second > 0 && qc.per_second > 0)
            std::printf("  query within eps = 3 spacings: Embree %.0f /s: Embree/CGAL = %.2f\n", qee.per_second,
                        qee.per_second / qc.per_second);
    }

private:
    struct Figures {
        double ms = 0;
        double per_second = 0;
    };
    static double multiplier(benchmark::TimeUnit unit) {
        switch (unit) {
            case benchmark::kNanosecond: return 1e-9;
            case benchmark::kMicrosecond: return 1e-6;
            case benchmark::kMillisecond: return 1e-3;
            case benchmark::kSecond: return 1.0;
        }
        return 1.0;
    }
    std::map<std::string, Figures> figures_;
};

// Both indices must agree before their speeds mean anything.
void check_agreement() {
    const Fixture& f = fixture();
    const spatial::FaceIndex index(f.mesh, f.faces);
    const Tree tree = build_cgal(f);
    std::size_t mismatches = 0;
    double worst = 0;
    for (std::size_t i = 0; i < 2000; ++i) {
        const Vec3 q = f.queries[i];
        const double de = index.closest(q, std::numeric_limits<double>::infinity()).distance();
        const double dc = std::sqrt(CGAL::to_double(tree.squared_distance(K::Point_3(q.x, q.y, q.z))));
        const double diff = std::fabs(de - dc);
        worst = std::max(worst, diff);
        if (diff > 1e-9 * (1 + dc)) ++mismatches;
    }
    std::printf("agreement on 2000 queries: %zu mismatches, largest |d_embree - d_cgal| = %.3g\n", mismatches, worst);
}

}  // namespace

int main(int argc, char** argv) {
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    check_agreement();
    RatioReporter reporter;
    benchmark::RunSpecifiedBenchmarks(&reporter);
    reporter.print_ratios();
    benchmark::Shutdown();
    return 0;
}
