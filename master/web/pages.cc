#include "master/web/pages.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <regex>

#include "common/json_io.h"
#include "common/setup_loader.h"
#include "master/broker/status.h"

namespace simloid::web {

namespace {

using viewer::Escape;

std::string Fixed(double v, int digits = 4) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string Opt(const std::optional<double>& v, int digits = 4) {
  return v ? Fixed(*v, digits) : std::string("–");
}

std::string When(double unix_seconds) {
  if (unix_seconds <= 0) return "–";
  std::time_t t = static_cast<std::time_t>(unix_seconds);
  std::tm tm{};
  localtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S", &tm);
  return buf;
}

std::string Duration(double seconds) {
  if (seconds < 0) seconds = 0;
  const long s = std::lround(seconds);
  char buf[32];
  if (s >= 3600)
    std::snprintf(buf, sizeof buf, "%ldh %02ldm", s / 3600, s / 60 % 60);
  else if (s >= 60)
    std::snprintf(buf, sizeof buf, "%ldm %02lds", s / 60, s % 60);
  else
    std::snprintf(buf, sizeof buf, "%lds", s);
  return buf;
}

std::string StateBadge(store::RunState state) {
  const std::string name = store::StateName(state);
  return "<span class=\"state state-" + name + "\">" + name + "</span>";
}

std::string RunHref(const store::RunRecord& r) { return "/runs/" + std::to_string(r.id); }
std::string IndividualHref(int64_t run, uint64_t generation, uint32_t index) {
  return "/runs/" + std::to_string(run) + "/generations/" + std::to_string(generation) +
         "/individuals/" + std::to_string(index);
}

Response Page(const viewer::Page& page, const PageContext& ctx, int status = 200) {
  auto html = viewer::RenderPage(page, ctx.assets);
  if (!html.ok()) return ErrorPage(500, "Page unavailable", html.error().message);
  return {status, "text/html; charset=utf-8", std::move(*html)};
}

std::string Footer(const PageContext& ctx) {
  return "<footer>" +
         std::string(ctx.live ? "Live view of evo-master's database " : "Read-only view of ") +
         "<span class=\"mono\">" + Escape(ctx.source) +
         "</span>. Nothing here changes a run: control stays with evo-ctl. <span "
         "id=\"updated\"></span></footer>";
}

// A store error other than "no such run" is the database's (damaged, locked, unreadable).
Response StoreError(store::Store& store, const Error& error, const std::string& what) {
  auto runs = store.Runs();
  if (runs.ok()) return ErrorPage(404, "Not found", error.message);
  return ErrorPage(503, "Database unavailable", what + ": " + error.message);
}

}  // namespace

Response ErrorPage(int status, const std::string& title, const std::string& reason) {
  viewer::Page page;
  page.title = std::to_string(status) + " " + title;
  page.crumbs_html = Escape(title);
  page.body_html = "<h1>" + std::to_string(status) + " " + Escape(title) +
                   "</h1><div class=\"errorbox\" id=\"error\">" + Escape(reason) +
                   "</div><p><a href=\"/\">All runs</a></p>";
  auto html = viewer::RenderPage(page, viewer::AssetMode::kServer);
  return {status, "text/html; charset=utf-8", html.ok() ? *html : Escape(reason)};
}

History Downsample(const std::vector<store::GenerationRecord>& generations, size_t max_points) {
  History h;
  std::vector<const store::GenerationRecord*> done;
  for (const auto& g : generations)
    if (g.state == store::GenerationState::kDone) done.push_back(&g);
  h.generations = done.size();
  h.bucket = std::max<size_t>(1, (done.size() + max_points - 1) / std::max<size_t>(1, max_points));
  for (size_t i = 0; i < done.size(); i += h.bucket) {
    HistoryPoint p;
    double mean_sum = 0;
    size_t mean_n = 0;
    for (size_t j = i; j < std::min(done.size(), i + h.bucket); ++j) {
      const auto& g = *done[j];
      p.generation = g.generation;
      if (g.best) p.best = p.best ? std::max(*p.best, *g.best) : *g.best;
      if (g.min) p.min = p.min ? std::min(*p.min, *g.min) : *g.min;
      if (g.mean) mean_sum += *g.mean, ++mean_n;
    }
    if (mean_n) p.mean = mean_sum / static_cast<double>(mean_n);
    h.points.push_back(p);
  }
  return h;
}

std::vector<viewer::Marker> EventMarkers(const std::vector<store::Store::Event>& events,
                                         const std::vector<store::GenerationRecord>& generations) {
  static const std::regex kGeneration("generation ([0-9]+)");
  std::vector<viewer::Marker> out;
  for (const auto& e : events) {
    if (e.kind != "parameter_change" && e.kind != "resume") continue;
    std::smatch m;
    double g = -1;
    if (std::regex_search(e.detail, m, kGeneration)) {
      g = std::stod(m[1]);
    } else {
      // No generation named: the last generation started before the event.
      for (const auto& gen : generations)
        if (gen.started_at <= e.time) g = static_cast<double>(gen.generation);
    }
    if (g < 0) continue;
    const bool change = e.kind == "parameter_change";
    out.push_back({g, (change ? "parameter change " : "restart: ") + e.detail,
                   change ? "#e377c2" : "#7f7f7f"});
  }
  return out;
}

Result<std::string> FitnessSvg(store::Store& store, const store::RunRecord& run, bool log_x,
                               int width, int height) {
  auto generations = store.Generations(run.id);
  if (!generations.ok()) return generations.error();
  auto events = store.Events(run.id);
  if (!events.ok()) return events.error();
  History h = Downsample(*generations);
  viewer::Series best{"best", "#1f77b4", {}, {}, ""}, mean{"mean", "#2ca02c", {}, {}, "6 3"},
      min{"min", "#d62728", {}, {}, "2 2"};
  for (const auto& p : h.points) {
    const double g = static_cast<double>(p.generation);
    best.x.push_back(g), best.y.push_back(p.best.value_or(NAN));
    mean.x.push_back(g), mean.y.push_back(p.mean.value_or(NAN));
    min.x.push_back(g), min.y.push_back(p.min.value_or(NAN));
  }
  viewer::PlotOptions o;
  o.title = "Fitness per generation: run " + std::to_string(run.id) + " '" + run.name + "'";
  o.x_label = log_x ? "generation (log scale)" : "generation";
  auto setup = ParseSetupText(run.setup_text, "run " + std::to_string(run.id));
  o.y_label = "fitness (task " + (setup.ok() ? setup->task().type() : std::string("?")) + ")";
  o.integer_x = true;
  o.log_x = log_x;
  o.width = width;
  o.height = height;
  o.note = h.bucket == 1 ? std::to_string(h.generations) + " generations, one point each"
                         : std::to_string(h.generations) + " generations in " +
                               std::to_string(h.points.size()) + " points of " +
                               std::to_string(h.bucket) + " (max best, mean of means, min of mins)";
  std::string svg = viewer::SvgLinePlot({min, mean, best}, EventMarkers(*events, *generations), o);
  // Tests and tools read how the plot was thinned without parsing the note.
  const std::string attrs = " data-generations=\"" + std::to_string(h.generations) +
                            "\" data-bucket=\"" + std::to_string(h.bucket) + "\"";
  svg.insert(4, attrs);
  return svg;
}

Response RunsPage(store::Store& store, const PageContext& ctx, bool fragment) {
  auto status = master::StatusFromStore(store);
  if (!status.ok()) return ErrorPage(503, "Database unavailable", status.error().message);
  auto runs = store.Runs();
  if (!runs.ok()) return ErrorPage(503, "Database unavailable", runs.error().message);
  std::string t =
      "<section class=\"card\"><h2>Runs</h2><table class=\"list\" id=\"runs\"><thead><tr>"
      "<th class=\"num\">#</th><th>name</th><th>state</th><th class=\"num\">generation</th>"
      "<th class=\"num\">best</th><th class=\"num\">mean</th><th class=\"num\">evaluations</th>"
      "<th class=\"num\">evals/s</th><th>started</th><th>setup</th></tr></thead><tbody>";
  for (const store::RunRecord& r : *runs) {
    const master::RunStatus s = master::RunStatusFromRecord(r);
    const master::Progress progress = master::FormatProgress(
        r.generation, s.max_generations, r.evaluations, s.max_evaluations, s.population);
    t +=
        "<tr class=\"run\" data-run=\"" + std::to_string(r.id) + "\"><td class=\"num\">" +
        std::to_string(r.id) + "</td><td><a href=\"" + RunHref(r) + "\">" + Escape(r.name) +
        "</a></td><td>" + StateBadge(r.state) +
        (r.stop_reason.empty() ? "" : " <span class=\"dim\">" + Escape(r.stop_reason) + "</span>") +
        "</td><td class=\"num\">" + progress.generation + "</td><td class=\"num\">" +
        Opt(r.best_so_far) + "</td><td class=\"num\">" + Opt(r.mean_fitness) +
        "</td><td class=\"num\">" + progress.evaluations + "</td><td class=\"num\">" +
        Fixed(r.evals_per_second, 1) + "</td><td>" + When(r.created_at) +
        "</td><td class=\"mono dim\">" + Escape(r.setup_hash.substr(0, 10)) + "</td></tr>";
  }
  if (runs->empty())
    t += "<tr><td colspan=\"10\" class=\"dim\">No runs in this file yet.</td></tr>";
  t += "</tbody></table></section>";
  const Json* workers = Member(*status, "workers");
  t += "<section class=\"card\"><h2>Workers attached</h2>";
  if (!workers || !workers->is_array() || workers->empty()) {
    t += "<p class=\"dim\" id=\"workers\">None attached now.</p>";
  } else {
    t += "<table class=\"list\" id=\"workers\"><thead><tr><th>name</th><th>host</th>"
         "<th class=\"num\">evaluations</th><th "
         "class=\"num\">evals/s</th><th>build</th></tr></thead><tbody>";
    for (const Json& w : *workers) {
      auto str = [&](const char* k) {
        const Json* v = Member(w, k);
        return v && v->is_string() ? v->get<std::string>() : std::string();
      };
      auto num = [&](const char* k) {
        const Json* v = Member(w, k);
        return v && v->is_number() ? v->get<double>() : 0.0;
      };
      t += "<tr><td>" + Escape(str("name")) + "</td><td>" + Escape(str("host")) +
           "</td><td class=\"num\">" + Fixed(num("evaluations"), 0) + "</td><td class=\"num\">" +
           Fixed(num("evals_per_second"), 1) + "</td><td class=\"mono dim\">" +
           Escape(str("build_id")) + "</td></tr>";
    }
    t += "</tbody></table>";
  }
  t += "</section>";
  if (fragment) return {200, "text/html; charset=utf-8", t};
  viewer::Page page;
  page.title = "Simloid Evo: runs";
  page.crumbs_html = "runs";
  page.body_html =
      "<h1>Evolution runs</h1><div id=\"live\" data-live=\"2\">" + t + "</div>" + Footer(ctx);
  page.scripts = {"live.js"};
  return Page(page, ctx);
}

Response RunPage(store::Store& store, const std::string& run_key, bool log_x,
                 const PageContext& ctx, bool fragment) {
  auto run = store.FindRun(run_key);
  if (!run.ok()) return StoreError(store, run.error(), "run " + run_key);
  const store::RunRecord& r = *run;
  const master::RunStatus s = master::RunStatusFromRecord(r);
  auto svg = FitnessSvg(store, r, log_x);
  if (!svg.ok()) return ErrorPage(503, "Database unavailable", svg.error().message);
  auto generations = store.Generations(r.id);
  auto events = store.Events(r.id);
  auto best = store.Best(r.id);
  if (!generations.ok() || !events.ok() || !best.ok())
    return ErrorPage(503, "Database unavailable", store.path() + ": cannot read the run's history");

  std::string b;
  b += "<div class=\"grid2\"><section class=\"card\"><h2>Progress</h2><dl class=\"kv\">";
  auto kv = [&](const std::string& k, const std::string& v) {
    b += "<dt>" + Escape(k) + "</dt><dd>" + v + "</dd>";
  };
  kv("state", StateBadge(r.state) + (r.stop_reason.empty() ? "" : " " + Escape(r.stop_reason)));
  if (!r.error.empty())
    kv("paused by failures", "<span class=\"mono\" id=\"run-error\">" + Escape(r.error) +
                                 "</span> (the first error of the streak; evo-ctl resume retries)");
  const master::Progress progress = master::FormatProgress(
      r.generation, s.max_generations, r.evaluations, s.max_evaluations, s.population);
  kv("generation",
     std::to_string(r.generation) + " (counted from 0" +
         (progress.budget_ends_first ? "; the run ends at its budget of " +
                                           std::to_string(s.max_evaluations) + " evaluations)"
          : s.max_generations ? "; limit " + std::to_string(s.max_generations) + " generations)"
                              : ")"));
  kv("population", std::to_string(s.population));
  kv("best fitness",
     "<span class=\"mono\">" + Opt(r.best_so_far, 6) +
         "</span> (the run's best; the last completed generation's: " + Opt(r.best_fitness, 6) +
         ")" +
         (s.noisy_fitness
              ? "<br><span class=\"dim\" id=\"noisy-best\">The luckiest draw over worlds "
                "drawn anew each generation, not what it walks: pick a genome to "
                "deploy with scripts/pick-gait.</span>"
              : ""));
  kv("mean fitness", "<span class=\"mono\">" + Opt(r.mean_fitness, 6) + "</span>");
  kv("evaluations",
     std::to_string(r.evaluations) +
         (s.max_evaluations ? " of a budget of " + std::to_string(s.max_evaluations) : "") + " (" +
         std::to_string(r.duplicates) + " duplicate, " + std::to_string(r.stale) +
         " stale results dropped)");
  kv("evaluations/s", Fixed(r.evals_per_second, 2));
  // seconds_to_limit is to whichever limit comes first, the generations or the budget.
  if (s.seconds_to_limit) kv("time to the limit", "about " + Duration(*s.seconds_to_limit));
  kv("started", When(r.created_at));
  if (r.finished_at)
    kv("ended", When(*r.finished_at) + " after " + Duration(*r.finished_at - r.created_at));
  kv("run seed", std::to_string(r.seed));
  kv("setup hash", "<span class=\"mono\">" + Escape(r.setup_hash) + "</span>");
  b += "</dl></section>";

  // Algorithm state: the current generation's progress and the evolution parameters in force.
  b += "<section class=\"card\"><h2>Algorithm state</h2>";
  auto current = store.Individuals(r.id, r.generation);
  if (current.ok()) {
    size_t done = 0, failed = 0, pending = 0;
    for (const auto& i : *current) {
      if (i.status == store::ItemStatus::kDone)
        ++done;
      else if (i.status == store::ItemStatus::kFailed)
        ++failed;
      else
        ++pending;
    }
    b += "<p>Generation " + std::to_string(r.generation) + ": " + std::to_string(done) +
         " evaluated, " + std::to_string(pending) + " pending, " + std::to_string(failed) +
         " failed.</p>";
  }
  auto setup = ParseSetupText(r.setup_text, "run " + std::to_string(r.id));
  if (setup.ok()) {
    const std::string text = EvolutionInForceText(setup->evolution());
    b += "<p class=\"dim\">Parameters in force (evo-ctl set changes them between "
         "generations):</p><pre id=\"evolution\">" +
         Escape(text) + "</pre>";
  }
  b += "</section></div>";

  b += "<section class=\"card\" id=\"history\"><h2>Fitness history</h2><p>x axis: " +
       std::string(log_x ? "<a href=\"?logx=0\">linear</a> | <b>log</b>"
                         : "<b>linear</b> | <a href=\"?logx=1\">log</a>") +
       " · <a href=\"/runs/" + std::to_string(r.id) + "/plot.svg" + (log_x ? "?logx=1" : "") +
       "\">SVG</a> · <a href=\"/api/runs/" + std::to_string(r.id) + "/history\">JSON</a></p>" +
       *svg + "</section>";

  b += "<div class=\"grid2\"><section class=\"card\"><h2>Top individuals</h2>";
  if (best->has_value()) {
    const store::BestRecord& x = **best;
    b += "<p>Best of the run: <a id=\"best-link\" href=\"" +
         IndividualHref(r.id, x.generation, x.index) + "\">generation " +
         std::to_string(x.generation) + ", #" + std::to_string(x.index) +
         "</a>, fitness <span class=\"mono\">" + Fixed(x.fitness, 6) + "</span></p>";
  }
  // The latest completed generation's ranking (reading every generation's individuals would
  // not stay fast on long runs).
  std::optional<uint64_t> last_done;
  for (const auto& g : *generations)
    if (g.state == store::GenerationState::kDone) last_done = g.generation;
  if (last_done) {
    auto inds = store.Individuals(r.id, *last_done);
    if (inds.ok()) {
      std::vector<store::IndividualRecord> ranked;
      for (const auto& i : *inds)
        if (i.fitness) ranked.push_back(i);
      std::sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& c) {
        return *a.fitness != *c.fitness ? *a.fitness > *c.fitness : a.index < c.index;
      });
      if (ranked.size() > 10) ranked.resize(10);
      b += "<p class=\"dim\">Generation " + std::to_string(*last_done) +
           " (the last completed), best first:</p><table class=\"list\" id=\"top\"><thead><tr>"
           "<th class=\"num\">#</th><th "
           "class=\"num\">fitness</th><th>origin</th><th>ended</th></tr></thead><tbody>";
      for (const auto& i : ranked) {
        b += "<tr><td class=\"num\"><a href=\"" + IndividualHref(r.id, *last_done, i.index) +
             "\">" + std::to_string(i.index) + "</a></td><td class=\"num mono\">" +
             Fixed(*i.fitness, 6) + "</td><td>" + Escape(i.origin) +
             (i.mutated ? ", mutated" : "") + "</td><td>" +
             (i.abort_reason.empty() ? "full length" : Escape(i.abort_reason)) + "</td></tr>";
      }
      b += "</tbody></table>";
    }
  } else {
    b += "<p class=\"dim\">No generation has completed yet.</p>";
  }
  b += "</section><section class=\"card\"><h2>Events</h2><table class=\"list\" "
       "id=\"events\"><tbody>";
  size_t shown = 0;
  for (auto it = events->rbegin(); it != events->rend() && shown < 30; ++it, ++shown)
    b += "<tr><td>" + When(it->time) + "</td><td>" + Escape(it->kind) + "</td><td class=\"dim\">" +
         Escape(it->detail) + "</td></tr>";
  if (events->empty()) b += "<tr><td class=\"dim\">none</td></tr>";
  b += "</tbody></table>";
  if (events->size() > shown)
    b += "<p class=\"dim\">" + std::to_string(events->size() - shown) +
         " older events not shown.</p>";
  b += "</section></div>";
  if (fragment) return {200, "text/html; charset=utf-8", b};

  std::string page_body = "<h1>Run " + std::to_string(r.id) + " '" + Escape(r.name) + "' " +
                          StateBadge(r.state) + "</h1>";
  page_body += (r.state == store::RunState::kRunning ? "<div id=\"live\" data-live=\"3\">"
                                                     : "<div id=\"live\">") +
               b + "</div>";
  page_body += "<section class=\"card\"><h2>Setup</h2><pre id=\"setup\">" + Escape(r.setup_text) +
               "</pre></section>" + Footer(ctx);
  viewer::Page page;
  page.title = "Run " + std::to_string(r.id) + " " + r.name;
  page.crumbs_html = "<a href=\"/\">runs</a> / run " + std::to_string(r.id) + " " + Escape(r.name);
  page.body_html = page_body;
  page.scripts = {"live.js"};
  return Page(page, ctx);
}

