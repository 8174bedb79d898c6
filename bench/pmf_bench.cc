// pmf-bench: how fast is people management on this machine?
//
//   pmf-bench [--runs N] [--input WxH] [--threads N] [--backend xnnpack|opencv] [--faces-only]
//             [--far-people-only]
//             [--face-workers N] [--face-backend xnnpack|dlib] [--identify-only]
//             [--head-orientation-only]
//             [--serving [--stream-frames N] [--server-binary PATH] [--server-config FILE]
//              [--no-first-frames]]
//             [--threading-only [--stream-frames N]]
//             [--watched-only [--stream-frames N] [--server-config FILE]]
//             [--turn-memory [--turn-calls N] [--turn-frames N] [--server-binary PATH]
//              [--server-config FILE]]
//             [--fleet-gallery [--fleet-identities N] [--fleet-postgres URL] [--fleet-no-postgres]]
//             [--peers [--rounds N]]
//
// Rows: the pose stage (letterbox + MoveNet + decoding) on Pepper-sized
// 640x480 frames made from the real test photos and on the full-size photos;
// the per-person stages (position, posture, gestures, clothing colours) per
// person found in those frames, against the 2 ms per person target; the face
// stage per face (dlib ResNet embedding, and the whole keypoints-to-match path
// against a SQLite gallery of 1000 identities) against its 12 ms / 20 ms
// targets, and the HOG, CNN and Haar face detectors per 640x480 frame; one
// tracker Update with 20 observations against 200 live tracks (1 ms target);
// head orientation per face (one or two face mesh passes + the pose, 2 ms target;
// --head-orientation-only prints that row alone); the second look at small people per frame, on
// opencv's vtest.avi (walkers 60-120 px tall), and the far-people tiles per frame beside the
// whole-frame pass on the same frames (--far-people-only: those two rows alone); then a whole
// Analyze through a real pmf server on loopback (JPEG encode on the client side excluded; decode,
// pipeline, proto conversion and gRPC included). --serving runs the serving scenarios instead
// (serving.h: a pmf-server process, cold and warm Analyze, a 300-frame stream, 2 and 4 concurrent
// streams, start-up and memory, fast against full-recompute; --no-first-frames leaves out the
// first-frame rows and their minutes of idle waits; --watched-only runs its watched-stream rows
// alone, watched_stream.h). --turn-memory runs the
// CreateTargetModel memory scenario instead (turn_memory.h: three concurrent 200-frame 1080p turns
// against the stated bound, then the idle resident size). --fleet-gallery runs issue 22's fleet
// gallery rows instead (fleet_gallery.h: match time per face at 100,000 identities x 5
// embeddings against the plain float scan, start-up from PostgreSQL, learn throughput of two
// servers). --peers runs issue 23's rows against peers instead (peers.h: the pose network
// against onnxruntime, the pose stage around either network, the face embedding against dlib's
// own C++; --runs N per side per round, --rounds N rounds). Needs scripts/setup (model and
// photos; for --peers also onnxruntime-node and its model).
#include <dlfcn.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <tuple>
#include <utility>
#include <vector>

#include <grpcpp/grpcpp.h>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "bench_stats.h"
#include "face_stages.h"
#include "far_people_stage.h"
#include "frames.h"
#include "peers.h"
#include "person_stages.h"
#include "pmf/core/paths.h"
#include "pmf/pose/movenet.h"
#include "pmf/v1/people_service.grpc.pb.h"
#include "server/server.h"
#include "serving.h"
#include "social_stage.h"
#include "tracker_stage.h"
#include "turn_memory.h"
#if PMF_BENCH_IDENTIFY
#include "identify_stage.h"
#endif
#if PMF_BENCH_FLEET
#include "fleet_gallery.h"
#endif

