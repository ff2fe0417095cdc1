#include "cleaning/repair.h"

#include "cleaning/patches.h"
#include "core/geometry.h"
#include "erosion/erosion.h"
#include "spatial/face_index.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <numeric>
#include <optional>
#include <unordered_map>
#include <unordered_set>

namespace meshzipper::zip {

namespace {

/// The fans of vertex v: its alive faces grouped by the edges at v they share.
std::vector<std::vector<Index>> fans_of(const ZipMesh& mesh, Index v) {
    // A vertex has a handful of faces: small vectors and linear searches beat hashing here (this runs
    // for every vertex of the mesh, see split_nonmanifold_vertices).
    std::vector<Index> faces;
    mesh.for_each_face_of_vertex(v, [&](Index f) { faces.push_back(f); });
    std::vector<std::size_t> parent(faces.size());
    std::iota(parent.begin(), parent.end(), 0);
    const auto find = [&](std::size_t x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    };
    std::vector<std::pair<Index, std::size_t>> first_with;  // other vertex -> a face holding edge (v, other)
    first_with.reserve(2 * faces.size());
    for (std::size_t i = 0; i < faces.size(); ++i)
        for (Index x : mesh.triangles[faces[i]]) {
            if (x == v) continue;
            const auto it = std::find_if(first_with.begin(), first_with.end(),
                                         [x](const auto& e) { return e.first == x; });
            if (it == first_with.end())
                first_with.emplace_back(x, i);
            else
                parent[find(i)] = find(it->second);
        }
    std::vector<std::vector<Index>> fans;
    std::vector<std::size_t> root_of_fan;
    for (std::size_t i = 0; i < faces.size(); ++i) {
        const std::size_t r = find(i);
        const auto it = std::find(root_of_fan.begin(), root_of_fan.end(), r);
        if (it == root_of_fan.end()) {
            root_of_fan.push_back(r);
            fans.push_back({faces[i]});
        } else {
            fans[static_cast<std::size_t>(it - root_of_fan.begin())].push_back(faces[i]);
        }
    }
    std::sort(fans.begin(), fans.end(), [](const auto& a, const auto& b) {
        return a.size() != b.size() ? a.size() > b.size() : a.front() < b.front();
    });
    return fans;
}

/// Whether v's alive faces form at most one fan: the answer for nearly every vertex, told with the
/// grouping of fans_of on small local arrays, without allocating. False (fans_of decides) also when v
/// has too many faces for the arrays.
bool has_at_most_one_fan(const ZipMesh& mesh, Index v) {
    constexpr std::size_t kMaxFaces = 32;
    // Left uninitialised: every entry is written before it is read, and clearing them would cost as
    // much as the rest for the six faces of most vertices.
    // (Plain arrays: std::pair's constructor would clear them.)
    std::uint8_t parent[kMaxFaces];
    Index edge_corner[2 * kMaxFaces];             // the other end of an edge at v met so far
    std::uint8_t edge_first_face[2 * kMaxFaces];  // and the first face met that holds it
    std::size_t faces = 0, edges = 0;
    const auto find = [&](std::uint8_t x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    };
    for (Index f : mesh.vertex_faces[v]) {
        if (!mesh.face_alive[f]) continue;
        if (faces == kMaxFaces) return false;
        const auto i = static_cast<std::uint8_t>(faces++);
        parent[i] = i;
        for (Index x : mesh.triangles[f]) {
            if (x == v) continue;
            std::size_t k = 0;
            while (k < edges && edge_corner[k] != x) ++k;
            if (k == edges) {
                edge_corner[edges] = x;
                edge_first_face[edges++] = i;
            } else {
                parent[find(i)] = find(edge_first_face[k]);
            }
        }
    }
    std::size_t roots = 0;
    for (std::size_t i = 0; i < faces; ++i) roots += find(static_cast<std::uint8_t>(i)) == i;
    return roots <= 1;
}

void replace_vertex(ZipMesh& mesh, const std::vector<Index>& faces, Index from, Index to) {
    for (Index f : faces) {
        Triangle t = mesh.triangles[f];
        for (Index& c : t)
            if (c == from) c = to;
        const Index scan = mesh.face_scan[f];
        const bool seam = mesh.face_seam[f] != 0;
        mesh.remove_face(f);
        mesh.add_face(t, scan, seam);
    }
}

}  // namespace

void fix_vertices(ZipMesh& mesh, std::size_t max_removable, SeamRepairReport& report) {
    const auto n = static_cast<Index>(mesh.vertex_count());
    // Only a vertex whose faces changed since it was last found with one fan can have several
    // (ZipMesh::fans_changed): of the n vertices there are now, those are visited in ascending
    // order, and the others skipped, as a look at them would leave them alone. A fix changes the
    // faces of v and of the vertices around it: those above v are visited when the walk gets there;
    // v, those below it and the new copies stay flagged for the next pass.
    //
    // Each list of faces is somewhere on the heap: asked for a few flagged vertices ahead (and, half
    // as far ahead, the first and last faces of the lists that came), they arrive while the fans
    // before them are grouped. (The vertices a fix flags on the way are not asked for: few.)
    constexpr std::size_t kPrefetchAhead = 16;
    thread_local std::vector<Index> flagged;  // kept between calls: its pages stay mapped
    flagged.clear();
    for (Index v = 0; v < n; ++v)
        if (mesh.fans_changed[v]) flagged.push_back(v);
    std::size_t next = 0;  // flagged[next]: the first flagged at the start above the vertex visited
    for (Index v = 0; v < n; ++v) {
        if (!mesh.fans_changed[v]) continue;
        mesh.fans_changed[v] = 0;
        while (next < flagged.size() && flagged[next] <= v) ++next;
        if (next + kPrefetchAhead < flagged.size()) {
            __builtin_prefetch(mesh.vertex_faces[flagged[next + kPrefetchAhead]].data());
            const FaceList& nearer = mesh.vertex_faces[flagged[next + kPrefetchAhead / 2]];
            if (!nearer.empty()) {
                __builtin_prefetch(&mesh.triangles[nearer.front()]);
                __builtin_prefetch(&mesh.triangles[nearer.back()]);
            }
        }
        if (mesh.vertex_faces[v].size() < 2 || has_at_most_one_fan(mesh, v)) continue;
        const std::vector<std::vector<Index>> fans = fans_of(mesh, v);
        for (std::size_t k = 1; k < fans.size(); ++k) {
            const bool all_seam =
                std::all_of(fans[k].begin(), fans[k].end(), [&](Index f) { return mesh.face_seam[f]; });
            if (all_seam && fans[k].size() <= max_removable) {
                for (Index f : fans[k]) mesh.remove_face(f);
                ++report.fans_removed;
            } else {
                const std::pair<Index, double> same[1] = {{v, 1.0}};
                const Index w = mesh.add_vertex(mesh.positions[v], mesh.vertex_scan[v], same);
                mesh.vertex_original[w] = mesh.vertex_original[v];
                replace_vertex(mesh, fans[k], v, w);
                ++report.vertices_split;
            }
        }
    }
}

namespace {

bool touches_seam(const ZipMesh& mesh, const std::vector<Index>& loop) {
    for (Index v : loop) {
        if (!mesh.vertex_original[v]) return true;
        bool seam = false;
        mesh.for_each_face_of_vertex(v, [&](Index f) { seam |= mesh.face_seam[f] != 0; });
        if (seam) return true;
    }
    return false;
}

/// Whether every edge of the loop is still a border edge.
bool still_open(const ZipMesh& mesh, const std::vector<Index>& loop) {
    for (std::size_t i = 0; i < loop.size(); ++i)
        if (!mesh.is_border_edge(loop[i], loop[(i + 1) % loop.size()])) return false;
    return true;
}

/// The index of the first flag equal to `value`, or flags.size().
std::size_t first_with(const std::vector<std::uint8_t>& flags, std::uint8_t value) {
    const void* const found = std::memchr(flags.data(), value, flags.size());
    return found ? static_cast<std::size_t>(static_cast<const std::uint8_t*>(found) - flags.data())
                 : flags.size();
}

/// The boundary loops of at most `max_edges` edges that pass the seam band, each in the direction the faces
/// traverse their border edges. A pinch vertex (where two fans meet) is on one loop per gap between its fans;
/// the loop through it follows next_on_border.
std::vector<std::vector<Index>> border_loops(const ZipMesh& mesh, std::size_t max_edges) {
    // Only loops that touch the seam are wanted (touches_seam): such a loop has a corner with a seam
    // face, so the walks start from the border edges of the faces with a corner in the seam band.
    // Edge (a, b) is a border edge when b is a corner of one alive face of a only. Every face of a
    // band vertex is such a face: the band vertices' fans are gathered from the passes over the face
    // arrays in face order that find those faces (reading each fan through its list of faces costs a
    // cache miss or more per face, several times the passes). An edge of such a face with no end in
    // the band (one in ten) is asked of the mesh. The buffers are kept between calls (this runs four
    // times or more per merge), so that their pages are not faulted in again.
    // A vertex's place, bits: in the band; and, among those, a corner of a face with a corner twice
    // (next_on_border decides there).
    constexpr std::uint8_t kOutside = 0, kInBand = 1, kDegenerateFace = 2;
    const std::size_t vertex_count = mesh.vertex_count(), face_count = mesh.face_count();
    thread_local std::vector<std::uint8_t> place_of_vertex;
    thread_local std::vector<Index> band_faces, fan_begin, fan_corners;
    place_of_vertex.assign(vertex_count, kOutside);
    // (Through plain pointers: a byte stored through the vectors could be their own pointers for all
    // the compiler knows, which it would reload after every store.)
    std::uint8_t* const place = place_of_vertex.data();
    const std::uint8_t* const alive = mesh.face_alive.data();
    const Triangle* const triangles = mesh.triangles.data();
    // Seam faces are made by the stages (ZipMesh::add_face appends them), and so are the vertices made
    // here: the scans' faces and samples before them, most of the mesh, are skipped by memchr.
    const std::uint8_t* const seam = mesh.face_seam.data();
    for (std::size_t f = first_with(mesh.face_seam, 1); f < face_count; ++f)
        if (alive[f] && seam[f])
            for (Index v : triangles[f]) place[v] = kInBand;
    const std::uint8_t* const original = mesh.vertex_original.data();
    for (std::size_t v = first_with(mesh.vertex_original, 0); v < vertex_count; ++v)
        if (!original[v]) place[v] = kInBand;
    // The faces with a band corner, in face order: the border edges among theirs start the walks.
    // With them, the fans of the band vertices: each one's faces' other corners, contiguous per
    // vertex (fan_begin[v] is where v's end after the fill; v's begin is fan_begin[v - 1]).
    fan_begin.assign(vertex_count + 1, 0);
    Index* const begin = fan_begin.data();
    band_faces.clear();
    for (Index f = 0; f < face_count; ++f) {
        const Triangle& t = triangles[f];
        if (!alive[f] || !((place[t[0]] | place[t[1]] | place[t[2]]) & kInBand)) continue;
        band_faces.push_back(f);
        for (int j = 0; j < 3; ++j)
            if (place[t[j]] & kInBand) begin[t[j] + 1] += (t[(j + 1) % 3] != t[j]) + (t[(j + 2) % 3] != t[j]);
    }
    for (std::size_t v = 0; v < vertex_count; ++v) begin[v + 1] += begin[v];
    fan_corners.resize(begin[vertex_count]);
    Index* const corners = fan_corners.data();
    for (Index f : band_faces) {
        const Triangle& t = triangles[f];
        const bool degenerate = t[0] == t[1] || t[1] == t[2] || t[0] == t[2];
        for (int j = 0; j < 3; ++j) {
            const Index v = t[j];
            if (!(place[v] & kInBand)) continue;
            if (degenerate) place[v] |= kDegenerateFace;
            for (int k = 1; k < 3; ++k)
                if (const Index x = t[(j + k) % 3]; x != v) corners[begin[v]++] = x;
        }
    }
    // Edge (a, b) is a border edge when b is once in a's corners. Most of a's are twice (a is inside
    // the surface): told for each vertex once, with a count per corner (at most 2) on a zeroed array
    // (few cache lines: a vertex's neighbours have nearby numbers), only those with a corner met
    // once are searched for b. (A search per edge costs a mispredicted exit and two dependent loads.)
    thread_local std::vector<std::uint8_t> corner_met, single_corner;
    constexpr std::uint8_t kUnknown = 0, kNone = 1, kSome = 2;
    corner_met.assign(vertex_count, 0);
    single_corner.assign(vertex_count, kUnknown);
    std::uint8_t* const met = corner_met.data();
    std::uint8_t* const single = single_corner.data();
    const auto border_in_fan = [&](Index a, Index b) {
        const Index *const first = corners + (a == 0 ? 0 : begin[a - 1]), *const last = corners + begin[a];
        if (single[a] == kUnknown) {
            for (const Index* c = first; c != last; ++c) met[*c] += met[*c] < 2;
            bool some = false;
            for (const Index* c = first; c != last; ++c) some |= met[*c] == 1;
            for (const Index* c = first; c != last; ++c) met[*c] = 0;
            single[a] = some ? kSome : kNone;
        }
        return single[a] == kSome && std::count(first, last, b) == 1;
    };
    // b is as many times among a's corners as a among b's (both count the faces holding a and b):
    // the edge is asked of whichever end is in the band.
    const auto is_border_edge = [&](Index a, Index b) {
        if (place[a] & kInBand) return border_in_fan(a, b);
        if (place[b] & kInBand) return border_in_fan(b, a);
        std::size_t times = 0;  // b among a's faces' corners (a face is in a's list once per corner a)
        mesh.for_each_face_of_vertex(a, [&](Index g) {
            const Triangle& u = triangles[g];
            times += (u[0] == b) + (u[1] == b) + (u[2] == b);
        });
        return times == 1;
    };
    // The fans asked of the mesh are asked for ahead: the list of the first end of an edge with no
    // end in the band kPrefetchAhead faces ahead, its faces half as far ahead.
    constexpr std::size_t kPrefetchAhead = 16;
    const auto for_each_edge_off_band = [&](Index f, auto&& fn) {
        const Triangle& t = triangles[f];
        for (int j = 0; j < 3; ++j)
            if (!((place[t[j]] | place[t[(j + 1) % 3]]) & kInBand)) fn(t[j]);
    };
    std::vector<std::pair<Index, Index>> starts;
    for (std::size_t i = 0; i < band_faces.size(); ++i) {
        if (i + kPrefetchAhead < band_faces.size())
            for_each_edge_off_band(band_faces[i + kPrefetchAhead],
                                   [&](Index a) { __builtin_prefetch(&mesh.vertex_faces[a]); });
        if (i + kPrefetchAhead / 2 < band_faces.size())
            for_each_edge_off_band(band_faces[i + kPrefetchAhead / 2], [&](Index a) {
                const auto& faces = mesh.vertex_faces[a];
                __builtin_prefetch(faces.data());
                if (!faces.empty()) __builtin_prefetch(&triangles[faces.front()]);
            });
        const Triangle& t = triangles[band_faces[i]];
        for (int j = 0; j < 3; ++j)
            if (is_border_edge(t[j], t[(j + 1) % 3])) starts.emplace_back(t[j], t[(j + 1) % 3]);
    }
    // next_on_border told from the corners gathered, where v has them and no face with a corner twice:
    // then they are (after v, before v) per face, and w is on one face of v when it is once among them.
    // A pinch (two border edges leave v) is left to next_on_border, which turns about v's normal.
    const auto next_after = [&](Index v, Index prev) {
        if (place[v] != kInBand) return next_on_border(mesh, v, prev);
        const Index *const first = corners + (v == 0 ? 0 : begin[v - 1]), *const last = corners + begin[v];
        Index out = kInvalidIndex;
        for (const Index* c = first; c < last; c += 2)
            if (std::count(first, last, *c) == 1) {
                if (out != kInvalidIndex) return next_on_border(mesh, v, prev);
                out = *c;
            }
        return out;
    };
    // The border edges walked: one leaves most vertices, kept per vertex; the others (pinches) in a
    // set. Only asked whether they hold an edge: their order is no matter.
    thread_local std::vector<Index> walked_from;
    walked_from.assign(vertex_count, kInvalidIndex);
    std::unordered_set<std::uint64_t> walked_at_pinches;
    // The walks along a long border (one that passes the band, such as a scan's outer border) start
    // from several of its edges and go over the same vertices again: the answer of next_after is
    // kept per vertex with the vertex it came from (the first asked), and asked again only from
    // another (at a pinch). The mesh does not change here, so the answer is the same.
    thread_local std::vector<Index> asked_from, answer_at;
    asked_from.assign(vertex_count, kInvalidIndex);
    if (answer_at.size() < vertex_count) answer_at.resize(vertex_count);  // read only where asked
    const auto next_in_walk = [&](Index v, Index prev) {
        if (asked_from[v] == prev) return answer_at[v];
        const Index next = next_after(v, prev);
        if (asked_from[v] == kInvalidIndex) {
            asked_from[v] = prev;
            answer_at[v] = next;
        }
        return next;
    };
    const auto newly_walked = [&](Index a, Index b) {  // marks a -> b walked; whether it was not
        Index& first = walked_from[a];
        if (first == kInvalidIndex) {
            first = b;
            return true;
        }
        return first != b && walked_at_pinches.insert((static_cast<std::uint64_t>(a) << 32) | b).second;
    };
    std::vector<std::vector<Index>> loops;
    for (const auto& [a, b] : starts) {
        if (!newly_walked(a, b)) continue;
        std::vector<Index> loop{a};
        bool ok = true;
        for (Index prev = a, v = b; v != a;) {
            // The loop holds at most max_edges + 1 vertices: a vertex met again is searched for in it.
            if (loop.size() > max_edges || std::find(loop.begin(), loop.end(), v) != loop.end()) {
                ok = false;
                break;
            }
            loop.push_back(v);
            const Index next = next_in_walk(v, prev);
            if (next == kInvalidIndex) {
                ok = false;
                break;
            }
            newly_walked(v, next);
            prev = v;
            v = next;
        }
        if (ok && loop.size() >= 3) loops.push_back(std::move(loop));
    }
    return loops;
}

/// Merges vertex `from` into `to` (an edge collapse along the border when they share a face), when
/// that keeps the mesh edge-manifold, consistently oriented, free of duplicate faces, and turns no
/// face over. Faces that held both vertices vanish with the merge.
bool weld(ZipMesh& mesh, Index from, Index to) {
    std::vector<Index> moved, kept;
    mesh.for_each_face_of_vertex(from, [&](Index f) { moved.push_back(f); });
    mesh.for_each_face_of_vertex(to, [&](Index f) {
        if (std::find(moved.begin(), moved.end(), f) == moved.end()) kept.push_back(f);
    });
    std::vector<Triangle> made;
    std::vector<Index> made_from;
    for (Index f : moved) {
        Triangle t = mesh.triangles[f];
        if (t[0] == to || t[1] == to || t[2] == to) continue;  // collapses to nothing
        const Vec3 n_before = mesh.face_normal(f);
        for (Index& c : t)
            if (c == from) c = to;
        const Vec3 a = mesh.positions[t[0]], b = mesh.positions[t[1]], c = mesh.positions[t[2]];
        if (is_sliver(mesh, t) || dot(n_before, normalized(cross(b - a, c - a))) <= 0) return false;
        made.push_back(t);
        made_from.push_back(f);
    }
    // Every edge at `to` afterwards: at most two faces, traversing it in opposite directions. A fan
    // has a handful of edges: a flat list, searched.
    struct EdgeAtTo {
        Index other;
        int leaving = 0, entering = 0;  ///< faces traversing to -> other, other -> to
    };
    std::vector<EdgeAtTo> at_to;
    const auto edge_to = [&](Index other) -> EdgeAtTo& {
        for (EdgeAtTo& e : at_to)
            if (e.other == other) return e;
        return at_to.emplace_back(EdgeAtTo{other});
    };
    const auto count = [&](const Triangle& t) {
        for (int j = 0; j < 3; ++j) {
            if (t[j] == to) ++edge_to(t[(j + 1) % 3]).leaving;
            if (t[(j + 1) % 3] == to) ++edge_to(t[j]).entering;
        }
    };
    for (Index f : kept) count(mesh.triangles[f]);
    for (const Triangle& t : made) count(t);
    for (const EdgeAtTo& e : at_to)
        if (e.leaving > 1 || e.entering > 1) return false;
    // No face twice.
    const auto same = [](Triangle x, Triangle y) {
        std::sort(x.begin(), x.end());
        std::sort(y.begin(), y.end());
        return x == y;
    };
    for (std::size_t i = 0; i < made.size(); ++i) {
        for (Index f : kept)
            if (same(made[i], mesh.triangles[f])) return false;
        for (std::size_t j = 0; j < i; ++j)
            if (same(made[i], made[j])) return false;
    }
    // Nor may a moved face pass through the surface around (the weld moves it by a rounding, but at a
    // seam where the sheets cross, that can be enough).
    std::vector<Index> around = faces_around(mesh, {from, to}, 3);
    std::erase_if(around, [&](Index f) { return std::find(moved.begin(), moved.end(), f) != moved.end(); });
    if (crosses_any(mesh, made, around)) return false;
    for (Index f : moved) mesh.remove_face(f);
    for (std::size_t i = 0; i < made.size(); ++i)
        mesh.add_face(made[i], mesh.face_scan[made_from[i]], mesh.face_seam[made_from[i]] != 0);
    return true;
}

/// Items of a grid (cells of grid_cell) listed by cell: a list sorted by cell (x, then y, then z),
/// each cell's items in the order they were added. Not a hash map of lists: it allocates once, and
/// the three cells along z around a cell are one run of it, found by one search.
template <class Item>
class SortedCells {
public:
    void add(const GridCell& cell, Item item) { entries_.push_back({cell, item}); }
    /// After the last add (a stable sort keeps each cell's items in the order they came).
    void sort() {
        std::stable_sort(entries_.begin(), entries_.end(),
                         [](const Entry& a, const Entry& b) { return before(a.cell, b.cell); });
    }
    /// fn(item) for the items of the 27 cells around c (c's included), cell by cell in the order of
    /// the list, as the loops over dx, dy and dz from -1 to 1 would visit them.
    template <class Fn>
    void for_each_around(const GridCell& c, Fn&& fn) const {
        for (long long dx = -1; dx <= 1; ++dx)
            for (long long dy = -1; dy <= 1; ++dy) {
                const GridCell first{c.x + dx, c.y + dy, c.z - 1};
                auto it =
                    std::lower_bound(entries_.begin(), entries_.end(), first,
                                     [](const Entry& e, const GridCell& k) { return before(e.cell, k); });
                for (; it != entries_.end() && it->cell.x == first.x && it->cell.y == first.y &&
                       it->cell.z <= c.z + 1;
                     ++it)
                    fn(it->item);
            }
    }

private:
    struct Entry {
        GridCell cell;
        Item item;
    };
    static bool before(const GridCell& a, const GridCell& b) {
        return a.x != b.x ? a.x < b.x : (a.y != b.y ? a.y < b.y : a.z < b.z);
    }
    std::vector<Entry> entries_;
};

/// Border vertices made by clipping that lie within `tolerance` of another border vertex: where the
/// projected border met itself or B's border at one point, clipping can leave two vertices a rounding
/// apart with a crack between them that no triangulation fills without slivers (and often none at
/// all, since the crack's diagonal already exists). Welding them closes the crack. Only a vertex made
/// here (not an input sample) is ever merged away; two input samples are left alone.
std::size_t weld_border_vertices(ZipMesh& mesh, double tolerance) {
    if (!(tolerance > 0)) return 0;
    // Whether a vertex is on a border (ZipMesh::is_border_vertex), asked of most vertices near the
    // made ones two or three times (the made, the grid, the welds): kept per vertex until a weld
    // changes the faces around it.
    constexpr std::int8_t kNotAsked = -1;
    std::vector<std::int8_t> on_border(mesh.vertex_count(), kNotAsked);
    const auto is_border = [&](Index v) {
        if (on_border[v] == kNotAsked) on_border[v] = mesh.is_border_vertex(v);
        return on_border[v] == 1;
    };
    // A weld removes faces of `from` and adds faces with `to` in from's place: the vertices whose faces
    // change are corners of faces listed at the two (the removed ones stay listed, dead).
    const auto forget_around = [&](Index from, Index to) {
        for (Index x : {from, to})
            for (Index f : mesh.vertex_faces[x])
                for (Index c : mesh.triangles[f]) on_border[c] = kNotAsked;
    };
    // A hash grid of cell `tolerance`: neighbours are in the 27 cells around. Only made vertices are
    // merged away, so only the cells around a made border vertex are ever looked up: the grid lists
    // the border vertices that lie, on each axis, in a slab of cells one of those spans (most
    // vertices are told apart by three bits; the border test of every vertex's fan would cost more,
    // and so would a hash set of the cells around the made vertices, 27 per vertex).
    const auto cell_of = [&](Vec3 p) { return grid_cell(p, tolerance); };
    std::vector<Index> made;
    std::vector<GridCell> made_cells;
    // (ZipMesh::add_vertex appends the made vertices: the samples before the first are skipped.)
    for (auto v = static_cast<Index>(first_with(mesh.vertex_original, 0)); v < mesh.vertex_count(); ++v)
        if (!mesh.vertex_original[v] && is_border(v)) {
            made.push_back(v);
            made_cells.push_back(cell_of(mesh.positions[v]));
        }
    if (made.empty()) return 0;
    const auto coordinate = [](const GridCell& c, int axis) {
        return axis == 0 ? c.x : (axis == 1 ? c.y : c.z);
    };
    std::array<long long, 3> lo{}, hi{};
    for (int axis = 0; axis < 3; ++axis) {
        lo[axis] = std::numeric_limits<long long>::max();
        hi[axis] = std::numeric_limits<long long>::min();
    }
    for (const GridCell& c : made_cells)
        for (int axis = 0; axis < 3; ++axis) {
            lo[axis] = std::min(lo[axis], coordinate(c, axis) - 1);
            hi[axis] = std::max(hi[axis], coordinate(c, axis) + 1);
        }
    constexpr long long kMaxSlabs = 1 << 24;
    std::array<std::vector<bool>, 3> in_slab;
    for (int axis = 0; axis < 3; ++axis)
        if (hi[axis] - lo[axis] < kMaxSlabs)
            in_slab[axis].assign(static_cast<std::size_t>(hi[axis] - lo[axis] + 1), false);
    for (const GridCell& c : made_cells)
        for (int axis = 0; axis < 3; ++axis)
            if (!in_slab[axis].empty())
                for (long long d = -1; d <= 1; ++d)
                    in_slab[axis][static_cast<std::size_t>(coordinate(c, axis) + d - lo[axis])] = true;
    // A vertex's cell coordinate on one axis, as grid_cell gives it, and whether it lies in a slab:
    // most vertices fail on the first axis, and their other two coordinates are not worked out.
    const auto in_slab_at = [&](int axis, long long k) {
        return k >= lo[axis] && k <= hi[axis] &&
               (in_slab[axis].empty() || in_slab[axis][static_cast<std::size_t>(k - lo[axis])]);
    };
    const auto cell_coordinate = [&](double x) { return static_cast<long long>(std::floor(x / tolerance)); };
    // The grid: its vertices by cell, each cell's in vertex order.
    SortedCells<Index> grid;
    for (Index v = 0; v < mesh.vertex_count(); ++v) {
        const Vec3 p = mesh.positions[v];
        const long long x = cell_coordinate(p.x);
        if (!in_slab_at(0, x)) continue;
        const long long y = cell_coordinate(p.y);
        if (!in_slab_at(1, y)) continue;
        const long long z = cell_coordinate(p.z);
        if (!in_slab_at(2, z) || !is_border(v)) continue;
        grid.add(GridCell{x, y, z}, v);
    }
    grid.sort();
    std::size_t welded = 0;
    for (Index v : made) {
        if (mesh.vertex_original[v] || !is_border(v)) continue;
        const GridCell c = cell_of(mesh.positions[v]);
        Index best = kInvalidIndex;
        double best_d = tolerance;
        grid.for_each_around(c, [&](Index w) {
            if (w == v || !is_border(w)) return;
            // Two made vertices: the lower index stays, so the result does not depend on the order
            // of the visit.
            if (!mesh.vertex_original[w] && w > v) return;
            const double d = distance(mesh.positions[v], mesh.positions[w]);
            if (d < best_d) {
                best_d = d;
                best = w;
            }
        });
        if (best != kInvalidIndex && weld(mesh, v, best)) {
            forget_around(v, best);
            ++welded;
        }
    }
    return welded;
}

// ---- Joining borders that run side by side ------------------------------------------------------
//
// Erosion can leave two scans' borders running side by side a fraction of ε apart with nothing
// between them: each scan's faces there projected on the other only up to its border, so neither was
// removed and neither overlaps the other, and clipping, which zips a border into the interior of the
// other scan, has nothing to cut. Turk & Levoy (1994) join such borders with a strip of triangles
// between the two polylines; so does join_parallel_borders, with new faces only (no sample moves).

// A border vertex is matched to a border edge of another scan that runs against it (the cosine of the
// angle between their directions below -kMinOpposite), faces like it (normals' cosine above
// kMinFacing) and lies on its open side (the sideways part of the gap at least kMinSideways of it),
// and it to the vertex. Consecutive matches move back along the other border by at most
// kMaxMatchStep edges; runs shorter than kMinJoinedVertices are left alone (a single vertex near a
// border is a corner, not two borders side by side), and so are pieces of fewer than kMinStripFaces.
constexpr double kMinOpposite = 0.5, kMinFacing = 0.5, kMinSideways = 0.25;
constexpr std::size_t kMaxMatchStep = 4, kMinJoinedVertices = 3, kMinStripFaces = 2;

/// A border edge as the face on its left traverses it.
struct BorderEdge {
    Index from = kInvalidIndex, to = kInvalidIndex, face = kInvalidIndex;
};

/// Where a border vertex finds the border of another scan across the gap.
struct BorderMatch {
    std::size_t edge = 0;  ///< index into the border edges
    double gap = 0;
};

/// The directed border edges of the alive faces, by their first vertex: edge v -> w of a face of v's
/// fan is a border edge when w is a corner of no other face of that fan (each fan is read once, not
/// once per edge).
std::vector<BorderEdge> directed_border_edges(const ZipMesh& mesh) {
    // A face of the fan holds w once, as one of its two corners other than v: the faces with w are
    // counted among those corners, each face's triangle read once. The fan is gathered in arrays on
    // the stack (it is read for every vertex of the mesh; most have six faces), in vectors when it
    // has more faces than they hold.
    constexpr std::size_t kLocalFaces = 32;
    std::vector<BorderEdge> edges;
    std::vector<Index> fan_heap, next_heap, others_heap;
    Index fan_local[kLocalFaces], next_local[kLocalFaces], others_local[3 * kLocalFaces];
    std::vector<std::uint8_t> times_met(mesh.vertex_count(), 0);  // per vertex: among the corners, up to 2
    std::uint8_t* const met = times_met.data();
    for (Index v = 0; v < mesh.vertex_count(); ++v) {
        const FaceList& listed = mesh.vertex_faces[v];
        const bool local = listed.size() <= kLocalFaces;
        if (!local) {
            fan_heap.resize(listed.size());
            next_heap.resize(listed.size());
            others_heap.resize(3 * listed.size());
        }
        Index* const fan = local ? fan_local : fan_heap.data();
        Index* const next = local ? next_local : next_heap.data();
        Index* const others = local ? others_local : others_heap.data();
        std::size_t faces = 0, corners = 0;
        mesh.for_each_face_of_vertex(v, [&](Index f) {
            const Triangle& t = mesh.triangles[f];
            const int j = t[0] == v ? 0 : (t[1] == v ? 1 : 2);
            fan[faces] = f;
            next[faces++] = t[(j + 1) % 3];
            if (t[j] != v) others[corners++] = t[j];  // (a face listed at v without it: all three)
            others[corners++] = t[(j + 1) % 3];
            others[corners++] = t[(j + 2) % 3];
        });
        // Counted on a zeroed array, up to 2 (a vertex's neighbours have nearby numbers: few cache
        // lines), not searched for once per face: no mispredicted end of a search per face.
        for (std::size_t k = 0; k < corners; ++k) met[others[k]] += met[others[k]] < 2;
        for (std::size_t i = 0; i < faces; ++i)
            if (met[next[i]] == 1) edges.push_back({v, next[i], fan[i]});
        for (std::size_t k = 0; k < corners; ++k) met[others[k]] = 0;
    }
    return edges;
}

Vec3 closest_on_segment(Vec3 p, Vec3 a, Vec3 b) {
    const Vec3 ab = b - a;
    const double len2 = squared_norm(ab);
    const double t = len2 > 0 ? std::clamp(dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
    return a + ab * t;
}

/// Whether the new faces (already added) leave every edge they use with at most two faces that
/// traverse it in opposite directions, and every vertex they use with one fan.
bool joined_faces_are_manifold(const ZipMesh& mesh, const std::vector<Index>& faces) {
    for (Index f : faces) {
        const Triangle& t = mesh.triangles[f];
        for (int j = 0; j < 3; ++j) {
            const Index a = t[j], b = t[(j + 1) % 3];
            std::size_t forward = 0, backward = 0;
            mesh.for_each_face_of_vertex(a, [&](Index g) {
                const Triangle& u = mesh.triangles[g];
                for (int k = 0; k < 3; ++k) {
                    forward += u[k] == a && u[(k + 1) % 3] == b;
                    backward += u[k] == b && u[(k + 1) % 3] == a;
                }
            });
            if (forward != 1 || backward > 1) return false;
        }
        for (Index v : t)
            if (!has_at_most_one_fan(mesh, v)) return false;
    }
    return true;
}

/// Whether triangle t (not in the mesh) crosses an alive face listed in `grid`, or one of `others`.
bool crosses_near(const ZipMesh& mesh, const FaceGrid& grid, const Triangle& t,
                  const std::vector<Triangle>& others) {
    std::vector<Index> near;
    grid.near(mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]], near);
    for (Index g : near)
        if (mesh.alive(g) && triangles_cross(mesh, t, mesh.triangles[g])) return true;
    const FaceBox box = face_box(mesh, t);
    for (const Triangle& u : others)
        if (u != t && box.overlaps(face_box(mesh, u)) && triangles_cross(mesh, t, u)) return true;
    return false;
}

/// Joins border chain `a` (in the direction its faces traverse it) to the border chain `c` across the
/// gap (in the reverse of its faces' direction, so that c.front() lies across from a.front()) with a
/// strip of triangles, advancing along the chain whose next diagonal is shorter. Triangles that would
/// be slivers, face against the sheet they join, or cross the surface are left out; the pieces of the
/// strip between them are added where they keep the mesh manifold (a piece left out leaves a hole,
/// which the repair's hole filling may close). Returns the faces added.
std::size_t add_strip(ZipMesh& mesh, const std::vector<Index>& a, const std::vector<Index>& c,
                      const FaceGrid& grid, SeamRepairReport& report) {
    struct StripTriangle {
        Triangle t;
        Index beside = kInvalidIndex;  ///< the face across the chain edge the triangle closes
    };
    std::vector<StripTriangle> strip;
    std::size_t i = 0, k = 0;
    const auto length = [&](Index x, Index y) { return distance(mesh.positions[x], mesh.positions[y]); };
    while (i + 1 < a.size() || k + 1 < c.size()) {
        const bool along_a =
            k + 1 == c.size() || (i + 1 < a.size() && length(a[i + 1], c[k]) <= length(a[i], c[k + 1]));
        const Index u = along_a ? a[i] : c[k], w = along_a ? a[i + 1] : c[k + 1];
        // The faces traverse a[i] -> a[i + 1] and c[k + 1] -> c[k]; the strip the other way.
        const std::vector<Index> beside = mesh.edge_faces(u, w);
        strip.push_back({along_a ? Triangle{a[i + 1], a[i], c[k]} : Triangle{c[k], c[k + 1], a[i]},
                         beside.size() == 1 ? beside.front() : kInvalidIndex});
        (along_a ? i : k) += 1;
    }
    std::vector<Triangle> tris;
    for (const StripTriangle& s : strip) tris.push_back(s.t);
    std::vector<bool> fits(strip.size());
    for (std::size_t s = 0; s < strip.size(); ++s) {
        const Triangle& t = strip[s].t;
        const Vec3 p = mesh.positions[t[0]], q = mesh.positions[t[1]], r = mesh.positions[t[2]];
        fits[s] = strip[s].beside != kInvalidIndex && !is_sliver(mesh, t) &&
                  dot(normalized(cross(q - p, r - p)), mesh.face_normal(strip[s].beside)) > 0 &&
                  !crosses_near(mesh, grid, t, tris);
    }
    std::size_t added = 0;
    for (std::size_t s = 0; s < strip.size();) {
        if (!fits[s]) {
            ++s;
            continue;
        }
        std::size_t e = s;
        while (e < strip.size() && fits[e]) ++e;
        std::vector<Index> piece;
        for (std::size_t x = s; x < e; ++x)
            piece.push_back(mesh.add_face(strip[x].t, mesh.face_scan[strip[x].beside], true));
        if (e - s < kMinStripFaces || !joined_faces_are_manifold(mesh, piece)) {
            for (Index f : piece) mesh.remove_face(f);
        } else {
            added += piece.size();
            ++report.borders_joined;
            report.join_triangles += piece.size();
        }
        s = e;
    }
    return added;
}

}  // namespace

