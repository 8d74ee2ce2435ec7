// The simulator's allocators (issue 4): pinv, lut and the exact online QP, behind DpAllocator.
#include <algorithm>
#include <cmath>
#include <memory>
#include <utility>

#include "thrustlut/failure_set.hpp"
#include "thrustlut/node_solver.hpp"
#include "thrustlut/objective.hpp"
#include "thrustlut/sim/dp.hpp"

#include "sim_internal.hpp"

namespace thrustlut::sim {
namespace {

constexpr double kTwoPi = 6.28318530717958647692;

using detail::ToAllocStatus;

class PinvAllocator final : public DpAllocator {
 public:
  explicit PinvAllocator(const DpPlant& plant) : allocator_(plant.table) {
    for (int i = 0; i < allocator_.thrusters(); ++i) max_thrust_[i] = plant.layout.thrusters[static_cast<size_t>(i)].max_thrust;
  }
  const char* name() const override { return "pinv"; }
  void Allocate(const double tau[3], const double* theta, DpCommand* out) override {
    out->status = allocator_.AllocatePinv(tau, out->thruster);
    // Per-thruster clipping (the naive practice): a thrust above max_thrust is cut to it, its
    // direction kept; the other thrusters are not told.
    out->clipped = false;
    double t[2 * kMaxThrusters];
    for (int i = 0; i < allocator_.thrusters(); ++i) {
      const ThrusterCommand& c = out->thruster[i];
      const double f = c.thrust > max_thrust_[i] ? max_thrust_[i] / c.thrust : 1.0;
      out->clipped = out->clipped || f < 1.0;
      t[2 * i] = f * c.tx;
      t[2 * i + 1] = f * c.ty;
    }
    if (out->clipped) allocator_.ConvertThrust(t, /*sector=*/false, out->thruster);
    allocator_.Produced(out->thruster, out->produced);
    // No sector: turn the shortest way, to the equivalent of the command nearest the present angle.
    for (int i = 0; i < allocator_.thrusters(); ++i) {
      out->theta_cmd[i] = theta[i] + std::remainder(out->thruster[i].theta - theta[i], kTwoPi);
    }
  }

 private:
  Allocator allocator_;
  double max_thrust_[kMaxThrusters] = {};
};

class LutAllocator final : public DpAllocator {
 public:
  explicit LutAllocator(const DpPlant& plant) : allocator_(plant.table, plant.lut_options) {}
  const char* name() const override { return "lut"; }
  void Allocate(const double tau[3], const double*, DpCommand* out) override {
    out->status = allocator_.Allocate(tau, out->thruster, out->produced);
    // Inside [-theta_bar, theta_bar]: the servo sweeps through the allowed sector, never across
    // the forbidden one.
    for (int i = 0; i < allocator_.thrusters(); ++i) out->theta_cmd[i] = out->thruster[i].theta;
  }

