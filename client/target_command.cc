#include "target_command.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include <google/protobuf/util/time_util.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "cli_args.h"
#include "client_rpc.h"
#include "id_prefix.h"
#include "pmf/v1/following.grpc.pb.h"
#include "pmf/v1/people_service.grpc.pb.h"
#include "wire_people.h"

namespace pmf::client {
namespace {

namespace fs = std::filesystem;
using google::protobuf::util::TimeUtil;

constexpr std::string_view kTargetUsage =
    "usage: pmf target create NAME DIR   a recorded 360-degree turn -> a target model\n"
    "       pmf target list              every target model the server has\n"
    "       pmf target delete ID     ID: a model id, or any unique start of one\n"
    "  DIR: colour frames (*.png, *.jpg) in name order, each with <stem>.depth.png\n"
    "       (16-bit PNG, millimetres, 0 = no depth) registered to it\n"
    "  --server ADDR      pmf-server address (default 127.0.0.1:50051)\n"
    "  --timeout SECONDS  deadline of each call (default 30; create: 30 + 1 per frame)\n";

constexpr std::string_view kIdentifyUsage =
    "usage: pmf identify MODEL_ID IMAGE --depth DEPTH.png [--box X,Y,W,H]...\n"
    "  which person in IMAGE is the target of MODEL_ID (scores >= 1 are the target)\n"
    "  --depth FILE       16-bit PNG depth in millimetres registered to IMAGE\n"
    "  --box X,Y,W,H      a candidate's box [px]; without any, the people that\n"
    "                     the server's Analyze finds in IMAGE\n"
    "  --server ADDR      pmf-server address (default 127.0.0.1:50051)\n"
    "  --timeout SECONDS  deadline of each call (default 30)\n";

struct Words {
  std::vector<std::string> words;
  std::vector<std::string> boxes;  // identify --box values
  std::string depth;               // identify --depth
  ConnectionOptions connection;
};

// Returns an error message, empty on success.
std::string ParseWords(int argc, char** argv, Words& out) {
  for (int i = 2; i < argc; ++i) {
    const CliArg parsed = SplitArg(argv[i]);
    const std::string& arg = parsed.name;
    auto value = [&](std::string& v) { return TakeValue(argv, argc, &i, parsed, v); };
    std::string text;
    if (const auto error = ParseConnectionOption(arg, value, out.connection)) {
      if (!error->empty()) return *error;
    } else if (arg == "--box") {
      if (!value(text)) return "--box needs X,Y,W,H";
      out.boxes.push_back(text);
    } else if (arg == "--depth") {
      if (!value(out.depth) || out.depth.empty()) return "--depth needs a file";
    } else if (arg.rfind("--", 0) == 0) {
      return "unknown option '" + arg + "'";
    } else {
      out.words.push_back(arg);
    }
  }
  return "";
}

// 16-bit PNG [mm] -> DepthImage UINT16_MM; an error message when it is not one.
std::string ReadDepth(const fs::path& path, pmf::v1::DepthImage* out) {
  const cv::Mat mm = [&] {
    SilencedStderr quiet;  // libpng's "libpng error: ..." of a damaged file
    // The stored raster, as the server decodes the colour image (EXIF
    // orientation ignored, docs/api.md), so the two keep the same grid.
    return cv::imread(path.string(), cv::IMREAD_ANYDEPTH | cv::IMREAD_IGNORE_ORIENTATION);
  }();
  if (mm.empty()) {
    std::error_code ec;
    if (!fs::exists(path, ec)) return "cannot read depth " + path.string() + ": no such file";
    return "cannot read depth " + path.string() + ": not a PNG OpenCV can decode";
  }
  if (mm.type() != CV_16UC1) return path.string() + " is not a 16-bit single-channel PNG";
  out->set_width(mm.cols);
  out->set_height(mm.rows);
  out->set_format(pmf::v1::DEPTH_FORMAT_UINT16_MM);
  const cv::Mat packed = mm.isContinuous() ? mm : mm.clone();
  out->set_data(reinterpret_cast<const char*>(packed.data), packed.total() * packed.elemSize());
  return "";
}

// The colour frames of a turn directory, in name order.
std::vector<fs::path> TurnFrames(const fs::path& dir, std::string& error) {
  std::vector<fs::path> frames;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const fs::path& path = entry.path();
    const std::string name = path.filename().string();
    const std::string ext = path.extension().string();
    if (name.find(".depth.") != std::string::npos) continue;
    if (ext == ".png" || ext == ".jpg" || ext == ".jpeg") frames.push_back(path);
  }
  if (ec) error = "cannot list " + dir.string() + ": " + ec.message();
  std::sort(frames.begin(), frames.end());
  if (error.empty() && frames.empty()) error = "no *.png or *.jpg frames in " + dir.string();
  return frames;
}

void PrintModel(const pmf::v1::TargetModel& model) {
  std::cout << model.model_id() << "  " << model.name() << "  "
            << Counted(model.num_model_images(), "model image") << " of "
            << Counted(model.num_frames_received(), "frame") << "  "
            << Counted(model.num_representatives(), "representative") << "  created "
            << TimeUtil::ToString(model.created()) << "\n";
}

class TargetClient {
 public:
  explicit TargetClient(const Words& options)
      : options_(options),
        channel_(MakeChannel(options.connection.server)),
        stub_(pmf::v1::PersonFollowing::NewStub(channel_)) {}

