#pragma once

// The parametric female body ("phantom"): a smooth torso built from superelliptic cross-sections
// between key anthropometric levels, breasts as displacement fields with ptosis and an
// infra-mammary fold, abdomen, arms with hands on hips (two-bone IK), legs and head — a triangle
// mesh with a body-part label and an albedo per vertex.
//
// Body frame (mm): origin on the floor on the rotation axis; x towards the patient's left, y up,
// z anterior (out of the chest).

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "ground_truth/body_params.hpp"

namespace tb::gt {

// Label codes written into the label images (ground_truth/labels/<id>.png). 0 is background.
enum class BodyPart : std::uint8_t {
  Background = 0,
  TorsoRigid = 1,  // from the shoulder line down to the infra-mammary fold, within 45° cuts up
                   // from the armpits
  BreastLeft = 2,
  BreastRight = 3,
  ArmLeft = 4,  // including the shoulder cap outside the 45° cut
  ArmRight = 5,
  NeckHead = 6,  // and, above the shoulder line, the neck's root and the upper trapezius
  Abdomen = 7,   // below the infra-mammary fold down to the crotch
  Legs = 8,
};
const char* body_part_name(BodyPart p);
// Whether a label belongs to the rigid registration segment (rPC): torso and breasts.
inline bool is_rigid_segment(std::uint8_t label) { return label == 1 || label == 2 || label == 3; }

struct BodyMesh {
  std::vector<Eigen::Vector3f> vertices;  // body frame, mm
  std::vector<Eigen::Vector3f> normals;   // unit, outward
  std::vector<Eigen::Vector3i> faces;
  std::vector<std::uint8_t> labels;                 // BodyPart per vertex
  std::vector<std::array<std::uint8_t, 3>> albedo;  // sRGB per vertex

  void append(const BodyMesh& other);
};

// What moves during the recording, besides the rigid pose of the torso.
struct BodyState {
  double breathing_phase = 0.0;  // radians
  double twist_deg = 0.0;        // hips and legs relative to the rigid torso, about the vertical
  Eigen::Vector3d hand_offset_left = Eigen::Vector3d::Zero();  // hands slipping on the hips (mm)
  Eigen::Vector3d hand_offset_right = Eigen::Vector3d::Zero();
  double elbow_swing_left_deg = 0.0;  // rotation of the elbow about the shoulder–hand line
  double elbow_swing_right_deg = 0.0;
  double step_left_mm = 0.0;  // legs stepping (forward/back)
  double step_right_mm = 0.0;
};

struct BreathingParams {
  double chest_mm = 4.0;    // peak-to-peak displacement of the chest surface
  double abdomen_mm = 6.0;  // peak-to-peak displacement of the abdomen
};

struct MeshResolution {
  // ~4.5 mm between torso vertices: about 3 px at 0.9 m, where the facets' chord error on the
  // most curved part (a breast, r ≈ 60 mm) is 4.5²/(8·60) = 0.04 mm, far below the sensor's
  // resolution; the reference scan is sampled far more finely.
  int torso_rows = 180;
  int torso_cols = 210;
  int arm_rings_per_100mm = 25;
  int arm_segments = 20;
  int head_rings = 36;
  int head_segments = 56;
};

class Phantom {
 public:
  Phantom(const BodyParams& params, const BreathingParams& breathing,
          const MeshResolution& resolution = {});

  const BodyParams& params() const { return p_; }
  // The whole body in the given state, in body coordinates.
  BodyMesh pose(const BodyState& state) const;
  // The same into `out`, reusing its storage (per-frame rendering: no fresh pages each time).
  void pose(const BodyState& state, BodyMesh& out) const;

  // The "3dMD" reference surface: the torso from the hips to the neck over the front ~200°, no
  // arms, no legs, no head, at the given breathing phase; ≥ 200k triangles at the default size.
  BodyMesh reference_surface(double breathing_phase, double twist_deg, int rows = 560,
                             int cols = 400) const;

  // What a clinician measures on the breasts (issue #21), exactly, on the reference surface of
  // the same phase and twist (docs/clinical.md). [0] the left breast (x > 0), [1] the right.
  struct BreastTruth {
    double volume_mm3 = 0.0;  // between the breast and the chest wall (the torso without it)
    Eigen::Vector3d nipple = Eigen::Vector3d::Zero();
    std::vector<Eigen::Vector3d> base;      // the footprint's edge on the chest, in order around it
    double fold_y_mm = 0.0;                 // the base's lowest point: the infra-mammary fold
    Treatment treatment = Treatment::None;  // of this breast
  };
  std::array<BreastTruth, 2> breast_truth(double breathing_phase, double twist_deg, int rows = 560,
                                          int cols = 400) const;
  // The sternal notch: the front of the torso's midline at the base of the neck.
  Eigen::Vector3d sternal_notch() const;

  // Key heights (mm above the floor).
  double height() const { return H_; }
  double y_imf() const { return y_imf_; }  // lowest point of the infra-mammary folds
  double y_armpit() const { return y_armpit_; }
  double y_neck_base() const { return y_neck_base_; }
  double y_shoulder() const { return y_shoulder_; }  // the shoulder line (acromion)
  double y_bust() const { return y_bust_; }

 private:
  struct Section {
    double a, bf, bb, cz, n;
  };
  struct SurfacePoint {
    Eigen::Vector3d p;
    std::uint8_t label;
    std::array<std::uint8_t, 3> albedo;
    double w_chest, w_abdomen, w_twist;
  };

  // A torso grid before breathing and twist: positions, normals, labels and weights.
  struct Grid {
    BodyMesh rest;
    std::vector<double> w_chest, w_abdomen, w_twist;
  };

  Section section(double y) const;
  SurfacePoint torso_point(double y, double theta) const;
  double breast_height(int side, double x, double y, double& areola, bool& inside) const;
  Grid build_grid(const std::vector<double>& ys, const std::vector<double>& thetas,
                  bool closed) const;
  BodyMesh deform(const Grid& grid, double breathing_phase, double twist_deg) const;
  void deform(const Grid& grid, double breathing_phase, double twist_deg, BodyMesh& out) const;
  std::vector<double> torso_rows(double y0, double y1, int rows) const;
  BodyMesh arm(int side, const BodyState& s) const;
  BodyMesh hanging_arm(int side, const Eigen::Vector3d& shoulder, const ArmParams& arm,
                       double swing_deg) const;
  BodyMesh arm_tube(int side, const Eigen::Vector3d& shoulder, const Eigen::Vector3d& elbow,
                    const Eigen::Vector3d& wrist, const Eigen::Vector3d& fingertips) const;
  BodyMesh leg(int side, const BodyState& s) const;
  BodyMesh head() const;

  BodyParams p_;
  bool breasts_ = true;  // false: the chest wall alone (breast_truth's comparison)
  BreathingParams breathing_;
  MeshResolution res_;
  double H_;
  std::vector<double> key_y_, key_a_, key_bf_, key_bb_, key_cz_, key_n_;
  double y_imf_, y_armpit_, y_neck_base_, y_shoulder_, y_bust_, x_armpit_;
  Grid render_grid_;  // the torso at rendering resolution, built once
  BodyMesh head_;     // the head, which does not move relative to the torso
};

}  // namespace tb::gt
