#include "pmf/face/face_embedder.h"

#include <dlfcn.h>

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <dlib/dnn.h>
#include <dlib/image_processing.h>
#include <dlib/opencv/cv_image.h>

#include "dlib_image.h"
#include "dlib_resnet.h"
#include "pmf/core/paths.h"
#include "pmf/core/spellings.h"
#include "pmf/face/face_detector.h"
#include "pmf/nn/xnnpack_graph.h"
#include "resnet_flat_model.h"

namespace pmf::face {
namespace {

using dlib_resnet::ResNet;
static_assert(dlib_resnet::kInputSize == kChipSize);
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
struct ResNetFaceEmbedder::Networks {
  dlib::shape_predictor landmarks;
  // One of the two, by backend; index = copy.
  std::vector<std::unique_ptr<ResNet>> dlib_nets;
  std::vector<std::unique_ptr<nn::XnnpackGraph>> graphs;
  ResNetInputNormalisation input;  // xnnpack: what dlib's input layer does
  std::mutex mutex;
  std::condition_variable released;
  std::vector<std::size_t> free;  // guarded by mutex

  // The XNNPACK backend's copies of the graph: the first on a pool of the
  // hardware threads (a lone face gets all cores), the others on their
  // callers (several faces of a frame run in parallel, one per copy).
  core::Status CompileGraphs(ResNet& net, int copies) {
    PMF_ASSIGN_OR_RETURN(ResNetFlatModel flat, ToFlatModel(net));
    input = flat.input;
    auto model = std::make_shared<const nn::FlatModel>(std::move(flat.model));
    PMF_ASSIGN_OR_RETURN(nn::XnnpackThreadpool pool, nn::MakeXnnpackThreadpool(0));
    for (int copy = 0; copy < copies; ++copy) {
      PMF_ASSIGN_OR_RETURN(auto graph,
                           nn::XnnpackGraph::Create(model, kChipSize, kChipSize,
                                                    copy == 0 ? pool : nn::XnnpackThreadpool()));
      graphs.push_back(std::move(graph));
    }
    return absl::OkStatus();
  }

  std::size_t copies() const { return std::max(dlib_nets.size(), graphs.size()); }

  std::size_t Acquire() {
    std::unique_lock lock(mutex);
    released.wait(lock, [&] { return !free.empty(); });
    const std::size_t copy = free.back();
    free.pop_back();
    return copy;
  }
  void Release(std::size_t copy) {
    {
      std::lock_guard lock(mutex);
      free.push_back(copy);
    }
    released.notify_one();
  }

  // Embeddings of chips[begin, end) on one copy. `alone`: no other part runs
  // at the same time, so XNNPACK may use its thread pool.
  void RunPart(std::size_t copy, const std::vector<Chip>& chips, std::size_t begin, std::size_t end,
               bool alone, unsigned long batch_size, Embedding* out) {
    if (!dlib_nets.empty()) {
      const std::vector<Chip> mine(chips.begin() + static_cast<std::ptrdiff_t>(begin),
                                   chips.begin() + static_cast<std::ptrdiff_t>(end));
      const std::vector<dlib::matrix<float, 0, 1>> vectors = (*dlib_nets[copy])(mine, batch_size);
      for (std::size_t i = 0; i < vectors.size(); ++i) out[begin + i] = ToEmbedding(vectors[i]);
      return;
    }
    nn::XnnpackGraph& graph = *graphs[copy];
    for (std::size_t i = begin; i < end; ++i) {
      FillInput(chips[i], graph.input());
      const core::Status status = alone ? graph.Invoke() : graph.InvokeOnCaller();
      if (!status.ok()) throw std::runtime_error(std::string(status.message()));
      std::copy_n(graph.output(0), out[i].size(), out[i].begin());
    }
  }

  // (value - mean) / 256 per RGB channel, NHWC.
  void FillInput(const Chip& chip, float* tensor) const {
    for (long r = 0; r < chip.nr(); ++r) {
      for (long c = 0; c < chip.nc(); ++c) {
        const dlib::rgb_pixel& pixel = chip(r, c);
        *tensor++ = (pixel.red - input.rgb_mean[0]) * input.scale;
        *tensor++ = (pixel.green - input.rgb_mean[1]) * input.scale;
        *tensor++ = (pixel.blue - input.rgb_mean[2]) * input.scale;
      }
    }
  }

