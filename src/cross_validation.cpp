// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "precomp.hpp"
#include "cross_validation.hpp"
#include "homography.hpp"
#include "dense_products.hpp"

#include <Eigen/Dense>

namespace cv {
namespace microdistort {
namespace detail {

namespace {

// Smallest pivot (relative to the largest) of the equilibrated lattice block G + E for which the
// tridiagonal ridge path is trusted: the threshold of the weight solves (regularized_solve.cpp).
const double kMinSpectrumPivot = 1e-12;

// RMS px of held-out 2-D residuals from the residual sum of squares of n data rows and the
// parameters' effective number.
double gcvScore(double rss, double parameters, double n)
{
    const double denom = 1.0 - parameters / n;
    if (!(denom > 0.05))
        return std::numeric_limits<double>::infinity();
    return std::sqrt(2 * rss / n) / denom;
}

typedef Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> RowMajorMatrix;

// Pivot ratio of the weights' solve without a held-out view below which its weakest directions
// are taken as undetermined (solveNormalTruncated()): far above the rounding of the downdate
// N - Bf^T Bf. Without the view the system can be singular (on OpenCV's left*.jpg, a 12-view fold
// whose one view alone spans two control radii: pivot ratio 3e-15), and the plain solve fitted the
// direction left undetermined as a weight of the size 1e1: a 2 px error on that view.
const double kMinFoldRcond = 1e-9;

} // namespace

CrossValidation::CrossValidation(const Eigen::MatrixXd& regulariser, int numNonlinear,
                                 const std::vector<ViewData>& views)
    : R_(regulariser), numNonlinear_(numNonlinear), views_(views)
{
}

double CrossValidation::gcvError(const LinearSystem& sys, double smoothing) const
{
    const int P = (int)sys.N.rows();
    double rss = sys.t.squaredNorm(), df = 0;
    if (P > 0)
    {
        Eigen::MatrixXd A = sys.N + smoothing * R_;
        const PivotedLdlt ldlt(A);
        Eigen::VectorXd beta = sys.g;
        ldlt.solveInPlace(beta);
        rss = std::max(rss - 2 * beta.dot(sys.g) + beta.dot(sys.N * beta), 0.0);
        Eigen::MatrixXd hat = sys.N;
        ldlt.solveInPlace(hat);
        df = hat.trace();
    }
    return gcvScore(rss, df + numNonlinear_, (double)sys.t.size());
}

RidgeSpectrum CrossValidation::ridgeSpectrum(const LinearSystem& sys) const
{
    return detail::ridgeSpectrum(sys.N, sys.g, sys.t.squaredNorm(), R_, sys.M, sys.kr, kMinSpectrumPivot);
}

double CrossValidation::gcvError(const LinearSystem& sys, const RidgeSpectrum& sp, double smoothing) const
{
    // A direction neither data nor regulariser pins down is left to the pivoted factorisations.
    double rss = 0, df = 0;
    if (!sp.valid || smoothing > 0.5 || !ridgePathAt(sp, smoothing, rss, df))
        return gcvError(sys, smoothing);
    return gcvScore(rss, df + numNonlinear_, (double)sys.t.size());
}

double CrossValidation::kfoldError(const LinearSystem& sys, double smoothing, int folds) const
{
    CV_CheckGE(folds, 2, "k-fold cross-validation needs at least 2 folds");
    const int nodes = sys.numNodes();
    std::vector<int> order(nodes);
    for (int i = 0; i < nodes; i++)
        order[i] = i;
    RNG rng(0x6d6f64656cULL);   // fixed: the same folds for every candidate
    for (int i = nodes - 1; i > 0; i--)
        std::swap(order[i], order[rng.uniform(0, i + 1)]);

    const int P = (int)sys.N.rows();
    double err = 0;
    for (int f = 0; f < folds; f++)
    {
        std::vector<int> rows;
        for (int i = f; i < nodes; i += folds)
        {
            rows.push_back(order[i]);
            rows.push_back(nodes + order[i]);
        }
        RowMajorMatrix Bf(rows.size(), P);
        Eigen::VectorXd tf(rows.size());
        for (size_t r = 0; r < rows.size(); r++)
        {
            if (P > 0)
                sys.designRow(rows[r], Bf.row(r).data());
            tf[r] = sys.t[rows[r]];
        }
        if (P == 0)
        {
            err += tf.squaredNorm();
            continue;
        }
        // Downdate the full normal equations instead of rebuilding them per fold; B^T B is most of
        // a fold's cost, on the dispatched symmetric kernel.
        const Eigen::MatrixXd Nf = sys.N - gram(Bf);
        const Eigen::VectorXd gf = sys.g - Bf.transpose() * tf;
        const Eigen::VectorXd beta = solveNormalRegularized(Nf, gf, smoothing, R_);
        err += (tf - Bf * beta).squaredNorm();
    }
    return std::sqrt(err / nodes);
}

double CrossValidation::viewFoldError(const LinearSystem& sys, double smoothing) const
{
    const int P = (int)sys.N.rows(), nodes = sys.numNodes();
    double err = 0, dof = 0;
    int first = 0;
    for (const ViewData& view : views_)
    {
        const int n = (int)view.target.size();
        RowMajorMatrix Bf(2 * n, std::max(P, 1));
        Eigen::VectorXd e(2 * n);
        // The 8 infinitesimal homographies of the ideal frame at the nodes, about their centroid
        // and scaled to unit spread (conditioning only: the span is the same).
        Eigen::MatrixXd J(2 * n, 8);
        Point2d c(0, 0);
        for (int i = 0; i < n; i++)
            c += view.image[i] - Point2d(sys.t[first + i], sys.t[nodes + first + i]);
        c *= 1.0 / n;
        double spread = 0;
        for (int i = 0; i < n; i++)
            spread += cv::norm(view.image[i] - Point2d(sys.t[first + i], sys.t[nodes + first + i]) - c);
        spread = std::max(spread / n, 1e-12);
        for (int i = 0; i < n; i++)
        {
            const int rx = first + i, ry = nodes + first + i;
            if (P > 0)
            {
                sys.designRow(rx, Bf.row(i).data());
                sys.designRow(ry, Bf.row(n + i).data());
            }
            e[i] = sys.t[rx];
            e[n + i] = sys.t[ry];
            double hx[8], hy[8];
            homographyRows((view.image[i] - Point2d(sys.t[rx], sys.t[ry]) - c) * (1.0 / spread), hx, hy);
            J.row(i) = Eigen::Map<const Eigen::RowVectorXd>(hx, 8);
            J.row(n + i) = Eigen::Map<const Eigen::RowVectorXd>(hy, 8);
        }
        if (P > 0)
        {
            const Eigen::MatrixXd Nf = sys.N - gram(Bf);   // as in kfoldError
            const Eigen::VectorXd gf = sys.g - Bf.transpose() * e;
            e -= Bf * solveNormalTruncated(Nf, gf, smoothing, R_, kMinFoldRcond);
        }
        const Eigen::HouseholderQR<Eigen::MatrixXd> qr(J);
        const Eigen::MatrixXd Q = qr.householderQ() * Eigen::MatrixXd::Identity(2 * n, 8);
        err += (e - Q * (Q.transpose() * e)).squaredNorm();
        dof += 2 * n - 8;
        first += n;
    }
    // Per node, as the other scores: a model at the noise gives sqrt(2) sigma.
    return std::sqrt(2 * err / std::max(dof, 1.0));
}

}}} // namespace cv::microdistort::detail
