// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// k nearest neighbours of scattered 2-D points (internal).

#ifndef OPENCV_MICRODISTORT_NEAREST_NEIGHBOURS_HPP
#define OPENCV_MICRODISTORT_NEAREST_NEIGHBOURS_HPP

#include "opencv2/core.hpp"
#include <vector>

namespace cv {
namespace microdistort {
namespace detail {

/** For every point, the k nearest other points among those with reference[i] != 0, nearest
    first (k per point, row-major; k must be at least 1 and less than the number of reference
    points). A uniform grid of buckets of about two points each is searched ring by ring, so the
    cost is about linear in the number of points. */
std::vector<int> nearestNeighbours(const std::vector<Point2d>& p, const std::vector<uchar>& reference, int k);

}}} // namespace cv::microdistort::detail

#endif
