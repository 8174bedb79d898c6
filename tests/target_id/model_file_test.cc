// AppearanceModel::Save / Load: a round trip keeps every number and every
// identification result; damaged, truncated, foreign and other-version files
// are refused with a message naming the file; saving is atomic.
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "pmf/target_id/identifier.h"
#include "same_result.h"
#include "test_patterns.h"

namespace pmf::target_id {
namespace {

using synthetic::SmallModel;

// Offset of the uint32 format version: after the 8-byte magic.
constexpr std::size_t kVersionOffset = 8;
constexpr std::size_t kHeaderSize = 8 + 4 + 8 + 8;

class ModelFileTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { model_ = SmallModel(/*seed=*/1); }

  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("pmf_identify_model_file_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string ReadBytes(const std::filesystem::path& file) {
    std::ifstream in(file, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }
  void WriteBytes(const std::filesystem::path& file, const std::string& bytes) {
    std::ofstream(file, std::ios::binary | std::ios::trunc) << bytes;
  }
  std::filesystem::path Saved() {
    const std::filesystem::path file = dir_ / "target.pmfmodel";
    EXPECT_TRUE(model_->Save(file).ok());
    return file;
  }

  static std::shared_ptr<const AppearanceModel> model_;
  std::filesystem::path dir_;
};
std::shared_ptr<const AppearanceModel> ModelFileTest::model_;

void ExpectSameFeatures(const Features& a, const Features& b) {
  ASSERT_EQ(a.size(), b.size());
  for (int k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a.keypoints[k].pt, b.keypoints[k].pt);
    EXPECT_EQ(a.keypoints[k].size, b.keypoints[k].size);
    EXPECT_EQ(a.keypoints[k].angle, b.keypoints[k].angle);
    EXPECT_EQ(a.keypoints[k].octave, b.keypoints[k].octave);
  }
  EXPECT_EQ(cv::norm(a.descriptors, b.descriptors, cv::NORM_INF), 0.0);
}

TEST_F(ModelFileTest, RoundTripKeepsTheModel) {
  ASSERT_NE(model_, nullptr);
  AppearanceModel named = *model_;
  named.set_name("Ada's red jumper");
  const std::filesystem::path file = dir_ / "ada.pmfmodel";
  ASSERT_TRUE(named.Save(file).ok());
  auto loaded = AppearanceModel::Load(file);
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  EXPECT_EQ(loaded->name(), "Ada's red jumper");
  EXPECT_EQ(loaded->turn_frames(), model_->turn_frames());
  EXPECT_EQ(loaded->representatives(), model_->representatives());
  EXPECT_EQ(loaded->config().model_images, model_->config().model_images);
  EXPECT_EQ(loaded->config().threshold_distances_m, model_->config().threshold_distances_m);
  ASSERT_EQ(loaded->size(), model_->size());
  for (int i = 0; i < model_->size(); ++i) {
    EXPECT_EQ(loaded->image(i).turn_frame, model_->image(i).turn_frame);
    EXPECT_EQ(loaded->image(i).size, model_->image(i).size);
    ExpectSameFeatures(loaded->image(i).features, model_->image(i).features);
    for (double d = 0.5; d < 5.0; d += 0.1)
      EXPECT_EQ(loaded->Threshold(i, d), model_->Threshold(i, d));
  }
  // Nothing left behind but the file itself.
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir_), {}), 1);
}

TEST_F(ModelFileTest, LoadedModelIdentifiesExactlyLikeTheBuiltOne) {
  ASSERT_NE(model_, nullptr);
  auto loaded = AppearanceModel::Load(Saved());
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  Identifier built(model_);
  Identifier reloaded(std::make_shared<const AppearanceModel>(*std::move(loaded)));
  for (const auto& f : synthetic::PatternSequence(/*seed=*/1, /*distance_m=*/1.5, /*frames=*/12,
                                                  /*first_deg=*/5.0, /*noise_sigma=*/3.0,
                                                  /*noise_seed=*/9)) {
    const std::vector<Candidate> one = {{f.box, 1.5}};
    auto a = built.Identify(f.bgr, f.depth_m, one);
    auto b = reloaded.Identify(f.bgr, f.depth_m, one);
    ASSERT_TRUE(a.ok() && b.ok());
    testing::ExpectSameResult(*a, *b);
  }
}

TEST_F(ModelFileTest, SaveReplacesAnOlderFile) {
  ASSERT_NE(model_, nullptr);
  const std::filesystem::path file = dir_ / "target.pmfmodel";
  WriteBytes(file, "an older model");
  ASSERT_TRUE(model_->Save(file).ok());
  EXPECT_TRUE(AppearanceModel::Load(file).ok());
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir_), {}), 1);
}

TEST_F(ModelFileTest, SaveIntoMissingDirectoryFails) {
  ASSERT_NE(model_, nullptr);
  const core::Status status = model_->Save(dir_ / "no" / "such" / "dir" / "m.pmfmodel");
  EXPECT_FALSE(status.ok());
  EXPECT_NE(status.message().find("no/such/dir"), std::string::npos) << status;
}

