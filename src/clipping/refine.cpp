// Refinement of A's border (Marras et al. 2010, §2.2.1, Figures 5 and 6).
#include "clipping/clipping.h"
#include "clipping/segment_geometry.h"

#include <meshzipper/errors.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <unordered_map>

namespace meshzipper::zip {

std::string_view projection_case_name(ProjectionCase c) {
    switch (c) {
        case ProjectionCase::SameFace: return "same-face";
        case ProjectionCase::AdjacentFaces: return "adjacent-faces";
        case ProjectionCase::NonAdjacentFaces: return "non-adjacent-faces";
        case ProjectionCase::OneEndProjects: return "one-end-projects";
        case ProjectionCase::NoEndProjects: return "no-end-projects";
    }
    return "?";
}

namespace {

// A point this close (as a fraction of the edge) to an end of one of B's edges is treated as lying
// in a face next to that corner, not on the edge: an edge split there would make a sliver.
constexpr double kEdgeEndFraction = 1e-3;
// Barycentric weights of anchors inside a face are pulled at least this far from 0, so that the
// point is strictly inside the face in the face's plane.
constexpr double kInsideWeight = 1e-4;
// A border of A passing (or a border vertex of A lying) closer than this fraction of B's spacing to a
// vertex of B, measured in B's tangent plane, is made to go through that vertex: cutting B's faces
// that close to their corner would only make slivers, and the recursion of §2.2.1 would not end.
constexpr double kSnapFraction = 0.1;
// A border edge of A longer than this many spacings of B is a chord of a coarser scan.
constexpr double kChordSpacings = 4.0;
// A border vertex of A within this fraction of B's spacing of a vertex of B is that vertex: the two
// scans hold the same sample (a duplicated or resampled scan, grids on one lattice, a rescan from the
// same pose), to rounding or to a hair of the spacing. Half the snap distance: §2.2.1 would make the
// border pass through that vertex anyway (anchor_on, snap_to_vertex), but by way of slivers where the
// border runs along B's edges a hair away (fans of midpoint splits towards a corner, faces joining
// the two samples). Only border edges whose two ends are both twins, joined by an edge of B, are
// zipped so; independent samples of two scanners rarely come that close at both ends of an edge
// (none on the ten bunny scans).
constexpr double kCoincidentFraction = 0.05;

Vec3 pull_inside(Vec3 w) {
    for (int i = 0; i < 3; ++i) w[i] = std::max(w[i], kInsideWeight);
    return w / (w.x + w.y + w.z);
}

/// The faces of B an anchor belongs to: one for a point inside a face, the faces of the edge for a
/// point on an edge. Into `out` (cleared first), so that the classification of every border edge
/// reuses its buffers.
void gather_candidate_faces(const ZipMesh& mesh, const ClipTarget& target, const Anchor& a,
                            std::vector<Index>& out) {
    out.clear();
    if (a.kind == Anchor::Kind::InFace) {
        out.push_back(a.face);
    } else if (a.kind == Anchor::Kind::OnEdge) {
        mesh.for_each_face_of_vertex(a.p, [&](Index f) {  // mesh.edge_faces(a.p, a.q), in its order
            const Triangle& t = mesh.triangles[f];
            if ((t[0] == a.q || t[1] == a.q || t[2] == a.q) && target.contains_face(mesh, f))
                out.push_back(f);
        });
    } else if (a.kind == Anchor::Kind::AtVertex) {
        mesh.for_each_face_of_vertex(a.p, [&](Index f) {
            if (target.contains_face(mesh, f)) out.push_back(f);
        });
    }
}

std::vector<Index> candidate_faces(const ZipMesh& mesh, const ClipTarget& target, const Anchor& a) {
    std::vector<Index> out;
    gather_candidate_faces(mesh, target, a, out);
    return out;
}

int shared_vertex_count(const Triangle& a, const Triangle& b, std::pair<Index, Index>* shared) {
    int n = 0;
    Index s[3];
    for (Index x : a)
        if (x == b[0] || x == b[1] || x == b[2]) s[n++] = x;
    if (n == 2 && shared) *shared = {std::min(s[0], s[1]), std::max(s[0], s[1])};
    return n;
}

/// Replaces A's face (u, v, o), whose edge u -> v is a border edge, by (u, w, o) and (w, v, o).
void split_border_face(ZipMesh& mesh, Index f, Index u, Index v, Index w) {
    const Triangle t = mesh.triangles[f];
    int j = 0;
    while (!(t[j] == u && t[(j + 1) % 3] == v)) ++j;
    const Index o = t[(j + 2) % 3];
    const Index scan = mesh.face_scan[f];
    mesh.remove_face(f);
    mesh.add_face({u, w, o}, scan, true);
    mesh.add_face({w, v, o}, scan, true);
}

/// A's faces at x use b instead (x is left without faces).
void move_faces_to(ZipMesh& mesh, Index x, Index b) {
    std::vector<Index> faces;
    mesh.for_each_face_of_vertex(x, [&](Index g) { faces.push_back(g); });
    for (Index g : faces) {
        Triangle t = mesh.triangles[g];
        for (Index& c : t)
            if (c == x) c = b;
        const Index scan = mesh.face_scan[g];
        mesh.remove_face(g);
        mesh.add_face(t, scan, true);
    }
}

Anchor at_vertex_anchor(Index b) {
    Anchor an;
    an.kind = Anchor::Kind::AtVertex;
    an.p = b;
    return an;
}

/// Edge (p, q) is on B's own border: it has a single face of B. A's faces do not count: refinement
/// makes them share B's vertices and edges, which does not make B's border any less a border.
bool is_border_edge_of_b(const ZipMesh& mesh, const ClipTarget& target, Index p, Index q) {
    std::size_t faces_of_b = 0;
    mesh.for_each_face_of_vertex(p, [&](Index h) {
        const Triangle& t = mesh.triangles[h];
        if (target.contains_face(mesh, h) && (t[0] == q || t[1] == q || t[2] == q)) ++faces_of_b;
    });
    return faces_of_b == 1;
}

/// b is on B's own border: one of its edges has a single face of B.
bool is_border_vertex_of_b(const ZipMesh& mesh, const ClipTarget& target, Index b) {
    bool on_border = false;
    mesh.for_each_face_of_vertex(b, [&](Index g) {
        if (!target.contains_face(mesh, g)) return;
        for (Index x : mesh.triangles[g])
            if (x != b) on_border |= is_border_edge_of_b(mesh, target, b, x);
    });
    return on_border;
}

/// The projection of p on B (Figure 2). The closest point is on B's border when it is on the border
/// of the whole mesh (spatial::project) or on B's own: where A's border vertices were merged into
/// B's (zip_coincident_border), A's faces close the mesh around a vertex or edge of B's border,
/// which is no less a border of B for that.
/// `closest`: B's closest point to p within ε (the query of spatial::project).
spatial::Projection projection_on_b(const ZipMesh& mesh, const ClipTarget& target,
                                    const spatial::ClosestPoint& closest) {
    spatial::Projection out;
    out.closest = closest;
    if (!out.closest.found()) return out;
    out.on_border = spatial::is_on_border(mesh, out.closest.face, out.closest.where.feature);
    if (out.on_border) return out;
    const Triangle& t = mesh.triangles[out.closest.face];
    const spatial::Feature feature = out.closest.where.feature;
    if (spatial::is_edge(feature)) {
        const int j = spatial::edge_index(feature);
        out.on_border = is_border_edge_of_b(mesh, target, t[j], t[(j + 1) % 3]);
    } else if (spatial::is_vertex(feature)) {
        out.on_border = is_border_vertex_of_b(mesh, target, t[spatial::vertex_index(feature)]);
    }
    return out;
}

spatial::Projection project_on_b(const ZipMesh& mesh, const ClipTarget& target, Vec3 p, double eps) {
    return projection_on_b(mesh, target, target.index->closest(p, eps));
}

Anchor on_edge_anchor(Index a, Index b, double t_from_a) {
    Anchor an;
    an.kind = Anchor::Kind::OnEdge;
    an.p = std::min(a, b);
    an.q = std::max(a, b);
    an.t = (a == an.p) ? t_from_a : 1 - t_from_a;
    return an;
}

/// anchor_on, given B's closest point to v within ε.
Anchor anchor_of_closest(const ZipMesh& mesh, const ClipTarget& target, Index v,
                         const spatial::ClosestPoint& closest) {
    const spatial::Projection pr = projection_on_b(mesh, target, closest);
    Anchor an;
    if (!pr.projects()) return an;
    const Triangle& t = mesh.triangles[pr.closest.face];
    const spatial::TrianglePoint& w = pr.closest.where;
    if (spatial::is_edge(w.feature)) {
        const int j = spatial::edge_index(w.feature);
        const double s = w.barycentric[(j + 1) % 3];  // from corner j towards corner j+1
        if (s >= kEdgeEndFraction && s <= 1 - kEdgeEndFraction) return on_edge_anchor(t[j], t[(j + 1) % 3], s);
    }
    if (spatial::is_vertex(w.feature)) {
        // Right above a vertex of B (to rounding, in B's tangent plane): the border will pass through
        // that vertex, since no face of B holds the point better than the others.
        const Index b = t[spatial::vertex_index(w.feature)];
        const Vec3 d = mesh.positions[v] - mesh.positions[b];
        const Vec3 n = mesh.face_normal(pr.closest.face);
        const double tangential2 = squared_norm(d) - dot(d, n) * dot(d, n);
        const double spacing = mesh.scans[mesh.face_scan[pr.closest.face]].spacing;
        if (tangential2 <= (kSnapFraction * spacing) * (kSnapFraction * spacing)) {
            an.kind = Anchor::Kind::AtVertex;
            an.p = b;
            return an;
        }
    }
    an.kind = Anchor::Kind::InFace;
    an.face = pr.closest.face;
    an.barycentric = pull_inside(w.barycentric);
    return an;
}

}  // namespace

Anchor anchor_on(const ZipMesh& mesh, const ClipTarget& target, Index v, double eps) {
    return anchor_of_closest(mesh, target, v, target.index->closest(mesh.positions[v], eps));
}

namespace {

/// The anchor of a point that refinement put on a border edge of A, a coarser scan's chord that runs
/// off B's surface by up to its chord error: its closest point on B slides down B's slope, onto an
/// edge or into a face next to the vertex of B the chord passes over. Taken to be at that vertex
/// when it lies within the snap distance in B's tangent plane (as anchor_on does for a closest
/// point at the vertex itself), instead of a sliver's width from it.
Anchor anchor_of_chord_point(const ZipMesh& mesh, const ClipTarget& target, Index v, double eps) {
    const Anchor an = anchor_on(mesh, target, v, eps);
    if (an.kind != Anchor::Kind::InFace && an.kind != Anchor::Kind::OnEdge) return an;
    const spatial::Projection pr = project_on_b(mesh, target, mesh.positions[v], eps);
    const Triangle& t = mesh.triangles[pr.closest.face];
    const Vec3& w = pr.closest.where.barycentric;
    const Index b = t[w[0] >= w[1] && w[0] >= w[2] ? 0 : (w[1] >= w[2] ? 1 : 2)];
    const Vec3 d = mesh.positions[v] - mesh.positions[b];
    const Vec3 n = mesh.face_normal(pr.closest.face);
    const double tangential2 = squared_norm(d) - dot(d, n) * dot(d, n);
    const double spacing = mesh.scans[mesh.face_scan[pr.closest.face]].spacing;
    if (tangential2 > (kSnapFraction * spacing) * (kSnapFraction * spacing)) return an;
    Anchor at;
    at.kind = Anchor::Kind::AtVertex;
    at.p = b;
    return at;
}

/// The vertex of B at the very point of vertex x (within `tolerance`), or kInvalidIndex. `near`: B's
/// closest point to x within some distance >= tolerance (refinement's query for x's anchor); it is the
/// closest within tolerance when it lies that close, and then none is.
Index coincident_vertex(const ZipMesh& mesh, Index x, const spatial::ClosestPoint& near, double tolerance) {
    // As the index accepts a face within a distance (spatial/face_index.cpp).
    const bool within = near.found() && near.where.squared_distance <= tolerance * tolerance;
    const spatial::ClosestPoint c = within ? near : spatial::ClosestPoint{};
    if (!c.found()) return kInvalidIndex;
    Index best = kInvalidIndex;
    double best_distance = tolerance;
    for (Index b : mesh.triangles[c.face])
        if (const double d = distance(mesh.positions[x], mesh.positions[b]); d <= best_distance) {
            best = b;
            best_distance = d;
        }
    return best;
}

/// Coincident samples, which the cases of §2.2.1 do not foresee: where A's border runs exactly along
/// B's edges through B's vertices, every projection, closest point and crossing is a tie, and
/// refining cut B's faces into slivers and flat fans. Such a border edge is handled by identity
/// instead: its ends are merged into B's vertices at their points (A's faces use them), and it is
/// associated as it is with every face of B on it, so that the cut keeps the face beyond A's border
/// whole and discards the one under it (A's own face repeats it), without a new vertex. Only the
/// ends of such edges are merged: a lone coincident vertex (a coarse scan's sample on a fine grid)
/// is left to the cases of §2.2.1. Returns the border edges left for those, with merged ends renamed.
std::vector<std::pair<Index, Index>> zip_coincident_border(
    ZipMesh& mesh, const std::vector<std::uint8_t>& group_a, const ClipTarget& target,
    const std::vector<std::pair<Index, Index>>& border, double tolerance,
    const std::unordered_map<Index, spatial::ClosestPoint>& near, Refinement& out) {
    std::unordered_map<Index, Index> twin;  // A's border vertex -> B's vertex at its point
    for (const auto& [u, v] : border)
        for (Index x : {u, v}) {
            if (twin.count(x)) continue;
            Index b = coincident_vertex(mesh, x, near.at(x), tolerance);
            // b is a vertex of A already (both copies of a split bowtie vertex of A lie there): x stays.
            if (b != kInvalidIndex)
                mesh.for_each_face_of_vertex(b, [&](Index g) {
                    if (group_a[mesh.face_scan[g]]) b = kInvalidIndex;
                });
            twin.emplace(x, b);
        }
    // Two of A's border vertices a hair apart near one vertex of B are not both that sample: merging
    // both would collapse A's faces between them. The nearest is (with any other at its very point:
    // the two copies of a split bowtie vertex of A); the others are left to the cases of §2.2.1.
    std::unordered_map<Index, Index> nearest;  // B's vertex -> the nearest A vertex twinned to it
    // x is nearer b than y (ties: the lower index, so that the choice does not depend on hashing).
    const auto closer = [&](Index x, Index y, Index b) {
        const double dx = distance(mesh.positions[x], mesh.positions[b]),
                     dy = distance(mesh.positions[y], mesh.positions[b]);
        return dx < dy || (dx == dy && x < y);
    };
    for (const auto& [x, b] : twin)
        if (b != kInvalidIndex) {
            const auto [it, first] = nearest.emplace(b, x);
            if (!first && closer(x, it->second, b)) it->second = x;
        }
    for (auto& [x, b] : twin)
        if (b != kInvalidIndex && mesh.positions[x] != mesh.positions[nearest.at(b)]) b = kInvalidIndex;
    const auto joined_in_b = [&](Index p, Index q) {
        bool joined = false;
        mesh.for_each_face_of_vertex(p, [&](Index g) {
            const Triangle& t = mesh.triangles[g];
            joined |= target.contains_face(mesh, g) && (t[0] == q || t[1] == q || t[2] == q);
        });
        return joined;
    };
    std::vector<bool> along_b(border.size(), false);
    std::unordered_map<Index, Index> merged_into;
    for (std::size_t k = 0; k < border.size(); ++k) {
        const auto [u, v] = border[k];
        const Index bu = twin.at(u), bv = twin.at(v);
        if (bu == kInvalidIndex || bv == kInvalidIndex || bu == bv || !joined_in_b(bu, bv)) continue;
        along_b[k] = true;
        merged_into.emplace(u, bu);
        merged_into.emplace(v, bv);
    }
    for (const auto& [x, b] : merged_into) {
        move_faces_to(mesh, x, b);
        out.anchors[b] = at_vertex_anchor(b);
        ++out.samples_merged;
    }
    std::vector<std::pair<Index, Index>> rest;
    for (std::size_t k = 0; k < border.size(); ++k) {
        const auto [u, v] = border[k];
        const auto iu = merged_into.find(u), iv = merged_into.find(v);
        const Index mu = iu == merged_into.end() ? u : iu->second,
                    mv = iv == merged_into.end() ? v : iv->second;
        if (!along_b[k]) {
            rest.emplace_back(mu, mv);
            continue;
        }
        ++out.coincident_edges;
        for (Index g : mesh.edge_faces(mu, mv))
            if (target.contains_face(mesh, g)) out.segments_by_face[g].emplace_back(mu, mv);
    }
    return rest;
}

}  // namespace

ProjectionCase classify_edge(const ZipMesh& mesh, const ClipTarget& target, const Anchor& au, const Anchor& av,
                             Index* common_face, std::pair<Index, Index>* shared_edge) {
    const bool pu = au.kind != Anchor::Kind::None, pv = av.kind != Anchor::Kind::None;
    if (!pu && !pv) return ProjectionCase::NoEndProjects;
    if (!pu || !pv) return ProjectionCase::OneEndProjects;
    thread_local std::vector<Index> cu, cv;
    gather_candidate_faces(mesh, target, au, cu);
    gather_candidate_faces(mesh, target, av, cv);
    for (Index f : cu)
        if (std::find(cv.begin(), cv.end(), f) != cv.end()) {
            if (common_face) *common_face = f;
            return ProjectionCase::SameFace;
        }
    for (Index f0 : cu)
        for (Index f1 : cv)
            if (shared_vertex_count(mesh.triangles[f0], mesh.triangles[f1], shared_edge) == 2)
                return ProjectionCase::AdjacentFaces;
    return ProjectionCase::NonAdjacentFaces;
}

Refinement refine_border(ZipMesh& mesh, const std::vector<std::uint8_t>& group_a, const ClipTarget& target, double eps,
                         const ClipParams& params) {
    Refinement out;
    std::vector<std::pair<Index, Index>> border;
    for (Index s = 0; s < group_a.size(); ++s)
        if (group_a[s]) {
            const auto edges = mesh.border_edges(s);
            border.insert(border.end(), edges.begin(), edges.end());
        }
    out.border_edges = border.size();

    // The spacing of B bounds how short a split edge may get (guards endless splitting at a corner).
    double b_spacing = 0;
    for (std::size_t s = 0; s < mesh.scans.size(); ++s)
        if (target.in_group[s]) b_spacing = std::max(b_spacing, mesh.scans[s].spacing);
    // B's closest point to each border vertex within ε: the query of its anchor, and (within the
    // coincidence tolerance, far smaller) of its coincident vertex. B's faces do not change during
    // refinement, nor does a vertex move, so the answer is asked for once.
    const double coincident_tolerance = kCoincidentFraction * b_spacing;
    const double near_distance = std::max(eps, coincident_tolerance);
    std::unordered_map<Index, spatial::ClosestPoint> near;
    near.reserve(2 * border.size());
    for (const auto& [u, v] : border)
        for (Index x : {u, v})
            if (!near.count(x)) near.emplace(x, target.index->closest(mesh.positions[x], near_distance));
    border = zip_coincident_border(mesh, group_a, target, border, coincident_tolerance, near, out);
    // Every border vertex gets an anchor, and so does each vertex the splits make: room for them up
    // front saves the rehashes (anchors is only looked up, never walked, so its order is no matter).
    out.anchors.reserve(4 * border.size());
    std::deque<std::pair<Index, Index>> work(border.begin(), border.end());
    const double min_length = std::max(params.min_split_fraction, 1e-6) * std::max(b_spacing, eps * 1e-3);
    // Every split halves an edge or moves a vertex onto B; this bound only protects against a bug.
    const std::size_t max_steps = 64 * border.size() + 1024;

    const auto anchor_of = [&](Index v) -> const Anchor& {
        auto it = out.anchors.find(v);
        if (it == out.anchors.end()) {
            const auto known = near_distance == eps ? near.find(v) : near.end();
            it = out.anchors
                     .emplace(v, known != near.end() ? anchor_of_closest(mesh, target, v, known->second)
                                                     : anchor_on(mesh, target, v, eps))
                     .first;
        }
        return it->second;
    };
    const auto insert_on_edge = [&](Index f, Index u, Index v, double s, Index p, Index q, double t) {
        const Vec3 pos = mesh.positions[p] + t * (mesh.positions[q] - mesh.positions[p]);
        const std::pair<Index, double> blend[2] = {{u, 1 - s}, {v, s}};
        const Index w = mesh.add_vertex(pos, mesh.face_scan[f], blend);
        out.anchors[w] = on_edge_anchor(p, q, t);
        out.on_edge_vertices[{std::min(p, q), std::max(p, q)}].push_back(w);
        split_border_face(mesh, f, u, v, w);
        ++out.vertices_inserted;
        work.emplace_back(u, w);
        work.emplace_back(w, v);
    };
    const auto split_midpoint = [&](Index f, Index u, Index v) -> Index {
        if (distance(mesh.positions[u], mesh.positions[v]) <= min_length) return kInvalidIndex;
        const std::pair<Index, double> blend[2] = {{u, 0.5}, {v, 0.5}};
        const Index m = mesh.add_vertex(0.5 * (mesh.positions[u] + mesh.positions[v]), mesh.face_scan[f], blend);
        split_border_face(mesh, f, u, v, m);
        ++out.midpoint_splits;
        work.emplace_back(u, m);
        work.emplace_back(m, v);
        return m;
    };

    // The edge passes (almost) through vertex b of B, where the faces of its two ends meet only at b:
    // A's border is made to pass through b itself, so that b is shared and no sliver is made.
    const auto snap_to_vertex = [&](Index f, Index u, Index v, Index b) {
        if (b == u || b == v) return false;
        const Vec3 xu = mesh.positions[u], xv = mesh.positions[v], xb = mesh.positions[b];
        const double len2 = squared_norm(xv - xu);
        if (!(len2 > 0)) return false;
        const double s = dot(xb - xu, xv - xu) / len2;
        if (s <= kEdgeEndFraction || s >= 1 - kEdgeEndFraction) return false;
        if (distance(xu + s * (xv - xu), xb) >= eps) return false;
        Vec3 n{};
        mesh.for_each_face_of_vertex(b, [&](Index g) {
            if (target.contains_face(mesh, g)) n += mesh.face_normal(g);
        });
        n = normalized(n);
        const Vec3 d = xu + s * (xv - xu) - xb;
        if (squared_norm(d - dot(d, n) * n) >= (kSnapFraction * b_spacing) * (kSnapFraction * b_spacing)) return false;
        // b must not already be joined to a corner of the A face being split: the new faces would fold
        // onto the faces that made that edge (b is already on A's border next to u or v).
        const Triangle& t = mesh.triangles[f];
        for (Index c : t)
            if (c == b || mesh.edge_face_count(c, b) > 0) return false;
        Anchor an;
        an.kind = Anchor::Kind::AtVertex;
        an.p = b;
        out.anchors[b] = an;
        split_border_face(mesh, f, u, v, b);
        ++out.vertex_snaps;
        work.emplace_back(u, b);
        work.emplace_back(b, v);
        return true;
    };
    // A vertex of B shared by a face of each candidate set, nearest to the segment.
    const auto shared_corner = [&](const Anchor& au, const Anchor& av) {
        Index best = kInvalidIndex;
        for (Index f0 : candidate_faces(mesh, target, au))
            for (Index f1 : candidate_faces(mesh, target, av))
                for (Index x : mesh.triangles[f0])
                    if (x == mesh.triangles[f1][0] || x == mesh.triangles[f1][1] || x == mesh.triangles[f1][2])
                        best = x;
        return best;
    };

    // A's border vertex x lies right above B's vertex b: x is merged into b (A's faces use b), so that
    // the two scans share that point. x is an input sample within a rounding distance of b.
    const auto merge_into = [&](Index x, Index b) {
        bool already = false;
        mesh.for_each_face_of_vertex(x, [&](Index g) {
            const Triangle& t = mesh.triangles[g];
            already |= t[0] == b || t[1] == b || t[2] == b;
        });
        if (already) return false;
        // Nor may x's neighbours be joined to b already (the merged faces would fold onto those).
        bool joined = false;
        mesh.for_each_face_of_vertex(x, [&](Index g) {
            for (Index c : mesh.triangles[g])
                if (c != x && mesh.edge_face_count(c, b) > 0) joined = true;
        });
        if (joined) return false;
        move_faces_to(mesh, x, b);
        out.anchors[b] = at_vertex_anchor(b);
        ++out.samples_merged;
        mesh.for_each_face_of_vertex(b, [&](Index g) {
            if (!group_a[mesh.face_scan[g]]) return;
            const Triangle& t = mesh.triangles[g];
            for (int j = 0; j < 3; ++j)
                if ((t[j] == b || t[(j + 1) % 3] == b) && mesh.is_border_edge(t[j], t[(j + 1) % 3]))
                    work.emplace_back(t[j], t[(j + 1) % 3]);
        });
        return true;
    };

    for (std::size_t step = 0; !work.empty(); ++step) {
        if (step >= max_steps) {
            std::string counts;
            for (std::size_t c = 0; c < out.case_counts.size(); ++c)
                counts += " " + std::string(projection_case_name(static_cast<ProjectionCase>(c))) + "=" +
                          std::to_string(out.case_counts[c]);
            MZ_CHECK(false, "refine_border does not terminate after " + std::to_string(step) + " steps (" +
                                std::to_string(border.size()) + " border edges;" + counts + ", merges " +
                                std::to_string(out.samples_merged) + ", snaps " + std::to_string(out.vertex_snaps) + ")");
        }
        const auto [u, v] = work.front();
        work.pop_front();
        // The face of A that traverses u -> v, and whether the edge is still a border edge (one alive
        // face has both ends), from one read of u's fan.
        Index f = kInvalidIndex;
        std::size_t faces_on_edge = 0;
        mesh.for_each_face_of_vertex(u, [&](Index g) {
            const Triangle& t = mesh.triangles[g];
            if (t[0] != v && t[1] != v && t[2] != v) return;
            ++faces_on_edge;
            if (group_a[mesh.face_scan[g]])
                for (int j = 0; j < 3; ++j)
                    if (t[j] == u && t[(j + 1) % 3] == v) f = g;
        });
        if (f == kInvalidIndex || faces_on_edge != 1) continue;
        {
            const Anchor& au0 = anchor_of(u);
            if (au0.kind == Anchor::Kind::AtVertex && au0.p != u) {
                if (merge_into(u, au0.p)) continue;
                out.anchors[u] = Anchor{};  // cannot merge: u is treated as not projecting
            }
            const Anchor& av0 = anchor_of(v);
            if (av0.kind == Anchor::Kind::AtVertex && av0.p != v) {
                if (merge_into(v, av0.p)) continue;
                out.anchors[v] = Anchor{};
            }
        }
        const Anchor au = anchor_of(u), av = anchor_of(v);
        Index common = kInvalidIndex;
        std::pair<Index, Index> shared{kInvalidIndex, kInvalidIndex};
        const ProjectionCase c = classify_edge(mesh, target, au, av, &common, &shared);
        ++out.case_counts[static_cast<std::size_t>(c)];
        const Vec3 xu = mesh.positions[u], xv = mesh.positions[v];
        switch (c) {
            case ProjectionCase::SameFace:
                out.segments_by_face[common].emplace_back(u, v);
                break;
            case ProjectionCase::AdjacentFaces: {
                // Figure 5b: the new vertex sits on the shared edge e_S, at its point closest to e0.
                const auto [p, q] = shared;
                const SegmentClosest sc = closest_between_segments(xu, xv, mesh.positions[p], mesh.positions[q]);
                if (sc.t >= kEdgeEndFraction && sc.t <= 1 - kEdgeEndFraction && sc.s > kEdgeEndFraction &&
                    sc.s < 1 - kEdgeEndFraction) {
                    insert_on_edge(f, u, v, sc.s, p, q, sc.t);
                } else if (!snap_to_vertex(f, u, v, sc.t < 0.5 ? p : q) &&
                           split_midpoint(f, u, v) == kInvalidIndex) {
                    ++out.unassigned_edges;
                }
                break;
            }
            case ProjectionCase::NonAdjacentFaces:
                // Figure 5c: split at the middle of the border edge and try both halves again; when the
                // two faces meet at a vertex the edge passes through, split there instead.
                if (const Index b = shared_corner(au, av); b != kInvalidIndex && snap_to_vertex(f, u, v, b)) break;
                if (split_midpoint(f, u, v) == kInvalidIndex) ++out.unassigned_edges;
                break;
            case ProjectionCase::OneEndProjects: {
                // Figure 6a: the end that does not project lies on an ideal face beyond B's border,
                // adjacent to B through a border edge of B. Cut the edge where it crosses that border.
                const bool u_in = au.kind != Anchor::Kind::None;
                const Anchor& inside = u_in ? au : av;
                // The inside end already sits on B's border: the edge has left B there (done). B's own
                // border: a vertex of B that A's faces were merged into is on the mesh's border
                // without being on B's, and the edge may run on over B's interior from it.
                if (inside.kind == Anchor::Kind::OnEdge && mesh.edge_face_count(inside.p, inside.q) == 1) break;
                if (inside.kind == Anchor::Kind::AtVertex && is_border_vertex_of_b(mesh, target, inside.p))
                    break;
                double best = eps;
                SegmentClosest best_sc{};
                Index bp = kInvalidIndex, bq = kInvalidIndex;
                for (Index g : candidate_faces(mesh, target, inside)) {
                    const Triangle& t = mesh.triangles[g];
                    for (int j = 0; j < 3; ++j) {
                        const Index p = t[j], q = t[(j + 1) % 3];
                        if (mesh.edge_face_count(p, q) != 1) continue;
                        // The edge the inside end already lies on is where it came from, not a crossing.
                        if (inside.kind == Anchor::Kind::OnEdge && std::min(p, q) == inside.p && std::max(p, q) == inside.q)
                            continue;
                        if (inside.kind == Anchor::Kind::AtVertex && (p == inside.p || q == inside.p)) continue;
                        // A border edge of A running along B's border does not cross it.
                        const Vec3 da = normalized(xv - xu), db = normalized(mesh.positions[q] - mesh.positions[p]);
                        if (std::fabs(dot(da, db)) > 0.985) continue;
                        const SegmentClosest sc = closest_between_segments(xu, xv, mesh.positions[p], mesh.positions[q]);
                        // s measured from the projecting end: the crossing must be away from it.
                        const double s_from_inside = u_in ? sc.s : 1 - sc.s;
                        if (sc.t < kEdgeEndFraction || sc.t > 1 - kEdgeEndFraction) continue;
                        if (s_from_inside <= kEdgeEndFraction) continue;
                        if (sc.distance < best) {
                            best = sc.distance;
                            best_sc = sc;
                            bp = p;
                            bq = q;
                        }
                    }
                }
                const double s_far = u_in ? best_sc.s : 1 - best_sc.s;  // from the projecting end
                if (bp != kInvalidIndex && s_far < 1 - kEdgeEndFraction) {
                    insert_on_edge(f, u, v, best_sc.s, bp, bq, best_sc.t);
                } else if (bp != kInvalidIndex) {
                    // The far end itself lies on B's border edge (within eps): anchor it there.
                    const Index far = u_in ? v : u;
                    out.anchors[far] = on_edge_anchor(bp, bq, best_sc.t);
                    work.emplace_back(u, v);
                } else {
                    // (a short edge partly over B stays a border edge). The midpoint of an edge spanning
                    // several of B's faces is on a chord of a coarser scan (see anchor_of_chord_point).
                    const bool chord = distance(xu, xv) > kChordSpacings * b_spacing;
                    if (const Index m = split_midpoint(f, u, v); m != kInvalidIndex && chord)
                        out.anchors[m] = anchor_of_chord_point(mesh, target, m, eps);
                }
                break;
            }
            case ProjectionCase::NoEndProjects: break;  // Figure 6b: nothing to do
        }
    }
    // A's own vertices that project onto an edge of B split both faces of that edge, like the
    // vertices refinement put there.
    for (const auto& [f, segments] : out.segments_by_face)
        for (const auto& [u, v] : segments)
            for (Index x : {u, v}) {
                const Anchor& an = out.anchors.at(x);
                if (an.kind != Anchor::Kind::OnEdge) continue;
                std::vector<Index>& list = out.on_edge_vertices[{an.p, an.q}];
                if (std::find(list.begin(), list.end(), x) == list.end()) list.push_back(x);
            }
    return out;
}

}  // namespace meshzipper::zip
