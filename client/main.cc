// pmf: the command-line client of pmf-server.
//   pmf analyze IMAGE... [--server ADDR] [--json] [--annotate DIR] [--no-clothing]
//               [--profile NAME] [--hfov DEG] [--timeout SECONDS]
//   pmf health [--server ADDR] [--timeout SECONDS]
//   pmf calibrate --out PROFILE [--server ADDR] [--hfov DEG] IMAGE=DISTANCE_M...
//   pmf faces ... (faces_command.h), pmf video FILE ... (video_command.h)
//   pmf target ..., pmf identify ... (target_command.h)
// Errors print one line on stderr and exit non-zero.
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include <google/protobuf/util/json_util.h>
#include <grpcpp/grpcpp.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "annotate.h"
#include "calibrate_command.h"
#include "cli_args.h"
#include "client_rpc.h"
#include "faces_command.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "pmf/core/person.h"
#include "pmf/v1/people_service.grpc.pb.h"
#include "target_command.h"
#include "video_command.h"
#include "wire_people.h"

namespace pmf::client {
namespace {

namespace fs = std::filesystem;

constexpr std::string_view kUsage =
    "usage: pmf analyze IMAGE... [--server ADDR] [--json] [--annotate DIR] [--no-clothing]\n"
    "                   [--profile NAME] [--hfov DEG] [--camera-height M] [--pitch DEG]\n"
    "                   [--timeout SECONDS]\n"
    "       pmf health [--server ADDR] [--timeout SECONDS]\n"
    "       pmf calibrate --out PROFILE [--server ADDR] [--hfov DEG] IMAGE=DISTANCE_M...\n"
    "         (pmf calibrate --help)\n"
    "       pmf faces learn NAME IMAGE | list | rename ID NAME | forget ID | auto-learn on|off\n"
    "         (pmf faces --help)\n"
    "       pmf video FILE [--json] [--tracks-csv FILE] [--annotate OUT] [--start S] [--every N]\n"
    "                 [--max-frames N] [--stream-id ID]   (pmf video --help)\n"
    "       pmf target create NAME DIR | list | delete ID   (pmf target --help)\n"
    "       pmf identify MODEL_ID IMAGE --depth DEPTH.png [--box X,Y,W,H]...\n"
    "         (pmf identify --help)\n"
    "  --server ADDR      pmf-server address (default 127.0.0.1:50051)\n"
    "  --json             one AnalyzeResponse per image as JSON (proto field names)\n"
    "  --annotate DIR     write DIR/<stem>.annotated.jpg with skeletons, boxes and labels\n"
    "  --no-clothing      leave the clothing regions and colour swatches out of --annotate\n"
    "  --profile NAME     the server's calibration profile NAME for the position stage\n"
    "  --hfov DEG         the camera's horizontal field of view (default: the server's)\n"
    "  --camera-height M  the camera's height above the floor (default: the server's)\n"
    "  --pitch DEG        the camera's pitch, > 0 = looking down (default: level)\n"
    "  --timeout SECONDS  deadline of each call (default 30)\n";

struct CliOptions {
  std::string command;
  std::vector<std::string> images;
  ConnectionOptions connection;
  bool json = false;
  std::optional<fs::path> annotate_dir;
  AnnotateOptions drawing;
  // AnalyzeRequest.camera: set only when --profile, --hfov, --camera-height or
  // --pitch is given, so the
  // server's defaults apply otherwise.
  std::optional<pmf::v1::CameraInfo> camera;
};

// --hfov's value: a number of degrees in (0, 180), as the server accepts.
std::string ParseFieldOfView(const std::string& text, pmf::v1::CameraInfo& camera) {
  char* end = nullptr;
  const double degrees = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0' || !(degrees > 0 && degrees < 180)) {
    return "--hfov needs degrees between 0 and 180, got '" + text + "'";
  }
  camera.set_horizontal_fov_deg(degrees);
  return "";
}

// A number within [low, high] for `flag`, or an error message naming `range`.
std::string ParseNumber(const std::string& flag, const std::string& text, double low, double high,
                        const std::string& range, double& out) {
  char* end = nullptr;
  const double number = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0' || !(number >= low && number <= high)) {
    return flag + " needs " + range + ", got '" + text + "'";
  }
  out = number;
  return "";
}

