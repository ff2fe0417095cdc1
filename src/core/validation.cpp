// Mesh checks. Everything is built on one structure: the half-edges of the mesh sorted by their
// undirected edge (lower vertex, higher vertex), so that the faces of one edge sit side by side.
// The sort is a counting sort on the lower vertex followed by a tiny sort per vertex, which is
// linear in the size of the mesh and needs no hash map.
//
// Faces with a repeated vertex index have no surface: they count as degenerate (and as duplicates
// when their vertex set repeats) but take no part in the edge analysis (boundary, manifoldness,
// orientation, fans); each forms a component of its own. Zero-area faces with three distinct
// vertices are degenerate too but are ordinary faces for the topology.
#include "core/median.h"

#include <meshzipper/errors.h>
#include <meshzipper/validation.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <tuple>
#include <utility>
#include <vector>

namespace meshzipper {
namespace {

constexpr double kPi = 3.14159265358979323846;

bool has_repeated_index(const Triangle& t) { return t[0] == t[1] || t[1] == t[2] || t[2] == t[0]; }

/// Twice the area vector of a triangle.
Vec3 area_vector(const TriangleMesh& mesh, const Triangle& t) {
    const Vec3 a = mesh.positions[t[0]], b = mesh.positions[t[1]], c = mesh.positions[t[2]];
    return cross(b - a, c - a);
}

/// Zero area up to rounding: the area is compared with the longest edge squared, so that the test
/// does not depend on the units of the mesh.
bool has_zero_area(const TriangleMesh& mesh, const Triangle& t) {
    const Vec3 a = mesh.positions[t[0]], b = mesh.positions[t[1]], c = mesh.positions[t[2]];
    const double longest = std::max({squared_norm(b - a), squared_norm(c - b), squared_norm(a - c)});
    // The same answer without the square root for a face far from the bound (nearly all): with
    // y * y normal, x > 4 y^2 means sqrt(x) > 1.9 y even after rounding.
    const double x = squared_norm(cross(b - a, c - a)), y = 1e-12 * longest;
    if (const double y2 = y * y; y2 >= std::numeric_limits<double>::min() && x > 4 * y2) return false;
    return std::sqrt(x) <= y;
}

void check_indices(const TriangleMesh& mesh) {
    const std::size_t nv = mesh.positions.size();
    for (std::size_t f = 0; f < mesh.triangles.size(); ++f)
        for (Index v : mesh.triangles[f])
            if (v >= nv)
                throw InvalidInput("face " + std::to_string(f) + " uses vertex " + std::to_string(v) +
                                   " of " + std::to_string(nv));
}

/// The half-edges grouped by undirected edge. Half-edge h = 3*f + j is edge j of face f (corner j to
/// corner j+1, see mesh.h). Faces with a repeated index have no surface and take no part: their
/// half-edges are left out.
struct EdgeGroups {
    std::vector<Index> sorted;   ///< half-edges, grouped by edge (ascending lower, then higher vertex)
    std::vector<Index> begin;    ///< group g is sorted[begin[g] .. begin[g+1])
    std::vector<Index> edge_of;  ///< group of each half-edge (kInvalidIndex when left out)
    /// With group_edges' `squares`: each group's squared length (its ends are at hand there; read
    /// later through the faces, they were a gather per edge).
    std::vector<double> squares;

