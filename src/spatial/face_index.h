// FaceIndex: closest-point queries on the faces of one scan while erosion removes them. Removed faces
// are skipped by the query (their alive flag is read at query time), never rebuilt for. Built on
// Embree 3's BVH point queries (see bench/face_index_bench.cpp for the comparison with CGAL's AABB tree).
#pragma once

#include "core/zip_mesh.h"
#include "spatial/closest_point.h"

#include <memory>
#include <vector>

namespace meshzipper::spatial {

struct ClosestPoint {
    Index face = kInvalidIndex;  ///< kInvalidIndex when nothing is within the search radius
    TrianglePoint where;
    double distance() const { return std::sqrt(where.squared_distance); }
    bool found() const { return face != kInvalidIndex; }
};

class FaceIndex {
public:
    /// Indexes the given faces of mesh (typically the alive faces of one scan). The mesh must outlive
    /// the index; positions of indexed faces must not change while it is used. Runs of consecutive
    /// faces of the list share a box in the BVH: a list that keeps neighbours together (a scan's faces
    /// in index order) makes the fastest queries.
    FaceIndex(const zip::ZipMesh& mesh, std::vector<Index> faces);
    ~FaceIndex();
    FaceIndex(FaceIndex&&) noexcept;
    FaceIndex& operator=(FaceIndex&&) noexcept;

    /// The closest point on an indexed face that is still alive, within max_distance of p.
    /// Thread-safe for concurrent queries.
    ClosestPoint closest(Vec3 p, double max_distance) const;
    /// The same answer, given `known`: an alive indexed face with its closest point to p as
    /// closest_point_on_triangle computes it (the caller's candidate, e.g. the closest face of a
    /// neighbouring point), within max_distance. The query starts from it, so the BVH prunes with
    /// its distance and the face itself is not measured again.
    ClosestPoint closest(Vec3 p, double max_distance, const ClosestPoint& known) const;
    /// closest(p, max_distance).found(), without looking further once one face is within
    /// max_distance.
    bool has_face_within(Vec3 p, double max_distance) const;

    const std::vector<Index>& faces() const;

private:
    /// closest(p, max_distance, known), or with `any` some alive face within max_distance.
    ClosestPoint query(Vec3 p, double max_distance, const ClosestPoint& known, bool any) const;

    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// The result of projecting a point on a scan (Marras et al. 2010, Figure 2).
struct Projection {
    ClosestPoint closest;
    bool on_border = false;  ///< the closest point lies on a border edge or border vertex of the scan now
    /// The point projects: closer than ε and its closest point not on the scan's border.
    bool projects() const { return closest.found() && !on_border; }
};

/// Projects p on the scan indexed by `index`, within eps. The border test reads the mesh as it is now.
Projection project(const zip::ZipMesh& mesh, const FaceIndex& index, Vec3 p, double eps);

/// The border test of project: whether a closest point on `feature` of `face` lies on a border edge
/// or border vertex of the mesh as it is now.
bool is_on_border(const zip::ZipMesh& mesh, Index face, Feature feature);

}  // namespace meshzipper::spatial
