#pragma once

// Each subcommand registers itself on the CLI11 app and runs as a thin shell over library calls.
// Exit codes: 0 success, 1 the data has problems / the job failed, 2 usage errors (CLI11).

#include <CLI/CLI.hpp>
#include <functional>

namespace tb::app {

// A registered subcommand: parse options into the returned state, then `run()`.
using Runner = std::function<int()>;

Runner add_inspect_command(CLI::App& app);
Runner add_distance_command(CLI::App& app);
Runner add_synth_command(CLI::App& app);
Runner add_poses_command(CLI::App& app);
Runner add_segment_command(CLI::App& app);
Runner add_methods_command(CLI::App& app);
Runner add_reconstruct_command(CLI::App& app);
Runner add_sweep_command(CLI::App& app);
Runner add_merge_command(CLI::App& app);
Runner add_report_command(CLI::App& app);
Runner add_check_command(CLI::App& app);
Runner add_compare_command(CLI::App& app);
Runner add_stages_command(CLI::App& app);
Runner add_export_pairs_command(CLI::App& app);
Runner add_bench_pairs_command(CLI::App& app);
Runner add_basins_command(CLI::App& app);
Runner add_import_command(CLI::App& app);
Runner add_export_command(CLI::App& app);
Runner add_annotate_command(CLI::App& app);
Runner add_clinical_command(CLI::App& app);

}  // namespace tb::app
