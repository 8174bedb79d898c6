// pmf-bench: how fast is people management on this machine?
//
//   pmf-bench [--runs N] [--input WxH] [--threads N] [--backend xnnpack|opencv]
//
// Rows: the pose stage (letterbox + MoveNet + decoding) on Pepper-sized
// 640x480 frames made from the real test photos and on the full-size photos;
// the per-person stages (position, posture, gestures, clothing colours) per
// person found in those frames, against the 2 ms per person target; the
// second look at small people per frame, on opencv's vtest.avi (walkers
// 60-120 px tall); then a whole Analyze through a real pmf server on loopback
// (JPEG encode on the client side excluded; decode, pipeline, proto
// conversion and gRPC included). Needs scripts/setup (model and photos).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <grpcpp/grpcpp.h>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "bench_stats.h"
#include "person_stages.h"
#include "pmf/core/paths.h"
#include "pmf/pose/movenet.h"
#include "pmf/v1/people_service.grpc.pb.h"
#include "server/server.h"

namespace pmf::bench {
namespace {

struct Options {
  int runs = 20;  // timed passes over the photo set
  int input_width = 256;
  int input_height = 192;
  int threads = 0;  // pose network threads (MoveNetConfig::num_threads); 0 = its default
  pose::MoveNetConfig::Backend backend = pose::MoveNetConfig{}.backend;
};

struct Photo {
  std::string name;
  cv::Mat image;
};

const char* const kPhotoFiles[] = {"face-api/sample1.jpg", "face-api/sample2.jpg",
                                   "face-api/sample3.jpg", "face-api/sample4.jpg",
                                   "face-api/sample5.jpg", "face-api/sample6.jpg",
                                   "opencv/messi5.jpg",    "opencv/basketball1.png"};

bool ParseOptions(int argc, char** argv, Options* options) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--runs" && has_value) {
      options->runs = std::atoi(argv[++i]);
    } else if (arg == "--input" && has_value) {
      if (std::sscanf(argv[++i], "%dx%d", &options->input_width, &options->input_height) != 2) {
        return false;
      }
    } else if (arg == "--threads" && has_value) {
      options->threads = std::atoi(argv[++i]);
    } else if (arg == "--backend" && has_value) {
      const auto backend = pose::ParseBackend(argv[++i]);
      if (!backend.ok()) return false;
      options->backend = *backend;
    } else {
      return false;
    }
  }
  return options->runs > 0;
}

std::vector<Photo> LoadPhotos() {
  std::vector<Photo> photos;
  for (const char* file : kPhotoFiles) {
    const auto path = core::DataDir() / file;
    cv::Mat image = cv::imread(path.string(), cv::IMREAD_COLOR);
    if (image.empty()) {
      std::fprintf(stderr, "pmf-bench: missing %s; run scripts/setup\n", path.c_str());
      std::exit(2);
    }
    photos.push_back({file, image});
  }
  return photos;
}

// A 640x480 frame, as Pepper's head camera gives: centre crop to 4:3, resize.
std::vector<Photo> CameraFrames(const std::vector<Photo>& photos) {
  std::vector<Photo> frames;
  for (const Photo& photo : photos) {
    const int width = std::min(photo.image.cols, photo.image.rows * 4 / 3);
    const int height = width * 3 / 4;
    const cv::Rect crop((photo.image.cols - width) / 2, (photo.image.rows - height) / 2, width,
                        height);
    cv::Mat frame;
    cv::resize(photo.image(crop), frame, {640, 480}, 0, 0, cv::INTER_AREA);
    frames.push_back({photo.name, frame});
  }
  return frames;
}

// Every 50th frame of opencv's vtest.avi (768x576, people walking far away).
std::vector<cv::Mat> WalkerFrames() {
  std::vector<cv::Mat> frames;
  cv::VideoCapture video((core::DataDir() / "opencv/vtest.avi").string());
  cv::Mat frame;
  for (int i = 0; video.read(frame); ++i) {
    if (i % 50 == 0) frames.push_back(frame.clone());
  }
  return frames;
}

double MillisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

Summary TimePose(pose::MoveNetDetector& detector, const std::vector<Photo>& photos, int runs) {
  std::vector<double> samples;
  for (int run = 0; run < runs; ++run) {
    for (const Photo& photo : photos) {
      const auto start = std::chrono::steady_clock::now();
      const auto people = detector.Detect(photo.image);
      samples.push_back(MillisecondsSince(start));
      if (!people.ok()) {
        std::fprintf(stderr, "pmf-bench: %s: %s\n", photo.name.c_str(),
                     people.status().ToString().c_str());
        std::exit(1);
      }
    }
  }
  return Summarise(samples);
}

Summary TimeAnalyze(pmf::v1::PeopleManagement::Stub& stub, const std::vector<Photo>& frames,
                    int runs) {
  std::vector<std::string> jpegs;
  for (const Photo& frame : frames) {
    std::vector<unsigned char> bytes;
    cv::imencode(".jpg", frame.image, bytes, {cv::IMWRITE_JPEG_QUALITY, 90});
    jpegs.emplace_back(bytes.begin(), bytes.end());
  }
  std::vector<double> samples;
  for (int run = 0; run < runs; ++run) {
    for (const std::string& jpeg : jpegs) {
      pmf::v1::AnalyzeRequest request;
      request.set_image(jpeg);
      pmf::v1::AnalyzeResponse response;
      grpc::ClientContext context;
      const auto start = std::chrono::steady_clock::now();
      const grpc::Status status = stub.Analyze(&context, request, &response);
      samples.push_back(MillisecondsSince(start));
      if (!status.ok()) {
        std::fprintf(stderr, "pmf-bench: Analyze failed: %s\n", status.error_message().c_str());
        std::exit(1);
      }
    }
  }
  return Summarise(samples);
}

