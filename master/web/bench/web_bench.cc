// web_bench: how long the run page of a 20,000-generation run takes to build and how big it
// is (goal: under 1 s and under 1 MB, thanks to server-side thinning of the history). A
// benchmark, not a test: it prints what it measured on this machine.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <CLI/CLI.hpp>

#include "common/setup_loader.h"
#include "master/store/store.h"
#include "master/web/pages.h"

using namespace simloid;

int main(int argc, char** argv) {
  CLI::App app{"web_bench: build time and size of a long run's pages"};
  uint64_t generations = 20000;
  uint32_t population = 30;
  app.add_option("--generations", generations, "Completed generations in the run")
      ->capture_default_str();
  app.add_option("--population", population, "Individuals in the last generation")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  const std::string path =
      (std::filesystem::temp_directory_path() / ("web_bench_" + std::to_string(getpid()) + ".db"))
          .string();
  {
    auto s = store::Store::Open(path, store::Store::Mode::kReadWrite);
    if (!s.ok()) return std::fprintf(stderr, "%s\n", s.error().message.c_str()), 1;
    auto setup = ParseSetupText("name: \"bench\"", "bench");
    (void)(*s)->Begin();
    store::RunRecord run;
    run.name = "bench";
    run.setup_text = SetupToText(*setup);
    run.setup_hash = SetupHash(*setup);
    run.generation = generations;
    run.state = store::RunState::kRunning;
    const int64_t id = *(*s)->AddRun(run);
    for (uint64_t g = 0; g < generations; ++g) {
      store::GenerationRecord r;
      r.generation = g;
      r.state = store::GenerationState::kDone;
      r.best = std::log1p(static_cast<double>(g)) + 0.1 * std::sin(static_cast<double>(g));
      r.mean = *r.best * 0.7;
      r.min = *r.best * 0.2;
      r.started_at = 1e9 + static_cast<double>(g);
      (void)(*s)->PutGeneration(id, r);
      if (g % 1000 == 999)
        (void)(*s)->AddEvent(id, "parameter_change",
                             "from generation " + std::to_string(g + 1) + ": x");
    }
    for (uint32_t i = 0; i < population; ++i) {
      store::IndividualRecord ind;
      ind.index = i;
      ind.genome.assign(51, 0.1);
      ind.status = store::ItemStatus::kDone;
      ind.fitness = 1.0 + i;
      (void)(*s)->InsertIndividual(id, generations - 1, ind);
    }
    if (!(*s)->Commit().ok()) return 1;
  }
  auto s = store::Store::Open(path, store::Store::Mode::kReadOnly);
  web::PageContext ctx;
  ctx.source = path;
  auto time = [&](const char* what, auto&& build) {
    const auto start = std::chrono::steady_clock::now();
    web::Response r = build();
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf(
        "%-22s %8.1f ms %9zu bytes (status %d)  %s\n", what, seconds * 1e3, r.body.size(), r.status,
        seconds < 1 && r.body.size() < (1u << 20) ? "within 1 s and 1 MB" : "OVER the goal");
  };
  std::printf("run of %llu generations, %u individuals per generation shown\n",
              static_cast<unsigned long long>(generations), population);
  time("run page (HTML+SVG)", [&] { return web::RunPage(**s, "1", false, ctx, false); });
  time("run page, log x", [&] { return web::RunPage(**s, "1", true, ctx, false); });
  time("history JSON", [&] { return web::HistoryJson(**s, "1"); });
  time("runs page", [&] { return web::RunsPage(**s, ctx, false); });
  std::filesystem::remove(path);
  std::filesystem::remove(path + "-wal");
  std::filesystem::remove(path + "-shm");
  return 0;
}
