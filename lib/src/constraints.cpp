#include "pathsafe/constraints.hpp"

#include <algorithm>
#include <limits>
#include <new>

#include "pathsafe/geometry.hpp"
#include "pathsafe/tolerances.hpp"

namespace pathsafe {

double ConstraintRow::cone_lhs(const Vector3& v_a, const Vector3& v_b) const noexcept {
  const double speed = cone_velocity(v_a, v_b).norm();
  if (speed < kMinPointSpeed) return 0.0;  // a link point this slow imposes nothing
  return linear(v_a, v_b) + cone_weight * speed;
}

int rows_needed(int links, int obstacles, CapsuleRule rule) noexcept {
  const int per_pair = rule == CapsuleRule::Sound ? 4 : 2;
  return links * obstacles * per_pair;
}

LinkObstacleGeometry link_obstacle_geometry(const Vector3& r_a, const Vector3& r_b,
                                            const Obstacle& obstacle) noexcept {
  LinkObstacleGeometry out;
  if (obstacle.is_point()) {
    const SegmentPoint sp = closest_point_on_segment(r_a, r_b, obstacle.c0);
    out.clearance = out.axis_distance = sp.distance;
    out.r_obst = obstacle.c0;
    out.s = sp.s;
    return out;
  }
  const SegmentSegment ss = closest_points_segments(r_a, r_b, obstacle.c0, obstacle.c1);
  out.s = ss.s;
  out.axis_distance = ss.distance;
  out.clearance = ss.distance - obstacle.radius;
  // Nearest rule: the capsule surface point nearest the link, or the axis point itself when
  // the link touches or penetrates the capsule (then f = 0 and only motion away is allowed).
  if (out.clearance > 0.0 && ss.distance > 0.0) {
    out.r_obst = ss.c2 + obstacle.radius * (ss.c1 - ss.c2) / ss.distance;
  } else {
    out.r_obst = ss.c2;
  }
  return out;
}

namespace {

// One linear row, every field written (the slot holds an old row).
void set_row(ConstraintRow& row, int link, int obstacle, RowKind kind, double t_b, const Vector3& g_a,
             const Vector3& g_b, double f) noexcept {
  row.link = link;
  row.obstacle = obstacle;
  row.kind = kind;
  row.corner = 0;
  row.braking_time = t_b;
  row.g_a = g_a;
  row.g_b = g_b;
  row.cone_weight = 0.0;
  row.cone_s = 0.0;
  row.f = f;
}

// Rows are written through an emitter: `paper(...)` receives a pair's two paper rows by their
// coefficients; for every other row, `slot(local)` gives the storage for it (its own, or the
// caller's local one), which is filled in place, and `done(row, first)` receives it (`first`:
// the first row of its pair).

// The paper's two rows of eq. (9) for obstacle point r_obst: Start (g_a = r_obst − r_a, g_b = 0)
// and End (g_a = r_a − r_b, g_b = r_obst − r_a).
template <class Emit>
void paper_rows(int link, int obstacle, double t_b, const Vector3& r_a, const Vector3& back, const Vector3& r_obst,
                double f, Emit& emit) noexcept {
  emit.paper(link, obstacle, t_b, Vector3(r_obst - r_a), back, f);
}

// The `sound` corner rows t_b [(c_k − r_e)ᵀ v_e + ρ ‖v_e‖] ≤ f_s.
template <class Emit>
void sound_rows(int link, int obstacle_index, double t_b, const Vector3& r_a, const Vector3& r_b,
                const Obstacle& obstacle, double f, Emit& emit) noexcept {
  for (int k = 0; k < 2; ++k) {
    const Vector3& c = k == 0 ? obstacle.c0 : obstacle.c1;
    for (int e = 0; e < 2; ++e) {
      ConstraintRow local;
      ConstraintRow& row = emit.slot(local);
      set_row(row, link, obstacle_index, RowKind::Corner, t_b, e == 0 ? Vector3(c - r_a) : Vector3::Zero(),
              e == 1 ? Vector3(c - r_b) : Vector3::Zero(), f);
      row.corner = 2 * k + e;
      row.cone_weight = t_b * obstacle.radius;
      row.cone_s = e;
      emit.done(row, k == 0 && e == 0);
    }
  }
}

// for_each_row's result: the smallest clearance, and the emitter as it ended.
template <class Emit>
struct Emitted {
  Clearance clearance;
  Emit emit;
};

// Every row for every link against every obstacle (eqs. 8–9), in one fixed order, to emit(row).
// The one place that says which rows a pair has, so that the stored rows and the evaluated ones
// (evaluate_rows) are the same rows. The emitter runs as a copy of `start`: a local, whose state
// the compiler keeps in registers, as no store through the rows it writes can reach it. Kept out
// of line: inlined into its caller, its loop ran about 10 % slower (register pressure).
template <class Emit>
[[gnu::noinline]] Emitted<Emit> for_each_row(const Kinematics& kin, const BrakingTimes& tb, ObstacleView obstacles,
                                             CapsuleRule rule, const Emit& start) noexcept {
  Emit emit = start;
  // An evaluating emitter takes the distances of a few pairs first, then their rows: that row
  // loop makes no call, so the link's points and velocities stay in registers.
  constexpr int kChunk = Emit::kChunk;
  Clearance clearance{std::numeric_limits<double>::infinity(), 0, -1};
  for (int i = 1; i <= kin.link_count(); ++i) {
    const Vector3& r_a = kin.point[i - 1];
    const Vector3& r_b = kin.point[i];
    const double t_b = tb.link[i];
    const Vector3 back = r_a - r_b;  // the End row's g_a, one per link
    for (int first = 0; first < obstacles.count(); first += kChunk) {
      const int n = std::min(kChunk, obstacles.count() - first);
      // Each pair's geometry is constructed in its slot of raw storage (a returned value is then
      // written there directly): assigning it would copy a temporary in loads wider than the
      // stores that wrote it, a store-forwarding stall on every pair, and an array of values
      // would be zeroed first.
      alignas(LinkObstacleGeometry) unsigned char storage[kChunk * sizeof(LinkObstacleGeometry)];
      LinkObstacleGeometry* chunk = reinterpret_cast<LinkObstacleGeometry*>(storage);
      for (int j = 0; j < n; ++j)
        new (chunk + j) LinkObstacleGeometry(link_obstacle_geometry(r_a, r_b, obstacles(i, first + j)));
      for (int j = 0; j < n; ++j) {
        const int o = first + j;
        const Obstacle& obstacle = obstacles(i, o);
        const LinkObstacleGeometry& g = *std::launder(chunk + j);
        if (g.clearance < clearance.min_clearance) clearance = Clearance{g.clearance, i, o};
        const double d = g.clearance > 0.0 ? g.clearance : 0.0;
        if (rule == CapsuleRule::Sound && !obstacle.is_point()) {
          // f_s = min over link and axis of ‖c(u) − r_s‖² − ρ² = (d + ρ)² − ρ² (conventions.md, Capsule rules).
          sound_rows(i, o, t_b, r_a, r_b, obstacle, d * (d + 2.0 * obstacle.radius), emit);
        } else {
          paper_rows(i, o, t_b, r_a, back, g.r_obst, d * d, emit);
        }
      }
    }
  }
  return {clearance, emit};
}

// The paper rows of paper_rows() at one velocity field, as ConstraintRow::linear evaluates them
// (the Start row without its zero g_b term), without building them.
struct PaperValues {
  double start, end;
};
PaperValues paper_values(double t_b, const Vector3& g, double end_term, const Vector3& v_a,
                         const Vector3& v_b) noexcept {
  return {t_b * g.dot(v_a), t_b * (end_term + g.dot(v_b))};
}

// Folds the rows, as they are emitted, into one EvaluatedRow per pair on the line δ q̇_nom
// (b = f, shared by the pair; a = the largest row); a pair only if it can_bind.
class PairEvaluator {
 public:
  PairEvaluator(const PointVelocities* v, EvaluatedRow* out, int capacity) noexcept
      : v_(v), out_(out), capacity_(capacity) {}
  void add(const ConstraintRow& row, bool first_of_pair) noexcept {
    const int index = row_++;
    const double a = row.lhs(*v_);
    if (first_of_pair) {
      close();
      if (count_ == capacity_) {
        overflowed_ = true;
        return;
      }
      out_[count_] = EvaluatedRow{a, row.f, index, row.link, row.obstacle};
      open_ = true;
      return;
    }
    if (open_) fold(out_[count_], a, index);
  }
  void add_paper(int link, int obstacle, double t_b, const Vector3& g, const Vector3& back, double f) noexcept {
    close();
    const int index = row_;
    row_ += 2;
    if (count_ == capacity_) {
      overflowed_ = true;
      return;
    }
    const Vector3 &v_a = (*v_)[static_cast<size_t>(link - 1)], &v_b = (*v_)[static_cast<size_t>(link)];
    if (link != link_) {  // the End row's (r_a − r_b)ᵀ v_a, once per link
      link_ = link;
      end_v_ = back.dot(v_a);
    }
    const PaperValues at = paper_values(t_b, g, end_v_, v_a, v_b);
    const bool end_binds = replaces(at.end, at.start);
    const double a = end_binds ? at.end : at.start;
    out_[count_] = EvaluatedRow{a, f, index + (end_binds ? 1 : 0), link, obstacle};
    count_ += can_bind(a, f) ? 1 : 0;  // written either way, so that there is no branch on the data
  }
  /// The entries written, once every row has been added.
  int finish() noexcept {
    close();
    return count_;
  }
  bool overflowed() const noexcept { return overflowed_; }

