// Alignment files and project loading: the verified bun.conf convention (data README worked example
// and the bun000/bun045 overlap), .aln and .xf parsing, load_project / load_scans, and bad input.
#include <meshzipper/errors.h>
#include <meshzipper/io.h>
#include <meshzipper/scan.h>

#include "support/test_data.h"

#include <CGAL/Orthogonal_k_neighbor_search.h>
#include <CGAL/Search_traits_3.h>
#include <CGAL/Simple_cartesian.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace meshzipper {
namespace {

using ::testing::HasSubstr;

std::string write_text(const std::string& name, const std::string& content) {
    const std::string path = test::temp_path(name);
    std::filesystem::create_directories(std::filesystem::path(path).parent_path());
    std::ofstream(path, std::ios::binary) << content;
    return path;
}

template <class E = InvalidInput, class F>
std::string error_message(F f) {
    try {
        f();
    } catch (const E& e) {
        return e.what();
    } catch (const std::exception& e) {
        ADD_FAILURE() << "wrong exception type: " << e.what();
        return {};
    }
    ADD_FAILURE() << "nothing was thrown";
    return {};
}

const AlignedFile& entry_named(const std::vector<AlignedFile>& files, const std::string& name) {
    for (const AlignedFile& f : files)
        if (std::filesystem::path(f.path).filename() == name) return f;
    throw std::runtime_error(name + " not in the alignment file");
}

void expect_near(Vec3 got, Vec3 want, double tol) {
    EXPECT_NEAR(got.x, want.x, tol);
    EXPECT_NEAR(got.y, want.y, tol);
    EXPECT_NEAR(got.z, want.z, tol);
}

// ------------------------------------------------------------------- bun.conf worked example (README)

TEST(Conf, BunnyWorkedExampleMatrix) {
    const std::vector<AlignedFile> files = read_alignment(test::bunny_conf());
    ASSERT_EQ(files.size(), 10u);
    const char* order[10] = {"bun000.ply", "bun045.ply", "bun090.ply", "bun180.ply", "bun270.ply",
                             "top2.ply",   "top3.ply",   "bun315.ply", "chin.ply",   "ear_back.ply"};
    for (std::size_t i = 0; i < 10; ++i) {
        EXPECT_EQ(std::filesystem::path(files[i].path).filename(), order[i]);
        EXPECT_TRUE(std::filesystem::exists(files[i].path)) << files[i].path;
        EXPECT_TRUE(files[i].to_world.is_rigid(1e-9));
        EXPECT_EQ(files[i].line, i + 2);  // line 1 is the camera
    }
    EXPECT_TRUE(files[0].to_world.is_identity());
    const std::array<double, 16> want = {0.826350588,
                                         -0.010600376,
                                         0.563056248,
                                         -0.0520211,
                                         0.004136681,
                                         0.999910111,
                                         0.012753743,
                                         -0.000383981,
                                         -0.563140830,
                                         -0.008209879,
                                         0.826320158,
                                         -0.0109223,
                                         0,
                                         0,
                                         0,
                                         1};
    const Transform& m = entry_named(files, "bun045.ply").to_world;
    for (std::size_t i = 0; i < 16; ++i) EXPECT_NEAR(m.m[i], want[i], 1e-6) << "entry " << i;
}

/// All ten bunny scans loaded once through load_project (reading them is the slow part).
const std::vector<Scan>& bunny_project() {
    static const std::vector<Scan> scans = load_project(test::bunny_conf());
    return scans;
}

TEST(Conf, BunnyWorkedExampleVertices) {
    const std::vector<Scan>& scans = bunny_project();
    ASSERT_EQ(scans.size(), 10u);
    const Scan& bun045 = scans[1];
    const Scan& top2 = scans[5];
    EXPECT_EQ(bun045.name, "bun045.ply");
    EXPECT_EQ(top2.name, "top2.ply");
    ASSERT_EQ(bun045.mesh.positions.size(), 40097u);
    expect_near(bun045.mesh.positions[0], {-0.018942368, 0.034688879, 0.051193095}, 1e-6);
    expect_near(bun045.mesh.positions[40096], {-0.015340493, 0.18755269, -0.02408335}, 1e-6);
    expect_near(top2.mesh.positions[0], {-0.074466521, 0.155294711, 0.028440117}, 1e-6);
    for (std::size_t i = 0; i < scans.size(); ++i) {
        EXPECT_TRUE(scans[i].transform_applied);
        EXPECT_EQ(scans[i].mesh.vertex_scan, std::vector<Index>(scans[i].mesh.positions.size(), Index(i)));
        EXPECT_EQ(scans[i].mesh.face_scan, std::vector<Index>(scans[i].mesh.triangles.size(), Index(i)));
    }
    // Stanford's scanners look along -z of their own frame; in the world the direction is rotated.
    ASSERT_TRUE(bun045.view_direction.has_value());
    expect_near(*bun045.view_direction, scans[1].to_world.apply_vector({0, 0, -1}), 1e-12);
}

// ----------------------------------------------------------- overlap measure of the data README

using Kernel = CGAL::Simple_cartesian<double>;
using Point = Kernel::Point_3;
using KnnSearch = CGAL::Orthogonal_k_neighbor_search<CGAL::Search_traits_3<Kernel>>;
using KdTree = KnnSearch::Tree;

/// The eigenvector of the smallest eigenvalue of a symmetric 3x3 matrix, by cyclic Jacobi sweeps:
/// the PCA normal of a neighbourhood's covariance.
Vec3 smallest_eigenvector(std::array<std::array<double, 3>, 3> a) {
    std::array<std::array<double, 3>, 3> v{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
    for (int sweep = 0; sweep < 50; ++sweep) {
        const double off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
        if (off < 1e-30) break;
        for (int p = 0; p < 2; ++p)
            for (int q = p + 1; q < 3; ++q) {
                if (a[p][q] == 0) continue;
                const double theta = (a[q][q] - a[p][p]) / (2 * a[p][q]);
                const double t = (theta >= 0 ? 1 : -1) / (std::fabs(theta) + std::sqrt(theta * theta + 1));
                const double c = 1 / std::sqrt(t * t + 1), s = t * c;
                for (int k = 0; k < 3; ++k) {  // A <- A J
                    const double akp = a[k][p], akq = a[k][q];
                    a[k][p] = c * akp - s * akq;
                    a[k][q] = s * akp + c * akq;
                }
                for (int k = 0; k < 3; ++k) {  // A <- J^T A
                    const double apk = a[p][k], aqk = a[q][k];
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
                for (int k = 0; k < 3; ++k) {  // V <- V J
                    const double vkp = v[k][p], vkq = v[k][q];
                    v[k][p] = c * vkp - s * vkq;
                    v[k][q] = s * vkp + c * vkq;
                }
            }
    }
    int best = 0;
    for (int i = 1; i < 3; ++i)
        if (a[i][i] < a[best][best]) best = i;
    return normalized({v[0][best], v[1][best], v[2][best]});
}

Point to_point(Vec3 p) { return {p.x, p.y, p.z}; }
Vec3 to_vec(const Point& p) { return {p.x(), p.y(), p.z()}; }

struct OverlapResult {
    double overlap_fraction = 0;
    double median_point_to_plane = std::numeric_limits<double>::infinity();  // infinite when no overlap
};

/// The data README's measure: the vertices of `moving` whose nearest `fixed` vertex is within
/// `radius` form the overlap; for each, the distance to the plane through that nearest vertex with
/// the PCA normal of its 12 nearest `fixed` vertices.
OverlapResult point_to_plane(const std::vector<Vec3>& moving, const std::vector<Vec3>& fixed, double radius) {
    std::vector<Point> points;
    points.reserve(fixed.size());
    for (Vec3 p : fixed) points.push_back(to_point(p));
    KdTree tree(points.begin(), points.end());
    tree.build();
    std::vector<double> distances;
    for (Vec3 p : moving) {
        const KnnSearch nearest(tree, to_point(p), 1);
        const auto& [q_point, q_squared] = *nearest.begin();
        if (q_squared > radius * radius) continue;
        const Vec3 q = to_vec(q_point);
        const KnnSearch hood(tree, q_point, 12);
        Vec3 centroid{};
        std::vector<Vec3> nb;
        for (const auto& [n, d2] : hood) nb.push_back(to_vec(n));
        for (Vec3 n : nb) centroid += n;
        centroid = centroid / double(nb.size());
        std::array<std::array<double, 3>, 3> cov{};
        for (Vec3 n : nb)
            for (int i = 0; i < 3; ++i)
                for (int j = 0; j < 3; ++j) cov[i][j] += (n - centroid)[i] * (n - centroid)[j];
        distances.push_back(std::fabs(dot(p - q, smallest_eigenvector(cov))));
    }
    OverlapResult r;
    r.overlap_fraction = moving.empty() ? 0 : double(distances.size()) / double(moving.size());
    if (!distances.empty()) {
        std::nth_element(distances.begin(), distances.begin() + distances.size() / 2, distances.end());
        r.median_point_to_plane = distances[distances.size() / 2];
    }
    return r;
}

constexpr double kBunnySpacing = 0.516e-3;      // median NN spacing of bun000 and bun045 (README)
constexpr double kAlignedMedianBound = 0.2e-3;  // README measured 0.087 mm

TEST(Conf, BunnyScansCoincideUnderTheVerifiedConvention) {
    const std::vector<Scan>& scans = bunny_project();
    const OverlapResult r =
        point_to_plane(scans[1].mesh.positions, scans[0].mesh.positions, 2 * kBunnySpacing);
    RecordProperty("median_point_to_plane_mm", std::to_string(r.median_point_to_plane * 1e3));
    std::cout << "bun045 -> bun000, verified convention: overlap " << r.overlap_fraction
              << ", median point-to-plane " << r.median_point_to_plane * 1e3 << " mm\n";
    EXPECT_GT(r.overlap_fraction, 0.8);  // README: 0.916
    EXPECT_LT(r.median_point_to_plane, kAlignedMedianBound);
}

/// The bmesh numbers of one scan, read straight from the .conf text, so the test can build the
/// wrong (unconjugated) reading itself.
std::array<double, 7> conf_numbers(const std::string& conf, const std::string& name) {
    std::ifstream in(conf);
    std::string line;
    while (std::getline(in, line)) {
        std::istringstream fields(line);
        std::string keyword, file;
        fields >> keyword >> file;
        if (keyword != "bmesh" || file != name) continue;
        std::array<double, 7> v{};
        for (double& x : v) fields >> x;
        return v;
    }
    throw std::runtime_error(name + " not in " + conf);
}

TEST(Conf, UnconjugatedReadingFailsTheSameBound) {
    // The same measure must be able to fail: the plain quaternion (x,y,z,w) = (a,b,c,d), without
    // the conjugation, puts bun045 about 29 mm off (README).
    const std::array<double, 7> q = conf_numbers(test::bunny_conf(), "bun045.ply");
    const Transform wrong = Transform::from_quaternion(q[6], q[3], q[4], q[5], {q[0], q[1], q[2]});
    Scan bun045 = read_scan(test::bunny_scan("bun045.ply"));
    bun045.to_world = wrong;
    apply_transform(bun045);
    const std::vector<Scan>& scans = bunny_project();
    const OverlapResult r = point_to_plane(bun045.mesh.positions, scans[0].mesh.positions, 2 * kBunnySpacing);
    std::cout << "bun045 -> bun000, unconjugated quaternion: overlap " << r.overlap_fraction
              << ", median point-to-plane " << r.median_point_to_plane * 1e3 << " mm\n";
    EXPECT_LT(r.overlap_fraction, 0.1);  // README: 0.00
    EXPECT_GT(r.median_point_to_plane, kAlignedMedianBound);
}

// --------------------------------------------------------------------------- .conf parsing rules

/// A small OBJ triangle, so projects can be tested without the PLY reader.
std::string write_triangle_obj(const std::string& name) {
    return write_text(name, "v 1 0 0\nv 0 1 0\nv 0 0 1\nvn 1 0 0\nf 1//1 2//1 3//1\n");
}

TEST(Conf, SkipsCameraUnknownKeywordsAndBlankLinesAndResolvesPaths) {
    write_triangle_obj("conf_ok/a.obj");
    write_triangle_obj("conf_ok/sub/b.obj");
    const std::string conf =
        write_text("conf_ok/scene.conf",
                   "camera -0.0172 -0.0936 -0.734  -0.0461723 0.970603 -0.235889 0.0124573\n\n"
                   "mesh cylinder.ply 0 0 0 0 0 0 1\n"
                   "bmesh a.obj 1 2 3 0 0 0 1\r\n"
                   "bmesh sub/b.obj 0 0 0 0 0.7071068 0 0.7071068\n\n");
    const std::vector<AlignedFile> files = read_alignment(conf);
    ASSERT_EQ(files.size(), 2u);
    const std::filesystem::path folder = std::filesystem::path(conf).parent_path();
    EXPECT_EQ(files[0].path, (folder / "a.obj").string());
    EXPECT_EQ(files[1].path, (folder / "sub" / "b.obj").string());
    EXPECT_EQ(files[0].line, 4u);
    EXPECT_EQ(files[0].weight, 1.0);
    expect_near(files[0].to_world.apply_point({0, 0, 0}), {1, 2, 3}, 0);
    // File quaternion (0, 0.7071, 0, 0.7071) is +90 deg about y; the pose is its conjugate, -90 deg:
    // x -> +z.
    expect_near(files[1].to_world.apply_point({1, 0, 0}), {0, 0, 1}, 1e-7);

    const std::vector<Scan> scans = load_project(conf);
    ASSERT_EQ(scans.size(), 2u);
    expect_near(scans[0].mesh.positions[0], {2, 2, 3}, 0);
    expect_near(scans[1].mesh.positions[0], {0, 0, 1}, 1e-7);  // applied exactly once
    EXPECT_EQ(scans[1].mesh.vertex_scan, (std::vector<Index>{1, 1, 1}));
    EXPECT_EQ(scans[1].mesh.face_scan, (std::vector<Index>{1}));
    EXPECT_EQ(scans[1].name, "b.obj");
}

TEST(Conf, RejectsMalformedQuaternion) {
    const std::string conf =
        write_text("bad_q.conf", "camera 0 0 0 0 0 0 1\nbmesh a.obj 0 0 0 0 0 0.5 0.5\n");
    const std::string msg = error_message([&] { read_alignment(conf); });
    EXPECT_THAT(msg, HasSubstr(conf + ":2"));
    EXPECT_THAT(msg, HasSubstr("norm"));
    const std::string short_q = write_text("short_q.conf", "bmesh a.obj 0 0 0 0 0 1\n");
    EXPECT_THAT(error_message([&] { read_alignment(short_q); }), HasSubstr(short_q + ":1"));
}

TEST(Conf, RejectsNonNumericField) {
    const std::string conf =
        write_text("non_numeric.conf", "bmesh a.obj 0 0 0\nbmesh b.obj 0 0 zero 0 0 0 1\n");
    const std::string msg = error_message([&] { read_alignment(conf); });
    EXPECT_THAT(msg, HasSubstr(conf + ":1"));  // the short first line fails first
    const std::string conf2 = write_text("non_numeric2.conf", "bmesh b.obj 0 0 zero 0 0 0 1\n");
    const std::string msg2 = error_message([&] { read_alignment(conf2); });
    EXPECT_THAT(msg2, HasSubstr(conf2 + ":1"));
    EXPECT_THAT(msg2, HasSubstr("'zero'"));
}

TEST(Conf, MissingMeshIsReportedWithTheConfLine) {
    write_triangle_obj("missing/a.obj");
    const std::string conf =
        write_text("missing/scene.conf", "bmesh a.obj 0 0 0 0 0 0 1\nbmesh gone.obj 0 0 0 0 0 0 1\n");
    ASSERT_NO_THROW(read_alignment(conf));
    const std::string msg = error_message<IoError>([&] { load_project(conf); });
    EXPECT_THAT(msg, HasSubstr(conf + ":2"));
    EXPECT_THAT(msg, HasSubstr("gone.obj"));
}

TEST(Conf, RejectsAFileNamedTwice) {
    const std::string conf = write_text("twice.conf",
                                        "bmesh a.obj 0 0 0 0 0 0 1\nbmesh b.obj 0 0 0 0 0 0 1\n"
                                        "bmesh ./a.obj 1 0 0 0 0 0 1\n");
    const std::string msg = error_message([&] { read_alignment(conf); });
    EXPECT_THAT(msg, HasSubstr(conf + ":3"));
    EXPECT_THAT(msg, HasSubstr("line 1"));
}

TEST(Conf, RejectsAFileWithoutScans) {
    const std::string conf = write_text("no_scans.conf", "camera 0 0 0 0 0 0 1\n");
    EXPECT_THAT(error_message([&] { read_alignment(conf); }), HasSubstr(conf));
}

// ------------------------------------------------------------------------------------------ .aln

TEST(Aln, ReadsMeshLabFormatWithWeightsSpacesAndCrlf) {
    write_triangle_obj("aln_ok/scan one.obj");
    write_triangle_obj("aln_ok/scan_2.obj");
    const std::string aln =
        write_text("aln_ok/project.aln",
                   "2\r\nscan one.obj\r\n#\r\n1 0 0 10\r\n0 1 0 20\r\n0 0 1 30\r\n0 0 0 1\r\n"
                   "scan_2.obj\r\n# W: 0.5\r\n0 -1 0 0\r\n1 0 0 0\r\n0 0 1 0\r\n0 0 0 1\r\n0\r\n");
    const std::vector<AlignedFile> files = read_alignment(aln);
    ASSERT_EQ(files.size(), 2u);
    EXPECT_EQ(std::filesystem::path(files[0].path).filename(), "scan one.obj");
    EXPECT_EQ(files[0].weight, 1.0);
    EXPECT_EQ(files[1].weight, 0.5);
    EXPECT_EQ(files[1].line, 8u);
    expect_near(files[0].to_world.apply_point({1, 1, 1}), {11, 21, 31}, 0);
    expect_near(files[1].to_world.apply_point({1, 0, 0}), {0, 1, 0}, 0);  // column-vector convention

    const std::vector<Scan> scans = load_project(aln);
    ASSERT_EQ(scans.size(), 2u);
    expect_near(scans[0].mesh.positions[0], {11, 20, 30}, 0);
    expect_near(scans[1].mesh.positions[0], {0, 1, 0}, 0);
}

TEST(Project, NormalsTurnWithThePositions) {
    // A 90 degree turn about z maps the vertex normal +x to +y, as it maps the vertex (1,0,0).
    write_triangle_obj("normals/a.obj");
    const std::string aln =
        write_text("normals/turn.aln", "1\na.obj\n#\n0 -1 0 0\n1 0 0 0\n0 0 1 0\n0 0 0 1\n");
    const std::vector<Scan> scans = load_project(aln);
    ASSERT_EQ(scans.size(), 1u);
    expect_near(scans[0].mesh.positions[0], {0, 1, 0}, 0);
    ASSERT_TRUE(has_normals(scans[0].mesh));
    expect_near(vertex_normal(scans[0].mesh, 0), {0, 1, 0}, 1e-12);
}

TEST(Aln, RequiresTheCommentLine) {
    const std::string aln = write_text("no_comment.aln", "1\na.obj\n1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
    const std::string msg = error_message([&] { read_alignment(aln); });
    EXPECT_THAT(msg, HasSubstr(aln + ":3"));
    EXPECT_THAT(msg, HasSubstr("expected a comment line"));
}

TEST(Aln, RejectsAShortMatrix) {
    const std::string aln = write_text("short_matrix.aln", "1\na.obj\n#\n1 0 0 0\n0 1 0\n0 0 1 0\n0 0 0 1\n");
    const std::string msg = error_message([&] { read_alignment(aln); });
    EXPECT_THAT(msg, HasSubstr(aln + ":5"));
    EXPECT_THAT(msg, HasSubstr("3 values, expected 4"));
}

TEST(Aln, RejectsFewerMeshesThanAnnounced) {
    const std::string aln = write_text("few.aln",
                                       "3\na.obj\n#\n1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n"
                                       "b.obj\n#\n1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
    const std::string msg = error_message([&] { read_alignment(aln); });
    EXPECT_THAT(msg, HasSubstr(aln + ":13"));
    EXPECT_THAT(msg, HasSubstr("mesh 3 of 3"));
}

// ------------------------------------------------------------------------------------------- .xf

TEST(Xf, ReadsSixteenNumbersAndLoadScansAppliesIt) {
    write_triangle_obj("xf/posed.obj");
    write_triangle_obj("xf/plain.obj");
    write_text("xf/posed.xf", "0 -1 0 1\n1 0 0 2\n0 0 1 3\n0 0 0 1\n");
    const Transform t = read_xf(test::temp_path("xf/posed.xf"));
    expect_near(t.apply_point({1, 0, 0}), {1, 3, 3}, 0);

    const std::vector<Scan> scans =
        load_scans({test::temp_path("xf/posed.obj"), test::temp_path("xf/plain.obj")});
    ASSERT_EQ(scans.size(), 2u);
    expect_near(scans[0].mesh.positions[0], {1, 3, 3}, 0);
    EXPECT_TRUE(scans[1].to_world.is_identity());
    expect_near(scans[1].mesh.positions[0], {1, 0, 0}, 0);
    EXPECT_EQ(scans[1].mesh.vertex_scan, (std::vector<Index>{1, 1, 1}));
}

TEST(Xf, RejectsFifteenNumbers) {
    const std::string xf = write_text("fifteen.xf", "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0\n");
    const std::string msg = error_message([&] { read_xf(xf); });
    EXPECT_THAT(msg, HasSubstr(xf + ":4"));
    EXPECT_THAT(msg, HasSubstr("found 15"));
}

TEST(AlignmentFiles, EveryPrefixReadsOrFailsCleanly) {
    const std::vector<std::pair<std::string, std::string>> files = {
        {"prefix.conf",
         "camera 0 0 0 0 0 0 1\nbmesh a.obj 1 2 3 0 0 0 1\nbmesh b.obj 0 0 0 0 0.7071068 0 0.7071068\n"},
        {"prefix.aln",
         "2\na.obj\n#\n1 0 0 10\n0 1 0 20\n0 0 1 30\n0 0 0 1\nb.obj\n# W: 2\n1 0 0 0\n0 1 0 0\n"
         "0 0 1 0\n0 0 0 1\n0\n"},
        {"prefix.xf", "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n"}};
    for (const auto& [name, content] : files) {
        const std::string path = test::temp_path(name);
        for (std::size_t n = 0; n <= content.size(); ++n) {
            std::ofstream(path, std::ios::binary | std::ios::trunc) << content.substr(0, n);
            try {
                if (name == "prefix.xf")
                    read_xf(path);
                else
                    read_alignment(path);
            } catch (const InvalidInput&) {
            } catch (const std::exception& e) {
                ADD_FAILURE() << name << " cut at " << n << " bytes: " << e.what();
            }
        }
    }
}

}  // namespace
}  // namespace meshzipper