std::size_t join_parallel_borders(ZipMesh& mesh, double max_gap, SeamRepairReport& report,
                                  MeshFaceGrid* near) {
    if (!(max_gap > 0)) return 0;
    const std::vector<BorderEdge> edges = directed_border_edges(mesh);
    // Each border vertex with one border edge in and one out (pinches are left to the repair).
    // Each vertex's first border edge out and in (kInvalidIndex: none), and whether it has several:
    // per-vertex arrays, asked for at every step below (hash maps cost more than the arrays' pages).
    const auto vertices = static_cast<std::size_t>(mesh.vertex_count());
    std::vector<Index> out_edge(vertices, kInvalidIndex), in_edge(vertices, kInvalidIndex);
    std::vector<std::uint8_t> pinched(vertices, 0);
    const auto note = [&](std::vector<Index>& first, Index v, std::size_t e) {
        if (first[v] == kInvalidIndex)
            first[v] = static_cast<Index>(e);
        else
            pinched[v] = 1;
    };
    for (std::size_t e = 0; e < edges.size(); ++e) {
        note(out_edge, edges[e].from, e);
        note(in_edge, edges[e].to, e);
    }
    const auto has_in = [&](Index v) { return in_edge[v] != kInvalidIndex; };
    const auto has_out = [&](Index v) { return out_edge[v] != kInvalidIndex; };
    // The border edges by the cells (of size max_gap) their boxes span, each cell's in edge order.
    SortedCells<std::size_t> grid;
    for (std::size_t e = 0; e < edges.size(); ++e) {
        const GridCell a = grid_cell(mesh.positions[edges[e].from], max_gap),
                       b = grid_cell(mesh.positions[edges[e].to], max_gap);
        for (long long x = std::min(a.x, b.x); x <= std::max(a.x, b.x); ++x)
            for (long long y = std::min(a.y, b.y); y <= std::max(a.y, b.y); ++y)
                for (long long z = std::min(a.z, b.z); z <= std::max(a.z, b.z); ++z)
                    grid.add(GridCell{x, y, z}, e);
    }
    grid.sort();
    // The edges of the 27 cells around a cell, in the order the search below visits them: border
    // vertices along a border share cells, so each neighbourhood is gathered once, not once per vertex.
    std::unordered_map<GridCell, std::vector<std::size_t>, GridCellHash> around;
    const auto edges_around = [&](GridCell c) -> const std::vector<std::size_t>& {
        const auto [at, fresh] = around.try_emplace(c);
        if (fresh) grid.for_each_around(c, [&](std::size_t e) { at->second.push_back(e); });
        return at->second;
    };
    // Every border vertex's closest border edge of another scan across the gap: within max_gap, running
    // the other way (two sheets that face the same way traverse facing borders in opposite directions),
    // facing like it, and each on the open side of the other. A border beside its own scan's is left
    // alone: a scan's own notch is its data.
    std::unordered_map<Index, BorderMatch> match;
    for (std::size_t e_out = 0; e_out < edges.size(); ++e_out) {
        const Index v = edges[e_out].from;
        if (out_edge[v] != e_out || pinched[v] || !has_in(v)) continue;
        const BorderEdge& in = edges[in_edge[v]];
        const BorderEdge& out = edges[e_out];
        const Vec3 p = mesh.positions[v];
        const Vec3 along = normalized(mesh.positions[out.to] - mesh.positions[in.from]);
        const Vec3 normal = normalized(mesh.face_normal(in.face) + mesh.face_normal(out.face));
        const Vec3 outward = normalized(cross(along, normal));
        const Index scan_in = mesh.face_scan[in.face], scan_out = mesh.face_scan[out.face];
        BorderMatch best{0, max_gap};
        bool found = false;
        for (std::size_t e : edges_around(grid_cell(p, max_gap))) {
            const BorderEdge& o = edges[e];
            const Index scan = mesh.face_scan[o.face];
            if (o.from == v || o.to == v || scan == scan_in || scan == scan_out) continue;
            const Vec3 a = mesh.positions[o.from], b = mesh.positions[o.to];
            const Vec3 q = closest_on_segment(p, a, b);
            const double gap = distance(p, q);
            if (!(gap < best.gap)) continue;
            const Vec3 o_along = normalized(b - a), o_normal = mesh.face_normal(o.face);
            const Vec3 o_outward = cross(o_along, o_normal);
            if (dot(o_along, along) > -kMinOpposite || dot(o_normal, normal) < kMinFacing ||
                dot(q - p, outward) < kMinSideways * gap || dot(p - q, o_outward) < kMinSideways * gap)
                continue;
            best = {e, gap};
            found = true;
        }
        if (found) match.emplace(v, best);
    }
    if (match.empty()) return 0;

    // The border loops (chains, where a pinch interrupts one), in vertex order so that the result does
    // not depend on hashing: each border vertex's loop and place on it.
    std::vector<Index> border_vertices;
    for (std::size_t e = 0; e < edges.size(); ++e)
        if (const Index v = edges[e].from; out_edge[v] == e && !pinched[v] && has_in(v))
            border_vertices.push_back(v);
    std::sort(border_vertices.begin(), border_vertices.end());
    struct Place {
        std::size_t loop = 0, at = 0;
    };
    std::unordered_map<Index, Place> place;
    std::vector<std::vector<Index>> loops;
    std::vector<bool> cyclic;
    for (Index start : border_vertices) {
        if (place.count(start)) continue;
        // Back up to the chain's first vertex (a pinch or the start itself, on a loop).
        Index first = start;
        for (std::size_t steps = 0; steps < edges.size(); ++steps) {
            const Index prev = edges[in_edge[first]].from;
            if (prev == start || pinched[prev] || !has_in(prev) || !has_out(prev)) break;
            first = prev;
        }
        std::vector<Index> loop;
        bool closed = false;
        for (Index v = first; !place.count(v);) {
            place[v] = {loops.size(), loop.size()};
            loop.push_back(v);
            const Index next = edges[out_edge[v]].to;
            if (next == first) {
                closed = true;
                break;
            }
            if (pinched[next] || !has_in(next) || !has_out(next)) break;
            v = next;
        }
        loops.push_back(std::move(loop));
        cyclic.push_back(closed);
    }
    // A match on an edge out of a pinch has no place on a loop to run along.
    std::erase_if(match, [&](const auto& m) { return !place.count(edges[m.second.edge].from); });
    // The strips are checked against the faces whose boxes overlap theirs (FaceGrid::near lists all of
    // them, whatever the grid's cells): the shared grid when given, else one made when first needed.
    std::optional<MeshFaceGrid> own_grid;
    if (!near) near = &own_grid.emplace(mesh, 0);
    std::size_t joined = 0;
    for (std::size_t l = 0; l < loops.size(); ++l) {
        const std::vector<Index>& loop = loops[l];
        const std::size_t n = loop.size();
        // Consecutive matched vertices whose matches lie on one border of one scan, moving back along
        // it by a few edges at a time: a run along which the two borders face each other.
        const auto matched_to = [&](std::size_t i) -> const BorderEdge* {
            const auto it = match.find(loop[i % n]);
            return it == match.end() ? nullptr : &edges[it->second.edge];
        };
        const auto continues = [&](std::size_t i) {  // the run goes on from loop[i] to loop[i + 1]
            const BorderEdge *e = matched_to(i), *f = matched_to(i + 1);
            if (!e || !f || (!cyclic[l] && i + 1 >= n)) return false;
            if (mesh.face_scan[e->face] != mesh.face_scan[f->face] ||
                mesh.face_scan[edges[out_edge[loop[i % n]]].face] !=
                    mesh.face_scan[edges[out_edge[loop[(i + 1) % n]]].face])
                return false;
            const Place pe = place.at(e->from), pf = place.at(f->from);
            if (pe.loop != pf.loop) return false;
            if (!cyclic[pe.loop] && pe.at < pf.at) return false;
            const std::size_t m = loops[pe.loop].size();
            return (pe.at + m - pf.at) % m <= kMaxMatchStep;
        };
        // Start where a run cannot come from the vertex before, so that no run is cut by the loop's start.
        std::size_t begin = 0;
        if (cyclic[l])
            while (begin < n && continues((begin + n - 1) % n)) ++begin;
        if (begin == n) begin = 0;
        for (std::size_t i = begin; i < begin + n;) {
            if (!matched_to(i)) {
                ++i;
                continue;
            }
            std::size_t j = i;
            while (j + 1 < begin + n && continues(j)) ++j;
            std::vector<Index> a;
            for (std::size_t k = i; k <= j; ++k) a.push_back(loop[k % n]);
            const BorderEdge *first_match = matched_to(i), *last_match = matched_to(j);
            i = j + 1;
            if (a.size() < kMinJoinedVertices) continue;
            // The other border from the edge the run's last vertex faces to the one its first faces,
            // reversed so that it starts across from a.front().
            const Place from = place.at(last_match->from), to = place.at(first_match->from);
            const std::vector<Index>& other = loops[from.loop];
            const std::size_t m = other.size();
            const std::size_t span = cyclic[from.loop] ? (to.at + m - from.at) % m : to.at - from.at;
            std::vector<Index> c;
            for (std::size_t k = 0; k <= span; ++k) c.push_back(other[(from.at + k) % m]);
            c.push_back(first_match->to);
            std::reverse(c.begin(), c.end());
            if (std::any_of(c.begin(), c.end(),
                            [&](Index x) { return std::find(a.begin(), a.end(), x) != a.end(); }))
                continue;
            joined += add_strip(mesh, a, c, near->grid(), report);
        }
    }
    return joined;
}

