// `pmf calibrate`: images of one person standing at known distances -> a limb
// calibration profile file (docs/calibration.md). The server finds the
// keypoints (its Analyze call lives in main.cc, with the rest of the CLI's
// gRPC code); this side checks each image (one person, near the optical
// axis), builds the profile with geometry::BuildProfile, leaves out limbs
// that do not shrink with distance, and re-estimates every image's distance
// with the new profile before it may be written. No gRPC here, so tests can
// pass a fake Analyze.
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

// Which person of an image showing several is measured.
enum class PersonPick {
  kOnlyOne,  // none: an image with several people is refused
  kLargest,  // the largest box
  kCentre,   // the box whose centre is nearest the image's middle column
};

// A person this far off the optical axis has every limb 1/cos(bearing) - 1
// longer in the image than on the axis (a pinhole images a segment at depth
// Z = D cos(bearing) f*L/Z long), so the profile, which assumes the axis,
// places everyone that much farther: warned above 1 % (8.1 deg), refused above
// 3 % (13.9 deg, 23 % of a Pepper image's width from the centre) unless --force.
inline constexpr double kOffAxisWarnStretch = 0.01;
inline constexpr double kOffAxisMaxStretch = 0.03;
// A profile must place its own images within this fraction of their given
// distances (else it is not written, unless --force): one image per distance
// comes back exact, so a larger error is disagreement between images at one
// distance or limbs at odds with each other, and the profile would place
// other people no better.
inline constexpr double kMaxReEstimateError = 0.10;

struct CalibrateOptions {
  std::string server = "127.0.0.1:50051";
  std::string out_path;
  double horizontal_fov_deg = geometry::kPepperHorizontalFovDeg;  // [deg]
  double timeout_s = 30.0;                                        // [s] per image
  std::vector<CalibrationImage> images;
  PersonPick pick = PersonPick::kOnlyOne;  // --pick largest|centre
  bool force = false;  // --force: write despite an off-axis person or a large re-estimate error
  // [m] --camera-height: the height kept when the floor fit cannot fit it.
  double camera_height_m = geometry::kPepperCameraHeightM;
};

extern const char kCalibrateUsage[];

// Parses the arguments after "calibrate". InvalidArgument with a message for
// the command line.
core::StatusOr<CalibrateOptions> ParseCalibrateArgs(std::span<const std::string> args);

// Analyses every image, measures its person's limbs and builds the profile at
// the images' common width; then leaves out every limb that is not shorter at
// a farther distance (a warning each) and prints each image's distance
// re-estimated with the profile. Progress lines and warnings go to `log`.
// Errors (FailedPrecondition unless said otherwise): an image that cannot be
// analysed (its own status) or shows nobody; several people without a pick;
// images of different widths (InvalidArgument); a person off the axis by more
// than kOffAxisMaxStretch; distances out of order (most limbs longer at the
// farther of two distances); no limb left; a re-estimate off by more than
// kMaxReEstimateError. --force turns the off-axis and re-estimate errors into
// warnings.
core::StatusOr<geometry::CalibrationProfile> Calibrate(const CalibrateOptions& options,
                                                       const AnalyzeImageFn& analyze,
                                                       std::ostream& log);

// The whole command: argv[0] = "pmf", argv[1] = "calibrate". Writes the
// profile to --out. Exit code 0 = written, 1 = failed, 2 = bad command line.
int RunCalibrateCommand(int argc, char** argv, const AnalyzerFactory& make_analyzer);

}  // namespace pmf::client
