#include "pmf/geometry/calibration_profile.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <numbers>
#include <sstream>
#include <utility>

namespace pmf::geometry {
namespace {

constexpr std::string_view kImageWidthKey = "image_width";
constexpr std::string_view kFovKey = "horizontal_fov_deg";
constexpr std::string_view kHeaderKey = "limb";

bool IsPositiveFinite(double value) { return std::isfinite(value) && value > 0.0; }

// Debian's Abseil has its own string_view, so the small text helpers are ours.
std::string_view Trim(std::string_view text) {
  const auto blank = [](char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; };
  while (!text.empty() && blank(text.front())) text.remove_prefix(1);
  while (!text.empty() && blank(text.back())) text.remove_suffix(1);
  return text;
}

std::vector<std::string_view> Split(std::string_view text, char separator) {
  std::vector<std::string_view> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t end = text.find(separator, start);
    if (end == std::string_view::npos) {
      parts.push_back(text.substr(start));
      return parts;
    }
    parts.push_back(text.substr(start, end - start));
    start = end + 1;
  }
}

// The whole field must be the number.
bool ParseDouble(std::string_view text, double* value) {
  if (text.empty()) return false;
  if (text.front() == '+') text.remove_prefix(1);
  const auto result = std::from_chars(text.data(), text.data() + text.size(), *value);
  return result.ec == std::errc() && result.ptr == text.data() + text.size();
}

bool ParseInt(std::string_view text, int* value) {
  if (text.empty()) return false;
  const auto result = std::from_chars(text.data(), text.data() + text.size(), *value);
  return result.ec == std::errc() && result.ptr == text.data() + text.size();
}

std::string FormatNumber(const char* format, double value) {
  char text[64];
  std::snprintf(text, sizeof(text), format, value);
  return text;
}

// Numbers in messages: as short as exact enough.
std::string Num(double value) { return FormatNumber("%g", value); }

// d at which the line through (d_a, v_a), (d_b, v_b) takes the value v.
double InterpolateDistance(double d_a, double v_a, double d_b, double v_b, double v) {
  if (v_a == v_b) return d_a;
  return d_a + (v - v_a) / (v_b - v_a) * (d_b - d_a);
}

// The original table's names ("R_Flank", "NeckToNose") as LimbName spells
// them ("right_flank", "neck_to_nose").
std::string FromOriginalName(std::string_view name) {
  std::string out;
  if (name.starts_with("R_")) {
    out = "right_";
    name.remove_prefix(2);
  } else if (name.starts_with("L_")) {
    out = "left_";
    name.remove_prefix(2);
  }
  for (std::size_t i = 0; i < name.size(); ++i) {
    const char c = name[i];
    if (std::isupper(static_cast<unsigned char>(c))) {
      if (i > 0) out += '_';
      out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    } else {
      out += c;
    }
  }
  return out;
}

bool ParseLimbName(std::string_view name, Limb* limb) {
  return LimbFromName(name, limb) || LimbFromName(FromOriginalName(name), limb);
}

std::string KnownLimbNames() {
  std::string names;
  for (Limb limb : AllLimbs()) {
    if (!names.empty()) names += ", ";
    names += LimbName(limb);
  }
  return names;
}

core::Status LineError(int line, const std::string& message) {
  return absl::InvalidArgumentError("line " + std::to_string(line) + ": " + message);
}

// "3", "3m", "2.5 m" -> metres.
bool ParseDistance(std::string_view field, double* distance_m) {
  field = Trim(field);
  if (field.ends_with('m')) field.remove_suffix(1);
  return ParseDouble(Trim(field), distance_m);
}

// What the parser has read so far.
struct ParseState {
  std::optional<int> image_width;
  std::optional<double> fov_deg;
  std::optional<std::vector<double>> distances_m;
  int header_line = 0;
  // Limb rows, kept until the header and the key lines are all known.
  std::array<std::optional<std::vector<std::optional<double>>>, kNumLimbs> rows;
};

core::Status ParseImageWidth(const std::vector<std::string_view>& fields, int line,
                             ParseState& state) {
  int width = 0;
  if (state.image_width) return LineError(line, "image_width given twice");
  if (fields.size() != 2 || !ParseInt(fields[1], &width) || width <= 0) {
    return LineError(line, "expected 'image_width,<pixels>' with a positive integer");
  }
  state.image_width = width;
  return absl::OkStatus();
}

core::Status ParseFov(const std::vector<std::string_view>& fields, int line, ParseState& state) {
  double fov = 0.0;
  if (state.fov_deg) return LineError(line, "horizontal_fov_deg given twice");
  if (fields.size() != 2 || !ParseDouble(fields[1], &fov) || !std::isfinite(fov) || fov <= 0.0 ||
      fov >= 180.0) {
    return LineError(line, "expected 'horizontal_fov_deg,<degrees>' in (0, 180)");
  }
  state.fov_deg = fov;
  return absl::OkStatus();
}

core::Status ParseHeader(const std::vector<std::string_view>& fields, int line, ParseState& state) {
  if (state.distances_m) {
    return LineError(
        line, "second 'limb' header (first on line " + std::to_string(state.header_line) + ")");
  }
  if (fields.size() < 2) return LineError(line, "the 'limb' header lists no distance");
  std::vector<double> distances;
  for (std::size_t i = 1; i < fields.size(); ++i) {
    double d = 0.0;
    if (!ParseDistance(fields[i], &d) || !IsPositiveFinite(d)) {
      return LineError(line, "distance '" + std::string(fields[i]) +
                                 "' is not a positive number of metres like '3m'");
    }
    if (!distances.empty() && d <= distances.back()) {
      return LineError(line, "distances must be strictly increasing");
    }
    distances.push_back(d);
  }
  state.distances_m = std::move(distances);
  state.header_line = line;
  return absl::OkStatus();
}

core::Status ParseLimbRow(const std::vector<std::string_view>& fields, int line,
                          ParseState& state) {
  Limb limb;
  if (!ParseLimbName(fields[0], &limb)) {
    return LineError(line, "unknown limb '" + std::string(fields[0]) +
                               "'; expected one of: " + KnownLimbNames());
  }
  if (!state.distances_m) {
    return LineError(line, "limb row before the 'limb,<distances>' header");
  }
  auto& row = state.rows[static_cast<std::size_t>(limb)];
  if (row) return LineError(line, "limb '" + std::string(fields[0]) + "' given twice");
  const std::size_t expected = state.distances_m->size() + 1;
  if (fields.size() != expected) {
    return LineError(line, "limb '" + std::string(fields[0]) + "' has " +
                               std::to_string(fields.size() - 1) + " values, the header has " +
                               std::to_string(expected - 1) + " distances");
  }
  row.emplace();
  for (std::size_t i = 1; i < fields.size(); ++i) {
    if (fields[i].empty() || fields[i] == "-") {
      row->push_back(std::nullopt);
      continue;
    }
    double length = 0.0;
    if (!ParseDouble(fields[i], &length) || !IsPositiveFinite(length)) {
      return LineError(line, "length '" + std::string(fields[i]) + "' of '" +
                                 std::string(fields[0]) +
                                 "' is not a positive number of pixels (or '-')");
    }
    row->push_back(length);
  }
  return absl::OkStatus();
}

core::Status ParseLine(std::string_view text, int line, ParseState& state) {
  std::vector<std::string_view> fields = Split(text, ',');
  for (std::string_view& field : fields) field = Trim(field);
  if (fields[0] == kImageWidthKey) return ParseImageWidth(fields, line, state);
  if (fields[0] == kFovKey) return ParseFov(fields, line, state);
  if (fields[0] == kHeaderKey) return ParseHeader(fields, line, state);
  return ParseLimbRow(fields, line, state);
}

core::StatusOr<CalibrationProfile> Finish(ParseState state) {
  if (!state.image_width) return absl::InvalidArgumentError("missing the 'image_width,<px>' line");
  if (!state.fov_deg) {
    return absl::InvalidArgumentError("missing the 'horizontal_fov_deg,<degrees>' line");
  }
  if (!state.distances_m) {
    return absl::InvalidArgumentError("missing the 'limb,<distances>' header, e.g. 'limb,1m,2m'");
  }
  PMF_ASSIGN_OR_RETURN(CalibrationProfile profile,
                       CalibrationProfile::Create(*state.image_width, DegToRad(*state.fov_deg),
                                                  std::move(*state.distances_m)));
  for (Limb limb : AllLimbs()) {
    const auto& row = state.rows[static_cast<std::size_t>(limb)];
    if (!row) continue;
    for (std::size_t i = 0; i < row->size(); ++i) {
      if ((*row)[i]) PMF_RETURN_IF_ERROR(profile.SetLength(limb, i, *(*row)[i]));
    }
  }
  return profile;
}

}  // namespace

