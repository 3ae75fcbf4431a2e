#include "master/web/server.h"

#include <charconv>
#include <fstream>
#include <sstream>

#include <httplib.h>

#include "common/json_io.h"
#include "master/broker/status.h"
#include "master/store/store.h"
#include "master/web/pages.h"
#include "viewer/viewer.h"

namespace simloid::web {

namespace {

void Send(httplib::Response& res, const Response& r) {
  res.status = r.status;
  res.set_header("Cache-Control", "no-store");
  res.set_content(r.body, r.content_type.c_str());
}

Response JsonError(int status, const std::string& message) {
  return {status, "application/json", DumpJson(Json{{"error", message}}, -1)};
}

bool ParseNumber(const std::string& text, uint64_t& out) {
  auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && p == text.data() + text.size();
}

}  // namespace

Result<std::pair<std::string, int>> ParseHttpAddress(const std::string& text) {
  std::string host = "127.0.0.1", port = text;
  if (const size_t colon = text.rfind(':'); colon != std::string::npos) {
    host = text.substr(0, colon);
    port = text.substr(colon + 1);
    if (host.empty()) host = "127.0.0.1";
  }
  uint64_t p = 0;
  if (!ParseNumber(port, p) || p > 65535)
    return MakeError("--http " + text +
                     ": expected HOST:PORT, e.g. 127.0.0.1:8080 (port 0 = any free port)");
  return std::pair<std::string, int>(host, static_cast<int>(p));
}

Result<std::unique_ptr<Server>> Server::Start(const ServerOptions& options) {
  auto address = ParseHttpAddress(options.http);
  if (!address.ok()) return address.error();
  std::unique_ptr<Server> s(new Server());
  s->options_ = options;
  s->http_ = std::make_unique<httplib::Server>();
  s->replays_ = std::make_unique<ReplayService>(options.replay);
  httplib::Server& http = *s->http_;
  const std::string db_path = options.db_path;
  PageContext ctx;
  ctx.live = options.live;
  ctx.source = db_path;
  ReplayService* replays = s->replays_.get();

  // Each handler opens the file afresh: a read-only connection per request costs well under a
  // millisecond and keeps no state that a damaged or rewritten file could poison.
  auto with_store = [db_path](httplib::Response& res, bool json_errors, const auto& body) {
    auto store = store::Store::Open(db_path, store::Store::Mode::kReadOnly);
    if (!store.ok()) {
      Send(res, json_errors ? JsonError(503, store.error().message)
                            : ErrorPage(503, "Database unavailable", store.error().message));
      return;
    }
    Send(res, body(**store));
  };
  auto flag = [](const httplib::Request& req, const char* name) {
    return req.has_param(name) && req.get_param_value(name) != "0";
  };

  http.Get("/", [=](const httplib::Request& req, httplib::Response& res) {
    with_store(res, false,
               [&](store::Store& st) { return RunsPage(st, ctx, flag(req, "fragment")); });
  });
  http.Get("/api/runs", [=](const httplib::Request&, httplib::Response& res) {
    with_store(res, true, [&](store::Store& st) -> Response {
      auto doc = master::StatusFromStore(st);
      if (!doc.ok()) return JsonError(503, doc.error().message);
      return {200, "application/json", DumpJson(*doc, -1)};
    });
  });
  http.Get(R"(/runs/([^/]+))", [=](const httplib::Request& req, httplib::Response& res) {
    const std::string run = req.matches[1];
    with_store(res, false, [&](store::Store& st) {
      return RunPage(st, run, flag(req, "logx"), ctx, flag(req, "fragment"));
    });
  });
  http.Get(R"(/runs/([^/]+)/plot\.svg)", [=](const httplib::Request& req, httplib::Response& res) {
    const std::string run = req.matches[1];
    with_store(res, false, [&](store::Store& st) -> Response {
      auto r = st.FindRun(run);
      if (!r.ok()) return ErrorPage(st.Runs().ok() ? 404 : 503, "Not found", r.error().message);
      auto svg = FitnessSvg(st, *r, flag(req, "logx"));
      if (!svg.ok()) return ErrorPage(503, "Database unavailable", svg.error().message);
      return {200, "image/svg+xml", *svg};
    });
  });
  http.Get(R"(/api/runs/([^/]+)/history)",
           [=](const httplib::Request& req, httplib::Response& res) {
             const std::string run = req.matches[1];
             with_store(res, true, [&](store::Store& st) { return HistoryJson(st, run); });
           });
  http.Get(
      R"(/runs/([^/]+)/generations/([^/]+)/individuals/([^/]+))",
      [=](const httplib::Request& req, httplib::Response& res) {
        uint64_t g = 0, i = 0;
        if (!ParseNumber(req.matches[2], g) || !ParseNumber(req.matches[3], i) || i > UINT32_MAX) {
          Send(res,
               ErrorPage(404, "Not found", "generation and individual are numbers: " + req.path));
          return;
        }
        const std::string run = req.matches[1];
        with_store(res, false, [&](store::Store& st) {
          return IndividualPage(st, run, g, static_cast<uint32_t>(i), ctx);
        });
      });
  http.Get(R"(/api/replay/([^/]+)/([^/]+)/([^/]+))", [=](const httplib::Request& req,
                                                         httplib::Response& res) {
    uint64_t g = 0, i = 0;
    if (!ParseNumber(req.matches[2], g) || !ParseNumber(req.matches[3], i) || i > UINT32_MAX) {
      Send(res, JsonError(404, "generation and individual are numbers: " + req.path));
      return;
    }
    const std::string run = req.matches[1];
    with_store(res, true, [&](store::Store& st) -> Response {
      int status = 404;
      auto found = FindIndividual(st, run, g, static_cast<uint32_t>(i), &status);
      if (!found.ok()) return JsonError(status, found.error().message);
      if (found->individual.status != store::ItemStatus::kDone)
        return JsonError(409, "individual " + std::to_string(i) + " of generation " +
                                  std::to_string(g) + " is " +
                                  store::StateName(found->individual.status) +
                                  ": nothing to replay yet");
      auto files = SetupFilesFromStore(st, found->run.setup_text);
      if (!files.ok()) return JsonError(500, files.error().message);
      ReplayRequest rq{found->run.setup_text, found->run.setup_hash, found->individual.genome,
                       found->individual.episode_seed, std::move(*files)};
      ReplayService::State state = replays->Request(rq);
      using K = ReplayService::State::Kind;
      if (state.kind == K::kReady) {
        std::ifstream in(state.path, std::ios::binary);
        std::stringstream text;
        text << in.rdbuf();
        return {200, "application/json", text.str()};
      }
      if (state.kind == K::kFailed) return JsonError(500, state.error);
      if (state.kind == K::kBusy) return JsonError(503, state.error);
      Json doc = Json::object();
      doc["state"] = state.kind == K::kRunning ? "simulating" : "queued";
      doc["position"] = static_cast<uint64_t>(state.ahead);
      return {202, "application/json", DumpJson(doc, -1)};
    });
  });
  http.Get(R"(/assets/([A-Za-z0-9_.-]+))", [](const httplib::Request& req, httplib::Response& res) {
    const std::string name = req.matches[1];
    std::string text(viewer::Asset(name));
    if (text.empty()) {
      auto three = viewer::ThreeJsFile(name);
      if (!three.ok()) {
        Send(res, ErrorPage(404, "Not found", "no asset named " + name));
        return;
      }
      text = std::move(*three);
    }
    res.set_header("Cache-Control", "max-age=3600");
    res.set_content(text, std::string(viewer::ContentType(name)).c_str());
  });
  // A view, never a control panel: anything but GET/HEAD is refused.
  auto refuse = [](const httplib::Request&, httplib::Response& res) {
    Send(res,
         ErrorPage(
             405, "Method not allowed",
             "this server only shows runs; change them with evo-ctl (pause, resume, stop, set)"));
  };
  http.Post(R"(/.*)", refuse);
  http.Put(R"(/.*)", refuse);
  http.Delete(R"(/.*)", refuse);
  http.Patch(R"(/.*)", refuse);
  http.set_error_handler([](const httplib::Request& req, httplib::Response& res) {
    if (res.status == 404 && res.body.empty())
      Send(res, ErrorPage(404, "Not found", "no page at " + req.path));
  });
  http.set_exception_handler(
      [](const httplib::Request&, httplib::Response& res, std::exception_ptr ep) {
        std::string what = "internal error";
        try {
          std::rethrow_exception(ep);
        } catch (const std::exception& e) {
          what = e.what();
        } catch (...) {
        }
        Send(res, ErrorPage(500, "Internal error", what));
      });

  const auto [host, port] = *address;
  int bound = port;
  if (port == 0) {
    bound = http.bind_to_any_port(host);
    if (bound <= 0) return MakeError("--http " + options.http + ": cannot listen on " + host);
  } else if (!http.bind_to_port(host, port)) {
    return MakeError("--http " + options.http + ": cannot listen on " + host + ":" +
                     std::to_string(port) + " (in use, or not an address of this machine)");
  }
  s->url_ = "http://" + (host.find(':') != std::string::npos ? "[" + host + "]" : host) + ":" +
            std::to_string(bound);
  s->thread_ = std::thread([&http] { http.listen_after_bind(); });
  return s;
}

void Server::Stop() {
  if (http_) http_->stop();
  if (thread_.joinable()) thread_.join();
}

Server::~Server() { Stop(); }

}  // namespace simloid::web
