#include "pmf/face/face_embedder.h"

#include <dlfcn.h>

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <filesystem>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <dlib/dnn.h>
#include <dlib/image_processing.h>
#include <dlib/opencv/cv_image.h>

#include "dlib_image.h"
#include "pmf/core/paths.h"
#include "pmf/face/face_detector.h"

namespace pmf::face {
namespace {

// The ResNet exactly as dlib's examples/dnn_face_recognition_ex.cpp declares
// it (a ResNet-34 with fewer filters per layer, 150x150 RGB in, 128-D out):
// deserialize() needs the very same layer types.
template <template <int, template <typename> class, int, typename> class block, int N,
          template <typename> class BN, typename SUBNET>
using residual = dlib::add_prev1<block<N, BN, 1, dlib::tag1<SUBNET>>>;
template <template <int, template <typename> class, int, typename> class block, int N,
          template <typename> class BN, typename SUBNET>
using residual_down = dlib::add_prev2<
    dlib::avg_pool<2, 2, 2, 2, dlib::skip1<dlib::tag2<block<N, BN, 2, dlib::tag1<SUBNET>>>>>>;
template <int N, template <typename> class BN, int stride, typename SUBNET>
using block =
    BN<dlib::con<N, 3, 3, 1, 1, dlib::relu<BN<dlib::con<N, 3, 3, stride, stride, SUBNET>>>>>;
template <int N, typename SUBNET>
using ares = dlib::relu<residual<block, N, dlib::affine, SUBNET>>;
template <int N, typename SUBNET>
using ares_down = dlib::relu<residual_down<block, N, dlib::affine, SUBNET>>;
template <typename SUBNET>
using alevel0 = ares_down<256, SUBNET>;
template <typename SUBNET>
using alevel1 = ares<256, ares<256, ares_down<256, SUBNET>>>;
template <typename SUBNET>
using alevel2 = ares<128, ares<128, ares_down<128, SUBNET>>>;
template <typename SUBNET>
using alevel3 = ares<64, ares<64, ares<64, ares_down<64, SUBNET>>>>;
template <typename SUBNET>
using alevel4 = ares<32, ares<32, ares<32, SUBNET>>>;
using ResNet = dlib::loss_metric<dlib::fc_no_bias<
    128, dlib::avg_pool_everything<alevel0<alevel1<alevel2<alevel3<alevel4<dlib::max_pool<
             3, 3, 2, 2,
             dlib::relu<dlib::affine<
                 dlib::con<32, 7, 7, 2, 2, dlib::input_rgb_image_sized<kChipSize>>>>>>>>>>>>>;

using Chip = dlib::matrix<dlib::rgb_pixel>;

std::string ModelPath(const std::string& configured, const char* file) {
  return configured.empty() ? (core::ModelsDir() / "dlib" / file).string() : configured;
}

core::Status CheckModelFile(const std::string& path, std::string_view what) {
  if (std::filesystem::is_regular_file(path)) return absl::OkStatus();
  return absl::FailedPreconditionError(std::string(what) + " " + path +
                                       " not found; run scripts/setup");
}

core::Status CheckBox(const cv::Mat& bgr, const core::Box& box) {
  if (!(box.width >= 1.0f && box.height >= 1.0f) || !std::isfinite(box.x) ||
      !std::isfinite(box.y)) {
    return absl::InvalidArgumentError("face box must be at least 1x1 px");
  }
  if (box.x + box.width <= 0 || box.y + box.height <= 0 || box.x >= bgr.cols || box.y >= bgr.rows) {
    return absl::InvalidArgumentError("face box (" + std::to_string(box.x) + ", " +
                                      std::to_string(box.y) + ") lies outside the " +
                                      std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows) +
                                      " image");
  }
  return absl::OkStatus();
}

Embedding ToEmbedding(const dlib::matrix<float, 0, 1>& vector) {
  Embedding embedding{};
  for (long i = 0; i < vector.size() && i < static_cast<long>(embedding.size()); ++i) {
    embedding[i] = vector(i);
  }
  return embedding;
}

// Debian's OpenBLAS exports this; the reference BLAS (the other libblas.so.3
// alternative) does not, and then there is nothing to set.
void UseOneBlasThreadPerCall() {
  using SetThreads = void (*)(int);
  if (auto set = reinterpret_cast<SetThreads>(::dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) {
    set(1);
  }
}

}  // namespace

// The landmark model is shared (shape_predictor::operator() is const and
// keeps no state); each network copy is used by one forward pass at a time.
struct FaceEmbedder::Networks {
  dlib::shape_predictor landmarks;
  std::vector<std::unique_ptr<ResNet>> nets;
  std::mutex mutex;
  std::condition_variable released;
  std::vector<ResNet*> free;  // guarded by mutex

