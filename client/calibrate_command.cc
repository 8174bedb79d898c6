#include "calibrate_command.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <optional>
#include <set>
#include <string_view>

#include "cli_args.h"
#include "pmf/geometry/calibration.h"
#include "pmf/geometry/floor_fit.h"
#include "pmf/geometry/limbs.h"
#include "pmf/geometry/position.h"

namespace pmf::client {
namespace {

// Exit codes, as the rest of the CLI (main.cc).
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;

bool ParseNumber(std::string_view text, double* value) {
  if (text.empty()) return false;
  const auto result = std::from_chars(text.data(), text.data() + text.size(), *value);
  return result.ec == std::errc() && result.ptr == text.data() + text.size() &&
         std::isfinite(*value);
}

// "photo.jpg=2.5" or "photo.jpg=2.5m"; the last '=' splits, so a path may hold '='.
core::StatusOr<CalibrationImage> ParseImageArg(const std::string& arg) {
  const std::size_t eq = arg.rfind('=');
  if (eq == std::string::npos || eq == 0) {
    return absl::InvalidArgumentError("expected IMAGE=DISTANCE_M, got '" + arg + "'");
  }
  std::string_view distance(arg);
  distance.remove_prefix(eq + 1);
  if (distance.ends_with('m')) distance.remove_suffix(1);
  CalibrationImage image{arg.substr(0, eq), 0.0};
  if (!ParseNumber(distance, &image.distance_m) || image.distance_m <= 0.0) {
    return absl::InvalidArgumentError("the distance in '" + arg +
                                      "' is not a positive number of metres");
  }
  return image;
}

std::string Format(const char* format, double value) {
  char text[64];
  std::snprintf(text, sizeof(text), format, value);
  return text;
}

int CountLimbs(const core::Person& person) {
  int count = 0;
  for (geometry::Limb limb : geometry::AllLimbs()) {
    if (geometry::LimbLength(person, limb, geometry::kDefaultMinKeypointScore)) ++count;
  }
  return count;
}

// "# pmf calibrate, 57.2 deg: a.jpg=2 b.jpg=3" for the profile's header.
std::string ProvenanceComment(const CalibrateOptions& options) {
  std::string comment = "pmf calibrate, horizontal field of view " +
                        Format("%g", options.horizontal_fov_deg) + " deg, from:";
  for (const CalibrationImage& image : options.images) {
    comment += "\n  " + image.path + " = " + Format("%g", image.distance_m) + " m";
  }
  return comment;
}

// One image's measured person with the camera it was seen through.
struct MeasuredImage {
  const CalibrationImage* image = nullptr;
  core::Person person;
  geometry::CameraModel camera;
};

// Index of the person whose box centre is nearest the image's middle column:
// the one nearest the optical axis.
std::size_t CentredPersonIndex(const AnalyzedImage& analyzed) {
  std::size_t best = 0;
  double best_offset = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < analyzed.people.size(); ++i) {
    const core::Box& box = analyzed.people[i].bbox;
    const double offset = std::abs(box.x + 0.5 * box.width - 0.5 * analyzed.width);
    if (offset < best_offset) {
      best = i;
      best_offset = offset;
    }
  }
  return best;
}

// The person to measure: the only one, or the one `pick` names.
core::StatusOr<std::size_t> PickPerson(const CalibrationImage& image, const AnalyzedImage& analyzed,
                                       PersonPick pick) {
  if (analyzed.people.empty()) {
    return absl::FailedPreconditionError(
        image.path + ": no person detected; calibration needs one person in full view");
  }
  if (analyzed.people.size() == 1) return std::size_t{0};
  switch (pick) {
    case PersonPick::kLargest:
      return *geometry::LargestPersonIndex(analyzed.people);
    case PersonPick::kCentre:
      return CentredPersonIndex(analyzed);
    case PersonPick::kOnlyOne:
      break;
  }
  return absl::FailedPreconditionError(
      image.path + ": " + std::to_string(analyzed.people.size()) +
      " people in view; calibration measures one person: photograph them alone, or say which "
      "with --pick largest or --pick centre");
}

// Refuses (or with `force` warns about) a person so far off the optical axis
// that the profile would be stretched by more than kOffAxisMaxStretch; warns
// above kOffAxisWarnStretch.
core::Status CheckOnAxis(const CalibrationImage& image, const core::Person& person,
                         const geometry::CameraModel& camera, bool force, std::ostream& log) {
  const double centre_x = person.bbox.x + 0.5 * person.bbox.width;
  const double bearing = camera.BearingRad(centre_x);
  const double stretch = 1.0 / std::cos(bearing) - 1.0;
  if (stretch <= kOffAxisWarnStretch) return absl::OkStatus();
  const double offset_px = std::abs(centre_x - camera.CentreXPx());
  const std::string what =
      image.path + ": the person is " + Format("%.0f", offset_px) + " px (" +
      Format("%.0f", 100.0 * offset_px / camera.image_width) + " % of the width) off the image " +
      "centre, " + Format("%.1f", geometry::RadToDeg(std::abs(bearing))) +
      " deg off the optical axis: the limbs read " + Format("%.1f", 100.0 * stretch) +
      " % long and the profile would place people that much too far";
  if (stretch <= kOffAxisMaxStretch) {
    log << "  warning: " << what << "; stand in the middle of the image\n";
    return absl::OkStatus();
  }
  const std::string limit = " (limit " + Format("%.0f", 100.0 * kOffAxisMaxStretch) + " %)";
  if (force) {
    log << "  warning: " << what << limit << "; used anyway (--force)\n";
    return absl::OkStatus();
  }
  return absl::FailedPreconditionError(what + limit +
                                       "; stand in the middle of the image, or pass --force");
}

// "a.jpg, b.jpg": the images given at `distance_m`.
std::string ImagesAt(const std::vector<CalibrationImage>& images, double distance_m) {
  std::string paths;
  for (const CalibrationImage& image : images) {
    if (std::abs(image.distance_m - distance_m) >= 1e-3) continue;
    paths += (paths.empty() ? "" : ", ") + image.path;
  }
  return paths;
}

// FailedPrecondition when most limbs measured at two consecutive distances
// are longer at the farther one: then the distances, not a few keypoints, are
// wrong (given in the wrong order, or mistyped), and no limb can be trusted.
core::Status CheckDistancesInOrder(const geometry::CalibrationProfile& profile,
                                   const std::vector<CalibrationImage>& images) {
  const std::vector<double>& distances = profile.distances_m();
  for (std::size_t d = 0; d + 1 < distances.size(); ++d) {
    int measured = 0;
    int growing = 0;
    for (geometry::Limb limb : geometry::AllLimbs()) {
      const std::optional<double> near = profile.length_px(limb, d);
      const std::optional<double> far = profile.length_px(limb, d + 1);
      if (!near || !far) continue;
      ++measured;
      if (*far >= *near) ++growing;
    }
    if (2 * growing <= measured) continue;
    const std::string near_m = Format("%g", distances[d]);
    const std::string far_m = Format("%g", distances[d + 1]);
    return absl::FailedPreconditionError(
        std::to_string(growing) + " of the " + std::to_string(measured) + " limbs measured at " +
        near_m + " m (" + ImagesAt(images, distances[d]) + ") and " + far_m + " m (" +
        ImagesAt(images, distances[d + 1]) + ") are longer at " + far_m +
        " m, but a limb shrinks with distance: are those distances swapped or mistyped?");
  }
  return absl::OkStatus();
}

// Leaves out of the profile every limb that is not shorter at a farther
// distance, with a warning naming its lengths: one of its values is a bad
// measurement, and which one cannot be told.
void DropLimbsNotShrinking(geometry::CalibrationProfile& profile, std::ostream& log) {
  std::set<geometry::Limb> dropped;
  for (const geometry::LimbGrowth& growth : geometry::LimbsNotShrinkingWithDistance(profile)) {
    log << "warning: " << geometry::LimbName(growth.limb) << " is "
        << Format("%.1f", growth.near_px) << " px at " << Format("%g", growth.near_m) << " m but "
        << Format("%.1f", growth.far_px) << " px at " << Format("%g", growth.far_m)
        << " m; a limb shrinks with distance (length x distance is constant), so one of them is "
           "a bad measurement: left out of the profile\n";
    dropped.insert(growth.limb);
  }
  for (geometry::Limb limb : dropped) {
    for (std::size_t d = 0; d < profile.distances_m().size(); ++d) profile.ClearLength(limb, d);
  }
}

// Prints every image's distance as the server would estimate it with the new
// profile (default position settings); FailedPrecondition (a warning with
// `force`) when one has no estimate or is off by more than kMaxReEstimateError.
core::Status CheckReEstimates(const std::vector<MeasuredImage>& measured,
                              const geometry::CalibrationProfile& profile,
                              const CalibrateOptions& options, std::ostream& log) {
  log << "re-estimated with the new profile (limit " << Format("%.0f", 100 * kMaxReEstimateError)
      << " %):\n";
  int failed = 0;
  std::string worst;
  double worst_error = -1.0;
  // The profile alone is checked: the ground contact (position.h) would pull
  // a bad profile's distances toward the floor's and hide it.
  geometry::PositionConfig limbs_only;
  limbs_only.ground_contact = false;
  for (const MeasuredImage& m : measured) {
    const double given = m.image->distance_m;
    const std::optional<geometry::Position> position =
        geometry::EstimatePosition(m.person, profile, m.camera, limbs_only);
    log << "  " << m.image->path << ": given " << Format("%.2f", given) << " m, ";
    if (!position) {
      log << "no estimate (none of its limbs is left in the profile)\n";
      ++failed;
      worst = m.image->path + " gets no distance";
      worst_error = std::numeric_limits<double>::infinity();
      continue;
    }
    const double error = position->distance - given;
    const double relative = error / given;
    log << "estimated " << Format("%.2f", position->distance) << " m, error "
        << Format("%+.2f", error) << " m (" << Format("%+.1f", 100 * relative) << " %) by "
        << geometry::LimbName(position->reference_limb) << "\n";
    if (std::abs(relative) <= kMaxReEstimateError) continue;
    ++failed;
    if (std::abs(relative) > worst_error) {
      worst_error = std::abs(relative);
      worst = m.image->path + " comes out at " + Format("%.2f", position->distance) + " m, not " +
              Format("%g", given) + " m (" + Format("%+.0f", 100 * relative) + " %)";
    }
  }
  if (failed == 0) return absl::OkStatus();
  const std::string what = std::to_string(failed) + " of " + std::to_string(measured.size()) +
                           " images re-estimate more than " +
                           Format("%.0f", 100 * kMaxReEstimateError) + " % off (worst: " + worst +
                           ")";
  if (options.force) {
    log << "warning: " << what << "; written anyway (--force)\n";
    return absl::OkStatus();
  }
  return absl::FailedPreconditionError(
      "not writing " + options.out_path + ": " + what +
      "; retake those photos or check their distances, or pass --force");
}

// Prints the camera height and pitch that put the photos' ankles at their
// given distances (geometry::FitFloor), for CameraInfo; nothing without feet.
void ReportFloorFit(const std::vector<MeasuredImage>& measured, const CalibrateOptions& options,
                    std::ostream& log) {
  if (measured.empty()) return;
  std::vector<geometry::FloorPhoto> photos;
  for (const MeasuredImage& m : measured) photos.push_back({m.image->distance_m, m.person});
  geometry::CameraModel camera = measured.front().camera;
  camera.height_m = options.camera_height_m;
  const std::optional<geometry::FloorFit> fit =
      geometry::FitFloor(photos, camera, geometry::PositionConfig().GroundContactParameters());
  if (!fit) {
    log << "floor: no ankle in view in any image, so no camera height or pitch from the floor\n";
    return;
  }
  const double pitch_deg = geometry::RadToDeg(fit->pitch_rad);
  log << "floor: the ankles in " << fit->photos << " of " << measured.size()
      << " images stand at their distances with the camera " << Format("%.2f", fit->height_m)
      << " m high"
      << (fit->height_fitted ? ""
                             : " (--camera-height; not fitted: fewer than 3 images, or "
                               "distances spanning less than 1.8x)")
      << " and pitched " << Format("%.1f", std::abs(pitch_deg)) << " deg "
      << (pitch_deg >= 0.0 ? "down" : "up") << " (rms error "
      << Format("%.1f", 100 * fit->rms_log_error)
      << " %): send CameraInfo.height_m = " << Format("%.2f", fit->height_m)
      << ", pitch_deg = " << Format("%.1f", pitch_deg)
      << " with this camera pose (pmf analyze --camera-height, --pitch)\n";
}

}  // namespace

