// EmbeddingMatrix on real dlib descriptors: dlib's examples/johns chips
// (scripts/setup unpacks them to <data>/dlib/johns: 5 people x 11 aligned
// 150x150 chips), each also mirrored, turned, shifted and lit differently so
// one person has many real views, embedded by the real ResNet. Every kernel
// must give the float scan's answers, alone and inside a crowd of
// dlib-shaped synthetic rows.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "dlib_shaped.h"
#include "pmf/core/paths.h"
#include "pmf/face/face_embedder.h"
#include "pmf/face_gallery/embedding_matrix.h"
#include "reference_scan.h"

namespace pmf::face_gallery {
namespace {

using Kernel = EmbeddingMatrix::Kernel;

constexpr float kInfinity = std::numeric_limits<float>::infinity();
constexpr int kViewsPerChip = 8;  // the chip and 7 variations

struct RealFace {
  int person = 0;  // johns folder, 0-4
  int chip = 0;    // 0-10 within the person
  Embedding embedding{};
};

std::vector<std::filesystem::path> JohnsFiles() {
  const std::filesystem::path root = core::DataDir() / "dlib" / "johns";
  std::vector<std::filesystem::path> files;
  if (!std::filesystem::is_directory(root)) {
    ADD_FAILURE() << "missing " << root << "; run scripts/setup";
    return files;
  }
  for (const auto& entry : std::filesystem::recursive_directory_iterator(root)) {
    if (entry.path().extension() == ".jpg") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// The chip and what a camera might see of it instead: mirrored, turned
// +-4 degrees, shifted 3 px, darker and brighter. Same size (150x150).
std::vector<cv::Mat> Variations(const cv::Mat& chip) {
  std::vector<cv::Mat> views = {chip};
  cv::Mat mirrored;
  cv::flip(chip, mirrored, 1);
  views.push_back(mirrored);
  const cv::Point2f centre(chip.cols / 2.0f, chip.rows / 2.0f);
  for (double degrees : {-4.0, 4.0}) {
    cv::Mat turned;
    cv::warpAffine(chip, turned, cv::getRotationMatrix2D(centre, degrees, 1.0), chip.size(),
                   cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    views.push_back(turned);
  }
  cv::Mat shifted;
  const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, 3, 0, 1, -3);
  cv::warpAffine(chip, shifted, shift, chip.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  views.push_back(shifted);
  for (double gain : {0.7, 1.25}) {
    cv::Mat lit;
    chip.convertTo(lit, -1, gain, 0);
    views.push_back(lit);
  }
  cv::Mat blurred;
  cv::GaussianBlur(chip, blurred, cv::Size(0, 0), 1.0);
  views.push_back(blurred);
  return views;
}

// Made once: 55 chips x 8 views through the real network.
const std::vector<RealFace>& RealFaces() {
  static const std::vector<RealFace> faces = [] {
    std::vector<RealFace> made;
    auto embedder = face::FaceEmbedder::Create({});
    if (!embedder.ok()) {
      ADD_FAILURE() << embedder.status();  // names scripts/setup when a model is missing
      return made;
    }
    const std::vector<std::filesystem::path> files = JohnsFiles();
    std::string last_person;
    int person = -1, chip = 0;
    for (const auto& file : files) {
      const std::string folder = file.parent_path().filename().string();
      if (folder != last_person) {
        last_person = folder;
        ++person;
        chip = 0;
      }
      const cv::Mat image = cv::imread(file.string());
      EXPECT_FALSE(image.empty()) << "cannot read " << file;
      if (image.empty()) continue;
      auto embeddings = (*embedder)->EmbedChips(Variations(image));
      EXPECT_TRUE(embeddings.ok()) << embeddings.status();
      if (!embeddings.ok()) continue;
      for (const Embedding& e : *embeddings) made.push_back({person, chip, e});
      ++chip;
    }
    return made;
  }();
  return faces;
}

class EmbeddingMatrixDlibTest : public ::testing::TestWithParam<Kernel> {
 protected:
  void SetUp() override {
    if (!EmbeddingMatrix::Supported(GetParam())) {
      GTEST_SKIP() << "this CPU does not run the " << EmbeddingMatrix::KernelName(GetParam())
                   << " kernel";
    }
    ASSERT_EQ(RealFaces().size(), 55u * kViewsPerChip) << "dlib's johns: 5 people x 11 chips";
  }
};

// Chips 0-7 of each person stored (owner: the chip), chips 8-10 looked for.
struct Split {
  std::vector<Embedding> queries;
  std::size_t owners = 0;
};

template <typename Append>
Split StoreChipsUpTo8(Append&& append, std::size_t first_owner) {
  Split split;
  for (const RealFace& face : RealFaces()) {
    if (face.chip < 8) {
      append(face.embedding, first_owner + static_cast<std::size_t>(face.person * 8 + face.chip));
    } else {
      split.queries.push_back(face.embedding);
    }
  }
  split.owners = first_owner + 5 * 8;
  return split;
}

void ExpectSameAnswers(const EmbeddingMatrix& matrix, const ReferenceScan& reference,
                       const std::vector<Embedding>& queries, std::size_t owners) {
  EmbeddingMatrix::SearchStats stats;
  for (const Embedding& q : queries) {
    for (float limit : {kInfinity, 0.5f, 0.6f}) {
      const auto got = matrix.Nearest(q, limit, &stats);
      const auto want = reference.Nearest(q, limit);
      ASSERT_EQ(got.has_value(), want.has_value()) << "limit " << limit;
      if (!want) continue;
      EXPECT_EQ(got->row, want->row);
      EXPECT_EQ(got->distance, want->distance);
    }
  }
  std::cout << EmbeddingMatrix::KernelName(matrix.kernel()) << ", " << matrix.rows()
            << " rows: " << static_cast<double>(stats.rescanned_rows) / (3.0 * queries.size())
            << " rows rescanned per search\n";
  const std::vector<bool> skip(owners, false);
  for (std::size_t first = 0; first + 4 <= queries.size(); first += 4) {
    const std::vector<Embedding> faces(queries.begin() + static_cast<std::ptrdiff_t>(first),
                                       queries.begin() + static_cast<std::ptrdiff_t>(first + 4));
    const std::vector<float> limits = {0.5f, 0.6f, 0.5f, 0.6f};
    const auto got = matrix.NearestPerOwner(faces, limits, skip);
    const auto want = reference.NearestPerOwner(faces, limits, skip);
    for (std::size_t f = 0; f < faces.size(); ++f) {
      ASSERT_EQ(got[f].size(), want[f].size());
      for (std::size_t i = 0; i < want[f].size(); ++i) {
        EXPECT_EQ(got[f][i].owner, want[f][i].owner);
        EXPECT_EQ(got[f][i].distance, want[f][i].distance);
      }
    }
  }
}

TEST(EmbeddingMatrixDlibValuesTest, RealDescriptorsAreWhatTheBoundAssumes) {
  ASSERT_EQ(RealFaces().size(), 55u * kViewsPerChip);
  float largest = 0.0f, min_norm = kInfinity, max_norm = 0.0f;
  for (const RealFace& face : RealFaces()) {
    float norm2 = 0.0f;
    for (float v : face.embedding) {
      largest = std::max(largest, std::fabs(v));
      norm2 += v * v;
    }
    min_norm = std::min(min_norm, std::sqrt(norm2));
    max_norm = std::max(max_norm, std::sqrt(norm2));
  }
  std::cout << "johns x 8 views: largest |value| " << largest << ", norms " << min_norm << "-"
            << max_norm << "\n";
  // embedding_scan.cc's estimate of the bound (~0.06) and dlib_shaped.h take
  // values within ~0.45 and norms ~1.45 (johns x 8: 0.42, 1.36-1.55); far
  // outside that the answers stay exact, only slower.
  EXPECT_LT(largest, 0.5f);
  EXPECT_GT(min_norm, 1.2f);
  EXPECT_LT(max_norm, 1.7f);
}

TEST_P(EmbeddingMatrixDlibTest, RealViewsGetTheFloatScansAnswers) {
  EmbeddingMatrix matrix(GetParam());
  ReferenceScan reference;
  const Split split = StoreChipsUpTo8(
      [&](const Embedding& e, std::size_t owner) {
        matrix.Append(e, owner);
        reference.Append(e, owner);
      },
      0);
  ExpectSameAnswers(matrix, reference, split.queries, split.owners);
  // A stored view is found at distance 0 (or an equal row before it).
  for (std::size_t r = 0; r < reference.rows(); r += 17) {
    const auto hit = matrix.Nearest(reference.row(r));
    ASSERT_TRUE(hit);
    EXPECT_EQ(hit->distance, 0.0f);
    EXPECT_LE(hit->row, r);
  }
}

TEST_P(EmbeddingMatrixDlibTest, RealViewsInACrowdGetTheFloatScansAnswers) {
  EmbeddingMatrix matrix(GetParam());
  ReferenceScan reference;
  const auto append = [&](const Embedding& e, std::size_t owner) {
    matrix.Append(e, owner);
    reference.Append(e, owner);
  };
  // 4,000 synthetic people x 5 before the real ones.
  constexpr std::uint32_t kCrowd = 4000;
  const testing::DlibShaped shape;
  for (std::uint32_t i = 0; i < kCrowd; ++i) {
    const Embedding centre = shape.Centre(i);
    for (std::uint32_t v = 0; v < 5; ++v) append(testing::DlibShaped::View(centre, i, v), i);
  }
  const Split split = StoreChipsUpTo8(append, kCrowd);
  ExpectSameAnswers(matrix, reference, split.queries, split.owners);
}

INSTANTIATE_TEST_SUITE_P(Kernels, EmbeddingMatrixDlibTest,
                         ::testing::Values(Kernel::kPortable, Kernel::kSsse3, Kernel::kAvx2,
                                           Kernel::kAvx512Vnni),
                         [](const ::testing::TestParamInfo<Kernel>& info) {
                           switch (info.param) {
                             case Kernel::kPortable:
                               return "Portable";
                             case Kernel::kSsse3:
                               return "Ssse3";
                             case Kernel::kAvx2:
                               return "Avx2";
                             case Kernel::kAvx512Vnni:
                               return "Avx512Vnni";
                             default:
                               return "FloatScan";
                           }
                         });

}  // namespace
}  // namespace pmf::face_gallery
