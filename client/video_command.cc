#include "video_command.h"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include <google/protobuf/util/time_util.h>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "annotate.h"
#include "cli_args.h"
#include "client_rpc.h"
#include "pmf/v1/people_service.grpc.pb.h"
#include "wire_people.h"

namespace pmf::client {
namespace {

namespace fs = std::filesystem;
using google::protobuf::util::TimeUtil;

constexpr std::string_view kVideoUsage =
    "usage: pmf video FILE [--json] [--tracks-csv FILE] [--annotate OUT] [--no-clothing]\n"
    "                 [--start SECONDS] [--every N] [--max-frames N] [--stream-id ID]\n"
    "                 [--server ADDR] [--timeout SECONDS]\n"
    "  --json             one line per frame on stdout: {\"frame\", \"time_s\", \"latency_ms\",\n"
    "                     \"stream_id\", \"people\": [{\"track_id\", \"box\", \"x\", \"y\",\n"
    "                     \"posture\"}]}; the summary goes to stderr\n"
    "  --tracks-csv FILE  one row per person per frame: frame,time_s,latency_ms,track_id,\n"
    "                     box_x,box_y,box_width,box_height,x,y,posture\n"
    "  --annotate OUT     write OUT (.avi: MJPG, .mp4: mp4v) with track ids, colours and trails\n"
    "  --no-clothing      leave the clothing regions and swatches out of OUT\n"
    "  --start SECONDS    skip the video before this time (default 0)\n"
    "  --every N          send every Nth frame from --start on (default 1: all)\n"
    "  --max-frames N     stop after sending N frames (default: all)\n"
    "  --stream-id ID     the server's tracker to use (default: a new one per run,\n"
    "                     <file name>-<8 hex digits>); reusing an ID continues its tracks\n"
    "  --server ADDR      pmf-server address (default 127.0.0.1:50051)\n"
    "  --timeout SECONDS  deadline of the whole call (default 30 + 1 per frame)\n"
    "  x, y: the person's floor position [m] (robot frame, x forward, y left), null when\n"
    "  unknown; box: {x, y, width, height} [px]; time_s: the frame's time in the video\n";

// Pepper's camera rate, for files that do not say theirs.
constexpr double kDefaultFps = 10.0;
// [frames] how far back a track's trail reaches: 3 s of a 10 fps camera.
constexpr std::size_t kTrailLength = 30;

struct VideoOptions {
  std::string file;
  std::string stream_id;  // empty = a fresh one (DefaultStreamId)
  std::string annotate_path;
  std::string tracks_csv;
  bool json = false;
  AnnotateOptions drawing;
  double start_s = 0.0;  // [s] video time of the first frame sent
  long every = 1;        // send every Nth frame
  long max_frames = -1;  // -1 = all
  ConnectionOptions connection;
  bool timeout_given = false;
};

// A positive whole number from `text`; nullopt when it is not one.
std::optional<long> PositiveCount(const std::string& text) {
  char* end = nullptr;
  const long count = std::strtol(text.c_str(), &end, 10);
  if (end == text.c_str() || *end != '\0' || count < 1) return std::nullopt;
  return count;
}

// Parses the options that select frames; nullopt when `arg` is none of them,
// else "" or the error message.
template <typename Value>
std::optional<std::string> ParseFrameSelection(const std::string& arg, Value&& value,
                                               VideoOptions& options) {
  std::string text;
  if (arg == "--start") {
    char* end = nullptr;
    if (!value(text)) return "--start needs a number of seconds";
    options.start_s = std::strtod(text.c_str(), &end);
    if (end == text.c_str() || *end != '\0' || !(options.start_s >= 0)) {
      return "--start needs seconds >= 0, got '" + text + "'";
    }
    return "";
  }
  if (arg != "--every" && arg != "--max-frames") return std::nullopt;
  if (!value(text)) return arg + " needs a number";
  const std::optional<long> count = PositiveCount(text);
  if (!count) return arg + " needs a positive whole number, got '" + text + "'";
  (arg == "--every" ? options.every : options.max_frames) = *count;
  return "";
}

// Parses the options that say where results go; nullopt when `arg` is none
// of them, else "" or the error message.
template <typename Value>
std::optional<std::string> ParseOutput(const CliArg& parsed, Value&& value, VideoOptions& options) {
  const std::string& arg = parsed.name;
  if (arg == "--json" && !parsed.inline_value) {
    options.json = true;
  } else if (arg == "--no-clothing" && !parsed.inline_value) {
    options.drawing.draw_clothing = false;
  } else if (arg == "--annotate") {
    if (!value(options.annotate_path) || options.annotate_path.empty()) {
      return "--annotate needs an output file";
    }
  } else if (arg == "--tracks-csv") {
    if (!value(options.tracks_csv) || options.tracks_csv.empty()) {
      return "--tracks-csv needs an output file";
    }
  } else {
    return std::nullopt;
  }
  return "";
}

std::string ParseVideoArgs(int argc, char** argv, VideoOptions& options) {
  for (int i = 2; i < argc; ++i) {
    const CliArg parsed = SplitArg(argv[i]);
    const std::string& arg = parsed.name;
    auto value = [&](std::string& out) { return TakeValue(argv, argc, &i, parsed, out); };
    if (const auto error = ParseConnectionOption(arg, value, options.connection)) {
      if (!error->empty()) return *error;
      options.timeout_given = options.timeout_given || arg == "--timeout";
    } else if (const auto error = ParseFrameSelection(arg, value, options)) {
      if (!error->empty()) return *error;
    } else if (const auto error = ParseOutput(parsed, value, options)) {
      if (!error->empty()) return *error;
    } else if (arg == "--stream-id") {
      if (!value(options.stream_id) || options.stream_id.empty()) return "--stream-id needs an id";
    } else if (arg.rfind("--", 0) == 0) {
      return "unknown option '" + arg + "'";
    } else if (options.file.empty()) {
      options.file = arg;
    } else {
      return "video takes one file, got '" + options.file + "' and '" + arg + "'";
    }
  }
  if (options.file.empty()) return "video needs a file";
  if (!options.drawing.draw_clothing && options.annotate_path.empty()) {
    return "--no-clothing needs --annotate OUT";
  }
  return "";
}

// "run.avi-3f9a1c2e": a tracker of its own for every run, so a rerun does not
// continue the last run's tracks and two run.avi in different folders do not
// share one.
std::string DefaultStreamId(const std::string& file) {
  std::random_device random;
  char suffix[16];
  std::snprintf(suffix, sizeof(suffix), "-%08x", static_cast<unsigned>(random()));
  return fs::path(file).filename().string() + suffix;
}

// Which frames of the file are sent: from --start on, every Nth, at most
// --max-frames of them.
struct FramePlan {
  long first = 0;  // index of the first frame sent
  long every = 1;
  long max_frames = -1;

