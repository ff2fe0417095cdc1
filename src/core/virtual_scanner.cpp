// The virtual range scanner. It casts one ray per grid cell, like an orthographic translation
// scanner, stores the hits in a RangeGrid in the Stanford layout and hands the grid to the same
// triangulation real files go through.
#include <meshzipper/errors.h>
#include <meshzipper/virtual_scanner.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <random>
#include <utility>

namespace meshzipper {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// Refines a sign change of s between ta (s > 0, outside) and tb (s <= 0, inside) to the crossing.
template <class F>
double bisect(const F& s, double ta, double tb) {
    for (int i = 0; i < 60 && tb - ta > 1e-15 * std::max(1.0, std::fabs(tb)); ++i) {
        const double tm = 0.5 * (ta + tb);
        (s(tm) > 0 ? ta : tb) = tm;
    }
    return 0.5 * (ta + tb);
}

/// The parameter interval [t0, t1] where the ray is inside the ball, or nothing.
std::optional<std::pair<double, double>> ray_ball(Vec3 origin, Vec3 dir, Vec3 center, double radius) {
    const Vec3 oc = origin - center;
    const double a = dot(dir, dir), b = dot(oc, dir), c = dot(oc, oc) - radius * radius;
    if (a == 0) return std::nullopt;
    const double disc = b * b - a * c;
    if (disc < 0) return std::nullopt;
    const double root = std::sqrt(disc);
    return std::pair{(-b - root) / a, (-b + root) / a};
}

/// The bumps of the blob: smooth, low frequency, |f| <= 1, and |grad f| <= 3.1 over the unit sphere
/// (0.5 * sqrt(5^2 + 2^2 + 3^2)), which bounds the marching step below.
double blob_bumps(Vec3 d) {
    return 0.5 * (std::sin(3 * d.x + 0.3) * std::sin(2 * d.y + 1.1) +
                  std::cos(3 * d.z + 0.7) * std::sin(2 * d.x - 0.4));
}

/// The scanner pose: the rotation whose columns are the scanner's x (right), y (up) and z (back
/// towards the scanner) axes in world coordinates, and the viewpoint as translation.
Transform scanner_pose(const VirtualScanParams& p) {
    const Vec3 back = normalized(p.viewpoint - p.look_at);
    const Vec3 right = normalized(cross(p.up, back));
    if (squared_norm(back) == 0) throw InvalidInput("virtual_scan: viewpoint and look_at coincide");
    if (squared_norm(right) == 0) throw InvalidInput("virtual_scan: up is parallel to the viewing direction");
    const Vec3 up = cross(back, right);
    return Transform::from_rotation_translation(
        {right.x, up.x, back.x, right.y, up.y, back.y, right.z, up.z, back.z}, p.viewpoint);
}

void check_params(const VirtualScanParams& p) {
    if (p.cols < 2 || p.rows < 2) throw InvalidInput("virtual_scan: the grid needs at least 2 x 2 samples");
    if (std::size_t(p.cols) * p.rows > (std::size_t(1) << 28))
        throw InvalidInput("virtual_scan: grid of " + std::to_string(p.cols) + " x " +
                           std::to_string(p.rows) + " samples is too large");
    if (!(p.width > 0) || !(p.height > 0) || !std::isfinite(p.width) || !std::isfinite(p.height))
        throw InvalidInput("virtual_scan: width and height must be positive");
    if (!(p.noise >= 0) || !std::isfinite(p.noise)) throw InvalidInput("virtual_scan: noise must be >= 0");
    if (!(p.max_view_angle_deg > 0 && p.max_view_angle_deg <= 90))
        throw InvalidInput("virtual_scan: max_view_angle_deg must be in (0, 90]");
    if (!is_finite(p.viewpoint) || !is_finite(p.look_at) || !is_finite(p.up))
        throw InvalidInput("virtual_scan: viewpoint, look_at and up must be finite");
}

bool in_hole(const VirtualScanParams& p, double u, double v) {
    return std::any_of(p.holes.begin(), p.holes.end(), [&](const VirtualScanParams::Hole& h) {
        return (u - h.u) * (u - h.u) + (v - h.v) * (v - h.v) < h.radius * h.radius;
    });
}

}  // namespace

