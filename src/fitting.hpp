// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// Fitting: initialisation (paper's steps), joint refinement by variable projection, and
// automatic model selection by cross-validation (internal).

#ifndef OPENCV_MICRODISTORT_FITTING_HPP
#define OPENCV_MICRODISTORT_FITTING_HPP

#include "model_state.hpp"

namespace cv {
namespace microdistort {
namespace detail {

//! Fewest nodes per view: the homography (8) plus the COD (2) plus a margin for a minimal model.
const int kMinNodesPerView = 12;

/** Fits the whole model (all knobs fixed or chosen automatically as `params` says). Input views are
    already validated (>= kMinNodesPerView nodes, matching counts). With Params::rejectOutliers,
    nodes whose residuals depart from their neighbours' (scanOutliers()) are left out and the chosen
    configuration is refitted without them, up to twice (the whole selection once more when over
    1 % of the nodes went since it ran), unless more than a fifth of the nodes would go or a view
    would keep too few; ModelState::inlierMasks says which nodes the model used. With
    Params::estimateTargetOffsets, after the first selection, the offsets of the target's rows and
    columns that its residuals show (estimateTargetOffsets()) move the target points, and the
    chosen configuration is refitted to them (the whole selection when it chose no radial part);
    every later pass and the residuals use the target so corrected (ModelState::targetOffsets).
    ModelState::reliable is false when the model folds over the image, when its cross-validated
    error is beyond three times that of a model at the nodes' noise, or when the outliers were too
    many to reject; the report says which. */
ModelState fitGenericDistortion(const std::vector<ViewData>& views, Size imageSize,
                                const GenericDistortion::Params& params);

}}} // namespace cv::microdistort::detail

#endif
