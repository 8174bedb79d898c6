// Every acknowledged write survives SIGKILL: a child process learns faces and
// reports each OK to the parent through a pipe; the parent kills it mid-run
// (no close, no checkpoint) and reopens the file.
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "pmf/face_gallery/gallery.h"
#include "test_faces.h"
#include "test_stores.h"

namespace pmf::face_gallery {
namespace {

using testing::FreshDir;
using testing::RandomEmbedding;
using testing::RawStore;

constexpr std::uint32_t kSeedBase = 5000;
// Acknowledgements the parent waits for before the kill; the child keeps
// writing meanwhile, so the kill lands inside a later transaction.
constexpr int kAcksBeforeKill = 40;
// [ms] Generous: one ack is one fsync.
constexpr int kReadTimeoutMs = 30000;

std::string NameFor(int i) { return "person " + std::to_string(i); }
std::string ThumbnailFor(int i) { return "jpeg-of-" + std::to_string(i); }

void WriteLine(int fd, const std::string& line) {
  const std::string with_newline = line + "\n";
  // Under PIPE_BUF bytes, so one atomic write: the parent never sees half a line.
  [[maybe_unused]] const ssize_t written = ::write(fd, with_newline.data(), with_newline.size());
}

// Child: even i are learned with a name, odd i auto-learned by Observe.
[[noreturn]] void RunChild(const GalleryConfig& config, int fd) {
  auto gallery = testing::OpenTestGallery(config);
  if (!gallery.ok()) {
    WriteLine(fd, "error " + gallery.status().ToString());
    ::_exit(2);
  }
  for (int i = 0;; ++i) {
    const Embedding face = RandomEmbedding(kSeedBase + static_cast<std::uint32_t>(i));
    std::string id;
    if (i % 2 == 0) {
      const auto learned = (*gallery)->Learn(face, NameFor(i), ThumbnailFor(i), /*now_ms=*/i);
      if (!learned.ok()) {
        WriteLine(fd, "error " + learned.status().ToString());
        ::_exit(2);
      }
      id = learned->id;
    } else {
      bool learned_now = false;
      const auto observed = (*gallery)->Observe(face, ThumbnailFor(i), /*now_ms=*/i, &learned_now);
      if (!observed.ok() || !observed->has_value() || !learned_now) {
        WriteLine(fd, "error observe " + std::to_string(i));
        ::_exit(2);
      }
      id = (*observed)->identity.id;
    }
    WriteLine(fd, "acknowledged " + std::to_string(i) + " " + id);
  }
}

struct Ack {
  int index = 0;
  std::string id;
};

// Reads lines until `want` acks or EOF; false on timeout.
bool ReadAcks(int fd, std::size_t want, std::string& buffer, std::vector<Ack>& acks,
              std::string& errors) {
  while (acks.size() < want) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, kReadTimeoutMs) <= 0) return false;
    char chunk[4096];
    const ssize_t n = ::read(fd, chunk, sizeof(chunk));
    if (n <= 0) return true;  // EOF: the child is gone
    buffer.append(chunk, static_cast<std::size_t>(n));
    std::size_t newline;
    while ((newline = buffer.find('\n')) != std::string::npos) {
      std::istringstream line(buffer.substr(0, newline));
      buffer.erase(0, newline + 1);
      std::string word;
      line >> word;
      if (word == "acknowledged") {
        Ack ack;
        line >> ack.index >> ack.id;
        acks.push_back(ack);
      } else {
        errors += line.str() + "\n";
      }
    }
  }
  return true;
}

TEST(GalleryDurabilityTest, AcknowledgedWritesSurviveSigkill) {
  GalleryConfig config;
  config.path = FreshDir("sigkill") / "faces.db";
  // PostgreSQL: server and database exist before the fork, so the child
  // writes where the parent reads.
  if (testing::UsePostgres()) testing::PostgresUrlFor(config.path);
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0) << std::strerror(errno);
  // Nothing of SQLite is open in this process here: a connection must not
  // cross a fork.
  const pid_t child = ::fork();
  ASSERT_GE(child, 0) << std::strerror(errno);
  if (child == 0) {
    ::close(fds[0]);
    RunChild(config, fds[1]);
  }
  ::close(fds[1]);

  std::string buffer;
  std::string errors;
  std::vector<Ack> acks;
  const bool in_time = ReadAcks(fds[0], kAcksBeforeKill, buffer, acks, errors);
  ASSERT_EQ(::kill(child, SIGKILL), 0) << std::strerror(errno);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(in_time) << "child sent no acknowledgement within " << kReadTimeoutMs << " ms";
  // Lines already in the pipe were acknowledged before the kill too.
  ReadAcks(fds[0], std::numeric_limits<std::size_t>::max(), buffer, acks, errors);
  ::close(fds[0]);
  ASSERT_TRUE(errors.empty()) << errors;
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL)
      << "the child must die by SIGKILL, status " << status;
  ASSERT_GE(acks.size(), static_cast<std::size_t>(kAcksBeforeKill));
  std::printf("[ sigkill ] %zu acknowledged writes before the kill\n", acks.size());

  // The child died holding the file; its WAL is recovered here.
  auto gallery = testing::OpenTestGallery(config);
  ASSERT_TRUE(gallery.ok()) << gallery.status();
  // A write committed but not yet acknowledged may be there too.
  EXPECT_GE((*gallery)->size(), acks.size());
  for (const Ack& ack : acks) {
    const auto identity = (*gallery)->Get(ack.id);
    ASSERT_TRUE(identity.ok()) << "acknowledged identity " << ack.index
                               << " lost: " << identity.status();
    EXPECT_EQ(identity->name, ack.index % 2 == 0 ? NameFor(ack.index) : "");
    EXPECT_EQ(identity->auto_learned, ack.index % 2 == 1);
    EXPECT_EQ(identity->embeddings, 1);
    EXPECT_EQ(identity->first_seen_ms, ack.index);
    const auto match =
        (*gallery)->Find(RandomEmbedding(kSeedBase + static_cast<std::uint32_t>(ack.index)));
    ASSERT_TRUE(match.has_value()) << ack.index;
    EXPECT_EQ(match->identity.id, ack.id);
    EXPECT_EQ(match->distance, 0.0f);
  }
  gallery->reset();

  RawStore raw(config.path);
  EXPECT_TRUE(raw.IntegrityOk());
  for (const Ack& ack : acks) {
    const std::string where = " FROM embeddings WHERE identity_id = '" + ack.id + "'";
    EXPECT_EQ(raw.QueryBytes("SELECT vector" + where),
              EncodeEmbedding(RandomEmbedding(kSeedBase + static_cast<std::uint32_t>(ack.index))));
    EXPECT_EQ(raw.QueryBytes("SELECT thumbnail" + where), ThumbnailFor(ack.index));
  }
}

}  // namespace
}  // namespace pmf::face_gallery
