// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// Ridge-regularised linear least squares with a rank-revealing fallback (internal; exported only
// for the unit tests, the header is not installed).

#ifndef OPENCV_MICRODISTORT_REGULARIZED_SOLVE_HPP
#define OPENCV_MICRODISTORT_REGULARIZED_SOLVE_HPP

#include "opencv2/core/cvdef.h"
#include <Eigen/Core>

namespace cv {
namespace microdistort {
namespace detail {

/** Result of a regularised least-squares solve. */
struct LinearSolveInfo
{
    int rank = 0;               //!< numerical rank of the regularised normal matrix
    /** Reciprocal condition estimate of the regularised normal matrix after Jacobi equilibration
        (unit diagonal): smallest / largest LDLT pivot; 0 when LDLT found it not positive definite. */
    double rcond = 0;
    bool usedFallback = false;  //!< Cholesky failed or was ill-conditioned; a rank-revealing solve was used
};

/** Solves min |A x - b|^2 + lambda * x^T R x (R symmetric PSD, same size as x; empty R = identity)
    from its normal equations N = A^T A and rhs = A^T b: LDLT of the Jacobi-equilibrated
    N + lambda R, or, when that fails or its rcond is below 1e-12, a complete orthogonal
    decomposition of N + lambda R itself (rank threshold 1e-12 relative to the largest pivot), which
    gives the minimum-norm minimiser and resolves directions down to 1e-12 of the largest eigenvalue
    of N (1e-6 of the largest singular value of A). rhs may have several columns. Throws on
    mismatched sizes or lambda < 0. */
CV_EXPORTS Eigen::MatrixXd solveNormalRegularized(const Eigen::MatrixXd& N, const Eigen::MatrixXd& rhs, double lambda,
                                       const Eigen::MatrixXd& R, LinearSolveInfo* info = nullptr);

/** Whether solveNormalRegularized() solves this system without its rank-revealing fallback, found
    at the cost of the LDLT alone: for a caller that only needs to know. */
CV_EXPORTS bool solvesWithoutFallback(const Eigen::MatrixXd& N, const Eigen::MatrixXd& rhs, double lambda,
                                      const Eigen::MatrixXd& R);

/** Same, with the directions the system leaves undetermined given no weight: when the pivot ratio
    of the Jacobi-equilibrated N + lambda R is below minRcond, the minimum-norm solution in
    equilibrated units with that rank threshold. For downdated systems (N less the rows of held-out
    data), which may be singular while their rounding puts the pivots above 1e-12. */
CV_EXPORTS Eigen::MatrixXd solveNormalTruncated(const Eigen::MatrixXd& N, const Eigen::MatrixXd& rhs, double lambda,
                                                const Eigen::MatrixXd& R, double minRcond);

}}} // namespace cv::microdistort::detail

#endif
