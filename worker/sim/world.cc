#include "worker/sim/world.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <mutex>
#include <numbers>

#include <ode/ode.h>

#include "common/rng.h"
#include "common/seeds.h"
#include "worker/robot/ax12.h"
#include "worker/sim/randomization.h"

namespace simloid::sim {
namespace {

// Contact points per colliding geom pair: a box on a plane needs its 4 corners to rest flat;
// more only lengthens the LCP that dWorldStep solves every step.
constexpr int kMaxContactsPerPair = 4;
// Collision categories: the robot collides with the environment only. Self-collision is off:
// neighbouring Bioloid boxes overlap at every servo by construction (the Type A geometry), and
// the thesis's experiments never rely on limbs touching.
constexpr unsigned long kRobotCategory = 1;
constexpr unsigned long kEnvironmentCategory = 2;
// Contacts may sink this far before they push back: removes the jitter of contacts that
// appear and vanish every step on a resting sole. Half a millimetre is invisible in the hip.
constexpr double kContactSurfaceLayer = 0.0005;
// A body faster than this has blown up; the episode ends as "unstable" (GUIDE habit 4).
constexpr double kAbsurdSpeed = 1000;          // m/s
constexpr double kAbsurdAngularSpeed = 1.0e4;  // rad/s
// Rough floor: obstacles keep clear of the robot's start so it starts standing on the plane.
constexpr double kRoughStartClearance = 0.15;  // m, around the origin
constexpr int kRoughPlacementTries = 100;
// ODE over-applies a motor's force for one step when it drives a joint off its stop ("jumping",
// ODE manual, dParamFudgeFactor). The Bioloid stands with its knees on their stops, and at
// 0.02 s steps the default 1 made it hop and fall (measured); 0.2 removes the hop.
constexpr double kStopMotorFudge = 0.2;
// A servo whose motor used this share of its torque limit in the last step gets its friction
// row (see ServoControl).
constexpr double kFrictionEngageLoad = 0.95;

// AX-12 data (docs/reference/bioloid.md §2): stall torque and no-load speed at the supply
// voltages the manuals rate. 7 V and 10 V: AX-12 manual (2006), 12 kgf·cm, 0.269 s/60° and
// 16.5 kgf·cm, 0.196 s/60°; 12 V: AX-12A e-Manual, 1.5 N·m, 59 rpm. Linear in between.
struct Ax12Rating {
  double volts, stall_nm, no_load_rad_s;
};
constexpr double kKgfCm = 0.0980665;  // N·m
constexpr double kSixtyDegrees = std::numbers::pi / 3;
constexpr std::array<Ax12Rating, 3> kAx12Ratings{{
    {7.0, 12.0 * kKgfCm, kSixtyDegrees / 0.269},
    {10.0, 16.5 * kKgfCm, kSixtyDegrees / 0.196},
    {12.0, 1.5, 59.0 * 2 * std::numbers::pi / 60},
}};

Ax12Rating RatingAt(double volts) {
  const auto& r = kAx12Ratings;
  volts = std::clamp(volts, r.front().volts, r.back().volts);
  for (size_t i = 1; i < r.size(); ++i) {
    if (volts <= r[i].volts) {
      const double f = (volts - r[i - 1].volts) / (r[i].volts - r[i - 1].volts);
      return {volts, r[i - 1].stall_nm + f * (r[i].stall_nm - r[i - 1].stall_nm),
              r[i - 1].no_load_rad_s + f * (r[i].no_load_rad_s - r[i - 1].no_load_rad_s)};
    }
  }
  return r.back();
}

// Compliance slope register (0..254) -> its effective value: the e-Manual's 7 steps 2..128.
double EffectiveSlope(double reg) {
  const int r = std::clamp(static_cast<int>(std::lround(reg)), 0, 254);
  int v = 2;
  while (v * 2 <= r && v < 128) v *= 2;
  return v;
}

std::once_flag g_ode_init;

Eigen::Vector3d ToEigen(const dReal* v) { return Eigen::Vector3d(v[0], v[1], v[2]); }

Eigen::Matrix3d RotationFromOde(const dReal* r) {
  Eigen::Matrix3d m;
  m << r[0], r[1], r[2], r[4], r[5], r[6], r[8], r[9], r[10];
  return m;
}

void RotationToOde(const Eigen::Matrix3d& m, dMatrix3 r) {
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r[i * 4 + j] = m(i, j);
    r[i * 4 + 3] = 0;
  }
}

}  // namespace

struct World::Impl {
  struct ServoRec {
    dJointID hinge = nullptr;
    dJointID friction = nullptr;  // amotor: velocity 0, force bound friction * |omega|
    dJointID drive = nullptr;     // AX12: the amotor row that carries the whole servo law
    dBodyID child = nullptr;
    double lower = 0, upper = 0;
    double target = 0;
    double integral = 0;
    double prev_error = 0;
    bool has_prev_error = false;
    int max_torque_register = 1023;
    int torque_register = 1023;
    double fmax = 0;
    double speed_limit = 0;  // rad/s from the Moving Speed register; 0 = vmax
    bool friction_engaged = false;
    // AX12 (see Ax12Control): the motor's data, per servo so randomized worlds can vary them.
    double stall = 0, omega0 = 0;  // N·m and rad/s at full torque registers
    double reflected_inertia = 0;  // kg·m²: rotor inertia * gear ratio²
    double dead_band = 0;          // rad: compliance margin + half the backlash
    double slope_rad = 0;          // rad over which the torque ramps up to the limit
    double punch = 0;              // fraction of the torque limit at the margin edge
    // Last step's motor law tau = law_a - law_b * omega_new.
    double law_a = 0, law_b = 0;
    bool saturated = false;
    double motor_torque = 0;  // after the step
  };
  struct BoardRec {
    int body = -1;
    Eigen::Vector3d offset;  // board origin in the body frame
    Eigen::Matrix3d axes;    // board axes in the body frame
    Eigen::Vector3d prev_velocity = Eigen::Vector3d::Zero();
  };

