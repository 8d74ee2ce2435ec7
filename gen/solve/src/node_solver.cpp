#include "thrustlut/node_solver.hpp"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <nlopt.hpp>

#include "linear_rows_tnlp.hpp"
#include "thrustlut/power.hpp"

#include <sstream>
#include <stdexcept>
#include <vector>

namespace thrustlut {
namespace {

// min |c|^2 s.t. B c <= d as an Ipopt TNLP: dense constant Jacobian B, constant Hessian 2I.
class NodeTnlp : public LinearRowsTnlp {
 public:
  /// The problem of the next solve; the structure (sizes, Jacobian pattern) never changes, so the
  /// application can re-optimise with its algorithm and MUMPS instance kept.
  void Set(const qp::Problem* p) { SetRows(p); }

 protected:
  Ipopt::Index HessianNonzeros(Ipopt::Index n) const override { return n; }  // |c|^2: the diagonal

 public:

  bool eval_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number& obj) override {
    obj = 0.0;
    for (int i = 0; i < n; ++i) obj += x[i] * x[i];
    return true;
  }
  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number* grad) override {
    for (int i = 0; i < n; ++i) grad[i] = 2.0 * x[i];
    return true;
  }
  bool eval_h(Ipopt::Index n, const Ipopt::Number*, bool, Ipopt::Number obj_factor, Ipopt::Index, const Ipopt::Number*,
              bool, Ipopt::Index, Ipopt::Index* i_row, Ipopt::Index* j_col, Ipopt::Number* values) override {
    for (int i = 0; i < n; ++i) {
      if (values == nullptr) {
        i_row[i] = i;
        j_col[i] = i;
      } else {
        values[i] = 2.0 * obj_factor;
      }
    }
    return true;
  }
};

// The record of a certified optimum.
NodeSolution Certified(const qp::Result& res, NodePath path, int iterations) {
  NodeSolution out;
  out.status = NodeStatus::kOptimal;
  out.path = path;
  out.iterations = iterations;
  out.c = res.c;
  out.active = res.active;
  out.objective = res.objective();
  out.max_violation = res.certificate.max_violation;
  out.kkt_residual = res.certificate.kkt_residual();
  return out;
}

}  // namespace

const char* ToString(SolverKind kind) {
  switch (kind) {
    case SolverKind::kIpopt: return "ipopt";
    case SolverKind::kNlopt: return "nlopt";
    case SolverKind::kActiveSet: return "activeset";
  }
  return "unknown";
}

SolverKind ParseSolverKind(const std::string& name) {
  if (name == "ipopt") return SolverKind::kIpopt;
  if (name == "nlopt") return SolverKind::kNlopt;
  if (name == "activeset") return SolverKind::kActiveSet;
  throw InputError("solver = '" + name + "': must be one of ipopt, nlopt, activeset");
}

const char* ToString(NodePath path) {
  switch (path) {
    case NodePath::kContinuation: return "continuation";
    case NodePath::kSolver: return "solver";
    case NodePath::kExactFallback: return "exact-fallback";
    case NodePath::kBoundary: return "boundary";
    case NodePath::kExact: return "exact";
  }
  return "unknown";
}

struct NodeSolver::Impl {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> ipopt;
  Ipopt::SmartPtr<NodeTnlp> tnlp;
  bool optimized_once = false;
  std::unique_ptr<FactorLp> lp;  // the saturation factor's LP, made at the first saturated node
};

NodeSolver::NodeSolver(const AllocationModel& model, SolverKind kind, SaturationPolicy policy)
    : model_(model), kind_(kind), policy_(policy), impl_(std::make_unique<Impl>()) {
  if (kind_ == SolverKind::kIpopt) {
    impl_->ipopt = IpoptApplicationFactory();
    Ipopt::OptionsList& o = *impl_->ipopt->Options();
    o.SetIntegerValue("print_level", 0);
    o.SetStringValue("sb", "yes");
    o.SetNumericValue("tol", 1e-10);
    // Without this Ipopt's answers sit up to 1e-8 outside the constraints (TOOLCHAIN.md).
    o.SetNumericValue("bound_relax_factor", 0.0);
    o.SetStringValue("hessian_constant", "yes");
    o.SetStringValue("jac_c_constant", "yes");
    o.SetStringValue("jac_d_constant", "yes");
    o.SetIntegerValue("max_iter", 200);
    if (impl_->ipopt->Initialize() != Ipopt::Solve_Succeeded) {
      throw std::runtime_error("Ipopt failed to initialise");
    }
  }
}

NodeSolver::~NodeSolver() = default;

NodeSolution NodeSolver::Solve(const Eigen::Vector3d& tau) { return SolveWith(tau, nullptr, 0, false); }

