#pragma once

// Quality flags without truth (docs/quality.md): what a cell can say about itself when there is
// no ground truth to compare with — each lateral view's overlap with the frontal half after the
// fine registration, its inlier RMS, the turn and the turn's axis it implies, how the stages
// ended — and one `suspect` verdict with its reasons. The bounds were chosen on the tuning
// presets (docs/tuning.md) and are judged as a detector on presets with truth (docs/quality.md).

#include <optional>
#include <string>
#include <vector>

#include "pipeline/model/reconstruct.hpp"
#include "pipeline/registration/view_registration.hpp"

namespace tb::model {

struct ViewQuality {
  bool registered = false;   // the fine stage returned a result
  double overlap_pct = 0.0;  // lateral points within reg::kScoreDistanceMm of the frontal half
  double inlier_rms_mm = 0.0;
  // The final estimate's rotation: its angle (the turn between the two poses) and the angle of
  // its axis from the camera's vertical (the patient turns about a vertical axis).
  double turn_deg = 0.0;
  double axis_tilt_deg = 0.0;
};

ViewQuality view_quality(const reg::ViewRegistration& v);

struct QualityBounds {
  double min_overlap_pct = 25.0;
  double max_inlier_rms_mm = 8.0;
  // The lateral poses lie 20-50 deg from the frontal one (thesis §4.2.3); a turn outside this
  // range is a pose outside its interval or a registration that slid.
  double min_turn_deg = 10.0;
  double max_turn_deg = 70.0;
  // The camera's pitch tilts the turn's axis in its frame; beyond this the rotation is not a turn.
  double max_axis_tilt_deg = 15.0;
  // The left and right views turn about one axis: their axes within this (the body's lean and
  // sway during the turn moves each a little).
  double max_axes_angle_deg = 25.0;
};

struct Verdict {
  bool suspect = false;
  std::vector<std::string> reasons;  // one short phrase each, e.g. "left: overlap 21% < 25%"
  std::string text() const;          // the reasons joined by "; "
};

// The verdict of one reconstruction: its views' qualities against the bounds and a fine stage
// that gave up. Not here: a fold the segmentation did not find (said in the notes: it fired far
// more on good views than on bad ones) and a reference placement that failed
// (`reference_alignment` failed: its distances are left empty, not wrong). docs/quality.md.
Verdict assess(const Reconstruction& r, const QualityBounds& bounds);

}  // namespace tb::model
