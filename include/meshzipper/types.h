// Basic value types of meshzipper: Vec3, the rigid transform of a scan, and the small vector maths
// every stage needs. Standard library only, so the public headers stay cheap to include.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

namespace meshzipper {

using Scalar = double;

/// Index of a vertex, a face or a scan. 32 bits are enough for 4 billion elements and halve the
/// memory of the index arrays compared with size_t.
using Index = std::uint32_t;
inline constexpr Index kInvalidIndex = std::numeric_limits<Index>::max();

struct Vec3 {
    Scalar x = 0, y = 0, z = 0;

    constexpr Scalar& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
    constexpr Scalar operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
    friend constexpr bool operator==(const Vec3&, const Vec3&) = default;
};

constexpr Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
constexpr Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
constexpr Vec3 operator-(Vec3 a) { return {-a.x, -a.y, -a.z}; }
constexpr Vec3 operator*(Scalar s, Vec3 a) { return {s * a.x, s * a.y, s * a.z}; }
constexpr Vec3 operator*(Vec3 a, Scalar s) { return s * a; }
constexpr Vec3 operator/(Vec3 a, Scalar s) { return {a.x / s, a.y / s, a.z / s}; }
constexpr Vec3& operator+=(Vec3& a, Vec3 b) { return a = a + b; }
constexpr Vec3& operator-=(Vec3& a, Vec3 b) { return a = a - b; }
constexpr Scalar dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
constexpr Vec3 cross(Vec3 a, Vec3 b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
constexpr Scalar squared_norm(Vec3 a) { return dot(a, a); }
inline Scalar norm(Vec3 a) { return std::sqrt(squared_norm(a)); }
inline Scalar distance(Vec3 a, Vec3 b) { return norm(a - b); }
/// The unit vector along a, or the zero vector when a is zero.
inline Vec3 normalized(Vec3 a) {
    const Scalar n = norm(a);
    return n > 0 ? a / n : Vec3{};
}
inline bool is_finite(Vec3 a) { return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z); }

/// Axis-aligned bounding box; empty() until a point is added.
struct Box3 {
    Vec3 min{std::numeric_limits<Scalar>::infinity(), std::numeric_limits<Scalar>::infinity(),
             std::numeric_limits<Scalar>::infinity()};
    Vec3 max{-std::numeric_limits<Scalar>::infinity(), -std::numeric_limits<Scalar>::infinity(),
             -std::numeric_limits<Scalar>::infinity()};

    bool empty() const { return min.x > max.x; }
    void add(Vec3 p) {
        for (int i = 0; i < 3; ++i) {
            min[i] = std::fmin(min[i], p[i]);
            max[i] = std::fmax(max[i], p[i]);
        }
    }
    Scalar diagonal() const { return empty() ? 0 : norm(max - min); }
    /// True when the boxes, each grown by margin, overlap.
    bool overlaps(const Box3& o, Scalar margin = 0) const {
        for (int i = 0; i < 3; ++i)
            if (min[i] - margin > o.max[i] + margin || o.min[i] - margin > max[i] + margin) return false;
        return !empty() && !o.empty();
    }
};

/// An affine map of 3-space as a 4x4 matrix, row-major, acting on column vectors:
/// p_world = M * [p; 1]. The translation is in the fourth column (m[3], m[7], m[11]).
/// This is the convention of MeshLab's .aln files and of Stanford's .xf files.
struct Transform {
    std::array<Scalar, 16> m{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

    static Transform identity() { return {}; }
    /// The map p -> R p + t, with R given row-major.
    static Transform from_rotation_translation(const std::array<Scalar, 9>& r, Vec3 t) {
        return {{r[0], r[1], r[2], t.x, r[3], r[4], r[5], t.y, r[6], r[7], r[8], t.z, 0, 0, 0, 1}};
    }
    /// The rotation of the Hamilton unit quaternion w + xi + yj + zk (normalised first),
    /// i.e. the matrix that maps v to q v q*.
    static Transform from_quaternion(Scalar w, Scalar x, Scalar y, Scalar z, Vec3 t = {});

    Vec3 apply_point(Vec3 p) const {
        return {m[0] * p.x + m[1] * p.y + m[2] * p.z + m[3], m[4] * p.x + m[5] * p.y + m[6] * p.z + m[7],
                m[8] * p.x + m[9] * p.y + m[10] * p.z + m[11]};
    }
    /// Applies the linear part only (directions, not normals of a non-rigid map).
    Vec3 apply_vector(Vec3 v) const {
        return {m[0] * v.x + m[1] * v.y + m[2] * v.z, m[4] * v.x + m[5] * v.y + m[6] * v.z,
                m[8] * v.x + m[9] * v.y + m[10] * v.z};
    }
    /// Maps a surface normal: the inverse transpose of the linear part, renormalised. For a rigid
    /// transform this equals apply_vector.
    Vec3 apply_normal(Vec3 n) const;
    /// this * other: first other, then this.
    Transform operator*(const Transform& other) const;
    bool is_identity() const { return m == Transform{}.m; }
    /// True when the linear part is a rotation (orthonormal, det +1) to within tol.
    bool is_rigid(Scalar tol = 1e-5) const;
    friend bool operator==(const Transform&, const Transform&) = default;
};

}  // namespace meshzipper