    std::size_t count() const { return begin.empty() ? 0 : begin.size() - 1; }
    std::size_t size(std::size_t g) const { return begin[g + 1] - begin[g]; }
};

Index he_from(const TriangleMesh& mesh, Index h) { return mesh.triangles[h / 3][h % 3]; }
Index he_to(const TriangleMesh& mesh, Index h) { return mesh.triangles[h / 3][(h % 3 + 1) % 3]; }

EdgeGroups group_edges(const TriangleMesh& mesh, bool squares = false) {
    const std::size_t nv = mesh.positions.size(), nf = mesh.triangles.size();
    // Counting sort by the lower vertex of each half-edge, with its higher vertex alongside. The
    // count also checks the indices, face by face as check_indices does (the same first error), so
    // that the faces are read once for both.
    std::vector<Index> start(nv + 1, 0);
    for (std::size_t f = 0; f < nf; ++f) {
        const Triangle& t = mesh.triangles[f];
        if (t[0] >= nv || t[1] >= nv || t[2] >= nv) check_indices(mesh);  // throws for this face
        if (has_repeated_index(t)) continue;
        for (int j = 0; j < 3; ++j) ++start[std::min(t[j], t[(j + 1) % 3]) + 1];
    }
    if (3 * nf >= kInvalidIndex) throw InvalidInput("mesh has too many faces for 32-bit half-edge indices");
    EdgeGroups g;
    g.edge_of.assign(3 * nf, kInvalidIndex);
    std::partial_sum(start.begin(), start.end(), start.begin());
    g.sorted.resize(start[nv]);
    std::vector<Index> higher(start[nv]);  // of g.sorted[i]
    std::vector<Index> fill(start.begin(), start.end() - 1);
    for (std::size_t f = 0; f < nf; ++f) {
        const Triangle& t = mesh.triangles[f];
        if (has_repeated_index(t)) continue;
        for (int j = 0; j < 3; ++j) {
            const Index at = fill[std::min(t[j], t[(j + 1) % 3])]++;
            g.sorted[at] = static_cast<Index>(3 * f + j);
            higher[at] = std::max(t[j], t[(j + 1) % 3]);
        }
    }

    // Within one lower vertex (a handful of half-edges), order by the higher vertex, then cut groups.
    // They come in half-edge order, so an insertion sort on the higher vertex alone (stable) orders
    // them as a sort of (higher, half-edge) pairs does, without std::sort's call for three or four.
    constexpr Index kInsertionSortMax = 16;
    g.begin.reserve(g.sorted.size() / 2 + 1);
    if (squares) g.squares.reserve(g.sorted.size() / 2 + 1);
    std::vector<std::pair<Index, Index>> keyed;  // (higher, half-edge), for the rare vertex with many
    for (std::size_t v = 0; v < nv; ++v) {
        const Index first = start[v], last = start[v + 1];
        if (last - first <= kInsertionSortMax) {
            for (Index i = first + 1; i < last; ++i) {
                const Index h = g.sorted[i], w = higher[i];
                Index k = i;
                for (; k > first && higher[k - 1] > w; --k) {
                    g.sorted[k] = g.sorted[k - 1];
                    higher[k] = higher[k - 1];
                }
                g.sorted[k] = h;
                higher[k] = w;
            }
        } else {
            keyed.clear();
            for (Index i = first; i < last; ++i) keyed.emplace_back(higher[i], g.sorted[i]);
            std::sort(keyed.begin(), keyed.end());
            for (Index i = first; i < last; ++i) std::tie(higher[i], g.sorted[i]) = keyed[i - first];
        }
        for (Index i = first; i < last; ++i) {
            if (i == first || higher[i] != higher[i - 1]) {
                g.begin.push_back(i);
                if (squares) g.squares.push_back(squared_norm(mesh.positions[v] - mesh.positions[higher[i]]));
            }
            g.edge_of[g.sorted[i]] = static_cast<Index>(g.begin.size() - 1);
        }
    }
    g.begin.push_back(static_cast<Index>(g.sorted.size()));
    return g;
}

/// Union-find with path halving; small enough to keep here.
struct DisjointSets {
    std::vector<Index> parent;
    explicit DisjointSets(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), Index{0}); }
    Index find(Index x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    }
    bool unite(Index a, Index b) {
        a = find(a);
        b = find(b);
        if (a == b) return false;
        parent[std::max(a, b)] = std::min(a, b);
        return true;
    }
};

/// The faces' edge-connected components.
DisjointSets join_components(const TriangleMesh& mesh, const EdgeGroups& g) {
    DisjointSets sets(mesh.triangles.size());
    for (std::size_t e = 0; e < g.count(); ++e)
        for (Index i = g.begin[e] + 1; i < g.begin[e + 1]; ++i)
            sets.unite(g.sorted[g.begin[e]] / 3, g.sorted[i] / 3);
    return sets;
}

std::size_t count_components(const TriangleMesh& mesh, const EdgeGroups& g) {
    DisjointSets sets = join_components(mesh, g);
    std::size_t roots = 0;
    for (std::size_t f = 0; f < sets.parent.size(); ++f) roots += sets.parent[f] == f;
    return roots;
}

std::vector<Index> label_components(const TriangleMesh& mesh, const EdgeGroups& g, std::size_t* count) {
    const std::size_t nf = mesh.triangles.size();
    DisjointSets sets = join_components(mesh, g);
    // Relabel 0..n-1 in order of first face.
    std::vector<Index> label(nf, kInvalidIndex), root_label(nf, kInvalidIndex);
    Index next = 0;
    for (std::size_t f = 0; f < nf; ++f) {
        const Index r = sets.find(static_cast<Index>(f));
        if (root_label[r] == kInvalidIndex) root_label[r] = next++;
        label[f] = root_label[r];
    }
    if (count) *count = next;
    return label;
}

