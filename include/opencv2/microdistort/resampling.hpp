// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#ifndef OPENCV_MICRODISTORT_RESAMPLING_HPP
#define OPENCV_MICRODISTORT_RESAMPLING_HPP

#include "opencv2/core.hpp"

namespace cv {
namespace microdistort {

//! @addtogroup microdistort
//! @{

//! Interpolations of the module beyond cv::InterpolationFlags.
enum ResamplingInterpolation
{
    /** Cubic B-spline interpolation at the exact map coordinates (remapBSpline()). Accepted as the
    interpolation of GenericDistortion::undistortImage(). */
    INTER_CUBIC_BSPLINE = 256
};

/** @brief Resamples an image at the exact coordinates of a map, by cubic B-spline interpolation.

The same role as cv::remap: dst(x, y) = src(map_x(x, y), map_y(x, y)). cv::remap rounds the
coordinates to 1/32 px before it interpolates, whatever the interpolation, and for image
correlation (DIC) that rounding alone makes a rigid translation show strain. Here the coordinates
are used as given: src is interpolated by the cubic B-spline that passes through its pixels
(exact interpolation, C2-continuous), with weights computed from the coordinates in floating point.

Where (x, y) falls outside the image:
- cv::BORDER_CONSTANT: a point in the pixel area of the image, [-1/2, cols - 1/2) x [-1/2, rows - 1/2),
  is interpolated (the spline of the image mirrored about its border pixels); any other point
  takes borderValue, and so does a non-finite coordinate;
- cv::BORDER_REFLECT_101: the coordinate is mirrored about the border pixels into the image, so the
  spline is that of the mirrored image everywhere;
- cv::BORDER_REPLICATE: the coordinate is clamped to [0, cols - 1] x [0, rows - 1].

Cost: one pass over src to compute the spline's coefficients (stored as CV_32F), then 16 taps
per output pixel; rows in parallel.

@param src image: CV_8U, CV_16U or CV_32F, 1 to 4 channels.
@param dst output image: of map1's size, src's type.
@param map1 CV_32FC2 map of (x, y) points, or CV_32FC1 map of x with map2 of y (as
GenericDistortion::initUndistortRectifyMap writes them with CV_32FC2 or CV_32FC1).
@param map2 CV_32FC1 map of y, or empty with a CV_32FC2 map1.
@param borderMode cv::BORDER_CONSTANT, cv::BORDER_REPLICATE or cv::BORDER_REFLECT_101.
@param borderValue value of the points outside the image under cv::BORDER_CONSTANT.
@throws cv::Exception on an empty src or one of another depth or more than 4 channels, a map of
another type (CV_16SC2 maps are already rounded to 1/32 px), maps of different sizes, or another
border mode.
@sa cv::remap, GenericDistortion::undistortImage, GenericDistortion::initUndistortRectifyMap
*/
CV_EXPORTS_W void remapBSpline(InputArray src, OutputArray dst, InputArray map1, InputArray map2,
                               int borderMode = BORDER_CONSTANT, const Scalar& borderValue = Scalar());

//! @}

}} // namespace cv::microdistort

#endif // OPENCV_MICRODISTORT_RESAMPLING_HPP
