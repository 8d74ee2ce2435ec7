#include "thrustlut/power.hpp"

#include <IpIpoptApplication.hpp>
#include "linear_rows_tnlp.hpp"
#include <nlopt.hpp>

#include <cmath>
#include <vector>

namespace thrustlut::power {
namespace {

// Below this fraction of the largest thrust a thruster's |T~_i| is treated as this value in the
// Hessian (|x|^(3/2) has curvature ~ |x|^(-1/2), unbounded at 0; the gradient stays continuous).
constexpr double kCurvatureFloor = 1e-12;
// A thruster whose thrust falls below this fraction of the largest is held at exactly zero (its
// gradient ~ |T~_i|^(1/2) would otherwise keep the stationarity above 1e-10 until |T~_i| ~ 1e-20).
constexpr double kZeroThrust = 1e-9;

// The working constraints: active rows W of B c <= d, and thrusters Z held at T~_i = 0 (the two
// rows of V2 for thruster i: (V2 c)_i = -(P tau)_i).
struct Working {
  qp::ActiveSet rows;
  std::vector<int> zero;  // thrusters
  int count() const { return rows.size() + 2 * static_cast<int>(zero.size()); }
  bool IsZero(int i) const {
    for (int z : zero) {
      if (z == i) return true;
    }
    return false;
  }
};

// Matrix of the working constraints' gradients as columns (vars x count).
Eigen::MatrixXd Columns(const Problem& p, const AllocationModel& model, const Working& w) {
  const qp::Problem& q = p.qp();
  Eigen::MatrixXd bt(p.vars(), w.count());
  int k = 0;
  for (int j = 0; j < w.rows.size(); ++j) bt.col(k++) = q.B->row(w.rows[j]).transpose();
  for (int i : w.zero) {
    bt.col(k++) = model.V2().row(2 * i).transpose();
    bt.col(k++) = model.V2().row(2 * i + 1).transpose();
  }
  return bt;
}

// Least-squares multipliers of grad + C mu = 0 (C = Columns) and the residual they leave.
double Multipliers(const Eigen::MatrixXd& cols, const qp::VarVector& grad, Eigen::VectorXd* mu) {
  if (cols.cols() == 0) {
    mu->resize(0);
    return grad.lpNorm<Eigen::Infinity>();
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(cols);
  *mu = qr.solve(-Eigen::VectorXd(grad));
  return (Eigen::VectorXd(grad) + cols * *mu).lpNorm<Eigen::Infinity>();
}

// Orthonormal basis of the null space of the working constraints (vars x (vars - rank)).
Eigen::MatrixXd NullSpace(const Eigen::MatrixXd& cols, int vars) {
  if (cols.cols() == 0) return Eigen::MatrixXd::Identity(vars, vars);
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(cols);
  const int rank = static_cast<int>(qr.rank());
  const Eigen::MatrixXd q = qr.householderQ();
  return q.rightCols(vars - rank);
}

// How far the multiplier mu_i of a zero thruster leaves the polar cone of its sector (<= 0 inside):
// holding T~_i = 0 is optimal iff mu_i . d <= 0 for every allowed direction d (docs/allocation.md
// #power-objective). The allowed directions are spanned by the sector's edges (and, for a 90 deg
// sector, the mount direction: the half-plane's edges are +-90 deg).
double PolarExcess(const Eigen::Vector2d& mu, double max_swing) {
  const double c = std::cos(max_swing), s = std::sin(max_swing);
  double excess = std::fmax(mu.dot(Eigen::Vector2d(c, s)), mu.dot(Eigen::Vector2d(c, -s)));
  if (max_swing >= 1.5707963267948966) excess = std::fmax(excess, mu(0));
  return excess;
}

// The multipliers split: rows (lambda, must be >= 0) and zero thrusters (mu_i, in the polar cone).
struct Split {
  double min_row = 0.0;      // smallest lambda / scale
  int worst_row = -1;        // index into w.rows of the most negative lambda below -tol
  double max_polar = 0.0;    // largest polar excess / scale
  int worst_zero = -1;       // index into w.zero of the largest excess above tol
};

Split SplitMultipliers(const AllocationModel& model, const Working& w, const Eigen::VectorXd& mu, double scale) {
  Split out;
  const int k = w.rows.size();
  for (int j = 0; j < k; ++j) {
    const double l = mu(j) / scale;
    if (l < out.min_row) {
      out.min_row = l;
      if (l < -Tolerance::kMultiplier) out.worst_row = j;
    }
  }
  for (size_t z = 0; z < w.zero.size(); ++z) {
    const int i = w.zero[z];
    const Eigen::Vector2d m(mu(k + 2 * static_cast<int>(z)), mu(k + 2 * static_cast<int>(z) + 1));
    const double e = PolarExcess(m, model.max_swing(i)) / scale;
    if (e > out.max_polar) {
      out.max_polar = e;
      if (e > Tolerance::kZeroMultiplier) out.worst_zero = static_cast<int>(z);
    }
  }
  return out;
}

// Largest thrust of an allocation.
double Largest(const Eigen::VectorXd& t) {
  double m = 0.0;
  for (int i = 0; i < static_cast<int>(t.size()) / 2; ++i) m = std::fmax(m, std::hypot(t(2 * i), t(2 * i + 1)));
  return m;
}

// Projects c onto the working constraints (minimum-norm correction): B_W c = d_W, T~_i = 0.
void Project(const Problem& p, const AllocationModel& model, const Working& w, qp::VarVector* c) {
  if (w.count() == 0) return;
  const Eigen::MatrixXd cols = Columns(p, model, w);
  Eigen::VectorXd residual(w.count());
  const Eigen::VectorXd t = p.Thrust(*c);
  int k = 0;
  for (int j = 0; j < w.rows.size(); ++j, ++k) residual(k) = p.qp().B->row(w.rows[j]).dot(Eigen::VectorXd(*c)) - p.qp().d(w.rows[j]);
  for (int i : w.zero) {
    residual(k++) = t(2 * i);
    residual(k++) = t(2 * i + 1);
  }
  const Eigen::VectorXd dc = cols.transpose().completeOrthogonalDecomposition().solve(-residual);
  *c += qp::VarVector(dc);
}

// Sector rows of thruster i (they are implied by T~_i = 0 and would make the working set dependent).
void DropSectorRows(const AllocationModel& model, int i, qp::ActiveSet* rows) {
  qp::ActiveSet kept;
  for (int j = 0; j < rows->size(); ++j) {
    const int r = (*rows)[j];
    if (!(model.thruster_of_row(r) == i && model.g_row(r) < 2 * model.thrusters())) kept.Add(r);
  }
  *rows = kept;
}

// Holds every thruster whose thrust at c is (numerically) zero at T~_i = 0, dropping its sector
// rows; returns whether one was added.
bool HoldZeroThrusters(const Problem& p, const qp::VarVector& c, Working* w) {
  const AllocationModel& model = p.model();
  const Eigen::VectorXd t = p.Thrust(c);
  const double largest = Largest(t);
  bool added = false;
  for (int i = 0; i < model.thrusters(); ++i) {
    if (!w->IsZero(i) && t.segment<2>(2 * i).norm() <= kZeroThrust * largest) {
      w->zero.push_back(i);
      DropSectorRows(model, i, &w->rows);
      added = true;
    }
  }
  return added;
}

}  // namespace

Problem::Problem(const AllocationModel& model, const Eigen::Vector3d& tau)
    : model_(model), qp_(model, tau), tau_(tau) {
  base_ = model.Thrust(tau, Eigen::VectorXd::Zero(model.null_dim()));
  weight_ = model.thrust_coefficients().cwiseSqrt().cwiseInverse();
}

Eigen::VectorXd Problem::Thrust(const qp::VarVector& c) const { return base_ + model_.V2() * Eigen::VectorXd(c); }

double Problem::Evaluate(const qp::VarVector& c, qp::VarVector* grad, Eigen::MatrixXd* hess) const {
  const Eigen::VectorXd t = Thrust(c);
  const int n = model_.thrusters();
  const double largest = Largest(t);
  double f = 0.0;
  Eigen::VectorXd g_t = Eigen::VectorXd::Zero(2 * n);
  Eigen::MatrixXd h_t = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d x = t.segment<2>(2 * i);
    const double r = x.norm();
    const double w = weight_(i);
    f += w * r * std::sqrt(r);
    if (r == 0.0) continue;
    // grad |x|^(3/2) = 3/2 |x|^(-1/2) x; Hessian 3/2 |x|^(-1/2) I - 3/4 |x|^(-5/2) x x^T.
    g_t.segment<2>(2 * i) = 1.5 * w / std::sqrt(r) * x;
    const double rr = std::fmax(r, kCurvatureFloor * largest);
    h_t.block<2, 2>(2 * i, 2 * i) =
        w * (1.5 / std::sqrt(rr) * Eigen::Matrix2d::Identity() - 0.75 / (rr * rr * std::sqrt(rr)) * x * x.transpose());
  }
  if (grad != nullptr) *grad = model_.V2().transpose() * g_t;
  if (hess != nullptr) *hess = model_.V2().transpose() * h_t * model_.V2();
  return f;
}

namespace {

Certificate CertifyWorking(const Problem& p, const AllocationModel& model, const qp::VarVector& c, const Working& w) {
  Certificate cert;
  const qp::Problem& q = p.qp();
  const Eigen::VectorXd residual = *q.B * Eigen::VectorXd(c) - q.d;
  for (int r = 0; r < q.rows(); ++r) cert.max_violation = std::fmax(cert.max_violation, residual(r));
  for (int j = 0; j < w.rows.size(); ++j) cert.complementarity = std::fmax(cert.complementarity, std::fabs(residual(w.rows[j])));
  const Eigen::VectorXd t = p.Thrust(c);
  for (int i : w.zero) cert.complementarity = std::fmax(cert.complementarity, t.segment<2>(2 * i).norm());
  qp::VarVector grad;
  p.Evaluate(c, &grad, nullptr);
  const Eigen::MatrixXd cols = Columns(p, model, w);
  Eigen::VectorXd mu;
  const double stat = Multipliers(cols, grad, &mu);
  // Scale of the gradient: |grad f| at the point, or (tau = 0, every thrust 0) none at all.
  const double scale = grad.lpNorm<Eigen::Infinity>();
  if (scale > 0.0) {
    cert.stationarity = stat / scale;
    const Split split = SplitMultipliers(model, w, mu, scale);
    cert.zero_ok = split.max_polar <= Tolerance::kZeroMultiplier;
    cert.min_multiplier = split.min_row;
    cert.max_polar_excess = split.max_polar;
  }
  const double s = q.scale;
  cert.ok = cert.max_violation <= Tolerance::kPrimal * s && cert.complementarity <= Tolerance::kPrimal * s &&
            cert.stationarity <= Tolerance::kStationarity && cert.min_multiplier >= -Tolerance::kMultiplier &&
            cert.zero_ok;
  return cert;
}

}  // namespace

Certificate Certify(const Problem& p, const qp::VarVector& c, qp::ActiveSet active) {
  // Thrusters at (numerically) zero thrust are held there; their sector rows are implied.
  Working w;
  w.rows = active;
  HoldZeroThrusters(p, c, &w);
  return CertifyWorking(p, p.model(), c, w);
}

Result Polish(const Problem& p, const qp::VarVector& start, qp::ActiveSet guess, int max_iterations) {
  const qp::Problem& q = p.qp();
  const AllocationModel& model = p.model();
  Result res;
  qp::VarVector c = start;
  Working w;
  {
    // Guessed rows that hold at the start; thrusters at zero thrust held there.
    const Eigen::VectorXd slack = q.d - *q.B * Eigen::VectorXd(c);
    for (int j = 0; j < guess.size(); ++j) {
      if (std::fabs(slack(guess[j])) <= 1e-12 * q.scale && !w.rows.Add(guess[j])) break;
    }
    HoldZeroThrusters(p, c, &w);
    Project(p, model, w, &c);
  }
  for (int it = 0; it < max_iterations; ++it) {
    res.iterations = it + 1;
    qp::VarVector grad;
    Eigen::MatrixXd hess;
    const double f = p.Evaluate(c, &grad, &hess);
    const Eigen::MatrixXd cols = Columns(p, model, w);
    const Eigen::MatrixXd Z = NullSpace(cols, p.vars());
    const Eigen::VectorXd gz = Z.transpose() * grad;
    const double scale = std::fmax(grad.lpNorm<Eigen::Infinity>(), 1e-300);
    bool stationary = Z.cols() == 0 || gz.lpNorm<Eigen::Infinity>() <= 0.1 * Tolerance::kStationarity * scale;
    double alpha = 0.0;
    Eigen::VectorXd dc;
    int blocking = -1;
    if (!stationary) {
      // Newton step on the reduced problem (f convex: the reduced Hessian is positive semidefinite).
      const Eigen::MatrixXd hz = Z.transpose() * hess * Z;
      Eigen::LDLT<Eigen::MatrixXd> ldlt(hz + 1e-14 * hz.diagonal().cwiseAbs().maxCoeff() *
                                                 Eigen::MatrixXd::Identity(hz.rows(), hz.cols()));
      Eigen::VectorXd dz = ldlt.solve(-gz);
      if (!dz.allFinite() || gz.dot(dz) >= 0.0) dz = -gz;  // fall back to steepest descent
      dc = Z * dz;
      // Ratio test: the largest step keeping every inactive row feasible.
      const Eigen::VectorXd bdc = *q.B * dc;
      const Eigen::VectorXd slack = q.d - *q.B * Eigen::VectorXd(c);
      double alpha_max = 1.0;
      for (int r = 0; r < q.rows(); ++r) {
        if (w.rows.Has(r) || w.IsZero(model.thruster_of_row(r)) || bdc(r) <= 1e-15 * q.scale) continue;
        const double a = std::fmax(0.0, slack(r)) / bdc(r);
        if (a < alpha_max) {
          alpha_max = a;
          blocking = r;
        }
      }
      // Backtracking (Armijo) within [0, alpha_max]. Near the optimum the decrease is below f's
      // round-off: allow that much, so that full Newton steps (quadratic convergence) are taken.
      alpha = alpha_max;
      const double slope = grad.dot(qp::VarVector(dc));
      for (int b = 0; b < 60; ++b) {
        const qp::VarVector trial = c + alpha * qp::VarVector(dc);
        if (p.Evaluate(trial, nullptr, nullptr) <= f + 1e-4 * alpha * slope + 8.0 * 2.2e-16 * std::fabs(f)) break;
        alpha *= 0.5;
        blocking = -1;
      }
      c += alpha * qp::VarVector(dc);
      if (blocking >= 0) {
        if (!w.rows.Add(blocking)) break;
        Project(p, model, w, &c);
      }
      // A thruster driven to (numerically) zero thrust is held there.
      const bool zeroed = HoldZeroThrusters(p, c, &w);
      if (zeroed) Project(p, model, w, &c);
      stationary = blocking < 0 && !zeroed && alpha * dc.lpNorm<Eigen::Infinity>() <= 1e-17 * q.scale;
    }
    if (stationary) {
      // Stationary on the working set: the multipliers decide (drop a negative row, release a
      // zero thruster whose multiplier leaves the polar cone), or the point is optimal.
      qp::VarVector g;
      p.Evaluate(c, &g, nullptr);
      Eigen::VectorXd mu;
      Multipliers(Columns(p, model, w), g, &mu);
      const Split split = SplitMultipliers(model, w, mu, std::fmax(g.lpNorm<Eigen::Infinity>(), 1e-300));
      if (split.worst_row >= 0 && -split.min_row >= split.max_polar) {
        w.rows.Remove(w.rows[split.worst_row]);
      } else if (split.worst_zero >= 0) {
        w.zero.erase(w.zero.begin() + split.worst_zero);
      } else {
        break;
      }
    }
  }
  res.c = c;
  res.certificate = CertifyWorking(p, model, c, w);
  // The reported active set: the rows, and a zero thruster's sector rows (they touch at T~_i = 0).
  res.active = w.rows;
  res.objective = p.Evaluate(c, nullptr, nullptr);
  res.outcome = res.certificate.ok ? qp::Outcome::kOptimal : qp::Outcome::kFailed;
  return res;
}

namespace {

class PowerTnlp : public LinearRowsTnlp {
 public:
  PowerTnlp(const Problem& p, const qp::VarVector& start) : p_(p) {
    SetRows(&p.qp());
    start_ = start;
  }

