// What only the shared store does, on a real PostgreSQL: two store objects
// on one database (A writes, B follows through ChangesSince and
// WaitForChange), batches, pruning, the schema checks, URLs and passwords,
// an unreachable database at Open, and an outage in the middle of writes.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <future>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "absl/strings/str_cat.h"

#include "pmf/face_gallery/gallery_store_factory.h"
#include "pmf/face_gallery/postgres_gallery_store.h"
#include "postgres_server.h"
#include "test_faces.h"
#include "test_stores.h"

namespace pmf::face_gallery {
namespace {

using Kind = GalleryChange::Kind;
using testing::FreshDir;
using testing::RandomEmbedding;
using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

double Median(std::vector<double> values) {
  if (values.empty()) return 0;
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

Identity MakeIdentity(std::string id, std::string name, std::int64_t seen_ms = 1) {
  Identity identity;
  identity.id = std::move(id);
  identity.name = std::move(name);
  identity.first_seen_ms = seen_ms;
  identity.last_seen_ms = seen_ms;
  return identity;
}

class PostgresStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = FreshDir(std::string("pg_") + info->name()) / "faces.db";
    url_ = testing::PostgresUrlFor(path_);
  }
  std::unique_ptr<PostgresGalleryStore> OpenOrDie(PostgresStoreOptions options = {}) {
    auto store = PostgresGalleryStore::Open(url_, options);
    EXPECT_TRUE(store.ok()) << store.status();
    return store.ok() ? std::move(*store) : nullptr;
  }
  // All changes after `seq`, over as many batches as it takes.
  std::vector<GalleryChange> AllChangesSince(GalleryStore& store, std::int64_t& seq) {
    std::vector<GalleryChange> all;
    for (;;) {
      auto batch = store.ChangesSince(seq);
      EXPECT_TRUE(batch.ok()) << batch.status();
      if (!batch.ok() || batch->last_seq == seq) return all;
      EXPECT_FALSE(batch->reload_needed);
      all.insert(all.end(), batch->changes.begin(), batch->changes.end());
      seq = batch->last_seq;
    }
  }