// Parses argv into `options`; returns an error message, empty on success.
std::string ParseArgs(int argc, char** argv, CliOptions& options) {
  if (argc < 2) return "missing command";
  options.command = argv[1];
  if (options.command != "analyze" && options.command != "health") {
    return "unknown command '" + options.command + "'";
  }
  for (int i = 2; i < argc; ++i) {
    const CliArg parsed = SplitArg(argv[i]);
    const std::string& arg = parsed.name;
    auto value = [&](std::string& out) { return TakeValue(argv, argc, &i, parsed, out); };
    std::string text;
    if (const auto error = ParseConnectionOption(arg, value, options.connection)) {
      if (!error->empty()) return *error;
    } else if (arg == "--annotate") {
      if (!value(text) || text.empty()) return "--annotate needs a directory";
      options.annotate_dir = text;
    } else if (arg == "--json" && !parsed.inline_value) {
      options.json = true;
    } else if (arg == "--no-clothing" && !parsed.inline_value) {
      options.drawing.draw_clothing = false;
    } else if (arg == "--profile") {
      if (!value(text) || text.empty()) return "--profile needs a calibration profile name";
      if (!options.camera) options.camera.emplace();
      options.camera->set_calibration_profile(text);
    } else if (arg == "--hfov") {
      if (!value(text)) return "--hfov needs degrees";
      if (!options.camera) options.camera.emplace();
      if (std::string error = ParseFieldOfView(text, *options.camera); !error.empty()) {
        return error;
      }
    } else if (arg == "--camera-height" || arg == "--pitch") {
      if (!value(text)) return arg + " needs a number";
      if (!options.camera) options.camera.emplace();
      double number = 0.0;
      // The server's bounds (server/analyze_request.cc).
      const bool height = arg == "--camera-height";
      if (std::string error =
              height ? ParseNumber(arg, text, 0.01, 10.0, "metres in (0, 10]", number)
                     : ParseNumber(arg, text, -60.0, 60.0, "degrees in [-60, 60]", number);
          !error.empty()) {
        return error;
      }
      if (height) {
        options.camera->set_height_m(number);
      } else {
        options.camera->set_pitch_deg(number);
      }
    } else if (arg.rfind("--", 0) == 0 || (arg.size() > 1 && arg[0] == '-')) {
      return "unknown option '" + arg + "'";
    } else {
      options.images.push_back(arg);
    }
  }
  if (options.command == "analyze" && options.images.empty()) return "analyze needs an image";
  if (options.command == "health" && !options.images.empty()) {
    return "health takes no arguments, got '" + options.images.front() + "'";
  }
  if (options.command == "health" &&
      (options.json || options.annotate_dir || options.camera || !options.drawing.draw_clothing)) {
    return "--json, --annotate, --no-clothing, --profile, --hfov, --camera-height and --pitch "
           "only apply to analyze";
  }
  if (!options.drawing.draw_clothing && !options.annotate_dir) {
    return "--no-clothing needs --annotate DIR";
  }
  return "";
}

// "shirt black 62%, dark slate gray 30%" from the dominant colours of a region.
std::string DescribeClothing(const pmf::v1::Clothing& clothing) {
  std::string text;
  for (const pmf::v1::ClothingColor& color : clothing.colors()) {
    if (!text.empty()) text += ", ";
    text += color.name() + " " +
            std::to_string(static_cast<int>(std::lround(100 * color.fraction()))) + "%";
  }
  return text;
}

std::string FormatNumber(double value, const char* format) {
  char text[64];
  std::snprintf(text, sizeof(text), format, value);
  return text;
}

