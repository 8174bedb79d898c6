#include "social_stage.h"

#include <algorithm>
#include <cstdint>
#include <memory>
#include <numbers>
#include <numeric>
#include <string>
#include <vector>

#include "pmf/core/paths.h"
#include "pmf/face/face_mesh.h"
#include "pmf/face/face_mesh_opencv.h"
#include "pmf/geometry/camera.h"
#include "pmf/geometry/default_profile.h"
#include "pmf/geometry/gesture.h"
#include "pmf/nn/xnnpack_graph.h"
#include "pmf/social/head_orientation.h"
#include "pmf/stream/social_events.h"

namespace pmf::bench {
namespace {

constexpr std::int64_t kFrameMs = 100;  // 10 Hz
constexpr int kWarmUpFrames = 30;       // 3 s: the 2 s waving window is full

// The average adult `distance_m` ahead, facing the camera, the right hand
// held up (elbow out at shoulder height, forearm upright) or down.
pipeline::PersonAnalysis Person(double distance_m, bool hand_up) {
  geometry::Body body = geometry::AverageAdultKeypoints();
  if (hand_up) {
    auto at = [&body](core::KeypointId id) -> geometry::BodyPoint& {
      return body[static_cast<std::size_t>(id)];
    };
    const geometry::BodyPoint shoulder = at(core::KeypointId::kRightShoulder);
    at(core::KeypointId::kRightElbow) = {shoulder.left - 0.2, shoulder.up, 0.0};
    at(core::KeypointId::kRightWrist) = {shoulder.left - 0.2, shoulder.up + 0.25, 0.0};
  }
  const geometry::CameraModel pepper{640, 480,
                                     geometry::DegToRad(geometry::kPepperHorizontalFovDeg),
                                     geometry::kPepperCameraHeightM};
  pipeline::PersonAnalysis person;
  person.body = geometry::ProjectBody(pepper, {distance_m, 0.0, std::numbers::pi}, body);
  person.arms = geometry::ClassifyGestures(person.body, geometry::GestureConfig{});
  person.position.emplace();
  person.position->x = distance_m;
  person.position->distance = distance_m;
  person.attention = social::Attention{.score = 0.9, .attending = true};
  return person;
}

}  // namespace

Summary TimeSocialEvents(int people, int runs) {
  stream::SocialEvents social;
  const stream::SocialConfig config;
  std::vector<pipeline::PersonAnalysis> seen;
  std::vector<std::string> ids;
  for (int i = 0; i < people; ++i) {
    seen.push_back(Person(1.0 + 2.0 * i / std::max(people - 1, 1), i % 2 == 0));
    ids.push_back("track-" + std::to_string(i));
  }
  std::vector<double> per_person_ms;
  for (int frame = 0; frame < kWarmUpFrames + runs; ++frame) {
    std::vector<stream::SocialEvent> events;
    events.reserve(static_cast<std::size_t>(people));  // allocated outside the timing
    const std::int64_t t_ms = frame * kFrameMs;
    const double ms = Time([&] {
      for (int i = 0; i < people; ++i) {
        social.Observe(ids[static_cast<std::size_t>(i)], t_ms, config,
                       seen[static_cast<std::size_t>(i)], &events);
      }
    });
    if (frame >= kWarmUpFrames) per_person_ms.push_back(ms / people);
  }
  return Summarise(per_person_ms);
}

namespace {

// The face mesh's network alone on one crop's input, on the calling thread and
// with a pool of the machine's threads (XnnpackGraph::Invoke: the pool or the
// caller, whichever has lately been faster), alternating.
core::Status TimeMeshThreads(int runs, std::vector<double>* caller, std::vector<double>* pool) {
  PMF_ASSIGN_OR_RETURN(nn::FlatModel model, nn::LoadFlatModel(core::ModelsDir() / "facemesh.xnn"));
  PMF_ASSIGN_OR_RETURN(nn::XnnpackThreadpool threads, nn::MakeXnnpackThreadpool(0));
  PMF_ASSIGN_OR_RETURN(
      std::unique_ptr<nn::XnnpackGraph> graph,
      nn::XnnpackGraph::Create(std::make_shared<const nn::FlatModel>(std::move(model)),
                               face::kFaceMeshInputSide, face::kFaceMeshInputSide, threads));
  std::fill_n(graph->input(), face::kFaceMeshInputSide * face::kFaceMeshInputSide * 3, 0.5f);
  core::Status status;
  for (int run = 0; run < runs; ++run) {
    caller->push_back(Time([&] { status.Update(graph->InvokeOnCaller()); }));
    pool->push_back(Time([&] { status.Update(graph->Invoke()); }));
  }
  return status;
}

}  // namespace

core::StatusOr<HeadOrientationCosts> TimeHeadOrientation(pose::MoveNetDetector& detector,
                                                         const std::vector<cv::Mat>& images,
                                                         int runs) {
  PMF_ASSIGN_OR_RETURN(std::unique_ptr<face::FaceMesh> mesh, face::FaceMesh::Create());
  face::FaceMesh& xnnpack_mesh = *mesh;
  const social::HeadOrientation orientation(std::move(mesh));
  // The peer: the same network's ONNX file through OpenCV dnn, same crops.
  PMF_ASSIGN_OR_RETURN(std::unique_ptr<face::OpenCvFaceMesh> opencv_mesh,
                       face::OpenCvFaceMesh::Create());
  const social::AttentionConfig config;
  social::AttentionConfig one_pass_config;
  one_pass_config.mesh_passes = 1;
  std::vector<double> per_face, one_pass, on_stream, solve, mesh_xnnpack, mesh_opencv, caller, pool;
  HeadOrientationCosts costs;
  std::int64_t passes = 0;  // mesh runs of the faces' first, untimed estimates
  std::int64_t stream_passes = 0;
  for (const cv::Mat& image : images) {
    geometry::CameraModel camera;
    camera.image_width = image.cols;
    camera.image_height = image.rows;
    const social::Pinhole pinhole{camera.FocalLengthPx(), camera.CentreXPx(), camera.CentreYPx()};
    PMF_ASSIGN_OR_RETURN(const std::vector<core::Person> people, detector.Detect(image));
    for (const core::Person& person : people) {
      // Only the faces the mesh answers for: the rest cost the keypoint cues.
      const std::int64_t runs_before = orientation.MeshRuns();
      PMF_ASSIGN_OR_RETURN(std::optional<social::Attention> first,
                           orientation.Estimate(image, person, pinhole, config));
      if (!first || !first->head) continue;
      ++costs.faces;
      passes += orientation.MeshRuns() - runs_before;
      const std::optional<face::FaceCrop> crop = social::MeshCropFromHead(person, config);
      if (!crop) return absl::InternalError("a face the mesh answered for has no crop");
      PMF_ASSIGN_OR_RETURN(
          const social::StreamLook look,
          orientation.EstimateOnStream(image, person, pinhole, config, std::nullopt));
      const std::int64_t stream_before = orientation.MeshRuns();
      PMF_RETURN_IF_ERROR(
          orientation.EstimateOnStream(image, person, pinhole, config, look.next_crop).status());
      stream_passes += orientation.MeshRuns() - stream_before;
      // Interleaved, so that the machine's load falls on all four alike.
      for (int run = 0; run < runs; ++run) {
        core::Status status;
        per_face.push_back(
            Time([&] { status = orientation.Estimate(image, person, pinhole, config).status(); }));
        mesh_xnnpack.push_back(
            Time([&] { status.Update(xnnpack_mesh.Run(image, *crop).status()); }));
        mesh_opencv.push_back(
            Time([&] { status.Update(opencv_mesh->Run(image, *crop).status()); }));
        PMF_RETURN_IF_ERROR(status);
        one_pass.push_back(Time([&] {
          status = orientation.Estimate(image, person, pinhole, one_pass_config).status();
        }));
        on_stream.push_back(Time([&] {
          status.Update(orientation.EstimateOnStream(image, person, pinhole, config, look.next_crop)
                            .status());
        }));
        PMF_RETURN_IF_ERROR(status);
      }
      // The pose solver alone (line of sight, Kabsch on the 468 points), on
      // the canonical face seen looking at the camera.
      social::MeshPoints points;
      for (std::size_t i = 0; i < points.size(); ++i) {
        const cv::Point3f& p = social::CanonicalMeshFace()[i];
        points[i] =
            cv::Point3f(image.cols * 0.5f + p.x * 0.3f, image.rows * 0.5f + p.y * 0.3f, p.z * 0.3f);
      }
      for (int run = 0; run < runs; ++run) {
        solve.push_back(Time([&] { (void)social::SolveHeadAngles(points, pinhole); }));
      }
    }
  }
  if (costs.faces == 0) return absl::FailedPreconditionError("no face for the face mesh");
  PMF_RETURN_IF_ERROR(TimeMeshThreads(runs * costs.faces, &caller, &pool));
  costs.mean_passes = static_cast<double>(passes) / costs.faces;
  costs.stream_passes = static_cast<double>(stream_passes) / costs.faces;
  costs.on_stream = Summarise(on_stream);
  costs.per_face_mean_ms =
      std::accumulate(per_face.begin(), per_face.end(), 0.0) / static_cast<double>(per_face.size());
  costs.per_face = Summarise(per_face);
  costs.one_pass = Summarise(one_pass);
  costs.solve = Summarise(solve);
  costs.mesh_xnnpack = Summarise(mesh_xnnpack);
  costs.mesh_opencv = Summarise(mesh_opencv);
  costs.network_caller = Summarise(caller);
  costs.network_pool = Summarise(pool);
  return costs;
}

}  // namespace pmf::bench
