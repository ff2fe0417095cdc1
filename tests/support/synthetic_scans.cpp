#include "support/synthetic_scans.h"

#include <meshzipper/errors.h>
#include <meshzipper/mesh.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <utility>

namespace meshzipper::test {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// Random numbers drawn from the raw 64-bit output of mt19937_64, which the standard specifies bit for
/// bit, instead of std::uniform_real_distribution / std::normal_distribution, whose algorithms differ
/// between standard libraries: a seed then means the same scans with libstdc++ and libc++.
class Random {
public:
    explicit Random(std::uint64_t seed) : engine_(seed) {}
    /// Uniform in [0, 1), 53 random bits.
    double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
    double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
    /// Standard normal by Box-Muller (one of the pair is dropped: simpler, and speed does not matter).
    double normal() {
        const double u1 = 1.0 - uniform();  // (0, 1]: log is finite
        const double u2 = uniform();
        return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
    }
    bool chance(double p) { return uniform() < p; }

private:
    std::mt19937_64 engine_;
};

/// One rectangular grid patch to build.
struct GridSpec {
    std::string name;
    Index index = 0;                 ///< provenance: position in the returned vector
    double x0 = 0, y0 = 0, width = 1, height = 1;
    double spacing = 0.02;
    double noise = 0;
    double z_offset = 0;             ///< added to the true height (the hole patch is lifted)
    /// Samples for which this returns true are not taken (holes).
    std::function<bool(double x, double y)> removed;
    Transform misalign;              ///< applied after sampling; becomes to_world
    bool attributes = true;
    Surface surface;
};

/// A distinct colour per scan index, so that a test can see where the output's colours came from.
std::array<double, 3> scan_colour(Index index) {
    static constexpr std::array<std::array<double, 3>, 6> palette{
        {{230, 60, 50}, {40, 160, 70}, {50, 90, 220}, {220, 180, 30}, {150, 60, 190}, {30, 180, 190}}};
    return palette[index % palette.size()];
}

Scan build_grid_scan(const GridSpec& spec, Random& random) {
    if (!(spec.spacing > 0) || !(spec.width > 0) || !(spec.height > 0))
        throw InvalidInput("synthetic grid " + spec.name + ": spacing, width and height must be positive");
    // The step is adjusted so that the grid ends exactly on the far side of the rectangle.
    const auto cols = static_cast<std::uint32_t>(std::max(1L, std::lround(spec.width / spec.spacing))) + 1;
    const auto rows = static_cast<std::uint32_t>(std::max(1L, std::lround(spec.height / spec.spacing))) + 1;
    const double dx = spec.width / (cols - 1), dy = spec.height / (rows - 1);

    Scan scan;
    scan.name = spec.name;
    TriangleMesh& mesh = scan.mesh;
    mesh.position_type = ScalarType::Float64;
    RangeGrid grid;
    grid.cols = cols;
    grid.rows = rows;
    grid.cells.assign(std::size_t(cols) * rows, -1);
    std::vector<Vec3> true_normals;
    for (std::uint32_t r = 0; r < rows; ++r) {
        for (std::uint32_t c = 0; c < cols; ++c) {
            const double x = spec.x0 + c * dx, y = spec.y0 + r * dy;
            // Drawn for every grid point, taken or not, so that a hole does not change the noise of
            // the samples that remain.
            const double n = spec.noise > 0 ? spec.noise * random.normal() : 0.0;
            if (spec.removed && spec.removed(x, y)) continue;
            grid.cells[std::size_t(r) * cols + c] = static_cast<std::int32_t>(mesh.positions.size());
            mesh.positions.push_back({x, y, surface_height(x, y, spec.surface) + spec.z_offset + n});
            true_normals.push_back(surface_normal(x, y, spec.surface));
        }
    }
    for (std::uint32_t r = 0; r + 1 < rows; ++r) {
        for (std::uint32_t c = 0; c + 1 < cols; ++c) {
            const std::int32_t v00 = grid.at(r, c), v01 = grid.at(r, c + 1), v10 = grid.at(r + 1, c),
                               v11 = grid.at(r + 1, c + 1);
            // Diagonal (r, c+1)-(r+1, c) in every cell; both triangles counter-clockwise from +z.
            if (v00 >= 0 && v01 >= 0 && v10 >= 0)
                mesh.triangles.push_back({Index(v00), Index(v01), Index(v10)});
            if (v01 >= 0 && v11 >= 0 && v10 >= 0)
                mesh.triangles.push_back({Index(v01), Index(v11), Index(v10)});
        }
    }
    if (mesh.triangles.empty()) throw InvalidInput("synthetic grid " + spec.name + " has no faces left");

    // Samples a hole left without faces are dropped, so that every vertex belongs to the surface.
    std::vector<bool> used(mesh.positions.size(), false);
    for (const Triangle& t : mesh.triangles)
        for (Index v : t) used[v] = true;
    std::vector<std::int32_t> renumber(mesh.positions.size(), -1);
    std::size_t kept = 0;
    for (std::size_t v = 0; v < used.size(); ++v) {
        if (!used[v]) continue;
        renumber[v] = static_cast<std::int32_t>(kept);
        mesh.positions[kept] = mesh.positions[v];
        true_normals[kept] = true_normals[v];
        ++kept;
    }
    mesh.positions.resize(kept);
    true_normals.resize(kept);
    for (Triangle& t : mesh.triangles)
        for (Index& v : t) v = Index(renumber[v]);
    for (std::int32_t& cell : grid.cells)
        if (cell >= 0) cell = renumber[std::size_t(cell)];

    const Transform& m = spec.misalign;
    if (!m.is_identity()) {
        for (Vec3& p : mesh.positions) p = m.apply_point(p);
        for (Vec3& n : true_normals) n = normalized(m.apply_vector(n));
    }

    if (spec.attributes) {
        set_vertex_normals(mesh, true_normals);
        const auto colour = scan_colour(spec.index);
        add_property(mesh.vertex_properties, "red", ScalarType::UInt8, kept, colour[0]);
        add_property(mesh.vertex_properties, "green", ScalarType::UInt8, kept, colour[1]);
        add_property(mesh.vertex_properties, "blue", ScalarType::UInt8, kept, colour[2]);
        // Added last: a reference into vertex_properties would dangle once the vector grows.
        PropertyArray& conf = add_property(mesh.vertex_properties, "confidence", ScalarType::Float32, kept);
        // Confidence falls off towards the patch border, as a scanner's does at grazing angles and
        // silhouettes; computed from the grid cell, not the (possibly misaligned) position, and rounded
        // to float so that it survives a float property exactly.
        for (std::uint32_t r = 0; r < rows; ++r) {
            for (std::uint32_t c = 0; c < cols; ++c) {
                const std::int32_t v = grid.at(r, c);
                if (v < 0) continue;
                const double border = std::min({double(c), double(cols - 1 - c), double(r), double(rows - 1 - r)});
                const double half = 0.5 * double(std::min(cols, rows) - 1);
                conf.values[std::size_t(v)] = cast_to_type(half > 0 ? std::min(1.0, border / half) : 1.0,
                                                           ScalarType::Float32);
            }
        }
    }

    mesh.vertex_scan.assign(mesh.positions.size(), spec.index);
    mesh.face_scan.assign(mesh.triangles.size(), spec.index);
    const Vec3 centre{spec.x0 + 0.5 * spec.width, spec.y0 + 0.5 * spec.height,
                      surface_height(spec.x0 + 0.5 * spec.width, spec.y0 + 0.5 * spec.height, spec.surface)};
    scan.to_world = m;
    scan.transform_applied = true;
    scan.view_direction = normalized(m.apply_vector({0, 0, -1}));
    scan.viewpoint = m.apply_point(centre + Vec3{0, 0, 2.0 * std::max(spec.width, spec.height)});
    scan.grid = std::move(grid);
    return scan;
}

/// Rotation by `degrees` about the z axis through `centre`, then translation by t.
Transform rotation_about_z(double degrees, Vec3 centre, Vec3 t) {
    const double a = degrees * kPi / 180.0, c = std::cos(a), s = std::sin(a);
    const std::array<Scalar, 9> r{c, -s, 0, s, c, 0, 0, 0, 1};
    const Vec3 rc{c * centre.x - s * centre.y, s * centre.x + c * centre.y, centre.z};
    return Transform::from_rotation_translation(r, centre - rc + t);
}

std::function<bool(double, double)> circles_removed(std::vector<GridHole> holes) {
    if (holes.empty()) return {};
    return [holes = std::move(holes)](double x, double y) {
        for (const GridHole& h : holes) {
            const double dx = x - h.center_x, dy = y - h.center_y;
            if (dx * dx + dy * dy < h.radius * h.radius) return true;
        }
        return false;
    };
}

}  // namespace

