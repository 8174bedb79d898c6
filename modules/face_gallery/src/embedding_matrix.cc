#include "pmf/face_gallery/embedding_matrix.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <numeric>

#include "embedding_scan.h"

namespace pmf::face_gallery {
namespace {

constexpr float kInfinity = std::numeric_limits<float>::infinity();
// A row's codes span [-kMaxRowCode, kMaxRowCode]: symmetric, so the
// quantization error of a value is at most half a step whatever its sign.
constexpr int kMaxRowCode = 127;
// The first pass takes rows and faces whose largest magnitude is 0 or in
// this range: every product and sum of its bound then stays a normal float
// (embedding_scan.cc). dlib's values are ~0.01-0.4; anything else is scanned
// in float.
constexpr double kMinQuantizedMagnitude = 1e-15;
constexpr double kMaxQuantizedMagnitude = 1e15;
// How much a limit's square may grow before its float rounding matters: a
// row whose float distance passes `sqrt(d2) <= max_distance` has d2 at most
// max_distance^2 (1 + 3 u), u = 2^-24; 1e-5 is ~55 times that.
constexpr double kLimitMargin = 1e-5;

// A float at or above `value`: the bound must not shrink in the rounding.
float RoundUp(double value) {
  float f = static_cast<float>(value);
  if (static_cast<double>(f) < value) f = std::nextafter(f, kInfinity);
  return f;
}

// Largest magnitude, or nullopt when a value is not finite or the largest is
// outside the first pass's range.
std::optional<double> QuantizableMagnitude(const Embedding& e) {
  double largest = 0.0;
  for (float v : e) {
    if (!std::isfinite(v)) return std::nullopt;
    largest = std::max(largest, std::fabs(double{v}));
  }
  if (largest != 0.0 && (largest < kMinQuantizedMagnitude || largest > kMaxQuantizedMagnitude)) {
    return std::nullopt;
  }
  return largest;
}

// Codes in [-max_code, max_code] with x ~ scale * code, rounded to nearest
// (near enough: the bound uses the error the codes have, whatever they are).
// Returns sum (x - scale * code)^2 and fills `codes` and `code_norm2` (sum
// code^2). A multiply and a truncation, not a division and std::lround per
// value: loading a fleet's 500,000 rows took ~2 s with those.
double Quantize(const Embedding& e, float scale, int max_code, int* codes, double* code_norm2) {
  const float inverse = scale == 0.0f ? 0.0f : 1.0f / scale;
  for (std::size_t k = 0; k < kEmbeddingSize; ++k) {
    const float scaled = e[k] * inverse;
    const auto rounded = static_cast<int>(scaled + (scaled < 0.0f ? -0.5f : 0.5f));
    codes[k] = std::clamp(rounded, -max_code, max_code);
  }
  double error2 = 0.0;
  std::int64_t code2 = 0;
  for (std::size_t k = 0; k < kEmbeddingSize; ++k) {
    const double error = double{e[k]} - double{scale} * codes[k];
    error2 += error * error;
    code2 += codes[k] * codes[k];
  }
  *code_norm2 = static_cast<double>(code2);
  return error2;
}

double SquaredNorm(const Embedding& e) {
  return std::accumulate(e.begin(), e.end(), 0.0,
                         [](double sum, float v) { return sum + double{v} * v; });
}

std::optional<scan::Query> QuantizeFace(const Embedding& e, int max_code, float prune) {
  const std::optional<double> largest = QuantizableMagnitude(e);
  if (!largest) return std::nullopt;
  scan::Query query;
  query.scale = static_cast<float>(*largest / max_code);
  int codes[kEmbeddingSize];
  double code_norm2 = 0.0;
  const double error2 = Quantize(e, query.scale, max_code, codes, &code_norm2);
  std::int32_t sum = 0;
  for (std::size_t k = 0; k < kEmbeddingSize; ++k) {
    query.codes[k] = static_cast<std::int8_t>(codes[k]);
    sum += codes[k];
  }
  query.offset = scan::kCodeOffset * sum;
  const double norm2 = SquaredNorm(e);
  query.squared_norm = static_cast<float>(norm2);
  query.norm = RoundUp(std::sqrt(norm2));
  query.error_norm = RoundUp(std::sqrt(error2));
  query.prune = prune;
  return query;
}

// The squared distance the first pass must keep rows within so that no row
// passing `sqrt(d2) <= max_distance` is lost.
float PruneLimit(float max_distance) {
  if (!(max_distance < kInfinity)) return kInfinity;
  if (max_distance < 0.0f) return -1.0f;  // nothing passes
  return RoundUp(double{max_distance} * max_distance * (1.0 + kLimitMargin));
}

using ScanFunction = void (*)(const scan::QuantizedRows&, std::span<const scan::Query>, scan::Mode,
                              std::span<scan::Result>);

ScanFunction ScanFor(EmbeddingMatrix::Kernel kernel) {
  switch (kernel) {
    case EmbeddingMatrix::Kernel::kAvx512Vnni:
      return scan::ScanAvx512Vnni;
    case EmbeddingMatrix::Kernel::kAvx2:
      return scan::ScanAvx2;
    case EmbeddingMatrix::Kernel::kSsse3:
      return scan::ScanSsse3;
    default:
      return scan::ScanPortable;
  }
}

int MaxQueryCode(EmbeddingMatrix::Kernel kernel) {
  const bool maddubs =
      kernel == EmbeddingMatrix::Kernel::kAvx2 || kernel == EmbeddingMatrix::Kernel::kSsse3;
  return maddubs ? scan::kMaxQueryCodeMaddubs : scan::kMaxQueryCode;
}

}  // namespace

struct EmbeddingMatrix::RowQuantization {
  std::uint8_t codes[kEmbeddingSize];
  float squared_norm = 0.0f;
  float twice_scale = 0.0f;
  float twice_error_norm = 0.0f;
  float twice_code_norm = 0.0f;
};

bool EmbeddingMatrix::Supported(Kernel kernel) {
  switch (kernel) {
    case Kernel::kAvx512Vnni:
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
             __builtin_cpu_supports("avx512vnni");
    case Kernel::kAvx2:
      return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    case Kernel::kSsse3:
      return __builtin_cpu_supports("ssse3");
    case Kernel::kFloatScan:
    case Kernel::kPortable:
      return true;
  }
  return false;
}

EmbeddingMatrix::Kernel EmbeddingMatrix::BestKernel() {
  for (Kernel kernel : {Kernel::kAvx512Vnni, Kernel::kAvx2, Kernel::kSsse3}) {
    if (Supported(kernel)) return kernel;
  }
  return Kernel::kPortable;
}

std::string_view EmbeddingMatrix::KernelName(Kernel kernel) {
  switch (kernel) {
    case Kernel::kFloatScan:
      return "float scan";
    case Kernel::kPortable:
      return "int8 portable";
    case Kernel::kSsse3:
      return "int8 ssse3";
    case Kernel::kAvx2:
      return "int8 avx2";
    case Kernel::kAvx512Vnni:
      return "int8 avx512-vnni";
  }
  return "?";
}

EmbeddingMatrix::EmbeddingMatrix(Kernel kernel)
    : kernel_(Supported(kernel) ? kernel : BestKernel()) {}

void EmbeddingMatrix::Reserve(std::size_t rows) {
  const std::size_t padded = (rows + scan::kBlockRows - 1) / scan::kBlockRows * scan::kBlockRows;
  values_.reserve(rows * kEmbeddingSize);
  owners_.reserve(rows);
  codes_.reserve(padded * kEmbeddingSize);
  for (std::vector<float>* column :
       {&squared_norm_, &twice_scale_, &twice_error_norm_, &twice_code_norm_}) {
    column->reserve(padded);
  }
}

void EmbeddingMatrix::Append(const Embedding& e, std::size_t owner) {
  const std::size_t row = rows();
  if (row % scan::kBlockRows == 0) AppendBlock();
  values_.insert(values_.end(), e.begin(), e.end());
  owners_.push_back(owner);
  const std::optional<double> largest = QuantizableMagnitude(e);
  if (!largest) {
    unquantized_rows_.push_back(static_cast<std::uint32_t>(row));
    return;  // the block's padding stays: the first pass skips the row
  }
  RowQuantization q;
  const float scale = static_cast<float>(*largest / kMaxRowCode);
  int codes[kEmbeddingSize];
  double code_norm2 = 0.0;
  const double error2 = Quantize(e, scale, kMaxRowCode, codes, &code_norm2);
  for (std::size_t k = 0; k < kEmbeddingSize; ++k) {
    q.codes[k] = static_cast<std::uint8_t>(codes[k] + scan::kCodeOffset);
  }
  q.squared_norm = static_cast<float>(SquaredNorm(e));
  q.twice_scale = 2.0f * scale;
  q.twice_error_norm = RoundUp(2.0 * std::sqrt(error2));
  q.twice_code_norm = RoundUp(2.0 * double{scale} * std::sqrt(code_norm2));
  WriteRow(row, q);
}

// A block of padding rows (PadRow's values, written at once).
void EmbeddingMatrix::AppendBlock() {
  codes_.resize(codes_.size() + scan::kBlockBytes, scan::kCodeOffset);
  squared_norm_.resize(squared_norm_.size() + scan::kBlockRows, kInfinity);
  for (std::vector<float>* column : {&twice_scale_, &twice_error_norm_, &twice_code_norm_}) {
    column->resize(column->size() + scan::kBlockRows, 0.0f);
  }
}

void EmbeddingMatrix::WriteRow(std::size_t row, const RowQuantization& q) {
  for (std::size_t k = 0; k < kEmbeddingSize; ++k) codes_[scan::CodeIndex(row, k)] = q.codes[k];
  squared_norm_[row] = q.squared_norm;
  twice_scale_[row] = q.twice_scale;
  twice_error_norm_[row] = q.twice_error_norm;
  twice_code_norm_[row] = q.twice_code_norm;
}

// A row the first pass must never keep: squared norm +inf and scale 0 make
// its lower end inf - inf = NaN, which no comparison passes, and its upper
// end +inf, which lowers no minimum.
void EmbeddingMatrix::PadRow(std::size_t row) {
  RowQuantization padding;
  std::fill(std::begin(padding.codes), std::end(padding.codes), scan::kCodeOffset);
  padding.squared_norm = kInfinity;
  WriteRow(row, padding);
}

void EmbeddingMatrix::MoveRow(std::size_t from, std::size_t to) {
  std::copy_n(values_.begin() + static_cast<std::ptrdiff_t>(from * kEmbeddingSize), kEmbeddingSize,
              values_.begin() + static_cast<std::ptrdiff_t>(to * kEmbeddingSize));
  RowQuantization q;
  for (std::size_t k = 0; k < kEmbeddingSize; ++k) q.codes[k] = codes_[scan::CodeIndex(from, k)];
  q.squared_norm = squared_norm_[from];
  q.twice_scale = twice_scale_[from];
  q.twice_error_norm = twice_error_norm_[from];
  q.twice_code_norm = twice_code_norm_[from];
  WriteRow(to, q);
}

void EmbeddingMatrix::EraseOwners(const std::vector<bool>& erased) {
  std::vector<std::size_t> new_owner(erased.size());
  std::size_t kept_owners = 0;
  for (std::size_t o = 0; o < erased.size(); ++o) {
    if (!erased[o]) new_owner[o] = kept_owners++;
  }
  std::vector<std::uint32_t> unquantized;
  std::size_t kept = 0;
  auto next_unquantized = unquantized_rows_.begin();
  for (std::size_t r = 0; r < rows(); ++r) {
    const bool skipped = next_unquantized != unquantized_rows_.end() && *next_unquantized == r;
    if (skipped) ++next_unquantized;
    if (erased[owners_[r]]) continue;
    if (kept != r) MoveRow(r, kept);
    if (skipped) unquantized.push_back(static_cast<std::uint32_t>(kept));
    owners_[kept] = new_owner[owners_[r]];
    ++kept;
  }
  unquantized_rows_ = std::move(unquantized);
  owners_.resize(kept);
  values_.resize(kept * kEmbeddingSize);
  const std::size_t blocks = (kept + scan::kBlockRows - 1) / scan::kBlockRows;
  const std::size_t padded = blocks * scan::kBlockRows;
  for (std::size_t r = kept; r < padded; ++r) PadRow(r);
  codes_.resize(blocks * scan::kBlockBytes);
  for (std::vector<float>* column :
       {&squared_norm_, &twice_scale_, &twice_error_norm_, &twice_code_norm_}) {
    column->resize(padded);
  }
}

void EmbeddingMatrix::ReassignOwner(std::size_t from, std::size_t to) {
  std::replace(owners_.begin(), owners_.end(), from, to);
}

std::vector<EmbeddingMatrix::RowList> EmbeddingMatrix::RowsToRescan(
    std::span<const Embedding> faces, std::span<const float> prune, bool nearest_only) const {
  std::vector<RowList> rescan(faces.size());
  std::vector<scan::Query> queries;
  std::vector<std::size_t> face_of_query;
  for (std::size_t f = 0; f < faces.size(); ++f) {
    if (kernel_ == Kernel::kFloatScan) continue;
    std::optional<scan::Query> query = QuantizeFace(faces[f], MaxQueryCode(kernel_), prune[f]);
    if (!query) continue;  // every row
    queries.push_back(*query);
    face_of_query.push_back(f);
  }
  const scan::QuantizedRows quantized{codes_.data(),           squared_norm_.data(),
                                      twice_scale_.data(),     twice_error_norm_.data(),
                                      twice_code_norm_.data(), codes_.size() / scan::kBlockBytes};
  const scan::Mode mode = nearest_only ? scan::Mode::kNearest : scan::Mode::kWithinPrune;
  std::vector<scan::Result> results(queries.size());
  for (std::size_t first = 0; first < queries.size(); first += scan::kMaxFaces) {
    const std::size_t count = std::min(scan::kMaxFaces, queries.size() - first);
    ScanFor(kernel_)(quantized, {queries.data() + first, count}, mode,
                     {results.data() + first, count});
  }
  for (std::size_t q = 0; q < queries.size(); ++q) {
    const float limit =
        nearest_only ? std::min(queries[q].prune, results[q].min_upper) : queries[q].prune;
    std::vector<std::uint32_t> wanted;
    for (const scan::Candidate& candidate : results[q].candidates) {
      if (candidate.lower <= limit) wanted.push_back(candidate.row);
    }
    RowList& rows = rescan[face_of_query[q]];
    rows.emplace();
    std::merge(wanted.begin(), wanted.end(), unquantized_rows_.begin(), unquantized_rows_.end(),
               std::back_inserter(*rows));
  }
  return rescan;
}

std::optional<EmbeddingMatrix::Hit> EmbeddingMatrix::Nearest(const Embedding& q, float max_distance,
                                                             SearchStats* stats) const {
  if (rows() == 0) return std::nullopt;
  const float prune = PruneLimit(max_distance);
  const RowList rescan = RowsToRescan({&q, 1}, {&prune, 1}, true).front();
  if (stats != nullptr) stats->rescanned_rows += rescan ? rescan->size() : rows();
  // Ascending rows and a strict comparison: the lowest of equal rows, as
  // the float scan.
  float best = kInfinity;
  std::size_t best_row = 0;
  const auto consider = [&](std::size_t r) {
    const float d = SquaredDistance(q.data(), row(r));
    if (d < best) {
      best = d;
      best_row = r;
    }
  };
  if (rescan) {
    for (const std::uint32_t r : *rescan) consider(r);
  } else {
    for (std::size_t r = 0; r < rows(); ++r) consider(r);
  }
  // Also false for a NaN face, whose every distance is NaN.
  if (!(best < kInfinity)) return std::nullopt;
  const float distance = std::sqrt(best);
  if (!(distance <= max_distance)) return std::nullopt;
  return Hit{best_row, owners_[best_row], distance};
}

std::vector<std::vector<EmbeddingMatrix::OwnerHit>> EmbeddingMatrix::NearestPerOwner(
    std::span<const Embedding> faces, std::span<const float> max_distance,
    const std::vector<bool>& skip_owner, SearchStats* stats) const {
  std::vector<float> prune(faces.size());
  std::transform(max_distance.begin(), max_distance.end(), prune.begin(), PruneLimit);
  const std::vector<RowList> rescan = RowsToRescan(faces, prune, false);
  std::vector<std::vector<OwnerHit>> hits(faces.size());
  for (std::size_t f = 0; f < faces.size(); ++f) {
    if (stats != nullptr) stats->rescanned_rows += rescan[f] ? rescan[f]->size() : rows();
    hits[f] = rescan[f] ? OwnersWithin(faces[f], *rescan[f], max_distance[f], skip_owner)
                        : OwnersWithin(faces[f], max_distance[f], skip_owner);
  }
  return hits;
}

std::vector<EmbeddingMatrix::OwnerHit> EmbeddingMatrix::OwnersWithin(
    const Embedding& face, const std::vector<std::uint32_t>& rows, float max_distance,
    const std::vector<bool>& skip_owner) const {
  // (owner, squared distance), then the least per owner, as the float
  // scan's std::min from +inf gives it.
  std::vector<std::pair<std::size_t, float>> distances;
  for (const std::uint32_t r : rows) {
    if (skip_owner[owners_[r]]) continue;
    distances.emplace_back(owners_[r], SquaredDistance(face.data(), row(r)));
  }
  std::sort(distances.begin(), distances.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<OwnerHit> hits;
  for (std::size_t i = 0; i < distances.size();) {
    const std::size_t owner = distances[i].first;
    float nearest = kInfinity;
    for (; i < distances.size() && distances[i].first == owner; ++i) {
      nearest = std::min(nearest, distances[i].second);
    }
    const float distance = std::sqrt(nearest);
    if (distance <= max_distance) hits.push_back({owner, distance});
  }
  return hits;
}

std::vector<EmbeddingMatrix::OwnerHit> EmbeddingMatrix::OwnersWithin(
    const Embedding& face, float max_distance, const std::vector<bool>& skip_owner) const {
  std::vector<float> nearest(skip_owner.size(), kInfinity);
  std::vector<bool> has_rows(skip_owner.size(), false);
  for (std::size_t r = 0; r < rows(); ++r) {
    const std::size_t owner = owners_[r];
    if (skip_owner[owner]) continue;
    has_rows[owner] = true;
    nearest[owner] = std::min(nearest[owner], SquaredDistance(face.data(), row(r)));
  }
  std::vector<OwnerHit> hits;
  for (std::size_t o = 0; o < nearest.size(); ++o) {
    const float distance = std::sqrt(nearest[o]);
    if (has_rows[o] && distance <= max_distance) hits.push_back({o, distance});
  }
  return hits;
}

}  // namespace pmf::face_gallery
