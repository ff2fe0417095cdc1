// FaceIndex on Embree 3: a BVH over the faces of one scan, queried with rtcPointQuery. Embree only
// prunes; every distance is computed here in double precision by closest_point_on_triangle, so the
// answer is the exact closest point of the double-precision mesh, not of a float copy.
//
// Why a user geometry and not Embree's triangle geometry: the bounds of a user primitive are ours to
// give, so each box is the double-precision triangle's box rounded outwards to float, and no face can
// be pruned by float rounding. Embree would also be free to drop degenerate triangles of a triangle
// geometry, while a sliver face must still be found (it may be the closest one).
#include "spatial/face_index.h"

#include <meshzipper/errors.h>

#include <embree3/rtcore.h>

#include <algorithm>
#include <bit>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

namespace meshzipper::spatial {

namespace {

// One Embree device for the whole process: creating a device starts Embree's thread pool, far more
// costly than building one scan's BVH. Embree devices are thread-safe.
RTCDevice shared_device() {
    static RTCDevice device = [] {
        RTCDevice d = rtcNewDevice(nullptr);
        if (!d)
            throw InternalError("Embree: rtcNewDevice failed (error " +
                                std::to_string(rtcGetDeviceError(nullptr)) + ")");
        return d;
    }();
    return device;
}

// The two roundings below choose between the nearest float and its neighbour by a select, not a
// branch: which one it is depends on the coordinate's low bits, a coin toss for the branch
// predictor, and the box build makes six of them per face.

float round_down(double v) {
    const auto f = static_cast<float>(v);
    // Every box corner is rounded down: the next float down is the bit pattern one away from zero
    // for a negative f (-0 included), one toward zero for a positive one, and the smallest negative
    // subnormal for +0; the same as nextafter towards -inf, without libm's call.
    const auto bits = std::bit_cast<std::uint32_t>(f);
    const std::uint32_t below = (bits & 0x80000000u) ? bits + 1 : (bits == 0 ? 0x80000001u : bits - 1);
    return static_cast<double>(f) > v ? std::bit_cast<float>(below) : f;
}

float round_up(double v) {
    const auto f = static_cast<float>(v);
    // Every query rounds its radius up, every box corner too: the next float up is the next bit
    // pattern for a positive f (+0 included; FLT_MAX's is +inf), the one before for a negative one,
    // and the smallest positive subnormal for -0; the same as nextafter towards +inf, without libm's
    // call (f is never NaN: zipper() admits finite coordinates only).
    const auto bits = std::bit_cast<std::uint32_t>(f);
    const std::uint32_t above = (bits & 0x80000000u) ? (bits == 0x80000000u ? 1u : bits - 1) : bits + 1;
    return static_cast<double>(f) < v ? std::bit_cast<float>(above) : f;
}

/// std::min({a, b, c}) and std::max({a, b, c}) (the first of equal ones, as they take it) in a form
/// the compiler turns into minsd and maxsd rather than a loop over an initializer list.
double min3(double a, double b, double c) {
    double m = a;
    m = b < m ? b : m;
    return c < m ? c : m;
}

double max3(double a, double b, double c) {
    double m = a;
    m = m < b ? b : m;
    return m < c ? c : m;
}

double max_abs(Vec3 p) { return max3(std::fabs(p.x), std::fabs(p.y), std::fabs(p.z)); }

/// A face's box rounded outwards to float, as Embree is given it.
struct FloatBox {
    float lower[3], upper[3];
};

/// A face's box rounded outwards to float; `extent` grows to the face's max |coordinate|.
FloatBox float_box(Vec3 p, Vec3 q, Vec3 r, double& extent) {
    // std::min/max, not Box3::add: fmin and fmax are libm calls (half the build's time went to them),
    // and they differ only for NaN coordinates, which zipper() rejects before any index is built.
    const Vec3 lo{min3(p.x, q.x, r.x), min3(p.y, q.y, r.y), min3(p.z, q.z, r.z)};
    const Vec3 hi{max3(p.x, q.x, r.x), max3(p.y, q.y, r.y), max3(p.z, q.z, r.z)};
    // The largest |coordinate| of the corners is that of the box's lowest or highest one.
    extent = max3(extent, max_abs(lo), max_abs(hi));
    return {{round_down(lo.x), round_down(lo.y), round_down(lo.z)},
            {round_up(hi.x), round_up(hi.y), round_up(hi.z)}};
}

/// The most faces per Embree primitive: a run of consecutive faces of the list that all share a
/// vertex with its first face (neighbours in a range grid's triangulation, or along a border that
/// refinement split) has one box. The BVH of fewer leaves builds in less than half the time
/// (pair: index 0.029 -> 0.013 s CPU) and answers as fast (pair: erosion's queries 37.4 M
/// instructions either way). The runs must be compact: four faces in list order, taken across the
/// jumps of the grid's rows and gaps, had boxes across the scan that many queries met (pair: queries
/// 63 M instructions; all ten scans: clipping 0.7 -> 1.6 s).
constexpr std::size_t kFacesPerPrimitive = 4;

bool share_a_vertex(const Triangle& a, const Triangle& b) {
    for (Index u : a)
        if (u == b[0] || u == b[1] || u == b[2]) return true;
    return false;
}

struct IndexData {
    const zip::ZipMesh* mesh = nullptr;
    std::vector<Index> faces;
    /// Per primitive, the box of its faces, made in one pass over the faces before the build and
    /// freed after it: Embree asks for most boxes twice, in no order that keeps the corners in cache.
    std::vector<FloatBox> boxes;
    /// Primitive i is faces[first_face[i]] .. faces[first_face[i + 1] - 1].
    std::vector<Index> first_face;
    RTCScene scene = nullptr;
    double extent = 0;  ///< max |coordinate| of the indexed vertices: the scale of float rounding