SeamRepairReport repair_seam(ZipMesh& mesh, std::size_t max_hole_edges, double weld_tolerance,
                             double join_gap, MeshFaceGrid* near) {
    SeamRepairReport report;
    report.vertices_welded = weld_border_vertices(mesh, weld_tolerance);
    // Borders that run side by side are joined before the holes are filled: the strips' ends leave
    // small holes of the seam that the filling closes.
    join_parallel_borders(mesh, join_gap, report, near);
    // Holes first, pinches included (a patch in the gap between two fans joins them), then the
    // vertices still pinched are fixed, then the holes that left.
    const auto fill_all = [&](bool count_left) {
        for (const std::vector<Index>& loop : border_loops(mesh, max_hole_edges)) {
            if (!touches_seam(mesh, loop)) continue;
            // The loops are found once per pass: a patch of an earlier loop through the same pinch
            // may have closed some of this one's edges already, and a second patch there would give
            // them a third face.
            if (!still_open(mesh, loop)) continue;
            // (The patches tried in turn are checked against the same faces around the loop.)
            FacesAroundHole around;
            if (!fill_hole(mesh, loop, report, true, &around) &&
                !fan_from_corner(mesh, loop, report, true, &around) &&
                !fan_hole(mesh, loop, report, &around) && count_left)
                ++report.holes_left;
        }
    };
    fill_all(false);
    fix_vertices(mesh, 6, report);
    fill_all(true);
    return report;
}

