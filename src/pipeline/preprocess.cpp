// Preprocessing of raw range-grid triangulations. Erosion and clipping walk borders and fans
// (Marras et al. 2010, §2.1-2.2), which are only well defined on a manifold mesh with boundary; a raw
// grid has bowtie vertices where two diagonal cells meet, the odd sliver, and specks of a few faces
// (the "tiny components" of the bunny scans). The repairs run in this order, each on what the
// previous ones left:
//   degenerate faces -> duplicate faces -> faces on non-manifold edges -> small components
//   -> bowtie wedges filled -> bowtie vertices split.
// The bowtie steps go last because removing faces can make or unmake bowties; the earlier steps never
// create a non-manifold edge.
#include "pipeline/preprocess.h"

#include "core/fans.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <tuple>
#include <vector>

namespace meshzipper::zip {

namespace {

// Flags per face or per vertex as bytes, not vector<bool>: the steps read and write them at random
// (by face of a half-edge, by vertex of a corner), and bits make each access a shift and mask and
// each write a read-modify-write (a fifth of the preprocessing's instructions).
using Flags = std::vector<std::uint8_t>;

bool has_repeated_index(const Triangle& t) { return t[0] == t[1] || t[1] == t[2] || t[2] == t[0]; }

// The same tolerance as check_mesh (src/core/validation.cpp): the area against the longest edge
// squared, so the test does not depend on the mesh's units.
bool has_zero_area(const TriangleMesh& mesh, const Triangle& t) {
    const Vec3 a = mesh.positions[t[0]], b = mesh.positions[t[1]], c = mesh.positions[t[2]];
    const double longest = std::max({squared_norm(b - a), squared_norm(c - b), squared_norm(a - c)});
    // The same answer without the square root for a face far from the bound (nearly all): with
    // y * y normal, x > 4 y^2 means sqrt(x) > 1.9 y even after rounding.
    const double x = squared_norm(cross(b - a, c - a)), y = 1e-12 * longest;
    if (const double y2 = y * y; y2 >= std::numeric_limits<double>::min() && x > 4 * y2) return false;
    return std::sqrt(x) <= y;
}

std::size_t drop_degenerate(const TriangleMesh& mesh, Flags& keep) {
    std::size_t n = 0;
    for (std::size_t f = 0; f < mesh.triangles.size(); ++f)
        if (keep[f] && (has_repeated_index(mesh.triangles[f]) || has_zero_area(mesh, mesh.triangles[f]))) {
            keep[f] = 0;
            ++n;
        }
    return n;
}

// One half-edge: edge j of face f, from its corner j to corner j + 1, with the higher vertex of the
// undirected edge (the lower one is the vertex whose run of half-edges holds it). Eight bytes: the
// sort moves them about, and the pair's preprocessing writes half a million.
struct HalfEdge {
    Index hi;
    Index corner;  ///< 3 * f + j