 protected:
  Ipopt::Index HessianNonzeros(Ipopt::Index n) const override { return n * (n + 1) / 2; }  // dense

 public:
  // Ipopt's tolerances are absolute: it works in x / s with s the node's thrust scale, and on the
  // objective divided by its size at that scale, so its answer (and the polish's start) is equally good
  // in every unit system (docs/allocation.md#scales).
  bool get_scaling_parameters(Ipopt::Number& obj_scaling, bool& use_x_scaling, Ipopt::Index n, Ipopt::Number* x_scaling,
                              bool& use_g_scaling, Ipopt::Index m, Ipopt::Number* g_scaling) override {
    const double s = p_.qp().scale;
    const double w = p_.model().thrust_coefficients().cwiseSqrt().cwiseInverse().maxCoeff();
    obj_scaling = 1.0 / (w * s * std::sqrt(s));
    use_x_scaling = true;
    for (int i = 0; i < n; ++i) x_scaling[i] = 1.0 / s;
    use_g_scaling = true;
    for (int r = 0; r < m; ++r) g_scaling[r] = 1.0 / s;
    return true;
  }
  bool eval_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number& obj) override {
    obj = p_.Evaluate(qp::VarVector::Map(x, n), nullptr, nullptr);
    return true;
  }
  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number* grad) override {
    qp::VarVector g;
    p_.Evaluate(qp::VarVector::Map(x, n), &g, nullptr);
    for (int i = 0; i < n; ++i) grad[i] = g(i);
    return true;
  }
  bool eval_h(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number obj_factor, Ipopt::Index, const Ipopt::Number*,
              bool, Ipopt::Index, Ipopt::Index* i_row, Ipopt::Index* j_col, Ipopt::Number* values) override {
    Eigen::MatrixXd h;
    if (values != nullptr) p_.Evaluate(qp::VarVector::Map(x, n), nullptr, &h);
    int k = 0;
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j <= i; ++j, ++k) {
        if (values == nullptr) {
          i_row[k] = i;
          j_col[k] = j;
        } else {
          values[k] = obj_factor * h(i, j);  // the constraints are linear
        }
      }
    }
    return true;
  }

 private:
  const Problem& p_;
};

}  // namespace

