#include "annotate.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include <opencv2/imgproc.hpp>

#include "absl/strings/str_cat.h"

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
};

Style StyleFor(const cv::Size& size) {
  const double diagonal = std::hypot(size.width, size.height);
  Style style;
  style.line = std::max(1, static_cast<int>(std::lround(diagonal / 800.0)));
  style.dot = style.line + 2;
  style.font_scale = std::max(0.4, diagonal / 2000.0);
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

cv::Rect ToRect(const core::Box& box) {
  return {static_cast<int>(std::lround(box.x)), static_cast<int>(std::lround(box.y)),
          static_cast<int>(std::lround(box.width)), static_cast<int>(std::lround(box.height))};
}

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
// FONT_HERSHEY_SIMPLEX at scale 1 is ~22 px from the top of a capital to the
// bottom of a descender.
constexpr double kFontPixelsPerScale = 22.0;
// ~8 px text: the smallest Hershey text that still reads.
constexpr double kMinFontScale = 0.35;
// Below this a tag would be unreadable anyway; a label that still does not fit
// the image is drawn at this size and clipped.
constexpr double kLeastFontScale = 0.25;

std::string Fixed(double value, const char* format) {
  char text[32];
  std::snprintf(text, sizeof(text), format, value);
  return text;
}

// "3f2b Ada 0.87 sitting 2.4 m h1.72 z2 @ wave". A track is named by the first
// 4 hex digits of its UUID: short, and distinct enough among the few people
// of a scene; without a track, "#i" is the person's index in the response.
std::string LabelText(int index, const AnnotatedPerson& person) {
  const PersonFacts& facts = person.facts;
  // StrAppend rather than `"x" + std::string`: GCC 12 reports a false
  // -Wrestrict inside libstdc++ for that operator (GCC bug 105329).
  std::string text =
      facts.track_id.empty() ? absl::StrCat("#", index) : facts.track_id.substr(0, 4);
  if (!facts.face.empty()) absl::StrAppend(&text, " ", facts.face);
  absl::StrAppend(&text, " ", Fixed(person.body.score, "%.2f"));
  if (!facts.posture.empty() && facts.posture != "undefined") {
    absl::StrAppend(&text, " ", facts.posture);
  }
  if (facts.distance_m) absl::StrAppend(&text, " ", Fixed(*facts.distance_m, "%.1f"), " m");
  // "h1.72": body height; "@": looking at the camera (Hershey fonts have no eye glyph).
  if (facts.height_m) absl::StrAppend(&text, " h", Fixed(*facts.height_m, "%.2f"));
  if (facts.zone > 0) absl::StrAppend(&text, " z", facts.zone);
  if (facts.attending) text += " @";
  if (facts.waving) text += " wave";
  return text;
}

// What the short tags on this image's labels mean, one line each, only for
// the tags that appear.
std::vector<std::string> LegendLines(const std::vector<AnnotatedPerson>& people) {
  bool zone = false, attending = false, height = false, stranger = false;
  for (const AnnotatedPerson& person : people) {
    zone = zone || person.facts.zone > 0;
    attending = attending || person.facts.attending;
    height = height || person.facts.height_m.has_value();
    stranger = stranger || person.facts.face.rfind('?', 0) == 0;
  }
  std::vector<std::string> lines;
  if (zone) lines.push_back("z1-3 zone, 1 = nearest");
  if (attending) lines.push_back("@ looks at the camera");
  if (height) lines.push_back("h1.72 body height [m]");
  if (stranger) lines.push_back("?8d4b unnamed face (id)");
  return lines;
}

struct TextBox {
  cv::Size size;    // [px] the filled tag around the text
  int text_height;  // [px] above the baseline
  int pad;          // [px] between the text and the tag's edge
};

// Strokes thicken with the text so large labels stay bold: 1 px up to scale ~0.9.
int FontThickness(double font_scale) {
  return std::max(1, static_cast<int>(std::lround(font_scale * 1.6)));
}

TextBox MeasureTag(const std::string& text, double font_scale) {
  int baseline = 0;
  const cv::Size text_size =
      cv::getTextSize(text, kFont, font_scale, FontThickness(font_scale), &baseline);
  const int pad = std::max(2, static_cast<int>(std::lround(4 * font_scale)));
  return {
      {text_size.width + 2 * pad, text_size.height + baseline + 2 * pad}, text_size.height, pad};
}

// Text a tenth as tall as the person's box, so a far person's label does not
// cover the crowd, within [kMinFontScale, the image's scale]; smaller still
// when the label would be wider than the image.
double FontScaleFor(const std::string& text, const core::Box& box, const cv::Size& image,
                    const Style& style) {
  double scale = std::clamp(box.height / 10.0 / kFontPixelsPerScale, kMinFontScale,
                            std::max(kMinFontScale, style.font_scale));
  const TextBox tag = MeasureTag(text, scale);
  if (tag.size.width > image.width) scale *= static_cast<double>(image.width) / tag.size.width;
  if (tag.size.height > image.height) scale *= static_cast<double>(image.height) / tag.size.height;
  return std::max(kLeastFontScale, scale);
}

// `rect` moved (not resized) to lie inside the image where it can.
cv::Rect ClampInto(cv::Rect rect, const cv::Size& image) {
  rect.x = std::clamp(rect.x, 0, std::max(0, image.width - rect.width));
  rect.y = std::clamp(rect.y, 0, std::max(0, image.height - rect.height));
  return rect;
}

bool OverlapsAny(const cv::Rect& rect, const std::vector<cv::Rect>& taken) {
  return std::any_of(taken.begin(), taken.end(),
                     [&](const cv::Rect& other) { return (rect & other).area() > 0; });
}

// The free spot for a tag of `size` nearest to `preferred`, scanning the image
// in steps of a third of the tag's height; nullopt when none is free.
std::optional<cv::Rect> NearestFreeSpot(const cv::Rect& preferred, const cv::Size& image,
                                        const std::vector<cv::Rect>& taken) {
  const int step = std::max(2, preferred.height / 3);
  std::optional<cv::Rect> best;
  double best_distance = 0;
  for (int y = 0; y + preferred.height <= image.height; y += step) {
    for (int x = 0; x + preferred.width <= image.width; x += step) {
      const cv::Rect spot(x, y, preferred.width, preferred.height);
      const double distance = std::hypot(x - preferred.x, y - preferred.y);
      if ((best && distance >= best_distance) || OverlapsAny(spot, taken)) continue;
      best = spot;
      best_distance = distance;
    }
  }
  return best;
}

// The preferred place of a tag: above the box's top-left corner, moved into the image.
cv::Rect PreferredSpot(const cv::Size& size, const core::Box& box, const cv::Size& image) {
  return ClampInto({static_cast<int>(std::lround(box.x)),
                    static_cast<int>(std::lround(box.y)) - size.height, size.width, size.height},
                   image);
}

// Above the box's top-left corner, else inside its top, below it, inside its
// bottom (each moved into the image); else the nearest free spot; nullopt
// when the image has none left for a tag of `size`.
std::optional<cv::Rect> PlaceTag(const cv::Size& size, const core::Box& box, const cv::Size& image,
                                 const std::vector<cv::Rect>& taken) {
  const int x = static_cast<int>(std::lround(box.x));
  const int top = static_cast<int>(std::lround(box.y));
  const int bottom = static_cast<int>(std::lround(box.y + box.height));
  const cv::Rect candidates[] = {
      {x, top - size.height, size.width, size.height},
      {x, top, size.width, size.height},
      {x, bottom, size.width, size.height},
      {x, bottom - size.height, size.width, size.height},
  };
  for (const cv::Rect& candidate : candidates) {
    const cv::Rect inside = ClampInto(candidate, image);
    if (!OverlapsAny(inside, taken)) return inside;
  }
  return NearestFreeSpot(ClampInto(candidates[0], image), image, taken);
}

// `text` without its last words while it is wider than the image at `scale`:
// the track or index, face and score come first and stay.
std::string TrimToWidth(std::string text, double scale, int width) {
  while (MeasureTag(text, scale).size.width > width) {
    const auto space = text.rfind(' ');
    if (space == std::string::npos) break;
    text.erase(space);
  }
  return text;
}

// A person's tag at its box's font scale where the image has a free spot for
// it, else smaller, down to kLeastFontScale; where it would go in an image too
// crowded for that, overlapping.
LabelLayout::Tag FitTag(const std::string& text, const core::Box& box, const cv::Size& image,
                        const Style& style, const std::vector<cv::Rect>& taken) {
  LabelLayout::Tag tag;
  tag.font_scale = FontScaleFor(text, box, image, style);
  tag.text = TrimToWidth(text, tag.font_scale, image.width);
  for (;;) {
    const cv::Size size = MeasureTag(tag.text, tag.font_scale).size;
    if (const std::optional<cv::Rect> spot = PlaceTag(size, box, image, taken)) {
      tag.rect = *spot;
      return tag;
    }
    if (tag.font_scale <= kLeastFontScale) {
      tag.rect = PreferredSpot(size, box, image);
      return tag;
    }
    tag.font_scale = std::max(kLeastFontScale, tag.font_scale * 0.85);
  }
}

// The image corner whose legend of `size` covers the least of the people's boxes.
cv::Rect LegendCorner(const cv::Size& size, const cv::Size& image,
                      const std::vector<AnnotatedPerson>& people) {
  const int right = std::max(0, image.width - size.width);
  const int bottom = std::max(0, image.height - size.height);
  const cv::Rect corners[] = {{0, bottom, size.width, size.height},
                              {right, bottom, size.width, size.height},
                              {right, 0, size.width, size.height},
                              {0, 0, size.width, size.height}};
  const cv::Rect* best = &corners[0];
  int best_covered = -1;
  for (const cv::Rect& corner : corners) {
    int covered = 0;
    for (const AnnotatedPerson& person : people)
      covered += (corner & ToRect(person.body.bbox)).area();
    if (best_covered < 0 || covered < best_covered) {
      best = &corner;
      best_covered = covered;
    }
  }
  return *best;
}

// The legend's lines at one scale (the image's, shrunk until they fit), in
// the corner that hides the fewest people.
void LayOutLegend(const std::vector<AnnotatedPerson>& people, const cv::Size& image,
                  const Style& style, LabelLayout& layout) {
  layout.legend = LegendLines(people);
  if (layout.legend.empty()) return;
  // Smaller than the labels: it is read once, the labels on every person.
  double scale = std::max(kLeastFontScale, 0.7 * style.font_scale);
  cv::Size size;
  for (int attempt = 0; attempt < 8; ++attempt) {
    size = {0, 0};
    for (const std::string& line : layout.legend) {
      const TextBox line_box = MeasureTag(line, scale);
      size.width = std::max(size.width, line_box.size.width);
      size.height += line_box.size.height;
    }
    if ((size.width <= image.width / 2 && size.height <= image.height / 2) ||
        scale <= kLeastFontScale) {
      break;
    }
    scale = std::max(kLeastFontScale, scale * 0.8);
  }
  layout.legend_font_scale = scale;
  layout.legend_rect = LegendCorner(size, image, people);
}

void DrawTag(cv::Mat& canvas, const LabelLayout::Tag& tag, const cv::Scalar& color) {
  const TextBox box = MeasureTag(tag.text, tag.font_scale);
  cv::rectangle(canvas, tag.rect, color, cv::FILLED);
  cv::putText(canvas, tag.text,
              cv::Point(tag.rect.x + box.pad, tag.rect.y + box.pad + box.text_height), kFont,
              tag.font_scale, cv::Scalar(0, 0, 0), FontThickness(tag.font_scale), cv::LINE_AA);
}

void DrawLegend(cv::Mat& canvas, const LabelLayout& layout) {
  if (layout.legend.empty()) return;
  cv::rectangle(canvas, layout.legend_rect, cv::Scalar(30, 30, 30), cv::FILLED);
  int y = layout.legend_rect.y;
  for (const std::string& line : layout.legend) {
    const TextBox box = MeasureTag(line, layout.legend_font_scale);
    cv::putText(canvas, line,
                cv::Point(layout.legend_rect.x + box.pad, y + box.pad + box.text_height), kFont,
                layout.legend_font_scale, cv::Scalar(255, 255, 255),
                FontThickness(layout.legend_font_scale), cv::LINE_AA);
    y += box.size.height;
  }
}

// The track's recent path, feet to feet, thinner than its skeleton.
void DrawTrail(cv::Mat& canvas, const std::vector<cv::Point>& trail, const cv::Scalar& color,
               const Style& style) {
  if (trail.size() < 2) return;
  cv::polylines(canvas, trail, /*isClosed=*/false, color, std::max(1, style.line), cv::LINE_AA);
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
               const Style& style, const AnnotateOptions& options) {
  const PersonFacts& facts = person.facts;
  if (options.draw_clothing && facts.shirt) DrawClothing(canvas, *facts.shirt, color, style);
  if (options.draw_clothing && facts.trousers) DrawClothing(canvas, *facts.trousers, color, style);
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

LabelLayout LayOutLabels(const cv::Size& image_size, const std::vector<AnnotatedPerson>& people) {
  const Style style = StyleFor(image_size);
  LabelLayout layout;
  LayOutLegend(people, image_size, style, layout);
  std::vector<cv::Rect> taken;
  if (!layout.legend.empty()) taken.push_back(layout.legend_rect);
  for (std::size_t i = 0; i < people.size(); ++i) {
    LabelLayout::Tag tag = FitTag(LabelText(static_cast<int>(i), people[i]), people[i].body.bbox,
                                  image_size, style, taken);
    taken.push_back(tag.rect);
    layout.tags.push_back(std::move(tag));
  }
  return layout;
}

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
    DrawTrail(canvas, people[i].facts.trail, color, style);
    DrawBox(canvas, people[i].body.bbox, color, style);
    DrawSkeleton(canvas, people[i].body, color, style, options.min_keypoint_score);
    DrawFacts(canvas, people[i], color, style, options);
  }
  // Labels last so no skeleton of a neighbour covers them.
  const LabelLayout layout = LayOutLabels(canvas.size(), people);
  for (std::size_t i = 0; i < people.size(); ++i) DrawTag(canvas, layout.tags[i], color_of(i));
  DrawLegend(canvas, layout);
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
