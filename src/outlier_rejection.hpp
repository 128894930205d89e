// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// Mis-detected nodes: residuals that depart from those of their image neighbours (internal).

#ifndef OPENCV_MICRODISTORT_OUTLIER_REJECTION_HPP
#define OPENCV_MICRODISTORT_OUTLIER_REJECTION_HPP

#include "opencv2/core.hpp"
#include <vector>

namespace cv {
namespace microdistort {
namespace detail {

/** What scanOutliers() found. */
struct OutlierScan
{
    std::vector<uchar> outlier;   //!< 1 for a node taken as mis-detected
    std::vector<double> departure;   //!< length of each node's residual minus its neighbours' prediction (px)
    /** Noise per coordinate (px) of the nodes, from the spread of their residuals about their
        neighbours' (median absolute deviation): smooth misfit cancels in it, so it measures the
        detection, not the model. */
    double sigma = 0;
    double rejectAbove = 0;       //!< a residual this far (px) from its neighbours' marks an outlier
    double keepBelow = 0;         //!< an outlier comes back when its departure falls below this (px)
};

/** Compares each node's residual with the one its nearest neighbours in the image predict (a
    plane through theirs, robust to a few outliers among them; all views pooled: the distortion is
    a function of the image position): a detector's mistake departs from it by far more than the
    noise, while a model too stiff for the field leaves residuals that vary smoothly and cancel in
    the difference. A node is an outlier when its
    departure exceeds 5 sigma, or it was one (`previous`, may be empty) and its departure is still
    above 4 sigma, so that the set settles; departures below 0.01 px never count (noise-free nodes).
    @param positions nodes in the distorted image (px).
    @param residuals observed - predicted (px), one per position. */
CV_EXPORTS OutlierScan scanOutliers(const std::vector<Point2d>& positions, const std::vector<Vec2d>& residuals,
                                    const std::vector<uchar>& previous);

}}} // namespace cv::microdistort::detail

#endif
