// The checkers. Three kinds of structure are shared between them:
// - TriangleSet / SegmentSet: a CGAL AABB tree over the non-degenerate triangles (or the border
//   segments) of one or more meshes, queried with boxes; exact distances are then computed with
//   spatial::closest_point_on_triangle on the few candidates, so the answer does not depend on CGAL's
//   handling of nearly degenerate triangles;
// - MeshEdges: the half-edges of a mesh grouped by undirected edge (boundary edges, face adjacency);
// - InputVertices: the input samples hashed by the bit pattern of their coordinates.
// run_all_checks builds each once and hands them to the individual checks.
#include "support/mesh_checks.h"

#include "spatial/closest_point.h"

#include <CGAL/AABB_segment_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <ctime>
#include <functional>
#include <iostream>
#include <iterator>
#include <limits>
#include <memory>
#include <optional>
#include <random>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

namespace meshzipper::test {
namespace {

/// Exact predicates where a sign decides something (degeneracy, self-intersection).
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using CPoint = K::Point_3;
/// The trees only gather candidates for the exact distance tests that follow, so their box tests
/// need no exact fallback: with EPICK, the filtered box-box test of every node visited was the single
/// largest cost of the checks (interval arithmetic switches the rounding mode on each call).
using TK = CGAL::Simple_cartesian<double>;
using TriangleVector = std::vector<TK::Triangle_3>;
using TrianglePrimitive = CGAL::AABB_triangle_primitive<TK, TriangleVector::const_iterator>;
using TriangleTree = CGAL::AABB_tree<CGAL::AABB_traits<TK, TrianglePrimitive>>;
using SegmentVector = std::vector<TK::Segment_3>;
using SegmentPrimitive = CGAL::AABB_segment_primitive<TK, SegmentVector::const_iterator>;
using SegmentTree = CGAL::AABB_tree<CGAL::AABB_traits<TK, SegmentPrimitive>>;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::size_t kMaxExamples = 20;
// Intersecting pairs are kept in full up to this many: they are what a diagnosis starts from.
constexpr std::size_t kMaxIntersectionExamples = 100000;

CPoint to_cgal(Vec3 p) { return {p.x, p.y, p.z}; }
TK::Point_3 to_tree(Vec3 p) { return {p.x, p.y, p.z}; }
Vec3 to_vec(const TK::Point_3& p) { return {p.x(), p.y(), p.z()}; }
CGAL::Bbox_3 box_around(Vec3 p, double r) { return {p.x - r, p.y - r, p.z - r, p.x + r, p.y + r, p.z + r}; }

bool has_repeated_index(const Triangle& t) { return t[0] == t[1] || t[1] == t[2] || t[0] == t[2]; }

/// No surface: a repeated index, or three collinear corners (exact predicate, so that CGAL's box tests,
/// which need a supporting plane, never see such a triangle).
bool is_degenerate(const TriangleMesh& m, const Triangle& t) {
    return has_repeated_index(t) || CGAL::collinear(to_cgal(m.positions[t[0]]), to_cgal(m.positions[t[1]]),
                                                    to_cgal(m.positions[t[2]]));
}

double triangle_area(Vec3 a, Vec3 b, Vec3 c) { return 0.5 * norm(cross(b - a, c - a)); }

double point_segment_squared_distance(Vec3 p, Vec3 a, Vec3 b) {
    const Vec3 ab = b - a;
    const double len2 = squared_norm(ab);
    const double t = len2 > 0 ? std::clamp(dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
    return squared_norm(p - (a + t * ab));
}

class Stopwatch {
public:
    double wall() const {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    }
    /// Processor time: on a machine shared with builds, the figure that says what the checks cost.
    double cpu() const { return double(std::clock() - cpu_start_) / CLOCKS_PER_SEC; }

private:
    std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
    std::clock_t cpu_start_ = std::clock();
};

/// Uniform doubles from mt19937_64's raw bits (the standard distributions differ between libraries).
class Sampler {
public:
    explicit Sampler(std::uint64_t seed) : engine_(seed) {}
    double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
    /// A point uniform by area on triangle (a, b, c).
    Vec3 on_triangle(Vec3 a, Vec3 b, Vec3 c) {
        const double s = std::sqrt(uniform()), t = uniform();
        return (1 - s) * a + (s * (1 - t)) * b + (s * t) * c;
    }

private:
    std::mt19937_64 engine_;
};

// ---- Spatial sets -----------------------------------------------------------------------------------

/// The non-degenerate triangles of some meshes, each remembering its mesh ("scan") and face.
class TriangleSet {
public:
    TriangleSet() = default;
    TriangleSet(const TriangleSet&) = delete;
    TriangleSet& operator=(const TriangleSet&) = delete;

    void add(const TriangleMesh& m, Index scan) {
        for (std::size_t f = 0; f < m.triangles.size(); ++f) {
            const Triangle& t = m.triangles[f];
            if (is_degenerate(m, t)) continue;
            triangles_.emplace_back(to_tree(m.positions[t[0]]), to_tree(m.positions[t[1]]),
                                    to_tree(m.positions[t[2]]));
            scan_.push_back(scan);
            face_.push_back(Index(f));
        }
    }
    void build() {
        tree_.clear();
        tree_.insert(triangles_.begin(), triangles_.end());
        tree_.build();
    }
    std::size_t size() const { return triangles_.size(); }
    Index scan(std::size_t i) const { return scan_[i]; }
    Index face(std::size_t i) const { return face_[i]; }

    /// Indices of the triangles that meet the box of half-size r around p.
    void near(Vec3 p, double r, std::vector<std::size_t>& out) const {
        out.clear();
        if (triangles_.empty()) return;
        ids_.clear();
        tree_.all_intersected_primitives(box_around(p, r), std::back_inserter(ids_));
        for (const auto& id : ids_) out.push_back(std::size_t(id - triangles_.begin()));
    }
    /// True when some triangle meets the box of half-size r around p (exact box-triangle test).
    bool touches_box(Vec3 p, double r) const {
        return !triangles_.empty() && tree_.do_intersect(box_around(p, r));
    }

    spatial::TrianglePoint closest_on(std::size_t i, Vec3 p) const {
        const TK::Triangle_3& t = triangles_[i];
        return spatial::closest_point_on_triangle(p, to_vec(t[0]), to_vec(t[1]), to_vec(t[2]));
    }

    /// True when a triangle of `scan` lies within distance r of p.
    bool scan_within(Vec3 p, Index scan, double r) const {
        near(p, r, scratch_);
        for (std::size_t i : scratch_)
            if (scan_[i] == scan && closest_on(i, p).squared_distance <= r * r) return true;
        return false;
    }

    /// True when a triangle lies within distance r of p.
    bool any_within(Vec3 p, double r) const {
        // A triangle that meets the cube of half-size r / sqrt(3) has a point within r of p: cheap and
        // usually decisive, since most queried points lie on the surface.
        if (touches_box(p, r / std::sqrt(3.0))) return true;
        near(p, r, scratch_);
        for (std::size_t i : scratch_)
            if (closest_on(i, p).squared_distance <= r * r) return true;
        return false;
    }

    struct Nearest {
        std::size_t index = std::numeric_limits<std::size_t>::max();
        double distance = kInf;
        bool found() const { return index != std::numeric_limits<std::size_t>::max(); }
    };
    /// The nearest triangle. Box queries of growing size starting at half-size `start` answer the common
    /// case (p on or near the surface) with a handful of candidates: a triangle at distance d from p meets
    /// every box of half-size >= d, so once the best candidate of a box is no farther than the box's
    /// half-size it is the nearest overall. Beyond 16 * start, where a box would hold much of the mesh,
    /// CGAL's own closest-point search (with its KD-tree of hints, built on first use) takes over.
    Nearest nearest(Vec3 p, double start) const {
        Nearest best;
        if (triangles_.empty()) return best;
        auto scan_box = [&](double r) {
            near(p, r, scratch_);
            for (std::size_t i : scratch_) {
                const double d = std::sqrt(closest_on(i, p).squared_distance);
                if (d < best.distance) best = {i, d};
            }
        };
        const double box_limit = 16 * start;
        for (double r = start; r <= box_limit && start > 0; r *= 2) {
            scan_box(r);
            if (best.found() && best.distance <= r) return best;
            if (best.found()) {
                // The candidate lies in a corner of the box: one query at its own distance settles it.
                scan_box(best.distance);
                return best;
            }
        }
        const auto hit = tree_.closest_point_and_primitive(to_tree(p));
        const std::size_t i = std::size_t(hit.second - triangles_.begin());
        return {i, std::sqrt(closest_on(i, p).squared_distance)};
    }

private:
    TriangleVector triangles_;
    std::vector<Index> scan_, face_;
    TriangleTree tree_;
    mutable std::vector<TrianglePrimitive::Id> ids_;
    mutable std::vector<std::size_t> scratch_;
};

/// Segments (the border edges of the input scans), each remembering its scan.
class SegmentSet {
public:
    SegmentSet() = default;
    SegmentSet(const SegmentSet&) = delete;
    SegmentSet& operator=(const SegmentSet&) = delete;

    void add(Vec3 a, Vec3 b, Index scan) {
        segments_.emplace_back(to_tree(a), to_tree(b));
        scan_.push_back(scan);
    }
    void build() {
        tree_.clear();
        tree_.insert(segments_.begin(), segments_.end());
        tree_.build();
    }
    /// Distance from p to the nearest segment of `scan`, when it is below r; otherwise infinity.
    double distance_within(Vec3 p, Index scan, double r) const {
        if (segments_.empty()) return kInf;
        ids_.clear();
        tree_.all_intersected_primitives(box_around(p, r), std::back_inserter(ids_));
        double best = kInf;
        for (const auto& id : ids_) {
            const std::size_t i = std::size_t(id - segments_.begin());
            if (scan_[i] != scan) continue;
            const double d = std::sqrt(point_segment_squared_distance(p, to_vec(segments_[i].source()),
                                                                      to_vec(segments_[i].target())));
            best = std::min(best, d);
        }
        return best < r ? best : kInf;
    }

private:
    SegmentVector segments_;
    std::vector<Index> scan_;
    SegmentTree tree_;
    mutable std::vector<SegmentPrimitive::Id> ids_;
};

// ---- Edges ------------------------------------------------------------------------------------------

/// The half-edges of a mesh grouped by undirected edge. Half-edge h = 3 f + j is edge j of face f.
/// Faces with a repeated index take no part (as in check_mesh).
struct MeshEdges {
    std::vector<Index> boundary;         ///< half-edges whose edge has exactly one face
    std::vector<std::size_t> adj_begin;  ///< face f's edge neighbours: adj[adj_begin[f] .. adj_begin[f+1])
    std::vector<Index> adj;
    std::vector<std::size_t> vf_begin;  ///< faces around vertex v: vf[vf_begin[v] .. vf_begin[v+1])
    std::vector<Index> vf;
    std::vector<Index> component;  ///< edge-connected component of each face (with adjacency)

    MeshEdges(const TriangleMesh& m, bool with_adjacency) {
        std::vector<std::pair<std::uint64_t, Index>> half;
        half.reserve(3 * m.triangles.size());
        for (std::size_t f = 0; f < m.triangles.size(); ++f) {
            const Triangle& t = m.triangles[f];
            if (has_repeated_index(t)) continue;
            for (int j = 0; j < 3; ++j) {
                const std::uint64_t a = std::min(t[j], t[(j + 1) % 3]), b = std::max(t[j], t[(j + 1) % 3]);
                half.emplace_back((a << 32) | b, Index(3 * f + j));
            }
        }
        std::sort(half.begin(), half.end());
        std::vector<std::pair<Index, Index>> pairs;  // (face, neighbour face)
        for (std::size_t i = 0; i < half.size();) {
            std::size_t e = i + 1;
            while (e < half.size() && half[e].first == half[i].first) ++e;
            if (e - i == 1) boundary.push_back(half[i].second);
            if (with_adjacency)
                for (std::size_t x = i; x < e; ++x)
                    for (std::size_t y = i; y < e; ++y)
                        if (x != y && half[x].second / 3 != half[y].second / 3)
                            pairs.emplace_back(half[x].second / 3, half[y].second / 3);
            i = e;
        }
        if (!with_adjacency) return;
        adj_begin.assign(m.triangles.size() + 1, 0);
        for (const auto& [f, g] : pairs) ++adj_begin[f + 1];
        for (std::size_t f = 0; f < m.triangles.size(); ++f) adj_begin[f + 1] += adj_begin[f];
        adj.resize(pairs.size());
        std::vector<std::size_t> fill(adj_begin.begin(), adj_begin.end() - 1);
        for (const auto& [f, g] : pairs) adj[fill[f]++] = g;
        vertex_faces(m, vf_begin, vf);
        component.assign(m.triangles.size(), kInvalidIndex);
        std::vector<Index> stack;
        Index next = 0;
        for (std::size_t seed = 0; seed < m.triangles.size(); ++seed) {
            if (component[seed] != kInvalidIndex) continue;
            component[seed] = next;
            stack.assign(1, Index(seed));
            while (!stack.empty()) {
                const Index f = stack.back();
                stack.pop_back();
                for (std::size_t k = adj_begin[f]; k < adj_begin[f + 1]; ++k)
                    if (component[adj[k]] == kInvalidIndex) {
                        component[adj[k]] = next;
                        stack.push_back(adj[k]);
                    }
            }
            ++next;
        }
    }

    /// Vertex -> face incidence as CSR arrays.
    static void vertex_faces(const TriangleMesh& m, std::vector<std::size_t>& begin,
                             std::vector<Index>& list) {
        begin.assign(m.positions.size() + 1, 0);
        for (const Triangle& t : m.triangles)
            for (Index v : t) ++begin[v + 1];
        for (std::size_t v = 0; v < m.positions.size(); ++v) begin[v + 1] += begin[v];
        list.resize(begin.back());
        std::vector<std::size_t> fill(begin.begin(), begin.end() - 1);
        for (std::size_t f = 0; f < m.triangles.size(); ++f)
            for (Index v : m.triangles[f]) list[fill[v]++] = Index(f);
    }
};

// ---- Exact positions --------------------------------------------------------------------------------

struct PositionKey {
    std::uint64_t x, y, z;
    explicit PositionKey(Vec3 p)
        : x(std::bit_cast<std::uint64_t>(p.x)),
          y(std::bit_cast<std::uint64_t>(p.y)),
          z(std::bit_cast<std::uint64_t>(p.z)) {}
    friend bool operator==(const PositionKey&, const PositionKey&) = default;
};
struct PositionHash {
    std::size_t operator()(const PositionKey& k) const {
        // splitmix-style mixing: the low bits of doubles on a grid are often zero.
        auto mix = [](std::uint64_t v) {
            v ^= v >> 30;
            v *= 0xbf58476d1ce4e5b9ULL;
            v ^= v >> 27;
            v *= 0x94d049bb133111ebULL;
            return v ^ (v >> 31);
        };
        return std::size_t(mix(k.x) ^ (mix(k.y) * 3) ^ (mix(k.z) * 7));
    }
};

std::array<Index, 3> sorted_triple(Index a, Index b, Index c) {
    std::array<Index, 3> t{a, b, c};
    std::sort(t.begin(), t.end());
    return t;
}

/// The input samples by exact position, per scan, with each scan's vertex -> face incidence.
struct InputVertices {
    const std::vector<Scan>& in;
    std::vector<std::unordered_map<PositionKey, Index, PositionHash>> position;  ///< first vertex there
    std::vector<std::vector<bool>> referenced;
    std::vector<std::vector<std::size_t>> vf_begin;
    std::vector<std::vector<Index>> vf;

    explicit InputVertices(const std::vector<Scan>& scans) : in(scans) {
        position.resize(in.size());
        referenced.resize(in.size());
        vf_begin.resize(in.size());
        vf.resize(in.size());
        for (std::size_t s = 0; s < in.size(); ++s) {
            const TriangleMesh& m = in[s].mesh;
            position[s].reserve(m.positions.size());
            for (std::size_t v = 0; v < m.positions.size(); ++v)
                position[s].emplace(PositionKey(m.positions[v]), Index(v));
            MeshEdges::vertex_faces(m, vf_begin[s], vf[s]);
            referenced[s].assign(m.positions.size(), false);
            for (std::size_t v = 0; v < m.positions.size(); ++v)
                referenced[s][v] = vf_begin[s][v + 1] > vf_begin[s][v];
        }
    }
    /// True when scan s has a face with exactly these three vertices (in any order).
    bool has_face(std::size_t s, Index a, Index b, Index c) const {
        const auto want = sorted_triple(a, b, c);
        for (std::size_t k = vf_begin[s][a]; k < vf_begin[s][a + 1]; ++k) {
            const Triangle& t = in[s].mesh.triangles[vf[s][k]];
            if (sorted_triple(t[0], t[1], t[2]) == want) return true;
        }
        return false;
    }
    /// The vertex of scan s at exactly p.
    std::optional<Index> find(std::size_t s, Vec3 p) const {
        const auto it = position[s].find(PositionKey(p));
        if (it == position[s].end()) return std::nullopt;
        return it->second;
    }
};

/// Where output vertex v came from: (scan, vertex) of an input sample at exactly its position, preferring
/// the scan vertex_scan names; `own` tells whether it was that scan.
struct VertexOrigin {
    Index scan = kInvalidIndex;
    Index vertex = kInvalidIndex;
    bool own = false;
    bool found() const { return scan != kInvalidIndex; }
};

std::vector<VertexOrigin> vertex_origins(const TriangleMesh& out, const InputVertices& inputs) {
    std::vector<VertexOrigin> origin(out.positions.size());
    const bool provenance = out.vertex_scan.size() == out.positions.size();
    for (std::size_t v = 0; v < out.positions.size(); ++v) {
        const Index own = provenance ? out.vertex_scan[v] : kInvalidIndex;
        if (own < inputs.position.size()) {
            if (auto i = inputs.find(own, out.positions[v])) {
                origin[v] = {own, *i, true};
                continue;
            }
        }
        for (std::size_t s = 0; s < inputs.position.size(); ++s) {
            if (Index(s) == own) continue;
            if (auto i = inputs.find(s, out.positions[v])) {
                origin[v] = {Index(s), *i, !provenance};
                break;
            }
        }
    }
    return origin;
}

/// Everything built from the inputs once.
struct InputIndex {
    TriangleSet triangles;
    SegmentSet borders;

    explicit InputIndex(const std::vector<Scan>& in) {
        for (std::size_t s = 0; s < in.size(); ++s) {
            const TriangleMesh& m = in[s].mesh;
            triangles.add(m, Index(s));
            for (Index h : MeshEdges(m, false).boundary) {
                const Triangle& t = m.triangles[h / 3];
                borders.add(m.positions[t[h % 3]], m.positions[t[(h % 3 + 1) % 3]], Index(s));
            }
        }
        triangles.build();
        borders.build();
    }
};

std::string fmt(const char* format, ...) __attribute__((format(printf, 1, 2)));
std::string fmt(const char* format, ...) {
    char buf[1024];
    va_list args;
    va_start(args, format);
    std::vsnprintf(buf, sizeof buf, format, args);
    va_end(args);
    return buf;
}

// ---- The checks on prebuilt structures --------------------------------------------------------------

SeamGaps seam_gaps_impl(const TriangleMesh& out, const MeshEdges& edges, const InputIndex& inputs,
                        double eps) {
    SeamGaps r;
    r.eps = eps;
    r.boundary_edges = edges.boundary.size();
    const bool provenance = out.face_scan.size() == out.triangles.size();
    std::vector<std::size_t> cand;
    struct Best {
        Index scan;
        double d2;
        Vec3 q;
    };
    std::vector<Best> best;  // per candidate scan; few scans, so a flat list
    for (Index h : edges.boundary) {
        const Index f = h / 3;
        const int j = int(h % 3);
        const Triangle& t = out.triangles[f];
        const Vec3 a = out.positions[t[j]], b = out.positions[t[(j + 1) % 3]];
        const Vec3 m = 0.5 * (a + b);
        const Index own = provenance ? out.face_scan[f] : kInvalidIndex;
        inputs.triangles.near(m, eps, cand);
        best.clear();
        for (std::size_t i : cand) {
            const Index s = inputs.triangles.scan(i);
            if (s == own) continue;
            const spatial::TrianglePoint cp = inputs.triangles.closest_on(i, m);
            auto it = std::find_if(best.begin(), best.end(), [s](const Best& x) { return x.scan == s; });
            if (it == best.end())
                best.push_back({s, cp.squared_distance, cp.point});
            else if (cp.squared_distance < it->d2)
                *it = {s, cp.squared_distance, cp.point};
        }
        std::sort(best.begin(), best.end(), [](const Best& x, const Best& y) { return x.d2 < y.d2; });
        // ε beyond the edge, in the plane of its face: where the surface would go on if the seam were
        // closed. A scan that continues the face (to within 30 degrees) passes within ε/2 of it; a scan
        // that only runs alongside the edge (a wall the border lies on, at a crease) does not.
        const Vec3 n = normalized(
            cross(out.positions[t[1]] - out.positions[t[0]], out.positions[t[2]] - out.positions[t[0]]));
        const Vec3 beyond = m + eps * normalized(cross(b - a, n));
        for (const Best& bs : best) {
            if (!(bs.d2 < eps * eps)) continue;
            const double border = inputs.borders.distance_within(bs.q, bs.scan, eps);
            if (border > eps && inputs.triangles.scan_within(beyond, bs.scan, 0.5 * eps)) {
                r.gaps.push_back({f, j, m, bs.scan, std::sqrt(bs.d2), border});
                r.length += distance(a, b);
                break;
            }
        }
    }
    r.count = r.gaps.size();
    return r;
}

DoubleLayers double_layers_impl(const TriangleMesh& out, const TriangleSet& faces, const MeshEdges& edges,
                                double eps, const DoubleLayerOptions& o) {
    DoubleLayers r;
    r.eps = eps;
    const std::size_t nf = out.triangles.size(), nv = out.positions.size();
    r.faces = nf;
    const double reach = o.distance_factor * eps, geodesic = o.geodesic_factor * eps;
    std::vector<Vec3> normal(nf), centroid(nf);
    std::vector<double> area(nf, 0), longest(nf, 0);
    std::vector<bool> degenerate(nf, true);
    for (std::size_t f = 0; f < nf; ++f) {
        const Triangle& t = out.triangles[f];
        if (has_repeated_index(t)) continue;
        const Vec3 a = out.positions[t[0]], b = out.positions[t[1]], c = out.positions[t[2]];
        normal[f] = normalized(cross(b - a, c - a));
        centroid[f] = (a + b + c) / 3.0;
        area[f] = triangle_area(a, b, c);
        longest[f] = std::sqrt(std::max({squared_norm(b - a), squared_norm(c - b), squared_norm(a - c)}));
        degenerate[f] = is_degenerate(out, t);
        r.total_area += area[f];
    }

    // Stamps instead of clearing per sample: a value equal to the current stamp means "set for this
    // sample". One counter serves seen, target, in_ball and vertex_seen (ring has its own).
    std::vector<std::uint32_t> seen(nf, 0), target(nf, 0), ring(nv, 0), in_ball(nf, 0), vertex_seen(nv, 0);
    std::vector<double> dist(nf, kInf), vertex_dist(nv, kInf);
    std::vector<Index> near_stack;
    std::uint32_t stamp = 0;
    using Item = std::pair<double, Index>;
    std::vector<Item> heap;
    std::vector<std::size_t> cand;
    std::vector<Index> targets;
    std::vector<Vec3> samples;
    std::uint32_t ring_of = std::numeric_limits<std::uint32_t>::max();  // face whose ring is marked
    std::uint32_t ring_stamp = 0;
    bool ring_small = false;

    // Marks the vertices of the faces around f's corners: a face touching one of them is at most two
    // face rings from f. That is "the same sheet" when those rings are small against the geodesic
    // bound; otherwise the walk below decides.
    auto mark_ring = [&](Index f) {
        if (ring_of == f) return;
        ring_of = f;
        if (++ring_stamp == 0) {
            std::fill(ring.begin(), ring.end(), 0);
            ring_stamp = 1;
        }
        double size = 0;
        for (Index v : out.triangles[f])
            for (std::size_t k = edges.vf_begin[v]; k < edges.vf_begin[v + 1]; ++k) {
                const Index g = edges.vf[k];
                size = std::max(size, longest[g]);
                for (Index w : out.triangles[g]) ring[w] = ring_stamp;
            }
        ring_small = 4 * size <= geodesic;
    };

    auto sample_counts = [&](Index f, Vec3 p) {
        const Triangle& t = out.triangles[f];
        // A layer of another component usually lies much closer than the reach (within the scans'
        // misalignment): a small box finds it with a few candidates where the full one has dozens per
        // layer.
        faces.near(p, 0.25 * reach, cand);
        for (std::size_t i : cand) {
            const Index g = faces.face(i);
            if (edges.component[g] != edges.component[f] && dot(normal[f], normal[g]) > o.min_normal_dot &&
                faces.closest_on(i, p).squared_distance <= reach * reach)
                return true;
        }
        faces.near(p, reach, cand);
        targets.clear();
        for (std::size_t i : cand) {
            const Index g = faces.face(i);
            if (g == f) continue;
            const Triangle& u = out.triangles[g];
            // Faces around f's corners are the same sheet by definition: no search needed.
            if (std::find(t.begin(), t.end(), u[0]) != t.end() ||
                std::find(t.begin(), t.end(), u[1]) != t.end() ||
                std::find(t.begin(), t.end(), u[2]) != t.end())
                continue;
            if (dot(normal[f], normal[g]) <= o.min_normal_dot) continue;
            if (faces.closest_on(i, p).squared_distance > reach * reach) continue;
            // A face of another component cannot be reached at all: the common failure (overlapping
            // scans left unzipped) needs no walk.
            if (edges.component[g] != edges.component[f]) return true;
            mark_ring(f);
            if (ring_small &&
                (ring[u[0]] == ring_stamp || ring[u[1]] == ring_stamp || ring[u[2]] == ring_stamp))
                continue;
            targets.push_back(g);
        }
        if (targets.empty()) return false;
        if (++stamp == 0) {  // wrapped: start the stamps afresh
            std::fill(seen.begin(), seen.end(), 0);
            std::fill(target.begin(), target.end(), 0);
            std::fill(in_ball.begin(), in_ball.end(), 0);
            std::fill(vertex_seen.begin(), vertex_seen.end(), 0);
            stamp = 1;
        }
        std::size_t left = 0;
        for (Index g : targets)
            if (target[g] != stamp) {
                target[g] = stamp;
                ++left;
            }
        // Dijkstra over edge-adjacent faces (centroid to centroid), bounded by the geodesic distance,
        // stopping as soon as every target is reached.
        const auto later = [](const Item& x, const Item& y) { return x.first > y.first; };
        heap.clear();
        seen[f] = stamp;
        dist[f] = distance(p, centroid[f]);
        heap.push_back({dist[f], f});
        while (!heap.empty() && left > 0) {
            std::pop_heap(heap.begin(), heap.end(), later);
            const auto [d, x] = heap.back();
            heap.pop_back();
            if (d > dist[x]) continue;
            if (target[x] == stamp) {
                target[x] = 0;
                --left;
            }
            for (std::size_t k = edges.adj_begin[x]; k < edges.adj_begin[x + 1]; ++k) {
                const Index y = edges.adj[k];
                const double dy = d + distance(centroid[x], centroid[y]);
                if (dy > geodesic) continue;
                if (seen[y] != stamp || dy < dist[y]) {
                    seen[y] = stamp;
                    dist[y] = dy;
                    heap.push_back({dy, y});
                    std::push_heap(heap.begin(), heap.end(), later);
                }
            }
        }
        if (left == 0) return false;
        // The centroid walk overestimates the way through long faces: across a fan of slivers (a seam
        // retriangulated through big faces) neighbouring centroids lie far apart, though the slivers
        // meet along short edges and pass right by the sample. Two more ways prove a face near: a way
        // along the mesh's edges, from p through f's corners, within the bound...
        heap.clear();
        for (Index v : t) {
            vertex_seen[v] = stamp;
            vertex_dist[v] = distance(p, out.positions[v]);
            heap.push_back({vertex_dist[v], v});
        }
        std::make_heap(heap.begin(), heap.end(), later);
        while (!heap.empty() && left > 0) {
            std::pop_heap(heap.begin(), heap.end(), later);
            const auto [d, v] = heap.back();
            heap.pop_back();
            if (d > vertex_dist[v]) continue;
            for (std::size_t k = edges.vf_begin[v]; k < edges.vf_begin[v + 1]; ++k) {
                const Index g = edges.vf[k];
                if (target[g] == stamp) {  // the way to v ends on g
                    target[g] = 0;
                    --left;
                }
                for (Index w : out.triangles[g]) {
                    const double dw = d + distance(out.positions[v], out.positions[w]);
                    if (dw > geodesic) continue;
                    if (vertex_seen[w] != stamp || dw < vertex_dist[w]) {
                        vertex_seen[w] = stamp;
                        vertex_dist[w] = dw;
                        heap.push_back({dw, w});
                        std::push_heap(heap.begin(), heap.end(), later);
                    }
                }
            }
        }
        if (left == 0) return false;
        // ...or a chain of edge-adjacent faces from f that all pass within half the bound of p: one
        // sheet around p, however long its faces. A fold farther than that from p still counts.
        const double within = 0.5 * geodesic;
        near_stack.assign(1, f);
        in_ball[f] = stamp;
        while (!near_stack.empty() && left > 0) {
            const Index x = near_stack.back();
            near_stack.pop_back();
            if (target[x] == stamp) {
                target[x] = 0;
                --left;
            }
            for (std::size_t k = edges.adj_begin[x]; k < edges.adj_begin[x + 1]; ++k) {
                const Index y = edges.adj[k];
                if (in_ball[y] == stamp || degenerate[y]) continue;
                in_ball[y] = stamp;
                const Triangle& u = out.triangles[y];
                if (spatial::closest_point_on_triangle(p, out.positions[u[0]], out.positions[u[1]],
                                                       out.positions[u[2]])
                        .squared_distance <= within * within)
                    near_stack.push_back(y);
            }
        }
        return left > 0;  // some face within reach is not within the geodesic bound either way: another layer
    };

    const std::size_t per_side = std::max<std::size_t>(
        1, std::size_t(std::sqrt(double(std::max<std::size_t>(1, o.max_samples_per_face)))));
    for (std::size_t f = 0; f < nf; ++f) {
        if (degenerate[f]) continue;
        const Triangle& t = out.triangles[f];
        const Vec3 a = out.positions[t[0]], b = out.positions[t[1]], c = out.positions[t[2]];
        samples.clear();
        std::size_t n = reach > 0 ? std::size_t(std::ceil(longest[f] / reach)) : 1;
        n = std::clamp<std::size_t>(n, 1, per_side);
        // Centroids of the n^2 sub-triangles of the n-fold subdivision (for n = 1: the centroid).
        for (std::size_t i = 0; i < n; ++i) {
            for (std::size_t k = 0; i + k < n; ++k) {
                const double u = (double(i) + 1.0 / 3.0) / double(n), v = (double(k) + 1.0 / 3.0) / double(n);
                samples.push_back((1 - u - v) * a + u * b + v * c);
                if (i + k + 1 < n) {
                    const double u2 = (double(i) + 2.0 / 3.0) / double(n),
                                 v2 = (double(k) + 2.0 / 3.0) / double(n);
                    samples.push_back((1 - u2 - v2) * a + u2 * b + v2 * c);
                }
            }
        }
        for (const Vec3& p : samples) {
            ++r.samples;
            if (sample_counts(Index(f), p)) {
                // One affected sample makes the face affected; its other samples are not needed.
                r.affected.push_back(Index(f));
                r.affected_area += area[f];
                break;
            }
        }
    }
    r.affected_faces = r.affected.size();
    r.face_fraction = nf ? double(r.affected_faces) / double(nf) : 0;
    r.area_fraction = r.total_area > 0 ? r.affected_area / r.total_area : 0;
    return r;
}

InputDistance input_distance_impl(const TriangleMesh& out, const InputIndex& inputs,
                                  const std::vector<VertexOrigin>& origin, const InputVertices& vertices,
                                  double eps) {
    InputDistance r;
    r.eps = eps;
    r.vertices = out.positions.size();
    double sum = 0;
    for (std::size_t v = 0; v < out.positions.size(); ++v) {
        double d;
        // An input sample that one of its scan's faces uses is on the input surface by definition.
        if (origin[v].found() && vertices.referenced[origin[v].scan][origin[v].vertex]) {
            d = 0;
            ++r.exact_input_vertices;
        } else {
            const auto nearest = inputs.triangles.nearest(out.positions[v], 0.25 * eps);
            d = nearest.found() ? nearest.distance : kInf;
        }
        sum += d;
        if (d > eps) ++r.above_eps;
        if (r.worst_vertex == kInvalidIndex || d > r.max) {
            r.max = d;
            r.worst_vertex = Index(v);
        }
    }
    r.mean = r.vertices ? sum / double(r.vertices) : 0;
    return r;
}

/// Area-uniform samples on the faces of meshes: `total` expected, each face getting its share of the
/// area, the fractional part rounded at random. Calls visit(mesh index, face, point).
void sample_faces(const std::vector<const TriangleMesh*>& meshes, std::size_t total, std::uint64_t seed,
                  const std::function<void(std::size_t, std::size_t, Vec3)>& visit) {
    double area = 0;
    for (const TriangleMesh* m : meshes)
        for (const Triangle& t : m->triangles)
            area += triangle_area(m->positions[t[0]], m->positions[t[1]], m->positions[t[2]]);
    if (!(area > 0) || total == 0) return;
    Sampler sampler(seed);
    const double density = double(total) / area;
    for (std::size_t k = 0; k < meshes.size(); ++k) {
        const TriangleMesh& m = *meshes[k];
        for (std::size_t f = 0; f < m.triangles.size(); ++f) {
            const Triangle& t = m.triangles[f];
            const Vec3 a = m.positions[t[0]], b = m.positions[t[1]], c = m.positions[t[2]];
            const double expected = density * triangle_area(a, b, c);
            std::size_t n = std::size_t(expected);
            if (sampler.uniform() < expected - double(n)) ++n;
            for (std::size_t i = 0; i < n; ++i) visit(k, f, sampler.on_triangle(a, b, c));
        }
    }
}

Coverage coverage_impl(const std::vector<Scan>& in, const InputIndex& inputs, const TriangleSet& output,
                       double eps, const CoverageOptions& o) {
    Coverage r;
    r.eps = eps;
    r.per_scan_interior.assign(in.size(), 0);
    r.per_scan_covered.assign(in.size(), 0);
    std::vector<const TriangleMesh*> meshes;
    std::size_t faces = 0;
    for (const Scan& s : in) {
        meshes.push_back(&s.mesh);
        faces += s.mesh.triangles.size();
    }
    const std::size_t total = std::min(o.max_samples, std::size_t(o.samples_per_face * double(faces)));
    sample_faces(meshes, total, o.seed, [&](std::size_t s, std::size_t, Vec3 p) {
        ++r.samples;
        if (inputs.borders.distance_within(p, Index(s), eps) <= eps) return;
        ++r.interior_samples;
        ++r.per_scan_interior[s];
        if (output.any_within(p, eps)) {
            ++r.covered;
            ++r.per_scan_covered[s];
        } else if (r.uncovered_examples.size() < kMaxExamples) {
            r.uncovered_examples.push_back(p);
        }
    });
    r.fraction = r.interior_samples ? double(r.covered) / double(r.interior_samples) : 1.0;
    return r;
}

std::vector<Index> seam_faces_impl(const TriangleMesh& out, const InputVertices& vertices) {
    std::vector<Index> seam;
    const bool provenance = out.face_scan.size() == out.triangles.size();
    for (std::size_t f = 0; f < out.triangles.size(); ++f) {
        const Triangle& t = out.triangles[f];
        auto is_face_of = [&](std::size_t s) {
            std::array<Index, 3> id{};
            for (int j = 0; j < 3; ++j) {
                const auto v = vertices.find(s, out.positions[t[j]]);
                if (!v) return false;
                id[j] = *v;
            }
            return vertices.has_face(s, id[0], id[1], id[2]);
        };
        bool original = false;
        if (provenance) {
            const Index s = out.face_scan[f];
            original = s < vertices.position.size() && is_face_of(s);
        } else {
            for (std::size_t s = 0; s < vertices.position.size() && !original; ++s) original = is_face_of(s);
        }
        if (!original) seam.push_back(Index(f));
    }
    return seam;
}

SamplePreservation samples_impl(const TriangleMesh& out, const std::vector<Scan>& in,
                                const std::vector<VertexOrigin>& origin) {
    SamplePreservation r;
    r.output_vertices = out.positions.size();
    for (const VertexOrigin& o : origin) {
        if (!o.found())
            ++r.output_new;
        else if (o.own)
            ++r.output_matching;
        else
            ++r.provenance_mismatch;
    }
    std::unordered_set<PositionKey, PositionHash> present;
    present.reserve(out.positions.size());
    for (const Vec3& p : out.positions) present.insert(PositionKey(p));
    r.per_scan_found.assign(in.size(), 0);
    for (std::size_t s = 0; s < in.size(); ++s) {
        r.input_vertices += in[s].mesh.positions.size();
        for (const Vec3& p : in[s].mesh.positions)
            if (present.count(PositionKey(p))) ++r.per_scan_found[s];
        r.input_found += r.per_scan_found[s];
    }
    return r;
}

AttributeSurvival attributes_impl(const TriangleMesh& out, const std::vector<Scan>& in,
                                  const std::vector<VertexOrigin>& origin) {
    AttributeSurvival r;
    auto add_unique = [](std::vector<std::string>& list, const std::string& s) {
        if (std::find(list.begin(), list.end(), s) == list.end()) list.push_back(s);
    };
    for (const Scan& s : in) {
        for (const PropertyArray& p : s.mesh.vertex_properties) {
            const PropertyArray* q = find_property(out.vertex_properties, p.name);
            if (!q)
                add_unique(r.missing, p.name);
            else if (q->type != p.type)
                add_unique(r.type_mismatch, p.name + ": " + std::string(scalar_type_name(p.type)) + " -> " +
                                                std::string(scalar_type_name(q->type)));
        }
    }
    // Per scan, the output property each input property maps to (looked up once, not per vertex).
    std::vector<std::vector<std::pair<const PropertyArray*, const PropertyArray*>>> pairs(in.size());
    for (std::size_t s = 0; s < in.size(); ++s)
        for (const PropertyArray& p : in[s].mesh.vertex_properties)
            if (const PropertyArray* q = find_property(out.vertex_properties, p.name))
                if (q->values.size() == out.positions.size() &&
                    p.values.size() == in[s].mesh.positions.size())
                    pairs[s].emplace_back(&p, q);
    for (std::size_t v = 0; v < origin.size(); ++v) {
        const VertexOrigin& o = origin[v];
        if (!o.found() || !o.own) continue;
        for (const auto& [p, q] : pairs[o.scan]) {
            ++r.values_compared;
            const double a = p->values[o.vertex], b = q->values[v];
            if (!(a == b || (std::isnan(a) && std::isnan(b)))) {
                ++r.values_different;
                add_unique(r.different, p->name);
            }
        }
    }
    return r;
}

/// Whether faces f and g of `out` intersect in more than the vertices they share (by index): the test
/// CGAL's self_intersections makes for adjacent faces, for the pairs it could not see as adjacent.
bool adjacent_faces_intersect(const TriangleMesh& out, const Triangle& f, const Triangle& g) {
    std::vector<Index> shared;
    for (Index a : f)
        if (std::find(g.begin(), g.end(), a) != g.end()) shared.push_back(a);
    auto P = [&](Index v) { return to_cgal(out.positions[v]); };
    auto others = [&](const Triangle& t) {
        std::vector<Index> o;
        for (Index a : t)
            if (std::find(shared.begin(), shared.end(), a) == shared.end()) o.push_back(a);
        return o;
    };
    const K::Triangle_3 tf(P(f[0]), P(f[1]), P(f[2])), tg(P(g[0]), P(g[1]), P(g[2]));
    if (shared.size() >= 3) return true;  // the same triangle twice
    if (shared.size() == 2) {
        // Only when both lie in one plane on the same side of the common edge do they overlap.
        const Index x = others(f)[0], y = others(g)[0];
        return CGAL::coplanar(P(shared[0]), P(shared[1]), P(x), P(y)) &&
               CGAL::coplanar_orientation(P(shared[0]), P(shared[1]), P(x), P(y)) == CGAL::POSITIVE;
    }
    if (shared.size() == 1) {
        const auto of = others(f), og = others(g);
        return CGAL::do_intersect(tf, K::Segment_3(P(og[0]), P(og[1]))) ||
               CGAL::do_intersect(tg, K::Segment_3(P(of[0]), P(of[1])));
    }
    return CGAL::do_intersect(tf, tg);
}

/// Faces that share no vertex index but have corners at one common position, and that do not
/// intersect when that position is taken as a shared corner (CGAL's rule for faces sharing a vertex).
bool touch_only_at_coincident_vertex(const TriangleMesh& out, const Triangle& f, const Triangle& g) {
    int by_index = 0, by_position = 0;
    Index fc = kInvalidIndex, gc = kInvalidIndex;
    for (Index a : f)
        for (Index b : g) {
            if (a == b)
                ++by_index;
            else if (out.positions[a] == out.positions[b]) {
                ++by_position;
                fc = a;
                gc = b;
            }
        }
    if (by_index != 0 || by_position != 1) return false;
    // Take g's corner to be f's: then the pair shares exactly one vertex.
    Triangle g2 = g;
    for (Index& b : g2)
        if (b == gc) b = fc;
    return !adjacent_faces_intersect(out, f, g2);
}

/// The output's faces in a tree (face ids are output face indices).
struct OutputIndex {
    TriangleSet faces;
    explicit OutputIndex(const TriangleMesh& out) {
        faces.add(out, 0);
        faces.build();
    }
};

void append_list(std::ostringstream& os, const std::vector<std::string>& list) {
    for (std::size_t i = 0; i < list.size(); ++i) os << (i ? ", " : "") << list[i];
}

}  // namespace

// ---- 1. Topology -------------------------------------------------------------------------------------

std::string to_string(const MeshCheck& c) {
    return fmt(
        "vertices=%zu faces=%zu unreferenced=%zu boundary_edges=%zu boundary_loops=%zu components=%zu "
        "non_manifold_edges=%zu non_manifold_vertices=%zu duplicate_faces=%zu degenerate_faces=%zu "
        "inconsistent_orientation_edges=%zu median_edge=%.4g",
        c.vertices, c.faces, c.unreferenced_vertices, c.boundary_edges, c.boundary_loops,
        c.connected_components, c.non_manifold_edges, c.non_manifold_vertices, c.duplicate_faces,
        c.degenerate_faces, c.inconsistent_orientation_edges, c.median_edge);
}

::testing::AssertionResult topology_ok(const TriangleMesh& out) {
    const MeshCheck c = check_mesh(out);
    if (c.is_clean()) return ::testing::AssertionSuccess() << to_string(c);
    return ::testing::AssertionFailure() << "topology defects: " << to_string(c);
}

::testing::AssertionResult orientation_ok(const TriangleMesh& out) {
    const MeshCheck c = check_mesh(out);
    if (c.inconsistent_orientation_edges == 0) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure()
           << c.inconsistent_orientation_edges
           << " edges whose two faces traverse it the same way: " << to_string(c);
}

// ---- 2. Boundary -------------------------------------------------------------------------------------

std::string BoundaryFigures::to_string() const {
    std::ostringstream os;
    os << "boundary: " << boundary_edges << " edges in " << loops << " loops (lengths";
    for (std::size_t i = 0; i < loop_lengths.size() && i < 12; ++i) os << ' ' << loop_lengths[i];
    if (loop_lengths.size() > 12) os << " ...";
    os << ')';
    return os.str();
}

BoundaryFigures boundary_figures(const TriangleMesh& mesh) {
    BoundaryFigures r;
    for (const auto& loop : boundary_loops(mesh)) {
        r.loop_lengths.push_back(loop.size());
        r.boundary_edges += loop.size();
    }
    r.loops = r.loop_lengths.size();
    std::sort(r.loop_lengths.rbegin(), r.loop_lengths.rend());
    return r;
}

::testing::AssertionResult boundary_loops_are(const TriangleMesh& out, std::size_t expected) {
    const BoundaryFigures b = boundary_figures(out);
    if (b.loops == expected) return ::testing::AssertionSuccess() << b.to_string();
    return ::testing::AssertionFailure() << "expected " << expected << " boundary loops, " << b.to_string();
}

::testing::AssertionResult no_new_boundary(const TriangleMesh& out, std::size_t expected_loops) {
    const BoundaryFigures b = boundary_figures(out);
    if (b.loops <= expected_loops) return ::testing::AssertionSuccess() << b.to_string();
    return ::testing::AssertionFailure()
           << "expected at most " << expected_loops << " boundary loops, " << b.to_string();
}

// ---- 3. Seam gaps ------------------------------------------------------------------------------------

std::string SeamGaps::to_string() const {
    std::ostringstream os;
    os << fmt(
        "seam gaps: %zu of %zu boundary edges lie over another scan's interior within eps=%.4g "
        "(total length %.4g)",
        count, boundary_edges, eps, length);
    for (std::size_t i = 0; i < gaps.size() && i < 8; ++i) {
        const SeamGap& g = gaps[i];
        os << fmt(
            "\n  face %u edge %d at (%.6g, %.6g, %.6g) over scan %u: distance %.3g, %.3g from its border",
            g.face, g.edge, g.midpoint.x, g.midpoint.y, g.midpoint.z, g.over_scan, g.distance,
            g.border_distance);
    }
    if (gaps.size() > 8) os << "\n  ...";
    return os.str();
}

SeamGaps seam_gaps(const TriangleMesh& out, const std::vector<Scan>& in, double eps) {
    const InputIndex inputs(in);
    return seam_gaps_impl(out, MeshEdges(out, false), inputs, eps);
}

::testing::AssertionResult no_seam_gaps(const TriangleMesh& out, const std::vector<Scan>& in, double eps,
                                        std::size_t allowed) {
    const SeamGaps g = seam_gaps(out, in, eps);
    if (g.count <= allowed) return ::testing::AssertionSuccess() << g.to_string();
    return ::testing::AssertionFailure() << g.to_string();
}

// ---- 4. Double layers --------------------------------------------------------------------------------

std::string DoubleLayers::to_string() const {
    std::ostringstream os;
    os << fmt(
        "double layers (eps=%.4g): %zu of %zu faces (%.3f %%), area %.4g of %.4g (%.3f %%), %zu samples", eps,
        affected_faces, faces, 100 * face_fraction, affected_area, total_area, 100 * area_fraction, samples);
    if (!affected.empty()) {
        os << "; e.g. faces";
        for (std::size_t i = 0; i < affected.size() && i < 10; ++i) os << ' ' << affected[i];
    }
    return os.str();
}

DoubleLayers double_layers(const TriangleMesh& out, double eps, const DoubleLayerOptions& options) {
    const OutputIndex index(out);
    return double_layers_impl(out, index.faces, MeshEdges(out, true), eps, options);
}

::testing::AssertionResult no_double_layers(const TriangleMesh& out, double eps, double max_face_fraction,
                                            const DoubleLayerOptions& options) {
    const DoubleLayers d = double_layers(out, eps, options);
    const bool ok = max_face_fraction > 0 ? d.face_fraction <= max_face_fraction : d.affected_faces == 0;
    if (ok) return ::testing::AssertionSuccess() << d.to_string();
    return ::testing::AssertionFailure() << d.to_string();
}

// ---- 5. Distance to the inputs -----------------------------------------------------------------------

std::string InputDistance::to_string() const {
    return fmt(
        "distance to inputs over %zu vertices (%zu are input samples): max %.4g (vertex %d), mean %.4g, "
        "%zu above eps=%.4g",
        vertices, exact_input_vertices, max, worst_vertex == kInvalidIndex ? -1 : int(worst_vertex), mean,
        above_eps, eps);
}

InputDistance max_distance_to_inputs(const TriangleMesh& out, const std::vector<Scan>& in, double eps) {
    const InputIndex inputs(in);
    const InputVertices vertices(in);
    return input_distance_impl(out, inputs, vertex_origins(out, vertices), vertices, eps);
}

::testing::AssertionResult close_to_inputs(const TriangleMesh& out, const std::vector<Scan>& in, double eps) {
    const InputDistance d = max_distance_to_inputs(out, in, eps);
    if (d.above_eps == 0) return ::testing::AssertionSuccess() << d.to_string();
    return ::testing::AssertionFailure() << d.to_string();
}

// ---- 6. Coverage -------------------------------------------------------------------------------------

std::string Coverage::to_string() const {
    std::ostringstream os;
    os << fmt(
        "coverage (eps=%.4g): %.4f %% of %zu interior input samples lie within eps of the output "
        "(%zu samples, %zu near their scan's border)",
        eps, 100 * fraction, interior_samples, samples, samples - interior_samples);
    os << "; per scan";
    for (std::size_t s = 0; s < per_scan_interior.size(); ++s)
        os << fmt(" %zu:%.3f%%", s,
                  per_scan_interior[s] ? 100.0 * double(per_scan_covered[s]) / double(per_scan_interior[s])
                                       : 100.0);
    for (std::size_t i = 0; i < uncovered_examples.size() && i < 5; ++i)
        os << fmt("\n  uncovered (%.6g, %.6g, %.6g)", uncovered_examples[i].x, uncovered_examples[i].y,
                  uncovered_examples[i].z);
    return os.str();
}

Coverage coverage(const std::vector<Scan>& in, const TriangleMesh& out, double eps,
                  const CoverageOptions& options) {
    const InputIndex inputs(in);
    const OutputIndex output(out);
    return coverage_impl(in, inputs, output.faces, eps, options);
}

::testing::AssertionResult covers_inputs(const std::vector<Scan>& in, const TriangleMesh& out, double eps,
                                         double min_fraction, const CoverageOptions& options) {
    const Coverage c = coverage(in, out, eps, options);
    if (c.fraction >= min_fraction) return ::testing::AssertionSuccess() << c.to_string();
    return ::testing::AssertionFailure()
           << "coverage below " << 100 * min_fraction << " %: " << c.to_string();
}

// ---- 7. Self-intersections ---------------------------------------------------------------------------

std::string SelfIntersections::to_string() const {
    std::ostringstream os;
    os << fmt(
        "self-intersections: %zu face pairs (%zu crossing, %zu touching only at a split vertex), %zu faces "
        "involved (%zu degenerate faces not tested)",
        pairs, crossings(), vertex_contacts, faces_involved, skipped_degenerate);
    if (!examples.empty()) {
        os << "; e.g.";
        for (std::size_t i = 0; i < examples.size() && i < 10; ++i)
            os << " (" << examples[i].first << ',' << examples[i].second << ')';
    }
    return os.str();
}

SelfIntersections self_intersections(const TriangleMesh& out) {
    using SurfaceMesh = CGAL::Surface_mesh<CPoint>;
    using FaceIndex = SurfaceMesh::Face_index;
    SelfIntersections r;
    SurfaceMesh sm;
    std::vector<SurfaceMesh::Vertex_index> vertex(out.positions.size());
    for (std::size_t v = 0; v < out.positions.size(); ++v)
        vertex[v] = sm.add_vertex(to_cgal(out.positions[v]));
    std::vector<Index> original;  // Surface_mesh face -> output face
    std::vector<bool> detached(out.triangles.size(), false);
    for (std::size_t f = 0; f < out.triangles.size(); ++f) {
        const Triangle& t = out.triangles[f];
        if (is_degenerate(out, t)) {
            ++r.skipped_degenerate;
            continue;
        }
        FaceIndex fi = sm.add_face(vertex[t[0]], vertex[t[1]], vertex[t[2]]);
        if (fi == SurfaceMesh::null_face()) {
            // Not addable to a manifold halfedge structure (non-manifold edge or vertex, or flipped
            // against a neighbour): the face gets its own corners, and pairs with its neighbours are
            // judged below by their shared vertex indices.
            detached[f] = true;
            fi = sm.add_face(sm.add_vertex(to_cgal(out.positions[t[0]])),
                             sm.add_vertex(to_cgal(out.positions[t[1]])),
                             sm.add_vertex(to_cgal(out.positions[t[2]])));
        }
        if (original.size() <= std::size_t(fi)) original.resize(std::size_t(fi) + 1, kInvalidIndex);
        original[std::size_t(fi)] = Index(f);
    }
    std::vector<std::pair<FaceIndex, FaceIndex>> pairs;
    CGAL::Polygon_mesh_processing::self_intersections(sm, std::back_inserter(pairs));
    std::vector<bool> involved(out.triangles.size(), false);
    for (const auto& [a, b] : pairs) {
        Index f = original[std::size_t(a)], g = original[std::size_t(b)];
        if (f > g) std::swap(f, g);
        if (detached[f] || detached[g]) {
            const Triangle &tf = out.triangles[f], &tg = out.triangles[g];
            bool share = false;
            for (Index x : tf) share = share || std::find(tg.begin(), tg.end(), x) != tg.end();
            if (share && !adjacent_faces_intersect(out, tf, tg)) continue;
        }
        ++r.pairs;
        if (touch_only_at_coincident_vertex(out, out.triangles[f], out.triangles[g])) ++r.vertex_contacts;
        if (r.examples.size() < kMaxIntersectionExamples) r.examples.emplace_back(f, g);
        involved[f] = involved[g] = true;
    }
    r.faces_involved = std::size_t(std::count(involved.begin(), involved.end(), true));
    std::sort(r.examples.begin(), r.examples.end());
    return r;
}

::testing::AssertionResult no_self_intersections(const TriangleMesh& out) {
    const SelfIntersections s = self_intersections(out);
    if (s.pairs == 0) return ::testing::AssertionSuccess() << s.to_string();
    return ::testing::AssertionFailure() << s.to_string();
}

// ---- 8. Seam quality and preserved samples -----------------------------------------------------------

std::vector<Index> seam_faces(const TriangleMesh& out, const std::vector<Scan>& in) {
    return seam_faces_impl(out, InputVertices(in));
}

std::string SeamAngles::to_string() const {
    std::ostringstream os;
    os << fmt("seam: %zu faces, min angle %.2f deg, %.2f %% above %.1f deg; histogram (10 deg bins)", faces,
              min_angle_deg, 100 * fraction_above, threshold_deg);
    for (std::size_t n : histogram) os << ' ' << n;
    return os.str();
}

SeamAngles seam_min_angles(const TriangleMesh& out, const std::vector<Index>& faces, double threshold_deg) {
    SeamAngles r;
    r.threshold_deg = threshold_deg;
    r.histogram.assign(6, 0);
    r.faces = faces.size();
    std::size_t above = 0;
    double lowest = kInf;
    for (Index f : faces) {
        const double a = min_angle_degrees(out, f);
        lowest = std::min(lowest, a);
        if (a > threshold_deg) ++above;
        ++r.histogram[std::min<std::size_t>(5, std::size_t(std::max(0.0, a) / 10.0))];
    }
    r.min_angle_deg = faces.empty() ? 0 : lowest;
    r.fraction_above = faces.empty() ? 1.0 : double(above) / double(faces.size());
    return r;
}

std::string SamplePreservation::to_string() const {
    std::ostringstream os;
    os << fmt(
        "samples: %zu of %zu input vertices found bit-exact in the output; of %zu output vertices, %zu are "
        "samples of their scan, %zu new (seam), %zu samples of another scan than vertex_scan says",
        input_found, input_vertices, output_vertices, output_matching, output_new, provenance_mismatch);
    os << "; found per scan";
    for (std::size_t n : per_scan_found) os << ' ' << n;
    return os.str();
}

SamplePreservation original_samples_preserved(const TriangleMesh& out, const std::vector<Scan>& in) {
    return samples_impl(out, in, vertex_origins(out, InputVertices(in)));
}

// ---- 9. Attributes -----------------------------------------------------------------------------------

std::string AttributeSurvival::to_string() const {
    std::ostringstream os;
    os << "attributes: ";
    if (ok()) os << "all input vertex properties present with their types; ";
    if (!missing.empty()) {
        os << "missing {";
        append_list(os, missing);
        os << "}; ";
    }
    if (!type_mismatch.empty()) {
        os << "type changed {";
        append_list(os, type_mismatch);
        os << "}; ";
    }
    os << values_different << " of " << values_compared << " values of preserved samples differ";
    if (!different.empty()) {
        os << " {";
        append_list(os, different);
        os << '}';
    }
    return os.str();
}

AttributeSurvival attribute_survival(const TriangleMesh& out, const std::vector<Scan>& in) {
    return attributes_impl(out, in, vertex_origins(out, InputVertices(in)));
}

::testing::AssertionResult attributes_survive(const TriangleMesh& out, const std::vector<Scan>& in) {
    const AttributeSurvival a = attribute_survival(out, in);
    if (a.ok()) return ::testing::AssertionSuccess() << a.to_string();
    return ::testing::AssertionFailure() << a.to_string();
}

// ---- 10. Distance between two meshes -----------------------------------------------------------------

std::string SymmetricDistance::to_string() const {
    auto one = [](const char* name, const OneSidedDistance& d) {
        return fmt("%s: %zu samples, mean %.4g, rms %.4g, p95 %.4g, max %.4g", name, d.samples, d.mean, d.rms,
                   d.p95, d.max);
    };
    return one("a->b", a_to_b) + "; " + one("b->a", b_to_a);
}

namespace {

OneSidedDistance one_sided(const TriangleMesh& from, const TriangleMesh& to, const DistanceOptions& o) {
    OneSidedDistance r;
    TriangleSet target;
    target.add(to, 0);
    if (target.size() == 0) return r;
    target.build();
    const double start = 0.5 * median_edge_length(to);
    std::vector<double> d;
    d.reserve(o.samples + o.samples / 8);
    sample_faces({&from}, o.samples, o.seed, [&](std::size_t, std::size_t, Vec3 p) {
        const auto nearest = target.nearest(p, start);
        d.push_back(nearest.found() ? nearest.distance : kInf);
    });
    r.samples = d.size();
    if (d.empty()) return r;
    double sum = 0, sum2 = 0;
    for (double x : d) {
        sum += x;
        sum2 += x * x;
        r.max = std::max(r.max, x);
    }
    r.mean = sum / double(d.size());
    r.rms = std::sqrt(sum2 / double(d.size()));
    auto at = d.begin() + std::ptrdiff_t(std::min(d.size() - 1, std::size_t(0.95 * double(d.size()))));
    std::nth_element(d.begin(), at, d.end());
    r.p95 = *at;
    return r;
}

}  // namespace

SymmetricDistance symmetric_distance(const TriangleMesh& a, const TriangleMesh& b,
                                     const DistanceOptions& options) {
    SymmetricDistance r;
    r.a_to_b = one_sided(a, b, options);
    DistanceOptions back = options;
    back.seed = options.seed + 1;
    r.b_to_a = one_sided(b, a, back);
    return r;
}

// ---- 11. Everything at once --------------------------------------------------------------------------

std::string ZipperChecks::to_string() const {
    std::ostringstream os;
    os << "zipper checks, eps=" << eps << '\n'
       << "  mesh: " << meshzipper::test::to_string(mesh) << '\n'
       << "  " << boundary.to_string() << '\n'
       << "  " << gaps.to_string() << '\n'
       << "  " << layers.to_string() << '\n'
       << "  " << input_distance.to_string() << '\n'
       << "  " << cover.to_string() << '\n'
       << "  " << intersections.to_string() << '\n'
       << "  " << angles.to_string() << '\n'
       << "  " << samples.to_string() << '\n'
       << "  " << attributes.to_string() << '\n'
       << "  seconds (cpu/wall):";
    double cpu = 0, wall = 0;
    for (const Time& t : times) {
        os << fmt(" %s %.2f/%.2f", t.check.c_str(), t.cpu, t.wall);
        cpu += t.cpu;
        wall += t.wall;
    }
    os << fmt(" (total %.2f/%.2f)", cpu, wall);
    return os.str();
}

ZipperChecks run_all_checks(const TriangleMesh& out, const std::vector<Scan>& in, double eps,
                            const CheckOptions& options) {
    ZipperChecks r;
    r.eps = eps;
    auto timed = [&r](const char* name, const auto& run) {
        const Stopwatch watch;
        run();
        r.times.push_back({name, watch.wall(), watch.cpu()});
    };
    timed("topology", [&] {
        r.mesh = check_mesh(out);
        r.boundary = boundary_figures(out);
    });
    std::unique_ptr<InputIndex> inputs;
    std::unique_ptr<OutputIndex> output;
    std::unique_ptr<MeshEdges> edges;
    std::unique_ptr<InputVertices> vertices;
    std::vector<VertexOrigin> origin;
    timed("build", [&] {
        inputs = std::make_unique<InputIndex>(in);
        output = std::make_unique<OutputIndex>(out);
        edges = std::make_unique<MeshEdges>(out, true);
        vertices = std::make_unique<InputVertices>(in);
        origin = vertex_origins(out, *vertices);
    });
    timed("seam_gaps", [&] { r.gaps = seam_gaps_impl(out, *edges, *inputs, eps); });
    timed("double_layers",
          [&] { r.layers = double_layers_impl(out, output->faces, *edges, eps, options.double_layers); });
    timed("distance", [&] { r.input_distance = input_distance_impl(out, *inputs, origin, *vertices, eps); });
    timed("coverage", [&] { r.cover = coverage_impl(in, *inputs, output->faces, eps, options.coverage); });
    timed("self_intersections", [&] { r.intersections = self_intersections(out); });
    timed("seam", [&] {
        r.seam = seam_faces_impl(out, *vertices);
        r.angles = seam_min_angles(out, r.seam, options.seam_angle_threshold_deg);
    });
    timed("samples", [&] {
        r.samples = samples_impl(out, in, origin);
        r.attributes = attributes_impl(out, in, origin);
    });
    return r;
}

::testing::AssertionResult zipper_output_ok(const ZipperChecks& c, const Expectations& e) {
    std::vector<std::string> failed;
    if (e.topology && !c.mesh.is_clean())
        failed.push_back("topology (non-manifold, duplicate or degenerate)");
    if (e.oriented && c.mesh.inconsistent_orientation_edges > 0) failed.push_back("orientation");
    if (c.gaps.count > e.max_seam_gaps)
        failed.push_back(fmt("seam gaps %zu > %zu", c.gaps.count, e.max_seam_gaps));
    if (e.max_double_layer_fraction > 0 ? c.layers.face_fraction > e.max_double_layer_fraction
                                        : c.layers.affected_faces > 0)
        failed.push_back(fmt("double layers %.4f %% of faces > %.4f %%", 100 * c.layers.face_fraction,
                             100 * e.max_double_layer_fraction));
    if (c.input_distance.above_eps > e.max_far_vertices)
        failed.push_back(fmt("%zu vertices farther than eps from the inputs", c.input_distance.above_eps));
    if (c.cover.fraction < e.min_coverage)
        failed.push_back(fmt("coverage %.4f %% < %.4f %%", 100 * c.cover.fraction, 100 * e.min_coverage));
    if (c.intersections.pairs > e.max_self_intersections)
        failed.push_back(fmt("%zu self-intersecting pairs", c.intersections.pairs));
    if (e.min_seam_fraction_above > 0 && c.angles.fraction_above < e.min_seam_fraction_above)
        failed.push_back(fmt("seam faces above %.0f deg: %.2f %% < %.2f %%", c.angles.threshold_deg,
                             100 * c.angles.fraction_above, 100 * e.min_seam_fraction_above));
    if (e.attributes && !c.attributes.ok()) failed.push_back("attributes");
    if (c.samples.provenance_mismatch > e.max_provenance_mismatch)
        failed.push_back(fmt("%zu vertices with the wrong vertex_scan", c.samples.provenance_mismatch));
    if (failed.empty()) return ::testing::AssertionSuccess() << c.to_string();
    std::ostringstream os;
    os << "failed: ";
    append_list(os, failed);
    os << '\n' << c.to_string();
    return ::testing::AssertionFailure() << os.str();
}

void record(const std::string& key, double value) {
    ::testing::Test::RecordProperty(key, std::to_string(value));
    std::cout << "[ figure   ] " << key << " = " << value << '\n';
}

}  // namespace meshzipper::test
