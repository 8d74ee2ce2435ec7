#include "thrustlut/saturation.hpp"

#include <ClpSimplex.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "thrustlut/least_squares.hpp"
#include "thrustlut/scales.hpp"

namespace thrustlut {
std::string TauText(const Eigen::Vector3d& tau) {
  std::ostringstream s;
  s.precision(17);
  s << "(X, Y, N) = (" << tau(0) << ", " << tau(1) << ", " << tau(2) << ")";
  return s.str();
}

namespace {

// Clp's primal and dual feasibility tolerances on the scaled rows (default 1e-7): the factor is
// then right to about this much, and the certified QP's back-off absorbs the rest.
constexpr double kLpTolerance = 1e-10;
// The refined vertex replaces the simplex's factor when the two agree to this much.
constexpr double kLpRefineWindow = 1e-7;

}  // namespace

// The LP is solved in its dual form, which has one row per null-space variable and one for f (about
// ten) instead of one per constraint row (hundreds with thrust polygons): with y >= 0 the rows'
// multipliers and u >= 0 the one of f <= 1,
//
//     minimise r^T y + u   subject to   B^T y = 0,   u - g^T y >= 1,
//
// whose optimum equals the largest f (strong duality); it is unbounded exactly when no c satisfies
// B c <= r. Rows of B c - f g <= r are divided by the thrust scale first (r and g are thrust-valued,
// B is not), so Clp's absolute tolerances act relative to the node's forces.
struct FactorLp::Impl {
  const RowMatrix* B = nullptr;
  int vars = 0;
  int rows = 0;  // rows of B: the dual's columns (y), plus one column u
  // Column-major [B^T ; -g^T / scale | e_f]: the B^T part written once, the -g entries per solve.
  std::vector<CoinBigIndex> start;
  std::vector<int> index;
  std::vector<double> value;
  std::vector<size_t> g_entry;  // where column i keeps its -g_i
  std::vector<double> col_lower, col_upper, cost, row_lower, row_upper;
  std::vector<unsigned char> basis;  // the last optimal basis (Clp's status array), empty at first
  ClpSimplex lp;

  void Load() {
    lp.loadProblem(rows + 1, vars + 1, start.data(), index.data(), value.data(), col_lower.data(), col_upper.data(),
                   cost.data(), row_lower.data(), row_upper.data());
    lp.setPrimalTolerance(kLpTolerance);
    lp.setDualTolerance(kLpTolerance);
    lp.scaling(0);  // the rows are scaled already
  }
};

FactorLp::FactorLp(const AllocationModel& model) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  const RowMatrix& B = model.B();
  m.B = &B;
  m.vars = static_cast<int>(B.cols());
  m.rows = static_cast<int>(B.rows());
  for (int i = 0; i < m.rows; ++i) {
    m.start.push_back(static_cast<CoinBigIndex>(m.index.size()));
    for (int j = 0; j < m.vars; ++j) {
      if (B(i, j) == 0.0) continue;
      m.index.push_back(j);
      m.value.push_back(B(i, j));
    }
    m.g_entry.push_back(m.index.size());
    m.index.push_back(m.vars);
    m.value.push_back(0.0);
  }
  m.start.push_back(static_cast<CoinBigIndex>(m.index.size()));  // u
  m.index.push_back(m.vars);
  m.value.push_back(1.0);
  m.start.push_back(static_cast<CoinBigIndex>(m.index.size()));
  m.col_lower.assign(static_cast<size_t>(m.rows) + 1, 0.0);
  m.col_upper.assign(static_cast<size_t>(m.rows) + 1, COIN_DBL_MAX);
  m.cost.assign(static_cast<size_t>(m.rows) + 1, 1.0);
  m.row_lower.assign(static_cast<size_t>(m.vars) + 1, 0.0);
  m.row_upper.assign(static_cast<size_t>(m.vars) + 1, 0.0);
  m.row_lower.back() = 1.0;
  m.row_upper.back() = COIN_DBL_MAX;
  m.lp.setLogLevel(0);
}

FactorLp::~FactorLp() = default;

