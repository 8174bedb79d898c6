#include "pmf/core/image.h"

#include <climits>
#include <cstring>
#include <string>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "absl/strings/str_cat.h"

namespace pmf::core {
namespace {

constexpr std::uint8_t kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
// Signature, IHDR length + type, then width and height (4 bytes each).
constexpr std::size_t kPngHeaderBytes = 8 + 8 + 8;
constexpr std::size_t kPngIhdrLength = 13;
// The PNG spec caps every 4-byte length and dimension at 2^31 - 1.
constexpr std::uint32_t kPngMaxUint = 0x7FFFFFFFu;

// JPEG markers (ITU T.81 table B.1).
constexpr std::uint8_t kJpegSoi = 0xD8;
constexpr std::uint8_t kJpegEoi = 0xD9;
constexpr std::uint8_t kJpegSos = 0xDA;
constexpr std::uint8_t kJpegTem = 0x01;
constexpr std::uint8_t kJpegRst0 = 0xD0;
constexpr std::uint8_t kJpegRst7 = 0xD7;
// Most scans a JPEG may have. libjpeg decodes any number, each one a pass over
// every block of the image, so a 100 KB file of empty progressive scans keeps
// a core busy for minutes. Cameras write 1 scan; libjpeg's default
// progressive script writes 10 (6 for greyscale); 64 leaves room for custom
// scripts. (libjpeg-turbo's own tools offer -maxscans for the same reason.)
constexpr int kJpegMaxScans = 64;

std::uint32_t ReadBigEndian32(const std::uint8_t* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
         std::uint32_t{p[3]};
}

int ReadBigEndian16(const std::uint8_t* p) { return (int{p[0]} << 8) | int{p[1]}; }

bool IsPng(std::span<const std::uint8_t> bytes) {
  return bytes.size() >= sizeof(kPngSignature) &&
         std::memcmp(bytes.data(), kPngSignature, sizeof(kPngSignature)) == 0;
}

bool IsJpeg(std::span<const std::uint8_t> bytes) {
  return bytes.size() >= 2 && bytes[0] == 0xFF && bytes[1] == kJpegSoi;
}

// SOF0..SOF15 carry the frame size; C4 (DHT), C8 (JPG) and CC (DAC) share the
// range but are tables/extensions.
bool IsStartOfFrame(std::uint8_t marker) {
  return marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
}

// Markers that stand alone, without a length field.
bool IsStandaloneMarker(std::uint8_t marker) {
  return marker == kJpegTem || (marker >= kJpegRst0 && marker <= kJpegRst7) || marker == kJpegSoi ||
         marker == kJpegEoi;
}

StatusOr<ImageHeader> ReadPngHeader(std::span<const std::uint8_t> bytes) {
  if (bytes.size() < kPngHeaderBytes) {
    return absl::InvalidArgumentError(absl::StrCat("PNG data ends inside its header (",
                                                   bytes.size(), " bytes); the file is truncated"));
  }
  const std::uint32_t ihdr_length = ReadBigEndian32(bytes.data() + 8);
  if (ihdr_length != kPngIhdrLength || std::memcmp(bytes.data() + 12, "IHDR", 4) != 0) {
    return absl::InvalidArgumentError(
        "PNG data does not start with an IHDR chunk; not a valid PNG");
  }
  const std::uint32_t width = ReadBigEndian32(bytes.data() + 16);
  const std::uint32_t height = ReadBigEndian32(bytes.data() + 20);
  if (width == 0 || height == 0 || width > kPngMaxUint || height > kPngMaxUint) {
    return absl::InvalidArgumentError(
        absl::StrCat("PNG header gives an invalid size ", width, "x", height));
  }
  return ImageHeader{EncodedFormat::kPng, static_cast<int>(width), static_cast<int>(height)};
}

// Index just past the run of 0xFF bytes starting at `pos`, i.e. at the marker
// code; T.81 B.1.1.2 allows any number of 0xFF fill bytes before a marker.
std::size_t SkipFillBytes(std::span<const std::uint8_t> bytes, std::size_t pos) {
  while (pos < bytes.size() && bytes[pos] == 0xFF) ++pos;
  return pos;
}

StatusOr<ImageHeader> ParseStartOfFrame(std::span<const std::uint8_t> segment) {
  // Segment after the length field: precision (1), height (2), width (2), components (1).
  if (segment.size() < 6) {
    return absl::InvalidArgumentError("JPEG frame header (SOF) is too short");
  }
  const int height = ReadBigEndian16(segment.data() + 1);
  const int width = ReadBigEndian16(segment.data() + 3);
  if (width == 0 || height == 0) {
    // Height 0 means "defined later by a DNL marker": legal but never seen
    // from cameras, and we would have to decode to learn the size.
    return absl::InvalidArgumentError(
        absl::StrCat("JPEG frame header gives an unsupported size ", width, "x", height));
  }
  return ImageHeader{EncodedFormat::kJpeg, width, height};
}

StatusOr<ImageHeader> ReadJpegHeader(std::span<const std::uint8_t> bytes) {
  std::size_t pos = 2;  // after SOI
  while (pos < bytes.size()) {
    if (bytes[pos] != 0xFF) {
      return absl::InvalidArgumentError(
          absl::StrCat("JPEG data has no marker where one is expected (offset ", pos, ")"));
    }
    pos = SkipFillBytes(bytes, pos);
    if (pos >= bytes.size()) break;
    const std::uint8_t marker = bytes[pos++];
    if (marker == 0x00 || marker == kJpegSoi || marker == kJpegSos || marker == kJpegEoi) {
      return absl::InvalidArgumentError(
          "JPEG data has no frame header (SOF) before its image data");
    }
    if (IsStandaloneMarker(marker)) continue;
    if (pos + 2 > bytes.size()) break;
    const std::size_t length = static_cast<std::size_t>(ReadBigEndian16(bytes.data() + pos));
    if (length < 2) return absl::InvalidArgumentError("JPEG segment has an invalid length");
    if (pos + length > bytes.size()) break;
    if (IsStartOfFrame(marker)) return ParseStartOfFrame(bytes.subspan(pos + 2, length - 2));
    pos += length;
  }
  return absl::InvalidArgumentError(
      "JPEG data ends before its frame header (SOF); the file is truncated");
}

// libjpeg decodes a JPEG cut short without error (it pads the missing rows
// with grey and only warns), so a truncated upload would be analysed as a
// half-grey image. Walk the whole stream, segments and entropy-coded data,
// and require the end-of-image marker.
Status CheckJpegComplete(std::span<const std::uint8_t> bytes) {
  const Status truncated = absl::InvalidArgumentError(
      "JPEG data ends before its end-of-image marker; the file is truncated");
  std::size_t pos = 2;
  bool in_scan = false;  // inside entropy-coded data, where FF 00 is a data byte
  int scans = 0;
  while (pos < bytes.size()) {
    if (bytes[pos] != 0xFF) {
      if (!in_scan) return absl::InvalidArgumentError("JPEG data is corrupt (stray bytes)");
      ++pos;
      continue;
    }
    pos = SkipFillBytes(bytes, pos);
    if (pos >= bytes.size()) return truncated;
    const std::uint8_t marker = bytes[pos++];
    if (marker == 0x00 && in_scan) continue;  // stuffed data byte
    if (marker == kJpegEoi) return absl::OkStatus();
    if (IsStandaloneMarker(marker)) continue;
    if (pos + 2 > bytes.size()) return truncated;
    const int length = ReadBigEndian16(bytes.data() + pos);
    if (length < 2) return absl::InvalidArgumentError("JPEG segment has an invalid length");
    pos += static_cast<std::size_t>(length);
    in_scan = marker == kJpegSos;
    if (in_scan && ++scans > kJpegMaxScans) {
      return absl::InvalidArgumentError("JPEG data has more than " + std::to_string(kJpegMaxScans) +
                                        " scans");
    }
  }
  return truncated;
}

// Same idea for PNG: libpng stops with an error on most truncations, but
// checking that the chunk chain reaches IEND gives one clear message.
Status CheckPngComplete(std::span<const std::uint8_t> bytes) {
  std::size_t pos = sizeof(kPngSignature);
  while (pos + 8 <= bytes.size()) {
    const std::uint32_t length = ReadBigEndian32(bytes.data() + pos);
    if (length > kPngMaxUint) return absl::InvalidArgumentError("PNG chunk has an invalid length");
    const bool is_end = std::memcmp(bytes.data() + pos + 4, "IEND", 4) == 0;
    // 64-bit: length + 12 cannot overflow; a 32-bit size_t could.
    const std::uint64_t chunk_end = std::uint64_t{pos} + 12 + length;
    if (chunk_end > bytes.size()) break;
    if (is_end) return absl::OkStatus();
    pos = static_cast<std::size_t>(chunk_end);
  }
  return absl::InvalidArgumentError("PNG data ends before its IEND chunk; the file is truncated");
}

Status CheckSize(std::int64_t width, std::int64_t height, const ImageLimits& limits) {
  if (width > limits.max_side || height > limits.max_side) {
    return absl::ResourceExhaustedError(
        absl::StrCat("image is ", width, "x", height, " px; this server accepts at most ",
                     limits.max_side, " px per side (limits.max_side)"));
  }
  if (width * height > limits.max_pixels) {
    return absl::ResourceExhaustedError(absl::StrCat(
        "image is ", width, "x", height, " = ", width * height, " px; this server accepts at most ",
        limits.max_pixels, " px (limits.max_pixels)"));
  }
  return absl::OkStatus();
}

struct RawLayout {
  int channels;
  int conversion;  // cv::ColorConversionCodes; -1 = already BGR
  const char* name;
};

StatusOr<RawLayout> LayoutOf(PixelFormat format) {
  switch (format) {
    case PixelFormat::kRgb8:
      return RawLayout{3, cv::COLOR_RGB2BGR, "RGB8"};
    case PixelFormat::kBgr8:
      return RawLayout{3, -1, "BGR8"};
    case PixelFormat::kRgba8:
      return RawLayout{4, cv::COLOR_RGBA2BGR, "RGBA8"};
    case PixelFormat::kBgra8:
      return RawLayout{4, cv::COLOR_BGRA2BGR, "BGRA8"};
    case PixelFormat::kGray8:
      return RawLayout{1, cv::COLOR_GRAY2BGR, "GRAY8"};
  }
  return absl::InvalidArgumentError(
      absl::StrCat("unknown raw pixel format ", static_cast<int>(format)));
}

}  // namespace

Status ImageLimits::Validate() const {
  if (max_pixels <= 0) return absl::InvalidArgumentError("max_pixels must be > 0");
  if (max_side <= 0) return absl::InvalidArgumentError("max_side must be > 0");
  // cv::imdecode takes the buffer length as an int.
  if (max_encoded_bytes == 0 || max_encoded_bytes > static_cast<std::size_t>(INT_MAX)) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_encoded_bytes must be in [1, ", INT_MAX, "]"));
  }
  return absl::OkStatus();
}

