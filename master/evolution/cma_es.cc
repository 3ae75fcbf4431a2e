#include "master/evolution/cma_es.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/rng.h"
#include "common/seeds.h"

namespace simloid::evo {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// Condition number of C beyond which the run is numerically spent ([T] B.3 ConditionCov).
constexpr double kMaxCondition = 1e14;
// Stagnation and tolfun histories are bounded so that the state stored with every generation
// stays small; [IPOP] tracks up to 20,000 generations, far beyond what a gait run reaches.
constexpr size_t kHistoryCap = 1000;

double Reflect(double u) {
  // Mirror into [0, 1] with period 2: [1, 2] maps back onto [1, 0].
  double r = std::fmod(u, 2.0);
  if (r < 0) r += 2.0;
  return r <= 1.0 ? r : 2.0 - r;
}

double Median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const size_t h = v.size() / 2;
  return v.size() % 2 ? v[h] : 0.5 * (v[h - 1] + v[h]);
}

void PushBounded(google::protobuf::RepeatedField<double>* h, double v) {
  h->Add(v);
  if (static_cast<size_t>(h->size()) > kHistoryCap) h->erase(h->begin());
}

}  // namespace

uint32_t CmaEsOptimizer::DefaultLambda(size_t n) {
  // [T] table 1: lambda = 4 + floor(3 ln n).
  return 4 + static_cast<uint32_t>(std::floor(3 * std::log(static_cast<double>(n))));
}

CmaEsOptimizer::CmaEsOptimizer(const Setup& setup, std::span<const Gene> layout,
                               std::span<const double> base)
    : config_(setup.evolution().cma_es()),
      seed_(setup.seed()),
      layout_(layout.begin(), layout.end()),
      n_(layout.size()) {
  default_lambda_ = config_.lambda() ? config_.lambda() : DefaultLambda(n_);
  if (Status s = ValidateLayout(layout_); !s.ok()) {
    init_status_ = s;
    return;
  }
  const Init& init = setup.evolution().init();
  const bool from_base = init.type() == Init::GENOME_FILE || init.type() == Init::RUN_BEST;
  if (from_base && base.size() != n_) {
    init_status_ =
        MakeError("evolution.init: the starting genome has " + std::to_string(base.size()) +
                  " genes, the controller expects " + std::to_string(n_));
    return;
  }
  // The initial mean is the init block's genome ([T]: x0 is the user's best guess), so
  // incremental evolution (GENOME_FILE, RUN_BEST) starts CMA-ES where the last run ended.
  std::vector<double> mean(n_);
  for (size_t i = 0; i < n_; ++i) {
    double v;
    switch (init.type()) {
      case Init::CONTROLLER: v = layout_[i].init; break;
      case Init::GENOME_FILE:
      case Init::RUN_BEST: v = base[i]; break;
      default: v = init.mean(); break;
    }
    const double width = layout_[i].max - layout_[i].min;
    mean[i] = width > 0 ? std::clamp((v - layout_[i].min) / width, 0.0, 1.0) : 0.0;
  }
  state_.mutable_initial_mean()->Add(mean.begin(), mean.end());
  Reset(default_lambda_, config_.sigma0(), mean);
}

