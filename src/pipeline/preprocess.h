// Repairs of raw range-grid triangulations before zippering: bowtie vertices split, faces on
// non-manifold edges, degenerate and duplicate faces, and tiny components removed. Raw grids have
// all of these (the bunny pair alone has about 50 bowties per scan), and every later stage assumes a
// manifold mesh with boundary.
#pragma once

#include <meshzipper/params.h>
#include <meshzipper/scan.h>
#include <meshzipper/zipper.h>

namespace meshzipper::zip {

/// Repairs one mesh in place; vertices that end up unused stay in the mesh (the caller decides).
/// Split vertices copy all properties and provenance of the original.
/// \pre validate_layout(mesh) passes (zipper() checks every scan before it preprocesses them).
void preprocess_mesh(TriangleMesh& mesh, const PreprocessParams& params, PreprocessReport& report);

/// preprocess_mesh on every scan (the same precondition for each).
PreprocessReport preprocess_scans(std::vector<Scan>& scans, const PreprocessParams& params);

}  // namespace meshzipper::zip
