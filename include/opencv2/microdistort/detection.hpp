// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#ifndef OPENCV_MICRODISTORT_DETECTION_HPP
#define OPENCV_MICRODISTORT_DETECTION_HPP

#include "opencv2/core.hpp"

namespace cv {
namespace microdistort {

//! @addtogroup microdistort
//! @{

//! Contrast of the dots of refineDotCenters().
enum DotPolarity
{
    DOTS_DARK = 0,   //!< dark dots on a bright background
    DOTS_BRIGHT = 1  //!< bright dots on a dark background
};

/** @brief Refines the centres of the dots of a dot-grid target to sub-pixel accuracy, free of the
bias that uneven illumination gives thresholded blob centres.

Call it on the centres any detector found (cv::findCirclesGrid, cv::SimpleBlobDetector) and feed
the result to GenericDistortion::fit. Each centre is the centroid of the dot's contrast
\f$w = 1 - I / b\f$ (dark dots; \f$I / b - 1\f$ for bright ones) over a disc of radius
\f$1.25\,r + 2\f$ px about the current estimate, where \f$b\f$ is a plane fitted to the background
in the ring out to \f$1.65\,r + 5\f$ px. Dividing by the local background removes vignetting and
illumination gradients, which shift thresholded contours by a smooth field that a distortion fit
takes for distortion. On the rendered dot grids of the module's accuracy benchmark (25 px dots,
30 % vignetting) OpenCV's blob centres are off by 0.012 px RMS, about 0.009 px of it such a field;
the refined centres are off by 0.008 px RMS, all of it noise. The estimate is iterated because
the disc is centred on it; every effect that is symmetric about the true centre (blur, truncation
by the disc, an error in the background level) then cancels at the fixed point.

The result is the centroid of the dot's image. Under perspective this differs from the image of
the printed centre by about \f$r^2\f$ times the perspective row (about 1e-3 px for a 25 px dot at
a perspective of 2e-6 / px), nearly constant over a view, so the target homography absorbs it.

@param image single-channel image, CV_8U, CV_16U or CV_32F.
@param centers approximate dot centres, px (vector of Point2f or Point2d, or an N x 1 two-channel
or N x 2 one-channel CV_32F / CV_64F matrix); refined in place. A centre that cannot be refined
keeps its input value.
@param radius dot radius in the image, px (within 20 % is enough). The neighbourhood out to
\f$1.65\,r + 5\f$ px must hold only this dot and background: the dots must be at least
\f$2.65\,r + 5\f$ px apart.
@param polarity one of #DotPolarity.
@param criteria stops when the centre moves by less than criteria.epsilon px or after
criteria.maxCount iterations.
@param status optional output, CV_8U, one per centre: 1 refined; 0 left unchanged because the
window leaves the image, the dot has too little contrast (mean \f$w\f$ inside the dot below 0.05),
the background is not positive, or the centre moved by more than r / 2.
@return the number of refined centres.
*/
CV_EXPORTS_W int refineDotCenters(InputArray image, InputOutputArray centers, double radius,
                                  int polarity = DOTS_DARK,
                                  TermCriteria criteria = TermCriteria(TermCriteria::COUNT + TermCriteria::EPS, 10, 1e-4),
                                  OutputArray status = noArray());

//! @}

}} // namespace cv::microdistort

#endif // OPENCV_MICRODISTORT_DETECTION_HPP
