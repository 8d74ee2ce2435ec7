// Internal: the part of an Ipopt TNLP that every node problem shares -- free variables c, the
// linear rows B c <= d of a qp::Problem (dense constant Jacobian), and the answer kept for the
// polish. The quadratic (node_solver.cpp) and power (power.cpp) problems add their objective.
#pragma once

#include <IpTNLP.hpp>

#include "thrustlut/qp.hpp"

namespace thrustlut {

class LinearRowsTnlp : public Ipopt::TNLP {
 public:
  /// The rows of the next solve (the structure never changes between solves of one model).
  void SetRows(const qp::Problem* p) { rows_ = p; }

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g, Ipopt::Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = rows_->vars();
    m = rows_->rows();
    nnz_jac_g = n * m;
    nnz_h_lag = HessianNonzeros(n);
    index_style = C_STYLE;
    return true;
  }
  /// Starts from start_, or from c = 0 when it is empty; no dual starting point.
  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool init_z, Ipopt::Number*, Ipopt::Number*,
                          Ipopt::Index, bool init_lambda, Ipopt::Number*) override {
    if (init_z || init_lambda) return false;
    if (init_x) {
      for (int i = 0; i < n; ++i) x[i] = start_.size() == n ? start_(i) : 0.0;
    }
    return true;
  }

  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index m, Ipopt::Number* g_l,
                       Ipopt::Number* g_u) override {
    for (int i = 0; i < n; ++i) {
      x_l[i] = -kInfinity;
      x_u[i] = kInfinity;
    }
    for (int r = 0; r < m; ++r) {
      g_l[r] = -kInfinity;
      g_u[r] = rows_->d(r);
    }
    return true;
  }
  bool eval_g(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Index m, Ipopt::Number* g) override {
    for (int r = 0; r < m; ++r) {
      double s = 0.0;
      for (int i = 0; i < n; ++i) s += (*rows_->B)(r, i) * x[i];
      g[r] = s;
    }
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
          values[k] = (*rows_->B)(r, i);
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

 protected:
  static constexpr double kInfinity = 2e19;  // Ipopt's "no bound"
  /// Non-zeros of the lower triangle of the objective's Hessian in n variables.
  virtual Ipopt::Index HessianNonzeros(Ipopt::Index n) const = 0;

  const qp::Problem* rows_ = nullptr;
  qp::VarVector start_;  ///< the starting point (empty: c = 0)
};

}  // namespace thrustlut
