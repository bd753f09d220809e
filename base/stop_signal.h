// How a daemon learns it should stop: SIGINT and SIGTERM set one process-wide flag that its
// loops poll. Install the handlers before printing the line that says the daemon is ready:
// a supervisor (a test, `mural cluster up`, Kubernetes) may send SIGTERM the moment it reads
// that line, and it must get a clean stop, not the default death.
//
//   mural::InstallStopSignals();
//   std::cout << "listening on ..." << std::endl;
//   while (!mural::StopRequested()) Serve();
#ifndef MURAL_BASE_STOP_SIGNAL_H_
#define MURAL_BASE_STOP_SIGNAL_H_

#include <atomic>

namespace mural {

// SIGINT and SIGTERM set StopFlag() (the handler only stores to a lock-free atomic).
void InstallStopSignals();
// The flag itself: for code that takes one (sim::UdpServer::Run), and for a daemon that
// decides by itself to stop (a worker refused for good).
std::atomic<bool>& StopFlag();
inline bool StopRequested() { return StopFlag().load(); }

}  // namespace mural

#endif  // MURAL_BASE_STOP_SIGNAL_H_
