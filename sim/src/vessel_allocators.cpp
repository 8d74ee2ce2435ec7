// The vessel loop's allocators (vessel_dp.hpp): the table, MSS's fixed-angle pseudoinverse, and
// the exact online QP with each azimuth's reach in one control step (docs/vessels.md#allocators).
#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <memory>

#include "thrustlut/failure_set.hpp"
#include "thrustlut/node_solver.hpp"
#include "thrustlut/sim/vessel_dp.hpp"

#include "sim_internal.hpp"

namespace thrustlut::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
// The fixed-angle search's grid step.
constexpr double kAngleStep = 1.0 * kDeg;
// Narrowest reach window the QP is given: just above the layouts' thin-sector limit (0.1 deg).
constexpr double kMinWindow = 0.1001 * kDeg;
// A unit whose thrust is below this fraction of its rating is idle (its direction is round-off).
constexpr double kIdleFraction = 1e-9;

// Column of the configuration matrix for a unit pushing along absolute direction d.
Eigen::Vector3d Column(const Thruster& t, double d) { return {std::cos(d), std::sin(d), t.x * std::sin(d) - t.y * std::cos(d)}; }

double Condition(const Eigen::MatrixXd& b) {
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(b);
  const Eigen::VectorXd s = svd.singularValues();
  return s(s.size() - 1) > 0.0 ? s(0) / s(s.size() - 1) : INFINITY;
}

// Candidate angles (from the mount) of a unit: its sector on a 1-degree grid; a tunnel only 0.
std::vector<double> Candidates(const Thruster& t) {
  if (t.fixed_axis()) return {0.0};
  // A 360 unit's angle and the opposite one give the same column up to its sign (the pseudoinverse's
  // thrust is signed): half a turn is every choice.
  const double bar = t.type == ThrusterType::kAzimuth360 ? 0.5 * kPi - kAngleStep : t.max_swing;
  std::vector<double> out;
  for (double a = -std::floor(bar / kAngleStep) * kAngleStep; a <= bar + 1e-12; a += kAngleStep) out.push_back(a);
  return out;
}

void Fill(const Layout& layout, const std::vector<double>& angles, Eigen::MatrixXd* b) {
  for (size_t i = 0; i < layout.thrusters.size(); ++i) {
    const Thruster& t = layout.thrusters[i];
    b->col(static_cast<Eigen::Index>(i)) = Column(t, t.mount_angle + angles[i]);
  }
}

// Force and moment of signed thrusts f_i along mount + theta_i.
void ProducedBy(const Layout& layout, const double* thrust, const double* theta, double out[3]) {
  out[0] = out[1] = out[2] = 0.0;
  for (size_t i = 0; i < layout.thrusters.size(); ++i) {
    const Eigen::Vector3d c = Column(layout.thrusters[i], layout.thrusters[i].mount_angle + theta[i]);
    for (int a = 0; a < 3; ++a) out[a] += thrust[i] * c(a);
  }
}

