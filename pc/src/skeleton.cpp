#include <algorithm>
#include "pathsafe/pc/skeleton.hpp"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "pathsafe/io.hpp"

namespace pathsafe::pc {

const std::array<const char*, kSkeletonJoints>& skeleton_joint_names() noexcept {
  static const std::array<const char*, kSkeletonJoints> names = {
      "head", "neck", "torso", "left_shoulder", "left_elbow", "left_hand", "right_shoulder", "right_elbow",
      "right_hand", "left_hip", "left_knee", "left_foot", "right_hip", "right_knee", "right_foot"};
  return names;
}

// Radii: half the mean breadth / depth of each segment of a 50th-percentile adult, rounded up
// to the centimetre, after DIN 33402-2:2005 (body dimensions) and the segment circumferences in
// NASA-STD-3000 Vol. I §3 (anthropometry); the skeleton's joint positions give the lengths
// (tracked, so no length table is needed). Hands are spheres around the tracked hand joint,
// large enough to cover the fingers (hand length ≈ 0.19 m).
BodyModel default_body() {
  using J = SkeletonJoint;
  return BodyModel{{
      {J::Head, J::Neck, 0.11, "head"},
      {J::Neck, J::Torso, 0.16, "upper_torso"},
      {J::LeftShoulder, J::RightShoulder, 0.08, "shoulders"},
      {J::Torso, J::LeftHip, 0.14, "left_lower_torso"},
      {J::Torso, J::RightHip, 0.14, "right_lower_torso"},
      {J::LeftShoulder, J::LeftElbow, 0.06, "left_upper_arm"},
      {J::LeftElbow, J::LeftHand, 0.05, "left_forearm"},
      {J::LeftHand, J::LeftHand, 0.10, "left_hand"},
      {J::RightShoulder, J::RightElbow, 0.06, "right_upper_arm"},
      {J::RightElbow, J::RightHand, 0.05, "right_forearm"},
      {J::RightHand, J::RightHand, 0.10, "right_hand"},
      {J::LeftHip, J::LeftKnee, 0.09, "left_thigh"},
      {J::LeftKnee, J::LeftFoot, 0.07, "left_shank"},
      {J::RightHip, J::RightKnee, 0.09, "right_thigh"},
      {J::RightKnee, J::RightFoot, 0.07, "right_shank"},
  }};
}

int body_obstacles(const BodyModel& body, const SkeletonFrame& frame, Obstacle* out) noexcept {
  return body_obstacles(body, frame, nullptr, out);
}

int body_obstacles(const BodyModel& body, const SkeletonFrame& frame, const SkeletonVelocities* velocity,
                   Obstacle* out) noexcept {
  int k = 0;
  for (const BodyCapsule& c : body.capsules) {
    out[k++] = velocity == nullptr
                   ? Obstacle::capsule(frame[c.from], frame[c.to], c.radius)
                   : Obstacle::capsule(frame[c.from], frame[c.to], c.radius, (*velocity)[static_cast<int>(c.from)],
                                       (*velocity)[static_cast<int>(c.to)]);
  }
  return k;
}

SkeletonTrajectory::SkeletonTrajectory(std::vector<SkeletonFrame> frames) : frames_(std::move(frames)) {
  for (size_t i = 1; i < frames_.size(); ++i) {
    if (!(frames_[i].t > frames_[i - 1].t)) throw std::invalid_argument("skeleton frames: time must increase");
  }
}

const SkeletonFrame* SkeletonTrajectory::latest(double t) const noexcept {
  if (frames_.empty() || t < frames_.front().t) return nullptr;
  const int n = size();
  if (cursor_ >= n || frames_[static_cast<size_t>(cursor_)].t > t) {  // went back in time: search
    const auto after = std::upper_bound(frames_.begin(), frames_.end(), t,
                                        [](double x, const SkeletonFrame& f) { return x < f.t; });
    cursor_ = static_cast<int>(after - frames_.begin()) - 1;
  }
  while (cursor_ + 1 < n && frames_[static_cast<size_t>(cursor_ + 1)].t <= t) ++cursor_;
  return &frames_[static_cast<size_t>(cursor_)];
}

bool SkeletonTrajectory::interpolate(double t, SkeletonFrame& out) const noexcept {
  const SkeletonFrame* a = latest(t);
  if (a == nullptr) return false;
  out = *a;
  const int next = cursor_ + 1;
  if (next < size()) {
    const SkeletonFrame& b = frames_[static_cast<size_t>(next)];
    const double x = (t - a->t) / (b.t - a->t);
    for (int j = 0; j < kSkeletonJoints; ++j) out.joint[j] = a->joint[j] + x * (b.joint[j] - a->joint[j]);
  }
  out.t = t;
  return true;
}

SkeletonTrajectory load_skeleton_csv(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw InputError(path, "file", "cannot open skeleton CSV");
  std::ostringstream text;
  text << file.rdbuf();
  if (file.bad()) throw InputError(path, "file", "read failed");
  return parse_skeleton_csv(text.str(), path);
}

SkeletonTrajectory parse_skeleton_csv(const std::string& text, const std::string& path) {
  std::istringstream in(text);
  const auto& names = skeleton_joint_names();
  std::vector<std::string> expected{"t"};
  for (const char* name : names)
    for (const char* axis : {"_x", "_y", "_z"}) expected.push_back(std::string(name) + axis);

  std::vector<SkeletonFrame> frames;
  std::string line;
  int line_no = 0;
  bool have_header = false;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    const std::string where = "line " + std::to_string(line_no);
    if (!have_header) {
      for (size_t c = 0; c < expected.size(); ++c) {
        if (c >= cells.size()) throw InputError(path, where, "header is missing column '" + expected[c] + "'");
        if (cells[c] != expected[c])
          throw InputError(path, where, "header column " + std::to_string(c + 1) + " is '" + cells[c] +
                                            "', expected '" + expected[c] + "'");
      }
      if (cells.size() != expected.size())
        throw InputError(path, where, "header has " + std::to_string(cells.size()) + " columns, expected 46");
      have_header = true;
      continue;
    }
    if (cells.size() != expected.size()) {
      const std::string missing = cells.size() < expected.size() ? expected[cells.size()] : "";
      throw InputError(path, where,
                       "has " + std::to_string(cells.size()) + " values, expected 46" +
                           (missing.empty() ? std::string() : " (first missing: " + missing + ")"));
    }
    SkeletonFrame frame;
    for (size_t c = 0; c < cells.size(); ++c) {
      double value = 0.0;
      try {
        size_t used = 0;
        value = std::stod(cells[c], &used);
        if (used != cells[c].size() && cells[c].find_first_not_of(" \t", used) != std::string::npos)
          throw std::invalid_argument("trailing text");
      } catch (const std::exception&) {
        throw InputError(path, where + ", " + expected[c], "'" + cells[c] + "' is not a number");
      }
      if (!std::isfinite(value)) throw InputError(path, where + ", " + expected[c], "must be finite");
      if (c == 0) frame.t = value;
      else frame.joint[(c - 1) / 3][static_cast<int>((c - 1) % 3)] = value;
    }
    if (!frames.empty() && !(frame.t > frames.back().t))
      throw InputError(path, where + ", t", "time must increase (previous " + std::to_string(frames.back().t) + ")");
    frames.push_back(frame);
  }
  if (!have_header) throw InputError(path, "line 1", "missing header");
  return SkeletonTrajectory(std::move(frames));
}

void write_skeleton_csv(const SkeletonTrajectory& trajectory, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot write");
  out << "t";
  for (const char* name : skeleton_joint_names()) out << ',' << name << "_x," << name << "_y," << name << "_z";
  out << '\n' << std::setprecision(9);
  for (const SkeletonFrame& f : trajectory.frames()) {
    out << f.t;
    for (const Vector3& p : f.joint) out << ',' << p.x() << ',' << p.y() << ',' << p.z();
    out << '\n';
  }
}

}  // namespace pathsafe::pc
