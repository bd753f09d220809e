// ScanField on the skill arena, with the neck and with the body.
#include "agent/skills/scan_field.h"

#include <memory>
#include <string>

#include "arena/skill_arena.h"
#include "gtest/gtest.h"
#include "tests/agent/skills/arena_runs.h"

namespace mural::arena {
namespace {

TEST(ScanFieldTest, WithTheNeckAndWithTheBody) {
  SkillArena arena(25);
  const int a = arena.AddAgent("Ref", {0, 0}, 0);
  arena.PlaceBall({30, 30});
  arena.Start();
  arena.Run(2);
  arena.agenda(a).Push(std::make_unique<agent::ScanField>(false));
  EXPECT_EQ(RunUntilDone(arena, a, 10, "scan-field"), "scan-field:ok");
  EXPECT_NEAR(arena.truth(a).body, 0, 1e-9);  // the body never turned
  arena.agenda(a).Push(std::make_unique<agent::ScanField>(true));
  EXPECT_EQ(RunUntilDone(arena, a, 10, "scan-field"), "scan-field:ok");
  EXPECT_GT(arena.truth(a).turn_count, 3);
}

}  // namespace
}  // namespace mural::arena