 private:
  // Whether row value a replaces the pair's `held`: the larger, and a NaN once seen stays.
  static bool replaces(double a, double held) noexcept { return a > held || a != a; }
  // The pair keeps the larger row, selected without a branch (which one is data-dependent).
  static void fold(EvaluatedRow& pair, double a, int index) noexcept {
    const bool larger = replaces(a, pair.a);
    pair.a = larger ? a : pair.a;
    pair.row = larger ? index : pair.row;
  }
  // The open pair (at out_[count_]) is kept only if it can bind: written either way, so that
  // there is no branch on the data.
  void close() noexcept {
    if (open_) count_ += can_bind(out_[count_].a, out_[count_].b) ? 1 : 0;
    open_ = false;
  }

  const PointVelocities* v_;
  EvaluatedRow* out_;
  int capacity_;
  int count_ = 0;
  int row_ = 0;
  bool overflowed_ = false;
  bool open_ = false;  // out_[count_] holds a pair still taking rows
  int link_ = 0;  // the link whose End-row term end_v_ holds
  double end_v_ = 0.0;
};

// The paper rows, as they are emitted, as EvaluatedRows on the line δ u + w: a = row(u),
// b = f − row(w), each only if it can_bind. The only rows it takes are paper rows
// (evaluate_rows_on_line asks for `nearest`).
class LineEvaluator {
 public:
  LineEvaluator(const PointVelocities& v_u, const PointVelocities& v_w, EvaluatedRow* out, int capacity) noexcept
      : v_u_(&v_u), v_w_(&v_w), out_(out), capacity_(capacity) {}
  void add(const ConstraintRow&, bool) noexcept {  // a norm row is not linear in δ
    ++row_;
    overflowed_ = true;
  }
  void add_paper(int link, int obstacle, double t_b, const Vector3& g, const Vector3& back, double f) noexcept {
    const int index = row_;
    row_ += 2;
    if (count_ + 2 > capacity_) {
      overflowed_ = true;
      return;
    }
    const size_t a = static_cast<size_t>(link - 1), b = static_cast<size_t>(link);
    if (link != link_) {  // the End row's (r_a − r_b)ᵀ v_a at u and at w, once per link
      link_ = link;
      end_u_ = back.dot((*v_u_)[a]);
      end_w_ = back.dot((*v_w_)[a]);
    }
    const PaperValues u = paper_values(t_b, g, end_u_, (*v_u_)[a], (*v_u_)[b]);
    const PaperValues w = paper_values(t_b, g, end_w_, (*v_w_)[a], (*v_w_)[b]);
    out_[count_] = EvaluatedRow{u.start, f - w.start, index, link, obstacle};
    count_ += can_bind(u.start, f - w.start) ? 1 : 0;
    out_[count_] = EvaluatedRow{u.end, f - w.end, index + 1, link, obstacle};
    count_ += can_bind(u.end, f - w.end) ? 1 : 0;
  }
  int finish() const noexcept { return count_; }
  bool overflowed() const noexcept { return overflowed_; }

