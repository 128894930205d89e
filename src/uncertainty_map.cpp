// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "precomp.hpp"
#include "uncertainty_map.hpp"
#include "new_projection.hpp"
#include "center_variance.hpp"
#include "homography.hpp"
#include "polygon_samples.hpp"
#include "dense_products.hpp"

#include "opencv2/core/eigen.hpp"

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

/** The covariance factors' fields at a block of ideal points, computed as matrix products (the
    per-point dot products with every factor were most of the map's cost). */
struct FieldBlock
{
    Eigen::MatrixXd Bx, By;      // P x n: the basis at point i in column i
    Eigen::MatrixXd Gx, Gy;      // n x r: J^-1 B f_k at point i in row i (0 where J is singular)
    Eigen::MatrixXd Hx, Hy;      // n x 8: the infinitesimal homographies at point i (0 likewise)
    std::vector<Matx22d> Ji;     // J^-1 per point
    std::vector<uchar> ok;       // J invertible

    /** The fields of the factors Ft (P x r, one per column) at the n points u; the homography rows
        at them, normalised as the model normalises. */
    void compute(const DistortionModel& model, const Eigen::MatrixXd& Ft, const Point2d* u, int n)
    {
        const int P = std::max(model.numLinear(), 1), r = (int)Ft.cols();
        Bx.setZero(P, n);
        By.setZero(P, n);
        Hx.setZero(n, 8);
        Hy.setZero(n, 8);
        Ji.assign(n, Matx22d());
        ok.assign(n, 0);
        Eigen::VectorXd j00(n), j01(n), j10(n), j11(n);
        for (int i = 0; i < n; i++)
        {
            Matx22d J;
            model.forward(u[i], J);
            const double det = J(0, 0) * J(1, 1) - J(0, 1) * J(1, 0);
            j00[i] = j01[i] = j10[i] = j11[i] = 0;
            if (det == 0)
                continue;
            ok[i] = 1;
            Ji[i] = Matx22d(J(1, 1) / det, -J(0, 1) / det, -J(1, 0) / det, J(0, 0) / det);
            j00[i] = Ji[i](0, 0);
            j01[i] = Ji[i](0, 1);
            j10[i] = Ji[i](1, 0);
            j11[i] = Ji[i](1, 1);
            if (model.numLinear() > 0)
                model.basis(u[i], Bx.col(i).data(), By.col(i).data());
            double hx[8], hy[8];
            homographyRows((u[i] - model.origin) * (1.0 / model.scale), hx, hy);
            for (int a = 0; a < 8; a++)
            {
                Hx(i, a) = hx[a];
                Hy(i, a) = hy[a];
            }
        }
        if (r == 0)
        {
            Gx.setZero(n, 0);
            Gy.setZero(n, 0);
            return;
        }
        const Eigen::MatrixXd Ax = product(Bx, Ft, true), Ay = product(By, Ft, true);
        Gx = j00.asDiagonal() * Ax + j01.asDiagonal() * Ay;
        Gy = j10.asDiagonal() * Ax + j11.asDiagonal() * Ay;
    }
};

// Points per block: the blocks' matrices stay within a few MB per thread for the largest models.
const int kBlockPoints = 256;

/** The weights' share of the variance, modulo the ideal frame's gauge: the fields of the covariance
    factors less their least-squares homography over sample points of the map. The correction is
    defined up to a homography; a change of the weights that a homography takes up moves no
    measurement, and the rest, not the change in the fit's own frame, is what the nodes leave
    uncertain (measured on a 30 % barrel: in the fit's frame the fields all but vanished half-way
    to the corners, where the error did not). */
