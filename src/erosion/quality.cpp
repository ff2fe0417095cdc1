// The quality of a face under each criterion of erosion (Marras et al. 2010, §2.1: "a quality value
// that we may use, for example, to preserve faces with lower estimated acquisition error, or with a
// better aspect ratio"). Erosion tests the lowest quality first, so of two redundant layers the one
// with the lower quality is the one eaten away. One small function per criterion; each returns one
// value per face of the mesh (dead faces get a value too, never used).
#include "erosion/erosion.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <utility>

namespace meshzipper::zip {

namespace {

using Qualities = std::vector<double>;

// The criteria that rank whole scans give each face its scan's value (see scan_rank).
Qualities of_scans(const ZipMesh& mesh, const std::vector<double>& per_scan) {
    Qualities q(mesh.face_count());
    for (Index f = 0; f < q.size(); ++f) q[f] = per_scan[mesh.face_scan[f]];
    return q;
}

// The length at which border distance saturates for scan s: deep inside a scan every face is as good
// as any other, and saturating keeps the frontier of a wide overlap where the criteria that multiply
// by it (Default) put it.
double saturation_length(const ZipMesh& mesh, Index scan, const ErosionParams& params) {
    return params.border_distance_saturation * mesh.scans[scan].spacing;
}

// A vertex waiting in vertex_border_distance's queue, and the queue's order: by distance, then by
// vertex, as std::pair's order (which went through three-way compares that the heap's sift loops
// did not inline: a fifth of the function's time on bun000+bun045).
struct Reached {
    double distance;
    Index vertex;
};
struct FartherInQueue {
    bool operator()(const Reached& x, const Reached& y) const {
        return x.distance > y.distance || (x.distance == y.distance && x.vertex > y.vertex);
    }
};

// Per-vertex shortest-path distance along the edges of each scan's alive faces from that scan's border
// as it is now (the start of erosion), capped at the saturation length. Dijkstra from all border
// vertices at once; scans share no vertices before clipping, so one run serves all of them.
// The border vertices (see border_vertices) are the ends of the border edges, and the queue pops by
// (distance, vertex), so the order in which they are found changes nothing.
std::vector<double> vertex_border_distance(const ZipMesh& mesh, const ErosionParams& params,
                                           const std::vector<std::int8_t>& border) {
    const double inf = std::numeric_limits<double>::infinity();
    const std::size_t nv = mesh.vertex_count();
    std::vector<double> dist(nv, inf);
    std::priority_queue<Reached, std::vector<Reached>, FartherInQueue> queue;
    for (Index v = 0; v < nv; ++v)
        if (border[v]) {
            dist[v] = 0;
            queue.push({0.0, v});
        }
    // A vertex at or past every scan's cap lets no neighbour closer (the test in the loop below):
    // its fan need not be walked.
    double largest_cap = 0;
    for (Index s = 0; s < mesh.scans.size(); ++s)
        largest_cap = std::max(largest_cap, saturation_length(mesh, s, params));
    while (!queue.empty()) {
        const auto [d, v] = queue.top();
        queue.pop();
        // The walks follow the queue, all over the mesh: the fan popped next is asked for now (its
        // header when it was queued), so that it arrives while this one is walked.
        if (!queue.empty()) {
            const Index u = queue.top().vertex;
            __builtin_prefetch(mesh.vertex_faces[u].data());
            __builtin_prefetch(&mesh.positions[u]);
        }
        if (d > dist[v] || !(d < largest_cap)) continue;
        mesh.for_each_face_of_vertex(v, [&](Index f) {
            const double cap = saturation_length(mesh, mesh.face_scan[f], params);
            if (!(d < cap)) return;
            for (Index w : mesh.triangles[f]) {
                // A neighbour already as close as v (one popped before it, mostly) cannot get closer
                // through v: its edge is not measured.
                if (w == v || dist[w] <= d) continue;
                const double dw = d + distance(mesh.positions[v], mesh.positions[w]);
                // Past the cap every vertex is saturated: no need to explore further.
                // One at or past every cap would be popped and dropped (see the loop's test): it
                // is not queued.
                if (dw < dist[w] && d < cap) {
                    dist[w] = dw;
                    if (dw < largest_cap) {
                        queue.push({dw, w});
                        __builtin_prefetch(&mesh.vertex_faces[w]);
                    }
                }
            }
        });
    }
    for (Index v = 0; v < nv; ++v) {
        const double cap = params.border_distance_saturation * mesh.scans[mesh.vertex_scan[v]].spacing;
        dist[v] = std::min(dist[v], cap);  // unreachable vertices (no border at all) are saturated too
    }
    return dist;
}

// Distance from the scan's own border: the frontier between two scans runs mid-way through their
// overlap (Figure 3(d) of the paper), as both are eroded at the same pace.
Qualities border_distance_quality(const ZipMesh& mesh, const ErosionParams& params,
                                  const std::vector<std::int8_t>& border) {
    const std::vector<double> vd = vertex_border_distance(mesh, params, border);
    Qualities q(mesh.face_count());
    for (Index f = 0; f < q.size(); ++f) {
        const Triangle& t = mesh.triangles[f];
        q[f] = (vd[t[0]] + vd[t[1]] + vd[t[2]]) / 3.0;
    }
    return q;
}

// The direction each scan looked from: its view direction, or, when the file did not say, the mean
// face normal of the scan (a range scan's faces mostly face its scanner). Returned as the unit vector
// from the surface towards the scanner, the normal of a face seen head-on.
std::vector<Vec3> towards_scanner(const ZipMesh& mesh) {
    std::vector<Vec3> dir(mesh.scans.size());
    std::vector<Vec3> area_normal(mesh.scans.size());
    // Only the scans without a view direction need their faces summed (none of a range grid's, the
    // bunny's: a pass over every face saved).
    std::vector<std::uint8_t> summed(mesh.scans.size(), 0);
    bool any = false;
    for (std::size_t s = 0; s < dir.size(); ++s)
        if (!mesh.scans[s].view_direction) summed[s] = 1, any = true;
    for (Index f = 0; any && f < mesh.face_count(); ++f) {
        if (!mesh.alive(f) || !summed[mesh.face_scan[f]]) continue;
        const Triangle& t = mesh.triangles[f];
        area_normal[mesh.face_scan[f]] +=
            cross(mesh.positions[t[1]] - mesh.positions[t[0]], mesh.positions[t[2]] - mesh.positions[t[0]]);
    }
    for (std::size_t s = 0; s < dir.size(); ++s) {
        const auto& vd = mesh.scans[s].view_direction;
        dir[s] = vd ? normalized(-*vd) : normalized(area_normal[s]);
    }
    return dir;
}

// Cosine of the angle between the face normal and the direction to its scanner: a face seen head-on
// was sampled densely and precisely (1); one seen at grazing angle is the least reliable (0 or less).
Qualities view_angle_quality(const ZipMesh& mesh) {
    const std::vector<Vec3> dir = towards_scanner(mesh);
    Qualities q(mesh.face_count());
    for (Index f = 0; f < q.size(); ++f) q[f] = dot(mesh.face_normal(f), dir[mesh.face_scan[f]]);
    return q;
}

// 2 r / R (inradius over circumradius): 1 for an equilateral triangle, 0 for a degenerate one.
// With sides a, b, c, area A and semi-perimeter s: r = A / s and R = a b c / (4 A).
double aspect_ratio(Vec3 p0, Vec3 p1, Vec3 p2) {
    const double a = distance(p1, p2), b = distance(p2, p0), c = distance(p0, p1);
    const double area = 0.5 * norm(cross(p1 - p0, p2 - p0));
    const double s = 0.5 * (a + b + c);
    const double abc = a * b * c;
    if (!(area > 0) || !(abc > 0)) return 0.0;
    return 8.0 * area * area / (s * abc);
}

Qualities aspect_ratio_quality(const ZipMesh& mesh) {
    Qualities q(mesh.face_count());
    for (Index f = 0; f < q.size(); ++f) {
        const Triangle& t = mesh.triangles[f];
        q[f] = aspect_ratio(mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]]);
    }
    return q;
}