Result SolveIpopt(const Problem& p, const qp::VarVector& start) {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  Ipopt::OptionsList& o = *app->Options();
  o.SetIntegerValue("print_level", 0);
  o.SetStringValue("sb", "yes");
  o.SetNumericValue("tol", 1e-12);
  o.SetStringValue("nlp_scaling_method", "user-scaling");  // PowerTnlp::get_scaling_parameters
  o.SetNumericValue("bound_relax_factor", 0.0);
  o.SetStringValue("jac_c_constant", "yes");
  o.SetStringValue("jac_d_constant", "yes");
  o.SetIntegerValue("max_iter", 300);
  Result failed;
  if (app->Initialize() != Ipopt::Solve_Succeeded) return failed;
  Ipopt::SmartPtr<PowerTnlp> tnlp = new PowerTnlp(p, start);
  const Ipopt::ApplicationReturnStatus st = app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(Ipopt::GetRawPtr(tnlp)));
  // A search direction too small to go on is an answer at Ipopt's precision; the polish decides.
  const bool answered = st == Ipopt::Solve_Succeeded || st == Ipopt::Solved_To_Acceptable_Level ||
                        st == Ipopt::Search_Direction_Becomes_Too_Small;
  if (!answered || tnlp->x_.size() != p.vars()) {
    return failed;
  }
  // Ipopt's point may sit a hair outside a constraint: its active set (multiplier above slack),
  // then the Newton polish from the feasible start along that set.
  const qp::ActiveSet guess = qp::ActiveSetOf(p.qp(), tnlp->x_, &tnlp->lambda_);
  const Eigen::VectorXd viol = *p.qp().B * Eigen::VectorXd(tnlp->x_) - p.qp().d;
  if (viol.maxCoeff() <= 1e-12 * p.qp().scale) {
    Result r = Polish(p, tnlp->x_, guess);
    if (r.outcome == qp::Outcome::kOptimal) return r;
  }
  return Polish(p, start, guess);
}

