// ZipMesh: the working mesh of the zipperer. All scans live in one vertex and face index space, so
// that clipping can make a face of scan B use a vertex of scan A (that is what "zipped" means).
// Faces are removed by a flag (erosion removes them by the thousand) and compacted once, at the end.
// Every new vertex gets its attributes through add_vertex's blend: the single place where colour,
// confidence and normals are interpolated.
#pragma once

#include "core/face_list.h"

#include <meshzipper/mesh.h>
#include <meshzipper/scan.h>
#include <meshzipper/types.h>

#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace meshzipper::zip {

/// What the zipperer knows of each input scan.
struct ScanInfo {
    std::string name;
    std::optional<Vec3> view_direction;  ///< world frame, unit, from scanner towards the surface
    std::optional<Vec3> viewpoint;
    double spacing = 0;           ///< median edge length of the scan's faces
    std::size_t input_order = 0;  ///< position in the caller's list
    Box3 bbox;
};

struct ZipMesh {
    // --- vertices ---------------------------------------------------------------------------
    std::vector<Vec3> positions;
    std::vector<Index> vertex_scan;
    std::vector<std::uint8_t> vertex_original;     ///< 1: an input sample (never moved); 0: made here
    std::vector<PropertyArray> vertex_properties;  ///< the union of the scans' properties, by name
    // --- faces ------------------------------------------------------------------------------
    std::vector<Triangle> triangles;
    std::vector<Index> face_scan;
    std::vector<std::uint8_t> face_alive;
    std::vector<std::uint8_t> face_seam;  ///< 1: made by refinement or clipping (the seam band)
    // --- adjacency: every face ever incident to a vertex; dead faces are skipped on use ----------
    std::vector<FaceList> vertex_faces;  ///< short lists inline (core/face_list.h)
    /// Per vertex: 1 when its alive faces may have changed (add_face, remove_face and restore_face
    /// set it at the face's corners) since fix_vertices last found it with one fan. A vertex with 0
    /// has at most one fan, so that fix_vertices visits only the vertices set (see
    /// split_nonmanifold_vertices). Turning a face's corners (the same edges) leaves it alone.
    std::vector<std::uint8_t> fans_changed;
    // --- scans --------------------------------------------------------------------------------
    std::vector<ScanInfo> scans;
    std::size_t alive_faces = 0;

    std::size_t vertex_count() const { return positions.size(); }
    std::size_t face_count() const { return triangles.size(); }
    bool alive(Index f) const { return face_alive[f] != 0; }

    /// A new vertex at p owned by `scan`, whose properties are the weighted blend of the given
    /// vertices' (weights should sum to 1). Normals are renormalised, integer types rounded.
    Index add_vertex(Vec3 p, Index scan, std::span<const std::pair<Index, double>> blend);
    Index add_face(Triangle t, Index scan, bool seam);
    void remove_face(Index f);
    /// Undoes remove_face(f) (a trial edit that did not work out), as long as compact_adjacency has
    /// not run since.
    void restore_face(Index f);

    /// Calls fn(f) for every alive face incident to v.
    template <class Fn>
    void for_each_face_of_vertex(Index v, Fn&& fn) const {
        for (Index f : vertex_faces[v])
            if (face_alive[f]) fn(f);
    }
    /// The alive faces that contain both u and v (an edge has at most two in a manifold mesh).
    std::vector<Index> edge_faces(Index u, Index v) const;
    std::size_t edge_face_count(Index u, Index v) const;
    /// The alive face other than f on edge (u, v), or kInvalidIndex (a border edge).
    Index opposite_face(Index f, Index u, Index v) const;
    bool is_border_edge(Index u, Index v) const { return edge_face_count(u, v) == 1; }
    /// True when v has an alive face and one of its edges is a border edge.
    bool is_border_vertex(Index v) const;
    /// Faces of `scan` that have a border edge or a border vertex.
    std::vector<Index> border_faces(Index scan) const;
    /// The directed border edges (u -> v as the face traverses them, so the face lies on the left)
    /// of a scan's alive faces.
    std::vector<std::pair<Index, Index>> border_edges(Index scan) const;

    Vec3 face_normal(Index f) const;  ///< unit (zero for a degenerate face)
    double face_area(Index f) const;

    /// Drops dead entries from vertex_faces (call after a stage that removed many faces).
    void compact_adjacency();
};

/// Puts the scans (already in one frame) into one ZipMesh, in the given order: scan i's vertices and
/// faces get scan id i; properties are united by name (missing ones filled with 0).
ZipMesh build_zip_mesh(const std::vector<Scan>& scans);

/// The alive faces as a TriangleMesh with provenance (vertex_scan, face_scan). Vertices no alive face
/// uses are dropped, except original samples when keep_unused_samples is set.
TriangleMesh to_triangle_mesh(const ZipMesh& mesh, bool keep_unused_samples = false);

}  // namespace meshzipper::zip