  std::shared_ptr<const RobotModel> model;
  Setup setup;
  double dt = 0.01;
  bool quickstep = false;
  uint64_t episode_seed = 0;
  double gravity = 9.81;
  double kp = 0, ki = 0, kd = 0, vmax = 0, friction = 0, half_backlash = 0, stall = 0;
  unsigned long ode_rand_state = 0;  // this world's share of ODE's global generator
  bool ax12 = false;
  WorldVariation variation;

  dWorldID world = nullptr;
  dSpaceID space = nullptr;
  dJointGroupID contact_group = nullptr;
  dSurfaceParameters surface{};

  std::vector<dBodyID> bodies;
  std::vector<double> body_mass;
  std::vector<int> link_body;  // -1: the world link
  std::vector<Eigen::Isometry3d> link_in_body;
  std::vector<dGeomID> robot_geoms;
  std::vector<dGeomID> env_geoms;
  std::vector<FloorBox> floor_boxes;
  std::vector<dJointID> fixed_joints;
  std::vector<ServoRec> servos;
  std::vector<dJointFeedback> feedback;  // sized once: ODE keeps pointers into it
  std::vector<ServoInfo> servo_info;
  std::vector<std::string> servo_names;
  std::vector<BoardRec> boards;
  std::vector<double> accel;
  int hip_link = -1;
  int l_foot = -1, r_foot = -1;
  int l_shoulder = -1, r_shoulder = -1;  // servo indices
  double total_mass = 0;

  std::array<dContact, kMaxContactsPerPair> contact_buffer{};
  int contacts_this_step = 0;
  bool left_contact = false, right_contact = false;

  double time = 0;
  uint64_t steps = 0;

  ~Impl() {
    if (contact_group) dJointGroupDestroy(contact_group);
    if (space) dSpaceDestroy(space);  // destroys its geoms (cleanup mode on)
    if (world) dWorldDestroy(world);  // destroys bodies and joints
  }

  int LinkOfGeom(dGeomID g) const {
    return static_cast<int>(reinterpret_cast<intptr_t>(dGeomGetData(g))) - 1;
  }

  static void NearCallback(void* data, dGeomID a, dGeomID b) {
    auto* w = static_cast<Impl*>(data);
    const int n = dCollide(a, b, kMaxContactsPerPair, &w->contact_buffer[0].geom, sizeof(dContact));
    if (n <= 0) return;
    dBodyID ba = dGeomGetBody(a), bb = dGeomGetBody(b);
    for (int i = 0; i < n; ++i) {
      w->contact_buffer[i].surface = w->surface;
      dJointID c = dJointCreateContact(w->world, w->contact_group, &w->contact_buffer[i]);
      dJointAttach(c, ba, bb);
    }
    w->contacts_this_step += n;
    for (int link : {w->LinkOfGeom(a), w->LinkOfGeom(b)}) {
      if (link < 0) continue;
      if (link == w->l_foot) w->left_contact = true;
      if (link == w->r_foot) w->right_contact = true;
    }
  }

  void Collide() {
    contacts_this_step = 0;
    left_contact = right_contact = false;
    dSpaceCollide(space, this, &NearCallback);
  }

  void PhysicsStep() {
    if (quickstep) {
      dWorldQuickStep(world, dt);
    } else {
      dWorldStep(world, dt);
    }
    dJointGroupEmpty(contact_group);
    time += dt;
    ++steps;
  }

  // IDEAL model, §3.3.1: PID on the angle -> target velocity of a force-limited motor.
  void ServoControl() {
    if (ax12) {
      Ax12Control();
      return;
    }
    for (ServoRec& s : servos) {
      const double angle = dJointGetHingeAngle(s.hinge);
      const double rate = dJointGetHingeAngleRate(s.hinge);
      double e = s.target - angle;
      // Backlash as a dead band: the gears only engage once the error exceeds half the play.
      if (half_backlash > 0)
        e = std::abs(e) <= half_backlash ? 0 : e - std::copysign(half_backlash, e);
      s.integral += e * dt;
      if (ki > 0) s.integral = std::clamp(s.integral, -vmax / ki, vmax / ki);  // anti-windup
      const double de = s.has_prev_error ? (e - s.prev_error) / dt : 0;
      s.prev_error = e;
      s.has_prev_error = true;
      double v = kp * e + ki * s.integral + kd * de;
      const double v_limit = s.speed_limit > 0 ? std::min(vmax, s.speed_limit) : vmax;
      v = std::clamp(v, -v_limit, v_limit);
      // Never aim past the target within one step: with kp * dt > 1 a velocity servo rings.
      const double reach = std::abs(e) / dt;
      if (v * e > 0 && std::abs(v) > reach) v = std::copysign(reach, v);
      dJointSetHingeParam(s.hinge, dParamVel, v);
      // Gear friction, implicit: a velocity-0 constraint whose force cannot exceed the linear
      // friction torque at the present speed. It can only remove energy, unlike an explicit
      // torque -b*omega, which overshoots at 0.01 s steps and pumped energy into the model.
      // While the motor holds its velocity below its torque limit it absorbs the friction
      // exactly, so the row only changes the motion when the servo is limp or was at its limit
      // in the last step; elsewhere it is left out: two rows with one Jacobian and opposite
      // aims more than halve dWorldStep's speed (2,100 vs 5,000 steps/s measured).
      if (s.friction) {
        const double tau = HingeAxisTorque(static_cast<int>(&s - servos.data()));
        s.friction_engaged = s.fmax <= 0 || std::abs(tau) >= kFrictionEngageLoad * s.fmax;
        dJointSetAMotorParam(s.friction, dParamFMax,
                             s.friction_engaged ? friction * std::abs(rate) : 0.0);
      }
    }
  }