CmaEsOptimizer::Params CmaEsOptimizer::MakeParams(uint32_t lambda) const {
  Params p;
  const double n = static_cast<double>(n_);
  p.lambda = std::max<uint32_t>(lambda, 2);
  // mu = floor(lambda / 2) by default ([T] table 1); a configured mu keeps its ratio to lambda
  // across IPOP/BIPOP restarts.
  const double mu_ratio = config_.mu() ? static_cast<double>(config_.mu()) / default_lambda_ : 0.5;
  p.mu = std::clamp<uint32_t>(static_cast<uint32_t>(std::floor(mu_ratio * p.lambda)), 1, p.lambda);
  // w'_i = ln((lambda + 1) / 2) - ln i, i = 1..mu, normalized to sum 1 ([T] eq. (49) positive
  // part, [P] CMAESParameters); ln(mu + 1/2) when a larger mu would make weights <= 0.
  const double top = std::log(std::max(p.mu + 0.5, (p.lambda + 1) / 2.0));
  double sum = 0, sum2 = 0;
  for (uint32_t i = 0; i < p.mu; ++i) {
    p.weights.push_back(top - std::log(i + 1.0));
    sum += p.weights.back();
  }
  for (double& w : p.weights) {
    w /= sum;
    sum2 += w * w;
  }
  p.mueff = 1 / sum2;
  // [T] table 1.
  p.cs = (p.mueff + 2) / (n + p.mueff + 5);
  p.damps = 1 + 2 * std::max(0.0, std::sqrt((p.mueff - 1) / (n + 1)) - 1) + p.cs;
  p.cc = (4 + p.mueff / n) / (n + 4 + 2 * p.mueff / n);
  p.c1 = 2 / ((n + 1.3) * (n + 1.3) + p.mueff);
  p.cmu = std::min(1 - p.c1, 2 * (p.mueff - 2 + 1 / p.mueff) / ((n + 2) * (n + 2) + p.mueff));
  if (config_.separable()) {
    // [SEP]: a diagonal C learns (n + 2) / 3 times faster.
    p.c1 = std::min(1.0, p.c1 * (n + 2) / 3);
    p.cmu = std::min(1 - p.c1, p.cmu * (n + 2) / 3);
  }
  // E||N(0, I)|| ([T] p. 29).
  p.chi_n = std::sqrt(n) * (1 - 1 / (4 * n) + 1 / (21 * n * n));
  return p;
}

void CmaEsOptimizer::Reset(uint32_t lambda, double sigma, const std::vector<double>& mean) {
  params_ = MakeParams(lambda);
  state_.set_lambda(params_.lambda);
  state_.set_mu(params_.mu);
  state_.clear_mean();
  state_.mutable_mean()->Add(mean.begin(), mean.end());
  state_.set_sigma(sigma);
  state_.set_restart_sigma(sigma);
  SetCovariance(MatrixXd::Identity(static_cast<Eigen::Index>(n_), static_cast<Eigen::Index>(n_)));
  state_.clear_path_sigma();
  state_.clear_path_c();
  for (size_t i = 0; i < n_; ++i) {
    state_.add_path_sigma(0);
    state_.add_path_c(0);
  }
  state_.set_restart_generations(0);
  state_.set_restart_evaluations(0);
  state_.clear_best_history();
  state_.clear_median_history();
  Decompose();
}

MatrixXd CmaEsOptimizer::Covariance() const {
  const auto n = static_cast<Eigen::Index>(n_);
  MatrixXd c = MatrixXd::Zero(n, n);
  if (config_.separable()) {
    for (Eigen::Index i = 0; i < n; ++i) c(i, i) = state_.covariance(static_cast<int>(i));
    return c;
  }
  int k = 0;
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = i; j < n; ++j) c(i, j) = c(j, i) = state_.covariance(k++);
  return c;
}

void CmaEsOptimizer::SetCovariance(const MatrixXd& c) {
  state_.clear_covariance();
  const auto n = static_cast<Eigen::Index>(n_);
  if (config_.separable()) {
    for (Eigen::Index i = 0; i < n; ++i) state_.add_covariance(c(i, i));
    return;
  }
  // Upper triangle only: C stays exactly symmetric by construction.
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = i; j < n; ++j) state_.add_covariance(c(i, j));
}

