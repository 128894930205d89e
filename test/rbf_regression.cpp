// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "rbf_regression.hpp"
#include "../src/rbf.hpp"
#include "../src/dense_products.hpp"

#include "opencv2/core.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <limits>

namespace opencv_test {

using namespace cv::microdistort::detail;

namespace {

/** Gradient (length dim) of sum_k coef(k) * monomial_k at x. */
Eigen::VectorXd tailGradient(const Eigen::VectorXd& x, int degree, const Eigen::VectorXd& coef)
{
    const int dim = (int)x.size();
    const std::vector<std::pair<int, int> > e = polyTailExponents(dim, degree);
    const double y = dim > 1 ? x(1) : 1.0;
    Eigen::VectorXd g = Eigen::VectorXd::Zero(dim);
    for (size_t k = 0; k < e.size(); k++)
    {
        const int a = e[k].first, b = e[k].second;
        if (a > 0)
            g(0) += coef((Eigen::Index)k) * a * std::pow(x(0), a - 1) * std::pow(y, b);
        if (b > 0)
            g(1) += coef((Eigen::Index)k) * b * std::pow(x(0), a) * std::pow(y, b - 1);
    }
    return g;
}

/** Mean distance from each centre to its nearest other centre (1 for a single centre). */
double meanNearestSpacing(const Eigen::MatrixXd& C)
{
    const Eigen::Index K = C.rows();
    if (K < 2)
        return 1.0;
    double sum = 0;
    for (Eigen::Index i = 0; i < K; i++)
    {
        double best = std::numeric_limits<double>::infinity();
        for (Eigen::Index j = 0; j < K; j++)
            if (j != i)
                best = std::min(best, (C.row(i) - C.row(j)).squaredNorm());
        sum += std::sqrt(best);
    }
    return sum / (double)K;
}

/** min |B x - Y|^2 + lambda x^T R x from the design itself: the library's normal-equation solve,
    then two steps of iterative refinement with residuals from B, which recover what squaring the
    condition number lost (square interpolation systems come out exact). When the normal matrix is
    too ill-conditioned for that, the minimum-norm solution of the augmented design
    [B; sqrt(lambda) R^(1/2)] (R empty = identity), which resolves singular values down to 1e-12
    instead of 1e-6 of the largest. */
Eigen::MatrixXd solveDesignRegularized(const Eigen::MatrixXd& B, const Eigen::MatrixXd& Y, double lambda,
                                       const Eigen::MatrixXd& R, LinearSolveInfo& info)
{
    const Eigen::MatrixXd N = B.transpose() * B;
    Eigen::MatrixXd x = solveNormalRegularized(N, B.transpose() * Y, lambda, R, &info);
    if (!info.usedFallback)
    {
        for (int step = 0; step < 2; step++)
        {
            Eigen::MatrixXd g = B.transpose() * (Y - B * x);
            if (lambda > 0)
                g -= lambda * (R.size() == 0 ? x : Eigen::MatrixXd(R * x));
            x += solveNormalRegularized(N, g, lambda, R);
        }
        return x;
    }
    const Eigen::Index n = B.cols();
    Eigen::MatrixXd L = Eigen::MatrixXd::Zero(0, n);
    if (lambda > 0 && R.size() == 0)
        L = Eigen::MatrixXd::Identity(n, n) * std::sqrt(lambda);
    else if (lambda > 0)
    {
        const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(R);
        L = (eig.eigenvalues().cwiseMax(0.0) * lambda).cwiseSqrt().asDiagonal() * eig.eigenvectors().transpose();
    }
    Eigen::MatrixXd aug(B.rows() + L.rows(), n), rhs = Eigen::MatrixXd::Zero(B.rows() + L.rows(), Y.cols());
    aug << B, L;
    rhs.topRows(B.rows()) = Y;
    return solveMinimumNormLeastSquares(aug, rhs, 1e-12, info.rank);
}

} // namespace

void RBFRegression::fit(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y, const Eigen::MatrixXd& C, const Options& opt)
{
    const Eigen::Index N = X.rows(), dim = X.cols();
    CV_CheckGT((int)N, 0, "RBFRegression::fit: no data");
    CV_CheckEQ((int)Y.rows(), (int)N, "RBFRegression::fit: X and Y must have the same number of rows");
    CV_CheckGT((int)Y.cols(), 0, "RBFRegression::fit: Y has no columns");
    CV_Check(opt.smoothing, opt.smoothing >= 0 && std::isfinite(opt.smoothing),
             "RBFRegression::fit: smoothing must be finite and >= 0");
    CV_CheckGE(opt.tailDegree, -1, "RBFRegression::fit: tailDegree must be >= -1 (-1 = no tail)");
    const bool atData = C.size() == 0 || (C.rows() == N && C.cols() == dim && C == X);
    const Eigen::MatrixXd centres = C.size() == 0 ? X : C;
    CV_CheckEQ((int)centres.cols(), (int)dim, "RBFRegression::fit: centres and data must have the same dimension");
    const int minDegree = rbfMinTailDegree(opt.kernel);  // also rejects an unknown kernel
    if (atData && opt.smoothing == 0)
        CV_CheckGE(opt.tailDegree, minDegree,
                   "RBFRegression::fit: interpolation with this kernel needs a polynomial tail of at least this degree");
    const int q = polyTailSize((int)dim, opt.tailDegree);
    CV_CheckGE((int)centres.rows(), q, "RBFRegression::fit: fewer centres than tail monomials");

    double eps = 0;
    if (rbfIsShaped(opt.kernel))
    {
        eps = opt.shape > 0 ? opt.shape : rbfDefaultShape(opt.kernel, meanNearestSpacing(centres));
        CV_Check(eps, std::isfinite(eps), "RBFRegression::fit: shape must be finite");
    }

    const Eigen::MatrixXd Z = SideConditionBasis(centres, opt.tailDegree).Z();
    const Eigen::Index m = Z.cols();
    Eigen::MatrixXd B(N, m + q);
    B.leftCols(m) = rbfDesign(X, centres, opt.kernel, eps) * Z;
    if (q > 0)
        B.rightCols(q) = polyTail(X, opt.tailDegree);
    Eigen::MatrixXd R;  // ridge on the RBF coefficients a only (|w| = |Z a| = |a|)
    if (q > 0 && opt.smoothing > 0)
    {
        R = Eigen::MatrixXd::Zero(m + q, m + q);
        R.topLeftCorner(m, m).setIdentity();
    }

    LinearSolveInfo info;
    const Eigen::MatrixXd sol = solveDesignRegularized(B, Y, opt.smoothing, R, info);
    opt_ = opt;
    eps_ = eps;
    C_ = centres;
    W_ = Z * sol.topRows(m);
    T_ = sol.bottomRows(q);
    info_ = info;
}

Eigen::MatrixXd RBFRegression::predict(const Eigen::MatrixXd& X) const
{
    CV_Assert(C_.rows() > 0 && "RBFRegression: call fit() first");
    CV_CheckEQ((int)X.cols(), (int)C_.cols(), "RBFRegression::predict: wrong point dimension");
    Eigen::MatrixXd F = rbfDesign(X, C_, opt_.kernel, eps_) * W_;
    if (T_.rows() > 0)
        F += polyTail(X, opt_.tailDegree) * T_;
    return F;
}

Eigen::VectorXd RBFRegression::gradient(const Eigen::VectorXd& x, int k) const
{
    CV_Assert(C_.rows() > 0 && "RBFRegression: call fit() first");
    CV_CheckEQ((int)x.size(), (int)C_.cols(), "RBFRegression::gradient: wrong point dimension");
    CV_Check(k, k >= 0 && k < (int)W_.cols(), "RBFRegression::gradient: output component out of range");
    Eigen::VectorXd g = Eigen::VectorXd::Zero(x.size());
    for (Eigen::Index j = 0; j < C_.rows(); j++)
    {
        const Eigen::VectorXd v = x - C_.row(j).transpose();
        g += (W_(j, k) * rbfPhiPrimeOverR(opt_.kernel, v.norm(), eps_)) * v;
    }
    if (T_.rows() > 0)
        g += tailGradient(x, opt_.tailDegree, T_.col(k));
    return g;
}

} // namespace opencv_test
