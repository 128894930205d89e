// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#ifndef OPENCV_MICRODISTORT_TEST_SUPPORT_FRAME_FREE_ERROR_HPP
#define OPENCV_MICRODISTORT_TEST_SUPPORT_FRAME_FREE_ERROR_HPP

// The frame-free accuracy measure of method.md: a perfect correction leaves only a homography
// between its output and the true ideal image (metrology calibrates it away with a scale bar), so
// the error of a correction is what remains after the best homography corrected -> truth. Every
// accuracy test and the accuracy benchmark use this one implementation.

#include "opencv2/microdistort.hpp"
#include "truths.hpp"

#include <string>
#include <vector>

namespace opencv_test {

/** @brief Residual of a correction after the best homography to the truth, px. */
struct FrameFreeError
{
    double rmsInside;     //!< RMS residual over the points inside the node hull (the points the homography is fitted to)
    double maxInside;     //!< max residual inside the node hull
    double rmsAll;        //!< RMS residual over all points (extrapolation outside the hull included)
    double maxAll;        //!< max residual over all points
    int numInside;        //!< number of points inside the hull
    int numAll;           //!< number of points
    int numNonFinite;     //!< corrected points that are NaN/Inf; any of them makes the max (and RMS) of its set +Inf
    cv::Matx33d homography; //!< the fitted homography, corrected px -> true ideal px
};

/** @brief Homography minimising the geometric residual sum_i |H(src_i) - dst_i|^2.

Normalised DLT (Hartley) for the start, then Gauss-Newton on the 8 free entries with step halving,
in normalised coordinates (an isotropic similarity of dst, so the minimiser is that of the pixel
residual), iterated to convergence. (cv::findHomography(..., 0) starts from the algebraic DLT
and refines it with at most 10 Levenberg-Marquardt iterations; this fit does not depend on that.)
@return H with H(2,2) = 1.
*/
cv::Matx33d fitHomographyGeometric(const std::vector<cv::Point2d>& src, const std::vector<cv::Point2d>& dst);

/** @brief Frame-free error of a correction.
@param corrected model output for the dense distorted test points, px.
@param ideal the true ideal positions of the same points, px.
@param insideHull 1 for the points inside the node hull: only those are used to fit the homography.
*/
FrameFreeError frameFreeError(const std::vector<cv::Point2d>& corrected, const std::vector<cv::Point2d>& ideal,
                              const std::vector<uchar>& insideHull);

//! Runs model->undistortPoints() over pts.distorted, then frameFreeError() against pts.ideal.
FrameFreeError frameFreeError(const cv::Ptr<cv::microdistort::GenericDistortion>& model, const DenseTestPoints& pts);

/** @brief How many test points have their frame-free error within 3 standard deviations of
model->computeUncertaintyMap() at their corrected position. Points corrected outside the image,
where the map says nothing, are left out. */
struct UncertaintyCoverage
{
    int inside = 0, coveredInside = 0;   //!< points inside the node hull, and those covered
    int all = 0, coveredAll = 0;         //!< every point mapped into the image, and those covered
};

/** @param homography the frame-free homography of the same correction (FrameFreeError::homography). */
UncertaintyCoverage uncertaintyCoverage(const cv::Ptr<cv::microdistort::GenericDistortion>& model,
                                        const DenseTestPoints& pts, const cv::Matx33d& homography, cv::Size imageSize);

//! One-line summary for failure messages, e.g. "inside hull: rms 0.0061 max 0.021 px (4000 pts); all: ...".
std::string describe(const FrameFreeError& e);

} // namespace opencv_test

#endif // OPENCV_MICRODISTORT_TEST_SUPPORT_FRAME_FREE_ERROR_HPP
