// Removal and retriangulation (Marras et al. 2010, §2.2.2, Figure 7): each face of B that A's refined
// border crosses is cut along the border polylines; the part under A is discarded and the rest is
// triangulated again with a constrained Delaunay triangulation in the face's plane. The new
// triangles use A's border vertices, so A and B become one conforming mesh along the seam.
#include "clipping/clipping.h"

#include <meshzipper/errors.h>

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Constrained_triangulation_face_base_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_data_structure_2.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <unordered_map>
#include <unordered_set>

namespace meshzipper::zip {
namespace {

struct PointInfo {
    Index id = kInvalidIndex;
    std::uint8_t sides = 0;  ///< bit j: the point lies on side j (corner j to corner j+1) of the face
};

enum Label : int { kUnset = 0, kKeep = 1, kDiscard = 2 };

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using VertexBase = CGAL::Triangulation_vertex_base_with_info_2<PointInfo, Kernel>;
using FaceInfoBase = CGAL::Triangulation_face_base_with_info_2<int, Kernel>;
using FaceBase = CGAL::Constrained_triangulation_face_base_2<Kernel, FaceInfoBase>;
using Tds = CGAL::Triangulation_data_structure_2<VertexBase, FaceBase>;
// Exact predicates decide every orientation and in-circle test exactly: the topology of the cut
// cannot be wrong because of rounding.
using Cdt = CGAL::Constrained_Delaunay_triangulation_2<Kernel, Tds, CGAL::Exact_predicates_tag>;

/// The outcome of cutting one face of B.
struct FacePlan {
    bool ok = false;
    CutFailure failure = CutFailure::Count;
    std::vector<Triangle> kept;
    std::array<bool, 3> side_discard{};  ///< some discarded piece touches side j
    std::array<bool, 3> side_keep{};
};

struct FaceFrame {
    Vec3 origin, e1, e2;
    std::array<double, 2> to_2d(Vec3 p) const { return {dot(p - origin, e1), dot(p - origin, e2)}; }
};

FaceFrame face_frame(const ZipMesh& mesh, Index f) {
    const Triangle& t = mesh.triangles[f];
    const Vec3 a = mesh.positions[t[0]], b = mesh.positions[t[1]], c = mesh.positions[t[2]];
    const Vec3 n = normalized(cross(b - a, c - a));
    const Vec3 e1 = normalized(b - a);
    return {a, e1, cross(n, e1)};
}

/// Cuts face f of B along `segments` (directed border edges of A, A's faces on their left) and
/// retriangulates; the covered side is their left when A faces the same way as B (see
/// a_faces_same_way_as_b); `whole_label` labels a face that has no segment.
FacePlan plan_face(const ZipMesh& mesh, Index f, const std::vector<std::pair<Index, Index>>& segments,
                   const Refinement& refinement, bool a_faces_b, Label whole_label) {
    FacePlan plan;
    Cdt cdt;
    const auto fail = [&](CutFailure why) {
        plan.failure = why;
        return plan;
    };
    const Triangle& tri = mesh.triangles[f];
    const FaceFrame frame = face_frame(mesh, f);
    std::array<std::array<double, 2>, 3> corner2d;
    for (int j = 0; j < 3; ++j) corner2d[j] = frame.to_2d(mesh.positions[tri[j]]);

    // A face holds a handful of points and segments: the lookups below search small flat lists
    // (hashing them cost more than the triangulation; this runs for every face the cut touches).
    // (The lists of this function are kept from face to face, cleared here: a face's handful of
    // entries cost an allocation each otherwise, and this runs for every face the cut touches.)
    thread_local std::vector<std::pair<Index, Cdt::Vertex_handle>> handles;
    handles.clear();
    const auto handle_of = [&](Index id) {
        const auto it =
            std::find_if(handles.begin(), handles.end(), [id](const auto& h) { return h.first == id; });
        return it == handles.end() ? Cdt::Vertex_handle() : it->second;
    };
    const auto has_point = [&](Index id) { return handle_of(id) != Cdt::Vertex_handle(); };
    bool clash = false;
    const auto add_point = [&](Index id, std::array<double, 2> xy, std::uint8_t sides) {
        if (has_point(id)) return;
        const Cdt::Vertex_handle vh = cdt.insert(Cdt::Point(xy[0], xy[1]));
        if (vh->info().id != kInvalidIndex && vh->info().id != id) clash = true;  // two ids at one point
        vh->info() = {id, sides};
        handles.emplace_back(id, vh);
    };
    for (int j = 0; j < 3; ++j)
        add_point(tri[j], corner2d[j], static_cast<std::uint8_t>((1u << j) | (1u << ((j + 2) % 3))));
    // The points on each side, in order from corner j: the sides are constrained too, so that a point
    // that rounding put a hair inside the face cannot open a passage between the two sides of a cut.
    thread_local std::array<std::vector<std::pair<double, Index>>, 3> side_points;
    for (int j = 0; j < 3; ++j) {
        const Index a = tri[j], b = tri[(j + 1) % 3];
        side_points[j] = {{0.0, a}, {1.0, b}};
        const auto it = refinement.on_edge_vertices.find({std::min(a, b), std::max(a, b)});
        if (it == refinement.on_edge_vertices.end()) continue;
        for (Index w : it->second) {
            const Anchor& an = refinement.anchors.at(w);
            const double s = (a == an.p) ? an.t : 1 - an.t;  // from corner j
            const std::array<double, 2> xy{corner2d[j][0] + s * (corner2d[(j + 1) % 3][0] - corner2d[j][0]),
                                           corner2d[j][1] + s * (corner2d[(j + 1) % 3][1] - corner2d[j][1])};
            add_point(w, xy, static_cast<std::uint8_t>(1u << j));
            side_points[j].emplace_back(s, w);
        }
    }
    for (const auto& [u, v] : segments)
        for (Index x : {u, v}) {
            if (has_point(x)) continue;
            const Anchor& an = refinement.anchors.at(x);
            if (an.kind != Anchor::Kind::InFace || an.face != f) return fail(CutFailure::AnchorOutsideFace);
            const Vec3& w = an.barycentric;
            add_point(x,
                      {w.x * corner2d[0][0] + w.y * corner2d[1][0] + w.z * corner2d[2][0],
                       w.x * corner2d[0][1] + w.y * corner2d[1][1] + w.z * corner2d[2][1]},
                      0);
        }
    if (clash) return fail(CutFailure::CoincidentPoints);
    for (auto& pts : side_points) {
        std::sort(pts.begin(), pts.end());
        for (std::size_t k = 0; k + 1 < pts.size(); ++k)
            if (pts[k].second != pts[k + 1].second)
                cdt.insert_constraint(handle_of(pts[k].second), handle_of(pts[k + 1].second));
    }

    // The covered side of each segment is its left, in this face's frame as in A's (A facing B's way,
    // as it does but for a scan given inside out): the pieces kept on the right then traverse each
    // seam edge against A's face on it, so that A and B make one consistently oriented mesh. (Reading the
    // side from the normals of A's border face and of this face kept the covered side, or glued the kept one
    // to A the same way round, wherever the two disagreed: at a crease of B, or where a border face of A is
    // tilted by noise.)
    const Label left_label = a_faces_b ? kDiscard : kKeep, right_label = a_faces_b ? kKeep : kDiscard;
    thread_local std::vector<std::uint64_t> a_on_left;  // directed edges (a << 32 | b) with A on their left
    a_on_left.clear();
    const auto key = [](Index a, Index b) { return (std::uint64_t(a) << 32) | b; };
    const auto is_a_on_left = [&](std::uint64_t k) {
        return std::find(a_on_left.begin(), a_on_left.end(), k) != a_on_left.end();
    };
    for (const auto& [u, v] : segments) {
        if (u == v) return fail(CutFailure::CoincidentPoints);
        a_on_left.push_back(key(u, v));
        cdt.insert_constraint(handle_of(u), handle_of(v));
    }
    // Where A's projected border runs along a side of the face (it crosses a crease of B there: the
    // crease's edge is the point of B closest to a whole wedge of space), its segments lie on the
    // side, listed for either of the side's two faces. They separate covered from kept like any
    // other segment; kept whole, the face would traverse them with A's faces. The side is
    // constrained already between consecutive points: each piece is directed as the segment it
    // lies on.
    for (int j = 0; j < 3; ++j) {
        const std::vector<std::pair<double, Index>>& pts = side_points[j];
        // The first place of each point on the side (a point listed twice keeps its first).
        const auto at = [&](Index x) {
            std::size_t k = 0;
            while (k < pts.size() && pts[k].second != x) ++k;
            return k;
        };
        const auto add_pieces = [&](const std::vector<std::pair<Index, Index>>& list) {
            for (const auto& [u, v] : list) {
                const std::size_t iu = at(u), iv = at(v);
                if (iu == pts.size() || iv == pts.size() || u == v) continue;
                const std::size_t lo = std::min(iu, iv), hi = std::max(iu, iv);
                for (std::size_t k = lo; k < hi; ++k) {
                    const Index a = pts[k].second, b = pts[k + 1].second;
                    a_on_left.push_back(iu < iv ? key(a, b) : key(b, a));
                }
            }
        };
        add_pieces(segments);
        const Index g = mesh.opposite_face(f, tri[j], tri[(j + 1) % 3]);
        if (g == kInvalidIndex) continue;
        if (const auto it = refinement.segments_by_face.find(g); it != refinement.segments_by_face.end())
            add_pieces(it->second);
    }
    // A constraint crossing another makes a point of its own: the border folds over itself here.
    if (cdt.number_of_vertices() != handles.size()) return fail(CutFailure::CrossingSegments);

    // First in, first out: a vector read from `next` (a face has a dozen triangles; a deque would
    // allocate more than they take).
    thread_local std::vector<Cdt::Face_handle> queue;
    queue.clear();
    std::size_t next = 0;
    for (Cdt::Face_handle fh : cdt.finite_face_handles()) fh->info() = kUnset;
    for (Cdt::Face_handle fh : cdt.finite_face_handles()) {
        for (int i = 0; i < 3; ++i) {
            if (!fh->is_constrained(i)) continue;
            const PointInfo& pa = fh->vertex(Cdt::ccw(i))->info();
            const PointInfo& pb = fh->vertex(Cdt::cw(i))->info();
            // fh lies on the left of the directed edge vertex(ccw(i)) -> vertex(cw(i)).
            const Index a = pa.id, b = pb.id;
            Label label;
            if (is_a_on_left(key(a, b)))
                label = left_label;
            else if (is_a_on_left(key(b, a)))
                label = right_label;
            else if (pa.sides & pb.sides)
                continue;  // a piece of a side of the face, not of A's border
            else
                return fail(CutFailure::SplitSegment);
            if (fh->info() != kUnset && fh->info() != label) return fail(CutFailure::NotSeparated);
            if (fh->info() == kUnset) {
                fh->info() = label;
                queue.push_back(fh);
            }
        }
    }
    while (next < queue.size()) {
        const Cdt::Face_handle fh = queue[next++];
        for (int i = 0; i < 3; ++i) {
            if (fh->is_constrained(i)) continue;
            const Cdt::Face_handle nb = fh->neighbor(i);
            if (cdt.is_infinite(nb)) continue;
            if (nb->info() == kUnset) {
                nb->info() = fh->info();
                queue.push_back(nb);
            } else if (nb->info() != fh->info()) {
                return fail(CutFailure::NotSeparated);  // a dangling polyline: both labels reach one region
            }
        }
    }
    for (Cdt::Face_handle fh : cdt.finite_face_handles()) {
        if (fh->info() == kUnset) fh->info() = whole_label;
        const PointInfo &a = fh->vertex(0)->info(), &b = fh->vertex(1)->info(), &c = fh->vertex(2)->info();
        for (int i = 0; i < 3; ++i) {
            if (!cdt.is_infinite(fh->neighbor(i))) continue;
            const std::uint8_t common =
                fh->vertex(Cdt::ccw(i))->info().sides & fh->vertex(Cdt::cw(i))->info().sides;
            for (int j = 0; j < 3; ++j)
                if (common & (1u << j))
                    (fh->info() == kDiscard ? plan.side_discard : plan.side_keep)[j] = true;
        }
        // A triangle whose corners all lie on one side of F is a sliver along that side (the points
        // on a side are only collinear up to rounding): it has no area in 3-D either.
        if ((a.sides & b.sides & c.sides) != 0) continue;
        if (fh->info() == kKeep) plan.kept.push_back({a.id, b.id, c.id});
    }
    plan.ok = true;
    return plan;
}

/// mesh.edge_face_count(a, b), read from the end with the shorter list of faces: the faces that hold
/// both ends are the same from either, and the seam's vertices list many dead faces until clipping
/// compacts the adjacency at its end.
std::size_t faces_on_edge(const ZipMesh& mesh, Index a, Index b) {
    return mesh.vertex_faces[a].size() <= mesh.vertex_faces[b].size() ? mesh.edge_face_count(a, b)
                                                                      : mesh.edge_face_count(b, a);
}

/// True when face g of B lies under A: its centroid projects on A (not on A's border) and its
/// corners are within eps of A. This bounds the flood that discards B's faces under A.
bool covered_by(const ZipMesh& mesh, Index g, const IndexOfA& a_index, double eps) {
    const Triangle& t = mesh.triangles[g];
    const Vec3 centroid = (mesh.positions[t[0]] + mesh.positions[t[1]] + mesh.positions[t[2]]) / 3.0;
    if (!a_index.project(mesh, centroid, eps).projects()) return false;
    for (Index v : t)
        if (!a_index.closest(mesh.positions[v], eps).found()) return false;
    return true;
}

/// Whether A faces the same way as B along the seam, so that A lies on the left of its directed
/// border in B's faces too. Overlapping scans are seen from the same side, each oriented towards its
/// scanner, so they agree but for a scan given inside out. Decided once for all the cut, by the
/// normals of A's border faces against those of the faces of B under them: face by face they also
/// disagree at creases of B and where a border face of A is tilted by noise.
bool a_faces_same_way_as_b(const ZipMesh& mesh, const ClipTarget& target, const Refinement& refinement) {
    double agreement = 0;
    for (const auto& [f, segments] : refinement.segments_by_face) {
        const Vec3 nb = mesh.face_normal(f);
        for (const auto& [u, v] : segments)
            mesh.for_each_face_of_vertex(u, [&](Index g) {
                if (target.contains_face(mesh, g)) return;
                const Triangle& t = mesh.triangles[g];
                for (int j = 0; j < 3; ++j)
                    if (t[j] == u && t[(j + 1) % 3] == v) agreement += dot(mesh.face_normal(g), nb);
            });
    }
    return agreement >= 0;
}

}  // namespace

namespace {

constexpr double kSideEndFraction = 1e-3;

/// The position of an anchored vertex in face f's plane coordinates (see plan_face).
std::array<double, 2> anchor_2d(const ZipMesh& mesh, Index f, const FaceFrame& frame, const Anchor& an,
                                Index v) {
    const Triangle& t = mesh.triangles[f];
    if (an.kind == Anchor::Kind::InFace && an.face == f) {
        Vec3 p{};
        for (int j = 0; j < 3; ++j) p += an.barycentric[j] * mesh.positions[t[j]];
        return frame.to_2d(p);
    }
    if (an.kind == Anchor::Kind::OnEdge)
        return frame.to_2d(mesh.positions[an.p] + an.t * (mesh.positions[an.q] - mesh.positions[an.p]));
    if (an.kind == Anchor::Kind::AtVertex) return frame.to_2d(mesh.positions[an.p]);
    return frame.to_2d(mesh.positions[v]);
}

}  // namespace

std::size_t extend_dangling_ends(ZipMesh& mesh, Refinement& refinement) {
    std::size_t extended = 0;
    std::vector<std::pair<Index, std::pair<Index, Index>>> added;
    // Each segment end's degree in its face: a face has a handful of segments, so a flat list,
    // searched, and kept from face to face (a hash map per face allocated more than it looked up).
    std::vector<std::pair<Index, int>> degrees;
    const auto degree = [&](Index x) -> int& {
        for (auto& [y, d] : degrees)
            if (y == x) return d;
        return degrees.emplace_back(x, 0).second;
    };
    for (const auto& [f, segments] : refinement.segments_by_face) {
        degrees.clear();
        for (const auto& [u, v] : segments) {
            ++degree(u);
            ++degree(v);
        }
        const Triangle tri = mesh.triangles[f];
        const FaceFrame frame = face_frame(mesh, f);
        std::array<std::array<double, 2>, 3> c2;
        for (int j = 0; j < 3; ++j) c2[j] = frame.to_2d(mesh.positions[tri[j]]);
        for (const auto& [u, v] : segments) {
            for (const bool at_end : {true, false}) {
                const Index x = at_end ? v : u, w = at_end ? u : v;
                const Anchor& ax = refinement.anchors.at(x);
                if (degree(x) != 1 || ax.kind != Anchor::Kind::InFace || ax.face != f) continue;
                const auto x2 = anchor_2d(mesh, f, frame, ax, x),
                           w2 = anchor_2d(mesh, f, frame, refinement.anchors.at(w), w);
                const double dx = x2[0] - w2[0], dy = x2[1] - w2[1];
                if (!(dx * dx + dy * dy > 0)) continue;
                // Where the straight continuation of the border leaves the face.
                int side = -1;
                double best_s = std::numeric_limits<double>::infinity(), side_t = 0;
                for (int j = 0; j < 3; ++j) {
                    const auto& a = c2[j];
                    const auto& b = c2[(j + 1) % 3];
                    const double ex = b[0] - a[0], ey = b[1] - a[1];
                    const double den = dx * ey - dy * ex;
                    if (std::fabs(den) < 1e-300) continue;
                    const double rx = a[0] - x2[0], ry = a[1] - x2[1];
                    const double s_ray = (rx * ey - ry * ex) / den, t_side = (rx * dy - ry * dx) / den;
                    if (s_ray > 0 && t_side >= 0 && t_side <= 1 && s_ray < best_s) {
                        best_s = s_ray;
                        side = j;
                        side_t = t_side;
                    }
                }
                if (side < 0) continue;
                const Index p = tri[side], q = tri[(side + 1) % 3];
                Index e;
                if (side_t < kSideEndFraction || side_t > 1 - kSideEndFraction) {
                    e = side_t < 0.5 ? p : q;  // straight into a corner
                } else {
                    const std::pair<Index, double> blend[2] = {{p, 1 - side_t}, {q, side_t}};
                    e = mesh.add_vertex(mesh.positions[p] + side_t * (mesh.positions[q] - mesh.positions[p]),
                                        mesh.face_scan[f], blend);
                    Anchor an;
                    an.kind = Anchor::Kind::OnEdge;
                    an.p = std::min(p, q);
                    an.q = std::max(p, q);
                    an.t = (p == an.p) ? side_t : 1 - side_t;
                    refinement.anchors[e] = an;
                    refinement.on_edge_vertices[{an.p, an.q}].push_back(e);
                }
                // Directed as the segment it continues, so that A lies on its left too.
                added.push_back({f, at_end ? std::pair{x, e} : std::pair{e, x}});
                degree(x) = 2;
                ++extended;
            }
        }
    }
    for (const auto& [f, seg] : added) refinement.segments_by_face[f].push_back(seg);
    return extended;
}

std::string_view cut_failure_name(CutFailure f) {
    switch (f) {
        case CutFailure::AnchorOutsideFace:
            return "anchor-outside-face";
        case CutFailure::CoincidentPoints:
            return "coincident-points";
        case CutFailure::CrossingSegments:
            return "crossing-segments";
        case CutFailure::SplitSegment:
            return "split-segment";
        case CutFailure::NotSeparated:
            return "not-separated";
        case CutFailure::NonManifoldEdge:
            return "non-manifold-edge";
        case CutFailure::Count:
            break;
    }
    return "?";
}

namespace {

/// The seam faces of B under A that the flood over shared edges cannot reach: an earlier step's seam
/// where three or four scans meet leaves faces of B joined to the rest only at a corner (a sliver cut
/// away beside them, a fan split apart). Kept, each stays under A's new seam as a second layer (all
/// ten: the faces of bun180, chin and ear_back under bun270, the last scan zipped). So from the faces
/// cut or discarded, every seam face of B that shares a corner with one and is covered by A goes too,
/// and so on from those. Input faces are left to the flood: erosion decided what of them lies in the
/// overlap.
/// Whether edge (p, q) of a face of A is a border of A itself: no face off B lies across it. Where
/// coincident samples were zipped by identity (refine.cpp), B's faces close the mesh around A's
/// border, so the mesh's own border test no longer sees it.
bool is_own_border_edge_of_a(const ZipMesh& mesh, const ClipTarget& target, Index p, Index q) {
    std::size_t a_faces = 0;
    for (Index g : mesh.edge_faces(p, q))
        if (mesh.alive(g) && !target.contains_face(mesh, g)) ++a_faces;
    return a_faces < 2;
}

/// covered_by, with A's own border counted as border too: the corner flood below reaches faces that
/// no cut bounds, so a face beyond A's border must not pass for covered because B's faces hide that
/// border from the mesh.
bool covered_by_inside_a(const ZipMesh& mesh, const ClipTarget& target, Index g, const IndexOfA& a_index,
                         double eps) {
    if (!covered_by(mesh, g, a_index, eps)) return false;
    const Triangle& t = mesh.triangles[g];
    const Vec3 centroid = (mesh.positions[t[0]] + mesh.positions[t[1]] + mesh.positions[t[2]]) / 3.0;
    const spatial::Projection pr = a_index.project(mesh, centroid, eps);
    const Triangle& f = mesh.triangles[pr.closest.face];
    const spatial::Feature feature = pr.closest.where.feature;
    if (spatial::is_edge(feature)) {
        const int j = spatial::edge_index(feature);
        return !is_own_border_edge_of_a(mesh, target, f[j], f[(j + 1) % 3]);
    }
    if (spatial::is_vertex(feature)) {
        const Index v = f[spatial::vertex_index(feature)];
        bool on_border = false;
        mesh.for_each_face_of_vertex(v, [&](Index h) {
            if (target.contains_face(mesh, h)) return;
            for (Index x : mesh.triangles[h])
                if (x != v) on_border |= is_own_border_edge_of_a(mesh, target, v, x);
        });
        return !on_border;
    }
    return true;
}

void discard_seam_faces_at_corners(const ZipMesh& mesh, const ClipTarget& target,
                                   const std::unordered_map<Index, FacePlan>& plans, const IndexOfA& a_index,
                                   double eps, std::unordered_set<Index>& discarded) {
    std::vector<Index> todo;
    for (const auto& [f, plan] : plans) todo.push_back(f);
    todo.insert(todo.end(), discarded.begin(), discarded.end());
    std::unordered_set<Index> seen(todo.begin(), todo.end());
    while (!todo.empty()) {
        const Index f = todo.back();
        todo.pop_back();
        for (Index v : mesh.triangles[f])
            mesh.for_each_face_of_vertex(v, [&](Index g) {
                if (!mesh.face_seam[g] || !target.contains_face(mesh, g) || !seen.insert(g).second) return;
                if (!covered_by_inside_a(mesh, target, g, a_index, eps)) return;
                discarded.insert(g);
                todo.push_back(g);
            });
    }
}

}  // namespace

RetriangulationResult retriangulate(ZipMesh& mesh, const ClipTarget& target, const Refinement& refinement,
                                    const IndexOfA& a_index, double eps) {
    RetriangulationResult result;
    // The faces to cut: those with segments, and those with a vertex on one of their edges (they must
    // be split too, or the mesh would have a T-junction there).
    // (Ascending and without repeats: a sorted list, searched, rather than a tree of nodes.)
    std::vector<Index> affected;
    for (const auto& [f, segs] : refinement.segments_by_face)
        if (target.contains_face(mesh, f)) affected.push_back(f);
    for (const auto& [edge, verts] : refinement.on_edge_vertices)
        for (Index f : mesh.edge_faces(edge.first, edge.second))
            if (target.contains_face(mesh, f)) affected.push_back(f);
    std::sort(affected.begin(), affected.end());
    affected.erase(std::unique(affected.begin(), affected.end()), affected.end());
    const auto is_affected = [&](Index f) { return std::binary_search(affected.begin(), affected.end(), f); };

    static const std::vector<std::pair<Index, Index>> kNoSegments;
    const bool a_faces_b = a_faces_same_way_as_b(mesh, target, refinement);
    std::unordered_map<Index, FacePlan> plans;
    for (Index f : affected) {
        const auto it = refinement.segments_by_face.find(f);
        const bool has_segments = it != refinement.segments_by_face.end();
        // A face with only points on its edges is kept whole or dropped whole.
        const Label whole = (!has_segments && covered_by(mesh, f, a_index, eps)) ? kDiscard : kKeep;
        plans[f] = plan_face(mesh, f, has_segments ? it->second : kNoSegments, refinement, a_faces_b, whole);
    }

    // Flood the discarded label from the cut faces into the untouched faces of B under A.
    std::unordered_set<Index> discarded;
    std::deque<Index> flood;
    const auto push_neighbours = [&](Index f, const std::array<bool, 3>* sides) {
        const Triangle& t = mesh.triangles[f];
        for (int j = 0; j < 3; ++j) {
            if (sides && !(*sides)[j]) continue;
            const Index g = mesh.opposite_face(f, t[j], t[(j + 1) % 3]);
            if (g == kInvalidIndex || !target.contains_face(mesh, g) || is_affected(g) || discarded.count(g))
                continue;
            flood.push_back(g);
        }
    };
    for (const auto& [f, plan] : plans) {
        if (!plan.ok) continue;
        std::array<bool, 3> only_discard{};
        for (int j = 0; j < 3; ++j) only_discard[j] = plan.side_discard[j] && !plan.side_keep[j];
        push_neighbours(f, &only_discard);
    }
    while (!flood.empty()) {
        const Index g = flood.front();
        flood.pop_front();
        if (discarded.count(g) || !covered_by(mesh, g, a_index, eps)) continue;
        discarded.insert(g);
        push_neighbours(g, nullptr);
    }
    discard_seam_faces_at_corners(mesh, target, plans, a_index, eps, discarded);

    std::vector<Index> created;
    for (const auto& [f, plan] : plans) {
        const Index scan = mesh.face_scan[f];
        mesh.remove_face(f);
        if (!plan.ok) {
            ++result.faces_failed;
            ++result.failures[static_cast<std::size_t>(plan.failure)];
            continue;
        }
        ++result.faces_clipped;
        for (const Triangle& t : plan.kept) created.push_back(mesh.add_face(t, scan, true));
    }
    for (Index g : discarded) mesh.remove_face(g);
    result.faces_discarded = discarded.size();

    // Safety net: an edge that now has more than two faces means a cut went wrong locally; drop the
    // new triangles on it (a small hole is better than a non-manifold seam).
    std::size_t dropped = 0;
    for (Index f : created) {
        if (!mesh.alive(f)) continue;
        const Triangle& t = mesh.triangles[f];
        for (int j = 0; j < 3; ++j)
            if (faces_on_edge(mesh, t[j], t[(j + 1) % 3]) > 2) {
                mesh.remove_face(f);
                ++dropped;
                ++result.failures[static_cast<std::size_t>(CutFailure::NonManifoldEdge)];
                break;
            }
    }
    result.triangles_created = created.size() - dropped;
    result.faces_failed += dropped;
    return result;
}

}  // namespace meshzipper::zip