qp::VarVector SolveNlopt(const Problem& p, const qp::VarVector& start) {
  nlopt::opt opt(nlopt::LD_SLSQP, static_cast<unsigned>(p.vars()));
  opt.set_min_objective(
      [](unsigned n, const double* x, double* grad, void* data) {
        const Problem& q = *static_cast<const Problem*>(data);
        qp::VarVector g;
        const double f = q.Evaluate(qp::VarVector::Map(x, n), grad != nullptr ? &g : nullptr, nullptr);
        if (grad != nullptr) {
          for (unsigned i = 0; i < n; ++i) grad[i] = g(i);
        }
        return f;
      },
      const_cast<Problem*>(&p));
  const std::vector<double> tol(static_cast<size_t>(p.qp().rows()), 1e-13 * p.qp().scale);
  opt.add_inequality_mconstraint(
      [](unsigned m, double* result, unsigned n, const double* x, double* grad, void* data) {
        const qp::Problem& q = static_cast<const Problem*>(data)->qp();
        for (unsigned r = 0; r < m; ++r) {
          double s = -q.d(r);
          for (unsigned i = 0; i < n; ++i) {
            s += (*q.B)(r, i) * x[i];
            if (grad != nullptr) grad[r * n + i] = (*q.B)(r, i);
          }
          result[r] = s;
        }
      },
      const_cast<Problem*>(&p), tol);
  opt.set_xtol_rel(1e-14);
  opt.set_ftol_rel(1e-15);
  opt.set_maxeval(2000);
  std::vector<double> x(start.data(), start.data() + start.size());
  double f = 0.0;
  try {
    opt.optimize(x, f);
  } catch (const std::exception&) {
    // roundoff_limited and friends leave x at the last iterate (TOOLCHAIN.md).
  }
  return qp::VarVector::Map(x.data(), p.vars());
}

}  // namespace thrustlut::power
