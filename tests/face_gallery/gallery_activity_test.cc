// Gallery::activity() and embedding_count(): what pmf-server's
// pmf_faces_learned_total, pmf_faces_forgotten_total and
// pmf_gallery_embeddings report (docs/metrics.md).
#include <memory>

#include <gtest/gtest.h>

#include "pmf/face_gallery/gallery.h"
#include "test_faces.h"
#include "test_stores.h"

namespace pmf::face_gallery {
namespace {

using testing::AtDistance;
using testing::FreshDir;
using testing::RandomEmbedding;

TEST(GalleryActivityTest, CountsLearnedAutoLearnedForgottenAndEvictedFaces) {
  GalleryConfig config;
  config.path = FreshDir("activity") / "faces.db";
  config.max_identities = 2;  // the third stranger evicts the oldest one
  auto opened = testing::OpenTestGallery(config);
  ASSERT_TRUE(opened.ok()) << opened.status();
  Gallery& gallery = **opened;
  EXPECT_EQ(gallery.activity().learned, 0u);

  // Two strangers, auto-learned.
  bool learned_now = false;
  ASSERT_TRUE(gallery.Observe(RandomEmbedding(1), "", /*now_ms=*/1000, &learned_now).ok());
  ASSERT_TRUE(learned_now);
  ASSERT_TRUE(gallery.Observe(RandomEmbedding(2), "", /*now_ms=*/2000, &learned_now).ok());
  ASSERT_TRUE(learned_now);
  // The first one seen again from another angle: a second embedding, no new identity.
  ASSERT_TRUE(gallery
                  .Observe(AtDistance(RandomEmbedding(1), 0.3f, /*seed=*/7), "",
                           /*now_ms=*/3000, &learned_now)
                  .ok());
  EXPECT_FALSE(learned_now);
  EXPECT_EQ(gallery.size(), 2u);
  EXPECT_EQ(gallery.embedding_count(), 3u);

  // A third stranger: the gallery is full, so the one seen longest ago goes.
  ASSERT_TRUE(gallery.Observe(RandomEmbedding(3), "", /*now_ms=*/4000, &learned_now).ok());
  ASSERT_TRUE(learned_now);
  EXPECT_EQ(gallery.size(), 2u);

  // Learn names stranger 3 (a known face), then Forget removes it.
  const auto named = gallery.Learn(RandomEmbedding(3), "Cleo", "", /*now_ms=*/5000);
  ASSERT_TRUE(named.ok()) << named.status();
  ASSERT_TRUE(gallery.Forget(named->id).ok());
  // A failed Learn (bad name) and a failed Forget (unknown id) count nothing.
  EXPECT_FALSE(gallery.Learn(RandomEmbedding(4), "", "", /*now_ms=*/6000).ok());
  EXPECT_FALSE(gallery.Forget("no-such-id").ok());

  const Gallery::Activity activity = gallery.activity();
  EXPECT_EQ(activity.auto_learned, 3u);
  EXPECT_EQ(activity.evicted, 1u) << "stranger 2, seen at 2000 ms";
  EXPECT_EQ(activity.learned, 1u);
  EXPECT_EQ(activity.forgotten, 1u);
  EXPECT_EQ(gallery.size(), 1u);
  EXPECT_EQ(gallery.embedding_count(), 2u) << "stranger 1's two views remain";
}

}  // namespace
}  // namespace pmf::face_gallery