core::StatusOr<CalibrationProfile> CalibrationProfile::Create(int image_width,
                                                              double horizontal_fov_rad,
                                                              std::vector<double> distances_m) {
  if (image_width <= 0) {
    return absl::InvalidArgumentError("calibration profile image width must be positive, got " +
                                      std::to_string(image_width));
  }
  if (!std::isfinite(horizontal_fov_rad) || horizontal_fov_rad <= 0.0 ||
      horizontal_fov_rad >= std::numbers::pi) {
    return absl::InvalidArgumentError(
        "calibration profile horizontal field of view must be in (0, 180) deg, got " +
        Num(RadToDeg(horizontal_fov_rad)));
  }
  if (distances_m.empty()) {
    return absl::InvalidArgumentError("a calibration profile needs at least one distance");
  }
  for (std::size_t i = 0; i < distances_m.size(); ++i) {
    if (!IsPositiveFinite(distances_m[i])) {
      return absl::InvalidArgumentError("calibrated distance " + Num(distances_m[i]) +
                                        " m is not positive");
    }
    if (i > 0 && distances_m[i] <= distances_m[i - 1]) {
      return absl::InvalidArgumentError("calibrated distances must be strictly increasing");
    }
  }
  CalibrationProfile profile;
  profile.image_width_ = image_width;
  profile.horizontal_fov_rad_ = horizontal_fov_rad;
  for (auto& row : profile.lengths_px_) row.assign(distances_m.size(), std::nullopt);
  profile.distances_m_ = std::move(distances_m);
  return profile;
}

