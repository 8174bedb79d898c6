#include "synthetic_turn.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace pmf::target_id::synthetic {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kModelDistanceM = 1.0;  // the turn is recorded at 1 m (paper 000 3.2)

core::Status MissingPhoto(const std::filesystem::path& file) {
  return absl::NotFoundError("missing test photo " + file.string() +
                             "; run scripts/setup to fetch the test data");
}

core::StatusOr<Appearance> ParseAppearance(const std::string& line,
                                           const std::filesystem::path& data_dir) {
  std::istringstream in(line);
  std::string keyword, file;
  int x = 0, y = 0, w = 0, h = 0;
  Appearance a;
  if (!(in >> keyword >> a.name >> file >> x >> y >> w >> h) || keyword != "appearance") {
    return absl::InvalidArgumentError("bad labels line: " + line);
  }
  std::getline(in >> std::ws, a.description);
  const cv::Mat photo = cv::imread((data_dir / file).string(), cv::IMREAD_COLOR);
  if (photo.empty()) return MissingPhoto(data_dir / file);
  const cv::Rect box(x, y, w, h);
  if ((box & cv::Rect(0, 0, photo.cols, photo.rows)) != box) {
    return absl::InvalidArgumentError("crop outside the photo: " + line);
  }
  a.front = photo(box).clone();
  a.source = file + " " + std::to_string(x) + "," + std::to_string(y) + " " + std::to_string(w) +
             "x" + std::to_string(h);
  return a;
}

// The front crop at 1 m and the back and flank made from it.
struct Body {
  cv::Mat front, back;
  cv::Scalar flank;
};

Body MakeBody(const Appearance& appearance, const SceneConfig& scene) {
  Body body;
  const double scale = scene.height_at_1m_px / static_cast<double>(appearance.front.rows);
  cv::resize(appearance.front, body.front, {}, scale, scale, cv::INTER_AREA);
  cv::flip(body.front, body.back, /*flipCode=*/1);
  // The heavy blur at a quarter of the size: the same look, 16 times cheaper.
  cv::Mat small;
  cv::resize(body.back, small, {}, 0.25, 0.25, cv::INTER_AREA);
  cv::GaussianBlur(small, small, {}, scene.back_blur_fraction * scene.height_at_1m_px / 4.0);
  cv::resize(small, body.back, body.front.size(), 0, 0, cv::INTER_LINEAR);
  body.back.convertTo(body.back, -1, scene.back_gain);
  body.flank = cv::mean(body.front) * 0.8;  // in the shade
  return body;
}

// The person as the camera sees them at 1 m from `angle_deg`.
cv::Mat TurnedPerson(const Body& body, double angle_deg, const SceneConfig& scene) {
  const double c = std::cos(angle_deg * kDegToRad), s = std::sin(angle_deg * kDegToRad);
  const int height = body.front.rows;
  const int face_w = static_cast<int>(std::lround(body.front.cols * std::fabs(c)));
  const int flank_w =
      static_cast<int>(std::lround(body.front.cols * scene.flank_fraction * std::fabs(s)));
  cv::Mat person(height, std::max(1, face_w + flank_w), CV_8UC3, body.flank);
  const int face_x = s > 0 ? 0 : flank_w;  // the flank on the side turning toward us
  if (face_w > 0) {
    cv::Mat face;
    cv::resize(c > 0 ? body.front : body.back, face, {face_w, height}, 0, 0, cv::INTER_AREA);
    face.copyTo(person(cv::Rect(face_x, 0, face_w, height)));
  }
  return person;
}

// Brightness on the whole frame; noise only in the box (the only part the
// identifier looks at; drawing it for 640x480 pixels is most of a frame's cost).
void ApplyEffects(const Effects& effects, const core::Box& box, cv::Mat* bgr) {
  bgr->convertTo(*bgr, -1, effects.gain, effects.offset);
  if (effects.noise_sigma <= 0.0) return;
  cv::Mat region = (*bgr)(cv::Rect(static_cast<int>(box.x), static_cast<int>(box.y),
                                   static_cast<int>(box.width), static_cast<int>(box.height)));
  cv::Mat noise(region.size(), CV_16SC3);
  cv::RNG rng(effects.seed);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, effects.noise_sigma);
  cv::Mat sum;
  cv::add(region, noise, sum, cv::noArray(), CV_16SC3);
  sum.convertTo(region, CV_8UC3);
}

core::Box GrownBox(const cv::Rect& r, double margin, cv::Size canvas) {
  const cv::Rect grown(r.x - static_cast<int>(margin * r.width),
                       r.y - static_cast<int>(margin * r.height),
                       r.width + 2 * static_cast<int>(margin * r.width),
                       r.height + 2 * static_cast<int>(margin * r.height));
  const cv::Rect clipped = grown & cv::Rect(0, 0, canvas.width, canvas.height);
  return {static_cast<float>(clipped.x), static_cast<float>(clipped.y),
          static_cast<float>(clipped.width), static_cast<float>(clipped.height)};
}