 private:
  const PointVelocities* v_u_;
  const PointVelocities* v_w_;
  EvaluatedRow* out_;
  int capacity_;
  int count_ = 0;
  int row_ = 0;
  bool overflowed_ = false;
  int link_ = 0;  // the link whose End-row terms end_u_, end_w_ hold
  double end_u_ = 0.0, end_w_ = 0.0;
};

// The paper rows, as they are emitted, as pair columns (assemble_pairs asks for `nearest`
// only); for_each_row's order is PaperPairs' link-major order, so link and obstacle are implied.
class PairCollector {
 public:
  explicit PairCollector(PairStorage& out) noexcept
      : x_(out.column(0)), y_(out.column(1)), z_(out.column(2)), f_(out.column(3)), capacity_(out.capacity()) {}
  void add(const ConstraintRow&, bool) noexcept { overflowed_ = true; }  // a norm row is no pair
  void add_paper(int, int, double, const Vector3& g, const Vector3&, double f) noexcept {
    if (count_ == capacity_) {
      overflowed_ = true;
      return;
    }
    x_[count_] = g.x();
    y_[count_] = g.y();
    z_[count_] = g.z();
    f_[count_++] = f;
  }
  int finish() const noexcept { return count_; }
  bool overflowed() const noexcept { return overflowed_; }

