// Malformed MuRAL-PL inputs and the exact FILE:LINE:COL each one reports.
#include "gtest/gtest.h"
#include "plans/parser.h"

namespace mural::plans {
namespace {

TEST(ParserErrorsTest, Placeholder) { EXPECT_FALSE(ParsePlan("(", "x.mpl").ok()); }

}  // namespace
}  // namespace mural::plans
