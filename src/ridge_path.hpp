// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// The ridge path of the fit's normal equations: the residual and the trace of the hat matrix for
// every smoothing from one decomposition (internal).

#ifndef OPENCV_MICRODISTORT_RIDGE_PATH_HPP
#define OPENCV_MICRODISTORT_RIDGE_PATH_HPP

#include "opencv2/core/cvdef.h"
#include <Eigen/Core>

namespace cv {
namespace microdistort {
namespace detail {

/** Normal equations N beta = g, regularised as N + s R, in the layout
    [free head (M) | block x (kr) | block y (kr) | free tail]: the two blocks have the same Gram
    matrix G and the same regulariser E and are not coupled to each other, and the head and tail
    columns (together the free columns F) are not regularised. With C = G + E = L L^T and
    L^-1 G L^-T = Q T Q^T (T tridiagonal, eigenvalues in [0, 1]), G + s E = L Q ((1 - s) T + s I) Q^T L^T,
    so a block solve at any s is tridiagonal, and the free columns enter through a Schur complement
    of their size: O(kr m^2) per smoothing (m free columns) after about 4 kr^3 once, instead of a
    factorisation of the whole system per smoothing. Everything is on the Jacobi-equilibrated
    system (a congruence, which leaves the ridge path unchanged). */
struct RidgeSpectrum
{
    bool valid = false;     //!< false when C is too ill-conditioned to trust the transform
    double tt = 0;          //!< |t|^2 of the data
    Eigen::VectorXd diag;   //!< diagonal of T (kr)
    Eigen::VectorXd sub;    //!< subdiagonal of T
    Eigen::MatrixXd U[2];   //!< Q^T L^-1 (block rows of N at the free columns), kr x m, per block
    Eigen::VectorXd z[2];   //!< Q^T L^-1 (block part of g), per block
    Eigen::MatrixXd NFF;    //!< the free columns' part of N (m x m)
    Eigen::VectorXd gF;     //!< the free columns' part of g
};

/** The spectrum of N, g (layout above, M head columns, blocks of kr) with regulariser R (zero but
    for the blocks); tt = |t|^2. Not valid when the pivots of C fall below minPivot of the largest. */
CV_EXPORTS RidgeSpectrum ridgeSpectrum(const Eigen::MatrixXd& N, const Eigen::VectorXd& g, double tt,
                                       const Eigen::MatrixXd& R, int M, int kr, double minPivot);

/** The residual sum of squares |t - B beta|^2 and the trace of the hat matrix at smoothing s in
    [0, 0.5]. False when the system at s is not positive definite in the transformed coordinates (a
    direction neither the data nor the regulariser pins down): use a pivoted factorisation then. */
bool ridgePathAt(const RidgeSpectrum& sp, double s, double& rss, double& df);

}}} // namespace cv::microdistort::detail

#endif
