// Crash safety of the face gallery: the real pmf-server binary is killed
// (SIGKILL, no chance to flush anything) in the middle of a burst of
// LearnFace / RenameFace / ForgetFace calls, again and again on the same data
// dir. After each restart the gallery must open, hold every write the server
// acknowledged, and nothing half-written: each identity has its embedding and
// a name some call gave it.
//
// Faces: three people of dlib's examples/johns, one photo each (one face per
// photo). Each writer thread owns one of them, so the state its calls should
// leave is known: learn names the face (a new identity, or the existing one
// renamed), rename gives "<name>-r", every third round forgets it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <numeric>
#include <optional>
#include <random>
#include <thread>

#include "pmf/core/paths.h"
#include "tests/server/server_process.h"
#include "tests/server/test_server.h"

namespace pmf::server::testing {
namespace {

constexpr int kIterations = 6;
const char* const kJohns[] = {"John_Salley", "John_Savage", "John_Schneider"};

// The first photo (in name order) of one of the johns.
std::string JohnPhoto(const std::string& person) {
  const std::filesystem::path dir = core::DataDir() / "dlib/johns" / person;
  if (!std::filesystem::is_directory(dir)) return {};
  std::vector<std::filesystem::path> files;
  for (const auto& file : std::filesystem::directory_iterator(dir)) files.push_back(file);
  std::sort(files.begin(), files.end());
  return files.empty() ? std::string() : ReadBytes(files.front());
}

// What one writer's acknowledged calls left in the gallery, and the call it
// had in flight when the server died (its outcome is unknown).
struct WriterState {
  std::optional<std::string> id;  // nullopt: its face is not in the gallery
  std::string name;
  enum class Op { kNone, kLearn, kRename, kForget } in_flight = Op::kNone;
  std::string in_flight_name;  // the name a learn or rename in flight would give
  int acknowledged = 0;
};

class Writer {
 public:
  Writer(int index, std::string photo) : index_(index), photo_(std::move(photo)) {}

  // Calls until the server stops answering.
  void Run(const std::shared_ptr<grpc::Channel>& channel, WriterState& state, int iteration) {
    auto stub = pmf::v1::PeopleManagement::NewStub(channel);
    for (int round = 0;; ++round) {
      const std::string name = "john" + std::to_string(index_) + "-" + std::to_string(iteration) +
                               "-" + std::to_string(round);
      if (!state.id) {
        pmf::v1::LearnFaceRequest request;
        request.mutable_image()->set_encoded(photo_);
        request.set_name(name);
        pmf::v1::FaceIdentity learned;
        state.in_flight = WriterState::Op::kLearn;
        state.in_flight_name = name;
        if (!Call([&](grpc::ClientContext* c) { return stub->LearnFace(c, request, &learned); })) {
          return;
        }
        state.id = learned.identity_id();
        state.name = learned.name();
      } else if (round % 3 != 2) {
        pmf::v1::RenameFaceRequest request;
        request.set_identity_id(*state.id);
        request.set_name(name + "-r");
        pmf::v1::FaceIdentity renamed;
        state.in_flight = WriterState::Op::kRename;
        state.in_flight_name = request.name();
        if (!Call([&](grpc::ClientContext* c) { return stub->RenameFace(c, request, &renamed); })) {
          return;
        }
        state.name = renamed.name();
      } else {
        pmf::v1::ForgetFaceRequest request;
        request.set_identity_id(*state.id);
        pmf::v1::ForgetFaceResponse forgot;
        state.in_flight = WriterState::Op::kForget;
        if (!Call([&](grpc::ClientContext* c) { return stub->ForgetFace(c, request, &forgot); })) {
          return;
        }
        state.id.reset();
      }
      state.in_flight = WriterState::Op::kNone;
      ++state.acknowledged;
    }
  }

 private:
  // True when the server acknowledged; false once it is gone. Any other
  // answer fails the test (these calls are all valid).
  template <typename Rpc>
  bool Call(Rpc rpc) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(20));
    const grpc::Status status = rpc(&context);
    if (status.error_code() == grpc::StatusCode::UNAVAILABLE) return false;
    EXPECT_TRUE(status.ok()) << status.error_code() << " " << status.error_message();
    return status.ok();
  }

  int index_;
  std::string photo_;
};