// Turk & Levoy's confidence: the view angle, ramped down to 0 towards the scan's border (where range
// data is least reliable) over the saturation length.
// One pass over the faces: view_angle_quality's value times the ramp of border_distance_quality's.
Qualities default_quality(const ZipMesh& mesh, const ErosionParams& params,
                          const std::vector<std::int8_t>& border) {
    const std::vector<Vec3> dir = towards_scanner(mesh);
    const std::vector<double> vd = vertex_border_distance(mesh, params, border);
    Qualities q(mesh.face_count());
    for (Index f = 0; f < q.size(); ++f) {
        const Triangle& t = mesh.triangles[f];
        const double bd = (vd[t[0]] + vd[t[1]] + vd[t[2]]) / 3.0;
        const double cap = saturation_length(mesh, mesh.face_scan[f], params);
        const double ramp = cap > 0 ? std::min(1.0, bd / cap) : 1.0;
        q[f] = dot(mesh.face_normal(f), dir[mesh.face_scan[f]]) * ramp;
    }
    return q;
}

const PropertyArray* confidence_of(const ZipMesh& mesh) {
    if (const PropertyArray* p = find_property(mesh.vertex_properties, "confidence")) return p;
    return find_property(mesh.vertex_properties, "quality");
}

// The scanner's own per-vertex confidence, averaged over the face. Without a "confidence" or
// "quality" property this is Default's value: the caller checks for the property and warns, since it
// is the one that can tell the user.
Qualities confidence_quality(const ZipMesh& mesh, const ErosionParams& params,
                             const std::vector<std::int8_t>& border) {
    const PropertyArray* conf = confidence_of(mesh);
    if (!conf) return default_quality(mesh, params, border);
    Qualities q(mesh.face_count());
    for (Index f = 0; f < q.size(); ++f) {
        const Triangle& t = mesh.triangles[f];
        q[f] = (conf->values[t[0]] + conf->values[t[1]] + conf->values[t[2]]) / 3.0;
    }
    return q;
}

}  // namespace

