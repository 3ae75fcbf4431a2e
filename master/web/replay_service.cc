#include "master/web/replay_service.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/genome_file.h"
#include "common/setup_files.h"
#include "common/setup_loader.h"
#include "master/store/store.h"

namespace simloid::web {

Result<std::map<std::string, std::string>> SetupFilesFromStore(store::Store& store,
                                                               const std::string& setup_text) {
  auto setup = ParseSetupText(setup_text, "stored setup");
  if (!setup.ok()) return setup.error();
  std::map<std::string, std::string> files;
  for (const std::string& hash : SetupFileRefs(*setup)) {
    auto content = store.File(hash);
    if (!content.ok()) return content.error();
    files[hash] = std::move(*content);
  }
  return files;
}

namespace {

namespace fs = std::filesystem;

// FNV-1a over the genome's bytes: a cache name, not a security boundary.
std::string GenomeHash(const std::vector<double>& genome) {
  uint64_t h = 1469598103934665603ull;
  for (double d : genome) {
    unsigned char bytes[sizeof d];
    std::memcpy(bytes, &d, sizeof d);
    for (unsigned char b : bytes) h = (h ^ b) * 1099511628211ull;
  }
  char buf[20];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::string Tail(const std::string& path, size_t bytes) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  std::string text = s.str();
  if (text.size() > bytes) text = "…" + text.substr(text.size() - bytes);
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  return text;
}

}  // namespace

Result<std::string> WorkerNextToSelf() {
  std::error_code ec;
  fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return MakeError("cannot find this executable: " + ec.message());
  fs::path worker = self.parent_path() / "evo-worker";
  if (!fs::exists(worker))
    return MakeError(worker.string() + ": evo-worker not found next to this program");
  return worker.string();
}

std::string DefaultReplayCacheDir() {
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x)
    return std::string(x) + "/simloid/replays";
  if (const char* h = std::getenv("HOME"); h && *h)
    return std::string(h) + "/.cache/simloid/replays";
  return "/tmp/simloid-replays";
}

ReplayService::ReplayService(ReplayServiceOptions options) : options_(std::move(options)) {
  thread_ = std::thread([this] { Loop(); });
}

ReplayService::~ReplayService() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
    queue_.clear();
    if (child_ > 0) kill(child_, SIGKILL);
  }
  changed_.notify_all();
  thread_.join();
}

std::string ReplayService::CachePath(const ReplayRequest& r) const {
  return options_.cache_dir + "/replay-" + r.setup_hash.substr(0, 16) + "-" + GenomeHash(r.genome) +
         "-" + std::to_string(r.episode_seed) + ".json";
}

ReplayService::State ReplayService::Request(const ReplayRequest& request) {
  State state;
  const std::string path = CachePath(request);
  std::error_code ec;
  if (fs::exists(path, ec)) {
    state.kind = State::Kind::kReady;
    state.path = path;
    return state;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  if (auto it = failed_.find(path); it != failed_.end()) {
    state.kind = State::Kind::kFailed;
    state.error = it->second;
    return state;
  }
  if (running_ == path) {
    state.kind = State::Kind::kRunning;
    return state;
  }
  for (size_t i = 0; i < queue_.size(); ++i) {
    if (queue_[i].path == path) {
      state.ahead = i + (running_.empty() ? 0 : 1);
      return state;
    }
  }
  if (queue_.size() >= options_.max_queue) {
    state.kind = State::Kind::kBusy;
    state.error = "the replay queue is full (" + std::to_string(options_.max_queue) +
                  " waiting); try again in a minute";
    return state;
  }
  queue_.push_back({path, path, request});
  state.ahead = queue_.size() - 1 + (running_.empty() ? 0 : 1);
  changed_.notify_all();
  return state;
}

Result<std::string> ReplayService::Make(const ReplayRequest& request) {
  for (;;) {
    State s = Request(request);
    if (s.kind == State::Kind::kReady) return s.path;
    if (s.kind == State::Kind::kFailed) return MakeError(s.error);
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait_for(lock, std::chrono::milliseconds(200));
  }
}

void ReplayService::Loop() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stop_) {
    if (queue_.empty()) {
      changed_.wait(lock);
      continue;
    }
    Job job = std::move(queue_.front());
    queue_.pop_front();
    running_ = job.path;
    lock.unlock();
    Status s = Simulate(job);
    lock.lock();
    running_.clear();
    if (!s.ok()) failed_[job.path] = s.error().message;
    changed_.notify_all();
  }
}