  std::filesystem::path path_;
  std::string url_;
};

std::vector<Kind> Kinds(const std::vector<GalleryChange>& changes) {
  std::vector<Kind> kinds;
  for (const GalleryChange& change : changes) kinds.push_back(change.kind);
  return kinds;
}

TEST_F(PostgresStoreTest, ASecondObjectSeesTheFirstOnesChangesInOrderButNotItsOwn) {
  auto a = OpenOrDie();
  auto b = OpenOrDie();
  ASSERT_TRUE(a && b);
  const std::int64_t start = b->Load()->change_seq;
  const Embedding e1 = RandomEmbedding(1), e2 = RandomEmbedding(2), e3 = RandomEmbedding(3);
  ASSERT_TRUE(a->Insert(MakeIdentity("x", ""), &e1, "", 1).ok());
  ASSERT_TRUE(a->Update(MakeIdentity("x", "Xena", 5), &e2, "", 5).ok());
  ASSERT_TRUE(a->Insert(MakeIdentity("y", ""), &e3, "", 2).ok());
  ASSERT_TRUE(a->Merge("x", "y").ok());
  ASSERT_TRUE(a->SetAutoLearn(false).ok());
  ASSERT_TRUE(a->Insert(MakeIdentity("z", "Zed"), &e1, "", 3).ok());
  ASSERT_TRUE(a->Delete("z").ok());

  std::int64_t seq = start;
  const std::vector<GalleryChange> seen = AllChangesSince(*b, seq);
  // z's identity and embedding changes went with it: only its kForget stays.
  EXPECT_EQ(Kinds(seen),
            (std::vector<Kind>{Kind::kIdentity, Kind::kEmbedding, Kind::kIdentity, Kind::kEmbedding,
                               Kind::kIdentity, Kind::kEmbedding, Kind::kMerge, Kind::kIdentity,
                               Kind::kAutoLearn, Kind::kForget}));
  ASSERT_EQ(seen.size(), 10u);
  for (std::size_t i = 1; i < seen.size(); ++i) EXPECT_GT(seen[i].seq, seen[i - 1].seq);
  // Rows as they are now: x named and merged, y gone, y's embedding now x's.
  ASSERT_TRUE(seen[0].identity.has_value());
  EXPECT_EQ(seen[0].identity->name, "Xena");
  EXPECT_EQ(seen[0].identity->first_seen_ms, 1);
  EXPECT_EQ(seen[0].identity->last_seen_ms, 5);
  EXPECT_EQ(seen[1].embedding, e1);
  EXPECT_FALSE(seen[4].identity.has_value()) << "y was merged away since";
  EXPECT_EQ(seen[5].identity_id, "x") << "y's embedding names its owner now";
  EXPECT_EQ(seen[5].embedding, e3);
  EXPECT_EQ(seen[6].identity_id, "y");
  EXPECT_EQ(seen[6].merged_into, "x");
  EXPECT_FALSE(seen[8].auto_learn);
  EXPECT_EQ(seen[9].identity_id, "z");
  EXPECT_EQ(seq, b->Load()->change_seq);
  EXPECT_EQ(b->Load()->auto_learn, std::optional<bool>(false));

  // A's own commits are left out, but last_seq passes them.
  std::int64_t a_seq = start;
  EXPECT_TRUE(AllChangesSince(*a, a_seq).empty());
  EXPECT_EQ(a_seq, seq);
  ASSERT_TRUE(b->Insert(MakeIdentity("w", "Wu"), nullptr, "", 9).ok());
  const std::vector<GalleryChange> from_b = AllChangesSince(*a, a_seq);
  ASSERT_EQ(from_b.size(), 1u);
  EXPECT_EQ(from_b[0].identity_id, "w");
  EXPECT_TRUE(AllChangesSince(*b, seq).empty());
}

TEST_F(PostgresStoreTest, ChangesComeInBatchesOfTheConfiguredSize) {
  PostgresStoreOptions options;
  options.change_batch = 3;
  auto a = OpenOrDie();
  auto b = OpenOrDie(options);
  ASSERT_TRUE(a && b);
  for (int i = 0; i < 7; ++i) {
    ASSERT_TRUE(a->Insert(MakeIdentity(absl::StrCat("id", i), ""), nullptr, "", i).ok());
  }
  auto first = b->ChangesSince(0);
  ASSERT_TRUE(first.ok()) << first.status();
  EXPECT_EQ(first->changes.size(), 3u);
  std::int64_t seq = 0;
  EXPECT_EQ(AllChangesSince(*b, seq).size(), 7u);
}

TEST_F(PostgresStoreTest, WaitForChangeWakesWithinMillisecondsOfAnotherObjectsCommit) {
  auto a = OpenOrDie();
  auto b = OpenOrDie();
  ASSERT_TRUE(a && b);
  // The first call connects the listener and says "maybe" at once.
  ASSERT_TRUE(*b->WaitForChange(std::chrono::milliseconds(1000)));
  const auto quiet_start = Clock::now();
  const auto quiet = b->WaitForChange(std::chrono::milliseconds(100));
  ASSERT_TRUE(quiet.ok()) << quiet.status();
  EXPECT_FALSE(*quiet) << "nothing was committed";
  EXPECT_GE(MsSince(quiet_start), 95.0);

  std::vector<double> latencies;
  for (int i = 0; i < 10; ++i) {
    std::atomic<std::int64_t> woke_ns{0};
    std::thread waiter([&] {
      const auto woke = b->WaitForChange(std::chrono::seconds(10));
      woke_ns = Clock::now().time_since_epoch().count();
      EXPECT_TRUE(woke.ok() && *woke);
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(20));  // b is waiting
    ASSERT_TRUE(a->Insert(MakeIdentity(absl::StrCat("id", i), ""), nullptr, "", i).ok());
    const auto committed = Clock::now();
    waiter.join();
    latencies.push_back(std::chrono::duration<double, std::milli>(
                            Clock::time_point(Clock::duration(woke_ns)) - committed)
                            .count());
  }
  const double worst = *std::max_element(latencies.begin(), latencies.end());
  std::printf(
      "[ notify ] WaitForChange woke %.2f ms median, %.2f ms worst after the commit "
      "returned (10 commits)\n",
      Median(latencies), worst);
  EXPECT_LT(worst, 500.0) << "issue 22's propagation target is 500 ms in all";
}

TEST_F(PostgresStoreTest, AReaderBehindThePrunedLogMustReload) {
  PostgresStoreOptions options;
  options.change_log_rows = 5;
  auto a = OpenOrDie(options);
  auto b = OpenOrDie(options);
  ASSERT_TRUE(a && b);
  for (int i = 0; i < 12; ++i) {
    ASSERT_TRUE(a->Insert(MakeIdentity(absl::StrCat("id", i), ""), nullptr, "", i).ok());
  }
  const auto behind = b->ChangesSince(0);
  ASSERT_TRUE(behind.ok()) << behind.status();
  EXPECT_TRUE(behind->reload_needed);
  EXPECT_TRUE(behind->changes.empty());
  const std::int64_t last = b->Load()->change_seq;
  EXPECT_EQ(last, 12);
  const auto recent = b->ChangesSince(last - 3);
  ASSERT_TRUE(recent.ok());
  EXPECT_FALSE(recent->reload_needed);
  EXPECT_EQ(recent->changes.size(), 3u);
  testing::RawStore raw(path_, /*postgres=*/true);
  EXPECT_LE(raw.QueryInt("SELECT count(*) FROM gallery_changes"), 5 + 1)
      << "the log is pruned, not only marked";
  // A number from another database (ahead of this one's counter) reloads too.
  EXPECT_TRUE(b->ChangesSince(last + 100)->reload_needed);
}

TEST_F(PostgresStoreTest, AnotherProgramsTablesOrANewerSchemaAreRefused) {
  {
    testing::RawStore raw(path_, /*postgres=*/true);
    ASSERT_TRUE(raw.Exec("CREATE TABLE identities(passport TEXT)"));
  }
  auto foreign = PostgresGalleryStore::Open(url_);
  ASSERT_FALSE(foreign.ok());
  EXPECT_EQ(foreign.status().code(), absl::StatusCode::kFailedPrecondition) << foreign.status();
  EXPECT_NE(foreign.status().message().find("another program"), std::string_view::npos);

  const std::string other = testing::PostgresUrlFor(path_.parent_path() / "other.db");
  ASSERT_TRUE(PostgresGalleryStore::Open(other).ok());
  {
    testing::RawStore raw(path_.parent_path() / "other.db", /*postgres=*/true);
    ASSERT_TRUE(raw.Exec("UPDATE gallery_meta SET schema_version = schema_version + 1"));
  }
  auto newer = PostgresGalleryStore::Open(other);
  ASSERT_FALSE(newer.ok());
  EXPECT_EQ(newer.status().code(), absl::StatusCode::kFailedPrecondition) << newer.status();
  EXPECT_NE(newer.status().message().find("schema version 2"), std::string_view::npos);
}

TEST_F(PostgresStoreTest, UrlsAreParsedAndPasswordsNeverShown) {
  EXPECT_EQ(PostgresGalleryStore::Open("postgresql://[bad").status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(OpenGalleryStore("mysql://somewhere/db", "x.db").status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(RedactStoreUrl("postgresql://pmf:s3cret@db:5432/faces?sslmode=require&password=x"),
            "postgresql://pmf@db:5432/faces?sslmode=require");
  EXPECT_EQ(RedactStoreUrl("host=db password='a b\\' c' user=pmf"), "host=db user=pmf");
  const int port = testing::SharedPostgres()->port();
  // The test server trusts role pmf, so any password connects.
  const std::string url = "postgresql://pmf:s3cret@127.0.0.1:" + std::to_string(port) + "/" +
                          url_.substr(url_.find("dbname=") + 7);
  auto store = OpenGalleryStore(url, "unused.db");
  ASSERT_TRUE(store.ok()) << store.status();
  EXPECT_TRUE((*store)->shared());
  EXPECT_EQ((*store)->Describe().find("s3cret"), std::string::npos) << (*store)->Describe();
  EXPECT_TRUE((*store)->Load().ok());
}

TEST_F(PostgresStoreTest, AnUnreachableDatabaseOpensAndSaysUnavailableQuickly) {
  // A port with no server: the test server's, stopped.
  store::testing::PostgresServer* server = testing::SharedPostgres();
  ASSERT_TRUE(server->Stop().ok());
  auto store = PostgresGalleryStore::Open(url_);
  ASSERT_TRUE(store.ok()) << store.status();
  EXPECT_EQ((*store)->Health().code(), absl::StatusCode::kUnavailable);
  EXPECT_NE((*store)->Health().message().find((*store)->Describe()), std::string_view::npos)
      << (*store)->Health();
  const auto start = Clock::now();
  const core::Status write = (*store)->Insert(MakeIdentity("a", "A"), nullptr, "", 1);
  EXPECT_EQ(write.code(), absl::StatusCode::kUnavailable) << write;
  EXPECT_LT(MsSince(start), 100.0);
  EXPECT_EQ((*store)->Load().status().code(), absl::StatusCode::kUnavailable);
  ASSERT_TRUE(server->Restart().ok());
  // Within one reconnect interval the store finds it again, schema and all.
  const auto back = Clock::now();
  core::StatusOr<GallerySnapshot> loaded = (*store)->Load();
  while (!loaded.ok() && MsSince(back) < 5000) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    loaded = (*store)->Load();
  }
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  EXPECT_TRUE((*store)->Health().ok());
  EXPECT_TRUE((*store)->Insert(MakeIdentity("a", "A"), nullptr, "", 1).ok());
}

// Issue 22's outage at the store level: the server stops while a writer
// writes; writes fail fast with Unavailable and Health says so; after the
// restart the same store object writes again and nothing acknowledged is lost.
TEST_F(PostgresStoreTest, AnOutageFailsWritesFastAndTheyResumeWithoutReopening) {
  auto store = OpenOrDie();
  ASSERT_NE(store, nullptr);
  store::testing::PostgresServer* server = testing::SharedPostgres();
  std::mutex mutex;  // the store takes one call at a time (Gallery's lock)
  std::vector<std::string> acknowledged;
  std::vector<double> ok_ms, unavailable_ms;
  std::atomic<bool> saw_unhealthy{false};
  std::atomic<int> after_restart{0};
  std::atomic<bool> restarted{false}, stop{false};
  std::thread writer([&] {
    const Embedding e = RandomEmbedding(11);
    for (int i = 0; !stop; ++i) {
      const std::string id = absl::StrCat("w", i);
      const auto start = Clock::now();
      std::lock_guard<std::mutex> lock(mutex);
      const core::Status status = store->Insert(MakeIdentity(id, ""), &e, "thumb", i);
      const double ms = MsSince(start);
      if (status.ok()) {
        acknowledged.push_back(id);
        ok_ms.push_back(ms);
        if (restarted) ++after_restart;
      } else {
        EXPECT_EQ(status.code(), absl::StatusCode::kUnavailable) << status;
        unavailable_ms.push_back(ms);
        if (store->Health().code() == absl::StatusCode::kUnavailable) saw_unhealthy = true;
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
    }
  });
  const auto wait_for = [&](auto done) {
    const auto start = Clock::now();
    while (!done() && MsSince(start) < 30000) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  };
  wait_for([&] {
    std::lock_guard<std::mutex> lock(mutex);
    return acknowledged.size() >= 20;
  });
  ASSERT_TRUE(server->Stop().ok());
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // writes meet the outage
  ASSERT_TRUE(server->Restart().ok());
  restarted = true;
  wait_for([&] { return after_restart >= 20; });
  stop = true;
  writer.join();

  ASSERT_FALSE(unavailable_ms.empty()) << "no write met the outage";
  EXPECT_TRUE(saw_unhealthy);
  EXPECT_GE(after_restart.load(), 20) << "writes did not resume";
  const double worst = *std::max_element(unavailable_ms.begin(), unavailable_ms.end());
  std::printf(
      "[ outage ] %zu writes Unavailable, median %.2f ms, worst %.2f ms; %zu acknowledged"
      " (median write %.2f ms), %d after the restart\n",
      unavailable_ms.size(), Median(unavailable_ms), worst, acknowledged.size(), Median(ok_ms),
      after_restart.load());
  EXPECT_LT(worst, 100.0) << "a write in an outage must not hold Gallery's lock";

  auto reopened = OpenOrDie();
  ASSERT_NE(reopened, nullptr);
  const auto snapshot = reopened->Load();
  ASSERT_TRUE(snapshot.ok()) << snapshot.status();
  std::set<std::string> stored;
  for (const Identity& identity : snapshot->identities) stored.insert(identity.id);
  for (const std::string& id : acknowledged) EXPECT_EQ(stored.count(id), 1u) << id << " lost";
}

}  // namespace
}  // namespace pmf::face_gallery