StatusOr<ImageHeader> ReadImageHeader(std::span<const std::uint8_t> bytes) {
  if (bytes.empty()) return absl::InvalidArgumentError("image is empty (0 bytes)");
  if (IsPng(bytes)) return ReadPngHeader(bytes);
  if (IsJpeg(bytes)) return ReadJpegHeader(bytes);
  return absl::InvalidArgumentError(
      "image is neither JPEG nor PNG (unrecognised signature); send a JPEG/PNG file or raw pixels");
}

StatusOr<cv::Mat> DecodeImage(std::span<const std::uint8_t> bytes, const ImageLimits& limits) {
  PMF_RETURN_IF_ERROR(limits.Validate());
  if (bytes.size() > limits.max_encoded_bytes) {
    return absl::ResourceExhaustedError(
        absl::StrCat("encoded image is ", bytes.size(), " bytes; this server accepts at most ",
                     limits.max_encoded_bytes, " (limits.max_message_bytes)"));
  }
  PMF_ASSIGN_OR_RETURN(const ImageHeader header, ReadImageHeader(bytes));
  PMF_RETURN_IF_ERROR(CheckSize(header.width, header.height, limits));
  PMF_RETURN_IF_ERROR(header.format == EncodedFormat::kJpeg ? CheckJpegComplete(bytes)
                                                            : CheckPngComplete(bytes));
  // imdecode only reads the buffer; the Mat header needs a non-const pointer.
  const cv::Mat buffer(1, static_cast<int>(bytes.size()), CV_8UC1,
                       const_cast<std::uint8_t*>(bytes.data()));
  const char* format_name = header.format == EncodedFormat::kJpeg ? "JPEG" : "PNG";
  cv::Mat bgr;
  try {
    // IMREAD_COLOR gives 8-bit BGR whatever the file holds: grey and palette
    // images are expanded, alpha is dropped, 16-bit samples are scaled to 8.
    // IMREAD_IGNORE_ORIENTATION: the pixel grid is the stored raster, the size
    // ReadImageHeader reads and CheckSize bounded. OpenCV would otherwise turn
    // a JPEG by its EXIF Orientation tag (5-8 swap width and height) while
    // the depth map, the client's boxes and raw frames of the same camera
    // are in the raster's grid; colour and depth would no longer line up
    // (docs/api.md, "Images").
    bgr = cv::imdecode(buffer, cv::IMREAD_COLOR | cv::IMREAD_IGNORE_ORIENTATION);
  } catch (const cv::Exception& e) {
    return absl::InvalidArgumentError(
        absl::StrCat(format_name, " data could not be decoded: ", e.what()));
  }
  if (bgr.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat(format_name, " header is valid but its image data could not be decoded"));
  }
  return bgr;
}

