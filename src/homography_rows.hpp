// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// The ideal frame's gauge: the first-order fields of a homography (internal).

#ifndef OPENCV_MICRODISTORT_HOMOGRAPHY_ROWS_HPP
#define OPENCV_MICRODISTORT_HOMOGRAPHY_ROWS_HPP

#include "opencv2/core/types.hpp"

namespace cv {
namespace microdistort {
namespace detail {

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
