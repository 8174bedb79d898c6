// Domain types <-> pmf.v1 messages, in one place. Requests become a BGR image
// (through pmf::core's checked decoders); pipeline results become responses.
#pragma once

#include <cstdint>

#include <opencv2/core.hpp>

#include "pmf/core/image.h"
#include "pmf/core/person.h"
#include "pmf/core/status.h"
#include "pmf/pipeline/pipeline.h"
#include "pmf/v1/common.pb.h"
#include "pmf/v1/people.pb.h"
#include "pmf/v1/people_service.pb.h"

namespace pmf::server {

// [ms] since the Unix epoch, the wall clock: the time of a request that
// carries no timestamp, and of records the services create.
std::int64_t NowMs();

// PIXEL_FORMAT_UNSPECIFIED and values this build does not know are INVALID_ARGUMENT.
core::StatusOr<core::PixelFormat> FromProto(pmf::v1::PixelFormat format);

// Raw pixels -> 8-bit BGR (copies). INVALID_ARGUMENT / RESOURCE_EXHAUSTED as
// core::ImageFromRaw.
core::StatusOr<cv::Mat> ImageFromRaw(const pmf::v1::RawImage& raw, const core::ImageLimits& limits);

// The request's `image` or `raw` -> 8-bit BGR. INVALID_ARGUMENT when neither
// is set or the data is bad, RESOURCE_EXHAUSTED over `limits`.
core::StatusOr<cv::Mat> ImageFromRequest(const pmf::v1::AnalyzeRequest& request,
                                         const core::ImageLimits& limits);

// Same for an ImageData (LearnFace, following).
core::StatusOr<cv::Mat> ImageFromImageData(const pmf::v1::ImageData& image,
                                           const core::ImageLimits& limits);

void ToProto(const core::Box& box, pmf::v1::BoundingBox* out);

// Keypoints (all 18, named, in core::KeypointId order), box and score. Fields
// of later stages are left unset.
void ToProto(const core::Person& person, pmf::v1::Person* out);

pmf::v1::Posture ToProto(geometry::Posture posture);
pmf::v1::Gesture ToProto(geometry::Gesture gesture);
pmf::v1::ColorFamily ToProto(color::ColorFamily family);

// The body plus every stage's result the pipeline produced; unset otherwise.
// Score, attending, how they were obtained and the head's angles.
void ToProto(const social::Attention& attention, pmf::v1::Attention* out);
void ToProto(const pipeline::PersonAnalysis& person, pmf::v1::Person* out);
void ToProto(const pipeline::FaceResult& face, pmf::v1::Face* out);
// created = first seen, last_seen = last seen (ms since the Unix epoch).
void ToProto(const face_gallery::Identity& identity, pmf::v1::FaceIdentity* out);

// `features` (empty = all) and `camera` -> what the pipeline runs. Call after
// the request's fields were validated.
core::StatusOr<pipeline::AnalyzeOptions> OptionsFromRequest(const pmf::v1::AnalyzeRequest& request);

// People, image size, timings and model versions; appends to what `out` holds.
void ToProto(const pipeline::FrameAnalysis& analysis, pmf::v1::AnalyzeResponse* out);
// The same without the people (a stream's frame reports them tracked).
void FrameInfoToProto(const pipeline::FrameAnalysis& analysis, pmf::v1::AnalyzeResponse* out);

}  // namespace pmf::server
