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

/** Exponents (x power, y power) of the graded monomials of degree <= `degree`, in polyTail order. */
std::vector<std::pair<int, int> > tailExponents(int dim, int degree)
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

/** Gradient (length dim) of sum_k coef(k) * monomial_k at x. */
Eigen::VectorXd tailGradient(const Eigen::VectorXd& x, int degree, const Eigen::VectorXd& coef)
{
    const int dim = (int)x.size();
    const std::vector<std::pair<int, int> > e = tailExponents(dim, degree);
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

} // namespace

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
    const std::vector<std::pair<int, int> > e = tailExponents(dim, degree);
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

Eigen::MatrixXd sideConditionNullspace(const Eigen::MatrixXd& C, int degree)
{
    return SideConditionBasis(C, degree).Z();
}

void RBFRegression::fit(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y, const Eigen::MatrixXd& C, const Options& opt)
{
    const Eigen::Index N = X.rows(), dim = X.cols();
    checkDim(dim);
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

    const Eigen::MatrixXd Z = sideConditionNullspace(centres, opt.tailDegree);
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
    const Eigen::MatrixXd sol = solveRegularized(B, Y, opt.smoothing, R, &info);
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

}}} // namespace cv::microdistort::detail
