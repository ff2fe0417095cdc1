// Untangling (after cleaning): the two sheets of a seam interpenetrate by their noise, and a cut that
// runs through both can leave a seam face crossing the surface. Each crossing is remade: the seam faces
// around it are removed and the hole is closed by a patch that crosses nothing; where no hole can be
// closed that way, the faces are put back. A region of seam faces that reaches the mesh's border is
// remade to end there (the border is a real boundary: only what the removal opened is closed). Then
// the seam holes repair had to leave are tried again, with the seam faces around them remade, and
// fans that touch another part of the surface at one point (split bowties) are removed.
// Input samples inside a remade region are no longer used (the region lies in the overlap, where the
// other scan stands for them); the report counts them.
#pragma once

#include "core/zip_mesh.h"

#include <meshzipper/zipper.h>

#include <cstddef>
#include <utility>
#include <vector>

namespace meshzipper::zip {

class MeshFaceGrid;

/// Pairs of faces (f < g) that cross (exact predicates), one of them a seam face with an index of at
/// least `first_face`. `near`, when given, must list every alive face where it is now.
std::vector<std::pair<Index, Index>> seam_crossings(const ZipMesh& mesh, Index first_face = 0,
                                                    MeshFaceGrid* near = nullptr);

/// Remakes the regions around crossing seam faces, and around input faces of two scans crossing beside
/// the seam (one vertex ring of seam faces around the pair, then two and three rings with the input faces
/// on later tries), a few rounds, after closing the seam holes repair left (report.holes_left is
/// recounted); the pairs that cannot be remade one by one are remade as tangles (pairs sharing a face or a
/// corner, one region). Then removes all but one of the fans at one
/// point. Holes of at most `max_hole_edges` edges. Returns the crossing pairs found at the start; the report
/// counts the faces remade and the samples dropped. `near`: the grid of the mesh's faces that the
/// patches are checked against, shared with the stages around (one of its own when null).
///
/// With `fold_eps` > 0, before the fans: the regions around seam faces lying within fold_eps / 2 over
/// another face facing the same way, not within 3 fold_eps of it over the mesh (a sheet folded over
/// another without crossing it: the double layers of the tests), are remade as around a crossing pair.
std::size_t untangle_seam(ZipMesh& mesh, std::size_t max_hole_edges, SeamRepairReport& report,
                          MeshFaceGrid* near = nullptr, double fold_eps = 0);

/// Where two used vertices sit at one position, the faces of all fans but one are remade away, smallest
/// first, with the faces around a fan that cannot be remade alone (as untangle_seam does last). Returns
/// the fans removed.
std::size_t remove_touching_fans(ZipMesh& mesh, std::size_t max_hole_edges, SeamRepairReport& report,
                                 MeshFaceGrid* near = nullptr);

}  // namespace meshzipper::zip
