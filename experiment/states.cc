#include "experiment/states.h"

#include <utility>

namespace mural::experiment {
namespace {

// The one table of names, per enum (the proto's own names, PHASE_TRAIN and so on, are for
// code; these are for people, the store and the reports).
constexpr std::pair<Phase, const char*> kPhaseNames[] = {
    {Phase::PHASE_TRAIN, "train"},
    {Phase::PHASE_RETRIEVAL, "retrieval"},
    {Phase::PHASE_SEARCH, "search"},
    {Phase::PHASE_RL, "rl"},
};
constexpr std::pair<JobState, const char*> kJobStateNames[] = {
    {JobState::JOB_STATE_SUBMITTED, "submitted"}, {JobState::JOB_STATE_TRAINING, "training"},
    {JobState::JOB_STATE_MERGING, "merging"},     {JobState::JOB_STATE_APPLICATION, "application"},
    {JobState::JOB_STATE_DONE, "done"},           {JobState::JOB_STATE_FAILED, "failed"},
    {JobState::JOB_STATE_CANCELLED, "cancelled"},
};

template <typename Enum, size_t N>
const char* NameIn(const std::pair<Enum, const char*> (&table)[N], Enum value) {
  for (const auto& [v, name] : table) {
    if (v == value) return name;
  }
  return "unspecified";
}

template <typename Enum, size_t N>
std::optional<Enum> ValueIn(const std::pair<Enum, const char*> (&table)[N],
                            absl::string_view name) {
  for (const auto& [v, n] : table) {
    if (name == n) return v;
  }
  return std::nullopt;
}

}  // namespace

const char* PhaseName(Phase p) { return NameIn(kPhaseNames, p); }
std::optional<Phase> ParsePhaseName(absl::string_view name) { return ValueIn(kPhaseNames, name); }
const char* JobStateName(JobState s) { return NameIn(kJobStateNames, s); }
std::optional<JobState> ParseJobStateName(absl::string_view name) {
  return ValueIn(kJobStateNames, name);
}

bool IsTerminal(JobState s) {
  return s == JobState::JOB_STATE_DONE || s == JobState::JOB_STATE_FAILED ||
         s == JobState::JOB_STATE_CANCELLED;
}

}  // namespace mural::experiment