  // AX12 model (docs/servo.md). The AX-12's compliance controller sets the motor's drive from
  // the angle error (manual graph, bioloid.md §2): none inside the margin, the punch at its
  // edge, then a ramp to the torque limit over `slope` position units. The DC motor behind it
  // gives tau = T * (d - omega / omega0) for drive d in [-1, 1] and torque limit T (stall
  // torque scaled by the registers): its torque falls linearly with speed in the driving
  // direction. Gear friction (b_f * omega) and the rotor's reflected inertia J_r act on the
  // joint too. All of it is one linear law in the end-of-step joint speed omega', which the
  // hinge's own motor row solves implicitly (ODE: J v' = vel - CFM * lambda):
  //   lambda = A + (J_r / h) omega - (B + b_f + J_r / h) omega'
  // with A, B from the drive's region (dead band, ramp, saturated), so CFM = 1 / (B + b_f +
  // J_r / h) and vel = (A + J_r / h omega) * CFM, an unbounded row. This stays stable at any
  // step and stiffness. The region is chosen from the state at the start of the step.
  // The row is an AMotor beside the hinge, not the hinge's own motor: at a joint stop ODE
  // turns a hinge motor into an explicit force (addLimot, with the "fudge factor"), which
  // kicked the standing knees off their stops at 0.02 s steps (issue 7: 0 -> 0.32 rad in the
  // first step); an AMotor stays an implicit row there, beside the stop's. It is one row per
  // servo, as the IDEAL motor's, so the step costs about the same (evo-worker bench).
  void Ax12Control() {
    const double h = dt;
    for (ServoRec& s : servos) {
      const double angle = dJointGetHingeAngle(s.hinge);
      const double w = dJointGetHingeAngleRate(s.hinge);
      const double limit = s.fmax;
      const double emf = s.omega0 > 0 ? limit / s.omega0 : 0;
      const double e = s.target - angle;
      double a = 0, b = emf;
      s.saturated = false;
      if (limit > 0 && std::abs(e) > s.dead_band) {
        const double sign = e > 0 ? 1.0 : -1.0;
        const double punch = s.punch * limit;
        const double k = (limit - punch) / s.slope_rad;
        if (punch + k * (std::abs(e) - s.dead_band) >= limit) {
          a = sign * limit;
          s.saturated = true;
        } else {
          a = sign * punch + k * (e - sign * s.dead_band);
          b += k * h;  // the ramp acts on the end-of-step angle, e - h * omega'
        }
      }
      s.law_a = a;
      s.law_b = b;
      const double inertia = s.reflected_inertia / h;
      const double c = b + friction + inertia;
      if (c > 0) {
        dJointSetAMotorParam(s.drive, dParamCFM, 1.0 / c);
        dJointSetAMotorParam(s.drive, dParamVel, (a + inertia * w) / c);
        dJointSetAMotorParam(s.drive, dParamFMax, dInfinity);
      } else {
        dJointSetAMotorParam(s.drive, dParamFMax, 0);
      }
    }
  }

  void AfterStep() {
    if (!ax12) return;
    for (ServoRec& s : servos) {
      s.motor_torque = s.law_a - s.law_b * dJointGetHingeAngleRate(s.hinge);
    }
  }

  // Torque of the hinge's motor and stop rows about its axis in the last step, from the joint
  // feedback: the feedback torque is about the child's CoM, so the anchor force's moment
  // comes off.
  double HingeAxisTorque(int servo) const {
    const ServoRec& s = servos[servo];
    const dJointFeedback& fb = feedback[servo];
    dVector3 a, ax;
    dJointGetHingeAnchor(s.hinge, a);
    dJointGetHingeAxis(s.hinge, ax);
    const Eigen::Vector3d r = ToEigen(a) - ToEigen(dBodyGetPosition(s.child));
    const Eigen::Vector3d torque = ToEigen(fb.t1) - r.cross(ToEigen(fb.f1));
    return torque.dot(ToEigen(ax));
  }

  void UpdateAccelerometers() {
    const Eigen::Vector3d g(0, 0, -gravity);
    for (size_t i = 0; i < boards.size(); ++i) {
      BoardRec& b = boards[i];
      dBodyID body = bodies[b.body];
      const Eigen::Matrix3d r = RotationFromOde(dBodyGetRotation(body));
      const Eigen::Vector3d w = ToEigen(dBodyGetAngularVel(body));
      const Eigen::Vector3d v = ToEigen(dBodyGetLinearVel(body)) + w.cross(r * b.offset);
      // Proper acceleration (what an accelerometer feels): kinematic minus gravity.
      const Eigen::Vector3d a = (v - b.prev_velocity) / dt - g;
      b.prev_velocity = v;
      const Eigen::Matrix3d axes = r * b.axes;
      accel[2 * i] = std::clamp(a.dot(axes.col(0)) / kAccelFullScale, -1.0, 1.0);
      accel[2 * i + 1] = std::clamp(a.dot(axes.col(1)) / kAccelFullScale, -1.0, 1.0);
    }
  }

