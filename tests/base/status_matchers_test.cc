#include "tests/common/status_matchers.h"

#include <memory>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "gmock/gmock.h"
#include "gtest/gtest-spi.h"
#include "gtest/gtest.h"

namespace mural {
namespace {

using ::mural::testing::IsOk;
using ::mural::testing::StatusIs;
using ::testing::DescribeMatcher;
using ::testing::EndsWith;
using ::testing::ExplainMatchResult;
using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StringMatchResultListener;

// What a matcher says about `value` when it does not match it (and that it does not).
template <typename Matcher, typename Value>
std::string Explain(const Matcher& matcher, const Value& value) {
  StringMatchResultListener listener;
  EXPECT_FALSE(ExplainMatchResult(matcher, value, &listener));
  return listener.str();
}

TEST(IsOkTest, MatchesOkStatusAndStatusOrWithAValue) {
  EXPECT_THAT(absl::OkStatus(), IsOk());
  EXPECT_THAT(absl::StatusOr<int>(3), IsOk());
  EXPECT_THAT(absl::StatusOr<std::unique_ptr<int>>(std::make_unique<int>(3)), IsOk());
}

TEST(IsOkTest, RejectsAnErrorAndSaysWhichOne) {
  EXPECT_THAT(absl::NotFoundError("no job 42"), Not(IsOk()));
  EXPECT_THAT(absl::StatusOr<int>(absl::InternalError("x")), Not(IsOk()));
  EXPECT_EQ(Explain(IsOk(), absl::NotFoundError("no job 42")),
            "whose status is NOT_FOUND: \"no job 42\"");
  EXPECT_EQ(Explain(IsOk(), absl::StatusOr<std::unique_ptr<int>>(absl::DataLossError("torn"))),
            "whose status is DATA_LOSS: \"torn\"");
}

TEST(IsOkTest, Describes) {
  EXPECT_EQ(DescribeMatcher<absl::Status>(IsOk()), "is OK");
  EXPECT_EQ(DescribeMatcher<absl::Status>(IsOk(), /*negation=*/true), "is not OK");
}

TEST(StatusIsTest, MatchesTheCodeWhateverTheMessage) {
  EXPECT_THAT(absl::InvalidArgumentError("bad"), StatusIs(absl::StatusCode::kInvalidArgument));
  EXPECT_THAT(absl::StatusOr<int>(absl::NotFoundError("")), StatusIs(absl::StatusCode::kNotFound));
  EXPECT_THAT(absl::OkStatus(), StatusIs(absl::StatusCode::kOk));
  EXPECT_THAT(absl::StatusOr<int>(1), StatusIs(absl::StatusCode::kOk));
}

TEST(StatusIsTest, RejectsAnotherCode) {
  EXPECT_THAT(absl::InvalidArgumentError("bad"), Not(StatusIs(absl::StatusCode::kNotFound)));
  EXPECT_THAT(absl::OkStatus(), Not(StatusIs(absl::StatusCode::kInternal)));
  EXPECT_THAT(absl::StatusOr<int>(7), Not(StatusIs(absl::StatusCode::kInvalidArgument)));
  EXPECT_EQ(Explain(StatusIs(absl::StatusCode::kNotFound), absl::InvalidArgumentError("bad")),
            "whose status is INVALID_ARGUMENT: \"bad\"");
  EXPECT_EQ(Explain(StatusIs(absl::StatusCode::kNotFound), absl::StatusOr<int>(7)),
            "whose status is OK");
}

TEST(StatusIsTest, MatchesCodeAndMessage) {
  const absl::Status s = absl::FailedPreconditionError("/tmp/x: is a directory");
  EXPECT_THAT(s, StatusIs(absl::StatusCode::kFailedPrecondition, "/tmp/x: is a directory"));
  EXPECT_THAT(s, StatusIs(absl::StatusCode::kFailedPrecondition, HasSubstr("directory")));
  EXPECT_THAT(absl::StatusOr<std::unique_ptr<int>>(s),
              StatusIs(absl::StatusCode::kFailedPrecondition, EndsWith("is a directory")));
}

TEST(StatusIsTest, RejectsTheRightCodeForTheWrongReason) {
  const absl::Status s = absl::InvalidArgumentError("t.mpl:1:2: error: expected 'plan'");
  EXPECT_THAT(s, Not(StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("limit"))));
  EXPECT_THAT(s, Not(StatusIs(absl::StatusCode::kInvalidArgument, "expected 'plan'")));
  // The message alone does not make a match either.
  EXPECT_THAT(s, Not(StatusIs(absl::StatusCode::kNotFound, HasSubstr("expected 'plan'"))));
  EXPECT_EQ(Explain(StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("limit")),
                    absl::StatusOr<int>(s)),
            "whose status is INVALID_ARGUMENT: \"t.mpl:1:2: error: expected 'plan'\"");
}

TEST(StatusIsTest, ExplanationsCutLongMessages) {
  const std::string huge(10 << 20, 'h');
  EXPECT_EQ(Explain(StatusIs(absl::StatusCode::kInternal), absl::NotFoundError(huge)),
            "whose status is NOT_FOUND: \"" + std::string(1000, 'h') + "\"... (10485760 bytes)");
  EXPECT_EQ(Explain(IsOk(), absl::NotFoundError(std::string(1000, 'h'))),
            "whose status is NOT_FOUND: \"" + std::string(1000, 'h') + "\"");
}

TEST(StatusIsTest, Describes) {
  EXPECT_EQ(DescribeMatcher<absl::Status>(StatusIs(absl::StatusCode::kNotFound)),
            "has status code NOT_FOUND");
  EXPECT_EQ(DescribeMatcher<absl::Status>(StatusIs(absl::StatusCode::kNotFound), true),
            "has a status code other than NOT_FOUND");
  EXPECT_EQ(DescribeMatcher<absl::StatusOr<int>>(
                StatusIs(absl::StatusCode::kAborted, HasSubstr("fenced"))),
            "has status code ABORTED and a message that has substring \"fenced\"");
  EXPECT_EQ(DescribeMatcher<absl::StatusOr<int>>(
                StatusIs(absl::StatusCode::kAborted, HasSubstr("fenced")), true),
            "has a status code other than ABORTED, or a message that has no substring \"fenced\"");
}

// The nonfatal failure gtest reports for a mismatch names the actual code and message, also
// for a StatusOr, which gtest itself prints as bytes.
TEST(StatusIsTest, AFailedExpectationShowsTheActualStatus) {
  ::testing::TestPartResultArray failures;
  {
    ::testing::ScopedFakeTestPartResultReporter reporter(
        ::testing::ScopedFakeTestPartResultReporter::INTERCEPT_ONLY_CURRENT_THREAD, &failures);
    EXPECT_THAT(absl::StatusOr<int>(absl::NotFoundError("no job 42")),
                StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("job")));
  }
  ASSERT_EQ(failures.size(), 1);
  const std::string report = failures.GetTestPartResult(0).message();
  EXPECT_THAT(report, HasSubstr("has status code INVALID_ARGUMENT and a message that has "
                                "substring \"job\""));
  EXPECT_THAT(report, HasSubstr("whose status is NOT_FOUND: \"no job 42\""));
}

}  // namespace
}  // namespace mural
