// The redundancy test of border erosion (Marras et al. 2010, §2.1). Turk & Levoy call a face
// redundant when its three corners project on the other scan, which lets a big face over a fine scan
// with a hole go, leaving a hole of the size of the face (the false positive of Figure 1). Here every
// point of a uniform sampling of the face must project, with samples closer than the other scan's
// spacing, so a hole bigger than the sample gap is always seen.
#include "erosion/erosion.h"

#include <algorithm>
#include <cmath>

namespace meshzipper::zip {

namespace {

// Segments per edge so that neighbouring grid samples are at most max_gap apart: the longest edge
// divided into pieces of at most max_gap (every other grid step is shorter).
std::size_t segments(Vec3 a, Vec3 b, Vec3 c, double max_gap) {
    const double longest = std::sqrt(std::max({squared_norm(b - a), squared_norm(c - b), squared_norm(a - c)}));
    if (!(max_gap > 0) || !std::isfinite(longest)) return 1;
    return std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(longest / max_gap)));
}

// Visits the samples of triangle (a, b, c) on the barycentric grid with n segments per edge: the three
// corners first (a border face's corners are the samples that fail most often: they are nearest to
// the other scan's border), then the rest row by row. Stops as soon as fn returns false; returns
// whether every call returned true.
template <class Fn>
bool visit_samples(Vec3 a, Vec3 b, Vec3 c, std::size_t n, Fn&& fn) {
    if (!fn(a) || !fn(b) || !fn(c)) return false;
    const double inv = 1.0 / static_cast<double>(n);
    for (std::size_t i = 0; i <= n; ++i)
        for (std::size_t j = 0; i + j <= n; ++j) {
            const std::size_t k = n - i - j;
            if (i == n || j == n || k == n) continue;  // a corner, already visited
            const Vec3 p = (static_cast<double>(i) * inv) * a + (static_cast<double>(j) * inv) * b +
                           (static_cast<double>(k) * inv) * c;
            if (!fn(p)) return false;
        }
    return true;
}

}  // namespace

std::vector<Vec3> face_samples(const ZipMesh& mesh, Index f, double max_gap) {
    const Triangle& t = mesh.triangles[f];
    const Vec3 a = mesh.positions[t[0]], b = mesh.positions[t[1]], c = mesh.positions[t[2]];
    const std::size_t n = segments(a, b, c, max_gap);
    std::vector<Vec3> out;
    out.reserve((n + 1) * (n + 2) / 2);
    visit_samples(a, b, c, n, [&](Vec3 p) {
        out.push_back(p);
        return true;
    });
    return out;
}

bool is_redundant(const ZipMesh& mesh, Index f, const std::vector<spatial::FaceIndex>& indices,
                  const std::vector<Index>& others, double eps, double max_gap, std::size_t* samples_tested) {
    const Index own = mesh.face_scan[f];
    const Triangle& t = mesh.triangles[f];
    const Vec3 a = mesh.positions[t[0]], b = mesh.positions[t[1]], c = mesh.positions[t[2]];
    std::size_t tested = 0;
    // Each sample may project on a different scan: a face under two others is redundant when they
    // cover it together.
    const bool redundant = visit_samples(a, b, c, segments(a, b, c, max_gap), [&](Vec3 p) {
        ++tested;
        // Nearly every sample of a redundant face lies a fraction of a spacing from the other scan, so
        // a first query with a small radius settles most of them; the BVH then visits far fewer faces
        // than a query over the whole ε-ball would.
        for (Index s : others)
            if (s != own && spatial::project(mesh, indices[s], p, std::min(eps, max_gap)).projects()) return true;
        for (Index s : others)
            if (s != own && spatial::project(mesh, indices[s], p, eps).projects()) return true;
        return false;
    });
    if (samples_tested) *samples_tested += tested;
    return redundant;
}

}  // namespace meshzipper::zip