  Eigen::Isometry3d BodyPose(int b) const {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = RotationFromOde(dBodyGetRotation(bodies[b]));
    t.translation() = ToEigen(dBodyGetPosition(bodies[b]));
    return t;
  }

  Eigen::Isometry3d LinkPose(int link) const {
    if (link_body[link] < 0) return Eigen::Isometry3d::Identity();
    return BodyPose(link_body[link]) * link_in_body[link];
  }

  Sole FootSole(int link) const;
  void BuildFloor();
  Status BuildRobot();
};

void World::Impl::BuildFloor() {
  const Floor& f = setup.simulation().floor();
  dGeomID plane = dCreatePlane(space, 0, 0, 1, 0);
  env_geoms.push_back(plane);
  if (f.type() == Floor::ROUGH) {
    // rough_seed 0: the episode's own floor, so randomized episodes meet a new one each generation.
    Rng rng(f.rough_seed() != 0 ? f.rough_seed() : MixSeed(episode_seed ^ kSeedPurposeRoughFloor));
    const double extent = f.rough_extent_m();
    for (uint32_t i = 0; i < f.rough_obstacles(); ++i) {
      FloorBox box;
      box.size = Eigen::Vector3d(rng.Uniform(0.25, 1.0) * f.rough_max_size_m(),
                                 rng.Uniform(0.25, 1.0) * f.rough_max_size_m(),
                                 rng.Uniform(0.1, 1.0) * f.rough_max_height_m());
      box.yaw = rng.Uniform(0, std::numbers::pi / 2);
      const double keep_out = kRoughStartClearance + 0.5 * box.size.head<2>().norm();
      for (int t = 0; t < kRoughPlacementTries; ++t) {
        box.center = Eigen::Vector3d(rng.Uniform(-extent, extent), rng.Uniform(-extent, extent),
                                     0.5 * box.size.z());
        if (box.center.head<2>().norm() > keep_out) break;
      }
      if (box.size.z() <= 0) continue;
      dGeomID g = dCreateBox(space, box.size.x(), box.size.y(), box.size.z());
      dGeomSetPosition(g, box.center.x(), box.center.y(), box.center.z());
      dMatrix3 r;
      dRFromAxisAndAngle(r, 0, 0, 1, box.yaw);
      dGeomSetRotation(g, r);
      env_geoms.push_back(g);
      floor_boxes.push_back(box);
    }
  }
  for (dGeomID g : env_geoms) {
    dGeomSetCategoryBits(g, kEnvironmentCategory);
    dGeomSetCollideBits(g, kRobotCategory);
    dGeomSetData(g, nullptr);
  }
}

