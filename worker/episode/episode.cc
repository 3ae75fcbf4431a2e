#include "worker/episode/episode.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <mutex>
#include <ostream>

#include "common/rng.h"
#include "common/seeds.h"
#include "common/setup_files.h"
#include "common/setup_loader.h"
#include "worker/controllers/controller_registry.h"
#include "worker/episode/episode_runner.h"
#include "worker/episode/replay.h"
#include "worker/robot/ax12.h"
#include "worker/robot/setup_model.h"
#include "worker/tasks/step_rule.h"
#include "worker/tasks/task_registry.h"

namespace simloid {

namespace {

double Seconds(std::chrono::steady_clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

// Whole steps in `seconds` of `step` length; rounding guards against 25/0.01 = 2499.9999.
uint64_t StepsIn(double seconds, double step) {
  return static_cast<uint64_t>(std::llround(seconds / step));
}

// Heading of a rotation about world z, and its x/y axes flattened onto the floor.
double Yaw(const Eigen::Matrix3d& r) { return std::atan2(r(1, 0), r(0, 0)); }
Eigen::Vector3d Flat(Eigen::Vector3d v) {
  v.z() = 0;
  double n = v.norm();
  return n > 1e-12 ? Eigen::Vector3d(v / n) : Eigen::Vector3d(1, 0, 0);
}

}  // namespace

Result<std::shared_ptr<const sim::RobotModel>> RobotModelForSetup(const Setup& setup) {
  static std::mutex mutex;
  static std::map<std::string, std::shared_ptr<const sim::RobotModel>> cache;
  const std::string& field = setup.robot().model();
  // By content hash when the setup came from a master, else by path on this machine.
  const std::string path = IsFileRef(field) ? field : ResolveModelPath(field);
  std::lock_guard<std::mutex> lock(mutex);
  if (auto it = cache.find(path); it != cache.end()) return it->second;
  auto model = sim::LoadSetupRobotModel(field);
  if (!model) return model.error();
  // What the file carried that is not simulated, once per model and process (the robot
  // library has no logger; stdout belongs to the commands' results).
  for (const auto& note : (*model)->notes()) {
    std::fprintf(stderr, "note: %s: %s\n", path.c_str(), note.c_str());
  }
  cache.emplace(path, *model);
  return *model;
}

Result<std::unique_ptr<EpisodeRunner>> EpisodeRunner::Create(const Setup& setup,
                                                             std::span<const double> genome,
                                                             uint64_t episode_seed) {
  return Create(setup, episode_seed, [&](const Setup& episode_setup, const sim::World& world) {
    return CreateController(episode_setup, world.servo_names(), genome);
  });
}

Result<std::unique_ptr<EpisodeRunner>> EpisodeRunner::Create(
    const Setup& setup, uint64_t episode_seed, const ControllerFactory& make_controller) {
  std::unique_ptr<EpisodeRunner> r(new EpisodeRunner());
  r->setup_ = setup;
  auto model = RobotModelForSetup(setup);
  if (!model) return model.error();
  r->model_ = *model;
  // Randomized worlds (setup.randomization): this episode's draw, a function of its seed.
  sim::WorldDraw draw =
      sim::DrawWorld(setup, episode_seed, static_cast<int>(r->model_->servos().size()),
                     static_cast<int>(r->model_->links().size()));
  r->setup_ = draw.setup;
  auto world = sim::World::Create(draw.setup, r->model_, episode_seed, draw.variation);
  if (!world) return world.error();
  r->noise_ = draw.noise;
  r->world_ = std::move(*world);
  auto controller = make_controller(draw.setup, *r->world_);
  if (!controller) return controller.error();
  r->controller_ = std::move(*controller);
  r->integrate_gyro_ = r->controller_->reads_heading();
  auto task = CreateTask(setup);
  if (!task) return task.error();
  r->task_ = std::move(*task);

  r->step_seconds_ = draw.setup.simulation().step_seconds();
  r->init_steps_ = StepsIn(setup.task().init_seconds(), r->step_seconds_);
  r->total_steps_ = r->init_steps_ + StepsIn(setup.task().episode_seconds(), r->step_seconds_);
  double period = r->controller_->update_period_seconds();
  // Net updates are counted in physics steps so the schedule is exact and repeatable;
  // §4.3.5 advises a step length that divides the update period.
  r->controller_every_ = period > 0 ? std::max<uint64_t>(1, StepsIn(period, r->step_seconds_)) : 1;
  r->wall_limit_seconds_ = setup.task().wall_limit_seconds();

  size_t n = static_cast<size_t>(r->world_->num_servos());
  r->start_pose_.assign(n, 0.0);
  r->targets_.assign(n, 0.0);
  r->positions_.assign(n, 0.0);
  r->init_offset_ = draw.variation.initial_pose_offset_rad;
  r->init_offset_.resize(n, 0.0);
  r->score_after_init_ = setup.task().score_after_init();
  r->scoring_ = r->init_steps_ == 0 || setup.task().score_init_phase();
  const std::string& type = setup.task().type();
  r->step_rule_active_ = (type == "forward" || type == "sideways" || type == "turn") &&
                         StepRuleActive(setup.task().step_rule());
  r->energy_penalty_ = setup.task().energy_penalty_per_j();
  r->weight_aborted_by_time_ = setup.task().weight_aborted_by_time();
  for (const auto& link : r->model_->links()) r->weight_n_ += link.mass;
  r->weight_n_ *= setup.simulation().gravity();
  r->wall_start_ = std::chrono::steady_clock::now();
  return r;
}

void EpisodeRunner::Start() {
  if (started_) return;
  started_ = true;
  // The starting pose is the controller's output at t = 0 (§4.2.3, init phase).
  UpdateController();
  start_pose_ = targets_;
  targets_ = init_offset_;
  if (init_steps_ == 0) targets_ = start_pose_;
  in_flight_.assign(static_cast<size_t>(noise_.latency_steps) + 1, start_pose_);
  // Honest scoring (issue 7): the fall, line and circle references are the robot as it stands
  // at t = 0, before the init phase, so a robot that collapses or turns away while blending
  // into its start pose is scored as such. score_after_init keeps the first rule (references
  // at the end of the init phase) for results from before it.
  if (!score_after_init_ || init_steps_ == 0) task_->Begin(Observe());
  start_feet_ = world_->feet_midpoint();
  TrackGait();
  world_->SetTargets(targets_);
}

bool EpisodeRunner::controller_due() const {
  return started_ && !done_ && step_ >= init_steps_ &&
         (step_ - init_steps_) % controller_every_ == 0;
}

double EpisodeRunner::controller_time() const {
  return static_cast<double>(step_ - std::min(step_, init_steps_)) * step_seconds_;
}

const ControllerInputs& EpisodeRunner::controller_inputs() {
  if (inputs_fresh_) return inputs_;
  inputs_fresh_ = true;
  // Readout noise (randomized worlds) is drawn from a stream of (episode noise seed, step), not
  // from one running stream: a caller that reads the inputs at other steps than the controller
  // does (evo-worker serve's `sensors`) then sees the same values and changes no later draw.
  const bool noisy = noise_.angle_sigma_units > 0 || noise_.accelerometer_sigma > 0;
  Rng noise(noisy ? DeriveSeed(noise_.seed, step_, 0, kSeedPurposeSensorNoise) : 0);
  for (size_t i = 0; i < positions_.size(); ++i) {
    int units = world_->present_position_units(static_cast<int>(i));
    // Whole AX-12 units, as the servo reports.
    if (noise_.angle_sigma_units > 0)
      units += static_cast<int>(std::lround(noise_.angle_sigma_units * noise.Normal()));
    positions_[i] = sim::Ax12UnitsToRad(units);
  }
  inputs_.time = controller_time();
  inputs_.servo_positions_rad = positions_;
  const auto acc = world_->accelerometers();
  accel_.assign(acc.begin(), acc.end());
  if (noise_.accelerometer_sigma > 0)
    for (double& a : accel_)
      a = std::clamp(a + noise_.accelerometer_sigma * noise.Normal(), -1.0, 1.0);
  inputs_.accelerometers = accel_;
  inputs_.left_foot_contact = world_->left_foot_contact();
  inputs_.right_foot_contact = world_->right_foot_contact();
  inputs_.heading_rad = heading_rad_;
  return inputs_;
}

// A rate gyro on the pelvis reads the angular velocity about the pelvis's own up axis; its
// readings are summed every physics step (the controller may run less often), for a controller
// that reads them: an open-loop gait's physics step does no gyro work. Noise has a stream
// of its own per step (index 1), so it shifts no readout-noise draw.
void EpisodeRunner::IntegrateGyro() {
  double rate =
      world_->hip_angular_velocity().dot(world_->hip_rotation().col(2)) + noise_.gyro_bias_rad_s;
  if (noise_.gyro_sigma_rad_s > 0)
    rate += noise_.gyro_sigma_rad_s *
            Rng(DeriveSeed(noise_.seed, step_, 1, kSeedPurposeSensorNoise)).Normal();
  heading_rad_ += rate * step_seconds_;
}

void EpisodeRunner::UpdateController() { controller_->Compute(controller_inputs(), targets_); }

TaskObservation EpisodeRunner::Observe() const {
  TaskObservation o;
  o.time = static_cast<double>(step_ - std::min(step_, init_steps_)) * step_seconds_;
  o.hip = world_->hip_position();
  o.feet_midpoint = world_->feet_midpoint();
  Eigen::Matrix3d r = world_->hip_rotation();
  o.hip_yaw = Yaw(r);
  o.forward_axis = Flat(r.col(0));
  // +y is the robot's left (URDF convention), so its right is -y.
  o.right_axis = Flat(-r.col(1));
  o.up_axis = r.col(2);
  return o;
}

// Latency (randomized worlds): the servos get the targets of `latency_steps` steps ago.
void EpisodeRunner::SendTargets() {
  if (in_flight_.size() <= 1) {
    world_->SetTargets(targets_);
    return;
  }
  in_flight_[in_flight_next_] = targets_;
  in_flight_next_ = (in_flight_next_ + 1) % in_flight_.size();
  world_->SetTargets(in_flight_[in_flight_next_]);
}

// One sample of the gait figures per physics step, after the step (a sample is in the
// controller phase when the step that led to it was). Reads poses only: no physics state moves.
void EpisodeRunner::TrackGait() {
  gait::GaitSample s;
  s.time = static_cast<double>(step_) * step_seconds_;
  s.controller_phase = step_ > init_steps_;
  const sim::World::Sole left = world_->left_sole(), right = world_->right_sole();
  auto foot = [](const sim::World::Sole& sole, bool contact) {
    gait::FootSample f;
    f.contact = contact;
    f.lowest_z = sole.lowest_z;
    f.sole_xy = sole.center.head<2>();
    f.sole_yaw = sole.yaw;
    return f;
  };
  s.left = foot(left, world_->left_foot_contact());
  s.right = foot(right, world_->right_foot_contact());
  s.midpoint_xy = 0.5 * (s.left.sole_xy + s.right.sole_xy);
  s.hip_height = world_->hip_position().z();
  const Eigen::Matrix3d r = world_->hip_rotation();
  s.up_axis = r.col(2);
  s.pelvis_yaw = Yaw(r);
  gait_.Add(s);
}

void EpisodeRunner::AccumulateCost() {
  for (int i = 0; i < world_->num_servos(); ++i) {
    const double p = world_->motor_torque(i) * world_->present_speed_rad_s(i);
    peak_power_ = std::max(peak_power_, p);
    energy_ += std::abs(p) * step_seconds_;
    saturated_steps_ += world_->torque_saturated(i) ? 1 : 0;
  }
  servo_steps_ += static_cast<uint64_t>(world_->num_servos());
}

bool EpisodeRunner::Step() {
  if (done_) return false;
  if (!started_) Start();
  if (step_ < init_steps_) {
    // Blend linearly from the zero pose (plus a randomized world's offset) to the start pose.
    double s = static_cast<double>(step_ + 1) / static_cast<double>(init_steps_);
    for (size_t i = 0; i < targets_.size(); ++i)
      targets_[i] = s * start_pose_[i] + (1 - s) * init_offset_[i];
    world_->SetTargets(targets_);
  } else {
    if ((step_ - init_steps_) % controller_every_ == 0) UpdateController();
    if (in_flight_.size() > 1 || (step_ - init_steps_) % controller_every_ == 0) SendTargets();
  }
  world_->Step();
  if (integrate_gyro_) IntegrateGyro();
  ++step_;
  inputs_fresh_ = false;
  AccumulateCost();

  if (world_->Unstable()) {
    done_ = aborted_ = true;
    abort_reason_ = "unstable";
    return false;
  }
  TrackGait();
  if (score_after_init_ && step_ == init_steps_) task_->Begin(Observe());
  if (!score_after_init_ || step_ > init_steps_) {
    TaskObservation o = Observe();
    if (scoring_) fitness_ = task_->Fitness(o);
    if (auto reason = task_->Check(o)) {
      done_ = aborted_ = true;
      abort_reason_ = *reason;
      return false;
    }
  }
  // The end of the init phase: the score counts from here (the first rule's Begin above has
  // just set its references here too, so the call changes nothing there).
  if (!scoring_ && step_ == init_steps_) {
    task_->BeginScoring(Observe());
    scoring_ = true;
  }
  // The clock is read rarely: it only guards against pathological genomes.
  if (wall_limit_seconds_ > 0 && (step_ & 255) == 0 &&
      Seconds(std::chrono::steady_clock::now() - wall_start_) > wall_limit_seconds_) {
    done_ = aborted_ = true;
    abort_reason_ = "wall_limit";
    return false;
  }
  if (step_ >= total_steps_) {
    done_ = true;
    return false;
  }
  return true;
}

EpisodeResult EpisodeRunner::result() const {
  EpisodeResult r;
  r.task_fitness = fitness_;
  r.peak_power_w = peak_power_;
  r.energy_j = energy_;
  r.torque_saturation = servo_steps_ ? static_cast<double>(saturated_steps_) / servo_steps_ : 0;
  const Eigen::Vector3d feet = world_->feet_midpoint() - start_feet_;
  const double distance = std::hypot(feet.x(), feet.y());
  r.cost_of_transport = distance >= 1e-3 && weight_n_ > 0
                            ? energy_ / (weight_n_ * distance)
                            : std::numeric_limits<double>::quiet_NaN();
  r.gait = gait_.Figures();
  // Only walking scores (task.step_rule): a positive locomotion score keeps the share the
  // gait figures earn; a score <= 0 is left alone, as by weight_aborted_by_time below.
  double score = fitness_;
  if (step_rule_active_ && score > 0) {
    r.step_factor = StepFactor(setup_.task().step_rule(), r.gait);
    score *= r.step_factor;
  }
  r.fitness = energy_penalty_ > 0 ? score - energy_penalty_ * energy_ : score;
  if (weight_aborted_by_time_ && aborted_ && r.fitness > 0 && total_steps_ > 0) {
    r.fitness *= std::min(1.0, static_cast<double>(step_) / static_cast<double>(total_steps_));
  }
  r.steps = step_;
  r.sim_seconds = static_cast<double>(step_) * step_seconds_;
  r.aborted = aborted_;
  r.abort_reason = abort_reason_;
  r.wall_seconds = Seconds(std::chrono::steady_clock::now() - wall_start_);
  return r;
}

void EpisodeRunner::WriteTraceHeader(std::ostream& out) const {
  out << "t";
  for (const auto& name : world_->servo_names())
    out << ',' << name << ".target," << name << ".angle";
  out << ",hip_x,hip_y,hip_z,hip_yaw,feet_x,feet_y";
  auto acc = world_->accelerometers();
  for (size_t i = 0; i < acc.size(); ++i) out << ",accel" << i / 2 << (i % 2 ? ".y" : ".x");
  out << ",left_contact,right_contact";
  for (const auto& name : world_->servo_names()) out << ',' << name << ".torque";
  out << '\n';
}

void EpisodeRunner::WriteTraceRow(std::ostream& out) const {
  char buf[32];
  auto num = [&](double v) {
    std::snprintf(buf, sizeof(buf), "%.9g", v);
    out << buf;
  };
  num(static_cast<double>(step_) * step_seconds_);
  for (int i = 0; i < world_->num_servos(); ++i) {
    out << ',';
    num(world_->target_rad(i));
    out << ',';
    num(world_->angle_rad(i));
  }
  Eigen::Vector3d hip = world_->hip_position();
  for (int k = 0; k < 3; ++k) {
    out << ',';
    num(hip[k]);
  }
  const Eigen::Vector3d feet = world_->feet_midpoint();
  for (double v : {Yaw(world_->hip_rotation()), feet.x(), feet.y()}) {
    out << ',';
    num(v);
  }
  for (double a : world_->accelerometers()) {
    out << ',';
    num(a);
  }
  out << ',' << world_->left_foot_contact() << ',' << world_->right_foot_contact();
  for (int i = 0; i < world_->num_servos(); ++i) {
    out << ',';
    num(world_->motor_torque(i));
  }
  out << '\n';
}

Result<EpisodeResult> RunEpisode(const Setup& setup, std::span<const double> genome,
                                 uint64_t episode_seed, const EpisodeOptions& options) {
  if (IsAnalyticTask(setup.task().type())) {
    auto start = std::chrono::steady_clock::now();
    auto fitness = EvaluateAnalyticTask(setup, genome);
    if (!fitness) return MakeError("task." + setup.task().type() + ": cannot score this genome");
    EpisodeResult r;
    r.fitness = *fitness;
    r.wall_seconds = Seconds(std::chrono::steady_clock::now() - start);
    return r;
  }
  auto runner = EpisodeRunner::Create(setup, genome, episode_seed);
  if (!runner) return runner.error();
  EpisodeRunner& r = **runner;
  r.Start();
  if (options.trace != nullptr) {
    r.WriteTraceHeader(*options.trace);
    r.WriteTraceRow(*options.trace);
  }
  if (options.replay != nullptr) options.replay->Begin(r);
  bool more = true;
  while (more) {
    more = r.Step();
    if (options.replay != nullptr) options.replay->AfterStep(r);
    if (more && options.trace != nullptr) r.WriteTraceRow(*options.trace);
  }
  if (options.trace != nullptr) r.WriteTraceRow(*options.trace);
  if (options.replay != nullptr) options.replay->Finish(r);
  return r.result();
}

uint64_t EvaluationEpisodeSeed(uint64_t episode_seed, uint32_t k) {
  return k == 0 ? episode_seed : DeriveSeed(episode_seed, 0, k, kSeedPurposeEvaluation);
}

double AggregateFitness(const Evaluation& evaluation, std::vector<double> fitness) {
  if (fitness.empty()) return 0;
  switch (evaluation.aggregate()) {
    case Evaluation::MIN: return *std::min_element(fitness.begin(), fitness.end());
    case Evaluation::QUANTILE: {
      std::sort(fitness.begin(), fitness.end());
      const double pos =
          std::clamp(evaluation.quantile(), 0.0, 1.0) * static_cast<double>(fitness.size() - 1);
      const size_t lo = static_cast<size_t>(std::floor(pos));
      const size_t hi = std::min(lo + 1, fitness.size() - 1);
      return fitness[lo] + (pos - static_cast<double>(lo)) * (fitness[hi] - fitness[lo]);
    }
    default: {
      // Summed in k order: the same bits however the episodes were run.
      double sum = 0;
      for (double f : fitness) sum += f;
      return sum / static_cast<double>(fitness.size());
    }
  }
}

Result<GenomeEvaluation> EvaluateGenome(const Setup& setup, std::span<const double> genome,
                                        uint64_t episode_seed) {
  GenomeEvaluation out;
  const uint32_t k_total = std::max(1u, setup.evaluation().episodes());
  std::vector<double> fitness;
  std::vector<gait::GaitFigures> gait;
  EpisodeResult& a = out.aggregate;
  a.step_factor = 0;  // the episodes' mean
  for (uint32_t k = 0; k < k_total; ++k) {
    auto r = RunEpisode(setup, genome, EvaluationEpisodeSeed(episode_seed, k));
    if (!r) return r.error();
    fitness.push_back(r->fitness);
    a.steps += r->steps;
    a.sim_seconds += r->sim_seconds;
    a.wall_seconds += r->wall_seconds;
    if (r->aborted && !a.aborted) {
      a.aborted = true;
      a.abort_reason = r->abort_reason;
    }
    a.peak_power_w = std::max(a.peak_power_w, r->peak_power_w);
    a.energy_j += r->energy_j / k_total;
    a.cost_of_transport += r->cost_of_transport / k_total;
    a.torque_saturation += r->torque_saturation / k_total;
    a.task_fitness += r->task_fitness / k_total;
    a.step_factor += r->step_factor / k_total;
    gait.push_back(r->gait);
    out.episodes.push_back(std::move(*r));
  }
  a.fitness = k_total == 1 ? fitness.front() : AggregateFitness(setup.evaluation(), fitness);
  a.gait = gait::MeanGaitFigures(gait);
  return out;
}

}  // namespace simloid
