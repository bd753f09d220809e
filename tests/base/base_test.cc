// base/: quoting caller input in errors, and the retry backoff's bounds.
#include <set>

#include "absl/random/random.h"
#include "base/backoff.h"
#include "base/quote.h"
#include "gtest/gtest.h"

namespace mural {
namespace {

TEST(QuoteInputTest, ShortInputIsQuotedWhole) {
  EXPECT_EQ(QuoteInput("sha256:abc"), "\"sha256:abc\"");
  EXPECT_EQ(QuoteInput("a\nb\x01"), "\"a\\nb\\x01\"");  // control bytes escaped
}

TEST(QuoteInputTest, LongInputKeepsAHundredBytesAndItsSize) {
  const std::string huge(10 << 20, 'h');
  const std::string q = QuoteInput(huge);
  EXPECT_EQ(q, "\"" + std::string(100, 'h') + "\"... (10485760 bytes)");
  // Never cut inside a UTF-8 character: 99 bytes, then a 2-byte one across the limit.
  const std::string utf8 = std::string(99, 'x') + "\xc3\xa9" + "tail";
  EXPECT_EQ(QuoteInput(utf8), "\"" + std::string(99, 'x') + "\"... (105 bytes)");
}

TEST(BoundedMessageTest, CutsLongMessagesAndSaysSo) {
  EXPECT_EQ(BoundedMessage("short"), "short");
  const std::string cut = BoundedMessage(std::string(5000, 'm'), 4096);
  EXPECT_EQ(cut, std::string(4096, 'm') + "... (cut at 4096 of 5000 bytes)");
}

TEST(BackoffTest, DoublesFromAHundredMillisecondsAndNeverWaitsMoreThanOneAndAHalfSeconds) {
  absl::BitGen gen;
  for (int attempt = 0; attempt < 64; ++attempt) {
    const absl::Duration base =
        std::min(absl::Milliseconds(100) * (int64_t{1} << std::min(attempt, 10)), absl::Seconds(1));
    for (int draw = 0; draw < 50; ++draw) {
      const absl::Duration d = Backoff(attempt, gen);
      EXPECT_GE(d, base * 0.5) << attempt;
      EXPECT_LE(d, base * 1.5) << attempt;
      EXPECT_LE(d, absl::Milliseconds(1500)) << attempt;
    }
  }
  // Jittered: restarted workers do not retry in step.
  std::set<int64_t> seen;
  for (int draw = 0; draw < 20; ++draw) seen.insert(absl::ToInt64Microseconds(Backoff(5, gen)));
  EXPECT_GT(seen.size(), 10u);
}

}  // namespace
}  // namespace mural
