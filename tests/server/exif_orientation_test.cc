// EXIF orientation is ignored for every image input (docs/api.md,
// Conventions): a real photo given an EXIF Orientation = 6 ("turn 90 degrees
// clockwise to view") decodes as its stored raster, the size its header
// says, and a depth map of that raster's size goes with it.
#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "pmf/core/image.h"
#include "pmf/core/paths.h"
#include "server/depth_convert.h"
#include "server/proto_convert.h"

namespace pmf::server {
namespace {

// An APP1 "Exif" segment holding a minimal little-endian TIFF: one IFD with a
// single entry, 0x0112 Orientation (SHORT, count 1) = `orientation`.
std::string ExifApp1(std::uint16_t orientation) {
  const std::string tiff = std::string("II*\0", 4)                       // byte order, 42
                           + std::string("\x08\0\0\0", 4)                // IFD0 at offset 8
                           + std::string("\x01\0", 2)                    // 1 entry
                           + std::string("\x12\x01\x03\0\x01\0\0\0", 8)  // tag, SHORT, count 1
                           + std::string(1, static_cast<char>(orientation)) +
                           std::string("\0\0\0", 3)       // value, padded to 4 bytes
                           + std::string("\0\0\0\0", 4);  // no next IFD
  const std::string payload = std::string("Exif\0\0", 6) + tiff;
  const std::size_t length = payload.size() + 2;  // the length field counts itself
  return std::string("\xFF\xE1", 2) + static_cast<char>(length >> 8) +
         static_cast<char>(length & 0xFF) + payload;
}

// `jpeg` with its own APP1 Exif segments dropped and `app1` put right after
// SOI (APP0 JFIF may follow: decoders read the first Exif segment).
std::string WithExif(const std::string& jpeg, const std::string& app1) {
  std::string out = jpeg.substr(0, 2) + app1;  // SOI
  std::size_t at = 2;
  while (at + 4 <= jpeg.size() && static_cast<unsigned char>(jpeg[at]) == 0xFF) {
    const auto marker = static_cast<unsigned char>(jpeg[at + 1]);
    if (marker == 0xDA) break;  // start of scan: the rest is entropy-coded data
    const std::size_t length =
        (static_cast<unsigned char>(jpeg[at + 2]) << 8) | static_cast<unsigned char>(jpeg[at + 3]);
    const bool exif = marker == 0xE1 && jpeg.compare(at + 4, 4, "Exif") == 0;
    if (!exif) out += jpeg.substr(at, 2 + length);
    at += 2 + length;
  }
  return out + jpeg.substr(at);
}

std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::span<const std::uint8_t> Bytes(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

pmf::v1::DepthSource FlatDepth(int width, int height, float depth_m) {
  pmf::v1::DepthSource source;
  pmf::v1::DepthImage* depth = source.mutable_depth();
  depth->set_width(width);
  depth->set_height(height);
  depth->set_format(pmf::v1::DEPTH_FORMAT_FLOAT32_M);
  const std::vector<float> values(static_cast<std::size_t>(width) * height, depth_m);
  depth->set_data(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(float));
  return source;
}

TEST(ExifOrientationTest, RotatedTagIsIgnoredAndDepthOfTheRasterFits) {
  // face-api sample1.jpg: a landscape photo, 1920x1280 in its header.
  const std::string photo = ReadFile(core::DataDir() / "face-api" / "sample1.jpg");
  ASSERT_FALSE(photo.empty()) << "run scripts/setup";
  const std::string tagged = WithExif(photo, ExifApp1(/*orientation=*/6));
  const auto header = core::ReadImageHeader(Bytes(tagged));
  ASSERT_TRUE(header.ok()) << header.status();
  ASSERT_GT(header->width, header->height) << "the raster is landscape";

  // The tag is real: OpenCV's default decode turns the image to portrait.
  const cv::Mat turned = cv::imdecode(
      cv::Mat(1, static_cast<int>(tagged.size()), CV_8UC1, const_cast<char*>(tagged.data())),
      cv::IMREAD_COLOR);
  ASSERT_EQ(turned.cols, header->height) << "OpenCV did not read the Orientation tag";
  ASSERT_EQ(turned.rows, header->width);

  const auto decoded = core::DecodeImage(Bytes(tagged), core::ImageLimits{});
  ASSERT_TRUE(decoded.ok()) << decoded.status();
  EXPECT_EQ(decoded->cols, header->width) << "the stored raster, not turned";
  EXPECT_EQ(decoded->rows, header->height);

  // Through the server's conversion, with depth in the raster's grid.
  pmf::v1::ImageData image;
  image.set_encoded(tagged);
  const auto bgr = ImageFromImageData(image, core::ImageLimits{});
  ASSERT_TRUE(bgr.ok()) << bgr.status();
  const auto depth = DepthFromSource(FlatDepth(header->width, header->height, /*depth_m=*/2.0f),
                                     *bgr, follow::StereoDepthConfig{}, core::ImageLimits{});
  ASSERT_TRUE(depth.ok()) << depth.status();
  EXPECT_EQ(depth->depth_m.cols, header->width);
  EXPECT_EQ(depth->depth_m.rows, header->height);
  // A depth map of the turned size does not fit the image the server decodes.
  const auto turned_depth =
      DepthFromSource(FlatDepth(header->height, header->width, /*depth_m=*/2.0f), *bgr,
                      follow::StereoDepthConfig{}, core::ImageLimits{});
  EXPECT_EQ(turned_depth.status().code(), absl::StatusCode::kInvalidArgument)
      << turned_depth.status();
}

}  // namespace
}  // namespace pmf::server
