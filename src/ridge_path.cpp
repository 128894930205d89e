// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "precomp.hpp"
#include "ridge_path.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

namespace cv {
namespace microdistort {
namespace detail {

namespace {

/** D = (1 - s) T + s I in factored form: forward pivots f (D = L_D diag(f) L_D^T) and backward
    pivots h, which give (D^-1)_ii = 1 / (f_i + h_i - a_i). */
class TridiagonalPencil
{
public:
    TridiagonalPencil(const Eigen::VectorXd& diag, const Eigen::VectorXd& sub, double s)
        : n_((int)diag.size()), a_(n_), b_(std::max(n_ - 1, 0)), f_(n_), h_(n_)
    {
        for (int i = 0; i < n_; i++)
            a_[i] = (1 - s) * diag[i] + s;
        for (int i = 0; i + 1 < n_; i++)
            b_[i] = (1 - s) * sub[i];
        if (n_ == 0)
            return;
        f_[0] = a_[0];
        for (int i = 1; i < n_; i++)
            f_[i] = a_[i] - b_[i - 1] * b_[i - 1] / f_[i - 1];
        h_[n_ - 1] = a_[n_ - 1];
        for (int i = n_ - 2; i >= 0; i--)
            h_[i] = a_[i] - b_[i] * b_[i] / h_[i + 1];
    }

    bool positiveDefinite() const
    {
        for (int i = 0; i < n_; i++)
            if (!(f_[i] > 0) || !(h_[i] > 0))
                return false;
        return true;
    }

    double traceOfInverse() const
    {
        double tr = 0;
        for (int i = 0; i < n_; i++)
            tr += 1 / (f_[i] + h_[i] - a_[i]);
        return tr;
    }

