// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "precomp.hpp"
#include "uncertainty_map.hpp"
#include "new_projection.hpp"
#include "center_variance.hpp"
#include "homography.hpp"
#include "polygon_samples.hpp"

namespace cv {
namespace microdistort {
namespace detail {

namespace {

/** Rows f_k with Sigma = sum_k f_k f_k^T (scaled eigenvectors of the positive eigenvalues), so that
    B Sigma B^T = sum_k (B f_k)(B f_k)^T costs O(P r) per point and is PSD by construction. */
Mat covarianceFactor(const Mat& cov)
{
    Mat sym = 0.5 * (cov + cov.t()), evals, evecs;
    eigen(sym, evals, evecs);   // descending eigenvalues, eigenvectors as rows
    const double tol = std::max(evals.at<double>(0), 0.) * cov.rows * DBL_EPSILON;
    int r = 0;
    while (r < evals.rows && evals.at<double>(r) > tol)
        r++;
    Mat F = evecs.rowRange(0, r).clone();
    for (int k = 0; k < r; k++)
        F.row(k) *= std::sqrt(evals.at<double>(k));
    return F;
}

/** The correction's first-order change at ideal point u for each covariance factor f_k (rows of
    F): J^-1 B f_k into (gx[k], gy[k]); false where J is singular. Leaves J^-1 in Ji and the basis
    at u in bx, by (scratch of length P). */
bool factorFields(const DistortionModel& model, const Mat& F, Point2d u, double* bx, double* by, Matx22d& Ji,
                  double* gx, double* gy)
{
    Matx22d J;
    model.forward(u, J);
    const double det = J(0, 0) * J(1, 1) - J(0, 1) * J(1, 0);
    if (det == 0)
        return false;
    Ji = Matx22d(J(1, 1) / det, -J(0, 1) / det, -J(1, 0) / det, J(0, 0) / det);
    model.basis(u, bx, by);
    for (int k = 0; k < F.rows; k++)
    {
        const double* f = F.ptr<double>(k);
        double a = 0, c = 0;
        for (int i = 0; i < F.cols; i++)
        {
            a += f[i] * bx[i];
            c += f[i] * by[i];
        }
        gx[k] = Ji(0, 0) * a + Ji(0, 1) * c;
        gy[k] = Ji(1, 0) * a + Ji(1, 1) * c;
    }
    return true;
}

/** The weights' share of the variance, modulo the ideal frame's gauge: the fields of the covariance
    factors less their least-squares homography over sample points of the map. The correction is
    defined up to a homography; a change of the weights that a homography takes up moves no
    measurement, and the rest, not the change in the fit's own frame, is what the nodes leave
    uncertain (measured on a 30 % barrel: in the fit's frame the fields all but vanished half-way
    to the corners, where the error did not). */
class WeightVariance
{
public:
    WeightVariance(const DistortionModel& model, const Mat& F, const std::vector<Point2d>& samples)
        : model_(model), F_(F), C_(8, std::max(F.rows, 1), CV_64F, Scalar(0))
    {
        const int r = F.rows, P = std::max(model.numLinear(), 1);
        if (r == 0)
            return;
        Mat HtH(8, 8, CV_64F, Scalar(0)), HtG(8, r, CV_64F, Scalar(0));
        std::vector<double> b(2 * (size_t)P), g(2 * (size_t)r);
        for (const Point2d& u : samples)
        {
            Matx22d Ji;
            if (!factorFields(model, F, u, b.data(), b.data() + P, Ji, g.data(), g.data() + r))
                continue;
            double hx[8], hy[8];
            homographyRows(normalised(u), hx, hy);
            for (int a = 0; a < 8; a++)
            {
                for (int c = 0; c < 8; c++)
                    HtH.at<double>(a, c) += hx[a] * hx[c] + hy[a] * hy[c];
                double* row = HtG.ptr<double>(a);
                for (int k = 0; k < r; k++)
                    row[k] += hx[a] * g[k] + hy[a] * g[r + k];
            }
        }
        // Rank-revealing: the samples may cover a narrow part of the frame.
        solve(HtH, HtG, C_, DECOMP_SVD);
    }

    /** Variance (px^2, x and y summed) at ideal point u, NaN where J is singular; leaves J^-1 in
        Ji and the basis at u in bx, by, and uses g (2 r) as scratch. */
    double at(Point2d u, double* bx, double* by, Matx22d& Ji, double* g) const
    {
        const int r = F_.rows;
        if (!factorFields(model_, F_, u, bx, by, Ji, g, g + r))
            return std::numeric_limits<double>::quiet_NaN();
        double hx[8], hy[8];
        homographyRows(normalised(u), hx, hy);
        double var = 0;
        for (int k = 0; k < r; k++)
        {
            double px = g[k], py = g[r + k];
            for (int a = 0; a < 8; a++)
            {
                const double c = C_.at<double>(a, k);
                px -= hx[a] * c;
                py -= hy[a] * c;
            }
            var += px * px + py * py;
        }
        return var;
    }

private:
    Point2d normalised(Point2d u) const { return (u - model_.origin) * (1.0 / model_.scale); }

