#include "fuzz/rpc_harness.h"

#include <stdlib.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <future>
#include <system_error>

#include <grpcpp/generic/generic_stub.h>
#include <spdlog/spdlog.h>

#include "server/server.h"

namespace pmf::fuzz {
namespace {

// Set once by FuzzServerChannel; removed by the atexit handler.
std::filesystem::path fuzz_data_dir;

void RemoveDataDir() {
  std::error_code ignored;
  if (!fuzz_data_dir.empty()) std::filesystem::remove_all(fuzz_data_dir, ignored);
}

std::filesystem::path MakeDataDir() {
  std::string pattern = (std::filesystem::temp_directory_path() / "pmf-fuzz-XXXXXX").string();
  if (mkdtemp(pattern.data()) == nullptr) {
    std::fprintf(stderr, "pmf fuzz: cannot make a data dir under %s\n", pattern.c_str());
    std::abort();
  }
  return pattern;
}

server::ServerOptions FuzzServerOptions() {
  server::ServerOptions options;
  options.listen_address = "127.0.0.1:0";
  options.data_dir = MakeDataDir();
  options.config.image_limits.max_pixels = kFuzzMaxPixels;
  // A fuzzer learns a face per new input that shows one: cap what it keeps.
  options.config.gallery.max_identities = 200;
  return options;
}

}  // namespace

FuzzCall ParseFuzzCall(std::span<const std::uint8_t> input) {
  FuzzCall call;
  if (input.size() < 2) return call;
  call.rpc = input[0];
  call.mode = input[1];
  std::size_t at = 2;
  while (at < input.size() && call.messages.size() < kMaxMessages) {
    std::size_t length = input[at];
    if (at + 1 < input.size()) length |= static_cast<std::size_t>(input[at + 1]) << 8;
    at = std::min(at + 2, input.size());
    length = std::min(length, input.size() - at);
    call.messages.emplace_back(reinterpret_cast<const char*>(input.data() + at), length);
    at += length;
  }
  return call;
}

std::string SerializeFuzzCall(const FuzzCall& call) {
  std::string out;
  out.push_back(static_cast<char>(call.rpc));
  out.push_back(static_cast<char>(call.mode));
  for (const std::string& message : call.messages) {
    const std::size_t length = std::min<std::size_t>(message.size(), 0xffff);
    out.push_back(static_cast<char>(length & 0xff));
    out.push_back(static_cast<char>(length >> 8));
    out.append(message, 0, length);
  }
  return out;
}

std::shared_ptr<grpc::Channel> FuzzServerChannel() {
  // Never destroyed: the server's threads may still run while the fuzzer
  // exits, and a static destructor would race them.
  static server::Server* const server = [] {
    spdlog::set_level(spdlog::level::err);
    const server::ServerOptions options = FuzzServerOptions();
    fuzz_data_dir = options.data_dir;
    std::atexit(RemoveDataDir);
    auto started = server::Server::Start(options);
    if (!started.ok() || !(*started)->pipeline_status().ok()) {
      std::fprintf(stderr,
                   "pmf fuzz: the server did not start with its models (run scripts/setup): %s\n",
                   started.ok() ? (*started)->pipeline_status().ToString().c_str()
                                : started.status().ToString().c_str());
      std::abort();
    }
    return started->release();
  }();
  // Loopback TCP, as a robot's client: gRPC's in-process transport does not
  // buffer, so a client that writes a whole stream before reading (legal,
  // and fine over TCP) would deadlock against the server's first answer.
  static const std::shared_ptr<grpc::Channel> channel = [] {
    grpc::ChannelArguments arguments;
    arguments.SetMaxReceiveMessageSize(-1);
    return grpc::CreateCustomChannel("127.0.0.1:" + std::to_string(server->port()),
                                     grpc::InsecureChannelCredentials(), arguments);
  }();
  return channel;
}

std::chrono::system_clock::time_point CallDeadline() {
  // Generous for a sanitizer build on a busy machine; libFuzzer's own
  // -timeout (scripts/fuzz) is longer still.
  return std::chrono::system_clock::now() + std::chrono::seconds(30);
}

void CheckStatus(std::string_view rpc, const grpc::Status& status) {
  switch (status.error_code()) {
    case grpc::StatusCode::INTERNAL:
    case grpc::StatusCode::UNKNOWN:
    case grpc::StatusCode::DATA_LOSS:
    case grpc::StatusCode::UNAVAILABLE:
    case grpc::StatusCode::DEADLINE_EXCEEDED:
    case grpc::StatusCode::UNIMPLEMENTED:
      std::fprintf(stderr, "pmf fuzz: %.*s answered code %d: %s\n", static_cast<int>(rpc.size()),
                   rpc.data(), static_cast<int>(status.error_code()),
                   status.error_message().c_str());
      std::abort();
    default:
      return;
  }
}

void CallUnaryRaw(grpc::Channel& channel, const std::string& method, const std::string& bytes,
                  bool parses) {
  grpc::GenericStub stub(std::shared_ptr<grpc::Channel>(&channel, [](grpc::Channel*) {}));
  grpc::ClientContext context;
  context.set_deadline(CallDeadline());
  grpc::Slice slice(bytes.data(), bytes.size());
  const grpc::ByteBuffer request(&slice, 1);
  grpc::ByteBuffer response;
  std::promise<grpc::Status> done;
  stub.UnaryCall(&context, method, grpc::StubOptions(), &request, &response,
                 [&done](grpc::Status status) { done.set_value(std::move(status)); });
  const grpc::Status status = done.get_future().get();
  if (!parses && status.error_code() == grpc::StatusCode::INTERNAL) return;
  CheckStatus(method, status);
}

void CallUnary(grpc::Channel& channel, const UnaryMethod& method, const FuzzCall& call) {
  const std::string bytes = call.messages.empty() ? std::string() : call.messages.front();
  CallUnaryRaw(channel, method.path, bytes, method.parses(bytes));
}

}  // namespace pmf::fuzz