double CalibrationProfile::FocalLengthPx() const {
  return 0.5 * static_cast<double>(image_width_) / std::tan(0.5 * horizontal_fov_rad_);
}

std::optional<double> CalibrationProfile::length_px(Limb limb, std::size_t index) const {
  const auto& row = lengths_px_[static_cast<std::size_t>(limb)];
  return index < row.size() ? row[index] : std::nullopt;
}

core::Status CalibrationProfile::SetLength(Limb limb, std::size_t index, double length_px) {
  if (index >= distances_m_.size()) {
    return absl::OutOfRangeError("distance index " + std::to_string(index) + " >= " +
                                 std::to_string(distances_m_.size()) + " calibrated distances");
  }
  if (!IsPositiveFinite(length_px)) {
    return absl::InvalidArgumentError("limb length " + Num(length_px) + " px of " +
                                      std::string(LimbName(limb)) + " is not positive");
  }
  lengths_px_[static_cast<std::size_t>(limb)][index] = length_px;
  return absl::OkStatus();
}

void CalibrationProfile::ClearLength(Limb limb, std::size_t index) {
  auto& row = lengths_px_[static_cast<std::size_t>(limb)];
  if (index < row.size()) row[index] = std::nullopt;
}

bool CalibrationProfile::HasLimb(Limb limb) const {
  const auto& row = lengths_px_[static_cast<std::size_t>(limb)];
  return std::any_of(row.begin(), row.end(), [](const auto& v) { return v.has_value(); });
}

bool CalibrationProfile::empty() const {
  return std::none_of(AllLimbs().begin(), AllLimbs().end(),
                      [this](Limb limb) { return HasLimb(limb); });
}

std::vector<CalibrationProfile::Sample> CalibrationProfile::Measured(Limb limb) const {
  std::vector<Sample> samples;
  const auto& row = lengths_px_[static_cast<std::size_t>(limb)];
  for (std::size_t i = 0; i < row.size(); ++i) {
    if (row[i]) samples.push_back({distances_m_[i], *row[i]});
  }
  return samples;
}

std::optional<double> CalibrationProfile::ExpectedLengthPx(Limb limb, double distance_m) const {
  if (!IsPositiveFinite(distance_m)) return std::nullopt;
  const std::vector<Sample> samples = Measured(limb);
  if (samples.empty()) return std::nullopt;
  // First sample at or beyond the distance.
  const auto after = std::lower_bound(samples.begin(), samples.end(), distance_m,
                                      [](const Sample& s, double d) { return s.distance_m < d; });
  if (after != samples.end() && after->distance_m == distance_m) return after->length_px;
  if (after == samples.begin()) return after->length_px * after->distance_m / distance_m;
  const Sample& before = *(after - 1);
  if (after == samples.end()) return before.length_px * before.distance_m / distance_m;
  // 1/length is linear in distance for a pinhole camera.
  const double t = (distance_m - before.distance_m) / (after->distance_m - before.distance_m);
  const double inverse = (1.0 - t) / before.length_px + t / after->length_px;
  return 1.0 / inverse;
}

