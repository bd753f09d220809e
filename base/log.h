// The logs of the long-running programs (mural-coordinator, mural-worker, `mural cluster up`,
// `mural sim serve`): spdlog's default logger, set up once by the program, writing one line
// per event to stderr with when, who and how bad:
//
//   2025-03-01T14:02:07.118+01:00 mural-worker[4242] warn: task 12884901889: lease lost
//
// The time is local with its UTC offset (logs of several machines compare), the PID tells
// apart the workers sharing one terminal under `mural cluster up`, and the level names are
// the --log-level flag's. Colors only on a terminal.
//
//   spdlog::level::level_enum level = spdlog::level::info;
//   mural::log::AddLevelFlag(app, level);
//   if (std::optional<int> code = mural::flags::Parse(app, argc, argv)) return *code;
//   mural::log::Init("mural-worker", level);
//   spdlog::info("registered as {}", id);
//
// Library code (worker/client.cc, coordinator/) includes this header, logs with spdlog's
// free functions and never sets the logger up: the program decides where its lines go. The
// header also teaches fmt absl::string_view (a Status's message), which Debian's Abseil
// does not make a std::string_view.
//
// Lines that supervisors and tests read (a daemon's ready line "listening on ...") are not
// logs: they stay on stdout, whatever the level.
#ifndef MURAL_BASE_LOG_H_
#define MURAL_BASE_LOG_H_

#include <string>

#include "absl/strings/string_view.h"
#include "spdlog/spdlog.h"

namespace CLI {
class App;
class Option;
}  // namespace CLI

#ifndef ABSL_USES_STD_STRING_VIEW
template <>
struct fmt::formatter<absl::string_view> : fmt::formatter<fmt::string_view> {
  template <typename Context>
  auto format(absl::string_view s, Context& ctx) const {
    return fmt::formatter<fmt::string_view>::format(fmt::string_view(s.data(), s.size()), ctx);
  }
};
#endif

namespace mural::log {

// trace, debug, info, warn, error, off: the levels --log-level takes. (spdlog's own names
// say "warning"; spdlog's "critical" is unused here and named "critical".)
std::string LevelName(spdlog::level::level_enum level);

// --log-level LEVEL:{trace,debug,info,warn,error,off}, into `level`, whose value when added
// is the default shown in the help. Any other word is a usage error that lists the six.
CLI::Option* AddLevelFlag(CLI::App& app, spdlog::level::level_enum& level);

// Makes spdlog's default logger write `program`'s lines to stderr at `level` and above,
// each flushed as written (a crash loses nothing said before it). Call it once, after the
// flags are read and before any thread that logs starts.
void Init(const std::string& program, spdlog::level::level_enum level);

}  // namespace mural::log

#endif  // MURAL_BASE_LOG_H_
