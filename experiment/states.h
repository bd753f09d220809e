// The typed states of an experiment and of the job that runs it, with the one table of their
// names. Phase and JobState are the proto enums (experiment.proto, cluster.proto), so the
// wire, the driver, the store and the command line share one type each; the short names
// are what people read and what the store and report.json hold.
//
//   for (Phase p : kPhases) std::cout << PhaseName(p);        // train retrieval search rl
//   if (IsTerminal(job.state())) return;                      // done, failed or cancelled
//   std::optional<Phase> p = ParsePhaseName(flag);            // nullopt: not a phase name
#ifndef MURAL_EXPERIMENT_STATES_H_
#define MURAL_EXPERIMENT_STATES_H_

#include <optional>

#include "absl/strings/string_view.h"
#include "mural/v1/cluster.pb.h"
#include "mural/v1/experiment.pb.h"

namespace mural::experiment {

using Phase = ::mural::v1::Phase;
using JobState = ::mural::v1::JobState;

// In the order an experiment runs them (§3.6).
inline constexpr Phase kPhases[] = {Phase::PHASE_TRAIN, Phase::PHASE_RETRIEVAL, Phase::PHASE_SEARCH,
                                    Phase::PHASE_RL};

// "train", "retrieval", "search", "rl" ("unspecified" for PHASE_UNSPECIFIED).
const char* PhaseName(Phase p);
// The phase of such a name; nullopt for any other text, and for "unspecified".
std::optional<Phase> ParsePhaseName(absl::string_view name);

// "submitted", "training", "merging", "application", "done", "failed", "cancelled".
const char* JobStateName(JobState s);
std::optional<JobState> ParseJobStateName(absl::string_view name);
// Done, failed or cancelled: the job will not change again.
bool IsTerminal(JobState s);

}  // namespace mural::experiment

#endif  // MURAL_EXPERIMENT_STATES_H_
