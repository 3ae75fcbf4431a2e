// evo-worker ax12-bus --pty: an emulated AX-12 chain on a pseudo-terminal, for trying bus code
// (this project's or another's) without the robot. docs/real-robot.md.
#include <signal.h>

#include <cstdio>

#include "worker/cli/commands.h"
#include "worker/dynamixel/emulator.h"

namespace simloid::cli {

int RunAx12Bus(const Ax12BusOptions& o) {
  if (!o.pty) return Fail("ax12-bus serves on a pseudo-terminal only: pass --pty");
  // Blocked before the emulator's thread starts, so only sigwait below sees Ctrl-C.
  sigset_t stop;
  sigemptyset(&stop);
  sigaddset(&stop, SIGINT);
  sigaddset(&stop, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop, nullptr);
  auto emulator = dynamixel::PtyEmulator::Start(dynamixel::Chain(o.servos));
  if (!emulator.ok()) {
    std::fprintf(stderr, "error: %s\n", emulator.error().message().c_str());
    return 1;
  }
  // Scripts and tests read the path from this line.
  std::printf("%s\n", emulator.value()->slave_path().c_str());
  std::fflush(stdout);
  int signal_number = 0;
  sigwait(&stop, &signal_number);
  return 0;
}

}  // namespace simloid::cli
