#include "server/analyze_request.h"

#include <cmath>

#include <google/protobuf/util/time_util.h>

#include "absl/strings/str_cat.h"
#include "pmf/stream/streams.h"
#include "server/proto_convert.h"

namespace pmf::server {
namespace {

using google::protobuf::util::TimeUtil;

core::Status ValidateFeatures(const google::protobuf::RepeatedField<int>& features) {
  for (int i = 0; i < features.size(); ++i) {
    const int value = features.Get(i);
    if (value == pmf::v1::FEATURE_UNSPECIFIED || !pmf::v1::Feature_IsValid(value)) {
      return absl::InvalidArgumentError(
          absl::StrCat("features[", i, "] = ", value,
                       " is not a known Feature; leave `features` empty to compute everything"));
    }
  }
  return absl::OkStatus();
}

core::Status ValidateCamera(const pmf::v1::AnalyzeRequest& request) {
  if (!request.has_camera()) return absl::OkStatus();
  const double fov = request.camera().horizontal_fov_deg();
  // 0 = server default; a pinhole camera sees strictly less than 180 degrees.
  if (!std::isfinite(fov) || fov < 0.0 || fov >= 180.0) {
    return absl::InvalidArgumentError(absl::StrCat("camera.horizontal_fov_deg = ", fov,
                                                   " must be in [0, 180) degrees (0 = default)"));
  }
  const double height = request.camera().height_m();
  if (!std::isfinite(height) || height < 0.0 || height > 10.0) {
    return absl::InvalidArgumentError(
        absl::StrCat("camera.height_m = ", height, " must be in [0, 10] metres (0 = default)"));
  }
  // Pepper's head pitches between about -40 and +36 degrees; past 60 the
  // floor or ceiling fills the view and a levelled image is mostly empty.
  const double pitch = request.camera().pitch_deg();
  if (!std::isfinite(pitch) || std::abs(pitch) > 60.0) {
    return absl::InvalidArgumentError(absl::StrCat(
        "camera.pitch_deg = ", pitch, " must be in [-60, 60] degrees (> 0 = looking down)"));
  }
  return absl::OkStatus();
}

core::Status ValidateTimestamp(const pmf::v1::AnalyzeRequest& request) {
  if (!request.has_timestamp()) return absl::OkStatus();
  const auto& t = request.timestamp();
  if (t.seconds() < TimeUtil::kTimestampMinSeconds ||
      t.seconds() > TimeUtil::kTimestampMaxSeconds || t.nanos() < 0 || t.nanos() > 999'999'999) {
    return absl::InvalidArgumentError(
        "timestamp is outside the range google.protobuf.Timestamp allows");
  }
  return absl::OkStatus();
}

}  // namespace

bool WantsTracking(const pmf::v1::AnalyzeRequest& request) {
  if (request.features().empty()) return true;
  for (const int feature : request.features()) {
    if (feature == pmf::v1::FEATURE_TRACKING) return true;
  }
  return false;
}

core::Status ValidateAnalyzeRequest(const pmf::v1::AnalyzeRequest& request) {
  PMF_RETURN_IF_ERROR(ValidateFeatures(request.features()));
  PMF_RETURN_IF_ERROR(stream::ValidateStreamIdLength(request.stream_id()));
  if (!request.features().empty() && WantsTracking(request) && request.stream_id().empty()) {
    return absl::InvalidArgumentError(
        "FEATURE_TRACKING needs a stream_id: tracks belong to one camera stream");
  }
  PMF_RETURN_IF_ERROR(ValidateCamera(request));
  return ValidateTimestamp(request);
}

std::int64_t FrameTimeMs(const pmf::v1::AnalyzeRequest& request) {
  return request.has_timestamp() ? TimeUtil::TimestampToMilliseconds(request.timestamp()) : NowMs();
}

}  // namespace pmf::server