  int Create(const std::string& name, const fs::path& dir) {
    std::string error;
    const std::vector<fs::path> frames = TurnFrames(dir, error);
    if (!error.empty()) return Fail(error);
    grpc::ClientContext context;
    // Building the model matches every frame against every model image.
    SetDeadline(context, options_.connection.timeout_s + static_cast<double>(frames.size()));
    pmf::v1::TargetModel model;
    auto writer = stub_->CreateTargetModel(&context, &model);
    for (std::size_t i = 0; i < frames.size(); ++i) {
      pmf::v1::TargetFrame frame;
      if (i == 0) frame.set_model_name(name);
      const auto bytes = ReadFile(frames[i].string(), error);
      if (!bytes) break;
      frame.mutable_image()->set_encoded(*bytes);
      fs::path depth = frames[i];
      depth.replace_extension(".depth.png");
      error = ReadDepth(depth, frame.mutable_depth()->mutable_depth());
      if (!error.empty() || !writer->Write(frame)) break;
    }
    if (!error.empty()) {
      context.TryCancel();
      writer->Finish();
      return Fail(error);
    }
    writer->WritesDone();
    const grpc::Status status = writer->Finish();
    if (!status.ok()) return Fail(DescribeFailure(options_.connection.server, status));
    PrintModel(model);
    return 0;
  }

  int List() {
    grpc::ClientContext context;
    SetDeadline(context, options_.connection.timeout_s);
    pmf::v1::ListTargetModelsResponse response;
    const grpc::Status status = stub_->ListTargetModels(&context, {}, &response);
    if (!status.ok()) return Fail(DescribeFailure(options_.connection.server, status));
    for (const auto& model : response.models()) PrintModel(model);
    std::cout << Counted(response.models_size(), "model") << "\n";
    return 0;
  }

  int Delete(const std::string& given) {
    std::string id;
    if (!FullId(given, id)) return kExitFailure;
    grpc::ClientContext context;
    SetDeadline(context, options_.connection.timeout_s);
    pmf::v1::DeleteTargetModelRequest request;
    request.set_model_id(id);
    pmf::v1::DeleteTargetModelResponse response;
    const grpc::Status status = stub_->DeleteTargetModel(&context, request, &response);
    if (!status.ok()) return Fail(DescribeFailure(options_.connection.server, status));
    std::cout << "deleted " << id << "\n";
    return 0;
  }

  int Identify(const std::string& model_id, const std::string& image_path) {
    std::string error;
    const auto image = ReadFile(image_path, error);
    if (!image) return Fail(error);
    pmf::v1::IdentifyRequest request;
    request.set_model_id(model_id);
    request.mutable_image()->set_encoded(*image);
    error = ReadDepth(options_.depth, request.mutable_depth()->mutable_depth());
    if (!error.empty()) return Fail(error);
    for (const std::string& text : options_.boxes) {
      const auto box = ParseBox(text);
      if (!box) return Fail("--box needs X,Y,W,H with W, H > 0, got '" + text + "'");
      *request.add_candidates() = *box;
    }
    if (request.candidates_size() == 0 && !AddPeopleFromAnalyze(*image, &request)) {
      return kExitFailure;
    }
    grpc::ClientContext context;
    SetDeadline(context, options_.connection.timeout_s);
    pmf::v1::IdentifyResponse response;
    const grpc::Status status = stub_->Identify(&context, request, &response);
    if (!status.ok()) return Fail(DescribeFailure(options_.connection.server, status));
    for (const auto& score : response.scores()) {
      const auto& box = request.candidates(score.candidate_index());
      std::printf(
          "candidate %d  box %.0f,%.0f,%.0f,%.0f  distance %.2f m  %d matches / "
          "threshold %.1f = score %.2f%s\n",
          score.candidate_index(), box.x(), box.y(), box.width(), box.height(), score.distance(),
          score.matches(), score.threshold(), score.score(),
          score.candidate_index() == response.target_index() ? "  <- target" : "");
    }
    if (response.target_index() < 0) std::printf("the target is not among the candidates\n");
    return 0;
  }