void CmaEsOptimizer::Decompose() {
  const auto n = static_cast<Eigen::Index>(n_);
  VectorXd eig(n);
  if (config_.separable()) {
    b_ = MatrixXd::Identity(n, n);
    for (Eigen::Index i = 0; i < n; ++i) eig(i) = state_.covariance(static_cast<int>(i));
  } else {
    Eigen::SelfAdjointEigenSolver<MatrixXd> solver(Covariance());
    b_ = solver.eigenvectors();
    eig = solver.eigenvalues();
  }
  // Round-off can make tiny eigenvalues zero or negative; ConditionCov stops long before the
  // floor matters.
  const double floor = std::max(eig.maxCoeff(), 0.0) * 1e-20 + std::numeric_limits<double>::min();
  d_.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) d_(i) = std::sqrt(std::max(eig(i), floor));
}

MatrixXd CmaEsOptimizer::Sample(uint64_t generation) const {
  const auto n = static_cast<Eigen::Index>(n_);
  const uint32_t lambda = state_.lambda();
  VectorXd m(n);
  for (Eigen::Index i = 0; i < n; ++i) m(i) = state_.mean(static_cast<int>(i));
  MatrixXd x(n, lambda);
  VectorXd z(n);
  for (uint32_t k = 0; k < lambda; ++k) {
    if (config_.mirrored() && k % 2 == 1) {
      // [MIR]: the odd sample mirrors the even one through the mean.
      x.col(k) = 2 * m - x.col(k - 1);
      continue;
    }
    Rng rng(DeriveSeed(seed_, generation, k, kSeedPurposeSample));
    for (Eigen::Index i = 0; i < n; ++i) z(i) = rng.Normal();
    // [T] eq. (38)-(40): x = m + sigma B D z.
    x.col(k) = m + state_.sigma() * (b_ * d_.cwiseProduct(z));
  }
  return x;
}

std::vector<double> CmaEsOptimizer::ToGenome(const VectorXd& u) const {
  std::vector<double> g(n_);
  for (size_t i = 0; i < n_; ++i) {
    const Gene& gene = layout_[i];
    g[i] = gene.max > gene.min ? std::clamp(gene.min + (gene.max - gene.min) *
                                                           Reflect(u(static_cast<Eigen::Index>(i))),
                                            gene.min, gene.max)
                               : gene.min;
  }
  return g;
}

std::vector<double> CmaEsOptimizer::MeanGenome() const {
  VectorXd m(static_cast<Eigen::Index>(n_));
  for (size_t i = 0; i < n_; ++i)
    m(static_cast<Eigen::Index>(i)) = state_.mean(static_cast<int>(i));
  return ToGenome(m);
}

Result<std::vector<Individual>> CmaEsOptimizer::Ask(uint64_t generation) {
  if (!init_status_.ok()) return init_status_.error();
  if (state_.finished()) return MakeError("CMA-ES has stopped (" + state_.last_stop() + ")");
  const MatrixXd x = Sample(generation);
  std::vector<Individual> out(x.cols());
  for (Eigen::Index k = 0; k < x.cols(); ++k) {
    out[k].genome = ToGenome(x.col(k));
    out[k].origin = Origin::kSample;
  }
  return out;
}

