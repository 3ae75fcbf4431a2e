// tcp_speed [field.path=value]...: physics steps per second of one episode run in-process (the
// loop `evo-worker eval` runs) and driven through evo-worker serve's socket on 127.0.0.1 by a
// client that answers at once (the shipped sine gait, computed client-side), in the same run.
// The socket's goal is at least 0.5x the in-process speed at 0.01 s steps. Defaults:
// deploy/setups/a1-sine-n2.pbtxt at simulation.step_seconds=0.01, 10 s episodes.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <thread>

#include <spdlog/spdlog.h>

#include "common/genome_file.h"
#include "common/setup_loader.h"
#include "tests/remote/controller_client.h"
#include "worker/episode/episode.h"
#include "worker/remote/tcp_server.h"

namespace {

[[noreturn]] void Die(const std::string& message) {
  std::fprintf(stderr, "tcp_speed: %s\n", message.c_str());
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace simloid;
  std::vector<std::string> overrides = {"simulation.step_seconds=0.01", "task.episode_seconds=10"};
  for (int i = 1; i < argc; ++i) overrides.push_back(argv[i]);
  const std::string src = SIMLOID_SOURCE_DIR;
  auto setup = LoadSetup({src + "/deploy/setups/a1-sine-n2.pbtxt", overrides});
  if (!setup) Die(setup.error().message);
  auto genome = ReadGenomeFile(src + "/deploy/gaits/forward-sine-n2.genome");
  if (!genome) Die(genome.error().message);
  auto names = ServoNamesForSetup(*setup);
  if (!names) Die(names.error().message);
  spdlog::set_level(spdlog::level::warn);
  remote::ServerOptions options;
  options.listen = "127.0.0.1:0";
  auto server = remote::TcpServer::Create(*setup, options);
  if (!server) Die(server.error().message);
  std::thread serving([&] { (void)(*server)->Run(); });
  testing::LineClient client((*server)->port());
  if (!client.ReadLine()) Die("no greeting");

  constexpr int kRounds = 3;  // best of three: the machine is shared
  double best_local = 0, best_socket = 0;
  uint64_t steps = 0;
  long decisions = 0;
  for (int round = 0; round < kRounds; ++round) {
    auto local = RunEpisode(*setup, *genome, 1);
    if (!local) Die(local.error().message);
    steps = local->steps;
    best_local = std::max(best_local, static_cast<double>(local->steps) / local->wall_seconds);

    const auto t0 = std::chrono::steady_clock::now();
    auto driven = testing::DriveEpisode(client, *setup, *names, *genome, "reset 1");
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!driven.failure.empty()) Die(driven.failure);
    decisions = driven.decisions;
    best_socket = std::max(best_socket, static_cast<double>(local->steps) / wall);
  }
  (*server)->Stop();
  serving.join();
  std::printf("setup            %s, step %g s, %llu physics steps, %ld decisions via the socket\n",
              setup->name().c_str(), setup->simulation().step_seconds(),
              static_cast<unsigned long long>(steps), decisions);
  std::printf("in-process       %.0f steps/s\n", best_local);
  std::printf("through socket   %.0f steps/s\n", best_socket);
  std::printf("ratio            %.2f (goal >= 0.5)\n", best_socket / best_local);
  return 0;
}
