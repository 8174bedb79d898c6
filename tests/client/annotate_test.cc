#include "annotate.h"

#include <algorithm>
#include <set>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

namespace pmf::client {
namespace {

using core::KeypointId;

cv::Vec3b ColorAsPixel(int index) {
  const cv::Scalar color = PersonColor(index);
  return {static_cast<uchar>(color[0]), static_cast<uchar>(color[1]), static_cast<uchar>(color[2])};
}

// Anti-aliased lines blend at their edges: within 20 % of the colour's norm
// counts as "drawn in that colour".
bool NearColor(const cv::Vec3b& pixel, int index) {
  const cv::Vec3d expected = ColorAsPixel(index);
  return cv::norm(cv::Vec3d(pixel) - expected) <= 0.2 * cv::norm(expected);
}

// One person whose left upper arm runs straight down the column x = 50.
core::Person PersonWithLeftUpperArm(float score) {
  core::Person person;
  person.score = 0.9f;
  person.bbox = {/*x=*/120, /*y=*/100, /*width=*/60, /*height=*/80};
  person.at(KeypointId::kLeftShoulder) = {/*x=*/50, /*y=*/40, score};
  person.at(KeypointId::kLeftElbow) = {/*x=*/50, /*y=*/160, score};
  return person;
}

TEST(AnnotateTest, SkeletonHasTheCocoLimbsPlusNoseNeck) {
  const auto edges = SkeletonEdges();
  EXPECT_EQ(edges.size(), 17u);
  std::set<std::pair<int, int>> distinct;
  for (const auto& [a, b] : edges) {
    distinct.insert({std::min(static_cast<int>(a), static_cast<int>(b)),
                     std::max(static_cast<int>(a), static_cast<int>(b))});
  }
  EXPECT_EQ(distinct.size(), edges.size());
  EXPECT_TRUE(
      distinct.count({static_cast<int>(KeypointId::kNose), static_cast<int>(KeypointId::kNeck)}));
}

TEST(AnnotateTest, JoinsConfidentKeypointsInThePersonsColor) {
  const cv::Mat black(200, 200, CV_8UC3, cv::Scalar::all(0));
  const cv::Mat drawn = Annotate(black, {PersonWithLeftUpperArm(/*score=*/0.9f)});
  // Midpoint of the shoulder-elbow line, far from both dots.
  EXPECT_TRUE(NearColor(drawn.at<cv::Vec3b>(/*row=*/100, /*col=*/50), 0))
      << drawn.at<cv::Vec3b>(100, 50);
  // The input is left alone.
  EXPECT_EQ(cv::countNonZero(black.reshape(1)), 0);
}

TEST(AnnotateTest, LeavesKeypointsBelowTheScoreCutOffUndrawn) {
  const cv::Mat black(200, 200, CV_8UC3, cv::Scalar::all(0));
  const cv::Mat drawn =
      Annotate(black, {PersonWithLeftUpperArm(/*score=*/0.1f)}, {.min_keypoint_score = 0.3f});
  EXPECT_EQ(drawn.at<cv::Vec3b>(100, 50), cv::Vec3b(0, 0, 0));
  EXPECT_EQ(drawn.at<cv::Vec3b>(40, 50), cv::Vec3b(0, 0, 0));
}

TEST(AnnotateTest, DrawsTheBoxAndATagAboveIt) {
  const cv::Mat black(200, 200, CV_8UC3, cv::Scalar::all(0));
  const cv::Mat drawn = Annotate(black, {PersonWithLeftUpperArm(/*score=*/0.1f)});
  // Left edge of the box (x = 120), halfway down.
  EXPECT_EQ(drawn.at<cv::Vec3b>(140, 120), ColorAsPixel(0));
  // Two rows above the box's top-left corner: the filled label tag.
  EXPECT_EQ(drawn.at<cv::Vec3b>(98, 121), ColorAsPixel(0));
  // Inside the box, away from the edges: untouched.
  EXPECT_EQ(drawn.at<cv::Vec3b>(140, 150), cv::Vec3b(0, 0, 0));
}

TEST(AnnotateTest, NeighboursGetDifferentColors) {
  EXPECT_NE(PersonColor(0), PersonColor(1));
  EXPECT_NE(PersonColor(1), PersonColor(2));
}

TEST(AnnotateTest, TurnsAGrayImageIntoBgr) {
  const cv::Mat gray(50, 60, CV_8UC1, cv::Scalar::all(128));
  const cv::Mat drawn = Annotate(gray, std::vector<core::Person>{});
  EXPECT_EQ(drawn.type(), CV_8UC3);
  EXPECT_EQ(drawn.size(), gray.size());
  EXPECT_EQ(drawn.at<cv::Vec3b>(10, 10), cv::Vec3b(128, 128, 128));
}

// A person whose right forearm is horizontal at row 100, wrist at x = 150.
AnnotatedPerson PointingPerson(const std::string& gesture) {
  AnnotatedPerson person;
  person.body.score = 0.9f;
  person.body.bbox = {/*x=*/100, /*y=*/20, /*width=*/80, /*height=*/160};
  person.body.at(KeypointId::kRightElbow) = {/*x=*/110, /*y=*/100, /*score=*/0.9f};
  person.body.at(KeypointId::kRightWrist) = {/*x=*/150, /*y=*/100, /*score=*/0.9f};
  person.facts.right_arm = gesture;
  return person;
}

TEST(AnnotateTest, PointingRightDrawsAnArrowPastTheWrist) {
  const cv::Mat black(200, 300, CV_8UC3, cv::Scalar::all(0));
  const cv::Mat drawn = Annotate(black, {PointingPerson("pointing_right")});
  // 30 px right of the wrist, on the forearm's row: the arrow's shaft.
  EXPECT_TRUE(NearColor(drawn.at<cv::Vec3b>(/*row=*/100, /*col=*/180), 0));
  // Nothing drawn as far to the left of the elbow.
  EXPECT_EQ(drawn.at<cv::Vec3b>(/*row=*/100, /*col=*/60), cv::Vec3b(0, 0, 0));
}

TEST(AnnotateTest, PointingLeftDrawsTheArrowTheOtherWay) {
  const cv::Mat black(200, 300, CV_8UC3, cv::Scalar::all(0));
  const cv::Mat drawn = Annotate(black, {PointingPerson("pointing_left")});
  EXPECT_TRUE(NearColor(drawn.at<cv::Vec3b>(/*row=*/100, /*col=*/125), 0));
  EXPECT_EQ(drawn.at<cv::Vec3b>(/*row=*/100, /*col=*/195), cv::Vec3b(0, 0, 0));
}

TEST(AnnotateTest, ClothingSwatchesShowTheColoursNextToTheRegion) {
  const cv::Mat black(200, 300, CV_8UC3, cv::Scalar::all(0));
  AnnotatedPerson person = PointingPerson("undefined");
  const cv::Scalar red(0, 0, 255);  // BGR
  person.facts.shirt = ClothingOverlay{{/*x=*/110, /*y=*/60, /*width=*/50, /*height=*/40}, {red}};
  const cv::Mat drawn = Annotate(black, {person});
  // First swatch: a square just right of the region's top-right corner.
  EXPECT_EQ(drawn.at<cv::Vec3b>(/*row=*/64, /*col=*/167), cv::Vec3b(0, 0, 255));
}

}  // namespace
}  // namespace pmf::client
