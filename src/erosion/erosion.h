// Border erosion (Marras et al. 2010, §2.1): one priority queue over the border faces of all scans,
// lowest quality first; a face is removed when every point of a uniform sampling of it projects on
// another scan (closer than ε, closest point not on that scan's border, as that scan is now).
#pragma once

#include "core/zip_mesh.h"
#include "spatial/face_index.h"

#include <meshzipper/params.h>
#include <meshzipper/zipper.h>

#include <vector>

namespace meshzipper::zip {

/// Per-face quality under the criterion (higher survives). One small function per criterion in
/// src/erosion/quality.cpp. `eps` is the projection distance.
std::vector<double> face_quality(const ZipMesh& mesh, QualityCriterion criterion, const ErosionParams& params,
                                 double eps);

/// The samples of face f: a barycentric grid of n+1 points per edge (n = number of segments),
/// n chosen so that neighbouring samples are at most `max_gap` apart.
std::vector<Vec3> face_samples(const ZipMesh& mesh, Index f, double max_gap);

/// True when every sample of face f projects on one of the scans in `others` (each sample may use a
/// different scan). `indices[s]` indexes scan s.
bool is_redundant(const ZipMesh& mesh, Index f, const std::vector<spatial::FaceIndex>& indices,
                  const std::vector<Index>& others, double eps, double max_gap, std::size_t* samples_tested = nullptr);

/// Runs the erosion. `overlaps[s]` lists the scans whose bounding boxes (grown by ε) overlap scan s.
/// Ties in quality are broken by scan id then face id, so the result is deterministic.
ErosionReport erode_borders(ZipMesh& mesh, const std::vector<spatial::FaceIndex>& indices,
                            const std::vector<std::vector<Index>>& overlaps, double eps, const ErosionParams& params);

}  // namespace meshzipper::zip
