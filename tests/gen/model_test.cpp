// The allocation model (docs/allocation.md, paper 001 §2.1-2.2): A~, its SVD, P, V2, G and the c-space
// constraints B c <= D tau, held against the independent formulas in fixtures.hpp.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "fixtures.hpp"
#include "thrustlut/allocation_model.hpp"
#include "thrustlut/table.hpp"

namespace thrustlut {
namespace {

using test::Matrix;

// A~ and G entries are one product or a sum of two products of rounded numbers: a few ulps.
constexpr double kEntryTolerance = 1e-15;
// Identities of an SVD-based pseudoinverse and basis (A P = I, A V2 = 0, V2^T V2 = I): issue 2.
constexpr double kIdentityTolerance = 1e-12;
// docs/allocation.md#paper-layout prints the paper layout's singular values to 6 significant digits.
constexpr double kPrintedDigits = 5e-6;
constexpr double kHalfPi = 1.57079632679489661923;

class GenModel : public ::testing::TestWithParam<test::LayoutFixture> {
 protected:
  void SetUp() override { layout_ = test::ParseFixture(GetParam()); }
  Layout layout_;
};

TEST_P(GenModel, AEqualsTheFormulaColumnByColumn) {
  const AllocationModel model(layout_);
  const Matrix ref = test::ReferenceA(layout_);
  ASSERT_EQ(model.A().rows(), 3);
  ASSERT_EQ(model.A().cols(), 2 * model.thrusters());
  for (int j = 0; j < ref.cols(); ++j) {
    const double diff = (Matrix(model.A().col(j)) - ref.col(j)).lpNorm<Eigen::Infinity>();
    EXPECT_LE(diff, kEntryTolerance) << "column " << j << " (thruster " << j / 2 << ")\nA~ =\n"
                                     << model.A() << "\nformula =\n"
                                     << ref;
  }
}

TEST_P(GenModel, GIsTheSectorHalfPlanes) {
  const AllocationModel model(layout_);
  const Matrix ref = test::ReferenceG(layout_);
  EXPECT_LE((Matrix(model.G()) - ref).lpNorm<Eigen::Infinity>(), kEntryTolerance) << model.G();
  // Both rows of a thruster keep its mount direction T~ = (1, 0) strictly inside, and its two edge
  // rays (cos, +-sin theta_bar) lie on their boundaries.
  for (int i = 0; i < model.thrusters(); ++i) {
    const double theta_bar = layout_.thrusters[static_cast<size_t>(i)].max_swing;
    for (int r = 2 * i; r < 2 * i + 2; ++r) {
      EXPECT_LT(model.G()(r, 2 * i), 0.0) << "row " << r;
      const double on_edge = model.G()(r, 2 * i) * std::cos(theta_bar) +
                             model.G()(r, 2 * i + 1) * (r % 2 == 0 ? 1.0 : -1.0) * std::sin(theta_bar);
      EXPECT_NEAR(on_edge, 0.0, kEntryTolerance) << "row " << r;
    }
  }
}

TEST_P(GenModel, SingularValuesAreThoseOfAAt) {
  const AllocationModel model(layout_);
  const Matrix ref = test::ReferenceA(layout_);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(ref * ref.transpose());
  const Eigen::Vector3d expected = eig.eigenvalues().reverse().cwiseSqrt();  // descending
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(model.singular_values()(k), expected(k), kIdentityTolerance) << "sigma_" << k + 1;
  }
}

TEST_P(GenModel, PIsThePseudoinverse) {
  const AllocationModel model(layout_);
  const Matrix A = test::ReferenceA(layout_);
  const Matrix P = model.P();
  ASSERT_EQ(P.rows(), 2 * model.thrusters());
  ASSERT_EQ(P.cols(), 3);
  EXPECT_LE((A * P - Matrix::Identity(3, 3)).lpNorm<Eigen::Infinity>(), kIdentityTolerance) << "A P = I";
  const Matrix pinv = A.transpose() * (A * A.transpose()).inverse();
  EXPECT_LE((P - pinv).lpNorm<Eigen::Infinity>(), kIdentityTolerance) << "P = A^T (A A^T)^-1\nP =\n"
                                                                      << P << "\nexpected\n"
                                                                      << pinv;
  // The remaining Moore-Penrose conditions: P A P = P and P A symmetric.
  EXPECT_LE((P * A * P - P).lpNorm<Eigen::Infinity>(), kIdentityTolerance);
  EXPECT_LE((P * A - (P * A).transpose()).lpNorm<Eigen::Infinity>(), kIdentityTolerance);
}

TEST_P(GenModel, V2IsAnOrthonormalNullSpaceBasis) {
  const AllocationModel model(layout_);
  const Matrix A = test::ReferenceA(layout_);
  const Matrix V2 = model.V2();
  const int m = 2 * model.thrusters() - 3;
  ASSERT_EQ(model.null_dim(), m);
  ASSERT_EQ(V2.rows(), 2 * model.thrusters());
  ASSERT_EQ(V2.cols(), m);
  EXPECT_LE((A * V2).lpNorm<Eigen::Infinity>(), kIdentityTolerance) << "A~ V2 = 0";
  EXPECT_LE((V2.transpose() * V2 - Matrix::Identity(m, m)).lpNorm<Eigen::Infinity>(), kIdentityTolerance)
      << "V2^T V2 = I";
  // P tau is orthogonal to every V2 c, so |T~|^2 = |P tau|^2 + |c|^2 (docs/allocation.md#null-space).
  EXPECT_LE((Matrix(model.P()).transpose() * V2).lpNorm<Eigen::Infinity>(), kIdentityTolerance) << "P^T V2 = 0";
}

TEST_P(GenModel, ConstraintRowsAreGTimesTheSolutionMap) {
  const AllocationModel model(layout_);
  const Matrix G = model.G();
  int half_pi = 0;
  for (const Thruster& t : layout_.thrusters) half_pi += t.max_swing == kHalfPi ? 1 : 0;
  ASSERT_EQ(model.rows(), 2 * model.thrusters() - half_pi) << "one row per distinct half-plane";
  std::vector<int> rows_of(static_cast<size_t>(model.thrusters()), 0);
  int previous = -1;
  for (int r = 0; r < model.rows(); ++r) {
    const int g = model.g_row(r);
    ASSERT_GT(g, previous) << "rows in G order";
    previous = g;
    ASSERT_EQ(model.thruster_of_row(r), g / 2);
    ++rows_of[static_cast<size_t>(g / 2)];
    const Matrix b = G.row(g) * Matrix(model.V2());
    const Matrix d = -(G.row(g) * Matrix(model.P()));
    EXPECT_LE((Matrix(model.B().row(r)) - b).lpNorm<Eigen::Infinity>(), kEntryTolerance) << "B row " << r;
    EXPECT_LE((Matrix(model.D().row(r)) - d).lpNorm<Eigen::Infinity>(), kEntryTolerance) << "D row " << r;
  }
  for (int i = 0; i < model.thrusters(); ++i) {
    const bool full = layout_.thrusters[static_cast<size_t>(i)].max_swing == kHalfPi;
    EXPECT_EQ(rows_of[static_cast<size_t>(i)], full ? 1 : 2) << "thruster " << i;
  }
}

TEST_P(GenModel, ThrustIsPTauPlusV2C) {
  const AllocationModel model(layout_);
  const Eigen::Vector3d tau(0.3, -0.7, 0.2);
  Eigen::VectorXd c(model.null_dim());
  for (int k = 0; k < c.size(); ++k) c(k) = 0.1 * (k + 1) * (k % 2 == 0 ? 1 : -1);
  const Eigen::VectorXd T = model.Thrust(tau, c);
  EXPECT_LE((T - (Matrix(model.P()) * tau + Matrix(model.V2()) * c)).lpNorm<Eigen::Infinity>(), kEntryTolerance);
  // Every c reproduces tau exactly (A~ V2 = 0).
  EXPECT_LE((test::ReferenceA(layout_) * T - tau).lpNorm<Eigen::Infinity>(), kIdentityTolerance);
}

TEST_P(GenModel, StoredPAndV2AreKeptAsGiven) {
  const AllocationModel fresh(layout_);
  // A basis rotated inside the null space is as valid as the SVD's (docs/allocation.md#facts, fact 3): a model
  // built from stored matrices must use them, not recompute them.
  RowMatrix V2 = fresh.V2();
  V2.col(0).swap(V2.col(1));
  V2.col(0) *= -1.0;
  const AllocationModel stored(layout_, fresh.P(), V2);
  EXPECT_EQ(Matrix(stored.V2()), Matrix(V2));
  EXPECT_EQ(Matrix(stored.P()), Matrix(fresh.P()));
  EXPECT_EQ(Matrix(stored.A()), Matrix(fresh.A()));
  const RowMatrix wrong = RowMatrix::Zero(2 * fresh.thrusters(), fresh.null_dim() + 1);
  EXPECT_THROW(AllocationModel(layout_, fresh.P(), wrong), InputError);
}

INSTANTIATE_TEST_SUITE_P(Layouts, GenModel, ::testing::Values(test::kPaper, test::kQuad),
                         [](const auto& p) { return std::string(p.param.name); });

TEST(GenModelPaper, SingularValuesAsInTheSpec) {
  const AllocationModel model(test::ParseFixture(test::kPaper));
  EXPECT_NEAR(model.singular_values()(0), 1.93185, kPrintedDigits);
  EXPECT_NEAR(model.singular_values()(1), 1.73205, kPrintedDigits);
  EXPECT_NEAR(model.singular_values()(2), 1.50597, kPrintedDigits);
}

TEST(GenModelPaper, TheNinetyDegreeThrusterHasOneConstraintRow) {
  const Layout layout = test::ParseFixture(test::kPaper);
  ASSERT_EQ(layout.thrusters[2].name, "bow");
  ASSERT_EQ(layout.thrusters[2].max_swing, kHalfPi) << "90 deg must convert to pi/2 exactly";
  const AllocationModel model(layout);
  ASSERT_EQ(model.rows(), 5);
  EXPECT_EQ(model.g_row(4), 4);
  EXPECT_EQ(model.thruster_of_row(4), 2);
  // The two G rows of the bow thruster coincide: -T~x <= 0.
  EXPECT_EQ(model.G()(4, 4), -1.0);
  EXPECT_EQ(model.G()(4, 5), 0.0);
  EXPECT_EQ(model.G()(5, 4), -1.0);
  EXPECT_EQ(model.G()(5, 5), 0.0);
}

TEST(GenModelPaper, CommittedLayoutFileIsTheSpecTable) {
  const Layout file = LoadLayout(std::string(THRUSTLUT_SOURCE_DIR) + "/tables/layouts/kajiwara2009.yaml");
  const Layout spec = test::ParseFixture(test::kPaper);
  ASSERT_EQ(file.thrusters.size(), 3u);
  EXPECT_EQ(file.name, "kajiwara2009");
  EXPECT_EQ(LayoutSha256(file), LayoutSha256(spec)) << "same thrusters, same hash";
  // docs/allocation.md#paper-layout: (-sqrt3/2, +-0.5), delta0 = +-2pi/3, theta_bar = pi/3; (1, 0), 0, pi/2; k = 10.
  EXPECT_DOUBLE_EQ(file.thrusters[0].x, -std::sqrt(3.0) / 2.0);
  EXPECT_DOUBLE_EQ(file.thrusters[0].mount_angle, 2.0 * test::kPi / 3.0);
  EXPECT_DOUBLE_EQ(file.thrusters[1].mount_angle, -2.0 * test::kPi / 3.0);
  EXPECT_DOUBLE_EQ(file.thrusters[0].max_swing, test::kPi / 3.0);
  EXPECT_EQ(file.thrusters[2].max_swing, test::kPi / 2.0);
  for (const Thruster& t : file.thrusters) EXPECT_EQ(t.thrust_coefficient, 10.0);
  for (const GridAxis* a : {&file.grid.X, &file.grid.Y, &file.grid.N}) {
    EXPECT_EQ(a->points, 33);
    EXPECT_EQ(a->min, -1.0);
    EXPECT_EQ(a->max, 1.0);
  }
}

// Singular values as the rank message prints them (6 significant digits).
std::string Printed(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

TEST(GenModelRank, AllThrustersAtOnePointThrowsNamingTheSingularValues) {
  const Layout layout = ParseLayout(test::kOnePointYaml, "/some/folder/one-point.yaml");  // no rank check here
  const Matrix A = test::ReferenceA(layout);
  Eigen::JacobiSVD<Matrix> svd(A);
  try {
    const AllocationModel model(layout);
    FAIL() << "rank-2 layout accepted, singular values " << model.singular_values().transpose();
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("one-point.yaml"), std::string::npos) << what;
    EXPECT_NE(what.find("rank < 3"), std::string::npos) << what;
    EXPECT_NE(what.find("singular values"), std::string::npos) << what;
    EXPECT_NE(what.find(Printed(svd.singularValues()(0))), std::string::npos) << what;
    EXPECT_NE(what.find(Printed(svd.singularValues()(1))), std::string::npos) << what;
  }
}

TEST(GenModelRank, TwoThrustersAtOnePointThrow) {
  const Layout layout = ParseLayout(R"(name: pair
thrusters:
  - {name: a, x: 1.0, y: 0.0, mount_angle_deg: 0, max_swing_deg: 60, thrust_coefficient: 1}
  - {name: b, x: 1.0, y: 0.0, mount_angle_deg: 90, max_swing_deg: 60, thrust_coefficient: 1}
)",
                                    "pair.yaml");
  EXPECT_THROW(AllocationModel{layout}, InputError);
}

}  // namespace
}  // namespace thrustlut