 private:
  Allocator allocator_;
};

class QpAllocator final : public DpAllocator {
 public:
  explicit QpAllocator(const DpPlant& plant)
      // The optimal T~ is unique, so the online QP needs no table's V2: a fresh model serves.
      : layout_(plant.layout),
        model_(plant.layout),
        solver_(model_, SolverKind::kActiveSet, plant.layout.saturation),
        allocator_(plant.table, plant.lut_options) {
    // Biased objective: the same problem as the table's, at the same level (and fade) each step.
    if (plant.layout.objective.kind == ObjectiveKind::kBiased) {
      pattern_ = ComputeBiasAllocation(plant.layout).B;
      fixed_level_ = plant.layout.objective.bias;
    }
  }
  const char* name() const override { return "qp"; }
  // The online problem of the remaining thrusters from now on (their own A~; the biased
  // objective's pattern recomputed for them).
  std::string Fail(const std::vector<int>& failed) override {
    live_ = std::make_unique<Live>(RemainingLayout(layout_, failed), layout_.saturation);
    for (int i = 0; i < allocator_.thrusters(); ++i) {
      if (std::find(failed.begin(), failed.end(), i) == failed.end()) live_->index.push_back(i);
    }
    if (pattern_.size() > 0) {
      pattern_ = ComputeBiasAllocation(live_->layout).B;
      bias_ = 0.0;
      live_->model.SetBias(bias_ * pattern_);
    }
    active_ = qp::ActiveSet{};
    return "online QP of the remaining thrusters";
  }
  void Allocate(const double tau[3], const double*, DpCommand* out) override {
    if (!(std::isfinite(tau[0]) && std::isfinite(tau[1]) && std::isfinite(tau[2]))) {
      out->status = allocator_.Allocate(tau, out->thruster);  // invalid: zero thrust, angles held
    } else {
      if (pattern_.size() > 0) {
        // A bias-shell table's run-time level (and fade), or a limited table's fixed level.
        const double b = allocator_.view().bias_shells() ? allocator_.BiasAt(tau) : fixed_level_;
        if (b != bias_) {
          (live_ ? live_->model : model_).SetBias(b * pattern_);
          bias_ = b;
        }
      }
      const Eigen::Vector3d tv(tau[0], tau[1], tau[2]);
      // Continuation in time: the previous step's active set, certified, else solved exactly.
      const NodeSolution s = live_ ? live_->solver.SolveWarm(tv, &active_, 1) : solver_.SolveWarm(tv, &active_, 1);
      active_ = s.active;
      Eigen::VectorXd t;
      if (live_) {
        // The remaining thrusters' optimum, the failed ones zero (their angles held).
        const Eigen::VectorXd part = live_->model.Thrust(s.target, Eigen::VectorXd(s.c));
        t = Eigen::VectorXd::Zero(2 * allocator_.thrusters());
        for (size_t j = 0; j < live_->index.size(); ++j) {
          t.segment<2>(2 * live_->index[j]) = part.segment<2>(static_cast<Eigen::Index>(2 * j));
        }
      } else {
        t = model_.Thrust(s.target, Eigen::VectorXd(s.c));
      }
      // The conversion projects an answer outside a sector into it and commands a held unit
      // zero, so produced is what the commands give; a dropped thrust beyond round-off is a
      // deadband, as the table's path reports it.
      const bool zeroed = allocator_.ConvertThrust(t.data(), /*sector=*/true, out->thruster);
      allocator_.Produced(out->thruster, out->produced);
      out->status = ToAllocStatus(s.status);
      if (zeroed && out->status == AllocStatus::kOk) out->status = AllocStatus::kDeadband;
    }
    for (int i = 0; i < allocator_.thrusters(); ++i) out->theta_cmd[i] = out->thruster[i].theta;
  }

 private:
  // After a failure: the remaining layout, its model and solver, and each one's intact index.
  struct Live {
    Layout layout;
    AllocationModel model;
    NodeSolver solver;
    std::vector<int> index;
    Live(Layout l, SaturationPolicy policy)
        : layout(std::move(l)), model(layout), solver(model, SolverKind::kActiveSet, policy) {}
  };

  Layout layout_;
  AllocationModel model_;
  NodeSolver solver_;
  Allocator allocator_;
  std::unique_ptr<Live> live_;
  qp::ActiveSet active_;
  Eigen::VectorXd pattern_;  // biased objective: B (empty otherwise)
  double fixed_level_ = 0.0, bias_ = 0.0;
};

}  // namespace

std::unique_ptr<DpAllocator> MakeAllocator(const std::string& name, const DpPlant& plant) {
  if (!plant.table.valid()) throw InputError("simulate dp: the table is not valid");
  if (plant.table.thrusters() != static_cast<int>(plant.layout.thrusters.size())) {
    throw InputError("simulate dp: the table has " + std::to_string(plant.table.thrusters()) +
                     " thrusters but the layout has " + std::to_string(plant.layout.thrusters.size()));
  }
  if (name == "pinv") return std::make_unique<PinvAllocator>(plant);
  if (name == "lut") return std::make_unique<LutAllocator>(plant);
  if (name == "qp") return std::make_unique<QpAllocator>(plant);
  throw InputError("--allocator = '" + name + "': must be one of pinv, lut, qp");
}

}  // namespace thrustlut::sim
