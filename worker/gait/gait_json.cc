#include "worker/gait/gait_json.h"

namespace simloid::gait {

namespace {

Json FootJson(const FootFigures& f) {
  Json v = Json::object();
  v["touchdowns"] = f.touchdowns;
  v["scuffs"] = f.scuffs;
  v["steps_per_second"] = f.steps_per_second;
  v["median_clearance_m"] = f.median_clearance_m;
  v["max_clearance_m"] = f.max_clearance_m;
  v["max_lift_m"] = f.max_lift_m;
  v["stance_height_m"] = f.stance_height_m;
  v["deepest_m"] = f.deepest_m;
  v["slip"] = f.slip;
  v["stance_yaw_deg"] = f.stance_yaw_deg;
  return v;
}

}  // namespace

Json GaitFiguresJson(const GaitFigures& g) {
  Json v = Json::object();
  v["touchdowns"] = g.touchdowns;
  v["alternation"] = g.alternation;
  v["double_support"] = g.double_support;
  v["left"] = FootJson(g.left);
  v["right"] = FootJson(g.right);
  v["max_hip_drop_m"] = g.max_hip_drop_m;
  v["max_tilt_deg"] = g.max_tilt_deg;
  v["init_displacement_m"] = g.init_displacement_m;
  v["init_yaw_deg"] = g.init_yaw_deg;
  v["controller_seconds"] = g.controller_seconds;
  return v;
}

}  // namespace simloid::gait