FactorLp::Answer FactorLp::Solve(const Eigen::VectorXd& g, const Eigen::VectorXd& r, double scale) {
  Impl& m = *impl_;
  for (int i = 0; i < m.rows; ++i) {
    m.value[m.g_entry[static_cast<size_t>(i)]] = -g(i) / scale;
    m.cost[static_cast<size_t>(i)] = r(i) / scale;
  }
  m.Load();
  if (!m.basis.empty()) m.lp.copyinStatus(m.basis.data());
  m.lp.primal();
  if (m.lp.status() != 0 && m.lp.status() != 2 && !m.basis.empty()) {
    // A stale basis can stall the simplex: once more from Clp's own start.
    m.Load();
    m.lp.primal();
  }
  Answer out;
  if (m.lp.status() != 0) {
    m.basis.clear();
    return out;  // unbounded: B c <= r has no solution (or unsolved: the caller's exact fallback decides)
  }
  out.feasible = true;
  out.factor = std::clamp(m.lp.objectiveValue(), 0.0, 1.0);
  for (int i = 0; i < m.rows; ++i) {
    if (m.lp.getColumnStatus(i) == ClpSimplex::basic && !out.tight.Add(i)) break;
  }
  const unsigned char* status = m.lp.statusArray();
  m.basis.assign(status, status + m.rows + 1 + m.vars + 1);
  // The simplex's factor is right to its tolerance, and which of the bases within it is found
  // depends on where the solve started. The vertex is the basis's own: solving its vars + 1 tight
  // rows as equalities gives f to round-off, the same whatever the path (the check's re-solve, in
  // another order, then finds the same target).
  if (out.tight.size() == m.vars + 1) {
    const int n = m.vars + 1;
    Eigen::MatrixXd M(n, n);
    Eigen::VectorXd rhs(n);
    for (int k = 0; k < n; ++k) {
      const int i = out.tight[k];
      for (int j = 0; j < m.vars; ++j) M(k, j) = (*m.B)(i, j);
      M(k, m.vars) = -g(i) / scale;
      rhs(k) = r(i) / scale;
    }
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(M);
    if (lu.isInvertible()) {
      const double f = lu.solve(rhs)(m.vars);
      if (std::isfinite(f) && std::abs(f - out.factor) <= kLpRefineWindow) out.factor = std::clamp(f, 0.0, 1.0);
    }
  }
  return out;
}

namespace {

// The exact bisection: f* in [0, 1] by certified decisions (the attainable factors are an interval
// [0, f*], the attainable set being convex and containing the start).
void Bisect(const AllocationModel& model, const Eigen::Vector3d& fixed, const Eigen::Vector3d& shrunk,
            SaturationResult* out) {
  qp::Problem p(model, fixed);
  out->at_target = qp::SolveDual(p);
  ++out->solves;
  double lo = 0.0;
  double hi = 1.0;
  while (hi - lo > kSaturationBracket) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    const Eigen::Vector3d t = fixed + mid * shrunk;
    p.SetTau(model, t);
    ++out->solves;
    qp::Result r = qp::SolveDual(p);
    if (r.outcome == qp::Outcome::kFailed) {
      throw std::runtime_error("saturation: the exact dual method failed at the node " + TauText(fixed + shrunk) +
                               " (at factor " + std::to_string(mid) + " of its demand)");
    }
    if (r.outcome == qp::Outcome::kOptimal) {
      lo = mid;
      out->at_target = std::move(r);
    } else {
      hi = mid;
    }
  }
  out->scale = lo;
  out->infeasible_above = hi;
  out->bisected = true;
}

// The target fixed + f shrunk for the LP's factor, backed off until the exact QP certifies it.
bool CertifyBelow(const AllocationModel& model, const Eigen::Vector3d& fixed, const Eigen::Vector3d& shrunk,
                  const FactorLp::Answer& lp, SaturationResult* out) {
  qp::Problem p(model, fixed);
  for (const double backoff : kLpBackoffs) {
    const double f = lp.factor * (1.0 - backoff);
    p.SetTau(model, fixed + f * shrunk);
    ++out->solves;
    qp::Result r = qp::SolveFromActiveSet(p, lp.tight, 2 * qp::kMaxVars);
    if (r.outcome != qp::Outcome::kOptimal) {
      ++out->solves;
      r = qp::SolveDual(p);
    }
    if (r.outcome == qp::Outcome::kOptimal) {
      out->scale = f;
      out->infeasible_above = lp.factor;
      out->at_target = std::move(r);
      return true;
    }
  }
  return false;
}

}  // namespace

void LeastSquaresTarget(const AllocationModel& model, const Eigen::Vector3d& tau, SaturationResult* out) {
  // The nearest point lies on the attainable set's boundary, where the exact QP may not certify on
  // round-off: back off towards a relative-interior point (convexity keeps every step attainable)
  // until it does and the target's miss is still certified nearest.
  const NearestForce nearest = NearestAttainable(model, tau);
  const Eigen::Vector3d inside = model.InteriorPoint();
  qp::Problem p(model, tau);
  for (const double backoff : kLeastSquaresBackoffs) {
    const Eigen::Vector3d target = nearest.target + backoff * (inside - nearest.target);
    p.SetTau(model, target);
    ++out->solves;
    qp::Result r = qp::SolveDual(p);
    if (r.outcome == qp::Outcome::kFailed) {
      throw std::runtime_error("saturation: the exact dual method failed at the least-squares target of the node " +
                               TauText(tau));
    }
    if (r.outcome != qp::Outcome::kOptimal || LeastSquaresExcess(model, tau, target) > kLeastSquaresExcess) continue;
    out->target = target;
    out->scale = 1.0;  // no factor: the target is not a multiple of tau
    out->infeasible_above = 1.0;
    out->at_target = std::move(r);
    out->reachable = true;
    return;
  }
  std::ostringstream why;
  why << "least-squares saturation: no certified target for the node " << TauText(tau) << " (nearest force "
      << TauText(nearest.target) << ", excess " << nearest.excess << ")";
  throw std::runtime_error(why.str());
}