int Run(const Options& options) {
  const std::vector<Photo> photos = LoadPhotos();
  const std::vector<Photo> frames = CameraFrames(photos);

  pose::MoveNetConfig pose_config;
  pose_config.input_width = options.input_width;
  pose_config.input_height = options.input_height;
  pose_config.backend = options.backend;
  pose_config.num_threads = options.threads;
  auto detector = pose::MoveNetDetector::Create(pose_config);
  if (!detector.ok()) {
    std::fprintf(stderr, "pmf-bench: %s\n", detector.status().ToString().c_str());
    return 1;
  }
  const std::string backend(pose::BackendName(options.backend));
  const std::string threads = options.threads > 0 ? std::to_string(options.threads) : "default";
  std::printf(
      "pmf-bench: %u hardware threads, pose backend %s with %s threads (OpenCV %s: %d), "
      "pose input %dx%d, %d runs over %zu photos\n",
      std::thread::hardware_concurrency(), backend.c_str(), threads.c_str(), CV_VERSION,
      cv::getNumThreads(), options.input_width, options.input_height, options.runs, photos.size());
  TimePose(**detector, frames, 2);  // warm caches and the allocator
  const Summary pose_frames = TimePose(**detector, frames, options.runs);
  const Summary pose_photos = TimePose(**detector, photos, options.runs);
  std::vector<cv::Mat> frame_images;
  for (const Photo& frame : frames) frame_images.push_back(frame.image);
  const PersonStageCosts person = TimePersonStages(**detector, frame_images, options.runs);
  const std::vector<cv::Mat> walkers = WalkerFrames();
  int frames_with_small = 0;
  const Summary small_look =
      TimeSmallPeopleLook(**detector, walkers, std::max(1, options.runs / 4), &frames_with_small);
  detector->reset();

  server::ServerOptions server_options;
  server_options.listen_address = "127.0.0.1:0";
  server_options.data_dir = std::filesystem::temp_directory_path() / "pmf-bench-data";
  server_options.config.pipeline.pose = pose_config;
  auto server = server::Server::Start(server_options);
  if (!server.ok() || !(*server)->pipeline_status().ok()) {
    std::fprintf(stderr, "pmf-bench: server did not start: %s\n",
                 (server.ok() ? (*server)->pipeline_status() : server.status()).ToString().c_str());
    return 1;
  }
  auto channel = grpc::CreateChannel("127.0.0.1:" + std::to_string((*server)->port()),
                                     grpc::InsecureChannelCredentials());
  auto stub = pmf::v1::PeopleManagement::NewStub(channel);
  TimeAnalyze(*stub, frames, 1);
  const Summary analyze = TimeAnalyze(*stub, frames, options.runs);
  (*server)->Shutdown(std::chrono::milliseconds(500));

  std::printf("%s\n", FormatHeader().c_str());
  std::printf("%s\n", FormatRow("pose stage, 640x480 frames", pose_frames).c_str());
  std::printf("%s\n", FormatRow("pose stage, full-size photos (1920 px)", pose_photos).c_str());
  std::printf("%s\n", FormatRow("Analyze over loopback gRPC, 640x480 JPEG", analyze).c_str());
  std::printf("%s\n",
              FormatRow("second look at small people, per vtest frame", small_look).c_str());
  std::printf("per-person stages, %d people per run          median_us   p10_us   p90_us\n",
              person.people);
  for (const auto& [name, summary] :
       {std::pair{"position", person.position}, std::pair{"posture", person.posture},
        std::pair{"gestures", person.gestures},
        std::pair{"clothing (shirt + trousers)", person.clothing},
        std::pair{"all four", person.all}}) {
    std::printf("  %-44s %9.1f %8.1f %8.1f\n", name, 1000 * summary.median, 1000 * summary.p10,
                1000 * summary.p90);
  }
  std::printf("vtest frames with small people: %d/%zu\n", frames_with_small, walkers.size());
  std::printf("ratio per-person stages / 2 ms target (median): %.2f\n", person.all.median / 2.0);
  std::printf("ratio Analyze / pose stage (640x480 medians): %.2f\n",
              analyze.median / pose_frames.median);
  std::printf("frames per second at the Analyze median: %.1f\n", 1000.0 / analyze.median);
  return 0;
}

}  // namespace
}  // namespace pmf::bench

int main(int argc, char** argv) {
  pmf::bench::Options options;
  if (!pmf::bench::ParseOptions(argc, argv, &options)) {
    std::fprintf(stderr,
                 "usage: pmf-bench [--runs N] [--input WxH] [--threads N] "
                 "[--backend xnnpack|opencv]\n");
    return 2;
  }
  return pmf::bench::Run(options);
}
