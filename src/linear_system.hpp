// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// The linear part of the fit at fixed nonlinear parameters: its structured design and normal
// equations (internal).

#ifndef OPENCV_MICRODISTORT_LINEAR_SYSTEM_HPP
#define OPENCV_MICRODISTORT_LINEAR_SYSTEM_HPP

#include "opencv2/core/cvdef.h"
#include <Eigen/Core>

namespace cv {
namespace microdistort {
namespace detail {

/** Normal equations of the linear part at a fixed Theta. Rows of the data are the x residuals of
    every node, then the y residuals. The 2N x P design B is not stored: it is the block matrix
        [ Sx_radial  A  0  Sx_tail ]
        [ Sy_radial  0  A  Sy_tail ]
    in the reduced parameter layout [radial (M) | lattice x (kr) | lattice y (kr) | tail (q)], with A
    the kernel matrix of the lattice on the side-condition null space (a lattice weight for x acts
    only on x rows, one for y only on y rows), and the products with it are taken block by block. */
struct CV_EXPORTS LinearSystem
{
    Eigen::VectorXd t;      //!< 2N targets d - u (px): x of every node, then y
    Eigen::MatrixXd N;      //!< B^T B
    Eigen::VectorXd g;      //!< B^T t
    /** Radial and tail columns [radial (M) | tail (q)] of the x and y rows (N x (M + q)). */
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> Sx, Sy;
    Eigen::MatrixXd A;      //!< N x kr lattice columns
    int M = 0, kr = 0, q = 0;   //!< radial, reduced lattice (per coordinate) and tail columns

    int numNodes() const { return (int)t.size() / 2; }
    /** t - B beta: the data residuals at the weights beta. */
    Eigen::VectorXd residual(const Eigen::VectorXd& beta) const;
    /** B^T X for X with 2N rows (rows as in t). */
    Eigen::MatrixXd designTransposeTimes(const Eigen::Ref<const Eigen::MatrixXd>& X) const;
    /** X -= B Y for Y with P rows. */
    void subtractDesignTimes(const Eigen::MatrixXd& Y, Eigen::Ref<Eigen::MatrixXd> X) const;
    /** Row r of B (rows as in t) into out (P entries). */
    void designRow(int r, double* out) const;

    /** Zeroes the radial columns that are rounding on every node (below 1e-13 of the largest). */
    void clearVanishingRadialColumns();
    /** Combinations T of the radial columns that are orthonormal on these nodes (radial columns
        times T); empty when there are fewer than 2 or they are not independent. */
    Eigen::MatrixXd orthonormalRadialBasis() const;
    /** Replaces the radial columns by their combinations T (no-op for an empty T). */
    void applyRadialBasis(const Eigen::MatrixXd& T);
    /** N and g from t, Sx, Sy and A. */
    void formNormalEquations();
};

}}} // namespace cv::microdistort::detail

#endif