Status World::Impl::BuildRobot() {
  const RobotModel& m = *model;
  const auto& links = m.links();
  const auto& joints = m.joints();
  const auto poses = m.StandingZeroPose();
  const bool weld = setup.robot().weld_fixed_links();

  // Group links into ODE bodies: a fixed child joins its parent's body when welding.
  link_body.assign(links.size(), -1);
  std::vector<std::vector<int>> groups;
  for (int l : m.link_order()) {
    if (links[l].is_world) continue;
    const int pj = links[l].parent_joint;
    if (weld && pj >= 0 && joints[pj].type == Joint::Type::kFixed &&
        !links[joints[pj].parent].is_world) {
      link_body[l] = link_body[joints[pj].parent];
      groups[link_body[l]].push_back(l);
    } else {
      link_body[l] = static_cast<int>(groups.size());
      groups.push_back({l});
    }
  }

  // Each body's frame: origin at the group's centre of mass (ODE requires it), axes of the
  // group's first link. Mass and inertia are summed in the world frame, then rotated in.
  link_in_body.assign(links.size(), Eigen::Isometry3d::Identity());
  for (const auto& group : groups) {
    double mass = 0;
    Eigen::Vector3d com = Eigen::Vector3d::Zero();
    // Randomized worlds scale a link's mass and inertia and shift its CoM.
    auto link_mass = [&](int l) {
      return links[l].mass *
             (variation.link_mass_scale.empty() ? 1.0 : variation.link_mass_scale[l]);
    };
    auto link_com = [&](int l) {
      return Eigen::Vector3d(links[l].com + (variation.link_com_offset.empty()
                                                 ? Eigen::Vector3d::Zero()
                                                 : variation.link_com_offset[l]));
    };
    for (int l : group) {
      mass += link_mass(l);
      com += link_mass(l) * (poses[l] * link_com(l));
    }
    com /= mass;
    Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
    for (int l : group) {
      const Eigen::Matrix3d r = poses[l].linear();
      const Eigen::Vector3d d = poses[l] * link_com(l) - com;
      const double scale = variation.link_mass_scale.empty() ? 1.0 : variation.link_mass_scale[l];
      inertia += scale * (r * links[l].inertia * r.transpose()) +
                 link_mass(l) * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
    }
    Eigen::Isometry3d body_pose = Eigen::Isometry3d::Identity();
    body_pose.linear() = poses[group.front()].linear();
    body_pose.translation() = com;
    const Eigen::Matrix3d ib = body_pose.linear().transpose() * inertia * body_pose.linear();

    dBodyID body = dBodyCreate(world);
    dMass dm;
    dMassSetParameters(&dm, mass, 0, 0, 0, ib(0, 0), ib(1, 1), ib(2, 2), ib(0, 1), ib(0, 2),
                       ib(1, 2));
    if (!dMassCheck(&dm)) {
      return MakeError(m.path() + ": link \"" + links[group.front()].name +
                       "\": combined mass/inertia rejected by ODE");
    }
    dBodySetMass(body, &dm);
    dBodySetPosition(body, com.x(), com.y(), com.z());
    dMatrix3 r;
    RotationToOde(body_pose.linear(), r);
    dBodySetRotation(body, r);
    bodies.push_back(body);
    body_mass.push_back(mass);
    total_mass += mass;
    for (int l : group) link_in_body[l] = body_pose.inverse() * poses[l];
  }

  // Collision geoms ride on their link's body at fixed offsets.
  for (size_t l = 0; l < links.size(); ++l) {
    for (const Shape& s : links[l].collisions) {
      dGeomID g = nullptr;
      switch (s.type) {
        case Shape::Type::kBox: g = dCreateBox(space, s.size.x(), s.size.y(), s.size.z()); break;
        case Shape::Type::kCylinder: g = dCreateCylinder(space, s.radius, s.length); break;
        case Shape::Type::kSphere: g = dCreateSphere(space, s.radius); break;
      }
      dGeomSetBody(g, bodies[link_body[l]]);
      const Eigen::Isometry3d off = link_in_body[l] * s.origin;
      dGeomSetOffsetPosition(g, off.translation().x(), off.translation().y(),
                             off.translation().z());
      dMatrix3 r;
      RotationToOde(off.linear(), r);
      dGeomSetOffsetRotation(g, r);
      dGeomSetCategoryBits(g, kRobotCategory);
      dGeomSetCollideBits(g, kEnvironmentCategory);
      dGeomSetData(g, reinterpret_cast<void*>(static_cast<intptr_t>(l + 1)));
      robot_geoms.push_back(g);
    }
  }

  // Joints. ODE attaches (child, parent): the hinge angle is then the child's rotation about
  // the axis relative to its parent, the URDF's sign.
  const ServoModel& sm = setup.servo();
  servos.resize(m.servos().size());
  feedback.assign(m.servos().size(), dJointFeedback{});
  for (const Joint& j : joints) {
    dBodyID child = bodies[link_body[j.child]];
    dBodyID parent = link_body[j.parent] >= 0 ? bodies[link_body[j.parent]] : nullptr;
    if (j.type == Joint::Type::kFixed) {
      if (child == parent) continue;  // welded
      dJointID fj = dJointCreateFixed(world, nullptr);
      dJointAttach(fj, child, parent);
      dJointSetFixed(fj);
      fixed_joints.push_back(fj);
      continue;
    }
    const Eigen::Vector3d anchor = poses[j.child].translation();
    const Eigen::Vector3d axis = poses[j.child].linear() * j.axis;
    ServoRec& s = servos[j.servo];
    s.child = child;
    s.hinge = dJointCreateHinge(world, nullptr);
    dJointAttach(s.hinge, child, parent);
    dJointSetHingeAnchor(s.hinge, anchor.x(), anchor.y(), anchor.z());
    dJointSetHingeAxis(s.hinge, axis.x(), axis.y(), axis.z());
    dJointSetHingeParam(s.hinge, dParamLoStop, j.lower);
    dJointSetHingeParam(s.hinge, dParamHiStop, j.upper);
    dJointSetHingeParam(s.hinge, dParamFudgeFactor, kStopMotorFudge);
    dJointSetHingeParam(s.hinge, dParamVel, 0);
    dJointSetFeedback(s.hinge, &feedback[j.servo]);
    s.lower = j.lower;
    s.upper = j.upper;
    s.max_torque_register = static_cast<int>(sm.max_torque_register());
    s.torque_register = static_cast<int>(sm.torque_register());
    const size_t si = static_cast<size_t>(j.servo);
    auto varied = [&](const std::vector<double>& v, double fallback) {
      return v.empty() ? fallback : v[si];
    };
    if (ax12) {
      const Ax12Params& p = sm.ax12();
      const Ax12Rating rating = RatingAt(p.supply_voltage_v());
      s.stall = rating.stall_nm * varied(variation.stall_scale, 1.0);
      s.omega0 = rating.no_load_rad_s * varied(variation.speed_scale, 1.0);
      s.reflected_inertia = p.rotor_inertia_kgm2() * p.gear_ratio() * p.gear_ratio();
      const double margin = varied(variation.compliance_margin, p.compliance_margin());
      s.dead_band = std::max(0.0, margin) * kAx12RadPerUnit +
                    0.5 * std::max(0.0, varied(variation.backlash_rad, p.backlash_rad()));
      s.slope_rad = EffectiveSlope(varied(variation.compliance_slope, p.compliance_slope())) *
                    kAx12RadPerUnit;
      s.punch = std::min(1.0, p.punch() / 1023.0);
    } else {
      s.stall = stall * varied(variation.stall_scale, 1.0);
    }
    s.fmax = s.stall * s.max_torque_register / 1023.0 * s.torque_register / 1023.0;
    dJointSetHingeParam(s.hinge, dParamFMax, ax12 ? 0.0 : s.fmax);
    if (ax12) {
      s.drive = dJointCreateAMotor(world, nullptr);
      dJointAttach(s.drive, child, parent);
      dJointSetAMotorMode(s.drive, dAMotorUser);
      dJointSetAMotorNumAxes(s.drive, 1);
      dJointSetAMotorAxis(s.drive, 0, 1, axis.x(), axis.y(), axis.z());
      dJointSetAMotorParam(s.drive, dParamVel, 0);
      dJointSetAMotorParam(s.drive, dParamFMax, 0);
    }
    if (friction > 0 && !ax12) {
      s.friction = dJointCreateAMotor(world, nullptr);
      dJointAttach(s.friction, child, parent);
      dJointSetAMotorMode(s.friction, dAMotorUser);
      dJointSetAMotorNumAxes(s.friction, 1);
      dJointSetAMotorAxis(s.friction, 0, 1, axis.x(), axis.y(), axis.z());
      dJointSetAMotorParam(s.friction, dParamVel, 0);
      dJointSetAMotorParam(s.friction, dParamFMax, 0);
    }
    servo_info.push_back(ServoInfo{j.name, axis, j.lower, j.upper});
    servo_names.push_back(j.name);
  }

  for (const AccelBoard& b : m.accelerometers()) {
    BoardRec rec;
    rec.body = link_body[b.link];
    // Composed only for boards merged from a massless frame, so other boards keep their bits.
    const Eigen::Isometry3d frame = b.offset.matrix() == Eigen::Matrix4d::Identity()
                                        ? link_in_body[b.link]
                                        : Eigen::Isometry3d(link_in_body[b.link] * b.offset);
    rec.offset = frame.translation();
    rec.axes = frame.linear();
    boards.push_back(rec);
  }
  accel.assign(2 * boards.size(), 0.0);

  hip_link = m.root_link();
  if (links[hip_link].is_world) {
    hip_link = m.link_order().size() > 1 ? m.link_order()[1] : -1;
  }
  l_foot = m.FindLink("l_foot");
  r_foot = m.FindLink("r_foot");
  l_shoulder = m.FindServo("l_shoulder_pitch");
  r_shoulder = m.FindServo("r_shoulder_pitch");
  return Status::Ok();
}

