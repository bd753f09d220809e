// The files of TlsFiles are read with ReadSmallFile: each error names the file.
#include "base/grpc_tls.h"

#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <utility>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/common/status_matchers.h"

namespace mural {
namespace {

using ::mural::testing::StatusIs;

class GrpcTlsFilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/mural_grpc_tls_test.XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    std::ofstream(dir_ + "/text.pem") << "no certificate here\n";
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string dir_;
};

TlsFiles Files(std::string ca, std::string cert = "", std::string key = "") {
  TlsFiles f;
  f.ca = std::move(ca);
  f.cert = std::move(cert);
  f.key = std::move(key);
  return f;
}

template <typename T>
void ExpectError(const absl::StatusOr<T>& r, absl::StatusCode code, const std::string& message) {
  EXPECT_THAT(r, StatusIs(code, message));
}

TEST_F(GrpcTlsFilesTest, UnreadableFilesAreRefusedByName) {
  ExpectError(ChannelCredentialsFor(Files(dir_)), absl::StatusCode::kFailedPrecondition,
              dir_ + ": is a directory");
  ExpectError(ChannelCredentialsFor(Files("/dev/zero")), absl::StatusCode::kFailedPrecondition,
              "/dev/zero: not a regular file");
  ExpectError(ChannelCredentialsFor(Files(dir_ + "/nope.pem")), absl::StatusCode::kNotFound,
              dir_ + "/nope.pem: No such file or directory");
  ExpectError(ServerCredentialsFor(Files("", dir_, dir_ + "/text.pem")),
              absl::StatusCode::kFailedPrecondition, dir_ + ": is a directory");
}

TEST_F(GrpcTlsFilesTest, AFileWithoutPemIsInvalid) {
  ExpectError(ChannelCredentialsFor(Files(dir_ + "/text.pem")), absl::StatusCode::kInvalidArgument,
              dir_ + "/text.pem: not a PEM file");
}

}  // namespace
}  // namespace mural