class WeightVariance
{
public:
    /** @param Ft the covariance factors, one per column (P x r). */
    WeightVariance(const DistortionModel& model, const Eigen::MatrixXd& Ft, const std::vector<Point2d>& samples)
        : model_(model), Ft_(Ft), C_(Eigen::MatrixXd::Zero(8, Ft.cols()))
    {
        if (Ft.cols() == 0)
            return;
        Eigen::MatrixXd HtH = Eigen::MatrixXd::Zero(8, 8), HtG = Eigen::MatrixXd::Zero(8, Ft.cols());
        FieldBlock b;
        for (size_t i0 = 0; i0 < samples.size(); i0 += kBlockPoints)
        {
            const int n = (int)std::min(samples.size() - i0, (size_t)kBlockPoints);
            b.compute(model, Ft, &samples[i0], n);
            HtH += b.Hx.transpose() * b.Hx + b.Hy.transpose() * b.Hy;
            HtG += b.Hx.transpose() * b.Gx + b.Hy.transpose() * b.Gy;
        }
        // Rank-revealing: the samples may cover a narrow part of the frame.
        Mat hth, htg, c;
        eigen2cv(HtH, hth);
        eigen2cv(HtG, htg);
        solve(hth, htg, c, DECOMP_SVD);
        cv2eigen(c, C_);
    }

    /** Variances (px^2, x and y summed) at the n ideal points u into var, NaN where J is singular;
        leaves the fields, J^-1 and the basis of the points in b. */
    void at(const Point2d* u, int n, double* var, FieldBlock& b) const
    {
        b.compute(model_, Ft_, u, n);
        const bool none = Ft_.cols() == 0;   // a zero covariance: no factor, and no row of G to take
        if (!none)
        {
            b.Gx -= b.Hx * C_;
            b.Gy -= b.Hy * C_;
        }
        for (int i = 0; i < n; i++)
            var[i] = !b.ok[i] ? std::numeric_limits<double>::quiet_NaN()
                              : none ? 0.0 : b.Gx.row(i).squaredNorm() + b.Gy.row(i).squaredNorm();
    }

private:
    const DistortionModel& model_;
    const Eigen::MatrixXd& Ft_;
    Eigen::MatrixXd C_;   // 8 x r: each factor's field's homography
};

/** The map's value at output pixels: the weights', the COD's and the selection's shares in quadrature. */
class PixelStdDev
{
public:
    PixelStdDev(const WeightVariance& weights, const CenterVariance& center, const SelectionSpread& spread,
                const Matx33d& Pinv)
        : weights_(weights), center_(center), spread_(spread), Pinv_(Pinv), var_(kBlockPoints)
    {
    }

    /** Standard deviations at the n output pixels xy into out, NaN where a pixel has no ideal point
        or J is singular there. Not reentrant: one object per thread. */
    void at(const Point2d* xy, int n, double* out)
    {
        u_.clear();
        index_.clear();
        for (int i = 0; i < n; i++)
        {
            out[i] = std::numeric_limits<double>::quiet_NaN();
            Point2d p;
            if (outputToIdeal(Pinv_, xy[i].x, xy[i].y, p))
            {
                u_.push_back(p);
                index_.push_back(i);
            }
        }
        for (size_t i0 = 0; i0 < u_.size(); i0 += kBlockPoints)
        {
            const int m = (int)std::min(u_.size() - i0, (size_t)kBlockPoints);
            weights_.at(&u_[i0], m, var_.data(), b_);
            for (int i = 0; i < m; i++)
            {
                double v = var_[i];
                if (std::isfinite(v))
                {
                    const double s = spread_.at(u_[i0 + i]);
                    v += center_.at(u_[i0 + i], b_.Ji[i], b_.Bx.col(i).data(), b_.By.col(i).data()) + s * s;
                }
                out[index_[i0 + i]] = std::sqrt(v);
            }
        }
    }

private:
    const WeightVariance& weights_;
    const CenterVariance& center_;
    const SelectionSpread& spread_;
    const Matx33d Pinv_;
    FieldBlock b_;
    std::vector<Point2d> u_;
    std::vector<int> index_;
    std::vector<double> var_;
};

/** A grid cell whose corners differ by more than this factor is evaluated at every pixel: bilinear
    interpolation there would carry the steep rise beyond the nodes (radii or lattice points that no
    node constrains) onto the nodes at the hull's edge, or leave a cell NaN that is partly valid. */
const double kRefineRatio = 1.25;

