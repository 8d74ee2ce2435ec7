#include "thrustlut/objective.hpp"

#include <cmath>
#include <limits>
#include <sstream>

#include "thrustlut/qp.hpp"

namespace thrustlut {
namespace {

// Largest thrust |T~_i| over the thrusters.
double LargestThrust(const Eigen::VectorXd& t) {
  double m = 0.0;
  for (int i = 0; i < static_cast<int>(t.size()) / 2; ++i) m = std::fmax(m, std::hypot(t(2 * i), t(2 * i + 1)));
  return m;
}

// Row r of G (r < 2n) is a sector row: a tunnel's rows 2i, 2i+1 are its segment's ends (thrust
// limits, not a sector), an azimuth-360's are zero.
bool SectorRow(const Layout& layout, int r) { return !layout.thrusters[static_cast<size_t>(r / 2)].fixed_axis(); }

// max(0, max over the sector rows of G T~).
double SectorViolation(const Layout& layout, const AllocationModel& model, const Eigen::VectorXd& t) {
  double v = 0.0;
  for (int r = 0; r < 2 * model.thrusters(); ++r) {
    if (SectorRow(layout, r)) v = std::fmax(v, model.G().row(r).dot(t));
  }
  return v;
}

std::string Format(double v) {
  std::ostringstream s;
  s.precision(3);
  s << v;
  return s.str();
}

}  // namespace

BiasAllocation ComputeBiasAllocation(const Layout& layout) {
  // B is a direction in thrust space: the sectors and A~ alone define it. Not the weights either:
  // with weights V2 is W-orthonormal (V2^T W V2 = I), and the projections below need V2^T V2 = I.
  Layout unlimited = layout;
  for (Thruster& t : unlimited.thrusters) {
    t.max_thrust = std::numeric_limits<double>::infinity();
    // A tunnel pushes both ways without limit here: B is a direction, its segment no sector.
    if (t.fixed_axis()) t.max_reverse_thrust = std::numeric_limits<double>::infinity();
    t.weight = 1.0;
    t.swing_weight = 1.0;
  }
  const AllocationModel model(unlimited);
  const int n = model.thrusters();
  const double a_norm = model.A().cwiseAbs().maxCoeff();
  BiasAllocation out;
  const std::vector<double>& given = layout.objective.pattern;
  Eigen::VectorXd t(2 * n);
  if (!given.empty()) {
    for (int k = 0; k < 2 * n; ++k) t(k) = given[static_cast<size_t>(k)];
    const double largest = LargestThrust(t);
    if (!(largest > 0.0)) {
      throw InputError(layout.source + ": objective.pattern: every thrust is 0: a bias allocation needs thrust");
    }
    t /= largest;
    const double residual = (model.A() * t).cwiseAbs().maxCoeff();
    if (residual > kBiasPatternTolerance * a_norm) {
      const Eigen::Vector3d f = model.A() * t;
      throw InputError(layout.source + ": objective.pattern: produces force (X, Y, N) = (" + Format(f(0)) + ", " +
                       Format(f(1)) + ", " + Format(f(2)) + ") per unit of its largest thrust: a bias allocation " +
                       "must produce no force and no moment (A~ B = 0 within " + Format(kBiasPatternTolerance) +
                       " x |A~|)");
    }
    // Project onto the null space (exactly A~ B = 0 to round-off), keep the largest thrust 1.
    t = model.V2() * (model.V2().transpose() * t);
    t /= LargestThrust(t);
  } else {
    // U: thrust 1 along each mount direction, i.e. (1, 0) in every mounting frame.
    Eigen::VectorXd u = Eigen::VectorXd::Zero(2 * n);
    for (int i = 0; i < n; ++i) u(2 * i) = 1.0;
    // T~ = V2 c (A~ T~ = 0); |V2 c - U|^2 = |c - V2^T U|^2 + const. With c = c' + c0, c0 = V2^T U:
    // min |c'|^2 subject to B c' <= -B c0 (the sector rows, e = 0), the node QP's form.
    const qp::VarVector c0 = model.V2().transpose() * u;
    qp::Problem p(model, Eigen::Vector3d::Zero());
    p.d -= model.B() * c0;
    const qp::Result r = qp::SolveDual(p);
    if (r.outcome != qp::Outcome::kOptimal) {
      throw InputError(layout.source + ": objective: no bias allocation could be computed (the exact QP ended " +
                       (r.outcome == qp::Outcome::kInfeasible ? std::string("infeasible") : std::string("without a certificate")) +
                       "); give one as objective.pattern");
    }
    t = model.V2() * (r.c + c0);
    const double largest = LargestThrust(t);
    if (!(largest > 1e-9)) {
      throw InputError(layout.source + ": objective: kind biased: this layout has no bias allocation: every "
                       "allocation that produces no force leaves some thruster's sector (or is zero), so thrusters "
                       "cannot push against each other; use objective quadratic or power");
    }
    t /= largest;
    out.computed = true;
  }
  out.B = t;
  out.force_residual = (model.A() * t).cwiseAbs().maxCoeff();
  out.sector_violation = SectorViolation(layout, model, t);
  if (out.sector_violation > 1e-9) {
    int worst = -1;
    for (int r = 0; r < 2 * n; ++r) {
      if (SectorRow(layout, r) && (worst < 0 || model.G().row(r).dot(t) > model.G().row(worst).dot(t))) worst = r;
    }
    const int i = worst / 2;
    const double theta = std::atan2(t(2 * i + 1), t(2 * i)) * 180.0 / 3.14159265358979323846;
    throw InputError(layout.source + ": objective.pattern: thruster \"" + layout.thrusters[static_cast<size_t>(i)].name +
                     "\" points at " + Format(theta) + " deg from its mount, outside its sector of +-" +
                     Format(RadToDeg(layout.thrusters[static_cast<size_t>(i)].max_swing)) +
                     " deg: a bias allocation must stay inside every sector");
  }
  return out;
}

std::vector<AllocationModel> BiasLevelModels(const Table& t, const AllocationModel& base) {
  std::vector<AllocationModel> models;
  if (t.bias_pattern.empty()) {
    models.push_back(base);
    return models;
  }
  const Eigen::Map<const Eigen::VectorXd> B(t.bias_pattern.data(), static_cast<Eigen::Index>(t.bias_pattern.size()));
  const long levels = t.is_bias_shells() ? static_cast<long>(t.shells.size()) : 1;
  for (long k = 0; k < levels; ++k) {
    models.push_back(base);
    models.back().SetBias(t.BiasAt(k) * B);
  }
  return models;
}

}  // namespace thrustlut