// "Ada (distance 0.31, confidence 0.48)", "stranger 8d4b4b2e... (new)",
// "not recognised (face too small or blurred to learn)".
std::string DescribeFace(const pmf::v1::Face& face) {
  if (face.identity_id().empty()) {
    return "not recognised (too small or blurred to learn, or auto-learn is off)";
  }
  std::string text = face.name().empty() ? "stranger " + face.identity_id() : face.name();
  if (face.learned_now()) return text + " (new)";
  return text + " (distance " + FormatNumber(face.distance(), "%.2f") + ", confidence " +
         FormatNumber(face.confidence(), "%.2f") + ")";
}

// "zone 2, 1.72 m tall, looking at the camera (attention 0.61)"; "" when the
// social stage said nothing.
std::string DescribeSocial(const pmf::v1::Person& person) {
  std::vector<std::string> parts;
  if (person.zone() > 0) parts.push_back("zone " + std::to_string(person.zone()));
  if (person.height() > 0.0f) parts.push_back(FormatNumber(person.height(), "%.2f") + " m tall");
  if (person.has_attention()) {
    parts.push_back(
        std::string(person.attention().attending() ? "looking at the camera" : "looking away") +
        " (attention " + FormatNumber(person.attention().score(), "%.2f") + ")");
  }
  std::string text;
  for (const std::string& part : parts) text += (text.empty() ? "" : ", ") + part;
  return text;
}

// "sample1.jpg: 3 people (1920x1280; decode 9.1 ms, pose 21.3 ms)" then one line per person.
void PrintSummary(const std::string& image, const pmf::v1::AnalyzeResponse& response) {
  const int count = response.people_size();
  std::cout << image << ": " << count << (count == 1 ? " person" : " people") << " ("
            << response.image_width() << "x" << response.image_height();
  for (int i = 0; i < response.timings_size(); ++i) {
    std::cout << (i == 0 ? "; " : ", ") << response.timings(i).stage() << " "
              << FormatNumber(response.timings(i).milliseconds(), "%.1f") << " ms";
  }
  std::cout << ")\n";
  for (int i = 0; i < count; ++i) {
    const pmf::v1::Person& person = response.people(i);
    const pmf::v1::BoundingBox& box = person.bbox();
    std::cout << "  #" << i << " score " << FormatNumber(person.score(), "%.2f")
              << " box x=" << FormatNumber(box.x(), "%.0f")
              << " y=" << FormatNumber(box.y(), "%.0f")
              << " w=" << FormatNumber(box.width(), "%.0f")
              << " h=" << FormatNumber(box.height(), "%.0f") << " px";
    if (const std::string posture = PostureWord(person.posture()); !posture.empty()) {
      std::cout << " | " << posture;
    }
    if (person.has_position()) {
      const pmf::v1::Position& p = person.position();
      std::cout << " | " << FormatNumber(p.distance(), "%.2f") << " m at "
                << FormatNumber(p.bearing() * 180.0 / 3.14159265358979, "%+.0f") << " deg (x "
                << FormatNumber(p.x(), "%.2f") << ", y " << FormatNumber(p.y(), "%+.2f")
                << ", theta " << FormatNumber(p.theta(), "%+.2f") << " rad, by "
                << p.reference_limb()
                << (p.distance_source() == pmf::v1::DISTANCE_SOURCE_LIMBS_AND_GROUND_CONTACT
                        ? " and the ground contact"
                        : "")
                << ", sd " << FormatNumber(p.distance_sd(), "%.2f") << " m)";
    }
    const std::string left = GestureWord(person.left_arm());
    const std::string right = GestureWord(person.right_arm());
    if ((!left.empty() && left != "none") || (!right.empty() && right != "none")) {
      std::cout << " | left arm " << left << ", right arm " << right;
    }
    std::cout << "\n";
    if (person.has_shirt())
      std::cout << "      shirt: " << DescribeClothing(person.shirt()) << "\n";
    if (person.has_trousers()) {
      std::cout << "      trousers: " << DescribeClothing(person.trousers()) << "\n";
    }
    if (person.has_face()) std::cout << "      face: " << DescribeFace(person.face()) << "\n";
    if (const std::string social = DescribeSocial(person); !social.empty()) {
      std::cout << "      social: " << social << "\n";
    }
  }
}

