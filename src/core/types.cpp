#include <meshzipper/types.h>

#include <cmath>

namespace meshzipper {

Transform Transform::from_quaternion(Scalar w, Scalar x, Scalar y, Scalar z, Vec3 t) {
    // Normalising first makes the matrix orthonormal even for quaternions stored to 7 digits.
    const Scalar n = std::sqrt(w * w + x * x + y * y + z * z);
    if (n > 0) {
        w /= n;
        x /= n;
        y /= n;
        z /= n;
    }
    return from_rotation_translation({1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
                                      2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                                      2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)},
                                     t);
}

Vec3 Transform::apply_normal(Vec3 n) const {
    // Inverse transpose of the linear part = cofactor matrix / det; the scale does not matter
    // because the result is renormalised, only the sign of det does.
    const Scalar a = m[0], b = m[1], c = m[2], d = m[4], e = m[5], f = m[6], g = m[8], h = m[9], i = m[10];
    const Scalar c00 = e * i - f * h, c01 = f * g - d * i, c02 = d * h - e * g;
    const Scalar c10 = c * h - b * i, c11 = a * i - c * g, c12 = b * g - a * h;
    const Scalar c20 = b * f - c * e, c21 = c * d - a * f, c22 = a * e - b * d;
    const Scalar det = a * c00 + b * c01 + c * c02;
    // (M^-1)^T = C / det, with C the cofactor matrix: n' = C n.
    const Vec3 r{c00 * n.x + c01 * n.y + c02 * n.z, c10 * n.x + c11 * n.y + c12 * n.z,
                 c20 * n.x + c21 * n.y + c22 * n.z};
    return normalized(det < 0 ? -r : r);
}

Transform Transform::operator*(const Transform& o) const {
    Transform r;
    for (int row = 0; row < 4; ++row)
        for (int col = 0; col < 4; ++col) {
            Scalar s = 0;
            for (int k = 0; k < 4; ++k) s += m[row * 4 + k] * o.m[k * 4 + col];
            r.m[row * 4 + col] = s;
        }
    return r;
}

bool Transform::is_rigid(Scalar tol) const {
    const Vec3 c0{m[0], m[4], m[8]}, c1{m[1], m[5], m[9]}, c2{m[2], m[6], m[10]};
    const auto near = [tol](Scalar v, Scalar want) { return std::fabs(v - want) <= tol; };
    if (!near(dot(c0, c0), 1) || !near(dot(c1, c1), 1) || !near(dot(c2, c2), 1)) return false;
    if (!near(dot(c0, c1), 0) || !near(dot(c0, c2), 0) || !near(dot(c1, c2), 0)) return false;
    if (!near(m[12], 0) || !near(m[13], 0) || !near(m[14], 0) || !near(m[15], 1)) return false;
    return dot(cross(c0, c1), c2) > 0;
}

}  // namespace meshzipper
