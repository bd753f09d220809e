// What the skill tests share: trials counted over seeds, and an action run to its end, on
// the skill arena (arena/skill_arena.h).
//
//   EXPECT_GE(Successes([](uint64_t s) { return InterceptTrial(s); }), 9);
//   EXPECT_EQ(RunUntilDone(arena, a, 60, "goto-ball"), "goto-ball:ok");
#ifndef MURAL_TESTS_AGENT_SKILLS_ARENA_RUNS_H_
#define MURAL_TESTS_AGENT_SKILLS_ARENA_RUNS_H_

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "arena/skill_arena.h"
#include "gtest/gtest.h"

namespace mural::arena {

// Successes of `trial` over the seeds 1 to 10; a trial that errs fails the test.
inline int Successes(const std::function<absl::StatusOr<bool>(uint64_t)>& trial) {
  int n = 0;
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    const absl::StatusOr<bool> ok = trial(seed);
    EXPECT_TRUE(ok.ok()) << ok.status();
    n += ok.value_or(false) ? 1 : 0;
  }
  return n;
}

// Runs until an action named like the last pushed one finishes; its outcome, or "" on
// timeout. (Helpers the agenda pushes on the way finish too; they are skipped.)
inline std::string RunUntilDone(SkillArena& arena, int agent, int cycles, const std::string& name) {
  const size_t before = arena.finished(agent).size();
  for (int c = 0; c < cycles; ++c) {
    arena.Step();
    const std::vector<std::string>& done = arena.finished(agent);
    for (size_t i = before; i < done.size(); ++i) {
      if (done[i].rfind(name + ":", 0) == 0) return done[i];
    }
  }
  return "";
}

}  // namespace mural::arena

#endif  // MURAL_TESTS_AGENT_SKILLS_ARENA_RUNS_H_