const char kCalibrateUsage[] =
    "usage: pmf calibrate --out PROFILE [--server ADDR] [--hfov DEG] [--timeout SECONDS]\n"
    "                     [--pick largest|centre] [--force] [--camera-height M]\n"
    "                     IMAGE=DISTANCE_M...\n"
    "  Builds a limb calibration profile (docs/calibration.md) from photos of one person\n"
    "  standing straight, facing the camera, in the middle of the image, at known\n"
    "  distances (metres from the camera along the floor, e.g. hall.jpg=2.5). Each image\n"
    "  goes to pmf-server's Analyze. Several images at the same distance are averaged.\n"
    "  All images must have the same width, which the profile records (the server scales\n"
    "  profiles to other widths). Refused: an image with several people (unless --pick),\n"
    "  a person more than 13.9 deg off the optical axis, distances out of order. A limb\n"
    "  that is not shorter farther away is left out. Each image's distance is then\n"
    "  re-estimated with the new profile; more than 10 % off and the profile is not\n"
    "  written. Where the feet are in view, the camera's height and pitch that put the\n"
    "  ankles at the given distances are printed, for CameraInfo.height_m and pitch_deg.\n"
    "  --out PROFILE      file to write (required)\n"
    "  --server ADDR      pmf-server address (default 127.0.0.1:50051)\n"
    "  --hfov DEG         the camera's horizontal field of view (default 57.2, Pepper)\n"
    "  --timeout SECONDS  deadline of each call (default 30)\n"
    "  --camera-height M  the camera's height above the floor, for the pitch when the\n"
    "                     height cannot be fitted (default 1.15, Pepper)\n"
    "  --pick largest|centre  with several people in an image, measure the one with the\n"
    "                     largest box, or the one nearest the image centre\n"
    "  --force            write the profile despite an off-axis person or a re-estimate\n"
    "                     more than 10 % off (warnings instead)\n";

