// The meshzipper command line. One subcommand per job, each with its own argument struct and its
// own run_* function; main() only parses and maps exceptions to exit codes (exit_codes.h).
//
// To add a subcommand: an XxxArgs struct, add_xxx_command() that binds it to CLI11,
// run_xxx(), and one line each in main(). Subcommands that read meshes share ReadFlags, so that
// --drop-nonfinite and --grid-max-edge mean the same everywhere.
#include <meshzipper/errors.h>
#include <meshzipper/io.h>
#include <meshzipper/mesh.h>
#include <meshzipper/params.h>
#include <meshzipper/scan.h>
#include <meshzipper/validation.h>
#include <meshzipper/virtual_scanner.h>
#include <meshzipper/zipper.h>

// GCC 12 at -O2 reports a "potential null pointer dereference" inside libstdc++ when it inlines
// CLI11's string splitting (a false positive in code that is not ours); -Werror would make it fatal.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnull-dereference"
#endif
#include <CLI/CLI.hpp>
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <random>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "exit_codes.h"

namespace meshzipper::cli {
namespace {

using Json = nlohmann::ordered_json;  // keys in the order written: stable, readable output

// ---------------------------------------------------------------------------------------------
// Shared argument pieces

/// How meshes are read, as the command line spells it.
struct ReadFlags {
    bool drop_nonfinite = false;
    double grid_max_edge = RangeGridOptions{}.max_edge_factor;
};

void add_read_flags(CLI::App& cmd, ReadFlags& flags) {
    cmd.add_flag("--drop-nonfinite", flags.drop_nonfinite,
                 "Drop vertices with NaN/Inf coordinates (and their faces) instead of failing");
    cmd.add_option("--grid-max-edge", flags.grid_max_edge,
                   "Range grids: drop triangles with an edge longer than X times the median grid step "
                   "(0 keeps all)")
        ->type_name("X")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str();
}

ReadOptions make_read_options(const ReadFlags& flags) {
    ReadOptions options;
    options.non_finite = flags.drop_nonfinite ? NonFinitePolicy::Drop : NonFinitePolicy::Error;
    options.range_grid.max_edge_factor = flags.grid_max_edge;
    return options;
}

std::string lower_extension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return ext;
}

/// A CLI11 check that the file name ends in `ext` (the file itself is only opened later, so that a
/// missing file is an I/O failure, exit code 4, like every other unreadable file).
CLI::Validator extension_is(const std::string& ext) {
    return CLI::Validator(
        [ext](std::string& path) -> std::string {
            return lower_extension(path) == ext ? std::string() : "expected a " + ext + " file: " + path;
        },
        "", "extension " + ext);
}

/// An alignment project (--conf F or --aln F); both load the same way, the flag only states the
/// format, and the two exclude each other.
struct ProjectFlags {
    std::string conf;
    std::string aln;
    const std::string& path() const { return conf.empty() ? aln : conf; }
    bool given() const { return !path().empty(); }
};

void add_project_flags(CLI::App& cmd, ProjectFlags& flags, const std::string& what) {
    CLI::Option* conf = cmd.add_option("--conf", flags.conf, "Stanford .conf alignment file: " + what)
                            ->type_name("F")
                            ->check(extension_is(".conf"));
    CLI::Option* aln = cmd.add_option("--aln", flags.aln, "MeshLab .aln alignment file: " + what)
                           ->type_name("F")
                           ->check(extension_is(".aln"));
    conf->excludes(aln);
}

void set_footer(CLI::App& cmd) { cmd.footer(kExitCodeHelp); }

// ---------------------------------------------------------------------------------------------
// meshzipper info

struct InfoArgs {
    std::vector<std::string> files;
    ProjectFlags project;
    bool synthetic = false;
    bool json = false;
    ReadFlags read;
};

CLI::App* add_info_command(CLI::App& app, InfoArgs& args) {
    CLI::App* cmd =
        app.add_subcommand("info", "Report counts, properties and topology checks of meshes or scans");
    cmd->add_option("FILE", args.files, "Meshes or scans to report (.ply .obj .off .stl)");
    add_project_flags(*cmd, args.project, "report every scan it names, aligned");
    cmd->add_flag("--synthetic", args.synthetic,
                  "Also report a scan of a bumpy blob taken by the built-in virtual scanner (needs no file)");
    cmd->add_flag("--json", args.json, "Print one JSON object per mesh, one per line, instead of text");
    add_read_flags(*cmd, args.read);
    set_footer(*cmd);
    return cmd;
}

/// What info reports about one mesh: the checks plus what the reader saw.
struct InfoRecord {
    std::string source;  ///< the path as given, or a description of the synthetic scan
    Scan scan;
    ReadReport report;
};

std::vector<std::string> property_list(const TriangleMesh& mesh, bool vertex) {
    std::vector<std::string> out;
    const auto add = [&out](const std::string& name, ScalarType t) {
        out.push_back(name + ":" + std::string(scalar_type_name(t)));
    };
    if (vertex)
        for (const char* c : {"x", "y", "z"}) add(c, mesh.position_type);
    for (const PropertyArray& p : vertex ? mesh.vertex_properties : mesh.face_properties) add(p.name, p.type);
    if (vertex ? !mesh.vertex_scan.empty() : !mesh.face_scan.empty()) add("scan", ScalarType::Int32);
    return out;
}

Json to_json(Vec3 v) { return Json::array({v.x, v.y, v.z}); }

Json info_json(const InfoRecord& r, const MeshCheck& c) {
    const TriangleMesh& m = r.scan.mesh;
    Json j;
    j["source"] = r.source;
    j["name"] = r.scan.name;
    j["vertices"] = c.vertices;
    j["faces"] = c.faces;
    j["unreferenced_vertices"] = c.unreferenced_vertices;
    j["bbox"] =
        c.bbox.empty() ? Json(nullptr) : Json{{"min", to_json(c.bbox.min)}, {"max", to_json(c.bbox.max)}};
    j["bbox_diagonal"] = c.bbox.diagonal();
    j["vertex_properties"] = property_list(m, true);
    j["face_properties"] = property_list(m, false);
    j["median_edge"] = c.median_edge;
    j["boundary_edges"] = c.boundary_edges;
    j["boundary_loops"] = c.boundary_loops;
    j["connected_components"] = c.connected_components;
    j["non_manifold_edges"] = c.non_manifold_edges;
    j["non_manifold_vertices"] = c.non_manifold_vertices;
    j["duplicate_faces"] = c.duplicate_faces;
    j["degenerate_faces"] = c.degenerate_faces;
    j["inconsistent_orientation_edges"] = c.inconsistent_orientation_edges;
    j["is_manifold"] = c.is_manifold();
    j["is_clean"] = c.is_clean();
    j["comments"] = m.comments.size();
    j["obj_info"] = m.obj_info.size();
    j["range_grid"] =
        r.scan.grid ? Json{{"cols", r.scan.grid->cols}, {"rows", r.scan.grid->rows}} : Json(nullptr);
    j["transform_applied"] = r.scan.transform_applied;
    j["read"] = {{"dropped_non_finite_vertices", r.report.dropped_non_finite_vertices},
                 {"dropped_faces", r.report.dropped_faces},
                 {"triangulated_polygons", r.report.triangulated_polygons},
                 {"grid_triangles_dropped", r.report.grid_triangles_dropped},
                 {"warnings", r.report.warnings}};
    return j;
}

std::string join(const std::vector<std::string>& items) {
    if (items.empty()) return "(none)";
    std::string s;
    for (const std::string& i : items) s += (s.empty() ? "" : " ") + i;
    return s;
}

std::string fmt(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

std::string fmt(Vec3 v) { return "(" + fmt(v.x) + ", " + fmt(v.y) + ", " + fmt(v.z) + ")"; }

void print_info_text(std::ostream& out, const InfoRecord& r, const MeshCheck& c) {
    const TriangleMesh& m = r.scan.mesh;
    const auto line = [&out](const char* key, const std::string& value) {
        out << "  " << key << std::string(24 - std::string(key).size(), ' ') << value << '\n';
    };
    out << r.source << (r.source == r.scan.name ? "" : " (" + r.scan.name + ")") << '\n';
    line("vertices", std::to_string(c.vertices));
    line("faces", std::to_string(c.faces));
    line("unreferenced vertices", std::to_string(c.unreferenced_vertices));
    line("bbox", c.bbox.empty()
                     ? "(empty)"
                     : fmt(c.bbox.min) + " .. " + fmt(c.bbox.max) + ", diagonal " + fmt(c.bbox.diagonal()));
    line("vertex properties", join(property_list(m, true)));
    line("face properties", join(property_list(m, false)));
    line("median edge", fmt(c.median_edge));
    line("boundary",
         std::to_string(c.boundary_edges) + " edges in " + std::to_string(c.boundary_loops) + " loops");
    line("components", std::to_string(c.connected_components));
    line("non-manifold", std::to_string(c.non_manifold_edges) + " edges, " +
                             std::to_string(c.non_manifold_vertices) + " vertices" +
                             (c.is_manifold() ? " (manifold)" : ""));
    line("duplicate faces", std::to_string(c.duplicate_faces));
    line("degenerate faces", std::to_string(c.degenerate_faces));
    line("inconsistent edges", std::to_string(c.inconsistent_orientation_edges) + " (orientation)");
    line("comments / obj_info",
         std::to_string(m.comments.size()) + " / " + std::to_string(m.obj_info.size()));
    line("range grid", r.scan.grid
                           ? std::to_string(r.scan.grid->cols) + " x " + std::to_string(r.scan.grid->rows)
                           : std::string("no"));
    if (r.report.grid_triangles_dropped > 0)
        line("grid triangles dropped", std::to_string(r.report.grid_triangles_dropped) + " (edge limit)");
    if (r.report.dropped_non_finite_vertices > 0)
        line("non-finite dropped", std::to_string(r.report.dropped_non_finite_vertices) + " vertices, " +
                                       std::to_string(r.report.dropped_faces) + " faces");
    if (r.report.triangulated_polygons > 0)
        line("polygons fanned", std::to_string(r.report.triangulated_polygons));
}

/// The scanner of the demo and of `info --synthetic`: 200 x 200 samples over 13 cm (the blob is
/// 5 cm, like the bunny, so the spacing is about 0.65 mm, near the bunny's 0.5 mm), 0.05 mm depth
/// noise, looking at the origin. The demo takes fewer samples (kDemoSamples) to stay quick.
VirtualScanParams blob_scanner(Vec3 viewpoint, Vec3 up, std::uint64_t seed) {
    VirtualScanParams p;
    p.viewpoint = viewpoint;
    p.look_at = {0, 0, 0};
    p.up = up;
    p.width = p.height = 0.13;
    p.cols = p.rows = 200;
    p.noise = 5e-5;
    p.seed = seed;
    return p;
}

/// The scan `info --synthetic` reports: the demo's blob (5 cm, like the bunny) seen from +z by the
/// demo's scanner, with one hole, fixed seed.
InfoRecord synthetic_record() {
    VirtualScanParams p = blob_scanner({0, 0, 0.3}, {0, 1, 0}, 1);
    p.holes.push_back({0.35, 0.6, 0.06});
    InfoRecord r;
    r.source = "synthetic: blob r=0.05 bumps=0.15, 200x200 orthographic scan from +z, noise 5e-05, 1 hole";
    r.scan = virtual_scan(make_blob({0, 0, 0}, 0.05, 0.15), p, "synthetic_blob");
    apply_transform(r.scan);  // report it where the blob is, centred on the origin
    return r;
}

void report(const InfoRecord& r, bool json) {
    const MeshCheck c = check_mesh(r.scan.mesh);
    for (const std::string& w : r.report.warnings) std::cerr << "meshzipper: warning: " << w << '\n';
    if (json)
        std::cout << info_json(r, c).dump() << '\n';
    else
        print_info_text(std::cout, r, c);
    std::cout.flush();
}

int run_info(const InfoArgs& args) {
    const ReadOptions options = make_read_options(args.read);
    // Each mesh is reported as soon as it is read, so a failure later on leaves the earlier reports.
    for (const std::string& path : args.files) {
        InfoRecord r;
        r.source = path;
        r.scan = read_scan(path, options, &r.report);
        report(r, args.json);
    }
    if (args.project.given())
        for (Scan& scan : load_project(args.project.path(), options)) {
            InfoRecord r;
            r.source = args.project.path() + ": " + scan.name;
            r.scan = std::move(scan);
            report(r, args.json);
        }
    if (args.synthetic) report(synthetic_record(), args.json);
    return Ok;
}

/// A usage error found after parsing (a combination CLI11 cannot express): exit code 2.
[[noreturn]] void bad_usage(const std::string& command, const std::string& what) {
    throw CLI::ValidationError(command, what);
}

void check_info_args(const InfoArgs& args) {
    if (args.files.empty() && !args.project.given() && !args.synthetic)
        bad_usage("info", "nothing to report: give FILE..., --conf F, --aln F or --synthetic");
}

// ---------------------------------------------------------------------------------------------
// meshzipper convert

struct ConvertArgs {
    std::vector<std::string> files;  ///< IN OUT, or OUT alone with a project
    ProjectFlags project;
    bool ascii = false;
    ReadFlags read;

    const std::string& output() const { return files.back(); }
};

CLI::App* add_convert_command(CLI::App& app, ConvertArgs& args) {
    CLI::App* cmd = app.add_subcommand(
        "convert",
        "Convert a mesh to another format, or write all scans of an aligned project into one mesh");
    cmd->add_option("FILES", args.files,
                    "IN OUT, or only OUT with --conf/--aln (format by extension: .ply .obj .off .stl)")
        ->type_name("PATH")
        ->required();
    add_project_flags(*cmd, args.project, "merge every scan it names, aligned, into OUT");
    cmd->add_flag("--ascii", args.ascii,
                  "Write ASCII PLY / STL instead of binary (other formats are text anyway)");
    add_read_flags(*cmd, args.read);
    cmd->footer(
        std::string(
            "Forms:\n"
            "  meshzipper convert [OPTIONS] IN OUT\n"
            "  meshzipper convert [OPTIONS] --conf F OUT   (or --aln F)\n"
            "The second writes every scan of the project, aligned (not zippered), into OUT; a PLY\n"
            "gets a per-vertex and per-face int property 'scan' (the scan's place in the file).\n\n") +
        kExitCodeHelp);
    return cmd;
}

void check_convert_args(const ConvertArgs& args) {
    if (args.project.given() && args.files.size() != 1)
        bad_usage("convert", "with --conf/--aln give only OUT (the project names the inputs)");
    if (!args.project.given() && args.files.size() != 2) bad_usage("convert", "give IN and OUT");
}

/// All scans of a project in one mesh, with the scan index of every vertex and face.
TriangleMesh merge_project(const std::string& path, std::vector<Scan> scans) {
    TriangleMesh all;
    all.comments.push_back("meshzipper convert: the scans of " +
                           std::filesystem::path(path).filename().string() + ", aligned, not zippered");
    for (std::size_t i = 0; i < scans.size(); ++i) {
        TriangleMesh& m = scans[i].mesh;
        m.vertex_scan.assign(m.positions.size(), static_cast<Index>(i));
        m.face_scan.assign(m.triangles.size(), static_cast<Index>(i));
        if (i == 0) all.position_type = m.position_type;
        append_mesh(all, m);
        all.comments.push_back("scan " + std::to_string(i) + " " + scans[i].name);
    }
    return all;
}

int run_convert(const ConvertArgs& args) {
    const ReadOptions options = make_read_options(args.read);
    WriteOptions write;
    if (args.ascii) {
        write.ply_encoding = PlyEncoding::Ascii;
        write.stl_binary = false;
    }
    if (args.project.given()) {
        write_mesh(args.output(),
                   merge_project(args.project.path(), load_project(args.project.path(), options)), write);
    } else {
        ReadReport report;
        const Scan scan = read_scan(args.files.front(), options, &report);
        for (const std::string& w : report.warnings) std::cerr << "meshzipper: warning: " << w << '\n';
        write_mesh(args.output(), scan.mesh, write);
    }
    return Ok;
}

// ---------------------------------------------------------------------------------------------
// Shared by merge and demo: run the zipper with progress, write the mesh and the report, summarise.

/// Output formats write_mesh knows, checked before a long run rather than after it.
bool is_mesh_extension(const std::string& ext) {
    return ext == ".ply" || ext == ".obj" || ext == ".off" || ext == ".stl";
}

/// A file is written into an existing folder only: a typo in -o should fail now, not after minutes
/// of zippering (IoError, exit 4, as the write itself would).
void require_parent_folder(const std::string& path) {
    const std::filesystem::path parent = std::filesystem::absolute(path).parent_path();
    std::error_code ec;
    if (!std::filesystem::is_directory(parent, ec))
        throw IoError(path + ": cannot write here: folder " + parent.string() + " does not exist");
}

/// Writes text through a temporary file in the same folder that is renamed over `path` only when
/// complete, as write_mesh does, so a reader never sees half a report.
void write_text_atomically(const std::string& path, const std::string& text) {
    const std::string temp = path + ".tmp" + std::to_string(std::random_device{}() % 1000000);
    {
        std::ofstream out(temp, std::ios::binary | std::ios::trunc);
        if (!out) throw IoError(path + ": cannot open for writing: " + std::strerror(errno));
        out << text;
        out.flush();
        if (!out) {
            out.close();
            std::remove(temp.c_str());
            throw IoError(path + ": write failed");
        }
    }
    std::error_code ec;
    std::filesystem::rename(temp, path, ec);
    if (ec) {
        std::remove(temp.c_str());
        throw IoError(path + ": cannot rename the finished file into place: " + ec.message());
    }
}

/// Prints "stage... done (x.xx s)" on stderr. The zipper reports each stage at fraction 0 and 1;
/// fractions in between (if a stage ever reports them) are not printed, to keep one line per stage.
class StageProgress {
public:
    void operator()(std::string_view stage, double fraction) {
        if (fraction <= 0) {
            if (open_) std::cerr << '\n';
            std::cerr << "  " << stage << "... " << std::flush;
            begin_ = Clock::now();
            open_ = true;
        } else if (fraction >= 1 && open_) {
            std::cerr << "done (" << seconds_text(seconds_since(begin_)) << " s)\n";
            open_ = false;
        }
    }

    void break_line() {
        if (open_) std::cerr << '\n';
        open_ = false;
    }

    using Clock = std::chrono::steady_clock;
    static double seconds_since(Clock::time_point t) {
        return std::chrono::duration<double>(Clock::now() - t).count();
    }
    static std::string seconds_text(double s) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.2f", s);
        return buf;
    }

private:
    bool open_ = false;
    Clock::time_point begin_;
};

/// Where a zipper run writes, and how loudly.
struct ZipOutput {
    std::string mesh_path;
    std::string report_path;  ///< empty: no report
    WriteOptions write;
    bool quiet = false;
};

std::string with_thousands(std::size_t n) {
    std::string digits = std::to_string(n), out;
    for (std::size_t i = 0; i < digits.size(); ++i) {
        if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
        out += digits[i];
    }
    return out;
}

/// The one-paragraph summary: what went in, what came out, with which ε, and where it went.
std::string summary_text(const ZipperReport& r, const ZipOutput& out, double read_seconds,
                         const char* read_label) {
    std::size_t faces_in = 0;
    for (const ScanSummary& s : r.scans) faces_in += s.input_faces;
    double zip_seconds = 0;
    for (const StageTime& t : r.times) zip_seconds += t.seconds;
    const MeshCheck& c = r.output_check;
    std::string s = "Zippered " + std::to_string(r.scans.size()) + " scan" +
                    (r.scans.size() == 1 ? "" : "s") + " (" + with_thousands(faces_in) + " faces) into " +
                    with_thousands(c.faces) + " faces and " + with_thousands(c.vertices) +
                    " vertices with epsilon " + fmt(r.epsilon);
    if (r.spacing > 0)
        s += " (" + fmt(r.epsilon / r.spacing) + " x the sample spacing " + fmt(r.spacing) + ")";
    s += ". The mesh has " + std::to_string(c.boundary_loops) + " boundary loop" +
         (c.boundary_loops == 1 ? "" : "s") + ", " + std::to_string(c.connected_components) + " component" +
         (c.connected_components == 1 ? "" : "s") + ", " + std::to_string(c.non_manifold_edges) +
         " non-manifold edges and " + std::to_string(c.non_manifold_vertices) + " non-manifold vertices";
    if (!r.warnings.empty()) s += "; " + std::to_string(r.warnings.size()) + " warning(s) above";
    s += ". Total " + StageProgress::seconds_text(read_seconds + zip_seconds) + " s (" + read_label + " " +
         StageProgress::seconds_text(read_seconds) + " s, zippering " +
         StageProgress::seconds_text(zip_seconds) + " s). Mesh written to " + out.mesh_path;
    s += out.report_path.empty() ? " (no report: use --report R.json)."
                                 : ", report to " + out.report_path + ".";
    return s;
}

/// Records provenance in the file's comments: the tool, ε, and which scan index is which name.
void add_provenance_comments(TriangleMesh& mesh, const ZipperReport& r, const std::string& command) {
    mesh.comments.push_back("meshzipper " + command + ": zippered, epsilon " + fmt(r.epsilon));
    for (std::size_t i = 0; i < r.scans.size(); ++i)
        mesh.comments.push_back("scan " + std::to_string(i) + " " + r.scans[i].name);
}

/// Zippers, writes the mesh (and report), prints warnings and the summary. Returns the report.
ZipperReport zip_and_write(std::vector<Scan> scans, ZipperParams params, const ZipOutput& out,
                           const std::string& command, double read_seconds, const char* read_label) {
    StageProgress progress;
    if (!out.quiet) {
        params.progress = [&progress](std::string_view stage, double f) { progress(stage, f); };
        std::cerr << "meshzipper " << command << ": zippering " << scans.size() << " scans\n";
    }
    ZipperResult result = [&] {
        try {
            return zipper(std::move(scans), params);
        } catch (...) {
            progress.break_line();  // the error message gets a line of its own
            throw;
        }
    }();
    for (const std::string& w : result.report.warnings) std::cerr << "meshzipper: warning: " << w << '\n';

    add_provenance_comments(result.mesh, result.report, command);
    const StageProgress::Clock::time_point write_begin = StageProgress::Clock::now();
    if (!out.quiet) std::cerr << "  writing... " << std::flush;
    write_mesh(out.mesh_path, result.mesh, out.write);
    if (!out.report_path.empty()) write_text_atomically(out.report_path, result.report.to_json() + "\n");
    if (!out.quiet)
        std::cerr << "done (" << StageProgress::seconds_text(StageProgress::seconds_since(write_begin))
                  << " s)\n";
    if (!out.quiet)
        std::cout << summary_text(result.report, out, read_seconds, read_label) << '\n' << std::flush;
    return std::move(result.report);
}

// ---------------------------------------------------------------------------------------------
// meshzipper merge

/// "0.002" (absolute), "1%" (of the bounding-box diagonal) or "3x" (times the sample spacing); the
/// value must be positive and finite.
std::optional<Length> parse_length(const std::string& text) {
    if (text.empty()) return std::nullopt;
    Length::Unit unit = Length::Unit::Absolute;
    std::string number = text;
    const char last = char(std::tolower(static_cast<unsigned char>(text.back())));
    if (last == '%' || last == 'x') {
        unit = last == '%' ? Length::Unit::PercentOfDiagonal : Length::Unit::TimesSpacing;
        number.pop_back();
    }
    if (number.empty() || std::isspace(static_cast<unsigned char>(number.front()))) return std::nullopt;
    char* end = nullptr;
    errno = 0;
    const double value = std::strtod(number.c_str(), &end);
    if (errno != 0 || end != number.c_str() + number.size() || !std::isfinite(value) || !(value > 0))
        return std::nullopt;
    return Length{value, unit};
}

/// Every criterion with what it makes win the overlap, for --help and for the error message.
constexpr std::pair<QualityCriterion, const char*> kCriteria[] = {
    {QualityCriterion::Default, "view angle x distance from the border (Turk & Levoy's weights)"},
    {QualityCriterion::Order, "earlier scans (command line / project order) win"},
    {QualityCriterion::ReverseOrder, "later scans win"},
    {QualityCriterion::BorderDistance, "faces far from their scan's own border win (seam runs mid-way)"},
    {QualityCriterion::Confidence, "per-vertex 'confidence'/'quality' from the file wins"},
    {QualityCriterion::ViewAngle, "faces seen head-on by their scanner win"},
    {QualityCriterion::AspectRatio, "well-shaped faces win"},
    {QualityCriterion::Resolution, "the finer scan wins"},
};

std::string criterion_help() {
    std::string s = "Criteria (--criterion NAME): which face of an overlap survives erosion:\n";
    for (const auto& [c, text] : kCriteria) {
        const std::string name(criterion_name(c));
        s += "  " + name + std::string(name.size() < 17 ? 17 - name.size() : 1, ' ') + text + "\n";
    }
    return s;
}

struct MergeArgs {
    std::vector<std::string> files;
    ProjectFlags project;
    std::string output;
    std::string epsilon;  ///< empty: ZipperParams{}.epsilon
    std::string criterion = "default";
    std::string report;
    int threads = ZipperParams{}.threads;
    bool ascii = false;
    bool quiet = false;
    bool no_clean = false;
    std::size_t min_component_faces = PreprocessParams{}.min_component_faces;
    ReadFlags read;
};

CLI::Validator length_validator() {
    return CLI::Validator(
        [](std::string& text) -> std::string {
            return parse_length(text)
                       ? std::string()
                       : "expected a positive length: 0.002 (absolute), 1% (of the bounding-box "
                         "diagonal) or 3x (times the sample spacing), got '" +
                             text + "'";
        },
        "", "length");
}

CLI::Validator criterion_validator() {
    return CLI::Validator(
        [](std::string& name) -> std::string {
            if (parse_criterion(name)) return {};
            std::string known;
            for (const auto& c : kCriteria)
                known += (known.empty() ? "" : ", ") + std::string(criterion_name(c.first));
            return "unknown criterion '" + name + "' (known: " + known + ")";
        },
        "", "criterion");
}

CLI::App* add_merge_command(CLI::App& app, MergeArgs& args) {
    CLI::App* cmd = app.add_subcommand(
        "merge", "Zipper aligned, overlapping scans into one conforming triangle mesh (Marras et al. 2010)");
    cmd->add_option("FILE", args.files,
                    "Scans already in one frame (.ply .obj .off .stl); a <file>.xf beside a file is applied");
    add_project_flags(*cmd, args.project, "zipper every scan it names, aligned");
    cmd->add_option("-o,--output", args.output,
                    "The zippered mesh (.ply .obj .off .stl; PLY keeps 'scan' per "
                    "vertex and face)")
        ->type_name("OUT")
        ->required();
    cmd->add_option("--epsilon", args.epsilon,
                    "Distance under which a point counts as lying on another scan: 0.002 (absolute, in the "
                    "scans' units), 1% (of the bounding-box diagonal, MeshLab's default) or 3x (times the "
                    "median edge length). Default 3x: it must exceed the alignment error and noise (a good "
                    "registration agrees to ~0.2 x the spacing) but stay below the object's features")
        ->type_name("X")
        ->check(length_validator());
    cmd->add_option("--criterion", args.criterion, "Which face of an overlap survives erosion (list below)")
        ->type_name("NAME")
        ->check(criterion_validator())
        ->capture_default_str();
    cmd->add_option("--report", args.report,
                    "Also write the run's report (counts, per-stage seconds, warnings) "
                    "as JSON")
        ->type_name("R.json");
    cmd->add_option(
           "--threads", args.threads,
           "Worker threads for the parallel parts of the zipper (today only the spatial index builds; "
           "the stages are sequential; 0 = all cores)")
        ->type_name("N")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str();
    cmd->add_flag("--ascii", args.ascii, "Write ASCII PLY / STL instead of binary");
    cmd->add_flag("--quiet", args.quiet,
                  "No progress and no summary; warnings and errors still go to stderr");
    cmd->add_flag(
        "--no-clean", args.no_clean,
        "Skip seam cleaning (edge flips, collapses, slides of made vertices and removal of redundant "
        "input samples under bad seam triangles, §2.3); "
        "the repair of cracks and the untangling of crossings still run");
    cmd->add_option("--min-component-faces", args.min_component_faces,
                    "Before zippering, drop connected pieces of a scan with fewer faces (scanner debris)")
        ->type_name("N")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str();
    add_read_flags(*cmd, args.read);
    cmd->footer(std::string("Forms:\n"
                            "  meshzipper merge [OPTIONS] FILE... -o OUT\n"
                            "  meshzipper merge [OPTIONS] --conf F -o OUT   (or --aln F)\n"
                            "Progress goes to stderr, the summary to stdout.\n") +
                criterion_help() + "\n" + kExitCodeHelp);
    return cmd;
}

void check_merge_args(const MergeArgs& args) {
    if (args.project.given() && !args.files.empty())
        bad_usage("merge", "give either FILE... or --conf/--aln, not both");
    if (!args.project.given() && args.files.empty())
        bad_usage("merge", "nothing to merge: give FILE... or --conf F");
    if (!is_mesh_extension(lower_extension(args.output)))
        bad_usage("merge", "-o " + args.output + ": the extension must be .ply, .obj, .off or .stl");
}

ZipperParams merge_params(const MergeArgs& args) {
    ZipperParams params;
    if (!args.epsilon.empty()) params.epsilon = *parse_length(args.epsilon);  // validated at parse time
    params.erosion.criterion = *parse_criterion(args.criterion);
    params.threads = args.threads;
    params.cleaning.enabled = !args.no_clean;
    params.preprocess.min_component_faces = args.min_component_faces;
    return params;
}

int run_merge(const MergeArgs& args) {
    ZipOutput out;
    out.mesh_path = args.output;
    out.report_path = args.report;
    out.quiet = args.quiet;
    if (args.ascii) {
        out.write.ply_encoding = PlyEncoding::Ascii;
        out.write.stl_binary = false;
    }
    require_parent_folder(out.mesh_path);
    if (!out.report_path.empty()) require_parent_folder(out.report_path);

    const ReadOptions options = make_read_options(args.read);
    const auto read_begin = StageProgress::Clock::now();
    std::vector<Scan> scans =
        args.project.given() ? load_project(args.project.path(), options) : load_scans(args.files, options);
    const double read_seconds = StageProgress::seconds_since(read_begin);
    // Printed after the fact, so that a read error starts its own line.
    if (!out.quiet)
        std::cerr << "meshzipper merge: read " << scans.size() << " scans ("
                  << StageProgress::seconds_text(read_seconds) << " s)\n";
    zip_and_write(std::move(scans), merge_params(args), out, "merge", read_seconds, "reading");
    return Ok;
}

// ---------------------------------------------------------------------------------------------
// meshzipper demo

constexpr std::uint32_t kDemoSamples = 150;  ///< per side of each demo scan's grid

struct DemoArgs {
    std::string dir = ".";
};

CLI::App* add_demo_command(CLI::App& app, DemoArgs& args) {
    CLI::App* cmd = app.add_subcommand(
        "demo",
        "Scan a built-in bumpy blob from 5 viewpoints with the virtual scanner and zipper the scans "
        "(needs no data)");
    cmd->add_option("-o,--output-dir", args.dir,
                    "Folder for demo.ply and demo_report.json (created if missing)")
        ->type_name("DIR")
        ->capture_default_str();
    cmd->footer(std::string("The scans: a 5 cm blob, 150 x 150 orthographic range grids every 90 degrees\n"
                            "around +y and one from above, 0.05 mm depth noise; zippered with the default\n"
                            "parameters. Takes a few seconds.\n") +
                kExitCodeHelp);
    return cmd;
}

/// Five views: four every 90 degrees around +y (a turntable, like the bunny's) and one from above.
/// Each orthographic view sees almost a hemisphere, so neighbouring views overlap by about half and
/// everything but the underside is seen at least twice. 150 x 150 samples keep the demo to seconds.
std::vector<Scan> demo_scans() {
    const VirtualSurface blob = make_blob({0, 0, 0}, 0.05, 0.15);
    constexpr double kDistance = 0.3;
    const Vec3 around[] = {{0, 0, kDistance}, {kDistance, 0, 0}, {0, 0, -kDistance}, {-kDistance, 0, 0}};
    std::vector<Scan> scans;
    for (int k = 0; k < 4; ++k) {
        VirtualScanParams p = blob_scanner(around[k], {0, 1, 0}, 1 + k);
        p.cols = p.rows = kDemoSamples;
        scans.push_back(virtual_scan(blob, p, "turntable_" + std::to_string(90 * k)));
    }
    VirtualScanParams top = blob_scanner({0, kDistance, 0}, {0, 0, -1}, 5);
    top.cols = top.rows = kDemoSamples;
    scans.push_back(virtual_scan(blob, top, "top"));
    for (Scan& s : scans) apply_transform(s);  // the scanner poses are exact: the "alignment" is perfect
    return scans;
}

int run_demo(const DemoArgs& args) {
    std::error_code ec;
    std::filesystem::create_directories(args.dir, ec);
    if (ec) throw IoError(args.dir + ": cannot create the folder: " + ec.message());
    ZipOutput out;
    out.mesh_path = (std::filesystem::path(args.dir) / "demo.ply").string();
    out.report_path = (std::filesystem::path(args.dir) / "demo_report.json").string();

    const auto scan_begin = StageProgress::Clock::now();
    std::cerr << "meshzipper demo: scanning a bumpy blob from 5 viewpoints... " << std::flush;
    std::vector<Scan> scans = demo_scans();
    const double scan_seconds = StageProgress::seconds_since(scan_begin);
    std::cerr << "done (" << StageProgress::seconds_text(scan_seconds) << " s)\n";
    zip_and_write(std::move(scans), ZipperParams{}, out, "demo", scan_seconds, "scanning");
    std::cout
        << "Wrote " << out.mesh_path << " and " << out.report_path
        << ". View the mesh in MeshLab, colouring by the per-vertex 'scan' property to see the seams.\n";
    return Ok;
}

// ---------------------------------------------------------------------------------------------

int report_error(const char* kind, const std::exception& e, int code) {
    std::cerr << "meshzipper: " << kind << ": " << e.what() << '\n';
    return code;
}

int run(int argc, char** argv) {
    CLI::App app(
        "meshzipper: zipper aligned range scans into one mesh (Turk & Levoy 1994, Marras et al. 2010)",
        "meshzipper");
    app.require_subcommand(1);
    set_footer(app);

    InfoArgs info;
    ConvertArgs convert;
    MergeArgs merge;
    DemoArgs demo;
    CLI::App* info_cmd = add_info_command(app, info);
    CLI::App* convert_cmd = add_convert_command(app, convert);
    CLI::App* merge_cmd = add_merge_command(app, merge);
    CLI::App* demo_cmd = add_demo_command(app, demo);

    try {
        app.parse(argc, argv);
        if (info_cmd->parsed()) check_info_args(info);
        if (convert_cmd->parsed()) check_convert_args(convert);
        if (merge_cmd->parsed()) check_merge_args(merge);
    } catch (const CLI::ParseError& e) {
        // CLI11 prints help (code 0) or the error; every parse error is our BadArguments.
        const int code = app.exit(e);
        return code == 0 ? Ok : BadArguments;
    }

    try {
        if (info_cmd->parsed()) return run_info(info);
        if (convert_cmd->parsed()) return run_convert(convert);
        if (merge_cmd->parsed()) return run_merge(merge);
        if (demo_cmd->parsed()) return run_demo(demo);
        return BadArguments;  // require_subcommand(1) makes this unreachable
    } catch (const InvalidInput& e) {
        return report_error("invalid input", e, BadInput);
    } catch (const IoError& e) {
        return report_error("I/O error", e, IoFailure);
    } catch (const meshzipper::InternalError& e) {
        return report_error("internal error", e, InternalError);
    } catch (const std::exception& e) {
        return report_error("internal error", e, InternalError);
    }
}

}  // namespace
}  // namespace meshzipper::cli

int main(int argc, char** argv) {
    try {
        return meshzipper::cli::run(argc, argv);
    } catch (...) {
        // Anything not derived from std::exception, or thrown while reporting.
        std::cerr << "meshzipper: internal error: unknown exception\n";
        return meshzipper::cli::InternalError;
    }
}
