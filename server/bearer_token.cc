#include "server/bearer_token.h"

#include <openssl/crypto.h>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/string_view.h"

namespace taskseq::server {

absl::Status CheckBearerToken(const std::multimap<grpc::string_ref, grpc::string_ref>& metadata,
                              std::string_view token) {
  if (token.empty()) return absl::OkStatus();
  const auto it = metadata.find("authorization");
  if (it == metadata.end()) {
    return absl::UnauthenticatedError("authorization: a bearer token is required");
  }
  const absl::string_view value(it->second.data(), it->second.size());
  const size_t space = value.find(' ');
  if (space == absl::string_view::npos ||
      !absl::EqualsIgnoreCase(value.substr(0, space), "bearer")) {
    return absl::UnauthenticatedError("authorization: a bearer token is required");
  }
  // Constant time, so the time a refusal takes says nothing of how much of the token matched.
  const absl::string_view given = absl::StripAsciiWhitespace(value.substr(space + 1));
  if (given.size() != token.size() ||
      CRYPTO_memcmp(given.data(), token.data(), token.size()) != 0) {
    return absl::UnauthenticatedError("authorization: the bearer token is wrong");
  }
  return absl::OkStatus();
}

}  // namespace taskseq::server
