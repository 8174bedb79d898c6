#include "peers.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <system_error>
#include <thread>
#include <utility>

#include "absl/strings/str_cat.h"
#include "bench_stats.h"
#include "pmf/face/face_embedder.h"
#include "pmf/face/keypoint_face_detector.h"
#include "pmf/pose/letterbox.h"
#include "pmf/pose/movenet.h"
#include "pmf/pose/xnnpack_network.h"
#include "quiet_processes.h"

namespace pmf::bench {
namespace fs = std::filesystem;
namespace {

// Appends `runs` timings [ms] of one side to `ms`.
using Block = std::function<core::Status(int runs, std::vector<double>* ms)>;

// One pmf row against its peer row.
struct Contest {
  const char* pmf_row;
  const char* peer_row;
  const char* ratio;  // the ratio line's name for the pair: "pmf / <peer>, <what>"
  Block pmf, peer;
  std::vector<double> pmf_ms{}, peer_ms{};
};

// Untimed runs per side before the first round: a network's first runs
// allocate, fault in its packed weights and settle pmf's pool-or-caller choice
// (ort_pose.js warms onnxruntime up the same way before it says ready).
constexpr int kWarmUpRuns = 5;

// Rounds of [pmf block, peer block] per contest after a warm-up of both; who
// goes first alternates, so neither side always runs right after the other's
// warm caches or on the same moment of a neighbour's load. Every timed block
// starts once the threads of `quiet_pids` (the bench's own, the calling one
// aside, and the onnxruntime children) have stopped running
// (quiet_processes.h): neither side is timed beside the other's spinning
// leftovers. Adds the time waited [ms] to *waited_ms.
core::Status RunInterleaved(std::vector<Contest>& contests, int rounds, int runs,
                            const std::vector<pid_t>& quiet_pids, double* waited_ms) {
  for (Contest& contest : contests) {
    std::vector<double> discarded;
    PMF_RETURN_IF_ERROR(contest.pmf(kWarmUpRuns, &discarded));
    PMF_RETURN_IF_ERROR(contest.peer(kWarmUpRuns, &discarded));
  }
  auto timed = [&](const Block& block, std::vector<double>* ms) {
    *waited_ms += WaitUntilQuiet(quiet_pids);
    return block(runs, ms);
  };
  for (int round = 0; round < rounds; ++round) {
    for (Contest& contest : contests) {
      const bool pmf_first = round % 2 == 0;
      if (pmf_first) PMF_RETURN_IF_ERROR(timed(contest.pmf, &contest.pmf_ms));
      PMF_RETURN_IF_ERROR(timed(contest.peer, &contest.peer_ms));
      if (!pmf_first) PMF_RETURN_IF_ERROR(timed(contest.pmf, &contest.pmf_ms));
    }
  }
  return absl::OkStatus();
}

Block NetworkBlock(pose::HeadNetwork& network, const cv::Mat& letterboxed) {
  return [&network, &letterboxed](int runs, std::vector<double>* ms) -> core::Status {
    for (int run = 0; run < runs; ++run) {
      core::Status status;
      ms->push_back(Time([&] { status = network.Run(letterboxed).status(); }));
      PMF_RETURN_IF_ERROR(status);
    }
    return absl::OkStatus();
  };
}

Block OnnxruntimeBlock(OnnxruntimePose& peer) {
  return [&peer](int runs, std::vector<double>* ms) -> core::Status {
    PMF_ASSIGN_OR_RETURN(const std::vector<double> times, peer.Time(runs));
    ms->insert(ms->end(), times.begin(), times.end());
    return absl::OkStatus();
  };
}

Block DetectBlock(pose::MoveNetDetector& detector, const cv::Mat& frame) {
  return [&detector, &frame](int runs, std::vector<double>* ms) -> core::Status {
    for (int run = 0; run < runs; ++run) {
      core::Status status;
      ms->push_back(Time([&] { status = detector.Detect(frame).status(); }));
      PMF_RETURN_IF_ERROR(status);
    }
    return absl::OkStatus();
  };
}

// The peer's pose stage: what pmf does around its network (letterbox, the
// NCHW input onnxruntime takes, decoding onnxruntime's own heads) timed here,
// plus onnxruntime's network runs of the same block, summed run by run.
Block OnnxruntimeStageBlock(OnnxruntimePose& peer, const pose::HeadTensors& peer_heads,
                            const pose::MoveNetConfig& config, const cv::Mat& frame) {
  return [&peer, &peer_heads, &config, &frame](int runs, std::vector<double>* ms) -> core::Status {
    const cv::Size input_size(config.input_width, config.input_height);
    std::vector<double> around;
    volatile float sink = 0;  // keeps the unused input fill from being optimised away
    for (int run = 0; run < runs; ++run) {
      core::Status status;
      around.push_back(Time([&] {
        cv::Mat letterboxed;
        pose::LetterboxImage(frame, input_size, &letterboxed);
        const std::vector<float> input = NchwInput(letterboxed);
        sink = input[input.size() / 2];
        status = pose::DecodePeople(peer_heads, config.decoder, input_size.width, input_size.height)
                     .status();
      }));
      PMF_RETURN_IF_ERROR(status);
    }
    PMF_ASSIGN_OR_RETURN(const std::vector<double> network, peer.Time(runs));
    for (int run = 0; run < runs; ++run) ms->push_back(around[run] + network[run]);
    return absl::OkStatus();
  };
}

// One chip per call, as the face stage embeds a lone face; both sides walk
// the same chips in the same order.
Block EmbedBlock(face::FaceEmbedder& embedder, const std::vector<cv::Mat>& chips) {
  return [&embedder, &chips](int runs, std::vector<double>* ms) -> core::Status {
    for (int run = 0; run < runs; ++run) {
      const cv::Mat& chip = chips[static_cast<std::size_t>(run) % chips.size()];
      core::Status status;
      ms->push_back(Time([&] { status = embedder.EmbedChips({&chip, 1}).status(); }));
      PMF_RETURN_IF_ERROR(status);
    }
    return absl::OkStatus();
  };
}

// The aligned chips of every face the pose stage finds in `frames` (head
// keypoints -> box -> landmarks -> chip, as the face stage makes them).
std::vector<cv::Mat> FaceChips(pose::MoveNetDetector& detector, face::FaceEmbedder& embedder,
                               const std::vector<cv::Mat>& frames) {
  std::vector<cv::Mat> chips;
  for (const cv::Mat& frame : frames) {
    const auto people = detector.Detect(frame);
    if (!people.ok()) continue;
    for (const core::Person& person : *people) {
      const auto box = face::FaceBoxFromHead(person, 0.1f);
      if (!box) continue;
      const auto observation = embedder.Embed(frame, box->box);
      if (observation.ok()) chips.push_back(observation->chip);
    }
  }
  return chips;
}

// Largest |pmf - peer| over one head's values; infinity when the shapes differ.
double MaxDifference(const cv::Mat& pmf, const cv::Mat& peer) {
  if (pmf.size() != peer.size() || pmf.type() != peer.type()) {
    return std::numeric_limits<double>::infinity();
  }
  return cv::norm(pmf, peer, cv::NORM_INF);
}

struct HeadDifferences {
  double centre = 0, keypoint_heatmap = 0, all_heads = 0;
};

HeadDifferences CompareHeads(const pose::HeadTensors& pmf, const pose::HeadTensors& peer) {
  const std::pair<const cv::Mat*, const cv::Mat*> pairs[] = {
      {&pmf.centre, &peer.centre},
      {&pmf.keypoint_heatmap, &peer.keypoint_heatmap},
      {&pmf.keypoint_regress, &peer.keypoint_regress},
      {&pmf.keypoint_offset, &peer.keypoint_offset},
      {&pmf.box_scale, &peer.box_scale},
      {&pmf.box_offset, &peer.box_offset}};
  HeadDifferences differences;
  for (const auto& [a, b] : pairs) {
    differences.all_heads = std::max(differences.all_heads, MaxDifference(*a, *b));
  }
  differences.centre = MaxDifference(pmf.centre, peer.centre);
  differences.keypoint_heatmap = MaxDifference(pmf.keypoint_heatmap, peer.keypoint_heatmap);
  return differences;
}

// Largest descriptor distance between the two backends over the same chips.
core::StatusOr<double> MaxEmbeddingDistance(face::FaceEmbedder& pmf, face::FaceEmbedder& peer,
                                            const std::vector<cv::Mat>& chips) {
  PMF_ASSIGN_OR_RETURN(const std::vector<face::Embedding> a, pmf.EmbedChips(chips));
  PMF_ASSIGN_OR_RETURN(const std::vector<face::Embedding> b, peer.EmbedChips(chips));
  double largest = 0;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) {
    largest = std::max(largest, static_cast<double>(face::Distance(a[i], b[i])));
  }
  return largest;
}

std::string LoadAverage() {
  std::ifstream in("/proc/loadavg");
  double one = 0, five = 0, fifteen = 0;
  in >> one >> five >> fifteen;
  char text[64];
  std::snprintf(text, sizeof(text), "%.2f %.2f %.2f", one, five, fifteen);
  return text;
}

// XNNPACK's pool size when num_threads is 0 (nn::MakeXnnpackThreadpool).
int ResolvedThreads(int num_threads) {
  return num_threads > 0 ? num_threads
                         : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

void PrintContests(const std::vector<Contest>& contests) {
  std::printf("%s\n", FormatHeader().c_str());
  for (const Contest& contest : contests) {
    std::printf("%s\n", FormatRow(contest.pmf_row, Summarise(contest.pmf_ms)).c_str());
    std::printf("%s\n", FormatRow(contest.peer_row, Summarise(contest.peer_ms)).c_str());
  }
  for (const Contest& contest : contests) {
    std::printf("ratio %s (medians): %.2f\n", contest.ratio,
                Summarise(contest.pmf_ms).median / Summarise(contest.peer_ms).median);
  }
}

// pmf's pose network as `config` (the detector's resolved one) makes it, on
// `num_threads` threads: the one place the bench builds it, so a new
// network option (precision, ...) is passed here.
core::StatusOr<std::unique_ptr<pose::XnnpackNetwork>> PmfNetwork(const pose::MoveNetConfig& config,
                                                                 int num_threads) {
  pose::MoveNetConfig with_threads = config;
  with_threads.num_threads = num_threads;
  return pose::CreateXnnpackNetwork(with_threads);  // its precision (default fp32) included
}

// Everything the contests run on, built before the first timing.
struct Contenders {
  std::unique_ptr<pose::MoveNetDetector> detector;
  std::unique_ptr<pose::XnnpackNetwork> network, network_1_thread;
  std::unique_ptr<OnnxruntimePose> peer, peer_sleeping, peer_1_thread;
  std::unique_ptr<face::FaceEmbedder> embedder, dlib_embedder;
  cv::Mat letterboxed;
  pose::HeadTensors peer_heads;
  int threads = 0;  // pmf's default pose network threads, resolved
};

core::StatusOr<Contenders> MakeContenders(const PeersOptions& options, const cv::Mat& frame,
                                          const fs::path& scratch) {
  Contenders c;
  // The server's defaults: its pose config is MoveNetConfig{}, its face config
  // FaceEmbedderConfig{}.
  PMF_ASSIGN_OR_RETURN(c.detector, pose::MoveNetDetector::Create(pose::MoveNetConfig{}));
  const pose::MoveNetConfig& config = c.detector->config();
  const cv::Size input_size(config.input_width, config.input_height);
  pose::LetterboxImage(frame, input_size, &c.letterboxed);
  c.threads = ResolvedThreads(config.num_threads);
  PMF_ASSIGN_OR_RETURN(c.network, PmfNetwork(config, config.num_threads));
  PMF_ASSIGN_OR_RETURN(c.network_1_thread, PmfNetwork(config, 1));
  const std::vector<float> input = NchwInput(c.letterboxed);
  using Waiting = OnnxruntimePose::Waiting;
  PMF_ASSIGN_OR_RETURN(c.peer, OnnxruntimePose::Start(options.onnxruntime, input, input_size,
                                                      c.threads, Waiting::kSpin, scratch));
  PMF_ASSIGN_OR_RETURN(c.peer_sleeping,
                       OnnxruntimePose::Start(options.onnxruntime, input, input_size, c.threads,
                                              Waiting::kSleep, scratch));
  PMF_ASSIGN_OR_RETURN(
      c.peer_1_thread,
      OnnxruntimePose::Start(options.onnxruntime, input, input_size, 1, Waiting::kSpin, scratch));
  PMF_ASSIGN_OR_RETURN(c.peer_heads, c.peer->Heads());
  PMF_ASSIGN_OR_RETURN(c.embedder, face::FaceEmbedder::Create(face::FaceEmbedderConfig{}));
  face::FaceEmbedderConfig dlib;
  dlib.backend = face::EmbeddingBackend::kDlib;
  PMF_ASSIGN_OR_RETURN(c.dlib_embedder, face::FaceEmbedder::Create(dlib));
  return c;
}

std::vector<Contest> MakeContests(Contenders& c, const std::vector<cv::Mat>& chips,
                                  const cv::Mat& frame) {
  return {
      {kPeerRows[0], kPeerRows[1], "pmf / onnxruntime, pose network, default threads",
       NetworkBlock(*c.network, c.letterboxed), OnnxruntimeBlock(*c.peer)},
      {kPeerRows[2], kPeerRows[3],
       "pmf / onnxruntime threads sleeping, pose network, default threads",
       NetworkBlock(*c.network, c.letterboxed), OnnxruntimeBlock(*c.peer_sleeping)},
      {kPeerRows[4], kPeerRows[5], "pmf / onnxruntime, pose network, 1 thread",
       NetworkBlock(*c.network_1_thread, c.letterboxed), OnnxruntimeBlock(*c.peer_1_thread)},
      {kPeerRows[6], kPeerRows[7], "pmf / onnxruntime-based, pose stage",
       DetectBlock(*c.detector, frame),
       OnnxruntimeStageBlock(*c.peer, c.peer_heads, c.detector->config(), frame)},
      {kPeerRows[8], kPeerRows[9], "pmf / dlib, face embedding per chip",
       EmbedBlock(*c.embedder, chips), EmbedBlock(*c.dlib_embedder, chips)},
  };
}

// The same input through both pose networks, and the same chips through both
// face backends: how far apart their answers are.
core::Status PrintCorrectness(Contenders& c, const std::vector<cv::Mat>& chips) {
  const pose::MoveNetConfig& config = c.detector->config();
  PMF_ASSIGN_OR_RETURN(const pose::HeadTensors pmf_heads, c.network->Run(c.letterboxed));
  const HeadDifferences differences = CompareHeads(pmf_heads, c.peer_heads);
  std::printf(
      "correctness: max |pmf - onnxruntime| on the same input: centre heatmap %.2g, keypoint "
      "heatmaps %.2g, all six heads %.2g\n",
      differences.centre, differences.keypoint_heatmap, differences.all_heads);
  PMF_ASSIGN_OR_RETURN(
      const auto pmf_people,
      pose::DecodePeople(pmf_heads, config.decoder, config.input_width, config.input_height));
  PMF_ASSIGN_OR_RETURN(
      const auto peer_people,
      pose::DecodePeople(c.peer_heads, config.decoder, config.input_width, config.input_height));
  std::printf("correctness: people decoded from the heads: pmf %zu, onnxruntime %zu\n",
              pmf_people.size(), peer_people.size());
  PMF_ASSIGN_OR_RETURN(const double distance,
                       MaxEmbeddingDistance(*c.embedder, *c.dlib_embedder, chips));
  std::printf(
      "correctness: max face descriptor distance pmf default backend / dlib, %zu chips: %.2g "
      "(same person below %.2f)\n",
      chips.size(), distance, face::kSamePersonDistance);
  return absl::OkStatus();
}

core::Status RunContests(const PeersOptions& options, const std::vector<cv::Mat>& frames,
                         const std::string& first_frame_name, const fs::path& scratch) {
  const cv::Mat& frame = frames.front();
  PMF_ASSIGN_OR_RETURN(Contenders c, MakeContenders(options, frame, scratch));
  const std::vector<cv::Mat> chips = FaceChips(*c.detector, *c.embedder, frames);
  if (chips.empty()) return absl::NotFoundError("no face found in the benchmark photos");
  const std::string load_before = LoadAverage();
  const pose::MoveNetConfig& config = c.detector->config();
  std::printf(
      "peers: %d rounds x [pmf %d runs, peer %d runs] per pair, who goes first alternating; "
      "pose input %s as a 640x480 frame letterboxed to %dx%d; pmf default pose threads %d; "
      "onnxruntime %s (onnxruntime-node, CPU, Node.js); %zu face chips; OpenBLAS kernels %s\n",
      options.rounds, options.runs, options.runs, first_frame_name.c_str(), config.input_width,
      config.input_height, c.threads, c.peer->version().c_str(), chips.size(),
      options.blas_kernels.c_str());
  std::vector<Contest> contests = MakeContests(c, chips, frame);
  const std::vector<pid_t> quiet_pids = {::getpid(), c.peer->pid(), c.peer_sleeping->pid(),
                                         c.peer_1_thread->pid()};
  double waited_ms = 0;
  PMF_RETURN_IF_ERROR(
      RunInterleaved(contests, options.rounds, options.runs, quiet_pids, &waited_ms));
  PrintContests(contests);
  PMF_RETURN_IF_ERROR(PrintCorrectness(c, chips));
  std::printf(
      "quiet before each block: %.0f ms waited over %zu blocks until the bench's and "
      "onnxruntime's threads stopped running\n",
      waited_ms, 2 * contests.size() * static_cast<std::size_t>(options.rounds));
  std::printf("load average (1, 5, 15 min): before %s, after %s\n", load_before.c_str(),
              LoadAverage().c_str());
  return absl::OkStatus();
}

}  // namespace

int RunPeers(const PeersOptions& options, const std::vector<cv::Mat>& frames,
             const std::string& first_frame_name) {
  if (const core::Status paths = OnnxruntimePose::CheckPaths(options.onnxruntime); !paths.ok()) {
    std::fprintf(stderr, "pmf-bench --peers: %s\n", paths.ToString().c_str());
    return 2;
  }
  const fs::path scratch =
      fs::temp_directory_path() / ("pmf-bench-peers-" + std::to_string(::getpid()));
  std::error_code ignored;
  fs::create_directories(scratch, ignored);
  const core::Status status = RunContests(options, frames, first_frame_name, scratch);
  fs::remove_all(scratch, ignored);
  if (!status.ok()) {
    std::fprintf(stderr, "pmf-bench --peers: %s\n", status.ToString().c_str());
    return 1;
  }
  return 0;
}

}  // namespace pmf::bench
