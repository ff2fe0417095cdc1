// A virtual range scanner: range grids of an analytic surface seen from chosen viewpoints, with
// chosen resolution, noise and holes. Its output goes through the same range-grid triangulation as
// real Stanford files, so tests, benchmarks and the demo exercise the real path.
#pragma once

#include <meshzipper/scan.h>
#include <meshzipper/types.h>

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace meshzipper {

/// A surface the scanner can see: ray casting. Returns the ray parameter t > 0 of the first hit of
/// origin + t*dir, or nothing.
struct VirtualSurface {
    std::string name;
    std::function<std::optional<double>(Vec3 origin, Vec3 dir)> intersect;
    Box3 bounds;
};

/// A sphere of the given radius around center.
VirtualSurface make_sphere(Vec3 center, double radius);
/// A "bumpy blob": a sphere of radius r whose radius is modulated by low-frequency bumps of
/// relative amplitude `bumps` (a star-shaped surface with some curvature detail). The demo's shape.
VirtualSurface make_blob(Vec3 center, double radius, double bumps = 0.15);
/// The height field z = h(x, y) over [x0,x1]x[y0,y1], seen from above.
VirtualSurface make_height_field(std::function<double(double, double)> h, double x0, double x1, double y0,
                                 double y1);

struct VirtualScanParams {
    Vec3 viewpoint{0, 0, 1};  ///< scanner position
    Vec3 look_at{0, 0, 0};
    Vec3 up{0, 1, 0};
    /// Orthographic scanner (like a Cyberware translation scanner): the grid spans width x height
    /// in the image plane, with cols x rows samples.
    double width = 1.0;
    double height = 1.0;
    std::uint32_t cols = 64;
    std::uint32_t rows = 64;
    double noise = 0;  ///< standard deviation of the depth noise (along the ray), in world units
    std::uint64_t seed = 1;
    /// Cells whose sample is dropped: a circle in normalised image coordinates (0..1) per hole.
    struct Hole {
        double u, v, radius;
    };
    std::vector<Hole> holes;
    /// Samples whose surface normal faces the scanner at a grazing angle beyond this (degrees) are
    /// dropped, as real scanners lose them.
    double max_view_angle_deg = 80;
    RangeGridOptions triangulation;
};

/// Scans the surface. The scan is in the scanner's own frame (looking along -z, x to the right,
/// y up), to_world is the scanner pose and is not applied; call apply_transform() to bring it into
/// the world frame. The scan has a range grid and a view direction, like a Stanford file.
Scan virtual_scan(const VirtualSurface& surface, const VirtualScanParams& params, const std::string& name);

}  // namespace meshzipper