  FramePlan(const VideoOptions& options, double fps)
      // The first frame whose time (index / fps) is >= start; the epsilon keeps
      // 1.5 s at 10 fps on frame 15 despite rounding.
      : first(static_cast<long>(std::ceil(options.start_s * fps - 1e-6))),
        every(options.every),
        max_frames(options.max_frames) {}

  bool Wanted(long index) const { return index >= first && (index - first) % every == 0; }
  bool Done(long sent) const { return max_frames > 0 && sent >= max_frames; }
  // Frames that will be sent of a file of `count` frames; 0 when unknown.
  long Expected(long count) const {
    long expected = count > first ? (count - first + every - 1) / every : 0;
    if (max_frames > 0 && (expected == 0 || max_frames < expected)) expected = max_frames;
    return expected;
  }
};

// "[##########..........]  312/795 frames  7.9 fps  42 ms/frame  3 people  ETA 1:01"
// in place on a terminal; without one (a log, CI), a plain line every 10%.
class Progress {
 public:
  explicit Progress(long total) : total_(total), terminal_(::isatty(STDERR_FILENO) == 1) {}

  void Update(long done, double latency_ms, int people) {
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double fps = seconds > 0 ? static_cast<double>(done) / seconds : 0.0;
    const std::string eta = Eta(done, fps);
    if (terminal_) {
      constexpr int kWidth = 30;
      const int filled = total_ > 0 ? static_cast<int>(kWidth * done / total_) : 0;
      std::fprintf(stderr, "\r[%s%s] %ld/%ld frames  %.1f fps  %.0f ms/frame  %s  ETA %s \033[K",
                   std::string(static_cast<std::size_t>(filled), '#').c_str(),
                   std::string(static_cast<std::size_t>(kWidth - filled), '.').c_str(), done,
                   total_, fps, latency_ms, Counted(people, "person", "people").c_str(),
                   eta.c_str());
      std::fflush(stderr);
    } else if (total_ > 0 && done * 10 / total_ != last_tenth_) {
      last_tenth_ = done * 10 / total_;
      std::fprintf(stderr, "pmf video: %ld/%ld frames, %.1f fps, %.0f ms/frame, %s, ETA %s\n", done,
                   total_, fps, latency_ms, Counted(people, "person", "people").c_str(),
                   eta.c_str());
    }
  }
  void Finish() {
    if (terminal_) std::fprintf(stderr, "\n");
  }