void CmaEsOptimizer::Tell(uint64_t generation, std::span<const std::vector<double>> genomes,
                          std::span<const double> fitness) {
  (void)genomes;  // the unreflected samples are regenerated: the optimizer needs those
  const auto n = static_cast<Eigen::Index>(n_);
  const Params& p = params_;
  const MatrixXd x = Sample(generation);
  const std::vector<uint32_t> ranked = Rank(fitness);  // best (highest) first, NaN last

  VectorXd m_old(n);
  for (Eigen::Index i = 0; i < n; ++i) m_old(i) = state_.mean(static_cast<int>(i));
  const double sigma = state_.sigma();
  // [T] eq. (41): m = sum_i w_i x_{i:lambda}.
  VectorXd m = VectorXd::Zero(n);
  for (uint32_t i = 0; i < p.mu; ++i) m += p.weights[i] * x.col(ranked[i]);
  const VectorXd y_w = (m - m_old) / sigma;

  // [T] eq. (43): p_sigma with C^(-1/2) = B D^-1 B^T.
  VectorXd ps(n), pc(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    ps(i) = state_.path_sigma(static_cast<int>(i));
    pc(i) = state_.path_c(static_cast<int>(i));
  }
  const VectorXd c_inv_sqrt_y = b_ * (b_.transpose() * y_w).cwiseQuotient(d_);
  ps = (1 - p.cs) * ps + std::sqrt(p.cs * (2 - p.cs) * p.mueff) * c_inv_sqrt_y;
  const uint64_t g = state_.restart_generations() + 1;
  // [T] eq. (45) and its h_sigma footnote: stall the rank-one path while sigma grows fast.
  const double ps_norm = ps.norm();
  const bool hsig = ps_norm / std::sqrt(1 - std::pow(1 - p.cs, 2.0 * static_cast<double>(g))) <
                    (1.4 + 2 / (static_cast<double>(n) + 1)) * p.chi_n;
  pc = (1 - p.cc) * pc + (hsig ? std::sqrt(p.cc * (2 - p.cc) * p.mueff) : 0.0) * y_w;

  // [T] eq. (47) with positive weights (sum w = 1) and delta(h_sigma).
  const double delta = (1 - (hsig ? 1.0 : 0.0)) * p.cc * (2 - p.cc);
  MatrixXd c = Covariance();
  c *= 1 + p.c1 * delta - p.c1 - p.cmu;
  c += p.c1 * pc * pc.transpose();
  for (uint32_t i = 0; i < p.mu; ++i) {
    const VectorXd y = (x.col(ranked[i]) - m_old) / sigma;
    c += p.cmu * p.weights[i] * y * y.transpose();
  }
  // [T] eq. (44); the exponent is capped at 1 as in [P], so one generation at most multiplies
  // sigma by e.
  const double new_sigma =
      sigma * std::exp(std::min(1.0, (p.cs / p.damps) * (ps_norm / p.chi_n - 1)));

  state_.clear_mean();
  state_.mutable_mean()->Add(m.data(), m.data() + n);
  state_.clear_path_sigma();
  state_.mutable_path_sigma()->Add(ps.data(), ps.data() + n);
  state_.clear_path_c();
  state_.mutable_path_c()->Add(pc.data(), pc.data() + n);
  state_.set_sigma(new_sigma);
  SetCovariance(c);
  Decompose();

  const uint64_t lambda = state_.lambda();
  state_.set_restart_generations(g);
  state_.set_restart_evaluations(state_.restart_evaluations() + lambda);
  state_.set_evaluations(state_.evaluations() + lambda);
  if (state_.restarts() > 0) {
    // BIPOP's budgets; the first run (default lambda) belongs to neither regime.
    if (state_.small_regime())
      state_.set_small_evaluations(state_.small_evaluations() + lambda);
    else
      state_.set_large_evaluations(state_.large_evaluations() + lambda);
  }

  // Costs (CMA-ES minimizes -fitness), best first; a failed individual costs +inf.
  std::vector<double> costs;
  for (uint32_t k : ranked)
    costs.push_back(std::isnan(fitness[k]) ? std::numeric_limits<double>::infinity() : -fitness[k]);
  PushBounded(state_.mutable_best_history(), costs.front());
  PushBounded(state_.mutable_median_history(), Median(costs));

  std::string why;
  if (config_.max_evaluations() && state_.evaluations() >= config_.max_evaluations()) {
    state_.set_finished(true);
    state_.set_last_stop("max_evaluations");
    return;
  }
  why = CheckStop(generation, m_old, costs);
  if (why.empty()) return;
  if (config_.restarts() == CmaEs::NONE || state_.restarts() >= config_.max_restarts()) {
    state_.set_finished(true);
    state_.set_last_stop(why);
    return;
  }
  Restart(generation + 1, why);
}

