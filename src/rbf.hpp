// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// Radial basis function regression engine (internal). 1-D and 2-D, vector-valued, with an
// optional polynomial tail and its side conditions, ridge smoothing, exact interpolation when
// centres = data and smoothing = 0. The distortion model builds its design matrices from the
// same kernel and basis helpers. Exported (CV_EXPORTS) only so that the unit tests can reach
// them; the header is not installed.

#ifndef OPENCV_MICRODISTORT_RBF_HPP
#define OPENCV_MICRODISTORT_RBF_HPP

#include "opencv2/core/cvdef.h"
#include "regularized_solve.hpp"
#include <Eigen/Core>
#include <Eigen/QR>

namespace cv {
namespace microdistort {
namespace detail {

/** phi(r) for kernel `kernel` (an RBFKernel) and shape `eps` (used only by the shaped kernels).
    r >= 0. Thin plate is r^2 log r with phi(0) = 0. */
CV_EXPORTS double rbfPhi(int kernel, double r, double eps);

/** phi'(r) / r, the factor of the gradient: grad_x phi(|x - c|) = (x - c) * rbfPhiPrimeOverR(r).
    Returns a finite value at r = 0 for every kernel, chosen so that the product with x - c = 0 is
    the gradient there: the limit for the smooth kernels; 0 for thin plate (2 log r + 1 diverges,
    but the gradient tends to 0) and for linear (not differentiable at 0; 0 is a subgradient). */
CV_EXPORTS double rbfPhiPrimeOverR(int kernel, double r, double eps);

/** phi'(r) (1-D derivative, r >= 0; at r = 0 the right derivative, i.e. 1 for the linear kernel). */
CV_EXPORTS double rbfPhiPrime(int kernel, double r, double eps);

/** Smallest polynomial tail degree that makes interpolation with `kernel` well-posed (the kernel's
    order of conditional positive definiteness minus 1): -1 (no tail) for Gaussian and inverse
    multiquadric (positive definite), 0 for linear and multiquadric, 1 for thin plate and cubic,
    2 for quintic. Throws StsBadArg for an unknown kernel. */
CV_EXPORTS int rbfMinTailDegree(int kernel);

/** Short name of an RBFKernel for reports ("thin plate", "quintic", ...). */
CV_EXPORTS const char* rbfKernelName(int kernel);

/** True for kernels that need a shape parameter (Gaussian, multiquadric, inverse multiquadric). */
CV_EXPORTS bool rbfIsShaped(int kernel);

/** Default shape parameter for centres spaced `spacing` apart: eps = 1 / spacing for shaped kernels, 0 otherwise. */
CV_EXPORTS double rbfDefaultShape(int kernel, double spacing);

/** Number of monomials of total degree <= `degree` in `dim` dimensions (0 if degree < 0). */
CV_EXPORTS int polyTailSize(int dim, int degree);

/** Monomials of degree <= `degree` at the rows of X (N x dim, dim 1 or 2): N x polyTailSize(dim, degree).
    Order: 1, x, (y), x^2, xy, y^2, ... (graded). */
CV_EXPORTS Eigen::MatrixXd polyTail(const Eigen::MatrixXd& X, int degree);

/** Kernel matrix Phi(i, j) = phi(|X_i - C_j|): N x K. */
CV_EXPORTS Eigen::MatrixXd rbfDesign(const Eigen::MatrixXd& X, const Eigen::MatrixXd& C, int kernel, double eps);

/** Orthonormal basis Z (K x (K - q)) of the null space of polyTail(C, degree)^T: weights w = Z a
    satisfy the side conditions sum_j w_j p(C_j) = 0 for every tail monomial p. degree < 0 -> identity.
    Computed as the orthogonal complement in a column-pivoted QR of the K x q tail matrix; when the
    centres are not unisolvent for the tail (rank r < q, e.g. collinear centres with a linear tail
    in 2-D) Z has K - r columns. */
CV_EXPORTS Eigen::MatrixXd sideConditionNullspace(const Eigen::MatrixXd& C, int degree);

/** The same basis kept in factored form: Z = Q.rightCols(K - r) of the QR above, so that X Z is
    computed by applying the r Householder reflections of Q to X (O(rows K r)) instead of a dense
    product (O(rows K^2)). */
class CV_EXPORTS SideConditionBasis
{
public:
    SideConditionBasis() {}
    SideConditionBasis(const Eigen::MatrixXd& C, int degree);
    /** Z itself (K x (K - r)); identity for degree < 0. */
    const Eigen::MatrixXd& Z() const { return Z_; }
    /** X <- X Q in place for X with K columns (Q the orthogonal factor whose last columns are Z), so
        that X Z is X.rightCols(Z().cols()) afterwards. */
    void applyQ(Eigen::Ref<Eigen::MatrixXd> X) const;

private:
    bool identity_ = true;
    Eigen::MatrixXd Z_;
    // Q = I - V U: the r reflections in compact WY form (V = their vectors, U = T V^T), so that X Q
    // costs two rank-r products.
    Eigen::MatrixXd V_, U_;
};

/** General-purpose RBF regression f: R^dim -> R^m (dim 1 or 2),
    f(x) = sum_j w_j phi(|x - c_j|) + p(x),  sum_j w_j q(c_j) = 0 for every tail monomial q.
    fit() minimises sum_i |f(x_i) - y_i|^2 + smoothing * sum_j |w_j|^2 in the null-space form
    w = Z a (Z from sideConditionNullspace(), orthonormal, so |w| = |a|) with solveRegularized().
    With centres = data and smoothing = 0 it interpolates; this requires tailDegree >=
    rbfMinTailDegree(kernel) (checked). With fewer centres than data it is a ridge-regularised
    least-squares regression (the ridge acts on the RBF weights only, never on the tail, so
    polynomials of the tail degree are reproduced exactly for any smoothing). Coordinates should
    be normalised (order 1) for the tail to be well scaled. */
class CV_EXPORTS RBFRegression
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
    const LinearSolveInfo& solveInfo() const { return info_; }
    double shape() const { return eps_; }

private:
    Options opt_;
    double eps_ = 0;
    Eigen::MatrixXd C_, W_, T_;
    LinearSolveInfo info_;
};

}}} // namespace cv::microdistort::detail

#endif // OPENCV_MICRODISTORT_RBF_HPP
