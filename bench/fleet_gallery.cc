#include "fleet_gallery.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "bench_stats.h"
#include "dlib_shaped.h"
#include "fleet_store.h"
#include "pmf/core/uuid.h"
#include "pmf/face_gallery/embedding_matrix.h"
#include "pmf/face_gallery/frame_assignment.h"
#include "pmf/face_gallery/gallery.h"

namespace pmf::bench {
namespace {

using face_gallery::Embedding;
using face_gallery::EmbeddingMatrix;
using face_gallery::Gallery;
using face_gallery::GalleryConfig;
using face_gallery::kEmbeddingSize;

// The gallery's defaults (GalleryConfig): what Find and ObserveFrame use.
const float kMatchThreshold = GalleryConfig{}.match_threshold;

// The rows, their owners and the faces to look for.
struct FleetFaces {
  face_gallery::GallerySnapshot snapshot;
  std::vector<Embedding> queries;  // half new views of known people, half strangers
};

FleetFaces MakeFleetFaces(const FleetGalleryOptions& options) {
  const face_gallery::testing::DlibShaped shape;
  FleetFaces faces;
  auto& snapshot = faces.snapshot;
  snapshot.identities.reserve(static_cast<std::size_t>(options.identities));
  snapshot.embeddings.reserve(static_cast<std::size_t>(options.identities) * options.views);
  for (int i = 0; i < options.identities; ++i) {
    face_gallery::Identity identity;
    identity.id = core::NewUuidV4();
    identity.first_seen_ms = identity.last_seen_ms = 1;
    identity.auto_learned = true;
    identity.embeddings = options.views;
    const Embedding centre = shape.Centre(static_cast<std::uint32_t>(i));
    for (int v = 0; v < options.views; ++v) {
      snapshot.embeddings.push_back({identity.id, shape.View(centre, static_cast<std::uint32_t>(i),
                                                             static_cast<std::uint32_t>(v))});
    }
    snapshot.identities.push_back(std::move(identity));
  }
  for (int s = 0; s < options.searches; ++s) {
    // Views 1000+ were never stored; people past `identities` never met.
    const auto person = static_cast<std::uint32_t>(s % 2 == 0 ? (s * 7919) % options.identities
                                                              : options.identities + s);
    faces.queries.push_back(shape.View(person, 1000u + static_cast<std::uint32_t>(s)));
  }
  return faces;
}

// Gallery's matching before EmbeddingMatrix (gallery.cc's NearestLocked and
// CandidatesLocked of commit 6749166): the float scan each ratio is against.
class PlainFloatScan {
 public:
  explicit PlainFloatScan(const FleetFaces& faces, std::size_t views)
      : identities_(faces.snapshot.identities.size()) {
    values_.reserve(faces.snapshot.embeddings.size() * kEmbeddingSize);
    for (std::size_t r = 0; r < faces.snapshot.embeddings.size(); ++r) {
      const Embedding& e = faces.snapshot.embeddings[r].vector;
      values_.insert(values_.end(), e.begin(), e.end());
      owners_.push_back(r / views);
    }
  }

  std::size_t Nearest(const Embedding& e) const {
    float best = std::numeric_limits<float>::infinity();
    std::size_t best_row = 0;
    const float* row = values_.data();
    for (std::size_t r = 0; r < owners_.size(); ++r, row += kEmbeddingSize) {
      const float d = face_gallery::SquaredDistance(e.data(), row);
      if (d < best) {
        best = d;
        best_row = r;
      }
    }
    return owners_[best_row];
  }

  std::vector<face_gallery::FaceCandidate> Candidates(std::span<const Embedding> faces) const {
    const std::size_t n = identities_;
    std::vector<float> nearest(faces.size() * n, std::numeric_limits<float>::infinity());
    const float* row = values_.data();
    for (std::size_t r = 0; r < owners_.size(); ++r, row += kEmbeddingSize) {
      for (std::size_t f = 0; f < faces.size(); ++f) {
        float& best = nearest[f * n + owners_[r]];
        best = std::min(best, face_gallery::SquaredDistance(faces[f].data(), row));
      }
    }
    std::vector<face_gallery::FaceCandidate> candidates;
    for (std::size_t f = 0; f < faces.size(); ++f) {
      for (std::size_t i = 0; i < n; ++i) {
        const float distance = std::sqrt(nearest[f * n + i]);
        if (distance <= kMatchThreshold) candidates.push_back({f, i, distance});
      }
    }
    return candidates;
  }

