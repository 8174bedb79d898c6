#include "server/server_config.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>
#include <set>

#include "pmf/config/config_fields.h"
#include "pmf/geometry/default_profile.h"

namespace pmf::server {
namespace {

using ::testing::HasSubstr;

TEST(ParseServerConfigTest, EmptyObjectKeepsTheDefaults) {
  const auto config = ParseServerConfig("{}");
  ASSERT_TRUE(config.ok()) << config.status();
  EXPECT_EQ(config->max_message_bytes, 32 << 20);
  EXPECT_EQ(config->image_limits.max_encoded_bytes, std::size_t{32} << 20);
  EXPECT_EQ(config->image_limits.max_pixels, core::ImageLimits{}.max_pixels);
  EXPECT_EQ(config->pipeline.pose.input_width, 256);
  EXPECT_EQ(config->pipeline.pose.input_height, 192);
  EXPECT_TRUE(config->pipeline.pose.model_path.empty());
}

TEST(ParseServerConfigTest, DefaultConfigIsValid) { EXPECT_TRUE(ServerConfig{}.Validate().ok()); }

TEST(ConfigKeysTest, NoKeyIsBoundTwice) {
  const std::vector<std::string> bound = BoundConfigKeys();
  const auto twice = std::adjacent_find(bound.begin(), bound.end());
  EXPECT_EQ(twice, bound.end()) << *twice << " is bound twice";
  EXPECT_GT(bound.size(), 150u);
}

// docs/configuration.md is the reference of the file: each key has a row
// there, written as `section.key`.
TEST(ConfigKeysTest, EveryBoundKeyIsDocumented) {
  std::ifstream in(PMF_CONFIGURATION_DOC);
  ASSERT_TRUE(in) << "cannot read " << PMF_CONFIGURATION_DOC;
  const std::string doc((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::string> undocumented;
  for (const std::string& key : BoundConfigKeys()) {
    if (doc.find("| `" + key + "` |") == std::string::npos) undocumented.push_back(key);
  }
  EXPECT_THAT(undocumented, ::testing::IsEmpty())
      << "keys without a row in " << PMF_CONFIGURATION_DOC;
}

// Changes the one member bound to `key`, to the attempt-th candidate value.
class OneKeyChanger final : public ConfigFieldVisitor {
 public:
  OneKeyChanger(std::string_view key, int attempt) : key_(key), attempt_(attempt) {}
  void Int(std::string_view key, int& v) override {
    if (key == key_) v = std::array{v + 1, v + 32, 2 * v + 1, v - 1, 1}[attempt_];
  }
  void Int64(std::string_view key, std::int64_t& v) override {
    if (key == key_) v = std::array<std::int64_t, 5>{v + 1, v - 1, 2 * v, 7, 1}[attempt_];
  }
  void Float(std::string_view key, float& v) override {
    if (key == key_)
      v = std::array{v * 1.1f + 0.01f, v * 0.9f, v - 0.01f, v + 1.0f, 0.5f}[attempt_];
  }
  void Double(std::string_view key, double& v) override {
    if (key == key_) v = std::array{v * 1.1 + 0.01, v * 0.9, v - 0.01, v + 1.0, 0.5}[attempt_];
  }
  void Bool(std::string_view key, bool& v) override {
    if (key == key_) v = !v;
  }
  void Text(std::string_view key, std::string& v) override {
    if (key == key_) v = "/tmp/pmf-changed-" + std::to_string(attempt_);
  }
  void Path(std::string_view key, std::filesystem::path& v) override {
    if (key == key_) v = "/tmp/pmf-changed-" + std::to_string(attempt_);
  }
  // camera.calibration_profiles, whose files must exist: not changed here
  // (ProfileFilesTest loads one).
  void Paths(std::string_view, std::map<std::string, std::filesystem::path>&) override {}
  void Doubles(std::string_view key, std::vector<double>& v) override {
    if (key == key_) v.push_back(v.empty() ? 1.0 : v.back() + 0.25 * (attempt_ + 1));
  }
  void Choice(std::string_view key, std::string& name,
              std::span<const std::string_view> names) override {
    if (key != key_) return;
    const auto at = std::find(names.begin(), names.end(), name) - names.begin();
    name = std::string(names[(at + 1 + attempt_) % names.size()]);
  }

 private:
  std::string_view key_;
  int attempt_;
};

TEST(PrintServerConfigTest, TheDefaultsRoundTrip) {
  const auto printed = PrintServerConfig(ServerConfig{});
  ASSERT_TRUE(printed.ok()) << printed.status();
  const auto parsed = ParseServerConfig(*printed);
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  EXPECT_EQ(PrintServerConfig(*parsed).value_or(""), *printed);
}

// Each key changed alone to a valid non-default value: the printed config
// shows the change and parses back to a config that prints the same.
TEST(PrintServerConfigTest, EveryKeyChangedAloneRoundTrips) {
  const std::string defaults = PrintServerConfig(ServerConfig{}).value();
  // Values that are valid only with another key set too (or, metrics.listen,
  // only as host:port: MetricsConfigTest round-trips both metrics keys).
  const std::set<std::string> need_company = {
      "camera.default_profile",      "access.tls_cert_file", "access.tls_key_file",
      "camera.calibration_profiles", "metrics.listen",       "metrics.port_file"};
  int checked = 0;
  for (const std::string& key : BoundConfigKeys()) {
    if (need_company.contains(key)) continue;
    std::optional<ServerConfig> changed;
    for (int attempt = 0; attempt < 5 && !changed; ++attempt) {
      ServerConfig config;
      OneKeyChanger changer(key, attempt);
      VisitConfigFields(changer, config);
      if (config.Validate().ok()) changed = config;
    }
    ASSERT_TRUE(changed.has_value()) << key << ": no valid non-default value tried";
    const std::string printed = PrintServerConfig(*changed).value();
    EXPECT_NE(printed, defaults) << key << " does not show in the printed config";
    const auto parsed = ParseServerConfig(printed);
    ASSERT_TRUE(parsed.ok()) << key << ": " << parsed.status();
    EXPECT_EQ(PrintServerConfig(*parsed).value(), printed) << key;
    ++checked;
  }
  EXPECT_EQ(checked, static_cast<int>(BoundConfigKeys().size() - need_company.size()));
}

TEST(ParseServerConfigTest, ABadValueIsNamedByKeyAndValue) {
  const auto config = ParseServerConfig(R"({"clothing": {"min_garment_share": 0}})");
  ASSERT_FALSE(config.ok());
  EXPECT_EQ(config.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(config.status().message()),
              ::testing::StartsWith("clothing.min_garment_share = 0: "));
}

TEST(ParseServerConfigTest, BothSidesOfAConflictAreNamed) {
  const auto config = ParseServerConfig(
      R"({"following": {"desired_distance_m": 1.0, "min_distance_m": 1.5, "max_linear_mps": 0.5}})");
  ASSERT_FALSE(config.ok());
  EXPECT_THAT(
      std::string(config.status().message()),
      ::testing::StartsWith("following.desired_distance_m = 1, following.min_distance_m = 1.5: "));
}

TEST(ParseServerConfigTest, AnUnknownChoiceListsTheChoices) {
  const auto config = ParseServerConfig(R"({"position": {"interpolation": "cubic"}})");
  ASSERT_FALSE(config.ok());
  EXPECT_EQ(config.status().message(),
            "position.interpolation is \"cubic\"; use inverse_length, length");
}

TEST(ParseServerConfigTest, AppliesEveryKey) {
  const auto config = ParseServerConfig(R"({
    "limits": {"max_message_bytes": 1048576, "max_pixels": 1000000, "max_side": 2000,
               "max_concurrent_analyses": 2},
    "pose": {
      "model_path": "/opt/models/movenet.onnx",
      "input_width": 320, "input_height": 256, "num_threads": 2,
      "decoder": {"min_center_score": 0.3, "keypoint_vote_threshold": 0.2,
                  "min_person_score": 0.25, "max_people": 12, "orphan_nose_score": 0}
    }
  })");
  ASSERT_TRUE(config.ok()) << config.status();
  EXPECT_EQ(config->max_message_bytes, 1048576);
  // The encoded-image cap follows the message cap.
  EXPECT_EQ(config->image_limits.max_encoded_bytes, 1048576u);
  EXPECT_EQ(config->image_limits.max_pixels, 1000000);
  EXPECT_EQ(config->image_limits.max_side, 2000);
  EXPECT_EQ(config->max_concurrent_analyses, 2);
  const pose::MoveNetConfig& pose = config->pipeline.pose;
  EXPECT_EQ(pose.model_path, "/opt/models/movenet.onnx");
  EXPECT_EQ(pose.input_width, 320);
  EXPECT_EQ(pose.input_height, 256);
  EXPECT_EQ(pose.num_threads, 2);
  EXPECT_FLOAT_EQ(pose.decoder.min_center_score, 0.3f);
  EXPECT_FLOAT_EQ(pose.decoder.keypoint_vote_threshold, 0.2f);
  EXPECT_FLOAT_EQ(pose.decoder.min_person_score, 0.25f);
  EXPECT_EQ(pose.decoder.max_people, 12);
  EXPECT_FLOAT_EQ(pose.decoder.orphan_nose_score, 0.0f);
}

TEST(ParseServerConfigTest, ChoosesThePoseBackend) {
  EXPECT_EQ(ParseServerConfig("{}")->pipeline.pose.backend, pose::MoveNetConfig::Backend::kXnnpack);
  const auto opencv = ParseServerConfig(R"({"pose": {"backend": "opencv"}})");
  ASSERT_TRUE(opencv.ok()) << opencv.status();
  EXPECT_EQ(opencv->pipeline.pose.backend, pose::MoveNetConfig::Backend::kOpenCvDnn);
  const auto xnnpack = ParseServerConfig(
      R"({"pose": {"backend": "xnnpack", "xnnpack_model_path": "/opt/models/movenet.xnn"}})");
  ASSERT_TRUE(xnnpack.ok()) << xnnpack.status();
  EXPECT_EQ(xnnpack->pipeline.pose.backend, pose::MoveNetConfig::Backend::kXnnpack);
  EXPECT_EQ(xnnpack->pipeline.pose.xnnpack_model_path, "/opt/models/movenet.xnn");
}

TEST(ParseServerConfigTest, ChoosesThePosePrecision) {
  EXPECT_EQ(ParseServerConfig("{}")->pipeline.pose.precision,
            pose::MoveNetConfig::Precision::kFp32);
  const auto int8 = ParseServerConfig(
      R"({"pose": {"precision": "int8", "value_ranges_path": "/opt/models/movenet.ranges"}})");
  ASSERT_TRUE(int8.ok()) << int8.status();
  EXPECT_EQ(int8->pipeline.pose.precision, pose::MoveNetConfig::Precision::kInt8);
  EXPECT_EQ(int8->pipeline.pose.value_ranges_path, "/opt/models/movenet.ranges");
  const auto fp16 = ParseServerConfig(R"({"pose": {"precision": "fp16"}})");
  EXPECT_EQ(fp16.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(fp16.status().message(), HasSubstr("fp16"));
}

TEST(ParseServerConfigTest, UnknownPoseBackendIsAnError) {
  const auto config = ParseServerConfig(R"({"pose": {"backend": "cuda"}})");
  EXPECT_EQ(config.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(config.status().message(), HasSubstr("cuda"));
  EXPECT_THAT(config.status().message(), HasSubstr("pose"));
}

TEST(ParseServerConfigTest, AcceptsLowerCamelCaseKeys) {
  const auto config = ParseServerConfig(R"({"limits": {"maxSide": 4096}})");
  ASSERT_TRUE(config.ok()) << config.status();
  EXPECT_EQ(config->image_limits.max_side, 4096);
}

// What --print-config wrote while the file was config.proto's JSON mapping
// (64-bit integers as strings) still reads.
TEST(ParseServerConfigTest, AcceptsIntegersAsNumbersOrStrings) {
  const auto config = ParseServerConfig(
      R"({"limits": {"max_pixels": "1000000", "max_side": "2000"},
          "reuse": {"face_recheck_ms": 500}})");
  ASSERT_TRUE(config.ok()) << config.status();
  EXPECT_EQ(config->image_limits.max_pixels, 1000000);
  EXPECT_EQ(config->image_limits.max_side, 2000);
  EXPECT_EQ(config->tracking.reuse.face_recheck_ms, 500);
}

TEST(ParseServerConfigTest, AKeyWrittenBothWaysIsAnError) {
  const auto config = ParseServerConfig(R"({"limits": {"max_side": 2000, "maxSide": 3000}})");
  EXPECT_EQ(config.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(config.status().message(), HasSubstr("limits.max_side is set twice"));
}

TEST(ParseServerConfigTest, AWrongTypeNamesTheKeyAndWhatItMustBe) {
  const auto config = ParseServerConfig(R"({"faces": {"auto_learn": 1}})");
  EXPECT_EQ(config.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(config.status().message(), "faces.auto_learn is 1; it must be true or false");
}

TEST(ParseServerConfigTest, UnknownTopLevelKeyIsAnError) {
  const auto config = ParseServerConfig(R"({"limit": {}})");
  EXPECT_EQ(config.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(config.status().message(), HasSubstr("limit"));
  EXPECT_THAT(config.status().message(), HasSubstr("docs/configuration.md"));
}

TEST(ParseServerConfigTest, UnknownNestedKeyIsAnError) {
  const auto config = ParseServerConfig(R"({"pose": {"input_widht": 320}})");
  EXPECT_EQ(config.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(config.status().message(), HasSubstr("input_widht"));
}

TEST(ParseServerConfigTest, BadValuesAreErrors) {
  const char* const bad[] = {
      R"({"pose": {"input_width": 100}})",                  // not a multiple of 32
      R"({"pose": {"num_threads": -1}})",                   // negative
      R"({"pose": {"decoder": {"min_center_score": 2}}})",  // above 1
      R"({"limits": {"max_message_bytes": 0}})",            // nothing fits
      R"({"limits": {"max_message_bytes": 4294967296}})",   // beyond gRPC's int
      R"({"limits": {"max_side": -5}})",
      R"({"limits": {"max_pixels": 0}})",
      R"({"limits": {"max_concurrent_analyses": 0}})",  // nothing could run
      R"({"limits": {"max_side": "big"}})",             // wrong type
      R"({"limits": {"max_message_bytes": -1}})",       // negative into uint64
      R"({"limits": )",                                 // malformed JSON
      "",                                               // empty file
  };
  for (const char* json : bad) {
    const auto config = ParseServerConfig(json);
    EXPECT_EQ(config.status().code(), absl::StatusCode::kInvalidArgument) << json;
  }
}

TEST(ParseServerConfigTest, BadValueMessageNamesTheSection) {
  const auto config = ParseServerConfig(R"({"pose": {"input_width": 100}})");
  EXPECT_THAT(config.status().message(), HasSubstr("pose"));
  EXPECT_THAT(config.status().message(), HasSubstr("100"));
}

TEST(ParseServerConfigTest, AppliesFacesAndTrackingKeys) {
  const auto config = ParseServerConfig(R"({
    "faces": {"detector": "hog", "match_threshold": 0.5, "auto_learn": false, "min_face_px": 30,
              "embedding_backend": "dlib"},
    "tracking": {"association": "hungarian", "face_weight": 0.45, "color_weight": 0.3,
                 "pose_weight": 0.25, "match_threshold": 0.3, "forget_after_s": 45,
                 "vip_forget_after_s": 900, "idle_stream_expiry_s": 120, "max_streams": 8}})");
  ASSERT_TRUE(config.ok()) << config.status();
  EXPECT_EQ(config->pipeline.face.detector.kind, face::FaceDetectorConfig::Kind::kHog);
  EXPECT_FLOAT_EQ(config->gallery.match_threshold, 0.5f);
  EXPECT_FALSE(config->gallery.auto_learn);
  EXPECT_FLOAT_EQ(config->pipeline.face.quality.min_face_px, 30.0f);
  EXPECT_EQ(config->pipeline.face.embedder.backend, face::EmbeddingBackend::kDlib);
  const tracking::TrackerConfig& tracker = config->tracking.tracker;
  EXPECT_EQ(tracker.association, tracking::TrackerConfig::Association::kHungarian);
  EXPECT_DOUBLE_EQ(tracker.face_weight, 0.45);
  EXPECT_DOUBLE_EQ(tracker.match_threshold, 0.3);
  EXPECT_DOUBLE_EQ(tracker.forget_none.th_t_s, 45.0);
  EXPECT_DOUBLE_EQ(tracker.forget_vip.th_t_s, 900.0);
  EXPECT_DOUBLE_EQ(config->tracking.idle_expiry_s, 120.0);
  EXPECT_EQ(config->tracking.max_streams, 8);
}

TEST(ParseServerConfigTest, AppliesSpeedKeys) {
  const auto config = ParseServerConfig(R"({
      "limits": {"max_concurrent_analyses": 3, "max_queued_analyses": 5, "max_queue_wait_ms": 250,
                 "max_people_per_frame": 12, "max_request_ms": 800},
      "faces": {"max_identities": 50},
      "pose": {"instances": 1, "second_look_crops_per_pass": 2},
      "reuse": {"face_recheck_ms": 500, "min_overlap": 0.6, "min_overlap_ratio": 3,
                "max_frame_gap_ms": 300, "max_carried_distance": 0.4}})");
  ASSERT_TRUE(config.ok()) << config.status();
  EXPECT_EQ(config->max_concurrent_analyses, 3);
  EXPECT_EQ(config->max_queued_analyses, 5);
  EXPECT_EQ(config->max_queue_wait_ms, 250);
  EXPECT_EQ(config->pipeline.max_people_per_frame, 12);
  EXPECT_EQ(config->max_request_ms, 800);
  EXPECT_EQ(config->gallery.max_identities, 50);
  EXPECT_EQ(config->pipeline.pose.instances, 1);
  EXPECT_EQ(config->pipeline.small_people.crops_per_pass, 2);
  const pipeline::ReuseConfig& reuse = config->tracking.reuse;
  EXPECT_EQ(reuse.face_recheck_ms, 500);
  EXPECT_DOUBLE_EQ(reuse.min_overlap, 0.6);
  EXPECT_DOUBLE_EQ(reuse.min_overlap_ratio, 3.0);
  EXPECT_EQ(reuse.max_frame_gap_ms, 300);
  EXPECT_FLOAT_EQ(reuse.max_carried_distance, 0.4f);
  for (const char* json :
       {R"({"reuse": {"face_recheck_ms": -1}})", R"({"reuse": {"min_overlap": 0}})",
        R"({"reuse": {"min_overlap_ratio": 0.5}})", R"({"pose": {"instances": -1}})",
        R"({"pose": {"second_look_crops_per_pass": 0}})",
        R"({"limits": {"max_queued_analyses": -1}})", R"({"limits": {"max_people_per_frame": -1}})",
        R"({"limits": {"max_request_ms": -1}})", R"({"faces": {"max_identities": 0}})"}) {
    const auto bad = ParseServerConfig(json);
    EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument) << json;
  }
}

TEST(ParseServerConfigTest, AppliesFollowingKeys) {
  const auto config = ParseServerConfig(R"({"following": {"model_images": 24, "min_features": 25,
      "threshold_fraction": 0.35, "representatives": 5, "desired_distance_m": 1.5,
      "max_linear_mps": 0.4, "max_linear_accel_mps2": 0.3, "max_angular_radps": 0.6,
      "max_angular_accel_radps2": 1.0, "predict_for_s": 2, "max_turn_frames": 100}})");
  ASSERT_TRUE(config.ok()) << config.status();
  EXPECT_EQ(config->following.model.model_images, 24);
  EXPECT_EQ(config->following.model.min_features, 25);
  EXPECT_DOUBLE_EQ(config->following.model.threshold_fraction, 0.35);
  EXPECT_EQ(config->following.model.representatives, 5);
  EXPECT_DOUBLE_EQ(config->following.follow.desired_distance_m, 1.5);
  EXPECT_DOUBLE_EQ(config->following.follow.max_linear_mps, 0.4);
  EXPECT_DOUBLE_EQ(config->following.follow.max_linear_accel_mps2, 0.3);
  EXPECT_DOUBLE_EQ(config->following.follow.max_angular_radps, 0.6);
  EXPECT_DOUBLE_EQ(config->following.follow.max_angular_accel_radps2, 1.0);
  EXPECT_DOUBLE_EQ(config->following.follow.predict_for_s, 2.0);
  EXPECT_EQ(config->following.max_turn_frames, 100);
  for (const char* json :
       {R"({"following": {"max_linear_mps": -1}})", R"({"following": {"model_images": 0}})",
        R"({"following": {"max_turn_frames": 0}})"}) {
    const auto bad = ParseServerConfig(json);
    EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument) << json;
    EXPECT_THAT(bad.status().message(), HasSubstr("following")) << json;
  }
}

TEST(ParseServerConfigTest, BadFacesAndTrackingValuesAreErrors) {
  for (const char* json :
       {R"({"faces": {"detector": "eyes"}})", R"({"faces": {"match_threshold": 0}})",
        R"({"faces": {"embedding_backend": "cuda"}})",
        R"({"tracking": {"association": "nearest"}})", R"({"tracking": {"face_weight": -1}})",
        R"({"tracking": {"match_threshold": 1.5}})", R"({"tracking": {"max_streams": 0}})",
        R"({"tracking": {"forget_after_s": 0}})"}) {
    const auto config = ParseServerConfig(json);
    EXPECT_EQ(config.status().code(), absl::StatusCode::kInvalidArgument) << json;
  }
}

TEST(LoadServerConfigTest, ReadsAFile) {
  const auto path = std::filesystem::path(::testing::TempDir()) / "pmf-good-config.json";
  std::ofstream(path) << R"({"limits": {"max_side": 1234}})";
  const auto config = LoadServerConfig(path);
  ASSERT_TRUE(config.ok()) << config.status();
  EXPECT_EQ(config->image_limits.max_side, 1234);
}

TEST(LoadServerConfigTest, ErrorsNameTheFile) {
  const auto path = std::filesystem::path(::testing::TempDir()) / "pmf-bad-config.json";
  std::ofstream(path) << R"({"nonsense": 1})";
  const auto config = LoadServerConfig(path);
  EXPECT_EQ(config.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(config.status().message(), HasSubstr(path.string()));
}

TEST(LoadServerConfigTest, MissingFileIsNotFound) {
  const auto config = LoadServerConfig("/nonexistent/pmf.json");
  EXPECT_EQ(config.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(config.status().message(), HasSubstr("/nonexistent/pmf.json"));
}

TEST(ParseServerConfigTest, AppliesCameraPostureClothingAndSecondLookKeys) {
  const auto config = ParseServerConfig(R"({
    "pose": {"second_look_max_people": 0},
    "camera": {"horizontal_fov_deg": 70},
    "posture": {"min_keypoint_score": 0.2, "min_score": 2, "min_margin": 1.5},
    "clothing": {"clusters": 4}
  })");
  ASSERT_TRUE(config.ok()) << config.status();
  EXPECT_EQ(config->pipeline.small_people.max_people, 0);
  EXPECT_DOUBLE_EQ(config->pipeline.horizontal_fov_deg, 70.0);
  EXPECT_FLOAT_EQ(config->pipeline.posture.min_keypoint_score, 0.2f);
  EXPECT_DOUBLE_EQ(config->pipeline.posture.min_score, 2.0);
  EXPECT_DOUBLE_EQ(config->pipeline.posture.min_margin, 1.5);
  EXPECT_EQ(config->pipeline.color.clusters, 4);
  EXPECT_TRUE(config->pipeline.profiles.empty());
}

TEST(ParseServerConfigTest, BadCameraAndClothingValuesAreErrors) {
  EXPECT_FALSE(ParseServerConfig(R"({"camera": {"horizontal_fov_deg": 180}})").ok());
  EXPECT_FALSE(ParseServerConfig(R"({"clothing": {"clusters": 0}})").ok());
  const auto unknown = ParseServerConfig(R"({"camera": {"default_profile": "nao"}})");
  ASSERT_FALSE(unknown.ok());
  EXPECT_THAT(std::string(unknown.status().message()), HasSubstr("nao"));
}

class ProfileFilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        std::filesystem::temp_directory_path() / ("pmf-config-test-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
    geometry::CameraModel camera;
    camera.image_width = 640;
    camera.image_height = 480;
    std::ofstream(dir_ / "pepper.txt")
        << geometry::SerializeProfile(geometry::DefaultProfile(camera));
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  void WriteConfig(const std::string& json) { std::ofstream(dir_ / "pmf.json") << json; }
  std::filesystem::path dir_;
};

TEST_F(ProfileFilesTest, ProfilesLoadRelativeToTheConfigFile) {
  WriteConfig(R"({"camera": {"calibration_profiles": {"pepper": "pepper.txt"},
                             "default_profile": "pepper"}})");
  const auto config = LoadServerConfig(dir_ / "pmf.json");
  ASSERT_TRUE(config.ok()) << config.status();
  ASSERT_TRUE(config->pipeline.profiles.contains("pepper"));
  EXPECT_EQ(config->pipeline.profiles.at("pepper").image_width(), 640);
  EXPECT_EQ(config->pipeline.default_profile, "pepper");
}

TEST_F(ProfileFilesTest, AMissingProfileFileIsAnErrorNamingIt) {
  WriteConfig(R"({"camera": {"calibration_profiles": {"nao": "nao.txt"}}})");
  const auto config = LoadServerConfig(dir_ / "pmf.json");
  ASSERT_FALSE(config.ok());
  EXPECT_EQ(config.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(config.status().message()), HasSubstr("nao"));
}

}  // namespace
}  // namespace pmf::server
