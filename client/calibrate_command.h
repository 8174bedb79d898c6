// `pmf calibrate`: images of one person standing at known distances -> a limb
// calibration profile file (docs/calibration.md). The server finds the
// keypoints (its Analyze call lives in main.cc, with the rest of the CLI's
// gRPC code); this side picks the largest person of each image and builds
// the profile with geometry::BuildProfile. No gRPC here, so tests can pass a
// fake Analyze.
#pragma once

#include <functional>
#include <ostream>
#include <span>
#include <string>
#include <vector>

#include "pmf/core/person.h"
#include "pmf/core/status.h"
#include "pmf/geometry/calibration_profile.h"
#include "pmf/geometry/camera.h"

namespace pmf::client {

// What the server found in one image.
struct AnalyzedImage {
  int width = 0;   // [px]
  int height = 0;  // [px]
  std::vector<core::Person> people;
};

// Sends one image file to pmf-server's Analyze.
using AnalyzeImageFn = std::function<core::StatusOr<AnalyzedImage>(const std::string& path)>;
// Makes the Analyze call for a server address and a per-call deadline [s].
using AnalyzerFactory = std::function<AnalyzeImageFn(const std::string& server, double timeout_s)>;

struct CalibrationImage {
  std::string path;
  double distance_m = 0.0;  // [m] from the camera to the person, along the floor
};

struct CalibrateOptions {
  std::string server = "127.0.0.1:50051";
  std::string out_path;
  double horizontal_fov_deg = geometry::kPepperHorizontalFovDeg;  // [deg]
  double timeout_s = 30.0;                                        // [s] per image
  std::vector<CalibrationImage> images;
};

extern const char kCalibrateUsage[];

// Parses the arguments after "calibrate". InvalidArgument with a message for
// the command line.
core::StatusOr<CalibrateOptions> ParseCalibrateArgs(std::span<const std::string> args);

// Analyses every image, measures the largest person's limbs and builds the
// profile at the images' common width. Progress lines go to `log`. Errors:
// an image that cannot be analysed or shows nobody, images of different
// widths, nothing measurable.
core::StatusOr<geometry::CalibrationProfile> Calibrate(const CalibrateOptions& options,
                                                       const AnalyzeImageFn& analyze,
                                                       std::ostream& log);

// The whole command: argv[0] = "pmf", argv[1] = "calibrate". Writes the
// profile to --out. Exit code 0 = written, 1 = failed, 2 = bad command line.
int RunCalibrateCommand(int argc, char** argv, const AnalyzerFactory& make_analyzer);

}  // namespace pmf::client
