// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// Cross-validation scores of the fit's linear part, from its normal equations (internal).

#ifndef OPENCV_MICRODISTORT_CROSS_VALIDATION_HPP
#define OPENCV_MICRODISTORT_CROSS_VALIDATION_HPP

#include "linear_system.hpp"
#include "model_state.hpp"
#include "regularized_solve.hpp"
#include "ridge_path.hpp"

namespace cv {
namespace microdistort {
namespace detail {

/** Held-out errors of the ridge-regularised weights of one problem, at the nonlinear parameters its
    LinearSystem was assembled at. Every score is RMS px per node of 2-D residuals, so a model at the
    noise scores about sqrt(2) sigma whatever the scheme. Holds references: the regulariser and the
    views must outlive it. */
class CV_EXPORTS CrossValidation
{
public:
    /** @param regulariser  R of the weights' solve (N + s R), reduced layout
        @param numNonlinear parameters refined outside the linear solve (they count as fitted)
        @param views        the views the systems' rows come from, in order */
    CrossValidation(const Eigen::MatrixXd& regulariser, int numNonlinear, const std::vector<ViewData>& views);

    /** Generalised cross-validation: sqrt(2 RSS / n) / (1 - (df + numNonlinear) / n) for n data rows
        and df the trace of the hat matrix; infinite when that denominator is below 0.05. */
    double gcvError(const LinearSystem& sys, double smoothing) const;
    /** The same from the spectrum of sys (ridgeSpectrum()); falls back to the direct formula when the
        spectrum is not valid. */
    double gcvError(const LinearSystem& sys, const RidgeSpectrum& spectrum, double smoothing) const;
    /** The ridge path of sys (ridge_path.hpp): the lattice's x and y blocks share their Gram matrix
        and regulariser. */
    RidgeSpectrum ridgeSpectrum(const LinearSystem& sys) const;
    /** k-fold cross-validation, folds drawn by node (the same folds for every system of as many
        nodes); throws when folds < 2. */
    double kfoldError(const LinearSystem& sys, double smoothing, int folds) const;
    /** Leave-one-view-out: each view's nodes predicted from the weights solved without them, after
        the best homography of that view (to first order: the residual less its projection on the 8
        infinitesimal homographies at the nodes' ideal positions), over the residual degrees of
        freedom, 2 n - 8 per view of n nodes. A model that fits what one view's corners share (their
        perspective, a detector's bias in that pose) does not carry over to the others, which node
        folds cannot see. */
    double viewFoldError(const LinearSystem& sys, double smoothing) const;

private:
    const Eigen::MatrixXd& R_;
    int numNonlinear_;
    const std::vector<ViewData>& views_;
};

}}} // namespace cv::microdistort::detail

#endif
