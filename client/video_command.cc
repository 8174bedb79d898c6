#include "video_command.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include <google/protobuf/util/time_util.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "annotate.h"
#include "cli_args.h"
#include "client_rpc.h"
#include "pmf/v1/people_service.grpc.pb.h"
#include "wire_people.h"

namespace pmf::client {
namespace {

using google::protobuf::util::TimeUtil;

constexpr std::string_view kVideoUsage =
    "usage: pmf video FILE [--stream-id ID] [--annotate OUT] [--max-frames N] [--server ADDR]\n"
    "  --stream-id ID     the server's tracker for this video (default: the file name)\n"
    "  --annotate OUT     write OUT (.avi: MJPG, .mp4: mp4v) with track ids and colours drawn\n"
    "  --max-frames N     stop after N frames (default: all)\n"
    "  --server ADDR      pmf-server address (default 127.0.0.1:50051)\n"
    "  --timeout SECONDS  deadline of the whole call (default 30 + 1 per frame)\n";

// Pepper's camera rate, for files that do not say theirs.
constexpr double kDefaultFps = 10.0;

struct VideoOptions {
  std::string file;
  std::string stream_id;
  std::string annotate_path;
  long max_frames = -1;  // -1 = all
  ConnectionOptions connection;
  bool timeout_given = false;
};

std::string ParseVideoArgs(int argc, char** argv, VideoOptions& options) {
  for (int i = 2; i < argc; ++i) {
    const CliArg parsed = SplitArg(argv[i]);
    const std::string& arg = parsed.name;
    auto value = [&](std::string& out) { return TakeValue(argv, argc, &i, parsed, out); };
    std::string text;
    if (const auto error = ParseConnectionOption(arg, value, options.connection)) {
      if (!error->empty()) return *error;
      options.timeout_given = options.timeout_given || arg == "--timeout";
    } else if (arg == "--stream-id") {
      if (!value(options.stream_id) || options.stream_id.empty()) return "--stream-id needs an id";
    } else if (arg == "--annotate") {
      if (!value(options.annotate_path) || options.annotate_path.empty()) {
        return "--annotate needs an output file";
      }
    } else if (arg == "--max-frames") {
      char* end = nullptr;
      if (!value(text)) return "--max-frames needs a number";
      options.max_frames = std::strtol(text.c_str(), &end, 10);
      if (end == text.c_str() || *end != '\0' || options.max_frames < 1) {
        return "--max-frames needs a positive whole number, got '" + text + "'";
      }
    } else if (arg.rfind("--", 0) == 0) {
      return "unknown option '" + arg + "'";
    } else if (options.file.empty()) {
      options.file = arg;
    } else {
      return "video takes one file, got '" + options.file + "' and '" + arg + "'";
    }
  }
  if (options.file.empty()) return "video needs a file";
  if (options.stream_id.empty()) options.stream_id = std::filesystem::path(options.file).filename();
  return "";
}

// "[##########..........]  312/795 frames  7.9 fps  14 tracks" in place on a
// terminal; without one (a log, CI), a plain line every 10%.
class Progress {
 public:
  explicit Progress(long total) : total_(total), terminal_(::isatty(STDERR_FILENO) == 1) {}

  void Update(long done, int tracks) {
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double fps = seconds > 0 ? done / seconds : 0.0;
    if (terminal_) {
      constexpr int kWidth = 30;
      const int filled = total_ > 0 ? static_cast<int>(kWidth * done / total_) : 0;
      std::fprintf(stderr, "\r[%s%s] %ld/%ld frames  %.1f fps  %d tracks",
                   std::string(static_cast<std::size_t>(filled), '#').c_str(),
                   std::string(static_cast<std::size_t>(kWidth - filled), '.').c_str(), done,
                   total_, fps, tracks);
      std::fflush(stderr);
    } else if (total_ > 0 && done * 10 / total_ != last_tenth_) {
      last_tenth_ = done * 10 / total_;
      std::fprintf(stderr, "pmf video: %ld/%ld frames, %.1f fps, %d tracks\n", done, total_, fps,
                   tracks);
    }
  }
  void Finish() {
    if (terminal_) std::fprintf(stderr, "\n");
  }