    const DistortionModel& model_;
    const Mat& F_;
    Mat C_;   // 8 x r: each factor's field's homography
};

/** Ideal points of every step-th grid node in each direction, step chosen for at most about
    maxPoints of them: where the COD's share re-fits the weights. */
std::vector<Point2d> samplePoints(const std::vector<int>& gx, const std::vector<int>& gy, const Matx33d& Pinv,
                                  int maxPoints)
{
    const int step = std::max(1, cvCeil(std::sqrt(gx.size() * (double)gy.size() / maxPoints)));
    std::vector<Point2d> samples;
    for (size_t j = 0; j < gy.size(); j += step)
        for (size_t i = 0; i < gx.size(); i += step)
        {
            Point2d u;
            if (outputToIdeal(Pinv, gx[i], gy[j], u))
                samples.push_back(u);
        }
    return samples;
}

/** Grid coordinates 0, step, 2 step, ... and n - 1 (always included). */
std::vector<int> gridNodes(int n, int step)
{
    std::vector<int> g;
    for (int v = 0; v < n - 1; v += step)
        g.push_back(v);
    g.push_back(n - 1);
    return g;
}

/** For every pixel 0..n-1, the grid cell index i (nodes i, i + 1) and the weight t of node i + 1. */
void cellWeights(const std::vector<int>& g, int n, std::vector<int>& cell, std::vector<double>& t)
{
    cell.resize(n);
    t.resize(n);
    const int last = std::max((int)g.size() - 2, 0);
    for (int v = 0, i = 0; v < n; v++)
    {
        while (i < last && v >= g[i + 1])
            i++;
        cell[v] = i;
        t[v] = g.size() > 1 ? double(v - g[i]) / (g[i + 1] - g[i]) : 0.;
    }
}

} // namespace

void computeUncertainty(const DistortionModel& model, Size size, const Matx33d& Pinv, OutputArray _stddev,
                        Point2d centerStdDev, const std::vector<Point2d>& hull, const SelectionSpread& spread)
{
    CV_INSTRUMENT_REGION();
    CV_Assert(!model.empty());
    CV_Assert(size.width > 0 && size.height > 0);
    if (model.covariance.empty())
        CV_Error(Error::StsError, "microdistort: the model has no parameter covariance (fit it, or load a model "
                                  "saved with its covariance) so no uncertainty map can be computed");
    const Mat& cov = model.covariance;
    CV_CheckTypeEQ(cov.type(), CV_64FC1, "microdistort: the covariance must be CV_64FC1");
    CV_CheckEQ(cov.rows, model.numLinear(), "microdistort: the covariance does not match the linear parameters");
    CV_CheckEQ(cov.cols, model.numLinear(), "microdistort: the covariance must be square");

    const Mat F = covarianceFactor(cov);
    const std::vector<int> gx = gridNodes(size.width, UNCERTAINTY_GRID_STEP);
    const std::vector<int> gy = gridNodes(size.height, UNCERTAINTY_GRID_STEP);
    const int nx = (int)gx.size(), ny = (int)gy.size();
    const int P = std::max(model.numLinear(), 1);

    // 2048 points: the re-fit of the COD's share then costs about as much as the exact grid.
    std::vector<Point2d> samples = polygonSamples(hull, 2048);
    if (samples.size() < 16)
        samples = samplePoints(gx, gy, Pinv, 2048);
    const CenterVariance center(model, centerStdDev, samples);
    const WeightVariance weights(model, F, samples);
    Mat nodes(ny, nx, CV_64FC1);
    parallel_for_(Range(0, ny), [&](const Range& rows) {
        std::vector<double> b(2 * (size_t)P), g(2 * (size_t)std::max(F.rows, 1));
        for (int j = rows.start; j < rows.end; j++)
        {
            double* out = nodes.ptr<double>(j);
            for (int i = 0; i < nx; i++)
            {
                Point2d u;
                Matx22d Ji;
                double var = std::numeric_limits<double>::quiet_NaN();
                if (outputToIdeal(Pinv, gx[i], gy[j], u))
                    var = weights.at(u, b.data(), b.data() + P, Ji, g.data());
                if (std::isfinite(var))
                {
                    const double s = spread.at(u);
                    var += center.at(u, Ji, b.data(), b.data() + P) + s * s;
                }
                out[i] = std::sqrt(var);
            }
        }
    }, nx * (double)ny * P / 65536.0);

    std::vector<int> cx, cy;
    std::vector<double> tx, ty;
    cellWeights(gx, size.width, cx, tx);
    cellWeights(gy, size.height, cy, ty);
    const int nx1 = std::min(1, nx - 1), ny1 = std::min(1, ny - 1);   // neighbour offsets (0 for a 1-node axis)

    _stddev.create(size, CV_32FC1);
    Mat stddev = _stddev.getMat();
    parallel_for_(Range(0, size.height), [&](const Range& rows) {
        for (int y = rows.start; y < rows.end; y++)
        {
            const double* n0 = nodes.ptr<double>(cy[y]);
            const double* n1 = nodes.ptr<double>(cy[y] + ny1);
            const double s = ty[y];
            float* out = stddev.ptr<float>(y);
            for (int x = 0; x < size.width; x++)
            {
                const int i = cx[x];
                const double t = tx[x];
                const double top = n0[i] + t * (n0[i + nx1] - n0[i]);
                const double bottom = n1[i] + t * (n1[i + nx1] - n1[i]);
                out[x] = (float)(top + s * (bottom - top));
            }
        }
    }, size.area() / 65536.0);
}

}}} // namespace cv::microdistort::detail
