#include "annotate.h"

#include <algorithm>
#include <set>
#include <string>
#include <vector>

#include "cli_args.h"
#include "id_prefix.h"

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
  AnnotatedPerson person = PointingPerson("none");
  const cv::Scalar red(0, 0, 255);  // BGR
  person.facts.shirt = ClothingOverlay{{/*x=*/110, /*y=*/60, /*width=*/50, /*height=*/40}, {red}};
  const cv::Mat drawn = Annotate(black, {person});
  // First swatch: a square just right of the region's top-right corner.
  EXPECT_EQ(drawn.at<cv::Vec3b>(/*row=*/64, /*col=*/167), cv::Vec3b(0, 0, 255));
}

TEST(AnnotateTest, NoClothingLeavesTheSwatchesOut) {
  const cv::Mat black(200, 300, CV_8UC3, cv::Scalar::all(0));
  AnnotatedPerson person = PointingPerson("none");
  person.facts.shirt =
      ClothingOverlay{{/*x=*/110, /*y=*/60, /*width=*/50, /*height=*/40}, {cv::Scalar(0, 0, 255)}};
  const cv::Mat drawn = Annotate(black, {person}, {.draw_clothing = false});
  EXPECT_EQ(drawn.at<cv::Vec3b>(/*row=*/64, /*col=*/167), cv::Vec3b(0, 0, 0));
}

TEST(AnnotateTest, DrawsTheTrackTrailInTheTracksColour) {
  const cv::Mat black(200, 300, CV_8UC3, cv::Scalar::all(0));
  AnnotatedPerson person = PointingPerson("none");
  person.facts.track_id = "3f2b0000-0000-4000-8000-000000000000";
  person.facts.trail = {{/*x=*/20, /*y=*/190}, {/*x=*/80, /*y=*/190}};
  const cv::Mat drawn = Annotate(black, {person});
  const cv::Scalar color = TrackColor(person.facts.track_id);
  const cv::Vec3d expected(color[0], color[1], color[2]);
  // Anti-aliased: within 20 % of the colour.
  EXPECT_LE(cv::norm(cv::Vec3d(drawn.at<cv::Vec3b>(/*row=*/190, /*col=*/50)) - expected),
            0.2 * cv::norm(expected))
      << drawn.at<cv::Vec3b>(190, 50);
}

// Five people shoulder to shoulder in a 200x150 thumbnail: every tag inside
// the image, none on another or on the legend.
TEST(AnnotateTest, LabelsOfACrowdStayInsideAndApart) {
  std::vector<AnnotatedPerson> crowd;
  for (int i = 0; i < 5; ++i) {
    AnnotatedPerson person;
    person.body.score = 0.8f;
    person.body.bbox = {/*x=*/-5.0f + 40 * i, /*y=*/-4, /*width=*/45, /*height=*/160};
    person.facts.posture = "standing";
    person.facts.distance_m = 2.0 + i;
    person.facts.zone = 2;
    person.facts.attending = i % 2 == 0;
    person.facts.face = i == 0 ? "Ada" : "?8d4b";
    crowd.push_back(person);
  }
  const cv::Size thumbnail(200, 150);
  const LabelLayout layout = LayOutLabels(thumbnail, crowd);
  ASSERT_EQ(layout.tags.size(), crowd.size());
  EXPECT_EQ(layout.tags[0].text.substr(0, 6), "#0 Ada");
  const cv::Rect image(0, 0, thumbnail.width, thumbnail.height);
  std::vector<cv::Rect> rects;
  for (const auto& tag : layout.tags) rects.push_back(tag.rect);
  ASSERT_FALSE(layout.legend.empty()) << "z2, @ and ?8d4b are used";
  rects.push_back(layout.legend_rect);
  for (std::size_t i = 0; i < rects.size(); ++i) {
    EXPECT_EQ(rects[i] & image, rects[i]) << "rect " << i << " leaves the image";
    for (std::size_t j = i + 1; j < rects.size(); ++j) {
      EXPECT_EQ((rects[i] & rects[j]).area(), 0) << "rects " << i << " and " << j << " overlap";
    }
  }
}

TEST(AnnotateTest, FontFollowsTheBoxAndTheLegendOnlyNamesUsedTags) {
  AnnotatedPerson near, far;
  near.body.bbox = {/*x=*/100, /*y=*/100, /*width=*/400, /*height=*/900};
  far.body.bbox = {/*x=*/1200, /*y=*/400, /*width=*/60, /*height=*/150};
  far.facts.height_m = 1.72;
  const LabelLayout layout = LayOutLabels({1920, 1280}, {near, far});
  EXPECT_GT(layout.tags[0].font_scale, layout.tags[1].font_scale);
  ASSERT_EQ(layout.legend.size(), 1u);
  EXPECT_EQ(layout.legend[0], "h1.72 body height [m]");
  EXPECT_TRUE(LayOutLabels({1920, 1280}, {near}).legend.empty());
}

TEST(IdPrefixTest, AUniquePrefixNamesItsIdAndAnAmbiguousOneListsTheMatches) {
  const std::vector<std::string> ids = {"3f2b0000-aaaa", "3fa00000-bbbb", "9c000000-cccc"};
  EXPECT_EQ(ResolveIdPrefix("9c", ids, "models").id, "9c000000-cccc");
  EXPECT_EQ(ResolveIdPrefix("3f2b0000-aaaa", ids, "models").id, "3f2b0000-aaaa");
  const ResolvedId ambiguous = ResolveIdPrefix("3f", ids, "identities");
  EXPECT_TRUE(ambiguous.id.empty());
  EXPECT_EQ(ambiguous.error,
            "'3f' is the start of 2 identities: 3f2b0000-aaaa 3fa00000-bbbb; give more of the id");
  // Unknown: passed on as typed, for the server's NOT_FOUND.
  EXPECT_EQ(ResolveIdPrefix("77", ids, "models").id, "77");
  EXPECT_TRUE(ResolveIdPrefix("77", ids, "models").error.empty());
}

TEST(CountedTest, SingularForOne) {
  EXPECT_EQ(Counted(1, "embedding"), "1 embedding");
  EXPECT_EQ(Counted(0, "embedding"), "0 embeddings");
  EXPECT_EQ(Counted(3, "person", "people"), "3 people");
  EXPECT_EQ(Counted(1, "person", "people"), "1 person");
}

}  // namespace
}  // namespace pmf::client