std::optional<double> CalibrationProfile::DistanceForLength(Limb limb, double length_px,
                                                            DistanceInterpolation mode) const {
  if (!IsPositiveFinite(length_px)) return std::nullopt;
  const std::vector<Sample> samples = Measured(limb);
  if (samples.empty()) return std::nullopt;
  auto value = [mode](double length) {
    return mode == DistanceInterpolation::kInverseLength ? 1.0 / length : length;
  };
  const double v = value(length_px);
  for (std::size_t i = 0; i + 1 < samples.size(); ++i) {
    const double v_a = value(samples[i].length_px);
    const double v_b = value(samples[i + 1].length_px);
    if (std::min(v_a, v_b) <= v && v <= std::max(v_a, v_b)) {
      return InterpolateDistance(samples[i].distance_m, v_a, samples[i + 1].distance_m, v_b, v);
    }
  }
  // Outside every measured length: the pinhole law from the extreme point.
  const auto by_length = [](const Sample& a, const Sample& b) { return a.length_px < b.length_px; };
  const Sample& end = length_px > samples.front().length_px
                          ? *std::max_element(samples.begin(), samples.end(), by_length)
                          : *std::min_element(samples.begin(), samples.end(), by_length);
  return end.distance_m * end.length_px / length_px;
}

core::StatusOr<CalibrationProfile> ParseProfile(std::string_view text) {
  ParseState state;
  int line_number = 0;
  for (std::string_view line : Split(text, '\n')) {
    ++line_number;
    line = Trim(line);  // also drops a Windows '\r'
    if (line.empty() || line.front() == '#') continue;
    PMF_RETURN_IF_ERROR(ParseLine(line, line_number, state));
  }
  return Finish(std::move(state));
}

std::string SerializeProfile(const CalibrationProfile& profile, std::string_view comment) {
  std::string out =
      "# pmf limb calibration profile (format: docs/calibration.md).\n"
      "# Pixel length of each limb of one person standing straight and facing the\n"
      "# camera, at each calibrated distance; '-' = not measured.\n";
  if (!comment.empty()) {
    for (std::string_view line : Split(comment, '\n')) {
      out += line.empty() ? "#" : "# ";
      out += line;
      out += '\n';
    }
  }
  out += std::string(kImageWidthKey) + "," + std::to_string(profile.image_width()) + "\n";
  out += std::string(kFovKey) + "," +
         FormatNumber("%.10g", RadToDeg(profile.horizontal_fov_rad())) + "\n";
  out += kHeaderKey;
  for (double d : profile.distances_m()) {
    out += ',';
    out += FormatNumber("%g", d);
    out += 'm';
  }
  out += "\n";
  for (Limb limb : AllLimbs()) {
    out += LimbName(limb);
    for (std::size_t i = 0; i < profile.distances_m().size(); ++i) {
      const std::optional<double> length = profile.length_px(limb, i);
      out += ",";
      // %.6g: 0.004 px must not print as 0.00, which ParseProfile rejects.
      out += length ? FormatNumber("%.6g", *length) : "-";
    }
    out += "\n";
  }
  return out;
}

core::StatusOr<CalibrationProfile> LoadProfile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return absl::NotFoundError("cannot read calibration profile " + path + ": " +
                               std::strerror(errno));
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) {
    return absl::DataLossError("cannot read calibration profile " + path);
  }
  core::StatusOr<CalibrationProfile> profile = ParseProfile(text.str());
  if (!profile.ok()) {
    return absl::Status(profile.status().code(),
                        path + ": " + std::string(profile.status().message()));
  }
  return profile;
}

CalibrationProfile ScaleProfile(const CalibrationProfile& profile, const CameraModel& camera) {
  // Only the width and field of view matter here; the image height may be unknown.
  const bool usable_camera = camera.image_width > 0 && std::isfinite(camera.horizontal_fov_rad) &&
                             camera.horizontal_fov_rad > 0.0 &&
                             camera.horizontal_fov_rad < std::numbers::pi;
  if (!usable_camera || profile.distances_m().empty()) return profile;
  const double ratio = camera.FocalLengthPx() / profile.FocalLengthPx();
  core::StatusOr<CalibrationProfile> scaled = CalibrationProfile::Create(
      camera.image_width, camera.horizontal_fov_rad, profile.distances_m());
  if (!scaled.ok()) return profile;
  for (Limb limb : AllLimbs()) {
    for (std::size_t i = 0; i < profile.distances_m().size(); ++i) {
      if (const std::optional<double> length = profile.length_px(limb, i)) {
        // Cannot fail: a positive length times a positive ratio.
        scaled->SetLength(limb, i, *length * ratio).IgnoreError();
      }
    }
  }
  return *std::move(scaled);
}

}  // namespace pmf::geometry
