#include "thrustlut/least_squares.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "thrustlut/saturation.hpp"

namespace thrustlut {
namespace {

// Wolfe's algorithm needs some tens of major iterations on the committed layouts (the polygons'
// many vertices make faces small); this many means it is cycling on round-off.
constexpr int kMaxIterations = 10000;
// Optimality of the current point x (the nearest point of the shifted set Q = M A - M tau to the
// origin): x . (x - v) <= this * |x| * R for the support point v, i.e. no vertex lies more than this
// fraction of the set's size R beyond x's supporting plane: x / |x| is then the certificate's g with
// delta <= this (LeastSquaresExcess), a thousandth of what the certificate allows.
constexpr double kWolfeGap = 1e-12;
// A point stalled on round-off is accepted at this looser gap (the certificate decides anyway).
constexpr double kWolfeStallGap = 1e-10;
// |x| at or below this (times R): tau is attainable to round-off, x = 0 is the answer.
constexpr double kAttainedNorm = 1e-14;
// Convex weights at or below this are dropped from the corral.
constexpr double kWeightFloor = 1e-15;

// Weights of the point of aff(S) nearest the origin: alpha with sum 1 minimising |sum alpha_j s_j|.
// With s_0 as base, alpha = (1 - sum beta, beta) and beta the least-squares solution of
// [s_1 - s_0, ...] beta = -s_0 (column-pivoted QR: an affinely dependent corral still gets an answer).
std::vector<double> AffineMinimum(const std::vector<Eigen::Vector3d>& s) {
  const size_t k = s.size();
  std::vector<double> alpha(k, 0.0);
  if (k == 1) {
    alpha[0] = 1.0;
    return alpha;
  }
  Eigen::MatrixXd d(3, static_cast<Eigen::Index>(k - 1));
  for (size_t j = 1; j < k; ++j) d.col(static_cast<Eigen::Index>(j - 1)) = s[j] - s[0];
  const Eigen::VectorXd beta = d.colPivHouseholderQr().solve(-s[0]);
  double rest = 1.0;
  for (size_t j = 1; j < k; ++j) {
    alpha[j] = beta(static_cast<Eigen::Index>(j - 1));
    rest -= alpha[j];
  }
  alpha[0] = rest;
  return alpha;
}

Eigen::Vector3d Combination(const std::vector<Eigen::Vector3d>& s, const std::vector<double>& lambda) {
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  for (size_t j = 0; j < s.size(); ++j) x += lambda[j] * s[j];
  return x;
}

}  // namespace

double LeastSquaresSize(const AllocationModel& model) {
  const std::array<double, 3>& w = model.saturation_weights();
  return std::max({w[0], w[1], w[2]});
}

Eigen::Vector3d LeastSquaresMetric(const AllocationModel& model) {
  // F_a: the axis' extent were every unit free to push its full rating any way (a tunnel along its
  // axis): the same for every combination of a pieced layout's pieces (the column pair's norm does
  // not change with a piece's mount), so one metric serves the whole set.
  const RowMatrix& A = model.A();
  const std::array<double, 3>& w = model.saturation_weights();
  Eigen::Vector3d m;
  for (int a = 0; a < 3; ++a) {
    double extent = 0.0;
    for (int i = 0; i < model.thrusters(); ++i) {
      if (model.fixed_axis(i)) {
        extent += std::max(model.max_thrust(i), model.max_reverse_thrust(i)) * std::fabs(A(a, 2 * i));
      } else {
        extent += model.max_thrust(i) * std::hypot(A(a, 2 * i), A(a, 2 * i + 1));
      }
    }
    m(a) = w[static_cast<size_t>(a)] / (extent > 0.0 && std::isfinite(extent) ? extent : 1.0);
  }
  return m;
}

NearestForce NearestAttainable(const AllocationModel& model, const Eigen::Vector3d& tau) {
  const Eigen::Vector3d m = LeastSquaresMetric(model);
  const Eigen::Vector3d y = m.cwiseProduct(tau);
  const double size = LeastSquaresSize(model);
  // The vertex of Q = M A - y minimising x . u: the attainable set's support point along -M x.
  const auto vertex = [&](const Eigen::Vector3d& x) -> Eigen::Vector3d {
    return m.cwiseProduct(model.SupportPoint(-m.cwiseProduct(x))) - y;
  };
  std::vector<Eigen::Vector3d> corral{vertex(-y)};  // the vertex furthest towards tau
  std::vector<double> lambda{1.0};
  Eigen::Vector3d x = corral[0];
  NearestForce out;
  bool settled = false;
  for (; out.iterations < kMaxIterations; ++out.iterations) {
    const Eigen::Vector3d v = vertex(x);
    const double gap = x.dot(x) - x.dot(v);
    if (gap <= kWolfeGap * x.norm() * size || x.norm() <= kAttainedNorm * size) {
      settled = true;
      break;
    }
    bool repeated = false;
    for (const Eigen::Vector3d& s : corral) repeated = repeated || (s - v).norm() <= 1e-15 * size;
    if (repeated) {
      // The best vertex is already in the corral: x cannot improve but by round-off.
      settled = gap <= kWolfeStallGap * x.norm() * size;
      break;
    }
    corral.push_back(v);
    lambda.push_back(0.0);
    // Minor cycles: move to the corral's affine minimum, or as far towards it as the convex weights
    // allow, dropping the points whose weight reaches zero (at most one per cycle is needed).
    for (size_t minor = 0; minor <= 4 && !corral.empty(); ++minor) {
      const std::vector<double> alpha = AffineMinimum(corral);
      bool inside = true;
      for (double a : alpha) inside = inside && a > kWeightFloor;
      if (inside) {
        lambda = alpha;
        break;
      }
      double theta = 1.0;
      for (size_t j = 0; j < alpha.size(); ++j) {
        if (alpha[j] <= kWeightFloor && lambda[j] - alpha[j] > 0.0) theta = std::min(theta, lambda[j] / (lambda[j] - alpha[j]));
      }
      std::vector<Eigen::Vector3d> kept;
      std::vector<double> weights;
      double sum = 0.0;
      for (size_t j = 0; j < alpha.size(); ++j) {
        const double l = theta * alpha[j] + (1.0 - theta) * lambda[j];
        if (l > kWeightFloor) {
          kept.push_back(corral[j]);
          weights.push_back(l);
          sum += l;
        }
      }
      if (kept.empty()) break;
      for (double& l : weights) l /= sum;
      corral = std::move(kept);
      lambda = std::move(weights);
    }
    x = Combination(corral, lambda);
  }
  if (!settled) {
    throw std::runtime_error("least-squares saturation: the nearest attainable force to " + TauText(tau) +
                             " did not settle in " + std::to_string(out.iterations) + " steps");
  }
  out.target = (x + y).cwiseQuotient(m);
  out.excess = LeastSquaresExcess(model, tau, out.target);
  return out;
}

double LeastSquaresExcess(const AllocationModel& model, const Eigen::Vector3d& tau, const Eigen::Vector3d& target) {
  const Eigen::Vector3d m = LeastSquaresMetric(model);
  const Eigen::Vector3d miss = m.cwiseProduct(tau - target);
  const double d = miss.norm();
  if (!(d > 0.0)) return 0.0;
  const Eigen::Vector3d g = miss / d;
  // delta: how far the set extends beyond the plane through target normal to g (scaled units).
  const Eigen::Vector3d mg = m.cwiseProduct(g);
  const double delta = mg.dot(model.SupportPoint(mg)) - mg.dot(target);
  return std::min(std::max(delta, 0.0), d) / LeastSquaresSize(model);
}

}  // namespace thrustlut