class FixedPinvAllocator final : public DpAllocator {
 public:
  explicit FixedPinvAllocator(const Layout& layout) : layout_(layout) {
    angles_ = FixedPinvAngles(layout, &condition_);
    b_ = Eigen::MatrixXd(3, static_cast<Eigen::Index>(layout.thrusters.size()));
    Fill(layout, angles_, &b_);
    pinv_ = b_.completeOrthogonalDecomposition().pseudoInverse();
  }
  // The failed units' columns removed (zeroed): the pseudoinverse of what is left, the same angles.
  std::string Fail(const std::vector<int>& failed) override {
    for (int i : failed) b_.col(i).setZero();
    pinv_ = b_.completeOrthogonalDecomposition().pseudoInverse();
    return "pseudoinverse without the failed columns";
  }
  const char* name() const override { return "pinv"; }
  void Allocate(const double tau[3], const double*, DpCommand* out) override {
    const Eigen::VectorXd f = pinv_ * Eigen::Vector3d(tau[0], tau[1], tau[2]);
    out->clipped = false;
    double thrust[kMaxThrusters];
    for (size_t i = 0; i < layout_.thrusters.size(); ++i) {
      const Thruster& t = layout_.thrusters[i];
      // Clipped to what the unit can give at its fixed angle: a tunnel both ways, a 360 unit both
      // ways (it would turn round), a sector azimuth ahead only (its reverse is outside the sector).
      const double hi = t.max_thrust;
      const double lo = t.fixed_axis() ? -t.max_reverse_thrust : t.type == ThrusterType::kAzimuth360 ? -t.max_thrust : 0.0;
      const double v = std::isfinite(f(static_cast<Eigen::Index>(i))) ? f(static_cast<Eigen::Index>(i)) : 0.0;
      thrust[i] = std::clamp(v, lo, hi);
      out->clipped = out->clipped || thrust[i] != v;
      ThrusterCommand& c = out->thruster[i];
      c = ThrusterCommand{};
      c.thrust = thrust[i];
      c.theta = angles_[i];
      out->theta_cmd[i] = angles_[i];
    }
    ProducedBy(layout_, thrust, angles_.data(), out->produced);
    out->status = out->clipped ? AllocStatus::kSaturated : AllocStatus::kOk;
  }

 private:
  Layout layout_;
  std::vector<double> angles_;
  double condition_ = 0.0;
  Eigen::MatrixXd b_, pinv_;
};

using detail::ToAllocStatus;

// One step's convex problem: each azimuth confined to what it reaches in one control step around
// its present angle, a reversible 360-degree unit to that window or the opposite one (its propeller
// reversed: SIMosv.m's -1 <= u <= 1).
struct StepAnswer {
  int rank = 3;          // 0 ok, 1 saturated, 2 infeasible (3: none yet)
  double score = INFINITY;  // ok: the objective sum w |T~|^2; saturated: |tau - target|
  double thrust[kMaxThrusters] = {}, angle[kMaxThrusters] = {};
  AllocStatus status = AllocStatus::kInfeasible;
};

