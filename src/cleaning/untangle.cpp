// Untangling: after cleaning, wherever a seam face crosses the surface, the seam faces around the
// crossing are removed and the hole closed again by a patch that crosses nothing (see untangle.h).
#include "cleaning/untangle.h"

#include "cleaning/crossing_search.h"
#include "cleaning/patches.h"
#include "cleaning/repair.h"

#include "spatial/closest_point.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <tuple>
#include <unordered_map>
#include <unordered_set>

namespace meshzipper::zip {

std::vector<std::pair<Index, Index>> seam_crossings(const ZipMesh& mesh, Index first_face,
                                                    MeshFaceGrid* near) {
    std::vector<Index> seam;
    for (Index f = first_face; f < mesh.face_count(); ++f)
        if (mesh.alive(f) && mesh.face_seam[f]) seam.push_back(f);
    return crossings_of(mesh, seam, false, near ? &near->grid() : nullptr);
}

namespace {

/// The crossing pairs of the seam faces, and of the input faces that share a corner with one. Where
/// the two sheets of an overlap interpenetrate by their noise, erosion can stop each of them with a face
/// over the other, and two input faces of different scans then cross beside the seam (all ten: the last
/// crossing pair, and 3 of the 5 on main c51d1e0). Remade with the input faces around (the second ring on),
/// the seam there clears both.
///
/// When the relaxation or an untangling before searched the band (MeshFaceGrid::band_crossings), only
/// what changed since is searched; the pairs are kept for the next untangling.
std::vector<std::pair<Index, Index>> crossings_at_seam(const ZipMesh& mesh, MeshFaceGrid& near) {
    if (near.band_crossings) return near.band_crossings->update(mesh, near.grid());
    return near.band_crossings.emplace(mesh, near.grid()).pairs();
}

/// The faces of the whole mesh in a grid, built the first time a patch must be checked against
/// everything near it (crossings_of would look at every face of the mesh for each patch), and kept
/// up to date as patches are made: untangling moves no vertex.
using NearFaces = MeshFaceGrid;

/// Remade faces must be proper triangles: the hole had faces before, unlike a collinear crack.
bool close_with_patch(ZipMesh& mesh, const std::vector<Index>& loop, SeamRepairReport& local) {
    // (The patches tried in turn are checked against the same faces around the loop: one that does
    // not fit changes nothing.)
    FacesAroundHole around;
    return loop.size() >= 3 &&
           (fill_hole(mesh, loop, local, false, &around) ||
            fan_from_corner(mesh, loop, local, false, &around) || fan_hole(mesh, loop, local, &around));
}

/// Where the border loop a removal opened runs on along a border the mesh had before (a scan's own
/// border, or the output's), the loop is not a hole: only the stretches of it that the removal opened
/// are closed, each by a patch whose last edge, from the stretch's end back to its start, is the new
/// border there. A stretch of one edge needs no patch (that edge is the new border). The samples of the
/// old border between the two ends are no longer used (the report counts them).
bool close_opened_stretches(ZipMesh& mesh, const std::vector<Index>& loop, const std::vector<bool>& opened,
                            std::size_t max_hole_edges, SeamRepairReport& local) {
    const std::size_t n = loop.size();
    for (std::size_t i = 0; i < n; ++i) {
        if (!opened[i] || opened[(i + n - 1) % n]) continue;  // a stretch starts after an unopened edge
        std::vector<Index> stretch{loop[i]};
        for (std::size_t j = i; opened[j]; j = (j + 1) % n) stretch.push_back(loop[(j + 1) % n]);
        if (stretch.size() > max_hole_edges + 1) return false;
        if (stretch.size() < 3) continue;
        // The closing edge is new: one the mesh already has would get a third face or close a pocket.
        if (mesh.edge_face_count(stretch.back(), stretch.front()) > 0) return false;
        if (!close_with_patch(mesh, stretch, local)) return false;
    }
    return true;
}

/// A closed walk split at the vertices it passes twice into simple cycles, each in the walk's
/// direction: a hole pinched at a vertex is closed as the holes on either side of the pinch.
std::vector<std::vector<Index>> simple_cycles(const std::vector<Index>& walk) {
    std::vector<std::vector<Index>> cycles;
    std::vector<Index> stack;
    std::unordered_map<Index, std::size_t> at;  // vertex -> its position on the stack
    for (Index x : walk) {
        const auto it = at.find(x);
        if (it == at.end()) {
            at.emplace(x, stack.size());
            stack.push_back(x);
            continue;
        }
        const std::size_t p = it->second;
        cycles.emplace_back(stack.begin() + static_cast<std::ptrdiff_t>(p), stack.end());
        for (std::size_t k = p + 1; k < stack.size(); ++k) at.erase(stack[k]);
        stack.resize(p + 1);
    }
    cycles.push_back(std::move(stack));
    return cycles;
}

/// Where a walk along a border meets a vertex with no way on (no outgoing border edge, or only the
/// one back), a face of the rim traverses the border the other way: clipping read its sheet's side
/// from noisy normals, and orient_seam_faces, which turns such faces, runs last. The border still
/// goes on there: when v has exactly two border edges, the one that does not lead back to `prev` is
/// the way on. Otherwise kInvalidIndex.
Index other_border_neighbour(const ZipMesh& mesh, Index v, Index prev) {
    std::vector<Index> corners;  // the fan's corners other than v, once per face
    mesh.for_each_face_of_vertex(v, [&](Index f) {
        for (Index w : mesh.triangles[f])
            if (w != v) corners.push_back(w);
    });
    std::sort(corners.begin(), corners.end());
    std::vector<Index> border;  // corners met by one face of the fan only: far ends of border edges
    for (std::size_t i = 0; i < corners.size();) {
        std::size_t j = i;
        while (j < corners.size() && corners[j] == corners[i]) ++j;
        if (j - i == 1) border.push_back(corners[i]);
        i = j;
    }
    if (border.size() != 2 || (border[0] != prev && border[1] != prev)) return kInvalidIndex;
    return border[0] == prev ? border[1] : border[0];
}

/// How remake_region may close the holes a removal leaves.
struct RemakeRules {
    /// A hole that runs on along the mesh's border only has the stretches the removal opened closed
    /// (close_opened_stretches).
    bool may_end_at_border = false;
    /// The patches are checked against every face near them, not only those a few rings around (for
    /// the remakes that no later round of untangling looks at again).
    bool check_everything_near = false;
    /// The border walks go on across a rim face oriented against the others (other_border_neighbour)
    /// instead of giving up there; the patches are then checked against everything near them.
    bool walk_across_reversed_faces = false;
    /// A face that the removal leaves on its own, all three of its edges opened, is removed with the
    /// region when the region cannot be remade without it.
    bool take_faces_left_alone = false;
};

/// Removes `faces` (alive) and closes the hole(s) they leave with patches that cross nothing; when some hole
/// cannot be closed that way (too long, pinched, or every patch would cross), everything is put back
/// as it was (see RemakeRules). Returns whether the faces were remade.
bool remake_region(ZipMesh& mesh, const std::vector<Index>& faces, std::size_t max_hole_edges,
                   const RemakeRules& rules, NearFaces& near, SeamRepairReport& report) {
    std::unordered_set<Index> corners;
    std::unordered_set<std::uint64_t> removed_edges;  // undirected, (min << 32) | max
    const auto edge_key = [](Index a, Index b) {
        return (static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
    };
    for (Index f : faces) {
        const Triangle& t = mesh.triangles[f];
        for (int j = 0; j < 3; ++j) {
            corners.insert(t[j]);
            removed_edges.insert(edge_key(t[j], t[(j + 1) % 3]));
        }
        mesh.remove_face(f);
    }
    const std::size_t first_new_face = mesh.face_count();
    SeamRepairReport local;
    bool ok = true, ended_at_border = false, walked_across = false;
    std::unordered_set<Index> started;  // loop vertices seen so far (a pinch is never a start)
    std::vector<Index> sorted_corners(corners.begin(), corners.end());
    std::sort(sorted_corners.begin(), sorted_corners.end());
    // A loop along the mesh's border can be long (the output's outer border): it is walked whole.
    const std::size_t max_walk = mesh.vertex_count();
    for (Index start : sorted_corners) {
        if (!ok) break;
        if (started.count(start) || mesh.vertex_faces[start].empty() || !mesh.is_border_vertex(start))
            continue;
        // Started at a pinch, the loop would not know which way its hole goes: it starts elsewhere.
        const Index first = next_on_border(mesh, start, kInvalidIndex);
        if (first == kInvalidIndex) continue;
        // The loop is walked whole, through its pinches (a vertex met twice: the hole touches itself
        // there), back to its start (which is no pinch).
        std::vector<Index> walk{start};
        std::unordered_set<std::uint64_t> steps_across;  // a walk that takes one twice goes round forever
        // A walk whose step prev -> v comes round again repeats the steps in between forever (each
        // step follows from the one before), and it did not meet its start among them: it fails as
        // it would at the bound on its length, which let it take as many steps as the mesh has
        // vertices (all ten: 31 walks, 12.8 M steps, most of the untangling's border walks). Brent's
        // cycle detection: each step is compared with the one saved at the last power of two.
        std::pair<Index, Index> saved{kInvalidIndex, kInvalidIndex};
        std::size_t power = 1, since_saved = 0;
        for (Index v = first, prev = start; v != start;) {
            if (v == kInvalidIndex || walk.size() > max_walk || std::pair{prev, v} == saved) {
                ok = false;
                break;
            }
            if (++since_saved == power) {
                saved = {prev, v};
                power *= 2;
                since_saved = 0;
            }
            walk.push_back(v);
            Index next = next_on_border(mesh, v, prev);
            if ((next == kInvalidIndex || next == prev) && rules.walk_across_reversed_faces) {
                next = other_border_neighbour(mesh, v, prev);
                if (next != kInvalidIndex && !steps_across.insert(edge_key(v, next)).second)
                    next = kInvalidIndex;
                walked_across = true;
            }
            prev = v;
            v = next;
        }
        if (!ok) break;
        started.insert(walk.begin(), walk.end());
        for (const std::vector<Index>& loop : simple_cycles(walk)) {
            // Only a loop that the removal opened is closed (it may run on along a small hole the seam
            // had before, which closes with it); a patch that would fold onto a piece left on its own
            // is refused by the crossing test.
            std::vector<bool> opened(loop.size());
            for (std::size_t k = 0; k < loop.size(); ++k)
                opened[k] = removed_edges.count(edge_key(loop[k], loop[(k + 1) % loop.size()])) != 0;
            const auto n_opened = static_cast<std::size_t>(std::count(opened.begin(), opened.end(), true));
            if (n_opened == 0) continue;
            if (loop.size() <= max_hole_edges && close_with_patch(mesh, loop, local)) continue;
            ok = rules.may_end_at_border && n_opened < loop.size() &&
                 close_opened_stretches(mesh, loop, opened, max_hole_edges, local);
            ended_at_border = true;
            if (!ok) break;
        }
    }
    // A patch is checked against the faces a few rings around its loop, where the other sheet of a seam
    // is joined to it. A region cut at a border can reach over a sheet that is not joined there
    // (another scan's own border): those patches, and those of the remakes whose rules ask for it, are
    // checked against everything near them.
    if (ok && (ended_at_border || walked_across || rules.check_everything_near)) {
        std::vector<Index> made;
        for (Index f = static_cast<Index>(first_new_face); f < mesh.face_count(); ++f)
            if (mesh.alive(f)) made.push_back(f);
        ok = !crosses_listed(mesh, near.grid(), made);
    }
    if (!ok) {
        for (Index f = static_cast<Index>(first_new_face); f < mesh.face_count(); ++f)
            if (mesh.alive(f)) mesh.remove_face(f);
        // A face whose three edges the removal opened is left on its own inside the hole, and its
        // border is a loop that no patch closes (the patch would be that face again): the region is
        // tried once more with such faces in it (the pair under resolution: 1 -> 0 crossing pairs).
        std::vector<Index> left_alone;
        for (Index v : sorted_corners)
            mesh.for_each_face_of_vertex(v, [&](Index h) {
                const Triangle& t = mesh.triangles[h];
                for (int j = 0; j < 3; ++j)
                    if (!removed_edges.count(edge_key(t[j], t[(j + 1) % 3])) ||
                        mesh.edge_face_count(t[j], t[(j + 1) % 3]) != 1)
                        return;
                left_alone.push_back(h);
            });
        for (Index f : faces) mesh.restore_face(f);
        if (!rules.take_faces_left_alone || left_alone.empty()) return false;
        std::vector<Index> wider = faces;
        wider.insert(wider.end(), left_alone.begin(), left_alone.end());
        std::sort(wider.begin(), wider.end());
        wider.erase(std::unique(wider.begin(), wider.end()), wider.end());
        return remake_region(mesh, wider, max_hole_edges, rules, near, report);
    }
    report.faces_untangled += faces.size();
    // Input samples inside the tangle are no longer used: the region lies in the overlap, where the
    // other scan's surface stands for them (as erosion and clipping drop the samples under a scan).
    for (Index v : sorted_corners) {
        if (!mesh.vertex_original[v]) continue;
        bool used = false;
        mesh.for_each_face_of_vertex(v, [&](Index) { used = true; });
        if (!used) ++report.samples_dropped;
    }
    return true;
}

/// `seeds` and the faces within `rings` vertex rings of them, ascending: seam faces only, or every
/// face when `with_input`.
std::vector<Index> region_around(const ZipMesh& mesh, const std::vector<Index>& seeds, int rings,
                                 bool with_input) {
    std::unordered_set<Index> region(seeds.begin(), seeds.end());
    for (int r = 0; r < rings; ++r) {
        std::vector<Index> grow;
        for (Index h : region)
            for (Index v : mesh.triangles[h])
                mesh.for_each_face_of_vertex(v, [&](Index k) {
                    if (mesh.face_seam[k] || with_input) grow.push_back(k);
                });
        region.insert(grow.begin(), grow.end());
    }
    std::vector<Index> faces(region.begin(), region.end());
    std::sort(faces.begin(), faces.end());
    return faces;
}

/// Whether a border loop is the only border of a small piece of the mesh: a patch over it would
/// close the piece into a bag (and fold onto it), so it is not a hole to close. The piece is walked
/// from the loop's faces over shared edges, up to `kMaxPieceFaces` faces (a bigger piece is no
/// speck); it is that loop's piece when every border edge of it lies on the loop.
constexpr std::size_t kMaxPieceFaces = 2000;

bool is_outer_border_of_piece(const ZipMesh& mesh, const std::vector<Index>& loop) {
    const auto key = [](Index a, Index b) {
        return (static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
    };
    std::unordered_set<std::uint64_t> loop_edges;
    for (std::size_t k = 0; k < loop.size(); ++k)
        loop_edges.insert(key(loop[k], loop[(k + 1) % loop.size()]));
    // The faces met so far, by a stamp per face kept from call to call: the seam holes of a big mesh
    // each walk kMaxPieceFaces faces of it (all ten: a tenth of the untangling, in hash sets).
    thread_local std::vector<std::uint32_t> met;
    thread_local std::uint32_t stamp = 0;
    if (met.size() < mesh.face_count()) met.resize(mesh.face_count(), 0);
    if (++stamp == 0) {
        std::fill(met.begin(), met.end(), 0);
        stamp = 1;
    }
    std::size_t piece = 0;
    std::vector<Index> todo;
    const auto meet = [&](Index g) {
        if (met[g] == stamp) return;
        met[g] = stamp;
        ++piece;
        todo.push_back(g);
    };
    for (Index g : mesh.edge_faces(loop[0], loop[1])) meet(g);
    while (!todo.empty()) {
        const Index f = todo.back();
        todo.pop_back();
        const Triangle& t = mesh.triangles[f];
        for (int j = 0; j < 3; ++j) {
            const Index a = t[j], b = t[(j + 1) % 3];
            std::size_t across = 0;  // the faces of edge (a, b), f among them
            mesh.for_each_face_of_vertex(a, [&](Index g) {
                const Triangle& u = mesh.triangles[g];
                if (u[0] != b && u[1] != b && u[2] != b) return;
                ++across;
                meet(g);
            });
            if (across == 1 && !loop_edges.count(key(a, b))) return false;  // another border
        }
        if (piece > kMaxPieceFaces) return false;
    }
    return true;
}

/// The seam holes repair left (every patch crossed the other sheet, or reused an edge), tried again
/// once cleaning is done: a patch as the hole is, else the seam faces around the hole are remade
/// with it (one ring, then two with the input faces), so that the patch spans a wider loop that
/// clears the other sheet. A hole is never left wider than it was. Returns the holes closed.
std::size_t close_seam_holes(ZipMesh& mesh, std::size_t max_hole_edges, NearFaces& near,
                             SeamRepairReport& report) {
    std::size_t closed = 0;
    for (const std::vector<Index>& loop : seam_holes(mesh, max_hole_edges)) {
        bool still_open = true;  // an earlier remake can have closed it
        for (std::size_t k = 0; k < loop.size(); ++k)
            still_open &= mesh.edge_face_count(loop[k], loop[(k + 1) % loop.size()]) == 1;
        if (!still_open || is_outer_border_of_piece(mesh, loop)) continue;
        // Flat patches are refused here: cleaning, which would collapse them, has run.
        FacesAroundHole around;  // found once for the patches tried in turn
        if (fill_hole(mesh, loop, report, false, &around) ||
            fan_from_corner(mesh, loop, report, false, &around) || fan_hole(mesh, loop, report, &around)) {
            ++closed;
            continue;
        }
        for (int rings = 1; rings <= 2; ++rings) {
            std::vector<Index> seeds;
            for (Index v : loop)
                mesh.for_each_face_of_vertex(v, [&](Index k) {
                    if (mesh.face_seam[k] || rings == 2) seeds.push_back(k);
                });
            if (remake_region(mesh, region_around(mesh, seeds, rings - 1, rings == 2), max_hole_edges,
                              {.check_everything_near = true}, near, report)) {
                ++closed;
                ++report.holes_filled;
                break;
            }
        }
    }
    return closed;
}

/// A fan is remade to end at a border where it hangs on one, and no later round looks at its patch.
constexpr RemakeRules kFanRules{
    .may_end_at_border = true, .check_everything_near = true, .walk_across_reversed_faces = true};

/// Where two used vertices sit at one position (the fans of a bowtie, split by preprocessing or
/// repair), the surface touches itself at that point. All fans but one are remade away (a fan
/// hanging on a border leaves it, ending there); a fan that cannot be remade on its own is remade
/// with the faces around it (all ten: 105 -> 0 pairs touching at a split vertex). Returns the fans
/// removed.

std::size_t separate_touching_fans(ZipMesh& mesh, std::size_t max_hole_edges, NearFaces& near,
                                   SeamRepairReport& report) {
    // The used vertices that share their position with another used vertex (a handful), found
    // through a hash table of the positions instead of sorting all of them by position.
    std::vector<std::uint8_t> is_used(mesh.vertex_count(), 0);
    for (Index f = 0; f < mesh.face_count(); ++f)
        if (mesh.alive(f))
            for (Index v : mesh.triangles[f]) is_used[v] = 1;
    const auto bits = [](double x) { return std::bit_cast<std::uint64_t>(x == 0 ? 0.0 : x); };  // -0 == 0
    const auto hash = [&](const Vec3& p) {
        return (bits(p.x) * 0x9E3779B97F4A7C15ull) ^ (bits(p.y) * 0xC2B2AE3D27D4EB4Full) ^
               (bits(p.z) * 0x165667B19E3779F9ull);
    };
    std::size_t capacity = 16;
    int capacity_bits = 4;
    while (capacity < 2 * mesh.vertex_count()) {
        capacity *= 2;
        ++capacity_bits;
    }
    // The slot is the products' top bits: the samples of a scan with no transform are floats widened
    // to doubles, whose 29 low mantissa bits are zero, and so are the products' low bits (bits 20 and
    // up of the hash gave those vertices 512 slots to start from: the pair, 733 k -> 59 k probes).
    const auto slot_of = [&](const Vec3& p) {
        return static_cast<std::size_t>(hash(p) >> (64 - capacity_bits));
    };
    std::vector<Index> table(capacity, kInvalidIndex);
    std::vector<Index> used;  // every used vertex whose position another one has
    for (Index v = 0; v < mesh.vertex_count(); ++v) {
        if (!is_used[v]) continue;
        const Vec3& p = mesh.positions[v];
        for (std::size_t i = slot_of(p);; i = (i + 1) & (capacity - 1)) {
            if (table[i] == kInvalidIndex) {
                table[i] = v;
                break;
            }
            if (mesh.positions[table[i]] == p) {
                if (is_used[table[i]] == 1) used.push_back(table[i]);
                is_used[table[i]] = 2;  // listed
                used.push_back(v);
                break;
            }
        }
    }
    const auto position = [&](Index v) {
        const Vec3& p = mesh.positions[v];
        return std::tie(p.x, p.y, p.z);
    };
    std::sort(used.begin(), used.end(), [&](Index a, Index b) {
        return position(a) != position(b) ? position(a) < position(b) : a < b;
    });
    const auto faces_of = [&](Index v) {
        std::vector<Index> faces;
        mesh.for_each_face_of_vertex(v, [&](Index f) { faces.push_back(f); });
        return faces;
    };
    std::size_t removed = 0;
    for (std::size_t i = 0; i < used.size();) {
        std::size_t j = i + 1;
        while (j < used.size() && position(used[j]) == position(used[i])) ++j;
        if (j - i > 1) {
            // Smallest fans first, so that the one left is the largest the others could be removed
            // from (of equal ones, the first); when no smaller fan can be removed, the larger one may be.
            std::vector<Index> fans(used.rend() - static_cast<std::ptrdiff_t>(j),
                                    used.rend() - static_cast<std::ptrdiff_t>(i));
            std::stable_sort(fans.begin(), fans.end(),
                             [&](Index a, Index b) { return faces_of(a).size() < faces_of(b).size(); });
            std::size_t left = fans.size();
            for (Index v : fans) {
                if (left <= 1) break;
                const std::vector<Index> faces = faces_of(v);
                // The fan alone; else with the seam faces around it, then with every face around it,
                // so that the patch spans a loop clear of the fan that stays.
                for (int attempt = 0; attempt < 3; ++attempt) {
                    const std::vector<Index> region =
                        attempt == 0 ? faces : region_around(mesh, faces, 1, attempt == 2);
                    if (remake_region(mesh, region, max_hole_edges, kFanRules, near, report)) {
                        ++removed;
                        --left;
                        break;
                    }
                }
            }
        }
        i = j;
    }
    return removed;
}

/// edge_neighbours(mesh, f) == 0 among the faces `alive` says are alive, stopping at the first
/// neighbour: the fan of t[0] holds the faces of two of f's edges, the fan of t[1] those of the third.
template <class Alive>
bool has_no_edge_neighbour(const ZipMesh& mesh, Index f, Alive&& alive) {
    const Triangle& t = mesh.triangles[f];
    for (Index g : mesh.vertex_faces[t[0]]) {
        if (g == f || !alive(g)) continue;
        const Triangle& o = mesh.triangles[g];
        for (Index w : o)
            if (w == t[1] || w == t[2]) return false;
    }
    for (Index g : mesh.vertex_faces[t[1]]) {
        if (g == f || !alive(g)) continue;
        const Triangle& o = mesh.triangles[g];
        if (o[0] == t[2] || o[1] == t[2] || o[2] == t[2]) return false;
    }
    return true;
}

// A remade region that ends at a face's every edge leaves that face alone: a single triangle of an
// input scan, cut off the sheet it was a strip of, lying in the overlap on top of the other scan (the
// pair has one, under 24 faces of bun045 that then count as a double layer). A lone face is no
// surface; the input faces that were lone before (lone_before) stay, but not a seam face, which
// clipping made and repair's hole filling left alone (all ten: one bun000 seam face over the
// bun045/top3 seam, the last seam-gap edge and 8 double-layer faces).
//
// Only a face that lost a neighbour can have become lone: one with a corner of a face removed since
// (alive_before), or one made since. The others keep the edge neighbours they had: one of them that is
// lone now was lone before, and only a seam face goes. Whether a face that lost a neighbour was lone
// before is read from the fans as they are (they still list every face they had) with the faces
// alive before, and only asked of a face lone now, instead of asking every face at the start.
// (A face removed here has no edge neighbour, so its removal leaves the others' neighbours as they are.)
std::size_t remove_faces_left_alone(ZipMesh& mesh, const std::vector<std::uint8_t>& alive_before) {
    const std::size_t n = alive_before.size();
    // The faces with a corner of a removed face, marked from the removed faces' fans (a few
    // thousand faces), so that the loop below reads the corners of no other face.
    std::vector<std::uint8_t> lost_a_face(mesh.vertex_count(), 0), at_lost_corner(mesh.face_count(), 0);
    for (Index f = 0; f < n; ++f)
        if (alive_before[f] && !mesh.alive(f))
            for (Index v : mesh.triangles[f]) {
                if (lost_a_face[v]) continue;
                lost_a_face[v] = 1;
                for (Index g : mesh.vertex_faces[v]) at_lost_corner[g] = 1;
            }
    const auto alive_now = [&](Index g) { return mesh.alive(g); };
    const auto was_alive = [&](Index g) { return g < n && alive_before[g] != 0; };
    std::size_t removed = 0;
    for (Index f = 0; f < mesh.face_count(); ++f) {
        if (!mesh.alive(f)) continue;
        const bool made_since = !was_alive(f);
        const bool lost = at_lost_corner[f] != 0;
        if (!made_since && !lost && !mesh.face_seam[f]) continue;
        if (!has_no_edge_neighbour(mesh, f, alive_now)) continue;
        // An input face that was lone before stays.
        if (!made_since && lost && !mesh.face_seam[f] && has_no_edge_neighbour(mesh, f, was_alive)) continue;
        mesh.remove_face(f);
        ++removed;
    }
    return removed;
}

}  // namespace

std::size_t remove_touching_fans(ZipMesh& mesh, std::size_t max_hole_edges, SeamRepairReport& report,
                                 MeshFaceGrid* near) {
    NearFaces own(mesh, 0);
    return separate_touching_fans(mesh, max_hole_edges, near ? *near : own, report);
}

/// The widest region remade around a crossing, in vertex rings about the crossing pair.
constexpr int kMaxUntangleRings = 3;

namespace {

/// The crossing pairs that could not be remade one by one, in tangles: pairs that share a face or a
/// corner are one tangle. Where several faces of two sheets cross each other, the region remade
/// around one pair ends beside the faces of the other pairs, and every patch over it reaches them;
/// remade as one region (the tangle, then one, two, three rings more), the patch spans the whole
/// tangle. Its borders are walked across faces oriented against the rim. Returns the tangles remade.
std::size_t remake_tangles(ZipMesh& mesh, const std::vector<std::pair<Index, Index>>& pairs,
                           std::size_t max_hole_edges, NearFaces& near, SeamRepairReport& report) {
    // Union-find over the faces of the pairs and their corners (vertex ids tagged with the top bit).
    constexpr Index kVertexTag = Index{1} << 31;
    std::unordered_map<Index, Index> parent;
    const auto find = [&](Index x) {
        while (parent.at(x) != x) x = parent[x] = parent[parent[x]];
        return x;
    };
    const auto join = [&](Index a, Index b) {
        parent.emplace(a, a);
        parent.emplace(b, b);
        parent[find(a)] = find(b);
    };
    std::vector<Index> left;
    for (const auto& [f, g] : pairs) {
        if (!mesh.alive(f) || !mesh.alive(g)) continue;
        join(f, g);
        left.push_back(f);
        left.push_back(g);
    }
    std::sort(left.begin(), left.end());
    left.erase(std::unique(left.begin(), left.end()), left.end());
    for (Index f : left)
        for (Index v : mesh.triangles[f]) join(f, v | kVertexTag);
    std::map<Index, std::vector<Index>> tangles;  // ordered: the result does not depend on hashing
    for (Index f : left) tangles[find(f)].push_back(f);
    std::vector<std::vector<Index>> ordered;
    for (auto& [root, faces] : tangles) ordered.push_back(std::move(faces));
    std::sort(ordered.begin(), ordered.end());
    std::size_t remade = 0;
    for (const std::vector<Index>& faces : ordered) {
        if (faces.size() < 3) continue;  // a single pair: tried on its own already
        if (!std::all_of(faces.begin(), faces.end(), [&](Index f) { return mesh.alive(f); })) continue;
        for (int rings = 0; rings <= kMaxUntangleRings; ++rings) {
            // As for a single pair: seam faces first, input faces too from the second ring on.
            std::vector<Index> seeds;
            for (Index x : faces)
                if (mesh.face_seam[x] || rings >= 2) seeds.push_back(x);
            if (seeds.empty()) continue;
            const RemakeRules rules{.may_end_at_border = rings <= 1, .walk_across_reversed_faces = true};
            if (remake_region(mesh, region_around(mesh, seeds, rings, rings >= 2), max_hole_edges, rules,
                              near, report)) {
                ++remade;
                break;
            }
        }
    }
    return remade;
}

/// Fold pairs: a seam face whose centroid lies within ε/2 of another face facing the same way (unit
/// normals' dot above 1/2) that is not within 3 ε of it over the mesh, by any of the ways the
/// double-layer check of the tests walks (tests/support/mesh_checks.cpp): between edge-adjacent faces
/// centroid to centroid, along the mesh's edges from the face's corners, or through edge-adjacent
/// faces that all pass within 1.5 ε of the centroid. Such a face is a second sheet over the first:
/// a flap clipping left where three or four scans meet, or a patch over one. One pair per seam face.
/// The rings about a seam face whose faces the fold search knows the walk along the edges reaches
/// when the faces on the way are small (the targets it leaves out).
constexpr int kFoldRingsReachedForSure = 3;

std::vector<std::pair<Index, Index>> fold_pairs(const ZipMesh& mesh, double eps) {
    std::vector<std::pair<Index, Index>> pairs;
    const double reach = 0.5 * eps, geodesic = 3 * eps;
    const std::size_t nf = mesh.face_count(), nv = mesh.vertex_count();
    // The alive faces by the cells of side 2 reach their boxes overlap: a query of reach around a
    // point reads at most 8 cells (FaceGrid's blocks, made for patches, hold hundreds of faces).
    const double cell = 2 * reach;
    const auto cell_of = [&](double x) { return static_cast<long long>(std::floor(x / cell)); };
    const auto key = [](long long x, long long y, long long z) {
        return (static_cast<std::uint64_t>(x & 0x1FFFFF) << 42) |
               (static_cast<std::uint64_t>(y & 0x1FFFFF) << 21) | static_cast<std::uint64_t>(z & 0x1FFFFF);
    };
    // Each face is listed with its box in single precision, rounded outwards, so that a query sorts
    // out most faces of its cells from the cell's own entries, without reading their corners.
    struct Listed {
        std::array<float, 3> min, max;
        Index face;
    };
    const auto down = [](double x) {
        const auto f = static_cast<float>(x);
        return static_cast<double>(f) > x ? std::nextafter(f, -std::numeric_limits<float>::infinity()) : f;
    };
    const auto up = [](double x) {
        const auto f = static_cast<float>(x);
        return static_cast<double>(f) < x ? std::nextafter(f, std::numeric_limits<float>::infinity()) : f;
    };
    std::unordered_map<std::uint64_t, std::vector<Listed>> cells;
    const auto for_each_cell = [&](const FaceBox& b, auto&& fn) {
        for (long long z = cell_of(b.min.z); z <= cell_of(b.max.z); ++z)
            for (long long y = cell_of(b.min.y); y <= cell_of(b.max.y); ++y)
                for (long long x = cell_of(b.min.x); x <= cell_of(b.max.x); ++x) fn(key(x, y, z));
    };
    for (Index g = 0; g < nf; ++g) {
        if (!mesh.alive(g)) continue;
        const FaceBox b = face_box(mesh, mesh.triangles[g]);
        const Listed entry{
            {down(b.min.x), down(b.min.y), down(b.min.z)}, {up(b.max.x), up(b.max.y), up(b.max.z)}, g};
        for_each_cell(b, [&](std::uint64_t k) { cells[k].push_back(entry); });
    }
    std::vector<std::uint32_t> listed(nf, 0);
    // Stamps instead of clearing per face: a value equal to `stamp` means "set for this face".
    std::vector<std::uint32_t> seen(nf, 0), target(nf, 0), in_ball(nf, 0), vertex_seen(nv, 0), ring(nv, 0),
        ring2(nv, 0);
    std::vector<double> dist(nf, 0), vertex_dist(nv, 0);
    std::uint32_t stamp = 0;
    std::vector<Index> cand, targets, stack, ring_vertices, next_ring;
    using Item = std::pair<double, Index>;
    std::vector<Item> heap;
    const auto centroid = [&](Index f) {
        const Triangle& t = mesh.triangles[f];
        return (mesh.positions[t[0]] + mesh.positions[t[1]] + mesh.positions[t[2]]) / 3.0;
    };
    // The walks and the candidate tests of nearby seam faces meet the same faces again and again:
    // their normals, centroids and edge neighbours are worked out once, when first needed.
    constexpr Index kUnknown = kInvalidIndex - 1;
    std::vector<Vec3> normals(nf), centroids(nf);
    std::vector<std::uint8_t> normal_known(nf, 0), centroid_known(nf, 0);
    std::vector<Index> neighbours(3 * nf, kUnknown);
    const auto normal_of = [&](Index g) -> const Vec3& {
        if (!normal_known[g]) {
            normals[g] = mesh.face_normal(g);
            normal_known[g] = 1;
        }
        return normals[g];
    };
    const auto centroid_of = [&](Index g) -> const Vec3& {
        if (!centroid_known[g]) {
            centroids[g] = centroid(g);
            centroid_known[g] = 1;
        }
        return centroids[g];
    };
    const auto neighbour = [&](Index x, int k) {
        Index& y = neighbours[3 * static_cast<std::size_t>(x) + static_cast<std::size_t>(k)];
        if (y == kUnknown) {
            const Triangle& tx = mesh.triangles[x];
            y = mesh.opposite_face(x, tx[k], tx[(k + 1) % 3]);
        }
        return y;
    };
    // The fans the walks pass, read once (the walks of many seam faces pass each vertex): the alive
    // faces, the other corners with the lengths of the edges to them, and the longest edge of the
    // fan's faces.
    struct Fan {
        std::uint32_t faces_begin, faces_end, corners_begin, corners_end;
        double longest_edge;
    };
    constexpr std::uint32_t kNoFan = std::numeric_limits<std::uint32_t>::max();
    std::vector<std::uint32_t> fan_at(nv, kNoFan);
    std::vector<Fan> fans;
    std::vector<Index> fan_faces;
    std::vector<std::pair<Index, double>> fan_corners;
    const auto fan_of = [&](Index v) {
        if (fan_at[v] == kNoFan) {
            Fan fan{static_cast<std::uint32_t>(fan_faces.size()), 0,
                    static_cast<std::uint32_t>(fan_corners.size()), 0, 0.0};
            mesh.for_each_face_of_vertex(v, [&](Index g) {
                fan_faces.push_back(g);
                const Triangle& u = mesh.triangles[g];
                for (int k = 0; k < 3; ++k) {
                    fan.longest_edge = std::max(
                        fan.longest_edge, distance(mesh.positions[u[k]], mesh.positions[u[(k + 1) % 3]]));
                    const Index w = u[k];
                    if (w == v) continue;
                    bool known = false;
                    for (std::size_t i = fan.corners_begin; i < fan_corners.size(); ++i)
                        known |= fan_corners[i].first == w;
                    if (!known) fan_corners.emplace_back(w, distance(mesh.positions[v], mesh.positions[w]));
                }
            });
            fan.faces_end = static_cast<std::uint32_t>(fan_faces.size());
            fan.corners_end = static_cast<std::uint32_t>(fan_corners.size());
            fan_at[v] = static_cast<std::uint32_t>(fans.size());
            fans.push_back(fan);
        }
        return fans[fan_at[v]];
    };
    for (Index f = 0; f < nf; ++f) {
        if (!mesh.alive(f) || !mesh.face_seam[f]) continue;
        const Vec3 n = mesh.face_normal(f);
        if (squared_norm(n) == 0) continue;
        const Triangle& t = mesh.triangles[f];
        const Vec3 p = centroid(f), r{reach, reach, reach};
        ++stamp;
        cand.clear();
        // A face within reach of p has its box within reach of p: the candidates are the faces whose
        // boxes overlap the box of reach around p (a little wider, far above the rounding of p ± reach).
        const Vec3 wide = 1.0001 * r;
        const std::array<double, 3> lo{p.x - wide.x, p.y - wide.y, p.z - wide.z},
            hi{p.x + wide.x, p.y + wide.y, p.z + wide.z};
        for_each_cell(FaceBox{p - r, p + r}, [&](std::uint64_t k) {
            const auto it = cells.find(k);
            if (it == cells.end()) return;
            for (const Listed& e : it->second) {
                if (e.min[0] > hi[0] || e.max[0] < lo[0] || e.min[1] > hi[1] || e.max[1] < lo[1] ||
                    e.min[2] > hi[2] || e.max[2] < lo[2])
                    continue;
                if (listed[e.face] != stamp) {
                    listed[e.face] = stamp;
                    cand.push_back(e.face);
                }
            }
        });
        // Faces touching the faces around f's corners are two rings from f: the same sheet, as in the
        // check, when those faces are small against the bound (which saves most walks).
        double size = 0;
        ring_vertices.clear();
        for (Index v : t) {
            const Fan fan = fan_of(v);
            size = std::max(size, fan.longest_edge);
            ring[v] = stamp;
            for (std::uint32_t i = fan.corners_begin; i < fan.corners_end; ++i) {
                ring[fan_corners[i].first] = stamp;
                ring_vertices.push_back(fan_corners[i].first);
            }
        }
        const bool ring_small = 4 * size <= geodesic;
        // Further rings by the same argument: a vertex k edges from f's corners is reached along the
        // edges within (p, corner) plus k edges, at most k + 1 times the longest edge of the faces
        // around the vertices on the way; while k + 2 times that is within the bound (the margin
        // covers the rounding), the walk along the edges reaches every face at the vertices of the
        // k-th ring. Such a face is no target that could be left unreached, and a seam face left with
        // no target needs no walk (all ten: 69.6 k -> 10.1 k of 71.3 k seam faces walked from, 2.05 M
        // -> 0.33 M steps along the edges; the first ring alone left 69.6 k).
        bool ring2_small = false;
        if (ring_small) {
            for (Index v : t) ring2[v] = stamp;
            for (Index w : ring_vertices) ring2[w] = stamp;
            double deep_size = size;
            for (int rings = 2; rings <= kFoldRingsReachedForSure; ++rings) {
                for (Index w : ring_vertices) deep_size = std::max(deep_size, fan_of(w).longest_edge);
                if ((rings + 2) * deep_size > geodesic) break;
                ring2_small = true;
                next_ring.clear();
                for (Index w : ring_vertices) {
                    const Fan fan = fan_of(w);
                    for (std::uint32_t i = fan.corners_begin; i < fan.corners_end; ++i) {
                        const Index u = fan_corners[i].first;
                        if (ring2[u] == stamp) continue;
                        ring2[u] = stamp;
                        next_ring.push_back(u);
                    }
                }
                ring_vertices.swap(next_ring);
            }
        }
        targets.clear();
        for (Index g : cand) {
            if (g == f) continue;  // (the cells list alive faces only)
            const Triangle& u = mesh.triangles[g];
            if (ring_small && (ring[u[0]] == stamp || ring[u[1]] == stamp || ring[u[2]] == stamp)) continue;
            if (ring2_small && (ring2[u[0]] == stamp || ring2[u[1]] == stamp || ring2[u[2]] == stamp))
                continue;
            if (std::find(t.begin(), t.end(), u[0]) != t.end() ||
                std::find(t.begin(), t.end(), u[1]) != t.end() ||
                std::find(t.begin(), t.end(), u[2]) != t.end())
                continue;
            if (dot(n, normal_of(g)) <= 0.5) continue;
            const Vec3 a = mesh.positions[u[0]], b = mesh.positions[u[1]], c = mesh.positions[u[2]];
            // The distance to the face's box bounds the distance to the face from below: most
            // candidates are out of reach by it (with a margin far above its rounding).
            double box_distance = 0;
            for (int i = 0; i < 3; ++i) {
                const double below = std::min({a[i], b[i], c[i]}) - p[i],
                             above = p[i] - std::max({a[i], b[i], c[i]});
                const double out = std::max({below, above, 0.0});
                box_distance += out * out;
            }
            if (box_distance > 1.000001 * reach * reach) continue;
            if (spatial::closest_point_on_triangle(p, a, b, c).squared_distance > reach * reach) continue;
            targets.push_back(g);
        }
        if (targets.empty()) continue;
        std::size_t left = 0;
        for (Index g : targets)
            if (target[g] != stamp) {
                target[g] = stamp;
                ++left;
            }
        const auto reach_face = [&](Index x) {
            if (target[x] == stamp) {
                target[x] = 0;
                --left;
            }
        };
        const auto later = [](const Item& x, const Item& y) { return x.first > y.first; };
        // Each walk stops early only when every target is reached, so a target is reached by one of
        // them whatever their order. The walk along the edges first: it reaches the targets on f's
        // own sheet in the fewest steps (all ten: 5.8 M steps between faces -> 2.1 M along edges).
        // Along the mesh's edges from f's corners: every face at a vertex reached is reached.
        heap.clear();
        for (Index v : t) {
            vertex_seen[v] = stamp;
            vertex_dist[v] = distance(p, mesh.positions[v]);
            heap.push_back({vertex_dist[v], v});
        }
        std::make_heap(heap.begin(), heap.end(), later);
        while (!heap.empty() && left > 0) {
            std::pop_heap(heap.begin(), heap.end(), later);
            const auto [d, v] = heap.back();
            heap.pop_back();
            if (d > vertex_dist[v]) continue;
            const Fan fan = fan_of(v);
            for (std::uint32_t i = fan.faces_begin; i < fan.faces_end; ++i) reach_face(fan_faces[i]);
            // Each corner once: the distances, and so the vertices reached, do not depend on the order.
            for (std::uint32_t i = fan.corners_begin; i < fan.corners_end; ++i) {
                const auto [w, length] = fan_corners[i];
                // No way through v shortens the way to a vertex already reached within d.
                if (vertex_seen[w] == stamp && vertex_dist[w] <= d) continue;
                const double dw = d + length;
                if (dw > geodesic) continue;
                if (vertex_seen[w] != stamp || dw < vertex_dist[w]) {
                    vertex_seen[w] = stamp;
                    vertex_dist[w] = dw;
                    heap.push_back({dw, w});
                    std::push_heap(heap.begin(), heap.end(), later);
                }
            }
        }
        // Between edge-adjacent faces, centroid to centroid.
        heap.assign(1, {0.0, f});
        seen[f] = stamp;
        dist[f] = 0;
        while (!heap.empty() && left > 0) {
            std::pop_heap(heap.begin(), heap.end(), later);
            const auto [d, x] = heap.back();
            heap.pop_back();
            if (d > dist[x]) continue;
            reach_face(x);
            const Vec3 cx = centroid_of(x);
            for (int k = 0; k < 3; ++k) {
                const Index y = neighbour(x, k);
                if (y == kInvalidIndex) continue;
                const double dy = d + distance(cx, centroid_of(y));
                if (dy > geodesic) continue;
                if (seen[y] != stamp || dy < dist[y]) {
                    seen[y] = stamp;
                    dist[y] = dy;
                    heap.push_back({dy, y});
                    std::push_heap(heap.begin(), heap.end(), later);
                }
            }
        }
        // Edge-adjacent faces that all pass within half the bound of p: one sheet around p.
        const double within = 0.5 * geodesic;
        stack.assign(1, f);
        in_ball[f] = stamp;
        while (!stack.empty() && left > 0) {
            const Index x = stack.back();
            stack.pop_back();
            reach_face(x);
            for (int k = 0; k < 3; ++k) {
                const Index y = neighbour(x, k);
                if (y == kInvalidIndex || in_ball[y] == stamp) continue;
                in_ball[y] = stamp;
                if (squared_norm(normal_of(y)) == 0) continue;
                const Triangle& u = mesh.triangles[y];
                if (spatial::closest_point_on_triangle(p, mesh.positions[u[0]], mesh.positions[u[1]],
                                                       mesh.positions[u[2]])
                        .squared_distance <= within * within)
                    stack.push_back(y);
            }
        }
        for (Index g : targets)
            if (target[g] == stamp) {
                pairs.emplace_back(f, g);
                break;
            }
    }
    return pairs;
}

/// The regions around the fold pairs, remade as around a crossing pair. Returns the regions remade.
std::size_t remake_seam_folds(ZipMesh& mesh, double eps, std::size_t max_hole_edges, NearFaces& near,
                              SeamRepairReport& report) {
    std::size_t remade = 0;
    for (const auto& [f, g] : fold_pairs(mesh, eps)) {
        if (!mesh.alive(f) || !mesh.alive(g)) continue;  // remade with an earlier pair
        // As for a crossing pair: the seam faces one vertex ring around, then two and three rings
        // with the input faces, and the patch checked against everything near it.
        for (int rings = 1; rings <= kMaxUntangleRings; ++rings) {
            std::vector<Index> seeds;
            for (Index x : {f, g})
                if (mesh.face_seam[x] || rings >= 2) seeds.push_back(x);
            const RemakeRules rules{.may_end_at_border = rings == 1, .check_everything_near = true};
            if (remake_region(mesh, region_around(mesh, seeds, rings, rings >= 2), max_hole_edges, rules,
                              near, report)) {
                ++remade;
                break;
            }
        }
    }
    return remade;
}

}  // namespace

std::size_t untangle_seam(ZipMesh& mesh, std::size_t max_hole_edges, SeamRepairReport& report,
                          MeshFaceGrid* shared_near, double fold_eps) {
    const std::vector<std::uint8_t> alive_before = mesh.face_alive;
    // The seam holes repair left first: a patch is only checked against the faces a few rings around
    // it, and the crossings it might still make are then found and remade with the others.
    NearFaces own(mesh, 0);
    NearFaces& near = shared_near ? *shared_near : own;
    close_seam_holes(mesh, max_hole_edges, near, report);
    std::size_t crossings = 0;
    // The first round looks at the whole seam; later rounds only at the patches the round before
    // made (a pair that could not be remade with two rings around it is not tried again).
    Index first_face = 0;
    for (int round = 0; round < 3; ++round) {
        const std::vector<std::pair<Index, Index>> pairs =
            round == 0 ? crossings_at_seam(mesh, near) : seam_crossings(mesh, first_face, &near);
        first_face = static_cast<Index>(mesh.face_count());
        if (round == 0) crossings = pairs.size();
        if (pairs.empty()) break;
        std::size_t remade = 0;
        for (const auto& [f, g] : pairs) {
            if (!mesh.alive(f) || !mesh.alive(g)) continue;  // remade with an earlier pair
            // The crossing seam faces and the seam faces around them (one vertex ring, then two,
            // then three), so that the hole is bounded by faces that cross nothing. Most tangles
            // that two rings cannot remake are walks that meet a vertex with no way on along the
            // border, or patches that still reach the other sheet; a third ring puts the loop
            // beyond both (all ten: 208 -> 98 crossing pairs). The loop's length (max_hole_edges)
            // bounds the region.
            for (int rings = 1; rings <= kMaxUntangleRings; ++rings) {
                // From the second try on the input faces of the pair and around go too: the crossing
                // is then between an input face and a seam face that cannot be remade around it.
                std::vector<Index> seeds;
                for (Index x : {f, g})
                    if (mesh.face_seam[x] || rings >= 2) seeds.push_back(x);
                if (seeds.empty()) continue;  // two input faces: remade from the second ring on
                const std::vector<Index> faces = region_around(mesh, seeds, rings, rings >= 2);
                // Only a region of seam faces may be cut at a border: input faces are erosion's to drop.
                // But where two input faces of two scans cross, erosion left both, each over the other
                // sheet: the region around them may end at the border (all ten: 1 -> 0 crossing pairs,
                // 3 -> 2 seam holes left; on c51d1e0 5 -> 2 pairs, 89 -> 82 seam-gap edges).
                // The patch is checked against every face near it, not only the rings around: a patch
                // over a wide loop can reach the other scan's sheet away from the seam, and the rounds
                // after would find it crossing that sheet with no region left to remake (all ten: 12 ->
                // 8 crossing pairs, 0.156 -> 0.093 % double layers, 105 -> 97 seam-gap edges).
                const bool two_input_faces = !mesh.face_seam[f] && !mesh.face_seam[g];
                const RemakeRules rules{.may_end_at_border = rings == 1 || two_input_faces,
                                        .check_everything_near = true};
                if (remake_region(mesh, faces, max_hole_edges, rules, near, report)) {
                    ++remade;
                    break;
                }
            }
        }
        remade += remake_tangles(mesh, pairs, max_hole_edges, near, report);
        // A pair that neither its rings nor its tangle remade is tried once more with its first ring,
        // taking with it the faces the removal leaves on their own (see RemakeRules): the pair under
        // resolution, whose first ring left one face alone and whose wider rings reach the output's
        // border. Only now: taken at the first try they change the default's pair (17 more vertices).
        for (const auto& [f, g] : pairs) {
            if (!mesh.alive(f) || !mesh.alive(g)) continue;
            std::vector<Index> seeds;
            for (Index x : {f, g})
                if (mesh.face_seam[x]) seeds.push_back(x);
            if (seeds.empty()) continue;
            const RemakeRules rules{
                .may_end_at_border = true, .check_everything_near = true, .take_faces_left_alone = true};
            remade += remake_region(mesh, region_around(mesh, seeds, 1, false), max_hole_edges, rules, near,
                                    report);
        }
        if (remade == 0) break;
    }
    if (fold_eps > 0) remake_seam_folds(mesh, fold_eps, max_hole_edges, near, report);
    report.fans_removed += separate_touching_fans(mesh, max_hole_edges, near, report);
    report.faces_untangled += remove_faces_left_alone(mesh, alive_before);
    const std::vector<std::vector<Index>> left = seam_holes(mesh, max_hole_edges);
    report.holes_left = static_cast<std::size_t>(std::count_if(
        left.begin(), left.end(), [&](const auto& loop) { return !is_outer_border_of_piece(mesh, loop); }));
    return crossings;
}

}  // namespace meshzipper::zip
