// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "precomp.hpp"
#include "center_variance.hpp"

#include <Eigen/Dense>

namespace cv {
namespace microdistort {
namespace detail {

namespace {

const double kCenterStepPx = 1e-3;   // central differences of D in the COD

} // namespace

CenterVariance::CenterVariance(const DistortionModel& model, Point2d centerStdDev, const std::vector<Point2d>& samples)
    : model_(model), sd_(centerStdDev)
{
    if (!(sd_.x > 0 || sd_.y > 0) || samples.empty())
        return;
    const int P = model.numLinear(), cols = P + 8, n = (int)samples.size();
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> A(2 * n, cols);
    Eigen::MatrixXd V(2 * n, 2);
    std::vector<double> bx(std::max(P, 1)), by(std::max(P, 1));
    for (int q = 0; q < n; q++)
    {
        Matx22d J;
        model.forward(samples[q], J);
        const double det = J(0, 0) * J(1, 1) - J(0, 1) * J(1, 0);
        Matx22d v;
        if (det != 0 && P > 0)
            model.basis(samples[q], bx.data(), by.data());
        if (det != 0)
            rows(samples[q], J.inv(), bx.data(), by.data(), A.row(2 * q).data(), A.row(2 * q + 1).data(), v);
        else
            A.middleRows(2 * q, 2).setZero();   // a fold point takes no part in the re-fit
        for (int d = 0; d < 2; d++)
        {
            V(2 * q, d) = det != 0 ? v(d, 0) : 0.0;
            V(2 * q + 1, d) = det != 0 ? v(d, 1) : 0.0;
        }
    }
    // Rank-revealing: the tail and the homographies' quadratic terms can be nearly collinear.
    X_ = A.colPivHouseholderQr().solve(V);
}

void CenterVariance::rows(Point2d u, const Matx22d& Ji, const double* bx, const double* by, double* ax, double* ay,
                          Matx22d& v) const
{
    const int P = model_.numLinear();
    for (int c = 0; c < P; c++)
    {
        ax[c] = Ji(0, 0) * bx[c] + Ji(0, 1) * by[c];
        ay[c] = Ji(1, 0) * bx[c] + Ji(1, 1) * by[c];
    }
    const Point2d p = (u - model_.origin) * (1.0 / model_.scale);
    const double hx[8] = { 1, 0, p.x, p.y, 0, 0, -p.x * p.x, -p.x * p.y };
    const double hy[8] = { 0, 1, 0, 0, p.x, p.y, -p.x * p.y, -p.y * p.y };
    for (int k = 0; k < 8; k++)
    {
        ax[P + k] = hx[k];
        ay[P + k] = hy[k];
    }
    for (int d = 0; d < 2; d++)
    {
        DistortionModel plus = model_, minus = model_;
        (d == 0 ? plus.center.x : plus.center.y) += kCenterStepPx;
        (d == 0 ? minus.center.x : minus.center.y) -= kCenterStepPx;
        const Point2d dD = (plus.forward(u) - minus.forward(u)) * (0.5 / kCenterStepPx);
        const Point2d du = -(Ji * dD);
        v(d, 0) = du.x;
        v(d, 1) = du.y;
    }
}

double CenterVariance::at(Point2d u, const Matx22d& Ji, const double* bx, const double* by) const
{
    if (empty())
        return 0.0;
    const int cols = (int)X_.rows();
    std::vector<double> ax(cols), ay(cols);
    Matx22d v;
    rows(u, Ji, bx, by, ax.data(), ay.data(), v);
    double var = 0;
    for (int d = 0; d < 2; d++)
    {
        double rx = v(d, 0), ry = v(d, 1);
        for (int c = 0; c < cols; c++)
        {
            rx -= ax[c] * X_(c, d);
            ry -= ay[c] * X_(c, d);
        }
        const double s = d == 0 ? sd_.x : sd_.y;
        var += s * s * (rx * rx + ry * ry);
    }
    return var;
}

}}} // namespace cv::microdistort::detail
