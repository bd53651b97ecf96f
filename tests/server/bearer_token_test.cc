#include "server/bearer_token.h"

#include <map>
#include <string>

#include <gtest/gtest.h>

namespace taskseq::server {
namespace {

absl::StatusCode CodeFor(const std::string& header, const std::string& token) {
  std::multimap<grpc::string_ref, grpc::string_ref> metadata;
  if (!header.empty()) metadata.emplace("authorization", header);
  return CheckBearerToken(metadata, token).code();
}

TEST(BearerTokenTest, NoTokenSetLetsEveryCallIn) {
  EXPECT_EQ(CodeFor("", ""), absl::StatusCode::kOk);
  EXPECT_EQ(CodeFor("Bearer anything", ""), absl::StatusCode::kOk);
}

TEST(BearerTokenTest, TheSchemeIsCaseInsensitiveAndTheTokenExact) {
  EXPECT_EQ(CodeFor("Bearer t0ken", "t0ken"), absl::StatusCode::kOk);
  EXPECT_EQ(CodeFor("bearer t0ken", "t0ken"), absl::StatusCode::kOk);
  EXPECT_EQ(CodeFor("BEARER  t0ken ", "t0ken"), absl::StatusCode::kOk);
  EXPECT_EQ(CodeFor("", "t0ken"), absl::StatusCode::kUnauthenticated);
  EXPECT_EQ(CodeFor("Basic t0ken", "t0ken"), absl::StatusCode::kUnauthenticated);
  EXPECT_EQ(CodeFor("Bearer", "t0ken"), absl::StatusCode::kUnauthenticated);
  EXPECT_EQ(CodeFor("Bearer t0ke", "t0ken"), absl::StatusCode::kUnauthenticated);
  EXPECT_EQ(CodeFor("Bearer t0ken2", "t0ken"), absl::StatusCode::kUnauthenticated);
  EXPECT_EQ(CodeFor("Bearer T0KEN", "t0ken"), absl::StatusCode::kUnauthenticated);
}

}  // namespace
}  // namespace taskseq::server
