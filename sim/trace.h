// Replays traces recorded from the real Soccer Server (shared/reference/soccer-server-traces)
// on our simulator and reports, per scenario, whether every look state, sense_body and see
// matches, and the first difference when not.
//
//   absl::StatusOr<TraceReport> r = ReplayTraceFile("traces-v15-noise-off.txt");
//   for (const ScenarioResult& s : r->scenarios) std::cout << s.name << (s.ok ? " ok" : ...);
//
// The world is set up as the recording describes: noise off (ball_rand, player_rand and
// kick_rand 0), the trainer allowed (so no referee), three version-15 players connected in
// the recorded order, play_on.
//
// What "matches" means:
// * look and sense_body: the same text.
// * see: the same objects in the same order with the same distances, directions and,
//   where both carry them, the same change, body and head values. The server decides by a
//   random draw (not governed by its noise switches) whether objects in its fuzzy ranges
//   keep their change values (20-40 m) or a player's number (20-40 m) or team (40-60 m);
//   its generator's state cannot be reproduced, so in those ranges presence may differ.
// * p0's command counters (kick, dash, ...) in sense_body are cumulative over the session
//   the scenarios were cut from, and not every command between scenarios is listed; each
//   scenario starts from the recording's counters (changes within a scenario must match).
// * Which cycles carry a see depends on the phase of the server's 37.5 ms visual clock,
//   which the recording does not state; the replay tries each phase on the first scenario
//   and keeps the one that agrees (reported as `visual_phase`).
#ifndef MURAL_SIM_TRACE_H_
#define MURAL_SIM_TRACE_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace mural::sim {

struct ScenarioResult {
  std::string name;
  int cycles = 0;
  int looks = 0, sense_bodies = 0, sees = 0;  // compared
  int see_timing_errors = 0;                  // cycles where exactly one side sent a see
  bool ok = true;
  std::string first_difference;  // "cycle 3 see: ...": empty when ok
};

struct TraceReport {
  std::vector<ScenarioResult> scenarios;
  std::string visual_phase;  // e.g. "window 1, counter 2"
  bool ok() const {
    for (const ScenarioResult& s : scenarios) {
      if (!s.ok) return false;
    }
    return !scenarios.empty();
  }
};

// One recording's text; `name` is what errors call it (a path, or "trace").
struct TraceText {
  std::string name;
  std::string text;
};

// Several recordings may be excerpts of one server session (the shared two are: their
// look times interleave, 2-154 and 264-408 in the first, 156-262 and 410-424 in the
// second). They are replayed as one timeline, ordered by time, so that the state the
// trainer's recover and move leave alone (a neck angle, the view mode) carries from one
// file's scenario into the next file's, as it did on the server; cycles that no file
// records are run idle. Each file keeps its own visual phase (see above). Files whose
// scenarios overlap in time are refused.
absl::StatusOr<TraceReport> ReplayTraceTexts(const std::vector<TraceText>& texts);
absl::StatusOr<TraceReport> ReplayTrace(absl::string_view text);  // named "trace"
// The files are read with ReadSmallFile (base/read_file.h) and its errors.
absl::StatusOr<TraceReport> ReplayTraceFiles(const std::vector<std::string>& paths);
absl::StatusOr<TraceReport> ReplayTraceFile(const std::string& path);

// Compares two see messages under the rules above; empty when they match, else the first
// difference.
std::string CompareSee(absl::string_view ours, absl::string_view theirs);

}  // namespace mural::sim

#endif  // MURAL_SIM_TRACE_H_
