// pmf-fleet-probe (build/bin): the measuring half of scripts/fleet-demo
// (issue 22). Against two pmf-servers sharing one store, each round: LearnFace
// on A, then how long until B's gallery lists the identity and whether B's
// Analyze of another photo names the person; ForgetFace on B, then how long
// until A's gallery no longer lists it and A's Analyze names nobody. With a
// balancer, the routing rule: Analyze calls of one stream through it all
// reach one server (docs/fleet.md). Prints each step with its latency and the
// median propagation; exits 1 when a step fails or does not happen in time.
//
// A tool rather than the `pmf` CLI: the CLI process takes ~1.3-1.6 s to start
// on this project's 2-core machine (293 shared libraries; measured with
// `pmf health` against a closed port, load ~5), which would swamp the
// propagation it measures; here each server keeps one channel.
//
//   pmf-fleet-probe --a ADDR --b ADDR [--balancer ADDR] --learn IMAGE
//                   --recognise IMAGE [--rounds N] [--timeout-ms MS]
// --rounds 0 checks the routing only (servers that share no store).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iterator>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <grpcpp/grpcpp.h>

#include "pmf/v1/people_service.grpc.pb.h"

namespace {

using Clock = std::chrono::steady_clock;
using Stub = pmf::v1::PeopleManagement::Stub;

struct ProbeOptions {
  std::string a, b, balancer;
  std::string learn_image;      // one face: the person to learn
  std::string recognise_image;  // another photo showing that person (and others)
  int rounds = 5;
  int timeout_ms = 5000;  // [ms] per step: longer = the change did not arrive
};

constexpr char kUsage[] =
    "usage: pmf-fleet-probe --a ADDR --b ADDR [--balancer ADDR] --learn IMAGE\n"
    "                       --recognise IMAGE [--rounds N] [--timeout-ms MS]\n";
// [ms] Between two looks at a gallery while waiting for a change: short
// against the 500 ms target, long enough not to load the servers.
constexpr auto kPollInterval = std::chrono::milliseconds(5);
// Frames sent through the balancer on one stream for the routing check.
constexpr int kRoutedFrames = 4;

double MsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

std::optional<std::string> ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Returns an error message, empty on success.
std::string ParseArgs(int argc, char** argv, ProbeOptions& options) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (i + 1 >= argc) return arg + " needs a value";
    const std::string value = argv[++i];
    if (arg == "--a") {
      options.a = value;
    } else if (arg == "--b") {
      options.b = value;
    } else if (arg == "--balancer") {
      options.balancer = value;
    } else if (arg == "--learn") {
      options.learn_image = value;
    } else if (arg == "--recognise") {
      options.recognise_image = value;
    } else if (arg == "--rounds") {
      options.rounds = std::atoi(value.c_str());
    } else if (arg == "--timeout-ms") {
      options.timeout_ms = std::atoi(value.c_str());
    } else {
      return "unknown option " + arg;
    }
  }
  if (options.a.empty() || options.b.empty()) return "--a and --b are required";
  if (options.learn_image.empty() || options.recognise_image.empty()) {
    return "--learn and --recognise are required";
  }
  if (options.rounds < 0 || options.timeout_ms < 1) return "--rounds >= 0 and --timeout-ms > 0";
  return "";
}

std::string Describe(const grpc::Status& status) {
  return "code " + std::to_string(status.error_code()) + ": " + status.error_message();
}

void Prepare(grpc::ClientContext& context, int timeout_ms, const std::string& stream_id = "") {
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::milliseconds(timeout_ms));
  // The routing metadata of server/stream_route.h.
  if (!stream_id.empty()) context.AddMetadata("pmf-stream-id", stream_id);
}

// A server, its stub and what the probe prints about it ("A", "B").
struct Server {
  std::string label;
  std::string address;
  std::unique_ptr<Stub> stub;
};

Server Connect(std::string label, const std::string& address) {
  grpc::ChannelArguments arguments;
  arguments.SetMaxReceiveMessageSize(-1);
  return {std::move(label), address,
          pmf::v1::PeopleManagement::NewStub(
              grpc::CreateCustomChannel(address, grpc::InsecureChannelCredentials(), arguments))};
}

class Probe {
 public:
  Probe(ProbeOptions options, std::string learn_bytes, std::string recognise_bytes)
      : options_(std::move(options)),
        learn_bytes_(std::move(learn_bytes)),
        recognise_bytes_(std::move(recognise_bytes)),
        a_(Connect("A", options_.a)),
        b_(Connect("B", options_.b)) {}

  // Every round, then the routing check; false when a step failed.
  bool Run() {
    for (int round = 1; round <= options_.rounds; ++round) {
      if (!Round(round)) return false;
    }
    if (options_.rounds > 0) PrintMedians();
    return options_.balancer.empty() || CheckRouting();
  }