namespace {

// border_vertices by edges: edge (v, w) is a border edge when one alive face holds it, and such
// an edge makes both ends border vertices. Each edge is counted once, at its lower end v, as the
// number of times w is one of the other corners of v's fan: add_face lists a face (three distinct
// corners) once in each corner's fan, so w's fan holds the same faces of the edge. Half the
// corners per fan of ZipMesh::is_border_vertex, which looks at every edge from both ends. False
// (and `border` unfinished) where a fan does not hold its vertex or a face repeats a corner (the
// caller then asks is_border_vertex).
bool border_vertices_by_edges(const ZipMesh& mesh, std::vector<std::int8_t>& border) {
    constexpr std::size_t kLocal = 64;
    Index higher[kLocal];
    for (Index v = 0; v < mesh.vertex_count(); ++v) {
        std::size_t n = 0;
        for (Index f : mesh.vertex_faces[v]) {
            if (!mesh.alive(f)) continue;
            const Triangle& t = mesh.triangles[f];
            const int j = t[0] == v ? 0 : (t[1] == v ? 1 : (t[2] == v ? 2 : -1));
            if (j < 0 || t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || n + 2 > kLocal) return false;
            for (const Index w : {t[(j + 1) % 3], t[(j + 2) % 3]})
                if (w > v) higher[n++] = w;
        }
        std::sort(higher, higher + n);
        for (std::size_t i = 0; i < n;) {
            std::size_t k = i + 1;
            while (k < n && higher[k] == higher[i]) ++k;
            if (k - i == 1) border[v] = border[higher[i]] = 1;
            i = k;
        }
    }
    return true;
}

}  // namespace

bool ranks_whole_scans(QualityCriterion criterion) {
    return criterion == QualityCriterion::Order || criterion == QualityCriterion::ReverseOrder ||
           criterion == QualityCriterion::Resolution;
}

std::vector<double> scan_rank(const ZipMesh& mesh, QualityCriterion criterion) {
    std::vector<double> rank(mesh.scans.size(), 0.0);
    for (Index s = 0; s < rank.size(); ++s) {
        const ScanInfo& info = mesh.scans[s];
        switch (criterion) {
            // Earlier scans win: the first input keeps its faces, the later ones are eroded back to it.
            case QualityCriterion::Order:
                rank[s] = -static_cast<double>(info.input_order);
                break;
            case QualityCriterion::ReverseOrder:
                rank[s] = static_cast<double>(info.input_order);
                break;
            // The finer scan wins: minus the sample spacing, so a coarse scan is eroded under a fine
            // one (the multi-device case of §2.1).
            case QualityCriterion::Resolution:
                rank[s] = -info.spacing;
                break;
            default:  // the per-face criteria rank no scan above another
                break;
        }
        if (std::isnan(rank[s])) rank[s] = -std::numeric_limits<double>::infinity();
    }
    return rank;
}

std::vector<std::int8_t> border_vertices(const ZipMesh& mesh) {
    std::vector<std::int8_t> border(mesh.vertex_count(), 0);
    if (border_vertices_by_edges(mesh, border)) return border;
    for (Index v = 0; v < mesh.vertex_count(); ++v) border[v] = mesh.is_border_vertex(v) ? 1 : 0;
    return border;
}

std::vector<double> face_quality(const ZipMesh& mesh, QualityCriterion criterion, const ErosionParams& params,
                                 double eps) {
    const bool needs_border = criterion == QualityCriterion::BorderDistance ||
                              criterion == QualityCriterion::Confidence ||
                              criterion == QualityCriterion::Default;
    return face_quality(mesh, criterion, params, eps,
                        needs_border ? border_vertices(mesh) : std::vector<std::int8_t>{});
}

std::vector<double> face_quality(const ZipMesh& mesh, QualityCriterion criterion, const ErosionParams& params,
                                 double /*eps: no criterion uses it yet; kept so one can (e.g. a ramp in ε)*/,
                                 const std::vector<std::int8_t>& border) {
    Qualities q;
    switch (criterion) {
        case QualityCriterion::Order:
        case QualityCriterion::ReverseOrder:
        case QualityCriterion::Resolution:
            q = of_scans(mesh, scan_rank(mesh, criterion));
            break;
        case QualityCriterion::BorderDistance:
            q = border_distance_quality(mesh, params, border);
            break;
        case QualityCriterion::Confidence:
            q = confidence_quality(mesh, params, border);
            break;
        case QualityCriterion::ViewAngle:
            q = view_angle_quality(mesh);
            break;
        case QualityCriterion::AspectRatio:
            q = aspect_ratio_quality(mesh);
            break;
        case QualityCriterion::Default:
            q = default_quality(mesh, params, border);
            break;
    }
    // A NaN (from a NaN coordinate that slipped through) would break the queue's ordering; such a
    // face is the least trustworthy of all.
    for (double& v : q)
        if (std::isnan(v)) v = -std::numeric_limits<double>::infinity();
    return q;
}

}  // namespace meshzipper::zip