double surface_height(double x, double y, const Surface& s) {
    return s.amplitude * std::sin(2 * kPi * x / s.wavelength_x) * std::cos(2 * kPi * y / s.wavelength_y) +
           s.tilt_x * x + s.tilt_y * y;
}

Vec3 surface_normal(double x, double y, const Surface& s) {
    const double kx = 2 * kPi / s.wavelength_x, ky = 2 * kPi / s.wavelength_y;
    const double hx = s.amplitude * kx * std::cos(kx * x) * std::cos(ky * y) + s.tilt_x;
    const double hy = -s.amplitude * ky * std::sin(kx * x) * std::sin(ky * y) + s.tilt_y;
    return normalized(Vec3{-hx, -hy, 1.0});
}

std::vector<Scan> overlapping_grids(const OverlapParams& p) {
    if (p.count < 2) throw InvalidInput("overlapping_grids: count must be at least 2");
    if (!(p.overlap > 0 && p.overlap < 1)) throw InvalidInput("overlapping_grids: overlap must be in (0, 1)");
    if (!(p.resolution_ratio > 0)) throw InvalidInput("overlapping_grids: resolution_ratio must be positive");
    Random random(p.seed);
    const double step = p.width * (1.0 - p.overlap);

    // Random holes are drawn first, for all scans, so that the noise stream of each scan does not
    // depend on how many holes the other scans have.
    std::vector<GridHole> holes = p.holes;
    for (std::size_t k = 0; k < p.count; ++k) {
        for (std::size_t i = 0; i < p.random_holes_per_scan; ++i) {
            const double m = 2 * p.random_hole_radius;
            GridHole h;
            h.scan = k;
            h.radius = p.random_hole_radius;
            h.center_x = k * step + random.uniform(std::min(m, 0.5 * p.width), std::max(p.width - m, 0.5 * p.width));
            h.center_y = random.uniform(std::min(m, 0.5 * p.height), std::max(p.height - m, 0.5 * p.height));
            holes.push_back(h);
        }
    }

    std::vector<Scan> scans;
    for (std::size_t k = 0; k < p.count; ++k) {
        GridSpec spec;
        spec.name = "grid" + std::to_string(k);
        spec.index = Index(k);
        spec.x0 = k * step;
        spec.y0 = 0;
        spec.width = p.width;
        spec.height = p.height;
        spec.spacing = k == 0 ? p.spacing : p.spacing * p.resolution_ratio;
        spec.noise = p.noise;
        std::vector<GridHole> mine;
        for (const GridHole& h : holes)
            if (h.scan == k) mine.push_back(h);
        spec.removed = circles_removed(std::move(mine));
        if (k == 1 && (p.misalign_rotation_deg != 0 || !(p.misalign_translation == Vec3{}))) {
            const Vec3 centre{spec.x0 + 0.5 * p.width, 0.5 * p.height, 0};
            spec.misalign = rotation_about_z(p.misalign_rotation_deg, centre, p.misalign_translation);
        }
        spec.attributes = p.attributes;
        spec.surface = p.surface;
        scans.push_back(build_grid_scan(spec, random));
    }
    return scans;
}

