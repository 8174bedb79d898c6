// Test helpers: the real pmf server in-process on 127.0.0.1:0, a real channel
// to it, and the hostile requests every server test sends.
#pragma once

#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <random>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "absl/strings/str_cat.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "pmf/v1/people_service.grpc.pb.h"
#include "server/server.h"

namespace pmf::server::testing {

// Small enough that the "oversized message" case stays cheap, large enough
// for the real test photos (face-api's samples are < 350 KB).
inline constexpr std::int64_t kTestMaxMessageBytes = 2 << 20;  // [byte]

// Owns its data dir: stopping (destruction, or assigning another server)
// shuts the server down first, since it holds the face gallery open, then
// deletes the dir, so no test leaves one behind, also when an ASSERT ends it.
struct InProcessServer {
  std::unique_ptr<Server> server;
  std::shared_ptr<grpc::Channel> channel;
  std::filesystem::path data_dir;

  InProcessServer() = default;
  InProcessServer(InProcessServer&& other) noexcept { *this = std::move(other); }
  InProcessServer& operator=(InProcessServer&& other) noexcept {
    Stop();
    server = std::move(other.server);
    channel = std::move(other.channel);
    data_dir = std::exchange(other.data_dir, {});
    return *this;
  }
  ~InProcessServer() { Stop(); }

  // Stops the server and hands its data dir to the caller, undeleted.
  std::filesystem::path ReleaseDataDir() {
    server.reset();
    return std::exchange(data_dir, {});
  }

  void Stop() {
    server.reset();
    if (data_dir.empty()) return;
    std::error_code ignored;
    std::filesystem::remove_all(data_dir, ignored);
    data_dir.clear();
  }

