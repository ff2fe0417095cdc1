// Closest points between two segments, used where a border edge of A crosses an edge of B.
#pragma once

#include <meshzipper/types.h>

#include <algorithm>

namespace meshzipper::zip {

struct SegmentClosest {
    double s = 0;  ///< parameter on the first segment, in [0, 1]
    double t = 0;  ///< parameter on the second segment, in [0, 1]
    double distance = 0;
};

/// Closest points of segments [a0, a1] and [b0, b1] (Ericson, Real-Time Collision Detection §5.1.9).
inline SegmentClosest closest_between_segments(Vec3 a0, Vec3 a1, Vec3 b0, Vec3 b1) {
    const Vec3 d1 = a1 - a0, d2 = b1 - b0, r = a0 - b0;
    const double a = dot(d1, d1), e = dot(d2, d2), f = dot(d2, r);
    constexpr double tiny = 1e-300;
    double s = 0, t = 0;
    if (a <= tiny && e <= tiny) {
        s = t = 0;
    } else if (a <= tiny) {
        t = std::clamp(f / e, 0.0, 1.0);
    } else {
        const double c = dot(d1, r);
        if (e <= tiny) {
            s = std::clamp(-c / a, 0.0, 1.0);
        } else {
            const double b = dot(d1, d2), denom = a * e - b * b;
            s = denom > tiny ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
            t = (b * s + f) / e;
            if (t < 0) {
                t = 0;
                s = std::clamp(-c / a, 0.0, 1.0);
            } else if (t > 1) {
                t = 1;
                s = std::clamp((b - c) / a, 0.0, 1.0);
            }
        }
    }
    return {s, t, distance(a0 + s * d1, b0 + t * d2)};
}

}  // namespace meshzipper::zip
