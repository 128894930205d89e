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

/** Compares each node's value with the one its nearest neighbours predict: a local polynomial of
    `degree` through theirs, robust to a few outliers among them. Residuals after a fit (degree 1,
    positions in the image, all views pooled: the distortion is a function of the image position):
    a detector's mistake departs by far more than the noise, while a model too stiff for the field
    leaves residuals that vary smoothly and cancel in the difference. Image positions before any
    fit (degree 2, positions on the target, one view): the distortion and the view's homography are
    smooth, and a local quadratic follows them to well below the noise. A node is an outlier when
    its departure exceeds 5 sigma, or it was one (`previous`, may be empty) and its departure is
    still above 4 sigma, so that the set settles; departures below minDeparture never count
    (noise-free nodes; before a fit, where the quadratic leaves a field's finer structure, only
    gross mistakes should).
    @param positions where the nodes are (image px, or target units).
    @param values what is compared (px), one per position. */
CV_EXPORTS OutlierScan scanOutliers(const std::vector<Point2d>& positions, const std::vector<Vec2d>& values,
                                    const std::vector<uchar>& previous, int degree = 1, double minDeparture = 0.01);

}}} // namespace cv::microdistort::detail

#endif
