// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// Homographies (internal): applying one to a point, and the first-order fields of one near the
// identity, which are the ideal frame's gauge.

#ifndef OPENCV_MICRODISTORT_HOMOGRAPHY_HPP
#define OPENCV_MICRODISTORT_HOMOGRAPHY_HPP

#include "opencv2/core/matx.hpp"
#include "opencv2/core/types.hpp"

namespace cv {
namespace microdistort {
namespace detail {

/** H p after the homogeneous division. */
inline Point2d applyHomography(const Matx33d& H, Point2d p)
{
    const double w = H(2, 0) * p.x + H(2, 1) * p.y + H(2, 2);
    return Point2d((H(0, 0) * p.x + H(0, 1) * p.y + H(0, 2)) / w, (H(1, 0) * p.x + H(1, 1) * p.y + H(1, 2)) / w);
}

/** The 8 infinitesimal homographies at point p (x and y rows): the displacements of p by a small
    change of each of the entries h0..h7 of a homography near the identity. */
inline void homographyRows(Point2d p, double* hx, double* hy)
{
    const double rx[8] = { 1, 0, p.x, p.y, 0, 0, -p.x * p.x, -p.x * p.y };
    const double ry[8] = { 0, 1, 0, 0, p.x, p.y, -p.x * p.y, -p.y * p.y };
    for (int k = 0; k < 8; k++)
    {
        hx[k] = rx[k];
        hy[k] = ry[k];
    }
}

}}} // namespace cv::microdistort::detail

#endif
