// The saturation factor by one LP (saturation.hpp) against the exact bisection, on every committed
// limited layout, both policies, in the layout's units and scaled, and on thin sectors.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "thrustlut/allocation_model.hpp"
#include "thrustlut/layout.hpp"
#include "thrustlut/qp.hpp"
#include "thrustlut/saturation.hpp"
#include "thrustlut/table_check.hpp"

namespace thrustlut {
namespace {

// Two factors agree when they are this close (the check's maximality margin: each is proved
// maximal to it).
constexpr double kFactorAgreement = kMaximalityMargin;
constexpr int kDemands = 120;

Layout Committed(const std::string& name) { return LoadLayout(std::string(THRUSTLUT_LAYOUTS_DIR) + "/" + name + ".yaml"); }

// Demands beyond and within capacity: random directions, magnitudes up to 4x the largest
// single-axis capacity (fixed seed).
std::vector<Eigen::Vector3d> Demands(const AllocationModel& model, unsigned seed) {
  Eigen::Vector3d reach;
  for (int a = 0; a < 3; ++a) {
    Eigen::Vector3d e = Eigen::Vector3d::Zero();
    e(a) = 1e6;  // far beyond any committed layout's capacity in its own units
    reach(a) = Saturate(model, e, SaturationPolicy::kDirection).scale * 1e6;
  }
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> magnitude(0.05, 4.0);
  std::vector<Eigen::Vector3d> out;
  for (int k = 0; k < kDemands; ++k) {
    Eigen::Vector3d d(normal(rng), normal(rng), normal(rng));
    d.normalize();
    out.push_back(magnitude(rng) * d.cwiseProduct(reach));
  }
  return out;
}

Layout Scaled(Layout layout, double length, double force) {
  for (Thruster& t : layout.thrusters) {
    t.x *= length;
    t.y *= length;
    t.max_thrust *= force;
    t.idle_thrust *= force;
  }
  return layout;
}

Layout WithSwing(Layout layout, double swing_deg) {
  for (Thruster& t : layout.thrusters) t.max_swing = DegToRad(swing_deg);
  return layout;
}

// Saturate (LP) agrees with SaturateByBisection; its target is certified; a factor 1e-9 larger is
// proved unattainable. Returns the saturated count.
int ExpectAgreement(const Layout& layout, SaturationPolicy policy, const std::string& what) {
  const AllocationModel model(layout);
  FactorLp lp(model);
  int saturated = 0;
  for (const Eigen::Vector3d& tau : Demands(model, 7)) {
    const SaturationResult fast = Saturate(model, tau, policy, &lp);
    const SaturationResult exact = SaturateByBisection(model, tau, policy);
    EXPECT_EQ(fast.attainable, exact.attainable) << what << " tau " << tau.transpose();
    EXPECT_EQ(fast.at_target.outcome, qp::Outcome::kOptimal) << what << " tau " << tau.transpose();
    if (exact.attainable || fast.attainable || fast.at_target.outcome != qp::Outcome::kOptimal) continue;
    ++saturated;
    EXPECT_NEAR(fast.scale, exact.scale, kFactorAgreement) << what << " tau " << tau.transpose() << " targets "
                                                           << fast.target.transpose() << " / " << exact.target.transpose();
    EXPECT_LE(fast.lp_solves, policy == SaturationPolicy::kYawFirst ? 2 : 1);
    EXPECT_LE(fast.solves, 2 + 2 * 3) << "QPs at tau and at (0, 0, N), at most two per back-off";
    EXPECT_FALSE(fast.bisected) << what << " tau " << tau.transpose();
    // The target is what the policy says, and certified.
    const qp::Problem at(model, fast.target);
    EXPECT_TRUE(qp::Certify(at, fast.at_target.c, fast.at_target.active).ok) << what;
    // Maximal: 1e-9 more is unattainable.
    const bool yaw_kept = policy == SaturationPolicy::kYawFirst && fast.target(2) == tau(2) && tau(2) != 0.0;
    const Eigen::Vector3d fixed = yaw_kept ? Eigen::Vector3d(0.0, 0.0, tau(2)) : Eigen::Vector3d::Zero();
    const Eigen::Vector3d shrunk = tau - fixed;
    EXPECT_LT((fixed + fast.scale * shrunk - fast.target).lpNorm<Eigen::Infinity>(), 1e-12 * tau.norm());
    EXPECT_EQ(qp::SolveDual(qp::Problem(model, fixed + (fast.scale + kMaximalityMargin) * shrunk)).outcome,
              qp::Outcome::kInfeasible)
        << what << " tau " << tau.transpose();
  }
  return saturated;
}

class SaturationLp : public ::testing::TestWithParam<const char*> {};

TEST_P(SaturationLp, OneLpFindsTheBisectionsFactorBothPolicies) {
  const Layout layout = Committed(GetParam());
  for (SaturationPolicy policy : {SaturationPolicy::kDirection, SaturationPolicy::kYawFirst}) {
    const int saturated = ExpectAgreement(layout, policy, std::string(GetParam()) + " " + ToString(policy));
    EXPECT_GT(saturated, kDemands / 3) << "the demands must reach beyond capacity";
  }
}

TEST_P(SaturationLp, TheFactorDoesNotDependOnUnits) {
  const Layout layout = Committed(GetParam());
  const Layout big = Scaled(layout, 100.0, 1e5);
  const Layout small = Scaled(layout, 1.0, 1e-3);
  const AllocationModel m(layout), mb(big), ms(small);
  const Eigen::Vector3d force_big(1e5, 1e5, 1e7), force_small(1e-3, 1e-3, 1e-3);
  for (const Eigen::Vector3d& tau : Demands(m, 11)) {
    const double f = Saturate(m, tau, SaturationPolicy::kDirection).scale;
    EXPECT_NEAR(Saturate(mb, tau.cwiseProduct(force_big), SaturationPolicy::kDirection).scale, f, kFactorAgreement);
    EXPECT_NEAR(Saturate(ms, tau.cwiseProduct(force_small), SaturationPolicy::kDirection).scale, f, kFactorAgreement);
  }
}

// Sectors of 0.1 deg (the layout minimum), 0.5 and 1 deg on every unit: nearly parallel edge rows.
TEST_P(SaturationLp, ThinSectorsSaturateAndCertify) {
  for (double swing : {0.1, 0.5, 1.0}) {
    const Layout layout = WithSwing(Committed(GetParam()), swing);
    ExpectAgreement(layout, SaturationPolicy::kDirection, std::string(GetParam()) + " swing " + std::to_string(swing));
  }
}

INSTANTIATE_TEST_SUITE_P(Committed, SaturationLp,
                         ::testing::Values("kajiwara2009-limited", "quad-azimuth-limited", "hexa-drillship-limited"),
                         [](const auto& param_info) {
                           std::string s = param_info.param;
                           for (char& c : s) c = (c == '-') ? '_' : c;
                           return s;
                         });

}  // namespace
}  // namespace thrustlut
