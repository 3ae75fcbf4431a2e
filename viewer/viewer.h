#pragma once
// The pages that show runs and gaits, shared by the web server (master/web), `evo-ctl report`
// and `evo-worker view`: our own CSS and scripts (viewer/assets/, embedded in the binary),
// Debian's three.js read from libjs-three, an HTML page frame, server-side SVG plots and the
// self-contained replay page. No physics, no network, no database here.
#include <string>
#include <string_view>
#include <vector>

#include "common/status.h"

namespace simloid::viewer {

// Our embedded files: "app.css", "plot.js", "replay.js", "live.js". Empty when unknown.
std::string_view Asset(std::string_view name);
std::vector<std::string> AssetNames();
// Debian's three.js files ("three.min.js", "OrbitControls.js"), read from libjs-three's
// install folder (found at configure time). An error names the missing file and the package.
Result<std::string> ThreeJsFile(std::string_view name);
// MIME type for a file name's extension.
std::string_view ContentType(std::string_view name);

std::string Escape(std::string_view text);
// Text safe inside <script type="application/json">: "</" cannot close the element.
std::string ScriptSafe(std::string_view json);

// Where a page finds the scripts and the style it names.
enum class AssetMode {
  kServer,  // <script src="/assets/NAME">: the web server
  kFolder,  // <script src="assets/NAME">: a report folder, files copied beside index.html
  kInline,  // the file's text inside the page: one self-contained HTML file
};

struct Page {
  std::string title;
  std::string crumbs_html;           // after the brand in the header bar
  std::string body_html;             // inside <main>
  std::vector<std::string> scripts;  // asset names, in order, after the body
  std::string home_href = "/";
};
// The whole document. kInline fails only when a three.js file cannot be read.
Result<std::string> RenderPage(const Page& page, AssetMode mode);

// ---- Server-side SVG line plots (fitness history; evo-ctl plot; reports) ----
struct Series {
  std::string label, color;
  std::vector<double> x, y;
  std::string dash;  // SVG stroke-dasharray, "" = solid
};
struct Marker {
  double x = 0;
  std::string label, color;
};
struct PlotOptions {
  std::string title, x_label, y_label, note;
  bool log_x = false;      // positions log10(x + 1), so generation 0 stays on the axis
  bool integer_x = false;  // ticks on whole numbers only (generations)
  int width = 960, height = 380;
};
// One <polyline data-series=LABEL data-points=N> per series, so tests can count points.
std::string SvgLinePlot(const std::vector<Series>& series, const std::vector<Marker>& markers,
                        const PlotOptions& options);

// A self-contained replay page (title, a short summary, the player and its plots) around a
// "simloid-replay" document (worker/episode/replay.h).
Result<std::string> ReplayPage(const std::string& replay_json, const std::string& title,
                               const std::string& summary_html, AssetMode mode);

}  // namespace simloid::viewer
