// The cores a cgroup's CPU limit allows, on cgroup files this test writes.
#include "base/cpu_quota.h"

#include <stdlib.h>

#include <filesystem>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/common/files.h"
#include "tests/common/status_matchers.h"

namespace mural {
namespace {

using ::mural::testing::StatusIs;
using ::mural::testing::WriteFile;
using ::testing::HasSubstr;

class CpuQuotaTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = ::testing::TempDir() + "/cpu_quota.XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
    root_ = tmpl;
  }
  void TearDown() override { std::filesystem::remove_all(root_); }

  // cgroup v2: ROOT/cpu.max.
  absl::StatusOr<int> V2(const std::string& cpu_max, int cores) {
    WriteFile(root_ + "/cpu.max", cpu_max);
    return CgroupCores(root_, cores);
  }
  // cgroup v1: ROOT/cpu/cpu.cfs_quota_us and cpu.cfs_period_us.
  absl::StatusOr<int> V1(const std::string& quota, const std::string& period, int cores) {
    std::filesystem::create_directories(root_ + "/cpu");
    WriteFile(root_ + "/cpu/cpu.cfs_quota_us", quota);
    WriteFile(root_ + "/cpu/cpu.cfs_period_us", period);
    return CgroupCores(root_, cores);
  }

  std::string root_;
};

TEST_F(CpuQuotaTest, CgroupV2QuotaIsRoundedUpWithinTheCores) {
  EXPECT_EQ(*V2("150000 100000\n", 8), 2);
  EXPECT_EQ(*V2("200000 100000\n", 8), 2);
  EXPECT_EQ(*V2("50000 100000\n", 8), 1);
  EXPECT_EQ(*V2("1 100000\n", 8), 1);
  EXPECT_EQ(*V2("400000 50000\n", 8), 8);
  EXPECT_EQ(*V2("1600000 100000\n", 8), 8);  // never more than the machine has
}

TEST_F(CpuQuotaTest, CgroupV2WithoutAQuotaIsTheMachine) {
  EXPECT_EQ(*V2("max 100000\n", 6), 6);
  EXPECT_EQ(*V2("max 100000\n", 0), 1);  // hardware_concurrency() may say 0
}

TEST_F(CpuQuotaTest, CgroupV2MalformedNamesTheFile) {
  for (const std::string bad : {"", "150000\n", "abc 100000\n", "150000 0\n", "0 100000\n",
                                "-5 100000\n", "150000 100000 7\n", "max\n", "1.5 1\n"}) {
    EXPECT_THAT(V2(bad, 4),
                StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr(root_ + "/cpu.max: ")))
        << bad;
  }
}

TEST_F(CpuQuotaTest, CgroupV1QuotaAndPeriod) {
  EXPECT_EQ(*V1("150000\n", "100000\n", 8), 2);
  EXPECT_EQ(*V1("50000\n", "100000\n", 8), 1);
  EXPECT_EQ(*V1("-1\n", "100000\n", 3), 3);
  EXPECT_EQ(*V1("900000\n", "100000\n", 4), 4);
}

TEST_F(CpuQuotaTest, CgroupV1MalformedNamesTheFile) {
  EXPECT_THAT(V1("lots\n", "100000\n", 4),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       HasSubstr(root_ + "/cpu/cpu.cfs_quota_us: \"lots\" is not")));
  EXPECT_THAT(V1("-2\n", "100000\n", 4),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("cpu.cfs_quota_us: ")));
  EXPECT_THAT(V1("100000\n", "0\n", 4),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       HasSubstr(root_ + "/cpu/cpu.cfs_period_us: \"0\" is not")));
}

TEST_F(CpuQuotaTest, CgroupV2WinsOverV1) {
  std::filesystem::create_directories(root_ + "/cpu");
  WriteFile(root_ + "/cpu/cpu.cfs_quota_us", "-1\n");
  WriteFile(root_ + "/cpu/cpu.cfs_period_us", "100000\n");
  EXPECT_EQ(*V2("250000 100000\n", 8), 3);
}

TEST_F(CpuQuotaTest, NoCgroupFilesIsTheMachine) { EXPECT_EQ(*CgroupCores(root_, 5), 5); }

TEST_F(CpuQuotaTest, AnUnreadableFileNamesIt) {
  std::filesystem::create_directories(root_ + "/cpu.max");  // a directory, not a file
  EXPECT_THAT(CgroupCores(root_, 4),
              StatusIs(absl::StatusCode::kFailedPrecondition, HasSubstr(root_ + "/cpu.max")));
}

TEST(CpuQuotaPureTest, ParsersTakeTheContentsAndPath) {
  EXPECT_EQ(*CoresFromCpuMax("150000 100000", "f", 4), 2);
  EXPECT_THAT(CoresFromCpuMax("x", "some/cpu.max", 4),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       "some/cpu.max: \"x\" is not \"QUOTA PERIOD\" or \"max PERIOD\""));
  EXPECT_EQ(*CoresFromCfsQuota("300000", "q", "100000", "p", 4), 3);
}

}  // namespace
}  // namespace mural
