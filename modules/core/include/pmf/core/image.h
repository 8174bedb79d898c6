// Turning bytes from a client into a BGR image, safely: dimensions are read
// from the header and checked against limits *before* anything is decoded,
// so a PNG that claims 200000x200000 never allocates.
#pragma once

#include <cstdint>
#include <span>

#include <opencv2/core.hpp>

#include "pmf/core/status.h"

namespace pmf::core {

struct ImageLimits {
  std::int64_t max_pixels = 40'000'000;       // [px] width*height; ~ 8K x 5K
  int max_side = 16384;                       // [px] either dimension
  std::size_t max_encoded_bytes = 64u << 20;  // [byte]
  // Its keys in pmf-server's config file, relative to where the server places
  // this struct (docs/configuration.md).
  template <class Fields>
  void VisitFields(Fields& f) {
    f("max_pixels", max_pixels);
    f("max_side", max_side);
  }
  Status Validate() const;
};

enum class EncodedFormat { kJpeg, kPng };

struct ImageHeader {
  EncodedFormat format = EncodedFormat::kJpeg;
  int width = 0;   // [px]
  int height = 0;  // [px]
};

enum class PixelFormat { kRgb8, kBgr8, kRgba8, kBgra8, kGray8 };

// Reads format and size from a JPEG (SOFn marker) or PNG (IHDR) header.
// INVALID_ARGUMENT when the bytes are neither or the header is cut short.
StatusOr<ImageHeader> ReadImageHeader(std::span<const std::uint8_t> bytes);

// Header check against `limits` (RESOURCE_EXHAUSTED when over), then decode to
// 8-bit BGR. INVALID_ARGUMENT when the data does not decode. The result is
// the stored raster, the header's width x height: a JPEG's EXIF orientation
// is ignored (image.cc says why).
StatusOr<cv::Mat> DecodeImage(std::span<const std::uint8_t> bytes, const ImageLimits& limits);

// Copies raw pixels into an 8-bit BGR image. INVALID_ARGUMENT when the byte
// count does not match width*height*channels; RESOURCE_EXHAUSTED over limits.
StatusOr<cv::Mat> ImageFromRaw(int width, int height, PixelFormat format,
                               std::span<const std::uint8_t> bytes, const ImageLimits& limits);

}  // namespace pmf::core