 private:
  bool Fail(const std::string& message) {
    std::printf("FAILED: %s\n", message.c_str());
    return false;
  }

  // LearnFace on A -> B; ForgetFace on B -> A.
  bool Round(int round) {
    const std::string name = "Guest " + std::to_string(round);
    std::printf("round %d/%d\n", round, options_.rounds);
    double write_ms = 0;
    const std::optional<std::string> id = Learn(a_, name, write_ms);
    if (!id) return false;
    const std::optional<double> arrived = WaitForListing(b_, *id, /*listed=*/true);
    if (!arrived) return Fail("B's ListFaces does not show " + *id);
    learn_propagation_ms_.push_back(*arrived);
    from_send_ms_.push_back(*arrived + write_ms);
    PrintPropagation("B's ListFaces shows it", *arrived, write_ms);
    if (!ExpectNamed(b_, name, /*people=*/1)) return false;
    if (!Forget(b_, *id, write_ms)) return false;
    const std::optional<double> gone = WaitForListing(a_, *id, /*listed=*/false);
    if (!gone) return Fail("A's ListFaces still shows " + *id);
    forget_propagation_ms_.push_back(*gone);
    from_send_ms_.push_back(*gone + write_ms);
    PrintPropagation("A's ListFaces no longer shows it", *gone, write_ms);
    return ExpectNamed(a_, name, /*people=*/0);
  }

  // The propagation counts from the write's acknowledgement (the other
  // server may apply the commit while the writer still erases traces).
  static void PrintPropagation(const char* what, double after_ack_ms, double write_ms) {
    std::printf("  %s %.0f ms after the write returned (propagation; %.0f ms after it was sent)\n",
                what, after_ack_ms, after_ack_ms + write_ms);
  }

  // `ms` = the call's latency.
  std::optional<std::string> Learn(Server& server, const std::string& name, double& ms) {
    pmf::v1::LearnFaceRequest request;
    request.mutable_image()->set_encoded(learn_bytes_);
    request.set_name(name);
    pmf::v1::FaceIdentity identity;
    grpc::ClientContext context;
    Prepare(context, options_.timeout_ms);
    const auto start = Clock::now();
    const grpc::Status status = server.stub->LearnFace(&context, request, &identity);
    ms = MsSince(start);
    if (!status.ok()) {
      Fail("LearnFace on " + server.label + ": " + Describe(status));
      return std::nullopt;
    }
    std::printf("  LearnFace \"%s\" on %s (%s): %.0f ms, identity %s\n", name.c_str(),
                server.label.c_str(), server.address.c_str(), ms, identity.identity_id().c_str());
    return identity.identity_id();
  }

  bool Forget(Server& server, const std::string& id, double& ms) {
    pmf::v1::ForgetFaceRequest request;
    request.set_identity_id(id);
    pmf::v1::ForgetFaceResponse response;
    grpc::ClientContext context;
    Prepare(context, options_.timeout_ms);
    const auto start = Clock::now();
    const grpc::Status status = server.stub->ForgetFace(&context, request, &response);
    ms = MsSince(start);
    if (!status.ok()) return Fail("ForgetFace on " + server.label + ": " + Describe(status));
    std::printf("  ForgetFace %s on %s (%s): %.0f ms\n", id.c_str(), server.label.c_str(),
                server.address.c_str(), ms);
    return true;
  }

  // Whether `server`'s ListFaces has `id`; nullopt when the call failed.
  std::optional<bool> Lists(Server& server, const std::string& id) {
    pmf::v1::ListFacesResponse response;
    grpc::ClientContext context;
    Prepare(context, options_.timeout_ms);
    if (!server.stub->ListFaces(&context, pmf::v1::ListFacesRequest(), &response).ok()) {
      return std::nullopt;
    }
    return std::any_of(response.faces().begin(), response.faces().end(),
                       [&](const pmf::v1::FaceIdentity& face) { return face.identity_id() == id; });
  }

  // [ms] until `server` lists `id` (`listed`) or no longer does; nullopt
  // after the step's timeout. A failed call counts as "not yet".
  std::optional<double> WaitForListing(Server& server, const std::string& id, bool listed) {
    const auto start = Clock::now();
    while (MsSince(start) < options_.timeout_ms) {
      if (Lists(server, id) == listed) return MsSince(start);
      std::this_thread::sleep_for(kPollInterval);
    }
    return std::nullopt;
  }

