// Synthetic range scans for the zipper tests: height-field patches z = h(x, y) sampled on regular
// grids, in one world frame, with known ground truth. They are built directly as grid meshes (not
// through the virtual scanner), so a test of the zipperer does not depend on another stage working.
//
// Every generator returns scans with:
// - positions in the world frame (`transform_applied = true`; `to_world` is the misalignment, if any,
//   that moved the scan off the true surface, and the identity otherwise);
// - triangles counter-clockwise seen from +z, the side the scanner looks from (`view_direction`
//   (0, 0, -1) before misalignment, `viewpoint` above the patch centre); every grid cell is split
//   along the same diagonal, (r, c+1)-(r+1, c), which is triangulate_range_grid's tie-break;
// - `vertex_scan` / `face_scan` set to the scan's index in the returned vector, `name` "gridK" etc.;
// - a RangeGrid (rows along +y, columns along +x) whose cells name the vertices, -1 in holes;
// - optionally (`attributes`, on by default) the vertex properties "nx" "ny" "nz" (float, the true
//   surface normal), "confidence" (float) and "red" "green" "blue" (uchar, one colour per scan), so
//   that attribute survival can be tested;
// - no unreferenced vertices, and positions stored as Float64 so that files written by the tests read
//   back bit-exactly.
// All randomness comes from a std::mt19937_64 seeded with the params' seed: the same params give
// bit-identical scans on every run and platform that has the same libm.
#pragma once

#include <meshzipper/scan.h>
#include <meshzipper/types.h>

#include <cstdint>
#include <string>
#include <vector>

namespace meshzipper::test {

/// The true surface: z = amplitude * sin(2 pi x / wavelength_x) * cos(2 pi y / wavelength_y)
/// + tilt_x * x + tilt_y * y. Gentle by default: the slope stays below 0.5.
struct Surface {
    double amplitude = 0.04;
    double wavelength_x = 0.9;
    double wavelength_y = 1.3;
    double tilt_x = 0.0;
    double tilt_y = 0.0;
};

/// Height of the true surface at (x, y).
double surface_height(double x, double y, const Surface& surface = {});
/// Unit normal of the true surface at (x, y), pointing to +z.
Vec3 surface_normal(double x, double y, const Surface& surface = {});

/// A circular hole cut out of one scan: every vertex within `radius` of `center` (in x, y) is removed
/// with its faces.
struct GridHole {
    std::size_t scan = 0;
    double center_x = 0;
    double center_y = 0;
    double radius = 0.1;
};

/// Two or more patches in a row along +x, each overlapping the one before it by `overlap` of the
/// patch width. Scan k covers [k * width * (1 - overlap), ... + width] x [0, height].
struct OverlapParams {
    std::size_t count = 2;      ///< number of scans, >= 2
    double width = 1.0;         ///< extent of every patch along x
    double height = 1.0;        ///< extent of every patch along y
    double overlap = 0.3;       ///< fraction of `width` shared by neighbouring patches, in (0, 1)
    double spacing = 0.02;      ///< grid step of scan 0
    /// Grid step of every other scan is spacing * resolution_ratio (> 1: coarser).
    double resolution_ratio = 1.0;
    double noise = 0.0;         ///< standard deviation of the Gaussian noise added to z, every scan
    /// Rigid misregistration of scan 1: a rotation about the z axis through the centre of the patch,
    /// then a translation. Scan 1's to_world holds it.
    Vec3 misalign_translation{};
    double misalign_rotation_deg = 0.0;
    std::vector<GridHole> holes;  ///< explicit holes
    /// Random circular holes per scan, at seeded positions at least 2 radii inside the patch.
    std::size_t random_holes_per_scan = 0;
    double random_hole_radius = 0.08;
    bool attributes = true;
    Surface surface;
    std::uint64_t seed = 1;
};

/// The patches of OverlapParams ("grid0", "grid1", ...).
std::vector<Scan> overlapping_grids(const OverlapParams& params = {});

/// The paper's Figure 8: a dense grid with a hole in the middle, covered by one quad (two
/// triangles) slightly larger than the hole, lifted by `patch_offset` along +z.
struct HolePatchParams {
    enum class Shape { Square, Round };
    Shape shape = Shape::Square;
    double size = 1.0;            ///< the dense grid covers [0, size]^2
    double spacing = 0.02;        ///< its grid step
    double hole_size = 0.3;       ///< side of the square hole / diameter of the round one, centred
    double patch_scale = 1.2;     ///< patch side = hole_size * patch_scale
    /// z offset of the patch over the surface; negative means the default 0.1 * spacing.
    double patch_offset = -1.0;
    double noise = 0.0;           ///< on the dense grid only
    bool attributes = true;
    /// Flat by default: a single quad can only lie within ε of a flat or nearly flat surface.
    Surface surface{0.0, 1.0, 1.0, 0.0, 0.0};
    std::uint64_t seed = 1;
};

/// Scans {"dense", "patch"}.
std::vector<Scan> hole_patch(const HolePatchParams& params = {});

/// Three patches overlapping pairwise, with the square [0.6, 1.0]^2 (times `size`) covered by all three:
/// scan 0 on [0, 1] x [0, 1], scan 1 on [0.6, 1.6] x [0, 1], scan 2 on [0.3, 1.3] x [0.6, 1.6].
struct ThreeWayParams {
    double size = 1.0;
    double spacing = 0.02;
    /// Grid step of scan k is spacing * spacing_factors[k].
    double spacing_factors[3] = {1.0, 1.0, 1.0};
    double noise = 0.0;
    bool attributes = true;
    Surface surface;
    std::uint64_t seed = 1;
};

std::vector<Scan> three_way_overlap(const ThreeWayParams& params = {});

/// A fine scan ("fine", spacing) and one `ratio` times coarser ("coarse") overlapping it by `overlap`:
/// overlapping_grids with resolution_ratio = ratio, scans renamed.
struct FineCoarseParams {
    double spacing = 0.02;
    double overlap = 0.4;
    double noise = 0.0;
    bool attributes = true;
    Surface surface;
    std::uint64_t seed = 1;
};

std::vector<Scan> fine_and_coarse(double ratio, const FineCoarseParams& params = {});

/// The parameters random_case(seed) uses: 2-3 scans, resolution ratio in [1, 3], noise up to 5 % of
/// the spacing, misalignment up to 10 % of the spacing and 0.3 degrees, overlap 25-60 %, a random
/// hole in a third of the cases. Small grids (about 2,000-4,000 faces per scan) so that many seeds run
/// in a test.
OverlapParams random_case_params(std::uint64_t seed);
/// overlapping_grids(random_case_params(seed)).
std::vector<Scan> random_case(std::uint64_t seed);
/// One line describing the parameters, for test messages ("count=2 spacing=0.021 ...").
std::string describe(const OverlapParams& params);

/// The median edge length over all the scans' faces (what ZipperParams' "times spacing" refers to).
double median_spacing(const std::vector<Scan>& scans);

}  // namespace meshzipper::test