    /** D^-1 Y, column by column. */
    Eigen::MatrixXd solve(const Eigen::MatrixXd& Y) const
    {
        Eigen::MatrixXd X = Y;
        for (Eigen::Index c = 0; c < X.cols(); c++)
        {
            double* x = X.col(c).data();
            for (int i = 1; i < n_; i++)
                x[i] -= b_[i - 1] / f_[i - 1] * x[i - 1];
            if (n_ > 0)
                x[n_ - 1] /= f_[n_ - 1];
            for (int i = n_ - 2; i >= 0; i--)
                x[i] = (x[i] - b_[i] * x[i + 1]) / f_[i];
        }
        return X;
    }

private:
    int n_;
    std::vector<double> a_, b_, f_, h_;
};

/** (I - T) X for the tridiagonal T. */
Eigen::MatrixXd oneMinusT(const Eigen::VectorXd& diag, const Eigen::VectorXd& sub, const Eigen::MatrixXd& X)
{
    const int n = (int)diag.size();
    Eigen::MatrixXd Y = X - diag.asDiagonal() * X;
    for (int i = 0; i + 1 < n; i++)
    {
        Y.row(i) -= sub[i] * X.row(i + 1);
        Y.row(i + 1) -= sub[i] * X.row(i);
    }
    return Y;
}

} // namespace

RidgeSpectrum ridgeSpectrum(const Eigen::MatrixXd& N, const Eigen::VectorXd& g, double tt,
                            const Eigen::MatrixXd& R, int M, int kr, double minPivot)
{
    const int P = (int)N.rows(), m = P - 2 * kr;
    CV_CheckEQ((int)N.cols(), P, "ridgeSpectrum: N must be square");
    CV_CheckEQ((int)g.size(), P, "ridgeSpectrum: g must have one entry per column of N");
    CV_CheckEQ((int)R.rows(), P, "ridgeSpectrum: R must be the size of N");
    CV_Check(M, M >= 0 && kr >= 0 && M <= m, "ridgeSpectrum: the blocks must fit in N");
    RidgeSpectrum sp;
    sp.tt = tt;
    // Jacobi equilibration: the free columns differ in scale by orders of magnitude.
    const Eigen::VectorXd d = (N + R).diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
    std::vector<int> freeCols;
    for (int c = 0; c < P; c++)
        if (c < M || c >= M + 2 * kr)
            freeCols.push_back(c);
    sp.NFF.resize(m, m);
    sp.gF.resize(m);
    for (int a = 0; a < m; a++)
    {
        sp.gF[a] = d[freeCols[a]] * g[freeCols[a]];
        for (int b = 0; b < m; b++)
            sp.NFF(a, b) = d[freeCols[a]] * N(freeCols[a], freeCols[b]) * d[freeCols[b]];
    }
    if (kr == 0)
    {
        sp.valid = true;
        return sp;
    }
    const Eigen::VectorXd dL = d.segment(M, kr);
    const Eigen::MatrixXd G = dL.asDiagonal() * N.block(M, M, kr, kr) * dL.asDiagonal();
    const Eigen::LLT<Eigen::MatrixXd> llt(G + dL.asDiagonal() * R.block(M, M, kr, kr) * dL.asDiagonal());
    if (llt.info() != Eigen::Success)
        return sp;
    const Eigen::VectorXd pivots = llt.matrixLLT().diagonal().cwiseAbs2();
    if (!(pivots.minCoeff() >= minPivot * pivots.maxCoeff()))
        return sp;
    // W = L^-1 G L^-T, by two triangular solves.
    Eigen::MatrixXd W = llt.matrixL().solve(G);
    W = llt.matrixL().solve(W.transpose()).eval();
    W = 0.5 * (W + W.transpose());
    const Eigen::Tridiagonalization<Eigen::MatrixXd> tri(W);
    sp.diag = tri.diagonal();
    sp.sub = tri.subDiagonal();
    for (int b = 0; b < 2; b++)
    {
        const int r0 = M + b * kr;
        Eigen::MatrixXd NbF(kr, m);
        for (int a = 0; a < m; a++)
            NbF.col(a) = d.segment(r0, kr).cwiseProduct(N.block(r0, freeCols[a], kr, 1)) * d[freeCols[a]];
        // (Eigen's triangular solve must not see an empty right-hand side.)
        sp.U[b] = m > 0 ? Eigen::MatrixXd(tri.matrixQ().adjoint() * llt.matrixL().solve(NbF)) : NbF;
        sp.z[b] = tri.matrixQ().adjoint() * llt.matrixL().solve(d.segment(r0, kr).cwiseProduct(g.segment(r0, kr)));
    }
    sp.valid = true;
    return sp;
}

// With D = (1 - s) T + s I, w_b = Q^T L^T beta_b (beta_b the block's equilibrated weights) solves
// D w_b = z_b - U_b beta_F, and the free weights solve the Schur complement
// (NFF - sum U_b^T D^-1 U_b) beta_F = gF - sum U_b^T D^-1 z_b. Then, with N beta = g - s R beta,
// rss = |t|^2 - beta^T g - s beta^T R beta, where beta_b^T g_b = w_b^T z_b and
// beta_b^T E beta_b = w_b^T (I - T) w_b; and df = tr((N + s R)^-1 N) = P - s tr((N + s R)^-1 R), whose
// block part is tr(D^-1 (I - T)) = (tr(D^-1) - kr) / (1 - s) per block plus the Schur complement's
// correction tr(S^-1 sum X_b^T (I - T) X_b), X_b = D^-1 U_b.
bool ridgePathAt(const RidgeSpectrum& sp, double s, double& rss, double& df)
{
    CV_Assert(sp.valid);
    CV_Check(s, s >= 0 && s <= 0.5, "ridgePathAt: the smoothing must lie in [0, 0.5]");
    const int kr = (int)sp.diag.size(), m = (int)sp.NFF.rows();
    const TridiagonalPencil D(sp.diag, sp.sub, s);
    if (!D.positiveDefinite())
        return false;
    Eigen::MatrixXd X[2], Xz[2];
    Eigen::MatrixXd schur = sp.NFF;
    Eigen::VectorXd rhs = sp.gF;
    for (int b = 0; b < 2 && kr > 0; b++)
    {
        X[b] = D.solve(sp.U[b]);
        Xz[b] = D.solve(sp.z[b]);
        if (m > 0)
        {
            schur.noalias() -= sp.U[b].transpose() * X[b];
            rhs.noalias() -= sp.U[b].transpose() * Xz[b];
        }
    }
    Eigen::VectorXd betaF;
    Eigen::MatrixXd schurInv;
    if (m > 0)
    {
        const Eigen::LLT<Eigen::MatrixXd> llt(0.5 * (schur + schur.transpose()));
        if (llt.info() != Eigen::Success)
            return false;
        betaF = llt.solve(rhs);
        schurInv = llt.solve(Eigen::MatrixXd::Identity(m, m));
    }
    double bg = m > 0 ? betaF.dot(sp.gF) : 0.0, bRb = 0, trKR = 0;
    Eigen::MatrixXd corr = Eigen::MatrixXd::Zero(m, m);
    for (int b = 0; b < 2 && kr > 0; b++)
    {
        const Eigen::VectorXd w = m > 0 ? Eigen::VectorXd(Xz[b] - X[b] * betaF) : Eigen::VectorXd(Xz[b]);
        bg += w.dot(sp.z[b]);
        bRb += w.dot(oneMinusT(sp.diag, sp.sub, w).col(0));
        if (m > 0)
            corr.noalias() += X[b].transpose() * oneMinusT(sp.diag, sp.sub, X[b]);
    }
    if (kr > 0)
        trKR = 2 * (D.traceOfInverse() - kr) / (1 - s);
    if (m > 0)
        trKR += (schurInv * corr).trace();
    rss = std::max(sp.tt - bg - s * bRb, 0.0);
    df = (m + 2 * kr) - s * trKR;
    return true;
}

}}} // namespace cv::microdistort::detail