 private:
  double *x_, *y_, *z_, *f_;
  int capacity_;
  int count_ = 0;
  bool overflowed_ = false;
};

// Emitters (see above): into a ConstraintSet, optionally evaluating; or evaluating only.
struct StoringEmitter {
  static constexpr int kChunk = 1;
  ConstraintSet* rows;
  PairEvaluator values;  // when `evaluate`
  bool evaluate;
  ConstraintRow& slot(ConstraintRow& local) noexcept {
    ConstraintRow* next = rows->append();
    return next != nullptr ? *next : local;
  }
  void done(const ConstraintRow& row, bool first) noexcept {
    if (evaluate) values.add(row, first);
  }
  void paper(int link, int obstacle, double t_b, const Vector3& g, const Vector3& back, double f) noexcept {
    ConstraintRow local;
    ConstraintRow& start = slot(local);
    set_row(start, link, obstacle, RowKind::Start, t_b, g, Vector3::Zero(), f);
    done(start, true);
    ConstraintRow& end = slot(local);
    set_row(end, link, obstacle, RowKind::End, t_b, back, g, f);
    done(end, false);
  }
};

template <class Evaluator>
struct EvaluatingEmitter {
  static constexpr int kChunk = 8;
  Evaluator values;
  ConstraintRow& slot(ConstraintRow& local) noexcept { return local; }
  void done(const ConstraintRow& row, bool first) noexcept { values.add(row, first); }
  void paper(int link, int obstacle, double t_b, const Vector3& g, const Vector3& back, double f) noexcept {
    values.add_paper(link, obstacle, t_b, g, back, f);
  }
};

}  // namespace

Clearance min_clearance(const Kinematics& kin, ObstacleView obstacles, LinkObstacleGeometry* each) noexcept {
  Clearance out{std::numeric_limits<double>::infinity(), 0, -1};
  for (int i = 1; i <= kin.link_count(); ++i)
    for (int o = 0; o < obstacles.count(); ++o) {
      const Vector3 &r_a = kin.point[i - 1], &r_b = kin.point[i];
      // Kept pairs are constructed in place, as in for_each_row; the others stay a value.
      const double clearance =
          each != nullptr
              ? (new (&each[pair_index(i, o, obstacles.count())])
                     LinkObstacleGeometry(link_obstacle_geometry(r_a, r_b, obstacles(i, o))))->clearance
              : link_obstacle_geometry(r_a, r_b, obstacles(i, o)).clearance;
      if (clearance < out.min_clearance) out = Clearance{clearance, i, o};
    }
  return out;
}

RowEvaluation assemble_rows(const Kinematics& kin, const BrakingTimes& tb, ObstacleView obstacles, CapsuleRule rule,
                            ConstraintSet& rows, const RowValues& at) noexcept {
  rows.clear();
  Emitted<StoringEmitter> done = for_each_row(
      kin, tb, obstacles, rule, StoringEmitter{&rows, PairEvaluator(at.v, at.values, at.capacity), at.v != nullptr});
  rows.clearance = done.clearance;
  RowEvaluation out;
  out.clearance = rows.clearance;
  out.count = done.emit.values.finish();
  out.overflowed = rows.overflowed() || done.emit.values.overflowed();
  return out;
}

namespace {

// Rows from for_each_row into `values`, with the assembly's clearance.
template <class Evaluator>
RowEvaluation evaluate_with(const Kinematics& kin, const BrakingTimes& tb, ObstacleView obstacles, CapsuleRule rule,
                            const Evaluator& values) noexcept {
  Emitted<EvaluatingEmitter<Evaluator>> done =
      for_each_row(kin, tb, obstacles, rule, EvaluatingEmitter<Evaluator>{values});
  RowEvaluation out;
  out.clearance = done.clearance;
  out.count = done.emit.values.finish();
  out.overflowed = done.emit.values.overflowed();
  return out;
}

}  // namespace

RowEvaluation evaluate_rows(const Kinematics& kin, const BrakingTimes& tb, ObstacleView obstacles, CapsuleRule rule,
                            const PointVelocities& v, EvaluatedRow* values, int capacity) noexcept {
  return evaluate_with(kin, tb, obstacles, rule, PairEvaluator(&v, values, capacity));
}

RowEvaluation evaluate_rows_on_line(const Kinematics& kin, const BrakingTimes& tb, ObstacleView obstacles,
                                    CapsuleRule rule, const PointVelocities& v_u, const PointVelocities& v_w,
                                    EvaluatedRow* values, int capacity) noexcept {
  if (rule != CapsuleRule::Nearest) {
    RowEvaluation out;
    out.overflowed = true;
    return out;
  }
  return evaluate_with(kin, tb, obstacles, rule, LineEvaluator(v_u, v_w, values, capacity));
}

RowEvaluation assemble_pairs(const Kinematics& kin, const BrakingTimes& tb, ObstacleView obstacles, CapsuleRule rule,
                             PairStorage& pairs) noexcept {
  if (rule != CapsuleRule::Nearest) {
    RowEvaluation out;
    out.overflowed = true;
    return out;
  }
  return evaluate_with(kin, tb, obstacles, rule, PairCollector(pairs));
}

ConstraintRow paper_row(const Kinematics& kin, const BrakingTimes& tb, PaperPairs pairs, int k) noexcept {
  const int p = k / 2, i = pairs.link(p);
  const Vector3 back = kin.point[static_cast<size_t>(i - 1)] - kin.point[static_cast<size_t>(i)];
  const double t_b = tb.link[static_cast<size_t>(i)];
  ConstraintRow row;
  if (k % 2 == 0) {
    set_row(row, i, pairs.obstacle(p), RowKind::Start, t_b, pairs.w(p), Vector3::Zero(), pairs.f[p]);
  } else {
    set_row(row, i, pairs.obstacle(p), RowKind::End, t_b, back, pairs.w(p), pairs.f[p]);
  }
  return row;
}

namespace {

// paper_excess, with or without writing each row's excess (two loops, no branch per pair). Two
// pairs of a link are one packet: start = t_b wᵀv_a and end = t_b (end_v + wᵀv_b), with wᵀv in
// Eigen's order for a 3-vector, (w_x v_x + w_y v_y) + w_z v_z (ConstraintRow::linear's roundings;
// its Start row adds a zero g_b term, which changes no value). An odd count's last packet takes
// the pair before it again (the largest, the NaN test and each excess are unchanged by that); a
// link with one pair is one pair in both lanes.
template <bool kEach>
double pair_excess(const Kinematics& kin, const BrakingTimes& tb, PaperPairs pairs, const PointVelocities& v,
                   double* excess) noexcept {
  using Lanes = Eigen::Array2d;  // two pairs
  using Column = Eigen::Map<const Lanes>;
  struct Rows {
    Lanes start, end;
  };
  Lanes worst = Lanes::Zero();
  Lanes sum = Lanes::Zero();  // NaN exactly when some excess is NaN (or +inf and −inf meet: fail-safe too)
  const int step = pairs.per_link;
  for (int first = 0, link = 1; first < pairs.count; first += step, ++link) {
    const size_t b = static_cast<size_t>(link), a = b - 1;  // the link's, once for its pairs
    const Vector3 v_a = v[a], v_b = v[b];
    const double t_b = tb.link[b];
    const double end_v = Vector3(kin.point[a] - kin.point[b]).dot(v_a);
    const auto rows = [&](const Lanes& x, const Lanes& y, const Lanes& z, const Lanes& f) noexcept {
      return Rows{t_b * ((x * v_a.x() + y * v_a.y()) + z * v_a.z()) - f,
                  t_b * (end_v + ((x * v_b.x() + y * v_b.y()) + z * v_b.z())) - f};
    };
    const int last = std::min(first + step, pairs.count);
    if (last - first == 1) {
      const Rows r = rows(Lanes::Constant(pairs.w_x[first]), Lanes::Constant(pairs.w_y[first]),
                          Lanes::Constant(pairs.w_z[first]), Lanes::Constant(pairs.f[first]));
      if (kEach) Eigen::Map<Lanes>(excess + 2 * first) = Lanes(r.start[0], r.end[0]);
      sum += r.start + r.end;
      worst = worst.max(r.start).max(r.end);
      continue;
    }
    for (int next = first; next < last; next += 2) {
      const int p = std::min(next, last - 2);
      const Rows r = rows(Column(pairs.w_x + p), Column(pairs.w_y + p), Column(pairs.w_z + p), Column(pairs.f + p));
      if (kEach) {
        Eigen::Map<Lanes>(excess + 2 * p) = Lanes(r.start[0], r.end[0]);
        Eigen::Map<Lanes>(excess + 2 * p + 2) = Lanes(r.start[1], r.end[1]);
      }
      sum += r.start + r.end;
      worst = worst.max(r.start).max(r.end);
    }
  }
  const double total = sum[0] + sum[1];
  return total != total ? std::numeric_limits<double>::quiet_NaN() : std::max(worst[0], worst[1]);
}

}  // namespace

double paper_excess(const Kinematics& kin, const BrakingTimes& tb, PaperPairs pairs, const PointVelocities& v,
                    double* excess) noexcept {
  if (pairs.per_link < 1) return pairs.count == 0 ? 0.0 : std::numeric_limits<double>::quiet_NaN();
  return excess != nullptr ? pair_excess<true>(kin, tb, pairs, v, excess)
                           : pair_excess<false>(kin, tb, pairs, v, nullptr);
}

}  // namespace pathsafe
