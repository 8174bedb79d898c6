// Monocular position of one person on the top-view map, from limb lengths and
// a calibration profile (reference.md 3.2, paper 001 section 3.1, eq. 1-2).
//
// Map frame = robot frame: origin on the ground below the camera, x forward
// along the optical axis, y to the left, z up; theta counter-clockwise seen
// from above, 0 = facing the same way as the robot, pi = facing the robot.
//
// Steps:
// 1. Bearing phi = atan((cx - u) / f) of the neck's image x u (else the hips'
//    midpoint, else the mean of the visible keypoints).
// 2. Measure every limb whose two keypoints are visible, in the view of the
//    camera turned by phi toward the person (keypoint rays re-projected), where
//    the calibration pose - on the axis, facing the camera - holds exactly.
//    Pinhole: a segment of length L across the line of sight at distance D is
//    f*L/D px long there; in the raw image an off-axis segment across the line
//    of sight is magnified by 1/cos(phi).
// 3. Reference limb: the least foreshortened, i.e. the largest measured /
//    calibrated length ratio at the reference distance; face limbs only when
//    no body limb is measured, and by default the arms only when no trunk or
//    leg limb is, then neck_to_nose (PositionConfig::arms_with_body_limbs,
//    neck_to_nose_with_body_limbs).
// 4. D from the profile by interpolation (on 1/length by default), for the
//    reference limb and the limbs whose ratio is nearly as large (median;
//    PositionConfig::agreement_band). Then
//    x = Z = D cos(phi) (the depth along the optical axis), y = Z (cx - u) / f
//    = D sin(phi) (paper eq. 1 with the exact bearing), distance = D =
//    hypot(x, y), bearing = phi = atan2(y, x).
// 5. theta from the balance of right and left face/shoulder confidences (eq. 2).
// Before step 1 a pitched camera's image is levelled (camera.h, Levelled).
// After step 4, where an ankle is in view, the ground contact distance
// (ground_contact.h: the ankle's row through the camera's height and pitch,
// free of the person's size) is fused with the limb distance by inverse
// variance (distance_fusion.h), the limb one taken to err in proportion to the
// distance (limb_distance_sd), the ground contact one with its square; when
// the two disagree beyond fusion_gate_sd the limb distance is kept.
#pragma once

#include <optional>

#include "pmf/core/person.h"
#include "pmf/core/status.h"
#include "pmf/geometry/calibration_profile.h"
#include "pmf/geometry/camera.h"
#include "pmf/geometry/ground_contact.h"
#include "pmf/geometry/limbs.h"

