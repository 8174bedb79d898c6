// dlib's ResNet on dlib's own verification set, and the embedder's input checks.
//
// examples/johns of the dlib 19.24 source (scripts/setup unpacks it to
// <data>/dlib/johns): 5 people called John x 11 face chips each, already
// aligned 150x150 as get_face_chip_details(shape, 150, 0.25) makes them, so
// they go straight into the network without detection or landmarks, as in
// dlib's examples/dnn_metric_learning_on_images_ex.cpp.
#include "pmf/face/face_embedder.h"

#include <algorithm>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "face_photos.h"
#include "pmf/core/paths.h"

namespace pmf::face {
namespace {

struct Chip {
  std::string person;
  cv::Mat image;
};

std::vector<Chip> LoadJohns() {
  const std::filesystem::path root = core::DataDir() / "dlib" / "johns";
  std::vector<Chip> chips;
  if (!std::filesystem::is_directory(root)) {
    ADD_FAILURE() << "missing " << root << "; run scripts/setup";
    return chips;
  }
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(root)) {
    if (entry.path().extension() == ".jpg") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  for (const auto& file : files) {
    chips.push_back({file.parent_path().filename().string(), cv::imread(file.string())});
    EXPECT_FALSE(chips.back().image.empty()) << "cannot read " << file;
  }
  return chips;
}

FaceEmbedder* Embedder() { return testing::SharedEmbedder(); }

struct Spread {
  float min = 0, median = 0, max = 0;
};

Spread SpreadOf(std::vector<float> values) {
  if (values.empty()) return {};
  std::sort(values.begin(), values.end());
  return {values.front(), values[values.size() / 2], values.back()};
}

TEST(FaceEmbedderJohnsTest, SamePersonWithinAndOthersBeyondTheThreshold) {
  FaceEmbedder* embedder = Embedder();
  ASSERT_NE(embedder, nullptr);
  const std::vector<Chip> chips = LoadJohns();
  ASSERT_EQ(chips.size(), 55u) << "dlib's johns: 5 people x 11 chips";
  std::vector<cv::Mat> images;
  for (const Chip& chip : chips) images.push_back(chip.image);
  auto embeddings = embedder->EmbedChips(images);
  ASSERT_TRUE(embeddings.ok()) << embeddings.status();
  ASSERT_EQ(embeddings->size(), chips.size());

  std::vector<float> same, different;
  int false_rejects = 0, false_accepts = 0;
  for (std::size_t i = 0; i < chips.size(); ++i) {
    for (std::size_t j = i + 1; j < chips.size(); ++j) {
      const float distance = Distance((*embeddings)[i], (*embeddings)[j]);
      if (chips[i].person == chips[j].person) {
        same.push_back(distance);
        if (distance > kSamePersonDistance) ++false_rejects;
      } else {
        different.push_back(distance);
        if (distance <= kSamePersonDistance) ++false_accepts;
      }
    }
  }
  const Spread same_spread = SpreadOf(same), different_spread = SpreadOf(different);
  std::cout << std::fixed << std::setprecision(3) << "johns, " << same.size()
            << " same-person pairs: min " << same_spread.min << " median " << same_spread.median
            << " max " << same_spread.max << "\njohns, " << different.size()
            << " different-person pairs: min " << different_spread.min << " median "
            << different_spread.median << " max " << different_spread.max
            << "\nerrors at 0.6: " << false_rejects << " same-person pairs above, " << false_accepts
            << " different-person pairs at or below\n"
            // The gallery's default match threshold (faces.match_threshold)
            // is stricter than dlib's: what that costs on these chips.
            << "same-person pairs above 0.5: "
            << std::count_if(same.begin(), same.end(), [](float d) { return d > 0.5f; }) << "\n";
  EXPECT_EQ(same.size(), 5u * 55u);           // 5 people x C(11, 2)
  EXPECT_EQ(different.size(), 1485u - 275u);  // C(55, 2) - same
  EXPECT_EQ(false_rejects, 0);
  EXPECT_EQ(false_accepts, 0);
}

TEST(FaceEmbedderJohnsTest, BatchedAndSingleEmbeddingsAgree) {
  FaceEmbedder* embedder = Embedder();
  ASSERT_NE(embedder, nullptr);
  const std::vector<Chip> chips = LoadJohns();
  ASSERT_GE(chips.size(), 3u);
  const std::vector<cv::Mat> three = {chips[0].image, chips[1].image, chips[2].image};
  auto batched = embedder->EmbedChips(three);
  ASSERT_TRUE(batched.ok()) << batched.status();
  for (std::size_t i = 0; i < three.size(); ++i) {
    auto single = embedder->EmbedChips({&three[i], 1});
    ASSERT_TRUE(single.ok()) << single.status();
    // Same network, same input: only float summation order may differ.
    EXPECT_LT(Distance((*batched)[i], single->front()), 1e-3f);
  }
}

// The XNNPACK graph is built from the loaded dlib network (conv + folded
// affine, zero-padded residual adds): on every johns chip it must give dlib's
// own embedding back, far inside the 0.6 threshold.
TEST(FaceEmbedderJohnsTest, XnnpackGraphGivesDlibsEmbeddings) {
  FaceEmbedder* xnnpack = Embedder();
  ASSERT_NE(xnnpack, nullptr);
  ASSERT_EQ(xnnpack->config().backend, EmbeddingBackend::kXnnpack) << "the default backend";
  FaceEmbedderConfig config;
  config.backend = EmbeddingBackend::kDlib;
  auto dlib = FaceEmbedder::Create(config);
  ASSERT_TRUE(dlib.ok()) << dlib.status();
  const std::vector<Chip> chips = LoadJohns();
  std::vector<cv::Mat> images;
  for (const Chip& chip : chips) images.push_back(chip.image);
  auto by_xnnpack = xnnpack->EmbedChips(images);
  auto by_dlib = (*dlib)->EmbedChips(images);
  ASSERT_TRUE(by_xnnpack.ok()) << by_xnnpack.status();
  ASSERT_TRUE(by_dlib.ok()) << by_dlib.status();
  float largest = 0.0f;
  for (std::size_t i = 0; i < images.size(); ++i) {
    largest = std::max(largest, Distance((*by_xnnpack)[i], (*by_dlib)[i]));
  }
  std::cout << std::scientific << std::setprecision(2)
            << "johns, XNNPACK vs dlib embedding of the same chip: largest L2 " << largest
            << " over " << images.size() << " chips\n"
            << std::defaultfloat;
  EXPECT_LT(largest, 1e-3f);
  auto lone = xnnpack->EmbedChips({&images[0], 1});  // one chip: the thread pool's path
  ASSERT_TRUE(lone.ok()) << lone.status();
  EXPECT_LT(Distance(lone->front(), by_dlib->front()), 1e-3f);
}

TEST(FaceEmbedderConfigTest, BackendNames) {
  EXPECT_EQ(*ParseEmbeddingBackend("xnnpack"), EmbeddingBackend::kXnnpack);
  EXPECT_EQ(*ParseEmbeddingBackend("dlib"), EmbeddingBackend::kDlib);
  EXPECT_EQ(ParseEmbeddingBackend("onnx").status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(EmbeddingBackendName(EmbeddingBackend::kDlib), "dlib");
}

TEST(FaceEmbedderInputTest, RejectsEmptyImage) {
  FaceEmbedder* embedder = Embedder();
  ASSERT_NE(embedder, nullptr);
  EXPECT_EQ(embedder->Embed(cv::Mat(), {0, 0, 50, 50}).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(FaceEmbedderInputTest, RejectsGreyImage) {
  FaceEmbedder* embedder = Embedder();
  ASSERT_NE(embedder, nullptr);
  const cv::Mat grey(200, 200, CV_8UC1, cv::Scalar(128));
  EXPECT_EQ(embedder->Embed(grey, {50, 50, 100, 100}).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(embedder->EmbedChips({&grey, 1}).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(FaceEmbedderInputTest, RejectsBoxOutsideOrDegenerate) {
  FaceEmbedder* embedder = Embedder();
  ASSERT_NE(embedder, nullptr);
  const cv::Mat frame(200, 200, CV_8UC3, cv::Scalar::all(100));
  for (const core::Box box : {core::Box{300, 300, 50, 50}, core::Box{-100, 10, 50, 50},
                              core::Box{10, 10, 0, 50}, core::Box{10, 10, -5, -5}}) {
    EXPECT_EQ(embedder->Embed(frame, box).status().code(), absl::StatusCode::kInvalidArgument)
        << box.x << ", " << box.y << " " << box.width << "x" << box.height;
  }
  const std::vector<core::Box> one_bad = {{10, 10, 100, 100}, {500, 10, 50, 50}};
  EXPECT_EQ(embedder->EmbedAll(frame, one_bad).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(FaceEmbedderInputTest, BoxPartlyOutsideTheImageStillEmbeds) {
  FaceEmbedder* embedder = Embedder();
  ASSERT_NE(embedder, nullptr);
  const cv::Mat frame(200, 200, CV_8UC3, cv::Scalar::all(100));
  auto face = embedder->Embed(frame, {150, -30, 100, 100});
  ASSERT_TRUE(face.ok()) << face.status();
  EXPECT_EQ(face->chip.cols, kChipSize);
  EXPECT_EQ(face->chip.rows, kChipSize);
}

TEST(FaceEmbedderInputTest, RejectsChipsOfTheWrongSize) {
  FaceEmbedder* embedder = Embedder();
  ASSERT_NE(embedder, nullptr);
  const cv::Mat wrong(100, 100, CV_8UC3, cv::Scalar::all(100));
  EXPECT_EQ(embedder->EmbedChips({&wrong, 1}).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(FaceEmbedderTest, MissingModelIsAFailedPreconditionNamingSetup) {
  FaceEmbedderConfig config;
  config.embedding_model_path = "/nonexistent/dlib_face_recognition_resnet_model_v1.dat";
  auto embedder = FaceEmbedder::Create(config);
  EXPECT_EQ(embedder.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(embedder.status().message().find("scripts/setup"), std::string::npos);
}

}  // namespace
}  // namespace pmf::face