std::vector<std::vector<Index>> seam_holes(const ZipMesh& mesh, std::size_t max_edges) {
    std::vector<std::vector<Index>> loops = border_loops(mesh, max_edges);
    loops.erase(std::remove_if(loops.begin(), loops.end(),
                               [&](const std::vector<Index>& loop) { return !touches_seam(mesh, loop); }),
                loops.end());
    return loops;
}

std::size_t remove_duplicate_faces(ZipMesh& mesh) {
    std::size_t removed = 0;
    for (Index f = 0; f < mesh.face_count(); ++f) {
        if (!mesh.alive(f) || !mesh.face_seam[f]) continue;
        const Triangle& t = mesh.triangles[f];
        Index twin = kInvalidIndex;
        mesh.for_each_face_of_vertex(t[0], [&](Index g) {
            if (g == f) return;
            const Triangle& u = mesh.triangles[g];
            const auto has = [&](Index x) { return u[0] == x || u[1] == x || u[2] == x; };
            if (has(t[1]) && has(t[2])) twin = g;
        });
        if (twin == kInvalidIndex) continue;
        bool pillow = true;
        for (int j = 0; j < 3; ++j) pillow = pillow && mesh.edge_face_count(t[j], t[(j + 1) % 3]) == 2;
        mesh.remove_face(f);
        ++removed;
        if (pillow) {
            mesh.remove_face(twin);
            ++removed;
        }
    }
    return removed;
}

