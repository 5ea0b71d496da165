#include "pathsafe/io.hpp"

// Robot and scenario files (docs/conventions.md). Every field is checked here, at the edge, and every
// failure names the file and the JSON path of the field (`obstacles[1].capsule.radius`).
// Documentary keys (`source`, `notes`, `assumptions`, `description`, `_…`) are ignored
// anywhere; any other unknown key is an error, so that a typo never passes silently.

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <set>
#include <sstream>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "pathsafe/cycle.hpp"
#include "urdf_chain.hpp"

namespace pathsafe {

namespace {

using Json = nlohmann::json;
namespace fs = std::filesystem;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;
constexpr double kRadToDeg = 180.0 / kPi;
// A desired-orientation quaternion shorter than this cannot be normalised meaningfully.
constexpr double kMinQuaternionNorm = 1e-12;

std::string format_number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}

std::string join_path(const std::string& path, std::string_view key) {
  const std::string name = key.empty() ? std::string("\"\"") : std::string(key);
  return path.empty() ? name : path + "." + name;
}

std::string index_path(const std::string& path, size_t i) { return path + "[" + std::to_string(i) + "]"; }

bool is_documentary(std::string_view key) { return is_documentary_key(key); }

/// Parses JSON text, naming the file and, for an unrepresentable number or a repeated key,
/// the JSON path where it occurred (nlohmann reports neither on its own).
class JsonReader {
 public:
  explicit JsonReader(std::string file) : file_(std::move(file)) {}

  Json parse(const std::string& text) {
    frames_.clear();
    Json::parser_callback_t callback = [this](int, nlohmann::json::parse_event_t event, Json& parsed) {
      on_event(event, parsed);
      return true;
    };
    try {
      return Json::parse(text, callback);
    } catch (const nlohmann::json::parse_error& e) {
      throw InputError(file_, "JSON", strip_prefix(e.what()) + " (byte " + std::to_string(e.byte) + ")");
    } catch (const nlohmann::json::out_of_range& e) {
      // 406: a number that overflows a double (1e999): JSON has no Inf, so it is not finite.
      const std::string field = current_path();
      throw InputError(file_, field.empty() ? "JSON" : field,
                       "not a finite number (" + strip_prefix(e.what()) + ")");
    } catch (const nlohmann::json::exception& e) {
      throw InputError(file_, "JSON", strip_prefix(e.what()));
    }
  }

 private:
  struct Frame {
    bool is_array = false;
    size_t index = 0;          // array: elements completed so far
    std::string key;           // object: the key being read
    std::set<std::string> keys;
  };

  static std::string strip_prefix(const std::string& what) {
    // "[json.exception.parse_error.101] parse error at ..." -> "parse error at ..."
    const size_t close = what.find("] ");
    return close == std::string::npos ? what : what.substr(close + 2);
  }

  std::string current_path() const {
    std::string path;
    for (const Frame& f : frames_) {
      if (f.is_array) {
        path += "[" + std::to_string(f.index) + "]";
      } else if (!f.key.empty()) {
        path = join_path(path, f.key);
      }
    }
    return path;
  }

  void completed_value() {
    if (!frames_.empty() && frames_.back().is_array) ++frames_.back().index;
  }

  void on_event(nlohmann::json::parse_event_t event, const Json& parsed) {
    using E = nlohmann::json::parse_event_t;
    switch (event) {
      case E::object_start: frames_.push_back(Frame{}); break;
      case E::array_start: frames_.push_back(Frame{true, 0, {}, {}}); break;
      case E::key: {
        Frame& f = frames_.back();
        f.key = parsed.get<std::string>();
        if (!f.keys.insert(f.key).second) throw InputError(file_, current_path(), "duplicate key");
        break;
      }
      case E::object_end:
      case E::array_end:
        frames_.pop_back();
        completed_value();
        break;
      case E::value: completed_value(); break;
    }
  }