NodeSolution NodeSolver::SolveWarm(const Eigen::Vector3d& tau, const qp::ActiveSet* guesses, int count) {
  return SolveWith(tau, guesses, count, false);
}

NodeSolution NodeSolver::SolveAttainable(const Eigen::Vector3d& tau, const qp::ActiveSet* guesses, int count) {
  return SolveWith(tau, guesses, count, true);
}

NodeSolution NodeSolver::SolveWith(const Eigen::Vector3d& tau, const qp::ActiveSet* guesses, int count,
                                   bool known_attainable) {
  NodeSolution out = SolveQuadratic(tau, guesses, count, known_attainable);
  if (model_.objective() != ObjectiveKind::kPower || out.status == NodeStatus::kInfeasible) return out;
  // The power objective (docs/allocation.md#power-objective): the quadratic optimum at the same
  // target is feasible and close; the Newton polish from it, with its active set as the guess,
  // usually certifies at once. Otherwise Ipopt solves the power problem (from the same start) and
  // its answer is polished; the certificate is the power problem's own KKT conditions.
  const power::Problem pp(model_, out.target);
  power::Result r = power::Polish(pp, out.c, out.active);
  if (r.outcome != qp::Outcome::kOptimal) {
    r = power::SolveIpopt(pp, out.c);
    if (out.path == NodePath::kContinuation) out.path = NodePath::kSolver;
  }
  if (r.outcome != qp::Outcome::kOptimal) {
    std::ostringstream why;
    why << "power objective: no certified solution at " << TauText(tau) << " (relative stationarity "
        << r.certificate.stationarity << ", violation " << r.certificate.max_violation << ", complementarity "
        << r.certificate.complementarity << ", smallest multiplier " << r.certificate.min_multiplier
        << ", zero-thrust multiplier excess " << r.certificate.max_polar_excess << ")";
    throw std::runtime_error(why.str());
  }
  out.c = r.c;
  out.active = r.active;
  out.objective = r.objective;
  out.max_violation = r.certificate.max_violation;
  out.kkt_residual = r.certificate.stationarity;
  out.iterations += r.iterations;
  return out;
}

NodeSolution NodeSolver::SolveQuadratic(const Eigen::Vector3d& tau, const qp::ActiveSet* guesses, int count,
                                        bool known_attainable) {
  const qp::Problem p(model_, tau);
  int tried = 0;
  for (int g = 0; g < count; ++g) {
    // A certified guess is the optimum, and so also proves tau attainable.
    const qp::Result res = qp::SolveFromActiveSet(p, guesses[g], kContinuationFixes);
    tried += res.iterations;
    if (res.outcome == qp::Outcome::kOptimal) {
      NodeSolution out = Certified(res, NodePath::kContinuation, tried);
      out.target = tau;
      return out;
    }
  }
  if (model_.limited() && !known_attainable) {
    if (!impl_->lp) impl_->lp = std::make_unique<FactorLp>(model_);
    const SaturationResult sat = Saturate(model_, tau, policy_, impl_->lp.get());
    if (sat.attainable && sat.at_target.outcome == qp::Outcome::kOptimal) {
      NodeSolution out = Certified(sat.at_target, NodePath::kExact, tried + sat.solves);
      out.target = tau;
      return out;
    }
    if (!sat.attainable && sat.reachable) {
      NodeSolution out;
      const qp::Problem at(model_, sat.target);
      bool done = false;
      for (int g = 0; g < count && !done; ++g) {
        const qp::Result res = qp::SolveFromActiveSet(at, guesses[g], kContinuationFixes);
        if (res.outcome == qp::Outcome::kOptimal) {
          out = Certified(res, NodePath::kContinuation, res.iterations);
          done = true;
        }
      }
      if (!done) {
        // Saturate's exact solution at the target, re-solved on its active set and certified.
        const qp::Result res = qp::SolveFromActiveSet(at, sat.at_target.active, kContinuationFixes);
        const qp::Result& use = res.outcome == qp::Outcome::kOptimal ? res : sat.at_target;
        if (use.outcome != qp::Outcome::kOptimal) {
          throw std::runtime_error("no certified solution at the saturation target of " + TauText(tau));
        }
        out = Certified(use, NodePath::kBoundary, use.iterations);
      }
      out.target = sat.target;
      out.status = NodeStatus::kSaturated;
      out.scale = sat.scale;
      out.iterations += tried + sat.solves;
      return out;
    }
    if (!sat.attainable) {
      // No multiple of tau's direction is attainable (proved by the LP and the exact method): the
      // node is infeasible, with no general solver to try (it would only prove it again, slowly).
      NodeSolution out = Infeasible(p, tau);
      out.path = NodePath::kExact;
      out.iterations = tried + sat.solves;
      return out;
    }
  }
  NodeSolution out = SolverPath(p, tau);
  out.iterations += tried;
  return out;
}

