#include "pmf/face_gallery/embedding.h"

#include <bit>
#include <cmath>
#include <cstdint>

#include "absl/strings/str_cat.h"

namespace pmf::face_gallery {

float Distance(const Embedding& a, const Embedding& b) {
  return std::sqrt(SquaredDistance(a.data(), b.data()));
}

core::Status CheckFinite(const Embedding& e) {
  for (std::size_t i = 0; i < e.size(); ++i) {
    if (!std::isfinite(e[i])) {
      return absl::InvalidArgumentError(
          absl::StrCat("face embedding value ", i, " is ", std::isnan(e[i]) ? "NaN" : "infinite",
                       "; a face descriptor has ", kEmbeddingSize, " finite values"));
    }
  }
  return absl::OkStatus();
}

// Byte by byte so the file reads the same on a big-endian host.
std::string EncodeEmbedding(const Embedding& e) {
  std::string bytes(kEncodedEmbeddingSize, '\0');
  for (std::size_t i = 0; i < e.size(); ++i) {
    const auto bits = std::bit_cast<std::uint32_t>(e[i]);
    for (std::size_t b = 0; b < sizeof(float); ++b) {
      bytes[i * sizeof(float) + b] = static_cast<char>((bits >> (8 * b)) & 0xffu);
    }
  }
  return bytes;
}

core::StatusOr<Embedding> DecodeEmbedding(std::string_view bytes) {
  if (bytes.size() != kEncodedEmbeddingSize) {
    return absl::DataLossError(absl::StrCat("stored face embedding has ", bytes.size(),
                                            " bytes, expected ", kEncodedEmbeddingSize));
  }
  Embedding e;
  for (std::size_t i = 0; i < e.size(); ++i) {
    std::uint32_t bits = 0;
    for (std::size_t b = 0; b < sizeof(float); ++b) {
      bits |= std::uint32_t{static_cast<unsigned char>(bytes[i * sizeof(float) + b])} << (8 * b);
    }
    e[i] = std::bit_cast<float>(bits);
  }
  if (core::Status finite = CheckFinite(e); !finite.ok()) {
    return absl::DataLossError(absl::StrCat("stored ", finite.message()));
  }
  return e;
}

}  // namespace pmf::face_gallery