bool PrintJson(const pmf::v1::AnalyzeResponse& response, std::string& error) {
  google::protobuf::util::JsonPrintOptions json_options;
  json_options.preserve_proto_field_names = true;
  std::string json;
  const auto status = google::protobuf::util::MessageToJsonString(response, &json, json_options);
  if (!status.ok()) {
    error = "cannot print the response as JSON: " + status.ToString();
    return false;
  }
  std::cout << json << "\n";
  return true;
}

// Decodes the same bytes the server saw, draws, writes DIR/<stem>.annotated.jpg.
bool WriteAnnotated(const std::string& image, const std::string& bytes,
                    const pmf::v1::AnalyzeResponse& response, const fs::path& dir,
                    const AnnotateOptions& drawing, std::string& error) {
  try {
    const cv::Mat encoded(1, static_cast<int>(bytes.size()), CV_8UC1,
                          const_cast<char*>(bytes.data()));
    const cv::Mat decoded = [&] {
      SilencedStderr quiet;  // libjpeg's "Corrupt JPEG data: ..." of a damaged file
      // The server's grid (EXIF orientation ignored, docs/api.md): its boxes
      // are drawn where it saw them.
      return cv::imdecode(encoded, cv::IMREAD_COLOR | cv::IMREAD_IGNORE_ORIENTATION);
    }();
    if (decoded.empty()) {
      error = "cannot decode " + image + " locally to annotate it";
      return false;
    }
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) {
      error = "cannot create " + dir.string() + ": " + ec.message();
      return false;
    }
    const fs::path out = dir / (fs::path(image).stem().string() + ".annotated.jpg");
    if (!cv::imwrite(out.string(), Annotate(decoded, ToDomain(response), drawing))) {
      error = "cannot write " + out.string();
      return false;
    }
    std::cerr << "pmf: wrote " << out.string() << "\n";
    return true;
  } catch (const cv::Exception& e) {
    error = "cannot annotate " + image + ": " + e.what();
    return false;
  }
}

int RunAnalyze(const CliOptions& options) {
  auto stub = pmf::v1::PeopleManagement::NewStub(MakeChannel(options.connection.server));
  int exit_code = 0;
  for (const std::string& image : options.images) {
    std::string error;
    const std::optional<std::string> bytes = ReadFile(image, error);
    if (!bytes) {
      PrintError(error);
      exit_code = kExitFailure;
      continue;
    }
    pmf::v1::AnalyzeRequest request;
    request.set_image(*bytes);
    if (options.camera) *request.mutable_camera() = *options.camera;
    pmf::v1::AnalyzeResponse response;
    grpc::ClientContext context;
    SetDeadline(context, options.connection.timeout_s);
    const grpc::Status status = stub->Analyze(&context, request, &response);
    if (IsUnreachable(status)) {
      PrintError(Unreachable(options.connection.server, status));
      return kExitFailure;
    }
    if (!status.ok()) {
      PrintError(image + ": " + CodeName(status.error_code()) + ": " + status.error_message());
      exit_code = kExitFailure;
      continue;
    }
    if (options.json) {
      if (!PrintJson(response, error)) {
        PrintError(error);
        exit_code = kExitFailure;
      }
    } else {
      PrintSummary(image, response);
    }
    if (options.annotate_dir &&
        !WriteAnnotated(image, *bytes, response, *options.annotate_dir, options.drawing, error)) {
      PrintError(error);
      exit_code = kExitFailure;
    }
  }
  return exit_code;
}

