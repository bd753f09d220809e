// A job's progress in the terminal: `mural job watch` on stdout and `mural run` on stderr.
// The renderer takes the job's state (a mural.v1.Job: trials done per phase, per phase and
// opponent count with successes, trials/s, ETA, state) at each change and returns the text
// to write, in one of three modes:
//
//   * kBars (a terminal): a header line and one line per phase — a bar, done/total, percent,
//     the phase's trials/s and ETA, the running success rate per opponent count
//     ("1:0.82 2:0.61") — redrawn in place: the cursor goes back up over the last drawing
//     and each line is rewritten and erased to its end (never cleared first, so nothing
//     flickers). Lines are cut to one column less than the terminal's width, never wrapped.
//   * kLines (not a terminal, NO_COLOR, TERM=dumb): plain lines without escape codes: a
//     phase's line when it moved, at most one per phase per second (and its last), and the
//     job's line at each change of state, the final one last.
//   * kJson (`--json`): the Job in protobuf's JSON mapping, one line per update.
//
//   ProgressRenderer progress(OptionsForStream(STDOUT_FILENO, /*json=*/false));
//   while (reader->Read(&job)) std::cout << progress.Update(job) << std::flush;
//   std::cout << progress.Finish();
//
// A phase's trials/s is the renderer's own: its trials done since it was first seen moving,
// over the time since (on the injected clock); the header's are the job's. Not thread-safe:
// one caller at a time.
#ifndef MURAL_CLI_PROGRESS_H_
#define MURAL_CLI_PROGRESS_H_

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>

#include "absl/time/time.h"
#include "base/clock.h"
#include "experiment/states.h"
#include "mural/v1/cluster.pb.h"

namespace mural::cli {

enum class ProgressMode { kBars, kLines, kJson };

// The environment, as std::getenv reads it (injected so the tests need not change theirs).
using Getenv = std::function<const char*(const char*)>;

// kJson when asked; else kBars only on a terminal that takes ANSI codes: NO_COLOR set to
// anything but "" (no-color.org) or TERM unset, empty or "dumb" gives kLines.
ProgressMode ModeFor(bool is_terminal, bool json, const Getenv& env);
// Whether the locale's characters are UTF-8 (LC_ALL, else LC_CTYPE, else LANG names
// UTF-8), so the bars may use block characters. Read from the environment rather than
// setlocale, which would change how every number of the program is printed.
bool Utf8Locale(const Getenv& env);
// The terminal's columns: TIOCGWINSZ on `fd`, else $COLUMNS (a positive integer), else 80.
int TerminalColumns(int fd, const Getenv& env);

struct ProgressOptions {
  ProgressMode mode = ProgressMode::kLines;
  // kBars: the terminal's columns, asked at every drawing (the terminal may be resized).
  // Default: always 80.
  std::function<int()> columns;
  // kBars: bars of block characters (eighths of a cell); false: '#' and '.', for a locale
  // that is not UTF-8.
  bool unicode = false;
  // kBars: at most one drawing per interval, but always on a change of state and at
  // Finish. `mural run` reports every trial; a terminal need not show each.
  absl::Duration redraw_interval = absl::Milliseconds(100);
  // kLines: at most one line per phase per interval, but always a phase's last.
  absl::Duration line_interval = absl::Seconds(1);
  // Reads the time for the rates and the limits; not owned. Default: Clock::Real().
  Clock* clock = nullptr;
};

// The options for progress written to `fd`: its mode (ModeFor on isatty), its columns
// (TerminalColumns at every drawing) and Utf8Locale, from `env`.
ProgressOptions OptionsForStream(int fd, bool json, const Getenv& env = std::getenv);

class ProgressRenderer {
 public:
  explicit ProgressRenderer(ProgressOptions options);

  // The text to write for `job`'s state now; empty when nothing is due (rate limits, no
  // change). Call at every change, in order.
  std::string Update(const mural::v1::Job& job);
  // The text to write at the end: the last state whatever the limits (the last drawing, the
  // phase lines not yet printed); empty when it was written already.
  std::string Finish();

 private:
  // What the renderer saw of one phase: where its rate is measured from, what it printed.
  struct PhaseSeen {
    absl::Time since;       // the last time it was seen not moving, then fixed
    int done_since = 0;     // its trials done then
    bool moving = false;    // seen to advance since first seen
    int printed = -1;       // kLines: trials done in its last line (-1: none yet)
    absl::Time printed_at;  // kLines: that line's time
  };

  void Observe(const mural::v1::Job& job, absl::Time now);
  std::optional<double> RateOf(const mural::v1::Job::PhaseProgress& p, absl::Time now) const;
  std::string Draw(absl::Time now);
  std::string Lines(absl::Time now, bool force);

  const ProgressOptions options_;
  Clock* const clock_;
  std::optional<mural::v1::Job> job_;  // the last update
  std::map<experiment::Phase, PhaseSeen> phases_;
  int drawn_ = 0;                                    // kBars: lines of the last drawing
  bool stale_ = false;                               // kBars: an update not drawn yet
  absl::Time drawn_at_;                              // kBars: the last drawing's time
  std::optional<experiment::JobState> state_shown_;  // the state last drawn or printed
};

// "job 3 givengo (Givengo, scale 0.2): application — REASON; train 50/50; retrieval 3/50"
// (a local run, id 0, has no "job ID "): `mural job list`, `status` and the plain lines.
std::string JobLine(const mural::v1::Job& job);

// A duration as people read it: "12s", "4m05s", "1h02m" (rounded to the second; hours keep
// their minutes only); "--" for a negative or non-finite one.
std::string FormatDuration(double seconds);

// `line` cut to at most `columns` characters (UTF-8 code points, each taken as one column).
std::string CutToColumns(std::string_view line, int columns);

}  // namespace mural::cli

#endif  // MURAL_CLI_PROGRESS_H_
