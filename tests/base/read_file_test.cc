#include "base/read_file.h"

#include <fcntl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <future>
#include <string>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/common/status_matchers.h"

namespace mural {
namespace {

using ::mural::testing::IsOk;
using ::mural::testing::StatusIs;
using ::testing::HasSubstr;

class ReadFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/mural_read_file_test.XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string Write(const std::string& name, const std::string& text) {
    const std::string path = dir_ + "/" + name;
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }

  // ReadSmallFile(path) on another thread, so that a call that blocks fails the test
  // instead of hanging it: after 5 s a writer is opened on `fifo` to release the reader.
  absl::StatusOr<std::string> ReadWithin5s(const std::string& path, const std::string& fifo = "") {
    std::future<absl::StatusOr<std::string>> f =
        std::async(std::launch::async, [path] { return ReadSmallFile(path); });
    if (f.wait_for(std::chrono::seconds(5)) != std::future_status::ready) {
      ADD_FAILURE() << "ReadSmallFile(" << path << ") blocked for 5 s";
      if (!fifo.empty()) ::close(::open(fifo.c_str(), O_WRONLY | O_NONBLOCK));
    }
    return f.get();
  }

  std::string dir_;
};

void ExpectError(const absl::StatusOr<std::string>& r, absl::StatusCode code,
                 const std::string& message) {
  EXPECT_THAT(r, StatusIs(code, message))
      << (r.ok() ? absl::StrCat("read ", r->size(), " bytes") : "");
}

TEST_F(ReadFileTest, ReadsARegularFileByteForByte) {
  const std::string text = std::string("a\0b\r\n", 5) + std::string(200000, 'x');
  absl::StatusOr<std::string> r = ReadSmallFile(Write("f", text));
  ASSERT_THAT(r, IsOk());
  EXPECT_EQ(*r, text);
  r = ReadSmallFile(Write("empty", ""));
  ASSERT_THAT(r, IsOk());
  EXPECT_EQ(*r, "");
}

TEST_F(ReadFileTest, TheLimitIsInclusive) {
  const std::string path = Write("f", "0123456789");
  absl::StatusOr<std::string> r = ReadSmallFile(path, 10);
  ASSERT_THAT(r, IsOk());
  EXPECT_EQ(*r, "0123456789");
  ExpectError(ReadSmallFile(path, 9), absl::StatusCode::kResourceExhausted,
              path + ": over 9 bytes");
  ExpectError(ReadSmallFile(path, 0), absl::StatusCode::kResourceExhausted,
              path + ": over 0 bytes");
}

// /proc files say size 0 and have content: the bytes read are held to the limit, not the
// size fstat reported.
TEST_F(ReadFileTest, ALimitHoldsForFilesWhoseSizeIsUnknown) {
  absl::StatusOr<std::string> r = ReadSmallFile("/proc/self/status");
  ASSERT_THAT(r, IsOk());
  EXPECT_THAT(*r, HasSubstr("Pid:"));
  ExpectError(ReadSmallFile("/proc/self/status", 16), absl::StatusCode::kResourceExhausted,
              "/proc/self/status: over 16 bytes");
}

TEST_F(ReadFileTest, AMissingFileIsNotFoundWithTheSystemsReason) {
  ExpectError(ReadSmallFile(dir_ + "/nope"), absl::StatusCode::kNotFound,
              dir_ + "/nope: No such file or directory");
  ExpectError(ReadSmallFile(dir_ + "/nope/deeper"), absl::StatusCode::kNotFound,
              dir_ + "/nope/deeper: No such file or directory");
  ExpectError(ReadSmallFile(""), absl::StatusCode::kNotFound, ": No such file or directory");
}

TEST_F(ReadFileTest, AnUnreadableFileIsPermissionDenied) {
  if (::geteuid() == 0) GTEST_SKIP() << "root reads every file";
  const std::string path = Write("secret", "x");
  ASSERT_EQ(::chmod(path.c_str(), 0), 0);
  ExpectError(ReadSmallFile(path), absl::StatusCode::kPermissionDenied,
              path + ": Permission denied");
}

TEST_F(ReadFileTest, ADirectoryIsRefused) {
  ExpectError(ReadSmallFile(dir_), absl::StatusCode::kFailedPrecondition,
              dir_ + ": is a directory");
  ExpectError(ReadSmallFile(dir_ + "/"), absl::StatusCode::kFailedPrecondition,
              dir_ + "/: is a directory");
}

TEST_F(ReadFileTest, AFifoIsRefusedAtOnceWithoutAWriter) {
  const std::string fifo = dir_ + "/fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0) << std::strerror(errno);
  // ReadWithin5s fails the test if the read blocks: no wall-clock threshold beyond that.
  ExpectError(ReadWithin5s(fifo, fifo), absl::StatusCode::kFailedPrecondition,
              fifo + ": not a regular file");
}

TEST_F(ReadFileTest, DevicesThatNeverEndAreRefused) {
  for (const char* device : {"/dev/zero", "/dev/urandom", "/dev/null"}) {
    ExpectError(ReadWithin5s(device), absl::StatusCode::kFailedPrecondition,
                std::string(device) + ": not a regular file");
  }
}

TEST_F(ReadFileTest, ASocketIsRefused) {
  const std::string path = dir_ + "/sock";
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_un addr = {};
  addr.sun_family = AF_UNIX;
  ASSERT_LT(path.size(), sizeof addr.sun_path);
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
  ASSERT_EQ(::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr), 0)
      << std::strerror(errno);
  ExpectError(ReadWithin5s(path), absl::StatusCode::kFailedPrecondition,
              path + ": not a regular file");
  ::close(fd);
}

TEST_F(ReadFileTest, ASymlinkIsFollowedToWhatItNames) {
  const std::string target = Write("target", "through the link");
  std::filesystem::create_symlink(target, dir_ + "/link");
  absl::StatusOr<std::string> r = ReadSmallFile(dir_ + "/link");
  ASSERT_THAT(r, IsOk());
  EXPECT_EQ(*r, "through the link");
  std::filesystem::create_symlink("/dev/zero", dir_ + "/zero");
  ExpectError(ReadWithin5s(dir_ + "/zero"), absl::StatusCode::kFailedPrecondition,
              dir_ + "/zero: not a regular file");
}

TEST_F(ReadFileTest, FirstLineIsStrippedAndBounded) {
  absl::StatusOr<std::string> r = ReadFirstLine(Write("token", "  secret-token \r\nsecond\n"));
  ASSERT_THAT(r, IsOk());
  EXPECT_EQ(*r, "secret-token");
  r = ReadFirstLine(Write("bare", "no newline"));
  ASSERT_THAT(r, IsOk());
  EXPECT_EQ(*r, "no newline");
  r = ReadFirstLine(Write("empty", ""));
  ASSERT_THAT(r, IsOk());
  EXPECT_EQ(*r, "");
  const std::string big = Write("big", std::string(kMaxLineFileBytes + 1, 'x'));
  ExpectError(ReadFirstLine(big), absl::StatusCode::kResourceExhausted, big + ": over 65536 bytes");
  ExpectError(ReadFirstLine(dir_), absl::StatusCode::kFailedPrecondition,
              dir_ + ": is a directory");
}

}  // namespace
}  // namespace mural