 private:
  // "1:01" left at the rate so far; "?" while unknown.
  std::string Eta(long done, double fps) const {
    if (total_ <= 0 || !(fps > 0)) return "?";
    const long left_s = std::lround(static_cast<double>(total_ - done) / fps);
    char text[32];
    std::snprintf(text, sizeof(text), "%ld:%02ld", left_s / 60, left_s % 60);
    return text;
  }

  long total_;
  bool terminal_;
  long last_tenth_ = 0;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

// One frame's results as the machine-readable outputs want them.
struct FrameResult {
  long frame = 0;           // index in the file
  double time_s = 0.0;      // [s] video time
  double latency_ms = 0.0;  // [ms] request sent -> response read
  const pmf::v1::AnalyzeResponse* response = nullptr;
};

std::string Number(double value, const char* format) {
  char text[48];
  std::snprintf(text, sizeof(text), format, value);
  return text;
}

// Track ids are UUIDs and postures plain words; quotes and backslashes are
// escaped anyway so the line stays JSON whatever the server sends.
std::string JsonString(const std::string& text) {
  std::string quoted = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') quoted += '\\';
    if (static_cast<unsigned char>(c) >= 0x20) quoted += c;
  }
  return quoted + "\"";
}

std::string JsonPerson(const pmf::v1::Person& person) {
  const pmf::v1::BoundingBox& box = person.bbox();
  const bool placed = person.has_position();
  return "{\"track_id\":" + JsonString(person.track_id()) +
         ",\"box\":{\"x\":" + Number(box.x(), "%.1f") + ",\"y\":" + Number(box.y(), "%.1f") +
         ",\"width\":" + Number(box.width(), "%.1f") +
         ",\"height\":" + Number(box.height(), "%.1f") +
         "},\"x\":" + (placed ? Number(person.position().x(), "%.3f") : "null") +
         ",\"y\":" + (placed ? Number(person.position().y(), "%.3f") : "null") +
         ",\"posture\":" + JsonString(PostureWord(person.posture())) + "}";
}

std::string JsonLine(const FrameResult& result) {
  std::string line = "{\"frame\":" + std::to_string(result.frame) +
                     ",\"time_s\":" + Number(result.time_s, "%.3f") +
                     ",\"latency_ms\":" + Number(result.latency_ms, "%.1f") +
                     ",\"stream_id\":" + JsonString(result.response->stream_id()) + ",\"people\":[";
  for (int i = 0; i < result.response->people_size(); ++i) {
    if (i > 0) line += ",";
    line += JsonPerson(result.response->people(i));
  }
  return line + "]}";
}

constexpr std::string_view kCsvHeader =
    "frame,time_s,latency_ms,track_id,box_x,box_y,box_width,box_height,x,y,posture";

std::string CsvRow(const FrameResult& result, const pmf::v1::Person& person) {
  const pmf::v1::BoundingBox& box = person.bbox();
  const bool placed = person.has_position();
  return std::to_string(result.frame) + "," + Number(result.time_s, "%.3f") + "," +
         Number(result.latency_ms, "%.1f") + "," + person.track_id() + "," +
         Number(box.x(), "%.1f") + "," + Number(box.y(), "%.1f") + "," +
         Number(box.width(), "%.1f") + "," + Number(box.height(), "%.1f") + "," +
         (placed ? Number(person.position().x(), "%.3f") : "") + "," +
         (placed ? Number(person.position().y(), "%.3f") : "") + "," +
         PostureWord(person.posture());
}

// Where each track's feet (the bottom middle of its box) were in the last
// frames, for the trails of the annotated video.
class Trails {
 public:
  void Add(const pmf::v1::AnalyzeResponse& response) {
    for (const pmf::v1::Person& person : response.people()) {
      if (person.track_id().empty()) continue;
      const pmf::v1::BoundingBox& box = person.bbox();
      std::deque<cv::Point>& trail = trails_[person.track_id()];
      trail.emplace_back(static_cast<int>(std::lround(box.x() + box.width() / 2)),
                         static_cast<int>(std::lround(box.y() + box.height())));
      if (trail.size() > kTrailLength) trail.pop_front();
    }
  }
  void AttachTo(std::vector<AnnotatedPerson>& people) const {
    for (AnnotatedPerson& person : people) {
      const auto found = trails_.find(person.facts.track_id);
      if (found == trails_.end()) continue;
      person.facts.trail.assign(found->second.begin(), found->second.end());
    }
  }