    IndexData() = default;
    IndexData(const IndexData&) = delete;
    IndexData& operator=(const IndexData&) = delete;
    ~IndexData() {
        if (scene) rtcReleaseScene(scene);
    }
};

void face_bounds(const RTCBoundsFunctionArguments* args) {
    const auto* impl = static_cast<const IndexData*>(args->geometryUserPtr);
    const FloatBox& b = impl->boxes[args->primID];
    RTCBounds* o = args->bounds_o;
    o->lower_x = b.lower[0];
    o->lower_y = b.lower[1];
    o->lower_z = b.lower[2];
    o->upper_x = b.upper[0];
    o->upper_y = b.upper[1];
    o->upper_z = b.upper[2];
}

// The state of one query; lives on the caller's stack, so concurrent queries share nothing.
struct QueryState {
    const IndexData* impl;
    Vec3 p;
    double max_d2;
    float pad;  ///< float slack added to every radius given to Embree (rounding of the query point)
    ClosestPoint best;
    Index known = kInvalidIndex;  ///< the face best started as, if any
    bool any = false;             ///< any face within max_d2 will do: stop at the first
};

/// Measures face f for the query; true when it is the best so far.
bool measure_face(QueryState& q, const zip::ZipMesh& mesh, Index f) {
    // Erosion removes faces while the index lives: a dead face is invisible, without a rebuild. The
    // face the query started from is measured already.
    if (!mesh.face_alive[f] || f == q.known) return false;
    const Triangle& t = mesh.triangles[f];
    const Vec3 a = mesh.positions[t[0]], b = mesh.positions[t[1]], c = mesh.positions[t[2]];
    const TrianglePoint tp = closest_point_on_triangle(q.p, a, b, c);
    if (tp.squared_distance > q.max_d2) return false;
    // Equal distances (a point nearest to a shared vertex or edge) go to the lowest face id, so the
    // answer does not depend on the traversal order.
    const bool better = tp.squared_distance < q.best.where.squared_distance ||
                        (tp.squared_distance == q.best.where.squared_distance && f < q.best.face);
    if (!better) return false;
    q.best.face = f;
    q.best.where = tp;
    return true;
}

bool visit_face(RTCPointQueryFunctionArguments* args) {
    auto* q = static_cast<QueryState*>(args->userPtr);
    if (q->any && q->best.found()) return false;
    const IndexData& impl = *q->impl;
    const std::size_t first = impl.first_face[args->primID], last = impl.first_face[args->primID + 1];
    bool improved = false;
    for (std::size_t i = first; i < last; ++i) improved |= measure_face(*q, *impl.mesh, impl.faces[i]);
    if (!improved) return false;
    if (q->any) {  // found one: the radius 0 culls the rest of the tree
        args->query->radius = 0;
        return true;
    }
    const float r = round_up(std::sqrt(q->best.where.squared_distance)) + q->pad;
    if (r < args->query->radius) {
        args->query->radius = r;
        return true;
    }
    return false;
}

}  // namespace

// Behind a pointer so that the address Embree's callbacks get stays valid when the index moves.
struct FaceIndex::Impl : IndexData {};

FaceIndex::FaceIndex(const zip::ZipMesh& mesh, std::vector<Index> faces) : impl_(std::make_unique<Impl>()) {
    impl_->mesh = &mesh;
    impl_->faces = std::move(faces);
    const std::size_t nf = impl_->faces.size();
    impl_->boxes.reserve(nf / 2 + 1);
    impl_->first_face.reserve(nf / 2 + 2);
    double extent = 0;
    std::size_t run = 0;  // faces in the current primitive
    for (std::size_t i = 0; i < nf; ++i) {
        const Index f = impl_->faces[i];
        MZ_CHECK(f < mesh.triangles.size(), "FaceIndex: face index out of range");
        const Triangle& t = mesh.triangles[f];
        const FloatBox b =
            float_box(mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]], extent);
        if (run == 0 || run == kFacesPerPrimitive ||
            !share_a_vertex(t, mesh.triangles[impl_->faces[impl_->first_face.back()]])) {
            impl_->first_face.push_back(static_cast<Index>(i));
            impl_->boxes.push_back(b);
            run = 1;
            continue;
        }
        FloatBox& group = impl_->boxes.back();
        for (int k = 0; k < 3; ++k) {
            group.lower[k] = std::min(group.lower[k], b.lower[k]);
            group.upper[k] = std::max(group.upper[k], b.upper[k]);
        }
        ++run;
    }
    const std::size_t primitives = impl_->boxes.size();
    impl_->first_face.push_back(static_cast<Index>(nf));
    impl_->extent = extent;
    if (impl_->faces.empty()) return;
    MZ_CHECK(impl_->faces.size() <= std::numeric_limits<unsigned>::max(), "FaceIndex: too many faces");

    IndexData* data = impl_.get();
    RTCDevice device = shared_device();
    impl_->scene = rtcNewScene(device);
    // Low build quality (scene and geometry): on one core the SAH build of a scan (78k faces) took
    // ~43 ms, the low-quality build ~19 ms (bench/face_index_bench, taskset -c 1), and the queries
    // the erosion makes cost the same within the noise (pair: erosion 0.388 vs 0.390 s CPU). The
    // answers do not depend on the tree.
    rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_LOW);
    RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
    rtcSetGeometryBuildQuality(geom, RTC_BUILD_QUALITY_LOW);
    rtcSetGeometryUserPrimitiveCount(geom, static_cast<unsigned>(primitives));
    rtcSetGeometryUserData(geom, data);
    rtcSetGeometryBoundsFunction(geom, face_bounds, data);
    rtcCommitGeometry(geom);
    rtcAttachGeometry(impl_->scene, geom);
    rtcReleaseGeometry(geom);
    rtcCommitScene(impl_->scene);
    std::vector<FloatBox>().swap(impl_->boxes);
    if (const RTCError err = rtcGetDeviceError(device); err != RTC_ERROR_NONE)
        throw InternalError("Embree: building the face BVH failed (error " + std::to_string(err) + ")");
}