  std::unique_ptr<pmf::v1::PeopleManagement::Stub> People() const {
    return pmf::v1::PeopleManagement::NewStub(channel);
  }
  std::unique_ptr<grpc::health::v1::Health::Stub> Health() const {
    return grpc::health::v1::Health::NewStub(channel);
  }
};

inline std::filesystem::path FreshDataDir() {
  static std::atomic<int> counter{0};
  const auto dir =
      std::filesystem::path(::testing::TempDir()) /
      ("pmf-server-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
  std::filesystem::remove_all(dir);
  return dir;
}

// Starts the server (the data dir does not exist yet: the server creates it).
// With `data_dir` (a stopped server's, taken over with ReleaseDataDir) it
// restarts on what that server left.
// `make_face_embedder` as ServerOptions' (empty: dlib's ResNet).
inline core::StatusOr<InProcessServer> StartServer(
    ServerConfig config, std::filesystem::path data_dir = {},
    decltype(ServerOptions::make_face_embedder) make_face_embedder = {}) {
  InProcessServer running;
  running.data_dir = data_dir.empty() ? FreshDataDir() : std::move(data_dir);
  ServerOptions options;
  options.listen_address = "127.0.0.1:0";
  options.data_dir = running.data_dir;
  options.config = std::move(config);
  options.make_face_embedder = std::move(make_face_embedder);
  PMF_ASSIGN_OR_RETURN(running.server, Server::Start(options));
  grpc::ChannelArguments arguments;
  arguments.SetMaxReceiveMessageSize(-1);  // the client must not be the one refusing
  running.channel = grpc::CreateCustomChannel("127.0.0.1:" + std::to_string(running.server->port()),
                                              grpc::InsecureChannelCredentials(), arguments);
  return running;
}

// Room for face-api's 1920 px photos re-encoded as PNG, over the 2 MB test default.
inline constexpr std::int64_t kRealPhotoMaxMessageBytes = 8 << 20;  // [byte]

// The default config with room for the real photos.
inline ServerConfig RealPhotoConfig() {
  ServerConfig config;
  config.max_message_bytes = kRealPhotoMaxMessageBytes;
  config.image_limits.max_encoded_bytes = kRealPhotoMaxMessageBytes;
  return config;
}

// A server with the real models from the cache and `config` (room for the
// real photos by default); FAILED_PRECONDITION (with the pipeline's reason)
// when the pose stage did not load, so a real-model test fails at once
// instead of on every call.
inline core::StatusOr<InProcessServer> StartRealModelServer(
    std::filesystem::path data_dir = {}, ServerConfig config = RealPhotoConfig()) {
  PMF_ASSIGN_OR_RETURN(InProcessServer running,
                       StartServer(std::move(config), std::move(data_dir)));
  if (!running.server->pipeline_status().ok()) {
    return absl::FailedPreconditionError(
        absl::StrCat("pose pipeline not loaded: ", running.server->pipeline_status().message()));
  }
  return running;
}

inline grpc::Status Analyze(const InProcessServer& running, const pmf::v1::AnalyzeRequest& request,
                            pmf::v1::AnalyzeResponse* response) {
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
  return running.People()->Analyze(&context, request, response);
}

inline grpc::health::v1::HealthCheckResponse::ServingStatus HealthOf(const InProcessServer& running,
                                                                     const std::string& service,
                                                                     grpc::Status* status) {
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  grpc::health::v1::HealthCheckRequest request;
  request.set_service(service);
  grpc::health::v1::HealthCheckResponse response;
  *status = running.Health()->Check(&context, request, &response);
  return response.status();
}

// ---- Hostile inputs --------------------------------------------------------

inline std::string ToString(const std::vector<std::uint8_t>& bytes) {
  return std::string(bytes.begin(), bytes.end());
}

// A synthetic 640x480 JPEG with enough texture to span many entropy-coded bytes.
// A whole file's bytes; empty when it cannot be read (tests then say "run
// scripts/setup").
inline std::string ReadBytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

inline std::string JpegOf(const cv::Mat& image, int quality) {
  std::vector<std::uint8_t> bytes;
  cv::imencode(".jpg", image, bytes, {cv::IMWRITE_JPEG_QUALITY, quality});
  return ToString(bytes);
}

inline std::string SyntheticJpeg() {
  cv::Mat image(480, 640, CV_8UC3);
  cv::randu(image, cv::Scalar::all(0), cv::Scalar::all(255));
  std::vector<std::uint8_t> bytes;
  cv::imencode(".jpg", image, bytes);
  return ToString(bytes);
}

inline std::uint32_t Crc32(const std::string& data) {
  std::uint32_t crc = 0xFFFFFFFFu;
  for (unsigned char byte : data) {
    crc ^= byte;
    for (int bit = 0; bit < 8; ++bit) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

inline std::string BigEndian32(std::uint32_t value) {
  return {static_cast<char>(value >> 24), static_cast<char>(value >> 16),
          static_cast<char>(value >> 8), static_cast<char>(value)};
}

inline std::string PngChunk(const std::string& type, const std::string& data) {
  return BigEndian32(static_cast<std::uint32_t>(data.size())) + type + data +
         BigEndian32(Crc32(type + data));
}

// PNG signature, an 8-bit RGB IHDR of the given size, `idat` if any, IEND.
inline std::string HandBuiltPng(std::uint32_t width, std::uint32_t height,
                                const std::string& idat) {
  const std::string ihdr =
      BigEndian32(width) + BigEndian32(height) + std::string("\x08\x02\0\0\0", 5);
  std::string png = "\x89PNG\r\n\x1a\n";
  png += PngChunk("IHDR", ihdr);
  if (!idat.empty()) png += PngChunk("IDAT", idat);
  png += PngChunk("IEND", "");
  return png;
}

struct HostileCase {
  std::string name;
  pmf::v1::AnalyzeRequest request;
  grpc::StatusCode expected;
};

inline std::vector<HostileCase> HostileCases() {
  std::vector<HostileCase> cases;
  auto add = [&](std::string name, grpc::StatusCode expected, auto fill) {
    HostileCase c{std::move(name), {}, expected};
    fill(c.request);
    cases.push_back(std::move(c));
  };
  using Request = pmf::v1::AnalyzeRequest;
  add("empty image", grpc::StatusCode::INVALID_ARGUMENT, [](Request& r) { r.set_image(""); });
  add("truncated JPEG", grpc::StatusCode::INVALID_ARGUMENT, [](Request& r) {
    const std::string jpeg = SyntheticJpeg();
    r.set_image(jpeg.substr(0, jpeg.size() * 6 / 10));
  });
  add("JPEG cut inside its header", grpc::StatusCode::INVALID_ARGUMENT,
      [](Request& r) { r.set_image(SyntheticJpeg().substr(0, 40)); });
  add("random bytes", grpc::StatusCode::INVALID_ARGUMENT, [](Request& r) {
    std::mt19937 rng(/*seed=*/2024);
    std::string bytes(4096, '\0');
    for (char& b : bytes) b = static_cast<char>(rng());
    bytes[0] = 'x';  // not 0xFF / 0x89 by chance
    r.set_image(bytes);
  });
  add("GIF instead of JPEG/PNG", grpc::StatusCode::INVALID_ARGUMENT,
      [](Request& r) { r.set_image(std::string("GIF89a\x01\0\x01\0\0\0\0;", 13)); });
  add("PNG header claiming 200000x200000", grpc::StatusCode::RESOURCE_EXHAUSTED,
      [](Request& r) { r.set_image(HandBuiltPng(200000, 200000, "")); });
  add("1x1 PNG with corrupt data", grpc::StatusCode::INVALID_ARGUMENT,
      [](Request& r) { r.set_image(HandBuiltPng(1, 1, "\xde\xad\xbe\xef not zlib")); });
  add("raw with wrong byte count", grpc::StatusCode::INVALID_ARGUMENT, [](Request& r) {
    r.mutable_raw()->set_width(4);
    r.mutable_raw()->set_height(4);
    r.mutable_raw()->set_pixel_format(pmf::v1::PIXEL_FORMAT_RGB8);
    r.mutable_raw()->set_data(std::string(4 * 4 * 3 - 1, '\0'));
  });
  add("raw with zero width", grpc::StatusCode::INVALID_ARGUMENT, [](Request& r) {
    r.mutable_raw()->set_width(0);
    r.mutable_raw()->set_height(4);
    r.mutable_raw()->set_pixel_format(pmf::v1::PIXEL_FORMAT_GRAY8);
  });
  add("raw without pixel format", grpc::StatusCode::INVALID_ARGUMENT, [](Request& r) {
    r.mutable_raw()->set_width(1);
    r.mutable_raw()->set_height(1);
    r.mutable_raw()->set_data("abc");
  });
  add("raw of 100000x100000", grpc::StatusCode::RESOURCE_EXHAUSTED, [](Request& r) {
    r.mutable_raw()->set_width(100000);
    r.mutable_raw()->set_height(100000);
    r.mutable_raw()->set_pixel_format(pmf::v1::PIXEL_FORMAT_RGB8);
    r.mutable_raw()->set_data("abc");
  });
  add("neither image nor raw", grpc::StatusCode::INVALID_ARGUMENT,
      [](Request& r) { r.set_stream_id("cam0"); });
  add("unknown feature enum value", grpc::StatusCode::INVALID_ARGUMENT, [](Request& r) {
    r.set_image(SyntheticJpeg());
    r.add_features(pmf::v1::FEATURE_KEYPOINTS);
    r.add_features(static_cast<pmf::v1::Feature>(99));
  });
  add("FEATURE_UNSPECIFIED", grpc::StatusCode::INVALID_ARGUMENT, [](Request& r) {
    r.set_image(SyntheticJpeg());
    r.add_features(pmf::v1::FEATURE_UNSPECIFIED);
  });
  add("negative field of view", grpc::StatusCode::INVALID_ARGUMENT, [](Request& r) {
    r.set_image(SyntheticJpeg());
    r.mutable_camera()->set_horizontal_fov_deg(-10.0);
  });
  add("timestamp nanos out of range", grpc::StatusCode::INVALID_ARGUMENT, [](Request& r) {
    r.set_image(SyntheticJpeg());
    r.mutable_timestamp()->set_nanos(2'000'000'000);
  });
  add("message over max_message_bytes", grpc::StatusCode::RESOURCE_EXHAUSTED, [](Request& r) {
    r.set_image(std::string(static_cast<std::size_t>(kTestMaxMessageBytes) + 1024, '\xff'));
  });
  return cases;
}

// Sends every hostile case and checks its exact status code.
inline void ExpectHostileCodes(const InProcessServer& running) {
  for (const HostileCase& c : HostileCases()) {
    pmf::v1::AnalyzeResponse response;
    const grpc::Status status = Analyze(running, c.request, &response);
    EXPECT_EQ(status.error_code(), c.expected)
        << c.name << ": got " << status.error_code() << " \"" << status.error_message() << "\"";
    EXPECT_FALSE(status.error_message().empty()) << c.name << ": a status needs a message";
    EXPECT_EQ(response.people_size(), 0) << c.name;
  }
}

}  // namespace pmf::server::testing
