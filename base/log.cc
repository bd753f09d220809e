#include "base/log.h"

#include <memory>
#include <utility>
#include <vector>

#include "CLI/CLI.hpp"
#include "base/flags.h"
#include "spdlog/pattern_formatter.h"
#include "spdlog/sinks/stdout_color_sinks.h"

namespace mural::log {
namespace {

using Level = spdlog::level::level_enum;

const std::vector<std::pair<std::string, Level>>& Levels() {
  static const auto* levels = new std::vector<std::pair<std::string, Level>>{
      {"trace", Level::trace}, {"debug", Level::debug}, {"info", Level::info},
      {"warn", Level::warn},   {"error", Level::err},   {"off", Level::off}};
  return *levels;
}

// %* in the pattern: the level as --log-level names it. spdlog's %l prints its compiled-in
// names ("warning"), which an operator could not pass back to the flag.
class LevelFlag final : public spdlog::custom_flag_formatter {
 public:
  void format(const spdlog::details::log_msg& msg, const std::tm&,
              spdlog::memory_buf_t& dest) override {
    const std::string name = LevelName(msg.level);
    dest.append(name.data(), name.data() + name.size());
  }
  std::unique_ptr<custom_flag_formatter> clone() const override {
    return std::make_unique<LevelFlag>();
  }
};

}  // namespace

std::string LevelName(Level level) {
  for (const auto& [name, l] : Levels()) {
    if (l == level) return name;
  }
  return "critical";
}

CLI::Option* AddLevelFlag(CLI::App& app, Level& level) {
  return flags::AddChoice(app, "--log-level", level, Levels(), "LEVEL",
                          "log to stderr what is at least this severe");
}

void Init(const std::string& program, Level level) {
  auto sink = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();  // flushes every line
  auto formatter = std::make_unique<spdlog::pattern_formatter>();
  formatter->add_flag<LevelFlag>('*').set_pattern("%Y-%m-%dT%H:%M:%S.%e%z %n[%P] %^%*%$: %v");
  sink->set_formatter(std::move(formatter));
  auto logger = std::make_shared<spdlog::logger>(program, std::move(sink));
  logger->set_level(level);
  spdlog::set_default_logger(std::move(logger));
}

}  // namespace mural::log
