// AppearanceModel::Save / Load. File layout (version 1), machine byte order:
//   char[8]  magic "PMFAPPM\n"
//   uint32   format version (kFormatVersion)
//   uint64   payload size [bytes]
//   uint64   FNV-1a 64 of the payload
//   payload: name, config, turn frame count, model images (turn frame, box
//            size, keypoints, descriptors, predicted matches per distance),
//            representatives;
//            version 2 adds: max_input_features, the clothing signature
//            (shirt, trousers: count, then L*, a*, b*, fraction floats).
// Version 1 files (before issue 20) still load: their candidates keep the
// default max_input_features and they have no clothing (SIFT alone).
// The threshold curves are stored as their predicted counts; fraction and
// floor come from the stored config, so a loaded curve is the saved one.
#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <system_error>

#include "absl/strings/str_cat.h"
#include "binary_io.h"
#include "pmf/target_id/appearance_model.h"

namespace pmf::target_id {
namespace {

constexpr char kMagic[8] = {'P', 'M', 'F', 'A', 'P', 'P', 'M', '\n'};
constexpr std::uint32_t kFormatVersion = 2;
constexpr std::uint32_t kOldestReadableVersion = 1;
constexpr std::size_t kHeaderSize = sizeof(kMagic) + 4 + 8 + 8;
// Bounds that keep a damaged length field from allocating gigabytes.
constexpr std::uint32_t kMaxName = 4096;
constexpr std::uint32_t kMaxCount = 1 << 20;
constexpr std::uintmax_t kMaxFileBytes = 1ull << 30;

std::string Damaged(const std::filesystem::path& file, const std::string& why) {
  return absl::StrCat("appearance model file ", file.string(), " is damaged: ", why);
}

void WriteConfig(const AppearanceModelConfig& c, ByteWriter* out) {
  out->Put<std::int32_t>(c.model_images);
  out->Put(c.foreground_depth_m);
  out->Put(c.foreground_tolerance_m);
  out->Put<std::int32_t>(c.min_features);
  out->Put(c.threshold_fraction);
  out->Put(c.min_threshold);
  out->Put<std::int32_t>(c.representatives);
  out->PutVector(c.threshold_distances_m);
  out->Put(c.model_distance_m);
  out->Put<std::int32_t>(c.match.max_features);
  out->Put(c.match.ratio);
  out->Put(c.match.ransac_reprojection_px);
  out->Put<std::int32_t>(c.match.ransac_iterations);
  out->Put(c.match.ransac_confidence);
  out->Put<std::uint8_t>(c.match.plausible_homographies_only ? 1 : 0);
}

bool ReadFlag(ByteReader* in, bool* flag) {
  std::uint8_t byte = 0;
  if (!in->Get(&byte) || byte > 1) return false;
  *flag = byte == 1;
  return true;
}

bool ReadConfig(ByteReader* in, AppearanceModelConfig* c) {
  return in->Get(&c->model_images) && in->Get(&c->foreground_depth_m) &&
         in->Get(&c->foreground_tolerance_m) && in->Get(&c->min_features) &&
         in->Get(&c->threshold_fraction) && in->Get(&c->min_threshold) &&
         in->Get(&c->representatives) && in->GetVector(&c->threshold_distances_m, kMaxCount) &&
         in->Get(&c->model_distance_m) && in->Get(&c->match.max_features) &&
         in->Get(&c->match.ratio) && in->Get(&c->match.ransac_reprojection_px) &&
         in->Get(&c->match.ransac_iterations) && in->Get(&c->match.ransac_confidence) &&
         ReadFlag(in, &c->match.plausible_homographies_only);
}

void WriteClusters(const std::vector<ColourCluster>& clusters, ByteWriter* out) {
  out->Put<std::uint32_t>(static_cast<std::uint32_t>(clusters.size()));
  for (const ColourCluster& c : clusters) {
    out->Put(c.lab[0]), out->Put(c.lab[1]), out->Put(c.lab[2]), out->Put(c.fraction);
  }
}

bool ReadClusters(ByteReader* in, std::vector<ColourCluster>* clusters) {
  std::uint32_t count = 0;
  if (!in->Get(&count) || count > kMaxCount) return false;
  clusters->resize(count);
  for (ColourCluster& c : *clusters) {
    if (!(in->Get(&c.lab[0]) && in->Get(&c.lab[1]) && in->Get(&c.lab[2]) && in->Get(&c.fraction) &&
          std::isfinite(c.lab[0]) && std::isfinite(c.lab[1]) && std::isfinite(c.lab[2]) &&
          std::isfinite(c.fraction) && c.fraction >= 0.0f)) {
      return false;
    }
  }
  return true;
}

void WriteFeatures(const Features& f, ByteWriter* out) {
  out->Put<std::uint32_t>(static_cast<std::uint32_t>(f.keypoints.size()));
  for (const cv::KeyPoint& k : f.keypoints) {
    out->Put(k.pt.x), out->Put(k.pt.y), out->Put(k.size), out->Put(k.angle);
    out->Put(k.response), out->Put<std::int32_t>(k.octave), out->Put<std::int32_t>(k.class_id);
  }
  const cv::Mat descriptors = f.descriptors.isContinuous() ? f.descriptors : f.descriptors.clone();
  out->Put<std::int32_t>(descriptors.cols);
  if (!descriptors.empty()) out->PutBytes(descriptors.data, descriptors.total() * sizeof(float));
}

bool ReadFeatures(ByteReader* in, Features* f) {
  std::uint32_t count = 0;
  if (!in->Get(&count) || count > kMaxCount) return false;
  f->keypoints.resize(count);
  for (cv::KeyPoint& k : f->keypoints) {
    if (!(in->Get(&k.pt.x) && in->Get(&k.pt.y) && in->Get(&k.size) && in->Get(&k.angle) &&
          in->Get(&k.response) && in->Get(&k.octave) && in->Get(&k.class_id))) {
      return false;
    }
  }
  std::int32_t cols = 0;
  if (!in->Get(&cols) || cols != kSiftDescriptorSize) return false;
  f->descriptors.create(static_cast<int>(count), cols, CV_32F);
  return count == 0 || in->GetBytes(f->descriptors.data, f->descriptors.total() * sizeof(float));
}

void WriteImage(const ModelImage& image, ByteWriter* out) {
  out->Put<std::int32_t>(image.turn_frame);
  out->Put<std::int32_t>(image.size.width);
  out->Put<std::int32_t>(image.size.height);
  WriteFeatures(image.features, out);
  out->PutVector(image.threshold.predicted());
}

bool ReadImage(ByteReader* in, const AppearanceModelConfig& config, ModelImage* image) {
  std::vector<double> predicted;
  if (!(in->Get(&image->turn_frame) && in->Get(&image->size.width) &&
        in->Get(&image->size.height) && ReadFeatures(in, &image->features) &&
        in->GetVector(&predicted, kMaxCount))) {
    return false;
  }
  auto curve = ThresholdCurve::Create(config.threshold_distances_m, std::move(predicted),
                                      config.threshold_fraction, config.min_threshold);
  if (!curve.ok()) return false;
  image->threshold = *std::move(curve);
  return true;
}

core::StatusOr<std::string> ReadWholeFile(const std::filesystem::path& file) {
  std::error_code error;
  const std::uintmax_t size = std::filesystem::file_size(file, error);
  std::ifstream in(file, std::ios::binary);
  if (error || !in) {
    return absl::NotFoundError(absl::StrCat("cannot open appearance model file ", file.string()));
  }
  if (size > kMaxFileBytes) {
    return absl::InvalidArgumentError(
        absl::StrCat("appearance model file ", file.string(), " is too large (", size, " bytes)"));
  }
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return bytes;
}

// The payload of `bytes` after checking magic, version, size and checksum.
core::StatusOr<std::string_view> CheckHeader(const std::filesystem::path& file,
                                             std::string_view bytes, std::uint32_t* version_out) {
  if (bytes.size() < kHeaderSize || std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0) {
    return absl::InvalidArgumentError(
        absl::StrCat(file.string(), " is not a pmf appearance model file"));
  }
  ByteReader header(bytes.substr(sizeof(kMagic), kHeaderSize - sizeof(kMagic)));
  std::uint32_t version = 0;
  std::uint64_t payload_size = 0, checksum = 0;
  header.Get(&version), header.Get(&payload_size), header.Get(&checksum);
  if (version < kOldestReadableVersion || version > kFormatVersion) {
    return absl::FailedPreconditionError(
        absl::StrCat("appearance model file ", file.string(), " has format version ", version,
                     "; this build reads versions ", kOldestReadableVersion, "-", kFormatVersion,
                     " (build the model again)"));
  }
  *version_out = version;
  const std::string_view payload = bytes.substr(kHeaderSize);
  if (payload.size() != payload_size) {
    return absl::InvalidArgumentError(Damaged(
        file, absl::StrCat("payload is ", payload.size(), " bytes, header says ", payload_size)));
  }
  if (Fnv1a64(payload) != checksum) return absl::InvalidArgumentError(Damaged(file, "checksum"));
  return payload;
}

core::Status WriteAll(int fd, const std::string& bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return absl::InternalError(std::strerror(errno));
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) return absl::InternalError(std::strerror(errno));
  return absl::OkStatus();
}

// Unique per process and call, so concurrent saves never share a temp file.
std::filesystem::path TempPath(const std::filesystem::path& file) {
  static std::atomic<unsigned> counter{0};
  return file.string() + absl::StrCat(".tmp-", ::getpid(), "-", counter++);
}

// Makes the rename itself durable; best effort (some filesystems refuse).
void SyncDirectory(const std::filesystem::path& file) {
  const std::filesystem::path dir = file.has_parent_path() ? file.parent_path() : ".";
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

struct ModelFileAccess {
  static std::string Payload(const AppearanceModel& m) {
    ByteWriter out;
    out.PutString(m.name_);
    WriteConfig(m.config_, &out);
    out.Put<std::int32_t>(m.turn_frames_);
    out.Put<std::uint32_t>(static_cast<std::uint32_t>(m.images_.size()));
    for (const ModelImage& image : m.images_) WriteImage(image, &out);
    out.PutVector(m.representatives_);
    out.Put<std::int32_t>(m.config_.match.max_input_features);
    WriteClusters(m.clothing_.shirt, &out);
    WriteClusters(m.clothing_.trousers, &out);
    return out.bytes();
  }

  static bool Parse(std::string_view payload, std::uint32_t version, AppearanceModel* m) {
    ByteReader in(payload);
    std::uint32_t images = 0;
    if (!(in.GetString(&m->name_, kMaxName) && ReadConfig(&in, &m->config_) &&
          m->config_.Validate().ok() && in.Get(&m->turn_frames_) && in.Get(&images) && images > 0 &&
          images <= kMaxCount)) {
      return false;
    }
    m->images_.resize(images);
    for (ModelImage& image : m->images_) {
      if (!ReadImage(&in, m->config_, &image)) return false;
    }
    if (!in.GetVector(&m->representatives_, kMaxCount)) return false;
    if (version >= 2 &&
        !(in.Get(&m->config_.match.max_input_features) && m->config_.Validate().ok() &&
          ReadClusters(&in, &m->clothing_.shirt) && ReadClusters(&in, &m->clothing_.trousers))) {
      return false;
    }
    return in.at_end() && Consistent(*m);
  }

  static bool Consistent(const AppearanceModel& m) {
    std::set<int> seen;
    for (int r : m.representatives_) {
      if (r < 0 || r >= m.size() || !seen.insert(r).second) return false;
    }
    return !m.representatives_.empty();
  }
};

std::string AppearanceModel::Encode() const {
  const std::string payload = ModelFileAccess::Payload(*this);
  ByteWriter header;
  header.PutBytes(kMagic, sizeof(kMagic));
  header.Put<std::uint32_t>(kFormatVersion);
  header.Put<std::uint64_t>(payload.size());
  header.Put<std::uint64_t>(Fnv1a64(payload));
  return header.bytes() + payload;
}

core::StatusOr<AppearanceModel> AppearanceModel::Decode(std::string_view bytes,
                                                        const std::string& source) {
  std::uint32_t version = 0;
  PMF_ASSIGN_OR_RETURN(const std::string_view payload, CheckHeader(source, bytes, &version));
  AppearanceModel model;
  if (!ModelFileAccess::Parse(payload, version, &model)) {
    return absl::InvalidArgumentError(Damaged(source, "inconsistent content"));
  }
  return model;
}

core::Status AppearanceModel::Save(const std::filesystem::path& file) const {
  const std::filesystem::path temp = TempPath(file);
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    return absl::InternalError(absl::StrCat("cannot write appearance model file ", temp.string(),
                                            ": ", std::strerror(errno)));
  }
  core::Status written = WriteAll(fd, Encode());
  if (::close(fd) != 0 && written.ok()) written = absl::InternalError(std::strerror(errno));
  std::error_code error;
  if (written.ok()) {
    std::filesystem::rename(temp, file, error);
    if (error) written = absl::InternalError(error.message());
  }
  if (!written.ok()) {
    std::filesystem::remove(temp, error);
    return absl::InternalError(absl::StrCat("cannot write appearance model file ", file.string(),
                                            ": ", written.message()));
  }
  SyncDirectory(file);
  return absl::OkStatus();
}

core::StatusOr<AppearanceModel> AppearanceModel::Load(const std::filesystem::path& file) {
  PMF_ASSIGN_OR_RETURN(const std::string bytes, ReadWholeFile(file));
  return Decode(bytes, file.string());
}

}  // namespace pmf::target_id
