#include "sim/protocol/commands.h"

namespace mural::protocol {

TrainerCommand ChangePlayerType(const std::string& team, int unum, int type) {
  TrainerCommand c;
  c.kind = TrainerCommand::Kind::kChangePlayerType;
  c.team = team;
  c.unum = unum;
  c.player_type = type;
  return c;
}

PlayerCommand Dash(double power, std::optional<double> dir) {
  PlayerCommand c;
  c.kind = PlayerCommand::Kind::kDash;
  c.a = power;
  if (dir) {
    c.b = *dir;
    c.has_b = true;
  }
  return c;
}

PlayerCommand Turn(double moment) {
  PlayerCommand c;
  c.kind = PlayerCommand::Kind::kTurn;
  c.a = moment;
  return c;
}

PlayerCommand TurnNeck(double moment) {
  PlayerCommand c;
  c.kind = PlayerCommand::Kind::kTurnNeck;
  c.a = moment;
  return c;
}

PlayerCommand Kick(double power, double dir) {
  PlayerCommand c;
  c.kind = PlayerCommand::Kind::kKick;
  c.a = power;
  c.b = dir;
  c.has_b = true;
  return c;
}

TrainerCommand MoveBall(double x, double y, std::optional<double> vx, std::optional<double> vy) {
  TrainerCommand c;
  c.kind = TrainerCommand::Kind::kMoveBall;
  c.x = x;
  c.y = y;
  c.vx = vx;
  c.vy = vy;
  return c;
}

TrainerCommand MovePlayer(const std::string& team, int unum, double x, double y,
                          std::optional<double> body_deg, std::optional<double> vx,
                          std::optional<double> vy) {
  TrainerCommand c;
  c.kind = TrainerCommand::Kind::kMovePlayer;
  c.team = team;
  c.unum = unum;
  c.x = x;
  c.y = y;
  c.angle = body_deg;
  c.vx = vx;
  c.vy = vy;
  return c;
}

TrainerCommand ChangeMode(const std::string& mode) {
  TrainerCommand c;
  c.kind = TrainerCommand::Kind::kChangeMode;
  c.text = mode;
  return c;
}

}  // namespace mural::protocol
