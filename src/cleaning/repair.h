// Seam repair: the guarantee behind the clipping. Where a cut could not be made exactly (a face of B
// the projected border crosses twice, a border that folds over itself), clipping leaves small cracks
// (often between two vertices it made a rounding apart) or a vertex where two fans meet. This pass
// welds those vertices, closes those holes with patches that cross nothing (cleaning/patches.h) and
// separates the fans left, only in the seam, so that the output is always an edge- and vertex-manifold
// mesh; its report counts what it did.
#pragma once

#include "cleaning/crossing_search.h"
#include "core/zip_mesh.h"

#include <meshzipper/zipper.h>

#include <cstddef>
#include <vector>

namespace meshzipper::zip {

/// Welds border vertices made by clipping to a border vertex within `weld_tolerance` (the cracks
/// where the projected border met itself), fills the holes of at most `max_hole_edges` edges that
/// touch the seam (pinched ones included), makes every vertex manifold (small seam fans removed,
/// other extra fans given a vertex of their own) and fills the holes that leaves. Borders of two
/// scans that run side by side at most `join_gap` apart are joined first (join_parallel_borders).
/// Input samples are never moved. `near` (optional): the grid of the mesh's faces the stages after
/// share (the join checks its strips against it; without it, the join makes a grid of its own).
SeamRepairReport repair_seam(ZipMesh& mesh, std::size_t max_hole_edges, double weld_tolerance,
                             double join_gap = 0, MeshFaceGrid* near = nullptr);

/// Turk & Levoy's join of two borders: where the borders of two scans run side by side, facing each
/// other across a gap of at most `max_gap` with no surface between them (erosion left both, and
/// neither overlaps the other, so clipping had nothing to cut), a strip of new triangles between
/// the two border polylines joins them. Nothing is moved. Returns the faces added; the report counts
/// the strips (borders_joined) and their faces (join_triangles).
std::size_t join_parallel_borders(ZipMesh& mesh, double max_gap, SeamRepairReport& report,
                                  MeshFaceGrid* near = nullptr);

/// Faces made here that repeat the corners of another face: a pair that only has each other as
/// neighbours (a closed two-face pillow, what a fully collapsed pocket leaves) goes, otherwise the
/// later copy. Returns the faces removed.
std::size_t remove_duplicate_faces(ZipMesh& mesh);

/// The boundary loops of at most `max_edges` edges that touch the seam (a made vertex or a seam face
/// on them), each in the direction the faces traverse their border edges: the holes repair closes.
std::vector<std::vector<Index>> seam_holes(const ZipMesh& mesh, std::size_t max_edges);

/// Only the vertex part of repair_seam: afterwards every vertex has one fan.
std::size_t split_nonmanifold_vertices(ZipMesh& mesh);

/// One pass of the vertex part of repair_seam over the non-manifold vertices: fans of at most
/// `max_removable` seam faces are removed (the hole they leave is filled later), other extra fans
/// get their own copy of the vertex (counted in report.fans_removed and vertices_split). Visits, in
/// ascending order, the vertices v < vertex_count() whose ZipMesh::fans_changed is set, those
/// above v that a fix at v sets included, exactly as a pass over all vertices would change them: a
/// removal can leave a vertex below v with two fans, flagged for the next pass.
void fix_vertices(ZipMesh& mesh, std::size_t max_removable, SeamRepairReport& report);

/// Reverses small groups of seam faces (at most `max_region_faces`, joined by consistently oriented
/// edges) that most of their neighbours traverse the same way as they do: where clipping or a patch
/// read the orientation of the sheet it joins the wrong way round. Only the order of corners changes,
/// so no face moves, no edge is made and nothing can cross. Input faces are never reversed. Returns
/// the faces reversed.
std::size_t orient_seam_faces(ZipMesh& mesh, std::size_t max_region_faces);

/// After the last cleaning (see zipper()): removes every piece of the mesh (a component, joined through
/// shared vertices, of at most `max_faces` faces) that lies wholly within eps of the rest of the mesh:
/// a few faces of a cut scan that a cut separated from the rest beyond A's border, left on top of the
/// surface (a double layer). A piece over a hole of the rest has samples farther away, and stays.
/// Returns the faces removed.
std::size_t remove_cut_off_pieces(ZipMesh& mesh, double eps, double sample_gap, std::size_t max_faces);

}  // namespace meshzipper::zip
