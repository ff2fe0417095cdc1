// The meshzipper command line. One subcommand per job, each with its own argument struct and its
// own run_* function; main() only parses and maps exceptions to exit codes (exit_codes.h).
//
// To add a subcommand (merge, demo): an XxxArgs struct, add_xxx_command() that binds it to CLI11,
// run_xxx(), and one line each in main(). Subcommands that read meshes share ReadFlags, so that
// --drop-nonfinite and --grid-max-edge mean the same everywhere.
#include <meshzipper/errors.h>
#include <meshzipper/io.h>
#include <meshzipper/mesh.h>
#include <meshzipper/scan.h>
#include <meshzipper/validation.h>
#include <meshzipper/virtual_scanner.h>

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
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <string>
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

/// The scan `info --synthetic` reports: the demo's blob (5 cm, like the bunny) seen by a 200 x 200
/// orthographic scanner with 0.05 mm depth noise and one hole, fixed seed.
InfoRecord synthetic_record() {
    VirtualScanParams p;
    p.viewpoint = {0, 0, 0.3};
    p.look_at = {0, 0, 0};
    p.width = p.height = 0.13;
    p.cols = p.rows = 200;
    p.noise = 5e-5;
    p.seed = 1;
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
    CLI::App* info_cmd = add_info_command(app, info);
    CLI::App* convert_cmd = add_convert_command(app, convert);

    try {
        app.parse(argc, argv);
        if (info_cmd->parsed()) check_info_args(info);
        if (convert_cmd->parsed()) check_convert_args(convert);
    } catch (const CLI::ParseError& e) {
        // CLI11 prints help (code 0) or the error; every parse error is our BadArguments.
        const int code = app.exit(e);
        return code == 0 ? Ok : BadArguments;
    }

    try {
        if (info_cmd->parsed()) return run_info(info);
        if (convert_cmd->parsed()) return run_convert(convert);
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
