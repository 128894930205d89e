// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// The centre of distortion's share of the correction's uncertainty (internal).

#ifndef OPENCV_MICRODISTORT_CENTER_VARIANCE_HPP
#define OPENCV_MICRODISTORT_CENTER_VARIANCE_HPP

#include "distortion_model.hpp"
#include <Eigen/Core>

namespace cv {
namespace microdistort {
namespace detail {

/** First-order variance of the corrected (ideal) position due to the COD's uncertainty. A COD shift
    at fixed weights moves the ideal point of a distorted one by -J^-1 dD/dc; the fit would have
    re-solved the weights and the homography with it, so only what the basis and the 8 infinitesimal
    homographies cannot take up counts, from a least-squares fit over sample points of the map (the
    model does not keep its nodes). */
class CenterVariance
{
public:
    /** @param model        the fitted model
        @param centerStdDev standard deviation (px) of the COD in x and y; (0, 0) = none
        @param samples      ideal points (px) over which the weights and homography are re-fitted */
    CenterVariance(const DistortionModel& model, Point2d centerStdDev, const std::vector<Point2d>& samples);

    /** Whether the COD has no uncertainty (then at() is 0). */
    bool empty() const { return X_.size() == 0; }
    /** Variance (px^2, x and y summed) at ideal point u, given J^-1 there and the basis bx, by at u
        (DistortionModel::basis()). */
    double at(Point2d u, const Matx22d& Ji, const double* bx, const double* by) const;

private:
    /** Rows of the re-fit at u: [J^-1 B | homographies] in ax, ay (P + 8 each). */
    void refitRows(Point2d u, const Matx22d& Ji, const double* bx, const double* by, double* ax, double* ay) const;
    /** The fixed-weight shift of the ideal point at u per px of COD in x (row 0) and y (row 1). */
    Matx22d centerShift(Point2d u, const Matx22d& Ji) const;

    const DistortionModel& model_;
    Point2d sd_;
    DistortionModel shifted_[2][2];   // the model with its COD moved by +h and -h, in x and in y
    Eigen::MatrixXd X_;   // (P + 8) x 2 re-fit coefficients of the two COD directions
};

}}} // namespace cv::microdistort::detail

#endif
