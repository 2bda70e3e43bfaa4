#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>

#include "pipeline/registration/core/icp_core.hpp"

// The chain's parts by name (the YAML spelling) and the robust kernels' weights and costs.
namespace tb::reg::core {
namespace {

template <class E, std::size_t N>
E parse(const std::string& text, const io::EnumName<E> (&table)[N], const char* what) {
  if (const std::optional<E> e = io::value_of(table, text)) return *e;
  throw std::invalid_argument(std::string(what) + " '" + text +
                              "' (known: " + io::joined_names(table, ", ") + ")");
}

}  // namespace

const char* to_string(Residual r) { return io::name_of(kResidualNames, r); }
const char* to_string(Kernel k) { return io::name_of(kKernelNames, k); }
const char* to_string(Solver s) { return io::name_of(kSolverNames, s); }
const char* to_string(Association a) { return io::name_of(kAssociationNames, a); }
Association association_from(const std::string& t) {
  return parse(t, kAssociationNames, "association");
}
Residual residual_from(const std::string& t) { return parse(t, kResidualNames, "residual"); }
Kernel kernel_from(const std::string& t) { return parse(t, kKernelNames, "kernel"); }
Solver solver_from(const std::string& t) { return parse(t, kSolverNames, "solver"); }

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