std::size_t split_nonmanifold_vertices(ZipMesh& mesh) {
    SeamRepairReport report;
    fix_vertices(mesh, 0, report);
    return report.vertices_split;
}

namespace {

/// Whether face t traverses its edge from a to b (rather than from b to a).
bool traverses(const Triangle& t, Index a, Index b) {
    for (int j = 0; j < 3; ++j)
        if (t[j] == a && t[(j + 1) % 3] == b) return true;
    return false;
}

}  // namespace

std::size_t orient_seam_faces(ZipMesh& mesh, std::size_t max_region_faces) {
    std::size_t reversed = 0;
    // Each reversal lowers the number of inconsistent edges, so the passes end; one or two suffice.
    constexpr int kMaxPasses = 8;
    // Per face: seen in this pass (in a region too large to turn: kInLargeRegion), and in the region
    // being grown (flags, not hash sets: the pass looks at every seam face).
    constexpr std::uint8_t kInRegion = 1, kInLargeRegion = 2;
    std::vector<std::uint8_t> seen(mesh.face_count()), in_region(mesh.face_count());
    for (int pass = 0; pass < kMaxPasses; ++pass) {
        std::size_t reversed_in_pass = 0;
        std::fill(seen.begin(), seen.end(), 0);
        for (Index f = 0; f < mesh.face_count(); ++f) {
            if (!mesh.alive(f) || !mesh.face_seam[f] || seen[f]) continue;
            // The region: seam faces reached from f across consistently oriented edges. Its border
            // edges then lead to input faces or to seam faces that disagree with it.
            std::vector<Index> region{f};
            in_region[f] = 1;
            bool too_large = false;
            for (std::size_t i = 0; i < region.size() && !too_large; ++i) {
                const Triangle t = mesh.triangles[region[i]];
                for (int j = 0; j < 3 && !too_large; ++j) {
                    const Index a = t[j], b = t[(j + 1) % 3];
                    const Index g = mesh.opposite_face(region[i], a, b);
                    if (g == kInvalidIndex || in_region[g] || !mesh.face_seam[g] ||
                        !traverses(mesh.triangles[g], b, a))
                        continue;
                    // A face of a region found too large before: this region is part of the same
                    // set of consistently joined faces (whose faces none of this pass turned), and
                    // would grow as large. The seam is one such set, so most regions stop here after
                    // a few faces instead of growing to the bound from every face left unseen (the
                    // pair: 3 fan walks per seam face).
                    if (seen[g] == kInLargeRegion) {
                        too_large = true;
                        break;
                    }
                    too_large = region.size() == max_region_faces;
                    region.push_back(g);
                    in_region[g] = 1;
                }
            }
            for (Index r : region) seen[r] = too_large ? kInLargeRegion : kInRegion;
            const auto leave_region = [&] {
                for (Index r : region) in_region[r] = 0;
            };
            if (too_large) {
                leave_region();
                continue;
            }
            // Reversing the region turns every edge between it and the rest: worth it when more of
            // those disagree than agree (edges inside it stay as they are).
            std::size_t agree = 0, disagree = 0;
            for (Index r : region) {
                const Triangle& t = mesh.triangles[r];
                for (int j = 0; j < 3; ++j) {
                    const Index a = t[j], b = t[(j + 1) % 3];
                    const Index g = mesh.opposite_face(r, a, b);
                    if (g == kInvalidIndex || in_region[g]) continue;
                    ++(traverses(mesh.triangles[g], b, a) ? agree : disagree);
                }
            }
            leave_region();
            if (disagree <= agree) continue;
            for (Index r : region) std::swap(mesh.triangles[r][1], mesh.triangles[r][2]);
            reversed_in_pass += region.size();
        }
        reversed += reversed_in_pass;
        if (reversed_in_pass == 0) break;
    }
    return reversed;
}

