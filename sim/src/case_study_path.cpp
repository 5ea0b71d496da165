#include "pathsafe/sim/case_study_path.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "pathsafe/io.hpp"

namespace pathsafe::sim {

namespace {

using Json = nlohmann::json;
namespace fs = std::filesystem;

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
constexpr double kMinQuaternionNorm = 1e-12;  // shorter cannot be normalised meaningfully

std::string number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}

class Reader {
 public:
  Reader(std::string file, const Json& j) : file_(std::move(file)), j_(j) {}

  [[noreturn]] void fail(const std::string& field, const std::string& what) const {
    throw InputError(file_, field, what);
  }

  const Json& required(const char* key) const {
    const auto it = j_.find(key);
    if (it == j_.end()) fail(key, "missing");
    return *it;
  }
  bool has(const char* key) const { return j_.contains(key); }

  double number_at(const Json& v, const std::string& field) const {
    if (!v.is_number()) fail(field, "must be a number");
    const double x = v.get<double>();
    if (!std::isfinite(x)) fail(field, "must be finite");
    return x;
  }
  double positive(const char* key) const {
    const double x = number_at(required(key), key);
    if (!(x > 0.0)) fail(key, "must be > 0 (got " + number(x) + ")");
    return x;
  }
  double positive_or(const char* key, double fallback) const { return has(key) ? positive(key) : fallback; }
  int integer_at_least(const char* key, int lo) const {
    const Json& v = required(key);
    if (!v.is_number_integer()) fail(key, "must be an integer");
    const long long x = v.get<long long>();
    if (x < lo || x > 1000000) fail(key, "must be an integer in [" + std::to_string(lo) + ", 1000000]");
    return static_cast<int>(x);
  }
  std::vector<double> numbers(const char* key, size_t size) const {
    const Json& v = required(key);
    if (!v.is_array()) fail(key, "must be an array of " + std::to_string(size) + " numbers");
    if (v.size() != size) {
      fail(key, "must have " + std::to_string(size) + " values (got " + std::to_string(v.size()) + ")");
    }
    std::vector<double> out;
    for (size_t i = 0; i < v.size(); ++i) out.push_back(number_at(v[i], std::string(key) + "[" + std::to_string(i) + "]"));
    return out;
  }
  Vector3 vector3(const char* key) const {
    const std::vector<double> v = numbers(key, 3);
    return Vector3(v[0], v[1], v[2]);
  }

 private:
  std::string file_;
  const Json& j_;
};

// The library's strict JSON check (repeated keys at any depth, overflowing numbers), then parse.
Json parse_json(const std::string& text, const std::string& file) {
  check_json(text, file);
  return Json::parse(text);
}

}  // namespace

CaseStudyPath load_case_study_path(const std::string& file, const std::string& robot_file) {
  return parse_case_study_path(read_text_file(file), file, robot_file);
}

CaseStudyPath parse_case_study_path(const std::string& text, const std::string& file, const std::string& robot_file) {
  const Json j = parse_json(text, file);
  if (!j.is_object()) throw InputError(file, "JSON", "the top level must be an object");
  static const std::set<std::string> known = {"robot", "p0", "p1", "quaternion_wxyz", "speed", "acceleration",
                                              "iterations", "step", "direction", "repetitions", "q_seed_deg",
                                              "grid_step", "sigma_min_threshold"};
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (!is_documentary_key(it.key()) && known.count(it.key()) == 0) throw InputError(file, it.key(), "unknown key");
  }
  const Reader in(file, j);
  CaseStudyPath cs;
  cs.file = file;

  const Json& robot = in.required("robot");
  if (!robot.is_string() || robot.get<std::string>().empty()) in.fail("robot", "must be a path to a robot file");
  fs::path robot_path(robot.get<std::string>());
  if (robot_path.is_relative()) robot_path = fs::path(file).parent_path() / robot_path;
  cs.robot_file = robot_file.empty() ? robot_path.lexically_normal().string() : robot_file;
  cs.robot = load_robot(cs.robot_file);  // its InputError names the robot file

  cs.p0 = in.vector3("p0");
  cs.p1 = in.vector3("p1");
  if ((cs.p1 - cs.p0).norm() <= 0.0) in.fail("p1", "must differ from p0");

  const std::vector<double> wxyz = in.numbers("quaternion_wxyz", 4);
  Eigen::Quaterniond quat(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
  if (!(quat.norm() > kMinQuaternionNorm)) in.fail("quaternion_wxyz", "must not be zero");
  cs.orientation = quat.normalized();

  cs.speed = in.positive("speed");
  cs.acceleration = in.positive("acceleration");
  cs.iterations = in.integer_at_least("iterations", 1);
  cs.step = in.positive("step");
  cs.direction = in.vector3("direction");
  if (!(cs.direction.norm() > 0.0)) in.fail("direction", "must be a non-zero vector");
  cs.direction.normalize();
  cs.repetitions = in.has("repetitions") ? in.integer_at_least("repetitions", 1) : 1;

  const std::vector<double> seed = in.numbers("q_seed_deg", static_cast<size_t>(cs.robot.dof()));
  cs.q_seed.resize(cs.robot.dof());
  for (int i = 0; i < cs.robot.dof(); ++i) {
    const double q = seed[i] * kDegToRad;
    const DhJoint& jt = cs.robot.joints[i];
    if ((jt.q_min && q < *jt.q_min) || (jt.q_max && q > *jt.q_max)) {
      in.fail("q_seed_deg[" + std::to_string(i) + "]", "outside the robot's joint limits (" + number(seed[i]) + " deg)");
    }
    cs.q_seed[i] = q;
  }

  cs.joint_path.grid_step = in.positive_or("grid_step", cs.joint_path.grid_step);
  if (in.has("sigma_min_threshold")) {
    const double s = in.number_at(j.at("sigma_min_threshold"), "sigma_min_threshold");
    if (s < 0.0) in.fail("sigma_min_threshold", "must be >= 0 (got " + number(s) + ")");
    cs.joint_path.sigma_min_threshold = s;
  }
  return cs;
}

CartesianPath make_cartesian_path(const CaseStudyPath& cs) {
  return rapid_zigzag_path(cs.p0, cs.p1, cs.orientation, cs.speed, cs.acceleration, cs.iterations, cs.step,
                           cs.direction, cs.repetitions);
}

JointPath make_joint_path(const CaseStudyPath& cs) {
  return JointPath(cs.robot, make_cartesian_path(cs), cs.q_seed, cs.joint_path);
}

}  // namespace pathsafe::sim
