#include "embedding_scan.h"

#include <immintrin.h>

#include <algorithm>
#include <cstring>

namespace pmf::face_gallery::scan {
namespace {

// The interval, for a row x and a face q (real arithmetic first).
// The matrix stores x ~ s c (c integer codes, s a float; e_x = x - s c) and
// the face is q ~ t d (e_q = q - t d). Then
//   q.x = (t d + e_q).(s c) + q.e_x = t s (d.c) + e_q.(s c) + q.e_x,
// and by Cauchy-Schwarz
//   |q.x - t s (d.c)| <= ||e_q|| ||s c|| + ||q|| ||e_x||.
// With ||q - x||^2 = ||q||^2 + ||x||^2 - 2 q.x, the squared distance lies
// within 2 (||e_q|| ||s c|| + ||q|| ||e_x||) of
//   A = ||q||^2 + ||x||^2 - 2 s t (d.c),
// where d.c is an exact integer. The stored norms are rounded up
// (EmbeddingMatrix::Append, QuantizeFace), so that holds for the floats too.
//
// Float rounding on top: A is 3 roundings of terms each at most
// ~1.1 (||q||^2 + ||x||^2), the bound's 4 roundings of terms smaller than
// that, the stored squared norms 1 each; and the float scan's own value,
// SquaredDistance, has at most 16 + 3 + 2 roundings of non-negative terms
// summing to ||q - x||^2 <= 2 (||q||^2 + ||x||^2). With u = 2^-24 that is
// under 60 u (||q||^2 + ||x||^2) ~ 3.6e-6 (||q||^2 + ||x||^2) in all;
// kRelativeMargin is ~28 times that. kAbsoluteMargin covers the subnormal
// range, where rounding errors are absolute (at most 2^-149 each): the
// matrix takes no row or face whose largest value is below 1e-15 unless it
// is zero, so no term but e_x's and e_q's can be subnormal.
// So lower = A - B <= SquaredDistance(q, x) <= A + B = upper with
//   B = ||q|| 2||e_x|| + ||e_q|| 2||s c|| + kRelativeMargin (||q||^2 + ||x||^2)
//       + kAbsoluteMargin.
// For dlib's rows (||x|| ~ 1.45, values within ~0.42 on its johns chips)
// ||e_x|| ~ 0.011 and ||e_q|| ~ 0.011 (0.022 with the 7-bit faces of SSSE3 and AVX2):
// B ~ 0.06 (0.09) in squared distance.
constexpr float kRelativeMargin = 1e-4f;
constexpr float kAbsoluteMargin = 1e-30f;
constexpr float kInfinity = std::numeric_limits<float>::infinity();

struct LaneMinima {
  float upper[kBlockRows];
};

void StartMinima(std::span<LaneMinima> minima) {
  for (LaneMinima& m : minima) std::fill(std::begin(m.upper), std::end(m.upper), kInfinity);
}

// Turns the block's 16 dot products into intervals and keeps the wanted
// rows. Inlined into each kernel, so it is compiled (and vectorised) for
// that kernel's instruction set. A padding row (squared_norm +inf, scale 0)
// gives upper = +inf and lower = NaN, which compares false: never wanted.
__attribute__((always_inline)) inline void KeepWantedRows(const QuantizedRows& rows,
                                                          std::size_t block, const Query& face,
                                                          const std::int32_t* dots, Mode mode,
                                                          LaneMinima& minima, Result& result) {
  const std::size_t first = block * kBlockRows;
  float lower[kBlockRows];
  float threshold[kBlockRows];
  for (std::size_t l = 0; l < kBlockRows; ++l) {
    const std::size_t r = first + l;
    const auto dot = static_cast<float>(dots[l] - face.offset);
    const float norms = face.squared_norm + rows.squared_norm[r];
    const float approx = norms - rows.twice_scale[r] * face.scale * dot;
    const float bound = face.norm * rows.twice_error_norm[r] +
                        face.error_norm * rows.twice_code_norm[r] + kRelativeMargin * norms +
                        kAbsoluteMargin;
    lower[l] = approx - bound;
    const float upper = approx + bound;
    minima.upper[l] = upper < minima.upper[l] ? upper : minima.upper[l];
    const float limit = minima.upper[l] < face.prune ? minima.upper[l] : face.prune;
    threshold[l] = mode == Mode::kNearest ? limit : face.prune;
  }
  for (std::size_t l = 0; l < kBlockRows; ++l) {
    if (lower[l] <= threshold[l]) {
      result.candidates.push_back({static_cast<std::uint32_t>(first + l), lower[l]});
    }
  }
}

void FinishMinima(std::span<const LaneMinima> minima, std::span<Result> results) {
  for (std::size_t f = 0; f < results.size(); ++f) {
    for (float upper : minima[f].upper) {
      results[f].min_upper = std::min(results[f].min_upper, upper);
    }
  }
}

std::int32_t LoadFour(const std::int8_t* codes) {
  std::int32_t four;
  std::memcpy(&four, codes, sizeof four);
  return four;
}

// ---- Portable C++: the compiler vectorises what the baseline allows.

// The face's codes as each byte of a group meets them: group g's four
// values repeated for the 16 rows, so the block is read contiguously (half
// the time of a loop over rows' four bytes at a time, x86-64 baseline).
using FacePattern = std::array<std::int16_t, kBlockBytes>;

FacePattern PatternOf(const Query& face) {
  FacePattern pattern;
  for (std::size_t j = 0; j < kBlockBytes; ++j) {
    pattern[j] = face.codes[(j / kGroupBytes) * kGroupDims + j % kGroupDims];
  }
  return pattern;
}

void BlockDotsPortable(const std::uint8_t* block, const FacePattern& pattern, std::int32_t* dots) {
  std::int32_t sums[kGroupBytes] = {};
  for (std::size_t g = 0; g < kGroups; ++g) {
    for (std::size_t j = 0; j < kGroupBytes; ++j) {
      sums[j] += block[g * kGroupBytes + j] * pattern[g * kGroupBytes + j];
    }
  }
  for (std::size_t l = 0; l < kBlockRows; ++l) {
    dots[l] = sums[l * kGroupDims] + sums[l * kGroupDims + 1] + sums[l * kGroupDims + 2] +
              sums[l * kGroupDims + 3];
  }
}

// ---- AVX2: u8 x s8 pairs into int16 (maddubs), pairs of those into int32.

// KeepWantedRows for 8 rows from `first`, in registers.
__attribute__((target("avx2,fma"), always_inline)) inline void KeepWantedRowsAvx2(
    const QuantizedRows& rows, std::size_t first, const Query& face, __m256i sums, Mode mode,
    __m256& min_upper, Result& result) {
  const __m256 dot = _mm256_cvtepi32_ps(_mm256_sub_epi32(sums, _mm256_set1_epi32(face.offset)));
  const __m256 norms =
      _mm256_add_ps(_mm256_set1_ps(face.squared_norm), _mm256_loadu_ps(rows.squared_norm + first));
  const __m256 step =
      _mm256_mul_ps(_mm256_loadu_ps(rows.twice_scale + first), _mm256_set1_ps(face.scale));
  const __m256 approx = _mm256_fnmadd_ps(step, dot, norms);
  const __m256 margin =
      _mm256_fmadd_ps(_mm256_set1_ps(kRelativeMargin), norms, _mm256_set1_ps(kAbsoluteMargin));
  const __m256 bound =
      _mm256_fmadd_ps(_mm256_set1_ps(face.norm), _mm256_loadu_ps(rows.twice_error_norm + first),
                      _mm256_fmadd_ps(_mm256_set1_ps(face.error_norm),
                                      _mm256_loadu_ps(rows.twice_code_norm + first), margin));
  const __m256 lower = _mm256_sub_ps(approx, bound);
  min_upper = _mm256_min_ps(_mm256_add_ps(approx, bound), min_upper);
  const __m256 prune = _mm256_set1_ps(face.prune);
  const __m256 threshold = mode == Mode::kNearest ? _mm256_min_ps(min_upper, prune) : prune;
  auto wanted =
      static_cast<unsigned>(_mm256_movemask_ps(_mm256_cmp_ps(lower, threshold, _CMP_LE_OQ)));
  if (wanted == 0) return;
  alignas(32) float lowers[8];
  _mm256_store_ps(lowers, lower);
  for (; wanted != 0; wanted &= wanted - 1) {
    const int l = __builtin_ctz(wanted);
    result.candidates.push_back({static_cast<std::uint32_t>(first + l), lowers[l]});
  }
}

template <std::size_t kFaces>
__attribute__((target("avx2,fma"))) void ScanAvx2Faces(const QuantizedRows& rows,
                                                       const Query* faces, Mode mode,
                                                       Result* results) {
  __m256 min_upper[kFaces][2];
  for (std::size_t f = 0; f < kFaces; ++f) {
    min_upper[f][0] = min_upper[f][1] = _mm256_set1_ps(kInfinity);
  }
  const __m256i ones = _mm256_set1_epi16(1);
  for (std::size_t b = 0; b < rows.blocks; ++b) {
    const std::uint8_t* block = rows.codes + b * kBlockBytes;
    __m256i low[kFaces], high[kFaces];  // rows 0-7 and 8-15 of the block
    for (std::size_t f = 0; f < kFaces; ++f) low[f] = high[f] = _mm256_setzero_si256();
    for (std::size_t g = 0; g < kGroups; ++g) {
      const auto* group = reinterpret_cast<const __m256i*>(block + g * kGroupBytes);
      const __m256i codes_low = _mm256_loadu_si256(group);
      const __m256i codes_high = _mm256_loadu_si256(group + 1);
      for (std::size_t f = 0; f < kFaces; ++f) {
        const __m256i d = _mm256_set1_epi32(LoadFour(faces[f].codes.data() + g * kGroupDims));
        low[f] =
            _mm256_add_epi32(low[f], _mm256_madd_epi16(_mm256_maddubs_epi16(codes_low, d), ones));
        high[f] =
            _mm256_add_epi32(high[f], _mm256_madd_epi16(_mm256_maddubs_epi16(codes_high, d), ones));
      }
    }
    for (std::size_t f = 0; f < kFaces; ++f) {
      const std::size_t first = b * kBlockRows;
      KeepWantedRowsAvx2(rows, first, faces[f], low[f], mode, min_upper[f][0], results[f]);
      KeepWantedRowsAvx2(rows, first + 8, faces[f], high[f], mode, min_upper[f][1], results[f]);
    }
  }
  for (std::size_t f = 0; f < kFaces; ++f) {
    alignas(32) float uppers[16];
    _mm256_store_ps(uppers, min_upper[f][0]);
    _mm256_store_ps(uppers + 8, min_upper[f][1]);
    results[f].min_upper = *std::min_element(std::begin(uppers), std::end(uppers));
  }
}

// ---- SSSE3 (x86-64 without AVX2: Atom/Celeron-class robot computers): the
// AVX2 kernel at 128 bits, four rows per register, no FMA.

// KeepWantedRows for 4 rows from `first`, in registers.
__attribute__((target("ssse3"), always_inline)) inline void KeepWantedRowsSsse3(
    const QuantizedRows& rows, std::size_t first, const Query& face, __m128i sums, Mode mode,
    __m128& min_upper, Result& result) {
  const __m128 dot = _mm_cvtepi32_ps(_mm_sub_epi32(sums, _mm_set1_epi32(face.offset)));
  const __m128 norms =
      _mm_add_ps(_mm_set1_ps(face.squared_norm), _mm_loadu_ps(rows.squared_norm + first));
  const __m128 step = _mm_mul_ps(_mm_loadu_ps(rows.twice_scale + first), _mm_set1_ps(face.scale));
  const __m128 approx = _mm_sub_ps(norms, _mm_mul_ps(step, dot));
  const __m128 margin =
      _mm_add_ps(_mm_mul_ps(_mm_set1_ps(kRelativeMargin), norms), _mm_set1_ps(kAbsoluteMargin));
  const __m128 bound = _mm_add_ps(
      _mm_add_ps(
          _mm_mul_ps(_mm_set1_ps(face.norm), _mm_loadu_ps(rows.twice_error_norm + first)),
          _mm_mul_ps(_mm_set1_ps(face.error_norm), _mm_loadu_ps(rows.twice_code_norm + first))),
      margin);
  const __m128 lower = _mm_sub_ps(approx, bound);
  min_upper = _mm_min_ps(_mm_add_ps(approx, bound), min_upper);
  const __m128 prune = _mm_set1_ps(face.prune);
  const __m128 threshold = mode == Mode::kNearest ? _mm_min_ps(min_upper, prune) : prune;
  auto wanted = static_cast<unsigned>(_mm_movemask_ps(_mm_cmple_ps(lower, threshold)));
  if (wanted == 0) return;
  alignas(16) float lowers[4];
  _mm_store_ps(lowers, lower);
  for (; wanted != 0; wanted &= wanted - 1) {
    const int l = __builtin_ctz(wanted);
    result.candidates.push_back({static_cast<std::uint32_t>(first + l), lowers[l]});
  }
}

template <std::size_t kFaces>
__attribute__((target("ssse3"))) void ScanSsse3Faces(const QuantizedRows& rows, const Query* faces,
                                                     Mode mode, Result* results) {
  constexpr std::size_t kQuarters = kBlockRows / 4;
  __m128 min_upper[kFaces][kQuarters];
  for (std::size_t f = 0; f < kFaces; ++f) {
    for (__m128& m : min_upper[f]) m = _mm_set1_ps(kInfinity);
  }
  const __m128i ones = _mm_set1_epi16(1);
  for (std::size_t b = 0; b < rows.blocks; ++b) {
    const std::uint8_t* block = rows.codes + b * kBlockBytes;
    __m128i sums[kFaces][kQuarters];
    for (std::size_t f = 0; f < kFaces; ++f) {
      for (__m128i& s : sums[f]) s = _mm_setzero_si128();
    }
    for (std::size_t g = 0; g < kGroups; ++g) {
      const auto* group = reinterpret_cast<const __m128i*>(block + g * kGroupBytes);
      __m128i codes[kQuarters];
      for (std::size_t q = 0; q < kQuarters; ++q) codes[q] = _mm_loadu_si128(group + q);
      for (std::size_t f = 0; f < kFaces; ++f) {
        const __m128i d = _mm_set1_epi32(LoadFour(faces[f].codes.data() + g * kGroupDims));
        for (std::size_t q = 0; q < kQuarters; ++q) {
          sums[f][q] =
              _mm_add_epi32(sums[f][q], _mm_madd_epi16(_mm_maddubs_epi16(codes[q], d), ones));
        }
      }
    }
    for (std::size_t f = 0; f < kFaces; ++f) {
      for (std::size_t q = 0; q < kQuarters; ++q) {
        KeepWantedRowsSsse3(rows, b * kBlockRows + 4 * q, faces[f], sums[f][q], mode,
                            min_upper[f][q], results[f]);
      }
    }
  }
  for (std::size_t f = 0; f < kFaces; ++f) {
    alignas(16) float uppers[kBlockRows];
    for (std::size_t q = 0; q < kQuarters; ++q) _mm_store_ps(uppers + 4 * q, min_upper[f][q]);
    results[f].min_upper = *std::min_element(std::begin(uppers), std::end(uppers));
  }
}

// ---- AVX-512 VNNI: 64 u8 x s8 products summed in fours into 16 int32 lanes.

// GCC 12's _mm512_min_ps and _mm512_cvtepi32_ps pass _mm512_undefined_ps()
// as the unused merge source of a masked builtin, which it then reports as
// maybe uninitialized (a false positive: the mask is all ones).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

// KeepWantedRows for the 16 rows of a block, in registers.
__attribute__((target("avx512f,avx512bw,avx512vnni"), always_inline)) inline void
KeepWantedRowsAvx512(const QuantizedRows& rows, std::size_t first, const Query& face, __m512i sums,
                     Mode mode, __m512& min_upper, Result& result) {
  const __m512 dot = _mm512_cvtepi32_ps(_mm512_sub_epi32(sums, _mm512_set1_epi32(face.offset)));
  const __m512 norms =
      _mm512_add_ps(_mm512_set1_ps(face.squared_norm), _mm512_loadu_ps(rows.squared_norm + first));
  const __m512 step =
      _mm512_mul_ps(_mm512_loadu_ps(rows.twice_scale + first), _mm512_set1_ps(face.scale));
  const __m512 approx = _mm512_fnmadd_ps(step, dot, norms);
  const __m512 margin =
      _mm512_fmadd_ps(_mm512_set1_ps(kRelativeMargin), norms, _mm512_set1_ps(kAbsoluteMargin));
  const __m512 bound =
      _mm512_fmadd_ps(_mm512_set1_ps(face.norm), _mm512_loadu_ps(rows.twice_error_norm + first),
                      _mm512_fmadd_ps(_mm512_set1_ps(face.error_norm),
                                      _mm512_loadu_ps(rows.twice_code_norm + first), margin));
  const __m512 lower = _mm512_sub_ps(approx, bound);
  min_upper = _mm512_min_ps(_mm512_add_ps(approx, bound), min_upper);
  const __m512 prune = _mm512_set1_ps(face.prune);
  const __m512 threshold = mode == Mode::kNearest ? _mm512_min_ps(min_upper, prune) : prune;
  unsigned wanted = _mm512_cmp_ps_mask(lower, threshold, _CMP_LE_OQ);
  if (wanted == 0) return;
  alignas(64) float lowers[kBlockRows];
  _mm512_store_ps(lowers, lower);
  for (; wanted != 0; wanted &= wanted - 1) {
    const int l = __builtin_ctz(wanted);
    result.candidates.push_back({static_cast<std::uint32_t>(first + l), lowers[l]});
  }
}

template <std::size_t kFaces>
__attribute__((target("avx512f,avx512bw,avx512vnni"))) void ScanAvx512Faces(
    const QuantizedRows& rows, const Query* faces, Mode mode, Result* results) {
  __m512 min_upper[kFaces];
  for (std::size_t f = 0; f < kFaces; ++f) min_upper[f] = _mm512_set1_ps(kInfinity);
  for (std::size_t b = 0; b < rows.blocks; ++b) {
    const std::uint8_t* block = rows.codes + b * kBlockBytes;
    __m512i sums[kFaces];
    for (std::size_t f = 0; f < kFaces; ++f) sums[f] = _mm512_setzero_si512();
    for (std::size_t g = 0; g < kGroups; ++g) {
      const __m512i codes = _mm512_loadu_si512(block + g * kGroupBytes);
      for (std::size_t f = 0; f < kFaces; ++f) {
        const __m512i d = _mm512_set1_epi32(LoadFour(faces[f].codes.data() + g * kGroupDims));
        sums[f] = _mm512_dpbusd_epi32(sums[f], codes, d);
      }
    }
    for (std::size_t f = 0; f < kFaces; ++f) {
      KeepWantedRowsAvx512(rows, b * kBlockRows, faces[f], sums[f], mode, min_upper[f], results[f]);
    }
  }
  for (std::size_t f = 0; f < kFaces; ++f) {
    // Not _mm512_reduce_min_ps: GCC 12 warns inside it (-Wmaybe-uninitialized).
    alignas(64) float uppers[kBlockRows];
    _mm512_store_ps(uppers, min_upper[f]);
    results[f].min_upper = *std::min_element(std::begin(uppers), std::end(uppers));
  }
}

#pragma GCC diagnostic pop

}  // namespace

void ScanPortable(const QuantizedRows& rows, std::span<const Query> faces, Mode mode,
                  std::span<Result> results) {
  LaneMinima minima[kMaxFaces];
  StartMinima({minima, faces.size()});
  std::vector<FacePattern> patterns;
  for (const Query& face : faces) patterns.push_back(PatternOf(face));
  std::int32_t dots[kBlockRows];
  for (std::size_t b = 0; b < rows.blocks; ++b) {
    for (std::size_t f = 0; f < faces.size(); ++f) {
      BlockDotsPortable(rows.codes + b * kBlockBytes, patterns[f], dots);
      KeepWantedRows(rows, b, faces[f], dots, mode, minima[f], results[f]);
    }
  }
  FinishMinima({minima, faces.size()}, results);
}

// The kernels are templates on the number of faces, which keeps the
// accumulators in registers.
void ScanAvx2(const QuantizedRows& rows, std::span<const Query> faces, Mode mode,
              std::span<Result> results) {
  switch (faces.size()) {
    case 1:
      return ScanAvx2Faces<1>(rows, faces.data(), mode, results.data());
    case 2:
      return ScanAvx2Faces<2>(rows, faces.data(), mode, results.data());
    case 3:
      return ScanAvx2Faces<3>(rows, faces.data(), mode, results.data());
    case 4:
      return ScanAvx2Faces<4>(rows, faces.data(), mode, results.data());
    default:
      return;
  }
}

void ScanSsse3(const QuantizedRows& rows, std::span<const Query> faces, Mode mode,
               std::span<Result> results) {
  switch (faces.size()) {
    case 1:
      return ScanSsse3Faces<1>(rows, faces.data(), mode, results.data());
    case 2:
      return ScanSsse3Faces<2>(rows, faces.data(), mode, results.data());
    case 3:
      return ScanSsse3Faces<3>(rows, faces.data(), mode, results.data());
    case 4:
      return ScanSsse3Faces<4>(rows, faces.data(), mode, results.data());
    default:
      return;
  }
}

void ScanAvx512Vnni(const QuantizedRows& rows, std::span<const Query> faces, Mode mode,
                    std::span<Result> results) {
  switch (faces.size()) {
    case 1:
      return ScanAvx512Faces<1>(rows, faces.data(), mode, results.data());
    case 2:
      return ScanAvx512Faces<2>(rows, faces.data(), mode, results.data());
    case 3:
      return ScanAvx512Faces<3>(rows, faces.data(), mode, results.data());
    case 4:
      return ScanAvx512Faces<4>(rows, faces.data(), mode, results.data());
    default:
      return;
  }
}

}  // namespace pmf::face_gallery::scan