std::vector<Scan> hole_patch(const HolePatchParams& p) {
    if (!(p.hole_size > 0 && p.hole_size * p.patch_scale < p.size))
        throw InvalidInput("hole_patch: the patch must be smaller than the dense grid");
    Random random(p.seed);
    const double c = 0.5 * p.size, half = 0.5 * p.hole_size;
    GridSpec dense;
    dense.name = "dense";
    dense.index = 0;
    dense.width = dense.height = p.size;
    dense.spacing = p.spacing;
    dense.noise = p.noise;
    if (p.shape == HolePatchParams::Shape::Square)
        dense.removed = [c, half](double x, double y) { return std::abs(x - c) < half && std::abs(y - c) < half; };
    else
        dense.removed = [c, half](double x, double y) { return (x - c) * (x - c) + (y - c) * (y - c) < half * half; };
    dense.attributes = p.attributes;
    dense.surface = p.surface;

    // One grid cell = one quad = two triangles.
    GridSpec patch;
    patch.name = "patch";
    patch.index = 1;
    const double side = p.hole_size * p.patch_scale;
    patch.x0 = patch.y0 = c - 0.5 * side;
    patch.width = patch.height = side;
    patch.spacing = side;
    patch.z_offset = p.patch_offset >= 0 ? p.patch_offset : 0.1 * p.spacing;
    patch.attributes = p.attributes;
    patch.surface = p.surface;

    std::vector<Scan> scans;
    scans.push_back(build_grid_scan(dense, random));
    scans.push_back(build_grid_scan(patch, random));
    return scans;
}