VirtualSurface make_sphere(Vec3 center, double radius) {
    if (!(radius > 0)) throw InvalidInput("make_sphere: radius must be positive");
    VirtualSurface s;
    s.name = "sphere";
    s.bounds.add(center - Vec3{radius, radius, radius});
    s.bounds.add(center + Vec3{radius, radius, radius});
    s.intersect = [center, radius](Vec3 origin, Vec3 dir) -> std::optional<double> {
        const auto span = ray_ball(origin, dir, center, radius);
        if (!span) return std::nullopt;
        if (span->first > 0) return span->first;
        if (span->second > 0) return span->second;  // the origin is inside: the far wall
        return std::nullopt;
    };
    return s;
}

VirtualSurface make_blob(Vec3 center, double radius, double bumps) {
    if (!(radius > 0)) throw InvalidInput("make_blob: radius must be positive");
    if (!(bumps >= 0 && bumps < 1)) throw InvalidInput("make_blob: bumps must be in [0, 1)");
    const double outer = radius * (1 + bumps);
    VirtualSurface s;
    s.name = "blob";
    s.bounds.add(center - Vec3{outer, outer, outer});
    s.bounds.add(center + Vec3{outer, outer, outer});
    // Signed distance-like function: > 0 outside. Outside the surface |q| >= radius (1 - bumps), so
    // |grad| <= 1 + radius * bumps * 3.1 / (radius (1 - bumps)): the march steps by value / that
    // bound and cannot jump over the first crossing.
    const double lipschitz = 1 + 3.2 * bumps / (1 - bumps);
    s.intersect = [center, radius, bumps, outer, lipschitz](Vec3 origin, Vec3 dir) -> std::optional<double> {
        const auto span = ray_ball(origin, dir, center, outer);
        if (!span || span->second <= 0) return std::nullopt;
        const double speed = norm(dir);
        const auto value = [&](double t) {
            const Vec3 q = origin + t * dir - center;
            const double r = norm(q);
            if (r == 0) return -radius;
            return r - radius * (1 + bumps * blob_bumps(q / r));
        };
        const double min_step = 1e-5 * outer / speed;
        double t = std::max(span->first, 0.0);
        double v = value(t);
        if (v <= 0) return t > 0 ? std::optional<double>(t) : std::nullopt;  // starts inside
        for (int i = 0; i < 4000 && t < span->second; ++i) {
            const double next = t + std::max(v / (lipschitz * speed), min_step);
            const double vn = value(next);
            if (vn <= 0) return bisect(value, t, next);
            t = next;
            v = vn;
        }
        return std::nullopt;
    };
    return s;
}

VirtualSurface make_height_field(std::function<double(double, double)> h, double x0, double x1, double y0,
                                 double y1) {
    if (!h) throw InvalidInput("make_height_field: no height function");
    if (!(x1 > x0) || !(y1 > y0)) throw InvalidInput("make_height_field: empty domain");
    // The height range is not known analytically: sample it and pad, so that the box the march runs
    // in contains the surface.
    double zmin = std::numeric_limits<double>::infinity(), zmax = -zmin;
    constexpr int kSamples = 64;
    for (int i = 0; i <= kSamples; ++i)
        for (int j = 0; j <= kSamples; ++j) {
            const double z = h(x0 + (x1 - x0) * i / kSamples, y0 + (y1 - y0) * j / kSamples);
            if (!std::isfinite(z)) throw InvalidInput("make_height_field: the height is not finite");
            zmin = std::min(zmin, z);
            zmax = std::max(zmax, z);
        }
    const double pad = 0.25 * (zmax - zmin) + 1e-3 * std::max(x1 - x0, y1 - y0);
    zmin -= pad;
    zmax += pad;
    VirtualSurface s;
    s.name = "height_field";
    s.bounds.add({x0, y0, zmin});
    s.bounds.add({x1, y1, zmax});
    const Box3 box = s.bounds;
    s.intersect = [h = std::move(h), box](Vec3 origin, Vec3 dir) -> std::optional<double> {
        // Slab test against the box.
        double t0 = 0, t1 = std::numeric_limits<double>::infinity();
        for (int k = 0; k < 3; ++k) {
            if (dir[k] == 0) {
                if (origin[k] < box.min[k] || origin[k] > box.max[k]) return std::nullopt;
                continue;
            }
            double a = (box.min[k] - origin[k]) / dir[k], b = (box.max[k] - origin[k]) / dir[k];
            if (a > b) std::swap(a, b);
            t0 = std::max(t0, a);
            t1 = std::min(t1, b);
        }
        if (!(t0 < t1)) return std::nullopt;
        const auto above = [&](double t) {
            const Vec3 p = origin + t * dir;
            return p.z - h(p.x, p.y);
        };
        // Only a crossing from above to below is the surface; entering below it through a side of
        // the box is not.
        constexpr int kSteps = 1024;
        double ta = t0, va = above(t0);
        for (int i = 1; i <= kSteps; ++i) {
            const double tb = t0 + (t1 - t0) * i / kSteps, vb = above(tb);
            if (va > 0 && vb <= 0) return bisect(above, ta, tb);
            ta = tb;
            va = vb;
        }
        return std::nullopt;
    };
    return s;
}