bool needsRefinement(double a, double b, double c, double d)
{
    const double lo = std::min(std::min(a, b), std::min(c, d)), hi = std::max(std::max(a, b), std::max(c, d));
    const int finite = std::isfinite(a) + std::isfinite(b) + std::isfinite(c) + std::isfinite(d);
    if (finite == 0)
        return false;
    return finite < 4 || hi > kRefineRatio * lo;
}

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

/** Overwrites with exact values the pixels of stddev in the cells of the grid `nodes` (exact values
    at the pixels gx x gy) that needsRefinement(). */
void refineSteepCells(const Mat& nodes, const std::vector<int>& gx, const std::vector<int>& gy,
                      const WeightVariance& weights, const CenterVariance& center, const SelectionSpread& spread,
                      const Matx33d& Pinv, int P, Mat& stddev)
{
    const int nx = (int)gx.size(), ny = (int)gy.size();
    std::vector<Point> cells;
    for (int j = 0; j + 1 < ny; j++)
        for (int i = 0; i + 1 < nx; i++)
            if (needsRefinement(nodes.at<double>(j, i), nodes.at<double>(j, i + 1), nodes.at<double>(j + 1, i),
                                nodes.at<double>(j + 1, i + 1)))
                cells.push_back(Point(i, j));
    const double cellPixels = UNCERTAINTY_GRID_STEP * (double)UNCERTAINTY_GRID_STEP;
    parallel_for_(Range(0, (int)cells.size()), [&](const Range& r) {
        PixelStdDev eval(weights, center, spread, Pinv);
        std::vector<Point2d> xy;
        std::vector<double> sd;
        for (int k = r.start; k < r.end; k++)
        {
            const Point c = cells[k];
            xy.clear();
            // Half-open cells, the last row and column closed: each pixel written once.
            const int yEnd = gy[c.y + 1] - (c.y + 2 < ny), xEnd = gx[c.x + 1] - (c.x + 2 < nx);
            for (int y = gy[c.y]; y <= yEnd; y++)
                for (int x = gx[c.x]; x <= xEnd; x++)
                    xy.push_back(Point2d(x, y));
            sd.resize(xy.size());
            eval.at(xy.data(), (int)xy.size(), sd.data());
            for (size_t i = 0; i < xy.size(); i++)
                stddev.at<float>(cvRound(xy[i].y), cvRound(xy[i].x)) = (float)sd[i];
        }
    }, cells.size() * cellPixels * P / 65536.0);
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
    Eigen::MatrixXd Ft(F.cols, F.rows);
    for (int k = 0; k < F.rows; k++)
        Ft.col(k) = Eigen::Map<const Eigen::VectorXd>(F.ptr<double>(k), F.cols);
    const std::vector<int> gx = gridNodes(size.width, UNCERTAINTY_GRID_STEP);
    const std::vector<int> gy = gridNodes(size.height, UNCERTAINTY_GRID_STEP);
    const int nx = (int)gx.size(), ny = (int)gy.size();
    const int P = std::max(model.numLinear(), 1);

    // 2048 points: the re-fit of the COD's share then costs about as much as the exact grid.
    std::vector<Point2d> samples = polygonSamples(hull, 2048);
    if (samples.size() < 16)
        samples = samplePoints(gx, gy, Pinv, 2048);
    const CenterVariance center(model, centerStdDev, samples);
    const WeightVariance weights(model, Ft, samples);
    Mat nodes(ny, nx, CV_64FC1);
    parallel_for_(Range(0, ny), [&](const Range& rows) {
        PixelStdDev eval(weights, center, spread, Pinv);
        std::vector<Point2d> xy(nx);
        for (int j = rows.start; j < rows.end; j++)
        {
            for (int i = 0; i < nx; i++)
                xy[i] = Point2d(gx[i], gy[j]);
            eval.at(xy.data(), nx, nodes.ptr<double>(j));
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

    refineSteepCells(nodes, gx, gy, weights, center, spread, Pinv, P, stddev);
}

}}} // namespace cv::microdistort::detail
