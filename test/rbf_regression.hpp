// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#ifndef OPENCV_MICRODISTORT_TEST_RBF_REGRESSION_HPP
#define OPENCV_MICRODISTORT_TEST_RBF_REGRESSION_HPP

// A general-purpose RBF regression built from the library's kernels, tail and side-condition
// basis (src/rbf.hpp) and its regularised solve: the unit tests of those parts fit known functions
// with it.

#include "../src/regularized_solve.hpp"

#include <Eigen/Core>

namespace opencv_test {

/** f: R^dim -> R^m (dim 1 or 2), f(x) = sum_j w_j phi(|x - c_j|) + p(x), sum_j w_j q(c_j) = 0 for
    every tail monomial q. fit() minimises sum_i |f(x_i) - y_i|^2 + smoothing * sum_j |w_j|^2 in the
    null-space form w = Z a (Z from SideConditionBasis, orthonormal, so |w| = |a|), solved from the
    design (the library's normal-equation solve, refined with residuals from the design). With
    centres = data and smoothing = 0 it interpolates; this requires
    tailDegree >= rbfMinTailDegree(kernel) (checked). With fewer centres than data it is a
    ridge-regularised least-squares regression (the ridge acts on the RBF weights only, never on the
    tail, so polynomials of the tail degree are reproduced exactly for any smoothing). */
class RBFRegression
{
public:
    struct Options
    {
        int kernel = 0;           //!< RBFKernel
        double shape = 0;         //!< eps for shaped kernels; <= 0 = rbfDefaultShape(kernel, mean nearest-neighbour distance of the centres)
        int tailDegree = 1;       //!< polynomial tail degree, -1 = none
        double smoothing = 0;     //!< ridge weight lambda >= 0 (absolute: the data term is a plain sum of squares)
    };

    /** X: N x dim data sites, Y: N x m values, C: K x dim centres (empty = X). */
    void fit(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y, const Eigen::MatrixXd& C, const Options& opt);
    /** Values at the rows of X: N x m. */
    Eigen::MatrixXd predict(const Eigen::MatrixXd& X) const;
    /** Gradient of output component `k` at x (length dim). */
    Eigen::VectorXd gradient(const Eigen::VectorXd& x, int k) const;

    const Eigen::MatrixXd& centres() const { return C_; }
    const Eigen::MatrixXd& weights() const { return W_; }        //!< K x m
    const Eigen::MatrixXd& tailCoefficients() const { return T_; } //!< q x m
    const cv::microdistort::detail::LinearSolveInfo& solveInfo() const { return info_; }
    double shape() const { return eps_; }

private:
    Options opt_;
    double eps_ = 0;
    Eigen::MatrixXd C_, W_, T_;
    cv::microdistort::detail::LinearSolveInfo info_;
};

} // namespace opencv_test

#endif
