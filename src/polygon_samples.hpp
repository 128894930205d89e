// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// Sample points spread evenly over a polygon (internal).

#ifndef OPENCV_MICRODISTORT_POLYGON_SAMPLES_HPP
#define OPENCV_MICRODISTORT_POLYGON_SAMPLES_HPP

#include "opencv2/core.hpp"

#include <vector>

namespace cv {
namespace microdistort {
namespace detail {

/** Points of a regular grid over the polygon (px) that lie in it, about maxPoints of them; none for
    a polygon of fewer than 3 points. */
std::vector<Point2d> polygonSamples(const std::vector<Point2d>& polygon, int maxPoints);

}}} // namespace cv::microdistort::detail

#endif
