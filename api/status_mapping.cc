#include "api/status_mapping.h"

#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"

namespace taskseq::api {
namespace {

/// Moves `at` back to the start of a UTF-8 character, so a cut never splits one.
size_t CharBoundary(absl::string_view text, size_t at) {
  while (at > 0 && at < text.size() && (static_cast<unsigned char>(text[at]) & 0xC0) == 0x80) {
    --at;
  }
  return at;
}

}  // namespace

std::string CapStatusMessage(absl::string_view message) {
  if (message.size() <= kMaxStatusMessageBytes) return std::string(message);
  constexpr size_t kTail = kMaxStatusMessageBytes / 4;
  const size_t head = CharBoundary(message, kMaxStatusMessageBytes - kTail - 64);
  const size_t tail = CharBoundary(message, message.size() - kTail);
  return absl::StrCat(message.substr(0, head), " ... (", tail - head, " bytes left out) ... ",
                      message.substr(tail));
}

grpc::Status ToGrpcStatus(const absl::Status& status) {
  if (status.ok()) return grpc::Status::OK;
  // absl::StatusCode and grpc::StatusCode both follow google.rpc.Code.
  return {static_cast<grpc::StatusCode>(status.code()), CapStatusMessage(status.message())};
}

absl::Status FromGrpcStatus(const grpc::Status& status) {
  if (status.ok()) return absl::OkStatus();
  return {static_cast<absl::StatusCode>(status.error_code()), status.error_message()};
}

}  // namespace taskseq::api
