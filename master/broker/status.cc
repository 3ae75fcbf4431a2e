#include "master/broker/status.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/setup_loader.h"

namespace simloid::master {
namespace {

json::Value Optional(const std::optional<double>& v) {
  return v && std::isfinite(*v) ? json::Value(*v) : json::Value(nullptr);
}

std::string Num(const json::Value* v, const char* fmt = "%.6g") {
  if (!v || !v->is_number()) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v->as_number());
  return buf;
}

std::string Str(const json::Value* v) { return v && v->is_string() ? v->as_string() : "-"; }

std::string Duration(const json::Value* v) {
  if (!v || !v->is_number()) return "-";
  const double s = v->as_number();
  char buf[64];
  if (s < 120)
    std::snprintf(buf, sizeof buf, "%.0fs", s);
  else if (s < 7200)
    std::snprintf(buf, sizeof buf, "%.0fm", s / 60);
  else if (s < 172800)
    std::snprintf(buf, sizeof buf, "%.1fh", s / 3600);
  else
    std::snprintf(buf, sizeof buf, "%.1fd", s / 86400);
  return buf;
}

}  // namespace

RunStatus RunStatusFromRecord(const store::RunRecord& r) {
  RunStatus s;
  s.id = r.id;
  s.name = r.name;
  s.state = store::StateName(r.state);
  s.stop_reason = r.stop_reason;
  s.generation = r.generation;
  s.best_fitness = r.best_fitness;
  s.mean_fitness = r.mean_fitness;
  s.evaluations = r.evaluations;
  s.duplicates = r.duplicates;
  s.evals_per_second = r.evals_per_second;
  s.algorithm = r.algorithm;
  s.sigma = r.sigma;
  s.restarts = r.restarts;
  auto setup = ParseSetupText(r.setup_text, "run " + std::to_string(r.id));
  if (setup.ok()) {
    const Evolution& e = setup->evolution();
    s.max_generations = e.max_generations();
    s.population = e.population();
    // Episodes per generation: the padding, or everyone when survivors are re-evaluated.
    double per_generation =
        e.randomize_episodes() ? e.population() : e.population() - e.selection();
    if (e.algorithm() == Evolution::CMA_ES) {
      // lambda changes with restarts and depends on the genome: the run's own average.
      per_generation = static_cast<double>(r.evaluations) / static_cast<double>(r.generation + 1);
      s.population = static_cast<uint64_t>(std::lround(per_generation));
    }
    if (r.live() && r.evals_per_second > 0 && e.max_generations() > r.generation) {
      s.seconds_to_limit =
          (e.max_generations() - r.generation) * per_generation / r.evals_per_second;
    }
  }
  return s;
}

json::Value StatusDocument(const std::vector<RunStatus>& runs,
                           const std::vector<WorkerStatus>& workers, const std::string& source) {
  json::Array run_list;
  for (const RunStatus& r : runs) {
    json::Value v = json::Object{};
    v.set("id", r.id);
    v.set("name", r.name);
    v.set("state", r.state);
    v.set("stop_reason", r.stop_reason);
    v.set("generation", r.generation);
    v.set("max_generations", r.max_generations);
    v.set("population", r.population);
    v.set("best_fitness", Optional(r.best_fitness));
    v.set("mean_fitness", Optional(r.mean_fitness));
    v.set("evaluations", r.evaluations);
    v.set("duplicates", r.duplicates);
    v.set("evals_per_second", r.evals_per_second);
    v.set("seconds_to_limit", Optional(r.seconds_to_limit));
    v.set("algorithm", r.algorithm);
    v.set("sigma", Optional(r.sigma));
    v.set("restarts", static_cast<uint64_t>(r.restarts));
    run_list.push_back(std::move(v));
  }
  json::Array worker_list;
  for (const WorkerStatus& w : workers) {
    json::Value v = json::Object{};
    v.set("name", w.name);
    v.set("host", w.host);
    v.set("build_id", w.build_id);
    v.set("in_flight", static_cast<uint64_t>(w.in_flight));
    v.set("evaluations", w.evaluations);
    v.set("evals_per_second", w.evals_per_second);
    v.set("last_contact_seconds", w.last_contact_seconds);
    worker_list.push_back(std::move(v));
  }
  json::Value doc = json::Object{};
  doc.set("source", source);
  doc.set("runs", std::move(run_list));
  doc.set("workers", std::move(worker_list));
  return doc;
}