TEST_F(ModelFileTest, DamagedBytesAreRefused) {
  ASSERT_NE(model_, nullptr);
  const std::filesystem::path file = Saved();
  const std::string good = ReadBytes(file);
  for (std::size_t at : {kHeaderSize + 3, good.size() / 2, good.size() - 1}) {
    std::string bad = good;
    bad[at] ^= 0x40;
    WriteBytes(file, bad);
    auto loaded = AppearanceModel::Load(file);
    EXPECT_EQ(loaded.status().code(), absl::StatusCode::kInvalidArgument) << "byte " << at;
    EXPECT_NE(loaded.status().message().find(file.string()), std::string::npos);
    EXPECT_NE(loaded.status().message().find("damaged"), std::string::npos) << loaded.status();
  }
}

TEST_F(ModelFileTest, TruncatedFileIsRefused) {
  ASSERT_NE(model_, nullptr);
  const std::filesystem::path file = Saved();
  const std::string good = ReadBytes(file);
  for (std::size_t size : {std::size_t{0}, std::size_t{5}, kHeaderSize, good.size() - 10}) {
    WriteBytes(file, good.substr(0, size));
    EXPECT_EQ(AppearanceModel::Load(file).status().code(), absl::StatusCode::kInvalidArgument)
        << size << " bytes";
  }
}

TEST_F(ModelFileTest, RoundTripKeepsTheClothingAndTheInputCap) {
  ASSERT_NE(model_, nullptr);
  AppearanceModel dressed = *model_;
  ClothingSignature clothing;
  clothing.shirt = {{cv::Vec3f(53.2f, 80.1f, 67.2f), 0.7f}, {cv::Vec3f(5.0f, 0.0f, 0.0f), 0.3f}};
  clothing.trousers = {{cv::Vec3f(30.0f, 10.0f, -40.0f), 1.0f}};
  dressed.set_clothing(clothing);
  const std::filesystem::path file = dir_ / "dressed.pmfmodel";
  ASSERT_TRUE(dressed.Save(file).ok());
  auto loaded = AppearanceModel::Load(file);
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  ASSERT_EQ(loaded->clothing().shirt.size(), 2u);
  ASSERT_EQ(loaded->clothing().trousers.size(), 1u);
  EXPECT_EQ(loaded->clothing().shirt[0].lab, clothing.shirt[0].lab);
  EXPECT_EQ(loaded->clothing().shirt[1].fraction, 0.3f);
  EXPECT_EQ(loaded->clothing().trousers[0].lab, clothing.trousers[0].lab);
  EXPECT_EQ(loaded->config().match.max_input_features, model_->config().match.max_input_features);
}

// A format-1 file (before issue 20) is the format-2 payload without its
// tail: the candidates' feature cap and the clothing. It still loads, with
// the default cap and no clothing (SIFT alone).
TEST_F(ModelFileTest, FormatOneFilesStillLoad) {
  ASSERT_NE(model_, nullptr);
  ASSERT_TRUE(model_->clothing().empty());
  std::string bytes = ReadBytes(Saved());
  // Tail of an unclothed model: int32 cap, uint32 0 shirt and trouser clusters.
  constexpr std::size_t kFormatTwoTail = 4 + 4 + 4;
  ASSERT_GT(bytes.size(), kHeaderSize + kFormatTwoTail);
  std::string payload = bytes.substr(kHeaderSize, bytes.size() - kHeaderSize - kFormatTwoTail);
  std::uint64_t checksum = 0xcbf29ce484222325ull;  // FNV-1a 64, as src/binary_io.h
  for (unsigned char c : payload) {
    checksum ^= c;
    checksum *= 0x100000001b3ull;
  }
  const std::uint32_t version = 1;
  const std::uint64_t size = payload.size();
  std::memcpy(&bytes[kVersionOffset], &version, sizeof(version));
  std::memcpy(&bytes[kVersionOffset + 4], &size, sizeof(size));
  std::memcpy(&bytes[kVersionOffset + 12], &checksum, sizeof(checksum));
  const std::filesystem::path file = dir_ / "format1.pmfmodel";
  WriteBytes(file, bytes.substr(0, kHeaderSize) + payload);
  auto loaded = AppearanceModel::Load(file);
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  EXPECT_EQ(loaded->size(), model_->size());
  EXPECT_TRUE(loaded->clothing().empty());
  EXPECT_EQ(loaded->config().match.max_input_features, MatchConfig{}.max_input_features);
}

TEST_F(ModelFileTest, OtherVersionIsFailedPrecondition) {
  ASSERT_NE(model_, nullptr);
  const std::filesystem::path file = Saved();
  std::string bytes = ReadBytes(file);
  const std::uint32_t version = 3;  // this build writes 2 and reads 1-2
  std::memcpy(&bytes[kVersionOffset], &version, sizeof(version));
  WriteBytes(file, bytes);
  auto loaded = AppearanceModel::Load(file);
  EXPECT_EQ(loaded.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(loaded.status().message().find("version 3"), std::string::npos) << loaded.status();
  EXPECT_NE(loaded.status().message().find(file.string()), std::string::npos);
}

TEST_F(ModelFileTest, ForeignAndMissingFiles) {
  const std::filesystem::path text = dir_ / "notes.txt";
  WriteBytes(text, "just some text that is long enough to hold a header");
  auto loaded = AppearanceModel::Load(text);
  EXPECT_EQ(loaded.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(loaded.status().message().find("not a pmf appearance model"), std::string::npos);
  EXPECT_EQ(AppearanceModel::Load(dir_ / "missing.pmfmodel").status().code(),
            absl::StatusCode::kNotFound);
}

}  // namespace
}  // namespace pmf::target_id
