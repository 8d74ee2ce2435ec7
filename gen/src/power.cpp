#include "thrustlut/power.hpp"

#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>
#include <nlopt.hpp>

#include <cmath>
#include <vector>

namespace thrustlut::power {
namespace {

// Below this fraction of the largest thrust a thruster's |T~_i| is treated as this value in the
// Hessian (|x|^(3/2) has curvature ~ |x|^(-1/2), unbounded at 0; the gradient stays continuous).
constexpr double kCurvatureFloor = 1e-12;

// Least-squares multipliers of grad + B_W^T lambda = 0 and the residual they leave.
double Multipliers(const qp::Problem& p, const qp::VarVector& grad, qp::ActiveSet w, Eigen::VectorXd* lambda) {
  const int k = w.size();
  lambda->setZero(k);
  if (k == 0) return grad.lpNorm<Eigen::Infinity>();
  Eigen::MatrixXd bt(p.vars(), k);
  for (int j = 0; j < k; ++j) bt.col(j) = p.B->row(w[j]).transpose();
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(bt);
  *lambda = qr.solve(-Eigen::VectorXd(grad));
  return (Eigen::VectorXd(grad) + bt * *lambda).lpNorm<Eigen::Infinity>();
}

// Orthonormal basis of the null space of B_W (vars x (vars - k)); empty when k = vars.
Eigen::MatrixXd NullSpace(const qp::Problem& p, qp::ActiveSet w) {
  const int m = p.vars();
  const int k = w.size();
  if (k == 0) return Eigen::MatrixXd::Identity(m, m);
  Eigen::MatrixXd bt(m, k);
  for (int j = 0; j < k; ++j) bt.col(j) = p.B->row(w[j]).transpose();
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(bt);
  const Eigen::MatrixXd q = qr.householderQ();
  return q.rightCols(m - k);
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
  double largest = 0.0;
  for (int i = 0; i < n; ++i) largest = std::fmax(largest, std::hypot(t(2 * i), t(2 * i + 1)));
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

Certificate Certify(const Problem& p, const qp::VarVector& c, qp::ActiveSet active) {
  Certificate cert;
  const qp::Problem& q = p.qp();
  const Eigen::VectorXd residual = *q.B * Eigen::VectorXd(c) - q.d;
  for (int r = 0; r < q.rows(); ++r) cert.max_violation = std::fmax(cert.max_violation, residual(r));
  for (int j = 0; j < active.size(); ++j) cert.complementarity = std::fmax(cert.complementarity, std::fabs(residual(active[j])));
  qp::VarVector grad;
  p.Evaluate(c, &grad, nullptr);
  const double scale = grad.lpNorm<Eigen::Infinity>();
  Eigen::VectorXd lambda;
  const double stat = Multipliers(q, grad, active, &lambda);
  if (scale == 0.0) {
    cert.stationarity = 0.0;  // tau = 0: c = 0 and every thrust 0
  } else {
    cert.stationarity = stat / scale;
    cert.min_multiplier = lambda.size() > 0 ? lambda.minCoeff() / scale : 0.0;
  }
  const double s = q.scale;
  cert.ok = cert.max_violation <= Tolerance::kPrimal * s && cert.complementarity <= Tolerance::kPrimal * s &&
            cert.stationarity <= Tolerance::kStationarity && cert.min_multiplier >= -Tolerance::kMultiplier;
  return cert;
}

Result Polish(const Problem& p, const qp::VarVector& start, qp::ActiveSet guess, int max_iterations) {
  const qp::Problem& q = p.qp();
  Result res;
  qp::VarVector c = start;
  // Keep only guessed rows that hold at the start (the method moves on the active rows' affine set).
  qp::ActiveSet w;
  {
    const Eigen::VectorXd slack = q.d - *q.B * Eigen::VectorXd(c);
    for (int j = 0; j < guess.size(); ++j) {
      if (std::fabs(slack(guess[j])) <= 1e-12 * q.scale && !w.Add(guess[j])) break;
    }
  }
  for (int it = 0; it < max_iterations; ++it) {
    res.iterations = it + 1;
    qp::VarVector grad;
    Eigen::MatrixXd hess;
    const double f = p.Evaluate(c, &grad, &hess);
    const Eigen::MatrixXd Z = NullSpace(q, w);
    const Eigen::VectorXd gz = Z.transpose() * grad;
    const double scale = std::fmax(grad.lpNorm<Eigen::Infinity>(), 1e-300);
    if (Z.cols() == 0 || gz.lpNorm<Eigen::Infinity>() <= 0.1 * Tolerance::kStationarity * scale) {
      // Stationary on W: the multipliers decide.
      Eigen::VectorXd lambda;
      Multipliers(q, grad, w, &lambda);
      int worst = -1;
      for (int j = 0; j < w.size(); ++j) {
        if (lambda(j) < -Tolerance::kMultiplier * scale && (worst < 0 || lambda(j) < lambda(worst))) worst = j;
      }
      if (worst < 0) break;
      w.Remove(w[worst]);
      continue;
    }
    // Newton step on the reduced problem (f convex: the reduced Hessian is positive semidefinite).
    const Eigen::MatrixXd hz = Z.transpose() * hess * Z;
    Eigen::LDLT<Eigen::MatrixXd> ldlt(hz + 1e-14 * hz.diagonal().cwiseAbs().maxCoeff() *
                                               Eigen::MatrixXd::Identity(hz.rows(), hz.cols()));
    Eigen::VectorXd dz = ldlt.solve(-gz);
    if (!dz.allFinite() || gz.dot(dz) >= 0.0) dz = -gz;  // fall back to steepest descent
    const Eigen::VectorXd dc = Z * dz;
    // Ratio test: the largest step keeping every inactive row feasible.
    const Eigen::VectorXd bdc = *q.B * dc;
    const Eigen::VectorXd slack = q.d - *q.B * Eigen::VectorXd(c);
    double alpha_max = 1.0;
    int blocking = -1;
    for (int r = 0; r < q.rows(); ++r) {
      if (w.Has(r) || bdc(r) <= 1e-15 * q.scale) continue;
      const double a = std::fmax(0.0, slack(r)) / bdc(r);
      if (a < alpha_max) {
        alpha_max = a;
        blocking = r;
      }
    }
    // Backtracking (Armijo) within [0, alpha_max].
    double alpha = alpha_max;
    const double slope = grad.dot(qp::VarVector(dc));
    for (int b = 0; b < 60; ++b) {
      const qp::VarVector trial = c + alpha * qp::VarVector(dc);
      // Near the optimum the decrease is below f's round-off: allow that much, so that full Newton
      // steps (quadratic convergence) are taken where f alone cannot tell them apart.
      if (p.Evaluate(trial, nullptr, nullptr) <= f + 1e-4 * alpha * slope + 8.0 * 2.2e-16 * std::fabs(f)) break;
      alpha *= 0.5;
      blocking = -1;
    }
    c += alpha * qp::VarVector(dc);
    if (blocking >= 0 && !w.Add(blocking)) break;
    if (alpha * dc.lpNorm<Eigen::Infinity>() <= 1e-17 * q.scale && blocking < 0) {
      // No progress possible: the point is as stationary as double precision allows.
      Eigen::VectorXd lambda;
      Multipliers(q, grad, w, &lambda);
      int worst = -1;
      for (int j = 0; j < w.size(); ++j) {
        if (lambda(j) < -Tolerance::kMultiplier * scale && (worst < 0 || lambda(j) < lambda(worst))) worst = j;
      }
      if (worst < 0) break;
      w.Remove(w[worst]);
    }
  }
  res.c = c;
  res.active = w;
  res.certificate = Certify(p, c, w);
  res.objective = p.Evaluate(c, nullptr, nullptr);
  res.outcome = res.certificate.ok ? qp::Outcome::kOptimal : qp::Outcome::kFailed;
  return res;
}

namespace {

constexpr double kIpoptInfinity = 2e19;

class PowerTnlp : public Ipopt::TNLP {
 public:
  PowerTnlp(const Problem& p, const qp::VarVector& start) : p_(p), start_(start) {}
  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g, Ipopt::Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = p_.vars();
    m = p_.qp().rows();
    nnz_jac_g = n * m;
    nnz_h_lag = n * (n + 1) / 2;
    index_style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index m, Ipopt::Number* g_l,
                       Ipopt::Number* g_u) override {
    for (int i = 0; i < n; ++i) {
      x_l[i] = -kIpoptInfinity;
      x_u[i] = kIpoptInfinity;
    }
    for (int r = 0; r < m; ++r) {
      g_l[r] = -kIpoptInfinity;
      g_u[r] = p_.qp().d(r);
    }
    return true;
  }
  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool init_z, Ipopt::Number*, Ipopt::Number*,
                          Ipopt::Index, bool init_lambda, Ipopt::Number*) override {
    if (init_z || init_lambda) return false;
    if (init_x) {
      for (int i = 0; i < n; ++i) x[i] = start_(i);
    }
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
  bool eval_g(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Index m, Ipopt::Number* g) override {
    const Eigen::VectorXd v = *p_.qp().B * Eigen::VectorXd::Map(x, n);
    for (int r = 0; r < m; ++r) g[r] = v(r);
    return true;
  }
  bool eval_jac_g(Ipopt::Index n, const Ipopt::Number*, bool, Ipopt::Index m, Ipopt::Index, Ipopt::Index* i_row,
                  Ipopt::Index* j_col, Ipopt::Number* values) override {
    int k = 0;
    for (int r = 0; r < m; ++r) {
      for (int i = 0; i < n; ++i, ++k) {
        if (values == nullptr) {
          i_row[k] = r;
          j_col[k] = i;
        } else {
          values[k] = (*p_.qp().B)(r, i);
        }
      }
    }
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
  void finalize_solution(Ipopt::SolverReturn status, Ipopt::Index n, const Ipopt::Number* x, const Ipopt::Number*,
                         const Ipopt::Number*, Ipopt::Index m, const Ipopt::Number*, const Ipopt::Number* lambda,
                         Ipopt::Number, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    status_ = status;
    x_ = qp::VarVector::Map(x, n);
    lambda_ = qp::RowVector::Map(lambda, m);
  }

  Ipopt::SolverReturn status_ = Ipopt::INTERNAL_ERROR;
  qp::VarVector x_;
  qp::RowVector lambda_;

 private:
  const Problem& p_;
  qp::VarVector start_;
};

}  // namespace

Result SolveIpopt(const Problem& p, const qp::VarVector& start) {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  Ipopt::OptionsList& o = *app->Options();
  o.SetIntegerValue("print_level", 0);
  o.SetStringValue("sb", "yes");
  o.SetNumericValue("tol", 1e-12);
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