NodeSolution NodeSolver::Infeasible(const qp::Problem& p, const Eigen::Vector3d& tau) {
  NodeSolution out;
  out.target = tau;
  out.status = NodeStatus::kInfeasible;
  out.c = qp::LeastViolation(p, &out.max_violation);
  out.active = qp::ActiveSet();
  out.objective = out.c.squaredNorm();
  out.kkt_residual = 0.0;
  return out;
}

NodeSolution NodeSolver::SolverPath(const qp::Problem& p, const Eigen::Vector3d& tau) {
  qp::Result res;
  int solver_iterations = 0;
  bool solver_answered = false;
  if (kind_ == SolverKind::kIpopt) {
    if (!Ipopt::IsValid(impl_->tnlp)) impl_->tnlp = new NodeTnlp();
    NodeTnlp* tnlp = Ipopt::GetRawPtr(impl_->tnlp);
    tnlp->Set(&p);
    tnlp->x_.resize(0);
    const Ipopt::SmartPtr<Ipopt::TNLP> base(tnlp);
    // Re-optimising keeps Ipopt's algorithm objects and the MUMPS instance: its set-up costs more
    // than the solve of these small problems.
    const Ipopt::ApplicationReturnStatus st =
        impl_->optimized_once ? impl_->ipopt->ReOptimizeTNLP(base) : impl_->ipopt->OptimizeTNLP(base);
    impl_->optimized_once = true;
    if (Ipopt::IsValid(impl_->ipopt->Statistics())) solver_iterations = impl_->ipopt->Statistics()->IterationCount();
    solver_answered = (st == Ipopt::Solve_Succeeded || st == Ipopt::Solved_To_Acceptable_Level) &&
                      tnlp->x_.size() == p.vars();
    if (solver_answered) res = qp::Polish(p, tnlp->x_, &tnlp->lambda_);
  } else if (kind_ == SolverKind::kNlopt) {
    nlopt::opt opt(nlopt::LD_SLSQP, static_cast<unsigned>(p.vars()));
    struct Data {
      const qp::Problem* p;
      int evaluations;
    } data{&p, 0};
    opt.set_min_objective(
        [](unsigned n, const double* x, double* grad, void* f_data) {
          ++static_cast<Data*>(f_data)->evaluations;
          double f = 0.0;
          for (unsigned i = 0; i < n; ++i) {
            f += x[i] * x[i];
            if (grad != nullptr) grad[i] = 2.0 * x[i];
          }
          return f;
        },
        &data);
    const std::vector<double> tol(static_cast<size_t>(p.rows()), 1e-13 * p.scale);
    opt.add_inequality_mconstraint(
        [](unsigned m, double* result, unsigned n, const double* x, double* grad, void* f_data) {
          const qp::Problem& q = *static_cast<Data*>(f_data)->p;
          for (unsigned r = 0; r < m; ++r) {
            double s = -q.d(r);
            for (unsigned i = 0; i < n; ++i) {
              s += (*q.B)(r, i) * x[i];
              if (grad != nullptr) grad[r * n + i] = (*q.B)(r, i);
            }
            result[r] = s;
          }
        },
        &data, tol);
    opt.set_xtol_rel(1e-14);
    opt.set_maxeval(500);
    std::vector<double> x(static_cast<size_t>(p.vars()), 0.0);
    double f = 0.0;
    try {
      opt.optimize(x, f);
    } catch (const std::exception&) {
      // NLopt throws on roundoff_limited and failures with x already updated (TOOLCHAIN.md);
      // the polish below decides whether the point is usable.
    }
    solver_iterations = data.evaluations;
    solver_answered = true;
    res = qp::Polish(p, qp::VarVector::Map(x.data(), p.vars()), nullptr);
  }
  NodeSolution out;
  out.path = NodePath::kSolver;
  if (!solver_answered || res.outcome != qp::Outcome::kOptimal) {
    // Either no usable answer or one that could not be polished: the exact dual method decides.
    res = qp::SolveDual(p);
    out.path = kind_ == SolverKind::kActiveSet ? NodePath::kSolver : NodePath::kExactFallback;
  }
  if (res.outcome == qp::Outcome::kOptimal) {
    NodeSolution done = Certified(res, out.path, solver_iterations + res.iterations);
    done.target = tau;
    return done;
  }
  if (res.outcome == qp::Outcome::kInfeasible) {
    NodeSolution infeasible = Infeasible(p, tau);
    infeasible.path = out.path;
    infeasible.iterations = solver_iterations + res.iterations;
    return infeasible;
  }
  throw std::runtime_error("no certified solution at " + TauText(tau) + " (" + ToString(kind_) +
                           " and the exact dual active-set method both failed)");
}

}  // namespace thrustlut
