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
  const qp::Problem* rows_ = nullptr;
};

}  // namespace thrustlut
