#pragma once
// The web view's pages, built from a read-only Store: the runs list, one run (fitness history,
// events, top individuals, setup, algorithm state) and one individual (its record and the replay
// player). The same code serves `evo-ctl serve` (the file) and `evo-master --http` (live: the
// master's own file through a second, read-only connection). Nothing here changes a run.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "master/store/store.h"
#include "viewer/viewer.h"

namespace simloid::web {

struct Response {
  int status = 200;
  std::string content_type = "text/html; charset=utf-8";
  std::string body;
};

// A page saying what went wrong, with the status code (404 unknown run, 503 database...).
Response ErrorPage(int status, const std::string& title, const std::string& reason);

// Fitness history thinned to at most max_points points: generations are grouped into equal
// buckets and each bucket keeps its highest best, the mean of its means and its lowest min, at
// its last generation, so the envelope of the curve survives.
struct HistoryPoint {
  uint64_t generation = 0;
  std::optional<double> best, mean, min;
};
struct History {
  std::vector<HistoryPoint> points;
  size_t generations = 0;  // completed generations before thinning
  size_t bucket = 1;       // generations per point
};
inline constexpr size_t kMaxHistoryPoints = 1000;
History Downsample(const std::vector<store::GenerationRecord>& generations,
                   size_t max_points = kMaxHistoryPoints);

// Events that mark the history plot: parameter changes and restarts (resume), at the
// generation their detail names.
std::vector<viewer::Marker> EventMarkers(const std::vector<store::Store::Event>& events,
                                         const std::vector<store::GenerationRecord>& generations);

// The fitness plot of one run as SVG (run page, evo-ctl plot, reports).
Result<std::string> FitnessSvg(store::Store& store, const store::RunRecord& run, bool log_x,
                               int width = 960, int height = 380);

struct PageContext {
  viewer::AssetMode assets = viewer::AssetMode::kServer;
  bool live = false;   // served by the master itself
  std::string source;  // the database path, shown in the footer
};

// fragment = only the part that live pages reload.
Response RunsPage(store::Store& store, const PageContext& ctx, bool fragment);
Response RunPage(store::Store& store, const std::string& run_key, bool log_x,
                 const PageContext& ctx, bool fragment);
Response IndividualPage(store::Store& store, const std::string& run_key, uint64_t generation,
                        uint32_t index, const PageContext& ctx);
// JSON of the downsampled history: what the run page's plot is made from.
Response HistoryJson(store::Store& store, const std::string& run_key);

// The individual a replay request names, with the run's setup: an error Response when the run
// or the individual does not exist.
struct StoredIndividual {
  store::RunRecord run;
  store::IndividualRecord individual;
  uint64_t generation = 0;
};
Result<StoredIndividual> FindIndividual(store::Store& store, const std::string& run_key,
                                        uint64_t generation, uint32_t index, int* http_status);

}  // namespace simloid::web
