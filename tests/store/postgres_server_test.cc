// The test PostgreSQL server (postgres_server.h) with libpqxx, the client
// library the shared store (issue 22) will use: it starts, answers queries,
// delivers LISTEN/NOTIFY between two sessions (how one pmf-server will tell
// the others of a change), keeps committed rows over a stop and a start, and
// refuses connections while stopped.
#include "postgres_server.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <initializer_list>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <pqxx/pqxx>

namespace pmf::store::testing {
namespace {

// Collects NOTIFY payloads of one channel.
class Listener : public pqxx::notification_receiver {
 public:
  Listener(pqxx::connection_base& connection, const std::string& channel)
      : pqxx::notification_receiver(connection, channel) {}
  void operator()(const std::string& payload, int /*backend_pid*/) override {
    payloads.push_back(payload);
  }
  std::vector<std::string> payloads;
};

// Runs `statements` in one transaction on a new session and commits it.
void Commit(const PostgresServer& server, std::initializer_list<const char*> statements) {
  pqxx::connection connection(server.ConnectionString());
  pqxx::work work(connection);
  for (const char* statement : statements) work.exec0(statement);
  work.commit();
}

class PostgresServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto started = PostgresServer::Start();
    ASSERT_TRUE(started.ok()) << started.status();
    server_.emplace(std::move(*started));
  }
  std::optional<PostgresServer> server_;
};

TEST_F(PostgresServerTest, AnswersQueriesOnLoopback) {
  Commit(*server_, {"CREATE TABLE people (id TEXT PRIMARY KEY, name TEXT NOT NULL)",
                    "INSERT INTO people VALUES ('p1', 'Ada'), ('p2', 'Grace'), ('p3', 'Alan')"});
  pqxx::connection connection(server_->ConnectionString());
  pqxx::nontransaction read(connection);
  EXPECT_EQ(read.exec1("SELECT count(*) FROM people")[0].as<int>(), 3);
  EXPECT_EQ(read.exec1("SELECT name FROM people WHERE id = 'p2'")[0].as<std::string>(), "Grace");
  // Only loopback: the server says where it listens.
  EXPECT_EQ(read.exec1("SHOW listen_addresses")[0].as<std::string>(), "127.0.0.1");
}

TEST_F(PostgresServerTest, ANotifyReachesAListeningSession) {
  pqxx::connection listening(server_->ConnectionString());
  Listener listener(listening, "pmf_gallery_changes");
  pqxx::connection writing(server_->ConnectionString());
  pqxx::work work(writing);
  work.exec0("NOTIFY pmf_gallery_changes, 'learned p1 seq 7'");
  // Not before the commit: a NOTIFY is delivered with its transaction.
  EXPECT_EQ(listening.get_notifs(), 0);
  work.commit();
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (listener.payloads.empty() && std::chrono::steady_clock::now() < deadline) {
    listening.await_notification(1, 0);
  }
  ASSERT_EQ(listener.payloads.size(), 1u);
  EXPECT_EQ(listener.payloads[0], "learned p1 seq 7");
}

TEST_F(PostgresServerTest, CommittedRowsOutliveAStopAndStart) {
  Commit(*server_,
         {"CREATE TABLE seen (n INT)", "INSERT INTO seen SELECT generate_series(1, 100)"});
  ASSERT_TRUE(server_->Stop().ok());
  EXPECT_FALSE(server_->running());
  EXPECT_THROW(pqxx::connection(server_->ConnectionString()), pqxx::broken_connection);
  ASSERT_TRUE(server_->Restart().ok());
  pqxx::connection connection(server_->ConnectionString());
  pqxx::nontransaction read(connection);
  EXPECT_EQ(read.exec1("SELECT sum(n) FROM seen")[0].as<int>(), 5050);
}

TEST(PostgresServerStartTest, MissingBinariesAreAFailedPreconditionNamingSetup) {
  ::setenv("PMF_PG_BIN", "/nonexistent/postgresql/bin", 1);
  const auto started = PostgresServer::Start();
  ::unsetenv("PMF_PG_BIN");
  ASSERT_FALSE(started.ok());
  EXPECT_EQ(started.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(started.status().message().find("scripts/setup"), std::string::npos);
}

TEST(PostgresServerStartTest, TheFolderIsGoneAfterTheServer) {
  std::filesystem::path folder;
  {
    auto started = PostgresServer::Start();
    ASSERT_TRUE(started.ok()) << started.status();
    folder = started->folder();
    EXPECT_TRUE(std::filesystem::exists(folder / "data" / "PG_VERSION"));
  }
  EXPECT_FALSE(std::filesystem::exists(folder));
}

// True while /proc says the process runs (a zombie counts as gone).
bool ProcessRuns(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t after_name = stat.rfind(')');
  return after_name != std::string::npos && after_name + 2 < stat.size() &&
         stat[after_name + 2] != 'Z';
}

// A test process killed with SIGKILL (ctest's timeout does that) takes its
// server with it, and the next Start() removes the folder it left.
TEST(PostgresServerStartTest, AKilledTestLeavesNoServerRunning) {
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const pid_t test = ::fork();
  ASSERT_GE(test, 0);
  if (test == 0) {
    ::close(fds[0]);
    auto started = PostgresServer::Start();
    const std::string line = started.ok() ? started->folder().string() + "\n" : "error\n";
    [[maybe_unused]] const ssize_t written = ::write(fds[1], line.data(), line.size());
    for (;;) ::pause();
  }
  ::close(fds[1]);
  std::string folder;
  char c;
  while (::read(fds[0], &c, 1) == 1 && c != '\n') folder.push_back(c);
  ::close(fds[0]);
  std::ifstream pid_file(std::filesystem::path(folder) / "data" / "postmaster.pid");
  pid_t postmaster = 0;
  pid_file >> postmaster;
  ASSERT_EQ(::kill(test, SIGKILL), 0);
  ASSERT_EQ(::waitpid(test, nullptr, 0), test);
  ASSERT_NE(folder, "error");
  ASSERT_GT(postmaster, 0);

  const auto start = std::chrono::steady_clock::now();
  while (ProcessRuns(postmaster) &&
         std::chrono::steady_clock::now() - start < std::chrono::seconds(10)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_FALSE(ProcessRuns(postmaster)) << "postgres outlived its test by 10 s";
  std::printf(
      "[ orphan ] postmaster %d gone %.0f ms after its test was killed\n", postmaster,
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
  EXPECT_TRUE(std::filesystem::exists(folder)) << "a killed test cannot clean up";
  auto next = PostgresServer::Start();
  ASSERT_TRUE(next.ok()) << next.status();
  EXPECT_FALSE(std::filesystem::exists(folder)) << "the next Start removes a dead test's folder";
}

}  // namespace
}  // namespace pmf::store::testing
