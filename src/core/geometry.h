// Small geometric helpers shared by the stages: the shape measure of seam triangles and the key of a
// uniform hash grid.
#pragma once

#include <meshzipper/types.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

namespace meshzipper::zip {

/// The corners of a triangle as atan2 measures their angles: per corner j, |u x v| and u . v of the
/// edges u, v leaving it, and whether it may be the smallest angle.
struct CornerAngles {
    double sine[3], cosine[3];  ///< |u x v| and u . v (the angle is atan2(sine, cosine))
    bool may_be_smallest[3];
};

/// The corners of (a, b, c), or false for a triangle with a zero-length edge. A corner may be the
/// smallest unless another corner's angle is smaller by more than 1e-9 rad, told without trig by the
/// sign of sin(θj − θi) = (cos θi sin θj − sin θi cos θj) / (ri rj) (θ in [0, π], so θj − θi in
/// (−π, π) has the sign of its sine): against the margin the rounding of that product is ~1e-15, and
/// an atan2 within an ulp of the exact angle of (sine, cosine) keeps two angles 1e-9 apart in order.
/// So the smallest atan2 of the corners that may be the smallest is the smallest atan2 of all three,
/// the same number, with one atan2 for most triangles instead of three.
inline bool corner_angles(Vec3 a, Vec3 b, Vec3 c, CornerAngles& out) {
    const std::array<Vec3, 3> p{a, b, c};
    for (int j = 0; j < 3; ++j) {
        const Vec3 u = p[(j + 1) % 3] - p[j], v = p[(j + 2) % 3] - p[j];
        if (squared_norm(u) == 0 || squared_norm(v) == 0) return false;
        out.sine[j] = norm(cross(u, v));
        out.cosine[j] = dot(u, v);
        out.may_be_smallest[j] = true;
    }
    constexpr double kMargin = 1e-9;
    for (int i = 0; i < 3; ++i)
        for (int j = i + 1; j < 3; ++j) {
            const double x = out.cosine[i] * out.sine[j], y = out.sine[i] * out.cosine[j];
            const double scale =
                (std::fabs(out.cosine[i]) + out.sine[i]) * (std::fabs(out.cosine[j]) + out.sine[j]);
            if (x - y > kMargin * scale) out.may_be_smallest[j] = false;  // θi < θj
            if (y - x > kMargin * scale) out.may_be_smallest[i] = false;  // θj < θi
        }
    return true;
}

/// The corner of (a, b, c) that is certainly the smallest, with |u x v| and u . v of its edges as
/// corner_angles computes them, or false when that takes corner_angles (a zero-length edge, or two
/// corners too close to tell apart so). The smallest angle is opposite the shortest edge (law of
/// sines), and when another edge is longer by a factor 1 + η, its opposite angle is larger by at
/// least η sin θ (sin is 1-Lipschitz; an obtuse corner is larger by 30° at least): when that exceeds
/// 1e-7 rad, told from squared lengths (η ≥ (Lj² − Li²) / (Lj² + Li²)) without roots, no rounding
/// puts another corner's atan2 at or below this one's, and corner_angles keeps this corner: its
/// atan2 is the smallest of the corners corner_angles would measure, the same number.
inline bool smallest_corner(Vec3 a, Vec3 b, Vec3 c, double& sine, double& cosine) {
    const Vec3 ab = b - a, bc = c - b, ca = a - c;
    // The squared length of the edge opposite each corner.
    const double la = squared_norm(bc), lb = squared_norm(ca), lc = squared_norm(ab);
    if (la == 0 || lb == 0 || lc == 0) return false;
    // Corner j's edges as corner_angles takes them, u = p[j+1] - p[j] and v = p[j+2] - p[j], are
    // these edges or their negatives (negation is exact: the same vectors to the bit).
    Vec3 u = ab, v = -ca;  // corner a
    double li = la, lu = lc, lv = lb;
    if (lb < la) {  // corner b
        u = bc, v = -ab;
        li = lb, lu = la, lv = lc;
    }
    if (lc < li) {  // corner c
        u = ca, v = -bc;
        li = lc, lu = lb, lv = la;
    }
    const double area2 = squared_norm(cross(u, v));  // (|u||v| sin θ)²
    constexpr double kMarginSquared = 1e-14;         // (1e-7 rad)²
    for (const double lk : {lu, lv}) {
        const double gap = (lk - li) * (lk - li) * area2, scale = (lk + li) * (lk + li) * lu * lv;
        if (!(gap > kMarginSquared * scale)) return false;
    }
    sine = std::sqrt(area2);
    cosine = dot(u, v);
    return true;
}

/// Smallest interior angle of triangle (a, b, c), in degrees; 0 for a face with a zero-length edge.
/// atan2 stays accurate for the near-0° and near-180° corners that slivers have. (The minimum of
/// atan2 over the three corners, computed only at the corners that may be the smallest.)
inline double min_angle_deg(Vec3 a, Vec3 b, Vec3 c) {
    double sine = 0, cosine = 0;
    if (smallest_corner(a, b, c, sine, cosine)) return std::atan2(sine, cosine) * 57.29577951308232;
    CornerAngles k;
    if (!corner_angles(a, b, c, k)) return 0;
    double smallest = 180;
    for (int j = 0; j < 3; ++j)
        if (k.may_be_smallest[j])
            smallest = std::min(smallest, std::atan2(k.sine[j], k.cosine[j]) * 57.29577951308232);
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