double median_edge(const TriangleMesh& mesh, EdgeGroups& g) {
    if (g.squares.size() == g.count()) return median_of_roots(g.squares);  // (reorders them)
    return median_of_roots(g.count(), [&](std::size_t e) {                 // the squared length of edge e
        const Index h = g.sorted[g.begin[e]];
        return squared_norm(mesh.positions[he_from(mesh, h)] - mesh.positions[he_to(mesh, h)]);
    });
}

/// Vertices whose faces fall into more than one fan: the faces around a vertex are joined across
/// every edge at that vertex that they share (including non-manifold edges, which are counted on
/// their own), and a vertex with more than one resulting group is a bowtie. The edge groups already
/// say which faces share an edge, so the joining needs no search of a vertex's faces: the corners
/// (3 * f + j) of one group's half-edges at its lower end are one set, and so are those at its
/// higher end (a set never holds corners of two vertices). A vertex's fans are the sets of its
/// corners.
std::size_t count_bowtie_vertices_by_joining(const TriangleMesh& mesh, const EdgeGroups& g) {
    const std::size_t nv = mesh.positions.size(), nf = mesh.triangles.size();
    DisjointSets fans(3 * nf);
    // The corner of half-edge h at x, one of its ends.
    const auto corner_at = [&](Index h, Index x) {
        return he_from(mesh, h) == x ? h : h - h % 3 + (h % 3 + 1) % 3;
    };
    for (std::size_t e = 0; e < g.count(); ++e) {
        const Index first = g.sorted[g.begin[e]];
        const Index a = he_from(mesh, first), b = he_to(mesh, first);
        const Index at_a = corner_at(first, a), at_b = corner_at(first, b);
        for (Index i = g.begin[e] + 1; i < g.begin[e + 1]; ++i) {
            const Index h = g.sorted[i];
            fans.unite(at_a, corner_at(h, a));
            fans.unite(at_b, corner_at(h, b));
        }
    }
    // Per vertex, the fan of its first corner; a corner in another fan makes it a bowtie.
    std::vector<Index> first_fan(nv, kInvalidIndex);
    std::vector<std::uint8_t> bowtie(nv, 0);
    std::size_t bowties = 0;
    for (std::size_t f = 0; f < nf; ++f) {
        const Triangle& t = mesh.triangles[f];
        if (has_repeated_index(t)) continue;  // no edges: no part in the fans
        for (Index j = 0; j < 3; ++j) {
            const Index fan = fans.find(static_cast<Index>(3 * f + j));
            Index& known = first_fan[t[j]];
            if (known == kInvalidIndex) {
                known = fan;
            } else if (known != fan && !bowtie[t[j]]) {
                bowtie[t[j]] = 1;
                ++bowties;
            }
        }
    }
    return bowties;
}

/// count_bowtie_vertices_by_joining's count where every edge has one face or two that traverse it
/// in opposite directions (the meshes the zipper writes). There a face's corner at a vertex is
/// followed around it by the corner at the end of the half-edge opposite its leaving one, and
/// preceded by the corner at the start of the one opposite its arriving one: walks forward and
/// backward from a vertex's first corner meet its whole fan, one load a step, and a vertex whose
/// walks meet fewer corners than it has is a bowtie.
std::size_t count_bowtie_vertices_by_walking(const TriangleMesh& mesh, const EdgeGroups& g) {
    const std::size_t nv = mesh.positions.size(), nf = mesh.triangles.size();
    std::vector<Index> opposite(3 * nf, kInvalidIndex);  // per half-edge (kInvalidIndex: border)
    for (std::size_t e = 0; e < g.count(); ++e)
        if (g.size(e) == 2) {
            const Index a = g.sorted[g.begin[e]], b = g.sorted[g.begin[e] + 1];
            opposite[a] = b;
            opposite[b] = a;
        }
    std::vector<Index> corners(nv, 0), first(nv, kInvalidIndex);
    for (std::size_t f = 0; f < nf; ++f) {
        const Triangle& t = mesh.triangles[f];
        if (has_repeated_index(t)) continue;  // no edges: no part in the fans
        for (Index j = 0; j < 3; ++j)
            if (corners[t[j]]++ == 0) first[t[j]] = static_cast<Index>(3 * f + j);
    }
    // Half-edge h = 3 f + j leaves corner j of f and arrives at corner j + 1.
    const auto arriving_at = [](Index h) { return h - h % 3 + (h % 3 + 1) % 3; };
    const auto arriving_half_edge = [](Index c) { return c - c % 3 + (c % 3 + 2) % 3; };
    std::size_t bowties = 0;
    for (std::size_t v = 0; v < nv; ++v) {
        const Index n = corners[v], c0 = first[v];
        if (n < 2) continue;
        Index met = 1;
        bool closed = false;
        for (Index c = c0; met < n;) {  // forward: c leaves v by half-edge c
            const Index h = opposite[c];
            if (h == kInvalidIndex) break;
            c = arriving_at(h);
            if (c == c0) {
                closed = true;
                break;
            }
            ++met;
        }
        for (Index c = c0; !closed && met < n;) {  // backward
            const Index h = opposite[arriving_half_edge(c)];
            if (h == kInvalidIndex) break;
            c = h;  // the half-edge leaving v is its corner at v
            ++met;
        }
        if (met < n) ++bowties;
    }
    return bowties;
}

