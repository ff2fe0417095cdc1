// Patches for holes in the working mesh, and the exact crossing tests they are checked with. Seam
// repair closes the cracks clipping left with them; untangling closes the regions it remakes around a
// crossing. A patch is refused when it would reuse an edge the mesh already has, repeat a face, or
// pass through the surface around the hole: a hole is better left open than closed through the other
// sheet of a seam.
#pragma once

#include "cleaning/crossing_search.h"
#include "core/zip_mesh.h"

#include <meshzipper/zipper.h>

#include <utility>
#include <vector>

namespace meshzipper::zip {

/// The border vertex after v along the border, coming from `prev` (the face on the left traverses
/// v -> next), or kInvalidIndex when v has no outgoing border edge. At a pinch (several outgoing
/// border edges) the hole that arrives along prev -> v leaves by the first outgoing edge met turning
/// counter-clockwise from v -> prev about the vertex normal. prev = kInvalidIndex: only a vertex
/// with one outgoing border edge has an answer.
Index next_on_border(const ZipMesh& mesh, Index v, Index prev);

/// Zero area up to rounding (against the longest edge squared, as check_mesh judges it, with a margin).
bool is_sliver(const ZipMesh& mesh, const Triangle& t);

/// Whether two triangles of the mesh cross, with exact predicates. Corners at one position count as
/// shared; triangles sharing an edge cross only when they fold onto each other, triangles sharing a
/// corner when an edge of one opposite it passes through the other.
bool triangles_cross(const ZipMesh& mesh, const Triangle& f, const Triangle& g);

/// The alive faces within `rings` vertex rings of the given vertices, ascending.
std::vector<Index> faces_around(const ZipMesh& mesh, const std::vector<Index>& vertices, int rings);

/// The faces within three rings of a hole, which its patches are checked against (with their
/// boxes): found when a patch is first checked, and kept for the next patch tried for the same hole
/// as long as the mesh's faces have not changed (the patch functions below change nothing when they
/// return false).
struct FacesAroundHole {
    bool found = false;
    std::vector<Index> faces;
    std::vector<FaceBox> boxes;
};

/// Closes the hole bounded by `loop` (in the direction the faces around traverse it) with CGAL's
/// minimum-weight triangulation. `allow_flat` admits zero-area triangles (a crack whose sides are
/// collinear has no other patch). False, and nothing changed, when the patch does not fit.
/// `around` (optional): the faces around the loop, kept between the patches tried for it.
bool fill_hole(ZipMesh& mesh, const std::vector<Index>& loop, SeamRepairReport& report,
               bool allow_flat = true, FacesAroundHole* around = nullptr);
/// The same with a fan from one of the loop's corners (the best-shaped one that fits): where the
/// minimum-weight patch picks a diagonal the mesh already has.
bool fan_from_corner(ZipMesh& mesh, const std::vector<Index>& loop, SeamRepairReport& report,
                     bool allow_flat = true, FacesAroundHole* around = nullptr);
/// The last resort: a fan around a new vertex at the loop's centroid, only where no fan triangle
/// faces against the rim and nothing is crossed.
bool fan_hole(ZipMesh& mesh, const std::vector<Index>& loop, SeamRepairReport& report,
              FacesAroundHole* around = nullptr);

}  // namespace meshzipper::zip