 private:
  std::size_t identities_;
  std::vector<float> values_;
  std::vector<std::size_t> owners_;
};

// Per-face times [ms] of `search` over the queries, `per_call` faces a call.
template <typename Search>
Summary PerFace(const std::vector<Embedding>& queries, std::size_t per_call, Search&& search) {
  std::vector<double> samples;
  for (std::size_t first = 0; first + per_call <= queries.size(); first += per_call) {
    const std::span<const Embedding> faces(queries.data() + first, per_call);
    samples.push_back(Time([&] { search(faces); }) / static_cast<double>(per_call));
  }
  return Summarise(samples);
}

std::vector<Gallery::Sighting> MatchOnly(std::span<const Embedding> faces) {
  std::vector<Gallery::Sighting> sightings;
  for (const Embedding& e : faces) sightings.push_back({e, {}, /*may_learn=*/false});
  return sightings;
}

std::string CpuName() {
  std::ifstream cpuinfo("/proc/cpuinfo");
  for (std::string line; std::getline(cpuinfo, line);) {
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  }
  return "unknown CPU";
}

void PrintRow(const char* name, const Summary& s) {
  std::printf("  %-62s %9.3f %8.3f %8.3f\n", name, s.median, s.p10, s.p90);
}

GalleryConfig FleetConfig(const FleetGalleryOptions& options) {
  GalleryConfig config;
  config.max_identities = options.identities * 2;  // room for c)'s new faces
  config.max_embeddings_per_identity = options.views;
  return config;
}

struct MatchTimes {
  Summary find, plain_nearest, frame1, plain_frame1, frame4, plain_frame4;
};

MatchTimes TimeMatching(const FleetGalleryOptions& options, const FleetFaces& faces,
                        Gallery& gallery) {
  const PlainFloatScan plain(faces, static_cast<std::size_t>(options.views));
  MatchTimes t;
  std::size_t sink = 0;  // keeps the plain scans' results alive
  t.find = PerFace(faces.queries, 1,
                   [&](std::span<const Embedding> f) { sink += gallery.Find(f[0]).has_value(); });
  t.plain_nearest =
      PerFace(faces.queries, 1, [&](std::span<const Embedding> f) { sink += plain.Nearest(f[0]); });
  for (auto [per_call, frame, plain_frame] :
       {std::tuple{std::size_t{1}, &t.frame1, &t.plain_frame1},
        std::tuple{std::size_t{4}, &t.frame4, &t.plain_frame4}}) {
    *frame = PerFace(faces.queries, per_call, [&](std::span<const Embedding> f) {
      sink += gallery.ObserveFrame(MatchOnly(f), {}, /*now_ms=*/2).ok();
    });
    *plain_frame = PerFace(faces.queries, per_call, [&](std::span<const Embedding> f) {
      sink += face_gallery::AssignFacesOneToOne(plain.Candidates(f), f.size()).size();
    });
  }
  if (sink == 0) std::printf("(no search ran)\n");
  return t;
}

// EmbeddingMatrix::Nearest with each kernel here, and the rows it rescans.
void PrintKernels(const FleetFaces& faces, std::size_t views) {
  for (EmbeddingMatrix::Kernel kernel :
       {EmbeddingMatrix::Kernel::kFloatScan, EmbeddingMatrix::Kernel::kPortable,
        EmbeddingMatrix::Kernel::kSsse3, EmbeddingMatrix::Kernel::kAvx2,
        EmbeddingMatrix::Kernel::kAvx512Vnni}) {
    if (!EmbeddingMatrix::Supported(kernel)) {
      std::printf("  EmbeddingMatrix::Nearest, %-36s not run: this CPU lacks it\n",
                  std::string(EmbeddingMatrix::KernelName(kernel)).c_str());
      continue;
    }
    EmbeddingMatrix matrix(kernel);
    matrix.Reserve(faces.snapshot.embeddings.size());
    for (std::size_t r = 0; r < faces.snapshot.embeddings.size(); ++r) {
      matrix.Append(faces.snapshot.embeddings[r].vector, r / views);
    }
    EmbeddingMatrix::SearchStats stats;
    const Summary s = PerFace(faces.queries, 1, [&](std::span<const Embedding> f) {
      (void)matrix.Nearest(f[0], kMatchThreshold, &stats);
    });
    char name[128];
    std::snprintf(name, sizeof name, "EmbeddingMatrix::Nearest, %s (%.1f rows rescanned)",
                  std::string(EmbeddingMatrix::KernelName(kernel)).c_str(),
                  static_cast<double>(stats.rescanned_rows) / faces.queries.size());
    PrintRow(name, s);
  }
}

}  // namespace

int RunFleetGallery(const FleetGalleryOptions& options) {
  if (options.identities < 1 || options.views < 1 || options.searches < 4) {
    std::fprintf(stderr, "pmf-bench: --fleet-identities must be >= 1\n");
    return 2;
  }
  const FleetFaces faces = MakeFleetFaces(options);
  const std::size_t rows = faces.snapshot.embeddings.size();
  std::printf(
      "fleet gallery: %d identities x %d embeddings = %zu rows (dlib-shaped synthetic, seed 22),"
      " %s, first-pass kernel %s\n",
      options.identities, options.views, rows, CpuName().c_str(),
      std::string(EmbeddingMatrix::KernelName(EmbeddingMatrix::BestKernel())).c_str());
  std::printf(
      "faces: %zu, half new views of stored people, half strangers; the first pass costs the same"
      " for any data, the rows rescanned depend on it\n",
      faces.queries.size());
  core::StatusOr<std::unique_ptr<Gallery>> gallery;
  const double open_ms =
      Time([&] { gallery = Gallery::Open(FleetConfig(options), MemoryStore(faces.snapshot)); });
  if (!gallery.ok()) {
    std::fprintf(stderr, "pmf-bench: %s\n", gallery.status().ToString().c_str());
    return 1;
  }
  const MatchTimes t = TimeMatching(options, faces, **gallery);
  const std::string title = "match per face, " + std::to_string(rows) + " rows";
  std::printf("%-64s median_ms   p10_ms   p90_ms\n", title.c_str());
  PrintRow("Gallery::Find", t.find);
  PrintRow("plain float scan, nearest (Find before)", t.plain_nearest);
  PrintRow("Gallery::ObserveFrame, 1 face per frame", t.frame1);
  PrintRow("plain float scan, per identity, 1 face", t.plain_frame1);
  PrintRow("Gallery::ObserveFrame, 4 faces per frame, per face", t.frame4);
  PrintRow("plain float scan, per identity, 4 faces, per face", t.plain_frame4);
  PrintKernels(faces, static_cast<std::size_t>(options.views));
  std::printf(
      "Gallery::Open over an in-memory store (snapshot copy, index, matrix), once: %.0f ms\n",
      open_ms);
  std::printf("ratio Find / plain float scan (median): %.3f\n",
              t.find.median / t.plain_nearest.median);
  std::printf("ratio ObserveFrame 1 face / plain float scan (median): %.3f\n",
              t.frame1.median / t.plain_frame1.median);
  std::printf("ratio ObserveFrame 4 faces / plain float scan (median): %.3f\n",
              t.frame4.median / t.plain_frame4.median);
  std::printf("ratio Find / 5 ms target (median): %.3f\n", t.find.median / 5.0);
  gallery->reset();
  if (options.skip_postgres) return 0;
  return RunFleetStore(options, faces.snapshot);
}

}  // namespace pmf::bench