  std::string file_;
  std::vector<Frame> frames_;
};

/// Typed access to a parsed document; every failure throws InputError naming `file`.
class Fields {
 public:
  explicit Fields(std::string file) : file_(std::move(file)) {}
  const std::string& file() const noexcept { return file_; }

  [[noreturn]] void fail(const std::string& field, const std::string& what) const {
    throw InputError(file_, field.empty() ? "(document)" : field, what);
  }

  void require_object(const Json& j, const std::string& path) const {
    if (!j.is_object()) fail(path, std::string("must be a JSON object (got ") + j.type_name() + ")");
  }

  /// Rejects keys outside `allowed` (documentary keys excepted).
  void check_keys(const Json& obj, const std::string& path, std::initializer_list<std::string_view> allowed) const {
    for (auto it = obj.begin(); it != obj.end(); ++it) {
      const std::string& key = it.key();
      if (is_documentary(key)) continue;
      if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
      std::string list;
      for (std::string_view a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      fail(join_path(path, key), "unknown key (expected one of: " + list +
                                     "; documentary keys: source, notes, assumptions, description, _*)");
    }
  }

  const Json* find(const Json& obj, std::string_view key) const {
    const auto it = obj.find(key);
    return it == obj.end() ? nullptr : &*it;
  }

  const Json& required(const Json& obj, const std::string& path, std::string_view key, const char* kind) const {
    const Json* j = find(obj, key);
    if (j == nullptr) fail(join_path(path, key), std::string("missing (required ") + kind + ")");
    return *j;
  }

  double number(const Json& j, const std::string& path) const {
    if (!j.is_number()) fail(path, std::string("must be a number (got ") + j.type_name() + ")");
    const double x = j.get<double>();
    if (!std::isfinite(x)) fail(path, "must be finite");
    return x;
  }

  double required_number(const Json& obj, const std::string& path, std::string_view key) const {
    return number(required(obj, path, key, "number"), join_path(path, key));
  }

  double non_negative(const Json& j, const std::string& path) const {
    const double x = number(j, path);
    if (x < 0.0) fail(path, "must be ≥ 0 (got " + format_number(x) + ")");
    return x;
  }

  double positive(const Json& j, const std::string& path) const {
    const double x = number(j, path);
    if (!(x > 0.0)) fail(path, "must be > 0 (got " + format_number(x) + ")");
    return x;
  }

  /// An array of exactly `size` finite numbers.
  std::vector<double> numbers(const Json& j, const std::string& path, size_t size, const char* why = "") const {
    if (!j.is_array()) fail(path, std::string("must be an array of numbers (got ") + j.type_name() + ")");
    if (j.size() != size) {
      fail(path, "must have " + std::to_string(size) + " values" + why + " (got " + std::to_string(j.size()) + ")");
    }
    std::vector<double> out(size);
    for (size_t i = 0; i < size; ++i) out[i] = number(j[i], index_path(path, i));
    return out;
  }

  Vector3 vector3(const Json& j, const std::string& path) const {
    const std::vector<double> v = numbers(j, path, 3);
    return Vector3(v[0], v[1], v[2]);
  }

  std::string string(const Json& j, const std::string& path) const {
    if (!j.is_string()) fail(path, std::string("must be a string (got ") + j.type_name() + ")");
    return j.get<std::string>();
  }

 private:
  std::string file_;
};

std::string read_file(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError(path, "file", "is a directory, not a JSON file");
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int err = errno;
    throw InputError(path, "file", std::string("cannot be read: ") + (err != 0 ? std::strerror(err) : "open failed"));
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(path, "file", "read failed");
  return text.str();
}

/// Re-throws validate()'s std::invalid_argument ("field: what") as InputError.
template <class Fn>
void wrap_validation(const Fields& fields, const std::string& prefix, Fn&& fn) {
  try {
    fn();
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    const size_t colon = msg.find(": ");
    if (colon == std::string::npos) fields.fail(prefix, msg);
    fields.fail(join_path(prefix, msg.substr(0, colon)), msg.substr(colon + 2));
  }
}

/// `link_radius`: one capsule radius per link, the tool segment included [m].
std::vector<double> parse_link_radius(const Fields& in, const Json& j, const std::string& path, int links) {
  if (!j.is_array()) in.fail(path, std::string("must be an array of numbers (got ") + j.type_name() + ")");
  if (j.size() != static_cast<size_t>(links)) {
    in.fail(path, "must have " + std::to_string(links) + " values, one per link (tool included) (got " +
                      std::to_string(j.size()) + ")");
  }
  std::vector<double> radii;
  for (size_t i = 0; i < j.size(); ++i) radii.push_back(in.non_negative(j[i], index_path(path, i)));
  return radii;
}

/// The keys both forms share after the joints: `tool` and `link_radius`, then validate().
void parse_tool_and_radii(const Fields& in, const Json& j, const std::string& path, Robot& robot) {
  if (const Json* tool = in.find(j, "tool")) {
    const std::string tpath = join_path(path, "tool");
    in.require_object(*tool, tpath);
    in.check_keys(*tool, tpath, {"translation"});
    robot.tool = in.vector3(in.required(*tool, tpath, "translation", "array of 3 numbers"), join_path(tpath, "translation"));
  }
  if (const Json* radii = in.find(j, "link_radius")) {
    robot.link_radius = parse_link_radius(in, *radii, join_path(path, "link_radius"), robot.link_count());
  }
  wrap_validation(in, path, [&] { validate(robot); });
}

/// A path in a file, relative to the file's folder `base_dir`; `what` names it in messages.
std::string resolve_path(const Fields& in, const Json& j, const std::string& field, const fs::path& base_dir,
                         const std::string& what) {
  const std::string rel = in.string(j, field);
  if (rel.empty()) in.fail(field, "must not be an empty path");
  fs::path p(rel);
  if (p.is_relative()) p = base_dir / p;
  const std::string resolved = p.lexically_normal().string();
  std::error_code ec;
  if (!fs::exists(resolved, ec)) in.fail(field, what + " '" + resolved + "' does not exist");
  return resolved;
}

/// The URDF form (docs/conventions.md, "URDF robots"): a sidecar naming the URDF, the chain's
/// links, and the braking times the URDF does not hold.
Robot parse_urdf_robot(const Fields& in, const Json& j, const std::string& path, const fs::path& base_dir) {
  in.check_keys(j, path, {"name", "urdf", "base", "tip", "braking_time", "tool", "link_radius"});
  const std::string upath = join_path(path, "urdf");
  const std::string urdf = resolve_path(in, *in.find(j, "urdf"), upath, base_dir, "URDF file");
  std::error_code ec;
  if (!fs::is_regular_file(urdf, ec)) in.fail(upath, "'" + urdf + "' is not a regular file");
  std::optional<std::string> link[2];
  const char* const link_key[2] = {"base", "tip"};
  for (int k = 0; k < 2; ++k) {
    if (const Json* v = in.find(j, link_key[k])) {
      link[k] = in.string(*v, join_path(path, link_key[k]));
      if (link[k]->empty()) in.fail(join_path(path, link_key[k]), "must not be empty");
    }
  }
  UrdfChain urdf_chain = read_urdf_chain(urdf, in.file(), path, link[0], link[1]);
  Robot robot;
  robot.name = urdf_chain.robot_name;
  if (const Json* name = in.find(j, "name")) {
    robot.name = in.string(*name, join_path(path, "name"));
    if (robot.name.empty()) in.fail(join_path(path, "name"), "must not be empty");
  }
  if (robot.name.empty()) robot.name = fs::path(urdf).stem().string();
  const size_t n = urdf_chain.joints.size();
  std::string names;
  for (const std::string& name : urdf_chain.joint_names) names += (names.empty() ? "" : ", ") + name;
  const std::string bpath = join_path(path, "braking_time");
  const Json& t_b = in.required(j, path, "braking_time", "array of numbers");
  (void)in.numbers(t_b, bpath, n, (", one per moving joint of the chain (" + names + ")").c_str());
  for (size_t i = 0; i < n; ++i) urdf_chain.joints[i].braking_time = in.non_negative(t_b[i], index_path(bpath, i));
  robot.joints = std::move(urdf_chain.joints);
  robot.chain = std::move(urdf_chain.chain);
  robot.chain->urdf = fs::absolute(urdf).lexically_normal().string();
  parse_tool_and_radii(in, j, path, robot);
  return robot;
}

Robot parse_robot(const Fields& in, const Json& j, const std::string& path, const fs::path& base_dir) {
  in.require_object(j, path);
  if (in.find(j, "urdf") != nullptr) return parse_urdf_robot(in, j, path, base_dir);
  in.check_keys(j, path, {"name", "joints", "tool", "link_radius"});
  Robot robot;
  robot.name = in.string(in.required(j, path, "name", "string"), join_path(path, "name"));
  if (robot.name.empty()) in.fail(join_path(path, "name"), "must not be empty");

  const std::string jpath = join_path(path, "joints");
  const Json& joints = in.required(j, path, "joints", "array of joints");
  if (!joints.is_array()) in.fail(jpath, std::string("must be an array of joints (got ") + joints.type_name() + ")");
  if (joints.empty()) in.fail(jpath, "must have at least one joint");
  if (joints.size() > static_cast<size_t>(kMaxJoints)) {
    in.fail(jpath, "at most " + std::to_string(kMaxJoints) + " joints are supported (got " +
                       std::to_string(joints.size()) + ")");
  }
  for (size_t i = 0; i < joints.size(); ++i) {
    const Json& jj = joints[i];
    const std::string at = index_path(jpath, i);
    in.require_object(jj, at);
    in.check_keys(jj, at, {"a", "d", "alpha_deg", "theta_offset_deg", "braking_time", "qdot_max_deg_s",
                           "q_min_deg", "q_max_deg"});
    DhJoint joint;
    joint.a = in.required_number(jj, at, "a");
    joint.d = in.required_number(jj, at, "d");
    joint.alpha = in.required_number(jj, at, "alpha_deg") * kDegToRad;
    joint.theta_offset = in.required_number(jj, at, "theta_offset_deg") * kDegToRad;
    joint.braking_time = in.non_negative(in.required(jj, at, "braking_time", "number"), join_path(at, "braking_time"));
    if (const Json* v = in.find(jj, "qdot_max_deg_s")) {
      joint.qdot_max = in.positive(*v, join_path(at, "qdot_max_deg_s")) * kDegToRad;
    }
    if (const Json* v = in.find(jj, "q_min_deg")) joint.q_min = in.number(*v, join_path(at, "q_min_deg")) * kDegToRad;
    if (const Json* v = in.find(jj, "q_max_deg")) joint.q_max = in.number(*v, join_path(at, "q_max_deg")) * kDegToRad;
    if (joint.q_min && joint.q_max && *joint.q_min > *joint.q_max) {
      in.fail(join_path(at, "q_min_deg"), "must not exceed q_max_deg");
    }
    robot.joints.push_back(joint);
  }

  parse_tool_and_radii(in, j, path, robot);
  return robot;
}

Robot parse_robot_text(const std::string& text, const std::string& source) {
  const Json j = JsonReader(source).parse(text);
  return parse_robot(Fields(source), j, "", fs::path(source).parent_path());
}

Obstacle parse_obstacle(const Fields& in, const Json& j, const std::string& at) {
  in.require_object(j, at);
  in.check_keys(j, at, {"point", "velocity", "capsule"});
  const Json* point = in.find(j, "point");
  const Json* capsule = in.find(j, "capsule");
  if ((point == nullptr) == (capsule == nullptr)) {
    in.fail(at, "needs exactly one of {\"point\": [x, y, z]} or {\"capsule\": {\"a\", \"b\", \"radius\"}}");
  }
  const Json* velocity = in.find(j, "velocity");
  if (point != nullptr) {
    const Vector3 p = in.vector3(*point, join_path(at, "point"));
    return velocity ? Obstacle::point(p, in.vector3(*velocity, join_path(at, "velocity"))) : Obstacle::point(p);
  }
  if (velocity != nullptr) in.fail(join_path(at, "velocity"), "belongs to a point; a capsule has velocity_a, velocity_b");
  const std::string cpath = join_path(at, "capsule");
  in.require_object(*capsule, cpath);
  in.check_keys(*capsule, cpath, {"a", "b", "radius", "velocity_a", "velocity_b"});
  const Vector3 a = in.vector3(in.required(*capsule, cpath, "a", "array of 3 numbers"), join_path(cpath, "a"));
  const Vector3 b = in.vector3(in.required(*capsule, cpath, "b", "array of 3 numbers"), join_path(cpath, "b"));
  const double radius = in.non_negative(in.required(*capsule, cpath, "radius", "number"), join_path(cpath, "radius"));
  const Json* v_a = in.find(*capsule, "velocity_a");
  const Json* v_b = in.find(*capsule, "velocity_b");
  if ((v_a == nullptr) != (v_b == nullptr)) {
    in.fail(join_path(cpath, v_a ? "velocity_b" : "velocity_a"), "missing: give both end velocities or neither");
  }
  if (v_a == nullptr) return Obstacle::capsule(a, b, radius);
  return Obstacle::capsule(a, b, radius, in.vector3(*v_a, join_path(cpath, "velocity_a")),
                           in.vector3(*v_b, join_path(cpath, "velocity_b")));
}

Task parse_task(const Fields& in, const Json& j, const std::string& path) {
  in.require_object(j, path);
  in.check_keys(j, path, {"space", "xdot", "x_des", "K"});
  Task task;
  const std::string space = in.string(in.required(j, path, "space", "string"), join_path(path, "space"));
  if (space == "pose") {
    task.space = TaskSpace::Pose;
  } else if (space == "position") {
    task.space = TaskSpace::Position;
  } else {
    in.fail(join_path(path, "space"), "must be \"pose\" or \"position\" (got \"" + space + "\")");
  }
  const size_t m = static_cast<size_t>(task.size());
  const char* why = task.position_only() ? " for a position task" : " for a pose task ([v; w])";
  const std::vector<double> xdot =
      in.numbers(in.required(j, path, "xdot", "array of numbers"), join_path(path, "xdot"), m, why);
  task.xdot = Eigen::Map<const Eigen::VectorXd>(xdot.data(), static_cast<Eigen::Index>(m));

  if (const Json* xd = in.find(j, "x_des")) {
    const std::string xpath = join_path(path, "x_des");
    in.require_object(*xd, xpath);
    in.check_keys(*xd, xpath, {"position", "quaternion_wxyz"});
    DesiredPose pose;
    pose.position = in.vector3(in.required(*xd, xpath, "position", "array of 3 numbers"), join_path(xpath, "position"));
    const Json* quat = in.find(*xd, "quaternion_wxyz");
    if (quat == nullptr && !task.position_only()) {
      in.fail(join_path(xpath, "quaternion_wxyz"), "missing (required for a pose task)");
    }
    if (quat != nullptr) {
      const std::string qpath = join_path(xpath, "quaternion_wxyz");
      const std::vector<double> w = in.numbers(*quat, qpath, 4);
      Eigen::Quaterniond q(w[0], w[1], w[2], w[3]);
      if (!(q.norm() >= kMinQuaternionNorm)) in.fail(qpath, "must not be zero");
      pose.orientation = q.normalized();
    }
    task.x_des = pose;
  }

  task.K = TaskVector::Zero(static_cast<Eigen::Index>(m));  // zero: absent (ε = 0 without x_des)
  if (const Json* k = in.find(j, "K")) {
    const std::string kpath = join_path(path, "K");
    if (k->is_array()) {
      if (k->size() != m) {
        in.fail(kpath, "must be one number or " + std::to_string(m) + " gains (one per task row; got " +
                           std::to_string(k->size()) + ")");
      }
      for (size_t i = 0; i < m; ++i) task.K[static_cast<Eigen::Index>(i)] = in.positive((*k)[i], index_path(kpath, i));
    } else {
      task.K.setConstant(in.positive(*k, kpath));
    }
  } else if (task.x_des) {
    in.fail(join_path(path, "K"), "missing (required when x_des is given)");
  }
  return task;
}

/// Degrees per file unit of joint i: 1 for a prismatic joint, whose entries are metres.
double joint_unit(const Robot& robot, int i) { return robot.joints[static_cast<size_t>(i)].prismatic ? 1.0 : kDegToRad; }

JointVector joint_vector_deg(const Fields& in, const Json& obj, std::string_view key, const Robot& robot) {
  const std::string path(key);
  const int dof = robot.dof();
  const Json& j = in.required(obj, "", key, "array of numbers");
  const std::vector<double> deg =
      in.numbers(j, path, static_cast<size_t>(dof), (", one per joint of the " + std::to_string(dof) + "-joint robot").c_str());
  JointVector out(dof);
  for (int i = 0; i < dof; ++i) out[i] = deg[static_cast<size_t>(i)] * joint_unit(robot, i);
  return out;
}

nlohmann::ordered_json joint_vector_json(const JointVector& v, const Robot& robot) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (int i = 0; i < v.size(); ++i) a.push_back(v[i] / joint_unit(robot, i));
  return a;
}

Scenario parse_scenario_json(const Fields& in, const Json& j, const fs::path& base_dir) {
  in.require_object(j, "");
  in.check_keys(j, "", {"name", "robot", "q_deg", "qdot_deg_s", "obstacles", "t_react", "t_comm", "task"});
  if (const Json* name = in.find(j, "name")) in.string(*name, "name");  // documentary, but a string

  Scenario sc;
  const Json& robot = in.required(j, "", "robot", "robot file path or inline robot object");
  if (robot.is_string()) {
    const std::string resolved = resolve_path(in, robot, "robot", base_dir, "robot file");
    sc.robot = parse_robot_text(read_file(resolved), resolved);  // its errors name the robot file
  } else if (robot.is_object()) {
    sc.robot = parse_robot(in, robot, "robot", base_dir);
  } else {
    in.fail("robot", std::string("must be a robot file path (string) or an inline robot object (got ") +
                         robot.type_name() + ")");
  }

  sc.q = joint_vector_deg(in, j, "q_deg", sc.robot);
  sc.qdot = joint_vector_deg(in, j, "qdot_deg_s", sc.robot);

  const Json& obstacles = in.required(j, "", "obstacles", "array");
  if (!obstacles.is_array()) in.fail("obstacles", std::string("must be an array (got ") + obstacles.type_name() + ")");
  for (size_t i = 0; i < obstacles.size(); ++i) {
    sc.obstacles.push_back(parse_obstacle(in, obstacles[i], index_path("obstacles", i)));
  }

  if (const Json* t = in.find(j, "t_react")) sc.t_react = in.non_negative(*t, "t_react");
  if (const Json* t = in.find(j, "t_comm")) sc.t_comm = in.non_negative(*t, "t_comm");
  if (const Json* t = in.find(j, "task")) sc.task = parse_task(in, *t, "task");
  return sc;
}

nlohmann::ordered_json dh_joints_json(const Robot& robot);

nlohmann::ordered_json robot_to_json(const Robot& robot) {
  nlohmann::ordered_json r;
  r["name"] = robot.name;
  if (robot.chain) {
    r["urdf"] = robot.chain->urdf;
    r["base"] = robot.chain->base;
    r["tip"] = robot.chain->tip;
    nlohmann::ordered_json t_b = nlohmann::ordered_json::array();
    for (const DhJoint& jt : robot.joints) t_b.push_back(jt.braking_time);
    r["braking_time"] = t_b;
  } else {
    r["joints"] = dh_joints_json(robot);
  }
  if (robot.tool) r["tool"] = {{"translation", {robot.tool->x(), robot.tool->y(), robot.tool->z()}}};
  if (!robot.link_radius.empty()) r["link_radius"] = robot.link_radius;
  return r;
}

nlohmann::ordered_json dh_joints_json(const Robot& robot) {
  nlohmann::ordered_json joints = nlohmann::ordered_json::array();
  for (const DhJoint& jt : robot.joints) {
    nlohmann::ordered_json o;
    o["a"] = jt.a;
    o["d"] = jt.d;
    o["alpha_deg"] = jt.alpha * kRadToDeg;
    o["theta_offset_deg"] = jt.theta_offset * kRadToDeg;
    o["braking_time"] = jt.braking_time;
    if (jt.qdot_max) o["qdot_max_deg_s"] = *jt.qdot_max * kRadToDeg;
    if (jt.q_min) o["q_min_deg"] = *jt.q_min * kRadToDeg;
    if (jt.q_max) o["q_max_deg"] = *jt.q_max * kRadToDeg;
    joints.push_back(o);
  }
  return joints;
}

template <class Vec>
nlohmann::ordered_json array_of(const Vec& v, double scale = 1.0) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i] * scale);
  return a;
}

}  // namespace