 private:
  int Fail(const std::string& message) {
    PrintError(message);
    return kExitFailure;
  }

  // `id` = the model `given` is the id or unique id prefix of; false (after
  // printing why) when the list fails or several ids start with it.
  bool FullId(const std::string& given, std::string& id) {
    grpc::ClientContext context;
    SetDeadline(context, options_.connection.timeout_s);
    pmf::v1::ListTargetModelsResponse response;
    const grpc::Status status = stub_->ListTargetModels(&context, {}, &response);
    if (!status.ok()) {
      PrintError(DescribeFailure(options_.connection.server, status));
      return false;
    }
    std::vector<std::string> ids;
    for (const auto& model : response.models()) ids.push_back(model.model_id());
    const ResolvedId resolved = ResolveIdPrefix(given, ids, "models");
    if (!resolved.error.empty()) {
      PrintError(resolved.error);
      return false;
    }
    id = resolved.id;
    return true;
  }

  // Candidates = the people Analyze finds (pose only) in the same image.
  bool AddPeopleFromAnalyze(const std::string& image, pmf::v1::IdentifyRequest* request) {
    auto people = pmf::v1::PeopleManagement::NewStub(channel_);
    pmf::v1::AnalyzeRequest analyze;
    analyze.set_image(image);
    analyze.add_features(pmf::v1::FEATURE_KEYPOINTS);
    pmf::v1::AnalyzeResponse response;
    grpc::ClientContext context;
    SetDeadline(context, options_.connection.timeout_s);
    const grpc::Status status = people->Analyze(&context, analyze, &response);
    if (!status.ok()) {
      PrintError(DescribeFailure(options_.connection.server, status));
      return false;
    }
    for (const auto& person : response.people()) *request->add_candidates() = person.bbox();
    if (request->candidates_size() == 0) {
      PrintError("nobody found in the image; give candidates with --box X,Y,W,H");
      return false;
    }
    return true;
  }

  const Words& options_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<pmf::v1::PersonFollowing::Stub> stub_;
};

// One line, like every other error; the usage itself is what --help prints.
int Usage(std::string_view command, const std::string& error) {
  PrintError(error + " (see pmf " + std::string(command) + " --help)");
  return kExitUsage;
}

}  // namespace

int RunTargetCommand(int argc, char** argv) {
  if (WantsHelp(argc, argv)) {
    std::cout << kTargetUsage;
    return 0;
  }
  Words options;
  std::string error = ParseWords(argc, argv, options);
  if (error.empty() && !options.boxes.empty()) error = "--box is for pmf identify";
  if (error.empty() && options.words.empty()) error = "target needs a subcommand";
  if (!error.empty()) return Usage("target", error);
  const std::string& verb = options.words.front();
  const std::size_t args = options.words.size() - 1;
  TargetClient client(options);
  if (verb == "create" && args == 2) return client.Create(options.words[1], options.words[2]);
  if (verb == "list" && args == 0) return client.List();
  if (verb == "delete" && args == 1) return client.Delete(options.words[1]);
  if (verb == "help") {
    std::cout << kTargetUsage;
    return 0;
  }
  return Usage("target", "bad arguments for 'target " + verb + "'");
}

int RunIdentifyCommand(int argc, char** argv) {
  if (WantsHelp(argc, argv)) {
    std::cout << kIdentifyUsage;
    return 0;
  }
  Words options;
  std::string error = ParseWords(argc, argv, options);
  if (error.empty() && options.words.size() != 2) error = "identify needs MODEL_ID and IMAGE";
  if (error.empty() && options.depth.empty()) error = "identify needs --depth DEPTH.png";
  if (!error.empty()) return Usage("identify", error);
  TargetClient client(options);
  return client.Identify(options.words[0], options.words[1]);
}

}  // namespace pmf::client