int RunHealth(const CliOptions& options) {
  auto stub = grpc::health::v1::Health::NewStub(MakeChannel(options.connection.server));
  grpc::health::v1::HealthCheckRequest request;
  grpc::health::v1::HealthCheckResponse response;
  grpc::ClientContext context;
  SetDeadline(context, options.connection.timeout_s);
  const grpc::Status status = stub->Check(&context, request, &response);
  if (IsUnreachable(status) || status.error_code() == grpc::StatusCode::DEADLINE_EXCEEDED) {
    PrintError(Unreachable(options.connection.server, status));
    return kExitFailure;
  }
  if (!status.ok()) {
    PrintError("health check failed: " + CodeName(status.error_code()) + ": " +
               status.error_message());
    return kExitFailure;
  }
  std::cout << grpc::health::v1::HealthCheckResponse::ServingStatus_Name(response.status()) << "\n";
  return response.status() == grpc::health::v1::HealthCheckResponse::SERVING ? 0 : kExitFailure;
}

// `pmf calibrate`'s Analyze: the same channel, deadline, errors and wire
// conversion as `pmf analyze`; keypoints only.
AnalyzeImageFn MakeCalibrationAnalyzer(const std::string& server, double timeout_s) {
  std::shared_ptr<pmf::v1::PeopleManagement::Stub> stub =
      pmf::v1::PeopleManagement::NewStub(MakeChannel(server));
  return [stub, server, timeout_s](const std::string& image) -> core::StatusOr<AnalyzedImage> {
    std::string error;
    const std::optional<std::string> bytes = ReadFile(image, error);
    if (!bytes) return absl::NotFoundError(error);
    pmf::v1::AnalyzeRequest request;
    request.set_image(*bytes);
    request.add_features(pmf::v1::FEATURE_KEYPOINTS);
    pmf::v1::AnalyzeResponse response;
    grpc::ClientContext context;
    SetDeadline(context, timeout_s);
    const grpc::Status status = stub->Analyze(&context, request, &response);
    if (IsUnreachable(status)) return absl::UnavailableError(Unreachable(server, status));
    if (!status.ok()) {
      return absl::UnknownError(image + ": " + CodeName(status.error_code()) + ": " +
                                status.error_message());
    }
    AnalyzedImage analyzed{response.image_width(), response.image_height(), {}};
    for (const pmf::v1::Person& wire : response.people()) {
      analyzed.people.push_back(BodyFromWire(wire));
    }
    return analyzed;
  };
}

}  // namespace
}  // namespace pmf::client

int main(int argc, char** argv) {
  namespace client = pmf::client;
  const bool analyze_or_health = argc >= 2 && (std::string_view(argv[1]) == "analyze" ||
                                               std::string_view(argv[1]) == "health");
  if (argc >= 2 && (std::string_view(argv[1]) == "-h" || std::string_view(argv[1]) == "--help" ||
                    std::string_view(argv[1]) == "help" ||
                    (analyze_or_health && client::WantsHelp(argc, argv)))) {
    std::cout << client::kUsage;
    return 0;
  }
  if (argc >= 2 && std::string_view(argv[1]) == "faces") return client::RunFacesCommand(argc, argv);
  if (argc >= 2 && std::string_view(argv[1]) == "video") return client::RunVideoCommand(argc, argv);
  if (argc >= 2 && std::string_view(argv[1]) == "target") {
    return client::RunTargetCommand(argc, argv);
  }
  if (argc >= 2 && std::string_view(argv[1]) == "identify") {
    return client::RunIdentifyCommand(argc, argv);
  }
  if (argc >= 2 && std::string_view(argv[1]) == "calibrate") {
    return client::RunCalibrateCommand(argc, argv, client::MakeCalibrationAnalyzer);
  }
  client::CliOptions options;
  if (const std::string error = client::ParseArgs(argc, argv, options); !error.empty()) {
    client::PrintError(error + " (see pmf --help)");
    return client::kExitUsage;
  }
  return options.command == "health" ? client::RunHealth(options) : client::RunAnalyze(options);
}
