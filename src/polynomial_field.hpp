// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// The global polynomial field of the asymmetric part, the alternative to the control lattice for
// fields that vary slowly over the whole image (internal).

#ifndef OPENCV_MICRODISTORT_POLYNOMIAL_FIELD_HPP
#define OPENCV_MICRODISTORT_POLYNOMIAL_FIELD_HPP

#include "opencv2/core/cvdef.h"
#include <vector>

namespace cv {
namespace microdistort {
namespace detail {

/** Highest degree of the polynomial field (Params::polynomialDegree). */
const int kMaxPolynomialDegree = 10;

/** One term of the field: the Legendre product P_a(x) P_b(y) in coordinate `comp` (0 = x, 1 = y). */
struct PolyTerm
{
    int comp, a, b;
};

/** Terms of the field of `degree`: A(x, y) = sum_t c_t e_comp P_a(x) P_b(y) over 2 <= a + b <= degree,
    (x, y) the model's normalised coordinates (origin at the image centre, so the field does not move
    with the COD), in the order of total degree, then a descending, x before y. Legendre products
    keep a degree-8 field's normal equations well conditioned on the image, where monomials would
    not. The directions that belong to other parts are left out: the homography's first-order
    perspective fields (x^2, xy) and (xy, y^2) (with the affine part, its gauge), by dropping the
    y terms P_1 P_1 and P_0 P_2; and, with `withRadial` (a radial part is present), the radially
    symmetric cubic (x^3 + x y^2, x^2 y + y^3), the radial part's rho^3 (exactly so for the cubic
    kernel, whose outermost radius gives -2 rho^3 over the image), by dropping the y term P_0 P_3.
    Empty below degree 2. */
CV_EXPORTS std::vector<PolyTerm> polynomialTerms(int degree, bool withRadial);

/** Number of terms of polynomialTerms(degree, withRadial): (d + 1)(d + 2) - 8 for d >= 3, one
    less with a radial part. */
int numPolynomialTerms(int degree, bool withRadial);

/** P_0 .. P_d at x, and with dP (and d2P) not null their first (and second) derivatives. */
CV_EXPORTS void legendreSeries(double x, int d, double* P, double* dP, double* d2P);

/** Constants K_3 .. K_d of a bound on the field's third derivative, for the Newton remainder bound:
    for unit vectors e1, e2, e3, |A'''(u)[e1, e2, e3]| <= sum_n K_n R^(n - 3) with
    R = max(1, |x|, |y|). Index n of the result (entries 0..2 are 0). Each Legendre derivative is
    bounded by the sum of the absolute values of its monomial coefficients times R^(its degree),
    and each term of total degree n contributes |c_t| sum_i C(3, i) |P_a^(i)| |P_b^(3 - i)|. */
std::vector<double> polynomialThirdDerivativeBound(int degree, const std::vector<PolyTerm>& terms,
                                                  const std::vector<double>& coeffs);

}}} // namespace cv::microdistort::detail

#endif