  ResNet* Acquire() {
    std::unique_lock lock(mutex);
    released.wait(lock, [&] { return !free.empty(); });
    ResNet* net = free.back();
    free.pop_back();
    return net;
  }
  void Release(ResNet* net) {
    {
      std::lock_guard lock(mutex);
      free.push_back(net);
    }
    released.notify_one();
  }

  // Descriptors of `chips` in order: contiguous parts on up to nets.size()
  // copies at once, the first on the calling thread. Throws what dlib throws.
  std::vector<dlib::matrix<float, 0, 1>> Run(const std::vector<Chip>& chips,
                                             unsigned long batch_size) {
    std::vector<dlib::matrix<float, 0, 1>> vectors(chips.size());
    const std::size_t parts = std::min(nets.size(), chips.size());
    auto run_part = [&](std::size_t part) {
      const std::size_t begin = chips.size() * part / parts;
      const std::size_t end = chips.size() * (part + 1) / parts;
      const std::vector<Chip> mine(chips.begin() + static_cast<std::ptrdiff_t>(begin),
                                   chips.begin() + static_cast<std::ptrdiff_t>(end));
      ResNet* net = Acquire();
      std::vector<dlib::matrix<float, 0, 1>> out;
      try {
        out = (*net)(mine, batch_size);
      } catch (...) {
        Release(net);
        throw;
      }
      Release(net);
      std::move(out.begin(), out.end(), vectors.begin() + static_cast<std::ptrdiff_t>(begin));
    };
    std::vector<std::thread> helpers;
    std::vector<std::exception_ptr> errors(parts);
    for (std::size_t part = 1; part < parts; ++part) {
      helpers.emplace_back([&, part] {
        try {
          run_part(part);
        } catch (...) {
          errors[part] = std::current_exception();
        }
      });
    }
    if (parts > 0) {
      try {
        run_part(0);
      } catch (...) {
        errors[0] = std::current_exception();
      }
    }
    for (std::thread& helper : helpers) helper.join();
    for (const std::exception_ptr& error : errors) {
      if (error) std::rethrow_exception(error);
    }
    return vectors;
  }
};

namespace {

int WorkerCount(int configured) {
  if (configured > 0) return configured;
  return std::clamp(static_cast<int>(std::thread::hardware_concurrency()), 1, kMaxWorkers);
}

}  // namespace

float Distance(const Embedding& a, const Embedding& b) {
  float sum = 0.0f;
  for (std::size_t i = 0; i < a.size(); ++i) sum += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(sum);
}

core::Status FaceEmbedderConfig::Validate() const {
  if (!(chip_padding >= 0.0 && chip_padding <= 1.0)) {
    return absl::InvalidArgumentError("face chip_padding must be in [0, 1]");
  }
  if (batch_size < 1 || batch_size > 256) {
    return absl::InvalidArgumentError("face batch_size must be in [1, 256]");
  }
  if (workers < 0 || workers > kMaxWorkers) {
    return absl::InvalidArgumentError("face workers must be in [0, " + std::to_string(kMaxWorkers) +
                                      "], got " + std::to_string(workers));
  }
  return absl::OkStatus();
}

core::StatusOr<std::unique_ptr<FaceEmbedder>> FaceEmbedder::Create(
    const FaceEmbedderConfig& config) {
  PMF_RETURN_IF_ERROR(config.Validate());
  FaceEmbedderConfig resolved = config;
  resolved.landmarks_model_path =
      ModelPath(config.landmarks_model_path, "shape_predictor_5_face_landmarks.dat");
  resolved.embedding_model_path =
      ModelPath(config.embedding_model_path, "dlib_face_recognition_resnet_model_v1.dat");
  PMF_RETURN_IF_ERROR(CheckModelFile(resolved.landmarks_model_path, "face landmark model"));
  PMF_RETURN_IF_ERROR(CheckModelFile(resolved.embedding_model_path, "face embedding model"));
  auto networks = std::make_unique<Networks>();
  try {
    dlib::deserialize(resolved.landmarks_model_path) >> networks->landmarks;
  } catch (const std::exception& e) {
    return absl::FailedPreconditionError("cannot load face landmark model " +
                                         resolved.landmarks_model_path + ": " + e.what());
  }
  auto net = std::make_unique<ResNet>();
  try {
    dlib::deserialize(resolved.embedding_model_path) >> *net;
  } catch (const std::exception& e) {
    return absl::FailedPreconditionError("cannot load face embedding model " +
                                         resolved.embedding_model_path + ": " + e.what());
  }
  resolved.workers = WorkerCount(config.workers);
  networks->nets.push_back(std::move(net));
  while (static_cast<int>(networks->nets.size()) < resolved.workers) {
    networks->nets.push_back(std::make_unique<ResNet>(*networks->nets.front()));
  }
  for (const auto& copy : networks->nets) networks->free.push_back(copy.get());
  if (resolved.workers > 1) UseOneBlasThreadPerCall();
  auto embedder =
      std::unique_ptr<FaceEmbedder>(new FaceEmbedder(std::move(resolved), std::move(networks)));
  // Warm-up: the first forward allocates each copy's buffers; keep that out of requests.
  const std::vector<cv::Mat> grey_chips(
      static_cast<std::size_t>(embedder->config_.workers),
      cv::Mat(kChipSize, kChipSize, CV_8UC3, cv::Scalar::all(128)));
  PMF_RETURN_IF_ERROR(embedder->EmbedChips(grey_chips).status());
  return embedder;
}

FaceEmbedder::FaceEmbedder(FaceEmbedderConfig config, std::unique_ptr<Networks> networks)
    : config_(std::move(config)), networks_(std::move(networks)) {}

FaceEmbedder::~FaceEmbedder() = default;

std::string FaceEmbedder::ModelVersion() const {
  return "dlib_face_recognition_resnet_model_v1 + shape_predictor_5_face_landmarks "
         "(Debian dlib 19.24+dfsg-1 models)";
}

core::StatusOr<FaceObservation> FaceEmbedder::Embed(const cv::Mat& bgr, const core::Box& face) {
  PMF_ASSIGN_OR_RETURN(std::vector<FaceObservation> faces, EmbedAll(bgr, {&face, 1}));
  return std::move(faces.front());
}

core::StatusOr<std::vector<FaceObservation>> FaceEmbedder::EmbedAll(
    const cv::Mat& bgr, std::span<const core::Box> faces) {
  PMF_RETURN_IF_ERROR(CheckBgrImage(bgr, "face embedding"));
  for (const core::Box& face : faces) PMF_RETURN_IF_ERROR(CheckBox(bgr, face));
  std::vector<FaceObservation> observations(faces.size());
  std::vector<Chip> chips(faces.size());
  try {
    // A view of the caller's pixels: no copy of a 1920x1080 frame per face.
    const dlib::cv_image<dlib::bgr_pixel> image(bgr);
    for (std::size_t i = 0; i < faces.size(); ++i) {
      const dlib::full_object_detection shape = networks_->landmarks(image, ToDlibRect(faces[i]));
      FaceObservation& observation = observations[i];
      observation.box = faces[i];
      for (unsigned long k = 0; k < shape.num_parts() && k < observation.landmarks.size(); ++k) {
        observation.landmarks[k] = cv::Point2f(static_cast<float>(shape.part(k).x()),
                                               static_cast<float>(shape.part(k).y()));
      }
      dlib::extract_image_chip(
          image, dlib::get_face_chip_details(shape, kChipSize, config_.chip_padding), chips[i]);
      observation.chip = ToBgrMat(chips[i]);
    }
    const std::vector<dlib::matrix<float, 0, 1>> vectors =
        networks_->Run(chips, static_cast<unsigned long>(config_.batch_size));
    for (std::size_t i = 0; i < faces.size(); ++i) {
      observations[i].embedding = ToEmbedding(vectors[i]);
    }
  } catch (const std::exception& e) {
    return absl::InternalError(std::string("dlib face embedding failed: ") + e.what());
  }
  return observations;
}

core::StatusOr<std::vector<Embedding>> FaceEmbedder::EmbedChips(std::span<const cv::Mat> chips) {
  std::vector<Chip> inputs;
  inputs.reserve(chips.size());
  for (const cv::Mat& chip : chips) {
    PMF_RETURN_IF_ERROR(CheckBgrImage(chip, "face chip embedding"));
    if (chip.cols != kChipSize || chip.rows != kChipSize) {
      return absl::InvalidArgumentError("face chips must be 150x150, got " +
                                        std::to_string(chip.cols) + "x" +
                                        std::to_string(chip.rows));
    }
    inputs.push_back(ToRgbMatrix(chip));
  }
  std::vector<Embedding> embeddings;
  try {
    const std::vector<dlib::matrix<float, 0, 1>> vectors =
        networks_->Run(inputs, static_cast<unsigned long>(config_.batch_size));
    for (const auto& vector : vectors) embeddings.push_back(ToEmbedding(vector));
  } catch (const std::exception& e) {
    return absl::InternalError(std::string("dlib face embedding failed: ") + e.what());
  }
  return embeddings;
}

}  // namespace pmf::face
