// All public methods at once from 8 threads; afterwards the file is intact
// and holds exactly what the gallery held in memory.
#include <atomic>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "pmf/face_gallery/gallery.h"
#include "test_faces.h"
#include "test_stores.h"

namespace pmf::face_gallery {
namespace {

using testing::AtDistance;
using testing::FreshDir;
using testing::RandomEmbedding;
using testing::RawStore;

constexpr int kThreads = 8;
constexpr int kOpsPerThread = 50;  // 400 in all, ~60% of them writes
// Faces the threads share, so they race on the same identities.
constexpr std::uint32_t kPeople = 24;

void Worker(Gallery& gallery, int thread, std::atomic<int>& failures) {
  std::mt19937 rng(static_cast<std::uint32_t>(thread));
  std::uniform_int_distribution<std::uint32_t> person(0, kPeople - 1);
  std::uniform_int_distribution<int> op(0, 9);
  for (int i = 0; i < kOpsPerThread; ++i) {
    const std::uint32_t p = person(rng);
    const Embedding face =
        AtDistance(RandomEmbedding(p), 0.15f, static_cast<std::uint32_t>(thread * 1000 + i));
    const std::int64_t now_ms = thread * 1000 + i;
    const int what = op(rng);
    bool ok = true;
    if (what < 4) {
      bool learned_now = false;
      ok = gallery.Observe(face, "t", now_ms, &learned_now).ok();
    } else if (what < 6) {
      ok = gallery.Learn(face, "Person " + std::to_string(p), "t", now_ms).ok();
    } else if (what < 8) {
      gallery.Find(face);
      ok = gallery.List().ok();
    } else {
      const auto list = gallery.List();
      ok = list.ok();
      if (ok && !list->empty()) {
        const Identity& target = (*list)[rng() % list->size()];
        ok = gallery.Rename(target.id, "Renamed by " + std::to_string(thread)).ok() &&
             gallery.Get(target.id).ok();
      }
    }
    if (!ok) ++failures;
  }
}

TEST(GalleryConcurrencyTest, EightThreadsKeepMemoryAndDiskEqual) {
  GalleryConfig config;
  config.path = FreshDir("concurrency") / "faces.db";
  std::vector<Identity> in_memory;
  {
    auto gallery = testing::OpenTestGallery(config);
    ASSERT_TRUE(gallery.ok()) << gallery.status();
    std::atomic<int> failures{0};
    std::vector<std::thread> threads;
    for (int t = 0; t < kThreads; ++t) {
      threads.emplace_back(Worker, std::ref(**gallery), t, std::ref(failures));
    }
    for (std::thread& t : threads) t.join();
    EXPECT_EQ(failures.load(), 0);
    in_memory = *(*gallery)->List();
    EXPECT_EQ((*gallery)->size(), in_memory.size());
    // Same people, same identities: at most one per shared face.
    EXPECT_LE(in_memory.size(), kPeople);
  }

  int embeddings_in_memory = 0;
  for (const Identity& identity : in_memory) embeddings_in_memory += identity.embeddings;
  {
    RawStore raw(config.path);
    EXPECT_TRUE(raw.IntegrityOk());
    EXPECT_EQ(raw.QueryInt("SELECT count(*) FROM identities"),
              static_cast<std::int64_t>(in_memory.size()));
    EXPECT_EQ(raw.QueryInt("SELECT count(*) FROM embeddings"), embeddings_in_memory);
  }
  auto reopened = testing::OpenTestGallery(config);
  ASSERT_TRUE(reopened.ok()) << reopened.status();
  const auto on_disk = (*reopened)->List();
  ASSERT_TRUE(on_disk.ok());
  ASSERT_EQ(on_disk->size(), in_memory.size());
  for (std::size_t i = 0; i < in_memory.size(); ++i) {
    EXPECT_EQ((*on_disk)[i].id, in_memory[i].id);
    EXPECT_EQ((*on_disk)[i].name, in_memory[i].name);
    EXPECT_EQ((*on_disk)[i].embeddings, in_memory[i].embeddings);
    EXPECT_EQ((*on_disk)[i].last_seen_ms, in_memory[i].last_seen_ms);
  }
}

}  // namespace
}  // namespace pmf::face_gallery
