// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "precomp.hpp"
#include "center_variance.hpp"
#include "homography.hpp"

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
    for (int d = 0; d < 2; d++)
        for (int sign = 0; sign < 2; sign++)
        {
            shifted_[d][sign] = model;
            (d == 0 ? shifted_[d][sign].center.x : shifted_[d][sign].center.y) += sign ? -kCenterStepPx : kCenterStepPx;
        }
    const int P = model.numLinear(), cols = P + 8, n = (int)samples.size();
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> A(2 * n, cols);
    Eigen::MatrixXd V(2 * n, 2);
    std::vector<double> bx(std::max(P, 1)), by(std::max(P, 1));
    for (int q = 0; q < n; q++)
    {
        Matx22d J;
        model.forward(samples[q], J);
        const double det = J(0, 0) * J(1, 1) - J(0, 1) * J(1, 0);
        if (det == 0)
        {
            A.middleRows(2 * q, 2).setZero();   // a fold point takes no part in the re-fit
            V.middleRows(2 * q, 2).setZero();
            continue;
        }
        if (P > 0)
            model.basis(samples[q], bx.data(), by.data());
        const Matx22d Ji = J.inv();
        refitRows(samples[q], Ji, bx.data(), by.data(), A.row(2 * q).data(), A.row(2 * q + 1).data());
        const Matx22d v = centerShift(samples[q], Ji);
        for (int d = 0; d < 2; d++)
        {
            V(2 * q, d) = v(d, 0);
            V(2 * q + 1, d) = v(d, 1);
        }
    }
    // Rank-revealing: the tail and the homographies' quadratic terms can be nearly collinear.
    X_ = A.colPivHouseholderQr().solve(V);
}

void CenterVariance::refitRows(Point2d u, const Matx22d& Ji, const double* bx, const double* by, double* ax,
                               double* ay) const
{
    const int P = model_.numLinear();
    for (int c = 0; c < P; c++)
    {
        ax[c] = Ji(0, 0) * bx[c] + Ji(0, 1) * by[c];
        ay[c] = Ji(1, 0) * bx[c] + Ji(1, 1) * by[c];
    }
    homographyRows((u - model_.origin) * (1.0 / model_.scale), ax + P, ay + P);
}

Matx22d CenterVariance::centerShift(Point2d u, const Matx22d& Ji) const
{
    Matx22d v;
    for (int d = 0; d < 2; d++)
    {
        const Point2d dD = (shifted_[d][0].forward(u) - shifted_[d][1].forward(u)) * (0.5 / kCenterStepPx);
        const Point2d du = -(Ji * dD);
        v(d, 0) = du.x;
        v(d, 1) = du.y;
    }
    return v;
}

double CenterVariance::at(Point2d u, const Matx22d& Ji, const double* bx, const double* by) const
{
    if (empty())
        return 0.0;
    const int P = model_.numLinear();
    double hx[8], hy[8];
    homographyRows((u - model_.origin) * (1.0 / model_.scale), hx, hy);
    const Matx22d v = centerShift(u, Ji);
    double var = 0;
    for (int d = 0; d < 2; d++)
    {
        // [J^-1 B | h] X without forming the rows: J^-1 (B_x X, B_y X) + h X.
        double sx = 0, sy = 0, hxX = 0, hyX = 0;
        for (int c = 0; c < P; c++)
        {
            sx += bx[c] * X_(c, d);
            sy += by[c] * X_(c, d);
        }
        for (int k = 0; k < 8; k++)
        {
            hxX += hx[k] * X_(P + k, d);
            hyX += hy[k] * X_(P + k, d);
        }
        const double rx = v(d, 0) - (Ji(0, 0) * sx + Ji(0, 1) * sy + hxX);
        const double ry = v(d, 1) - (Ji(1, 0) * sx + Ji(1, 1) * sy + hyX);
        const double s = d == 0 ? sd_.x : sd_.y;
        var += s * s * (rx * rx + ry * ry);
    }
    return var;
}

}}} // namespace cv::microdistort::detail