World::World() : impl_(std::make_unique<Impl>()) {}
World::~World() = default;

Result<std::unique_ptr<World>> World::Create(const Setup& setup,
                                             std::shared_ptr<const RobotModel> model,
                                             uint64_t episode_seed,
                                             const WorldVariation& variation) {
  if (!model) return MakeError("World::Create: no robot model");
  std::call_once(g_ode_init, [] { dInitODE2(0); });
  dAllocateODEDataForThread(dAllocateMaskAll);
  // QuickStep reorders constraints with ODE's global generator: reseeding it here makes an
  // episode a function of its seed.
  dRandSetSeed(static_cast<unsigned long>(episode_seed));

  std::unique_ptr<World> w(new World());
  Impl& im = *w->impl_;
  im.ode_rand_state = dRandGetSeed();
  im.model = std::move(model);
  im.setup = setup;
  im.episode_seed = episode_seed;
  const Simulation& sim = setup.simulation();
  im.dt = sim.step_seconds();
  if (!(im.dt > 0)) return MakeError("simulation.step_seconds: must be > 0");
  im.quickstep = sim.solver() == Simulation::QUICKSTEP;
  im.gravity = sim.gravity();
  const ServoModel& sm = setup.servo();
  im.kp = sm.kp();
  im.ki = sm.ki();
  im.kd = sm.kd();
  im.vmax = sm.no_load_speed_rad_s();
  im.friction = sm.friction_nm_per_rad_s();
  im.half_backlash = 0.5 * sm.backlash_rad();
  im.stall = sm.stall_torque_nm();
  im.ax12 = sm.model() == ServoModel::AX12;
  im.variation = variation;
  if (!variation.backlash_rad.empty() && !im.ax12) {
    // IDEAL keeps one dead band for all servos: a randomized world uses their mean.
    double sum = 0;
    for (double b : variation.backlash_rad) sum += b;
    im.half_backlash = 0.5 * sum / static_cast<double>(variation.backlash_rad.size());
  }
  if (!variation.speed_scale.empty() && !im.ax12) {
    double sum = 0;
    for (double v : variation.speed_scale) sum += v;
    im.vmax *= sum / static_cast<double>(variation.speed_scale.size());
  }

  im.world = dWorldCreate();
  dWorldSetGravity(im.world, 0, 0, -im.gravity);
  dWorldSetERP(im.world, sim.erp());
  dWorldSetCFM(im.world, sim.cfm());
  dWorldSetQuickStepNumIterations(im.world,
                                  static_cast<int>(std::max(1u, sim.solver_iterations())));
  dWorldSetContactSurfaceLayer(im.world, kContactSurfaceLayer);
  dWorldSetAutoDisableFlag(im.world, 0);
  im.space = dHashSpaceCreate(nullptr);
  dHashSpaceSetLevels(im.space, -6, 2);
  im.contact_group = dJointGroupCreate(0);

  const Floor& f = sim.floor();
  im.surface = dSurfaceParameters{};
  im.surface.mode = dContactSoftERP | dContactSoftCFM;
  if (f.friction_model() != Floor::BOX) im.surface.mode |= dContactApprox1;
  if (f.bounce() > 0) {
    im.surface.mode |= dContactBounce;
    im.surface.bounce = f.bounce();
    im.surface.bounce_vel = 0.01;
  }
  im.surface.mu = f.mu();
  im.surface.soft_erp = f.soft_erp();
  im.surface.soft_cfm = f.soft_cfm();

  im.BuildFloor();
  if (auto st = im.BuildRobot(); !st) return st.error();
  return w;
}

int World::num_servos() const { return static_cast<int>(impl_->servos.size()); }
const std::vector<ServoInfo>& World::servos() const { return impl_->servo_info; }
const std::vector<std::string>& World::servo_names() const { return impl_->servo_names; }