core::StatusOr<CalibrateOptions> ParseCalibrateArgs(std::span<const std::string> args) {
  CalibrateOptions options;
  for (std::size_t i = 0; i < args.size(); ++i) {
    // Not a structured binding: clang 14 (the sanitizer and fuzz builds)
    // cannot capture one in a lambda.
    const auto split = SplitArg(args[i]);
    const std::string& arg = split.name;
    const std::optional<std::string>& inline_value = split.inline_value;
    auto value = [&](std::string& out) -> bool {
      if (inline_value) {
        out = *inline_value;
      } else if (i + 1 < args.size()) {
        out = args[++i];
      } else {
        return false;
      }
      return !out.empty();
    };
    std::string text;
    if (arg == "--out") {
      if (!value(options.out_path)) return absl::InvalidArgumentError("--out needs a file name");
    } else if (arg == "--server") {
      if (!value(options.server)) return absl::InvalidArgumentError("--server needs an address");
    } else if (arg == "--hfov") {
      if (!value(text) || !ParseNumber(text, &options.horizontal_fov_deg) ||
          options.horizontal_fov_deg <= 0.0 || options.horizontal_fov_deg >= 180.0) {
        return absl::InvalidArgumentError("--hfov needs degrees in (0, 180), got '" + text + "'");
      }
    } else if (arg == "--timeout") {
      if (!value(text) || !ParseNumber(text, &options.timeout_s) || options.timeout_s <= 0.0) {
        return absl::InvalidArgumentError("--timeout needs a positive number of seconds, got '" +
                                          text + "'");
      }
    } else if (arg == "--camera-height") {
      if (!value(text) || !ParseNumber(text, &options.camera_height_m) ||
          !(options.camera_height_m > 0.0 && options.camera_height_m <= 10.0)) {
        return absl::InvalidArgumentError("--camera-height needs metres in (0, 10], got '" + text +
                                          "'");
      }
    } else if (arg == "--pick") {
      if (!value(text) || (text != "largest" && text != "centre")) {
        return absl::InvalidArgumentError("--pick needs 'largest' or 'centre', got '" + text + "'");
      }
      options.pick = text == "largest" ? PersonPick::kLargest : PersonPick::kCentre;
    } else if (arg == "--force") {
      if (inline_value) return absl::InvalidArgumentError("--force takes no value");
      options.force = true;
    } else if (arg.rfind("-", 0) == 0) {
      return absl::InvalidArgumentError("unknown option '" + arg + "'");
    } else {
      PMF_ASSIGN_OR_RETURN(CalibrationImage image, ParseImageArg(arg));
      options.images.push_back(std::move(image));
    }
  }
  if (options.out_path.empty()) return absl::InvalidArgumentError("calibrate needs --out PROFILE");
  if (options.images.empty()) {
    return absl::InvalidArgumentError("calibrate needs at least one IMAGE=DISTANCE_M");
  }
  return options;
}

