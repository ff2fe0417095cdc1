// Clipping (Marras et al. 2010, §2.2): zip the border of scan A into the surface of B.
//   1. refine_border (§2.2.1) splits A's border faces until every border edge projects inside a
//      single face of B (or ends on one of B's edges), inserting vertices on B's edges where the
//      edge crosses from one face of B to the next;
//   2. retriangulate (§2.2.2) cuts every face of B that A's projected border crosses, discards the
//      part under A and retriangulates the rest with a constrained triangulation in the face's
//      plane, so that B's new triangles use A's border vertices: one conforming mesh.
// "B" may be a group of scans already zipped together (the merged mesh so far).
#pragma once

#include "core/zip_mesh.h"
#include "spatial/face_index.h"

#include <meshzipper/params.h>
#include <meshzipper/zipper.h>

#include <cstdint>
#include <map>
#include <unordered_map>
#include <utility>
#include <vector>

namespace meshzipper::zip {

/// Where a vertex of A's border sits on B: inside one face (with barycentric coordinates of its
/// closest point, pulled strictly inside), on an edge of B (inserted there by refinement, or
/// projecting onto it), or nowhere (it does not project, Figure 2).
struct Anchor {
    enum class Kind : std::uint8_t { None, InFace, OnEdge, AtVertex };
    Kind kind = Kind::None;
    Index face = kInvalidIndex;  ///< InFace: the face of B
    Vec3 barycentric;            ///< InFace: weights of the face's corners
    Index p = kInvalidIndex;     ///< OnEdge: the edge (p, q) of B, with p < q; AtVertex: the vertex of B
    Index q = kInvalidIndex;
    double t = 0;  ///< OnEdge: position p + t (q - p)
};

/// The cases of §2.2.1 for one border edge (v0, v1) of A, named after the paper.
enum class ProjectionCase : std::uint8_t {
    SameFace,          ///< (a) both ends project in one face of B: the edge is associated with it
    AdjacentFaces,     ///< (b) the faces share an edge e_S: new vertex on e_S, the face of A is split in two
    NonAdjacentFaces,  ///< (c) split at the midpoint of the border edge, both halves queued
    OneEndProjects,    ///< (d) one end does not project: it is taken to lie on an ideal face of B
                       ///<     beyond B's border; the edge is cut where it crosses B's border
    NoEndProjects,     ///< (e) neither end projects: nothing to do
};

std::string_view projection_case_name(ProjectionCase c);

/// B as the clipping sees it: the faces of a group of scans, indexed.
struct ClipTarget {
    const spatial::FaceIndex* index = nullptr;
    std::vector<std::uint8_t> in_group;  ///< per scan id: 1 when the scan belongs to B
    bool contains_face(const ZipMesh& mesh, Index f) const {
        return mesh.alive(f) && in_group[mesh.face_scan[f]] != 0;
    }
};

/// What refinement leaves for retriangulation.
struct Refinement {
    /// Border edges of A (directed: A's face on the left), each associated with one face of B.
    std::unordered_map<Index, std::vector<std::pair<Index, Index>>> segments_by_face;
    /// Anchors of A's border vertices that have one.
    std::unordered_map<Index, Anchor> anchors;
    /// Vertices that lie on an edge of B, by edge (p < q): these split B's faces on both sides.
    std::map<std::pair<Index, Index>, std::vector<Index>> on_edge_vertices;
    std::size_t border_edges = 0;
    std::size_t vertices_inserted = 0;
    std::size_t midpoint_splits = 0;
    std::size_t vertex_snaps = 0;      ///< border edges split at a vertex of B they pass through
    std::size_t samples_merged = 0;    ///< border vertices of A right above a vertex of B, merged into it
    std::size_t coincident_edges = 0;  ///< border edges of A that are an edge of B (coincident samples)
    std::size_t unassigned_edges = 0;  ///< edges over B that could not be associated (too short to split)
    std::array<std::size_t, 5> case_counts{};  ///< how often each ProjectionCase was met
};

/// The anchor of vertex v of A on B (projection within eps; see Anchor).
Anchor anchor_on(const ZipMesh& mesh, const ClipTarget& target, Index v, double eps);

/// Classifies border edge (u, v) of A against B from the anchors of its ends (§2.2.1). For
/// AdjacentFaces, `shared_edge` receives the edge of B the two faces share.
ProjectionCase classify_edge(const ZipMesh& mesh, const ClipTarget& target, const Anchor& au,
                             const Anchor& av, Index* common_face = nullptr,
                             std::pair<Index, Index>* shared_edge = nullptr);

/// §2.2.1: refines A's border faces until every border edge over B is associated with one face of B.
/// `group_a` flags (per scan id) the scans whose border is refined: one scan, or a merged group.
Refinement refine_border(ZipMesh& mesh, const std::vector<std::uint8_t>& group_a, const ClipTarget& target,
                         double eps, const ClipParams& params);

/// Why a face of B could not be cut (it is then removed, leaving a small hole).
enum class CutFailure : std::uint8_t {
    AnchorOutsideFace,  ///< a segment end is not anchored in the face it was associated with
    CoincidentPoints,   ///< two different vertices at one point of the face's plane
    CrossingSegments,   ///< A's projected border crosses itself inside the face
    SplitSegment,       ///< a point lies on a segment, splitting the constraint
    NotSeparated,       ///< the polylines do not separate the face (a dangling end)
    NonManifoldEdge,    ///< a new triangle would give an edge three faces
    Count
};
std::string_view cut_failure_name(CutFailure f);

/// A's border polylines that end inside a face of B (the border leaves B's surface there without
/// crossing B's border) cannot cut that face. Each free end is continued in a straight line to where
/// it leaves the face, with a new vertex of B on that edge (shared with the face beyond it), so the
/// cut separates the face. Returns the number of ends extended.
std::size_t extend_dangling_ends(ZipMesh& mesh, Refinement& refinement);

struct RetriangulationResult {
    std::array<std::size_t, static_cast<std::size_t>(CutFailure::Count)> failures{};
    std::size_t faces_clipped = 0;
    std::size_t faces_discarded = 0;
    std::size_t faces_failed = 0;  ///< faces whose cut could not be made and were removed
    std::size_t triangles_created = 0;
};

/// A's faces after refinement as retriangulation queries them: in `built` (erosion's index of A's
/// scan, or an index of them all), plus those in `made` (if any; the faces refinement made). The
/// closest point over both is the one a single index of them all gives: the closest alive face, ties
/// to the lowest face id.
struct IndexOfA {
    const spatial::FaceIndex* built = nullptr;
    const spatial::FaceIndex* made = nullptr;
    spatial::ClosestPoint closest(Vec3 p, double max_distance) const {
        const spatial::ClosestPoint in_built = built->closest(p, max_distance);
        return made ? made->closest(p, max_distance, in_built) : in_built;
    }
    /// spatial::project on the faces of both.
    spatial::Projection project(const ZipMesh& mesh, Vec3 p, double eps) const {
        spatial::Projection out;
        out.closest = closest(p, eps);
        if (out.closest.found())
            out.on_border = spatial::is_on_border(mesh, out.closest.face, out.closest.where.feature);
        return out;
    }
};

/// §2.2.2: cuts B's faces along A's refined border, discards what lies under A, retriangulates the
/// rest (CGAL constrained Delaunay triangulation with exact predicates). `a_index` indexes A's faces
/// after refinement; it bounds the discarded region to what A really covers.
RetriangulationResult retriangulate(ZipMesh& mesh, const ClipTarget& target, const Refinement& refinement,
                                    const IndexOfA& a_index, double eps);

/// The index of every scan's faces that erosion used, built when the mesh had `face_count` faces.
/// Erosion and clipping remove faces but move no vertex, and a query skips removed faces and answers
/// the exact closest alive face (ties to the lowest id) whatever else is indexed: while no face of a
/// scan was made after it, the scan's index answers as a new index of its alive faces would.
struct ScanIndices {
    const std::vector<spatial::FaceIndex>* of_scan = nullptr;
    Index face_count = 0;
};

/// Both steps for one pair: the border of group A zipped into group B (flags per scan id). Fills the
/// clip part of the report. `built` (optional) saves building B's index when B is one scan whose
/// faces are all in it, and most of A's when A is one scan.
void clip_group_into(ZipMesh& mesh, const std::vector<std::uint8_t>& group_a,
                     const std::vector<std::uint8_t>& group_b, double eps, const ClipParams& params,
                     ClipReport& report, const ScanIndices& built = {});

}  // namespace meshzipper::zip
