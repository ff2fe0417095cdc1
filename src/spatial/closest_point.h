// Closest point on a triangle, with the feature (face interior, edge, corner) it lies on. The
// feature is what tells "projects on B" from "lands on B's border" (Marras et al. 2010, Figure 2).
#pragma once

#include <meshzipper/types.h>

#include <cstdint>
#include <limits>

namespace meshzipper::spatial {

/// Where on triangle (a, b, c) a closest point lies. Edge j joins corner j and corner (j+1)%3.
enum class Feature : std::uint8_t { Interior, Edge0, Edge1, Edge2, Vertex0, Vertex1, Vertex2 };

inline bool is_edge(Feature f) { return f == Feature::Edge0 || f == Feature::Edge1 || f == Feature::Edge2; }
inline bool is_vertex(Feature f) {
    return f == Feature::Vertex0 || f == Feature::Vertex1 || f == Feature::Vertex2;
}
inline int edge_index(Feature f) { return static_cast<int>(f) - static_cast<int>(Feature::Edge0); }
inline int vertex_index(Feature f) { return static_cast<int>(f) - static_cast<int>(Feature::Vertex0); }

struct TrianglePoint {
    Vec3 point;
    Vec3 barycentric;  ///< weights of a, b, c
    Feature feature = Feature::Interior;
    double squared_distance = std::numeric_limits<double>::infinity();
};

/// The point of triangle (a, b, c) closest to p, by the Voronoi regions of its corners and edges
/// (Ericson, Real-Time Collision Detection, §5.1.5). A degenerate triangle gives a point on its edges.
/// Always inlined: erosion calls it about a million times on the pair, and a call passes four Vec3
/// and the result through memory (pair erosion: 1.6 % fewer instructions, same results).
[[gnu::always_inline]] inline TrianglePoint closest_point_on_triangle(Vec3 p, Vec3 a, Vec3 b, Vec3 c) {
    TrianglePoint r;
    const Vec3 ab = b - a, ac = c - a, ap = p - a;
    const double d1 = dot(ab, ap), d2 = dot(ac, ap);
    const auto done = [&](Vec3 q, Vec3 w, Feature f) {
        r.point = q;
        r.barycentric = w;
        r.feature = f;
        r.squared_distance = squared_norm(p - q);
        return r;
    };
    if (d1 <= 0 && d2 <= 0) return done(a, {1, 0, 0}, Feature::Vertex0);
    const Vec3 bp = p - b;
    const double d3 = dot(ab, bp), d4 = dot(ac, bp);
    if (d3 >= 0 && d4 <= d3) return done(b, {0, 1, 0}, Feature::Vertex1);
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0 && d1 - d3 > 0) {
        const double v = d1 / (d1 - d3);
        return done(a + v * ab, {1 - v, v, 0}, Feature::Edge0);
    }
    const Vec3 cp = p - c;
    const double d5 = dot(ab, cp), d6 = dot(ac, cp);
    if (d6 >= 0 && d5 <= d6) return done(c, {0, 0, 1}, Feature::Vertex2);
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0 && d2 - d6 > 0) {
        const double w = d2 / (d2 - d6);
        return done(a + w * ac, {1 - w, 0, w}, Feature::Edge2);
    }
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0 && (d4 - d3) + (d5 - d6) > 0) {
        const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return done(b + w * (c - b), {0, 1 - w, w}, Feature::Edge1);
    }
    const double sum = va + vb + vc;
    if (!(sum > 0)) {  // degenerate triangle: the best of its three edges
        TrianglePoint best;
        const Vec3 corners[3] = {a, b, c};
        for (int j = 0; j < 3; ++j) {
            const Vec3 s = corners[j], e = corners[(j + 1) % 3];
            const double len2 = squared_norm(e - s);
            const double t = len2 > 0 ? std::fmin(1.0, std::fmax(0.0, dot(p - s, e - s) / len2)) : 0.0;
            const Vec3 q = s + t * (e - s);
            const double d = squared_norm(p - q);
            if (d < best.squared_distance) {
                best.point = q;
                best.squared_distance = d;
                best.barycentric = Vec3{};
                best.barycentric[j] = 1 - t;
                best.barycentric[(j + 1) % 3] = t;
                best.feature = static_cast<Feature>(static_cast<int>(Feature::Edge0) + j);
            }
        }
        return best;
    }
    const double v = vb / sum, w = vc / sum;
    return done(a + v * ab + w * ac, {1 - v - w, v, w}, Feature::Interior);
}

}  // namespace meshzipper::spatial