// Covers the left `fraction` of `box` with an occluder at `distance_m`:
// a plain dark coat (its features would not count anyway, depth masks it).
void Occlude(const core::Box& box, double fraction, double distance_m, SyntheticFrame* frame) {
  const int width = static_cast<int>(std::lround(box.width * std::clamp(fraction, 0.0, 1.0)));
  if (width <= 0) return;
  const cv::Rect r(static_cast<int>(box.x), static_cast<int>(box.y), width,
                   static_cast<int>(box.height));
  frame->bgr(r).setTo(cv::Scalar(40, 45, 50));
  frame->depth_m(r).setTo(distance_m);
}

SyntheticFrame RenderBody(const Body& body, const cv::Mat& background, const View& view,
                          const SceneConfig& scene) {
  const cv::Mat at_1m = TurnedPerson(body, view.angle_deg, scene);
  cv::Mat person;
  const double scale = kModelDistanceM / view.distance_m;
  cv::resize(at_1m, person, {}, scale, scale, scale < 1.0 ? cv::INTER_AREA : cv::INTER_LINEAR);
  SyntheticFrame frame;
  frame.view = view;
  cv::resize(background, frame.bgr, scene.canvas, 0, 0, cv::INTER_AREA);
  frame.depth_m = cv::Mat(scene.canvas, CV_32F, cv::Scalar(view.distance_m + scene.wall_behind_m));
  const cv::Rect where((scene.canvas.width - person.cols) / 2,
                       (scene.canvas.height - person.rows) / 2, person.cols, person.rows);
  person.copyTo(frame.bgr(where));
  frame.depth_m(where).setTo(view.distance_m);
  frame.box = GrownBox(where, scene.box_margin, scene.canvas);
  Occlude(frame.box, view.occluded_fraction, view.occluder_distance_m, &frame);
  ApplyEffects(view.effects, frame.box, &frame.bgr);
  return frame;
}

}  // namespace

core::StatusOr<std::vector<Appearance>> LoadAppearances(const std::filesystem::path& labels,
                                                        const std::filesystem::path& data_dir) {
  std::ifstream in(labels);
  if (!in) return absl::NotFoundError("missing labels file " + labels.string());
  std::vector<Appearance> appearances;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    PMF_ASSIGN_OR_RETURN(Appearance a, ParseAppearance(line, data_dir));
    appearances.push_back(std::move(a));
  }
  return appearances;
}

core::StatusOr<cv::Mat> LoadBackground(const std::filesystem::path& file, cv::Size size) {
  const cv::Mat photo = cv::imread(file.string(), cv::IMREAD_COLOR);
  if (photo.empty()) return MissingPhoto(file);
  cv::Mat resized;
  cv::resize(photo, resized, size, 0, 0, cv::INTER_AREA);
  return resized;
}

SyntheticFrame Render(const Appearance& appearance, const cv::Mat& background, const View& view,
                      const SceneConfig& scene) {
  return RenderBody(MakeBody(appearance, scene), background, view, scene);
}

bool PatternVisible(double angle_deg, double max_deg) {
  return std::cos(angle_deg * kDegToRad) >= std::cos(max_deg * kDegToRad) - 1e-9;
}

std::vector<TurnFrame> MakeTurn(const Appearance& appearance, const cv::Mat& background, int frames,
                                std::uint64_t seed, const SceneConfig& scene) {
  const Body body = MakeBody(appearance, scene);
  std::vector<TurnFrame> turn;
  for (int k = 0; k < frames; ++k) {
    View view;
    view.angle_deg = 360.0 * k / frames;
    view.distance_m = kModelDistanceM;
    view.effects.noise_sigma = 2.0;
    view.effects.seed = seed * 1000 + k;
    SyntheticFrame f = RenderBody(body, background, view, scene);
    turn.push_back({f.bgr, f.depth_m, f.box});
  }
  return turn;
}

std::vector<SyntheticFrame> MakeSequence(const Appearance& appearance, const cv::Mat& background,
                                         double distance_m, int frames, double first_deg,
                                         double noise_sigma, std::uint64_t seed,
                                         const SceneConfig& scene) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> gain(0.7, 1.3), offset(-15.0, 15.0);
  const Body body = MakeBody(appearance, scene);
  std::vector<SyntheticFrame> sequence;
  for (int k = 0; k < frames; ++k) {
    View view;
    view.angle_deg = first_deg + 360.0 * k / frames;
    view.distance_m = distance_m;
    view.effects = {noise_sigma, gain(rng), offset(rng), seed * 1000 + k};
    sequence.push_back(RenderBody(body, background, view, scene));
  }
  return sequence;
}

}  // namespace pmf::target_id::synthetic