Scan virtual_scan(const VirtualSurface& surface, const VirtualScanParams& params, const std::string& name) {
    check_params(params);
    if (!surface.intersect)
        throw InvalidInput("virtual_scan: the surface '" + surface.name + "' cannot be cast against");
    const Transform pose = scanner_pose(params);
    const Vec3 right = pose.apply_vector({1, 0, 0}), up = pose.apply_vector({0, 1, 0});
    const Vec3 ray = pose.apply_vector({0, 0, -1});
    const double dx = params.width / params.cols, dy = params.height / params.rows;
    const double cos_limit = std::cos(params.max_view_angle_deg * kPi / 180);

    // The depth t of the ray through scanner-frame point (x, y, 0), if it hits.
    const auto cast = [&](double x, double y) {
        return surface.intersect(params.viewpoint + x * right + y * up, ray);
    };

    std::mt19937_64 rng(params.seed);
    std::normal_distribution<double> noise(0.0, params.noise > 0 ? params.noise : 1.0);

    Scan scan;
    scan.name = name;
    RangeGrid grid;
    grid.cols = params.cols;
    grid.rows = params.rows;
    grid.cells.assign(std::size_t(params.cols) * params.rows, -1);
    std::vector<Vec3> positions;
    for (std::uint32_t r = 0; r < params.rows; ++r) {
        for (std::uint32_t c = 0; c < params.cols; ++c) {
            // Normalised image coordinates of the cell centre: u along the columns (+x), v along the rows
            // (+y).
            const double u = (c + 0.5) / params.cols, v = (r + 0.5) / params.rows;
            if (in_hole(params, u, v)) continue;
            const double x = (u - 0.5) * params.width, y = (v - 0.5) * params.height;
            const auto t = cast(x, y);
            if (!t) continue;
            // The surface normal by finite differences of nearby rays (central where both hit, else
            // one-sided): accurate for the analytic surface, independent of the noise and of
            // which neighbours survive.
            const double e = 0.25 * std::min(dx, dy);
            const auto slope = [&](Vec3 step) -> std::optional<double> {
                const auto ahead = cast(x + step.x, y + step.y), behind = cast(x - step.x, y - step.y);
                if (ahead && behind) return (*behind - *ahead) / (2 * e);  // dz/ds with z = -t
                if (ahead) return (*t - *ahead) / e;
                if (behind) return (*behind - *t) / e;
                return std::nullopt;
            };
            const auto gx = slope({e, 0, 0}), gy = slope({0, e, 0});
            if (!gx || !gy) continue;  // on the silhouette: a grazing sample either way
            const Vec3 tangent_x{1, 0, *gx}, tangent_y{0, 1, *gy};
            const Vec3 n = normalized(cross(tangent_x, tangent_y));
            if (!(std::fabs(n.z) >= cos_limit)) continue;
            const double depth = *t + (params.noise > 0 ? noise(rng) : 0.0);
            grid.cells[std::size_t(r) * params.cols + c] = static_cast<std::int32_t>(positions.size());
            positions.push_back({x, y, -depth});
        }
    }

    scan.mesh.positions = positions;
    scan.mesh.position_type = ScalarType::Float64;
    scan.mesh.triangles = triangulate_range_grid(grid, positions, params.triangulation);
    scan.mesh.comments.push_back("meshzipper virtual scan of " + surface.name);
    scan.grid = std::move(grid);
    scan.to_world = pose;
    scan.transform_applied = false;
    scan.viewpoint = Vec3{0, 0, 0};
    scan.view_direction = Vec3{0, 0, -1};
    return scan;
}

}  // namespace meshzipper
