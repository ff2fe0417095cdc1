// Range-grid triangulation: diagonal choice, cells with three samples, winding, edge limit.
#include <meshzipper/errors.h>
#include <meshzipper/scan.h>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace meshzipper {
namespace {

/// A cols x rows grid on the plane z = 0 (column along +x, row along +y), every cell sampled.
struct FlatGrid {
    RangeGrid grid;
    std::vector<Vec3> positions;

    FlatGrid(std::uint32_t cols, std::uint32_t rows, double dx = 1, double dy = 1) {
        grid.cols = cols;
        grid.rows = rows;
        for (std::uint32_t r = 0; r < rows; ++r)
            for (std::uint32_t c = 0; c < cols; ++c) {
                grid.cells.push_back(std::int32_t(positions.size()));
                positions.push_back({c * dx, r * dy, 0});
            }
    }
    Vec3& at(std::uint32_t r, std::uint32_t c) { return positions[std::size_t(grid.at(r, c))]; }
};

Vec3 normal_of(const Triangle& t, const std::vector<Vec3>& p) {
    return cross(p[t[1]] - p[t[0]], p[t[2]] - p[t[0]]);
}

RangeGridOptions no_limit() {
    RangeGridOptions o;
    o.max_edge_factor = 0;
    return o;
}

TEST(RangeGrid, FullGridGivesTwoTrianglesPerCellFacingTheScanner) {
    FlatGrid g(4, 3);
    const auto tris = triangulate_range_grid(g.grid, g.positions);
    EXPECT_EQ(tris.size(), 2u * 3u * 2u);
    EXPECT_EQ(max_grid_triangles(g.grid), tris.size());
    // The scanner looks along -z, so "counter-clockwise seen from it" means a +z normal.
    for (const Triangle& t : tris) EXPECT_GT(normal_of(t, g.positions).z, 0);
}

TEST(RangeGrid, TieTakesTheDiagonalFromRowColPlusOneToRowPlusOneCol) {
    FlatGrid g(2, 2);
    const auto tris = triangulate_range_grid(g.grid, g.positions);
    ASSERT_EQ(tris.size(), 2u);
    // a=0 (0,0), b=1 (0,1), c=2 (1,0), d=3 (1,1): split along b-c
    EXPECT_EQ(tris[0], (Triangle{0, 1, 2}));
    EXPECT_EQ(tris[1], (Triangle{1, 3, 2}));
}

TEST(RangeGrid, ShorterDiagonalIsUsed) {
    FlatGrid g(2, 2);
    g.at(1, 1) = {0.6, 0.6, 0};  // a-d is now the shorter diagonal
    const auto tris = triangulate_range_grid(g.grid, g.positions);
    ASSERT_EQ(tris.size(), 2u);
    EXPECT_EQ(tris[0], (Triangle{0, 1, 3}));
    EXPECT_EQ(tris[1], (Triangle{0, 3, 2}));
    for (const Triangle& t : tris) EXPECT_GT(normal_of(t, g.positions).z, 0);
}

TEST(RangeGrid, CellsWithThreeSamplesGiveOneTriangle) {
    for (int missing = 0; missing < 4; ++missing) {
        FlatGrid g(2, 2);
        g.grid.cells[std::size_t(missing)] = -1;
        const auto tris = triangulate_range_grid(g.grid, g.positions);
        ASSERT_EQ(tris.size(), 1u) << missing;
        EXPECT_EQ(max_grid_triangles(g.grid), 1u);
        EXPECT_GT(normal_of(tris[0], g.positions).z, 0);
        for (Index v : tris[0]) EXPECT_NE(v, Index(missing));
    }
}

TEST(RangeGrid, CellsWithTwoSamplesGiveNothing) {
    FlatGrid g(2, 2);
    g.grid.cells[0] = g.grid.cells[3] = -1;
    EXPECT_TRUE(triangulate_range_grid(g.grid, g.positions).empty());
    EXPECT_EQ(max_grid_triangles(g.grid), 0u);
}

TEST(RangeGrid, LongEdgesAcrossADepthJumpAreDropped) {
    FlatGrid g(6, 6);
    g.at(2, 2).z = 10;  // a spike: every triangle using it has edges of about 10 grid steps
    const auto limited = triangulate_range_grid(g.grid, g.positions);
    const auto all = triangulate_range_grid(g.grid, g.positions, no_limit());
    EXPECT_EQ(all.size(), 50u);
    EXPECT_EQ(limited.size(), 50u - 4u);  // each of its 4 cells splits along the other diagonal
    for (const Triangle& t : limited)
        for (Index v : t) EXPECT_NE(v, Index(g.grid.at(2, 2)));
    RangeGridOptions loose;
    loose.max_edge_factor = 20;
    EXPECT_EQ(triangulate_range_grid(g.grid, g.positions, loose).size(), 50u);
}

TEST(RangeGrid, MedianStepUsesRowsAndColumns) {
    // Steps of 1 along rows and 3 between rows: the median of the 2*3 + 3*... neighbour edges.
    FlatGrid g(3, 3, 1.0, 3.0);
    RangeGridOptions o;
    o.max_edge_factor = 1.0;  // 6 horizontal edges of 1, 6 vertical of 3: median (upper) is 3
    // Diagonals are sqrt(10) > 3, so every triangle goes; with a factor of 1.1 all stay.
    EXPECT_TRUE(triangulate_range_grid(g.grid, g.positions, o).empty());
    o.max_edge_factor = 1.1;
    EXPECT_EQ(triangulate_range_grid(g.grid, g.positions, o).size(), 8u);
}

TEST(RangeGrid, ZeroAreaTrianglesAreDropped) {
    FlatGrid g(2, 2);
    g.grid.cells[3] = -1;
    g.at(1, 0) = {2, 0, 0};  // (0,0), (1,0), (2,0): collinear
    EXPECT_TRUE(triangulate_range_grid(g.grid, g.positions, no_limit()).empty());
}

TEST(RangeGrid, NonFinitePositionsNeverMakeTriangles) {
    FlatGrid g(3, 3);
    g.at(1, 1).x = std::numeric_limits<double>::quiet_NaN();
    for (const Triangle& t : triangulate_range_grid(g.grid, g.positions, no_limit()))
        for (Index v : t) EXPECT_NE(v, Index(g.grid.at(1, 1)));
}

TEST(RangeGrid, InconsistentGridIsInvalidInput) {
    FlatGrid g(2, 2);
    g.grid.cells.pop_back();
    EXPECT_THROW(triangulate_range_grid(g.grid, g.positions), InvalidInput);
    FlatGrid h(2, 2);
    h.grid.cells[1] = 4;
    EXPECT_THROW(triangulate_range_grid(h.grid, h.positions), InvalidInput);
    h.grid.cells[1] = -2;
    EXPECT_THROW(triangulate_range_grid(h.grid, h.positions), InvalidInput);
}

TEST(RangeGrid, EmptyAndSingleRowGrids) {
    RangeGrid empty;
    EXPECT_TRUE(triangulate_range_grid(empty, {}).empty());
    FlatGrid row(5, 1);
    EXPECT_TRUE(triangulate_range_grid(row.grid, row.positions).empty());
    EXPECT_EQ(max_grid_triangles(row.grid), 0u);
}

}  // namespace
}  // namespace meshzipper
