// pmf-fuzz-seeds DIR: writes the seed corpus of each fuzz target under
// DIR/<target>/ from the real test photos (scripts/setup puts them in the
// cache): one well-formed request per RPC, plus a few near-misses. The
// corpus is checked in (fuzz/corpus); run this again when a request format
// changes. Photos are scaled down so each seed stays a few KB and a fuzz
// execution stays cheap.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "fuzz/rpc_harness.h"
#include "fuzz/seed_model.h"
#include "pmf/core/paths.h"
#include "pmf/v1/following.pb.h"
#include "pmf/v1/people_service.pb.h"

namespace {

namespace fs = std::filesystem;
using pmf::fuzz::FuzzCall;

cv::Mat Photo(const std::string& relative, cv::Size size) {
  const cv::Mat full = cv::imread((pmf::core::DataDir() / relative).string(), cv::IMREAD_COLOR);
  if (full.empty()) {
    std::fprintf(stderr, "pmf-fuzz-seeds: cannot read %s (run scripts/setup)\n", relative.c_str());
    std::exit(1);
  }
  cv::Mat small;
  cv::resize(full, small, size, 0, 0, cv::INTER_AREA);
  return small;
}

std::string Encode(const cv::Mat& image, const std::string& extension,
                   const std::vector<int>& parameters = {}) {
  std::vector<unsigned char> bytes;
  cv::imencode(extension, image, bytes, parameters);
  return {bytes.begin(), bytes.end()};
}

std::string Jpeg(const cv::Mat& image) {
  return Encode(image, ".jpg", {cv::IMWRITE_JPEG_QUALITY, 70});
}

// An APP1 "Exif" segment: a little-endian TIFF with one IFD entry, 0x0112
// Orientation (SHORT, count 1) = `orientation`.
std::string ExifOrientationApp1(char orientation) {
  const std::string tiff = std::string("II*\0\x08\0\0\0\x01\0\x12\x01\x03\0\x01\0\0\0", 18) +
                           orientation + std::string(7, '\0');  // value padded, no next IFD
  const std::string payload = std::string("Exif\0\0", 6) + tiff;
  const std::size_t length = payload.size() + 2;  // the length field counts itself
  return std::string("\xFF\xE1", 2) + static_cast<char>(length >> 8) +
         static_cast<char>(length & 0xFF) + payload;
}

void Write(const fs::path& dir, const std::string& name, const std::string& bytes) {
  fs::create_directories(dir);
  std::ofstream(dir / name, std::ios::binary) << bytes;
}

template <typename Message>
std::string Bytes(const Message& message) {
  return message.SerializeAsString();
}

FuzzCall Call(int rpc, std::vector<std::string> messages, int mode = 0) {
  return FuzzCall{static_cast<std::uint8_t>(rpc), static_cast<std::uint8_t>(mode),
                  std::move(messages)};
}

void WriteDecodeSeeds(const fs::path& dir, const cv::Mat& messi) {
  // Byte 0 even: encoded; odd: raw (image_decode_fuzzer.cc).
  Write(dir, "jpeg", std::string(1, '\0') + Jpeg(messi));
  Write(dir, "jpeg_progressive",
        std::string(1, '\0') + Encode(messi, ".jpg", {cv::IMWRITE_JPEG_PROGRESSIVE, 1}));
  // PNGs are lossless, so a quarter of the size keeps them a few KB.
  cv::Mat png_sized;
  cv::resize(messi, png_sized, {messi.cols / 4, messi.rows / 4}, 0, 0, cv::INTER_AREA);
  Write(dir, "png", std::string(1, '\0') + Encode(png_sized, ".png"));
  cv::Mat gray, bgra;
  cv::cvtColor(png_sized, gray, cv::COLOR_BGR2GRAY);
  cv::cvtColor(png_sized, bgra, cv::COLOR_BGR2BGRA);
  Write(dir, "png_gray", std::string(1, '\0') + Encode(gray, ".png"));
  Write(dir, "png_alpha", std::string(1, '\0') + Encode(bgra, ".png"));
  cv::Mat deep;
  png_sized.convertTo(deep, CV_16UC3, 256.0);
  Write(dir, "png_16bit", std::string(1, '\0') + Encode(deep, ".png"));
  const std::string jpeg = Jpeg(messi);
  Write(dir, "jpeg_cut", std::string(1, '\0') + jpeg.substr(0, jpeg.size() / 2));
  // A valid JPEG whose EXIF says "turn 90 degrees to view" (Orientation 6):
  // decoded as its stored raster, the header's size (docs/api.md).
  Write(dir, "jpeg_exif_orientation_6",
        std::string(1, '\0') + jpeg.substr(0, 2) + ExifOrientationApp1(6) + jpeg.substr(2));
  const cv::Mat tiny = messi(cv::Rect(0, 0, 8, 6)).clone();
  std::string raw = {1, 8, 0, 6, 0, 1};  // 8x6, format index 1 = BGR
  raw.append(reinterpret_cast<const char*>(tiny.data), tiny.total() * tiny.elemSize());
  Write(dir, "raw_bgr", raw);
}

void WritePeopleSeeds(const fs::path& dir, const cv::Mat& messi, const cv::Mat& face) {
  // RPC indices of people_rpcs_fuzzer.cc.
  enum {
    kAnalyze,
    kListTracked,
    kGetTracked,
    kSetRole,
    kReset,
    kFind,
    kDescribe,
    kLearn,
    kListFaces,
    kRename,
    kForget,
    kAutoLearn,
    kThumbnail,
    kListStreams,
    kStream
  };
  pmf::v1::AnalyzeRequest analyze;
  analyze.set_image(Jpeg(messi));
  Write(dir, "analyze", SerializeFuzzCall(Call(kAnalyze, {Bytes(analyze)})));
  pmf::v1::AnalyzeRequest raw;
  const cv::Mat small = messi(cv::Rect(0, 0, 40, 30)).clone();
  raw.mutable_raw()->set_width(small.cols);
  raw.mutable_raw()->set_height(small.rows);
  raw.mutable_raw()->set_pixel_format(pmf::v1::PIXEL_FORMAT_BGR8);
  raw.mutable_raw()->set_data(reinterpret_cast<const char*>(small.data), small.total() * 3);
  raw.add_features(pmf::v1::FEATURE_POSTURE);
  raw.mutable_camera()->set_horizontal_fov_deg(60.0);
  Write(dir, "analyze_raw", SerializeFuzzCall(Call(kAnalyze, {Bytes(raw)})));

  pmf::v1::AnalyzeRequest frame = analyze;
  frame.set_stream_id("cam");
  frame.mutable_timestamp()->set_seconds(1'700'000'000);
  pmf::v1::AnalyzeRequest next = frame;
  next.mutable_timestamp()->set_nanos(100'000'000);
  Write(dir, "stream", SerializeFuzzCall(Call(kStream, {Bytes(frame), Bytes(next)})));
  Write(dir, "stream_read_as_you_go",
        SerializeFuzzCall(Call(kStream, {Bytes(frame), Bytes(next)}, pmf::fuzz::kReadAsYouGo)));
  Write(dir, "stream_abandoned",
        SerializeFuzzCall(
            Call(kStream, {Bytes(frame), Bytes(next), Bytes(next)}, pmf::fuzz::kCancelMidway)));

  pmf::v1::ListTrackedPeopleRequest list;
  list.set_stream_id("cam");
  Write(dir, "list_tracked", SerializeFuzzCall(Call(kListTracked, {Bytes(list)})));
  pmf::v1::GetTrackedPersonRequest get;
  get.set_stream_id("cam");
  get.set_track_id("1");
  Write(dir, "get_tracked", SerializeFuzzCall(Call(kGetTracked, {Bytes(get)})));
  pmf::v1::SetTrackRoleRequest role;
  role.set_stream_id("cam");
  role.set_track_id("1");
  role.set_role(pmf::v1::TRACK_ROLE_OPERATOR);
  Write(dir, "set_role", SerializeFuzzCall(Call(kSetRole, {Bytes(role)})));
  pmf::v1::ResetTrackerRequest reset;
  reset.set_stream_id("cam");
  Write(dir, "reset", SerializeFuzzCall(Call(kReset, {Bytes(reset)})));
  pmf::v1::FindPeopleRequest find;
  find.set_stream_id("cam");
  find.set_posture(pmf::v1::POSTURE_STANDING);
  find.set_shirt_color_family(pmf::v1::COLOR_FAMILY_RED);
  find.set_name("ada");
  Write(dir, "find", SerializeFuzzCall(Call(kFind, {Bytes(find)})));
  pmf::v1::DescribePersonRequest describe;
  describe.set_stream_id("cam");
  describe.set_track_id("1");
  Write(dir, "describe", SerializeFuzzCall(Call(kDescribe, {Bytes(describe)})));

  pmf::v1::LearnFaceRequest learn;
  learn.mutable_image()->set_encoded(Jpeg(face));
  learn.set_name("Ada");
  Write(dir, "learn", SerializeFuzzCall(Call(kLearn, {Bytes(learn)})));
  learn.mutable_face_bbox()->set_x(10);
  learn.mutable_face_bbox()->set_y(10);
  learn.mutable_face_bbox()->set_width(60);
  learn.mutable_face_bbox()->set_height(60);
  Write(dir, "learn_box", SerializeFuzzCall(Call(kLearn, {Bytes(learn)})));
  Write(dir, "list_faces",
        SerializeFuzzCall(Call(kListFaces, {Bytes(pmf::v1::ListFacesRequest())})));
  pmf::v1::RenameFaceRequest rename;
  rename.set_identity_id("00000000-0000-4000-8000-000000000000");
  rename.set_name("Ben");
  Write(dir, "rename", SerializeFuzzCall(Call(kRename, {Bytes(rename)})));
  pmf::v1::ForgetFaceRequest forget;
  forget.set_identity_id("00000000-0000-4000-8000-000000000000");
  Write(dir, "forget", SerializeFuzzCall(Call(kForget, {Bytes(forget)})));
  pmf::v1::SetAutoLearnRequest auto_learn;
  auto_learn.set_enabled(true);
  Write(dir, "auto_learn", SerializeFuzzCall(Call(kAutoLearn, {Bytes(auto_learn)})));
  pmf::v1::GetFaceThumbnailRequest thumbnail;
  thumbnail.set_identity_id("00000000-0000-4000-8000-000000000000");
  Write(dir, "thumbnail", SerializeFuzzCall(Call(kThumbnail, {Bytes(thumbnail)})));
  Write(dir, "list_streams",
        SerializeFuzzCall(Call(kListStreams, {Bytes(pmf::v1::ListStreamsRequest())})));
}

void SetDepth(cv::Size size, float metres, pmf::v1::DepthSource* out) {
  const cv::Mat depth(size, CV_32F, cv::Scalar(metres));
  pmf::v1::DepthImage* image = out->mutable_depth();
  image->set_width(size.width);
  image->set_height(size.height);
  image->set_format(pmf::v1::DEPTH_FORMAT_FLOAT32_M);
  image->set_data(reinterpret_cast<const char*>(depth.data), depth.total() * sizeof(float));
}

void WriteFollowingSeeds(const fs::path& dir, const cv::Mat& messi, const cv::Mat& left,
                         const cv::Mat& right) {
  // RPC indices of following_rpcs_fuzzer.cc.
  enum { kList, kDelete, kIdentify, kCreate, kFollow };
  const std::string model_id = pmf::fuzz::kSeedModelId;
  Write(dir, "list", SerializeFuzzCall(Call(kList, {Bytes(pmf::v1::ListTargetModelsRequest())})));
  pmf::v1::DeleteTargetModelRequest remove;
  remove.set_model_id("00000000-0000-4000-8000-000000000001");
  Write(dir, "delete", SerializeFuzzCall(Call(kDelete, {Bytes(remove)})));

  pmf::v1::IdentifyRequest identify;
  identify.set_model_id(model_id);
  identify.mutable_image()->set_encoded(Jpeg(messi));
  SetDepth({40, 30}, 1.5f, identify.mutable_depth());
  pmf::v1::BoundingBox* box = identify.add_candidates();
  box->set_x(40);
  box->set_y(10);
  box->set_width(60);
  box->set_height(90);
  Write(dir, "identify_depth", SerializeFuzzCall(Call(kIdentify, {Bytes(identify)})));
  pmf::v1::IdentifyRequest stereo = identify;
  stereo.mutable_image()->set_encoded(Jpeg(left));
  stereo.mutable_depth()->mutable_right_image()->set_encoded(Jpeg(right));
  pmf::v1::StereoCalibration* calibration = stereo.mutable_depth()->mutable_stereo();
  calibration->set_focal_length_px(120.0);
  calibration->set_baseline_m(0.12);
  calibration->set_cx(left.cols / 2.0);
  calibration->set_cy(left.rows / 2.0);
  Write(dir, "identify_stereo", SerializeFuzzCall(Call(kIdentify, {Bytes(stereo)})));

  std::vector<std::string> frames;
  for (int i = 0; i < 3; ++i) {
    pmf::v1::TargetFrame frame;
    if (i == 0) frame.set_model_name("seed");
    frame.mutable_image()->set_encoded(Jpeg(messi));
    SetDepth({40, 30}, 1.0f, frame.mutable_depth());
    frames.push_back(Bytes(frame));
  }
  Write(dir, "create", SerializeFuzzCall(Call(kCreate, frames)));
  Write(dir, "create_abandoned",
        SerializeFuzzCall(Call(kCreate, frames, pmf::fuzz::kCancelMidway)));

  std::vector<std::string> follow;
  for (int i = 0; i < 3; ++i) {
    pmf::v1::FollowFrame frame;
    if (i == 0) frame.set_model_id(model_id);
    frame.mutable_image()->set_encoded(Jpeg(left));
    *frame.mutable_depth() = stereo.depth();
    frame.mutable_odometry()->set_x(0.1 * i);
    frame.mutable_timestamp()->set_seconds(1'700'000'000 + i);
    follow.push_back(Bytes(frame));
  }
  Write(dir, "follow", SerializeFuzzCall(Call(kFollow, follow, pmf::fuzz::kReadAsYouGo)));
  Write(dir, "follow_abandoned",
        SerializeFuzzCall(Call(kFollow, follow, pmf::fuzz::kCancelMidway)));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: pmf-fuzz-seeds DIR (e.g. fuzz/corpus)\n");
    return 2;
  }
  const fs::path out = argv[1];
  // messi5.jpg: one man standing, large in the frame; sample1's left woman
  // for a face; aloe's rectified stereo pair for depth from stereo.
  const cv::Mat messi = Photo("opencv/messi5.jpg", {160, 100});
  const cv::Mat face =
      Photo("face-api/sample1.jpg", {240, 160})(cv::Rect(20, 10, 110, 140)).clone();
  const cv::Mat left = Photo("opencv/aloeL.jpg", {96, 80});
  const cv::Mat right = Photo("opencv/aloeR.jpg", {96, 80});
  WriteDecodeSeeds(out / "image_decode_fuzzer", messi);
  WritePeopleSeeds(out / "people_rpcs_fuzzer", messi, face);
  WriteFollowingSeeds(out / "following_rpcs_fuzzer", messi, left, right);
  std::printf("seeds written under %s\n", out.c_str());
  return 0;
}
