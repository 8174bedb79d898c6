#include "peers_onnxruntime.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <system_error>
#include <utility>

#include "absl/strings/str_cat.h"
#include "pmf/core/paths.h"

namespace pmf::bench {
namespace fs = std::filesystem;
namespace {

// onnxruntime-node's outputs are at stride 4 of the input, like pmf's heads.
constexpr int kHeadStride = 4;

core::Status WriteFloats(const fs::path& file, const std::vector<float>& values) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(values.data()),
            static_cast<std::streamsize>(values.size() * sizeof(float)));
  if (!out) return absl::InternalError(absl::StrCat("could not write ", file.string()));
  return absl::OkStatus();
}

// One head written by ort_pose.js: float32 NCHW [1, C, rows, cols] as a
// C x (rows * cols) mat.
core::StatusOr<cv::Mat> ReadHead(const fs::path& file, int rows, int cols) {
  std::error_code error;
  const auto bytes = fs::file_size(file, error);
  const std::size_t plane = static_cast<std::size_t>(rows) * cols * sizeof(float);
  if (error || bytes == 0 || bytes % plane != 0) {
    return absl::InternalError(absl::StrCat("onnxruntime output ", file.string(),
                                            " is missing or not a multiple of ", rows, "x", cols));
  }
  cv::Mat head(static_cast<int>(bytes / plane), rows * cols, CV_32F);
  std::ifstream in(file, std::ios::binary);
  in.read(reinterpret_cast<char*>(head.data), static_cast<std::streamsize>(bytes));
  if (!in) return absl::InternalError(absl::StrCat("could not read ", file.string()));
  return head;
}

// Runs `paths`' script under Node with its stdin and stdout on pipes; its
// stderr stays the bench's, so onnxruntime's own errors show.
pid_t SpawnNode(const OnnxruntimePose::Paths& paths, const std::vector<std::string>& script_args,
                int* to_child, int* from_child) {
  int down[2], up[2];
  if (::pipe(down) != 0) return -1;
  if (::pipe(up) != 0) {
    ::close(down[0]);
    ::close(down[1]);
    return -1;
  }
  std::vector<std::string> args = {paths.node.string(), paths.script.string()};
  args.insert(args.end(), script_args.begin(), script_args.end());
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(down[0], STDIN_FILENO);
    ::dup2(up[1], STDOUT_FILENO);
    for (const int fd : {down[0], down[1], up[0], up[1]}) ::close(fd);
    std::vector<char*> argv;
    for (std::string& arg : args) argv.push_back(arg.data());
    argv.push_back(nullptr);
    ::execv(args[0].c_str(), argv.data());
    ::_exit(127);
  }
  ::close(down[0]);
  ::close(up[1]);
  *to_child = down[1];
  *from_child = up[0];
  return pid;
}

}  // namespace

std::vector<float> NchwInput(const cv::Mat& letterboxed_bgr) {
  const int plane = letterboxed_bgr.rows * letterboxed_bgr.cols;
  std::vector<float> nchw(static_cast<std::size_t>(3 * plane));
  for (int y = 0, i = 0; y < letterboxed_bgr.rows; ++y) {
    const uchar* pixel = letterboxed_bgr.ptr<uchar>(y);
    for (int x = 0; x < letterboxed_bgr.cols; ++x, ++i, pixel += 3) {
      for (int c = 0; c < 3; ++c) {  // RGB planes from BGR pixels
        nchw[static_cast<std::size_t>(c * plane + i)] =
            static_cast<float>(pixel[2 - c] * pose::kInputScale + pose::kInputOffset);
      }
    }
  }
  return nchw;
}

OnnxruntimePose::Paths OnnxruntimePose::DefaultPaths() {
  return {"/usr/bin/node", PMF_BENCH_ORT_SCRIPT,
          core::CacheDir() / "onnxruntime-node/node_modules/onnxruntime-node",
          core::ModelsDir() / "movenet_multipose_lightning.onnxruntime.onnx"};
}

core::Status OnnxruntimePose::CheckPaths(const Paths& paths) {
  for (const auto& [what, path] :
       {std::pair{"Node.js", paths.node}, std::pair{"the peer script", paths.script},
        std::pair{"onnxruntime-node", paths.module},
        std::pair{"the onnxruntime pose model", paths.model}}) {
    if (!fs::exists(path)) {
      return absl::FailedPreconditionError(
          absl::StrCat(what, " is missing at ", path.string(),
                       "; run scripts/setup (it installs onnxruntime-node into the cache and "
                       "writes the model with scripts/onnx_clip_as_inputs.py)"));
    }
  }
  return absl::OkStatus();
}