Result<StoredIndividual> FindIndividual(store::Store& store, const std::string& run_key,
                                        uint64_t generation, uint32_t index, int* http_status) {
  *http_status = 404;
  auto run = store.FindRun(run_key);
  if (!run.ok()) {
    if (!store.Runs().ok()) *http_status = 503;
    return run.error();
  }
  auto inds = store.Individuals(run->id, generation);
  if (!inds.ok()) {
    *http_status = 503;
    return inds.error();
  }
  for (const auto& i : *inds) {
    if (i.index == index) return StoredIndividual{*run, i, generation};
  }
  return MakeError(
      "run " + std::to_string(run->id) + " '" + run->name + "' has no individual " +
      std::to_string(index) + " in generation " + std::to_string(generation) +
      (inds->empty() ? " (no such generation)" : " (it has " + std::to_string(inds->size()) + ")"));
}

Response IndividualPage(store::Store& store, const std::string& run_key, uint64_t generation,
                        uint32_t index, const PageContext& ctx) {
  int status = 404;
  auto found = FindIndividual(store, run_key, generation, index, &status);
  if (!found.ok())
    return ErrorPage(status, status == 404 ? "Not found" : "Database unavailable",
                     found.error().message);
  const store::RunRecord& r = found->run;
  const store::IndividualRecord& i = found->individual;
  std::string b = "<h1>Run " + std::to_string(r.id) + " '" + Escape(r.name) + "', generation " +
                  std::to_string(generation) + ", individual " + std::to_string(index) + "</h1>";
  const std::string api = "/api/replay/" + std::to_string(r.id) + "/" + std::to_string(generation) +
                          "/" + std::to_string(index);
  b += "<section class=\"card\"><h2>Replay</h2><div id=\"replay-status\" class=\"status\">Loading "
       "the "
       "replay…</div><div id=\"replay\" data-src=\"" +
       api + "\"></div></section>";
  b += "<section class=\"card\"><h2>Stored result</h2><dl class=\"kv\">";
  auto kv = [&](const std::string& k, const std::string& v) {
    b += "<dt>" + Escape(k) + "</dt><dd>" + v + "</dd>";
  };
  char fit[40];
  std::snprintf(fit, sizeof fit, "%.17g", i.fitness.value_or(NAN));
  kv("fitness", i.fitness
                    ? "<span class=\"mono\" id=\"stored-fitness\">" + std::string(fit) + "</span>"
                    : "–");
  kv("status", Escape(store::StateName(i.status)) +
                   (i.abort_reason.empty() ? "" : " (" + Escape(i.abort_reason) + ")"));
  std::string origin = Escape(i.origin) + (i.mutated ? ", mutated" : "");
  if (generation > 0) {
    for (int32_t p : {i.parent_a, i.parent_b})
      if (p >= 0)
        origin += " · parent <a href=\"" +
                  IndividualHref(r.id, generation - 1, static_cast<uint32_t>(p)) + "\">" +
                  std::to_string(generation - 1) + "/" + std::to_string(p) + "</a>";
  }
  kv("origin", origin);
  kv("episode seed", "<span class=\"mono\">" + std::to_string(i.episode_seed) + "</span>");
  kv("simulated", Fixed(i.sim_seconds, 2) + " s in " + std::to_string(i.steps) + " steps, " +
                      Fixed(i.wall_seconds, 2) + " s wall on " +
                      Escape(i.worker.empty() ? "–" : i.worker));
  kv("build", "<span class=\"mono\">" + Escape(i.build_id.empty() ? "–" : i.build_id) + "</span>");
  b += "</dl><details><summary>genome (" + std::to_string(i.genome.size()) +
       " genes)</summary><pre>";
  for (size_t k = 0; k < i.genome.size(); ++k) {
    char g[40];
    std::snprintf(g, sizeof g, "%.17g", i.genome[k]);
    b += std::to_string(k) + "\t" + g + "\n";
  }
  b += "</pre></details><p>";
  if (index > 0)
    b += "<a href=\"" + IndividualHref(r.id, generation, index - 1) + "\">← previous</a> · ";
  b += "<a href=\"" + IndividualHref(r.id, generation, index + 1) + "\">next →</a> · <a href=\"" +
       RunHref(r) + "\">run " + std::to_string(r.id) + "</a></p></section>";
  b += "<div id=\"replay-plots\"></div>" + Footer(ctx);
  viewer::Page page;
  page.title = "Run " + std::to_string(r.id) + " g" + std::to_string(generation) + " #" +
               std::to_string(index);
  page.crumbs_html = "<a href=\"/\">runs</a> / <a href=\"" + RunHref(r) + "\">run " +
                     std::to_string(r.id) + " " + Escape(r.name) + "</a> / generation " +
                     std::to_string(generation) + " / individual " + std::to_string(index);
  page.body_html = b;
  page.scripts = {"three.min.js", "OrbitControls.js", "plot.js", "replay.js"};
  return Page(page, ctx);
}

Response HistoryJson(store::Store& store, const std::string& run_key) {
  auto run = store.FindRun(run_key);
  if (!run.ok()) {
    Response e = StoreError(store, run.error(), "run " + run_key);
    return {e.status, "application/json", DumpJson(Json{{"error", run.error().message}}, -1)};
  }
  auto generations = store.Generations(run->id);
  if (!generations.ok())
    return {503, "application/json", DumpJson(Json{{"error", generations.error().message}}, -1)};
  History h = Downsample(*generations);
  Json rows = Json::array();
  for (const auto& p : h.points) {
    Json row = Json::object();
    row["generation"] = p.generation;
    row["best"] = p.best ? Json(*p.best) : Json();
    row["mean"] = p.mean ? Json(*p.mean) : Json();
    row["min"] = p.min ? Json(*p.min) : Json();
    rows.push_back(std::move(row));
  }
  Json doc = Json::object();
  doc["run"] = run->name;
  doc["run_id"] = run->id;
  doc["generations"] = static_cast<uint64_t>(h.generations);
  doc["bucket"] = static_cast<uint64_t>(h.bucket);
  doc["points"] = std::move(rows);
  return {200, "application/json", DumpJson(doc, -1)};
}

}  // namespace simloid::web
