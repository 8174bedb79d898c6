#include "pmf/face_gallery/embedding.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "test_faces.h"

namespace pmf::face_gallery {
namespace {

// float32 sums of 128 squares of values ~0.1: relative error ~1e-6.
constexpr float kTolerance = 1e-5f;

TEST(EmbeddingTest, DistanceIsEuclidean) {
  Embedding a{};
  Embedding b{};
  a[0] = 3.0f;
  b[127] = 4.0f;
  EXPECT_NEAR(Distance(a, b), /*3-4-5 triangle=*/5.0f, kTolerance);
  EXPECT_NEAR(Distance(b, a), 5.0f, kTolerance);
  EXPECT_EQ(Distance(a, a), 0.0f);
  EXPECT_NEAR(SquaredDistance(a.data(), b.data()), 25.0f, kTolerance);
}

TEST(EmbeddingTest, DistanceMatchesAScalarSum) {
  const Embedding a = testing::RandomEmbedding(/*seed=*/1);
  const Embedding b = testing::RandomEmbedding(/*seed=*/2);
  double sum = 0.0;
  for (std::size_t i = 0; i < kEmbeddingSize; ++i) sum += double{a[i] - b[i]} * (a[i] - b[i]);
  EXPECT_NEAR(Distance(a, b), std::sqrt(sum), kTolerance);
  EXPECT_NEAR(Distance(a, testing::AtDistance(a, /*distance=*/0.3f, /*seed=*/3)), 0.3f, kTolerance);
}

TEST(EmbeddingTest, CheckFiniteNamesTheBadValue) {
  Embedding e = testing::RandomEmbedding(/*seed=*/4);
  EXPECT_TRUE(CheckFinite(e).ok());
  e[17] = std::numeric_limits<float>::quiet_NaN();
  const core::Status nan = CheckFinite(e);
  EXPECT_EQ(nan.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(nan.message().find("value 17 is NaN"), std::string_view::npos) << nan;
  e[17] = 0.0f;
  e[3] = -std::numeric_limits<float>::infinity();
  const core::Status inf = CheckFinite(e);
  EXPECT_EQ(inf.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(inf.message().find("value 3 is infinite"), std::string_view::npos) << inf;
}

TEST(EmbeddingTest, EncodesFloat32LittleEndian) {
  Embedding e{};
  e[0] = 1.0f;   // 0x3f800000
  e[1] = -2.0f;  // 0xc0000000
  const std::string bytes = EncodeEmbedding(e);
  ASSERT_EQ(bytes.size(), kEncodedEmbeddingSize);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x00\x00\x80\x3f\x00\x00\x00\xc0", 8));
  EXPECT_EQ(bytes.substr(8), std::string(kEncodedEmbeddingSize - 8, '\0'));
}

TEST(EmbeddingTest, DecodeInvertsEncode) {
  const Embedding e = testing::RandomEmbedding(/*seed=*/5);
  const core::StatusOr<Embedding> decoded = DecodeEmbedding(EncodeEmbedding(e));
  ASSERT_TRUE(decoded.ok()) << decoded.status();
  EXPECT_EQ(*decoded, e);
}

TEST(EmbeddingTest, DecodeRejectsWrongSizeAndNaN) {
  EXPECT_EQ(DecodeEmbedding(std::string(511, '\0')).status().code(), absl::StatusCode::kDataLoss);
  EXPECT_EQ(DecodeEmbedding("").status().code(), absl::StatusCode::kDataLoss);
  Embedding e{};
  e[5] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(DecodeEmbedding(EncodeEmbedding(e)).status().code(), absl::StatusCode::kDataLoss);
}

}  // namespace
}  // namespace pmf::face_gallery
