// ServerParams::LoadConfig: a server.conf file read with ReadSmallFile.
#include "sim/params.h"

#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "gtest/gtest.h"

namespace mural::sim {
namespace {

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
  ASSERT_TRUE(p.LoadConfig(path).ok());
  double decay = 0;
  ASSERT_TRUE(p.Get("ball_decay", &decay).ok());
  EXPECT_EQ(decay, 0.9);
}

TEST_F(LoadConfigTest, WhatIsNotARegularFileIsRefusedAndChangesNothing) {
  ServerParams p;
  absl::Status s = p.LoadConfig(dir_);
  EXPECT_EQ(s.code(), absl::StatusCode::kFailedPrecondition) << s;
  EXPECT_EQ(std::string(s.message()), dir_ + ": is a directory");
  s = p.LoadConfig("/dev/zero");
  EXPECT_EQ(std::string(s.message()), "/dev/zero: not a regular file");
  s = p.LoadConfig(dir_ + "/nope.conf");
  EXPECT_EQ(s.code(), absl::StatusCode::kNotFound) << s;
  double decay = 0;
  ASSERT_TRUE(p.Get("ball_decay", &decay).ok());
  EXPECT_EQ(decay, ServerParams().ball_decay);
}

}  // namespace
}  // namespace mural::sim
