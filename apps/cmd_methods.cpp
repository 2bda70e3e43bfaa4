#include <fmt/format.h>

#include "commands.hpp"
#include "pipeline/registration/method.hpp"

namespace tb::app {
namespace {

std::string number(double v) {
  if (v >= 1e99) return "unlimited";
  return fmt::format("{:g}", v);
}

int run_methods() {
  for (const auto& m : reg::registered_methods()) {
    fmt::print("{}  {}\n", m.name, m.description);
    fmt::print("  {:<28} {:>11} {:>11}  {:<5} {}\n", "parameter", "default", "thesis", "unit",
               "meaning");
    for (const auto& p : m.params) {
      fmt::print("  {:<28} {:>11} {:>11}  {:<5} {}\n", p.name, number(p.default_value),
                 number(p.thesis_value), p.unit.empty() ? "-" : p.unit, p.meaning);
    }
    fmt::print("\n");
  }
  return 0;
}

}  // namespace

Runner add_methods_command(CLI::App& app) {
  app.add_subcommand(
      "methods",
      "List the registration methods with their parameters, defaults (default and thesis "
      "profiles), units and meaning");
  return [] { return run_methods(); };
}

}  // namespace tb::app
