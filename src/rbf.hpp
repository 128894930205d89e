// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// Radial basis functions (internal): the kernels and their derivatives, the polynomial tail and
// the null-space basis of its side conditions, from which the distortion model builds its design
// matrices. What the unit tests reach is exported (CV_EXPORTS); the header is not installed.

#ifndef OPENCV_MICRODISTORT_RBF_HPP
#define OPENCV_MICRODISTORT_RBF_HPP

#include "opencv2/core/cvdef.h"
#include <Eigen/Core>
#include <Eigen/QR>

#include <utility>
#include <vector>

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
const char* rbfKernelName(int kernel);

/** True for kernels that need a shape parameter (Gaussian, multiquadric, inverse multiquadric). */
CV_EXPORTS bool rbfIsShaped(int kernel);

/** Default shape parameter for centres spaced `spacing` apart: eps = 1 / spacing for shaped kernels, 0 otherwise. */
CV_EXPORTS double rbfDefaultShape(int kernel, double spacing);

/** Number of monomials of total degree <= `degree` in `dim` dimensions (0 if degree < 0). */
CV_EXPORTS int polyTailSize(int dim, int degree);

/** Exponents (x power, y power) of the monomials of polyTail, in its order. */
CV_EXPORTS std::vector<std::pair<int, int> > polyTailExponents(int dim, int degree);

/** Monomials of degree <= `degree` at the rows of X (N x dim, dim 1 or 2): N x polyTailSize(dim, degree).
    Order: 1, x, (y), x^2, xy, y^2, ... (graded). */
CV_EXPORTS Eigen::MatrixXd polyTail(const Eigen::MatrixXd& X, int degree);

/** Kernel matrix Phi(i, j) = phi(|X_i - C_j|): N x K. */
CV_EXPORTS Eigen::MatrixXd rbfDesign(const Eigen::MatrixXd& X, const Eigen::MatrixXd& C, int kernel, double eps);

/** Orthonormal basis Z (K x (K - q)) of the null space of polyTail(C, degree)^T: weights w = Z a
    satisfy the side conditions sum_j w_j p(C_j) = 0 for every tail monomial p; degree < 0 gives
    the identity. Computed as the orthogonal complement in a column-pivoted QR of the K x q tail
    matrix; when the centres are not unisolvent for the tail (rank r < q, e.g. collinear centres
    with a linear tail in 2-D) Z has K - r columns. Kept in factored form, Z = Q.rightCols(K - r),
    so that X Z is computed by applying the r Householder reflections of Q to X (O(rows K r))
    instead of a dense product (O(rows K^2)). */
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

}}} // namespace cv::microdistort::detail

#endif // OPENCV_MICRODISTORT_RBF_HPP
