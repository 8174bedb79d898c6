// libFuzzer target: the checked image decoders every image from a client
// goes through (pmf/core/image.h). Byte 0 picks the path:
//   even  encoded JPEG/PNG bytes (DecodeImage)
//   odd   raw pixels: bytes 1-2 width, 3-4 height (little-endian), 5 the
//         pixel format, the rest the pixels (ImageFromRaw)
// Beyond crashes, a finding is a decoded image whose size is not the one its
// header promised or that breaks the limits. The header's size is the stored
// raster's, and so is the decoded image's whatever a JPEG's EXIF orientation
// says: every image input ignores the tag (core::DecodeImage, docs/api.md), so
// a valid JPEG with Orientation 5-8 (seed jpeg_exif_orientation_6) is no
// finding, and a decode that turned it would be.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <span>

#include "pmf/core/image.h"

namespace {

// Small enough that one input decodes in milliseconds under ASan.
const pmf::core::ImageLimits kLimits{
    .max_pixels = 4'000'000, .max_side = 4096, .max_encoded_bytes = 1 << 20};

[[noreturn]] void Finding(const char* what) {
  std::fprintf(stderr, "pmf fuzz: %s\n", what);
  std::abort();
}

void CheckDecoded(const cv::Mat& image) {
  if (image.empty() || image.type() != CV_8UC3) Finding("decoded image is not 8-bit BGR");
  if (static_cast<std::int64_t>(image.cols) * image.rows > kLimits.max_pixels ||
      image.cols > kLimits.max_side || image.rows > kLimits.max_side) {
    Finding("decoded image breaks the limits");
  }
}

void FuzzEncoded(std::span<const std::uint8_t> bytes) {
  const auto image = pmf::core::DecodeImage(bytes, kLimits);
  if (!image.ok()) return;
  CheckDecoded(*image);
  const auto header = pmf::core::ReadImageHeader(bytes);
  if (!header.ok() || header->width != image->cols || header->height != image->rows) {
    Finding("decoded size differs from the header's");
  }
}

void FuzzRaw(std::span<const std::uint8_t> bytes) {
  if (bytes.size() < 5) return;
  const int width = bytes[0] | (bytes[1] << 8);
  const int height = bytes[2] | (bytes[3] << 8);
  const auto format = static_cast<pmf::core::PixelFormat>(bytes[4] % 5);
  const auto image = pmf::core::ImageFromRaw(width, height, format, bytes.subspan(5), kLimits);
  if (!image.ok()) return;
  CheckDecoded(*image);
  if (image->cols != width || image->rows != height) Finding("raw image size differs");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::span<const std::uint8_t> rest(data + 1, size - 1);
  if (data[0] % 2 == 0) {
    FuzzEncoded(rest);
  } else {
    FuzzRaw(rest);
  }
  return 0;
}
