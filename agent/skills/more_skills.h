// The other reactive action modules of §4.1: GotoBall (with an approach angle), GotoArea,
// FollowBall, GuardGoal, LocateBall, ScanField (with and without the body), TurnBall, and
// Stand (the still opponents of training). Each emits at most one body command a cycle and
// reports its own success or failure.
#ifndef MURAL_AGENT_SKILLS_MORE_SKILLS_H_
#define MURAL_AGENT_SKILLS_MORE_SKILLS_H_

#include <array>
#include <optional>

#include "agent/skills/skills.h"

namespace mural::agent {

// Reach the ball from `approach` (global radians: the direction the player should face
// when it gets there), e.g. from behind for a shot; succeeds when kickable and facing it.
class GotoBall : public Skill {
 public:
  explicit GotoBall(std::optional<double> approach = std::nullopt, int timeout = 100)
      : approach_(approach), timeout_(timeout) {}
  std::string name() const override { return "goto-ball"; }
  Status Execute(const Context& ctx) override;

 private:
  std::optional<double> approach_;
  int timeout_, cycles_ = 0;
};

// Reach a quadrilateral area (four corners, any order around it).
class GotoArea : public Skill {
 public:
  explicit GotoArea(std::array<Vec2, 4> corners, int timeout = 100)
      : corners_(corners), timeout_(timeout) {}
  std::string name() const override { return "goto-area"; }
  Status Execute(const Context& ctx) override;
  static bool Inside(const std::array<Vec2, 4>& corners, const Vec2& p);

 private:
  std::array<Vec2, 4> corners_;
  int timeout_, cycles_ = 0;
};

// Stay `distance` metres from the ball for `cycles` cycles (then succeed); fails when the
// ball is lost.
class FollowBall : public Skill {
 public:
  FollowBall(double distance = 3.0, int cycles = 50) : distance_(distance), cycles_left_(cycles) {}
  std::string name() const override { return "follow-ball"; }
  Status Execute(const Context& ctx) override;

 private:
  double distance_;
  int cycles_left_;
};

// Keep between the ball and the centre of the goal at `goal` (the own goal's centre), a
// little in front of the line; runs until `cycles` pass, intercepting a ball that comes
// close.
class GuardGoal : public Skill {
 public:
  GuardGoal(Vec2 goal, int cycles = 1000) : goal_(goal), cycles_left_(cycles) {}
  std::string name() const override { return "guard-goal"; }
  Status Execute(const Context& ctx) override;

 private:
  Vec2 goal_;
  int cycles_left_;
};

// Turn until the ball is in memory (with the body: a full turn in six steps).
class LocateBall : public Skill {
 public:
  std::string name() const override { return "locate-ball"; }
  Status Execute(const Context& ctx) override;

 private:
  int turns_ = 0;
};

// Look around once: with the body (six turns of 60 degrees) or only the neck (a sweep
// from -90 to +90 degrees and back to the front).
class ScanField : public Skill {
 public:
  explicit ScanField(bool use_body) : use_body_(use_body) {}
  std::string name() const override { return "scan-field"; }
  Status Execute(const Context& ctx) override;

 private:
  bool use_body_;
  int step_ = 0;
};

// Move the ball around the player to `direction` (radians relative to the body) with
// small kicks (at most 45 degrees a cycle), keeping it kickable; succeeds when it lies there,
// still.
class TurnBall : public Skill {
 public:
  explicit TurnBall(double direction, int timeout = 20)
      : direction_(direction), timeout_(timeout) {}
  std::string name() const override { return "turn-ball"; }
  Status Execute(const Context& ctx) override;

 private:
  double direction_;
  int timeout_, cycles_ = 0;
};

// The receiver's intercept-ball in a plan: wait for the pass watching the ball, and run for
// it only once it comes this way; succeeds when the ball is kickable.
class ReceivePass : public Skill {
 public:
  explicit ReceivePass(int timeout = 200) : timeout_(timeout) {}
  std::string name() const override { return "receive-pass"; }
  Status Execute(const Context& ctx) override;

 private:
  int timeout_, cycles_ = 0;
};

// Sweep the neck over -60, 0 and +60 degrees, two cycles at each (a see comes every 1.5
// cycles), running until popped: with the 90-degree view cone every direction within 105
// degrees of the body is seen every six cycles, teammates at the cone's edges included.
class LookAround : public Skill {
 public:
  std::string name() const override { return "look-around"; }
  Status Execute(const Context& ctx) override;

 private:
  int cycles_ = 0;
};

// Do nothing: the opponents of training (§3.6, Interceptball "still").
class Stand : public Skill {
 public:
  std::string name() const override { return "stand"; }
  Status Execute(const Context&) override { return Status::kRunning; }
};

// The opponents' behaviour of §3.6 (the Interceptball plan, A.5): still in training, and in
// application watching the ball and intercepting one that approaches.
std::unique_ptr<Skill> OpponentBehaviour(bool application);

}  // namespace mural::agent

#endif  // MURAL_AGENT_SKILLS_MORE_SKILLS_H_