 private:
  long total_;
  bool terminal_;
  long last_tenth_ = 0;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

int Run(const VideoOptions& options) {
  cv::VideoCapture video(options.file);
  if (!video.isOpened()) {
    PrintError("cannot open video " + options.file);
    return kExitFailure;
  }
  double fps = video.get(cv::CAP_PROP_FPS);
  if (!(fps > 0 && fps < 1000)) fps = kDefaultFps;
  long total = static_cast<long>(video.get(cv::CAP_PROP_FRAME_COUNT));
  if (options.max_frames > 0 && (total <= 0 || options.max_frames < total)) {
    total = options.max_frames;
  }

  auto stub = pmf::v1::PeopleManagement::NewStub(MakeChannel(options.connection.server));
  grpc::ClientContext context;
  // One call for the whole video: its deadline grows with the frames.
  SetDeadline(context, options.timeout_given ? options.connection.timeout_s
                                             : 30.0 + static_cast<double>(std::max(total, 0L)));
  auto stream = stub->StreamAnalyze(&context);

  cv::VideoWriter writer;
  std::map<std::string, long> frames_per_track;
  long frames = 0, detections = 0;
  Progress progress(total);
  cv::Mat frame;
  while ((options.max_frames < 0 || frames < options.max_frames) && video.read(frame)) {
    std::vector<unsigned char> jpeg;
    cv::imencode(".jpg", frame, jpeg, {cv::IMWRITE_JPEG_QUALITY, 90});
    pmf::v1::AnalyzeRequest request;
    request.set_image(std::string(jpeg.begin(), jpeg.end()));
    request.set_stream_id(options.stream_id);
    // Video time, not wall time: a replay tracks the same way however fast it runs.
    *request.mutable_timestamp() =
        TimeUtil::MillisecondsToTimestamp(static_cast<std::int64_t>(frames * 1000.0 / fps));
    pmf::v1::AnalyzeResponse response;
    if (!stream->Write(request) || !stream->Read(&response)) break;
    ++frames;
    for (const pmf::v1::Person& person : response.people()) {
      ++detections;
      if (!person.track_id().empty()) ++frames_per_track[person.track_id()];
    }
    if (!options.annotate_path.empty()) {
      if (!writer.isOpened()) {
        const bool mp4 = std::filesystem::path(options.annotate_path).extension() == ".mp4";
        const int fourcc = mp4 ? cv::VideoWriter::fourcc('m', 'p', '4', 'v')
                               : cv::VideoWriter::fourcc('M', 'J', 'P', 'G');
        if (!writer.open(options.annotate_path, fourcc, fps, frame.size())) {
          progress.Finish();
          PrintError("cannot write video " + options.annotate_path);
          return kExitFailure;
        }
      }
      writer.write(Annotate(frame, ToDomain(response)));
    }
    progress.Update(frames, static_cast<int>(frames_per_track.size()));
  }
  stream->WritesDone();
  const grpc::Status status = stream->Finish();
  progress.Finish();
  if (!status.ok()) {
    PrintError(DescribeFailure(options.connection.server, status) + " (after " +
               std::to_string(frames) + " frames)");
    return kExitFailure;
  }
  double mean_length = 0;
  for (const auto& [id, count] : frames_per_track) mean_length += static_cast<double>(count);
  if (!frames_per_track.empty()) mean_length /= static_cast<double>(frames_per_track.size());
  std::printf(
      "%s: %ld frames, %ld detections, %zu tracks, mean track length %.1f frames (%.1f s)\n",
      options.file.c_str(), frames, detections, frames_per_track.size(), mean_length,
      mean_length / fps);
  if (writer.isOpened()) std::printf("annotated: %s\n", options.annotate_path.c_str());
  return 0;
}

}  // namespace

int RunVideoCommand(int argc, char** argv) {
  if (argc >= 3 && (std::string_view(argv[2]) == "--help" || std::string_view(argv[2]) == "-h")) {
    std::cout << kVideoUsage;
    return 0;
  }
  VideoOptions options;
  if (const std::string error = ParseVideoArgs(argc, argv, options); !error.empty()) {
    PrintError(error);
    std::cerr << kVideoUsage;
    return kExitUsage;
  }
  return Run(options);
}

}  // namespace pmf::client