// Checks the gallery against what each writer was told, then takes the
// listing as the writers' state (their in-flight calls resolved).
void CheckAndResolve(const pmf::v1::ListFacesResponse& faces, std::vector<WriterState>& states) {
  for (std::size_t w = 0; w < states.size(); ++w) {
    WriterState& state = states[w];
    const std::string prefix = "john" + std::to_string(w) + "-";
    std::vector<const pmf::v1::FaceIdentity*> mine;
    for (const auto& face : faces.faces()) {
      if (face.name().rfind(prefix, 0) == 0) mine.push_back(&face);
    }
    ASSERT_LE(mine.size(), 1u) << "writer " << w << ": one face, one identity";
    const pmf::v1::FaceIdentity* found = mine.empty() ? nullptr : mine.front();
    if (found != nullptr) {
      EXPECT_GE(found->num_embeddings(), 1) << "identity " << found->identity_id();
    }
    using Op = WriterState::Op;
    if (state.id) {
      // Acknowledged present: still there with its acknowledged name, or
      // with what the call in flight did to it.
      const bool as_acknowledged =
          found != nullptr && found->identity_id() == *state.id && found->name() == state.name;
      const bool renamed_in_flight = state.in_flight == Op::kRename && found != nullptr &&
                                     found->identity_id() == *state.id &&
                                     found->name() == state.in_flight_name;
      const bool forgotten_in_flight = state.in_flight == Op::kForget && found == nullptr;
      EXPECT_TRUE(as_acknowledged || renamed_in_flight || forgotten_in_flight)
          << "writer " << w << " was told " << *state.id << " \"" << state.name << "\"; found "
          << (found ? found->identity_id() + " \"" + found->name() + "\"" : "nothing");
    } else {
      // Acknowledged absent: absent, or learned by the call in flight.
      const bool learned_in_flight = state.in_flight == Op::kLearn && found != nullptr &&
                                     found->name() == state.in_flight_name;
      EXPECT_TRUE(found == nullptr || learned_in_flight)
          << "writer " << w << " forgot its face; found " << found->identity_id() << " \""
          << found->name() << "\"";
    }
    state.id = found ? std::optional<std::string>(found->identity_id()) : std::nullopt;
    state.name = found ? found->name() : "";
    state.in_flight = Op::kNone;
  }
  EXPECT_EQ(static_cast<std::size_t>(faces.faces_size()),
            static_cast<std::size_t>(std::count_if(states.begin(), states.end(),
                                                   [](const auto& s) { return s.id.has_value(); })))
      << "an identity nobody asked for";
}

TEST(CrashSafetyTest, SigkillDuringFaceWritesLosesNothingAcknowledged) {
  std::vector<Writer> writers;
  for (int w = 0; w < 3; ++w) {
    const std::string photo = JohnPhoto(kJohns[w]);
    ASSERT_FALSE(photo.empty()) << "run scripts/setup";
    writers.emplace_back(w, photo);
  }
  const auto dir = FreshDataDir();
  std::filesystem::create_directories(dir);
  std::vector<WriterState> states(writers.size());
  std::mt19937 rng(7);
  int acknowledged = 0, checked_restarts = 0;
  for (int iteration = 0; iteration <= kIterations; ++iteration) {
    std::filesystem::remove(dir / "port");
    const pid_t server =
        Spawn(PMF_SERVER_BINARY, {"--listen", "127.0.0.1:0", "--data-dir", (dir / "data").string(),
                                  "--port-file", (dir / "port").string()});
    const auto port = ReadPort(dir / "port", std::chrono::seconds(60));
    ASSERT_TRUE(port.has_value()) << "pmf-server did not start (iteration " << iteration << ")";
    const auto channel = grpc::CreateChannel("127.0.0.1:" + std::to_string(*port),
                                             grpc::InsecureChannelCredentials());
    {
      grpc::ClientContext context;
      context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
      context.set_wait_for_ready(true);
      pmf::v1::ListFacesResponse faces;
      const grpc::Status listed =
          pmf::v1::PeopleManagement::NewStub(channel)->ListFaces(&context, {}, &faces);
      ASSERT_TRUE(listed.ok()) << "the gallery did not open: " << listed.error_message();
      CheckAndResolve(faces, states);
      checked_restarts += iteration > 0;
    }
    if (iteration == kIterations) {
      ::kill(server, SIGTERM);
      WaitForExit(server, std::chrono::seconds(15));
      break;
    }
    const int before = std::accumulate(states.begin(), states.end(), 0,
                                       [](int n, const auto& s) { return n + s.acknowledged; });
    std::vector<std::thread> threads;
    for (std::size_t w = 0; w < writers.size(); ++w) {
      threads.emplace_back([&, w] { writers[w].Run(channel, states[w], iteration); });
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(300 + rng() % 700));
    ::kill(server, SIGKILL);
    for (std::thread& thread : threads) thread.join();
    ASSERT_TRUE(WaitForExit(server, std::chrono::seconds(10)).has_value());
    const int after = std::accumulate(states.begin(), states.end(), 0,
                                      [](int n, const auto& s) { return n + s.acknowledged; });
    acknowledged += after - before;
  }
  std::printf("SIGKILL loop: %d kills, %d acknowledged writes, each checked after the restart\n",
              checked_restarts, acknowledged);
  EXPECT_EQ(checked_restarts, kIterations);
  EXPECT_GE(acknowledged, 3 * kIterations) << "the bursts wrote too little to test anything";
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace pmf::server::testing