void World::SetTargets(std::span<const double> targets_rad) {
  auto& s = impl_->servos;
  if (targets_rad.size() != s.size()) {
    std::fprintf(stderr, "World::SetTargets: %zu targets for %zu servos\n", targets_rad.size(),
                 s.size());
    std::abort();
  }
  for (size_t i = 0; i < s.size(); ++i) {
    const double t = std::isfinite(targets_rad[i]) ? targets_rad[i] : 0.0;
    s[i].target = std::clamp(t, s[i].lower, s[i].upper);
  }
}

void World::SetTargetUnits(int servo, int units) {
  auto& s = impl_->servos.at(servo);
  s.target = std::clamp(Ax12UnitsToRad(units), s.lower, s.upper);
}

void World::SetTorqueRegisters(int servo, int max_torque, int torque_limit) {
  auto& s = impl_->servos.at(servo);
  s.max_torque_register = std::clamp(max_torque, 0, 1023);
  s.torque_register = std::clamp(torque_limit, 0, 1023);
  s.fmax = s.stall * s.max_torque_register / 1023.0 * s.torque_register / 1023.0;
  if (!impl_->ax12) dJointSetHingeParam(s.hinge, dParamFMax, s.fmax);
}

void World::SetMovingSpeedRegister(int servo, int units) {
  // 0.111 rpm a unit (AX-12 e-Manual, Moving Speed): 0.111 * 2 pi / 60 rad/s.
  constexpr double kRadPerSecondPerUnit = 0.111 * 2 * std::numbers::pi / 60;
  impl_->servos.at(servo).speed_limit = std::clamp(units, 0, 1023) * kRadPerSecondPerUnit;
}

void World::Step() {
  dRandSetSeed(impl_->ode_rand_state);
  impl_->ServoControl();
  impl_->Collide();
  impl_->PhysicsStep();
  impl_->AfterStep();
  impl_->UpdateAccelerometers();
  impl_->ode_rand_state = dRandGetSeed();
}

void World::StepPhysicsOnly() {
  dRandSetSeed(impl_->ode_rand_state);
  impl_->Collide();
  impl_->PhysicsStep();
  impl_->ode_rand_state = dRandGetSeed();
}

double World::time() const { return impl_->time; }
uint64_t World::steps() const { return impl_->steps; }

bool World::Unstable() const {
  for (dBodyID b : impl_->bodies) {
    const Eigen::Vector3d p = ToEigen(dBodyGetPosition(b));
    const Eigen::Vector3d v = ToEigen(dBodyGetLinearVel(b));
    const Eigen::Vector3d w = ToEigen(dBodyGetAngularVel(b));
    if (!p.allFinite() || !v.allFinite() || !w.allFinite()) return true;
    if (v.norm() > kAbsurdSpeed || w.norm() > kAbsurdAngularSpeed) return true;
  }
  return false;
}

double World::present_position_rad(int servo) const {
  return Ax12UnitsToRad(present_position_units(servo));
}

int World::present_position_units(int servo) const { return RadToAx12Units(angle_rad(servo)); }

double World::present_speed_rad_s(int servo) const {
  return dJointGetHingeAngleRate(impl_->servos.at(servo).hinge);
}

double World::present_load(int servo) const {
  // Motor torque from the joint feedback; while the friction row is left out the motor also
  // carries the friction torque, which the feedback does not see.
  const auto& s = impl_->servos.at(servo);
  if (s.fmax <= 0) return 0;
  if (impl_->ax12) return std::clamp(s.motor_torque / s.fmax, -1.0, 1.0);
  double tau = impl_->HingeAxisTorque(servo);
  if (s.friction && !s.friction_engaged) {
    tau += impl_->friction * dJointGetHingeAngleRate(s.hinge);
  }
  return std::clamp(tau / s.fmax, -1.0, 1.0);
}

double World::motor_torque(int servo) const {
  const auto& s = impl_->servos.at(servo);
  if (impl_->ax12) return s.motor_torque;
  return present_load(servo) * s.fmax;
}

bool World::torque_saturated(int servo) const {
  const auto& s = impl_->servos.at(servo);
  if (impl_->ax12) return s.saturated;
  return s.fmax > 0 && std::abs(present_load(servo)) >= kFrictionEngageLoad;
}

double World::angle_rad(int servo) const {
  return dJointGetHingeAngle(impl_->servos.at(servo).hinge);
}

double World::target_rad(int servo) const { return impl_->servos.at(servo).target; }

std::span<const double> World::accelerometers() const { return impl_->accel; }
int World::num_accelerometer_boards() const { return static_cast<int>(impl_->boards.size()); }

Eigen::Vector3d World::hip_position() const {
  if (impl_->hip_link < 0) return Eigen::Vector3d::Zero();
  return impl_->LinkPose(impl_->hip_link).translation();
}

Eigen::Matrix3d World::hip_rotation() const {
  if (impl_->hip_link < 0) return Eigen::Matrix3d::Identity();
  return impl_->LinkPose(impl_->hip_link).linear();
}

Eigen::Vector3d World::hip_angular_velocity() const {
  if (impl_->hip_link < 0 || impl_->link_body[impl_->hip_link] < 0) return Eigen::Vector3d::Zero();
  return ToEigen(dBodyGetAngularVel(impl_->bodies[impl_->link_body[impl_->hip_link]]));
}

