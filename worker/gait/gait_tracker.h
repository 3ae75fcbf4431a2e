#pragma once
// Gait figures: whether an episode's motion is walking. Evolution is rewarded for
// distance, and a gait can earn it by skating on soles that never lift, spinning on both soles
// or lurching while it blends into its start pose; these figures say which it did. The tracker
// is fed one sample per physics step and keeps no trace: a few counters and two fixed
// histograms per foot, allocated once (docs/gait-figures.md defines every figure).
//
// Pure: no ODE, no I/O. worker/episode feeds it from the world; tests feed it hand-made traces.
#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace simloid::gait {

// The constants of every figure, in one place (docs/gait-figures.md quotes them).
struct GaitConstants {
  // A foot is in the air once its raw contact flag has been off this long (seconds, from its
  // last sample with the flag on): the flag of a loaded sole flickers off for 10-20 ms under
  // ODE's soft contact, and such a flicker is not a step.
  static constexpr double kAirSeconds = 0.040;
  // A foot in the air lands once it has been in contact this long (seconds, from its last
  // sample in the air, gaps shorter than kAirSeconds included); a shorter contact is a scuff
  // of the swing. The shipped forward gaits' stances last 240-300 ms, their mid-swing taps
  // 20-80 ms (deploy/gaits, measured in docs/gait-figures.md).
  static constexpr double kStanceSeconds = 0.100;
  // Guards the comparison against the rounding of summed step lengths (0.01 * 4 != 0.04).
  static constexpr double kTimeEpsilon = 1e-9;
  // Histograms of a sole's lowest-point z (stance height, swing peaks): bin width and range,
  // metres. Loaded soles sit 0.5-4 mm below the floor plane; rough-floor boxes stand up to a few
  // centimetres; values outside the range count in the edge bins.
  static constexpr double kHeightBinM = 1e-4;
  static constexpr double kHeightLowM = -0.05;
  static constexpr int kHeightBins = 3000;  // -50 mm .. +250 mm
  // Slip is a share of a foot's horizontal travel; under this much travel it is 0.
  static constexpr double kMinTravelM = 1e-3;
};

// One foot at one physics step.
struct FootSample {
  bool contact = false;  // the raw flag: any of the foot's shapes touched something this step
  double lowest_z = 0;   // world z of the lowest point of the foot's collision shapes (m)
  Eigen::Vector2d sole_xy = Eigen::Vector2d::Zero();  // the sole's centre on the floor (m)
  double sole_yaw = 0;                                // the sole's heading (rad)
};

// The robot at one physics step.
struct GaitSample {
  double time = 0;                // simulated seconds since t = 0 (init phase included)
  bool controller_phase = false;  // the init blend is over: the controller moved the servos
  FootSample left, right;
  double hip_height = 0;                                  // pelvis origin z (m)
  Eigen::Vector3d up_axis = Eigen::Vector3d::UnitZ();     // the pelvis's up axis, world frame
  Eigen::Vector2d midpoint_xy = Eigen::Vector2d::Zero();  // feet midpoint (m)
  double pelvis_yaw = 0;                                  // rad
};

struct FootFigures {
  int touchdowns = 0;  // landings (>= kStanceSeconds) after >= kAirSeconds in the air
  int scuffs = 0;      // contacts in a swing shorter than kStanceSeconds (controller phase)
  double steps_per_second = 0;    // touchdowns over the controller phase's seconds
  double median_clearance_m = 0;  // of the touchdowns' swings, above the stance height; 0: none
  double max_clearance_m = 0;
  // The highest the foot's lowest point rose above the stance height at any controller-phase
  // sample, touchdown or not: a skating sole's is a millimetre or less.
  double max_lift_m = 0;
  double stance_height_m = 0;  // median lowest-point z over the samples with the flag on
  double deepest_m = 0;        // lowest lowest-point z of those samples (soft contact's sink)
  double slip = 0;             // share of the sole centre's travel made while in contact
  double stance_yaw_deg = 0;   // sum of |yaw change| of the sole while in contact
};

struct GaitFigures {
  FootFigures left, right;
  int touchdowns = 0;              // both feet
  double alternation = 0;          // share of touchdowns (after the first) by the other foot
  double double_support = 0;       // share of the controller phase with both feet in contact
  double max_hip_drop_m = 0;       // hip height at t = 0 minus its lowest, never below 0
  double max_tilt_deg = 0;         // largest angle of the pelvis's up axis from its t = 0 direction
  double init_displacement_m = 0;  // horizontal feet-midpoint travel t = 0 -> end of init
  double init_yaw_deg = 0;         // pelvis turn over the init phase (signed, left positive)
  double controller_seconds = 0;   // the time the foot figures cover
};

class GaitTracker {
 public:
  GaitTracker();
  // The first sample is t = 0: the robot stands, so both feet start in contact whatever their
  // flags say (ODE sets the flags in the first step's collision pass).
  void Add(const GaitSample& s);
  // The figures of the samples so far; an air phase that has not ended counts as no step.
  GaitFigures Figures() const;

 private:
  struct Foot {
    // Debounced state. A foot in stance is in the air once its flag has been off kAirSeconds;
    // a foot in the air lands once it has been in contact kStanceSeconds. Until either is
    // decided the samples are "pending": their travel, turn and double support are kept
    // apart, to be booked as stance (a flicker, a landing) or as swing (a lift-off, a scuff).
    bool air = false;
    bool pending = false;
    double last_on_time = 0;
    double land_from = 0;  // the last sample in the air before a pending landing
    double last_time = 0;
    double swing_peak_z = 0;  // highest lowest-point z of the current air phase (pending incl.)
    double pending_travel = 0, pending_yaw = 0;
    double stance_travel = 0, total_travel = 0, stance_yaw = 0;
    int touchdowns = 0, scuffs = 0;
    std::array<uint32_t, GaitConstants::kHeightBins> stance_z{};  // flag-on samples
    std::array<uint32_t, GaitConstants::kHeightBins> peak_z{};    // one per touchdown
    uint32_t stance_samples = 0;
    double deepest = 0;
    double highest = 0;  // lowest-point z, controller phase
    bool any_count = false;
    double max_peak_z = 0;
    Eigen::Vector2d last_xy = Eigen::Vector2d::Zero();
    double last_yaw = 0;
    // Double support: controller-phase seconds of this foot's pending run during which the
    // other foot was certainly in contact (flag on or settled stance).
    double pending_double = 0;
  };
  // Returns true when this sample ended an air phase (a touchdown).
  bool Update(Foot& f, const FootSample& s, double time, bool count);
  void Resolve(Foot& f, Foot& other, bool contact);
  static void AddStance(Foot& f, double z);

  bool started_ = false;
  GaitSample first_;
  double last_time_ = 0;
  double controller_start_ = -1;  // time of the last init-phase sample
  Eigen::Vector2d init_end_xy_ = Eigen::Vector2d::Zero();
  double init_yaw_ = 0, last_pelvis_yaw_ = 0;
  double max_drop_ = 0, max_tilt_cos_ = 1;
  Foot left_, right_;
  double double_support_ = 0;
  double pending_both_ = 0;  // controller seconds with both feet pending
  int last_foot_ = -1;       // 0 left, 1 right: who touched down last
  int alternations_ = 0;
};

// Means over episodes (EvaluateGenome's aggregate) and medians over trials (robustness), figure
// by figure; empty input gives zeros.
GaitFigures MeanGaitFigures(const std::vector<GaitFigures>& all);
GaitFigures MedianGaitFigures(const std::vector<GaitFigures>& all);

}  // namespace simloid::gait