Status ReplayService::Simulate(const Job& job) {
  std::error_code ec;
  fs::create_directories(options_.cache_dir, ec);
  if (ec)
    return MakeError(options_.cache_dir + ": cannot create the replay cache: " + ec.message());
  const std::string base =
      job.path.substr(0, job.path.size() - 5) + ".tmp" + std::to_string(getpid());
  const std::string setup = base + ".pbtxt", genome = base + ".genome", out = base + ".json",
                    log = base + ".log";
  // The files go to the cache's files/ folder, named by content, so replays share them.
  auto parsed = ParseSetupText(job.request.setup_text, "setup " + job.request.setup_hash);
  if (!parsed.ok()) return parsed.error();
  auto written = WriteSetupFilesInto(
      *parsed, options_.cache_dir, [&](const std::string& hash) -> Result<std::string> {
        auto it = job.request.files.find(hash);
        if (it == job.request.files.end())
          return MakeError("file sha256:" + hash + " is not in the database");
        return it->second;
      });
  if (!written.ok()) return written.error();
  std::ofstream(setup) << SetupToText(*parsed);
  if (Status s = WriteGenomeFile(genome, job.request.genome); !s.ok()) return s;
  const std::string seed = std::to_string(job.request.episode_seed);
  std::vector<std::string> args = {options_.worker_path, "eval", "--setup",        setup,
                                   "--genome",           genome, "--episode-seed", seed,
                                   "--replay",           out};
  // Everything the child needs is made before fork: the server has other threads, so the
  // child may only call async-signal-safe functions until exec.
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const int log_fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (log_fd < 0) return MakeError(log + ": " + std::strerror(errno));
  pid_t pid;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stop_) {
      close(log_fd);
      return MakeError("stopped");
    }
    pid = fork();
    if (pid == 0) {
      dup2(log_fd, 1);
      dup2(log_fd, 2);
      execv(argv[0], argv.data());
      static const char kMessage[] = "cannot start evo-worker\n";
      ssize_t ignored = write(2, kMessage, sizeof kMessage - 1);
      (void)ignored;
      _exit(127);
    }
    close(log_fd);
    if (pid < 0) return MakeError(std::string("fork failed: ") + std::strerror(errno));
    child_ = pid;
  }
  const auto start = std::chrono::steady_clock::now();
  int status = 0;
  bool timed_out = false;
  for (;;) {
    pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid) break;
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >
        options_.wall_limit_seconds) {
      kill(pid, SIGKILL);
      timed_out = true;
      waitpid(pid, &status, 0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    child_ = -1;
  }
  const std::string tail = Tail(log, 600);
  fs::remove(setup, ec);
  fs::remove(genome, ec);
  fs::remove(log, ec);
  if (timed_out) {
    fs::remove(out, ec);
    return MakeError("evo-worker eval --replay ran past the " +
                     std::to_string(static_cast<int>(options_.wall_limit_seconds)) +
                     " s wall limit");
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    fs::remove(out, ec);
    return MakeError("evo-worker eval --replay failed (exit " +
                     std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + "): " + tail);
  }
  // Renamed whole: a reader never sees half a replay.
  fs::rename(out, job.path, ec);
  if (ec) return MakeError(job.path + ": " + ec.message());
  return Status::Ok();
}

}  // namespace simloid::web