class ReachQpAllocator final : public DpAllocator {
 public:
  ReachQpAllocator(const Layout& layout, const Vessel& vessel, double dt) : layout_(layout), vessel_(vessel), dt_(dt) {
    if (layout.objective.kind != ObjectiveKind::kQuadratic) {
      throw InputError("simulate dp --vessel --allocator qp: layout '" + layout.name + "' has objective " +
                       ToString(layout.objective.kind) + "; the online QP with azimuth reach solves the quadratic objective only");
    }
    for (size_t i = 0; i < layout.thrusters.size(); ++i) {
      const Thruster& t = layout.thrusters[i];
      if (t.swing_weight != 1.0) {
        throw InputError("simulate dp --vessel --allocator qp: thruster '" + t.name +
                         "' has swing_weight != 1; the online QP with azimuth reach weighs both thrust components alike");
      }
      if (t.type == ThrusterType::kAzimuth360 && vessel.dynamics[i].slew_rate > 0.0) reversible_.push_back(static_cast<int>(i));
    }
    failed_.assign(layout.thrusters.size(), false);
    for (size_t i = 0; i < layout.thrusters.size(); ++i) live_.push_back(static_cast<int>(i));
    if (reversible_.size() > kMaxReversible) {
      throw InputError("simulate dp --vessel --allocator qp: " + std::to_string(reversible_.size()) +
                       " slew-limited 360-degree units: at most " + std::to_string(kMaxReversible) +
                       " (each doubles the QPs solved per step)");
    }
  }
  const char* name() const override { return "qp"; }
  // From now on each step's problem has only the remaining thrusters; the failed ones get zero at
  // their present angle.
  std::string Fail(const std::vector<int>& failed) override {
    for (int i : failed) failed_[static_cast<size_t>(i)] = true;
    live_.clear();
    dead_.clear();
    for (size_t i = 0; i < failed_.size(); ++i) (failed_[i] ? dead_ : live_).push_back(static_cast<int>(i));
    reversible_.erase(std::remove_if(reversible_.begin(), reversible_.end(),
                                     [this](int i) { return failed_[static_cast<size_t>(i)]; }),
                      reversible_.end());
    have_last_ = false;
    return "online QP of the remaining thrusters";
  }
  void Allocate(const double tau[3], const double* theta, DpCommand* out) override {
    StepAnswer best;
    if (!(std::isfinite(tau[0]) && std::isfinite(tau[1]) && std::isfinite(tau[2]))) {
      for (size_t i = 0; i < layout_.thrusters.size(); ++i) best.angle[i] = theta[i];  // zero thrust, angles held
      best.status = AllocStatus::kInvalid;
    } else {
      for (unsigned mask = 0; mask < (1u << reversible_.size()); ++mask) {
        StepAnswer a = Solve(tau, theta, mask, true);
        if (a.rank < best.rank || (a.rank == best.rank && a.score < best.score * (1.0 - 1e-12))) best = a;
      }
      // Windows that give no answer, or not even half the demand (typically after a failure, when
      // the units left point the wrong way): the whole-sector optimum is commanded instead, so the
      // servos turn the units towards it (the plant's slew limit and thrust interlock act
      // meanwhile); reported saturated, since this step cannot give it.
      const double demand = std::sqrt(tau[0] * tau[0] + tau[1] * tau[1] + tau[2] * tau[2]);
      if (best.rank >= 2 || (best.rank == 1 && best.score > kReorientFraction * demand)) {
        const StepAnswer plan = Solve(tau, theta, 0, false);
        if (plan.rank == 0 || (plan.rank == 1 && (best.rank >= 2 || plan.score < best.score))) {
          best = plan;
          best.status = AllocStatus::kSaturated;
        }
      }
      // No window gave an answer (rank 3, or infeasible): the previous step's command is held,
      // reported infeasible.
      if (best.rank >= 2 && have_last_) {
        best = last_;
        best.status = AllocStatus::kInfeasible;
      }
      if (best.rank < 2) {
        last_ = best;
        have_last_ = true;
      }
    }
    out->status = best.status;
    out->clipped = false;
    for (size_t i = 0; i < layout_.thrusters.size(); ++i) {
      ThrusterCommand& c = out->thruster[i];
      c = ThrusterCommand{};
      c.thrust = best.thrust[i];
      c.theta = best.angle[i];
      out->theta_cmd[i] = best.angle[i];
    }
    ProducedBy(layout_, best.thrust, best.angle, out->produced);
  }

 private:
  static constexpr size_t kMaxReversible = 4;
  static constexpr double kReorientFraction = 0.5;  // of |tau|: a saturated window's shortfall