core::StatusOr<geometry::CalibrationProfile> Calibrate(const CalibrateOptions& options,
                                                       const AnalyzeImageFn& analyze,
                                                       std::ostream& log) {
  std::vector<MeasuredImage> measured;
  std::optional<int> width;
  std::string width_source;
  for (const CalibrationImage& image : options.images) {
    PMF_ASSIGN_OR_RETURN(AnalyzedImage analyzed, analyze(image.path));
    if (width && analyzed.width != *width) {
      return absl::InvalidArgumentError("all images must have the same width: " + width_source +
                                        " is " + std::to_string(*width) + " px wide, " +
                                        image.path + " " + std::to_string(analyzed.width) +
                                        " px (calibrate each width separately; the server "
                                        "scales a profile to other widths)");
    }
    width = analyzed.width;
    width_source = image.path;
    PMF_ASSIGN_OR_RETURN(const std::size_t index, PickPerson(image, analyzed, options.pick));
    const core::Person& person = analyzed.people[index];
    log << image.path << " (" << Format("%g", image.distance_m) << " m): " << analyzed.people.size()
        << (analyzed.people.size() == 1 ? " person" : " people") << ", measured #" << index << ": "
        << CountLimbs(person) << " of " << geometry::kNumLimbs << " limbs\n";
    geometry::CameraModel camera;
    camera.image_width = analyzed.width;
    camera.image_height = analyzed.height;
    camera.horizontal_fov_rad = geometry::DegToRad(options.horizontal_fov_deg);
    PMF_RETURN_IF_ERROR(camera.Validate());
    PMF_RETURN_IF_ERROR(CheckOnAxis(image, person, camera, options.force, log));
    measured.push_back({&image, person, camera});
  }
  std::vector<geometry::CalibrationSample> samples;
  for (const MeasuredImage& m : measured) samples.push_back({m.image->distance_m, m.person});
  PMF_ASSIGN_OR_RETURN(geometry::CalibrationProfile profile,
                       geometry::BuildProfile(samples, width.value_or(0),
                                              geometry::DegToRad(options.horizontal_fov_deg)));
  PMF_RETURN_IF_ERROR(CheckDistancesInOrder(profile, options.images));
  DropLimbsNotShrinking(profile, log);
  if (profile.empty()) {
    return absl::FailedPreconditionError(
        "no limb shrinks with distance across the images; check the distances given");
  }
  PMF_RETURN_IF_ERROR(CheckReEstimates(measured, profile, options, log));
  ReportFloorFit(measured, options, log);
  return profile;
}

