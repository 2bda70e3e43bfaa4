#include <cmath>
#include <initializer_list>
#include <stdexcept>
#include <string>

#include "pipeline/registration/core/icp_core.hpp"

// The chain's parts by name (the YAML spelling) and the robust kernels' weights and costs.
namespace tb::reg::core {
namespace {

template <class E>
E parse(const std::string& text, std::initializer_list<E> all, const char* what) {
  std::string names;
  for (const E e : all) {
    if (text == to_string(e)) return e;
    names += (names.empty() ? "" : ", ") + std::string(to_string(e));
  }
  throw std::invalid_argument(std::string(what) + " '" + text + "' (known: " + names + ")");
}

}  // namespace

const char* to_string(Residual r) {
  switch (r) {
    case Residual::PointToPoint:
      return "point_to_point";
    case Residual::PointToPlane:
      return "point_to_plane";
    case Residual::Symmetric:
      return "symmetric";
    case Residual::PlaneToPlane:
      return "plane_to_plane";
  }
  return "?";
}
const char* to_string(Kernel k) {
  switch (k) {
    case Kernel::None:
      return "none";
    case Kernel::Huber:
      return "huber";
    case Kernel::Cauchy:
      return "cauchy";
    case Kernel::Tukey:
      return "tukey";
    case Kernel::GemanMcClure:
      return "geman_mcclure";
  }
  return "?";
}
const char* to_string(Solver s) {
  return s == Solver::GaussNewton ? "gauss_newton" : "levenberg_marquardt";
}
const char* to_string(Association a) { return a == Association::KdTree ? "kd_tree" : "projective"; }
Association association_from(const std::string& t) {
  return parse(t, {Association::KdTree, Association::Projective}, "association");
}
Residual residual_from(const std::string& t) {
  return parse(
      t,
      {Residual::PointToPoint, Residual::PointToPlane, Residual::Symmetric, Residual::PlaneToPlane},
      "residual");
}
Kernel kernel_from(const std::string& t) {
  return parse(t,
               {Kernel::None, Kernel::Huber, Kernel::Cauchy, Kernel::Tukey, Kernel::GemanMcClure},
               "kernel");
}
Solver solver_from(const std::string& t) {
  return parse(t, {Solver::GaussNewton, Solver::LevenbergMarquardt}, "solver");
}

double kernel_weight(Kernel k, double u) {
  const double a = std::abs(u), u2 = u * u;
  switch (k) {
    case Kernel::None:
      return 1.0;
    case Kernel::Huber:
      return a <= 1.0 ? 1.0 : 1.0 / a;
    case Kernel::Cauchy:
      return 1.0 / (1.0 + u2);
    case Kernel::Tukey:
      return a < 1.0 ? (1.0 - u2) * (1.0 - u2) : 0.0;
    case Kernel::GemanMcClure:
      return 1.0 / ((1.0 + u2) * (1.0 + u2));
  }
  return 1.0;
}

double kernel_cost(Kernel k, double u) {
  const double a = std::abs(u), u2 = u * u;
  switch (k) {
    case Kernel::None:
      return 0.5 * u2;
    case Kernel::Huber:
      return a <= 1.0 ? 0.5 * u2 : a - 0.5;
    case Kernel::Cauchy:
      return 0.5 * std::log1p(u2);
    case Kernel::Tukey:
      return a < 1.0 ? (1.0 - std::pow(1.0 - u2, 3)) / 6.0 : 1.0 / 6.0;
    case Kernel::GemanMcClure:
      return 0.5 * u2 / (1.0 + u2);
  }
  return 0.5 * u2;
}

double kernel_constant(Kernel k) {
  switch (k) {
    case Kernel::None:
      return 1.0;
    case Kernel::Huber:
      return 1.345;
    case Kernel::Cauchy:
      return 2.3849;
    case Kernel::Tukey:
      return 4.6851;
    case Kernel::GemanMcClure:
      return 1.0;
  }
  return 1.0;
}

}  // namespace tb::reg::core
