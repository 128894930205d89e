// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// Everything a fitted GenericDistortion holds, as persisted (internal).

#ifndef OPENCV_MICRODISTORT_MODEL_STATE_HPP
#define OPENCV_MICRODISTORT_MODEL_STATE_HPP

#include "opencv2/microdistort/generic_distortion.hpp"
#include "distortion_model.hpp"
#include "target_offsets.hpp"
#include "selection_spread.hpp"

namespace cv {
namespace microdistort {
namespace detail {

/** One view of the target: nodes on the plane and where they were detected. */
struct ViewData
{
    std::vector<Point2d> target;   //!< z = 0 plane, target units
    std::vector<Point2d> image;    //!< distorted image, px
};

/** The fitted model and what the user can inspect about the fit. */
struct ModelState
{
    GenericDistortion::Params params;
    DistortionModel model;
    TargetOffsets targetOffsets;         //!< the target's misplaced rows and columns, as estimated
    std::vector<Matx33d> homographies;   //!< target -> ideal frame (px), one per view (of the corrected target)
    std::vector<Mat> residuals;          //!< per view, N x 1 CV_64FC2, observed - predicted from the corrected target (px)
    std::vector<Mat> inlierMasks;        //!< per view, N x 1 CV_8U, 1 for a node the model was fitted to
    bool reliable = true;                //!< the fit passed its checks (the report says which failed)
    double rms = 0;
    double cvError = 0;
    double smoothing = 0;                //!< chosen ridge weight
    bool centerFallback = false;
    Point2d centerStdDev;                //!< standard deviation of the COD (px), 0 when it was not refined
    std::vector<Point2d> nodeHull;       //!< convex hull of the used nodes in the ideal frame (px)
    SelectionSpread selectionSpread;     //!< how far the candidates scored as well as the model correct from it
    std::string report;

    bool empty() const { return model.empty(); }
};

}}} // namespace cv::microdistort::detail

#endif
