// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "precomp.hpp"
#include "linear_system.hpp"
#include "dense_products.hpp"

#include <Eigen/Dense>

namespace cv {
namespace microdistort {
namespace detail {

namespace {

// A radial column whose largest entry is below this fraction of the largest radial entry is
// rounding (1e-13: three digits above double precision, far below any signal).
const double kNegligibleColumn = 1e-13;

} // namespace

Eigen::VectorXd LinearSystem::residual(const Eigen::VectorXd& beta) const
{
    Eigen::VectorXd r = t;
    if (beta.size() > 0)
        subtractDesignTimes(beta, r);
    return r;
}

Eigen::MatrixXd LinearSystem::designTransposeTimes(const Eigen::Ref<const Eigen::MatrixXd>& X) const
{
    const int n = numNodes(), S = M + q;
    CV_CheckEQ((int)X.rows(), 2 * n, "LinearSystem: X must have one row per data row");
    Eigen::MatrixXd out(M + 2 * kr + q, X.cols());
    const auto top = X.topRows(n), bottom = X.bottomRows(n);
    if (S > 0)
    {
        const Eigen::MatrixXd XS = product(Sx, top, true) + product(Sy, bottom, true);
        out.topRows(M) = XS.topRows(M);
        out.bottomRows(q) = XS.bottomRows(q);
    }
    if (kr > 0)
    {
        out.middleRows(M, kr) = product(A, top, true);
        out.middleRows(M + kr, kr) = product(A, bottom, true);
    }
    return out;
}

void LinearSystem::subtractDesignTimes(const Eigen::MatrixXd& Y, Eigen::Ref<Eigen::MatrixXd> X) const
{
    const int n = numNodes(), S = M + q;
    CV_CheckEQ((int)Y.rows(), M + 2 * kr + q, "LinearSystem: Y must have one row per linear parameter");
    CV_CheckEQ((int)X.rows(), 2 * n, "LinearSystem: X must have one row per data row");
    auto top = X.topRows(n), bottom = X.bottomRows(n);
    if (S > 0)
    {
        Eigen::MatrixXd YS(S, Y.cols());
        YS.topRows(M) = Y.topRows(M);
        YS.bottomRows(q) = Y.bottomRows(q);
        top -= product(Sx, YS);
        bottom -= product(Sy, YS);
    }
    if (kr > 0)
    {
        top -= product(A, Y.middleRows(M, kr));
        bottom -= product(A, Y.middleRows(M + kr, kr));
    }
}

void LinearSystem::designRow(int r, double* out) const
{
    const int n = numNodes();
    CV_CheckGE(r, 0, "LinearSystem: row out of range");
    CV_CheckLT(r, 2 * n, "LinearSystem: row out of range");
    const bool y = r >= n;
    const int i = y ? r - n : r;
    const auto& Sc = y ? Sy : Sx;
    for (int c = 0; c < M; c++)
        out[c] = Sc(i, c);
    for (int c = 0; c < kr; c++)
    {
        out[M + c] = y ? 0.0 : A(i, c);
        out[M + kr + c] = y ? A(i, c) : 0.0;
    }
    for (int c = 0; c < q; c++)
        out[M + 2 * kr + c] = Sc(i, M + c);
}

void LinearSystem::clearVanishingRadialColumns()
{
    // A control radius's basis function can vanish on every node (the linear kernel's is zero
    // inside its radius, and the outermost radius has no node beyond it): its column is then
    // rounding, which the solve's equilibration would scale up to the others' size and fit as a
    // weight of 1e10. Exactly zero, it is a direction the data leave undetermined.
    std::vector<double> colMax(M);
    for (int c = 0; c < M; c++)
        colMax[c] = std::max(Sx.col(c).lpNorm<Eigen::Infinity>(), Sy.col(c).lpNorm<Eigen::Infinity>());
    const double radialMax = M > 0 ? *std::max_element(colMax.begin(), colMax.end()) : 0.0;
    for (int c = 0; c < M; c++)
        if (colMax[c] <= kNegligibleColumn * radialMax)
        {
            Sx.col(c).setZero();
            Sy.col(c).setZero();
        }
}

void LinearSystem::applyRadialBasis(const Eigen::MatrixXd& T)
{
    if (T.size() == 0)
        return;
    Sx.leftCols(M) = Sx.leftCols(M) * T;
    Sy.leftCols(M) = Sy.leftCols(M) * T;
}

// The radial columns psi_j share their low-order part (the quintic's is -20 rho_j^2 rho^3 - 2 rho^5
// below every radius), so they are nearly collinear: 8 quintic radii on a grid target have a
// condition number of 2.5e7, 6e14 in the normal matrix, whose weakest directions are then rounding
// (measured, quintic fits of OpenCV's 13 chessboard views: leave-one-view-out 0.2427 px, 0.2408 px
// with this). Combinations of them that are orthonormal on the start's nodes (from a QR of the
// equilibrated columns, which does not square the condition) span the same profiles; the model
// keeps the psi_j.
Eigen::MatrixXd LinearSystem::orthonormalRadialBasis() const
{
    const int n = numNodes();
    if (M < 2)
        return Eigen::MatrixXd();
    Eigen::MatrixXd B(2 * n, M);
    B.topRows(n) = Sx.leftCols(M);
    B.bottomRows(n) = Sy.leftCols(M);
    const Eigen::VectorXd norms = B.colwise().norm().transpose();
    // A column that vanishes on every node (clearVanishingRadialColumns()) stays an undetermined
    // direction of its own.
    if (!(norms.minCoeff() > 0))
        return Eigen::MatrixXd();
    const Eigen::MatrixXd Bs = B * norms.cwiseInverse().asDiagonal();
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(Bs);
    const Eigen::MatrixXd U = qr.matrixQR().topRows(M).triangularView<Eigen::Upper>();
    if (!(U.diagonal().cwiseAbs().minCoeff() > 1e-14 * U.diagonal().cwiseAbs().maxCoeff()))
        return Eigen::MatrixXd();
    const Eigen::MatrixXd Uinv = U.triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(M, M));
    return norms.cwiseInverse().asDiagonal() * Uinv;
}

void LinearSystem::formNormalEquations()
{
    const int P = M + 2 * kr + q, S = M + q;
    N.setZero(P, P);
    g.setZero(P);
    if (P == 0)   // a pure homography: nothing linear to solve (and no empty products for BLAS)
        return;

    g = designTransposeTimes(t);
    // Reduced layout: [radial (M) | lattice x (kr) | lattice y (kr) | tail (q)].
    const auto col = [this](int c) { return c < M ? c : c + 2 * kr; };   // S column -> reduced index
    if (S > 0)
    {
        const Eigen::MatrixXd NSS = product(Sx, Sx, true) + product(Sy, Sy, true);
        for (int a = 0; a < S; a++)
            for (int b = 0; b < S; b++)
                N(col(a), col(b)) = NSS(a, b);
    }
    if (kr > 0)
    {
        auto G = N.block(M, M, kr, kr);   // A^T A, formed in place
        gramLowerUpdate(A, G);
        G.triangularView<Eigen::StrictlyUpper>() = G.transpose();
        N.block(M + kr, M + kr, kr, kr) = G;
        if (S > 0)
        {
            const Eigen::MatrixXd NSX = product(Sx, A, true), NSY = product(Sy, A, true);
            for (int a = 0; a < S; a++)
            {
                N.row(col(a)).segment(M, kr) = NSX.row(a);
                N.row(col(a)).segment(M + kr, kr) = NSY.row(a);
                N.col(col(a)).segment(M, kr) = NSX.row(a).transpose();
                N.col(col(a)).segment(M + kr, kr) = NSY.row(a).transpose();
            }
        }
    }
}

}}} // namespace cv::microdistort::detail
