// Reads labels/people.txt: posture and shirt colour of people in real photos.
#pragma once

#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "pmf/color/color_family.h"
#include "pmf/core/status.h"
#include "pmf/geometry/posture.h"

namespace pmf::pipeline::testing {

struct PersonLabel {
  std::string where;                         // "left", "top-middle", ...
  cv::Point2f nose;                          // [px] in the unrotated file
  std::optional<geometry::Posture> posture;  // nullopt = "unknown" (not scored)
  bool legs_visible = false;
  std::vector<color::ColorFamily> shirt;  // acceptable families; empty = not scored
};

struct ImageLabel {
  std::string file;        // relative to core::DataDir()
  int rotate_degrees = 0;  // 0, 90 or 270, clockwise
  int frame = -1;          // video frame index; -1 = a still image
  std::vector<PersonLabel> people;
  // "everyone" line: every detected person has this posture.
  std::optional<geometry::Posture> everyone_posture;
  bool everyone_legs_visible = false;
};

core::StatusOr<std::vector<ImageLabel>> LoadPeopleLabels(const std::string& path);

// Reads the image (a still, or the frame of a video) and turns it as labelled.
core::StatusOr<cv::Mat> LoadLabelledImage(const ImageLabel& label);

// A point of the unrotated file in the turned image of `label`.
cv::Point2f RotatePoint(const ImageLabel& label, cv::Point2f point, cv::Size unrotated);

inline void PrintTo(const ImageLabel& label, std::ostream* out) {
  *out << label.file;
  if (label.frame >= 0) *out << "@" << label.frame;
  if (label.rotate_degrees != 0) *out << " turned " << label.rotate_degrees;
}

}  // namespace pmf::pipeline::testing
