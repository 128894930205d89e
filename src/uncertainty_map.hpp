// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// The per-pixel standard deviation of the correction, propagated from the fit (internal).

#ifndef OPENCV_MICRODISTORT_UNCERTAINTY_MAP_HPP
#define OPENCV_MICRODISTORT_UNCERTAINTY_MAP_HPP

#include "distortion_model.hpp"
#include "selection_spread.hpp"

#include <vector>

namespace cv {
namespace microdistort {
namespace detail {

/** Spacing (output px) of the grid on which computeUncertainty() evaluates exactly; it interpolates
    bilinearly in between (the exact propagation costs O(P^2) per point, too slow for every pixel). */
enum { UNCERTAINTY_GRID_STEP = 8 };

/** Per output pixel, the standard deviation (px) of the ideal position D^-1(d) propagated from the
    covariance of the linear parameters, sqrt(trace(J^-1 B Sigma B^T J^-T)), and from the COD's
    standard deviation centerStdDev (CenterVariance; (0, 0) = none). CV_32FC1. Exact on a grid
    of UNCERTAINTY_GRID_STEP px (last row and column included), bilinear in between (measured up to
    1.3 % of the largest value for a full covariance, where the fields dip across their gauge; near a
    zero of a rank-deficient one, e.g. a single parameter, up to a quarter of the change over one
    step), exact at every pixel of a cell whose corners differ by more than a factor 1.25 or are
    partly NaN; NaN where J is singular or the pixel has no ideal
    point. The weights' share is taken modulo the ideal frame's gauge, a homography (and the COD's
    share with the weights and homography re-fitted), by least squares over sample points of the
    region `hull` (a polygon in the ideal frame, px: the nodes' hull), or of the output image when
    it has fewer than 3 points. The spread of the model's selection (SelectionSpread) is added in
    quadrature. Throws when model.covariance is empty. */
CV_EXPORTS void computeUncertainty(const DistortionModel& model, Size size, const Matx33d& Pinv, OutputArray stddev,
                                  Point2d centerStdDev = Point2d(),
                                  const std::vector<Point2d>& hull = std::vector<Point2d>(),
                                  const SelectionSpread& spread = SelectionSpread());

}}} // namespace cv::microdistort::detail

#endif
