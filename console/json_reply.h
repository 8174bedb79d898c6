// How the console's API answers: proto messages as JSON with the proto's
// field names (docs/api.md's), errors as {"error": "..."} with an HTTP status
// matching the gRPC code.
#pragma once

#include <string>

#include <google/protobuf/message.h>
#include <grpcpp/grpcpp.h>
#include <httplib.h>

namespace pmf::console {

// Field names as in the .proto ("track_id"), zeros and falses included so a
// page need not guess defaults; bytes are base64 (a frame's JPEG).
std::string ToJson(const google::protobuf::Message& message);
// A JSON string literal of `text`, quotes included.
std::string JsonString(const std::string& text);

// NOT_FOUND 404, INVALID_ARGUMENT 400, PERMISSION_DENIED 403,
// FAILED_PRECONDITION 409, UNIMPLEMENTED 501, UNAVAILABLE 503,
// DEADLINE_EXCEEDED 504, RESOURCE_EXHAUSTED 429; others 502 (pmf-server
// failed the call).
int HttpStatusOf(grpc::StatusCode code);

void ReplyJson(httplib::Response& response, const std::string& json);
void ReplyMessage(httplib::Response& response, const google::protobuf::Message& message);
void ReplyError(httplib::Response& response, int http_status, const std::string& message);
// The server's own words: "NOT_FOUND: no identity ..." or "cannot reach ...".
void ReplyFailure(httplib::Response& response, const std::string& server,
                  const grpc::Status& status);

}  // namespace pmf::console
