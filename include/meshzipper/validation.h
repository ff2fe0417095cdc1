// Named checks and measures of a triangle mesh. `meshzipper info`, the zipperer's debug mode and
// the tests all use these, so that "manifold" means one thing everywhere.
#pragma once

#include <meshzipper/mesh.h>
#include <meshzipper/types.h>

#include <cstddef>
#include <vector>

namespace meshzipper {

struct MeshCheck {
    std::size_t vertices = 0;
    std::size_t faces = 0;
    std::size_t unreferenced_vertices = 0;
    Box3 bbox;  ///< over all vertices
    double median_edge = 0;
    std::size_t boundary_edges = 0;
    std::size_t boundary_loops = 0;
    std::size_t connected_components = 0;  ///< of the faces (edge-connected), isolated vertices not counted
    std::size_t non_manifold_edges = 0;    ///< edges with more than two faces
    std::size_t non_manifold_vertices = 0;  ///< vertices whose faces form more than one fan (bowties)
    std::size_t duplicate_faces = 0;        ///< faces with the same vertex set as an earlier face
    std::size_t degenerate_faces = 0;       ///< a repeated index, or zero area
    std::size_t inconsistent_orientation_edges = 0;  ///< edges whose two faces traverse it the same way

    bool is_manifold() const { return non_manifold_edges == 0 && non_manifold_vertices == 0; }
    bool is_clean() const { return is_manifold() && duplicate_faces == 0 && degenerate_faces == 0; }
};

/// All the counts above, in one pass over the mesh (plus a sort of the edges).
MeshCheck check_mesh(const TriangleMesh& mesh);

/// The boundary loops as closed vertex cycles (each boundary edge in exactly one loop; a loop may
/// pass a non-manifold vertex twice).
std::vector<std::vector<Index>> boundary_loops(const TriangleMesh& mesh);

/// The edge-connected component of each face (0..n-1, in order of first face).
std::vector<Index> face_components(const TriangleMesh& mesh, std::size_t* count = nullptr);

/// Median length of the (unique) edges; 0 for a mesh with no faces.
double median_edge_length(const TriangleMesh& mesh);

/// Smallest interior angle of triangle f, in degrees (0 for a degenerate one).
double min_angle_degrees(const TriangleMesh& mesh, Index f);

/// Total area of the triangles.
double surface_area(const TriangleMesh& mesh);

}  // namespace meshzipper
