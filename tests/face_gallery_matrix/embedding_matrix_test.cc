// EmbeddingMatrix: every kernel gives the float scan's answers (same row,
// same distance bits) on random rows, dlib-shaped clusters, ties and extreme
// values, and erasing or reassigning owners keeps rows, owners and answers
// in step.
#include "pmf/face_gallery/embedding_matrix.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <optional>
#include <random>
#include <vector>

#include "../face_gallery/test_faces.h"
#include "dlib_shaped.h"
#include "reference_scan.h"

namespace pmf::face_gallery {
namespace {

using Kernel = EmbeddingMatrix::Kernel;
using testing::AtDistance;
using testing::DlibShaped;
using testing::RandomEmbedding;

constexpr float kInfinity = std::numeric_limits<float>::infinity();
// The gallery's match_threshold and tracked_match_threshold defaults.
constexpr float kMatchThreshold = 0.5f;
constexpr float kTrackedThreshold = 0.6f;

// The matrix under test and the plain rows it must agree with.
struct Fixture {
  explicit Fixture(Kernel kernel) : matrix(kernel) {}
  void Append(const Embedding& e, std::size_t owner) {
    matrix.Append(e, owner);
    reference.Append(e, owner);
  }
  EmbeddingMatrix matrix;
  ReferenceScan reference;
};

class EmbeddingMatrixTest : public ::testing::TestWithParam<Kernel> {
 protected:
  void SetUp() override {
    if (!EmbeddingMatrix::Supported(GetParam())) {
      GTEST_SKIP() << "this CPU does not run the " << EmbeddingMatrix::KernelName(GetParam())
                   << " kernel";
    }
  }
};

// Same row and the same float, bit for bit (EXPECT_EQ on floats is exact).
void ExpectSameNearest(const EmbeddingMatrix& matrix, const ReferenceScan& reference,
                       const Embedding& q, float max_distance, const char* what) {
  const std::optional<EmbeddingMatrix::Hit> got = matrix.Nearest(q, max_distance);
  const std::optional<EmbeddingMatrix::Hit> want = reference.Nearest(q, max_distance);
  ASSERT_EQ(got.has_value(), want.has_value()) << what << ", limit " << max_distance;
  if (!want) return;
  EXPECT_EQ(got->row, want->row) << what;
  EXPECT_EQ(got->owner, want->owner) << what;
  EXPECT_EQ(got->distance, want->distance) << what;
}

void ExpectSamePerOwner(const EmbeddingMatrix& matrix, const ReferenceScan& reference,
                        const std::vector<Embedding>& faces, const std::vector<float>& limits,
                        const std::vector<bool>& skip) {
  const auto got = matrix.NearestPerOwner(faces, limits, skip);
  const auto want = reference.NearestPerOwner(faces, limits, skip);
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t f = 0; f < want.size(); ++f) {
    ASSERT_EQ(got[f].size(), want[f].size()) << "face " << f;
    for (std::size_t i = 0; i < want[f].size(); ++i) {
      EXPECT_EQ(got[f][i].owner, want[f][i].owner) << "face " << f;
      EXPECT_EQ(got[f][i].distance, want[f][i].distance) << "face " << f;
    }
  }
}

TEST(EmbeddingMatrixKernelTest, BestKernelRunsHere) {
  EXPECT_TRUE(EmbeddingMatrix::Supported(EmbeddingMatrix::BestKernel()));
  EXPECT_TRUE(EmbeddingMatrix::Supported(Kernel::kPortable));
  EXPECT_EQ(EmbeddingMatrix().kernel(), EmbeddingMatrix::BestKernel());
  std::cout << "best kernel here: " << EmbeddingMatrix::KernelName(EmbeddingMatrix::BestKernel())
            << "\n";
}

TEST_P(EmbeddingMatrixTest, EmptyMatrixFindsNothing) {
  const EmbeddingMatrix matrix(GetParam());
  EXPECT_FALSE(matrix.Nearest(RandomEmbedding(1)));
  const auto per_owner = matrix.NearestPerOwner(std::vector<Embedding>{RandomEmbedding(1)},
                                                std::vector<float>{kInfinity}, {});
  ASSERT_EQ(per_owner.size(), 1u);
  EXPECT_TRUE(per_owner[0].empty());
}

TEST_P(EmbeddingMatrixTest, NearestIsTheFloatScansOnRandomRows) {
  Fixture fixture(GetParam());
  // 1001 rows: the last block is partly padding.
  for (std::uint32_t r = 0; r < 1001; ++r) fixture.Append(RandomEmbedding(r), r / 3);
  for (std::uint32_t s = 0; s < 200; ++s) {
    // Views 0.1-0.6 from a stored row, and faces far from every row.
    const float moved = 0.1f + 0.5f * static_cast<float>(s % 11) / 10.0f;
    const Embedding q = s % 4 == 3 ? RandomEmbedding(50'000 + s)
                                   : AtDistance(RandomEmbedding(s * 5 % 1001), moved, s);
    for (float limit : {kInfinity, kMatchThreshold, kTrackedThreshold}) {
      ExpectSameNearest(fixture.matrix, fixture.reference, q, limit, "random rows");
    }
  }
}

TEST_P(EmbeddingMatrixTest, NearestAndPerOwnerAreTheFloatScansOnDlibShapedClusters) {
  Fixture fixture(GetParam());
  const DlibShaped shape;
  constexpr std::uint32_t kIdentities = 2000, kViews = 5;
  for (std::uint32_t i = 0; i < kIdentities; ++i) {
    for (std::uint32_t v = 0; v < kViews; ++v) fixture.Append(shape.View(i, v), i);
  }
  EmbeddingMatrix::SearchStats stats;
  std::size_t searches = 0;
  for (std::uint32_t s = 0; s < 300; ++s) {
    // A new view of a known person, or a stranger.
    const Embedding q = s % 3 == 2 ? shape.View(kIdentities + s, 0) : shape.View(s * 7, 100 + s);
    for (float limit : {kInfinity, kMatchThreshold}) {
      ExpectSameNearest(fixture.matrix, fixture.reference, q, limit, "dlib-shaped");
    }
    fixture.matrix.Nearest(q, kMatchThreshold, &stats);
    ++searches;
  }
  std::cout << "dlib-shaped, " << kIdentities * kViews
            << " rows, limit 0.5: " << static_cast<double>(stats.rescanned_rows) / searches
            << " rows rescanned in float per search\n";
  std::vector<Embedding> faces;
  for (std::uint32_t f = 0; f < 6; ++f) faces.push_back(shape.View(f * 31, 200 + f));
  faces.push_back(shape.View(kIdentities + 7, 0));
  std::vector<float> limits(faces.size(), kMatchThreshold);
  limits[1] = kTrackedThreshold;
  limits[6] = kInfinity;  // every owner, nearest row each
  std::vector<bool> skip(kIdentities, false);
  skip[31] = skip[5] = true;
  ExpectSamePerOwner(fixture.matrix, fixture.reference, faces, limits, skip);
}

TEST_P(EmbeddingMatrixTest, EqualRowsGiveTheLowestAndAStoredFaceIsAtZero) {
  Fixture fixture(GetParam());
  const Embedding a = RandomEmbedding(1);
  fixture.Append(RandomEmbedding(2), 0);
  fixture.Append(a, 1);
  fixture.Append(RandomEmbedding(3), 2);
  fixture.Append(a, 3);
  const auto hit = fixture.matrix.Nearest(a);
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->row, 1u);
  EXPECT_EQ(hit->owner, 1u);
  EXPECT_EQ(hit->distance, 0.0f);
  ExpectSameNearest(fixture.matrix, fixture.reference, AtDistance(a, 0.3f, 9), kInfinity,
                    "near two equal rows");
}

TEST_P(EmbeddingMatrixTest, ExtremeValuesGiveTheFloatScansAnswers) {
  Fixture fixture(GetParam());
  Embedding zero{};
  Embedding tiny{}, subnormal{}, huge{}, one_hot{};
  for (std::size_t k = 0; k < kEmbeddingSize; ++k) {
    tiny[k] = 1e-20f * static_cast<float>(k % 7);
    huge[k] = 1e17f * static_cast<float>(k % 5);
  }
  subnormal[3] = 1e-41f;
  one_hot[0] = 1.0f;
  const std::vector<Embedding> rows = {RandomEmbedding(1), zero, tiny, subnormal, huge, one_hot,
                                       RandomEmbedding(2)};
  for (std::size_t r = 0; r < rows.size(); ++r) fixture.Append(rows[r], r);
  Embedding nan = RandomEmbedding(3), inf = RandomEmbedding(4);
  nan[5] = std::numeric_limits<float>::quiet_NaN();
  inf[6] = kInfinity;
  std::vector<Embedding> faces = rows;
  faces.insert(faces.end(), {nan, inf, AtDistance(one_hot, 0.2f, 5), RandomEmbedding(6)});
  for (const Embedding& q : faces) {
    for (float limit : {kInfinity, kMatchThreshold}) {
      ExpectSameNearest(fixture.matrix, fixture.reference, q, limit, "extreme values");
    }
  }
  EXPECT_FALSE(fixture.matrix.Nearest(nan)) << "every distance of a NaN face is NaN";
  ExpectSamePerOwner(fixture.matrix, fixture.reference, faces,
                     std::vector<float>(faces.size(), kInfinity),
                     std::vector<bool>(rows.size(), false));
}

TEST_P(EmbeddingMatrixTest, ErasingOwnersCompactsRowsAndRenumbersOwners) {
  Fixture fixture(GetParam());
  constexpr std::size_t kOwners = 40;
  for (std::uint32_t r = 0; r < 150; ++r) fixture.Append(RandomEmbedding(r), r % kOwners);
  std::vector<bool> erased(kOwners, false);
  for (std::size_t o : {0u, 7u, 8u, 39u}) erased[o] = true;
  fixture.matrix.EraseOwners(erased);
  fixture.reference.EraseOwners(erased);
  ASSERT_EQ(fixture.matrix.rows(), fixture.reference.rows());
  // 150 rows over 40 owners: owners 0-29 have 4 rows, 30-39 have 3.
  EXPECT_EQ(fixture.matrix.rows(), 150u - 4 - 4 - 4 - 3);
  for (std::size_t r = 0; r < fixture.matrix.rows(); ++r) {
    EXPECT_EQ(fixture.matrix.owner(r), fixture.reference.owner(r)) << "row " << r;
    EXPECT_TRUE(std::equal(fixture.matrix.row(r), fixture.matrix.row(r) + kEmbeddingSize,
                           fixture.reference.row(r).begin()))
        << "row " << r;
  }
  // Row 9 (owner 9) is now row 6 (rows 0, 7, 8 went) and owner 6 (owners
  // 0, 7, 8 went).
  EXPECT_EQ(fixture.matrix.owner(6), 6u);
  for (std::uint32_t s = 0; s < 150; ++s) {
    ExpectSameNearest(fixture.matrix, fixture.reference, AtDistance(RandomEmbedding(s), 0.3f, s),
                      kMatchThreshold, "after erase");
    ExpectSameNearest(fixture.matrix, fixture.reference, RandomEmbedding(s), kInfinity,
                      "a stored row after erase");
  }
  // The first pass still sees the rows appended after the erase.
  fixture.Append(RandomEmbedding(1000), 36);
  const auto hit = fixture.matrix.Nearest(AtDistance(RandomEmbedding(1000), 0.2f, 3));
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->row, fixture.matrix.rows() - 1);
  // Erasing everyone leaves an empty matrix that finds nothing.
  fixture.matrix.EraseOwners(std::vector<bool>(kOwners, true));
  EXPECT_EQ(fixture.matrix.rows(), 0u);
  EXPECT_FALSE(fixture.matrix.Nearest(RandomEmbedding(1)));
}

