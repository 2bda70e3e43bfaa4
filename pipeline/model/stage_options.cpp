#include "pipeline/model/stage_options.hpp"

#include <functional>
#include <map>
#include <optional>
#include <stdexcept>

#include "pipeline/io/enum_names.hpp"
#include "pipeline/io/yaml_util.hpp"

namespace tb::model {
namespace {

namespace fs = std::filesystem;

struct Entry {
  std::string key, type;
  std::function<void(ReconstructOptions&, const YAML::Node&, const std::string&, const fs::path&)>
      set;
  std::function<std::string(const ReconstructOptions&)> get;
};

// `ref` is a generic lambda returning the field of a (const or not) ReconstructOptions.
template <class Ref>
Entry real(std::string key, Ref ref) {
  return {std::move(key), "number",
          [ref](ReconstructOptions& o, const YAML::Node& n, const std::string& k,
                const fs::path& f) { ref(o) = io::as_finite_double(n, k, f); },
          [ref](const ReconstructOptions& o) { return io::shortest(ref(o)); }};
}

template <class Ref>
Entry integer(std::string key, Ref ref) {
  return {std::move(key), "integer",
          [ref](ReconstructOptions& o, const YAML::Node& n, const std::string& k,
                const fs::path& f) { ref(o) = io::as_int(n, k, f); },
          [ref](const ReconstructOptions& o) { return std::to_string(ref(o)); }};
}

template <class Ref>
Entry boolean(std::string key, Ref ref) {
  return {
      std::move(key), "bool",
      [ref](ReconstructOptions& o, const YAML::Node& n, const std::string& k, const fs::path& f) {
        const std::string v = n.IsScalar() ? n.Scalar() : std::string();
        if (v == "true") {
          ref(o) = true;
        } else if (v == "false") {
          ref(o) = false;
        } else {
          throw io::DatasetError(f, k + ": must be true or false");
        }
      },
      [ref](const ReconstructOptions& o) { return std::string(ref(o) ? "true" : "false"); }};
}

template <class Ref>
Entry text(std::string key, Ref ref) {
  return {std::move(key), "text",
          [ref](ReconstructOptions& o, const YAML::Node& n, const std::string& k,
                const fs::path& f) { ref(o) = io::as_string(n, k, f); },
          [ref](const ReconstructOptions& o) { return std::string(ref(o)); }};
}

// An enum whose values are named by its table (pipeline/io/enum_names.hpp).
template <class E, std::size_t N, class Ref>
Entry choice(std::string key, Ref ref, const io::EnumName<E> (&names)[N]) {
  const std::string type = io::joined_names(names, "|");
  return {std::move(key), type,
          [ref, &names, type](ReconstructOptions& o, const YAML::Node& n, const std::string& k,
                              const fs::path& f) {
            const std::string v = io::as_string(n, k, f);
            const std::optional<E> e = io::value_of(names, v);
            if (!e) throw io::DatasetError(f, k + ": '" + v + "' is not one of " + type);
            ref(o) = *e;
          },
          [ref, &names](const ReconstructOptions& o) {
            return std::string(io::name_of(names, ref(o)));
          }};
}

constexpr io::EnumName<cloud::OutlierParams::Mode> kOutlierModeNames[] = {
    {cloud::OutlierParams::Mode::Thesis, "thesis"}, {cloud::OutlierParams::Mode::Pcl, "pcl"}};
constexpr io::EnumName<reg::LateralSides> kLateralSidesNames[] = {
    {reg::LateralSides::LeftAtPositiveX, "left_at_positive_x"},
    {reg::LateralSides::LeftAtNegativeX, "left_at_negative_x"},
    {reg::LateralSides::Geometry, "geometry"}};

#define TB_FIELD(path) \
  [](auto& o) -> auto& { return o.path; }

void add_foreground(std::vector<Entry>& t, const std::string& p, bool pose) {
  // The two stages keep foreground settings of their own (pose selection measures every frame,
  // segmentation one per view).
  auto pick = [pose](auto& o) -> auto& {
    return pose ? o.pose.foreground : o.segmentation.foreground;
  };
  t.push_back(integer(
      p + "histogram_bins", [pick](auto& o) -> auto& { return pick(o).histogram_bins; }));
  t.push_back(real(
      p + "min_separation_mm", [pick](auto& o) -> auto& { return pick(o).min_separation_mm; }));
  t.push_back(real(
      p + "min_foreground_fraction", [pick](auto& o) -> auto& {
        return pick(o).min_foreground_fraction;
      }));
  t.push_back(boolean(
      p + "largest_component", [pick](auto& o) -> auto& { return pick(o).largest_component; }));
  t.push_back(boolean(
      p + "central_component", [pick](auto& o) -> auto& { return pick(o).central_component; }));
}

void add_outliers(std::vector<Entry>& t, const std::string& p, bool whole) {
  auto pick = [whole](auto& o) -> auto& { return whole ? o.outliers_whole : o.outliers_segment; };
  t.push_back(integer(
      p + "k", [pick](auto& o) -> auto& { return pick(o).k; }));
  t.push_back(choice(
      p + "mode", [pick](auto& o) -> auto& { return pick(o).mode; }, kOutlierModeNames));
  t.push_back(real(
      p + "normalized_threshold", [pick](auto& o) -> auto& {
        return pick(o).normalized_threshold;
      }));
  t.push_back(real(
      p + "stddev_multiplier", [pick](auto& o) -> auto& { return pick(o).stddev_multiplier; }));
}

std::vector<Entry> make_table() {
  std::vector<Entry> t;
  t.push_back(real("pairing.max_gap_ms", TB_FIELD(pairing.max_gap_ms)));
  t.push_back(boolean("pairing.drop_repeats", TB_FIELD(pairing.drop_repeats)));

  t.push_back(choice("pose.criterion", TB_FIELD(pose.criterion), pose::kPoseCriterionNames));
  t.push_back(integer("pose.kmeans_classes", TB_FIELD(pose.kmeans_classes)));
  t.push_back(real("pose.smoothing_sigma_frames", TB_FIELD(pose.smoothing_sigma_frames)));
  t.push_back(boolean("pose.adapt_sigma", TB_FIELD(pose.adapt_sigma)));
  t.push_back(real("pose.min_adapted_sigma_frames", TB_FIELD(pose.min_adapted_sigma_frames)));
  t.push_back(real("pose.lateral_level", TB_FIELD(pose.lateral_level)));
  t.push_back(choice("pose.lateral_rule", TB_FIELD(pose.lateral_rule), pose::kLateralRuleNames));
  t.push_back(real("pose.lateral_yaw_deg", TB_FIELD(pose.lateral_yaw_deg)));
  t.push_back(real("pose.lateral_yaw_min_deg", TB_FIELD(pose.lateral_yaw_min_deg)));
  t.push_back(real("pose.lateral_yaw_max_deg", TB_FIELD(pose.lateral_yaw_max_deg)));
  t.push_back(real("pose.yaw_sigma_deg", TB_FIELD(pose.yaw_sigma_deg)));
  t.push_back(choice("pose.frontal_rule", TB_FIELD(pose.frontal_rule), pose::kFrontalRuleNames));
  t.push_back(real("pose.frontal_level", TB_FIELD(pose.frontal_level)));
  t.push_back(real("pose.frontal_sigma_frames", TB_FIELD(pose.frontal_sigma_frames)));
  t.push_back(real("pose.frontal_sigma_max_deg", TB_FIELD(pose.frontal_sigma_max_deg)));
  t.push_back(
      choice("pose.left_view_side", TB_FIELD(pose.left_view_side), pose::kLeftViewSideNames));
  t.push_back(real("pose.out_of_frame_tolerance_pct", TB_FIELD(pose.out_of_frame_tolerance_pct)));
  t.push_back(real("pose.person_depth_span_mm", TB_FIELD(pose.person_depth_span_mm)));
  t.push_back(real("pose.width_percentile", TB_FIELD(pose.width_percentile)));
  add_foreground(t, "pose.foreground.", true);

  add_foreground(t, "segmentation.foreground.", false);
  t.push_back(integer("segmentation.gradient_size", TB_FIELD(segmentation.bottom.gradient_size)));
  t.push_back(
      real("segmentation.min_slope_mm_per_px", TB_FIELD(segmentation.bottom.min_slope_mm_per_px)));
  t.push_back(
      real("segmentation.max_slope_mm_per_px", TB_FIELD(segmentation.bottom.max_slope_mm_per_px)));
  t.push_back(
      real("segmentation.search_below_top_mm", TB_FIELD(segmentation.bottom.search_below_top_mm)));
  t.push_back(
      real("segmentation.fold_band_fraction", TB_FIELD(segmentation.bottom.fold_band_fraction)));
  t.push_back(real("segmentation.fallback_below_top_mm",
                   TB_FIELD(segmentation.bottom.fallback_below_top_mm)));
  t.push_back(real("segmentation.min_jump_mm", TB_FIELD(segmentation.edge.min_jump_mm)));
  t.push_back(integer("segmentation.dilate_px", TB_FIELD(segmentation.edge.dilate_px)));
  t.push_back(
      integer("segmentation.seed_search_rows", TB_FIELD(segmentation.edge.seed_search_rows)));
  t.push_back(
      real("segmentation.lateral_min_jump_mm", TB_FIELD(segmentation.edge.lateral_min_jump_mm)));
  t.push_back(real("segmentation.lateral_edge_max_slope",
                   TB_FIELD(segmentation.edge.lateral_edge_max_slope)));
  t.push_back(boolean("segmentation.oblique_cut", TB_FIELD(segmentation.oblique_cut)));
  t.push_back(
      boolean("segmentation.lateral_oblique_cut", TB_FIELD(segmentation.lateral_oblique_cut)));
  t.push_back(choice("segmentation.lateral_arm_side", TB_FIELD(segmentation.lateral_arm_side),
                     seg::kArmSideNames));

  t.push_back(integer("bilateral.half_window_px", TB_FIELD(bilateral.half_window_px)));
  t.push_back(real("bilateral.spatial_sigma_px", TB_FIELD(bilateral.spatial_sigma_px)));
  t.push_back(real("bilateral.range_sigma_fraction", TB_FIELD(bilateral.range_sigma_fraction)));
  t.push_back(real("bilateral.range_sigma_mm", TB_FIELD(bilateral.range_sigma_mm)));
  t.push_back(integer("closing.disk_radius_px", TB_FIELD(closing.disk_radius_px)));
  t.push_back(integer("grabcut.iterations", TB_FIELD(grabcut.iterations)));
  t.push_back(integer("grabcut.sure_margin_px", TB_FIELD(grabcut.sure_margin_px)));
  add_outliers(t, "outliers_whole.", true);
  add_outliers(t, "outliers_segment.", false);

  t.push_back(real("coarse.pre_rotation_deg", TB_FIELD(coarse.pre_rotation_deg)));
  t.push_back(boolean("coarse.pre_rotation_from_yaw", TB_FIELD(coarse.pre_rotation_from_yaw)));
  t.push_back(boolean("coarse.best_of_pre_rotations", TB_FIELD(coarse.best_of_pre_rotations)));
  t.push_back(text("coarse.method", TB_FIELD(coarse.method)));
  t.push_back(real("coarse.max_correspondence_mm", TB_FIELD(coarse.max_correspondence_mm)));
  t.push_back(boolean("coarse.keypoints", TB_FIELD(coarse.keypoints)));
  t.push_back(real("coarse.max_coarse_turn_deg", TB_FIELD(coarse.max_coarse_turn_deg)));
  t.push_back(choice("coarse.sides", TB_FIELD(coarse.sides), kLateralSidesNames));
  return t;
}

#undef TB_FIELD

const std::vector<Entry>& table() {
  static const std::vector<Entry> t = make_table();
  return t;
}

const Entry* find(const std::string& key) {
  for (const Entry& e : table()) {
    if (e.key == key) return &e;
  }
  return nullptr;
}

bool is_group(const std::string& prefix) {
  for (const Entry& e : table()) {
    if (e.key.rfind(prefix + ".", 0) == 0) return true;
  }
  return false;
}

// The names one level below `prefix` (a group or the top), for the error of an unknown key.
std::string names_below(const std::string& prefix) {
  std::string out;
  std::string last;
  const std::string p = prefix.empty() ? "" : prefix + ".";
  for (const Entry& e : table()) {
    if (e.key.rfind(p, 0) != 0) continue;
    const std::string rest = e.key.substr(p.size());
    const std::string name = rest.substr(0, rest.find('.'));
    if (name == last || out.find(" " + name + ",") != std::string::npos) continue;
    out += " " + name + ",";
    last = name;
  }
  if (!out.empty()) out.pop_back();
  return out;
}

void walk(const YAML::Node& map, const std::string& prefix, const fs::path& file,
          ReconstructOptions& o) {
  const std::string where = prefix.empty() ? "stages" : "stages." + prefix;
  if (!map.IsMap()) throw io::DatasetError(file, where + ": must be a map");
  for (const auto& kv : map) {
    if (!kv.first.IsScalar()) throw io::DatasetError(file, where + ": a key must be a name");
    const std::string name = kv.first.Scalar();
    const std::string key = prefix.empty() ? name : prefix + "." + name;
    if (const Entry* e = find(key)) {
      e->set(o, kv.second, "stages." + key, file);
    } else if (is_group(key)) {
      walk(kv.second, key, file, o);
    } else {
      throw io::DatasetError(file, "stages." + key + ": unknown key (known under " + where + ":" +
                                       names_below(prefix) + ")");
    }
  }
}

}  // namespace

std::vector<StageKey> stage_keys(const ReconstructOptions& options) {
  std::vector<StageKey> out;
  for (const Entry& e : table()) out.push_back({e.key, e.type, e.get(options)});
  return out;
}

void apply_stages(const YAML::Node& stages, const fs::path& file, ReconstructOptions& options) {
  ReconstructOptions o = options;
  walk(stages, "", file, o);
  try {
    o.pairing.validate();
    o.pose.validate();
    o.segmentation.validate();
    o.bilateral.validate();
    o.closing.validate();
    o.grabcut.validate();
    o.outliers_whole.validate();
    o.outliers_segment.validate();
    o.coarse.validate();
  } catch (const std::invalid_argument& e) {
    throw io::DatasetError(file, std::string("stages: ") + e.what());
  }
  options = o;
}

ReconstructOptions load_stages_file(const fs::path& file, const ReconstructOptions& base) {
  const YAML::Node root = io::load_yaml_file(file);
  if (!root.IsMap()) throw io::DatasetError(file, "must be a YAML map with a `stages:` key");
  ReconstructOptions o = base;
  if (root["stages"]) apply_stages(root["stages"], file, o);
  return o;
}

std::string stages_yaml(const ReconstructOptions& options) {
  std::string out = "stages:\n";
  std::vector<std::string> open;  // the groups of the previous key, outermost first
  for (const Entry& e : table()) {
    std::vector<std::string> path;
    std::size_t b = 0;
    for (std::size_t end; (end = e.key.find('.', b)) != std::string::npos; b = end + 1)
      path.push_back(e.key.substr(b, end - b));
    std::size_t same = 0;
    while (same < path.size() && same < open.size() && path[same] == open[same]) ++same;
    for (std::size_t d = same; d < path.size(); ++d)
      out += std::string(2 + 2 * d, ' ') + path[d] + ":\n";
    open = path;
    out += std::string(2 + 2 * path.size(), ' ') + e.key.substr(b) + ": " + e.get(options) + "\n";
  }
  return out;
}

std::string stages_text(const ReconstructOptions& options) {
  std::string s;
  for (const Entry& e : table()) s += e.key + "=" + e.get(options) + ";";
  return s;
}

}  // namespace tb::model
