// Joins an agent to our simulator in the same thread: the agent's ServerConnection backed
// by a sim::World, with no text and no sockets. This is what trials use.
#ifndef MURAL_ARENA_IN_PROCESS_CONNECTION_H_
#define MURAL_ARENA_IN_PROCESS_CONNECTION_H_

#include <memory>

#include "agent/connection.h"
#include "sim/world.h"

namespace mural::arena {

// A player of `world` (from World::Connect). The world is borrowed and must outlive the
// connection; the trial runner steps it between the agents' Send and Receive.
std::unique_ptr<agent::ServerConnection> ConnectInProcess(sim::World* world, int player_id);

}  // namespace mural::arena

#endif  // MURAL_ARENA_IN_PROCESS_CONNECTION_H_
