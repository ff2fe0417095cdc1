// Small geometric helpers shared by the stages: the shape measure of seam triangles and the key of a
// uniform hash grid.
#pragma once

#include <meshzipper/types.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

namespace meshzipper::zip {

/// Smallest interior angle of triangle (a, b, c), in degrees; 0 for a face with a zero-length edge.
/// atan2 stays accurate for the near-0° and near-180° corners that slivers have.
inline double min_angle_deg(Vec3 a, Vec3 b, Vec3 c) {
    const std::array<Vec3, 3> p{a, b, c};
    double smallest = 180;
    for (int j = 0; j < 3; ++j) {
        const Vec3 u = p[(j + 1) % 3] - p[j], v = p[(j + 2) % 3] - p[j];
        if (squared_norm(u) == 0 || squared_norm(v) == 0) return 0;
        smallest = std::min(smallest, std::atan2(norm(cross(u, v)), dot(u, v)) * 57.29577951308232);
    }
    return smallest;
}

/// A cell of a uniform grid of cell size `size` (for hash grids of points or boxes).
struct GridCell {
    long long x = 0, y = 0, z = 0;
    bool operator==(const GridCell&) const = default;
};

inline GridCell grid_cell(double x, double y, double z, double size) {
    return {static_cast<long long>(std::floor(x / size)), static_cast<long long>(std::floor(y / size)),
            static_cast<long long>(std::floor(z / size))};
}
inline GridCell grid_cell(Vec3 p, double size) { return grid_cell(p.x, p.y, p.z, size); }

struct GridCellHash {
    std::size_t operator()(const GridCell& c) const {
        return static_cast<std::size_t>(c.x * 73856093LL ^ c.y * 19349663LL ^ c.z * 83492791LL);
    }
};

}  // namespace meshzipper::zip
