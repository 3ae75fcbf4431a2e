// evo-worker ax12-bus --pty as a process: it prints a pty path a Bus can use, and Ctrl-C ends it.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <string>

#include "worker/dynamixel/bus.h"

namespace simloid::dynamixel {
namespace {

TEST(Ax12BusCli, ServesThreeServosUntilSigint) {
  int out[2];
  ASSERT_EQ(pipe(out), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    dup2(out[1], STDOUT_FILENO);
    execl(EVO_WORKER_PATH, EVO_WORKER_PATH, "ax12-bus", "--pty", "--servos", "3",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  close(out[1]);
  std::string path;
  char c;
  while (read(out[0], &c, 1) == 1 && c != '\n') path += c;
  close(out[0]);
  ASSERT_EQ(path.rfind("/dev/", 0), 0u) << "printed: " << path;
  {
    BusOptions options;
    options.reply_timeout = std::chrono::milliseconds(100);
    auto bus = Bus::Open(path, options);
    ASSERT_TRUE(bus.ok()) << bus.error().message();
    for (uint8_t id = 1; id <= 3; ++id) EXPECT_TRUE(bus.value().Ping(id).ok()) << int{id};
    auto fourth = bus.value().Ping(4);
    ASSERT_FALSE(fourth.ok());
    EXPECT_EQ(fourth.error().code, BusErrorCode::kTimeout);
  }
  ASSERT_EQ(kill(child, SIGINT), 0);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

}  // namespace
}  // namespace simloid::dynamixel