core::StatusOr<std::unique_ptr<OnnxruntimePose>> OnnxruntimePose::Start(
    const Paths& paths, const std::vector<float>& input_nchw, cv::Size size, int threads,
    Waiting waiting, const fs::path& scratch_dir) {
  PMF_RETURN_IF_ERROR(CheckPaths(paths));
  const std::string spin = waiting == Waiting::kSpin ? "1" : "0";
  const fs::path out_dir = scratch_dir / ("onnxruntime-" + std::to_string(threads) + "-" + spin);
  std::error_code error;
  fs::create_directories(out_dir, error);
  const fs::path input = scratch_dir / "input.f32";
  PMF_RETURN_IF_ERROR(WriteFloats(input, input_nchw));
  // A child that dies must come back as an error on the next write, not as SIGPIPE.
  ::signal(SIGPIPE, SIG_IGN);
  int to_child = -1, from_child = -1;
  const pid_t pid = SpawnNode(
      paths,
      {paths.module.string(), paths.model.string(), input.string(), std::to_string(size.height),
       std::to_string(size.width), std::to_string(threads), spin, out_dir.string()},
      &to_child, &from_child);
  if (pid < 0) return absl::InternalError("could not start Node.js for onnxruntime");
  auto peer = std::unique_ptr<OnnxruntimePose>(
      new OnnxruntimePose(pid, ::fdopen(to_child, "w"), ::fdopen(from_child, "r"), size, out_dir));
  PMF_RETURN_IF_ERROR(peer->WaitUntilReady());
  return peer;
}

OnnxruntimePose::~OnnxruntimePose() {
  std::fputs("quit\n", to_child_);
  std::fclose(to_child_);  // end of stdin also stops it
  std::fclose(from_child_);
  int status = 0;
  ::waitpid(pid_, &status, 0);
}

core::StatusOr<std::string> OnnxruntimePose::ReadLine() {
  char* line = nullptr;
  std::size_t capacity = 0;
  const ssize_t length = ::getline(&line, &capacity, from_child_);
  std::string text = length > 0 ? std::string(line, static_cast<std::size_t>(length)) : "";
  std::free(line);
  if (length <= 0) {
    return absl::InternalError("onnxruntime (ort_pose.js) stopped; its error is above");
  }
  if (text.back() == '\n') text.pop_back();
  return text;
}

// "ready <version> <output names>" once the session has loaded and warmed up.
core::Status OnnxruntimePose::WaitUntilReady() {
  PMF_ASSIGN_OR_RETURN(const std::string line, ReadLine());
  std::istringstream words(line);
  std::string ready;
  words >> ready >> version_;
  if (ready != "ready" || version_.empty()) {
    return absl::InternalError("onnxruntime (ort_pose.js) said \"" + line + "\", not ready");
  }
  return absl::OkStatus();
}

core::StatusOr<std::vector<double>> OnnxruntimePose::Time(int runs) {
  if (std::fprintf(to_child_, "run %d\n", runs) < 0 || std::fflush(to_child_) != 0) {
    return absl::InternalError("onnxruntime (ort_pose.js) no longer reads its input");
  }
  PMF_ASSIGN_OR_RETURN(const std::string line, ReadLine());
  std::istringstream words(line);
  std::string tag;
  words >> tag;
  std::vector<double> times;
  for (double ms = 0; words >> ms;) times.push_back(ms);
  if (tag != "ms" || static_cast<int>(times.size()) != runs) {
    return absl::InternalError("onnxruntime (ort_pose.js) answered \"" + line.substr(0, 80) +
                               "\" to " + std::to_string(runs) + " runs");
  }
  return times;
}

core::StatusOr<pose::HeadTensors> OnnxruntimePose::Heads() const {
  const int rows = size_.height / kHeadStride;
  const int cols = size_.width / kHeadStride;
  std::array<cv::Mat, pose::kNumHeads> mats;
  for (std::size_t h = 0; h < pose::kNumHeads; ++h) {
    PMF_ASSIGN_OR_RETURN(
        mats[h], ReadHead(out_dir_ / (std::string(pose::kHeadNames[h]) + ".f32"), rows, cols));
  }
  return pose::HeadsInOrder(rows, cols, mats);
}

}  // namespace pmf::bench
