#include "master/metrics/metrics.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <httplib.h>

namespace simloid::metrics {
namespace {

// Label values escape backslash, double quote and newline (exposition format).
std::string Label(const std::string& v) {
  std::string out;
  for (char c : v) {
    if (c == '\\')
      out += "\\\\";
    else if (c == '"')
      out += "\\\"";
    else if (c == '\n')
      out += "\\n";
    else
      out += c;
  }
  return out;
}

std::string Number(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "+Inf" : "-Inf";
  // The shortest text that reads back as the same double (0.001, not 0.00100000000000000002).
  char buf[32];
  for (int digits = 1; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

void Head(std::string& out, const char* name, const char* type, const char* help) {
  out += std::string("# HELP ") + name + " " + help + "\n# TYPE " + name + " " + type + "\n";
}

}  // namespace

void Metrics::AddEvaluation() {
  std::lock_guard lock(mu_);
  ++evaluations_;
}

void Metrics::AddRejected(const std::string& reason) {
  std::lock_guard lock(mu_);
  ++rejected_[reason];
}

void Metrics::AddLeaseExpired() {
  std::lock_guard lock(mu_);
  ++leases_expired_;
}

void Metrics::AddConnectionsRefused(uint64_t n) {
  std::lock_guard lock(mu_);
  connections_refused_ += n;
}

void Metrics::ObserveCommit(double seconds) {
  std::lock_guard lock(mu_);
  for (size_t k = 0; k < kCommitBuckets.size(); ++k)
    if (seconds <= kCommitBuckets[k]) ++commit_buckets_[k];
  ++commit_count_;
  commit_sum_ += seconds;
}

void Metrics::SetGauges(Gauges gauges) {
  std::lock_guard lock(mu_);
  gauges_ = std::move(gauges);
}

std::string Metrics::Render() {
  std::lock_guard lock(mu_);
  std::string out;
  Head(out, "simloid_evaluations_total", "counter", "Episode results that counted.");
  out += "simloid_evaluations_total " + std::to_string(evaluations_) + "\n";
  Head(out, "simloid_results_rejected_total", "counter",
       "Results dropped, by reason (stale, duplicate, not_leased, non_finite, episode_error).");
  for (const auto& [reason, n] : rejected_)
    out += "simloid_results_rejected_total{reason=\"" + Label(reason) + "\"} " + std::to_string(n) +
           "\n";
  Head(out, "simloid_leases_in_flight", "gauge", "Work items leased to workers now.");
  out += "simloid_leases_in_flight " + std::to_string(gauges_.leases_in_flight) + "\n";
  Head(out, "simloid_leases_expired_total", "counter", "Leases that ran out without a result.");
  out += "simloid_leases_expired_total " + std::to_string(leases_expired_) + "\n";
  Head(out, "simloid_workers_connected", "gauge", "Worker sessions attached now.");
  out += "simloid_workers_connected " + std::to_string(gauges_.workers_connected) + "\n";
  Head(out, "simloid_connections_refused_total", "counter",
       "CURVE connections whose key is not admitted (with --keys).");
  out += "simloid_connections_refused_total " + std::to_string(connections_refused_) + "\n";
  Head(out, "simloid_queue_depth", "gauge", "Individuals waiting for a worker, all runs.");
  out += "simloid_queue_depth " + std::to_string(gauges_.queue_depth) + "\n";
  Head(out, "simloid_run_generation", "gauge", "The generation a run is evaluating.");
  for (const RunGauges& r : gauges_.runs) {
    out += "simloid_run_generation{run=\"" + std::to_string(r.id) + "\",name=\"" + Label(r.name) +
           "\",state=\"" + Label(r.state) + "\"} " + std::to_string(r.generation) + "\n";
  }
  Head(out, "simloid_run_best_fitness", "gauge",
       "Best fitness of a run's last completed generation (higher is better).");
  for (const RunGauges& r : gauges_.runs) {
    if (!r.best_fitness) continue;
    out += "simloid_run_best_fitness{run=\"" + std::to_string(r.id) + "\",name=\"" + Label(r.name) +
           "\"} " + Number(*r.best_fitness) + "\n";
  }
  Head(out, "simloid_store_commit_seconds", "histogram",
       "Latency of one database commit (group commit: one fsync per batch).");
  for (size_t k = 0; k < kCommitBuckets.size(); ++k) {
    out += "simloid_store_commit_seconds_bucket{le=\"" + Number(kCommitBuckets[k]) + "\"} " +
           std::to_string(commit_buckets_[k]) + "\n";
  }
  out += "simloid_store_commit_seconds_bucket{le=\"+Inf\"} " + std::to_string(commit_count_) + "\n";
  out += "simloid_store_commit_seconds_sum " + Number(commit_sum_) + "\n";
  out += "simloid_store_commit_seconds_count " + std::to_string(commit_count_) + "\n";
  return out;
}

Result<std::unique_ptr<MetricsServer>> MetricsServer::Start(const std::string& address,
                                                            std::shared_ptr<Metrics> metrics) {
  const size_t colon = address.rfind(':');
  int port = -1;
  if (colon != std::string::npos && colon + 1 < address.size() &&
      address.find_first_not_of("0123456789", colon + 1) == std::string::npos &&
      address.size() - colon - 1 <= 5)
    port = std::stoi(address.substr(colon + 1));
  if (colon == 0 || port < 0 || port > 65535)
    return MakeError("--metrics " + address + ": expected HOST:PORT, e.g. 127.0.0.1:9464");
  std::string host = address.substr(0, colon);
  if (host.size() > 2 && host.front() == '[' && host.back() == ']')
    host = host.substr(1, host.size() - 2);

  std::unique_ptr<MetricsServer> s(new MetricsServer());
  s->metrics_ = std::move(metrics);
  s->server_ = std::make_unique<httplib::Server>();
  Metrics* m = s->metrics_.get();
  s->server_->Get("/metrics", [m](const httplib::Request&, httplib::Response& res) {
    res.set_content(m->Render(), "text/plain; version=0.0.4; charset=utf-8");
  });
  s->server_->Get("/healthz", [](const httplib::Request&, httplib::Response& res) {
    res.set_content("ok\n", "text/plain");
  });
  // Scrapers are few and slow clients must not pin threads for long.
  s->server_->set_read_timeout(5, 0);
  s->server_->set_write_timeout(5, 0);
  int bound = port;
  if (port == 0) {
    bound = s->server_->bind_to_any_port(host);
  } else if (!s->server_->bind_to_port(host, port)) {
    bound = -1;
  }
  if (bound <= 0) return MakeError("--metrics " + address + ": cannot listen there");
  s->address_ =
      (host.find(':') != std::string::npos ? "[" + host + "]" : host) + ":" + std::to_string(bound);
  s->thread_ = std::thread([srv = s->server_.get()] { srv->listen_after_bind(); });
  return s;
}

MetricsServer::~MetricsServer() {
  if (server_) server_->stop();
  if (thread_.joinable()) thread_.join();
}

}  // namespace simloid::metrics
