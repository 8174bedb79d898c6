// ForgetFace leaves nothing of that identity on disk: the raw bytes of the
// database, its WAL and its shared-memory file hold neither the id, nor the
// name, nor a thumbnail, nor an embedding, and no row refers to the id.
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "pmf/face_gallery/gallery.h"
#include "test_faces.h"

namespace pmf::face_gallery {
namespace {

using testing::AtDistance;
using testing::FileContains;
using testing::FreshDir;
using testing::RandomEmbedding;
using testing::RawDb;

constexpr char kName[] = "Forgettable Freddie";
// Longer than a 4 KB page so the thumbnail spills into overflow pages, which
// are freed (not just emptied) on delete.
std::string Thumbnail(int view) {
  std::string pattern = "THUMBNAIL-OF-FREDDIE-VIEW-" + std::to_string(view) + "|";
  std::string thumbnail;
  while (thumbnail.size() < 6000) thumbnail += pattern;
  return thumbnail;
}

std::vector<std::filesystem::path> GalleryFiles(const std::filesystem::path& db) {
  return {db, db.string() + "-wal", db.string() + "-shm", db.string() + "-journal"};
}

// What one identity could leave behind: id, name, embeddings, thumbnails.
struct Traces {
  std::vector<std::string> needles;
};

// Fails for every file that holds one of the needles.
void ExpectNoTraces(const std::filesystem::path& db, const Traces& traces) {
  for (const auto& file : GalleryFiles(db)) {
    for (std::size_t n = 0; n < traces.needles.size(); ++n) {
      EXPECT_FALSE(FileContains(file, traces.needles[n])) << file << " still holds trace " << n;
    }
  }
}

TEST(GalleryForgetTest, ForgetLeavesNothingOfTheIdentityOnDisk) {
  GalleryConfig config;
  config.path = FreshDir("forget") / "faces.db";
  auto gallery = Gallery::Open(config);
  ASSERT_TRUE(gallery.ok()) << gallery.status();
  // Neighbours written before and after, so the identity's rows share pages
  // with rows that stay.
  ASSERT_TRUE((*gallery)->Learn(RandomEmbedding(1), "Before", Thumbnail(100), 1).ok());

  const Embedding face = RandomEmbedding(42);
  const auto freddie = (*gallery)->Learn(face, kName, Thumbnail(0), 2);
  ASSERT_TRUE(freddie.ok()) << freddie.status();
  Traces traces{{freddie->id, kName}};
  traces.needles.push_back(EncodeEmbedding(face));
  traces.needles.push_back(Thumbnail(0).substr(0, 64));
  for (int view = 1; view <= 3; ++view) {
    const Embedding seen = AtDistance(face, 0.3f, static_cast<std::uint32_t>(view));
    const auto observed = (*gallery)->Observe(seen, Thumbnail(view), 2 + view, nullptr);
    ASSERT_TRUE(observed.ok() && observed->has_value());
    ASSERT_EQ((*observed)->identity.id, freddie->id);
    traces.needles.push_back(EncodeEmbedding(seen));
    traces.needles.push_back(Thumbnail(view).substr(0, 64));
  }
  ASSERT_EQ((*gallery)->Get(freddie->id)->embeddings, 4);
  ASSERT_TRUE((*gallery)->Learn(RandomEmbedding(2), "After", Thumbnail(200), 9).ok());
  // The scan can see them: every needle is on disk before the forget.
  for (std::size_t n = 0; n < traces.needles.size(); ++n) {
    bool found = false;
    for (const auto& file : GalleryFiles(config.path)) {
      found = found || FileContains(file, traces.needles[n]);
    }
    ASSERT_TRUE(found) << "trace " << n << " not on disk even before Forget";
  }

  ASSERT_TRUE((*gallery)->Forget(freddie->id).ok());
  {
    SCOPED_TRACE("while the gallery is still open");
    ExpectNoTraces(config.path, traces);
  }
  EXPECT_FALSE((*gallery)->Find(face).has_value());
  gallery->reset();
  {
    SCOPED_TRACE("after close");
    ExpectNoTraces(config.path, traces);
  }

  RawDb raw(config.path);
  const std::string id = "'" + freddie->id + "'";
  EXPECT_EQ(raw.QueryInt("SELECT count(*) FROM identities WHERE id = " + id), 0);
  EXPECT_EQ(raw.QueryInt("SELECT count(*) FROM embeddings WHERE identity_id = " + id), 0);
  EXPECT_EQ(raw.QueryInt("SELECT count(*) FROM identities"), 2);
  EXPECT_EQ(raw.QueryInt("SELECT count(*) FROM embeddings"), 2);
  EXPECT_EQ(raw.QueryBytes("PRAGMA integrity_check"), "ok");
  // The neighbours' thumbnails are intact.
  EXPECT_TRUE(FileContains(config.path, Thumbnail(100).substr(0, 64)));
  EXPECT_TRUE(FileContains(config.path, Thumbnail(200).substr(0, 64)));
}

}  // namespace
}  // namespace pmf::face_gallery
