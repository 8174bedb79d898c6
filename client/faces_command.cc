#include "faces_command.h"

#include <cstdlib>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include <google/protobuf/util/json_util.h>
#include <google/protobuf/util/time_util.h>

#include "cli_args.h"
#include "client_rpc.h"
#include "id_prefix.h"
#include "pmf/v1/people_service.grpc.pb.h"
#include "wire_people.h"

namespace pmf::client {
namespace {

using google::protobuf::util::TimeUtil;

constexpr std::string_view kFacesUsage =
    "usage: pmf faces learn NAME IMAGE [--box X,Y,W,H]   learn the one face in IMAGE as NAME\n"
    "       pmf faces list [--json]        every identity the server knows\n"
    "       pmf faces rename ID NAME\n"
    "       pmf faces forget ID            delete every embedding and crop of ID\n"
    "       pmf faces auto-learn on|off    learn unknown faces during Analyze\n"
    "  ID                 an identity id, or any unique start of one (\"3f2b\")\n"
    "  --box X,Y,W,H      learn the face in this box [px] when IMAGE shows several\n"
    "  --json             list: one FaceIdentity per line as JSON (proto field names)\n"
    "  --server ADDR      pmf-server address (default 127.0.0.1:50051)\n"
    "  --timeout SECONDS  deadline of each call (default 30)\n";

struct FacesOptions {
  std::vector<std::string> words;                // subcommand and its arguments
  std::optional<pmf::v1::BoundingBox> face_box;  // learn --box
  bool json = false;                             // list --json
  ConnectionOptions connection;
};

// Returns an error message, empty on success.
std::string ParseFacesArgs(int argc, char** argv, FacesOptions& options) {
  for (int i = 2; i < argc; ++i) {
    const CliArg parsed = SplitArg(argv[i]);
    const std::string& arg = parsed.name;
    auto value = [&](std::string& out) { return TakeValue(argv, argc, &i, parsed, out); };
    std::string text;
    if (const auto error = ParseConnectionOption(arg, value, options.connection)) {
      if (!error->empty()) return *error;
    } else if (arg == "--box") {
      if (!value(text)) return "--box needs X,Y,W,H";
      options.face_box = ParseBox(text);
      if (!options.face_box) return "--box needs X,Y,W,H with W, H > 0, got '" + text + "'";
    } else if (arg == "--json" && !parsed.inline_value) {
      options.json = true;
    } else if (arg.rfind("--", 0) == 0) {
      return "unknown option '" + arg + "'";
    } else {
      options.words.push_back(arg);
    }
  }
  if (options.words.empty()) return "faces needs a subcommand";
  const std::string& verb = options.words.front();
  const std::size_t args = options.words.size() - 1;
  if (options.face_box && verb != "learn") return "--box is for 'faces learn'";
  if (options.json && verb != "list") return "--json is for 'faces list'";
  if ((verb == "learn" && args == 2) || (verb == "list" && args == 0) ||
      (verb == "rename" && args == 2) || (verb == "forget" && args == 1) ||
      (verb == "auto-learn" && args == 1 &&
       (options.words[1] == "on" || options.words[1] == "off"))) {
    return "";
  }
  return "bad arguments for 'faces " + verb + "'";
}

std::string Time(const google::protobuf::Timestamp& t) {
  return t.seconds() == 0 && t.nanos() == 0 ? "-" : TimeUtil::ToString(t);
}

// "3f2b...  Ada  5 embeddings  named  created ...  last seen ..."
void PrintIdentity(const pmf::v1::FaceIdentity& face) {
  std::cout << face.identity_id() << "  " << (face.name().empty() ? "(unnamed)" : face.name())
            << "  " << Counted(face.num_embeddings(), "embedding") << "  "
            << (face.auto_learned() ? "auto-learned" : "learned") << "  created "
            << Time(face.created()) << "  last seen " << Time(face.last_seen()) << "\n";
}

class FacesClient {
 public:
  explicit FacesClient(const FacesOptions& options)
      : options_(options),
        stub_(pmf::v1::PeopleManagement::NewStub(MakeChannel(options.connection.server))) {}

  int Run() {
    const std::string& verb = options_.words.front();
    if (verb == "learn") return Learn(options_.words[1], options_.words[2]);
    if (verb == "list") return List();
    if (verb == "rename") return Rename(options_.words[1], options_.words[2]);
    if (verb == "forget") return Forget(options_.words[1]);
    return AutoLearn(options_.words[1] == "on");
  }

 private:
  // Runs one unary call with the deadline; prints the failure and returns false.
  template <typename Request, typename Response, typename Method>
  bool Call(Method call, const Request& request, Response* response) {
    grpc::ClientContext context;
    SetDeadline(context, options_.connection.timeout_s);
    const grpc::Status status = ((*stub_).*call)(&context, request, response);
    if (!status.ok()) PrintError(DescribeFailure(options_.connection.server, status));
    return status.ok();
  }

