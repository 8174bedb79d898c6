// Limb calibration profile: the pixel length of each limb of one person
// standing straight and facing the camera, at each calibrated distance, for a
// stated image width and horizontal field of view (reference.md 3.2, paper 001
// section 3.1). Values may be missing (the original table has 3 limbs at 1 m).
//
// Text format (docs/calibration.md), comma-separated so a spreadsheet opens it:
//
//   # Lines whose first non-blank character is '#' are comments; blank lines are skipped.
//   image_width,1280
//   horizontal_fov_deg,57.2
//   limb,1m,2m,3m,4m,5m,6m,7m,8m
//   right_flank,,365.38,234.79,175.76,143.10,112.59,100.81,87.48
//   left_shoulder,151.80,123.02,-,60.00,44.10,36.00,26.17,26.00
//
// - `image_width` [px] and `horizontal_fov_deg` [deg] must each appear once,
//   anywhere before or after the table.
// - The `limb` header lists the calibrated distances [m], strictly increasing,
//   each written as a number with an optional `m` suffix.
// - One row per limb, named as LimbName() spells it ("right_flank", ...; the
//   original table's "R_Flank", "NeckToNose", ... are accepted too), with one
//   field per distance: a length [px] > 0, or empty / `-` = not measured.
//   A limb without a row is not measured at all.
// Errors are InvalidArgument naming the line: "line 7: unknown limb 'R_Flnak'".
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "pmf/core/status.h"
#include "pmf/geometry/camera.h"
#include "pmf/geometry/limbs.h"

namespace pmf::geometry {

// How a measured limb length becomes a distance between the two calibrated
// distances around it (reference.md 3.2: "choose and test").
enum class DistanceInterpolation {
  // Linear in 1/length. A pinhole camera images a fronto-parallel segment of
  // length L at depth Z as f*L/Z, so 1/length is linear in distance: exact for
  // an ideal camera (tests/geometry/calibration_profile_test.cc shows the gain).
  kInverseLength,
  // Linear in length, as paper 001 section 3.1 describes; kept to compare.
  kLength,
};
// As a config file spells them.
inline constexpr std::array<std::pair<DistanceInterpolation, std::string_view>, 2>
    kDistanceInterpolationNames{{{DistanceInterpolation::kInverseLength, "inverse_length"},
                                 {DistanceInterpolation::kLength, "length"}}};

class CalibrationProfile {
 public:
  // An empty profile: no distances, image width 0. Every lookup gives nullopt.
  CalibrationProfile() = default;

  // A profile with no values yet. `distances_m` must be non-empty, finite,
  // positive and strictly increasing; `image_width` > 0; the field of view in (0, pi).
  static core::StatusOr<CalibrationProfile> Create(int image_width, double horizontal_fov_rad,
                                                   std::vector<double> distances_m);

  int image_width() const { return image_width_; }                   // [px]
  double horizontal_fov_rad() const { return horizontal_fov_rad_; }  // [rad]
  // [px] f = (w/2) / tan(hfov/2) of the camera the profile was measured with.
  double FocalLengthPx() const;
  const std::vector<double>& distances_m() const { return distances_m_; }  // [m]

  // [px] length of `limb` at distances_m()[index]; nullopt = not measured or
  // index out of range.
  std::optional<double> length_px(Limb limb, std::size_t index) const;
  // InvalidArgument unless `length_px` is finite and > 0; OutOfRange for a bad index.
  core::Status SetLength(Limb limb, std::size_t index, double length_px);
  void ClearLength(Limb limb, std::size_t index);
  // True when the limb has at least one value.
  bool HasLimb(Limb limb) const;
  // True when no limb has a value.
  bool empty() const;

  // [px] expected length of `limb` at `distance_m`: the measured value when
  // that distance was calibrated; otherwise interpolated on 1/length between
  // the nearest measured distances either side; otherwise (outside the
  // measured range) the nearest measured value scaled by the pinhole law
  // length * distance = constant. nullopt when the limb was never measured.
  std::optional<double> ExpectedLengthPx(Limb limb, double distance_m) const;

  // [m] distance at which `limb` would be `length_px` long: interpolated
  // (per `mode`) between the two consecutive measured distances whose lengths
  // bracket `length_px`, the nearest pair first when noisy data gives several.
  // Longer than every measured value or shorter than every one: extrapolated
  // from the measured point with the longest (resp. shortest) length by the
  // pinhole law, which is exact for a pinhole camera and does not amplify the
  // noise of the end segments. nullopt for a limb never measured or a length <= 0.
  std::optional<double> DistanceForLength(Limb limb, double length_px,
                                          DistanceInterpolation mode) const;

 private:
  struct Sample {
    double distance_m;
    double length_px;
  };
  // The measured (distance, length) pairs of one limb, by increasing distance.
  std::vector<Sample> Measured(Limb limb) const;

  int image_width_ = 0;
  double horizontal_fov_rad_ = 0.0;
  std::vector<double> distances_m_;
  // Indexed by Limb, then by distance index; nullopt = not measured.
  std::array<std::vector<std::optional<double>>, kNumLimbs> lengths_px_;
};

// Parses the text format above.
core::StatusOr<CalibrationProfile> ParseProfile(std::string_view text);
// The text format above; `comment` (may hold several lines) is written as '#'
// lines after the format's own header comment. ParseProfile reads it back.
std::string SerializeProfile(const CalibrationProfile& profile, std::string_view comment = {});
// Reads and parses a profile file; errors name the path.
core::StatusOr<CalibrationProfile> LoadProfile(const std::string& path);

// The profile as the camera `camera` would see it: same distances, the
// camera's image width and field of view, every length multiplied by the
// ratio of the focal lengths (f = (w/2)/tan(hfov/2); pinhole length = f*L/Z).
// An invalid camera or a profile without distances gives the profile back unchanged.
CalibrationProfile ScaleProfile(const CalibrationProfile& profile, const CameraModel& camera);

}  // namespace pmf::geometry
