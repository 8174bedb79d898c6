// ForgetFace leaves nothing of that identity on disk: the raw bytes of the
// store's files hold neither the name, nor a thumbnail, nor an embedding (nor,
// on SQLite, the id), and no row refers to the id. SQLite: the database, its
// WAL and its shared-memory file. PostgreSQL: every file of the gallery's
// database and the cluster's shared folders after a CHECKPOINT (so the files
// hold what the buffers hold); pg_wal is reported, not asserted: its
// segments keep the bytes until recycled (postgres_gallery_store.cc).
#include <cstdio>
#include <string>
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

constexpr char kName[] = "Forgettable Freddie";
// Longer than a 4 KB page (SQLite) and than PostgreSQL's ~2 KB TOAST
// threshold, so the thumbnail spills into overflow pages / TOAST chunks,
// which are freed (not just emptied) on delete.
std::string Thumbnail(int view) {
  std::string pattern = "THUMBNAIL-OF-FREDDIE-VIEW-" + std::to_string(view) + "|";
  std::string thumbnail;
  while (thumbnail.size() < 6000) thumbnail += pattern;
  return thumbnail;
}

// What one identity could leave behind: id, name, embeddings, thumbnails.
struct Traces {
  std::vector<std::string> needles;
};

// PostgreSQL writes table files at checkpoints; before one they may lack
// both the rows and their deletion.
void Flush(const std::filesystem::path& path) {
  if (testing::UsePostgres()) RawStore(path).FlushToDisk();
}

// For each needle, the files that hold it.
std::vector<std::vector<std::filesystem::path>> Holders(
    const std::vector<std::filesystem::path>& files, const Traces& traces) {
  std::vector<std::vector<std::filesystem::path>> holders(traces.needles.size());
  for (const auto& file : files) {
    const std::string bytes = testing::ReadFile(file);
    for (std::size_t n = 0; n < traces.needles.size(); ++n) {
      if (bytes.find(traces.needles[n]) != std::string::npos) holders[n].push_back(file);
    }
  }
  return holders;
}

// Fails for every file that holds one of the needles.
void ExpectNoTraces(const std::filesystem::path& path, const Traces& traces) {
  Flush(path);
  const auto holders = Holders(testing::StoreFiles(path), traces);
  for (std::size_t n = 0; n < holders.size(); ++n) {
    for (const auto& file : holders[n]) ADD_FAILURE() << file << " still holds trace " << n;
  }
}

TEST(GalleryForgetTest, ForgetLeavesNothingOfTheIdentityOnDisk) {
  GalleryConfig config;
  config.path = FreshDir("forget") / "faces.db";
  auto gallery = testing::OpenTestGallery(config);
  ASSERT_TRUE(gallery.ok()) << gallery.status();
  // Neighbours written before and after, so the identity's rows share pages
  // with rows that stay.
  ASSERT_TRUE((*gallery)->Learn(RandomEmbedding(1), "Before", Thumbnail(100), 1).ok());

  const Embedding face = RandomEmbedding(42);
  const auto freddie = (*gallery)->Learn(face, kName, Thumbnail(0), 2);
  ASSERT_TRUE(freddie.ok()) << freddie.status();
  // PostgreSQL keeps the id on purpose: the kForget change tells the other
  // servers whom to forget (a random id: no name, face or time).
  Traces traces{{kName}};
  if (!testing::UsePostgres()) traces.needles.push_back(freddie->id);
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
  Flush(config.path);
  const auto before = Holders(testing::StoreFiles(config.path), traces);
  for (std::size_t n = 0; n < before.size(); ++n) {
    ASSERT_FALSE(before[n].empty()) << "trace " << n << " not on disk even before Forget";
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
  if (testing::UsePostgres()) {
    std::size_t in_wal = 0;
    for (const auto& files : Holders(testing::WalFiles(), traces)) in_wal += files.empty() ? 0 : 1;
    std::printf(
        "[ forget ] pg_wal still holds %zu of %zu traces (until its segments are "
        "recycled and overwritten)\n",
        in_wal, traces.needles.size());
  }

  RawStore raw(config.path);
  const std::string id = "'" + freddie->id + "'";
  EXPECT_EQ(raw.QueryInt("SELECT count(*) FROM identities WHERE id = " + id), 0);
  EXPECT_EQ(raw.QueryInt("SELECT count(*) FROM embeddings WHERE identity_id = " + id), 0);
  EXPECT_EQ(raw.QueryInt("SELECT count(*) FROM identities"), 2);
  EXPECT_EQ(raw.QueryInt("SELECT count(*) FROM embeddings"), 2);
  EXPECT_TRUE(raw.IntegrityOk());
  if (testing::UsePostgres()) {
    EXPECT_EQ(raw.QueryInt("SELECT count(*) FROM gallery_changes WHERE identity_id = " + id +
                           " AND kind <> 'forget'"),
              0)
        << "only the kForget row may name the id";
  }
  // The neighbours' thumbnails are intact.
  Traces neighbours{{Thumbnail(100).substr(0, 64), Thumbnail(200).substr(0, 64)}};
  for (const auto& files : Holders(testing::StoreFiles(config.path), neighbours)) {
    EXPECT_FALSE(files.empty());
  }
}

}  // namespace
}  // namespace pmf::face_gallery
