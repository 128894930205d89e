// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// The dense linear algebra that dominates a fit (internal): the Gram matrices of the normal
// equations, the products with the design and the lattice energy, and the factorisations of the
// normal matrices (Cholesky, pivoted LDLT, and the complete orthogonal decomposition of the
// rank-revealing fallback). Run by Eigen, compiled for the baseline and for AVX2 + FMA and
// AVX-512 and chosen at run time (dense_products.dispatch.cpp), so the fit does not depend on the
// flags the library was built with beyond the baseline.

#ifndef OPENCV_MICRODISTORT_DENSE_PRODUCTS_HPP
#define OPENCV_MICRODISTORT_DENSE_PRODUCTS_HPP

#include "opencv2/core/cvdef.h"
#include <Eigen/Core>
#include <vector>

namespace cv {
namespace microdistort {
namespace detail {

/** C += A^T A on the lower triangle of C (the strictly upper part is not touched). */
CV_EXPORTS void gramLowerUpdate(const Eigen::Ref<const Eigen::MatrixXd>& A, Eigen::Ref<Eigen::MatrixXd> C);

/** A^T A, both triangles (gramLowerUpdate() on zeros, then mirrored). */
CV_EXPORTS Eigen::MatrixXd gram(const Eigen::Ref<const Eigen::MatrixXd>& A);

/** A B, or A^T B when transposeA is set. */
CV_EXPORTS Eigen::MatrixXd product(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                                   bool transposeA = false);

/** Cholesky factor L (L L^T = M) in the lower triangle of the square M, from its lower triangle.
    @return false when M is not numerically positive definite (M is then partly overwritten). */
CV_EXPORTS bool choleskyInPlace(Eigen::Ref<Eigen::MatrixXd> M);

/** B := (L L^T)^-1 B for L from choleskyInPlace(). */
CV_EXPORTS void choleskySolveInPlace(const Eigen::Ref<const Eigen::MatrixXd>& L, Eigen::Ref<Eigen::MatrixXd> B);

/** LDLT with symmetric pivoting (Eigen's: P^T L D L^T P = M) factored in the caller's matrix. */
class CV_EXPORTS PivotedLdlt
{
public:
    /** Factors the lower triangle of the square M, which it overwrites and which must outlive it. */
    explicit PivotedLdlt(Eigen::Ref<Eigen::MatrixXd> M);
    /** False when the factorisation broke down (a non-finite or indefinite M). */
    bool succeeded() const { return ok_; }
    /** The pivots D, in the order of the pivoting. */
    Eigen::VectorXd pivots() const { return m_.diagonal(); }
    /** B := M^-1 B (D's pseudo-inverse where a pivot is zero). */
    void solveInPlace(Eigen::Ref<Eigen::MatrixXd> B) const;

private:
    Eigen::Ref<Eigen::MatrixXd> m_;
    std::vector<int> transpositions_;
    bool ok_ = false;
};

/** Minimum-norm least-squares solution of A X = B by a complete orthogonal decomposition whose rank
    treats pivots below `threshold` times the largest as zero; rank receives that rank. */
CV_EXPORTS Eigen::MatrixXd solveMinimumNormLeastSquares(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                                        const Eigen::Ref<const Eigen::MatrixXd>& B, double threshold,
                                                        int& rank);

}}} // namespace cv::microdistort::detail

#endif