namespace pmf::bench {
namespace {

// Gallery size the face stage is matched against (issue 4's target).
constexpr int kGalleryIdentities = 1000;

struct Options {
  int runs = 20;  // timed passes over the photo set
  int input_width = 256;
  int input_height = 192;
  int threads = 0;  // pose network threads (MoveNetConfig::num_threads); 0 = its default
  pose::MoveNetConfig::Backend backend = pose::MoveNetConfig{}.backend;
  bool faces_only = false;             // only the face stage rows (no detectors, no server)
  bool far_people_only = false;        // only the far-people pass against the whole-frame pass
  bool head_orientation_only = false;  // only the head orientation rows
  int face_workers = 0;                // FaceEmbedderConfig::workers; 0 = its default
  face::EmbeddingBackend face_backend = face::FaceEmbedderConfig{}.backend;
  bool identify_only = false;  // only the SIFT identification rows
  bool serving = false;        // only the serving scenarios (serving.h)
  bool turn_memory = false;    // only the CreateTargetModel memory scenario (turn_memory.h)
  TurnMemoryOptions turn_memory_options;
  bool fleet_gallery = false;  // only issue 22's fleet gallery rows (fleet_gallery.h)
#if PMF_BENCH_FLEET
  FleetGalleryOptions fleet_options;
#endif
  ServingOptions serving_options;
  bool peers = false;  // only issue 23's rows against peers (peers.h)
  PeersOptions peers_options;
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
    } else if (arg == "--face-workers" && has_value) {
      options->face_workers = std::atoi(argv[++i]);
    } else if (arg == "--face-backend" && has_value) {
      const auto backend = face::ParseEmbeddingBackend(argv[++i]);
      if (!backend.ok()) return false;
      options->face_backend = *backend;
    } else if (arg == "--serving") {
      options->serving = true;
    } else if (arg == "--threading-only") {
      options->serving = true;
      options->serving_options.threading_only = true;
    } else if (arg == "--watched-only") {
      options->serving = true;
      options->serving_options.watched_only = true;
    } else if (arg == "--no-first-frames") {
      options->serving_options.first_frames = false;
    } else if (arg == "--stream-frames" && has_value) {
      options->serving_options.stream_frames = std::atoi(argv[++i]);
    } else if (arg == "--server-config" && has_value) {
      options->serving_options.server_config = argv[++i];
      options->turn_memory_options.server_config = options->serving_options.server_config;
    } else if (arg == "--server-binary" && has_value) {
      options->serving_options.server_binary = argv[++i];
      options->turn_memory_options.server_binary = options->serving_options.server_binary;
    } else if (arg == "--turn-memory") {
      options->turn_memory = true;
    } else if (arg == "--turn-calls" && has_value) {
      options->turn_memory_options.calls = std::atoi(argv[++i]);
    } else if (arg == "--turn-frames" && has_value) {
      options->turn_memory_options.frames = std::atoi(argv[++i]);
#if PMF_BENCH_FLEET
    } else if (arg == "--fleet-gallery") {
      options->fleet_gallery = true;
    } else if (arg == "--fleet-identities" && has_value) {
      options->fleet_options.identities = std::atoi(argv[++i]);
    } else if (arg == "--fleet-postgres" && has_value) {
      options->fleet_options.postgres_url = argv[++i];
    } else if (arg == "--fleet-no-postgres") {
      options->fleet_options.skip_postgres = true;
#endif
    } else if (arg == "--peers") {
      options->peers = true;
    } else if (arg == "--rounds" && has_value) {
      options->peers_options.rounds = std::atoi(argv[++i]);
    } else if (arg == "--identify-only") {
      options->identify_only = true;
    } else if (arg == "--faces-only") {
      options->faces_only = true;
    } else if (arg == "--far-people-only") {
      options->far_people_only = true;
    } else if (arg == "--head-orientation-only") {
      options->head_orientation_only = true;
    } else if (arg == "--backend" && has_value) {
      const auto backend = pose::ParseBackend(argv[++i]);
      if (!backend.ok()) return false;
      options->backend = *backend;
    } else {
      return false;
    }
  }
  return options->runs > 0 && options->serving_options.stream_frames > 0 &&
         options->peers_options.rounds > 0;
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

// The photos as 640x480 camera frames.
std::vector<Photo> CameraFrames(const std::vector<Photo>& photos) {
  std::vector<Photo> frames;
  for (const Photo& photo : photos) frames.push_back({photo.name, CameraFrame(photo.image)});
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

// The far-people rows: the pass and the whole-frame pass it follows, per
// vtest frame, and their ratio (what the pass adds to the pose stage).
void PrintFarPeopleCosts(const FarPeopleCosts& costs) {
  std::printf("%s\n", FormatHeader().c_str());
  std::printf(
      "%s\n",
      FormatRow("whole-frame pose pass, per vtest frame (768x576)", costs.whole_frame).c_str());
  std::printf("%s\n", FormatRow("far-people pass (" + std::to_string(costs.tiles) +
                                    " tiles), per vtest frame",
                                costs.far_pass)
                          .c_str());
  std::printf("far-people pass: %d people added over %d vtest frames\n", costs.added, costs.frames);
  std::printf("ratio far-people pass / whole-frame pass (medians): %.2f\n",
              costs.far_pass.median / costs.whole_frame.median);
}

// The OpenBLAS kernels dlib's face network runs on ("Cooperlake", "Haswell",
// ...): they move the embedding by ~25 % (an AVX-512 EPYC: 11.0-11.2 ms a
// lone face with the Cooperlake kernels OpenBLAS detects, 13.7-14.2 ms with
// OPENBLAS_CORETYPE=Haswell, which the dev sandbox sets), so every run says
// which. "not OpenBLAS" with the reference BLAS (then expect ~140 ms).
std::string BlasKernels() {
  using CoreName = const char* (*)();
  const auto name = reinterpret_cast<CoreName>(::dlsym(RTLD_DEFAULT, "openblas_get_corename"));
  if (name == nullptr) return "not OpenBLAS";
  const char* forced = std::getenv("OPENBLAS_CORETYPE");
  return std::string(name()) +
         (forced != nullptr ? " (OPENBLAS_CORETYPE=" + std::string(forced) + ")" : " (detected)");
}

// Issue 21: head orientation per face, against its 2 ms target.
void PrintHeadOrientationCosts(const HeadOrientationCosts& costs) {
  std::printf("head orientation, %d faces of the 640x480 frames   median_ms   p10_ms   p90_ms\n",
              costs.faces);
  const auto row = [](const char* name, const Summary& summary) {
    std::printf("  %-44s %9.3f %8.3f %8.3f\n", name, summary.median, summary.p10, summary.p90);
  };
  row("per face as configured (1-2 x crop and mesh)", costs.per_face);
  row("per face, one mesh pass", costs.one_pass);
  row("per face on a stream (previous crop carried)", costs.on_stream);
  row("face mesh alone, XNNPACK (crop, network)", costs.mesh_xnnpack);
  row("face mesh alone, OpenCV dnn (same ONNX net)", costs.mesh_opencv);
  row("pose from the mesh and angles alone", costs.solve);
  row("network alone, XNNPACK on the caller thread", costs.network_caller);
  row("network alone, XNNPACK pool or caller", costs.network_pool);
  std::printf("ratio face mesh XNNPACK / OpenCV dnn (median): %.2f\n",
              costs.mesh_xnnpack.median / costs.mesh_opencv.median);
  std::printf("ratio head orientation per face / 2 ms target (median): %.2f\n",
              costs.per_face.median / 2.0);
  std::printf("mean face mesh passes per face as configured: %.2f, on a stream: %.2f\n",
              costs.mean_passes, costs.stream_passes);
  std::printf("mean per face as configured: %.3f ms\n", costs.per_face_mean_ms);
  std::printf("ratio as configured / one mesh pass (median): %.2f\n",
              costs.per_face.median / costs.one_pass.median);
}

int RunPeersOn(const Options& options, const std::vector<Photo>& frames) {
  PeersOptions peers = options.peers_options;
  peers.runs = options.runs;
  peers.blas_kernels = BlasKernels();
  std::vector<cv::Mat> images;
  for (const Photo& frame : frames) images.push_back(frame.image);
  return RunPeers(peers, images, frames.front().name);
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
  for (const Photo& frame : frames) jpegs.push_back(Jpeg(frame.image));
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

// The face stage rows and their ratios to issue 4's targets.
void PrintFaceCosts(const FaceStageCosts& costs, face::EmbeddingBackend backend) {
  std::printf(
      "face stage (%s), %d faces per run, gallery of %d identities  median_ms   p10_ms   p90_ms\n",
      std::string(face::EmbeddingBackendName(backend)).c_str(), costs.faces,
      costs.gallery_identities);
  for (const auto& [name, summary] :
       {std::pair{"embedding, one chip per call", costs.embed_single},
        std::pair{"embedding, batched, per chip", costs.embed_batched},
        std::pair{"box from head keypoints", costs.keypoint_box},
        std::pair{"landmarks + chip + embedding", costs.embed_observed},
        std::pair{"gallery match (Gallery::Find)", costs.gallery_find},
        std::pair{"whole face stage, one face at a time", costs.whole_stage},
        std::pair{"whole face stage, all faces of a frame", costs.whole_stage_per_frame}}) {
    std::printf("  %-44s %9.3f %8.3f %8.3f\n", name, summary.median, summary.p10, summary.p90);
  }
  std::printf("ratio embedding / 12 ms target (median): %.2f\n", costs.embed_single.median / 12.0);
  std::printf("ratio whole face stage / 20 ms target (median, one face at a time): %.2f\n",
              costs.whole_stage.median / 20.0);
  std::printf("ratio whole face stage per face of a frame / 20 ms target (median): %.2f\n",
              costs.whole_stage_per_frame.median / 20.0);
}

// SIFT target identification (issue 6: <= 20 ms per candidate per frame).
// Returns false when it cannot run.
bool PrintIdentifyCosts(int runs) {
#if PMF_BENCH_IDENTIFY
  const auto costs = TimeIdentifyStage(PMF_IDENTIFY_LABELS, core::DataDir(), runs);
  if (!costs.ok()) {
    std::fprintf(stderr, "pmf-bench: identify: %s\n", costs.status().ToString().c_str());
    return false;
  }
  std::printf("SIFT identification, %d appearances at 1.0-2.5 m, 640x480\n", costs->appearances);
  std::printf("%s\n", FormatHeader().c_str());
  for (const auto& [name, summary] :
       {std::pair{"identify, per candidate (target, memory)", costs->target},
        std::pair{"identify, per candidate (stranger)", costs->stranger},
        std::pair{"identify, SIFT on the candidate crop", costs->extract},
        std::pair{"identify, match one model image", costs->match},
        std::pair{"identify, build model (72-frame turn)", costs->build}}) {
    std::printf("%s\n", FormatRow(name, summary).c_str());
  }
  std::printf("ratio identify per candidate (stranger) / 20 ms target (median): %.2f\n",
              costs->stranger.median / 20.0);
  return true;
#else
  (void)runs;
  std::printf("SIFT identification rows need the test helpers (PMF_BUILD_TESTS=ON)\n");
  return true;
#endif
}

int Run(const Options& options) {
  if (options.identify_only) return PrintIdentifyCosts(1) ? 0 : 1;
  if (options.turn_memory) return RunTurnMemoryScenario(options.turn_memory_options);
#if PMF_BENCH_FLEET
  if (options.fleet_gallery) return RunFleetGallery(options.fleet_options);
#endif
  if (options.serving) {
    ServingOptions serving = options.serving_options;
    serving.runs = options.runs;
    return RunServingScenarios(serving);
  }
  const std::vector<Photo> photos = LoadPhotos();
  const std::vector<Photo> frames = CameraFrames(photos);
  if (options.peers) return RunPeersOn(options, frames);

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
      "pose input %dx%d, %d runs over %zu photos, OpenBLAS kernels %s\n",
      std::thread::hardware_concurrency(), backend.c_str(), threads.c_str(), CV_VERSION,
      cv::getNumThreads(), options.input_width, options.input_height, options.runs, photos.size(),
      BlasKernels().c_str());
  TimePose(**detector, frames, 2);  // warm caches and the allocator
  if (options.far_people_only) {
    PrintFarPeopleCosts(
        TimeFarPeople(**detector, WalkerFrames(), pose::FarPeopleConfig{}, options.runs));
    return 0;
  }
  std::vector<cv::Mat> frame_images;
  for (const Photo& frame : frames) frame_images.push_back(frame.image);
  const std::filesystem::path scratch = std::filesystem::temp_directory_path() / "pmf-bench-data";
  face::FaceEmbedderConfig embedder_config;
  embedder_config.workers = options.face_workers;
  embedder_config.backend = options.face_backend;
  auto embedder = face::FaceEmbedder::Create(embedder_config);
  if (!embedder.ok()) {
    std::fprintf(stderr, "pmf-bench: %s\n", embedder.status().ToString().c_str());
    return 1;
  }
  const auto head_orientation = TimeHeadOrientation(**detector, frame_images, options.runs);
  if (!head_orientation.ok()) {
    std::fprintf(stderr, "pmf-bench: head orientation: %s\n",
                 head_orientation.status().ToString().c_str());
    return 1;
  }
  if (options.head_orientation_only) {
    PrintHeadOrientationCosts(*head_orientation);
    return 0;
  }
  const auto face_costs = TimeFaceStages(**detector, **embedder, frame_images, options.runs,
                                         scratch / "gallery", kGalleryIdentities);
  if (!face_costs.ok()) {
    std::fprintf(stderr, "pmf-bench: %s\n", face_costs.status().ToString().c_str());
    return 1;
  }
  if (options.faces_only) {
    PrintFaceCosts(*face_costs, options.face_backend);
    return 0;
  }
  const Summary pose_frames = TimePose(**detector, frames, options.runs);
  const Summary pose_photos = TimePose(**detector, photos, options.runs);
  const PersonStageCosts person = TimePersonStages(**detector, frame_images, options.runs);
  const std::vector<cv::Mat> walkers = WalkerFrames();
  int frames_with_small = 0;
  const Summary small_look =
      TimeSmallPeopleLook(**detector, walkers, std::max(1, options.runs / 4), &frames_with_small);
  const FarPeopleCosts far_people =
      TimeFarPeople(**detector, walkers, pose::FarPeopleConfig{}, std::max(1, options.runs / 4));
  // Issue 5's target: one Update with 20 observations against 200 live tracks <= 1 ms.
  const Summary tracker_update =
      TimeTrackerUpdate(/*observations=*/20, /*live_tracks=*/200, options.runs * 10);
  const Summary social_events = TimeSocialEvents(/*people=*/20, options.runs * 10);
  // frame_images are CameraFrames: already 640x480.
  const std::vector<cv::Mat>& detector_frames = frame_images;
  std::vector<std::pair<std::string, Summary>> detector_rows;
  struct DetectorRow {
    const char* name;
    face::FaceDetectorConfig::Kind kind;
    int upsample;  // x2 steps before detection (1 = face_recognition's default)
    std::size_t frames;
    int runs;
  };
  const std::size_t all_frames = detector_frames.size();
  // The MMOD CNN takes seconds a frame on two cores: two frames, one run.
  for (const DetectorRow& row :
       {DetectorRow{"HOG", face::FaceDetectorConfig::Kind::kHog, 0, all_frames, options.runs},
        DetectorRow{"HOG", face::FaceDetectorConfig::Kind::kHog, 1, all_frames, options.runs},
        DetectorRow{"CNN (MMOD)", face::FaceDetectorConfig::Kind::kCnn, 0, 2, 1},
        DetectorRow{"CNN (MMOD)", face::FaceDetectorConfig::Kind::kCnn, 1, 2, 1},
        DetectorRow{"Haar", face::FaceDetectorConfig::Kind::kHaar, 0, all_frames, options.runs}}) {
    face::FaceDetectorConfig config;
    config.kind = row.kind;
    config.upsample = row.upsample;
    const std::vector<cv::Mat> frames(
        detector_frames.begin(),
        detector_frames.begin() + static_cast<std::ptrdiff_t>(std::min(row.frames, all_frames)));
    const auto summary = TimeFaceDetector(config, frames, row.runs);
    if (!summary.ok()) {
      std::fprintf(stderr, "pmf-bench: %s detector: %s\n", row.name,
                   summary.status().ToString().c_str());
      return 1;
    }
    std::string name = row.name;
    if (row.kind != face::FaceDetectorConfig::Kind::kHaar) {
      name += ", upsample " + std::to_string(row.upsample);
    }
    detector_rows.emplace_back(name + " (" + std::to_string(frames.size()) + " frames)", *summary);
  }
  detector->reset();

  server::ServerOptions server_options;
  server_options.listen_address = "127.0.0.1:0";
  server_options.data_dir = scratch / "server";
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
  std::printf(
      "%s\n",
      FormatRow("tracker Update, 20 observations x 200 live tracks", tracker_update).c_str());
  std::printf("per-person stages, %d people per run          median_us   p10_us   p90_us\n",
              person.people);
  for (const auto& [name, summary] :
       {std::pair{"position", person.position}, std::pair{"posture", person.posture},
        std::pair{"gestures", person.gestures},
        std::pair{"clothing (shirt + trousers)", person.clothing},
        std::pair{"social cues (height + attention)", person.social},
        std::pair{"all five", person.all}}) {
    std::printf("  %-44s %9.1f %8.1f %8.1f\n", name, 1000 * summary.median, 1000 * summary.p10,
                1000 * summary.p90);
  }
  std::printf("per tracked person, 20 tracks at 10 Hz            median_us   p10_us   p90_us\n");
  std::printf("  %-44s %9.1f %8.1f %8.1f\n", "social on a stream (zone, waving, attention)",
              1000 * social_events.median, 1000 * social_events.p10, 1000 * social_events.p90);
  PrintHeadOrientationCosts(*head_orientation);
  std::printf("vtest frames with small people: %d/%zu\n", frames_with_small, walkers.size());
  PrintFarPeopleCosts(far_people);
  PrintFaceCosts(*face_costs, options.face_backend);
  if (!PrintIdentifyCosts(1)) return 1;
  std::printf("face detectors, per 640x480 frame                  median_ms   p10_ms   p90_ms\n");
  for (const auto& [name, summary] : detector_rows) {
    std::printf("  %-44s %9.1f %8.1f %8.1f\n", name.c_str(), summary.median, summary.p10,
                summary.p90);
  }
  std::printf("ratio per-person stages / 2 ms target (median): %.2f\n", person.all.median / 2.0);
  std::printf("ratio tracker Update / 1 ms target (median): %.2f\n", tracker_update.median);
  // Issue 10: what the social cues add per person per frame, <= 0.5 ms (the
  // sum of two medians: an estimate of the median of the sum).
  std::printf("ratio social cues, frame + stream, per person / 0.5 ms target (median): %.4f\n",
              (person.social.median + social_events.median) / 0.5);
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
                 "[--backend xnnpack|opencv] [--faces-only] [--far-people-only] [--face-workers N] "
                 "[--face-backend xnnpack|dlib] [--identify-only] [--head-orientation-only]\n"
                 "                 [--serving [--stream-frames N] [--server-binary PATH] "
                 "[--server-config FILE] [--no-first-frames]]\n"
                 "                 [--threading-only [--stream-frames N] [--server-binary PATH]]\n"
                 "                 [--watched-only [--stream-frames N] [--server-binary PATH] "
                 "[--server-config FILE]]\n"
                 "                 [--turn-memory [--turn-calls N] [--turn-frames N] "
                 "[--server-binary PATH] [--server-config FILE]]\n"
                 "                 [--fleet-gallery [--fleet-identities N] [--fleet-postgres URL] "
                 "[--fleet-no-postgres]]\n"
                 "                 [--peers [--rounds N]]\n");
    return 2;
  }
  return pmf::bench::Run(options);
}
