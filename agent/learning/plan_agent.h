// A team agent carrying out one plan (Algorithms 3.1-3.4 in outline): for each step it
// waits for the precondition (matching, with role assignment on the first step), decides
// what to do (training and search: best-first search; retrieval and RL: a similar case
// from the casebase, chosen by §3.4.3's probabilities), runs the actions on its agenda,
// and checks the postcondition until its timeout. A role with no critical task in a step
// keeps the default behaviour (watch the ball, intercept one that comes).
//
// Training retains a case for each step the role completed with a searched solution; the
// constellation is stored only when the solution depends on it (without the opponents the
// search finds something else).
#ifndef MURAL_AGENT_LEARNING_PLAN_AGENT_H_
#define MURAL_AGENT_LEARNING_PLAN_AGENT_H_

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "agent/learning/matching.h"
#include "agent/learning/search.h"
#include "agent/skills/agenda.h"
#include "agent/skills/skill.h"
#include "plans/model.h"

namespace mural::agent {

enum class Mode { kTraining, kRetrieval, kRL, kSearch };

struct StepOutcome {
  int step = 0;
  bool success = false;
  // Retrieval and RL: the case used (index in the step's casebase), if any.
  std::optional<size_t> used_case;
};

// Why a plan failed, as the agent knows it (the trial adds what only the simulator knows:
// the ball lost to an opponent, the trial's cycle limit).
enum class Failure {
  kNone,
  kRoleNeverBound,        // the first step's precondition timed out with no role matched
  kPreconditionTimeout,   // a role was bound, but a step's precondition did not hold in time
  kNoSearchSolution,      // training and search: no sequence within the search depth
  kPostconditionTimeout,  // the step's actions ran, its postcondition did not hold in time
};

class PlanAgent {
 public:
  struct Options {
    Mode mode = Mode::kTraining;
    double gridunit = 1.5;
    int search_depth = 8;
    double dribble_end_speed = 0;  // m/cycle at each dribble waypoint (DribbleBall)
    uint64_t seed = 1;             // case selection draws
    std::string role;  // when set, the agent plays this role only (else the first that matches)
  };

  PlanAgent(const plans::Plan& plan, Options options);

  // One cycle: this cycle's commands.
  std::vector<protocol::PlayerCommand> Step(const WorldModel& wm);

  bool finished() const { return finished_; }
  bool succeeded() const { return finished_ && success_; }
  const std::string& role() const { return match_ ? match_->role : empty_; }
  const std::vector<StepOutcome>& outcomes() const { return outcomes_; }
  const std::vector<plans::Case>& retained() const { return retained_; }
  // A failed plan's reason and step (the plan's number); the step under way while running.
  Failure failure() const { return failure_; }
  int step_number() const;
  // The cycle the plan finished at (-1 while running).
  int finished_time() const { return finished_time_; }

 private:
  enum class Phase { kPrecondition, kExecute };
  void StartStep(size_t index, int time);
  void Finish(bool success, int time, Failure why = Failure::kNone);
  // Decides the step's actions and puts them on the agenda; with no critical task for the
  // role the agenda stays empty (the default behaviour). False when the step has failed
  // already: training and search found no sequence.
  bool Plan(const Situation& s, double rotation);
  // Plan's steps. Training and search: the searched actions' area regions, re-anchored on
  // the plan's frame (absolute when the postcondition's target region is).
  void AnchorAreas(const plans::Step& step, const Situation& s, double rotation,
                   std::vector<plans::Action>* actions) const;
  // Training: the case the step would retain, from the search's `raw` summary and the
  // anchored `actions`; the constellation only if the solution depends on it.
  plans::Case CaseFor(const plans::Step& step, double rotation, const SearchProblem& problem,
                      const std::string& receiver, const std::vector<plans::Action>& raw,
                      const std::vector<plans::Action>& actions) const;
  // Retrieval and RL: the index of a similar case of this role in the step's casebase,
  // drawn by its record (§3.4.3); nullopt when there is none.
  std::optional<size_t> ChooseCase(const plans::Step& step, const Situation& s,
                                   const SearchProblem& problem);
  // Step's parts. The situation as this cycle's world model gives it, relinked to the
  // matched roles and seen in the plan's frame once that is fixed.
  Situation SituationNow(const WorldModel& wm);
  // Waits for the step's precondition; when it holds, anchors the step, plans it and goes
  // on to execution. Fails the plan when planning fails or the precondition times out.
  void AwaitPrecondition(const plans::Step& step, const Situation& s, int t);
  // The rotation at which the precondition holds (matching roles first if none are yet);
  // while there is none, looks for the teammates or where the awaited one should be.
  std::optional<double> MatchPrecondition(const plans::Step& step, const Situation& s);
  // Fixes the plan's frame at the first match: the anchor's frame turned onto the
  // teammates the precondition places.
  void FixPlanFrame(const plans::Step& step, const Situation& s);
  // Checks the step's postcondition; when it holds or times out, records the outcome and
  // goes on to the next step or finishes the plan.
  void AwaitPostcondition(const plans::Step& step, const Situation& s, int t);
  // The step's critical task as a search problem; for a pass, `receiver` is the role the
  // postcondition gives the ball to.
  std::optional<SearchProblem> ProblemFor(const plans::Step& step, const Situation& s,
                                          double rotation, std::string* receiver) const;
  // The centre of the first region the role's perspective names for another role: where
  // to look while that role is awaited.
  std::optional<Vec2> WatchPoint(const plans::ConditionSet& set, const Situation& s,
                                 double rotation) const;
  void PushActions(const std::vector<plans::Action>& actions, const Situation& s, double rotation);

  const plans::Plan& plan_;
  Options options_;
  size_t step_ = 0;
  Phase phase_ = Phase::kPrecondition;
  int phase_start_ = -1;
  std::optional<Match> match_;
  std::map<std::string, Vec2> last_seen_;  // role -> where its player was last seen
  Vec2 anchor_origin_{0, 0};               // where the current step started, and its frame
  double anchor_frame_ = 0;
  // The role's frame, fixed when the plan is first matched: later steps match (and their
  // rel regions read) in it, not around wherever the player has moved or now faces. The
  // plans' regions describe one constellation (DESIGN §3's worked checks), so the
  // starting frame is the one they agree in.
  std::optional<double> plan_frame_;
  Vec2 plan_origin_{0, 0};
  Agenda agenda_;
  bool finished_ = false, success_ = false;
  Failure failure_ = Failure::kNone;
  int finished_time_ = -1;
  std::vector<StepOutcome> outcomes_;
  std::vector<plans::Case> retained_;
  std::optional<plans::Case> pending_case_;  // retained if the step succeeds
  uint64_t draws_;
  std::string empty_;
};

}  // namespace mural::agent

#endif  // MURAL_AGENT_LEARNING_PLAN_AGENT_H_