FaceIndex::~FaceIndex() = default;
FaceIndex::FaceIndex(FaceIndex&&) noexcept = default;
FaceIndex& FaceIndex::operator=(FaceIndex&&) noexcept = default;

const std::vector<Index>& FaceIndex::faces() const { return impl_->faces; }

ClosestPoint FaceIndex::closest(Vec3 p, double max_distance) const { return closest(p, max_distance, {}); }

bool FaceIndex::has_face_within(Vec3 p, double max_distance) const {
    return query(p, max_distance, {}, true).found();
}

ClosestPoint FaceIndex::closest(Vec3 p, double max_distance, const ClosestPoint& known) const {
    return query(p, max_distance, known, false);
}

ClosestPoint FaceIndex::query(Vec3 p, double max_distance, const ClosestPoint& known, bool any) const {
    QueryState state{impl_.get(), p, 0, 0, {}};
    state.any = any;
    if (!impl_->scene || !(max_distance >= 0) || !is_finite(p)) return state.best;
    state.max_d2 = max_distance * max_distance;
    // Embree sees the query point rounded to float: pad every radius by a few ulps of the scene's
    // scale so that no face within max_distance of the exact point is pruned.
    state.pad = round_up(8.0 * FLT_EPSILON * std::max(impl_->extent, max_abs(p)));

    RTCPointQuery query;
    query.x = static_cast<float>(p.x);
    query.y = static_cast<float>(p.y);
    query.z = static_cast<float>(p.z);
    query.time = 0.0f;
    query.radius = std::isinf(max_distance) ? std::numeric_limits<float>::infinity()
                                            : round_up(max_distance) + state.pad;
    // Starting from the known face is what visit_face would have made of it: the best so far,
    // with the radius shrunk to its distance.
    if (known.found() && known.where.squared_distance <= state.max_d2) {
        state.best = known;
        state.known = known.face;
        query.radius = std::min(query.radius, round_up(std::sqrt(known.where.squared_distance)) + state.pad);
    }
    RTCPointQueryContext context;
    rtcInitPointQueryContext(&context);
    rtcPointQuery(impl_->scene, &query, &context, visit_face, &state);
    return state.best;
}

Projection project(const zip::ZipMesh& mesh, const FaceIndex& index, Vec3 p, double eps) {
    Projection out;
    out.closest = index.closest(p, eps);
    if (!out.closest.found()) return out;
    out.on_border = is_on_border(mesh, out.closest.face, out.closest.where.feature);
    return out;
}

bool is_on_border(const zip::ZipMesh& mesh, Index face, Feature feature) {
    // Figure 2 of Marras et al.: a point whose closest point is on the border of the scan (P1) does
    // not project, even within ε; only a closest point inside the surface (P2) does.
    const Triangle& t = mesh.triangles[face];
    if (is_edge(feature)) {
        const int j = edge_index(feature);
        return mesh.is_border_edge(t[j], t[(j + 1) % 3]);
    }
    if (is_vertex(feature)) return mesh.is_border_vertex(t[vertex_index(feature)]);
    return false;
}

}  // namespace meshzipper::spatial