Eigen::Vector3d World::feet_midpoint() const {
  const auto& im = *impl_;
  if (im.l_foot < 0 || im.r_foot < 0 || im.model->links()[im.l_foot].collisions.empty() ||
      im.model->links()[im.r_foot].collisions.empty()) {
    return Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  }
  // The sole is the foot's lowest shape; in the Bioloid file it is its last box.
  auto sole = [&](int link) {
    const auto& shapes = im.model->links()[link].collisions;
    const Eigen::Isometry3d pose = im.LinkPose(link);
    Eigen::Vector3d best = pose * shapes.front().origin.translation();
    double low = best.z();
    for (const Shape& s : shapes) {
      Eigen::Vector3d c = pose * s.origin.translation();
      if (s.type == Shape::Type::kBox && c.z() - 0.5 * s.size.z() < low) {
        low = c.z() - 0.5 * s.size.z();
        best = c;
      }
    }
    return best;
  };
  return 0.5 * (sole(im.l_foot) + sole(im.r_foot));
}

namespace {

// The lowest world z of one collision shape at `pose` (the link's).
double LowestZ(const Shape& s, const Eigen::Isometry3d& pose) {
  const Eigen::Isometry3d p = pose * s.origin;
  const double cz = p.translation().z();
  switch (s.type) {
    case Shape::Type::kBox: {
      // The box's half extent along world z: sum of its half edges' z components.
      const Eigen::Vector3d zrow = p.linear().row(2).transpose();
      return cz - 0.5 * (std::abs(zrow.x()) * s.size.x() + std::abs(zrow.y()) * s.size.y() +
                         std::abs(zrow.z()) * s.size.z());
    }
    case Shape::Type::kSphere: return cz - s.radius;
    case Shape::Type::kCylinder: {
      const double az = std::abs(p.linear()(2, 2));  // the axis's z component
      return cz - 0.5 * s.length * az - s.radius * std::sqrt(std::max(0.0, 1 - az * az));
    }
  }
  return cz;
}

}  // namespace

World::Sole World::Impl::FootSole(int link) const {
  Sole out;
  if (link < 0 || model->links()[link].collisions.empty()) {
    out.center = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
    out.yaw = out.lowest_z = std::numeric_limits<double>::quiet_NaN();
    return out;
  }
  const auto& shapes = model->links()[link].collisions;
  const Eigen::Isometry3d pose = LinkPose(link);
  // The sole as feet_midpoint() picks it: the box whose bottom (ignoring tilt) is lowest.
  const Shape* sole = &shapes.front();
  out.center = pose * sole->origin.translation();
  double low = out.center.z();
  out.lowest_z = std::numeric_limits<double>::infinity();
  for (const Shape& s : shapes) {
    out.lowest_z = std::min(out.lowest_z, LowestZ(s, pose));
    Eigen::Vector3d c = pose * s.origin.translation();
    if (s.type == Shape::Type::kBox && c.z() - 0.5 * s.size.z() < low) {
      low = c.z() - 0.5 * s.size.z();
      out.center = c;
      sole = &s;
    }
  }
  const Eigen::Matrix3d r = pose.linear() * sole->origin.linear();
  out.yaw = std::atan2(r(1, 0), r(0, 0));
  return out;
}

World::Sole World::left_sole() const { return impl_->FootSole(impl_->l_foot); }
World::Sole World::right_sole() const { return impl_->FootSole(impl_->r_foot); }

bool World::left_foot_contact() const { return impl_->left_contact; }
bool World::right_foot_contact() const { return impl_->right_contact; }

Eigen::Vector3d World::center_of_mass() const {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (size_t b = 0; b < impl_->bodies.size(); ++b) {
    sum += impl_->body_mass[b] * ToEigen(dBodyGetPosition(impl_->bodies[b]));
  }
  return sum / impl_->total_mass;
}

double World::shoulder_height() const {
  const auto& im = *impl_;
  if (im.l_shoulder < 0 || im.r_shoulder < 0) return std::numeric_limits<double>::quiet_NaN();
  dVector3 a, b;
  dJointGetHingeAnchor(im.servos[im.l_shoulder].hinge, a);
  dJointGetHingeAnchor(im.servos[im.r_shoulder].hinge, b);
  return 0.5 * (a[2] + b[2]);
}

const RobotModel& World::model() const { return *impl_->model; }
int World::num_bodies() const { return static_cast<int>(impl_->bodies.size()); }
int World::num_geoms() const { return static_cast<int>(impl_->robot_geoms.size()); }
Eigen::Isometry3d World::link_pose(int link) const { return impl_->LinkPose(link); }

int World::servo_index(std::string_view name) const {
  for (size_t i = 0; i < impl_->servo_names.size(); ++i)
    if (impl_->servo_names[i] == name) return static_cast<int>(i);
  return -1;
}

double World::motor_torque_limit(int servo) const { return impl_->servos.at(servo).fmax; }

std::vector<double> World::StateVector() const {
  std::vector<double> out;
  out.reserve(13 * impl_->bodies.size());
  for (dBodyID b : impl_->bodies) {
    const dReal* p = dBodyGetPosition(b);
    const dReal* q = dBodyGetQuaternion(b);
    const dReal* v = dBodyGetLinearVel(b);
    const dReal* w = dBodyGetAngularVel(b);
    out.insert(out.end(), p, p + 3);
    out.insert(out.end(), q, q + 4);
    out.insert(out.end(), v, v + 3);
    out.insert(out.end(), w, w + 3);
  }
  return out;
}

const std::vector<World::FloorBox>& World::floor_boxes() const { return impl_->floor_boxes; }
int World::num_contacts() const { return impl_->contacts_this_step; }

void World::AddLinkForce(int link, const Eigen::Vector3d& force, const Eigen::Vector3d& torque) {
  const int b = impl_->link_body.at(link);
  if (b < 0) return;
  dBodyAddForce(impl_->bodies[b], force.x(), force.y(), force.z());
  dBodyAddTorque(impl_->bodies[b], torque.x(), torque.y(), torque.z());
}

}  // namespace simloid::sim
