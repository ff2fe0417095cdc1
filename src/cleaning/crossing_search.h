// The search for crossing faces near the seam: which pairs of faces cross, found with a hash grid of
// boxes and decided by the exact test of patches.h (triangles_cross). Relaxation, untangling and the
// patch tests of repair ask it; each asks about a band of faces, never the whole mesh.
#pragma once

#include "core/zip_mesh.h"

#include <utility>
#include <vector>

namespace meshzipper::zip {

/// The closed box of a triangle's corners.
struct FaceBox {
    Vec3 min, max;
    bool overlaps(const FaceBox& o) const {
        return min.x <= o.max.x && o.min.x <= max.x && min.y <= o.max.y && o.min.y <= max.y &&
               min.z <= o.max.z && o.min.z <= max.z;
    }
};
FaceBox face_box(const ZipMesh& mesh, const Triangle& t);

/// Whether one of `tris` crosses one of the mesh's `faces` (triangles_cross, where the boxes overlap).
bool crosses_any(const ZipMesh& mesh, const std::vector<Triangle>& tris, const std::vector<Index>& faces);

/// Pairs of faces (f < g) that cross, f or g one of `faces`, at least one of them a seam face. Every
/// alive face whose box overlaps the box of one of `faces` is tested with triangles_cross.
std::vector<std::pair<Index, Index>> crossings_of(const ZipMesh& mesh, const std::vector<Index>& faces);

}  // namespace meshzipper::zip