TEST_P(EmbeddingMatrixTest, ErasingKeepsUnquantizedRowsFound) {
  Fixture fixture(GetParam());
  Embedding huge{};
  huge[0] = 1e20f;
  fixture.Append(RandomEmbedding(1), 0);
  fixture.Append(RandomEmbedding(2), 1);
  fixture.Append(huge, 2);
  fixture.Append(RandomEmbedding(3), 3);
  std::vector<bool> erased = {true, false, false, false};
  fixture.matrix.EraseOwners(erased);
  fixture.reference.EraseOwners(erased);
  Embedding near_huge = huge;
  near_huge[1] = 1.0f;
  ExpectSameNearest(fixture.matrix, fixture.reference, near_huge, kInfinity, "unquantized row");
  const auto hit = fixture.matrix.Nearest(near_huge);
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->row, 1u);
  EXPECT_EQ(hit->owner, 1u);  // owner 2 renumbered
}

TEST_P(EmbeddingMatrixTest, ReassignedRowsAnswerForTheirNewOwner) {
  Fixture fixture(GetParam());
  for (std::uint32_t r = 0; r < 20; ++r) fixture.Append(RandomEmbedding(r), r % 4);
  fixture.matrix.ReassignOwner(2, 0);
  fixture.reference.ReassignOwner(2, 0);
  for (std::size_t r = 0; r < 20; ++r) {
    EXPECT_EQ(fixture.matrix.owner(r), r % 4 == 2 ? 0u : r % 4) << "row " << r;
  }
  const auto hit = fixture.matrix.Nearest(AtDistance(RandomEmbedding(6), 0.2f, 1));
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->row, 6u);
  EXPECT_EQ(hit->owner, 0u);
  const std::vector<Embedding> faces = {AtDistance(RandomEmbedding(6), 0.2f, 1)};
  ExpectSamePerOwner(fixture.matrix, fixture.reference, faces, {kMatchThreshold},
                     std::vector<bool>(4, false));
}

INSTANTIATE_TEST_SUITE_P(Kernels, EmbeddingMatrixTest,
                         ::testing::Values(Kernel::kFloatScan, Kernel::kPortable, Kernel::kSsse3,
                                           Kernel::kAvx2, Kernel::kAvx512Vnni),
                         [](const ::testing::TestParamInfo<Kernel>& info) {
                           switch (info.param) {
                             case Kernel::kFloatScan:
                               return "FloatScan";
                             case Kernel::kPortable:
                               return "Portable";
                             case Kernel::kSsse3:
                               return "Ssse3";
                             case Kernel::kAvx2:
                               return "Avx2";
                             case Kernel::kAvx512Vnni:
                               return "Avx512Vnni";
                           }
                           return "Unknown";
                         });

}  // namespace
}  // namespace pmf::face_gallery
