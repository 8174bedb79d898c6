// Synthetic 360-degree turns of real clothing, for the identification tests
// and bench/identify_stage.cc. A person is a box: the front is a real photo
// crop (tests/target_id/labels/appearances.txt), the back is the same crop
// mirrored, blurred until the print is gone and darkened (the garment's
// colours without its pattern: where the pattern cannot be seen, a model
// must not claim it), and the flanks are the garment's plain mean colour,
// 0.3 of the front's width deep. At angle a the front (|a| < 90) or the back
// shows foreshortened by |cos a| next to a flank of |sin a|; at distance d
// everything shrinks by 1 m / d (the camera model of paper 000 section 3.3).
//
// Depth: the person is at d, the background wall 2 m behind (3 m for the
// 1-m turn), so foreground segmentation by depth works as on the robot.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "pmf/core/person.h"
#include "pmf/core/status.h"
#include "pmf/target_id/appearance_model.h"

namespace pmf::target_id::synthetic {

struct Appearance {
  std::string name;         // short label, e.g. "stripes"
  std::string description;  // what a person sees, from the labels file
  std::string source;       // file under the data dir and the crop box
  cv::Mat front;            // BGR crop of the clothing
};

// Reads `labels` (lines "appearance <name> <file> <x> <y> <w> <h> <description>")
// and crops each from `data_dir`/<file>. NOT_FOUND, naming scripts/setup,
// when a photo is missing.
core::StatusOr<std::vector<Appearance>> LoadAppearances(const std::filesystem::path& labels,
                                                        const std::filesystem::path& data_dir);

// A photo from the data dir resized to `size`, used as the wall behind.
core::StatusOr<cv::Mat> LoadBackground(const std::filesystem::path& file, cv::Size size);

struct Effects {
  double noise_sigma = 0.0;  // [grey levels] Gaussian pixel noise, in the person's box
  double gain = 1.0;         // brightness: pixel * gain + offset
  double offset = 0.0;       // [grey levels]
  std::uint64_t seed = 0;    // of the noise
};

struct View {
  double angle_deg = 0.0;   // 0 = facing the camera, 180 = back to it
  double distance_m = 1.0;  // [m]
  Effects effects;
  // Share of the person's box covered by an occluder coming from the left,
  // standing at occluder_distance_m in front (paper 000 Fig. 17).
  double occluded_fraction = 0.0;
  double occluder_distance_m = 0.8;  // [m]
};

struct SceneConfig {
  cv::Size canvas{640, 480};  // [px] camera image
  // [px] height of the crop at 1 m: a 0.6 m torso through a 640x480 camera
  // of ~77 deg horizontal field of view (f ~ 400 px).
  int height_at_1m_px = 240;
  double flank_fraction = 0.3;      // body depth / body width
  double back_blur_fraction = 0.1;  // Gaussian sigma of the back / crop height
  double back_gain = 0.6;           // the back is darker
  double wall_behind_m = 2.0;       // [m] background depth = distance + this
  double box_margin = 0.08;         // box grows by this share of the person each side
};

struct SyntheticFrame {
  cv::Mat bgr;      // CV_8UC3, canvas-sized
  cv::Mat depth_m;  // CV_32F [m]
  core::Box box;    // [px] the person's box
  View view;
};

SyntheticFrame Render(const Appearance& appearance, const cv::Mat& background, const View& view,
                      const SceneConfig& scene = {});

// Whether the front print faces the camera within `max_deg` (default: the
// acceptance tests' 60 degrees).
bool PatternVisible(double angle_deg, double max_deg = 60.0);

// `frames` views of a full turn at 1 m (angle 360 k / frames), mild noise
// (sigma 2, seeds from `seed`), for AppearanceModel::Build.
std::vector<TurnFrame> MakeTurn(const Appearance& appearance, const cv::Mat& background, int frames,
                                std::uint64_t seed, const SceneConfig& scene = {});

// A test sequence: `frames` views at `distance_m`, angles first_deg +
// 360 k / frames, each with noise of `noise_sigma` and a brightness gain in
// [0.7, 1.3] and offset in [-15, 15] drawn from `seed`.
std::vector<SyntheticFrame> MakeSequence(const Appearance& appearance, const cv::Mat& background,
                                         double distance_m, int frames, double first_deg,
                                         double noise_sigma, std::uint64_t seed,
                                         const SceneConfig& scene = {});

}  // namespace pmf::target_id::synthetic
