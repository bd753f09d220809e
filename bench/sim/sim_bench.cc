// Simulator throughput.
//
//   build/release/bench/sim/sim_bench
//
// * BM_InProcess/N: one core, N players (half per team) with every sensor on (sense_body
//   every cycle, see on schedule, built as structs), each player dashing and turning.
//   Aim (issue 3): >= 20,000 cycles/s with 8 players.
// * BM_InProcessText/N: the same, also formatting every message as protocol text.
// * BM_UdpSynch/8: the UDP server in synch mode on loopback with 8 client sockets that
//   answer each (think) with a command and (done): cycles/s end to end.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include "benchmark/benchmark.h"
#include "sim/protocol/codec.h"
#include "sim/udp_server.h"
#include "sim/world.h"

namespace mural::sim {
namespace {

World MakeWorld(int players, std::vector<int>* ids) {
  ServerParams params;
  World world(params, 1);
  for (int i = 0; i < players; ++i) {
    const std::string team = i % 2 == 0 ? "Left" : "Right";
    ids->push_back(*world.Connect(team, false, 15));
    const PlayerState& s = world.player(ids->back());
    world.Trainer(MovePlayer(team, s.unum, -40 + 7.0 * i, (i % 5) * 10.0 - 20, 15.0 * i));
  }
  world.Trainer(MoveBall(0, 0));
  world.Trainer(ChangeMode("play_on"));
  return world;
}

void Drive(World& world, const std::vector<int>& ids, int64_t cycle) {
  for (size_t i = 0; i < ids.size(); ++i) {
    if ((cycle + static_cast<int64_t>(i)) % 4 == 0) {
      (void)world.Command(ids[i], Turn(30));
    } else {
      (void)world.Command(ids[i], Dash(60));
    }
  }
}

void BM_InProcess(benchmark::State& state) {
  std::vector<int> ids;
  World world = MakeWorld(static_cast<int>(state.range(0)), &ids);
  int64_t cycle = 0, messages = 0;
  for (auto _ : state) {
    Drive(world, ids, cycle++);
    world.Step();
    for (int id : ids) messages += static_cast<int64_t>(world.TakeMessages(id).size());
  }
  state.counters["cycles/s"] =
      benchmark::Counter(static_cast<double>(cycle), benchmark::Counter::kIsRate);
  state.counters["messages/cycle"] = static_cast<double>(messages) / static_cast<double>(cycle);
}
BENCHMARK(BM_InProcess)->Arg(8)->Arg(22)->UseRealTime();

// A fresh world per trial draws the server's 17 random player types from its seed
// (DrawPlayerTypes): what that adds to every in-process trial.
void BM_DrawPlayerTypes(benchmark::State& state) {
  const ServerParams params;
  uint64_t seed = 1;
  for (auto _ : state) benchmark::DoNotOptimize(DrawPlayerTypes(params, seed++));
}
BENCHMARK(BM_DrawPlayerTypes)->Unit(benchmark::kMicrosecond);

void BM_InProcessText(benchmark::State& state) {
  std::vector<int> ids;
  World world = MakeWorld(static_cast<int>(state.range(0)), &ids);
  int64_t cycle = 0, bytes = 0;
  for (auto _ : state) {
    Drive(world, ids, cycle++);
    world.Step();
    for (int id : ids) {
      for (const protocol::ServerMessage& m : world.TakeMessages(id)) {
        bytes += static_cast<int64_t>(protocol::FormatServerMessage(m, 15).size());
      }
    }
  }
  state.counters["cycles/s"] =
      benchmark::Counter(static_cast<double>(cycle), benchmark::Counter::kIsRate);
  state.SetBytesProcessed(bytes);
}
BENCHMARK(BM_InProcessText)->Arg(8)->Arg(22)->UseRealTime();

class Socket {
 public:
  explicit Socket(int port) : fd_(::socket(AF_INET, SOCK_DGRAM, 0)) {
    to_.sin_family = AF_INET;
    to_.sin_port = htons(static_cast<uint16_t>(port));
    ::inet_pton(AF_INET, "127.0.0.1", &to_.sin_addr);
  }
  ~Socket() { ::close(fd_); }
  void Send(const std::string& s) {  // NUL-terminated, as Soccer Server clients send
    ::sendto(fd_, s.c_str(), s.size() + 1, 0, reinterpret_cast<sockaddr*>(&to_), sizeof to_);
  }
  bool Receive(std::string* out, int timeout_ms) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) <= 0) return false;
    char buf[16384];
    socklen_t len = sizeof to_;
    const ssize_t n = ::recvfrom(fd_, buf, sizeof buf, 0, reinterpret_cast<sockaddr*>(&to_), &len);
    if (n <= 0) return false;
    out->assign(buf, static_cast<size_t>(n));
    return true;
  }

 private:
  int fd_;
  sockaddr_in to_{};
};

void BM_UdpSynch(benchmark::State& state) {
  ServerOptions options;
  options.port = 0;
  options.synch = true;
  absl::StatusOr<std::unique_ptr<UdpServer>> server = UdpServer::Start(options);
  if (!server.ok()) {
    state.SkipWithError("cannot start the server");
    return;
  }
  std::atomic<bool> stop{false};
  std::thread runner([&] { (void)(*server)->Run(&stop); });
  const int n = static_cast<int>(state.range(0));
  std::vector<std::unique_ptr<Socket>> clients;
  std::string msg;
  for (int i = 0; i < n; ++i) {
    clients.push_back(std::make_unique<Socket>((*server)->player_port()));
    clients.back()->Send(i % 2 == 0 ? "(init Left (version 15))" : "(init Right (version 15))");
    for (int k = 0; k < 4; ++k) clients.back()->Receive(&msg, 2000);  // init + params
  }
  Socket trainer((*server)->trainer_port());
  trainer.Send("(change_mode play_on)");
  trainer.Receive(&msg, 2000);
  const int64_t start = (*server)->cycles();
  for (auto _ : state) {
    // One cycle: every client reads until (think), then answers.
    for (auto& c : clients) {
      while (c->Receive(&msg, 2000)) {
        if (msg.rfind("(think)", 0) == 0) break;
      }
      c->Send("(dash 50)(done)");
    }
  }
  const int64_t cycles = (*server)->cycles() - start;
  stop = true;
  runner.join();
  state.counters["cycles/s"] =
      benchmark::Counter(static_cast<double>(cycles), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_UdpSynch)->Arg(8)->UseRealTime()->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace mural::sim

BENCHMARK_MAIN();
