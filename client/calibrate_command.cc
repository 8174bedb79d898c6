#include "calibrate_command.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>
#include <string_view>

#include "cli_args.h"
#include "pmf/geometry/calibration.h"
#include "pmf/geometry/limbs.h"

namespace pmf::client {
namespace {

// Exit codes, as the rest of the CLI (main.cc).
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;

// A calibration person off the image centre by more than this fraction of the
// width is measured off-axis; BuildProfile assumes the optical axis.
constexpr double kOffCentreWarning = 0.15;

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

}  // namespace

const char kCalibrateUsage[] =
    "usage: pmf calibrate --out PROFILE [--server ADDR] [--hfov DEG] [--timeout SECONDS]\n"
    "                     IMAGE=DISTANCE_M...\n"
    "  Builds a limb calibration profile (docs/calibration.md) from photos of one person\n"
    "  standing straight, facing the camera, in the middle of the image, at known\n"
    "  distances (metres from the camera along the floor, e.g. hall.jpg=2.5). Each image\n"
    "  goes to pmf-server's Analyze; the largest person is measured. Several images at the\n"
    "  same distance are averaged. All images must have the same width, which the profile\n"
    "  records (the server scales profiles to other widths).\n"
    "  --out PROFILE      file to write (required)\n"
    "  --server ADDR      pmf-server address (default 127.0.0.1:50051)\n"
    "  --hfov DEG         the camera's horizontal field of view (default 57.2, Pepper)\n"
    "  --timeout SECONDS  deadline of each call (default 30)\n";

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
  std::vector<geometry::CalibrationSample> samples;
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
    const std::optional<std::size_t> largest = geometry::LargestPersonIndex(analyzed.people);
    if (!largest) {
      return absl::FailedPreconditionError(
          image.path + ": no person detected; calibration needs one person in full view");
    }
    const core::Person& person = analyzed.people[*largest];
    log << image.path << " (" << Format("%g", image.distance_m) << " m): " << analyzed.people.size()
        << (analyzed.people.size() == 1 ? " person" : " people") << ", measured #" << *largest
        << ": " << CountLimbs(person) << " of " << geometry::kNumLimbs << " limbs\n";
    const float centre_x = person.bbox.x + 0.5f * person.bbox.width;
    if (analyzed.width > 0 &&
        std::abs(centre_x - 0.5 * analyzed.width) > kOffCentreWarning * analyzed.width) {
      log << "  warning: the person is off the image centre; stand in the middle for calibration\n";
    }
    samples.push_back({image.distance_m, person});
  }
  return geometry::BuildProfile(samples, width.value_or(0),
                                geometry::DegToRad(options.horizontal_fov_deg));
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