int RunCalibrateCommand(int argc, char** argv, const AnalyzerFactory& make_analyzer) {
  const std::vector<std::string> args(argv + 2, argv + argc);
  for (const std::string& arg : args) {
    if (arg == "-h" || arg == "--help") {
      std::cout << kCalibrateUsage;
      return 0;
    }
  }
  const core::StatusOr<CalibrateOptions> options = ParseCalibrateArgs(args);
  if (!options.ok()) {
    std::cerr << "pmf: " << options.status().message() << " (see pmf calibrate --help)\n";
    return kExitUsage;
  }
  const core::StatusOr<geometry::CalibrationProfile> profile =
      Calibrate(*options, make_analyzer(options->server, options->timeout_s), std::cerr);
  if (!profile.ok()) {
    std::cerr << "pmf: " << profile.status().message() << "\n";
    return kExitFailure;
  }
  std::ofstream out(options->out_path, std::ios::binary | std::ios::trunc);
  out << geometry::SerializeProfile(*profile, ProvenanceComment(*options));
  out.close();
  if (!out) {
    std::cerr << "pmf: cannot write " << options->out_path << "\n";
    return kExitFailure;
  }
  std::cerr << "pmf: wrote " << options->out_path << " (" << profile->image_width() << " px, "
            << profile->distances_m().size() << " distances)\n";
  return 0;
}

}  // namespace pmf::client