/// Vertices whose faces fall into more than one fan: by walking where the edges allow it (no edge
/// with more than two faces, none traversed twice the same way), else by joining.
std::size_t count_bowtie_vertices(const TriangleMesh& mesh, const EdgeGroups& g, const MeshCheck& edges) {
    return edges.non_manifold_edges == 0 && edges.inconsistent_orientation_edges == 0
               ? count_bowtie_vertices_by_walking(mesh, g)
               : count_bowtie_vertices_by_joining(mesh, g);
}

std::vector<std::vector<Index>> loops_of(const TriangleMesh& mesh, const EdgeGroups& g) {
    std::vector<Index> boundary;  // boundary half-edges, in the direction their face gives them
    for (std::size_t e = 0; e < g.count(); ++e)
        if (g.size(e) == 1) boundary.push_back(g.sorted[g.begin[e]]);
    if (boundary.empty()) return {};

    // Boundary edges incident to each vertex (both ends), as a compact adjacency list.
    const std::size_t nv = mesh.positions.size();
    std::vector<Index> start(nv + 1, 0);
    for (Index h : boundary) {
        ++start[he_from(mesh, h) + 1];
        ++start[he_to(mesh, h) + 1];
    }
    std::partial_sum(start.begin(), start.end(), start.begin());
    std::vector<Index> incident(start[nv]);
    std::vector<Index> fill(start.begin(), start.end() - 1);
    for (Index b = 0; b < boundary.size(); ++b) {
        incident[fill[he_from(mesh, boundary[b])]++] = b;
        incident[fill[he_to(mesh, boundary[b])]++] = b;
    }

    // Walk: from the current vertex take an unused boundary edge, preferring one that leaves it in
    // its face's direction (so that loops of a consistently oriented mesh come out in boundary
    // order); fall back to any unused one so that inconsistent orientation cannot strand an edge.
    std::vector<bool> used(boundary.size(), false);
    const auto next_edge = [&](Index v) -> Index {
        Index any = kInvalidIndex;
        for (Index i = start[v]; i < start[v + 1]; ++i) {
            const Index b = incident[i];
            if (used[b]) continue;
            if (he_from(mesh, boundary[b]) == v) return b;
            if (any == kInvalidIndex) any = b;
        }
        return any;
    };
    std::vector<std::vector<Index>> loops;
    for (Index first = 0; first < boundary.size(); ++first) {
        if (used[first]) continue;
        used[first] = true;
        const Index origin = he_from(mesh, boundary[first]);
        std::vector<Index> loop{origin};
        Index v = he_to(mesh, boundary[first]);
        while (v != origin) {
            const Index b = next_edge(v);
            if (b == kInvalidIndex) break;  // an open chain (not possible in a valid mesh): keep it as is
            used[b] = true;
            loop.push_back(v);
            const Index from = he_from(mesh, boundary[b]);
            v = from == v ? he_to(mesh, boundary[b]) : from;
        }
        loops.push_back(std::move(loop));
    }
    return loops;
}

}  // namespace

