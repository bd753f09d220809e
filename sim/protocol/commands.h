// Constructors of the commands players and trainers send, for the simulator's tests and
// tools and for clients (the trainer client sends what these build, in the codec's text).
#ifndef MURAL_SIM_PROTOCOL_COMMANDS_H_
#define MURAL_SIM_PROTOCOL_COMMANDS_H_

#include <optional>
#include <string>

#include "sim/protocol/messages.h"

namespace mural::protocol {

// Convenience constructors for commands, used by tests, tools, agents and the trainer client.
PlayerCommand Dash(double power, std::optional<double> dir = std::nullopt);
PlayerCommand Turn(double moment);
PlayerCommand TurnNeck(double moment);
PlayerCommand Kick(double power, double dir);
TrainerCommand MoveBall(double x, double y, std::optional<double> vx = std::nullopt,
                        std::optional<double> vy = std::nullopt);
TrainerCommand MovePlayer(const std::string& team, int unum, double x, double y,
                          std::optional<double> body_deg = std::nullopt,
                          std::optional<double> vx = std::nullopt,
                          std::optional<double> vy = std::nullopt);
TrainerCommand ChangeMode(const std::string& mode);
TrainerCommand ChangePlayerType(const std::string& team, int unum, int type);

}  // namespace mural::protocol

#endif  // MURAL_SIM_PROTOCOL_COMMANDS_H_
