// Game logs in the Soccer Server's text monitor-log format, rcg version 5 ("ULG5"), which
// rcssmonitor, rcsslogplayer and soccerwindow2 replay.
//
//   MURAL_ASSIGN_OR_RETURN(std::unique_ptr<GameLogWriter> log,
//                          GameLogWriter::Open("game.rcg", params));
//   for (...) { world.Step(); MURAL_RETURN_IF_ERROR(log->Append(world)); }
//   MURAL_RETURN_IF_ERROR(log->Close());
//
// A file is one line per record:
//
//   ULG5
//   (server_param (audio_cut_dist 50)(back_dash_rate 0.7)...)    every ServerParams name
//   (player_param (player_types 1))
//   (player_type (id 0)(player_speed_max 1.05)...(kick_power_rate 0.027))
//   (playmode 1 play_on)                                       when the play mode changes
//   (team 1 Left Right 0 0)                                    when names or score change
//   (show 1 ((b) X Y VX VY) ((l 1) 0 0x9 X Y VX VY BODY NECK (v h 90) (s STAMINA EFFORT
//       RECOVERY CAPACITY) (c KICK DASH TURN CATCH MOVE TURN_NECK CHANGE_VIEW SAY TACKLE
//       POINTTO ATTENTIONTO)) ((r 1) ...))                     one per Append, on one line
//
// as rcssserver's logger writes it for game_log_version 5 (monitor serializer v4:
// positions and velocities rounded to 0.0001, angles in degrees rounded to 0.001, the
// rest raw; every number printed like a default C++ stream, i.e. %g; the state in hex).
// Player state bits are the server's: 0x1 stand (connected), 0x8 goalie, 0x400 collided
// with the ball, 0x800 collided with a player.
//
// What World does not expose is written as a constant: the score (always 0 0), the kick
// flags 0x2/0x4 (World clears its kick flag at the end of Step), the tackle, pointto and
// attentionto counters (0), the player type (0, the default type) and the arm and focus
// fields (omitted, as for a player not pointing or attending).
//
// Output depends only on the parameters and the world states appended: the same run gives
// the same bytes. Not thread-safe.
#ifndef MURAL_SIM_GAME_LOG_H_
#define MURAL_SIM_GAME_LOG_H_

#include <fstream>
#include <memory>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "sim/params.h"
#include "sim/world.h"

namespace mural::sim {

class GameLogWriter {
 public:
  // Creates (or truncates) `path` and writes the header and parameter lines.
  static absl::StatusOr<std::unique_ptr<GameLogWriter>> Open(const std::string& path,
                                                             const ServerParams& params);

  GameLogWriter(const GameLogWriter&) = delete;
  GameLogWriter& operator=(const GameLogWriter&) = delete;
  ~GameLogWriter();  // closes the file if still open; an error then is lost

  // Writes the world's current cycle: a playmode line if the play mode differs from the
  // last one written (always on the first call), a team line if the team names differ
  // (none while no player is connected, as the server), then the show line. Call once per
  // cycle, after World::Step. The server itself logs nothing before kick-off; which cycles
  // to append is the caller's choice.
  absl::Status Append(const World& world);

  // Flushes and closes. Append afterwards is an error; Close again is a no-op.
  absl::Status Close();

  const std::string& path() const { return path_; }
  int shows_written() const { return shows_written_; }

 private:
  explicit GameLogWriter(std::string path) : path_(std::move(path)) {}
  absl::Status Write(const std::string& text);

  std::string path_;
  std::ofstream out_;
  bool closed_ = false;
  bool wrote_play_mode_ = false;
  PlayMode last_play_mode_ = PlayMode::kBeforeKickOff;
  std::string last_left_, last_right_;  // team names last written; "" = none yet
  int shows_written_ = 0;
};

// The record lines GameLogWriter writes, without the trailing newline; for tests and tools.
std::string FormatServerParamLine(const ServerParams& params);
std::string FormatPlayerParamLine();
std::string FormatPlayerTypeLine(const ServerParams& params);
std::string FormatPlayModeLine(int time, PlayMode mode);
std::string FormatTeamLine(int time, const std::string& left, const std::string& right,
                           int score_left, int score_right);
std::string FormatShowLine(const World& world);

}  // namespace mural::sim

#endif  // MURAL_SIM_GAME_LOG_H_