  // Embeddings of `chips` in order: contiguous parts on up to copies() at
  // once, the first on the calling thread. Throws what the backend throws.
  std::vector<Embedding> Run(const std::vector<Chip>& chips, unsigned long batch_size) {
    std::vector<Embedding> embeddings(chips.size());
    const std::size_t parts = std::min(copies(), chips.size());
    auto run_part = [&](std::size_t part) {
      const std::size_t begin = chips.size() * part / parts;
      const std::size_t end = chips.size() * (part + 1) / parts;
      const std::size_t copy = Acquire();
      try {
        RunPart(copy, chips, begin, end, parts == 1, batch_size, embeddings.data());
      } catch (...) {
        Release(copy);
        throw;
      }
      Release(copy);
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
    return embeddings;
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

core::StatusOr<EmbeddingBackend> ParseEmbeddingBackend(std::string_view name) {
  if (const auto backend = core::FromSpelling(kEmbeddingBackendNames, name)) return *backend;
  return absl::InvalidArgumentError("face embedding backend must be xnnpack or dlib, got \"" +
                                    std::string(name) + "\"");
}

std::string_view EmbeddingBackendName(EmbeddingBackend backend) {
  return core::SpellingOf(kEmbeddingBackendNames, backend, "unknown");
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
  PMF_ASSIGN_OR_RETURN(std::unique_ptr<ResNetFaceEmbedder> embedder,
                       ResNetFaceEmbedder::Create(config));
  return std::unique_ptr<FaceEmbedder>(std::move(embedder));
}

core::StatusOr<FaceObservation> FaceEmbedder::Embed(const cv::Mat& bgr, const core::Box& face) {
  PMF_ASSIGN_OR_RETURN(std::vector<FaceObservation> faces, EmbedAll(bgr, {&face, 1}));
  return std::move(faces.front());
}

core::StatusOr<std::unique_ptr<ResNetFaceEmbedder>> ResNetFaceEmbedder::Create(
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
  if (resolved.backend == EmbeddingBackend::kXnnpack) {
    PMF_RETURN_IF_ERROR(networks->CompileGraphs(*net, resolved.workers));
  } else {
    networks->dlib_nets.push_back(std::move(net));
    while (static_cast<int>(networks->dlib_nets.size()) < resolved.workers) {
      networks->dlib_nets.push_back(std::make_unique<ResNet>(*networks->dlib_nets.front()));
    }
    if (resolved.workers > 1) UseOneBlasThreadPerCall();
  }
  for (std::size_t copy = 0; copy < networks->copies(); ++copy) networks->free.push_back(copy);
  auto embedder = std::unique_ptr<ResNetFaceEmbedder>(
      new ResNetFaceEmbedder(std::move(resolved), std::move(networks)));
  // Warm-up: the first forward allocates each copy's buffers; keep that out of requests.
  const std::vector<cv::Mat> grey_chips(
      static_cast<std::size_t>(embedder->config_.workers),
      cv::Mat(kChipSize, kChipSize, CV_8UC3, cv::Scalar::all(128)));
  PMF_RETURN_IF_ERROR(embedder->EmbedChips(grey_chips).status());
  return embedder;
}

ResNetFaceEmbedder::ResNetFaceEmbedder(FaceEmbedderConfig config,
                                       std::unique_ptr<Networks> networks)
    : config_(std::move(config)), networks_(std::move(networks)) {}

ResNetFaceEmbedder::~ResNetFaceEmbedder() = default;

std::string ResNetFaceEmbedder::ModelVersion() const {
  return std::string(
             "dlib_face_recognition_resnet_model_v1 + shape_predictor_5_face_landmarks "
             "(Debian dlib 19.24+dfsg-1 models), run by ") +
         std::string(EmbeddingBackendName(config_.backend));
}

core::StatusOr<std::vector<FaceObservation>> ResNetFaceEmbedder::EmbedAll(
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
    const std::vector<Embedding> embeddings =
        networks_->Run(chips, static_cast<unsigned long>(config_.batch_size));
    for (std::size_t i = 0; i < faces.size(); ++i) observations[i].embedding = embeddings[i];
  } catch (const std::exception& e) {
    return absl::InternalError(std::string("face embedding failed: ") + e.what());
  }
  return observations;
}

core::StatusOr<std::vector<Embedding>> ResNetFaceEmbedder::EmbedChips(
    std::span<const cv::Mat> chips) {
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
  try {
    return networks_->Run(inputs, static_cast<unsigned long>(config_.batch_size));
  } catch (const std::exception& e) {
    return absl::InternalError(std::string("face embedding failed: ") + e.what());
  }
}

}  // namespace pmf::face