std::string CmaEsOptimizer::CheckStop(uint64_t generation, const VectorXd& mean_before,
                                      std::span<const double> costs) {
  (void)mean_before;
  const auto n = static_cast<Eigen::Index>(n_);
  const double sigma = state_.sigma();
  const uint64_t g = state_.restart_generations();
  const double lambda = state_.lambda();
  VectorXd m(n), pc(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    m(i) = state_.mean(static_cast<int>(i));
    pc(i) = state_.path_c(static_cast<int>(i));
  }
  if (!std::isfinite(sigma) || !d_.allFinite()) return "conditioncov";
  // [T] B.3 ConditionCov.
  const double cond = d_.maxCoeff() / d_.minCoeff();
  if (cond * cond > kMaxCondition) return "conditioncov";
  // [T] B.3 TolX: every sigma sqrt(C_ii) and every sigma p_c,i below tolx.
  bool small = true;
  for (Eigen::Index i = 0; i < n && small; ++i) {
    double cii = config_.separable() ? d_(i) * d_(i) : 0;
    if (!config_.separable())
      for (Eigen::Index k = 0; k < n; ++k) cii += b_(i, k) * b_(i, k) * d_(k) * d_(k);
    small = sigma * std::sqrt(cii) < config_.tolx() && sigma * std::abs(pc(i)) < config_.tolx();
  }
  if (small) return "tolx";
  // [T] B.3 TolFun: the best costs of the last 10 + ceil(30 n / lambda) generations and all of
  // this generation within tolfun.
  const size_t fun_window =
      10 + static_cast<size_t>(std::ceil(30.0 * static_cast<double>(n) / lambda));
  const auto& best = state_.best_history();
  if (static_cast<size_t>(best.size()) >= fun_window && std::isfinite(costs.back())) {
    double lo = costs.front(), hi = costs.back();
    for (size_t k = best.size() - fun_window; k < static_cast<size_t>(best.size()); ++k) {
      lo = std::min(lo, best[static_cast<int>(k)]);
      hi = std::max(hi, best[static_cast<int>(k)]);
    }
    if (hi - lo < config_.tolfun()) return "tolfun";
  }
  // [T] B.3 NoEffectAxis: 0.1 sigma along principal axis (g mod n) leaves m unchanged.
  {
    const Eigen::Index axis = static_cast<Eigen::Index>(generation % n_);
    const VectorXd moved = m + 0.1 * sigma * d_(axis) * b_.col(axis);
    if (moved == m) return "noeffectaxis";
  }
  // [T] B.3 NoEffectCoord: 0.2 sigma sqrt(C_ii) leaves m_i unchanged, for any i.
  for (Eigen::Index i = 0; i < n; ++i) {
    double cii = 0;
    for (Eigen::Index k = 0; k < n; ++k) cii += b_(i, k) * b_(i, k) * d_(k) * d_(k);
    if (m(i) + 0.2 * sigma * std::sqrt(cii) == m(i)) return "noeffectcoord";
  }
  // [BIPOP] MaxIter per restart: 100 + 50 (n + 3)^2 / sqrt(lambda).
  const double nn = static_cast<double>(n) + 3;
  if (static_cast<double>(g) > 100 + 50 * nn * nn / std::sqrt(lambda)) return "maxiter";
  // [IPOP] Stagnation: over the last 20 % of the generations (at least 120 + 30 n / lambda),
  // the median of the newest 30 % of the best and of the median costs is no better than the
  // median of the oldest 30 %.
  const size_t min_window = 120 + static_cast<size_t>(30.0 * static_cast<double>(n) / lambda);
  if (g >= min_window && min_window <= kHistoryCap) {
    const size_t window = std::min<size_t>(
        kHistoryCap,
        std::max<size_t>(min_window, static_cast<size_t>(0.2 * static_cast<double>(g))));
    auto stalled = [&](const google::protobuf::RepeatedField<double>& h) {
      const size_t size = std::min<size_t>(window, static_cast<size_t>(h.size()));
      const size_t part = std::max<size_t>(1, static_cast<size_t>(0.3 * static_cast<double>(size)));
      std::vector<double> old_part(h.end() - static_cast<int>(size),
                                   h.end() - static_cast<int>(size - part));
      std::vector<double> new_part(h.end() - static_cast<int>(part), h.end());
      return Median(new_part) >= Median(old_part);
    };
    if (stalled(state_.best_history()) && stalled(state_.median_history())) return "stagnation";
  }
  return "";
}

