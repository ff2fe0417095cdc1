// Relaxation of the seam's made vertices (part of §2.3's cleaning). Flips and collapses change only
// connectivity; the slivers left are mostly vertices that clipping put where A's border crossed an
// edge of B, a hair from another vertex or from the line of two others. Such a vertex has no reason
// to be exactly there: sliding it in its tangent plane towards the middle of its neighbours opens the
// sliver, as long as no face turns over and the faces around it get better, not worse. Input samples
// never move.
#pragma once

#include "core/zip_mesh.h"

#include <cstddef>

namespace meshzipper::zip {

class MeshFaceGrid;

/// Moves the vertices made by refinement and clipping (vertex_original == 0, not on a border, in the
/// seam) a fraction of the way to the centroid of their neighbours, within their tangent plane and by
/// at most `max_step`, when that raises the smallest angle of their faces and turns none by more than
/// 60°. `rounds` sweeps; returns the number of moves. The faces of the moved vertices are listed again
/// in `near`, if given.
std::size_t relax_made_vertices(ZipMesh& mesh, double max_step, int rounds, MeshFaceGrid* near = nullptr);

}  // namespace meshzipper::zip