Result<json::Value> StatusFromStore(store::Store& store) {
  auto runs = store.Runs();
  if (!runs.ok()) return runs.error();
  std::vector<RunStatus> statuses;
  for (const store::RunRecord& r : *runs) statuses.push_back(RunStatusFromRecord(r));
  auto workers = store.Workers();
  if (!workers.ok()) return workers.error();
  std::vector<WorkerStatus> attached;
  const double now = store::UnixNow();
  for (const store::WorkerRecord& w : *workers) {
    if (!w.attached || now - w.last_seen > kAttachedWindowSeconds) continue;
    WorkerStatus s;
    s.name = w.name;
    s.host = w.host;
    s.build_id = w.build_id;
    s.evaluations = w.evaluations;
    s.evals_per_second = w.evals_per_second;
    s.last_contact_seconds = now - w.last_seen;
    attached.push_back(std::move(s));
  }
  return StatusDocument(statuses, attached, "db");
}

Result<json::Value> BestDocument(store::Store& store, const std::string& run_key) {
  auto run = store.FindRun(run_key);
  if (!run.ok()) return run.error();
  auto best = store.Best(run->id);
  if (!best.ok()) return best.error();
  if (!best->has_value())
    return MakeError("run '" + run->name + "' has no completed generation yet");
  const store::BestRecord& b = **best;
  json::Array genome(b.genome.begin(), b.genome.end());
  json::Value v = json::Object{};
  v.set("run", run->name);
  v.set("run_id", run->id);
  v.set("fitness", b.fitness);
  v.set("genome", std::move(genome));
  v.set("generation", b.generation);
  v.set("index", static_cast<uint64_t>(b.index));
  // A string: JSON numbers are doubles and would lose the low bits of a 64-bit seed.
  v.set("episode_seed", std::to_string(b.episode_seed));
  return v;
}

Result<json::Value> HistoryDocument(store::Store& store, const std::string& run_key) {
  auto run = store.FindRun(run_key);
  if (!run.ok()) return run.error();
  auto generations = store.Generations(run->id);
  if (!generations.ok()) return generations.error();
  auto number = [](const std::optional<double>& v) { return v ? json::Value(*v) : json::Value(); };
  json::Array rows;
  for (const store::GenerationRecord& g : *generations) {
    if (g.state != store::GenerationState::kDone) continue;
    json::Value row = json::Object{};
    row.set("generation", g.generation);
    row.set("best", number(g.best));
    row.set("mean", number(g.mean));
    row.set("min", number(g.min));
    row.set("sigma", number(g.sigma));
    row.set("evaluations", g.evaluations);
    rows.push_back(std::move(row));
  }
  json::Value v = json::Object{};
  v.set("run", run->name);
  v.set("run_id", run->id);
  v.set("generations", std::move(rows));
  return v;
}

std::string FormatStatus(const json::Value& doc) {
  std::string out;
  char line[512];
  std::snprintf(line, sizeof line, "%-4s %-24s %-9s %11s %12s %12s %11s %9s %9s\n", "run",
                "name", "state", "generation", "best", "mean", "evaluations", "evals/s",
                "to limit");
  out += line;
  if (const json::Value* runs = doc.find("runs"); runs && runs->is_array()) {
    for (const json::Value& r : runs->as_array()) {
      const std::string gen = Num(r.find("generation"), "%.0f") + "/" +
                              Num(r.find("max_generations"), "%.0f");
      std::snprintf(line, sizeof line, "%-4s %-24s %-9s %11s %12s %12s %11s %9s %9s\n",
                    Num(r.find("id"), "%.0f").c_str(), Str(r.find("name")).c_str(),
                    Str(r.find("state")).c_str(), gen.c_str(), Num(r.find("best_fitness")).c_str(),
                    Num(r.find("mean_fitness")).c_str(), Num(r.find("evaluations"), "%.0f").c_str(),
                    Num(r.find("evals_per_second"), "%.1f").c_str(),
                    Duration(r.find("seconds_to_limit")).c_str());
      out += line;
    }
  }
  const json::Value* workers = doc.find("workers");
  const size_t n = workers && workers->is_array() ? workers->as_array().size() : 0;
  std::snprintf(line, sizeof line, "\n%zu worker%s attached\n", n, n == 1 ? "" : "s");
  out += line;
  if (n) {
    std::snprintf(line, sizeof line, "%-28s %-16s %9s %11s %9s %12s\n", "worker", "host",
                  "in flight", "evaluations", "evals/s", "last contact");
    out += line;
    for (const json::Value& w : workers->as_array()) {
      std::snprintf(line, sizeof line, "%-28s %-16s %9s %11s %9s %11ss\n",
                    Str(w.find("name")).c_str(), Str(w.find("host")).c_str(),
                    Num(w.find("in_flight"), "%.0f").c_str(),
                    Num(w.find("evaluations"), "%.0f").c_str(),
                    Num(w.find("evals_per_second"), "%.1f").c_str(),
                    Num(w.find("last_contact_seconds"), "%.1f").c_str());
      out += line;
    }
  }
  return out;
}