void CmaEsOptimizer::Restart(uint64_t next_generation, const std::string& why) {
  Rng rng(DeriveSeed(seed_, next_generation, 0, kSeedPurposeRestart));
  state_.set_restarts(state_.restarts() + 1);
  state_.set_restart_started_at(next_generation);
  state_.set_last_stop(why);
  uint32_t lambda = default_lambda_;
  double sigma = config_.sigma0();
  if (config_.restarts() == CmaEs::IPOP) {
    // [IPOP]: lambda doubles with every restart.
    lambda = state_.lambda() * 2;
  } else {
    // [BIPOP]: the regime that has used less of the budget goes next. Large: lambda_def
    // 2^(large restarts), sigma0. Small: lambda_def (lambda_large / (2 lambda_def))^(U^2),
    // sigma0 10^(-2U), U uniform in [0, 1).
    const bool large = state_.large_evaluations() <= state_.small_evaluations();
    state_.set_small_regime(!large);
    if (large) {
      state_.set_large_restarts(state_.large_restarts() + 1);
      lambda = default_lambda_ << state_.large_restarts();
    } else {
      const double u1 = rng.Uniform(), u2 = rng.Uniform();
      const double large_lambda = static_cast<double>(default_lambda_ << state_.large_restarts());
      lambda = std::max<uint32_t>(
          2, static_cast<uint32_t>(std::floor(
                 default_lambda_ * std::pow(0.5 * large_lambda / default_lambda_, u1 * u1))));
      sigma = config_.sigma0() * std::pow(10.0, -2 * u2);
    }
  }
  std::vector<double> mean(state_.initial_mean().begin(), state_.initial_mean().end());
  if (config_.restart_mean() == CmaEs::UNIFORM)
    for (double& v : mean) v = rng.Uniform();
  Reset(lambda, sigma, mean);
}

std::string CmaEsOptimizer::SaveState() const {
  std::string bytes;
  state_.SerializeToString(&bytes);
  return bytes;
}

Status CmaEsOptimizer::LoadState(const std::string& bytes) {
  CmaEsState s;
  if (!s.ParseFromString(bytes)) return MakeError("CMA-ES state: not a CmaEsState message");
  const size_t cov = config_.separable() ? n_ : n_ * (n_ + 1) / 2;
  if (static_cast<size_t>(s.mean_size()) != n_ || static_cast<size_t>(s.path_sigma_size()) != n_ ||
      static_cast<size_t>(s.path_c_size()) != n_ ||
      static_cast<size_t>(s.initial_mean_size()) != n_ ||
      static_cast<size_t>(s.covariance_size()) != cov || s.lambda() < 2 || s.mu() < 1 ||
      s.mu() > s.lambda() || !(s.sigma() > 0)) {
    return MakeError("CMA-ES state: sizes do not match " + std::to_string(n_) + " genes" +
                     (config_.separable() ? " (separable)" : ""));
  }
  state_ = std::move(s);
  params_ = MakeParams(state_.lambda());
  if (params_.mu != state_.mu()) return MakeError("CMA-ES state: mu does not match the setup");
  Decompose();
  init_status_ = Status::Ok();
  return Status::Ok();
}

OptimizerInfo CmaEsOptimizer::Info() const {
  OptimizerInfo info;
  info.algorithm = "CMA_ES";
  info.sigma = state_.sigma();
  info.restarts = state_.restarts();
  if (state_.restarts() > 0) info.restart_reason = state_.last_stop();
  return info;
}

}  // namespace simloid::evo
