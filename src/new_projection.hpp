// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// The output projection of the corrected image (internal): from output pixels to the ideal frame,
// the optimal projection in the sense of cv::getOptimalNewCameraMatrix, and the projection onto a
// view's target plane.

#ifndef OPENCV_MICRODISTORT_NEW_PROJECTION_HPP
#define OPENCV_MICRODISTORT_NEW_PROJECTION_HPP

#include "distortion_model.hpp"

namespace cv {
namespace microdistort {
namespace detail {

/** Ideal-frame point u of output pixel (x, y): Pinv (x, y, 1) after the homogeneous division.
    @return false on the horizon of P (w = 0), where the pixel has no ideal point. */
inline bool outputToIdeal(const Matx33d& Pinv, double x, double y, Point2d& u)
{
    const double w = Pinv(2, 0) * x + Pinv(2, 1) * y + Pinv(2, 2);
    if (w == 0)
        return false;
    u.x = (Pinv(0, 0) * x + Pinv(0, 1) * y + Pinv(0, 2)) / w;
    u.y = (Pinv(1, 0) * x + Pinv(1, 1) * y + Pinv(1, 2)) / w;
    return true;
}

/** Homography P (ideal frame -> output image) in the sense of cv::getOptimalNewCameraMatrix:
    alpha = 0 keeps only valid pixels, alpha = 1 keeps every source pixel. The image border (and an
    interior grid) is undistorted with model.inverse; the inner rectangle is bounded by the innermost
    point of each undistorted side, the outer one is the bounding box; their corners are interpolated
    by alpha and mapped onto pixels [0, newSize.width - 1] x [0, newSize.height - 1], with separate
    x and y scales (as OpenCV's fx, fy). newSize at least 2 x 2 (the caller maps Size() to the image size). */
CV_EXPORTS Matx33d optimalNewProjection(const DistortionModel& model, double alpha, Size newSize);

/** Homography P (ideal frame -> output image) under which the output is the plane of the view
    with homography H (target -> ideal frame), scaled: q = s a + t for the target point a. s =
    pixelsPerUnit, or where it is <= 0 the ideal frame's px per target unit at the image centre
    (the square root of |det| of H's Jacobian there). t puts the target point seen at the ideal
    image centre at the output centre. */
Matx33d planeProjection(const Matx33d& H, Size imageSize, double pixelsPerUnit, Size newSize);

}}} // namespace cv::microdistort::detail

#endif
