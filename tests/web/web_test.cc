// The web view without a browser: history thinning, the pages built from a real SQLite file,
// and the HTTP server on 127.0.0.1 (404 with the reason, 405 for anything but GET, a damaged
// file served as the same error evo-ctl prints while the server stays up).
#include "master/web/pages.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <httplib.h>

#include "common/setup_loader.h"
#include "master/store/store.h"
#include "master/web/server.h"
#include "tests/scratch_dir.h"

namespace simloid::web {
namespace {

namespace fs = std::filesystem;

store::GenerationRecord Gen(uint64_t g, double best, double mean, double min) {
  store::GenerationRecord r;
  r.generation = g;
  r.state = store::GenerationState::kDone;
  r.best = best, r.mean = mean, r.min = min;
  r.started_at = 1000 + static_cast<double>(g);
  r.finished_at = r.started_at + 0.5;
  return r;
}

TEST(DownsampleTest, OnePointPerGenerationUpToTheLimit) {
  std::vector<store::GenerationRecord> gens;
  for (uint64_t g = 0; g < 40; ++g) gens.push_back(Gen(g, g, g / 2.0, 0));
  gens.push_back(store::GenerationRecord{});  // the generation being evaluated: not plotted
  gens.back().generation = 40;
  History h = Downsample(gens);
  EXPECT_EQ(h.generations, 40u);
  EXPECT_EQ(h.bucket, 1u);
  ASSERT_EQ(h.points.size(), 40u);
  EXPECT_EQ(*h.points[39].best, 39.0);
}

TEST(DownsampleTest, LongRunsKeepTheEnvelope) {
  std::vector<store::GenerationRecord> gens;
  for (uint64_t g = 0; g < 20000; ++g)
    gens.push_back(Gen(g, std::sin(g * 0.37) + (g == 12345 ? 50 : 0), 0.1 * std::sin(g * 0.37),
                       g == 777 ? -9 : -1));
  History h = Downsample(gens);
  EXPECT_EQ(h.generations, 20000u);
  EXPECT_EQ(h.bucket, 20u);
  EXPECT_EQ(h.points.size(), 1000u);
  double top = -1e9, bottom = 1e9;
  for (const auto& p : h.points) top = std::max(top, *p.best), bottom = std::min(bottom, *p.min);
  EXPECT_GT(top, 48.9) << "a single outstanding generation must survive thinning";
  EXPECT_EQ(bottom, -9.0);
  EXPECT_EQ(h.points.back().generation, 19999u);
}

// A database with `runs` runs of `generations` completed generations each (4 individuals per
// generation), written through the Store API as the master writes it.
std::string MakeDatabase(const std::string& name, int runs, uint64_t generations) {
  const std::string path = testing_support::ScratchPath(name);
  fs::remove(path);
  auto s = store::Store::Open(path, store::Store::Mode::kReadWrite);
  EXPECT_TRUE(s.ok()) << s.error().message;
  auto setup = LoadSetup({std::string(SIMLOID_SOURCE_DIR) + "/deploy/setups/demo.pbtxt", {}});
  EXPECT_TRUE(setup.ok());
  EXPECT_TRUE((*s)->Begin().ok());
  for (int k = 0; k < runs; ++k) {
    store::RunRecord run;
    run.name = "run-" + std::to_string(k);
    Setup run_setup = *setup;
    // The third run draws new worlds each generation, so its best is the luckiest draw.
    if (k == 2) {
      run_setup.mutable_evolution()->set_randomize_episodes(true);
      run_setup.mutable_randomization()->mutable_floor_mu()->set_min(0.6);
      run_setup.mutable_randomization()->mutable_floor_mu()->set_max(1.0);
    }
    run.setup_text = SetupToText(run_setup);
    run.setup_hash = SetupHash(run_setup);
    run.generation = generations;
    run.state = store::RunState::kFinished;
    auto id = (*s)->AddRun(run);
    if (k == 1) {  // paused itself: the page shows why, escaped
      run.id = *id;
      run.error = "w/7: episode <failed>";
      EXPECT_TRUE((*s)->UpdateRun(run).ok());
    }
    EXPECT_TRUE(id.ok());
    for (uint64_t g = 0; g < generations; ++g) {
      EXPECT_TRUE((*s)->PutGeneration(*id, Gen(g, 0.1 * g, 0.05 * g, 0)).ok());
      for (uint32_t i = 0; i < 4; ++i) {
        store::IndividualRecord ind;
        ind.index = i;
        ind.genome.assign(9, 0.01 * i);
        ind.status = store::ItemStatus::kDone;
        ind.fitness = 0.1 * g - 0.01 * i;
        ind.origin = "init";
        EXPECT_TRUE((*s)->InsertIndividual(*id, g, ind).ok());
      }
    }
    EXPECT_TRUE((*s)->AddEvent(*id, "parameter_change",
                               "from generation 3: evolution.gene_mutation_sigma=0.02")
                    .ok());
  }
  EXPECT_TRUE((*s)->Commit().ok());
  return path;
}

int Count(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(PagesTest, RunsRunAndIndividualFromTheFile) {
  const std::string path = MakeDatabase("pages.db", 3, 12);
  auto s = store::Store::Open(path, store::Store::Mode::kReadOnly);
  ASSERT_TRUE(s.ok());
  PageContext ctx;
  ctx.source = path;
  Response runs = RunsPage(**s, ctx, false);
  EXPECT_EQ(runs.status, 200);
  EXPECT_EQ(Count(runs.body, "<tr class=\"run\""), 3);
  // demo.pbtxt's CMA-ES budget of 1,500 evaluations ends its runs, not its 100,000 generations.
  EXPECT_EQ(Count(runs.body, "<td class=\"num\">0/1500</td>"), 3) << runs.body;
  EXPECT_EQ(runs.body.find("/ 100000"), std::string::npos);
  Response run = RunPage(**s, "2", false, ctx, false);
  EXPECT_EQ(run.status, 200);
  EXPECT_NE(run.body.find("data-series=\"best\" data-points=\"12\""), std::string::npos);
  EXPECT_NE(run.body.find("data-event=\"parameter change"), std::string::npos) << "event marked";
  EXPECT_NE(run.body.find("id=\"setup\""), std::string::npos);
  EXPECT_NE(run.body.find("0 of a budget of 1500"), std::string::npos);
  EXPECT_NE(run.body.find("the run ends at its budget of 1500 evaluations"), std::string::npos);
  EXPECT_EQ(run.body.find("limit 100000 generations"), std::string::npos);
  EXPECT_NE(run.body.find("id=\"run-error\">w/7: episode &lt;failed&gt;</span>"),
            std::string::npos);
  // The run's best is the best generation's (0.1 * 11), not the last one's stored aggregate.
  EXPECT_NE(run.body.find("<span class=\"mono\">1.100000</span> (the run's best"),
            std::string::npos);
  EXPECT_EQ(RunPage(**s, "1", false, ctx, false).body.find("run-error"), std::string::npos);
  EXPECT_EQ(run.body.find("id=\"noisy-best\""), std::string::npos) << "run 2 keeps its worlds";
  EXPECT_NE(RunPage(**s, "3", false, ctx, false).body.find("id=\"noisy-best\">The luckiest draw"),
            std::string::npos);
  Response ind = IndividualPage(**s, "2", 11, 3, ctx);
  EXPECT_EQ(ind.status, 200);
  EXPECT_NE(ind.body.find("data-src=\"/api/replay/2/11/3\""), std::string::npos);

  Response unknown = RunPage(**s, "nope", false, ctx, false);
  EXPECT_EQ(unknown.status, 404);
  EXPECT_NE(unknown.body.find("no run named or numbered 'nope'"), std::string::npos)
      << unknown.body;
  Response missing = IndividualPage(**s, "2", 11, 9, ctx);
  EXPECT_EQ(missing.status, 404);
  EXPECT_NE(missing.body.find("has no individual 9 in generation 11"), std::string::npos);
  EXPECT_EQ(IndividualPage(**s, "2", 99, 0, ctx).status, 404);
}

std::string Bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(ServerTest, ServesOn127001AndRefusesWhatItCannotShow) {
  const std::string path = MakeDatabase("served.db", 1, 5);
  ServerOptions o;
  o.db_path = path;
  o.http = "127.0.0.1:0";
  o.replay.worker_path = "/nonexistent/evo-worker";
  o.replay.cache_dir = testing_support::ScratchPath("cache");
  auto server = Server::Start(o);
  ASSERT_TRUE(server.ok()) << server.error().message;
  ASSERT_EQ((*server)->url().rfind("http://127.0.0.1:", 0), 0u) << (*server)->url();
  httplib::Client c((*server)->url());
  c.set_read_timeout(20, 0);
  auto home = c.Get("/");
  ASSERT_TRUE(home);
  EXPECT_EQ(home->status, 200);
  EXPECT_EQ(Count(home->body, "<tr class=\"run\""), 1);
  auto three = c.Get("/assets/three.min.js");
  ASSERT_TRUE(three);
  EXPECT_EQ(three->status, 200);
  EXPECT_GT(three->body.size(), 100000u);
  EXPECT_EQ(c.Get("/assets/replay.js")->status, 200);
  EXPECT_EQ(c.Get("/assets/../../etc/passwd")->status, 404);
  auto nope = c.Get("/runs/42");
  EXPECT_EQ(nope->status, 404);
  EXPECT_NE(nope->body.find("no run named or numbered '42'"), std::string::npos);
  EXPECT_EQ(c.Get("/runs/1/generations/x/individuals/0")->status, 404);
  EXPECT_EQ(c.Get("/no/such/page")->status, 404);
  auto hist = c.Get("/api/runs/1/history");
  ASSERT_TRUE(hist);
  EXPECT_EQ(hist->status, 200);
  EXPECT_NE(hist->body.find("\"generations\":5"), std::string::npos) << hist->body;
  // The replay of a stored individual fails with the worker's reason, the server goes on.
  auto replay = c.Get("/api/replay/1/4/0");
  ASSERT_TRUE(replay);
  EXPECT_EQ(replay->status, 202);
  for (int k = 0; k < 100 && replay->status == 202; ++k) {
    usleep(50000);
    replay = c.Get("/api/replay/1/4/0");
  }
  EXPECT_EQ(replay->status, 500);
  EXPECT_NE(replay->body.find("evo-worker"), std::string::npos) << replay->body;
  EXPECT_EQ(c.Get("/api/replay/1/4/7")->status, 404);

  // No action changes a run: writes are refused and the file keeps its bytes.
  const std::string before = Bytes(path);
  auto post = c.Post("/runs/1", "state=stopped", "application/x-www-form-urlencoded");
  ASSERT_TRUE(post);
  EXPECT_EQ(post->status, 405);
  EXPECT_EQ(c.Delete("/runs/1")->status, 405);
  EXPECT_EQ(Bytes(path), before);

  // A damaged file: the same message Store::Open gives evo-ctl, status 503; the server stays up
  // and shows the runs again once the file is good.
  const std::string good = Bytes(path);
  std::string bad = good;
  for (size_t k = 0; k < 100 && k < bad.size(); ++k) bad[k] = static_cast<char>(0x5A);
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bad;
  auto expected = store::Store::Open(path, store::Store::Mode::kReadOnly);
  ASSERT_FALSE(expected.ok());
  auto damaged = c.Get("/");
  ASSERT_TRUE(damaged);
  EXPECT_EQ(damaged->status, 503);
  const std::string escaped = viewer::Escape(expected.error().message);
  EXPECT_NE(damaged->body.find(escaped), std::string::npos) << damaged->body;
  EXPECT_EQ(c.Get("/runs/1")->status, 503);
  std::ofstream(path, std::ios::binary | std::ios::trunc) << good;
  auto again = c.Get("/");
  ASSERT_TRUE(again);
  EXPECT_EQ(again->status, 200);
}

TEST(ServerTest, AddressesAreCheckedAndLocalByDefault) {
  auto a = ParseHttpAddress(":0");
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->first, "127.0.0.1");
  auto b = ParseHttpAddress("8080");
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(b->first, "127.0.0.1");
  EXPECT_EQ(b->second, 8080);
  auto bad = ParseHttpAddress("localhost:http");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("HOST:PORT"), std::string::npos);
  EXPECT_EQ(ServerOptions{}.http, "127.0.0.1:8080");
}

}  // namespace
}  // namespace simloid::web
