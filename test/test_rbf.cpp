// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "test_precomp.hpp"
#include "../src/rbf.hpp"
#include "rbf_regression.hpp"

#include <Eigen/Dense>

namespace opencv_test { namespace {

using namespace cv::microdistort;
using namespace cv::microdistort::detail;

const int kAllKernels[] = { RBF_THIN_PLATE, RBF_CUBIC, RBF_LINEAR, RBF_QUINTIC,
                            RBF_GAUSSIAN, RBF_MULTIQUADRIC, RBF_INVERSE_MULTIQUADRIC };

//! Franke's test function on [0, 1]^2 (values in about [0, 1.2]).
double franke(double x, double y)
{
    return 0.75 * std::exp(-(std::pow(9 * x - 2, 2) + std::pow(9 * y - 2, 2)) / 4)
         + 0.75 * std::exp(-std::pow(9 * x + 1, 2) / 49 - (9 * y + 1) / 10)
         + 0.5 * std::exp(-(std::pow(9 * x - 7, 2) + std::pow(9 * y - 3, 2)) / 4)
         - 0.2 * std::exp(-std::pow(9 * x - 4, 2) - std::pow(9 * y - 7, 2));
}

Eigen::MatrixXd randomPoints(RNG& rng, int n, int dim)
{
    Eigen::MatrixXd X(n, dim);
    for (int i = 0; i < n; i++)
        for (int j = 0; j < dim; j++)
            X(i, j) = rng.uniform(0.0, 1.0);
    return X;
}

//! cols x rows regular lattice over [0, 1]^2, corners included.
Eigen::MatrixXd lattice(int cols, int rows)
{
    Eigen::MatrixXd C(cols * rows, 2);
    for (int j = 0; j < rows; j++)
        for (int i = 0; i < cols; i++)
        {
            C(j * cols + i, 0) = i / (cols - 1.0);
            C(j * cols + i, 1) = j / (rows - 1.0);
        }
    return C;
}

Eigen::MatrixXd frankeValues(const Eigen::MatrixXd& X)
{
    Eigen::MatrixXd Y(X.rows(), 1);
    for (Eigen::Index i = 0; i < X.rows(); i++)
        Y(i, 0) = franke(X(i, 0), X(i, 1));
    return Y;
}

RBFRegression::Options options(int kernel, int tailDegree, double smoothing = 0)
{
    RBFRegression::Options opt;
    opt.kernel = kernel;
    opt.tailDegree = tailDegree;
    opt.smoothing = smoothing;
    return opt;
}

TEST(Microdistort_Rbf, kernel_values)
{
    const double e = std::exp(1.0);
    EXPECT_EQ(0.0, rbfPhi(RBF_THIN_PLATE, 0, 0));
    EXPECT_NEAR(e * e, rbfPhi(RBF_THIN_PLATE, e, 0), 1e-14 * e * e);
    EXPECT_NEAR(-0.25 * std::log(2.0), rbfPhi(RBF_THIN_PLATE, 0.5, 0), 1e-15);
    EXPECT_DOUBLE_EQ(8.0, rbfPhi(RBF_CUBIC, 2, 0));
    EXPECT_DOUBLE_EQ(2.0, rbfPhi(RBF_LINEAR, 2, 0));
    EXPECT_DOUBLE_EQ(32.0, rbfPhi(RBF_QUINTIC, 2, 0));
    EXPECT_DOUBLE_EQ(std::exp(-9.0), rbfPhi(RBF_GAUSSIAN, 1.5, 2));
    EXPECT_DOUBLE_EQ(std::sqrt(10.0), rbfPhi(RBF_MULTIQUADRIC, 1.5, 2));
    EXPECT_DOUBLE_EQ(1 / std::sqrt(10.0), rbfPhi(RBF_INVERSE_MULTIQUADRIC, 1.5, 2));

    EXPECT_THROW(rbfPhi(7, 1, 1), cv::Exception);
    EXPECT_THROW(rbfPhi(-1, 1, 1), cv::Exception);
    EXPECT_THROW(rbfPhiPrime(7, 1, 1), cv::Exception);
    EXPECT_THROW(rbfPhiPrimeOverR(7, 1, 1), cv::Exception);
    EXPECT_THROW(rbfMinTailDegree(7), cv::Exception);

    EXPECT_TRUE(rbfIsShaped(RBF_GAUSSIAN));
    EXPECT_TRUE(rbfIsShaped(RBF_MULTIQUADRIC));
    EXPECT_TRUE(rbfIsShaped(RBF_INVERSE_MULTIQUADRIC));
    EXPECT_FALSE(rbfIsShaped(RBF_THIN_PLATE));
    EXPECT_DOUBLE_EQ(4.0, rbfDefaultShape(RBF_GAUSSIAN, 0.25));
    EXPECT_EQ(0.0, rbfDefaultShape(RBF_CUBIC, 0.25));
    EXPECT_THROW(rbfDefaultShape(RBF_GAUSSIAN, 0), cv::Exception);
}

TEST(Microdistort_Rbf, derivatives_match_central_differences)
{
    const double eps = 1.7;
    const double radii[] = { 0.03, 0.2, 0.7, 1.0, 1.9, 3.5 };
    for (int kernel : kAllKernels)
        for (double r : radii)
        {
            SCOPED_TRACE(cv::format("kernel %d, r = %g", kernel, r));
            // h = 1e-6 r: truncation ~h^2 |phi'''| / 6 and rounding ~1e-16 |phi| / h are both
            // below 1e-8 relative for these radii.
            const double h = 1e-6 * r;
            const double fd = (rbfPhi(kernel, r + h, eps) - rbfPhi(kernel, r - h, eps)) / (2 * h);
            const double d = rbfPhiPrime(kernel, r, eps);
            const double scale = std::max(std::abs(d), std::abs(rbfPhi(kernel, r, eps)) / r);
            EXPECT_NEAR(fd, d, 1e-8 * scale);
            EXPECT_NEAR(d, r * rbfPhiPrimeOverR(kernel, r, eps), 1e-14 * scale);
        }
}

TEST(Microdistort_Rbf, derivatives_finite_at_zero)
{
    const double eps = 1.7;
    for (int kernel : kAllKernels)
    {
        SCOPED_TRACE(cv::format("kernel %d", kernel));
        EXPECT_TRUE(std::isfinite(rbfPhi(kernel, 0, eps)));
        EXPECT_TRUE(std::isfinite(rbfPhiPrime(kernel, 0, eps)));
        EXPECT_TRUE(std::isfinite(rbfPhiPrimeOverR(kernel, 0, eps)));
    }
    // Limits r -> 0 of phi'/r for the smooth kernels; 0 (see the header) for thin plate and linear.
    EXPECT_EQ(0.0, rbfPhiPrimeOverR(RBF_THIN_PLATE, 0, eps));
    EXPECT_EQ(0.0, rbfPhiPrimeOverR(RBF_CUBIC, 0, eps));
    EXPECT_EQ(0.0, rbfPhiPrimeOverR(RBF_LINEAR, 0, eps));
    EXPECT_EQ(0.0, rbfPhiPrimeOverR(RBF_QUINTIC, 0, eps));
    EXPECT_DOUBLE_EQ(-2 * eps * eps, rbfPhiPrimeOverR(RBF_GAUSSIAN, 0, eps));
    EXPECT_DOUBLE_EQ(eps * eps, rbfPhiPrimeOverR(RBF_MULTIQUADRIC, 0, eps));
    EXPECT_DOUBLE_EQ(-eps * eps, rbfPhiPrimeOverR(RBF_INVERSE_MULTIQUADRIC, 0, eps));
    EXPECT_NEAR(-2 * eps * eps, rbfPhiPrimeOverR(RBF_GAUSSIAN, 1e-9, eps), 1e-15);
    EXPECT_EQ(1.0, rbfPhiPrime(RBF_LINEAR, 0, eps));  // right derivative
    EXPECT_EQ(0.0, rbfPhiPrime(RBF_THIN_PLATE, 0, eps));
}

TEST(Microdistort_Rbf, poly_tail_layout)
{
    EXPECT_EQ(0, polyTailSize(2, -1));
    EXPECT_EQ(3, polyTailSize(1, 2));
    EXPECT_EQ(1, polyTailSize(2, 0));
    EXPECT_EQ(3, polyTailSize(2, 1));
    EXPECT_EQ(6, polyTailSize(2, 2));
    EXPECT_EQ(10, polyTailSize(2, 3));
    EXPECT_THROW(polyTailSize(3, 1), cv::Exception);

    Eigen::MatrixXd X2(1, 2);
    X2 << 2, 3;
    Eigen::RowVectorXd expected2(6);
    expected2 << 1, 2, 3, 4, 6, 9;  // 1, x, y, x^2, xy, y^2
    EXPECT_EQ(0.0, (polyTail(X2, 2) - expected2).cwiseAbs().maxCoeff());

    Eigen::MatrixXd X1(2, 1);
    X1 << 2, -1;
    Eigen::MatrixXd expected1(2, 4);
    expected1 << 1, 2, 4, 8,
                 1, -1, 1, -1;
    EXPECT_EQ(0.0, (polyTail(X1, 3) - expected1).cwiseAbs().maxCoeff());
    EXPECT_EQ(0, (int)polyTail(X2, -1).cols());
    EXPECT_THROW(polyTail(Eigen::MatrixXd::Zero(2, 3), 1), cv::Exception);
}

/** SideConditionBasis::applyQ: X Q is orthogonal (row norms kept) and its last columns are X Z. */
void checkApplyQ(RNG& rng, const Eigen::MatrixXd& C, int degree)
{
    const SideConditionBasis basis(C, degree);
    Eigen::MatrixXd X(7, C.rows());
    for (Eigen::Index i = 0; i < X.size(); i++)
        X.data()[i] = rng.uniform(-1.0, 1.0);
    Eigen::MatrixXd XQ = X;
    basis.applyQ(XQ);
    const Eigen::Index kr = basis.Z().cols();
    EXPECT_LE((XQ.rightCols(kr) - X * basis.Z()).cwiseAbs().maxCoeff(), 1e-13);
    EXPECT_LE((XQ.rowwise().norm() - X.rowwise().norm()).cwiseAbs().maxCoeff(), 1e-13);
}

TEST(Microdistort_Rbf, side_condition_nullspace)
{
    RNG rng(0x7b01);
    const Eigen::MatrixXd C = randomPoints(rng, 20, 2);
    for (int degree = 0; degree <= 2; degree++)
    {
        SCOPED_TRACE(cv::format("degree %d", degree));
        const Eigen::MatrixXd Z = SideConditionBasis(C, degree).Z();
        const int q = polyTailSize(2, degree);
        ASSERT_EQ(20, (int)Z.rows());
        ASSERT_EQ(20 - q, (int)Z.cols());
        EXPECT_LE((Z.transpose() * Z - Eigen::MatrixXd::Identity(20 - q, 20 - q)).cwiseAbs().maxCoeff(), 1e-13);
        EXPECT_LE((polyTail(C, degree).transpose() * Z).cwiseAbs().maxCoeff(), 1e-13);
        checkApplyQ(rng, C, degree);
    }
    EXPECT_EQ(0.0, (SideConditionBasis(C, -1).Z() - Eigen::MatrixXd::Identity(20, 20)).cwiseAbs().maxCoeff());

    // Collinear centres are not unisolvent for a 2-D linear tail: one condition is redundant.
    Eigen::MatrixXd L(6, 2);
    for (int i = 0; i < 6; i++)
        L.row(i) << 0.1 * i, 0.3 - 0.05 * i;
    const Eigen::MatrixXd ZL = SideConditionBasis(L, 1).Z();
    EXPECT_EQ(4, (int)ZL.cols());
    EXPECT_LE((polyTail(L, 1).transpose() * ZL).cwiseAbs().maxCoeff(), 1e-13);
    checkApplyQ(rng, L, 1);
}

typedef testing::TestWithParam<int> Microdistort_RbfKernel;

TEST_P(Microdistort_RbfKernel, exact_interpolation_at_centres)
{
    const int kernel = GetParam();
    RNG rng(0x7b02);
    const Eigen::MatrixXd X = randomPoints(rng, 40, 2);
    const Eigen::MatrixXd Y = frankeValues(X);
    const int degree = rbfMinTailDegree(kernel);

    RBFRegression rbf;
    rbf.fit(X, Y, Eigen::MatrixXd(), options(kernel, degree));
    const double err = (rbf.predict(X) - Y).cwiseAbs().maxCoeff() / Y.cwiseAbs().maxCoeff();
    EXPECT_LE(err, 1e-9) << "relative interpolation error";
    EXPECT_EQ(40, (int)rbf.weights().rows());
    EXPECT_EQ(polyTailSize(2, degree), (int)rbf.tailCoefficients().rows());
    // Side conditions, relative to the weights' magnitude (they hold by construction of w = Z a).
    if (degree >= 0)
    {
        EXPECT_LE((polyTail(X, degree).transpose() * rbf.weights()).cwiseAbs().maxCoeff(),
                  1e-12 * std::max(1.0, rbf.weights().cwiseAbs().maxCoeff()));
    }
    if (rbfIsShaped(kernel))
    {
        EXPECT_GT(rbf.shape(), 0.0);
    }
    else
    {
        EXPECT_EQ(0.0, rbf.shape());
    }

    // A tail below the kernel's order makes interpolation ill-posed: rejected.
    if (degree >= 0)
    {
        EXPECT_THROW(rbf.fit(X, Y, Eigen::MatrixXd(), options(kernel, degree - 1)), cv::Exception);
    }
}

TEST_P(Microdistort_RbfKernel, gradient_matches_finite_differences)
{
    const int kernel = GetParam();
    RNG rng(0x7b03);
    const Eigen::MatrixXd X = randomPoints(rng, 150, 2);
    Eigen::MatrixXd Y(150, 2);
    Y.col(0) = frankeValues(X);
    Y.col(1) = (3 * X.col(0)).array().sin() * X.col(1).array();
    RBFRegression rbf;
    rbf.fit(X, Y, lattice(5, 4), options(kernel, std::max(rbfMinTailDegree(kernel), 1), 1e-6));

    for (int t = 0; t < 10; t++)
    {
        Eigen::VectorXd x(2);
        x << rng.uniform(0.05, 0.95), rng.uniform(0.05, 0.95);
        for (int k = 0; k < 2; k++)
        {
            const Eigen::VectorXd g = rbf.gradient(x, k);
            for (int j = 0; j < 2; j++)
            {
                const double h = 1e-5;
                Eigen::MatrixXd xp = x.transpose(), xm = x.transpose();
                xp(0, j) += h;
                xm(0, j) -= h;
                const double fd = (rbf.predict(xp)(0, k) - rbf.predict(xm)(0, k)) / (2 * h);
                // Truncation h^2 f''' / 6 with |f'''| up to ~1e3 for these fits: ~2e-8.
                EXPECT_NEAR(fd, g(j), 1e-6 * std::max(1.0, std::abs(g(j)))) << "x = " << x.transpose() << ", output " << k;
            }
        }
    }
}

INSTANTIATE_TEST_CASE_P(/**/, Microdistort_RbfKernel, testing::ValuesIn(kAllKernels));

TEST(Microdistort_Rbf, gradient_1d_and_at_a_centre)
{
    Eigen::MatrixXd X(30, 1), Y(30, 1);
    for (int i = 0; i < 30; i++)
    {
        X(i, 0) = i / 29.0;
        Y(i, 0) = std::exp(X(i, 0)) * std::cos(4 * X(i, 0));
    }
    Eigen::MatrixXd C(6, 1);
    C << 0, 0.2, 0.4, 0.6, 0.8, 1.0;
    RBFRegression rbf;
    rbf.fit(X, Y, C, options(RBF_CUBIC, 1));
    for (double x0 : { 0.13, 0.4, 0.77 })  // 0.4 is a centre: gradient of r^3 is 0 there
    {
        Eigen::VectorXd x(1);
        x << x0;
        Eigen::MatrixXd xp(1, 1), xm(1, 1);
        xp << x0 + 1e-6;
        xm << x0 - 1e-6;
        const double fd = (rbf.predict(xp)(0, 0) - rbf.predict(xm)(0, 0)) / 2e-6;
        EXPECT_NEAR(fd, rbf.gradient(x, 0)(0), 1e-7) << "x = " << x0;
    }
}

TEST(Microdistort_Rbf, regression_1d_sine)
{
    // sin(2 pi x) on [0, 1] from 200 samples with 12 equispaced cubic centres and a linear tail:
    // a natural cubic spline with knot spacing h = 1/11. sin(2 pi x) has f'' = 0 at both ends, so
    // the natural end conditions cost nothing and the interior spline bound
    // 5/384 h^4 max|f''''| = 5/384 (1/11)^4 (2 pi)^4 = 1.39e-3 applies; least squares does better.
    RNG rng(0x7b04);
    const Eigen::MatrixXd X = randomPoints(rng, 200, 1);
    const Eigen::MatrixXd Y = (2 * CV_PI * X).array().sin().matrix();
    Eigen::MatrixXd C(12, 1);
    for (int j = 0; j < 12; j++)
        C(j, 0) = j / 11.0;
    RBFRegression rbf;
    rbf.fit(X, Y, C, options(RBF_CUBIC, 1));

    Eigen::MatrixXd T(1001, 1);
    for (int i = 0; i <= 1000; i++)
        T(i, 0) = i / 1000.0;
    const Eigen::MatrixXd err = rbf.predict(T) - (2 * CV_PI * T).array().sin().matrix();
    const double maxErr = err.cwiseAbs().maxCoeff();
    const double rmsErr = std::sqrt(err.squaredNorm() / 1001);
    // Measured (seed 0x7b04): max 1.59e-4, RMS 8.0e-5; bounds at 2x, well inside the spline bound.
    EXPECT_LE(maxErr, 3.2e-4);
    EXPECT_LE(rmsErr, 1.6e-4);
    EXPECT_FALSE(rbf.solveInfo().usedFallback);
}

TEST(Microdistort_Rbf, regression_2d_franke)
{
    // Franke's function (values in [0, 1.2]) from 400 random samples, TPS on n x n lattices + linear
    // tail, errors on a 51 x 51 grid over [0, 1]^2. Measured (seed 0x7b05):
    //   6 x 6: max 0.066, RMS 0.0174;  8 x 8: max 0.070, RMS 0.0076;  10 x 10: max 0.018, RMS 0.0016.
    // The bounds are 1.3x those and make the error shrink with the centre spacing as it must
    // (beyond 10 x 10 the 400 samples, not the centres, limit the accuracy).
    const int sizes[] = { 6, 8, 10 };
    const double maxBound[] = { 0.086, 0.091, 0.023 };
    const double rmsBound[] = { 0.0226, 0.0099, 0.0021 };
    RNG rng(0x7b05);
    const Eigen::MatrixXd X = randomPoints(rng, 400, 2);
    const Eigen::MatrixXd T = lattice(51, 51);
    for (int k = 0; k < 3; k++)
    {
        SCOPED_TRACE(cv::format("%d x %d centres", sizes[k], sizes[k]));
        RBFRegression rbf;
        rbf.fit(X, frankeValues(X), lattice(sizes[k], sizes[k]), options(RBF_THIN_PLATE, 1));
        const Eigen::MatrixXd err = rbf.predict(T) - frankeValues(T);
        EXPECT_LE(err.cwiseAbs().maxCoeff(), maxBound[k]);
        EXPECT_LE(std::sqrt(err.squaredNorm() / (double)T.rows()), rmsBound[k]);
    }
}

TEST(Microdistort_Rbf, linear_function_reproduced_exactly)
{
    // The tail is never penalised, so a linear function is fitted by the tail alone with zero RBF
    // weights, for interpolation, for regression and with smoothing.
    RNG rng(0x7b06);
    const Eigen::MatrixXd X = randomPoints(rng, 60, 2);
    const Eigen::MatrixXd Y = (2.0 + 3.0 * X.col(0).array() - 5.0 * X.col(1).array()).matrix();
    const Eigen::MatrixXd T = randomPoints(rng, 100, 2);
    const Eigen::MatrixXd YT = (2.0 + 3.0 * T.col(0).array() - 5.0 * T.col(1).array()).matrix();
    const Eigen::MatrixXd centreSets[] = { Eigen::MatrixXd(), lattice(5, 5) };
    for (const Eigen::MatrixXd& C : centreSets)
        for (double smoothing : { 0.0, 1e-3 })
        {
            SCOPED_TRACE(cv::format("%d centres, smoothing %g", (int)(C.size() ? C.rows() : X.rows()), smoothing));
            RBFRegression rbf;
            rbf.fit(X, Y, C, options(RBF_THIN_PLATE, 1, smoothing));
            EXPECT_LE((rbf.predict(T) - YT).cwiseAbs().maxCoeff(), 1e-10);
            EXPECT_LE(rbf.weights().cwiseAbs().maxCoeff(), 1e-10);
            ASSERT_EQ(3, (int)rbf.tailCoefficients().rows());
            EXPECT_NEAR(2.0, rbf.tailCoefficients()(0, 0), 1e-10);
            EXPECT_NEAR(3.0, rbf.tailCoefficients()(1, 0), 1e-10);
            EXPECT_NEAR(-5.0, rbf.tailCoefficients()(2, 0), 1e-10);
        }
}

TEST(Microdistort_Rbf, regression_side_conditions_hold)
{
    RNG rng(0x7b07);
    const Eigen::MatrixXd X = randomPoints(rng, 300, 2);
    Eigen::MatrixXd Y(300, 2);
    Y.col(0) = frankeValues(X);
    Y.col(1) = (X.col(0).array() * X.col(1).array()).exp().matrix();
    const Eigen::MatrixXd C = lattice(6, 5);
    for (int degree = 0; degree <= 2; degree++)
    {
        SCOPED_TRACE(cv::format("degree %d", degree));
        RBFRegression rbf;
        rbf.fit(X, Y, C, options(RBF_THIN_PLATE, degree, 1e-4));
        EXPECT_LE((polyTail(C, degree).transpose() * rbf.weights()).cwiseAbs().maxCoeff(), 1e-10);
    }
}

TEST(Microdistort_Rbf, ridge_shrinks_weights_monotonically)
{
    RNG rng(0x7b08);
    const Eigen::MatrixXd X = randomPoints(rng, 200, 2);
    Eigen::MatrixXd Y = frankeValues(X);
    for (Eigen::Index i = 0; i < Y.rows(); i++)
        Y(i, 0) += rng.gaussian(0.01);
    const Eigen::MatrixXd C = lattice(7, 7);
    double lastNorm = std::numeric_limits<double>::infinity(), lastResidual = 0;
    for (double smoothing : { 0.0, 1e-6, 1e-4, 1e-2, 1.0, 100.0 })
    {
        SCOPED_TRACE(cv::format("smoothing %g", smoothing));
        RBFRegression rbf;
        rbf.fit(X, Y, C, options(RBF_THIN_PLATE, 1, smoothing));
        const double wNorm = rbf.weights().norm();
        const double residual = (rbf.predict(X) - Y).norm();
        // Ridge theory: |w(lambda)| strictly decreases and the residual increases with lambda.
        EXPECT_LT(wNorm, lastNorm);
        EXPECT_GE(residual, lastResidual);
        lastNorm = wNorm;
        lastResidual = residual;
    }
}

TEST(Microdistort_Rbf, default_shape_from_spacing)
{
    RNG rng(0x7b09);
    const Eigen::MatrixXd X = randomPoints(rng, 100, 2);
    RBFRegression rbf;
    rbf.fit(X, frankeValues(X), lattice(6, 6), options(RBF_GAUSSIAN, -1, 1e-8));
    EXPECT_NEAR(5.0, rbf.shape(), 1e-12);  // nearest-neighbour spacing 1/5
    RBFRegression::Options opt = options(RBF_MULTIQUADRIC, 0, 1e-8);
    opt.shape = 2.5;
    rbf.fit(X, frankeValues(X), lattice(6, 6), opt);
    EXPECT_EQ(2.5, rbf.shape());
}

TEST(Microdistort_Rbf, vector_valued_fit_matches_componentwise)
{
    RNG rng(0x7b0a);
    const Eigen::MatrixXd X = randomPoints(rng, 120, 2);
    Eigen::MatrixXd Y(120, 2);
    Y.col(0) = frankeValues(X);
    Y.col(1) = X.col(0).array().square().matrix() - X.col(1);
    const Eigen::MatrixXd C = lattice(5, 5);
    RBFRegression both, first, second;
    both.fit(X, Y, C, options(RBF_THIN_PLATE, 1, 1e-5));
    first.fit(X, Y.col(0), C, options(RBF_THIN_PLATE, 1, 1e-5));
    second.fit(X, Y.col(1), C, options(RBF_THIN_PLATE, 1, 1e-5));
    const Eigen::MatrixXd T = randomPoints(rng, 50, 2);
    const Eigen::MatrixXd P = both.predict(T);
    EXPECT_LE((P.col(0) - first.predict(T)).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LE((P.col(1) - second.predict(T)).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Microdistort_Rbf, bad_arguments)
{
    RNG rng(0x7b0b);
    const Eigen::MatrixXd X = randomPoints(rng, 20, 2), Y = frankeValues(X);
    RBFRegression rbf;
    EXPECT_THROW(rbf.predict(X), cv::Exception);  // not fitted
    EXPECT_THROW(rbf.fit(randomPoints(rng, 20, 3), Y, Eigen::MatrixXd(), options(RBF_CUBIC, 1)), cv::Exception);
    EXPECT_THROW(rbf.fit(X, Y.topRows(19), Eigen::MatrixXd(), options(RBF_CUBIC, 1)), cv::Exception);
    EXPECT_THROW(rbf.fit(X, Y, randomPoints(rng, 5, 1), options(RBF_CUBIC, 1)), cv::Exception);
    EXPECT_THROW(rbf.fit(X, Y, Eigen::MatrixXd(), options(9, 1)), cv::Exception);
    EXPECT_THROW(rbf.fit(X, Y, Eigen::MatrixXd(), options(RBF_CUBIC, 1, -1)), cv::Exception);
    EXPECT_THROW(rbf.fit(X, Y, Eigen::MatrixXd(), options(RBF_CUBIC, -2)), cv::Exception);
    EXPECT_THROW(rbf.fit(X, Y, randomPoints(rng, 2, 2), options(RBF_CUBIC, 1)), cv::Exception);  // 2 centres < 3 monomials
    EXPECT_THROW(rbf.fit(Eigen::MatrixXd(0, 2), Eigen::MatrixXd(0, 1), Eigen::MatrixXd(), options(RBF_CUBIC, 1)), cv::Exception);
    rbf.fit(X, Y, Eigen::MatrixXd(), options(RBF_CUBIC, 1));
    EXPECT_THROW(rbf.predict(randomPoints(rng, 3, 1)), cv::Exception);
    EXPECT_THROW(rbf.gradient(Eigen::VectorXd::Zero(2), 1), cv::Exception);
    EXPECT_THROW(rbf.gradient(Eigen::VectorXd::Zero(3), 0), cv::Exception);
}

}} // namespace
