#include "cli/progress.h"

#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "cli/command.h"

namespace mural::cli {
namespace {

using experiment::Phase;
using mural::v1::Job;

// Control bytes (a newline or an escape in a spec's name or a coordinator's reason) as '?':
// they would move the cursor and break the drawing's line count.
std::string Printable(std::string s) {
  for (char& c : s) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
  }
  return s;
}

// "job 3 givengo (Givengo, scale 0.2): application — REASON".
std::string Title(const Job& j) {
  std::string out = j.id() != 0 ? absl::StrCat("job ", j.id(), " ") : "";
  absl::StrAppend(&out, j.name(), " (", j.plan(), ", scale ", j.scale(),
                  "): ", experiment::JobStateName(j.state()));
  // §6.1 item 2: the round the progress is of, while one runs ("...: training, refinement
  // round 2 of 3"; an ended job's line still reads "...: done").
  if (j.refine_round() > 0 && !experiment::IsTerminal(j.state())) {
    absl::StrAppend(&out, ", refinement round ", j.refine_round(), " of ", j.refine_rounds());
  }
  // Where its trials run, when not in-process ("..., trials on soccer-server CMD").
  if (!j.backend().empty() && j.backend() != "in-process") {
    absl::StrAppend(&out, ", trials on ", Printable(j.backend()));
  }
  if (!j.reason().empty()) absl::StrAppend(&out, " — ", j.reason());
  return out;
}

// Workers (a cluster's job), trials/s and ETA: "2 workers, 812 trials/s, ETA 1m05s".
std::string Pace(const Job& j) {
  std::vector<std::string> parts;
  if (j.id() != 0) parts.push_back(absl::StrCat(j.active_workers(), " workers"));
  if (j.trials_per_second() > 0) {
    parts.push_back(absl::StrFormat("%.0f trials/s", j.trials_per_second()));
  }
  if (j.eta_seconds() > 0) parts.push_back("ETA " + FormatDuration(j.eta_seconds()));
  return absl::StrJoin(parts, ", ");
}

// The running success rate per opponent count of one phase: "1:0.82 2:0.61" (counts with
// trials done only).
std::string RatesOf(const Job& j, Phase phase) {
  std::vector<std::string> parts;
  for (const Job::CountProgress& c : j.counts()) {
    if (c.phase() != phase || c.done() == 0) continue;
    parts.push_back(
        absl::StrFormat("%d:%.2f", c.opponents(), static_cast<double>(c.successes()) / c.done()));
  }
  return absl::StrJoin(parts, " ");
}

// The application phases' rates: "retrieval 1:0.61; search 1:0.40; rl 1:0.55".
std::string ApplicationRates(const Job& j) {
  std::vector<std::string> parts;
  for (const Phase phase : {Phase::PHASE_RETRIEVAL, Phase::PHASE_SEARCH, Phase::PHASE_RL}) {
    const std::string rates = RatesOf(j, phase);
    if (!rates.empty()) parts.push_back(absl::StrCat(experiment::PhaseName(phase), " ", rates));
  }
  return absl::StrJoin(parts, "; ");
}

// The plain line of the job: JobLine, pace and the application rates.
std::string Summary(const Job& j) {
  std::string out = JobLine(j);
  for (const std::string& part : {Pace(j), ApplicationRates(j)}) {
    if (!part.empty()) absl::StrAppend(&out, "; ", part);
  }
  return Printable(std::move(out));
}

std::string Percent(const Job::PhaseProgress& p) {
  if (p.total() <= 0) return "-";
  return absl::StrCat(static_cast<int64_t>(p.done()) * 100 / p.total(), "%");
}

bool Complete(const Job::PhaseProgress& p) { return p.total() > 0 && p.done() >= p.total(); }

// [█████▌    ] or [#####.....]: `cells` cells between brackets.
std::string Bar(const Job::PhaseProgress& p, int cells, bool unicode) {
  static constexpr const char* kEighths[] = {"", "▏", "▎", "▍", "▌", "▋", "▊", "▉"};
  const int64_t done = std::max(0, p.done());
  std::string out = "[";
  if (unicode) {
    const int64_t eighths =
        p.total() > 0 ? std::min<int64_t>(done * cells * 8 / p.total(), cells * 8) : 0;
    int used = static_cast<int>(eighths / 8);
    for (int i = 0; i < used; ++i) out += "█";
    if (eighths % 8 != 0) {
      out += kEighths[eighths % 8];
      ++used;
    }
    out.append(cells - used, ' ');
  } else {
    const int filled =
        p.total() > 0 ? static_cast<int>(std::min<int64_t>(done * cells / p.total(), cells)) : 0;
    out.append(filled, '#');
    out.append(cells - filled, '.');
  }
  out += "]";
  return out;
}

std::string StripTrailingSpaces(std::string s) {
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

int Digits(int n) { return static_cast<int>(absl::StrCat(std::max(0, n)).size()); }

// Cursor up N lines (CUU), erase to the end of the line (EL), erase below (ED).
std::string Up(int n) { return absl::StrCat("\033[", n, "A"); }
constexpr char kEraseLineEnd[] = "\033[K";
constexpr char kEraseBelow[] = "\033[J";

}  // namespace

ProgressMode ModeFor(bool is_terminal, bool json, const Getenv& env) {
  if (json) return ProgressMode::kJson;
  if (!is_terminal) return ProgressMode::kLines;
  const char* no_color = env("NO_COLOR");
  if (no_color != nullptr && *no_color != '\0') return ProgressMode::kLines;
  const char* term = env("TERM");
  if (term == nullptr || *term == '\0' || std::string_view(term) == "dumb") {
    return ProgressMode::kLines;
  }
  return ProgressMode::kBars;
}

bool Utf8Locale(const Getenv& env) {
  for (const char* name : {"LC_ALL", "LC_CTYPE", "LANG"}) {
    const char* value = env(name);
    if (value == nullptr || *value == '\0') continue;
    const std::string v = absl::AsciiStrToLower(value);
    return absl::StrContains(v, "utf-8") || absl::StrContains(v, "utf8");
  }
  return false;
}

int TerminalColumns(int fd, const Getenv& env) {
  winsize ws{};
  if (::ioctl(fd, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0) return ws.ws_col;
  int columns = 0;
  const char* text = env("COLUMNS");
  if (text != nullptr && absl::SimpleAtoi(text, &columns) && columns > 0) return columns;
  return 80;
}

ProgressOptions OptionsForStream(int fd, bool json, const Getenv& env) {
  ProgressOptions o;
  o.mode = ModeFor(::isatty(fd) == 1, json, env);
  o.unicode = Utf8Locale(env);
  o.columns = [fd, env] { return TerminalColumns(fd, env); };
  return o;
}

ProgressRenderer::ProgressRenderer(ProgressOptions options)
    : options_(std::move(options)), clock_(options_.clock ? options_.clock : Clock::Real()) {}

void ProgressRenderer::Observe(const Job& job, absl::Time now) {
  for (const Job::PhaseProgress& p : job.progress()) {
    auto [it, fresh] = phases_.try_emplace(p.phase());
    PhaseSeen& s = it->second;
    if (fresh) {
      s.since = now;
      s.done_since = p.done();
    } else if (!s.moving) {
      // Measured from the last sight of it standing still: a phase listed before its
      // trials start (a local run lists all four) is not timed from the job's start.
      if (p.done() != s.done_since) {
        s.moving = true;
      } else {
        s.since = now;
      }
    }
  }
}

std::optional<double> ProgressRenderer::RateOf(const Job::PhaseProgress& p, absl::Time now) const {
  auto it = phases_.find(p.phase());
  if (it == phases_.end() || !it->second.moving) return std::nullopt;
  const double secs = absl::ToDoubleSeconds(now - it->second.since);
  if (secs <= 0) return std::nullopt;
  return (p.done() - it->second.done_since) / secs;
}

std::string ProgressRenderer::Update(const Job& job) {
  const absl::Time now = clock_->Now();
  Observe(job, now);
  job_ = job;
  switch (options_.mode) {
    case ProgressMode::kJson: {
      absl::StatusOr<std::string> json = MessageJson(job, /*multiline=*/false);
      // A Job holds no Any, the one thing protobuf's JSON printer can fail on.
      return json.ok() ? *json + "\n" : "";
    }
    case ProgressMode::kBars:
      if (!state_shown_ || *state_shown_ != job.state() ||
          now - drawn_at_ >= options_.redraw_interval) {
        return Draw(now);
      }
      stale_ = true;
      return "";
    case ProgressMode::kLines:
      return Lines(now, experiment::IsTerminal(job.state()));
  }
  return "";
}

std::string ProgressRenderer::Finish() {
  if (!job_) return "";
  const absl::Time now = clock_->Now();
  switch (options_.mode) {
    case ProgressMode::kJson:
      return "";
    case ProgressMode::kBars:
      return stale_ ? Draw(now) : "";
    case ProgressMode::kLines:
      return Lines(now, /*force=*/true);
  }
  return "";
}

std::string ProgressRenderer::Draw(absl::Time now) {
  const Job& job = *job_;
  const int columns = options_.columns ? options_.columns() : 80;
  const int width = std::max(1, columns - 1);  // a full line would wrap on some terminals
  std::vector<std::string> lines;
  std::string header = Title(job);
  if (const std::string pace = Pace(job); !pace.empty()) absl::StrAppend(&header, "; ", pace);
  lines.push_back(Printable(std::move(header)));
  int digits = 1;  // done/total in one column
  for (const Job::PhaseProgress& p : job.progress()) digits = std::max(digits, Digits(p.total()));
  // The bar takes what the rest of the line leaves, from 10 to 30 cells: the fixed fields
  // and the rates of every opponent count ("1:0.82" and a space each), so the bar's width
  // does not change as rates appear.
  std::map<Phase, int> per_phase;
  int counts = job.opponent_counts_size();
  for (const Job::CountProgress& c : job.counts())
    counts = std::max(counts, ++per_phase[c.phase()]);
  const int fixed = 49 + 2 * digits;
  const int rates = counts > 0 ? 2 + 7 * counts - 1 : 0;
  const int cells = std::clamp(width - fixed - rates, 10, 30);
  for (const Job::PhaseProgress& p : job.progress()) {
    const std::optional<double> rate = RateOf(p, now);
    std::string pace, eta;
    if (Complete(p)) {
      eta = "done";
    } else if (rate && *rate > 0) {
      pace = absl::StrFormat("%.0f trials/s", *rate);
      eta = "ETA " + FormatDuration((p.total() - p.done()) / *rate);
    }
    lines.push_back(StripTrailingSpaces(
        absl::StrFormat("  %-9s %s %*d/%-*d %4s  %15s  %-9s  %s", experiment::PhaseName(p.phase()),
                        Bar(p, cells, options_.unicode), digits, p.done(), digits, p.total(),
                        Percent(p), pace, eta, RatesOf(job, p.phase()))));
  }
  std::string out = drawn_ > 0 ? Up(drawn_) : "";
  for (const std::string& line : lines) {
    absl::StrAppend(&out, CutToColumns(line, width), kEraseLineEnd, "\n");
  }
  if (static_cast<int>(lines.size()) < drawn_) out += kEraseBelow;
  drawn_ = static_cast<int>(lines.size());
  drawn_at_ = now;
  stale_ = false;
  state_shown_ = job.state();
  return out;
}

std::string ProgressRenderer::Lines(absl::Time now, bool force) {
  const Job& job = *job_;
  std::string out;
  for (const Job::PhaseProgress& p : job.progress()) {
    PhaseSeen& s = phases_[p.phase()];
    if (p.done() == s.printed || (s.printed < 0 && p.done() == 0)) continue;
    const bool due =
        force || Complete(p) || s.printed < 0 || now - s.printed_at >= options_.line_interval;
    if (!due) continue;
    std::vector<std::string> parts = {absl::StrFormat(
        "%s %d/%d %s", experiment::PhaseName(p.phase()), p.done(), p.total(), Percent(p))};
    const std::optional<double> rate = RateOf(p, now);
    if (!Complete(p) && rate && *rate > 0) {
      parts.push_back(absl::StrFormat("%.0f trials/s", *rate));
      parts.push_back("ETA " + FormatDuration((p.total() - p.done()) / *rate));
    }
    if (const std::string rates = RatesOf(job, p.phase()); !rates.empty()) {
      parts.push_back("success " + rates);
    }
    absl::StrAppend(&out, absl::StrJoin(parts, ", "), "\n");
    s.printed = p.done();
    s.printed_at = now;
  }
  if (!state_shown_ || *state_shown_ != job.state()) {
    absl::StrAppend(&out, Summary(job), "\n");
    state_shown_ = job.state();
  }
  return out;
}

std::string JobLine(const Job& j) {
  std::string out = Title(j);
  for (const Job::PhaseProgress& p : j.progress()) {
    absl::StrAppend(&out, "; ", experiment::PhaseName(p.phase()), " ", p.done(), "/", p.total());
  }
  return out;
}

std::string FormatDuration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--";
  const int64_t s = std::llround(std::min(seconds, 1e12));
  if (s < 60) return absl::StrCat(s, "s");
  if (s < 3600) return absl::StrFormat("%dm%02ds", s / 60, s % 60);
  return absl::StrFormat("%dh%02dm", s / 3600, s % 3600 / 60);
}

std::string CutToColumns(std::string_view line, int columns) {
  int seen = 0;
  for (size_t i = 0; i < line.size(); ++i) {
    const bool starts = (static_cast<unsigned char>(line[i]) & 0xC0) != 0x80;
    if (starts && ++seen > columns) return std::string(line.substr(0, i));
  }
  return std::string(line);
}

}  // namespace mural::cli