std::size_t remove_cut_off_pieces(ZipMesh& mesh, double eps, double sample_gap, std::size_t max_faces) {
    // The components, joined through shared vertices (a union-find over the vertices: no fan walks;
    // a piece touching the rest at one vertex only is kept, as part of the rest).
    std::vector<Index> parent(mesh.vertex_count());
    std::iota(parent.begin(), parent.end(), Index{0});
    const auto root = [&](Index v) {
        while (parent[v] != v) v = parent[v] = parent[parent[v]];
        return v;
    };
    const auto unite = [&](Index a, Index b) {
        a = root(a);
        b = root(b);
        if (a != b) parent[std::max(a, b)] = std::min(a, b);
    };
    for (Index f = 0; f < mesh.face_count(); ++f) {
        if (!mesh.alive(f)) continue;
        const Triangle& t = mesh.triangles[f];
        unite(t[0], t[1]);
        unite(t[0], t[2]);
    }
    std::vector<Index> faces_of_root(mesh.vertex_count(), 0);
    for (Index f = 0; f < mesh.face_count(); ++f)
        if (mesh.alive(f)) ++faces_of_root[root(mesh.triangles[f][0])];
    // Nearly always no piece is small (the counts are kept at the roots only): then the pass that
    // gathers the small pieces' faces is not needed.
    if (std::none_of(faces_of_root.begin(), faces_of_root.end(),
                     [&](Index n) { return n > 0 && n <= max_faces; }))
        return 0;
    std::unordered_map<Index, std::vector<Index>> small;
    for (Index f = 0; f < mesh.face_count(); ++f)
        if (mesh.alive(f) && faces_of_root[root(mesh.triangles[f][0])] <= max_faces)
            small[root(mesh.triangles[f][0])].push_back(f);
    std::vector<std::vector<Index>> pieces;
    for (auto& [r, faces] : small) pieces.push_back(std::move(faces));
    // In the order of their first face, so that the result does not depend on the hash map.
    std::sort(pieces.begin(), pieces.end(),
              [](const std::vector<Index>& x, const std::vector<Index>& y) { return x.front() < y.front(); });
    if (pieces.empty()) return 0;
    std::vector<std::uint8_t> in_piece(mesh.face_count(), 0);
    for (const std::vector<Index>& piece : pieces)
        for (Index f : piece) in_piece[f] = 1;
    std::vector<Index> rest;
    for (Index f = 0; f < mesh.face_count(); ++f)
        if (mesh.alive(f) && !in_piece[f]) rest.push_back(f);
    if (rest.empty()) return 0;
    const spatial::FaceIndex rest_index(mesh, std::move(rest));
    std::size_t removed = 0;
    for (const std::vector<Index>& piece : pieces) {
        const bool covered = std::all_of(piece.begin(), piece.end(), [&](Index f) {
            const std::vector<Vec3> samples = face_samples(mesh, f, sample_gap);
            return std::all_of(samples.begin(), samples.end(),
                               [&](Vec3 p) { return rest_index.closest(p, eps).found(); });
        });
        if (!covered) continue;
        for (Index f : piece) mesh.remove_face(f);
        removed += piece.size();
    }
    return removed;
}

}  // namespace meshzipper::zip
