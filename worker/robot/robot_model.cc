#include "worker/robot/robot_model.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <sstream>

#include <tinyxml2.h>
#include <Eigen/Eigenvalues>

#include "common/xml_error.h"

namespace simloid::sim {
namespace {

using tinyxml2::XMLElement;

// Builds "FILE:LINE: <tag name="x">: message" so every error points at the element to fix.
class ErrorSite {
 public:
  explicit ErrorSite(const std::string& origin) : origin_(origin) {}
  Error At(const XMLElement* e, const std::string& what) const {
    return XmlErrorAt(origin_, e, what);
  }

 private:
  const std::string& origin_;
};

// Strict number lists: "1 2 3" with exactly `n` finite numbers.
bool ParseNumbers(const char* text, int n, double* out) {
  if (!text) return false;
  const char* p = text;
  for (int i = 0; i < n; ++i) {
    char* end = nullptr;
    out[i] = std::strtod(p, &end);
    if (end == p || !std::isfinite(out[i])) return false;
    p = end;
  }
  while (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r') ++p;
  return *p == '\0';
}

Result<double> NumberAttr(const ErrorSite& site, const XMLElement* e, const char* attr,
                          std::optional<double> fallback = std::nullopt) {
  const char* text = e->Attribute(attr);
  if (!text) {
    if (fallback) return *fallback;
    return site.At(e, std::string("missing attribute ") + attr);
  }
  double v;
  if (!ParseNumbers(text, 1, &v)) {
    return site.At(e, std::string("attribute ") + attr + "=\"" + text + "\" is not a number");
  }
  return v;
}

Result<Eigen::Vector3d> VectorAttr(const ErrorSite& site, const XMLElement* e, const char* attr,
                                   const Eigen::Vector3d& fallback) {
  const char* text = e->Attribute(attr);
  if (!text) return fallback;
  double v[3];
  if (!ParseNumbers(text, 3, v)) {
    return site.At(e, std::string("attribute ") + attr + "=\"" + text + "\" is not three numbers");
  }
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

// URDF <origin xyz rpy>: rpy are fixed-axis roll, pitch, yaw (R = Rz * Ry * Rx).
Result<Eigen::Isometry3d> ParseOrigin(const ErrorSite& site, const XMLElement* parent) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  const XMLElement* o = parent->FirstChildElement("origin");
  if (!o) return t;
  auto xyz = VectorAttr(site, o, "xyz", Eigen::Vector3d::Zero());
  if (!xyz) return xyz.error();
  auto rpy = VectorAttr(site, o, "rpy", Eigen::Vector3d::Zero());
  if (!rpy) return rpy.error();
  t.translation() = *xyz;
  t.linear() = (Eigen::AngleAxisd((*rpy).z(), Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd((*rpy).y(), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd((*rpy).x(), Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  return t;
}

Status CheckChildren(const ErrorSite& site, const XMLElement* e,
                     std::initializer_list<std::string_view> allowed,
                     std::initializer_list<std::string_view> ignored = {}) {
  for (const XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
    std::string_view n = c->Name();
    bool ok = false;
    for (auto a : allowed) ok = ok || a == n;
    for (auto a : ignored) ok = ok || a == n;
    if (!ok) return site.At(c, std::string("unsupported element inside <") + e->Name() + ">");
  }
  return Status::Ok();
}

// ROS descriptions carry elements for other tools; the simulator reads links and joints only.
bool IsSkippedTopLevel(std::string_view tag) {
  return tag == "material" || tag == "transmission" || tag == "gazebo" || tag == "ros2_control";
}

std::string SkippedReason(std::string_view kind) {
  if (kind == "transmission") return "servos are the revolute joints, driven by the servo model";
  if (kind == "gazebo") return "Gazebo's own settings; friction and contacts come from the setup";
  if (kind == "ros2_control") return "hardware interfaces; the simulator is its own hardware";
  return "appearance only";  // material, visual
}

// Links parents before children, breadth first from `root` in joint order.
std::vector<int> TreeOrder(const std::vector<Link>& links, const std::vector<Joint>& joints,
                           int root) {
  std::vector<int> order{root};
  for (size_t i = 0; i < order.size(); ++i) {
    for (int ji : links[order[i]].child_joints) order.push_back(joints[ji].child);
  }
  return order;
}

// Why a mesh's file name cannot be followed, for the error that stops at it.
std::string MeshUriHint(std::string_view uri) {
  if (uri.starts_with("package://")) {
    return "; package:// names a file inside a ROS package, which only a ROS installation "
           "resolves";
  }
  if (uri.starts_with("file://")) {
    return "; file:// names a path on the machine that wrote the URDF";
  }
  return "";
}

Result<Shape> ParseCollision(const ErrorSite& site, const XMLElement* col,
                             const std::string& link) {
  Shape shape;
  auto origin = ParseOrigin(site, col);
  if (!origin) return origin.error();
  shape.origin = *origin;
  const XMLElement* g = col->FirstChildElement("geometry");
  if (!g) return site.At(col, "collision without <geometry>");
  const XMLElement* s = g->FirstChildElement();
  if (!s) return site.At(g, "empty <geometry>");
  if (s->NextSiblingElement()) return site.At(s->NextSiblingElement(), "one shape per <geometry>");
  std::string_view kind = s->Name();
  if (kind == "box") {
    shape.type = Shape::Type::kBox;
    auto size = VectorAttr(site, s, "size", Eigen::Vector3d::Constant(-1));
    if (!size) return size.error();
    if ((*size).minCoeff() <= 0) return site.At(s, "box needs size=\"x y z\" with positive edges");
    shape.size = *size;
  } else if (kind == "cylinder") {
    shape.type = Shape::Type::kCylinder;
    auto r = NumberAttr(site, s, "radius");
    if (!r) return r.error();
    auto l = NumberAttr(site, s, "length");
    if (!l) return l.error();
    if (*r <= 0 || *l <= 0) return site.At(s, "cylinder needs positive radius and length");
    shape.radius = *r;
    shape.length = *l;
  } else if (kind == "sphere") {
    shape.type = Shape::Type::kSphere;
    auto r = NumberAttr(site, s, "radius");
    if (!r) return r.error();
    if (*r <= 0) return site.At(s, "sphere needs a positive radius");
    shape.radius = *r;
  } else if (kind == "mesh") {
    const char* file = s->Attribute("filename");
    const std::string uri = file ? file : "";
    return site.At(s, "link \"" + link + "\": unsupported geometry: mesh \"" + uri +
                          "\" (only box, cylinder and sphere collide, and meshes are not read" +
                          MeshUriHint(uri) +
                          "); replace the <collision> by boxes, cylinders or spheres around the "
                          "part (its <visual> may keep the mesh)");
  } else {
    return site.At(
        s, "link \"" + link + "\": unsupported geometry (only box, cylinder and sphere collide)");
  }
  return shape;
}

Status ParseInertial(const ErrorSite& site, const XMLElement* le, Link& link) {
  const XMLElement* in = le->FirstChildElement("inertial");
  if (!in) return site.At(le, "link without <inertial> (every body needs mass and inertia)");
  if (auto st = CheckChildren(site, in, {"origin", "mass", "inertia"}); !st) return st;
  const XMLElement* m = in->FirstChildElement("mass");
  if (!m) return site.At(in, "<inertial> without <mass>");
  auto mass = NumberAttr(site, m, "value");
  if (!mass) return mass.error();
  if (*mass <= 0) {
    return site.At(m,
                   "mass must be positive (leave out <inertial> for a massless frame on a "
                   "fixed joint)");
  }
  const XMLElement* ie = in->FirstChildElement("inertia");
  if (!ie) return site.At(in, "<inertial> without <inertia>");
  double v[6];
  const char* names[6] = {"ixx", "ixy", "ixz", "iyy", "iyz", "izz"};
  for (int i = 0; i < 6; ++i) {
    auto x = NumberAttr(site, ie, names[i], i == 1 || i == 2 || i == 4 ? 0.0 : -1.0);
    if (!x) return x.error();
    v[i] = *x;
  }
  Eigen::Matrix3d inertia;
  inertia << v[0], v[1], v[2], v[1], v[3], v[4], v[2], v[4], v[5];
  auto origin = ParseOrigin(site, in);
  if (!origin) return origin.error();
  // A physical inertia is positive definite and its principal moments satisfy the triangle
  // inequality; ODE would reject anything else at run time, far from the file.
  Eigen::Matrix3d rotated = origin->linear() * inertia * origin->linear().transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(rotated);
  Eigen::Vector3d p = es.eigenvalues();
  const double tol = 1e-9 * p.cwiseAbs().maxCoeff();
  if (p.minCoeff() <= 0 || p(0) + p(1) < p(2) - tol) {
    return site.At(ie,
                   "inertia is not physical (needs positive principal moments with "
                   "I1 + I2 >= I3)");
  }
  link.mass = *mass;
  link.com = origin->translation();
  link.inertia = rotated;
  return Status::Ok();
}

}  // namespace

int RobotModel::num_links_with_mass() const {
  int n = 0;
  for (const auto& l : links_) n += l.mass > 0 ? 1 : 0;
  return n;
}

int RobotModel::num_collision_shapes() const {
  int n = 0;
  for (const auto& l : links_) n += static_cast<int>(l.collisions.size());
  return n;
}

int RobotModel::FindLink(std::string_view name) const {
  for (size_t i = 0; i < links_.size(); ++i)
    if (links_[i].name == name) return static_cast<int>(i);
  return -1;
}

int RobotModel::FindJoint(std::string_view name) const {
  for (size_t i = 0; i < joints_.size(); ++i)
    if (joints_[i].name == name) return static_cast<int>(i);
  return -1;
}

int RobotModel::FindServo(std::string_view name) const {
  for (size_t i = 0; i < servos_.size(); ++i)
    if (servos_[i].name == name) return static_cast<int>(i);
  return -1;
}

std::vector<Eigen::Isometry3d> RobotModel::LinkPoses(std::span<const double> servo_angles,
                                                     const Eigen::Isometry3d& root_pose) const {
  if (servo_angles.size() != servos_.size()) std::abort();  // REQUIRES violated
  std::vector<Eigen::Isometry3d> poses(links_.size(), Eigen::Isometry3d::Identity());
  // A massless root frame was folded away: the root body sits at its fixed offset in it.
  poses[root_] = has_root_frame_ ? Eigen::Isometry3d(root_pose * root_frame_) : root_pose;
  for (int l : order_) {
    if (l == root_) continue;
    const Joint& j = joints_[links_[l].parent_joint];
    Eigen::Isometry3d t = poses[j.parent] * j.origin;
    if (j.type == Joint::Type::kRevolute) {
      t.rotate(Eigen::AngleAxisd(servo_angles[j.servo], j.axis));
    }
    poses[l] = t;
  }
  return poses;
}

double RobotModel::LowestPoint(const std::vector<Eigen::Isometry3d>& poses) const {
  double low = std::numeric_limits<double>::infinity();
  for (size_t l = 0; l < links_.size(); ++l) {
    for (const Shape& s : links_[l].collisions) {
      Eigen::Isometry3d t = poses[l] * s.origin;
      const Eigen::Vector3d down = t.linear().transpose() * -Eigen::Vector3d::UnitZ();
      double reach = 0;  // support distance of the shape along world -z
      switch (s.type) {
        case Shape::Type::kBox: reach = 0.5 * s.size.cwiseProduct(down.cwiseAbs()).sum(); break;
        case Shape::Type::kSphere: reach = s.radius; break;
        case Shape::Type::kCylinder: {
          const double axial = std::abs(down.z());
          const double radial = std::sqrt(std::max(0.0, 1 - axial * axial));
          reach = 0.5 * s.length * axial + s.radius * radial;
          break;
        }
      }
      low = std::min(low, t.translation().z() - reach);
    }
  }
  return low;
}

std::vector<Eigen::Isometry3d> RobotModel::StandingZeroPose() const {
  std::vector<double> zeros(servos_.size(), 0.0);
  auto poses = LinkPoses(zeros);
  // A model bolted to the world (a test rig) stays where its mount joint puts it.
  if (links_[root_].is_world) return poses;
  double low = LowestPoint(poses);
  if (!std::isfinite(low)) low = 0;
  for (auto& p : poses) p.pretranslate(Eigen::Vector3d(0, 0, -low));
  return poses;
}

Eigen::Vector3d RobotModel::CenterOfMass(const std::vector<Eigen::Isometry3d>& poses) const {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (size_t l = 0; l < links_.size(); ++l) sum += links_[l].mass * (poses[l] * links_[l].com);
  return total_mass_ > 0 ? Eigen::Vector3d(sum / total_mass_) : Eigen::Vector3d::Zero();
}

double RobotModel::ShoulderHeight() const {
  int r = FindJoint("r_shoulder_pitch"), l = FindJoint("l_shoulder_pitch");
  if (r < 0 || l < 0) return std::numeric_limits<double>::quiet_NaN();
  auto poses = StandingZeroPose();
  // A joint's axis passes through its child frame's origin.
  return 0.5 *
         (poses[joints_[r].child].translation().z() + poses[joints_[l].child].translation().z());
}

Result<std::shared_ptr<const RobotModel>> ParseRobotModel(const std::string& text,
                                                          const std::string& origin) {
  ErrorSite site(origin);
  tinyxml2::XMLDocument doc;
  if (doc.Parse(text.data(), text.size()) != tinyxml2::XML_SUCCESS) {
    return MakeError(origin + ":" + std::to_string(doc.ErrorLineNum()) +
                     ": not well-formed XML: " + doc.ErrorStr());
  }
  const XMLElement* robot = doc.RootElement();
  if (!robot || std::string_view(robot->Name()) != "robot") {
    return site.At(robot, "the root element must be <robot>");
  }
  auto model = std::make_shared<RobotModel>();
  model->path_ = origin;
  model->name_ = robot->Attribute("name") ? robot->Attribute("name") : "";

  // The file as written: every link, massless frames included; folded into bodies below.
  std::vector<Link>& links = model->links_;
  std::vector<Joint>& joints = model->joints_;
  std::vector<const XMLElement*> link_element;
  std::vector<bool> massless;
  std::map<std::string, int, std::less<>> skipped;  // element kind -> count, for the notes

  // Links first, so joints can refer to links declared anywhere in the file.
  std::map<std::string, int, std::less<>> link_index;
  for (const XMLElement* e = robot->FirstChildElement(); e; e = e->NextSiblingElement()) {
    std::string_view tag = e->Name();
    if (tag == "joint") continue;
    if (IsSkippedTopLevel(tag)) {
      ++skipped[std::string(tag)];
      continue;
    }
    if (tag.starts_with("xacro:")) {
      return site.At(e,
                     "a xacro macro: expand the file first (xacro robot.urdf.xacro > "
                     "robot.urdf) and load the result");
    }
    if (tag != "link") {
      return site.At(e,
                     "unsupported element (expected <link> or <joint>; <transmission>, "
                     "<gazebo>, <material> and <ros2_control> are skipped)");
    }
    const char* name = e->Attribute("name");
    if (!name || !*name) return site.At(e, "link without a name");
    if (link_index.count(name)) return site.At(e, "duplicate link name");
    Link link;
    link.name = name;
    if (auto st = CheckChildren(site, e, {"inertial", "collision"}, {"visual"}); !st) {
      return st.error();
    }
    for (const XMLElement* v = e->FirstChildElement("visual"); v;
         v = v->NextSiblingElement("visual")) {
      ++skipped["visual"];
    }
    const bool has_inertial = e->FirstChildElement("inertial") != nullptr;
    if (link.name == "world" && !has_inertial) {
      link.is_world = true;
      if (e->FirstChildElement("collision")) {
        return site.At(e, "the world link cannot carry collision shapes");
      }
    } else {
      if (has_inertial) {
        if (auto st = ParseInertial(site, e, link); !st) return st.error();
      }
      for (const XMLElement* c = e->FirstChildElement("collision"); c;
           c = c->NextSiblingElement("collision")) {
        if (auto st = CheckChildren(site, c, {"origin", "geometry"}); !st) return st.error();
        auto shape = ParseCollision(site, c, link.name);
        if (!shape) return shape.error();
        link.collisions.push_back(*shape);
      }
    }
    link_index[link.name] = static_cast<int>(links.size());
    link_element.push_back(e);
    massless.push_back(!has_inertial && !link.is_world);
    links.push_back(std::move(link));
  }
  if (links.empty()) return site.At(robot, "no <link>");

  std::map<std::string, int, std::less<>> joint_names;
  for (const XMLElement* e = robot->FirstChildElement("joint"); e;
       e = e->NextSiblingElement("joint")) {
    Joint j;
    const char* name = e->Attribute("name");
    if (!name || !*name) return site.At(e, "joint without a name");
    j.name = name;
    if (joint_names.count(j.name)) return site.At(e, "duplicate joint name");
    const char* type = e->Attribute("type");
    if (!type) return site.At(e, "joint without type");
    std::string_view t = type;
    if (t == "revolute") {
      j.type = Joint::Type::kRevolute;
    } else if (t == "fixed") {
      j.type = Joint::Type::kFixed;
    } else {
      return site.At(
          e, std::string("unsupported joint type \"") + type + "\" (only revolute and fixed)");
    }
    if (auto st = CheckChildren(site, e, {"parent", "child", "origin", "axis", "limit"},
                                {"dynamics", "safety_controller", "calibration"});
        !st) {
      return st.error();
    }
    auto link_ref = [&](const char* tag, int& out) -> Status {
      const XMLElement* r = e->FirstChildElement(tag);
      if (!r) return site.At(e, std::string("joint without <") + tag + ">");
      const char* ln = r->Attribute("link");
      if (!ln) return site.At(r, "missing attribute link");
      auto it = link_index.find(ln);
      if (it == link_index.end()) return site.At(r, std::string("unknown link \"") + ln + "\"");
      out = it->second;
      return Status::Ok();
    };
    if (auto st = link_ref("parent", j.parent); !st) return st.error();
    if (auto st = link_ref("child", j.child); !st) return st.error();
    if (j.parent == j.child) return site.At(e, "joint connects a link to itself");
    auto pose = ParseOrigin(site, e);
    if (!pose) return pose.error();
    j.origin = *pose;
    if (links[j.child].is_world) return site.At(e, "the world link cannot be a child");
    if (j.type == Joint::Type::kRevolute) {
      if (const XMLElement* a = e->FirstChildElement("axis")) {
        auto axis = VectorAttr(site, a, "xyz", Eigen::Vector3d::UnitX());
        if (!axis) return axis.error();
        if ((*axis).norm() < 1e-9) return site.At(a, "axis must not be zero");
        j.axis = (*axis).normalized();
      }
      const XMLElement* lim = e->FirstChildElement("limit");
      if (!lim) return site.At(e, "revolute joint without <limit> (servos need joint stops)");
      auto lo = NumberAttr(site, lim, "lower", 0.0);
      if (!lo) return lo.error();
      auto hi = NumberAttr(site, lim, "upper", 0.0);
      if (!hi) return hi.error();
      auto effort = NumberAttr(site, lim, "effort", 0.0);
      if (!effort) return effort.error();
      auto vel = NumberAttr(site, lim, "velocity", 0.0);
      if (!vel) return vel.error();
      if (*lo > *hi) return site.At(lim, "lower > upper");
      if (*lo < -std::numbers::pi || *hi > std::numbers::pi)
        return site.At(lim, "limits must lie within [-pi, pi]");
      j.lower = *lo;
      j.upper = *hi;
      j.effort = *effort;
      j.velocity = *vel;
      if (massless[j.child]) {
        return site.At(link_element[j.child],
                       "massless link (no <inertial>) on revolute joint \"" + j.name +
                           "\": a moving body needs mass and inertia (give it an <inertial>; "
                           "only links on fixed joints may be massless frames)");
      }
    }
    Link& child = links[j.child];
    if (child.parent_joint >= 0) {
      return site.At(e, "link \"" + child.name + "\" already has parent joint \"" +
                            joints[child.parent_joint].name + "\" (a URDF is a tree)");
    }
    const int ji = static_cast<int>(joints.size());
    child.parent_joint = ji;
    links[j.parent].child_joints.push_back(ji);
    joint_names[j.name] = ji;
    joints.push_back(std::move(j));
  }

  // Exactly one root; every link reachable from it (otherwise the rest is a cycle).
  for (size_t l = 0; l < links.size(); ++l) {
    if (links[l].parent_joint >= 0) continue;
    if (model->root_ >= 0) {
      return site.At(link_element[l], "second root link (\"" + links[model->root_].name +
                                          "\" is one): every other link needs a parent joint");
    }
    model->root_ = static_cast<int>(l);
  }
  if (model->root_ < 0) return site.At(robot, "no root link: the joints form a cycle");
  std::vector<int> order = TreeOrder(links, joints, model->root_);
  if (order.size() != links.size()) {
    for (size_t l = 0; l < links.size(); ++l) {
      if (std::find(order.begin(), order.end(), static_cast<int>(l)) == order.end()) {
        return site.At(link_element[l], "link is on a joint cycle, not connected to the root \"" +
                                            links[model->root_].name + "\"");
      }
    }
  }
  for (size_t l = 0; l < links.size(); ++l) {
    if (links[l].is_world && static_cast<int>(l) != model->root_) {
      return site.At(link_element[l], "the world link must be the root");
    }
  }

  // Massless frames (ROS's base_link, sensor and tool frames) are not bodies: each one on a
  // fixed joint joins the body of its parent at its fixed offset, with its collision shapes
  // and child joints; a massless root hands the root role to the one body fixed to it.
  const int n = static_cast<int>(links.size());
  std::vector<int> body(n);
  std::vector<Eigen::Isometry3d> in_body(n, Eigen::Isometry3d::Identity());
  std::vector<bool> offset(n, false);  // in_body is not the identity: compose with it
  std::vector<std::string> merged;
  for (int l : order) {
    body[l] = l;
    if (l == model->root_ || !massless[l]) continue;
    const Joint& j = joints[links[l].parent_joint];
    if (links[j.parent].is_world) {
      return site.At(link_element[l],
                     "massless link fixed to the world: it has no body to "
                     "join (give it an <inertial> or leave it out)");
    }
    body[l] = body[j.parent];
    in_body[l] = offset[j.parent] ? Eigen::Isometry3d(in_body[j.parent] * j.origin) : j.origin;
    offset[l] = true;
    merged.push_back(links[l].name);
  }
  int dropped_joint = -1;
  int new_root = model->root_;
  if (massless[model->root_]) {
    const int r = model->root_;
    std::vector<int> out;  // joints from the root's body to other bodies
    for (int ji = 0; ji < static_cast<int>(joints.size()); ++ji) {
      if (body[joints[ji].child] == joints[ji].child && body[joints[ji].parent] == r) {
        out.push_back(ji);
      }
    }
    if (out.size() != 1 || joints[out[0]].type != Joint::Type::kFixed) {
      return site.At(link_element[r],
                     "massless root link (no <inertial>) must hold exactly one link with mass "
                     "on a fixed joint, which becomes the root body (it holds " +
                         std::to_string(out.size()) +
                         " links with mass, or one on a moving joint); give it an <inertial>");
    }
    const Joint& j = joints[out[0]];
    dropped_joint = out[0];
    new_root = j.child;
    model->root_frame_ =
        offset[j.parent] ? Eigen::Isometry3d(in_body[j.parent] * j.origin) : j.origin;
    model->has_root_frame_ = true;
    const Eigen::Isometry3d to_new = model->root_frame_.inverse();
    for (int l = 0; l < n; ++l) {
      if (body[l] != r) continue;
      body[l] = new_root;
      in_body[l] = offset[l] ? Eigen::Isometry3d(to_new * in_body[l]) : to_new;
      offset[l] = true;
    }
    merged.insert(merged.begin(), links[r].name);
  }
  if (!merged.empty()) {
    std::string names;
    for (const auto& m : merged) names += (names.empty() ? "" : ", ") + m;
    model->notes_.push_back("merged " + std::to_string(merged.size()) +
                            " massless link(s) on fixed joints into the body they are fixed "
                            "to: " +
                            names);
  }
  for (const auto& [kind, count] : skipped) {
    model->notes_.push_back("skipped " + std::to_string(count) + " <" + kind +
                            "> element(s): " + SkippedReason(kind));
  }

  std::vector<int> new_index(n, -1);
  std::vector<Link> kept;
  for (int l = 0; l < n; ++l) {
    if (body[l] != l) continue;
    new_index[l] = static_cast<int>(kept.size());
    Link k = links[l];
    k.parent_joint = -1;
    k.child_joints.clear();
    kept.push_back(std::move(k));
  }
  for (int l = 0; l < n; ++l) {
    if (body[l] == l) continue;
    for (Shape s : links[l].collisions) {
      s.origin = in_body[l] * s.origin;
      kept[new_index[body[l]]].collisions.push_back(s);
    }
  }
  std::vector<Joint> kept_joints;
  for (int ji = 0; ji < static_cast<int>(joints.size()); ++ji) {
    Joint j = joints[ji];
    if (ji == dropped_joint || body[j.child] != j.child) continue;
    if (offset[j.parent]) j.origin = in_body[j.parent] * j.origin;
    j.parent = new_index[body[j.parent]];
    j.child = new_index[j.child];
    const int nj = static_cast<int>(kept_joints.size());
    kept[j.child].parent_joint = nj;
    kept[j.parent].child_joints.push_back(nj);
    if (j.type == Joint::Type::kRevolute) {
      j.servo = static_cast<int>(model->servos_.size());
      model->servos_.push_back(Servo{j.name, nj, j.axis, j.lower, j.upper});
    }
    kept_joints.push_back(std::move(j));
  }
  // Boards in file order, those on merged frames at their offset in the body they joined.
  for (int l = 0; l < n; ++l) {
    const Link& link = links[l];
    if (link.name.rfind("accel_", 0) != 0) continue;
    if (link.parent_joint < 0 || joints[link.parent_joint].type != Joint::Type::kFixed) {
      return site.At(link_element[l],
                     "acceleration board links (accel_*) must hang on a fixed joint");
    }
    AccelBoard board{link.name, new_index[body[l]], Eigen::Isometry3d::Identity()};
    if (body[l] != l) board.offset = in_body[l];
    model->boards_.push_back(board);
  }

  links = std::move(kept);
  joints = std::move(kept_joints);
  model->root_ = new_index[new_root];
  model->order_ = TreeOrder(links, joints, model->root_);
  for (const Link& link : links) model->total_mass_ += link.mass;
  if (model->total_mass_ <= 0) return site.At(robot, "the robot has no mass");
  return std::shared_ptr<const RobotModel>(std::move(model));
}

Result<std::shared_ptr<const RobotModel>> LoadRobotModel(const std::string& urdf_path) {
  std::ifstream in(urdf_path, std::ios::binary);
  if (!in) return MakeError(urdf_path + ": cannot open robot model (URDF) file");
  std::ostringstream text;
  text << in.rdbuf();
  return ParseRobotModel(text.str(), urdf_path);
}

}  // namespace simloid::sim
