#pragma once

// The sweep's row filling: what a cell's registration, model, mesh, colours and clinical
// measures put into results.csv's columns (reports/results.hpp). Internal to the runner.

#include <string>

#include "eval/distances.hpp"
#include "pipeline/io/dataset.hpp"
#include "pipeline/model/clinical.hpp"
#include "pipeline/model/reconstruct.hpp"
#include "pipeline/model/reference_eval.hpp"
#include "reports/results.hpp"
#include "scenarios/scenario.hpp"

namespace tb::sweep::detail {

// The clinical measures (schema 6, docs/clinical.md) of a surface against the truth: each
// breast's volume and its error (in % but for a mastectomy's, whose truth is a hollow of a few
// mL), the nipples' errors, the asymmetry's, the inter-nipple and notch-to-nipple distances',
// the folds' height difference's. `prefix` "reference_": the reference scan's own volume and
// nipple errors, what the measure costs before any reconstruction.
void set_clinical(reports::ResultRow& row, const model::ClinicalMeasures& m,
                  const model::BreastsTruth& t, const std::string& prefix);

// One lateral view's registration columns (`side` left or right): errors at each stage, the fine
// stage's reason, iterations, fitness and flags, and its times.
void set_registration(reports::ResultRow& row, const std::string& side,
                      const model::LateralResult& lr);

// The model's surface (schema 5): made, measured against the reference when there is one; a
// model that cannot be meshed leaves the columns empty and says why in the notes.
std::string set_mesh(reports::ResultRow& row, const model::Reconstruction& r,
                     const model::ReferenceScan* reference, const model::FrontalShare* share);

// The model's colours (scenario `color_transfer: true`; docs/color.md): scored against the
// reference's vertex colours as the Kinect gave them, corrected with the HD photos (r.model's
// colours change: the mesh and the saved model take the corrected ones), scored again; with
// `color_interpolation: true` the lateral views first take the frontal one's colours. A patient
// without HD photos or coloured reference leaves the columns empty and says why in the notes.
std::string set_color(reports::ResultRow& row, const io::Patient& patient, model::Reconstruction& r,
                      const model::ReferenceScan& reference, const model::FrontalShare* share,
                      bool interpolate);

void set_comparison(reports::ResultRow& row, const eval::Comparison& c);

// What a registered cell measures beside its registration: the reference placement it stands
// on, the distances to the reference (none when that placement failed), the colour and mesh
// columns (mesh: the sweep file's `mesh: true`) and the quality verdict. `share`: the group's
// frontal share, or null; `reference`: the patient's scan, or null. Returns the notes these add,
// a failed placement's reason first. `share_ms`: the group's shared frontal work, charged to this
// cell's evaluation time.
std::string set_measures(reports::ResultRow& row, const io::Patient& patient,
                         model::Reconstruction& r, const model::ReferenceScan* reference,
                         const model::FrontalShare* share, const scenarios::Scenario& sc, bool mesh,
                         double share_ms);

}  // namespace tb::sweep::detail
