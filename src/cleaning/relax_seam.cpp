#include "cleaning/relax_seam.h"

#include "cleaning/crossing_search.h"
#include "cleaning/patches.h"
#include "core/geometry.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <optional>
#include <unordered_set>
#include <vector>

namespace meshzipper::zip {
namespace {

/// The smallest angle over v's faces with v at `at`, or -1 when a face would turn over (its normal
/// more than 60° from where it is now) or become degenerate. With `at_least`, also -1 as soon as a
/// face's angle is below it (the caller only wants a fan that good).
///
/// The same number as the minimum of min_angle_deg over the faces, with one atan2 for most fans
/// instead of one per face: a face whose smallest corner (smallest_corner) is certainly larger than
/// the smallest corner so far, by the test of corner_angles (the sign of sin(θ − θmin) against a
/// margin of 1e-9 rad, which no rounding of the two atan2 reverses), cannot lower the minimum and is
/// not measured. (The minimum only falls, so the test against `at_least` after every face that
/// lowers it is the test after every face.)
double fan_quality(const ZipMesh& mesh, Index v, Vec3 at, const std::vector<Index>& faces,
                   double at_least = -1) {
    constexpr double kDegreesPerRadian = 57.29577951308232;  // as min_angle_deg
    constexpr double kMargin = 1e-9;                         // as corner_angles
    double smallest = 180;
    bool corner_known = false;  // the smallest corner so far as (|u x v|, u . v)
    double smallest_sine = 0, smallest_cosine = 0;
    // With v where it is, each face's normal is face_normal(f) itself, to the bit (the same corners,
    // the same formula), and its dot with itself is 1 up to rounding: no face turns, and the normals
    // are not computed a second time.
    const bool moved = !(at == mesh.positions[v]);
    for (Index f : faces) {
        const Triangle& t = mesh.triangles[f];
        std::array<Vec3, 3> p{};
        for (int j = 0; j < 3; ++j) p[j] = t[j] == v ? at : mesh.positions[t[j]];
        const Vec3 n = cross(p[1] - p[0], p[2] - p[0]);
        if (!(squared_norm(n) > 0)) return -1;
        if (moved && dot(normalized(n), mesh.face_normal(f)) < 0.5) return -1;
        double sine = 0, cosine = 0;
        double angle = 0;
        if (smallest_corner(p[0], p[1], p[2], sine, cosine)) {
            if (corner_known) {
                const double x = smallest_cosine * sine, y = smallest_sine * cosine;
                const double scale =
                    (std::fabs(smallest_cosine) + smallest_sine) * (std::fabs(cosine) + sine);
                if (x - y > kMargin * scale) continue;  // θmin < θ
            }
            angle = std::atan2(sine, cosine) * kDegreesPerRadian;
            if (!(angle < smallest)) continue;
            corner_known = true;
            smallest_sine = sine;
            smallest_cosine = cosine;
        } else {
            angle = min_angle_deg(p[0], p[1], p[2]);
            if (!(angle < smallest)) continue;
            corner_known = false;  // a corner that corner_angles measures: compared by its angle only
        }
        smallest = angle;
        if (smallest < at_least) return -1;
    }
    return smallest;
}

}  // namespace

std::size_t relax_made_vertices(ZipMesh& mesh, double max_step, int rounds, MeshFaceGrid* near) {
    constexpr double kStep = 0.5;        // fraction of the way to the neighbours' centroid
    constexpr double kMinGainDeg = 0.5;  // a move must raise the smallest angle by this much
    // Only positions change below, so which vertices may move is settled once: made, in the seam,
    // with a fan of three faces or more and not on a border.
    std::vector<Index> candidates;
    for (Index v = 0; v < mesh.vertex_count(); ++v) {
        if (mesh.vertex_original[v] || mesh.vertex_faces[v].empty()) continue;
        bool seam = false;
        std::size_t fan = 0;
        mesh.for_each_face_of_vertex(v, [&](Index f) {
            seam |= mesh.face_seam[f] != 0;
            ++fan;
        });
        if (seam && fan >= 3 && !mesh.is_border_vertex(v)) candidates.push_back(v);
    }
    std::vector<Vec3> start;
    for (Index v : candidates) start.push_back(mesh.positions[v]);

    std::size_t moves = 0;
    std::vector<Index> faces, ring;
    // A vertex is looked at again only when it or a neighbour moved since it was last looked at:
    // else the same positions give the same step and the same refusal. When only the vertex itself
    // moved, its fan's quality where it is now is the one it moved for (`quality_here`).
    constexpr std::uint8_t kStill = 0, kNeighbourMoved = 1, kOnlyItMoved = 2;
    std::vector<std::uint8_t> stirred(mesh.vertex_count(), kNeighbourMoved);
    std::vector<double> quality_here(candidates.size(), 0);
    for (int round = 0; round < rounds; ++round) {
        std::size_t moved = 0;
        for (std::size_t i = 0; i < candidates.size(); ++i) {
            const Index v = candidates[i];
            if (stirred[v] == kStill) continue;
            const bool quality_known = stirred[v] == kOnlyItMoved;
            stirred[v] = kStill;
            faces.clear();
            mesh.for_each_face_of_vertex(v, [&](Index f) { faces.push_back(f); });
            Vec3 centroid{}, normal{};
            ring.clear();
            for (Index f : faces) {
                const Triangle& t = mesh.triangles[f];
                normal += cross(mesh.positions[t[1]] - mesh.positions[t[0]],
                                mesh.positions[t[2]] - mesh.positions[t[0]]);
                for (Index x : t)
                    if (x != v) ring.push_back(x);
            }
            std::sort(ring.begin(), ring.end());
            ring.erase(std::unique(ring.begin(), ring.end()), ring.end());
            for (Index x : ring) centroid += mesh.positions[x];
            centroid = centroid / static_cast<double>(ring.size());
            const Vec3 n = normalized(normal);
            const Vec3 p = mesh.positions[v];
            Vec3 d = kStep * (centroid - p);
            d = d - dot(d, n) * n;  // stay in the tangent plane: the surface does not move
            const double len = norm(d);
            if (!(len > 0)) continue;
            if (len > max_step) d = (max_step / len) * d;
            // (The quality it moved for was measured with the same corners and the same faces, whose
            // normals there are those of the corners: the same number.)
            const double before = quality_known ? quality_here[i] : fan_quality(mesh, v, p, faces);
            const double after = fan_quality(mesh, v, p + d, faces, before + kMinGainDeg);
            if (after < 0 || after < before + kMinGainDeg) continue;
            mesh.positions[v] = p + d;
            for (Index x : ring) stirred[x] = kNeighbourMoved;
            stirred[v] = kOnlyItMoved;
            quality_here[i] = after;
            ++moved;
        }
        moves += moved;
        if (moved == 0) break;
    }
    // At a seam the two sheets are a noise apart, and a slide can push a face through the other
    // sheet: every moved vertex of a face that crosses another is put back, until no moved vertex is
    // in a crossing (a crossing that was there before the moves only costs the moves near it).
    // Only the first pass searches all moved faces. A later pass keeps the crossings found before
    // between faces that did not change and searches again only around the vertices just put back:
    // what it finds is what a search of all the faces still moved would find.
    const auto moved_faces = [&]() {
        std::vector<Index> out;
        for (std::size_t i = 0; i < candidates.size(); ++i)
            if (!(mesh.positions[candidates[i]] == start[i]))
                mesh.for_each_face_of_vertex(candidates[i], [&](Index f) { out.push_back(f); });
        std::sort(out.begin(), out.end());
        out.erase(std::unique(out.begin(), out.end()), out.end());
        return out;
    };
    // The search looks only at the faces that `near` lists around the faces it is asked about, so
    // the faces of every vertex that moved, and of every vertex put back, are listed again where
    // they are now before it runs (which also leaves `near` right for the stages after).
    for (std::size_t i = 0; i < candidates.size(); ++i)
        if (near && !(mesh.positions[candidates[i]] == start[i])) near->relist_faces_of(candidates[i]);
    // With `near`, the first search is of the whole seam band (BandCrossings), kept up to date as
    // vertices are put back, so that untangling, which searches the band after the cleaning that
    // follows, looks only at the faces made since (the pair: cleaning + untangling 100 -> 90 ms). The pairs
    // with a moved face and a seam face among the band's are what a search of the moved faces finds: each
    // moved face is in the band, its moved vertex a corner of a seam face as every candidate is.
    std::optional<BandCrossings>* const band = near ? &near->band_crossings : nullptr;
    if (band) band->reset();  // the vertices moved: pairs found before are no longer right
    const auto with_seam_face = [&](const std::pair<Index, Index>& p) {
        return mesh.face_seam[p.first] || mesh.face_seam[p.second];
    };
    const auto search = [&](const std::vector<Index>& asked) {
        if (!band || !*band) return crossings_of(mesh, asked, false, near ? &near->grid() : nullptr);
        std::vector<std::pair<Index, Index>> found = (*band)->refresh_moved(mesh, asked, near->grid());
        std::erase_if(found, [&](const std::pair<Index, Index>& p) { return !with_seam_face(p); });
        return found;
    };
    const auto in = [](const std::vector<Index>& sorted, Index f) {
        return std::binary_search(sorted.begin(), sorted.end(), f);
    };
    std::vector<Index> moved = moved_faces();
    std::vector<std::pair<Index, Index>> crossings;
    if (!moved.empty() && band) {
        band->emplace(mesh, near->grid());
        for (const auto& p : (*band)->pairs())
            if (with_seam_face(p) && (in(moved, p.first) || in(moved, p.second))) crossings.push_back(p);
    } else if (!moved.empty()) {
        crossings = search(moved);
    }
    for (int pass = 0; pass < 4; ++pass) {
        if (moved.empty()) break;
        std::unordered_set<Index> undo;
        for (const auto& [f, g] : crossings)
            for (Index x : {f, g})
                for (Index v : mesh.triangles[x]) undo.insert(v);
        std::vector<Index> changed;  // the faces of the vertices put back
        for (std::size_t i = 0; i < candidates.size(); ++i)
            if (undo.count(candidates[i]) && !(mesh.positions[candidates[i]] == start[i])) {
                mesh.positions[candidates[i]] = start[i];
                if (near) near->relist_faces_of(candidates[i]);
                --moves;
                mesh.for_each_face_of_vertex(candidates[i], [&](Index f) { changed.push_back(f); });
            }
        if (changed.empty()) break;
        std::sort(changed.begin(), changed.end());
        changed.erase(std::unique(changed.begin(), changed.end()), changed.end());
        if (pass == 3) {
            // The last vertices put back: no search for the relaxation, but the band's pairs follow.
            if (band && *band) (*band)->refresh_moved(mesh, changed, near->grid());
            break;
        }
        moved = moved_faces();
        // The faces still moved are among those of the pass before, and a pair of unchanged faces
        // crosses as it did then.
        std::erase_if(crossings, [&](const std::pair<Index, Index>& p) {
            return in(changed, p.first) || in(changed, p.second) ||
                   (!in(moved, p.first) && !in(moved, p.second));
        });
        for (const auto& p : search(changed))
            if (in(moved, p.first) || in(moved, p.second)) crossings.push_back(p);
        std::sort(crossings.begin(), crossings.end());
        crossings.erase(std::unique(crossings.begin(), crossings.end()), crossings.end());
    }
    return moves;
}

}  // namespace meshzipper::zip
