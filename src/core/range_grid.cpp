// Range-grid triangulation after Turk & Levoy (1994): neighbouring samples of the range image are
// joined into triangles, and triangles whose edges span a depth discontinuity are dropped.
#include <meshzipper/errors.h>
#include <meshzipper/scan.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace meshzipper {
namespace {

void check_grid(const RangeGrid& grid, std::size_t vertex_count) {
    if (grid.cells.size() != std::size_t(grid.cols) * grid.rows)
        throw InvalidInput("range grid: " + std::to_string(grid.cells.size()) + " cells for " + std::to_string(grid.cols) +
                           " x " + std::to_string(grid.rows));
    for (std::size_t i = 0; i < grid.cells.size(); ++i) {
        const std::int32_t v = grid.cells[i];
        if (v < -1 || (v >= 0 && std::size_t(v) >= vertex_count))
            throw InvalidInput("range grid: cell " + std::to_string(i) + " holds vertex " + std::to_string(v) + " of " +
                               std::to_string(vertex_count));
    }
}

/// The median length of the edges between horizontal and vertical grid neighbours (0 if none).
double median_grid_step(const RangeGrid& grid, const std::vector<Vec3>& positions) {
    std::vector<double> lengths;
    const auto add = [&](std::int32_t a, std::int32_t b) {
        if (a < 0 || b < 0) return;
        const double d = distance(positions[std::size_t(a)], positions[std::size_t(b)]);
        if (std::isfinite(d)) lengths.push_back(d);
    };
    for (std::uint32_t r = 0; r < grid.rows; ++r)
        for (std::uint32_t c = 0; c < grid.cols; ++c) {
            if (c + 1 < grid.cols) add(grid.at(r, c), grid.at(r, c + 1));
            if (r + 1 < grid.rows) add(grid.at(r, c), grid.at(r + 1, c));
        }
    if (lengths.empty()) return 0;
    auto mid = lengths.begin() + std::ptrdiff_t(lengths.size() / 2);
    std::nth_element(lengths.begin(), mid, lengths.end());
    return *mid;
}

}  // namespace

std::size_t max_grid_triangles(const RangeGrid& grid) {
    std::size_t n = 0;
    for (std::uint32_t r = 0; r + 1 < grid.rows; ++r)
        for (std::uint32_t c = 0; c + 1 < grid.cols; ++c) {
            const int samples = (grid.at(r, c) >= 0) + (grid.at(r, c + 1) >= 0) + (grid.at(r + 1, c) >= 0) +
                                (grid.at(r + 1, c + 1) >= 0);
            n += samples == 4 ? 2 : samples == 3 ? 1 : 0;
        }
    return n;
}

std::vector<Triangle> triangulate_range_grid(const RangeGrid& grid, const std::vector<Vec3>& positions,
                                             const RangeGridOptions& options) {
    check_grid(grid, positions.size());
    double max_edge2 = std::numeric_limits<double>::infinity();
    if (options.max_edge_factor > 0 && std::isfinite(options.max_edge_factor)) {
        const double step = median_grid_step(grid, positions);
        if (step > 0) max_edge2 = std::pow(options.max_edge_factor * step, 2);
    }
    std::vector<Triangle> out;
    out.reserve(max_grid_triangles(grid));
    // Written so that NaN lengths or areas fail the test and the triangle is dropped.
    const auto emit = [&](std::int32_t i, std::int32_t j, std::int32_t k) {
        const Vec3 a = positions[std::size_t(i)], b = positions[std::size_t(j)], c = positions[std::size_t(k)];
        if (!(squared_norm(b - a) <= max_edge2 && squared_norm(c - b) <= max_edge2 && squared_norm(a - c) <= max_edge2))
            return;
        if (!(squared_norm(cross(b - a, c - a)) > 0)) return;
        out.push_back({Index(i), Index(j), Index(k)});
    };
    // Cell corners: a = (r,c), b = (r,c+1), cc = (r+1,c), d = (r+1,c+1). (a, b, cc) is counter-clockwise
    // seen from the scanner, and every triangle below has the same winding in grid coordinates.
    for (std::uint32_t r = 0; r + 1 < grid.rows; ++r)
        for (std::uint32_t c = 0; c + 1 < grid.cols; ++c) {
            const std::int32_t a = grid.at(r, c), b = grid.at(r, c + 1), cc = grid.at(r + 1, c), d = grid.at(r + 1, c + 1);
            const int samples = (a >= 0) + (b >= 0) + (cc >= 0) + (d >= 0);
            if (samples == 4) {
                const double bc = squared_norm(positions[std::size_t(b)] - positions[std::size_t(cc)]);
                const double ad = squared_norm(positions[std::size_t(a)] - positions[std::size_t(d)]);
                if (bc <= ad || !(ad == ad)) {  // ties (and a NaN on the other side) take b-cc
                    emit(a, b, cc);
                    emit(b, d, cc);
                } else {
                    emit(a, b, d);
                    emit(a, d, cc);
                }
            } else if (samples == 3) {
                if (a < 0)
                    emit(b, d, cc);
                else if (b < 0)
                    emit(a, d, cc);
                else if (cc < 0)
                    emit(a, b, d);
                else
                    emit(a, b, cc);
            }
        }
    return out;
}

}  // namespace meshzipper