StatusOr<cv::Mat> ImageFromRaw(int width, int height, PixelFormat format,
                               std::span<const std::uint8_t> bytes, const ImageLimits& limits) {
  PMF_RETURN_IF_ERROR(limits.Validate());
  if (width <= 0 || height <= 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("raw image size ", width, "x", height, " is invalid; both must be > 0"));
  }
  PMF_RETURN_IF_ERROR(CheckSize(width, height, limits));
  PMF_ASSIGN_OR_RETURN(const RawLayout layout, LayoutOf(format));
  // Both factors are below 2^31 and channels <= 4: no overflow in 64 bits.
  const std::uint64_t expected = std::uint64_t(width) * std::uint64_t(height) * layout.channels;
  if (bytes.size() != expected) {
    return absl::InvalidArgumentError(absl::StrCat("raw ", layout.name, " image of ", width, "x",
                                                   height, " needs ", expected, " bytes, got ",
                                                   bytes.size()));
  }
  const cv::Mat wrapped(height, width, CV_8UC(layout.channels),
                        const_cast<std::uint8_t*>(bytes.data()));
  cv::Mat bgr;
  if (layout.conversion < 0) {
    bgr = wrapped.clone();  // the caller's buffer may not outlive the result
  } else {
    cv::cvtColor(wrapped, bgr, layout.conversion);
  }
  return bgr;
}

}  // namespace pmf::core
