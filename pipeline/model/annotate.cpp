#include "pipeline/model/annotate.hpp"

#include <filesystem>

#include "pipeline/io/annotations.hpp"
#include "pipeline/io/errors.hpp"
#include "pipeline/io/images.hpp"
#include "pipeline/pose/patient_poses.hpp"

namespace tb::model {
namespace fs = std::filesystem;

AnnotateResult annotate_patient(const io::Patient& patient, const ReconstructOptions& stages,
                                const AnnotateOptions& o) {
  const io::PatientPaths& paths = patient.paths();
  if (!o.overwrite) {
    if (fs::exists(paths.poses_yaml))
      throw io::DatasetError(paths.poses_yaml, "exists (--overwrite replaces the annotations)");
    for (const char* name : kEvaluatedSegments) {
      if (fs::exists(paths.mask(name)))
        throw io::DatasetError(paths.mask(name), "exists (--overwrite replaces the annotations)");
    }
  }
  AnnotateResult r;
  if (o.picks) {
    r.picks = *o.picks;
    for (std::size_t v = 0; v < 3; ++v) {
      if (!patient.depth_index(r.picks[v])) {
        throw io::DatasetError(paths.depth_dir,
                               std::string("no depth frame has the id given for the ") +
                                   io::view_key(io::kViews[v]) + " pose (" +
                                   std::to_string(r.picks[v]) + ")");
      }
    }
  } else {
    const pose::PatientPoses p = pose::select_patient_poses(patient, stages.pose, stages.pairing);
    if (!p.selection.ok()) {
      throw io::DatasetError(paths.depth_dir, "the automatic pose selection failed (" +
                                                  p.selection.message +
                                                  "): give the three frames instead");
    }
    r.picks = p.frame_ids;
    r.automatic_picks = true;
  }
  io::PoseAnnotations a;
  a.manual = r.picks;
  for (std::size_t v = 0; v < 3; ++v)
    a.intervals[v] = {r.picks[v] - o.interval_half_width, r.picks[v] + o.interval_half_width};
  std::error_code ec;
  fs::create_directories(paths.masks_dir, ec);
  if (ec) throw io::DatasetError(paths.masks_dir, "cannot be created: " + ec.message());
  io::write_pose_annotations(paths.poses_yaml, a);
  // The segmentation reads the picks back from the patient's annotations, as `segment` does.
  const io::Patient annotated = io::Patient::open(paths.root.parent_path(), patient.id());
  r.segmentation = evaluate_segmentation(annotated, stages.segmentation);
  if (r.segmentation.status != "ok") return r;
  for (std::size_t k = 0; k < kEvaluatedSegments.size(); ++k) {
    if (!r.segmentation.automatic[k].empty())
      io::write_mask_png(paths.mask(kEvaluatedSegments[k]), r.segmentation.automatic[k]);
  }
  return r;
}

}  // namespace tb::model
