// gMock matchers for absl::Status and absl::StatusOr<T>: a test names the code a call must
// return and, when the contract names a reason, what its message says. Abseil 20220623 ships
// none, so these are ours.
//
//   using ::mural::testing::IsOk;
//   using ::mural::testing::StatusIs;
//   using ::testing::HasSubstr;
//
//   EXPECT_THAT(ParsePlan(text, "t.mpl"),
//               StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("expected 'plan'")));
//   EXPECT_THAT(store.GetJob(42), StatusIs(absl::StatusCode::kNotFound));
//   ASSERT_THAT(LoadExperiment(path), IsOk());
//
// Both accept an absl::Status or any absl::StatusOr<T> (whose status they match; T need not
// be copyable or printable). On a mismatch they explain with the actual code and message,
// which gtest cannot print for a StatusOr by itself. StatusIs(code, m) takes anything that
// converts to a Matcher<const std::string&>: a string (equality), HasSubstr, StartsWith...
// Explanations show at most kMaxShownMessageBytes of a message.
#ifndef MURAL_TESTS_COMMON_STATUS_MATCHERS_H_
#define MURAL_TESTS_COMMON_STATUS_MATCHERS_H_

#include <cstddef>
#include <ostream>
#include <string>
#include <utility>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "gmock/gmock.h"

namespace mural::testing {
namespace internal_status {

inline const absl::Status& StatusOf(const absl::Status& status) { return status; }

template <typename T>
const absl::Status& StatusOf(const absl::StatusOr<T>& status_or) {
  return status_or.status();
}

// Messages longer than this are cut in explanations: a test of a huge input's error must not
// print megabytes when it fails.
inline constexpr size_t kMaxShownMessageBytes = 1000;

// NOT_FOUND: "no job 42", or OK.
inline std::string Show(const absl::Status& status) {
  if (status.ok()) return "OK";
  const absl::string_view message = status.message();
  std::string out = absl::StrCat(absl::StatusCodeToString(status.code()), ": \"",
                                 message.substr(0, kMaxShownMessageBytes), "\"");
  if (message.size() > kMaxShownMessageBytes) {
    absl::StrAppend(&out, "... (", message.size(), " bytes)");
  }
  return out;
}

class StatusIsMatcher {
 public:
  // `any_message` is true when the message is not checked, so that the description does not
  // mention it.
  StatusIsMatcher(absl::StatusCode code, ::testing::Matcher<const std::string&> message,
                  bool any_message)
      : code_(code), message_(std::move(message)), any_message_(any_message) {}

  template <typename StatusType>
  bool MatchAndExplain(const StatusType& value, ::testing::MatchResultListener* listener) const {
    const absl::Status& status = StatusOf(value);
    *listener << "whose status is " << Show(status);
    if (status.code() != code_) return false;
    if (any_message_) return true;
    ::testing::StringMatchResultListener message_listener;
    const bool matched = message_.MatchAndExplain(std::string(status.message()), &message_listener);
    if (!message_listener.str().empty()) *listener << ", whose message " << message_listener.str();
    return matched;
  }

  void DescribeTo(std::ostream* os) const {
    *os << "has status code " << absl::StatusCodeToString(code_);
    if (!any_message_) {
      *os << " and a message that ";
      message_.DescribeTo(os);
    }
  }

  void DescribeNegationTo(std::ostream* os) const {
    *os << "has a status code other than " << absl::StatusCodeToString(code_);
    if (!any_message_) {
      *os << ", or a message that ";
      message_.DescribeNegationTo(os);
    }
  }

 private:
  absl::StatusCode code_;
  ::testing::Matcher<const std::string&> message_;
  bool any_message_;
};

class IsOkMatcher {
 public:
  template <typename StatusType>
  bool MatchAndExplain(const StatusType& value, ::testing::MatchResultListener* listener) const {
    const absl::Status& status = StatusOf(value);
    if (status.ok()) return true;
    *listener << "whose status is " << Show(status);
    return false;
  }

  void DescribeTo(std::ostream* os) const { *os << "is OK"; }
  void DescribeNegationTo(std::ostream* os) const { *os << "is not OK"; }
};

}  // namespace internal_status

// Matches an OK absl::Status, or an absl::StatusOr<T> that holds a value.
inline ::testing::PolymorphicMatcher<internal_status::IsOkMatcher> IsOk() {
  return ::testing::MakePolymorphicMatcher(internal_status::IsOkMatcher());
}

// Matches a status (of an absl::Status or absl::StatusOr<T>) whose code is `code`, whatever
// its message.
inline ::testing::PolymorphicMatcher<internal_status::StatusIsMatcher> StatusIs(
    absl::StatusCode code) {
  return ::testing::MakePolymorphicMatcher(
      internal_status::StatusIsMatcher(code, ::testing::A<const std::string&>(), true));
}

// Matches a status whose code is `code` and whose message matches `message`.
inline ::testing::PolymorphicMatcher<internal_status::StatusIsMatcher> StatusIs(
    absl::StatusCode code, ::testing::Matcher<const std::string&> message) {
  return ::testing::MakePolymorphicMatcher(
      internal_status::StatusIsMatcher(code, std::move(message), false));
}

}  // namespace mural::testing

#endif  // MURAL_TESTS_COMMON_STATUS_MATCHERS_H_
