#include "fleet_store.h"

#include <chrono>
#include <cstdio>
#include <thread>
#include <utility>

namespace pmf::bench {
namespace {

using face_gallery::ChangeBatch;
using face_gallery::Embedding;
using face_gallery::GallerySnapshot;
using face_gallery::Identity;

class InMemoryStore final : public face_gallery::GalleryStore {
 public:
  explicit InMemoryStore(GallerySnapshot snapshot) : snapshot_(std::move(snapshot)) {}
  std::string Describe() const override { return "pmf-bench memory store"; }
  core::StatusOr<GallerySnapshot> Load() override { return snapshot_; }
  core::Status Insert(const Identity&, const Embedding*, std::string_view,
                      std::int64_t) override {
    return absl::OkStatus();
  }
  core::Status Update(const Identity&, const Embedding*, std::string_view,
                      std::int64_t) override {
    return absl::OkStatus();
  }
  core::Status Delete(std::string_view) override { return absl::OkStatus(); }
  core::Status Merge(std::string_view, std::string_view) override { return absl::OkStatus(); }
  core::Status Wipe() override { return absl::OkStatus(); }
  core::Status EraseDeletedTraces() override { return absl::OkStatus(); }
  core::Status SetAutoLearn(bool) override { return absl::OkStatus(); }
  core::StatusOr<ChangeBatch> ChangesSince(std::int64_t seq) override {
    ChangeBatch batch;
    batch.last_seq = seq;
    return batch;
  }
  core::StatusOr<bool> WaitForChange(std::chrono::milliseconds timeout) override {
    std::this_thread::sleep_for(timeout);
    return false;
  }
  core::Status Health() const override { return absl::OkStatus(); }

 private:
  GallerySnapshot snapshot_;
};

}  // namespace

std::unique_ptr<face_gallery::GalleryStore> MemoryStore(GallerySnapshot snapshot) {
  return std::make_unique<InMemoryStore>(std::move(snapshot));
}

int RunFleetStore(const FleetGalleryOptions& options, const GallerySnapshot& snapshot) {
  std::printf("fleet gallery from PostgreSQL: not in this build\n");
  return 0;
}

}  // namespace pmf::bench
