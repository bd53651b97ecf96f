#include "api/status_mapping.h"

#include <string>

#include <gtest/gtest.h>

namespace taskseq::api {
namespace {

TEST(StatusMappingTest, CodeAndMessageAreKept) {
  const grpc::Status status =
      ToGrpcStatus(absl::InvalidArgumentError("tasks[2].pose.position.x: is NaN"));
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(status.error_message(), "tasks[2].pose.position.x: is NaN");
  EXPECT_TRUE(ToGrpcStatus(absl::OkStatus()).ok());
  EXPECT_EQ(FromGrpcStatus(status).code(), absl::StatusCode::kInvalidArgument);
}

TEST(StatusMappingTest, AMessageEchoingAHugeNameIsCutInTheMiddle) {
  // "mesh '<1 MiB of é>': not found": a header that size would not reach the client.
  std::string name;
  for (int i = 0; i < (1 << 19); ++i) name += "\xC3\xA9";
  const std::string message = "mesh '" + name + "': not found";
  const grpc::Status status = ToGrpcStatus(absl::NotFoundError(message));
  const std::string& sent = status.error_message();
  EXPECT_LE(sent.size(), kMaxStatusMessageBytes);
  EXPECT_EQ(sent.rfind("mesh '\xC3\xA9", 0), 0u);
  EXPECT_NE(sent.find("bytes left out"), std::string::npos);
  EXPECT_EQ(sent.substr(sent.size() - 12), "': not found");
  // Every multi-byte character is whole: no lead byte without its continuation.
  for (size_t i = 0; i < sent.size(); ++i) {
    if (static_cast<unsigned char>(sent[i]) == 0xC3) {
      ASSERT_LT(i + 1, sent.size());
      EXPECT_EQ(static_cast<unsigned char>(sent[i + 1]), 0xA9);
    } else if (static_cast<unsigned char>(sent[i]) == 0xA9) {
      ASSERT_GT(i, 0u);
      EXPECT_EQ(static_cast<unsigned char>(sent[i - 1]), 0xC3);
    }
  }
  EXPECT_EQ(CapStatusMessage("short"), "short");
}

}  // namespace
}  // namespace taskseq::api
