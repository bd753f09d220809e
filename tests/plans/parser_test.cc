#include "plans/parser.h"

#include "gtest/gtest.h"

namespace mural::plans {
namespace {

TEST(ParserTest, Smoke) {
  auto plan = ParsePlanFile("plans/library/givengo.mpl");
  ASSERT_TRUE(plan.ok()) << plan.status();
}

}  // namespace
}  // namespace mural::plans