    Index face() const { return corner / 3; }
    Index edge() const { return corner % 3; }
};

// Whether the half-edge's face traverses it from the lower vertex to the higher.
bool is_forward(const TriangleMesh& mesh, const HalfEdge& h) {
    const Triangle& t = mesh.triangles[h.face()];
    return t[h.edge()] < t[(h.edge() + 1) % 3];
}

// The half-edges sorted by undirected edge (lower vertex, then higher) and then face, and where each
// edge's run of them begins.
struct SortedHalfEdges {
    std::vector<HalfEdge> he;
    std::vector<Index> begin;  ///< edge e's half-edges are he[begin[e]] .. he[begin[e + 1] - 1]
};

// `repeated_left`: whether faces with a repeated index may be kept (they get no half-edges).
SortedHalfEdges sorted_half_edges(const TriangleMesh& mesh, const Flags& keep, bool repeated_left) {
    // A counting sort by lo puts each vertex's half-edges together in face order, and then only those
    // few are sorted by (hi, face): by an insertion sort on hi, which keeps the face order of equal
    // ones (a comparison sort of all of them was most of the preprocessing; std::sort's call on each
    // vertex's three or four, most of what was left).
    constexpr Index kInsertionSortMax = 16;
    const std::size_t nv = mesh.positions.size();
    const auto kept = [&](std::size_t f) {
        return keep[f] && !(repeated_left && has_repeated_index(mesh.triangles[f]));
    };
    std::vector<Index> start(nv + 1, 0);
    for (std::size_t f = 0; f < mesh.triangles.size(); ++f)
        if (kept(f))
            for (int j = 0; j < 3; ++j) {
                const Triangle& t = mesh.triangles[f];
                ++start[std::min(t[j], t[(j + 1) % 3]) + 1];
            }
    std::partial_sum(start.begin(), start.end(), start.begin());
    SortedHalfEdges out;
    std::vector<HalfEdge>& he = out.he;
    he.resize(start[nv]);
    std::vector<Index> fill(start.begin(), start.end() - 1);
    for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
        if (!kept(f)) continue;
        const Triangle& t = mesh.triangles[f];
        for (int j = 0; j < 3; ++j) {
            const Index u = t[j], v = t[(j + 1) % 3];
            he[fill[std::min(u, v)]++] = {std::max(u, v), static_cast<Index>(3 * f + j)};
        }
    }
    out.begin.reserve(he.size() / 2 + 1);
    for (std::size_t v = 0; v < nv; ++v) {
        const Index first = start[v], last = start[v + 1];
        if (last - first <= kInsertionSortMax) {
            for (Index i = first + 1; i < last; ++i) {
                const HalfEdge h = he[i];
                Index k = i;
                for (; k > first && he[k - 1].hi > h.hi; --k) he[k] = he[k - 1];
                he[k] = h;
            }
        } else {
            std::sort(he.begin() + first, he.begin() + last, [](const HalfEdge& a, const HalfEdge& b) {
                return std::tie(a.hi, a.corner) < std::tie(b.hi, b.corner);
            });
        }
        for (Index i = first; i < last; ++i)
            if (i == first || he[i].hi != he[i - 1].hi) out.begin.push_back(i);
    }
    out.begin.push_back(static_cast<Index>(he.size()));
    return out;
}

// Calls fn(first, last) for each run of half-edges on one undirected edge.
template <class Fn>
void for_each_edge(const SortedHalfEdges& edges, Fn&& fn) {
    for (std::size_t e = 0; e + 1 < edges.begin.size(); ++e) fn(edges.begin[e], edges.begin[e + 1]);
}

// A face with the vertex set of an earlier face is dropped (whatever its orientation): two faces over
// the same three samples make every one of their edges non-manifold or doubled. Two such faces share
// all three edges, so each face is compared only with the earlier faces on its first edge (`he`:
// sorted_half_edges of the faces kept so far), by the vertex opposite that edge. Faces with a
// repeated index have no half-edges (they are left only when degenerate faces are kept,
// `repeated_left`): their vertex triples are sorted apart. The lowest face of each set is kept.
std::size_t drop_duplicates(const TriangleMesh& mesh, const SortedHalfEdges& edges, Flags& keep,
                            bool repeated_left) {
    const std::vector<HalfEdge>& he = edges.he;
    std::size_t n = 0;
    const auto opposite = [&](const HalfEdge& h) { return mesh.triangles[h.face()][(h.edge() + 2) % 3]; };
    for_each_edge(edges, [&](std::size_t first, std::size_t last) {
        for (std::size_t b = first + 1; b < last; ++b) {
            if (he[b].edge() != 0 || !keep[he[b].face()]) continue;
            for (std::size_t a = first; a < b; ++a)
                if (keep[he[a].face()] && opposite(he[a]) == opposite(he[b])) {
                    keep[he[b].face()] = 0;
                    ++n;
                    break;
                }
        }
    });
    if (!repeated_left) return n;
    std::vector<std::pair<Triangle, Index>> repeated;
    for (std::size_t f = 0; f < mesh.triangles.size(); ++f)
        if (keep[f] && has_repeated_index(mesh.triangles[f])) {
            Triangle t = mesh.triangles[f];
            std::sort(t.begin(), t.end());
            repeated.emplace_back(t, static_cast<Index>(f));
        }
    std::sort(repeated.begin(), repeated.end());
    for (std::size_t i = 1; i < repeated.size(); ++i)
        if (repeated[i].first == repeated[i - 1].first) {
            keep[repeated[i].second] = 0;
            ++n;
        }
    return n;
}

// An edge with more than two faces keeps two: the lowest face, and with it the first face that
// traverses the edge the other way (the pair that can be consistently oriented), else the next face.
// Dropping faces only lowers other edges' counts, so one pass leaves no non-manifold edge.
std::size_t drop_nonmanifold_edge_faces(const TriangleMesh& mesh, const SortedHalfEdges& edges, Flags& keep) {
    const std::vector<HalfEdge>& he = edges.he;
    std::size_t n = 0;
    std::vector<std::size_t> alive;
    for_each_edge(edges, [&](std::size_t first, std::size_t last) {
        if (last - first <= 2) return;
        alive.clear();
        for (std::size_t i = first; i < last; ++i)
            if (keep[he[i].face()]) alive.push_back(i);
        if (alive.size() <= 2) return;
        const std::size_t a = alive[0];
        std::size_t b = alive[1];
        for (std::size_t k = 1; k < alive.size(); ++k)
            if (is_forward(mesh, he[alive[k]]) != is_forward(mesh, he[a])) {
                b = alive[k];
                break;
            }
        for (std::size_t i : alive)
            if (i != a && i != b) {
                keep[he[i].face()] = 0;
                ++n;
            }
    });
    return n;
}

Index find_root(std::vector<Index>& parent, Index x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
}

void unite(std::vector<Index>& parent, Index a, Index b) {
    a = find_root(parent, a);
    b = find_root(parent, b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
}

// The corners (3 * f + j) of the faces [0, faces) grouped by vertex: vertex v's are
// corners[start[v]] .. corners[start[v + 1] - 1], in face order.
struct VertexCorners {
    std::vector<Index> start, corners;
    std::size_t faces = 0;

    const Index* of(std::size_t v) const { return corners.data() + start[v]; }
    Index count(std::size_t v) const { return start[v + 1] - start[v]; }
};

VertexCorners corners_by_vertex(const TriangleMesh& mesh) {
    const std::size_t nv = mesh.positions.size(), nf = mesh.triangles.size();
    VertexCorners vc;
    vc.faces = nf;
    vc.start.assign(nv + 1, 0);
    for (const Triangle& t : mesh.triangles)
        for (Index v : t) ++vc.start[v + 1];
    std::partial_sum(vc.start.begin(), vc.start.end(), vc.start.begin());
    vc.corners.resize(vc.start[nv]);
    std::vector<Index> fill(vc.start.begin(), vc.start.end() - 1);
    for (std::size_t f = 0; f < nf; ++f)
        for (int j = 0; j < 3; ++j) vc.corners[fill[mesh.triangles[f][j]]++] = static_cast<Index>(3 * f + j);
    return vc;
}

// Groups the n faces at a vertex (its corners c[0..n), in face order) into fans, edge-connected
// around it. Afterwards find_root(parent, i) is the fan of local face i, named by its lowest local
// face. Returns the number of fans. `neighbour` is scratch space: (other vertex of an edge at the
// vertex, local face).
std::size_t fans_at(const TriangleMesh& mesh, const Index* corners, Index n, std::vector<Index>& parent,
                    std::vector<std::pair<Index, Index>>& neighbour) {
    neighbour.clear();
    for (Index i = 0; i < n; ++i) {
        const Index c = corners[i];
        const Triangle& t = mesh.triangles[c / 3];
        const int j = static_cast<int>(c % 3);
        neighbour.emplace_back(t[(j + 1) % 3], i);
        neighbour.emplace_back(t[(j + 2) % 3], i);
    }
    std::sort(neighbour.begin(), neighbour.end());
    parent.resize(n);
    std::iota(parent.begin(), parent.end(), Index{0});
    for (std::size_t k = 1; k < neighbour.size(); ++k)
        if (neighbour[k].first == neighbour[k - 1].first)
            unite(parent, neighbour[k].second, neighbour[k - 1].second);
    std::size_t fans = 0;
    for (Index i = 0; i < n; ++i) fans += find_root(parent, i) == i;
    return fans;
}

// Whether fans_at would count more than one fan: on small local arrays (core/fans.h), and by
// fans_at itself beyond kSmallFanFaces faces.
bool has_several_fans(const TriangleMesh& mesh, const Index* c, Index n, std::vector<Index>& parent,
                      std::vector<std::pair<Index, Index>>& neighbour) {
    if (n > kSmallFanFaces) return fans_at(mesh, c, n, parent, neighbour) > 1;
    return has_several_fans_small(n, [&](Index i) {
        // The corner's face's two other vertices: the edges it has at v.
        static constexpr int kNext[3] = {1, 2, 0}, kPrev[3] = {2, 0, 1};
        const Triangle& t = mesh.triangles[c[i] / 3];
        const Index j = c[i] % 3;
        return std::pair{t[kNext[j]], t[kPrev[j]]};
    });
}

// Edge-connected components with fewer than min_faces faces are specks of noise or bits of the
// scanner's background, too small to zip against anything. `he`: the half-edges of the faces kept
// at some earlier point (sorted_half_edges); the faces dropped since are skipped.
void drop_small_components(const TriangleMesh& mesh, const SortedHalfEdges& edges, Flags& keep,
                           std::size_t min_faces, PreprocessReport& report) {
    const std::vector<HalfEdge>& he = edges.he;
    if (min_faces <= 1) return;
    const std::size_t nf = mesh.triangles.size();
    std::vector<Index> parent(nf);
    std::iota(parent.begin(), parent.end(), Index{0});
    for_each_edge(edges, [&](std::size_t first, std::size_t last) {
        Index joined = kInvalidIndex;  // the edge's first kept face
        for (std::size_t i = first; i < last; ++i) {
            if (!keep[he[i].face()]) continue;
            if (joined == kInvalidIndex)
                joined = he[i].face();
            else
                unite(parent, joined, he[i].face());
        }
    });
    std::vector<Index> size(nf, 0);
    for (std::size_t f = 0; f < nf; ++f)
        if (keep[f]) ++size[find_root(parent, static_cast<Index>(f))];
    // A scan's largest component is never dropped, however small: a patch of two faces that covers a
    // hole (the paper's Figure 8) is a whole scan, not a fragment of one.
    std::size_t largest_root = nf, small = 0;
    for (std::size_t r = 0; r < nf; ++r) {
        if (size[r] == 0) continue;
        if (largest_root == nf || size[r] > size[largest_root]) largest_root = r;
        small += size[r] < min_faces;
    }
    if (largest_root != nf && size[largest_root] < min_faces) --small;
    report.removed_small_components += small;
    for (std::size_t f = 0; f < nf; ++f) {
        if (!keep[f]) continue;
        const Index root = find_root(parent, static_cast<Index>(f));
        if (size[root] < min_faces && root != largest_root) {
            keep[f] = 0;
            ++report.removed_small_component_faces;
        }
    }
}

// The cosine bound on the faces a wedge's triangle joins: it must continue both fans' surface.
constexpr double kMinWedgeNormalDot = 0.8;
// The widest wedge (angle at the bowtie vertex) that one triangle closes well.
constexpr double kMaxWedgeAngleDegrees = 135.0;

Vec3 unit_normal(const TriangleMesh& mesh, const Triangle& t) {
    const Vec3 a = mesh.positions[t[0]], b = mesh.positions[t[1]], c = mesh.positions[t[2]];
    return normalized(cross(b - a, c - a));
}

// A bowtie of a range grid is two fans of one sheet touching at a sample, with the grid cells between
// them missing: splitting it leaves two parts side by side that meet at no vertex, and once one of
// the copies is gone (erosion, or the removal of fans that touch at a point) a notch between sheets
// facing the same way, nearer than ε/2, that no stage closes (a double layer to the checks). Where
// the two fans leave a wedge that one triangle closes, well shaped and continuing both fans' surface,
// that triangle is added instead (new faces only; no sample moves): the vertex becomes one fan.
// Bowties with more than two fans, or whose wedges are too wide or fold, are left to the split.
// Returns the number of faces added; `bowties` is set to the vertices that may be bowties afterwards
// (those that were, and the corners of the faces added: no other vertex's faces changed), `vc` to the
// corners of the faces there were before (split_bowtie_vertices reads them again).
std::size_t fill_bowtie_wedges(TriangleMesh& mesh, Flags& bowties, VertexCorners& vc) {
    const std::size_t nv = mesh.positions.size();
    vc = corners_by_vertex(mesh);
    const std::vector<Index>&start = vc.start, &corners = vc.corners;
    // The faces at a on edge (a, b), and how many of them traverse it a -> b: read off a's corners,
    // which stay current for every vertex no added face touches.
    struct EdgeUse {
        int faces = 0;
        int from_a = 0;
    };
    const auto edge_use = [&](Index a, Index b) {
        EdgeUse e;
        for (Index k = start[a]; k < start[a + 1]; ++k) {
            const Triangle& t = mesh.triangles[corners[k] / 3];
            const int j = static_cast<int>(corners[k] % 3);
            if (t[(j + 1) % 3] == b) {
                ++e.faces;
                ++e.from_a;
            } else if (t[(j + 2) % 3] == b) {
                ++e.faces;
            }
        }
        return e;
    };
    const auto border = [&](Index a, Index b) { return edge_use(a, b).faces == 1; };

    const double max_angle = kMaxWedgeAngleDegrees * std::acos(-1.0) / 180.0;
    Flags touched(nv, 0);  // a vertex of a triangle added: its fans are stale
    std::vector<Index> parent;
    std::vector<std::pair<Index, Index>> neighbour;  // (other vertex of an edge at v, local face)
    const auto group_fans = [&](std::size_t v) {
        return fans_at(mesh, vc.of(v), vc.count(v), parent, neighbour);
    };
    // A wedge whose far corners are bowties too lies in a run of cells that touch only at corners
    // (noise, or a surface the scanner saw at a grazing angle): one triangle does not mend that, and
    // the split leaves it to erosion as before.
    Flags pinched(nv, 0);
    for (std::size_t v = 0; v < nv; ++v)
        pinched[v] = vc.count(v) >= 2 && has_several_fans(mesh, vc.of(v), vc.count(v), parent, neighbour);
    std::size_t added = 0;
    for (std::size_t v = 0; v < nv; ++v) {
        const Index n = start[v + 1] - start[v];
        if (!pinched[v] || touched[v]) continue;
        group_fans(v);
        // Each of exactly two fans must be open with one border edge leaving v (out) and one
        // entering it (in), each with the face that owns it.
        struct Fan {
            Index root = kInvalidIndex;
            Index out = kInvalidIndex, out_face = kInvalidIndex;
            Index in = kInvalidIndex, in_face = kInvalidIndex;
            int borders = 0;
        };
        std::array<Fan, 2> fans;
        bool usable = true;
        for (Index i = 0; i < n && usable; ++i) {
            const Index r = find_root(parent, i);
            Fan* fan = nullptr;
            for (Fan& x : fans)
                if (x.root == r || x.root == kInvalidIndex) {
                    x.root = r;
                    fan = &x;
                    break;
                }
            if (!fan) {
                usable = false;  // three fans or more
                break;
            }
            const Index c = corners[start[v] + i];
            const Triangle& t = mesh.triangles[c / 3];
            const int j = static_cast<int>(c % 3);
            const Index next = t[(j + 1) % 3], prev = t[(j + 2) % 3];
            if (border(static_cast<Index>(v), next)) {
                fan->out = next;
                fan->out_face = c / 3;
                ++fan->borders;
            }
            if (border(prev, static_cast<Index>(v))) {
                fan->in = prev;
                fan->in_face = c / 3;
                ++fan->borders;
            }
        }
        if (!usable || fans[1].root == kInvalidIndex) continue;
        if (fans[0].borders != 2 || fans[1].borders != 2) continue;
        // The two wedges: from one fan's out edge to the other's in edge. The new face runs
        // out -> v -> in, against both border edges, so it is oriented as the fans are.
        const Vec3 pv = mesh.positions[v];
        double best_angle = max_angle;
        Triangle best{};
        Index best_face = kInvalidIndex;
        for (int a = 0; a < 2; ++a) {
            const Fan &from = fans[a], &to = fans[1 - a];
            const Index y = from.out, x = to.in;
            if (x == y || touched[x] || touched[y] || pinched[x] || pinched[y]) continue;
            const Triangle t{y, static_cast<Index>(v), x};
            const Vec3 dy = mesh.positions[y] - pv, dx = mesh.positions[x] - pv;
            const double angle = std::acos(std::clamp(dot(normalized(dy), normalized(dx)), -1.0, 1.0));
            if (!(angle < best_angle) || has_zero_area(mesh, t)) continue;
            const Vec3 normal = unit_normal(mesh, t);
            if (dot(normal, unit_normal(mesh, mesh.triangles[from.out_face])) < kMinWedgeNormalDot ||
                dot(normal, unit_normal(mesh, mesh.triangles[to.in_face])) < kMinWedgeNormalDot)
                continue;
            // The closing edge x -> y: free, or a border traversed y -> x by its one face.
            const EdgeUse closing = edge_use(y, x);
            if (closing.faces > 1 || (closing.faces == 1 && closing.from_a != 1)) continue;
            best_angle = angle;
            best = t;
            best_face = from.out_face;
        }
        if (best_face == kInvalidIndex) continue;
        mesh.triangles.push_back(best);
        if (!mesh.face_scan.empty()) mesh.face_scan.push_back(mesh.face_scan[best_face]);
        for (PropertyArray& p : mesh.face_properties) p.values.push_back(p.values[best_face]);
        for (Index u : best) touched[u] = 1;
        ++added;
    }
    bowties = std::move(pinched);
    for (std::size_t v = 0; v < nv; ++v)
        if (touched[v]) bowties[v] = 1;
    return added;
}

// A new vertex that copies every per-vertex value of v (position, properties, provenance).
Index duplicate_vertex(TriangleMesh& mesh, Index v) {
    const auto nv = static_cast<Index>(mesh.positions.size());
    mesh.positions.push_back(mesh.positions[v]);
    if (!mesh.vertex_scan.empty()) mesh.vertex_scan.push_back(mesh.vertex_scan[v]);
    for (PropertyArray& p : mesh.vertex_properties) p.values.push_back(p.values[v]);
    return nv;
}

// A vertex whose faces form several fans (edge-connected around it) is a bowtie: its border is not a
// simple loop, so "the border vertex" of erosion and clipping is ambiguous. Each fan after the first
// gets its own copy of the vertex. Returns the number of vertices split. `bowties` (optional): the
// only vertices that may be bowties. Splitting one keeps the other vertices' fans (two faces that
// share an edge at another vertex u share it at v too, so they keep one copy of v). `known`
// (optional, with `bowties`): the corners of the faces before the last few were added
// (fill_bowtie_wedges'), so that only the added faces' corners are grouped again.
std::size_t split_bowtie_vertices(TriangleMesh& mesh, const Flags* bowties = nullptr,
                                  const VertexCorners* known = nullptr) {
    const std::size_t nv = mesh.positions.size(), nf = mesh.triangles.size();
    VertexCorners all;
    if (!known || !bowties) {
        all = corners_by_vertex(mesh);
        known = &all;
    }
    // The corners of the faces added since `known` was made, as (vertex, corner) in order: appended
    // to a vertex's known ones, they keep its corners in face order.
    std::vector<std::pair<Index, Index>> added;
    for (std::size_t f = known->faces; f < nf; ++f)
        for (Index j = 0; j < 3; ++j) added.emplace_back(mesh.triangles[f][j], static_cast<Index>(3 * f + j));
    std::sort(added.begin(), added.end());

    std::size_t split = 0;
    std::vector<std::pair<Index, Index>> neighbour;  // (other vertex of an edge at v, local face), per vertex
    std::vector<Index> parent, local;
    for (std::size_t v = 0; v < nv; ++v) {
        if (bowties && !(*bowties)[v]) continue;
        const Index* corners = known->of(v);
        Index n = known->count(v);
        const auto first_added =
            std::lower_bound(added.begin(), added.end(), std::pair{static_cast<Index>(v), Index{0}});
        if (first_added != added.end() && first_added->first == v) {
            local.assign(corners, corners + n);
            for (auto it = first_added; it != added.end() && it->first == v; ++it)
                local.push_back(it->second);
            corners = local.data();
            n = static_cast<Index>(local.size());
        }
        if (n < 2) continue;
        fans_at(mesh, corners, n, parent, neighbour);
        // The fan of local face 0 (the lowest face) keeps v; every other fan gets a copy.
        std::vector<Index> copy_of_root(n, kInvalidIndex);
        bool was_split = false;
        for (Index i = 0; i < n; ++i) {
            const Index r = find_root(parent, i);
            if (r == 0) continue;
            if (copy_of_root[r] == kInvalidIndex) {
                copy_of_root[r] = duplicate_vertex(mesh, static_cast<Index>(v));
                was_split = true;
            }
            const Index c = corners[i];
            mesh.triangles[c / 3][c % 3] = copy_of_root[r];
        }
        if (was_split) ++split;
    }
    return split;
}

std::size_t count_unreferenced(const TriangleMesh& mesh) {
    // Bytes, not vector<bool>: the marking is a random write per corner, which bits make a
    // read-modify-write.
    std::vector<std::uint8_t> used(mesh.positions.size(), 0);
    for (const Triangle& t : mesh.triangles)
        for (Index v : t) used[v] = 1;
    return static_cast<std::size_t>(std::count(used.begin(), used.end(), std::uint8_t{0}));
}

}  // namespace

void preprocess_mesh(TriangleMesh& mesh, const PreprocessParams& params, PreprocessReport& report) {
    // The layout is the caller's to check (zipper() runs validate_layout on every scan first): a
    // second pass over every index here was 2 % of the preprocessing.
    Flags keep(mesh.triangles.size(), 1);
    // The steps below count every face they drop (a search of `keep` bit by bit was 2 % of this).
    const auto faces_dropped = [&] {
        return report.removed_degenerate_faces + report.removed_duplicate_faces +
               report.removed_nonmanifold_edge_faces + report.removed_small_component_faces;
    };
    const std::size_t dropped_before = faces_dropped();
    if (params.remove_degenerate_faces) report.removed_degenerate_faces += drop_degenerate(mesh, keep);
    // One sort of the half-edges for the three steps after (each skips the faces dropped since; the
    // components' roots are their lowest faces whatever the order of the unions).
    const SortedHalfEdges he =
        params.remove_duplicate_faces || params.remove_nonmanifold_edges || params.min_component_faces > 1
            ? sorted_half_edges(mesh, keep, !params.remove_degenerate_faces)
            : SortedHalfEdges{};
    if (params.remove_duplicate_faces)
        report.removed_duplicate_faces += drop_duplicates(mesh, he, keep, !params.remove_degenerate_faces);
    if (params.remove_nonmanifold_edges)
        report.removed_nonmanifold_edge_faces += drop_nonmanifold_edge_faces(mesh, he, keep);
    drop_small_components(mesh, he, keep, params.min_component_faces, report);
    // filter_faces takes bits; it reads them once, in order, which bits do not slow.
    if (faces_dropped() > dropped_before) filter_faces(mesh, std::vector<bool>(keep.begin(), keep.end()));
    // Bowtie splitting needs manifold edges to tell the fans apart; with non-manifold edges left in
    // (remove_nonmanifold_edges off) the faces around such an edge simply stay one fan.
    if (params.split_nonmanifold_vertices) {
        Flags bowties;
        VertexCorners corners;
        if (params.fill_bowtie_wedges) {
            report.bowtie_wedges_filled += fill_bowtie_wedges(mesh, bowties, corners);
            report.split_vertices += split_bowtie_vertices(mesh, &bowties, &corners);
        } else {
            report.split_vertices += split_bowtie_vertices(mesh);
        }
    }
    // Samples no face uses stay in the mesh (Scan::grid may refer to them); they are counted here
    // and left out of the output by the caller.
    report.removed_isolated_vertices += count_unreferenced(mesh);
}

PreprocessReport preprocess_scans(std::vector<Scan>& scans, const PreprocessParams& params) {
    PreprocessReport report;
    for (Scan& s : scans) preprocess_mesh(s.mesh, params, report);
    return report;
}

}  // namespace meshzipper::zip