std::vector<Scan> three_way_overlap(const ThreeWayParams& p) {
    Random random(p.seed);
    const double s = p.size;
    const std::array<std::array<double, 2>, 3> origins{{{0.0, 0.0}, {0.6 * s, 0.0}, {0.3 * s, 0.6 * s}}};
    std::vector<Scan> scans;
    for (std::size_t k = 0; k < 3; ++k) {
        GridSpec spec;
        spec.name = "grid" + std::to_string(k);
        spec.index = Index(k);
        spec.x0 = origins[k][0];
        spec.y0 = origins[k][1];
        spec.width = spec.height = s;
        spec.spacing = p.spacing * p.spacing_factors[k];
        spec.noise = p.noise;
        spec.attributes = p.attributes;
        spec.surface = p.surface;
        scans.push_back(build_grid_scan(spec, random));
    }
    return scans;
}

std::vector<Scan> fine_and_coarse(double ratio, const FineCoarseParams& p) {
    OverlapParams o;
    o.count = 2;
    o.overlap = p.overlap;
    o.spacing = p.spacing;
    o.resolution_ratio = ratio;
    o.noise = p.noise;
    o.attributes = p.attributes;
    o.surface = p.surface;
    o.seed = p.seed;
    std::vector<Scan> scans = overlapping_grids(o);
    scans[0].name = "fine";
    scans[1].name = "coarse";
    return scans;
}

OverlapParams random_case_params(std::uint64_t seed) {
    // A different stream from the one overlapping_grids draws from with the same seed.
    Random random(seed ^ 0x9e3779b97f4a7c15ULL);
    OverlapParams p;
    p.seed = seed;
    p.count = random.chance(0.5) ? 2 : 3;
    p.width = 0.8;
    p.height = 0.8;
    p.spacing = random.uniform(0.018, 0.026);
    p.resolution_ratio = random.chance(0.4) ? 1.0 : random.uniform(1.0, 3.0);
    p.noise = random.uniform(0.0, 0.05) * p.spacing;
    p.overlap = random.uniform(0.25, 0.6);
    const double shift = random.uniform(0.0, 0.1) * p.spacing, dir = random.uniform(0.0, 2 * kPi);
    p.misalign_translation = {shift * std::cos(dir), shift * std::sin(dir), random.uniform(-0.05, 0.05) * p.spacing};
    p.misalign_rotation_deg = random.uniform(-0.3, 0.3);
    if (random.chance(1.0 / 3.0)) {
        p.random_holes_per_scan = 1;
        p.random_hole_radius = random.uniform(3.0, 6.0) * p.spacing;
    }
    p.surface.amplitude = random.uniform(0.0, 0.05);
    return p;
}

std::vector<Scan> random_case(std::uint64_t seed) { return overlapping_grids(random_case_params(seed)); }

std::string describe(const OverlapParams& p) {
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "seed=%llu count=%zu size=%gx%g overlap=%.3f spacing=%.4f ratio=%.3f noise=%.2e "
                  "misalign=(%.2e,%.2e,%.2e) rot=%.3fdeg holes=%zu+%zu/scan(r=%.3f) amplitude=%.3f",
                  static_cast<unsigned long long>(p.seed), p.count, p.width, p.height, p.overlap, p.spacing,
                  p.resolution_ratio, p.noise, p.misalign_translation.x, p.misalign_translation.y,
                  p.misalign_translation.z, p.misalign_rotation_deg, p.holes.size(), p.random_holes_per_scan,
                  p.random_hole_radius, p.surface.amplitude);
    return buf;
}

double median_spacing(const std::vector<Scan>& scans) {
    std::vector<double> lengths;
    std::vector<std::pair<Index, Index>> edges;
    for (const Scan& s : scans) {
        const TriangleMesh& m = s.mesh;
        edges.clear();
        for (const Triangle& t : m.triangles)
            for (int j = 0; j < 3; ++j)
                edges.emplace_back(std::min(t[j], t[(j + 1) % 3]), std::max(t[j], t[(j + 1) % 3]));
        std::sort(edges.begin(), edges.end());
        edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
        for (const auto& [a, b] : edges) lengths.push_back(distance(m.positions[a], m.positions[b]));
    }
    if (lengths.empty()) return 0;
    auto mid = lengths.begin() + std::ptrdiff_t(lengths.size() / 2);
    std::nth_element(lengths.begin(), mid, lengths.end());
    return *mid;
}

}  // namespace meshzipper::test
