#include <iostream>
#include <map>
#include <opencv2/core/utils/logger.hpp>

#include "commands.hpp"

int main(int argc, char** argv) {
  // Our loaders report bad images themselves, in one line each; silence OpenCV's own chatter.
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);

  CLI::App app{
      "torsobench: evaluation and benchmarking harness for rigid 3D torso reconstruction "
      "from Kinect RGB-D recordings"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "torsobench 0.1.0");

  std::map<const CLI::App*, tb::app::Runner> runners;
  auto add = [&](tb::app::Runner (*make)(CLI::App&)) {
    const std::size_t before = app.get_subcommands({}).size();
    tb::app::Runner run = make(app);
    runners[app.get_subcommands({}).at(before)] = std::move(run);
  };
  add(&tb::app::add_inspect_command);
  add(&tb::app::add_distance_command);
  add(&tb::app::add_synth_command);
  add(&tb::app::add_poses_command);
  add(&tb::app::add_segment_command);
  add(&tb::app::add_methods_command);
  add(&tb::app::add_stages_command);
  add(&tb::app::add_reconstruct_command);
  add(&tb::app::add_sweep_command);
  add(&tb::app::add_merge_command);
  add(&tb::app::add_report_command);
  add(&tb::app::add_check_command);
  add(&tb::app::add_compare_command);
  add(&tb::app::add_export_pairs_command);
  add(&tb::app::add_bench_pairs_command);
  add(&tb::app::add_basins_command);
  add(&tb::app::add_import_command);
  add(&tb::app::add_export_command);
  add(&tb::app::add_annotate_command);
  add(&tb::app::add_clinical_command);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11 prints the message (or the help); every usage error exits 2, as the README says.
    return app.exit(e) == 0 ? 0 : 2;
  }
  for (const auto& [sub, run] : runners) {
    if (sub->parsed()) {
      try {
        return run();
      } catch (const std::exception& e) {
        std::cerr << "error: " << e.what() << "\n";
        return 1;
      }
    }
  }
  return 2;
}
