#pragma once

// A patient's share of a sweep (docs/cluster.md's unit of shared work): its poses, segmentation
// scores and reference scan, computed once by the first worker that needs them. Internal to the
// runner.

#include <filesystem>
#include <mutex>
#include <optional>
#include <string>

#include "pipeline/io/dataset.hpp"
#include "pipeline/model/reconstruct.hpp"
#include "pipeline/model/reference_eval.hpp"
#include "pipeline/pose/patient_poses.hpp"
#include "reports/results.hpp"

namespace tb::sweep::detail {

// What a patient's cells share: computed once by the first worker that needs it.
struct PatientContext {
  std::mutex mutex;
  bool ready = false;
  std::string error;  // non-empty: the patient cannot be run; every cell fails with it
  std::optional<io::Patient> patient;
  std::optional<pose::PatientPoses> poses;
  std::optional<model::ReferenceScan> reference;
  model::ViewCache cloud_cache;  // clouds the patient's scenarios share (S2-S4: the same wPC)
  reports::ResultRow base;       // the patient-level columns (site, pose hits, segmentation scores)
  double time_poses_ms = 0.0;
  std::string pose_note;  // for the notes column
  int groups_left = 0;    // (patient, scenario) groups still to run; at 0 the context is freed
};

// Opens the patient and fills `c`: the patient-level columns (site, footage, pose hits and
// distances, segmentation scores on the manual frames), the poses, the reference and, with
// `clinical`, the reference's own clinical measures. Throws on a patient that cannot be run.
void fill_patient(PatientContext& c, const std::filesystem::path& dataset, const std::string& id,
                  const model::ReconstructOptions& o, bool clinical);

}  // namespace tb::sweep::detail
