#include "worker/cli/worker_mode.h"

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <thread>
#include <vector>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "simloid/build_info.h"
#include "worker/episode/episode.h"

namespace simloid::cli {
namespace {

using net::Job;
using net::JobResult;
using net::Session;
using net::SessionOptions;

using Clock = std::chrono::steady_clock;

// A child that dies is restarted after this pause, so a crash loop cannot spin the CPU.
constexpr std::chrono::seconds kRestartDelay{1};

std::atomic<Session*> g_session{nullptr};
volatile sig_atomic_t g_signals = 0;

void OnSignalInSession(int) {
  g_signals = g_signals + 1;
  if (Session* s = g_session.load()) s->RequestStop(g_signals >= 2);
}

void OnSignalInParent(int) { g_signals = g_signals + 1; }

void Install(void (*handler)(int)) {
  struct sigaction sa = {};
  sa.sa_handler = handler;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

std::string DefaultName() {
  char host[256] = {};
  gethostname(host, sizeof host - 1);
  return std::string(host) + ":" + std::to_string(getpid());
}

// One session and its episode loop, in this process.
int RunOne(const WorkerModeOptions& options, const std::string& name) {
  SessionOptions so;
  so.endpoint = options.endpoint;
  so.name = name;
  so.capacity = 1 + options.prefetch;
  so.server_public_key = options.server_public_key;
  so.public_key = options.public_key;
  so.secret_key = options.secret_key;
  Session session(so);
  g_session.store(&session);
  Install(OnSignalInSession);
  if (g_signals > 0) session.RequestStop(false);  // a signal that came before the session
  spdlog::info("{}: worker for {} ({})", name, options.endpoint, build::kBuildId);
  std::optional<JobResult> result;
  while (auto job = session.Next(result)) result = Evaluate(*job, options.test_delay);
  g_session.store(nullptr);
  spdlog::info("{}: detached after {} results", name, session.results_sent());
  return 0;
}

}  // namespace

JobResult Evaluate(const Job& job, std::chrono::milliseconds test_delay) {
  JobResult r;
  r.key = job.key;
  r.attempt = job.attempt;
  const auto t0 = Clock::now();
  if (test_delay.count() > 0) std::this_thread::sleep_for(test_delay);
  // One work item = one genome's K episodes (setup.evaluation; PROTOCOL.md "Robust fitness").
  auto evaluation = EvaluateGenome(*job.setup, job.genome, job.episode_seed);
  if (!evaluation.ok()) {
    r.error = evaluation.error().message;
  } else {
    const EpisodeResult& episode = evaluation->aggregate;
    r.fitness = episode.fitness;
    r.aborted = episode.aborted;
    r.abort_reason = episode.abort_reason;
    r.steps = episode.steps;
    r.sim_seconds = episode.sim_seconds;
    if (evaluation->episodes.size() > 1)
      for (const auto& e : evaluation->episodes) r.episode_fitness.push_back(e.fitness);
  }
  r.wall_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return r;
}

int RunWorkerMode(const WorkerModeOptions& in) {
  // Logs go to stderr: stdout belongs to whatever the caller pipes.
  spdlog::set_default_logger(spdlog::stderr_color_mt("evo-worker"));
  spdlog::set_pattern("%H:%M:%S.%e %^%l%$ %v");
  WorkerModeOptions options = in;
  if (options.name.empty()) options.name = DefaultName();
  const uint32_t jobs =
      options.jobs ? options.jobs : std::max(1u, std::thread::hardware_concurrency());
  if (jobs == 1) return RunOne(options, options.name);

  // Supervisor: the children do the work; this process only forwards signals and restarts.
  Install(OnSignalInParent);
  const pid_t parent = getpid();
  std::vector<pid_t> children(jobs, -1);
  std::vector<Clock::time_point> restart_at(jobs, Clock::now());
  auto spawn = [&](uint32_t i) {
    const pid_t pid = fork();
    if (pid == 0) {
      // Die with the supervisor, even on kill -9 of it.
      prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (getppid() != parent) _exit(0);
      g_signals = 0;
      _exit(RunOne(options, options.name + "/" + std::to_string(i + 1)));
    }
    if (pid < 0) spdlog::error("{}: fork failed: {}", options.name, std::strerror(errno));
    children[i] = pid;
  };
  for (uint32_t i = 0; i < jobs; ++i) spawn(i);

  int forwarded = 0;
  while (true) {
    // Forward every new signal: the first drains the children, the second abandons.
    while (forwarded < g_signals) {
      ++forwarded;
      for (pid_t pid : children)
        if (pid > 0) kill(pid, SIGTERM);
    }
    bool any = false;
    for (pid_t pid : children) any |= pid > 0;
    if (!any && g_signals > 0) break;

    int status = 0;
    const pid_t done = waitpid(-1, &status, WNOHANG);
    if (done > 0) {
      for (uint32_t i = 0; i < jobs; ++i) {
        if (children[i] != done) continue;
        children[i] = -1;
        if (g_signals == 0) {
          spdlog::warn("{}/{}: exited ({}); restarting in {} s", options.name, i + 1,
                       WIFSIGNALED(status) ? "signal " + std::to_string(WTERMSIG(status))
                                           : "code " + std::to_string(WEXITSTATUS(status)),
                       kRestartDelay.count());
          restart_at[i] = Clock::now() + kRestartDelay;
        }
      }
      continue;
    }
    if (g_signals == 0) {
      for (uint32_t i = 0; i < jobs; ++i)
        if (children[i] < 0 && Clock::now() >= restart_at[i]) spawn(i);
    }
    usleep(50 * 1000);  // a signal interrupts it
  }
  spdlog::info("{}: all {} episode processes detached", options.name, jobs);
  return 0;
}

}  // namespace simloid::cli
