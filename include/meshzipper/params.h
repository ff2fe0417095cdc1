// Parameters of the zipperer, one struct per stage, gathered in ZipperParams. Every field states its
// meaning, unit and default.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

namespace meshzipper {

/// A length given absolutely, as a percentage of the bounding-box diagonal of all scans, or as a
/// multiple of the scans' sample spacing (the median edge length of the input scans).
struct Length {
    enum class Unit { Absolute, PercentOfDiagonal, TimesSpacing };
    double value = 0;
    Unit unit = Unit::Absolute;

    static Length absolute(double v) { return {v, Unit::Absolute}; }
    static Length percent_of_diagonal(double v) { return {v, Unit::PercentOfDiagonal}; }
    static Length times_spacing(double v) { return {v, Unit::TimesSpacing}; }
    double resolve(double diagonal, double spacing) const {
        switch (unit) {
            case Unit::Absolute:
                return value;
            case Unit::PercentOfDiagonal:
                return value * diagonal / 100.0;
            case Unit::TimesSpacing:
                return value * spacing;
        }
        return value;
    }
};

/// Which face of an overlap survives erosion: the queue removes the lowest quality first
/// (Marras et al. 2010, §2.1).
enum class QualityCriterion {
    Default,         ///< view angle × distance from the border, as Turk & Levoy weight their samples
    Order,           ///< earlier scans win (keep A over B)
    ReverseOrder,    ///< later scans win (keep B over A)
    BorderDistance,  ///< distance from the scan's own border wins (the frontier runs mid-way)
    Confidence,      ///< per-vertex "confidence"/"quality" from the file wins
    ViewAngle,       ///< faces seen head-on by their scanner win
    AspectRatio,     ///< well-shaped faces win
    Resolution,      ///< the finer scan wins
};

/// "default", "order", "reverse-order", "border-distance", "confidence", "view-angle",
/// "aspect-ratio", "resolution".
std::string_view criterion_name(QualityCriterion c);
std::optional<QualityCriterion> parse_criterion(std::string_view name);
/// True when the criterion looks at the order of the inputs (the output then depends on it).
bool criterion_depends_on_order(QualityCriterion c);

/// Repairs of raw range-grid triangulations before zippering.
struct PreprocessParams {
    bool split_nonmanifold_vertices = true;  ///< duplicate bowtie vertices so every vertex is one fan
    bool remove_nonmanifold_edges = true;    ///< drop faces on edges with more than two faces
    std::size_t min_component_faces = 50;    ///< drop smaller connected components (never a scan's largest)
    bool remove_degenerate_faces = true;     ///< zero-area faces
    bool remove_duplicate_faces = true;
    /// Before splitting, close a bowtie of two fans with one triangle where the wedge between them
    /// allows a well-shaped one that continues both fans (the grid cell the scanner dropped there).
    bool fill_bowtie_wedges = true;
};

struct ErosionParams {
    QualityCriterion criterion = QualityCriterion::Default;
    /// Samples per face: each face is sampled on a barycentric grid fine enough that two neighbouring
    /// samples are at most this fraction of min(ε, the other scans' spacing) apart, so that a big face
    /// over a fine scan is tested everywhere (Figure 1-2 of the paper). Smaller is denser.
    double sample_spacing_factor = 0.5;
    /// Border distance (for the criteria that use it) saturates at this many sample spacings.
    double border_distance_saturation = 8.0;
    /// Run the redundancy tests of the faces waiting in the queue ahead, in parallel (on the threads
    /// ZipperParams::threads allows), so that the sequential queue mostly finds their answers made.
    /// The result is the same either way. Off by default: it costs more CPU time in all (answers go
    /// stale when their face of the other scan is eroded first, and the sequential test still reads
    /// them), so it only pays with idle cores; on 2 cores shared with other work it did not.
    bool look_ahead = false;
};

struct ClipParams {
    /// Refinement stops splitting a border edge shorter than this fraction of the local edge length of
    /// the other scan (guards against endless splitting at a vertex of the other scan).
    double min_split_fraction = 1e-3;
    bool enabled = true;
};

struct SeamCleaningParams {
    bool enabled = true;
    /// Seam triangles with a minimum angle below this (degrees) are repaired.
    double min_angle_deg = 10.0;
    /// Edge flips are only done when the two faces are this close to coplanar (degrees between normals).
    double max_flip_dihedral_deg = 30.0;
    /// Also slide the vertices that clipping made (never an input sample) in their tangent plane
    /// towards their neighbours' centroid where that opens a sliver, then flip and collapse again.
    bool relax_made_vertices = true;
    /// Where a bad seam face has no made vertex to remove, remove one of its input samples when it is
    /// redundant: the faces that replace its fan pass within 0.2 ε of it and cross nothing. No
    /// sample moves; a removed one is left out of the output (SeamCleaningReport::samples_removed).
    bool remove_redundant_samples = true;
};

struct ZipperParams {
    /// The distance ε under which a point projects on another scan. Default: 3 × the median edge length
    /// of the input scans (pooled over their faces, so a fine scan beside a coarse one sets it): larger
    /// than the alignment error and noise of a good registration (the bunny scans agree to about
    /// 0.2 × spacing) but smaller than the features of the object.
    Length epsilon = Length::times_spacing(3.0);
    PreprocessParams preprocess;
    ErosionParams erosion;
    ClipParams clip;
    SeamCleaningParams cleaning;
    /// Worker threads for the parallel parts (today only the spatial index builds run in parallel; the
    /// stages themselves are sequential); 0 = all cores.
    int threads = 0;
    /// Run the validation checks after every stage and throw InternalError when one breaks.
    bool check_invariants = false;
    /// Called with a stage name and a fraction done in [0,1]; may be empty.
    std::function<void(std::string_view stage, double fraction)> progress;
};

}  // namespace meshzipper
