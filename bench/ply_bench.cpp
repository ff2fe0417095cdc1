// PLY read speed. At start-up this writes a ~100 MB binary PLY and a smaller ASCII PLY of a
// synthetic grid mesh (positions, normals, colour, confidence) to a temporary folder, then
// measures, in MB/s of file read from memory:
//   BinaryRead         read_ply_buffer on the binary file
//   AsciiReadFastFloat read_ply_buffer on the ASCII file (fast_float / std::from_chars)
//   AsciiIstream       the same ASCII body parsed by a plain std::istringstream >> double loop,
//                      the baseline most hand-written readers amount to
// and prints the ratio of the two ASCII figures. Rates are per CPU time, which a machine shared with
// other jobs distorts less than wall-clock time.
#include <meshzipper/io.h>
#include <meshzipper/mesh.h>

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <unistd.h>

namespace {

using namespace meshzipper;

/// A cols x rows height field with the properties a real scan carries.
TriangleMesh grid_mesh(std::uint32_t cols, std::uint32_t rows) {
    TriangleMesh m;
    const std::size_t n = std::size_t(cols) * rows;
    m.positions.reserve(n);
    for (std::uint32_t r = 0; r < rows; ++r)
        for (std::uint32_t c = 0; c < cols; ++c) {
            const double x = 0.0005 * c, y = 0.0007 * r, z = 0.07 + 0.01 * std::sin(40 * x) * std::cos(30 * y);
            m.positions.push_back({double(float(x)), double(float(y)), double(float(z))});
        }
    const char* float_props[] = {"nx", "ny", "nz", "confidence"};
    for (const char* name : float_props) add_property(m.vertex_properties, name, ScalarType::Float32, n);
    for (const char* name : {"red", "green", "blue"}) add_property(m.vertex_properties, name, ScalarType::UInt8, n);
    for (std::size_t i = 0; i < n; ++i) {
        const double a = 0.001 * double(i);
        m.vertex_properties[0].values[i] = double(float(0.1 * std::sin(a)));
        m.vertex_properties[1].values[i] = double(float(0.1 * std::cos(a)));
        m.vertex_properties[2].values[i] = double(float(0.99));
        m.vertex_properties[3].values[i] = double(float(std::fmod(a, 1.0)));
        for (int k = 4; k < 7; ++k) m.vertex_properties[std::size_t(k)].values[i] = double((i * 7 * std::size_t(k)) % 256);
    }
    m.triangles.reserve(2 * n);
    for (std::uint32_t r = 0; r + 1 < rows; ++r)
        for (std::uint32_t c = 0; c + 1 < cols; ++c) {
            const Index a = r * cols + c, b = a + 1, d = a + cols;
            m.triangles.push_back({a, b, d});
            m.triangles.push_back({b, d + 1, d});
        }
    m.comments = {"meshzipper PLY benchmark"};
    return m;
}

std::string slurp(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

struct Files {
    std::filesystem::path dir;
    std::string binary, ascii;

    Files() {
        dir = std::filesystem::temp_directory_path() / ("meshzipper_ply_bench_" + std::to_string(::getpid()));
        std::filesystem::create_directories(dir);
        {
            // 1320 x 1330 vertices x 31 bytes + 2 triangles x 13 bytes each: about 100 MB.
            const TriangleMesh big = grid_mesh(1320, 1330);
            write_mesh((dir / "big_binary.ply").string(), big);
        }
        {
            WriteOptions ascii_options;
            ascii_options.ply_encoding = PlyEncoding::Ascii;
            write_mesh((dir / "ascii.ply").string(), grid_mesh(500, 500), ascii_options);
        }
        binary = slurp((dir / "big_binary.ply").string());
        ascii = slurp((dir / "ascii.ply").string());
        std::printf("generated %s: binary %.1f MB, ASCII %.1f MB\n", dir.string().c_str(), double(binary.size()) / 1e6,
                    double(ascii.size()) / 1e6);
    }
    ~Files() {
        std::error_code ec;
        std::filesystem::remove_all(dir, ec);
    }
};

Files* g_files = nullptr;

void BinaryRead(benchmark::State& state) {
    const std::string& data = g_files->binary;
    for (auto _ : state) {
        Scan s = read_ply_buffer(data.data(), data.size(), "big_binary.ply");
        benchmark::DoNotOptimize(s.mesh.positions.data());
    }
    state.SetBytesProcessed(std::int64_t(state.iterations()) * std::int64_t(data.size()));
}

void AsciiReadFastFloat(benchmark::State& state) {
    const std::string& data = g_files->ascii;
    for (auto _ : state) {
        Scan s = read_ply_buffer(data.data(), data.size(), "ascii.ply");
        benchmark::DoNotOptimize(s.mesh.positions.data());
    }
    state.SetBytesProcessed(std::int64_t(state.iterations()) * std::int64_t(data.size()));
}

void AsciiIstream(benchmark::State& state) {
    const std::string& data = g_files->ascii;
    const std::string body = data.substr(data.find("end_header\n") + 11);
    for (auto _ : state) {
        std::istringstream in(body);
        double v = 0, sum = 0;
        std::size_t count = 0;
        while (in >> v) {
            sum += v;
            ++count;
        }
        benchmark::DoNotOptimize(sum);
        benchmark::DoNotOptimize(count);
    }
    state.SetBytesProcessed(std::int64_t(state.iterations()) * std::int64_t(body.size()));
}

BENCHMARK(BinaryRead)->Unit(benchmark::kMillisecond);
BENCHMARK(AsciiReadFastFloat)->Unit(benchmark::kMillisecond);
BENCHMARK(AsciiIstream)->Unit(benchmark::kMillisecond);

/// The console output, plus the MB/s of every run kept for the summary line.
class RecordingReporter : public benchmark::ConsoleReporter {
public:
    void ReportRuns(const std::vector<Run>& runs) override {
        for (const Run& r : runs) {
            const auto it = r.counters.find("bytes_per_second");
            if (it != r.counters.end()) mb_per_s[r.benchmark_name()] = it->second.value / 1e6;
        }
        ConsoleReporter::ReportRuns(runs);
    }
    std::map<std::string, double> mb_per_s;
};

double find_rate(const std::map<std::string, double>& rates, const std::string& prefix) {
    for (const auto& [name, rate] : rates)
        if (name.rfind(prefix, 0) == 0) return rate;
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    Files files;
    g_files = &files;
    RecordingReporter reporter;
    benchmark::RunSpecifiedBenchmarks(&reporter);
    const double binary = find_rate(reporter.mb_per_s, "BinaryRead");
    const double fast = find_rate(reporter.mb_per_s, "AsciiReadFastFloat");
    const double baseline = find_rate(reporter.mb_per_s, "AsciiIstream");
    std::printf("\n(MB = 10^6 bytes; the table above uses 2^20)\n");
    const auto line = [](const char* what, double rate) {
        if (rate > 0) std::printf("%s: %.0f MB/s\n", what, rate);
    };
    line("binary read", binary);
    line("ASCII read (fast_float)", fast);
    line("ASCII istringstream >> double", baseline);
    if (fast > 0 && baseline > 0) std::printf("ASCII fast_float / istringstream: %.1fx\n", fast / baseline);
    benchmark::Shutdown();
    g_files = nullptr;
    return 0;
}
