#pragma once

// The registration core (docs/registration_core.md): ICP from small parts on Eigen + nanoflann
// + OpenMP, no PCL. A method is a chain — correspondences on a k-d tree of the target built once
// per registration, rejectors, a residual, a robust kernel, a Gauss-Newton or Levenberg-Marquardt
// step on SE(3), and a termination test that says which criterion ended the run — declared in
// YAML (pipeline/registration/methods/*.yaml).

#include <Eigen/Core>
#include <string>
#include <vector>

#include "pipeline/cloud/point_cloud.hpp"
#include "pipeline/io/enum_names.hpp"
#include "pipeline/registration/result.hpp"

namespace tb::reg::core {

enum class Residual { PointToPoint, PointToPlane, Symmetric, PlaneToPlane };
enum class Kernel { None, Huber, Cauchy, Tukey, GemanMcClure };
enum class Solver { GaussNewton, LevenbergMarquardt };
// How a moved source point finds its target point: the nearest one in a k-d tree of the target,
// or by projection into the target's depth frame (the nearest within a window of pixels around
// where it lands; the target must keep its grid, cloud::ViewCloud::has_grid), where the normals
// come from the grid's neighbours too.
enum class Association { KdTree, Projective };

inline constexpr io::EnumName<Residual> kResidualNames[] = {
    {Residual::PointToPoint, "point_to_point"},
    {Residual::PointToPlane, "point_to_plane"},
    {Residual::Symmetric, "symmetric"},
    {Residual::PlaneToPlane, "plane_to_plane"}};
inline constexpr io::EnumName<Kernel> kKernelNames[] = {{Kernel::None, "none"},
                                                        {Kernel::Huber, "huber"},
                                                        {Kernel::Cauchy, "cauchy"},
                                                        {Kernel::Tukey, "tukey"},
                                                        {Kernel::GemanMcClure, "geman_mcclure"}};
inline constexpr io::EnumName<Solver> kSolverNames[] = {
    {Solver::GaussNewton, "gauss_newton"}, {Solver::LevenbergMarquardt, "levenberg_marquardt"}};
inline constexpr io::EnumName<Association> kAssociationNames[] = {
    {Association::KdTree, "kd_tree"}, {Association::Projective, "projective"}};

const char* to_string(Residual r);
const char* to_string(Kernel k);
const char* to_string(Solver s);
const char* to_string(Association a);
// Parse the YAML spelling (point_to_plane, tukey, gauss_newton, ...); throws
// std::invalid_argument listing the choices.
Residual residual_from(const std::string& text);
Kernel kernel_from(const std::string& text);
Solver solver_from(const std::string& text);
Association association_from(const std::string& text);

// The structure of a chain (what the YAML names).
struct ChainSpec {
  Residual residual = Residual::PointToPlane;
  Kernel kernel = Kernel::None;
  Solver solver = Solver::GaussNewton;
  bool mutual = false;  // rejector: only mutual nearest neighbours are pairs
  Association association = Association::KdTree;
};

// The numbers of a chain (the method's parameters, overridable with --param / params:).
struct ChainParams {
  double max_correspondence_mm = 20.0;  // rejector: pairs farther apart are dropped
  // > max_correspondence_mm: the first iteration's limit, shrunk by correspondence_decay each
  // iteration down to max_correspondence_mm (0: the limit is fixed)
  double max_correspondence_start_mm = 0.0;
  double correspondence_decay = 0.5;
  double max_step_rotation_deg = 0.0;  // a step that turns more is shortened to this (0: off)
  double trim_fraction = 1.0;          // rejector: keep this share of the nearest pairs
  double normal_max_angle_deg = 0.0;   // rejector: normals further apart are dropped (0: off)
  double kernel_scale_mm = 0.0;        // the kernel's scale; 0: its constant x 1.4826 MAD
  int max_iterations = 100;
  double step_translation_mm = 1e-3;   // stop when a step moves less than this ...
  double step_rotation_deg = 1e-3;     // ... and turns less than this
  int cost_window = 3;                 // stop when the robust cost changed by less than
  double cost_relative_change = 1e-6;  // this fraction over the last cost_window steps (0: off),
  // counting only a run of iterations whose pair sets changed by at most this fraction of the
  // pairs each (1: every iteration counts)
  double cost_max_pairs_changed = 1.0;
  double time_cap_s = 30.0;
  int source_stride = 6;  // every n-th source point takes part (chosen on thesis7: README)
  int normal_k = 20;      // neighbours of the PCA normals (and GICP's covariances)
  double covariance_epsilon = 1e-3;  // GICP: the plane covariance's normal variance (Segal)
  int projective_window_px = 2;      // projective association: search (2r + 1)^2 pixels
  int kd_tree_iterations = 0;        // projective association: the first ones pair on a k-d tree
  int grid_normal_radius_px = 0;     // > 0: normals by PCA over this pixel radius of a grid cloud
  // point_to_plane: each sampled source point moves onto the plane fitted through its PCA
  // neighbourhood, and each residual is measured to the plane fitted through the target point's
  // (through their centroids, not the points), so that both views' depth noise and quantisation
  // average out. Needs PCA normals: the k-d tree's or the grid window's.
  bool plane_at_centroid = false;
};

// The robust kernel's weight w(u) = psi(u) / u and cost rho(u) at u = residual / scale.
double kernel_weight(Kernel k, double u);
double kernel_cost(Kernel k, double u);
// The tuning constant that scales 1.4826 MAD when kernel_scale_mm is 0 (95 % efficiency under
// Gaussian noise: Huber 1.345, Cauchy 2.3849, Tukey 4.6851, Geman-McClure 1).
double kernel_constant(Kernel k);

// Registers `source` into `target` from T_init (T_target_source). Reasons: transform (the step
// fell below both step limits), cost (the robust cost stopped improving), iterations, time_cap,
// no_correspondences (fewer than 6 pairs), failed. Fitness and inlier RMS are left to the caller
// (reg::score_result, by the stage). Never throws on bad data.
RegistrationResult align(const ChainSpec& spec, const ChainParams& params,
                         const cloud::ViewCloud& source, const cloud::ViewCloud& target,
                         const Eigen::Matrix4d& T_init);

// Normals from a cloud's depth grid: the cross product of the differences to the nearest present
// neighbours left/right and up/down (within 2 pixels), turned towards the camera; a point
// without such neighbours gets a zero normal. With `covariances`, GICP's plane covariance of
// each (epsilon along the normal, 1 in the plane).
std::vector<Eigen::Vector3d> grid_normals(const cloud::ViewCloud& cloud,
                                          std::vector<Eigen::Matrix3d>* covariances = nullptr,
                                          double covariance_epsilon = 1e-3);

// Normals from a cloud's depth grid by PCA: over the present pixels within `radius_px` pixels
// of each point that lie within 15 mm of it in 3D (a depth step is no neighbour), turned towards
// the camera; fewer than 3 such points give a zero normal. The method parameter
// grid_normal_radius_px.
std::vector<Eigen::Vector3d> grid_pca_normals(const cloud::ViewCloud& cloud, int radius_px,
                                              std::vector<Eigen::Matrix3d>* covariances = nullptr,
                                              double covariance_epsilon = 1e-3);

// PCA normals over k neighbours, turned towards the camera at the cloud's origin; a point with
// fewer than 3 neighbours gets a zero normal.
std::vector<Eigen::Vector3d> pca_normals(const std::vector<Eigen::Vector3f>& points, int k,
                                         std::vector<Eigen::Matrix3d>* covariances = nullptr,
                                         double covariance_epsilon = 1e-3);

}  // namespace tb::reg::core
