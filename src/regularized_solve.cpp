// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "precomp.hpp"
#include "regularized_solve.hpp"
#include "dense_products.hpp"

#include <Eigen/Eigenvalues>

namespace cv {
namespace microdistort {
namespace detail {

namespace {

// Smallest accepted pivot ratio of the equilibrated normal matrix. Below it the Cholesky solution
// carries relative errors of eps / rcond > 1e-4 in the weak directions: not worth trusting.
const double kMinRcond = 1e-12;

// Relative rank threshold of the fallback: pivots of the factored matrix below kRankTol times the
// largest are treated as zero (their directions get no component: minimum-norm solution).
const double kRankTol = 1e-12;

void checkSystem(Eigen::Index n, Eigen::Index rhsRows, Eigen::Index rhsCols, Eigen::Index expectedRows,
                 double lambda, const Eigen::MatrixXd& R)
{
    CV_CheckGT((int)n, 0, "regularized solve: the system has no unknowns");
    CV_CheckEQ((int)rhsRows, (int)expectedRows, "regularized solve: right-hand side rows do not match the system");
    CV_CheckGT((int)rhsCols, 0, "regularized solve: empty right-hand side");
    CV_Check(lambda, lambda >= 0 && std::isfinite(lambda), "regularized solve: lambda must be finite and >= 0");
    if (R.size() != 0)
    {
        CV_CheckEQ((int)R.rows(), (int)n, "regularized solve: R must be n x n (n = number of unknowns)");
        CV_CheckEQ((int)R.cols(), (int)n, "regularized solve: R must be n x n (n = number of unknowns)");
    }
}

/** N + lambda R, R empty meaning the identity. */
Eigen::MatrixXd addRegularization(const Eigen::MatrixXd& N, double lambda, const Eigen::MatrixXd& R)
{
    Eigen::MatrixXd M = N;
    if (lambda > 0)
    {
        if (R.size() == 0)
            M.diagonal().array() += lambda;
        else
            M += lambda * R;
    }
    return M;
}

/** The scales 1 / sqrt(M_ii) (1 where M_ii <= 0), with M scaled by them on both sides. */
Eigen::VectorXd equilibrate(Eigen::MatrixXd& M)
{
    const Eigen::Index n = M.rows();
    Eigen::VectorXd s(n);
    for (Eigen::Index i = 0; i < n; i++)
        s(i) = M(i, i) > 0 ? 1.0 / std::sqrt(M(i, i)) : 1.0;
    M.array().colwise() *= s.array();
    M.array().rowwise() *= s.transpose().array();
    return s;
}

/** LDLT of the Jacobi-equilibrated matrix (unit diagonal, which makes the pivot ratio independent
    of the column units), factored in the caller's matrix: a normal matrix is most of the memory a
    solve touches, and a fit solves hundreds of them. */
class EquilibratedLdlt
{
public:
    /** Factors M, which it overwrites and which must outlive this object. */
    explicit EquilibratedLdlt(Eigen::MatrixXd& M) : s_(equilibrate(M)), ldlt_(M) {}

    /** Whether M was positive definite with a pivot ratio of at least kMinRcond; sets info. */
    bool usable(LinearSolveInfo& info) const
    {
        info.rcond = 0;
        if (!ldlt_.succeeded())
            return false;
        const Eigen::VectorXd D = ldlt_.pivots();
        const double dmax = D.cwiseAbs().maxCoeff();
        const double dmin = D.minCoeff();  // signed: a negative pivot means M is indefinite
        if (!(dmax > 0) || !(dmin > 0))
            return false;
        info.rcond = dmin / dmax;
        if (info.rcond < kMinRcond)
            return false;
        info.rank = (int)s_.size();
        info.usedFallback = false;
        return true;
    }

    Eigen::MatrixXd solve(const Eigen::MatrixXd& rhs) const
    {
        Eigen::MatrixXd x = s_.asDiagonal() * rhs;
        ldlt_.solveInPlace(x);
        return s_.asDiagonal() * x;
    }

private:
    Eigen::VectorXd s_;
    PivotedLdlt ldlt_;
};

/** Minimum-norm least-squares solution of M x = rhs by a complete orthogonal decomposition. It
    works on the unscaled M so that "minimum norm" refers to the caller's variables. */
Eigen::MatrixXd solveMinimumNorm(const Eigen::MatrixXd& M, const Eigen::MatrixXd& rhs, LinearSolveInfo& info)
{
    const Eigen::MatrixXd x = solveMinimumNormLeastSquares(M, rhs, kRankTol, info.rank);
    info.usedFallback = true;
    return x;
}

/** x solving (N + lambda R) x = rhs by the equilibrated LDLT; false (info set by usable()) when the
    rank-revealing fallback is needed instead. */
bool solveByLdlt(const Eigen::MatrixXd& N, const Eigen::MatrixXd& rhs, double lambda, const Eigen::MatrixXd& R,
                 LinearSolveInfo& info, Eigen::MatrixXd& x)
{
    Eigen::MatrixXd M = addRegularization(N, lambda, R);
    const EquilibratedLdlt ldlt(M);
    if (!ldlt.usable(info))
        return false;
    x = ldlt.solve(rhs);
    return x.allFinite();
}

} // namespace

Eigen::MatrixXd solveNormalRegularized(const Eigen::MatrixXd& N, const Eigen::MatrixXd& rhs, double lambda,
                                       const Eigen::MatrixXd& R, LinearSolveInfo* info)
{
    CV_CheckEQ((int)N.rows(), (int)N.cols(), "solveNormalRegularized: the normal matrix must be square");
    checkSystem(N.cols(), rhs.rows(), rhs.cols(), N.rows(), lambda, R);

    LinearSolveInfo localInfo;
    LinearSolveInfo& inf = info ? *info : localInfo;
    Eigen::MatrixXd x;
    if (solveByLdlt(N, rhs, lambda, R, inf, x))
        return x;
    return solveMinimumNorm(addRegularization(N, lambda, R), rhs, inf);
}

bool solvesWithoutFallback(const Eigen::MatrixXd& N, const Eigen::MatrixXd& rhs, double lambda,
                           const Eigen::MatrixXd& R)
{
    CV_CheckEQ((int)N.rows(), (int)N.cols(), "solvesWithoutFallback: the normal matrix must be square");
    checkSystem(N.cols(), rhs.rows(), rhs.cols(), N.rows(), lambda, R);
    LinearSolveInfo info;
    Eigen::MatrixXd x;
    return solveByLdlt(N, rhs, lambda, R, info, x);
}

Eigen::MatrixXd solveNormalTruncated(const Eigen::MatrixXd& N, const Eigen::MatrixXd& rhs, double lambda,
                                     const Eigen::MatrixXd& R, double minRcond)
{
    LinearSolveInfo info;
    const Eigen::MatrixXd x = solveNormalRegularized(N, rhs, lambda, R, &info);
    if (!info.usedFallback && info.rcond >= minRcond)
        return x;
    Eigen::MatrixXd M = addRegularization(N, lambda, R);
    const Eigen::VectorXd s = equilibrate(M);
    int rank = 0;
    return s.asDiagonal() * solveMinimumNormLeastSquares(M, s.asDiagonal() * rhs, minRcond, rank);
}

}}} // namespace cv::microdistort::detail