  // One convex problem: each slew-limited azimuth confined to its reach window (`windowed`; the
  // reversible ones per `mask`), or every unit to its whole sector.
  StepAnswer Solve(const double tau[3], const double* theta, unsigned mask, bool windowed) const {
    Layout step = layout_;
    double centre[kMaxThrusters] = {};
    bool reversed[kMaxThrusters] = {};
    for (size_t k = 0; k < reversible_.size(); ++k) reversed[reversible_[k]] = (mask >> k) & 1u;
    for (size_t i = 0; i < step.thrusters.size(); ++i) {
      Thruster& t = step.thrusters[i];
      const ThrusterDynamics& d = vessel_.dynamics[i];
      if (t.fixed_axis() || d.slew_rate <= 0.0 || !windowed) continue;
      const double reach = std::max(d.slew_rate * dt_, kMinWindow);
      double lo = theta[i] - reach, hi = theta[i] + reach;
      if (t.type == ThrusterType::kAzimuth) {
        lo = std::max(lo, -t.max_swing);
        hi = std::min(hi, t.max_swing);
        if (hi - lo < 2.0 * kMinWindow) {  // at a sector's edge: the narrowest window inside it
          lo = std::clamp(lo, -t.max_swing, t.max_swing - 2.0 * kMinWindow);
          hi = lo + 2.0 * kMinWindow;
        }
      }
      centre[i] = 0.5 * (lo + hi);
      t.type = ThrusterType::kAzimuth;
      t.mount_angle = std::remainder(t.mount_angle + centre[i] + (reversed[i] ? kPi : 0.0), 2.0 * kPi);
      if (t.mount_angle <= -kPi) t.mount_angle = kPi;
      t.max_swing = 0.5 * (hi - lo);
    }
    // The working thrusters only (all of them until a failure is detected).
    if (!dead_.empty()) step = RemainingLayout(step, dead_);
    const AllocationModel model(step);
    NodeSolver solver(model, SolverKind::kActiveSet, layout_.saturation);
    const Eigen::Vector3d tv(tau[0], tau[1], tau[2]);
    StepAnswer a;
    NodeSolution s;
    try {
      s = solver.Solve(tv);
    } catch (const std::exception&) {
      // The exact method can fail on a window a few tenths of a degree wide (the thin-sector
      // limit, docs/allocation.md#thin-sectors): this combination gives no answer.
      for (size_t i = 0; i < step.thrusters.size(); ++i) a.angle[i] = theta[i];
      return a;
    }
    a.status = ToAllocStatus(s.status);
    a.rank = s.status == NodeStatus::kOptimal ? 0 : s.status == NodeStatus::kSaturated ? 1 : 2;
    if (a.rank == 2) {
      for (size_t i = 0; i < step.thrusters.size(); ++i) a.angle[i] = theta[i];
      return a;
    }
    const Eigen::VectorXd tt = model.Thrust(s.target, Eigen::VectorXd(s.c));
    double objective = 0.0;
    for (size_t i = 0; i < layout_.thrusters.size(); ++i) {
      if (failed_[i]) a.angle[i] = theta[i];  // zero thrust, the angle held
    }
    for (size_t j = 0; j < live_.size(); ++j) {
      const size_t i = static_cast<size_t>(live_[j]);
      const Thruster& t = layout_.thrusters[i];
      const double tx = tt(static_cast<Eigen::Index>(2 * j)), ty = tt(static_cast<Eigen::Index>(2 * j + 1));
      objective += t.weight * (tx * tx + ty * ty);
      if (t.fixed_axis()) {
        a.thrust[i] = tx;
        a.angle[i] = 0.0;
        continue;
      }
      const double mag = std::hypot(tx, ty);
      // Round-off thrust has no direction: the unit is idle and keeps its angle.
      const double idle = kIdleFraction * (t.limited() ? t.max_thrust : std::max(std::fabs(tau[0]), std::fabs(tau[1])));
      const double half = step.thrusters[j].max_swing;
      a.thrust[i] = mag <= idle ? 0.0 : reversed[i] ? -mag : mag;
      a.angle[i] = mag <= idle ? theta[i] : centre[i] + std::clamp(std::atan2(ty, tx), -half, half);
      // A 360-degree unit's whole-circle answer: the equivalent angle nearest the present one.
      if (!windowed && t.type == ThrusterType::kAzimuth360) a.angle[i] = theta[i] + std::remainder(a.angle[i] - theta[i], 2.0 * kPi);
    }
    a.score = a.rank == 0 ? objective : (tv - s.target).norm();
    return a;
  }

  Layout layout_;
  const Vessel& vessel_;
  double dt_;
  std::vector<int> reversible_;  // slew-limited 360-degree units that work
  std::vector<bool> failed_;     // per thruster: failed and detected (Fail)
  std::vector<int> live_, dead_;  // the thrusters that work and those that failed, ascending (Fail)
  StepAnswer last_;
  bool have_last_ = false;
};

class SetLutAllocator final : public DpAllocator {
 public:
  SetLutAllocator(const TableSetData& data, double hysteresis) {
    CombinationOptions o;
    o.hysteresis = hysteresis;
    TableSetCheck check;
    allocator_ = CombinationAllocator(data, o, &check);
    if (!check.ok()) throw InputError("simulate dp: the combination set is not valid (table " + std::to_string(check.table) + ")");
  }
  const char* name() const override { return "lut"; }
  void Allocate(const double tau[3], const double*, DpCommand* out) override {
    out->status = allocator_.Allocate(tau, out->thruster, out->produced);
    out->clipped = false;
    // Each command in its own thruster's mounting frame: in an allowed arc, never in a zone.
    for (int i = 0; i < allocator_.thrusters(); ++i) out->theta_cmd[i] = out->thruster[i].theta;
  }
  long switches() const override { return allocator_.switches(); }