namespace pmf::geometry {

enum class DistanceSource {
  kLimbs,                  // the limb lengths alone (no ankle in view, or the two disagreed)
  kLimbsAndGroundContact,  // limbs and ground contact, fused
};

struct PositionConfig {
  // A keypoint counts when its score is above this (original: 0.1).
  float min_keypoint_score = kDefaultMinKeypointScore;
  // [m] Limbs are normalised by their calibrated length at this distance to
  // pick the reference limb (original code: 3 m). A limb without a value there
  // uses ExpectedLengthPx (interpolated, or the nearest value scaled).
  double reference_distance_m = 3.0;
  DistanceInterpolation interpolation = DistanceInterpolation::kInverseLength;
  // The original code lets neck_to_nose compete with the other body limbs.
  // The ratio rule assumes a limb is longest in the calibration pose, which
  // holds for limbs in the body's frontal plane but not for neck_to_nose: the
  // nose is ~11 cm in front of the neck, so a turned head or body lengthens it
  // (+16% at 60 deg), it wins, and the distance reads that much short
  // (tests/geometry/position_test.cc). false = neck_to_nose is used only when
  // no other body limb is measured (before the face limbs).
  bool neck_to_nose_with_body_limbs = false;
  // The original code also lets the arms (upper arms, forearms) compete with
  // the trunk and legs. Arms move in depth on their own: a turned person's
  // near arm hangs ~0.2 m in front of the body and wins the ratio rule, and on
  // a real person (tests/pipeline: basketball1's man holding a ball, shrunk
  // 1.5x and 2x) a forearm of a few pixels won with MoveNet's noise and read
  // 9 % and 19 % short. false = arms are used only when no trunk or leg limb
  // (flank, thigh, calf, shoulder) is measured.
  bool arms_with_body_limbs = false;
  // Limbs of the reference limb's tier whose ratio is at least (1 - band)
  // times the largest count as equally unforeshortened, and the distance is
  // the median of their distances; 0 = the reference limb alone (paper).
  // Taking the largest of ~12 noisy ratios picks the limb that noise made
  // longest, so the paper's rule reads short under keypoint noise: -10% median
  // at 5 m with 2 px noise on a 640 px image, -2% with 0.15
  // (tests/geometry/position_noise_test.cc). Limbs within 15% are at most
  // ~32 deg out of the image plane; the median keeps a few of them harmless.
  double agreement_band = 0.15;
  // [px] Shorter limbs are ignored: below a pixel (e.g. a shoulder seen edge
  // on) the length says nothing about depth and 1/length blows up.
  double min_limb_length_px = 1.0;
  // Fuse the ground contact distance in where an ankle is in view; false =
  // the limb distance alone (the paper).
  bool ground_contact = true;
  // The ground contact's ankle threshold, row noise and horizon uncertainty
  // (ground_contact.h). 1 degree of horizon: the head joint's own reading is
  // finer, but a floor's slope, the robot's lean and the lens's principal
  // point add to it; 1 degree is the pitch error that makes a Pepper
  // camera's ground contact read 8-12 % short at 5-9 m (docs/calibration.md).
  float ground_contact_min_score = 0.3f;
  double ankle_row_sd_px = 2.0;  // [px] at a 640 px wide image
  double pitch_sd_deg = 1.0;     // [deg]
  // Relative standard deviation of the limb distance: the spread of adult
  // size around the profile's person (stature sd ~7 cm within a sex, the
  // sexes 13 cm apart: ~9.5 cm, 5.6 % of 1.70 m; NCD-RisC, eLife 2016) and
  // keypoint noise (2-4 % at 4-8 m with 2 px, docs/calibration.md), combined.
  double limb_distance_sd = 0.07;
  // The two distances are fused only when they differ by at most this many
  // standard deviations of their difference (distance_fusion.h).
  double fusion_gate_sd = 3.0;
  // Its keys in pmf-server's config file, relative to where the server places
  // this struct (docs/configuration.md).
  template <class Fields>
  void VisitFields(Fields& f) {
    f("min_keypoint_score", min_keypoint_score);
    f("reference_distance_m", reference_distance_m);
    f("interpolation", interpolation, kDistanceInterpolationNames);
    f("neck_to_nose_with_body_limbs", neck_to_nose_with_body_limbs);
    f("arms_with_body_limbs", arms_with_body_limbs);
    f("agreement_band", agreement_band);
    f("min_limb_length_px", min_limb_length_px);
    f("ground_contact", ground_contact);
    f("ground_contact_min_score", ground_contact_min_score);
    f("ankle_row_sd_px", ankle_row_sd_px);
    f("pitch_sd_deg", pitch_sd_deg);
    f("limb_distance_sd", limb_distance_sd);
    f("fusion_gate_sd", fusion_gate_sd);
  }
  GroundContactParams GroundContactParameters() const;
  core::Status Validate() const;
};

struct Position {
  double x = 0.0;         // [m] forward: depth along the optical axis
  double y = 0.0;         // [m] left; > 0 = the robot's left = image left
  double theta = 0.0;     // [rad] (-pi, pi], CCW; 0 = facing the robot's way, pi = facing it
  double distance = 0.0;  // [m] from below the camera, along the ground: hypot(x, y)
  double bearing = 0.0;   // [rad] atan2(y, x), CCW from the optical axis; > 0 = robot's left
  // The least foreshortened limb (largest measured / calibrated ratio); the
  // distance is the median over it and the limbs within agreement_band of it.
  Limb reference_limb = Limb::kRightFlank;
  // Which estimates `distance` combines.
  DistanceSource distance_source = DistanceSource::kLimbs;
  double distance_sd = 0.0;    // [m] standard deviation by the error models
  double limb_distance = 0.0;  // [m] the limb estimate alone
  // [m] the ground contact estimate, when an ankle was in view (used or not)
  std::optional<double> ground_contact_distance;
};

// The person's position, or nullopt when no limb is both visible (at least
// min_limb_length_px long) and calibrated, or the camera or config is invalid.
// `profile` should already be scaled to `camera` (ScaleProfile); when its
// image width or field of view differ from the camera's it is scaled here.
std::optional<Position> EstimatePosition(const core::Person& person,
                                         const CalibrationProfile& profile,
                                         const CameraModel& camera, const PositionConfig& config);

// Paper 001 eq. 2: psi = (sum conf_right - sum conf_left) / (sum conf_right +
// sum conf_left) over the visible right/left eye, ear and shoulder; in
// [-1, 1], 0 when none is visible. > 0 = the person's right side shows more.
double SideBalance(const core::Person& person, float min_score);

// True when the person faces the camera: with both shoulders visible, when
// the person's right shoulder is on the image left of their left shoulder;
// otherwise when the nose is visible.
bool FacesCamera(const core::Person& person, float min_score);

// [rad] (-pi, pi] The person's orientation in the map frame, for a person seen
// at `bearing_rad`: theta = alpha * psi + beta + bearing (eq. 2), with
// (facing the camera) alpha = +pi/2, beta = pi and (back to it) alpha = -pi/2,
// beta = 0. Derivation in position.cc.
double OrientationRad(const core::Person& person, double bearing_rad, float min_score);

// Angle in (-pi, pi].
double NormalizeAngle(double angle_rad);

}  // namespace pmf::geometry
