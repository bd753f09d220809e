// ServerParams::LoadConfig: a server.conf file read with ReadSmallFile.
#include "sim/params.h"

#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/common/status_matchers.h"

namespace mural::sim {
namespace {

using ::mural::testing::IsOk;
using ::mural::testing::StatusIs;
using ::testing::HasSubstr;

class LoadConfigTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/mural_params_test.XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string dir_;
};

TEST_F(LoadConfigTest, ReadsAFile) {
  const std::string path = dir_ + "/server.conf";
  std::ofstream(path) << "# a comment\nserver::ball_decay = 0.9\n";
  ServerParams p;
  ASSERT_THAT(p.LoadConfig(path), IsOk());
  double decay = 0;
  ASSERT_THAT(p.Get("ball_decay", &decay), IsOk());
  EXPECT_EQ(decay, 0.9);
}

TEST_F(LoadConfigTest, WhatIsNotARegularFileIsRefusedAndChangesNothing) {
  ServerParams p;
  EXPECT_THAT(p.LoadConfig(dir_),
              StatusIs(absl::StatusCode::kFailedPrecondition, dir_ + ": is a directory"));
  EXPECT_THAT(p.LoadConfig("/dev/zero"),
              StatusIs(absl::StatusCode::kFailedPrecondition, "/dev/zero: not a regular file"));
  EXPECT_THAT(p.LoadConfig(dir_ + "/nope.conf"),
              StatusIs(absl::StatusCode::kNotFound, HasSubstr(dir_ + "/nope.conf")));
  double decay = 0;
  ASSERT_THAT(p.Get("ball_decay", &decay), IsOk());

  EXPECT_EQ(decay, ServerParams().ball_decay);
}

}  // namespace
}  // namespace mural::sim