  int Learn(const std::string& name, const std::string& image) {
    std::string error;
    const auto bytes = ReadFile(image, error);
    if (!bytes) {
      PrintError(error);
      return kExitFailure;
    }
    pmf::v1::LearnFaceRequest request;
    request.set_name(name);
    request.mutable_image()->set_encoded(*bytes);
    if (options_.face_box) *request.mutable_face_bbox() = *options_.face_box;
    pmf::v1::FaceIdentity face;
    if (!Call(&pmf::v1::PeopleManagement::Stub::LearnFace, request, &face)) return kExitFailure;
    PrintIdentity(face);
    return 0;
  }

  int List() {
    pmf::v1::ListFacesResponse response;
    if (!Call(&pmf::v1::PeopleManagement::Stub::ListFaces, pmf::v1::ListFacesRequest{},
              &response)) {
      return kExitFailure;
    }
    if (options_.json) return PrintJsonLines(response);
    for (const auto& face : response.faces()) PrintIdentity(face);
    std::cout << response.faces_size() << (response.faces_size() == 1 ? " identity" : " identities")
              << "\n";
    return 0;
  }

  int Rename(const std::string& given, const std::string& name) {
    const std::optional<std::string> id = FullId(given);
    if (!id) return kExitFailure;
    pmf::v1::RenameFaceRequest request;
    request.set_identity_id(*id);
    request.set_name(name);
    pmf::v1::FaceIdentity face;
    if (!Call(&pmf::v1::PeopleManagement::Stub::RenameFace, request, &face)) return kExitFailure;
    PrintIdentity(face);
    return 0;
  }

  int Forget(const std::string& given) {
    const std::optional<std::string> id = FullId(given);
    if (!id) return kExitFailure;
    pmf::v1::ForgetFaceRequest request;
    request.set_identity_id(*id);
    pmf::v1::ForgetFaceResponse response;
    if (!Call(&pmf::v1::PeopleManagement::Stub::ForgetFace, request, &response)) {
      return kExitFailure;
    }
    std::cout << "forgot " << *id << ": " << Counted(response.removed_embeddings(), "embedding")
              << ", " << Counted(response.removed_crops(), "crop") << " deleted\n";
    return 0;
  }

  // The identity `given` is the id or unique id prefix of; nullopt (after
  // printing why) when the list fails or several ids start with it.
  std::optional<std::string> FullId(const std::string& given) {
    pmf::v1::ListFacesResponse response;
    if (!Call(&pmf::v1::PeopleManagement::Stub::ListFaces, pmf::v1::ListFacesRequest{},
              &response)) {
      return std::nullopt;
    }
    std::vector<std::string> ids;
    for (const auto& face : response.faces()) ids.push_back(face.identity_id());
    const ResolvedId resolved = ResolveIdPrefix(given, ids, "identities");
    if (!resolved.error.empty()) {
      PrintError(resolved.error);
      return std::nullopt;
    }
    return resolved.id;
  }

  int PrintJsonLines(const pmf::v1::ListFacesResponse& response) {
    google::protobuf::util::JsonPrintOptions json_options;
    json_options.preserve_proto_field_names = true;
    for (const auto& face : response.faces()) {
      std::string json;
      const auto status = google::protobuf::util::MessageToJsonString(face, &json, json_options);
      if (!status.ok()) {
        PrintError("cannot print an identity as JSON: " + status.ToString());
        return kExitFailure;
      }
      std::cout << json << "\n";
    }
    return 0;
  }

  int AutoLearn(bool enabled) {
    pmf::v1::SetAutoLearnRequest request;
    request.set_enabled(enabled);
    pmf::v1::SetAutoLearnResponse response;
    if (!Call(&pmf::v1::PeopleManagement::Stub::SetAutoLearn, request, &response)) {
      return kExitFailure;
    }
    std::cout << "auto-learn " << (response.enabled() ? "on" : "off") << "\n";
    return 0;
  }

  const FacesOptions& options_;
  std::unique_ptr<pmf::v1::PeopleManagement::Stub> stub_;
};

}  // namespace

int RunFacesCommand(int argc, char** argv) {
  if (WantsHelp(argc, argv)) {
    std::cout << kFacesUsage;
    return 0;
  }
  FacesOptions options;
  if (const std::string error = ParseFacesArgs(argc, argv, options); !error.empty()) {
    PrintError(error + " (see pmf faces --help)");
    return kExitUsage;
  }
  return FacesClient(options).Run();
}

}  // namespace pmf::client