MeshCheck check_mesh(const TriangleMesh& mesh) {
    EdgeGroups g = group_edges(mesh, true);  // also checks the indices
    MeshCheck c;
    c.vertices = mesh.positions.size();
    c.faces = mesh.triangles.size();
    // Box3::add without its libm calls: fmin and fmax skip a NaN coordinate and otherwise take the
    // new value unless the old one is strictly beyond it, as these comparisons do.
    for (const Vec3& p : mesh.positions)
        for (int i = 0; i < 3; ++i) {
            const double x = p[i];
            if (x != x) continue;
            c.bbox.min[i] = c.bbox.min[i] < x ? c.bbox.min[i] : x;
            c.bbox.max[i] = c.bbox.max[i] > x ? c.bbox.max[i] : x;
        }

    // One pass over the faces for the used vertices, the degenerate faces and the duplicates.
    // Bytes, not vector<bool>: the marking is a random write per corner, which bits make a
    // read-modify-write.
    std::vector<std::uint8_t> used(mesh.positions.size(), 0);
    // Duplicates: the same vertex set, whatever the order or orientation; each face that an earlier
    // face repeats counts. Two such faces (without a repeated index) share every edge, so a face is
    // only compared with the few others on its first edge, by the vertex opposite that edge, instead
    // of sorting all the faces.
    std::vector<Triangle> repeated_keys;  // faces with a repeated index have no edges: sorted apart
    for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
        const Triangle& t = mesh.triangles[f];
        for (Index v : t) used[v] = 1;
        if (has_repeated_index(t) || has_zero_area(mesh, t)) ++c.degenerate_faces;
        if (has_repeated_index(t)) {
            Triangle key = t;
            std::sort(key.begin(), key.end());
            repeated_keys.push_back(key);
            continue;
        }
        const Index e = g.edge_of[3 * f];
        for (Index i = g.begin[e]; i < g.begin[e + 1]; ++i) {
            const Triangle& o = mesh.triangles[g.sorted[i] / 3];
            // The vertex of o off the edge (t[0], t[1]); exact in unsigned arithmetic.
            if (g.sorted[i] / 3 < f && o[0] + o[1] + o[2] - t[0] - t[1] == t[2]) {
                ++c.duplicate_faces;
                break;
            }
        }
    }
    std::sort(repeated_keys.begin(), repeated_keys.end());
    for (std::size_t i = 1; i < repeated_keys.size(); ++i)
        if (repeated_keys[i] == repeated_keys[i - 1]) ++c.duplicate_faces;
    c.unreferenced_vertices = static_cast<std::size_t>(std::count(used.begin(), used.end(), std::uint8_t{0}));

    for (std::size_t e = 0; e < g.count(); ++e) {
        const std::size_t n = g.size(e);
        if (n == 1) {
            ++c.boundary_edges;
        } else if (n == 2) {
            // Consistent neighbours traverse their shared edge in opposite directions.
            const Index a = g.sorted[g.begin[e]], b = g.sorted[g.begin[e] + 1];
            if (he_from(mesh, a) == he_from(mesh, b)) ++c.inconsistent_orientation_edges;
        } else {
            ++c.non_manifold_edges;
        }
    }
    c.median_edge = median_edge(mesh, g);
    c.connected_components = count_components(mesh, g);
    c.non_manifold_vertices = count_bowtie_vertices(mesh, g, c);
    c.boundary_loops = loops_of(mesh, g).size();
    return c;
}

std::vector<std::vector<Index>> boundary_loops(const TriangleMesh& mesh) {
    return loops_of(mesh, group_edges(mesh));
}

std::vector<Index> face_components(const TriangleMesh& mesh, std::size_t* count) {
    return label_components(mesh, group_edges(mesh), count);
}

double median_edge_length(const TriangleMesh& mesh) {
    EdgeGroups g = group_edges(mesh);
    return median_edge(mesh, g);
}

double min_angle_degrees(const TriangleMesh& mesh, Index f) {
    if (f >= mesh.triangles.size())
        throw InvalidInput("min_angle_degrees: face " + std::to_string(f) + " of " +
                           std::to_string(mesh.triangles.size()));
    const Triangle& t = mesh.triangles[f];
    for (Index v : t)
        if (v >= mesh.positions.size())
            throw InvalidInput("min_angle_degrees: face " + std::to_string(f) + " uses a missing vertex");
    if (has_repeated_index(t)) return 0;
    double smallest = 180;
    for (int j = 0; j < 3; ++j) {
        const Vec3 p = mesh.positions[t[j]];
        const Vec3 a = mesh.positions[t[(j + 1) % 3]] - p, b = mesh.positions[t[(j + 2) % 3]] - p;
        if (squared_norm(a) == 0 || squared_norm(b) == 0) return 0;
        // atan2 of |a x b| and a.b is accurate for tiny and near-straight angles alike.
        smallest = std::min(smallest, std::atan2(norm(cross(a, b)), dot(a, b)) * 180 / kPi);
    }
    return smallest;
}

double surface_area(const TriangleMesh& mesh) {
    check_indices(mesh);
    double twice = 0;
    for (const Triangle& t : mesh.triangles) twice += norm(area_vector(mesh, t));
    return 0.5 * twice;
}

}  // namespace meshzipper