 private:
  CombinationAllocator allocator_;
};

// A failure set's tables (docs/capability.md#failure-in-the-loop): the intact table until told of
// a failure, then the failure configuration of exactly those thrusters (or, with switching off,
// the intact table throughout, which keeps commanding the dead units).
class FailureLutAllocator final : public DpAllocator {
 public:
  FailureLutAllocator(const ConfigurationData& data, std::vector<std::vector<int>> failed, std::vector<std::string> names,
                      bool switching, bool pinv)
      : failed_(std::move(failed)), names_(std::move(names)), switching_(switching), pinv_(pinv) {
    ConfigurationCheck check;
    allocator_ = std::make_unique<ConfigurationAllocator>(data, AllocatorOptions{}, &check);
    if (!check.ok()) throw InputError(std::string("simulate dp: the failure set is not valid: ") + ToString(check.error));
  }
  const char* name() const override { return pinv_ ? "pinv" : "lut"; }
  void Allocate(const double tau[3], const double*, DpCommand* out) override {
    out->status = pinv_ ? allocator_->AllocatePinv(tau, out->thruster) : allocator_->Allocate(tau, out->thruster, out->produced);
    if (pinv_) out->produced[0] = out->produced[1] = out->produced[2] = 0.0;
    out->clipped = false;
    for (int i = 0; i < allocator_->thrusters(); ++i) out->theta_cmd[i] = out->thruster[i].theta;
    if (pinv_ && allocator_->authority(allocator_->configuration())) {
      // The force the pseudoinverse's commands give: its table's P is exact in force (no limits).
      const TableView& v = allocator_->table_allocator(allocator_->configuration()).view();
      for (int i = 0, j = 0; i < allocator_->thrusters(); ++i) {
        if (!allocator_->working(allocator_->configuration(), i)) continue;
        for (int a = 0; a < 3; ++a) {
          out->produced[a] += v.data().A[a * 2 * v.thrusters() + 2 * j] * out->thruster[i].tx +
                              v.data().A[a * 2 * v.thrusters() + 2 * j + 1] * out->thruster[i].ty;
        }
        ++j;
      }
    }
  }
  std::string Fail(const std::vector<int>& failed) override {
    if (!switching_) return "";
    for (size_t k = 0; k < failed_.size(); ++k) {
      if (failed_[k] == failed) {
        allocator_->SetConfiguration(static_cast<int>(k));
        return std::string(pinv_ ? "pseudoinverse of the thrusters left (" : "switched to the failure table without ") +
               names_[k] + (pinv_ ? " failed)" : "");
      }
    }
    return "";
  }

 private:
  std::unique_ptr<ConfigurationAllocator> allocator_;  // about 17 KB: on the heap, made once
  std::vector<std::vector<int>> failed_;
  std::vector<std::string> names_;
  bool switching_;
  bool pinv_;
};

// A pieced layout's failure set: the intact combination set until told of a failure, then that
// configuration's set (or, with switching off, the intact set throughout). Combination switches
// are counted over the whole run.
class FailureSetLutAllocator final : public DpAllocator {
 public:
  FailureSetLutAllocator(const CombinationConfigurationData& data, double hysteresis, std::vector<std::vector<int>> failed,
                         bool switching)
      : failed_(std::move(failed)), switching_(switching) {
    CombinationOptions o;
    o.hysteresis = hysteresis;
    CombinationConfigurationCheck check;
    allocator_ = std::make_unique<CombinationConfigurationAllocator>(data, o, &check);
    if (!check.ok()) throw InputError(std::string("simulate dp: the failure set is not valid: ") + ToString(check.error));
  }
  const char* name() const override { return "lut"; }
  void Allocate(const double tau[3], const double*, DpCommand* out) override {
    out->status = allocator_->Allocate(tau, out->thruster, out->produced);
    out->clipped = false;
    for (int i = 0; i < allocator_->thrusters(); ++i) out->theta_cmd[i] = out->thruster[i].theta;
    const int k = allocator_->configuration();
    if (allocator_->authority(k) && allocator_->set_allocator(k).switched()) ++switches_;
  }
  long switches() const override { return switches_; }
  std::string Fail(const std::vector<int>& failed) override {
    if (!switching_) return "";
    for (size_t k = 0; k < failed_.size(); ++k) {
      if (failed_[k] == failed) {
        allocator_->SetConfiguration(static_cast<int>(k));
        return "switched to the failure set without " + std::to_string(failed.size()) + " thruster(s)";
      }
    }
    return "";
  }