Robot load_robot(const std::string& path) { return parse_robot_text(read_file(path), path); }

Robot parse_robot(const std::string& text, const std::string& source) { return parse_robot_text(text, source); }

Scenario load_scenario(const std::string& path) { return parse_scenario(read_file(path), path); }

std::string read_text_file(const std::string& path) { return read_file(path); }

void check_json(const std::string& text, const std::string& source) { (void)JsonReader(source).parse(text); }

std::string one_line(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte < 0x20 || byte == 0x7f) {
      char escaped[5];
      std::snprintf(escaped, sizeof escaped, "\\x%02x", byte);
      out += escaped;
    } else {
      out += c;
    }
  }
  return out;
}

bool is_documentary_key(std::string_view key) noexcept {
  return key == "source" || key == "notes" || key == "assumptions" || key == "description" ||
         (!key.empty() && key.front() == '_');
}

Scenario parse_scenario(const std::string& text, const std::string& source) {
  const Json j = JsonReader(source).parse(text);
  return parse_scenario_json(Fields(source), j, fs::path(source).parent_path());
}

std::string scenario_to_json(const Scenario& sc) {
  nlohmann::ordered_json j;
  j["robot"] = robot_to_json(sc.robot);
  j["q_deg"] = joint_vector_json(sc.q, sc.robot);
  j["qdot_deg_s"] = joint_vector_json(sc.qdot, sc.robot);
  nlohmann::ordered_json obstacles = nlohmann::ordered_json::array();
  for (const Obstacle& o : sc.obstacles) {
    if (o.is_point()) {
      nlohmann::ordered_json point = {{"point", array_of(o.c0)}};
      if (o.has_velocity) point["velocity"] = array_of(o.v0);
      obstacles.push_back(point);
    } else {
      nlohmann::ordered_json capsule = {{"a", array_of(o.c0)}, {"b", array_of(o.c1)}, {"radius", o.radius}};
      if (o.has_velocity) {
        capsule["velocity_a"] = array_of(o.v0);
        capsule["velocity_b"] = array_of(o.v1);
      }
      obstacles.push_back({{"capsule", capsule}});
    }
  }
  j["obstacles"] = obstacles;
  j["t_react"] = sc.t_react;
  j["t_comm"] = sc.t_comm;
  if (sc.task) {
    const Task& t = *sc.task;
    nlohmann::ordered_json task;
    task["space"] = t.position_only() ? "position" : "pose";
    task["xdot"] = array_of(t.xdot);
    if (t.x_des) {
      const Eigen::Quaterniond& q = t.x_des->orientation;
      task["x_des"] = {{"position", array_of(t.x_des->position)}, {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}}};
    }
    if (t.K.size() == t.size() && (t.K.array() > 0.0).all()) task["K"] = array_of(t.K);
    j["task"] = task;
  }
  return j.dump(2) + "\n";
}

}  // namespace pathsafe