SaturationResult Saturate(const AllocationModel& model, const Eigen::Vector3d& tau, SaturationPolicy policy,
                          FactorLp* lp_in) {
  std::unique_ptr<FactorLp> own;
  FactorLp* lp = lp_in;
  if (lp == nullptr) {
    own = std::make_unique<FactorLp>(model);
    lp = own.get();
  }
  SaturationResult out;
  out.target = tau;
  const double scale = NodeThrustScale(model, tau);
  // Along tau itself: every row of B c <= f D tau + e.
  const Eigen::VectorXd g = model.D() * tau;
  FactorLp::Answer along = lp->Solve(g, model.e(), scale);
  ++out.lp_solves;
  // Within the LP's tolerance of 1 (or an LP that did not answer) the exact QP decides.
  if (!along.feasible || along.factor >= 1.0 - 1e-6) {
    qp::Problem p(model, tau);
    ++out.solves;
    qp::Result r = qp::SolveDual(p);
    if (r.outcome == qp::Outcome::kFailed) {
      throw std::runtime_error("saturation: the exact dual method failed at the node " + TauText(tau));
    }
    if (r.outcome == qp::Outcome::kOptimal) {
      out.at_target = std::move(r);
      return out;
    }
    // tau is proved unattainable, so every factor above 1 is too: the back-offs below 1 decide.
  }
  out.attainable = false;
  if (policy == SaturationPolicy::kLeastSquares) {
    LeastSquaresTarget(model, tau, &out);
    return out;
  }
  Eigen::Vector3d fixed = Eigen::Vector3d::Zero();
  Eigen::Vector3d shrunk = tau;
  FactorLp::Answer use = along;
  if (policy == SaturationPolicy::kYawFirst && tau(2) != 0.0) {
    // Yaw first: N kept when (0, 0, N) is attainable, the largest (X, Y) factor on top of it.
    const Eigen::Vector3d yaw(0.0, 0.0, tau(2));
    const Eigen::Vector3d xy(tau(0), tau(1), 0.0);
    // The policy asks whether (0, 0, N) itself is attainable: the exact QP decides (the LP's
    // feasible factors need not include 0, as the attainable set's N-extent can be larger off the
    // (X, Y) origin).
    ++out.solves;
    const qp::Result alone = qp::SolveDual(qp::Problem(model, yaw));
    if (alone.outcome == qp::Outcome::kOptimal) {
      const Eigen::VectorXd r = model.D() * yaw + model.e();
      const FactorLp::Answer on_yaw = lp->Solve(model.D() * xy, r, scale);
      ++out.lp_solves;
      fixed = yaw;
      shrunk = xy;
      use = on_yaw;
    }
  }
  const bool certified = use.feasible && CertifyBelow(model, fixed, shrunk, use, &out);
  if (!certified) Bisect(model, fixed, shrunk, &out);
  out.target = fixed + out.scale * shrunk;
  out.reachable = !(fixed.isZero(0.0) && out.scale < kMinSaturationScale);
  return out;
}

SaturationResult SaturateByBisection(const AllocationModel& model, const Eigen::Vector3d& tau, SaturationPolicy policy) {
  SaturationResult out;
  out.target = tau;
  const auto attainable = [&](const Eigen::Vector3d& t) {
    ++out.solves;
    qp::Result r = qp::SolveDual(qp::Problem(model, t));
    if (r.outcome == qp::Outcome::kFailed) {
      throw std::runtime_error("saturation: the exact dual method failed at " + TauText(t));
    }
    if (r.outcome != qp::Outcome::kOptimal) return false;
    out.at_target = std::move(r);
    return true;
  };
  if (attainable(tau)) return out;
  out.attainable = false;
  if (policy == SaturationPolicy::kLeastSquares) {
    LeastSquaresTarget(model, tau, &out);
    return out;
  }
  Eigen::Vector3d fixed = Eigen::Vector3d::Zero();
  Eigen::Vector3d shrunk = tau;
  if (policy == SaturationPolicy::kYawFirst && attainable(Eigen::Vector3d(0.0, 0.0, tau(2)))) {
    fixed = Eigen::Vector3d(0.0, 0.0, tau(2));
    shrunk = Eigen::Vector3d(tau(0), tau(1), 0.0);
  }
  Bisect(model, fixed, shrunk, &out);
  out.target = fixed + out.scale * shrunk;
  out.reachable = !(fixed.isZero(0.0) && out.scale < kMinSaturationScale);
  return out;
}

}  // namespace thrustlut
