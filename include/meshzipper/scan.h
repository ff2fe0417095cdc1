// Scan: one range scan as meshzipper works with it: its mesh, its name, its pose, and what is known
// of the scanner that took it (viewpoint, view direction, the range grid).
#pragma once

#include <meshzipper/mesh.h>
#include <meshzipper/types.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace meshzipper {

/// A range image: cols x rows cells in row-major order (column fastest), each holding the index of
/// the vertex sampled there or -1. This is Stanford's PLY `range_grid` element.
struct RangeGrid {
    std::uint32_t cols = 0;
    std::uint32_t rows = 0;
    std::vector<std::int32_t> cells;  ///< size cols*rows; vertex index or -1

    std::int32_t at(std::uint32_t row, std::uint32_t col) const { return cells[std::size_t(row) * cols + col]; }
};

struct RangeGridOptions {
    /// Triangles with an edge longer than this multiple of the median grid step (the median length
    /// of the edges between grid neighbours) are dropped, as Turk & Levoy do: such an edge spans a
    /// depth discontinuity. 0 (or infinity) keeps every triangle.
    double max_edge_factor = 4.0;
};

/// Triangulates a range grid the way Turk & Levoy do: each 2x2 cell with four samples gives two
/// triangles, split along its shorter diagonal (ties: the diagonal (r,c+1)-(r+1,c)); a cell with
/// three samples gives one. Triangles are counter-clockwise seen from the scanner, which looks
/// along -z of the scan's own frame (as the Stanford scans do): the grid triangle
/// (r,c) -> (r,c+1) -> (r+1,c) is kept in that order. Triangles with an edge over the limit and
/// degenerate (zero-area) ones are dropped.
std::vector<Triangle> triangulate_range_grid(const RangeGrid& grid, const std::vector<Vec3>& positions,
                                             const RangeGridOptions& options = {});

/// The number of triangles triangulate_range_grid gives with no edge limit (2 per full cell, 1 per
/// cell with three samples): the "max grid triangles" of the data README.
std::size_t max_grid_triangles(const RangeGrid& grid);

struct Scan {
    TriangleMesh mesh;
    std::string name;         ///< e.g. the file name without folder ("bun045.ply")
    std::string source_path;  ///< the file it was read from, if any
    /// Scanner-to-world transform. Loading a project applies it to mesh positions and normals once
    /// and sets transform_applied; the transform is kept for provenance.
    Transform to_world;
    bool transform_applied = false;
    /// Where the scanner was and where it looked, in the frame the mesh is in now (world once the
    /// transform is applied). Either may be unknown.
    std::optional<Vec3> viewpoint;
    std::optional<Vec3> view_direction;  ///< unit vector from the scanner towards the surface
    /// The grid the mesh was triangulated from, when the file had one.
    std::optional<RangeGrid> grid;
};

/// Applies scan.to_world to the mesh, the viewpoint and the view direction, once: a second call does
/// nothing (transform_applied is set).
void apply_transform(Scan& scan);

}  // namespace meshzipper
