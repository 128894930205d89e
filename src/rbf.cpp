// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "precomp.hpp"
#include "rbf.hpp"
#include "dense_products.hpp"

#include <Eigen/QR>

namespace cv {
namespace microdistort {
namespace detail {

namespace {

// Rank threshold of the tail matrix (relative to its largest pivot) below which the centres count
// as not unisolvent for the tail: the monomials are O(1) on normalised coordinates, so anything
// this small is a degenerate configuration, not a scaling effect.
const double kTailRankTol = 1e-10;

void checkDim(Eigen::Index dim)
{
    CV_Check((int)dim, dim == 1 || dim == 2, "RBF: points must be 1-D or 2-D (one row per point)");
}

} // namespace

std::vector<std::pair<int, int> > polyTailExponents(int dim, int degree)
{
    std::vector<std::pair<int, int> > e;
    for (int g = 0; g <= degree; g++)
    {
        if (dim == 1)
            e.push_back(std::make_pair(g, 0));
        else
            for (int i = 0; i <= g; i++)
                e.push_back(std::make_pair(g - i, i));
    }
    return e;
}

double rbfPhi(int kernel, double r, double eps)
{
    switch (kernel)
    {
    case RBF_THIN_PLATE: return r > 0 ? r * r * std::log(r) : 0.0;
    case RBF_CUBIC: return r * r * r;
    case RBF_LINEAR: return r;
    case RBF_QUINTIC: { const double r2 = r * r; return r2 * r2 * r; }
    case RBF_GAUSSIAN: { const double t = eps * r; return std::exp(-t * t); }
    case RBF_MULTIQUADRIC: { const double t = eps * r; return std::sqrt(1 + t * t); }
    case RBF_INVERSE_MULTIQUADRIC: { const double t = eps * r; return 1 / std::sqrt(1 + t * t); }
    default: CV_Error_(Error::StsBadArg, ("unknown RBF kernel %d", kernel));
    }
}

double rbfPhiPrime(int kernel, double r, double eps)
{
    switch (kernel)
    {
    case RBF_THIN_PLATE: return r > 0 ? r * (2 * std::log(r) + 1) : 0.0;
    case RBF_CUBIC: return 3 * r * r;
    case RBF_LINEAR: return 1.0;
    case RBF_QUINTIC: { const double r2 = r * r; return 5 * r2 * r2; }
    case RBF_GAUSSIAN: { const double t = eps * r; return -2 * eps * eps * r * std::exp(-t * t); }
    case RBF_MULTIQUADRIC: { const double t = eps * r; return eps * eps * r / std::sqrt(1 + t * t); }
    case RBF_INVERSE_MULTIQUADRIC: { const double s = 1 + eps * eps * r * r; return -eps * eps * r / (s * std::sqrt(s)); }
    default: CV_Error_(Error::StsBadArg, ("unknown RBF kernel %d", kernel));
    }
}

double rbfPhiPrimeOverR(int kernel, double r, double eps)
{
    switch (kernel)
    {
    case RBF_THIN_PLATE: return r > 0 ? 2 * std::log(r) + 1 : 0.0;
    case RBF_CUBIC: return 3 * r;
    case RBF_LINEAR: return r > 0 ? 1 / r : 0.0;
    case RBF_QUINTIC: return 5 * r * r * r;
    case RBF_GAUSSIAN: { const double t = eps * r; return -2 * eps * eps * std::exp(-t * t); }
    case RBF_MULTIQUADRIC: { const double t = eps * r; return eps * eps / std::sqrt(1 + t * t); }
    case RBF_INVERSE_MULTIQUADRIC: { const double s = 1 + eps * eps * r * r; return -eps * eps / (s * std::sqrt(s)); }
    default: CV_Error_(Error::StsBadArg, ("unknown RBF kernel %d", kernel));
    }
}

int rbfMinTailDegree(int kernel)
{
    switch (kernel)
    {
    case RBF_GAUSSIAN: case RBF_INVERSE_MULTIQUADRIC: return -1;
    case RBF_LINEAR: case RBF_MULTIQUADRIC: return 0;
    case RBF_THIN_PLATE: case RBF_CUBIC: return 1;
    case RBF_QUINTIC: return 2;
    default: CV_Error_(Error::StsBadArg, ("unknown RBF kernel %d", kernel));
    }
}

const char* rbfKernelName(int kernel)
{
    switch (kernel)
    {
    case RBF_THIN_PLATE: return "thin plate";
    case RBF_CUBIC: return "cubic";
    case RBF_LINEAR: return "linear";
    case RBF_QUINTIC: return "quintic";
    case RBF_GAUSSIAN: return "Gaussian";
    case RBF_MULTIQUADRIC: return "multiquadric";
    case RBF_INVERSE_MULTIQUADRIC: return "inverse multiquadric";
    default: CV_Error_(Error::StsBadArg, ("unknown RBF kernel %d", kernel));
    }
}

bool rbfIsShaped(int kernel)
{
    return kernel == RBF_GAUSSIAN || kernel == RBF_MULTIQUADRIC || kernel == RBF_INVERSE_MULTIQUADRIC;
}

double rbfDefaultShape(int kernel, double spacing)
{
    if (!rbfIsShaped(kernel))
        return 0.0;
    CV_Check(spacing, spacing > 0 && std::isfinite(spacing), "RBF: centre spacing must be positive (duplicate centres?)");
    return 1.0 / spacing;
}

int polyTailSize(int dim, int degree)
{
    checkDim(dim);
    if (degree < 0)
        return 0;
    return dim == 1 ? degree + 1 : (degree + 1) * (degree + 2) / 2;
}

Eigen::MatrixXd polyTail(const Eigen::MatrixXd& X, int degree)
{
    const int dim = (int)X.cols();
    checkDim(dim);
    const std::vector<std::pair<int, int> > e = polyTailExponents(dim, degree);
    const Eigen::Index N = X.rows();
    Eigen::MatrixXd P(N, (Eigen::Index)e.size());
    std::vector<double> px(std::max(degree, 0) + 1), py(px.size());
    for (Eigen::Index i = 0; i < N; i++)
    {
        px[0] = py[0] = 1;
        for (size_t k = 1; k < px.size(); k++)
        {
            px[k] = px[k - 1] * X(i, 0);
            py[k] = py[k - 1] * (dim > 1 ? X(i, 1) : 1.0);
        }
        for (size_t k = 0; k < e.size(); k++)
            P(i, (Eigen::Index)k) = px[e[k].first] * py[e[k].second];
    }
    return P;
}

Eigen::MatrixXd rbfDesign(const Eigen::MatrixXd& X, const Eigen::MatrixXd& C, int kernel, double eps)
{
    checkDim(X.cols());
    CV_CheckEQ((int)C.cols(), (int)X.cols(), "rbfDesign: points and centres must have the same dimension");
    rbfPhi(kernel, 0.0, eps);  // rejects an unknown kernel before the loop
    Eigen::MatrixXd Phi(X.rows(), C.rows());
    for (Eigen::Index j = 0; j < C.rows(); j++)
        for (Eigen::Index i = 0; i < X.rows(); i++)
            Phi(i, j) = rbfPhi(kernel, (X.row(i) - C.row(j)).norm(), eps);
    return Phi;
}

SideConditionBasis::SideConditionBasis(const Eigen::MatrixXd& C, int degree)
{
    const Eigen::Index K = C.rows();
    identity_ = degree < 0;
    if (identity_)
    {
        Z_ = Eigen::MatrixXd::Identity(K, K);
        return;
    }
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(K, (Eigen::Index)polyTailSize((int)C.cols(), degree));
    qr.setThreshold(kTailRankTol);
    qr.compute(polyTail(C, degree));
    const Eigen::MatrixXd Q = qr.householderQ();  // K x K; its first `rank` columns span the tail
    Z_ = Q.rightCols(K - qr.rank());
    // H_0 ... H_{r-1} = I - V T V^T with T upper triangular (LAPACK's forward columnwise factor).
    const Eigen::Index r = qr.hCoeffs().size();
    V_ = Eigen::MatrixXd::Zero(K, r);
    Eigen::MatrixXd T = Eigen::MatrixXd::Zero(r, r);
    for (Eigen::Index i = 0; i < r; i++)
    {
        V_(i, i) = 1;
        V_.col(i).tail(K - i - 1) = qr.matrixQR().col(i).tail(K - i - 1);
        const double tau = qr.hCoeffs()(i);
        T(i, i) = tau;
        if (i > 0)
        {
            const Eigen::VectorXd w = V_.leftCols(i).transpose() * V_.col(i);
            const Eigen::VectorXd Tw = T.topLeftCorner(i, i).triangularView<Eigen::Upper>() * w;
            T.col(i).head(i) = -tau * Tw;
        }
    }
    U_ = T * V_.transpose();
}

void SideConditionBasis::applyQ(Eigen::Ref<Eigen::MatrixXd> X) const
{
    CV_CheckEQ((int)X.cols(), (int)Z_.rows(), "SideConditionBasis: X must have one column per centre");
    if (!identity_)
        X -= product(product(X, V_), U_);   // the reflections, no dense Q
}

}}} // namespace cv::microdistort::detail