  // Analyze of the recognition photo on `server`: `people` of its people
  // carry `name` (1: the learned person is recognised; 0: forgotten).
  bool ExpectNamed(Server& server, const std::string& name, int people) {
    pmf::v1::AnalyzeRequest request;
    request.set_image(recognise_bytes_);
    request.add_features(pmf::v1::FEATURE_KEYPOINTS);
    request.add_features(pmf::v1::FEATURE_FACE);
    pmf::v1::AnalyzeResponse response;
    grpc::ClientContext context;
    Prepare(context, options_.timeout_ms);
    const auto start = Clock::now();
    const grpc::Status status = server.stub->Analyze(&context, request, &response);
    const double ms = MsSince(start);
    if (!status.ok()) return Fail("Analyze on " + server.label + ": " + Describe(status));
    const int named = static_cast<int>(std::count_if(
        response.people().begin(), response.people().end(), [&](const pmf::v1::Person& person) {
          return person.has_face() && person.face().name() == name;
        }));
    std::printf("  Analyze on %s: %d people, %d named \"%s\" (%.0f ms)\n", server.label.c_str(),
                response.people_size(), named, name.c_str(), ms);
    if (named != people) {
      return Fail(server.label + "'s Analyze names " + std::to_string(named) + " people \"" + name +
                  "\", expected " + std::to_string(people));
    }
    return true;
  }

  // The tracks of `stream_id` on `server` (asked with the route); -1 when the
  // server does not know the stream.
  int TrackedOn(Server& server, const std::string& stream_id) {
    pmf::v1::ListTrackedPeopleRequest request;
    request.set_stream_id(stream_id);
    pmf::v1::ListTrackedPeopleResponse response;
    grpc::ClientContext context;
    Prepare(context, options_.timeout_ms, stream_id);
    if (!server.stub->ListTrackedPeople(&context, request, &response).ok()) return -1;
    return response.people_size();
  }

  // Frames of one stream through the balancer all reach one server: that
  // server tracks the stream, the other does not know it.
  bool CheckRouting() {
    Server balancer = Connect("balancer", options_.balancer);
    const std::string stream_id = "fleet-demo-camera";
    for (int frame = 0; frame < kRoutedFrames; ++frame) {
      pmf::v1::AnalyzeRequest request;
      request.set_image(recognise_bytes_);
      request.set_stream_id(stream_id);  // every feature: the tracker's cues too
      pmf::v1::AnalyzeResponse response;
      grpc::ClientContext context;
      Prepare(context, options_.timeout_ms, stream_id);
      const auto start = Clock::now();
      const grpc::Status status = balancer.stub->Analyze(&context, request, &response);
      if (!status.ok()) return Fail("Analyze through the balancer: " + Describe(status));
      std::printf(
          "routing: Analyze of stream \"%s\" through the balancer (%s): %d people, %.0f ms\n",
          stream_id.c_str(), options_.balancer.c_str(), response.people_size(), MsSince(start));
    }
    const int on_a = TrackedOn(a_, stream_id), on_b = TrackedOn(b_, stream_id);
    std::printf("routing: the stream's tracks: A %s, B %s\n",
                on_a < 0 ? "unknown" : std::to_string(on_a).c_str(),
                on_b < 0 ? "unknown" : std::to_string(on_b).c_str());
    if ((on_a > 0) == (on_b > 0)) return Fail("the stream's frames did not all reach one server");
    return true;
  }

  static double Median(std::vector<double> values) {
    std::sort(values.begin(), values.end());
    const std::size_t n = values.size();
    return n % 2 == 1 ? values[n / 2] : (values[n / 2 - 1] + values[n / 2]) / 2.0;
  }

  void PrintMedians() const {
    std::vector<double> all = learn_propagation_ms_;
    all.insert(all.end(), forget_propagation_ms_.begin(), forget_propagation_ms_.end());
    std::printf(
        "median propagation over %d rounds: learn A->B %.0f ms, forget B->A %.0f ms, both %.0f ms "
        "(target <= 500 ms); from sending the write: %.0f ms\n",
        options_.rounds, Median(learn_propagation_ms_), Median(forget_propagation_ms_), Median(all),
        Median(from_send_ms_));
  }

  ProbeOptions options_;
  std::string learn_bytes_, recognise_bytes_;
  Server a_, b_;
  // [ms] after the write's acknowledgement; from_send_ms_: both kinds, from
  // the moment the write was sent.
  std::vector<double> learn_propagation_ms_, forget_propagation_ms_, from_send_ms_;
};

}  // namespace

int main(int argc, char** argv) {
  ProbeOptions options;
  if (const std::string error = ParseArgs(argc, argv, options); !error.empty()) {
    std::fprintf(stderr, "pmf-fleet-probe: %s\n%s", error.c_str(), kUsage);
    return 2;
  }
  const std::optional<std::string> learn = ReadFile(options.learn_image);
  const std::optional<std::string> recognise = ReadFile(options.recognise_image);
  if (!learn || !recognise) {
    std::fprintf(stderr, "pmf-fleet-probe: cannot read %s\n",
                 (!learn ? options.learn_image : options.recognise_image).c_str());
    return 2;
  }
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // each step as it happens, also through a pipe
  Probe probe(std::move(options), *learn, *recognise);
  return probe.Run() ? 0 : 1;
}
