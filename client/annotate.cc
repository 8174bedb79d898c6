#include "annotate.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>

#include <opencv2/imgproc.hpp>

namespace pmf::client {
namespace {

using core::KeypointId;

constexpr std::array<SkeletonEdge, 17> kEdges = {{
    {KeypointId::kNose, KeypointId::kLeftEye},
    {KeypointId::kNose, KeypointId::kRightEye},
    {KeypointId::kLeftEye, KeypointId::kLeftEar},
    {KeypointId::kRightEye, KeypointId::kRightEar},
    {KeypointId::kNose, KeypointId::kNeck},
    {KeypointId::kLeftShoulder, KeypointId::kRightShoulder},
    {KeypointId::kLeftShoulder, KeypointId::kLeftElbow},
    {KeypointId::kLeftElbow, KeypointId::kLeftWrist},
    {KeypointId::kRightShoulder, KeypointId::kRightElbow},
    {KeypointId::kRightElbow, KeypointId::kRightWrist},
    {KeypointId::kLeftShoulder, KeypointId::kLeftHip},
    {KeypointId::kRightShoulder, KeypointId::kRightHip},
    {KeypointId::kLeftHip, KeypointId::kRightHip},
    {KeypointId::kLeftHip, KeypointId::kLeftKnee},
    {KeypointId::kLeftKnee, KeypointId::kLeftAnkle},
    {KeypointId::kRightHip, KeypointId::kRightKnee},
    {KeypointId::kRightKnee, KeypointId::kRightAnkle},
}};

// Saturated, mutually distinct BGR colours that stay readable on photos.
constexpr std::array<std::array<double, 3>, 8> kPalette = {{
    {0, 200, 255},   // amber
    {255, 120, 0},   // azure
    {80, 220, 60},   // green
    {200, 60, 255},  // magenta
    {0, 80, 255},    // red-orange
    {255, 220, 0},   // cyan
    {160, 0, 200},   // purple
    {60, 255, 200},  // lime
}};

// Sizes scale with the diagonal so a 640 px and a 4000 px image both read well.
struct Style {
  int line = 2;             // [px] skeleton and box thickness
  int dot = 4;              // [px] keypoint radius
  double font_scale = 0.6;  // Hershey scale factor
  int font_thickness = 1;   // [px]
};

Style StyleFor(const cv::Size& size) {
  const double diagonal = std::hypot(size.width, size.height);
  Style style;
  style.line = std::max(1, static_cast<int>(std::lround(diagonal / 800.0)));
  style.dot = style.line + 2;
  style.font_scale = std::max(0.4, diagonal / 2000.0);
  style.font_thickness = std::max(1, style.line - 1);
  return style;
}

cv::Point ToPixel(const core::Keypoint& keypoint) {
  return {static_cast<int>(std::lround(keypoint.x)), static_cast<int>(std::lround(keypoint.y))};
}

void DrawSkeleton(cv::Mat& canvas, const core::Person& person, const cv::Scalar& color,
                  const Style& style, float min_score) {
  for (const auto& [from, to] : kEdges) {
    const core::Keypoint& a = person.at(from);
    const core::Keypoint& b = person.at(to);
    if (a.score < min_score || b.score < min_score) continue;
    cv::line(canvas, ToPixel(a), ToPixel(b), color, style.line, cv::LINE_AA);
  }
  for (const core::Keypoint& keypoint : person.keypoints) {
    if (keypoint.score < min_score) continue;
    cv::circle(canvas, ToPixel(keypoint), style.dot, color, cv::FILLED, cv::LINE_AA);
    cv::circle(canvas, ToPixel(keypoint), style.dot, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  }
}

// "#i 0.87 sitting 2.4 m h1.72 z2 @ wave" on a filled tag above the box's top-left corner
// (inside the box when the box touches the top of the image).
void DrawLabel(cv::Mat& canvas, int index, const AnnotatedPerson& person, const cv::Scalar& color,
               const Style& style) {
  char text[96];
  const PersonFacts& facts = person.facts;
  // A track is named by the first 4 hex digits of its UUID: short, and
  // distinct enough among the few people of a scene.
  int length = facts.track_id.empty()
                   ? std::snprintf(text, sizeof(text), "#%d %.2f", index, person.body.score)
                   : std::snprintf(text, sizeof(text), "%.4s %.2f", facts.track_id.c_str(),
                                   person.body.score);
  if (!facts.posture.empty() && facts.posture != "undefined" && length < 60) {
    length += std::snprintf(text + length, sizeof(text) - length, " %s", facts.posture.c_str());
  }
  if (facts.distance_m && length < 80) {
    length += std::snprintf(text + length, sizeof(text) - length, " %.1f m", *facts.distance_m);
  }
  // "h1.72": body height; "@": looking at the camera (Hershey fonts have no eye glyph).
  if (facts.height_m && length < 84) {
    length += std::snprintf(text + length, sizeof(text) - length, " h%.2f", *facts.height_m);
  }
  if (facts.zone > 0 && length < 86) {
    length += std::snprintf(text + length, sizeof(text) - length, " z%d", facts.zone);
  }
  if (facts.attending && length < 90) {
    length += std::snprintf(text + length, sizeof(text) - length, " @");
  }
  if (facts.waving && length < 88) {
    std::snprintf(text + length, sizeof(text) - length, " wave");
  }
  const core::Box& box = person.body.bbox;
  int baseline = 0;
  const cv::Size text_size = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, style.font_scale,
                                             style.font_thickness, &baseline);
  const int pad = style.line + 1;
  const int tag_height = text_size.height + baseline + 2 * pad;
  const int left = std::clamp(static_cast<int>(std::lround(box.x)), 0,
                              std::max(0, canvas.cols - text_size.width - 2 * pad));
  int top = static_cast<int>(std::lround(box.y)) - tag_height;
  if (top < 0) top = std::max(0, static_cast<int>(std::lround(box.y)));
  const cv::Rect tag(left, top, text_size.width + 2 * pad, tag_height);
  cv::rectangle(canvas, tag, color, cv::FILLED);
  cv::putText(canvas, text, cv::Point(left + pad, top + pad + text_size.height),
              cv::FONT_HERSHEY_SIMPLEX, style.font_scale, cv::Scalar(0, 0, 0), style.font_thickness,
              cv::LINE_AA);
}

cv::Rect ToRect(const core::Box& box) {
  return {static_cast<int>(std::lround(box.x)), static_cast<int>(std::lround(box.y)),
          static_cast<int>(std::lround(box.width)), static_cast<int>(std::lround(box.height))};
}

// The region in a thin outline and a column of colour squares at its right
// edge, dominant on top, each outlined in white so black and dark swatches show.
void DrawClothing(cv::Mat& canvas, const ClothingOverlay& clothing, const cv::Scalar& color,
                  const Style& style) {
  const cv::Rect roi = ToRect(clothing.roi);
  cv::rectangle(canvas, roi, color, std::max(1, style.line / 2), cv::LINE_8);
  const int side = std::max(8, 4 * style.dot);
  int y = roi.y;
  for (const cv::Scalar& swatch : clothing.swatches) {
    const cv::Rect square(roi.x + roi.width + style.line, y, side, side);
    cv::rectangle(canvas, square, swatch, cv::FILLED);
    cv::rectangle(canvas, square, cv::Scalar(255, 255, 255), 1, cv::LINE_8);
    y += side + 2;
  }
}

// Pointing: an arrow from the wrist toward the image side pointed at, as long
// as the forearm. Call: a ring around the raised hand. Crossed: an X on the chest.
void DrawArm(cv::Mat& canvas, const core::Person& body, std::string_view gesture,
             KeypointId elbow_id, KeypointId wrist_id, const cv::Scalar& color,
             const Style& style) {
  const core::Keypoint& wrist = body.at(wrist_id);
  const core::Keypoint& elbow = body.at(elbow_id);
  const double forearm =
      std::max(20.0, static_cast<double>(std::hypot(wrist.x - elbow.x, wrist.y - elbow.y)));
  const cv::Point hand = ToPixel(wrist);
  if (gesture == "pointing_left" || gesture == "pointing_right") {
    const int direction = gesture == "pointing_left" ? -1 : 1;
    const cv::Point tip(hand.x + direction * static_cast<int>(forearm), hand.y);
    cv::arrowedLine(canvas, hand, tip, color, style.line + 1, cv::LINE_AA, 0, 0.3);
  } else if (gesture == "call") {
    cv::circle(canvas, hand, static_cast<int>(forearm / 2), color, style.line + 1, cv::LINE_AA);
  }
}

void DrawCrossed(cv::Mat& canvas, const core::Person& body, const cv::Scalar& color,
                 const Style& style) {
  const core::Keypoint& l = body.at(KeypointId::kLeftWrist);
  const core::Keypoint& r = body.at(KeypointId::kRightWrist);
  const cv::Point a = ToPixel(l);
  const cv::Point b = ToPixel(r);
  const int half = std::max(6, std::abs(a.x - b.x) / 2);
  const cv::Point centre((a.x + b.x) / 2, (a.y + b.y) / 2);
  cv::line(canvas, centre + cv::Point(-half, -half), centre + cv::Point(half, half), color,
           style.line + 1, cv::LINE_AA);
  cv::line(canvas, centre + cv::Point(-half, half), centre + cv::Point(half, -half), color,
           style.line + 1, cv::LINE_AA);
}

void DrawFacts(cv::Mat& canvas, const AnnotatedPerson& person, const cv::Scalar& color,
               const Style& style) {
  const PersonFacts& facts = person.facts;
  if (facts.shirt) DrawClothing(canvas, *facts.shirt, color, style);
  if (facts.trousers) DrawClothing(canvas, *facts.trousers, color, style);
  if (facts.left_arm == "crossed") {
    DrawCrossed(canvas, person.body, color, style);
    return;
  }
  DrawArm(canvas, person.body, facts.left_arm, KeypointId::kLeftElbow, KeypointId::kLeftWrist,
          color, style);
  DrawArm(canvas, person.body, facts.right_arm, KeypointId::kRightElbow, KeypointId::kRightWrist,
          color, style);
}

void DrawBox(cv::Mat& canvas, const core::Box& box, const cv::Scalar& color, const Style& style) {
  const cv::Point top_left(static_cast<int>(std::lround(box.x)),
                           static_cast<int>(std::lround(box.y)));
  const cv::Point bottom_right(static_cast<int>(std::lround(box.x + box.width)),
                               static_cast<int>(std::lround(box.y + box.height)));
  // Axis-aligned: crisp 8-connected edges read better than anti-aliased ones.
  cv::rectangle(canvas, top_left, bottom_right, color, style.line, cv::LINE_8);
}

}  // namespace

std::span<const SkeletonEdge> SkeletonEdges() { return kEdges; }

cv::Scalar PersonColor(int index) {
  const auto& bgr = kPalette[static_cast<std::size_t>(index) % kPalette.size()];
  return {bgr[0], bgr[1], bgr[2]};
}

cv::Scalar TrackColor(const std::string& track_id) {
  return PersonColor(static_cast<int>(std::hash<std::string>{}(track_id) % 1024));
}

cv::Mat Annotate(const cv::Mat& image, const std::vector<AnnotatedPerson>& people,
                 const AnnotateOptions& options) {
  cv::Mat canvas;
  if (image.channels() == 1) {
    cv::cvtColor(image, canvas, cv::COLOR_GRAY2BGR);
  } else {
    canvas = image.clone();
  }
  const Style style = StyleFor(canvas.size());
  auto color_of = [&](std::size_t i) {
    return people[i].facts.track_id.empty() ? PersonColor(static_cast<int>(i))
                                            : TrackColor(people[i].facts.track_id);
  };
  for (std::size_t i = 0; i < people.size(); ++i) {
    const cv::Scalar color = color_of(i);
    DrawBox(canvas, people[i].body.bbox, color, style);
    DrawSkeleton(canvas, people[i].body, color, style, options.min_keypoint_score);
    DrawFacts(canvas, people[i], color, style);
  }
  // Labels last so no skeleton of a neighbour covers them.
  for (std::size_t i = 0; i < people.size(); ++i) {
    DrawLabel(canvas, static_cast<int>(i), people[i], color_of(i), style);
  }
  return canvas;
}

cv::Mat Annotate(const cv::Mat& image, const std::vector<core::Person>& people,
                 const AnnotateOptions& options) {
  std::vector<AnnotatedPerson> annotated;
  annotated.reserve(people.size());
  for (const core::Person& person : people) annotated.push_back({person, {}});
  return Annotate(image, annotated, options);
}

}  // namespace pmf::client
