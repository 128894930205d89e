// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "test_precomp.hpp"
#include "../src/regularized_solve.hpp"

#include <Eigen/Dense>

namespace opencv_test { namespace {

using cv::microdistort::detail::LinearSolveInfo;
using cv::microdistort::detail::solveNormalRegularized;
using cv::microdistort::detail::solveNormalTruncated;
using cv::microdistort::detail::solvesWithoutFallback;

Eigen::MatrixXd randomMatrix(RNG& rng, int rows, int cols)
{
    Eigen::MatrixXd M(rows, cols);
    for (int i = 0; i < rows; i++)
        for (int j = 0; j < cols; j++)
            M(i, j) = rng.uniform(-1.0, 1.0);
    return M;
}

//! Largest absolute difference relative to the largest magnitude of `ref`.
double relErr(const Eigen::MatrixXd& x, const Eigen::MatrixXd& ref)
{
    return (x - ref).cwiseAbs().maxCoeff() / ref.cwiseAbs().maxCoeff();
}

TEST(Microdistort_RegularizedSolve, exact_on_well_posed_system)
{
    RNG rng(0x5eed01);
    const Eigen::MatrixXd A = randomMatrix(rng, 60, 9);
    const Eigen::MatrixXd xTrue = randomMatrix(rng, 9, 3);
    const Eigen::MatrixXd b = A * xTrue;

    LinearSolveInfo info;
    const Eigen::MatrixXd x = solveNormalRegularized(A.transpose() * A, A.transpose() * b, 0, Eigen::MatrixXd(), &info);
    // A random 60 x 9 matrix has cond ~ 3: the normal equations lose nothing measurable.
    EXPECT_LE(relErr(x, xTrue), 1e-12);
    EXPECT_FALSE(info.usedFallback);
    EXPECT_EQ(9, info.rank);
    EXPECT_GT(info.rcond, 1e-3);
    EXPECT_LE(info.rcond, 1.0);
}

TEST(Microdistort_RegularizedSolve, ridge_matches_closed_form)
{
    RNG rng(0x5eed02);
    const Eigen::MatrixXd A = randomMatrix(rng, 40, 7);
    const Eigen::MatrixXd b = randomMatrix(rng, 40, 2);
    const Eigen::MatrixXd G = randomMatrix(rng, 7, 7);
    const Eigen::MatrixXd R = G.transpose() * G;  // symmetric PSD
    const double lambda = 0.37;

    const Eigen::MatrixXd N = A.transpose() * A, rhs = A.transpose() * b;
    const Eigen::MatrixXd refI = (N + lambda * Eigen::MatrixXd::Identity(7, 7)).fullPivLu().solve(rhs);
    const Eigen::MatrixXd refR = (N + lambda * R).fullPivLu().solve(rhs);

    EXPECT_LE(relErr(solveNormalRegularized(N, rhs, lambda, Eigen::MatrixXd()), refI), 1e-12);
    EXPECT_LE(relErr(solveNormalRegularized(N, rhs, lambda, R), refR), 1e-12);
}

TEST(Microdistort_RegularizedSolve, rank_deficient_gives_minimum_norm)
{
    RNG rng(0x5eed03);
    Eigen::MatrixXd A = randomMatrix(rng, 30, 6);
    A.col(5) = A.col(1) - 2 * A.col(3);  // exact dependency: 1-D null space
    const Eigen::MatrixXd b = randomMatrix(rng, 30, 1);
    Eigen::VectorXd nullDir = Eigen::VectorXd::Zero(6);
    nullDir << 0, 1, 0, -2, 0, -1;
    nullDir.normalize();
    // Reference: SVD pseudo-inverse (minimum-norm least squares).
    const Eigen::MatrixXd ref = A.jacobiSvd(Eigen::ComputeThinU | Eigen::ComputeThinV).solve(b);

    LinearSolveInfo info;
    const Eigen::MatrixXd x = solveNormalRegularized(A.transpose() * A, A.transpose() * b, 0, Eigen::MatrixXd(), &info);
    EXPECT_TRUE(info.usedFallback);
    EXPECT_EQ(5, info.rank);
    EXPECT_LT(info.rcond, 1e-12);
    // From the normal matrix the error is ~eps * cond(A)^2 (cond ~ 10 here).
    EXPECT_LE(relErr(x, ref), 1e-9);
    EXPECT_LE(std::abs(nullDir.dot(x.col(0))), 1e-9 * x.norm());  // no null-space component
}

TEST(Microdistort_RegularizedSolve, downdated_system_gives_no_weight_to_a_direction_it_lost)
{
    // Columns 1 and 4 differ by 1e-6 of their size on 35 rows and by their size on the other 5;
    // without those (a held-out view) the direction x1 = -x4 is determined to about 1e-12 of the
    // others, which the plain solve still accepts and fits to the noise.
    RNG rng(0x5eed07);
    Eigen::MatrixXd A = randomMatrix(rng, 40, 5);
    A.col(4) = A.col(1) + 1e-6 * randomMatrix(rng, 40, 1);
    A.block(0, 4, 5, 1) += randomMatrix(rng, 5, 1);
    const Eigen::MatrixXd b = randomMatrix(rng, 40, 1);
    const Eigen::MatrixXd held = A.topRows(5), kept = A.bottomRows(35);
    const Eigen::MatrixXd Nf = A.transpose() * A - held.transpose() * held;
    const Eigen::MatrixXd gf = A.transpose() * b - held.transpose() * b.topRows(5);

    const Eigen::MatrixXd plain = solveNormalRegularized(Nf, gf, 0, Eigen::MatrixXd());
    ASSERT_GT(std::abs(plain(1, 0) - plain(4, 0)), 1e3) << "the case no longer shows the plain solve's weight";
    const Eigen::MatrixXd x = solveNormalTruncated(Nf, gf, 0, Eigen::MatrixXd(), 1e-9);
    // The two columns share their weight, and the kept rows are fitted as well as the least
    // squares fit them up to what the lost direction explained: one of 30 degrees of freedom of
    // noise, 1.7 % of the residual norm.
    EXPECT_LE(std::abs(x(1, 0) - x(4, 0)), 1e-3 * x.norm());
    const double best = (kept * plain - b.bottomRows(35)).norm();
    EXPECT_LE((kept * x - b.bottomRows(35)).norm(), 1.05 * best);
    // A well-posed system is solved as solveNormalRegularized() solves it.
    const Eigen::MatrixXd N = A.transpose() * A, g = A.transpose() * b;
    EXPECT_EQ(0, (solveNormalTruncated(N, g, 0, Eigen::MatrixXd(), 1e-9) -
                  solveNormalRegularized(N, g, 0, Eigen::MatrixXd())).norm());
}

TEST(Microdistort_RegularizedSolve, partial_ridge_rank_deficient_in_unpenalised_part)
{
    // Ridge on x0..x3 only; x4 and x5 are identical columns and unpenalised: the minimisers differ
    // by t (0, 0, 0, 0, 1, -1), the minimum-norm one splits x4 = x5.
    RNG rng(0x5eed04);
    Eigen::MatrixXd A = randomMatrix(rng, 25, 6);
    A.col(5) = A.col(4);
    const Eigen::MatrixXd b = randomMatrix(rng, 25, 1);
    Eigen::MatrixXd R = Eigen::MatrixXd::Zero(6, 6);
    R.topLeftCorner(4, 4).setIdentity();
    const double lambda = 0.5;

    LinearSolveInfo info;
    const Eigen::MatrixXd x = solveNormalRegularized(A.transpose() * A, A.transpose() * b, lambda, R, &info);
    EXPECT_TRUE(info.usedFallback);
    EXPECT_EQ(5, info.rank);
    EXPECT_LE(std::abs(x(4) - x(5)), 1e-10 * x.norm());
    // The reference merges the two columns into one unknown s = x4 + x5.
    Eigen::MatrixXd Am = A.leftCols(5);
    Eigen::MatrixXd Rm = R.topLeftCorner(5, 5);
    const Eigen::VectorXd xm = (Am.transpose() * Am + lambda * Rm).fullPivLu().solve(Am.transpose() * b);
    EXPECT_LE((x.topRows(4) - xm.head(4)).cwiseAbs().maxCoeff(), 1e-10 * xm.norm());
    EXPECT_NEAR(x(4) + x(5), xm(4), 1e-10 * xm.norm());
}

TEST(Microdistort_RegularizedSolve, column_scaling_avoids_fallback)
{
    // Columns in wildly different units (1e-6 .. 1e6): cond(A^T A) ~ 1e24 unscaled, but the
    // equilibrated normal matrix is as good as that of the unit-scaled problem.
    RNG rng(0x5eed05);
    const Eigen::MatrixXd A0 = randomMatrix(rng, 50, 5);
    Eigen::VectorXd scale(5);
    scale << 1e-6, 1e-3, 1, 1e3, 1e6;
    const Eigen::MatrixXd A = A0 * scale.asDiagonal();
    const Eigen::MatrixXd xTrue = scale.cwiseInverse().asDiagonal() * randomMatrix(rng, 5, 1);
    const Eigen::MatrixXd b = A * xTrue;

    LinearSolveInfo info;
    const Eigen::MatrixXd x = solveNormalRegularized(A.transpose() * A, A.transpose() * b, 0, Eigen::MatrixXd(), &info);
    EXPECT_FALSE(info.usedFallback);
    EXPECT_GT(info.rcond, 1e-3);
    for (int i = 0; i < 5; i++)  // every component to full relative precision, whatever its unit
        EXPECT_NEAR(x(i), xTrue(i), 1e-12 * std::abs(xTrue(i))) << "component " << i;
}

TEST(Microdistort_RegularizedSolve, fallback_check_agrees_with_the_solve)
{
    // Identical columns 4 and 5: singular without a ridge on them, regular with one; and a
    // well-posed system. The check must say what the solve reports, in each case.
    RNG rng(0x5eed08);
    Eigen::MatrixXd A = randomMatrix(rng, 30, 6);
    const Eigen::MatrixXd b = randomMatrix(rng, 30, 2);
    const Eigen::MatrixXd Nw = A.transpose() * A, gw = A.transpose() * b;
    A.col(5) = A.col(4);
    const Eigen::MatrixXd N = A.transpose() * A, g = A.transpose() * b;
    Eigen::MatrixXd partial = Eigen::MatrixXd::Zero(6, 6);
    partial.topLeftCorner(4, 4).setIdentity();
    struct Case { const Eigen::MatrixXd *N, *g; double lambda; Eigen::MatrixXd R; bool fallback; };
    const Case cases[] = { { &Nw, &gw, 0, Eigen::MatrixXd(), false },
                           { &N, &g, 0, Eigen::MatrixXd(), true },
                           { &N, &g, 0.5, partial, true },
                           { &N, &g, 0.5, Eigen::MatrixXd::Identity(6, 6), false } };
    for (const Case& c : cases)
    {
        LinearSolveInfo info;
        solveNormalRegularized(*c.N, *c.g, c.lambda, c.R, &info);
        ASSERT_EQ(c.fallback, info.usedFallback) << "the case no longer shows what it is for";
        EXPECT_EQ(!info.usedFallback, solvesWithoutFallback(*c.N, *c.g, c.lambda, c.R));
    }
    EXPECT_THROW(solvesWithoutFallback(N, randomMatrix(rng, 5, 1), 0, Eigen::MatrixXd()), cv::Exception);
}

TEST(Microdistort_RegularizedSolve, bad_arguments)
{
    RNG rng(0x5eed07);
    const Eigen::MatrixXd A = randomMatrix(rng, 10, 3), b = randomMatrix(rng, 10, 1);
    const Eigen::MatrixXd N = A.transpose() * A, g = A.transpose() * b;
    EXPECT_THROW(solveNormalRegularized(N, g, -1, Eigen::MatrixXd()), cv::Exception);
    EXPECT_THROW(solveNormalRegularized(N, g, std::numeric_limits<double>::quiet_NaN(), Eigen::MatrixXd()), cv::Exception);
    EXPECT_THROW(solveNormalRegularized(N, g, 1, Eigen::MatrixXd::Identity(4, 4)), cv::Exception);
    EXPECT_THROW(solveNormalRegularized(Eigen::MatrixXd(0, 0), Eigen::MatrixXd(0, 1), 0, Eigen::MatrixXd()), cv::Exception);
    EXPECT_THROW(solveNormalRegularized(randomMatrix(rng, 3, 4), randomMatrix(rng, 3, 1), 0, Eigen::MatrixXd()), cv::Exception);
    EXPECT_THROW(solveNormalRegularized(Eigen::MatrixXd::Identity(3, 3), randomMatrix(rng, 4, 1), 0, Eigen::MatrixXd()), cv::Exception);
}

}} // namespace