 private:
  std::unique_ptr<CombinationConfigurationAllocator> allocator_;  // about 0.5 MB: on the heap, made once
  std::vector<std::vector<int>> failed_;
  bool switching_;
  long switches_ = 0;
};

}  // namespace

std::unique_ptr<DpAllocator> MakeFailureAllocator(const FailureSet& set, const ConfigurationData& data, bool switching,
                                                  bool pinv) {
  std::vector<std::vector<int>> failed;
  std::vector<std::string> names;
  for (const FailureConfiguration& c : set.configurations) {
    failed.push_back(c.failed);
    names.push_back(c.name);
  }
  return std::make_unique<FailureLutAllocator>(data, failed, names, switching, pinv);
}

std::unique_ptr<DpAllocator> MakeFailureSetAllocator(const FailureSet& set, const CombinationConfigurationData& data,
                                                     double hysteresis, bool switching) {
  std::vector<std::vector<int>> failed;
  for (const FailureConfiguration& c : set.configurations) failed.push_back(c.failed);
  return std::make_unique<FailureSetLutAllocator>(data, hysteresis, failed, switching);
}

std::unique_ptr<DpAllocator> MakeSetAllocator(const TableSetData& data, double hysteresis) {
  return std::make_unique<SetLutAllocator>(data, hysteresis);
}

std::vector<double> FixedPinvAngles(const Layout& layout, double* condition_number) {
  const size_t n = layout.thrusters.size();
  std::vector<double> angles(n, 0.0);
  Eigen::MatrixXd b(3, static_cast<Eigen::Index>(n));
  Fill(layout, angles, &b);
  double best = Condition(b);
  // Coordinate search on the 1-degree grid, unit after unit, until a sweep improves nothing; the
  // first candidate reaching the lowest value wins, so the result is the same on every machine.
  for (int sweep = 0; sweep < 50; ++sweep) {
    bool improved = false;
    for (size_t i = 0; i < n; ++i) {
      for (double a : Candidates(layout.thrusters[i])) {
        const double keep = angles[i];
        angles[i] = a;
        Fill(layout, angles, &b);
        const double c = Condition(b);
        if (c < best * (1.0 - 1e-12)) {
          best = c;
          improved = true;
        } else {
          angles[i] = keep;
        }
      }
    }
    if (!improved) break;
  }
  if (condition_number != nullptr) *condition_number = best;
  return angles;
}

std::unique_ptr<DpAllocator> MakeVesselAllocator(const std::string& name, const DpPlant& plant, const Vessel& vessel,
                                                 double control_dt) {
  if (plant.layout.pieced() && name != "lut") {
    throw InputError("--allocator " + name + ": layout '" + plant.layout.name +
                     "' has forbidden zones or sectors beyond 90 deg, which only the table's combination set serves "
                     "here (MakeSetAllocator)");
  }
  if (name == "lut") return MakeAllocator("lut", plant);
  if (name == "pinv") return std::make_unique<FixedPinvAllocator>(plant.layout);
  if (name == "qp") return std::make_unique<ReachQpAllocator>(plant.layout, vessel, control_dt);
  throw InputError("--allocator = '" + name + "': must be one of pinv, lut, qp");
}

}  // namespace thrustlut::sim
