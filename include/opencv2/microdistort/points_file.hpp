// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#ifndef OPENCV_MICRODISTORT_POINTS_FILE_HPP
#define OPENCV_MICRODISTORT_POINTS_FILE_HPP

#include "opencv2/core.hpp"

namespace cv {
namespace microdistort {

//! @addtogroup microdistort
//! @{

/** @brief Writes calibration nodes (target and image points of one or several views) to a file
that readCalibrationPoints() and the `calibrate` sample read.

The file is a cv::FileStorage file (YAML, JSON or XML, by the file name's extension) with one map:
@code{.yaml}
microdistort_points:
   format_version: 1
   image_size: [ 2448, 2048 ]        # width, height, px
   views:
      - object_points: !!opencv-matrix  # N x 2 CV_64F, target units (the z = 0 plane)
           ...
        image_points: !!opencv-matrix   # N x 2 CV_64F, px in the distorted image
           ...
@endcode
so that nodes from any detector (cross gratings, a chessboard detector of one's own) can be
written by hand or by a script.
@param filename output file.
@param objectPoints target nodes, as GenericDistortion::fit() takes them (planar, z = 0).
@param imagePoints image nodes, px, as GenericDistortion::fit() takes them.
@param imageSize size of the images the nodes were detected in.
@throws cv::Exception on the inputs fit() refuses (empty, mismatched, non-planar, non-finite), an
empty image size, or a file that cannot be opened.
@sa readCalibrationPoints, GenericDistortion::fit
*/
CV_EXPORTS_W void writeCalibrationPoints(const String& filename, InputArrayOfArrays objectPoints,
                                         InputArrayOfArrays imagePoints, Size imageSize);

/** @brief Reads calibration nodes written by writeCalibrationPoints() (or by hand in its format).
@param filename input file (YAML, JSON or XML).
@param objectPoints output: one N x 2 CV_64F matrix of target points per view (N x 3 when the file
holds three columns: fit() takes either).
@param imagePoints output: one N x 2 CV_64F matrix of image points per view.
@return the image size stored in the file.
@throws cv::Exception when the file cannot be opened, has no `microdistort_points` map, a
different format_version, or a view whose arrays are not N x 2 (object points: N x 2 or N x 3) with the
same N > 0.
@sa writeCalibrationPoints
*/
CV_EXPORTS_W Size readCalibrationPoints(const String& filename, OutputArrayOfArrays objectPoints,
                                        OutputArrayOfArrays imagePoints);

//! @}

}} // namespace cv::microdistort

#endif // OPENCV_MICRODISTORT_POINTS_FILE_HPP
