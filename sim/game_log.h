// Game logs in the Soccer Server's text monitor-log format, rcg version 5 ("ULG5"), which
// rcssmonitor, rcsslogplayer and soccerwindow2 replay.
//
//   MURAL_ASSIGN_OR_RETURN(std::unique_ptr<GameLogWriter> log,
//                          GameLogWriter::Open("game.rcg", params));
//   for (...) { world.Step(); MURAL_RETURN_IF_ERROR(log->Append(world)); }
//   MURAL_RETURN_IF_ERROR(log->Close());
//
// A file is one line per record, as rcssserver 19's logger writes game_log_version 5:
//
//   ULG5
//   (server_param (audio_cut_dist 50)(auto_mode 0)...)   the server's names, alphabetical
//   (player_param (allow_mult_default_type 1)...)        its 29 player parameters
//   (player_type (id 0)(player_speed_max 1.05)...)       its 30 fields, the default type
//   (playmode 1 play_on)                                 when the play mode changes
//   (team 1 Left Right 0 0)                              when a name or the score changes
//   (show 1 ((b) X Y VX VY) ((l 1) 0 0x9 X Y VX VY BODY NECK (v h 90) (s STAMINA EFFORT
//       RECOVERY CAPACITY) (c KICK DASH TURN CATCH MOVE TURN_NECK CHANGE_VIEW SAY TACKLE
//       POINTTO ATTENTIONTO)) ... ((r 11) ...))         every cycle from kick-off on
//   (msg 20 1 "(result 202612171030 Left_0-vs-Right_0)")    at Close
//
// A show holds all 22 player slots, left 1..11 then right 1..11; a slot no client holds is
// written as the server writes its disabled players (state 0, at (-+3 unum, -37)). Numbers
// as the server's monitor serializer v4 prints them: positions and velocities rounded to
// 0.0001, angles in degrees to 0.001, the rest raw, every number like a default C++ stream
// (%g); the state in hex. Player state bits are the server's: 0x1 stand (connected), 0x8
// goalie, 0x400 collided with the ball, 0x800 collided with a player.
//
// What World does not model is written as the server's default: one player type (World
// has no heterogeneous players, so player_types 1), the kick-fault, catch and tackle
// flags, the tackle, pointto and attentionto counters (0) and the arm and focus fields
// (omitted, as for a player not pointing or attending). View widths are 45/90/180 degrees
// (our players are not in synch_see mode).
//
// Output depends only on the parameters, the options and the world states appended: the
// same run gives the same bytes. Not thread-safe.
#ifndef MURAL_SIM_GAME_LOG_H_
#define MURAL_SIM_GAME_LOG_H_

#include <cstdint>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "sim/params.h"
#include "sim/world.h"

namespace mural::sim {

class GameLogWriter {
 public:
  struct Options {
    // player_param's random_seed: the server's seed.
    uint64_t random_seed = 0;
    // The server's player types, one player_type line each (World::player_types); empty:
    // the default type alone.
    std::vector<PlayerType> player_types = {};
    // When the game started, for the result line's stamp ("%Y%m%d%H%M" in `zone`): the
    // server passes the wall clock and local time; tests a fixed time, for fixed bytes.
    absl::Time start = absl::UnixEpoch();
    absl::TimeZone zone = absl::UTCTimeZone();
  };

  // Creates (or truncates) `path` and writes the header and parameter lines.
  static absl::StatusOr<std::unique_ptr<GameLogWriter>> Open(const std::string& path,
                                                             const ServerParams& params,
                                                             const Options& options);
  static absl::StatusOr<std::unique_ptr<GameLogWriter>> Open(const std::string& path,
                                                             const ServerParams& params) {
    return Open(path, params, Options());
  }

  GameLogWriter(const GameLogWriter&) = delete;
  GameLogWriter& operator=(const GameLogWriter&) = delete;
  ~GameLogWriter();  // closes the file if still open; an error then is lost

  // Writes the world's current cycle as the server's logger does after each step: nothing
  // before kick-off, time_over once; else a playmode line if the play mode differs from the
  // last one written (always on the first), a team line if a team name or the score
  // changed (none while there is no name and no goal), then the show line. Call once per
  // cycle, after World::Step.
  absl::Status Append(const World& world);

  // Writes the result line, flushes and closes. Append afterwards is an error; Close again
  // is a no-op.
  absl::Status Close();

  const std::string& path() const { return path_; }
  int shows_written() const { return shows_written_; }

 private:
  GameLogWriter(std::string path, Options options)
      : path_(std::move(path)), options_(std::move(options)) {}
  absl::Status Write(const std::string& text);

  std::string path_;
  const Options options_;
  std::ofstream out_;
  bool closed_ = false;
  bool wrote_play_mode_ = false;
  PlayMode last_play_mode_ = PlayMode::kBeforeKickOff;
  std::string last_left_, last_right_;  // team names last written; "" = none yet
  int last_score_left_ = 0, last_score_right_ = 0;
  int last_time_ = 0;  // of the last show
  int shows_written_ = 0;
};

// Whether `name` is one of rcssserver 19's server parameters (the names its logs carry).
bool IsRcssServerParam(absl::string_view name);

// The record lines GameLogWriter writes, without the trailing newline; for tests and tools.
std::string FormatServerParamLine(const ServerParams& params);
std::string FormatPlayerParamLine(uint64_t random_seed, int player_types = 1);
std::string FormatPlayerTypeLine(const ServerParams& params);  // the default type, id 0
std::string FormatPlayerTypeLine(const ServerParams& params, const PlayerType& type);
std::string FormatPlayModeLine(int time, PlayMode mode);
std::string FormatTeamLine(int time, const std::string& left, const std::string& right,
                           int score_left, int score_right);
std::string FormatShowLine(const World& world);
// (msg T 1 "(result STAMP LEFT_SCORE-vs-RIGHT_SCORE)"), a side without a team "null".
std::string FormatResultLine(int time, absl::Time start, absl::TimeZone zone,
                             const std::string& left, const std::string& right, int score_left,
                             int score_right);

}  // namespace mural::sim

#endif  // MURAL_SIM_GAME_LOG_H_