std::string FormatHistorySummary(const json::Value& doc) {
  const json::Value* rows = doc.find("generations");
  if (!rows || !rows->is_array() || rows->as_array().empty())
    return "no completed generation yet\n";
  const json::Array& gens = rows->as_array();
  auto num = [](const json::Value& row, const char* key) {
    const json::Value* v = row.find(key);
    return v && v->is_number() ? v->as_number() : std::nan("");
  };
  // Sparkline of the best so far per generation, at most 64 columns (a column is the best
  // over its slice of generations), scaled between the lowest and highest value shown.
  static const char* const kBlocks[] = {"\u2581", "\u2582", "\u2583", "\u2584",
                                        "\u2585", "\u2586", "\u2587", "\u2588"};
  const size_t columns = std::min<size_t>(64, gens.size());
  std::vector<double> col(columns, -INFINITY);
  double best_so_far = -INFINITY;
  for (size_t k = 0; k < gens.size(); ++k) {
    const double b = num(gens[k], "best");
    if (!std::isnan(b)) best_so_far = std::max(best_so_far, b);
    double& c = col[k * columns / gens.size()];
    c = std::max(c, best_so_far);
  }
  double lo = INFINITY, hi = -INFINITY;
  for (double c : col)
    if (std::isfinite(c)) lo = std::min(lo, c), hi = std::max(hi, c);
  std::string out;
  char line[256];
  std::snprintf(line, sizeof line, "best fitness so far, generation 0 to %.0f (%.3g to %.3g):\n  ",
                num(gens.back(), "generation"), lo, hi);
  out += line;
  for (double c : col) {
    if (!std::isfinite(c)) {
      out += " ";
      continue;
    }
    const int level = hi > lo ? static_cast<int>(std::lround(7 * (c - lo) / (hi - lo))) : 7;
    out += kBlocks[std::clamp(level, 0, 7)];
  }
  out += "\n";
  std::snprintf(line, sizeof line, "  %10s %11s %10s %10s %9s\n", "generation", "evaluations",
                "best", "mean", "sigma");
  out += line;
  const size_t shown = std::min<size_t>(8, gens.size());
  double evaluations = 0;
  size_t next_row = 0;
  for (size_t k = 0, row = 0; k < gens.size(); ++k) {
    const double e = num(gens[k], "evaluations");
    if (!std::isnan(e)) evaluations += e;
    // Rows spread evenly, the last generation always shown.
    next_row = shown > 1 ? row * (gens.size() - 1) / (shown - 1) : gens.size() - 1;
    if (k != next_row) continue;
    ++row;
    auto cell = [](double v, const char* fmt) {
      char buf[32];
      if (std::isnan(v)) return std::string("-");
      std::snprintf(buf, sizeof buf, fmt, v);
      return std::string(buf);
    };
    std::snprintf(line, sizeof line, "  %10.0f %11.0f %10s %10s %9s\n", num(gens[k], "generation"),
                  evaluations, cell(num(gens[k], "best"), "%.4g").c_str(),
                  cell(num(gens[k], "mean"), "%.4g").c_str(),
                  cell(num(gens[k], "sigma"), "%.3g").c_str());
    out += line;
  }
  return out;
}

}  // namespace simloid::master
