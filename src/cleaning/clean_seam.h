// Seam cleaning (Marras et al. 2010, §2.3): repair the poorly shaped triangles that refinement and
// retriangulation made, and only there (the faces ZipMesh::face_seam marks, and their neighbours).
#pragma once

#include "core/zip_mesh.h"

#include <meshzipper/params.h>
#include <meshzipper/zipper.h>

namespace meshzipper::zip {

class MeshFaceGrid;

/// Edge flips that raise the minimum angle (Delaunay-like, only between nearly coplanar faces, never
/// flipping a normal), collapses of tiny edges onto a kept vertex and removals of a vertex with its
/// star triangulated anew, limited to the seam band. An original sample is never moved; a collapse
/// or a removal may take a vertex made by clipping and, for a bad face nothing else repairs, a
/// redundant input sample (one the new faces pass within 0.2 ε of; see
/// SeamCleaningParams::remove_redundant_samples). The mesh stays edge-manifold and conforming.
/// `spacing` is the typical edge length (to tell a tiny edge), `epsilon` the zippering distance.
/// `final_pass`: the cleaning after the seam was untangled. Every operation is also checked to make
/// no face that crosses another, and a vertex whose star no collapse improves may be removed with
/// its star triangulated anew (same rules as a collapse), as may a cluster of made vertices joined
/// by edges under 0.1 ε, or a border vertex within the same offsets of its fan's link, with its fan.
SeamCleaningReport clean_seam(ZipMesh& mesh, const SeamCleaningParams& params, double spacing, double epsilon,
                              bool final_pass = false);

/// clean_seam without its two measures of the seam's angles (the report's histograms and fractions
/// stay empty): for a caller that cleans several times and measures once before and once after.
/// `near`: the grid of the mesh's faces that the crossing checks use, shared with the stages around
/// (one of its own when null).
SeamCleaningReport clean_seam_unmeasured(ZipMesh& mesh, const SeamCleaningParams& params, double spacing,
                                         double epsilon, bool final_pass = false,
                                         MeshFaceGrid* near = nullptr);

/// The histogram (10° bins, [0,10) ... [50,60]) of minimum angles of the alive seam faces, and the
/// fraction above 10°.
void seam_angle_statistics(const ZipMesh& mesh, std::vector<std::size_t>& histogram,
                           double& fraction_above_10);

}  // namespace meshzipper::zip
