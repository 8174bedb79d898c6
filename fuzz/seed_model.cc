#include "fuzz/seed_model.h"

#include <cstdio>
#include <cstdlib>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "fuzz/rpc_harness.h"
#include "pmf/core/paths.h"
#include "pmf/v1/following.grpc.pb.h"
#include "synthetic_turn.h"

namespace pmf::fuzz {
namespace {

namespace synthetic = target_id::synthetic;

[[noreturn]] void CannotMakeModel(const std::string& why) {
  std::fprintf(stderr, "pmf fuzz: cannot make the target model: %s\n", why.c_str());
  std::abort();
}

pmf::v1::TargetFrame FrameOf(const target_id::TurnFrame& turn) {
  pmf::v1::TargetFrame frame;
  std::vector<unsigned char> png;
  cv::imencode(".png", turn.bgr, png);
  frame.mutable_image()->set_encoded(std::string(png.begin(), png.end()));
  pmf::v1::DepthImage* depth = frame.mutable_depth()->mutable_depth();
  depth->set_width(turn.depth_m.cols);
  depth->set_height(turn.depth_m.rows);
  depth->set_format(pmf::v1::DEPTH_FORMAT_FLOAT32_M);
  const cv::Mat packed = turn.depth_m.clone();
  depth->set_data(reinterpret_cast<const char*>(packed.data), packed.total() * sizeof(float));
  return frame;
}

std::string MakeModel() {
  auto appearances = synthetic::LoadAppearances(PMF_IDENTIFY_LABELS, core::DataDir());
  if (!appearances.ok() || appearances->empty()) CannotMakeModel(appearances.status().ToString());
  auto wall = synthetic::LoadBackground(core::DataDir() / "face-api" / "sample2.jpg", {640, 480});
  if (!wall.ok()) CannotMakeModel(wall.status().ToString());
  const auto stub = pmf::v1::PersonFollowing::NewStub(FuzzServerChannel());
  grpc::ClientContext context;
  pmf::v1::TargetModel model;
  auto writer = stub->CreateTargetModel(&context, &model);
  const std::vector<target_id::TurnFrame> turn =
      synthetic::MakeTurn(appearances->front(), *wall, /*frames=*/36, /*seed=*/7);
  for (std::size_t i = 0; i < turn.size(); ++i) {
    pmf::v1::TargetFrame frame = FrameOf(turn[i]);
    if (i == 0) frame.set_model_name("fuzz target");
    if (!writer->Write(frame)) break;
  }
  writer->WritesDone();
  const grpc::Status status = writer->Finish();
  if (!status.ok()) CannotMakeModel(status.error_message());
  if (model.model_id().size() != sizeof(kSeedModelId) - 1) {
    CannotMakeModel("its id \"" + model.model_id() + "\" is not UUID-sized");
  }
  return model.model_id();
}

}  // namespace

const std::string& FuzzTargetModelId() {
  static const std::string id = MakeModel();
  return id;
}

void SubstituteModelId(const std::string& id, std::string& bytes) {
  const std::string_view seed(kSeedModelId);
  for (std::size_t at = bytes.find(seed); at != std::string::npos; at = bytes.find(seed, at)) {
    bytes.replace(at, seed.size(), id);
    at += id.size();
  }
}

}  // namespace pmf::fuzz
