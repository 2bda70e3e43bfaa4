#include <CGAL/Simple_cartesian.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "eval/distances.hpp"
#include "eval/footprint.hpp"
#include "eval/mesh_distance.hpp"
#include "eval/nearest.hpp"
#include "eval/rigid_align.hpp"
#include "eval/transform_error.hpp"
#include "tests/support/surfaces.hpp"
#include "tests/support/torso_cloud.hpp"

namespace tb::eval {
namespace {

using tb::testing::TestMesh;

Surface surface(const TestMesh& m) { return {m.vertices, m.faces}; }
Surface cloud(const TestMesh& m) {
  static const std::vector<Eigen::Vector3i> kNone;
  return {m.vertices, kNone};
}

TEST(Distances, ParallelPlanesThreeMillimetresApart) {
  const TestMesh a = tb::testing::plane_grid(41, 100.0, 0.0);
  const TestMesh b = tb::testing::plane_grid(41, 100.0, 3.0);
  for (const bool mesh : {true, false}) {
    const Comparison c = compare_surfaces(surface(a), mesh ? surface(b) : cloud(b), {});
    // Same grid in x, y: every nearest vertex is straight above; every closest point on the
    // triangles too. Exact up to float storage of the coordinates (3 is exact in float).
    EXPECT_DOUBLE_EQ(c.reference_to_model.stats.mean, 3.0);
    EXPECT_DOUBLE_EQ(c.reference_to_model.stats.max, 3.0);
    EXPECT_DOUBLE_EQ(c.reference_to_model.stats.min, 3.0);
    EXPECT_DOUBLE_EQ(c.reference_to_model.stats.std, 0.0);
    EXPECT_EQ(c.reference_to_model.to_mesh, mesh);
    EXPECT_DOUBLE_EQ(c.hausdorff_mm, 3.0);
    EXPECT_DOUBLE_EQ(c.chamfer_mm, 6.0);
  }
}

TEST(Distances, PointsAbovePlaneMeshUseTheTrianglesNotTheVertices) {
  const TestMesh plane = tb::testing::plane_grid(3, 100.0, 0.0);  // vertices 100 mm apart
  const std::vector<Eigen::Vector3f> q = {{50.0f, 50.0f, 2.0f}, {-25.0f, 10.0f, -4.0f}};
  const OneSided to_mesh = one_sided_distances(q, surface(plane), {}, "q");
  EXPECT_NEAR(to_mesh.distances[0], 2.0, 1e-12);
  EXPECT_NEAR(to_mesh.distances[1], 4.0, 1e-12);
  DistanceOptions c2c;
  c2c.target = TargetKind::Cloud;
  const OneSided to_cloud = one_sided_distances(q, surface(plane), c2c, "q");
  EXPECT_NEAR(to_cloud.distances[0], std::sqrt(50.0 * 50 * 2 + 4), 1e-4);  // nearest vertex (0,0,0)
}

TEST(Distances, ConcentricSpheres) {
  // Points of a sphere of radius 103 against a sphere of radius 100 about the same centre.
  const Eigen::Vector3d centre(10, -20, 900);
  const TestMesh inner = tb::testing::uv_sphere(100.0, 180, 360, centre);
  const TestMesh outer = tb::testing::uv_sphere(103.0, 180, 360, centre);
  // Cloud: the vertices share directions, so each nearest inner vertex is radially below: 3 mm
  // (float coordinates near 900 mm carry ~3e-5 mm of rounding).
  const OneSided c2c = one_sided_distances(outer.vertices, cloud(inner), {}, "outer_to_inner");
  EXPECT_NEAR(c2c.stats.mean, 3.0, 1e-4);
  EXPECT_NEAR(c2c.stats.max, 3.0, 1e-4);
  // Mesh, outer points to the inner mesh: the faceted inner sphere lies inside the true one and
  // passes through the vertex radially below each point, so every distance is exactly 3.
  const OneSided c2m = one_sided_distances(outer.vertices, surface(inner), {}, "outer_to_inner");
  EXPECT_NEAR(c2m.stats.min, 3.0, 1e-4);
  EXPECT_NEAR(c2m.stats.max, 3.0, 1e-4);
  // The same against the mesh prepared once (the sweep's path): the same distances.
  const MeshDistance prepared(inner.vertices, inner.faces);
  const OneSided again =
      one_sided_distances_to_mesh(outer.vertices, prepared, {}, "outer_to_inner");
  EXPECT_EQ(again.distances, c2m.distances);
  // Inner points to the outer mesh: 3 mm less the outer facets' sag, at most r(1 - cos(Δ/2)) for
  // a facet diagonal of Δ = √2° (1° rings and segments): 103·(1 - cos 0.707°) = 0.0078 mm.
  const OneSided back = one_sided_distances(inner.vertices, surface(outer), {}, "inner_to_outer");
  const double sag = 103.0 * (1 - std::cos(std::sqrt(2.0) / 2 * M_PI / 180));
  EXPECT_GE(back.stats.min, 3.0 - sag - 1e-4);
  EXPECT_LE(back.stats.max, 3.0 + 1e-4);
  EXPECT_LT(back.stats.mean, 3.0);  // the sag is real, and measured
}

TEST(Distances, CloudAgainstItsOwnMeshIsZero) {
  const TestMesh m = tb::testing::bumpy_surface(101, 150.0);
  const OneSided d = one_sided_distances(m.vertices, surface(m), {}, "self");
  EXPECT_LT(d.stats.max, 1e-9);
  const OneSided nn = one_sided_distances(m.vertices, cloud(m), {}, "self");
  EXPECT_EQ(nn.stats.max, 0.0);
}

TEST(Distances, SingleFarOutlierDrivesTheHausdorffDistance) {
  const TestMesh ref = tb::testing::plane_grid(51, 100.0, 0.0);
  TestMesh model = tb::testing::plane_grid(51, 100.0, 0.0);
  model.vertices.emplace_back(0.0f, 0.0f, 50.0f);  // one point 50 mm above the plane
  const Comparison c = compare_surfaces(surface(ref), cloud(model), {});
  EXPECT_DOUBLE_EQ(c.model_to_reference.stats.max, 50.0);
  EXPECT_DOUBLE_EQ(c.hausdorff_mm, 50.0);
  EXPECT_NEAR(c.model_to_reference.stats.mean, 50.0 / 2602.0, 1e-12);  // one of 2602 points
  EXPECT_DOUBLE_EQ(c.reference_to_model.stats.max, 0.0);  // the reference sees no outlier

  DistanceOptions clamp;
  clamp.limit = LimitMode::Clamp;
  clamp.max_mm = 10.0;
  const Comparison cc = compare_surfaces(surface(ref), cloud(model), clamp);
  EXPECT_DOUBLE_EQ(cc.model_to_reference.stats.max, 10.0);
  EXPECT_EQ(cc.model_to_reference.clamped, 1u);
  EXPECT_EQ(cc.model_to_reference.stats.count, 2602u);

  DistanceOptions crop = clamp;
  crop.limit = LimitMode::Crop;
  const Comparison cr = compare_surfaces(surface(ref), cloud(model), crop);
  EXPECT_DOUBLE_EQ(cr.model_to_reference.stats.max, 0.0);
  EXPECT_EQ(cr.model_to_reference.cropped, 1u);
  EXPECT_EQ(cr.model_to_reference.stats.count, 2601u);
  EXPECT_TRUE(std::isnan(cr.model_to_reference.distances.back()));
}

TEST(Distances, BadInputIsAnError) {
  const TestMesh m = tb::testing::plane_grid(3, 1.0, 0.0);
  const std::vector<Eigen::Vector3f> none;
  EXPECT_THROW(one_sided_distances(m.vertices, {none, m.faces}, {}, "x"), std::invalid_argument);
  DistanceOptions mesh_only;
  mesh_only.target = TargetKind::Mesh;
  EXPECT_THROW(one_sided_distances(m.vertices, cloud(m), mesh_only, "x"), std::invalid_argument);
  DistanceOptions bad_limit;
  bad_limit.limit = LimitMode::Crop;
  EXPECT_THROW(one_sided_distances(m.vertices, cloud(m), bad_limit, "x"), std::invalid_argument);
}

TEST(MeshDistance, ClosestPointsEqualABruteForceOverEveryTriangle) {
  // A soup of random triangles (slivers and large ones among them) and queries on, near and far
  // from it: the tree's nearest-box-first search must find the closest point that CGAL's own
  // point-triangle distance finds over every triangle (an independent formula); the two agree
  // to rounding (1e-9 mm on distances of up to ~1 m).
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> coord(-100.0f, 100.0f), jitter(-8.0f, 8.0f);
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> faces;
  for (int t = 0; t < 400; ++t) {
    const Eigen::Vector3f a(coord(rng), coord(rng), coord(rng) + 900.0f);
    const float scale = t % 4 == 0 ? 6.0f : 1.0f;  // some large triangles
    const int i = static_cast<int>(vertices.size());
    vertices.push_back(a);
    vertices.push_back(a + scale * Eigen::Vector3f(jitter(rng), jitter(rng), jitter(rng)));
    const Eigen::Vector3f b = vertices.back();
    const Eigen::Vector3f c =
        t % 7 == 0
            ? Eigen::Vector3f(a + 0.5f * (b - a) + Eigen::Vector3f(0.0f, 0.0f, 1e-3f))  // a sliver
            : Eigen::Vector3f(a + scale * Eigen::Vector3f(jitter(rng), jitter(rng), jitter(rng)));
    vertices.push_back(c);
    faces.emplace_back(i, i + 1, i + 2);
  }
  const MeshDistance mesh(vertices, faces);
  using K = CGAL::Simple_cartesian<double>;
  std::vector<K::Triangle_3> triangles;
  const auto point = [](const Eigen::Vector3f& v) { return K::Point_3(v.x(), v.y(), v.z()); };
  for (const auto& f : faces)
    triangles.emplace_back(point(vertices[f[0]]), point(vertices[f[1]]), point(vertices[f[2]]));
  std::uniform_real_distribution<double> far(-600.0, 600.0);
  for (int k = 0; k < 600; ++k) {
    Eigen::Vector3d q;
    if (k % 3 == 0) {
      q = Eigen::Vector3d(far(rng), far(rng), 900.0 + far(rng));  // mostly far outside
    } else {                                                      // near a vertex of the soup
      q = vertices[static_cast<std::size_t>(k) % vertices.size()].cast<double>() +
          Eigen::Vector3d(jitter(rng), jitter(rng), jitter(rng));
    }
    double best = std::numeric_limits<double>::infinity();
    for (const auto& t : triangles)
      best = std::min(best, CGAL::squared_distance(K::Point_3(q.x(), q.y(), q.z()), t));
    const double d = mesh.distance(q);
    EXPECT_NEAR(d, std::sqrt(best), 1e-9) << k;
    const Eigen::Vector3d c = mesh.closest_point(q);
    EXPECT_NEAR((c - q).norm(), d, 1e-9) << k;
  }
}

TEST(Footprint, PointsBeyondTheReferencesEdgeAreOutside) {
  // A 200 mm square: a point above its middle is inside; one beyond its edge has its closest
  // point on the edge; one within the 1 mm margin of the edge counts as on it.
  const TestMesh plane = tb::testing::plane_grid(3, 100.0, 0.0);
  const MeshDistance mesh(plane.vertices, plane.faces);
  const MeshFootprint footprint(plane.vertices, plane.faces);
  EXPECT_EQ(footprint.boundary_edges(), 8u);  // 2 per side of the 2 x 2 cells
  const std::vector<Eigen::Vector3f> q = {
      {0.0f, 0.0f, 5.0f}, {150.0f, 0.0f, 5.0f}, {99.5f, 0.0f, 3.0f}, {97.0f, 20.0f, 3.0f}};
  std::vector<char> inside;
  const OneSided d = one_sided_distances_to_mesh(q, mesh, footprint, inside, {}, "q");
  EXPECT_EQ(inside, (std::vector<char>{1, 0, 0, 1}));
  // The margin is closed: a closest point exactly 1 mm from the edge is on it, 1.25 mm is not.
  std::vector<char> at_margin;
  one_sided_distances_to_mesh({{99.0f, 0.0f, 3.0f}, {98.75f, 0.0f, 3.0f}}, mesh, footprint,
                              at_margin, {}, "q");
  EXPECT_EQ(at_margin, (std::vector<char>{0, 1}));
  EXPECT_NEAR(d.distances[1], std::hypot(50.0, 5.0), 1e-9);  // distances are unchanged
  const Summary in = summarize_where(d.distances, inside);
  EXPECT_EQ(in.count, 2u);
  EXPECT_NEAR(in.mean, 4.0, 1e-9);
  // A closed surface has no boundary: everything is inside.
  const TestMesh sphere = tb::testing::uv_sphere(50.0, 16, 32);
  const MeshFootprint closed(sphere.vertices, sphere.faces);
  EXPECT_EQ(closed.boundary_edges(), 0u);
  EXPECT_FALSE(closed.on_boundary({0.0, 0.0, 50.0}));
}

TEST(ThresholdScore, PrecisionRecallAndF) {
  OneSided m2r, r2m;
  m2r.distances = {1.0, 3.0, 6.0, 12.0};
  r2m.distances = {1.0, 1.0, 4.0, 20.0};
  // tau 2: 1 of 4 model points, 2 of 4 reference points: F = 2 * 25 * 50 / 75.
  const ThresholdScore s2 = threshold_score(m2r, r2m, 2.0);
  EXPECT_DOUBLE_EQ(s2.precision_pct, 25.0);
  EXPECT_DOUBLE_EQ(s2.recall_pct, 50.0);
  EXPECT_NEAR(s2.fscore_pct, 100.0 / 3.0, 1e-12);
  const ThresholdScore s5 = threshold_score(m2r, r2m, 5.0);
  EXPECT_DOUBLE_EQ(s5.precision_pct, 50.0);
  EXPECT_DOUBLE_EQ(s5.recall_pct, 75.0);
  EXPECT_NEAR(s5.fscore_pct, 60.0, 1e-12);
  EXPECT_DOUBLE_EQ(threshold_score(m2r, r2m, 10.0).fscore_pct, 75.0);
}

TEST(TransformError, KnownRotationAndTranslation) {
  Eigen::Matrix4d est = Eigen::Matrix4d::Identity();
  est.topLeftCorner<3, 3>() =
      Eigen::AngleAxisd(10.0 * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  est.topRightCorner<3, 1>() = Eigen::Vector3d(3, 4, 0);
  const TransformError e = transform_error(est, Eigen::Matrix4d::Identity());
  EXPECT_NEAR(e.rotation_deg, 10.0, 1e-12);
  EXPECT_NEAR(e.translation_mm, 5.0, 1e-12);
  // Small angles stay accurate (acos would lose them): 1e-6 degrees.
  Eigen::Matrix3d tiny = Eigen::AngleAxisd(1e-6 * M_PI / 180, Eigen::Vector3d(1, 1, 0).normalized())
                             .toRotationMatrix();
  EXPECT_NEAR(rotation_angle_deg(tiny), 1e-6, 1e-12);
  Eigen::Matrix3d half = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_NEAR(rotation_angle_deg(half), 180.0, 1e-9);
}

TEST(TransformError, TranslationMeasuredAtTheObject) {
  // A 1° rotation about the camera's y axis, no translation, against the identity: at a body
  // 900 mm in front of the camera it moves the centroid by 900 * 2 sin(0.5°) mm.
  Eigen::Matrix4d est = Eigen::Matrix4d::Identity();
  est.topLeftCorner<3, 3>() =
      Eigen::AngleAxisd(M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const TransformError plain = transform_error(est, Eigen::Matrix4d::Identity());
  const TransformError at = transform_error_at(est, Eigen::Matrix4d::Identity(), {0, 0, 900});
  EXPECT_DOUBLE_EQ(plain.translation_mm, 0.0);
  EXPECT_NEAR(at.translation_mm, 900.0 * 2.0 * std::sin(0.5 * M_PI / 180), 1e-9);
  EXPECT_DOUBLE_EQ(at.rotation_deg, plain.rotation_deg);
  // The same rotation about the object itself moves its centre nowhere.
  Eigen::Matrix4d about = Eigen::Matrix4d::Identity();
  about.topLeftCorner<3, 3>() = est.topLeftCorner<3, 3>();
  about.topRightCorner<3, 1>() =
      Eigen::Vector3d(0, 0, 900) - est.topLeftCorner<3, 3>() * Eigen::Vector3d(0, 0, 900);
  EXPECT_NEAR(transform_error_at(about, Eigen::Matrix4d::Identity(), {0, 0, 900}).translation_mm,
              0.0, 1e-9);
}

TEST(RigidAlign, RecoversAKnownMotionOfACurvedSurface) {
  // Target and source sample the same analytic surface on different grids (2.5 mm and 3.1 mm
  // spacing), as a reference scan and a model do.
  const TestMesh target = tb::testing::bumpy_surface(121, 150.0);
  const TestMesh sampled = tb::testing::bumpy_surface(97, 150.0);
  Eigen::Matrix4d T_true = Eigen::Matrix4d::Identity();  // maps source onto target
  T_true.topLeftCorner<3, 3>() =
      Eigen::AngleAxisd(3.0 * M_PI / 180, Eigen::Vector3d(0.2, 1, 0.1).normalized())
          .toRotationMatrix();
  T_true.topRightCorner<3, 1>() = Eigen::Vector3d(4.0, -2.5, 3.0);
  const std::vector<Eigen::Vector3f> source = transformed(sampled.vertices, T_true.inverse());
  const AlignResult r = align_rigid(source, target.vertices);
  const TransformError e = transform_error(r.T_target_source, T_true);
  EXPECT_TRUE(r.converged) << r.iterations << " iterations, " << e.rotation_deg << " deg, "
                           << e.translation_mm << " mm";
  // Point-to-plane on a smooth surface: the only error left is the planar approximation between
  // target samples (curvature × spacing², a few µm here). 0.01° and 0.05 mm leave margin.
  EXPECT_LT(e.rotation_deg, 0.01);
  EXPECT_LT(e.translation_mm, 0.05);
  // The point-to-point RMS left is the sampling offset between the grids, about spacing/√12·√2.
  EXPECT_LT(r.inlier_rms_mm, 1.5);
}

TEST(RigidAlign, PrincipalAxesAndATurnSearchFindAMotionFromAnyStart) {
  // The phantom torso's front (28,000 points) as the reference, turned far away: 150° and 170°
  // about tilted axes and 600 mm off; the "view" is its left two thirds in the original frame.
  // From the principal axes and the turn search, the ICP lands on the motion (the same points:
  // within 0.05° and 0.3 mm, as the residual tests of the core).
  const std::vector<Eigen::Vector3f>& all = tb::testing::phantom_torso_front().points;
  float x_min = INFINITY, x_max = -INFINITY;
  for (const auto& p : all) x_min = std::min(x_min, p.x()), x_max = std::max(x_max, p.x());
  std::vector<Eigen::Vector3f> view;
  for (const auto& p : all)
    if (p.x() < x_min + (x_max - x_min) * 2.0f / 3.0f) view.push_back(p);
  for (const double deg : {150.0, 170.0}) {
    const Eigen::Matrix4d T_ref_view = tb::testing::motion_about(
        Eigen::Vector3d::Zero(), deg, Eigen::Vector3d(0.3, 1.0, -0.4).normalized(),
        Eigen::Vector3d(600.0, -200.0, 150.0));
    const RigidTarget reference(transformed(all, T_ref_view));
    const AlignResult r = align_by_principal_axes(view, reference);
    const TransformError e = transform_error(r.T_target_source, T_ref_view);
    EXPECT_LT(e.rotation_deg, 0.05) << deg;
    EXPECT_LT(e.translation_mm, 0.3) << deg;
    EXPECT_LT(r.median_mm, 0.01) << deg;
  }
  // Too few points to align: the identity, no throw.
  EXPECT_TRUE(
      align_by_principal_axes({view[0], view[1]}, RigidTarget(view)).T_target_source.isIdentity());
}

}  // namespace
}  // namespace tb::eval

namespace tb::eval {
namespace {

TEST(NearestNeighbors, ABoundedSearchFindsTheNearestWithinTheBoundAndNothingBeyond) {
  // 2,000 random points in a 100 mm cube and 500 queries around it: nearest_within gives the same
  // point and distance as nearest whenever that one is within the bound, and npos otherwise.
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 100.0f), q(-20.0f, 120.0f);
  std::vector<Eigen::Vector3f> pts(2000);
  for (auto& p : pts) p = {u(rng), u(rng), u(rng)};
  const NearestNeighbors nn(pts);
  int within = 0, beyond = 0;
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3f x(q(rng), q(rng), q(rng));
    float d_all = 0.0f, d_bounded = 0.0f;
    const std::size_t all = nn.nearest(x, d_all);
    const float bound = 16.0f;  // 4 mm
    const std::size_t bounded = nn.nearest_within(x, bound, d_bounded);
    if (d_all < bound) {
      ++within;
      EXPECT_EQ(bounded, all);
      EXPECT_EQ(d_bounded, d_all);
    } else {
      ++beyond;
      EXPECT_EQ(bounded, NearestNeighbors::npos);
    }
  }
  EXPECT_GT(within, 50);  // both branches were exercised
  EXPECT_GT(beyond, 50);
}

}  // namespace
}  // namespace tb::eval