 private:
  std::map<std::string, std::deque<cv::Point>> trails_;
};

// The video file, opened without the backends' own warnings on stderr.
std::optional<cv::VideoCapture> OpenVideo(const std::string& file, std::string& error) {
  std::error_code ec;
  if (!fs::exists(file, ec)) {
    error = "cannot open video " + file + ": no such file";
    return std::nullopt;
  }
  if (fs::is_directory(file, ec)) {
    error = "cannot open video " + file + ": is a directory";
    return std::nullopt;
  }
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  SilencedStderr quiet;
  cv::VideoCapture video(file, cv::CAP_FFMPEG);
  if (!video.isOpened()) video.open(file, cv::CAP_ANY);
  if (!video.isOpened()) {
    error = "cannot open video " + file + ": not a video OpenCV can decode";
    return std::nullopt;
  }
  return video;
}

class VideoRun {
 public:
  explicit VideoRun(const VideoOptions& options) : options_(options) {}

  int Run() {
    std::string error;
    std::optional<cv::VideoCapture> video = OpenVideo(options_.file, error);
    if (!video) return Fail(error);
    fps_ = video->get(cv::CAP_PROP_FPS);
    if (!(fps_ > 0 && fps_ < 1000)) fps_ = kDefaultFps;
    const FramePlan plan(options_, fps_);
    const long total = plan.Expected(static_cast<long>(video->get(cv::CAP_PROP_FRAME_COUNT)));
    if (!options_.tracks_csv.empty() && !OpenCsv()) {
      return Fail("cannot write " + options_.tracks_csv);
    }
    stream_id_ = options_.stream_id.empty() ? DefaultStreamId(options_.file) : options_.stream_id;

    auto stub = pmf::v1::PeopleManagement::NewStub(MakeChannel(options_.connection.server));
    grpc::ClientContext context;
    // Every frame names stream_id_: a fleet's balancer sends the call to the
    // server that holds (or will hold) its tracks.
    RouteToStream(context, stream_id_);
    // One call for the whole video: its deadline grows with the frames.
    SetDeadline(context, options_.timeout_given ? options_.connection.timeout_s
                                                : 30.0 + static_cast<double>(std::max(total, 0L)));
    auto stream = stub->StreamAnalyze(&context);
    Progress progress(total);
    const int code = SendFrames(*video, plan, *stream, progress);
    stream->WritesDone();
    const grpc::Status status = stream->Finish();
    progress.Finish();
    if (code != 0) return code;
    if (!status.ok()) {
      return Fail(DescribeFailure(options_.connection.server, status) + " (after " +
                  std::to_string(sent_) + " frames)");
    }
    PrintSummary();
    return 0;
  }

 private:
  using Stream = grpc::ClientReaderWriter<pmf::v1::AnalyzeRequest, pmf::v1::AnalyzeResponse>;

  int Fail(const std::string& message) {
    PrintError(message);
    return kExitFailure;
  }

  bool OpenCsv() {
    csv_.open(options_.tracks_csv, std::ios::trunc);
    csv_ << kCsvHeader << "\n";
    return static_cast<bool>(csv_);
  }

  // Reads the file, sends the planned frames, writes every output; stops at
  // the end of the file, --max-frames, or a broken stream (Run reports it).
  int SendFrames(cv::VideoCapture& video, const FramePlan& plan, Stream& stream,
                 Progress& progress) {
    // Wall time of this run + video time: a stream reused with --stream-id
    // never sees its timestamps go back; gaps of --every stay what they are.
    const auto base = std::chrono::system_clock::now();
    cv::Mat frame;
    for (long index = 0; !plan.Done(sent_) && video.grab(); ++index) {
      if (!plan.Wanted(index) || !video.retrieve(frame) || frame.empty()) continue;
      const double time_s = static_cast<double>(index) / fps_;
      pmf::v1::AnalyzeRequest request = Request(frame, base, time_s);
      pmf::v1::AnalyzeResponse response;
      const auto sent_at = std::chrono::steady_clock::now();
      if (!stream.Write(request) || !stream.Read(&response)) break;
      const double latency_ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - sent_at)
              .count();
      ++sent_;
      Record({index, time_s, latency_ms, &response});
      if (!options_.annotate_path.empty() && !WriteAnnotated(frame, response)) {
        progress.Finish();
        return Fail("cannot write video " + options_.annotate_path);
      }
      progress.Update(sent_, latency_ms, response.people_size());
    }
    return 0;
  }

