// predict_leading_rows against the dense product it stands for, F P Fᵀ, on the motion estimator's sizes.
#include <catch2/catch.hpp>

#include <random>

#include "auv/core/covariance.hpp"
#include "auv/core/motion_fdi.hpp"

namespace {

constexpr int kRows = 6;
constexpr int kStates = auv::MotionFdi::kStates;
using Square = Eigen::Matrix<double, kStates, kStates>;
using Rows = Eigen::Matrix<double, kRows, kStates>;

Square random_covariance(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Square a;
  for (int i = 0; i < kStates; ++i)
    for (int j = 0; j < kStates; ++j) a(i, j) = n(rng);
  const Square p = a * a.transpose() + 1e-3 * Square::Identity();  // positive definite
  return 0.5 * (p + p.transpose());  // and exactly symmetric, as the filter keeps P
}

}  // namespace

TEST_CASE("predict_leading_rows equals the dense F P Fᵀ for F the identity but for its leading rows") {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const Square p0 = random_covariance(rng);
    Rows f_rows;
    for (int i = 0; i < kRows; ++i)
      for (int j = 0; j < kStates; ++j) f_rows(i, j) = n(rng);
    Square f = Square::Identity();
    f.topRows<kRows>() = f_rows;
    const Square dense = f * p0 * f.transpose();
    Square p = p0;
    auv::predict_leading_rows(p, f_rows);
    INFO("trial " << trial);
    CHECK((p - dense).cwiseAbs().maxCoeff() <= 1e-10 * dense.cwiseAbs().maxCoeff());
    CHECK(p == p.transpose());  // exactly symmetric, as the filter's Cholesky needs
    CHECK(p.bottomRightCorner<kStates - kRows, kStates - kRows>() ==
          p0.bottomRightCorner<kStates - kRows, kStates - kRows>());  // untouched: those states keep their values
  }
}
