#include "viewer/viewer.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "viewer/assets.h"

namespace simloid::viewer {

namespace {

bool IsThreeFile(std::string_view name) {
  return name == "three.min.js" || name == "OrbitControls.js";
}

std::string Num(double v, const char* format = "%.1f") {
  char buf[48];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

// Tick label: short, never scientific below 1e5 (generations, fitness in metres).
std::string Label(double v) {
  const double a = std::fabs(v);
  if (a == 0) return "0";
  if (a >= 1e5 || a < 1e-3) return Num(v, "%.1e");
  return Num(v, "%.4g");
}

std::vector<double> Ticks(double lo, double hi, int n) {
  if (!(hi > lo)) hi = lo + 1;
  const double raw = (hi - lo) / n;
  const double mag = std::pow(10, std::floor(std::log10(raw)));
  double step = 10 * mag;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  }
  std::vector<double> out;
  for (double v = std::ceil(lo / step) * step; v <= hi + step * 1e-9; v += step)
    out.push_back(std::fabs(v) < step * 1e-9 ? 0 : v);
  return out;
}

}  // namespace

std::string_view Asset(std::string_view name) {
  for (const EmbeddedAsset& a : kEmbeddedAssets)
    if (a.name == name) return a.text;
  return {};
}

std::vector<std::string> AssetNames() {
  std::vector<std::string> out;
  for (const EmbeddedAsset& a : kEmbeddedAssets) out.emplace_back(a.name);
  return out;
}

Result<std::string> ThreeJsFile(std::string_view name) {
  std::string path;
  if (name == "three.min.js")
    path = SIMLOID_THREE_JS;
  else if (name == "OrbitControls.js")
    path = SIMLOID_ORBIT_CONTROLS_JS;
  else
    return MakeError(std::string(name) + ": not a three.js file");
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  if (!in || text.str().empty())
    return MakeError(path + ": cannot read three.js (install Debian's libjs-three)");
  return text.str();
}

std::string_view ContentType(std::string_view name) {
  auto ends = [&](std::string_view s) {
    return name.size() >= s.size() && name.substr(name.size() - s.size()) == s;
  };
  if (ends(".js")) return "text/javascript; charset=utf-8";
  if (ends(".css")) return "text/css; charset=utf-8";
  if (ends(".json")) return "application/json";
  if (ends(".svg")) return "image/svg+xml";
  if (ends(".png")) return "image/png";
  return "text/html; charset=utf-8";
}

std::string Escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string ScriptSafe(std::string_view text) {
  // Only "</script" (any case) and "<!--" can end or confuse a script element; "<\/" means
  // the same inside JS strings and JSON.
  std::string out;
  out.reserve(text.size());
  for (size_t i = 0; i < text.size(); ++i) {
    const std::string_view rest = text.substr(i);
    auto starts = [&](std::string_view p) {
      if (rest.size() < p.size()) return false;
      for (size_t k = 0; k < p.size(); ++k)
        if (std::tolower(static_cast<unsigned char>(rest[k])) != p[k]) return false;
      return true;
    };
    if (starts("</script")) {
      out += "<\\/";
      ++i;
    } else if (starts("<!--")) {
      out += "\\u003c!--";
      i += 3;
    } else {
      out += text[i];
    }
  }
  return out;
}

Result<std::string> RenderPage(const Page& page, AssetMode mode) {
  const std::string prefix = mode == AssetMode::kServer ? "/assets/" : "assets/";
  std::string html =
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
      "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">"
      "<title>" +
      Escape(page.title) + "</title>";
  if (mode == AssetMode::kInline) {
    html += "<style>" + std::string(Asset("app.css")) + "</style>";
  } else {
    html += "<link rel=\"stylesheet\" href=\"" + prefix + "app.css\">";
  }
  html += "</head><body><header class=\"top\"><a class=\"brand\" href=\"" + Escape(page.home_href) +
          "\">Simloid Evo</a><span class=\"crumbs\">" + page.crumbs_html +
          "</span></header>\n<main>" + page.body_html + "</main>\n";
  for (const std::string& name : page.scripts) {
    if (mode != AssetMode::kInline) {
      html += "<script src=\"" + prefix + name + "\"></script>\n";
      continue;
    }
    std::string text;
    if (IsThreeFile(name)) {
      auto file = ThreeJsFile(name);
      if (!file.ok()) return file.error();
      text = std::move(*file);
    } else {
      text = std::string(Asset(name));
    }
    html += "<script>" + ScriptSafe(text) + "</script>\n";
  }
  return html + "</body></html>\n";
}

std::string SvgLinePlot(const std::vector<Series>& series, const std::vector<Marker>& markers,
                        const PlotOptions& o) {
  const double W = o.width, H = o.height;
  const double ml = 64, mr = 16, mt = o.title.empty() ? 14 : 30, mb = 46;
  const double pw = W - ml - mr, ph = H - mt - mb;
  auto fx = [&](double x) { return o.log_x ? std::log10(std::max(x, 0.0) + 1) : x; };
  double xmin = INFINITY, xmax = -INFINITY, ymin = INFINITY, ymax = -INFINITY;
  for (const Series& s : series) {
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.y[i])) continue;
      xmin = std::min(xmin, fx(s.x[i]));
      xmax = std::max(xmax, fx(s.x[i]));
      ymin = std::min(ymin, s.y[i]);
      ymax = std::max(ymax, s.y[i]);
    }
  }
  if (!std::isfinite(xmin)) xmin = 0, xmax = 1, ymin = 0, ymax = 1;
  if (xmax - xmin < 1e-12) xmax = xmin + 1;
  if (ymax - ymin < 1e-12) ymin -= 0.5, ymax += 0.5;
  const double pad = (ymax - ymin) * 0.05;
  ymin -= pad, ymax += pad;
  auto sx = [&](double x) { return ml + (fx(x) - xmin) / (xmax - xmin) * pw; };
  auto sy = [&](double y) { return mt + (1 - (y - ymin) / (ymax - ymin)) * ph; };

  std::string svg = "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"plot\" width=\"" +
                    Num(W, "%.0f") + "\" height=\"" + Num(H, "%.0f") + "\" viewBox=\"0 0 " +
                    Num(W, "%.0f") + " " + Num(H, "%.0f") +
                    "\" font-family=\"DejaVu Sans, sans-serif\" font-size=\"11\">";
  svg += "<rect width=\"100%\" height=\"100%\" fill=\"#fff\"/>";
  if (!o.title.empty())
    svg += "<text x=\"" + Num(ml) +
           "\" y=\"18\" font-size=\"13\" font-weight=\"600\" "
           "class=\"plot-title\">" +
           Escape(o.title) + "</text>";
  svg += "<g class=\"grid\" stroke=\"#e6e9ed\">";
  std::string labels;
  for (double v : Ticks(ymin, ymax, 5)) {
    svg += "<line x1=\"" + Num(ml) + "\" x2=\"" + Num(ml + pw) + "\" y1=\"" + Num(sy(v)) +
           "\" y2=\"" + Num(sy(v)) + "\"/>";
    labels += "<text x=\"" + Num(ml - 6) + "\" y=\"" + Num(sy(v) + 4) +
              "\" text-anchor=\"end\" fill=\"#444\">" + Label(v) + "</text>";
  }
  std::vector<double> xticks;
  if (o.log_x) {
    for (double g = 1; g - 1 <= std::pow(10, xmax) - 1 + 1e-9; g *= 10)
      if (std::log10(g) >= xmin - 1e-9) xticks.push_back(g - 1 == 0 ? 0 : g);
  } else {
    xticks = Ticks(xmin, xmax, 8);
    if (o.integer_x)
      xticks.erase(
          std::remove_if(xticks.begin(), xticks.end(), [](double v) { return v != std::floor(v); }),
          xticks.end());
  }
  for (double v : xticks) {
    const double px = o.log_x ? ml + (std::log10(v + 1) - xmin) / (xmax - xmin) * pw
                              : ml + (v - xmin) / (xmax - xmin) * pw;
    if (px < ml - 0.5 || px > ml + pw + 0.5) continue;
    svg += "<line x1=\"" + Num(px) + "\" x2=\"" + Num(px) + "\" y1=\"" + Num(mt) + "\" y2=\"" +
           Num(mt + ph) + "\"/>";
    labels += "<text x=\"" + Num(px) + "\" y=\"" + Num(mt + ph + 15) +
              "\" text-anchor=\"middle\" fill=\"#444\">" + Label(v) + "</text>";
  }
  svg += "</g>" + labels;
  svg += "<rect x=\"" + Num(ml) + "\" y=\"" + Num(mt) + "\" width=\"" + Num(pw) + "\" height=\"" +
         Num(ph) + "\" fill=\"none\" stroke=\"#b9c1c9\"/>";
  svg += "<text x=\"" + Num(ml + pw / 2) + "\" y=\"" + Num(H - 8) +
         "\" text-anchor=\"middle\" fill=\"#555\" class=\"axis-label\">" + Escape(o.x_label) +
         "</text>";
  svg += "<text x=\"14\" y=\"" + Num(mt + ph / 2) +
         "\" text-anchor=\"middle\" fill=\"#555\" "
         "class=\"axis-label\" transform=\"rotate(-90 14 " +
         Num(mt + ph / 2) + ")\">" + Escape(o.y_label) + "</text>";
  for (const Marker& m : markers) {
    const double px = sx(m.x);
    svg += "<line class=\"event\" data-event=\"" + Escape(m.label) + "\" x1=\"" + Num(px) +
           "\" x2=\"" + Num(px) + "\" y1=\"" + Num(mt) + "\" y2=\"" + Num(mt + ph) +
           "\" stroke=\"" + m.color + "\" stroke-dasharray=\"4 3\"><title>" + Escape(m.label) +
           "</title></line>";
  }
  for (const Series& s : series) {
    std::string pts;
    size_t n = 0;
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.y[i])) continue;
      if (n++) pts += ' ';
      pts += Num(sx(s.x[i])) + "," + Num(sy(s.y[i]));
    }
    svg += "<polyline fill=\"none\" stroke=\"" + s.color + "\" stroke-width=\"1.6\"" +
           (s.dash.empty() ? "" : " stroke-dasharray=\"" + s.dash + "\"") + " data-series=\"" +
           Escape(s.label) + "\" data-points=\"" + std::to_string(n) + "\" points=\"" + pts +
           "\"/>";
  }
  // Legend, top left inside the frame.
  double lx = ml + 10;
  for (const Series& s : series) {
    svg += "<line x1=\"" + Num(lx) + "\" x2=\"" + Num(lx + 18) + "\" y1=\"" + Num(mt + 12) +
           "\" y2=\"" + Num(mt + 12) + "\" stroke=\"" + s.color + "\" stroke-width=\"2\"" +
           (s.dash.empty() ? "" : " stroke-dasharray=\"" + s.dash + "\"") + "/>";
    svg += "<text x=\"" + Num(lx + 22) + "\" y=\"" + Num(mt + 16) + "\" fill=\"#333\">" +
           Escape(s.label) + "</text>";
    lx += 34 + 7 * static_cast<double>(s.label.size());
  }
  if (!markers.empty()) {
    svg += "<text x=\"" + Num(lx) + "\" y=\"" + Num(mt + 16) +
           "\" fill=\"#666\">dashed verticals: events (hover)</text>";
  }
  if (!o.note.empty())
    svg += "<text x=\"" + Num(ml + pw) + "\" y=\"" + Num(H - 8) +
           "\" text-anchor=\"end\" fill=\"#777\" class=\"note\">" + Escape(o.note) + "</text>";
  return svg + "</svg>";
}

Result<std::string> ReplayPage(const std::string& replay_json, const std::string& title,
                               const std::string& summary_html, AssetMode mode) {
  Page page;
  page.title = title;
  page.crumbs_html = Escape(title);
  page.home_href = "#";
  page.body_html = "<h1>" + Escape(title) + "</h1>" + summary_html +
                   "<section class=\"card\"><h2>Replay</h2><div id=\"replay-status\" "
                   "class=\"status\">Loading the replay…</div><div id=\"replay\"></div></section>"
                   "<div id=\"replay-plots\"></div>"
                   "<script type=\"application/json\" id=\"replay-data\">" +
                   ScriptSafe(replay_json) + "</script>";
  page.scripts = {"three.min.js", "OrbitControls.js", "plot.js", "replay.js"};
  return RenderPage(page, mode);
}

}  // namespace simloid::viewer
