#include "thrustlut/qp.hpp"

#include <cmath>
#include <limits>
#include <vector>

#include "thrustlut/scales.hpp"

namespace thrustlut::qp {
namespace {

using ActiveMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxVars, kMaxVars>;
using SmallVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxVars, 1>;

constexpr double kInf = std::numeric_limits<double>::infinity();
// A diagonal entry of R below this fraction of the largest marks a dependent active row.
constexpr double kRankTolerance = 1e-10;

// B_W^T as columns, in increasing row order. Only called with w.size() <= vars.
int GatherActive(const Problem& p, const ActiveSet& w, ActiveMatrix* bt, SmallVector* dw) {
  const int k = w.size();
  bt->resize(p.vars(), k);
  if (dw != nullptr) dw->resize(k);
  for (int col = 0; col < k; ++col) {
    bt->col(col) = p.B->row(w[col]).transpose();
    if (dw != nullptr) (*dw)(col) = p.d(w[col]);
  }
  return k;
}

bool FullRank(const ActiveMatrix& qr, int k) {
  double largest = 0.0;
  double smallest = kInf;
  for (int i = 0; i < k; ++i) {
    const double v = std::fabs(qr(i, i));
    largest = std::fmax(largest, v);
    smallest = std::fmin(smallest, v);
  }
  return k == 0 || smallest > kRankTolerance * std::fmax(largest, 1.0);
}

// Goldfarb–Idnani (1983) for min 1/2 |x|^2 s.t. B x <= d, from x = 0. In their notation the
// constraints are n_i^T x >= b_i with n_i = -B_i, b_i = -d_i; multipliers u >= 0 satisfy
// x = -B_A^T u. Returns kOptimal or kInfeasible, or kFailed if the step cap is hit.
Outcome DualCore(const Eigen::MatrixXd& B, const Eigen::VectorXd& d, double tolerance, int cap, Eigen::VectorXd* x_out,
                 std::vector<int>* active_out, int* iterations) {
  const int m = static_cast<int>(B.cols());
  const int rows = static_cast<int>(B.rows());
  if (m == 0) {
    // No free variable (a null space of dimension 0): x is the empty vector, every slack is d_j, and
    // B.row(j) of a matrix without columns would offset its null data pointer. The method's answer
    // is read off d: when some row is beyond the tolerance, step 1 picks one whose direction z =
    // -B_p^T is empty and which has no multiplier to drop, so step 2 proves infeasibility in its
    // first iteration; otherwise step 1 finds no row and the empty x is optimal with none active.
    *iterations = 0;
    for (int j = 0; j < rows; ++j) {
      if (d(j) < -tolerance) {
        *iterations = 1;
        return Outcome::kInfeasible;
      }
    }
    x_out->resize(0);
    active_out->clear();
    return Outcome::kOptimal;
  }
  Eigen::VectorXd x = Eigen::VectorXd::Zero(m);
  std::vector<int> A;
  std::vector<double> u;
  std::vector<bool> in(static_cast<size_t>(rows), false);
  *iterations = 0;
  for (;;) {
    // Step 1: most violated constraint.
    int p = -1;
    double worst = -tolerance;
    for (int j = 0; j < rows; ++j) {
      if (in[static_cast<size_t>(j)]) continue;
      const double slack = d(j) - B.row(j).dot(x);
      if (slack < worst) {
        worst = slack;
        p = j;
      }
    }
    if (p < 0) break;
    std::vector<double> up = u;
    up.push_back(0.0);
    const Eigen::VectorXd bp = B.row(p).transpose();
    // Step 2: move towards satisfying p, dropping constraints whose multiplier would go negative.
    for (;;) {
      if (++*iterations > cap) return Outcome::kFailed;
      const int q = static_cast<int>(A.size());
      Eigen::VectorXd z = -bp;
      Eigen::VectorXd r;
      if (q > 0) {
        Eigen::MatrixXd N(m, q);
        for (int j = 0; j < q; ++j) N.col(j) = B.row(A[static_cast<size_t>(j)]).transpose();
        Eigen::HouseholderQR<Eigen::MatrixXd> qr(N);
        const Eigen::MatrixXd Q1 = qr.householderQ() * Eigen::MatrixXd::Identity(m, q);
        const Eigen::VectorXd q1b = Q1.transpose() * bp;
        z = -(bp - Q1 * q1b);
        r = qr.matrixQR().topLeftCorner(q, q).triangularView<Eigen::Upper>().solve(q1b);
      }
      double t1 = kInf;
      int k = -1;
      for (int j = 0; j < q; ++j) {
        if (r(j) > 1e-14) {
          const double ratio = up[static_cast<size_t>(j)] / r(j);
          if (ratio < t1) {
            t1 = ratio;
            k = j;
          }
        }
      }
      const double zz = z.squaredNorm();
      const bool can_step = std::sqrt(zz) > 1e-12 * std::fmax(bp.norm(), 1e-300);
      if (!can_step && k < 0) return Outcome::kInfeasible;
      const double slack_p = d(p) - bp.dot(x);
      const double t2 = can_step ? -slack_p / zz : kInf;
      const double t = std::fmin(t1, t2);
      if (can_step) x += t * z;
      for (int j = 0; j < q; ++j) up[static_cast<size_t>(j)] -= t * r(j);
      up.back() += t;
      if (can_step && t2 <= t1) {
        A.push_back(p);
        in[static_cast<size_t>(p)] = true;
        u = up;
        break;
      }
      // Partial step: constraint k leaves the active set.
      in[static_cast<size_t>(A[static_cast<size_t>(k)])] = false;
      A.erase(A.begin() + k);
      up.erase(up.begin() + k);
    }
  }
  *x_out = x;
  *active_out = A;
  return Outcome::kOptimal;
}

}  // namespace

Problem::Problem(const AllocationModel& model, const Eigen::Vector3d& tau) : B(&model.B()) { SetTau(model, tau); }

void Problem::SetTau(const AllocationModel& model, const Eigen::Vector3d& tau) {
  scale = NodeThrustScale(model, tau);
  d.resize(model.rows());
  d.noalias() = model.D() * tau;
  d += model.e();
}

bool SolveEquality(const Problem& p, ActiveSet active, VarVector* c) {
  const int m = p.vars();
  const int k = active.size();
  if (k == 0) {
    *c = VarVector::Zero(m);
    return true;
  }
  if (k > m) return false;
  ActiveMatrix bt;
  SmallVector dw;
  GatherActive(p, active, &bt, &dw);
  Eigen::HouseholderQR<ActiveMatrix> qr(bt);
  if (!FullRank(qr.matrixQR(), k)) return false;
  // B_W c = d_W with B_W^T = Q1 R: R^T (Q1^T c) = d_W, and the minimum-norm c lies in span(Q1).
  VarVector w = VarVector::Zero(m);
  w.head(k) = qr.matrixQR().topLeftCorner(k, k).transpose().triangularView<Eigen::Lower>().solve(dw);
  *c = qr.householderQ() * w;
  return true;
}

Certificate Certify(const Problem& p, const VarVector& c, ActiveSet active, RowVector* lambda) {
  Certificate cert;
  const int rows = p.rows();
  RowVector residual(rows);
  residual.noalias() = (*p.B) * c;
  residual -= p.d;
  for (int r = 0; r < rows; ++r) cert.max_violation = std::fmax(cert.max_violation, residual(r));
  for (int j = 0; j < active.size(); ++j) {
    cert.complementarity = std::fmax(cert.complementarity, std::fabs(residual(active[j])));
  }
  if (lambda != nullptr) *lambda = RowVector::Zero(rows);
  const int k = active.size();
  if (k == 0) {
    cert.stationarity = 2.0 * c.lpNorm<Eigen::Infinity>();
  } else if (k > p.vars()) {
    cert.full_rank = false;
  } else {
    ActiveMatrix bt;
    GatherActive(p, active, &bt, nullptr);
    Eigen::HouseholderQR<ActiveMatrix> qr(bt);
    cert.full_rank = FullRank(qr.matrixQR(), k);
    if (cert.full_rank) {
      // Least-squares multipliers of 2c + B_W^T lambda = 0, then the residual they leave.
      VarVector qtc = qr.householderQ().transpose() * c;
      SmallVector lam = qr.matrixQR().topLeftCorner(k, k).triangularView<Eigen::Upper>().solve(-2.0 * qtc.head(k));
      VarVector stat = 2.0 * c;
      stat.noalias() += bt * lam;
      cert.stationarity = stat.lpNorm<Eigen::Infinity>();
      cert.min_multiplier = lam.minCoeff();
      if (lambda != nullptr) {
        for (int j = 0; j < k; ++j) (*lambda)(active[j]) = lam(j);
      }
    }
  }
  cert.ok = cert.full_rank && cert.max_violation <= Tolerance::kPrimal * p.scale &&
            cert.complementarity <= Tolerance::kPrimal * p.scale &&
            cert.stationarity <= Tolerance::kStationarity * p.scale &&
            cert.min_multiplier >= -Tolerance::kMultiplier * p.scale;
  return cert;
}

namespace {

// Lawson and Hanson's NNLS (Solving Least Squares Problems, 1974, ch. 23): lambda >= 0 minimising
// |M lambda - b|, by a finite active-set method; M is [vars][k] with k the rows that touch.
Eigen::VectorXd NonNegativeLeastSquares(const Eigen::MatrixXd& M, const Eigen::VectorXd& b) {
  const int k = static_cast<int>(M.cols());
  Eigen::VectorXd x = Eigen::VectorXd::Zero(k);
  std::vector<bool> passive(static_cast<size_t>(k), false);
  const double tol = 1e-14 * (1.0 + M.cwiseAbs().maxCoeff()) * (1.0 + b.cwiseAbs().maxCoeff());
  const auto solve_passive = [&](Eigen::VectorXd* z) {
    std::vector<int> cols;
    for (int j = 0; j < k; ++j) {
      if (passive[static_cast<size_t>(j)]) cols.push_back(j);
    }
    Eigen::MatrixXd Mp(M.rows(), static_cast<Eigen::Index>(cols.size()));
    for (size_t j = 0; j < cols.size(); ++j) Mp.col(static_cast<Eigen::Index>(j)) = M.col(cols[j]);
    const Eigen::VectorXd zp = Mp.colPivHouseholderQr().solve(b);
    *z = Eigen::VectorXd::Zero(k);
    for (size_t j = 0; j < cols.size(); ++j) (*z)(cols[j]) = zp(static_cast<Eigen::Index>(j));
  };
  for (int outer = 0; outer < 3 * k + 3; ++outer) {
    const Eigen::VectorXd w = M.transpose() * (b - M * x);
    int t = -1;
    for (int j = 0; j < k; ++j) {
      if (!passive[static_cast<size_t>(j)] && w(j) > tol && (t < 0 || w(j) > w(t))) t = j;
    }
    if (t < 0) break;
    passive[static_cast<size_t>(t)] = true;
    Eigen::VectorXd z;
    for (int inner = 0; inner < 3 * k + 3; ++inner) {
      solve_passive(&z);
      double alpha = 1.0;
      bool all_positive = true;
      for (int j = 0; j < k; ++j) {
        if (passive[static_cast<size_t>(j)] && z(j) <= 0.0) {
          all_positive = false;
          alpha = std::min(alpha, x(j) / (x(j) - z(j)));
        }
      }
      if (all_positive) break;
      x += alpha * (z - x);
      for (int j = 0; j < k; ++j) {
        if (passive[static_cast<size_t>(j)] && x(j) <= tol) passive[static_cast<size_t>(j)] = false;
      }
    }
    x = z;
  }
  return x;
}

}  // namespace

Certificate CertifyDegenerate(const Problem& p, const VarVector& c, ActiveSet* carrying) {
  Certificate cert;
  if (carrying != nullptr) *carrying = ActiveSet();
  const int rows = p.rows();
  if (p.vars() == 0) {
    // No free variable (a null space of dimension 0): c is empty, so stationarity 2c + B^T lambda = 0
    // holds with lambda = 0, which is Lawson–Hanson's start and, with no equation to fit, its answer
    // (its tolerance would read the largest entry of an M without rows). No row carries a multiplier,
    // and c is certified iff no row is violated: B c - d = -d.
    for (int r = 0; r < rows; ++r) cert.max_violation = std::fmax(cert.max_violation, -p.d(r));
    cert.ok = cert.max_violation <= Tolerance::kPrimal * p.scale;
    return cert;
  }
  RowVector residual(rows);
  residual.noalias() = (*p.B) * c;
  residual -= p.d;
  std::vector<int> touching;
  for (int r = 0; r < rows; ++r) {
    cert.max_violation = std::fmax(cert.max_violation, residual(r));
    if (residual(r) >= -kTouchingSlack * p.scale) touching.push_back(r);
  }
  Eigen::MatrixXd M(p.vars(), static_cast<Eigen::Index>(touching.size()));
  for (size_t j = 0; j < touching.size(); ++j) M.col(static_cast<Eigen::Index>(j)) = p.B->row(touching[j]).transpose();
  const Eigen::VectorXd lam = touching.empty() ? Eigen::VectorXd() : NonNegativeLeastSquares(M, -2.0 * Eigen::VectorXd(c));
  Eigen::VectorXd stat = 2.0 * Eigen::VectorXd(c);
  if (!touching.empty()) stat.noalias() += M * lam;
  cert.stationarity = stat.lpNorm<Eigen::Infinity>();
  for (size_t j = 0; j < touching.size(); ++j) {
    // Rows carrying a multiplier must hold with equality; the others merely touch.
    if (lam(static_cast<Eigen::Index>(j)) > 0.0) {
      cert.complementarity = std::fmax(cert.complementarity, std::fabs(residual(touching[j])));
      if (carrying != nullptr) carrying->Add(touching[j]);
    }
  }
  cert.min_multiplier = touching.empty() ? 0.0 : std::fmin(0.0, lam.minCoeff());
  cert.ok = cert.max_violation <= Tolerance::kPrimal * p.scale && cert.complementarity <= Tolerance::kPrimal * p.scale &&
            cert.stationarity <= Tolerance::kStationarity * p.scale;
  return cert;
}

Result SolveFromActiveSet(const Problem& p, ActiveSet guess, int max_iterations) {
  Result res;
  if (p.vars() == 0 && max_iterations > 0) {
    // No free variable (a null space of dimension 0): c is the empty vector whatever the guess, and
    // any row is dependent in a space of dimension 0, so the empty set is the only one to certify (a
    // guess's rows, or the most violated row added below, would make SolveEquality refuse the set).
    // One system: c is optimal iff every row holds within the tolerance, kFailed otherwise.
    res.iterations = 1;
    res.c = VarVector::Zero(0);
    res.certificate = Certify(p, res.c, res.active);
    if (res.certificate.ok) res.outcome = Outcome::kOptimal;
    return res;
  }
  ActiveSet w = guess.Below(p.rows());
  RowVector lambda;
  for (res.iterations = 1; res.iterations <= max_iterations; ++res.iterations) {
    if (!SolveEquality(p, w, &res.c)) return res;  // dependent rows: the guess cannot be fixed here
    res.certificate = Certify(p, res.c, w, &lambda);
    res.active = w;
    if (res.certificate.ok) {
      res.outcome = Outcome::kOptimal;
      return res;
    }
    int drop = -1;
    double most_negative = -Tolerance::kMultiplier * p.scale;
    for (int j = 0; j < w.size(); ++j) {
      if (lambda(w[j]) < most_negative) {
        most_negative = lambda(w[j]);
        drop = w[j];
      }
    }
    if (drop >= 0) {
      w.Remove(drop);
      continue;
    }
    int add = -1;
    double most_violated = Tolerance::kPrimal * p.scale;
    RowVector residual = (*p.B) * res.c - p.d;
    for (int r = 0; r < p.rows(); ++r) {
      if (residual(r) > most_violated && !w.Has(r)) {
        most_violated = residual(r);
        add = r;
      }
    }
    if (add < 0) return res;  // the certificate fails for numerical reasons, not the set
    if (!w.Add(add)) return res;  // more active rows than variables: this guess cannot be fixed
  }
  res.iterations = max_iterations;
  return res;
}

ActiveSet ActiveSetOf(const Problem& p, const VarVector& c, const RowVector* multipliers) {
  ActiveSet w;
  // No free variable (a null space of dimension 0): every row is dependent, so no set but the empty
  // one is independent, whatever touches.
  if (p.vars() == 0) return w;
  const RowVector slack = p.d - (*p.B) * c;
  for (int r = 0; r < p.rows(); ++r) {
    const bool active = multipliers != nullptr ? (*multipliers)(r) > slack(r) : slack(r) <= 1e-9 * p.scale;
    // More touching rows than variables (e.g. tau = 0): keep the first ones; the polish fixes it.
    if (active && !w.Add(r)) break;
  }
  return w;
}

Result Polish(const Problem& p, const VarVector& approximate, const RowVector* multipliers) {
  const ActiveSet guess = ActiveSetOf(p, approximate, multipliers);
  Result res = SolveFromActiveSet(p, guess, 2 * p.rows() + 4);
  if (res.outcome == Outcome::kOptimal) return res;
  Result dual = SolveDual(p);
  dual.iterations += res.iterations;
  return dual;
}

Result SolveDual(const Problem& p) {
  Result res;
  const Eigen::MatrixXd B = *p.B;
  const Eigen::VectorXd d = p.d;
  Eigen::VectorXd x;
  std::vector<int> active;
  const Outcome outcome =
      DualCore(B, d, 0.1 * Tolerance::kPrimal * p.scale, 50 + 20 * p.rows(), &x, &active, &res.iterations);
  if (outcome != Outcome::kOptimal) {
    res.outcome = outcome;
    res.c = VarVector::Zero(p.vars());
    return res;
  }
  ActiveSet w;
  for (int r : active) w.Add(r);
  // Re-solve on the final set so that the stored point is the exact KKT solution of its active set.
  Result exact = SolveFromActiveSet(p, w, 2 * p.rows() + 4);
  exact.iterations += res.iterations;
  if (exact.outcome != Outcome::kOptimal) {
    // Nearly dependent rows (a thin sector's two edges, both touching) defeat the re-solve; the
    // dual method's own point is then certified with non-negative multipliers instead.
    const VarVector c = x;
    ActiveSet carrying;
    const Certificate cert = CertifyDegenerate(p, c, &carrying);
    if (cert.ok) {
      exact.outcome = Outcome::kOptimal;
      exact.c = c;
      exact.active = carrying;
      exact.certificate = cert;
    }
  }
  return exact;
}

VarVector LeastViolation(const Problem& p, double* violation) {
  // Elastic problem in z = (sqrt(eps) c, s): min 1/2 |z|^2 s.t. (B / sqrt(eps)) z_c - z_s <= d.
  // At the optimum s_i = max(0, B_i c - d_i), so this minimises the squared violation plus eps |c|^2.
  constexpr double kEps = 1e-6;
  const double root = std::sqrt(kEps);
  const int m = p.vars();
  const int rows = p.rows();
  if (m == 0) {
    // No free variable (a null space of dimension 0): c is the empty vector, B c - d = -d, and the
    // elastic problem would only find its slacks s = max(0, -d), which c does not depend on.
    *violation = 0.0;
    for (int r = 0; r < rows; ++r) *violation = std::fmax(*violation, -p.d(r));
    return VarVector::Zero(0);
  }
  Eigen::MatrixXd E(rows, m + rows);
  E.leftCols(m) = *p.B / root;
  E.rightCols(rows) = -Eigen::MatrixXd::Identity(rows, rows);
  const Eigen::VectorXd d = p.d;
  Eigen::VectorXd z;
  std::vector<int> active;
  int iterations = 0;
  const Outcome outcome = DualCore(E, d, 1e-14 * p.scale, 200 + 40 * rows, &z, &active, &iterations);
  VarVector c = VarVector::Zero(m);
  if (outcome == Outcome::kOptimal) c = z.head(m) / root;
  RowVector residual(rows);
  residual.noalias() = (*p.B) * c;
  residual -= p.d;
  *violation = std::fmax(0.0, residual.maxCoeff());
  return c;
}

}  // namespace thrustlut::qp
