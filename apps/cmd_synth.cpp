#include <fmt/format.h>

#include <chrono>
#include <memory>

#include "commands.hpp"
#include "ground_truth/preview.hpp"
#include "ground_truth/synth.hpp"

namespace tb::app {
namespace {

struct SynthArgs {
  std::string preset;
  std::string out;
  std::uint64_t seed = 1;
  int patients = 0;
  int frames = 0;
  std::string preview;
  std::string color_format = "jpeg";
  int jpeg_quality = 92;
  bool noise_free = false;
};

}  // namespace

Runner add_synth_command(CLI::App& app) {
  auto a = std::make_shared<SynthArgs>();
  std::string preset_help = "dataset preset:";
  for (const auto& p : gt::presets()) preset_help += "\n  " + p.name + ": " + p.description;
  CLI::App* cmd = app.add_subcommand(
      "synth",
      "Generate synthetic patients (phantom, turn, Kinect v1 model) with exact ground truth");
  cmd->add_option("--preset", a->preset, preset_help);
  cmd->add_option("--out", a->out, "dataset folder to write (created)");
  cmd->add_option("--seed", a->seed, "random seed: the same seed writes identical files")
      ->capture_default_str();
  cmd->add_option("--patients", a->patients, "number of patients (default: the preset's)")
      ->check(CLI::Range(1, 999));
  cmd->add_option("--frames", a->frames,
                  "depth frames of every patient (default: the preset's range)")
      ->check(CLI::Range(20, 5000));
  cmd->add_option("--preview", a->preview, "write contact sheets of this patient folder and exit");
  cmd->add_option("--color-format", a->color_format, "jpeg or png")
      ->check(CLI::IsMember({"jpeg", "png"}))
      ->capture_default_str();
  cmd->add_option("--jpeg-quality", a->jpeg_quality, "JPEG quality")
      ->check(CLI::Range(90, 100))
      ->capture_default_str();
  cmd->add_flag("--noise-free", a->noise_free,
                "switch every sensor effect off (exact depth, clean color)");
  return [a]() {
    if (!a->preview.empty()) {
      for (const auto& f : gt::write_contact_sheets(a->preview))
        fmt::print("wrote {}\n", f.string());
      return 0;
    }
    if (a->preset.empty() || a->out.empty())
      throw std::runtime_error("synth needs --preset NAME and --out DIR (or --preview DIR)");
    gt::Preset preset = gt::find_preset(a->preset);
    if (a->frames > 0) preset.min_frames = preset.max_frames = a->frames;
    gt::SynthOptions o;
    o.jpeg_color = a->color_format == "jpeg";
    o.jpeg_quality = a->jpeg_quality;
    if (a->noise_free) {
      o.sensor = gt::SensorParams::noise_free();
      o.color.noise = o.color.blur = false;
    }
    const auto start = std::chrono::steady_clock::now();
    const std::optional<int> patients =
        a->patients > 0 ? std::optional<int>(a->patients) : std::nullopt;
    fmt::print("synth {} seed {}: {} patients into {}\n", preset.name, a->seed,
               patients.value_or(preset.patients), a->out);
    const auto summaries = gt::synthesize_dataset(a->out, preset, a->seed, patients, o);
    for (const auto& s : summaries) {
      fmt::print(
          "  {}: {} depth / {} color frames ({} dropped, {} repeated) in {:.1f} s (setup {:.1f}, "
          "frames {:.1f}); {}\n",
          s.id, s.depth_frames, s.color_frames, s.dropped, s.repeated, s.seconds, s.setup_seconds,
          s.frames_seconds, s.body);
    }
    fmt::print("done in {:.1f} s\n",
               std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    return 0;
  };
}

}  // namespace tb::app
