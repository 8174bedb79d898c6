#include "people_labels.h"

#include <fstream>
#include <sstream>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "pmf/core/paths.h"

namespace pmf::pipeline::testing {
namespace {

core::Status ParseError(const std::string& path, int line, const std::string& what) {
  return absl::InvalidArgumentError(path + ":" + std::to_string(line) + ": " + what);
}

bool ParsePosture(const std::string& word, std::optional<geometry::Posture>* posture) {
  if (word == "unknown") {
    posture->reset();
    return true;
  }
  for (auto p :
       {geometry::Posture::kStanding, geometry::Posture::kSitting, geometry::Posture::kLying}) {
    if (word == geometry::PostureName(p)) {
      *posture = p;
      return true;
    }
  }
  return false;
}

bool ParseFamilies(const std::string& word, std::vector<color::ColorFamily>* families) {
  families->clear();
  if (word == "unknown") return true;
  std::istringstream parts(word);
  std::string name;
  while (std::getline(parts, name, '/')) {
    bool found = false;
    for (std::size_t i = 0; i < color::kNumColorFamilies; ++i) {
      const auto family = static_cast<color::ColorFamily>(i);
      if (name == color::FamilyName(family)) {
        families->push_back(family);
        found = true;
      }
    }
    if (!found) return false;
  }
  return !families->empty();
}

// Reads "key value" pairs: posture, legs, shirt.
core::Status ParseFacts(std::istringstream& words, const std::string& path, int line,
                        std::optional<geometry::Posture>* posture, bool* legs_visible,
                        std::vector<color::ColorFamily>* shirt) {
  std::string key, value;
  bool has_posture = false, has_legs = false;
  while (words >> key >> value) {
    if (key == "posture") {
      if (!ParsePosture(value, posture)) return ParseError(path, line, "bad posture " + value);
      has_posture = true;
    } else if (key == "legs") {
      if (value != "visible" && value != "hidden") {
        return ParseError(path, line, "legs is visible or hidden, not " + value);
      }
      *legs_visible = value == "visible";
      has_legs = true;
    } else if (key == "shirt" && shirt != nullptr) {
      if (!ParseFamilies(value, shirt)) return ParseError(path, line, "bad shirt " + value);
    } else {
      return ParseError(path, line, "unknown key " + key);
    }
  }
  if (!has_posture || !has_legs) return ParseError(path, line, "needs posture and legs");
  return absl::OkStatus();
}

core::Status ParseImage(std::istringstream& words, const std::string& path, int line,
                        ImageLabel* image) {
  if (!(words >> image->file)) return ParseError(path, line, "image needs a file");
  std::string key;
  while (words >> key) {
    if (key == "rotate") {
      if (!(words >> image->rotate_degrees) ||
          (image->rotate_degrees != 90 && image->rotate_degrees != 270)) {
        return ParseError(path, line, "rotate is 90 or 270");
      }
    } else if (key == "frame") {
      if (!(words >> image->frame) || image->frame < 0) {
        return ParseError(path, line, "frame needs an index >= 0");
      }
    } else {
      return ParseError(path, line, "unknown image option " + key);
    }
  }
  return absl::OkStatus();
}

}  // namespace

core::StatusOr<std::vector<ImageLabel>> LoadPeopleLabels(const std::string& path) {
  std::ifstream file(path);
  if (!file) return absl::NotFoundError("cannot read labels " + path);
  std::vector<ImageLabel> images;
  std::string text;
  for (int line = 1; std::getline(file, text); ++line) {
    std::istringstream words(text);
    std::string keyword;
    if (!(words >> keyword) || keyword[0] == '#') continue;
    if (keyword == "image") {
      ImageLabel image;
      PMF_RETURN_IF_ERROR(ParseImage(words, path, line, &image));
      images.push_back(image);
      continue;
    }
    if (images.empty()) return ParseError(path, line, keyword + " before any image");
    if (keyword == "person") {
      PersonLabel person;
      std::string nose;
      if (!(words >> person.where >> nose >> person.nose.x >> person.nose.y) || nose != "nose") {
        return ParseError(path, line, "person needs <where> nose <x> <y>");
      }
      PMF_RETURN_IF_ERROR(
          ParseFacts(words, path, line, &person.posture, &person.legs_visible, &person.shirt));
      images.back().people.push_back(person);
    } else if (keyword == "everyone") {
      PMF_RETURN_IF_ERROR(ParseFacts(words, path, line, &images.back().everyone_posture,
                                     &images.back().everyone_legs_visible, nullptr));
    } else {
      return ParseError(path, line, "unknown keyword " + keyword);
    }
  }
  return images;
}

core::StatusOr<cv::Mat> LoadLabelledImage(const ImageLabel& label) {
  const std::string path = (core::DataDir() / label.file).string();
  cv::Mat image;
  if (label.frame >= 0) {
    cv::VideoCapture video(path);
    if (!video.isOpened()) return absl::NotFoundError("cannot open " + path + " (scripts/setup)");
    // Read forward to the frame: seeking is not frame-exact for every codec.
    for (int i = 0; i <= label.frame; ++i) {
      if (!video.read(image))
        return absl::NotFoundError(path + " has no frame " + std::to_string(label.frame));
    }
  } else {
    image = cv::imread(path, cv::IMREAD_COLOR);
  }
  if (image.empty()) return absl::NotFoundError("cannot read " + path + " (run scripts/setup)");
  if (label.rotate_degrees == 90) cv::rotate(image, image, cv::ROTATE_90_CLOCKWISE);
  if (label.rotate_degrees == 270) cv::rotate(image, image, cv::ROTATE_90_COUNTERCLOCKWISE);
  return image;
}

cv::Point2f RotatePoint(const ImageLabel& label, cv::Point2f point, cv::Size unrotated) {
  if (label.rotate_degrees == 90) return {unrotated.height - point.y, point.x};
  if (label.rotate_degrees == 270) return {point.y, unrotated.width - point.x};
  return point;
}

}  // namespace pmf::pipeline::testing