  pmf::v1::AnalyzeRequest Request(const cv::Mat& frame, std::chrono::system_clock::time_point base,
                                  double time_s) const {
    std::vector<unsigned char> jpeg;
    cv::imencode(".jpg", frame, jpeg, {cv::IMWRITE_JPEG_QUALITY, 90});
    pmf::v1::AnalyzeRequest request;
    request.set_image(std::string(jpeg.begin(), jpeg.end()));
    request.set_stream_id(stream_id_);
    const auto at = base + std::chrono::duration_cast<std::chrono::system_clock::duration>(
                               std::chrono::duration<double>(time_s));
    *request.mutable_timestamp() = TimeUtil::NanosecondsToTimestamp(
        std::chrono::duration_cast<std::chrono::nanoseconds>(at.time_since_epoch()).count());
    return request;
  }

  void Record(const FrameResult& result) {
    for (const pmf::v1::Person& person : result.response->people()) {
      ++detections_;
      if (!person.track_id().empty()) ++frames_per_track_[person.track_id()];
      if (csv_.is_open()) csv_ << CsvRow(result, person) << "\n";
    }
    if (options_.json) std::cout << JsonLine(result) << std::endl;
    if (!options_.annotate_path.empty()) trails_.Add(*result.response);
  }

  bool WriteAnnotated(const cv::Mat& frame, const pmf::v1::AnalyzeResponse& response) {
    if (!writer_.isOpened()) {
      const bool mp4 = fs::path(options_.annotate_path).extension() == ".mp4";
      const int fourcc = mp4 ? cv::VideoWriter::fourcc('m', 'p', '4', 'v')
                             : cv::VideoWriter::fourcc('M', 'J', 'P', 'G');
      SilencedStderr quiet;
      // The written video plays at the rate of the frames it holds.
      if (!writer_.open(options_.annotate_path, fourcc, fps_ / static_cast<double>(options_.every),
                        frame.size())) {
        return false;
      }
    }
    std::vector<AnnotatedPerson> people = ToDomain(response);
    trails_.AttachTo(people);
    writer_.write(Annotate(frame, people, options_.drawing));
    return true;
  }

  // "FILE: N frames, D detections, T tracks, mean track length L frames (S s)",
  // on stderr when stdout carries --json lines.
  void PrintSummary() {
    double mean_length = 0;
    for (const auto& [id, count] : frames_per_track_) mean_length += static_cast<double>(count);
    if (!frames_per_track_.empty()) mean_length /= static_cast<double>(frames_per_track_.size());
    FILE* out = options_.json ? stderr : stdout;
    std::fprintf(
        out, "%s: %ld frames, %ld detections, %zu tracks, mean track length %.1f frames (%.1f s)\n",
        options_.file.c_str(), sent_, detections_, frames_per_track_.size(), mean_length,
        mean_length * static_cast<double>(options_.every) / fps_);
    std::fprintf(out, "stream: %s\n", stream_id_.c_str());
    if (writer_.isOpened()) std::fprintf(out, "annotated: %s\n", options_.annotate_path.c_str());
    if (csv_.is_open()) std::fprintf(out, "tracks: %s\n", options_.tracks_csv.c_str());
  }

  const VideoOptions& options_;
  double fps_ = kDefaultFps;
  std::string stream_id_;
  long sent_ = 0, detections_ = 0;
  std::map<std::string, long> frames_per_track_;
  Trails trails_;
  cv::VideoWriter writer_;
  std::ofstream csv_;
};

}  // namespace

int RunVideoCommand(int argc, char** argv) {
  if (WantsHelp(argc, argv)) {
    std::cout << kVideoUsage;
    return 0;
  }
  VideoOptions options;
  if (const std::string error = ParseVideoArgs(argc, argv, options); !error.empty()) {
    PrintError(error + " (see pmf video --help)");
    return kExitUsage;
  }
  return VideoRun(options).Run();
}

}  // namespace pmf::client
