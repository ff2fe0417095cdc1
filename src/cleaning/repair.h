// Seam repair: the guarantee behind the clipping. Where a cut could not be made exactly (a face of B
// the projected border crosses twice, a border that folds over itself), clipping leaves a small hole
// or a vertex where two fans meet. This pass closes those holes and separates those fans, only in the
// seam, so that the output is always an edge- and vertex-manifold mesh; its report counts what it did.
#pragma once

#include "core/zip_mesh.h"

#include <meshzipper/zipper.h>

#include <cstddef>
#include <utility>
#include <vector>

namespace meshzipper::zip {


/// Welds border vertices made by clipping to a border vertex within `weld_tolerance` (the cracks
/// where the projected border met itself), then fills the holes of at most `max_hole_edges` edges that touch the seam (CGAL's minimum-weight hole
/// triangulation) and makes every vertex manifold (small seam fans removed, other extra fans given a
/// vertex of their own). Vertices are never moved.
SeamRepairReport repair_seam(ZipMesh& mesh, std::size_t max_hole_edges, double weld_tolerance);

/// Pairs of faces (f < g) that cross (exact predicates), one of them a seam face with an index of at
/// least `first_face`.
std::vector<std::pair<Index, Index>> seam_crossings(const ZipMesh& mesh, Index first_face = 0);
/// Pairs of faces (f < g) that cross, f or g one of `faces`, at least one of them a seam face.
std::vector<std::pair<Index, Index>> crossings_of(const ZipMesh& mesh, const std::vector<Index>& faces);

/// Where seam faces cross the surface (the two sheets of a seam interpenetrate, and clipping's cut
/// runs through both): the crossing seam faces and the seam faces around them are removed and the
/// hole is closed again with a patch that crosses nothing; a few rounds. Returns the crossing pairs
/// found at the start.
std::size_t untangle_seam(ZipMesh& mesh, std::size_t max_hole_edges, SeamRepairReport& report);

/// Faces made here that repeat the corners of another face: a pair that only has each other as
/// neighbours (a closed two-face pillow, what a fully collapsed pocket leaves) goes, otherwise the
/// later copy. Returns the faces removed.
std::size_t remove_duplicate_faces(ZipMesh& mesh);

/// Only the vertex part of repair_seam: afterwards every vertex has one fan.
std::size_t split_nonmanifold_vertices(ZipMesh& mesh);

}  // namespace meshzipper::zip
