// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "test_precomp.hpp"
#include "../src/dense_products.hpp"

#include <Eigen/Cholesky>
#include <Eigen/QR>

namespace opencv_test { namespace {

using namespace cv::microdistort::detail;

//! rows x cols uniform in [-1, 1) from rng (column-major, as Eigen stores it).
Eigen::MatrixXd uniformMatrix(RNG& rng, int rows, int cols)
{
    Mat m(cols, rows, CV_64F);   // row-major cols x rows = column-major rows x cols
    rng.fill(m, RNG::UNIFORM, -1.0, 1.0);
    return Eigen::Map<const Eigen::MatrixXd>(m.ptr<double>(), rows, cols);
}

double maxAbs(const Eigen::MatrixXd& m) { return m.cwiseAbs().maxCoeff(); }

// Sizes beyond Eigen's cache blocking, on blocks whose leading dimension is not their height; run
// with the dispatched kernels and with the baseline (cv::setUseOptimized(false)).
class Microdistort_DenseProducts : public ::testing::TestWithParam<bool>
{
protected:
    void SetUp() override
    {
        optimized_ = cv::useOptimized();
        cv::setUseOptimized(GetParam());
    }
    void TearDown() override { cv::setUseOptimized(optimized_); }

private:
    bool optimized_ = true;
};

TEST_P(Microdistort_DenseProducts, gram_update_fills_the_lower_triangle_only)
{
    RNG rng(0x6a7);
    const Eigen::MatrixXd big = uniformMatrix(rng, 700, 320);
    const auto A = big.block(5, 3, 650, 301);
    Eigen::MatrixXd Cbig = uniformMatrix(rng, 310, 310);
    const Eigen::MatrixXd before = Cbig;
    gramLowerUpdate(A, Cbig.block(4, 2, 301, 301));

    const Eigen::MatrixXd expected = before.block(4, 2, 301, 301) + A.transpose() * A;
    const Eigen::MatrixXd got = Cbig.block(4, 2, 301, 301);
    EXPECT_LE(maxAbs(got.triangularView<Eigen::Lower>().toDenseMatrix() -
                     expected.triangularView<Eigen::Lower>().toDenseMatrix()), 1e-12 * maxAbs(expected));
    // The strict upper triangle and everything outside the block are as they were.
    Eigen::MatrixXd untouched = Cbig;
    untouched.block(4, 2, 301, 301).triangularView<Eigen::Lower>() =
        before.block(4, 2, 301, 301).triangularView<Eigen::Lower>();
    EXPECT_EQ(0.0, maxAbs(untouched - before));
}

TEST_P(Microdistort_DenseProducts, gram_is_the_symmetric_product_of_a_block)
{
    RNG rng(0x3c1);
    const Eigen::MatrixXd big = uniformMatrix(rng, 520, 280);
    const auto A = big.block(9, 4, 501, 263);
    const Eigen::MatrixXd expected = A.transpose() * A;
    const Eigen::MatrixXd got = gram(A);
    ASSERT_EQ(263, (int)got.rows());
    ASSERT_EQ(263, (int)got.cols());
    EXPECT_LE(maxAbs(got - expected), 1e-12 * maxAbs(expected));
    EXPECT_EQ(0.0, maxAbs(got - got.transpose()));   // mirrored exactly, not computed twice
    const Eigen::MatrixXd none = gram(A.leftCols(0));   // no columns: an empty matrix
    EXPECT_EQ(0, (int)none.rows());
    EXPECT_EQ(0, (int)none.cols());
}

TEST_P(Microdistort_DenseProducts, products_match_the_plain_ones)
{
    RNG rng(0x9e0);
    const Eigen::MatrixXd big = uniformMatrix(rng, 430, 460);
    const auto A = big.block(1, 2, 400, 417);
    const auto B = big.block(7, 20, 417, 33);
    const auto Bt = big.block(3, 5, 400, 29);
    const Eigen::MatrixXd AB = A * B, AtB = A.transpose() * Bt;
    EXPECT_LE(maxAbs(product(A, B) - AB), 1e-12 * maxAbs(AB));
    EXPECT_LE(maxAbs(product(A, Bt, true) - AtB), 1e-12 * maxAbs(AtB));
    const Eigen::MatrixXd none = product(A.leftCols(0), B.topRows(0));   // empty inner dimension: zeros
    EXPECT_EQ(400, (int)none.rows());
    EXPECT_EQ(33, (int)none.cols());
    EXPECT_EQ(0.0, maxAbs(none));
    EXPECT_THROW(product(A, Bt), cv::Exception);   // inner dimensions differ
}

TEST_P(Microdistort_DenseProducts, cholesky_factors_solves_and_refuses_indefinite_matrices)
{
    RNG rng(0xc401);
    const int n = 300;
    const Eigen::MatrixXd B = uniformMatrix(rng, 2 * n, n);
    const Eigen::MatrixXd M = B.transpose() * B + Eigen::MatrixXd::Identity(n, n);
    Eigen::MatrixXd L = M;
    ASSERT_TRUE(choleskyInPlace(L));
    const Eigen::MatrixXd lower = L.triangularView<Eigen::Lower>();
    EXPECT_LE(maxAbs(lower * lower.transpose() - M), 1e-12 * maxAbs(M));

    const Eigen::MatrixXd rhs = uniformMatrix(rng, n, 7);
    Eigen::MatrixXd X = rhs;
    choleskySolveInPlace(L, X);
    EXPECT_LE(maxAbs(M * X - rhs), 1e-10 * maxAbs(rhs));
    EXPECT_LE(maxAbs(X - M.llt().solve(rhs)), 1e-10 * maxAbs(X));

    Eigen::MatrixXd indefinite = M;
    indefinite(n / 2, n / 2) = -1.0;
    EXPECT_FALSE(choleskyInPlace(indefinite));
    EXPECT_THROW(choleskySolveInPlace(L, X.topRows(n - 1)), cv::Exception);
}

TEST_P(Microdistort_DenseProducts, pivoted_ldlt_solves_definite_and_semidefinite_systems)
{
    RNG rng(0x1d17);
    const int n = 260;
    const Eigen::MatrixXd B = uniformMatrix(rng, n, n - 20);   // rank n - 20: semidefinite
    const Eigen::MatrixXd M = B * B.transpose() + 1e-3 * Eigen::MatrixXd::Identity(n, n);
    const Eigen::MatrixXd rhs = uniformMatrix(rng, n, 5);
    Eigen::MatrixXd F = M;
    const PivotedLdlt ldlt(F);
    ASSERT_TRUE(ldlt.succeeded());
    EXPECT_GT(ldlt.pivots().minCoeff(), 0.0);
    Eigen::MatrixXd X = rhs;
    ldlt.solveInPlace(X);
    EXPECT_LE(maxAbs(M * X - rhs), 1e-10 * maxAbs(M) * maxAbs(X));
    EXPECT_LE(maxAbs(X - M.ldlt().solve(rhs)), 1e-8 * maxAbs(X));

    Eigen::MatrixXd S = B * B.transpose();   // exactly semidefinite: Eigen's pseudo-inverse of D
    const PivotedLdlt semi(S);
    Eigen::MatrixXd Y = rhs;
    semi.solveInPlace(Y);
    EXPECT_TRUE(Y.allFinite());
    EXPECT_THROW(ldlt.solveInPlace(X.topRows(n - 1)), cv::Exception);
}

TEST_P(Microdistort_DenseProducts, minimum_norm_solution_of_a_rank_deficient_system)
{
    RNG rng(0x3a11);
    const Eigen::MatrixXd U = uniformMatrix(rng, 300, 40), V = uniformMatrix(rng, 40, 120);
    const Eigen::MatrixXd A = U * V;   // 300 x 120 of rank 40
    const Eigen::MatrixXd b = uniformMatrix(rng, 300, 3);
    int rank = -1;
    const Eigen::MatrixXd x = solveMinimumNormLeastSquares(A, b, 1e-12, rank);
    EXPECT_EQ(40, rank);
    // The pseudo-inverse's solution: least squares (A^T r = 0) and in the row space of A.
    const Eigen::MatrixXd r = b - A * x;
    EXPECT_LE(maxAbs(A.transpose() * r), 1e-9 * maxAbs(A) * maxAbs(b));
    const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(A.transpose()).householderQ() *
                              Eigen::MatrixXd::Identity(120, 40);
    EXPECT_LE(maxAbs(x - Q * (Q.transpose() * x)), 1e-9 * maxAbs(x));
}

INSTANTIATE_TEST_CASE_P(/**/, Microdistort_DenseProducts, ::testing::Values(true, false),
                        [](const ::testing::TestParamInfo<bool>& p) {
                            return std::string(p.param ? "dispatched" : "baseline");
                        });

}} // namespace
