// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// The fitted distortion model: forward evaluation with its Jacobian, the Newton inverse and the
// linear basis the fit and the uncertainty propagation use (internal).

#ifndef OPENCV_MICRODISTORT_DISTORTION_MODEL_HPP
#define OPENCV_MICRODISTORT_DISTORTION_MODEL_HPP

#include "opencv2/core.hpp"
#include "polynomial_field.hpp"
#include <string>
#include <vector>

namespace cv {
namespace microdistort {
namespace detail {

/** Largest image side a model takes (px): every map and lattice size then stays within int, and
    the CV_16SC2 maps cv::remap takes can address it. */
const int kMaxImageSide = 32768;

/** D(u) = u + n(u) delta(rho) + A(u), all in pixels at the interface; internally every length is
    in normalised units xn = (x - origin) / scale so that the systems are well scaled.

    Linear parameters ("full" layout, what basis() returns derivatives for):
      [ radial weights (M) | lattice weights x (K) | lattice weights y (K) | quadratic tail (0 or 2) |
        quartic tail (0 or 2) | polynomial field (polynomialTerms(polyDegree)) ].
    The lattice weights satisfy the side conditions sum w = 0, sum w c = 0 (no affine part: gauge),
    and for kernels of higher order (quintic) those of its order: sum w c c^T = 0.
    The quadratic tail is the thin-prism pair about the COD, P1 = (x^2 + y^2, 0), P2 = (0, x^2 + y^2);
    the quartic tail is its next order, Q1 = ((x^2 + y^2)^2, 0), Q2 = (0, (x^2 + y^2)^2); the four are
    OpenCV's thin-prism terms s1..s4 (about the COD).
    Decentring needs no terms of its own: its fields T1 = (2xy, x^2 + 3y^2), T2 = (3x^2 + y^2, 2xy)
    are 2 G2 + P2 and 2 G1 + P1, where G1 = (x^2, xy), G2 = (xy, y^2) are the first-order effect of
    the homography's perspective row (gauge). A COD shift Delta of a pure rho^3 field adds exactly
    P1 Delta_x + P2 Delta_y (modulo gauge and affine terms); the higher radial orders tell the two
    apart, weakly, so with the tail the COD is less well determined than the correction.
    The polynomial field (polynomial_field.hpp) is the lattice's alternative for slowly varying
    fields; it contains the thin-prism tail, so the two are not used together. */
struct CV_EXPORTS DistortionModel
{
    Size imageSize;
    Point2d origin;            //!< normalisation origin (image centre), px
    double scale = 1;          //!< normalisation scale, px per unit (max(W, H) / 2)
    Point2d center;            //!< COD, px

    int radialKernel = 1;                 //!< RBFKernel of delta
    double radialShape = 0;               //!< eps for shaped kernels (normalised units)
    std::vector<double> radii;            //!< control radii rho_j (normalised), M of them, all > 0
    std::vector<double> radialWeights;    //!< M weights

    int asymKernel = 0;                   //!< RBFKernel of the lattice field
    double asymShape = 0;
    Size lattice;                         //!< lattice size (cols x rows); Size() = none
    std::vector<Point2d> controlPoints;   //!< K lattice centres (normalised)
    std::vector<Vec2d> controlWeights;    //!< K vector weights

    bool useQuadratic = false;            //!< thin-prism tail present
    Vec2d quadratic;                      //!< coefficients of P1, P2 (normalised units)
    bool useQuartic = false;              //!< quartic thin-prism tail present
    Vec2d quartic;                        //!< coefficients of Q1, Q2 (normalised units)
    int polyDegree = 0;                   //!< degree of the polynomial field; 0 = none
    std::vector<PolyTerm> polyTerms;      //!< polynomialTerms(polyDegree, radial part present), set by setPolynomial()
    std::vector<double> polyCoeffs;       //!< one per term (normalised units)

    Mat covariance;   //!< covariance of the full linear parameters (px^2 scaled to normalised units), may be empty

    bool empty() const { return scale <= 0 || imageSize.area() == 0; }
    int numRadial() const { return (int)radii.size(); }
    int numControl() const { return (int)controlPoints.size(); }
    int numQuadratic() const { return useQuadratic ? 2 : 0; }
    int numQuartic() const { return useQuartic ? 2 : 0; }
    int numPolynomial() const { return (int)polyTerms.size(); }
    /** Number of tail coefficients (quadratic, quartic and polynomial), the last ones of the linear layout. */
    int numTail() const { return numQuadratic() + numQuartic() + numPolynomial(); }
    int numLinear() const { return numRadial() + 2 * numControl() + numTail(); }

    /** Sets imageSize, origin, scale (and the COD to the image centre). */
    void setImageSize(Size sz);
    /** Distance (normalised) from the COD to the farthest image corner. */
    double maxRadius() const;
    /** Places M control radii at rmax * j / M, j = 1..M (the quintic kernel with M >= 2: at
        rmax * j / (M - 1), j = 1..M-1, and 2 rmax), and sets the shape for shaped kernels; rmax
        (normalised) is at least maxRadius(). A polynomial field's terms follow
        (setPolynomial()), its coefficients reset. */
    void setRadii(int M, int kernel, double rmax = 0);
    /** Places a cols x rows lattice of control points over the image (corners included). */
    void setLattice(Size lat, int kernel);
    /** Sets the polynomial field's degree (0 = none, else 2..kMaxPolynomialDegree) and its terms for
        the radii present, coefficients 0. */
    void setPolynomial(int degree);

    /** The radial part delta(rho) and its derivative, both normalised; 0 at rho <= 1e-12. */
    void radialProfile(double rho, double& delta, double& ddelta) const;
    /** Forward model at a pixel. */
    Point2d forward(Point2d u) const;
    /** Forward model with its Jacobian dD/du. */
    Point2d forward(Point2d u, Matx22d& J) const;
    /** Newton inverse: u with D(u) = d to `tol` px in at most `maxIter` steps.
        @return false (and u = NaN) when it did not converge. */
    bool inverse(Point2d d, Point2d& u, int maxIter, double tol) const;
    /** Smallest det(dD/du) over the undistorted positions of the image, sampled on a grid of
        samplesPerSide^2 points over their bounding box (from the inverse of samplesPerSide points on
        each image border); -inf when one of those has no inverse. A lens keeps it near 1; at 0 the
        model folds, and part of the image has no undistorted position. */
    double minJacobianDeterminant(int samplesPerSide = 17) const;
    /** Bounding box of the image (px) and of the undistorted positions of samplesPerSide points on
        each image border, the points with an inverse; false when one of them has none. */
    bool borderIdealBox(Rect2d& box, int samplesPerSide = 17) const;
    /** Smallest det(dD/du) at the ideal-frame points u (px); +inf when there are none. */
    double minJacobianDeterminant(const std::vector<Point2d>& u) const;

    /** Derivatives of D(u) (pixels) w.r.t. the full linear parameters at pixel u: bx, by of length
        numLinear(). Without withLattice the lattice's 2 numControl() entries are not written
        (latticeKernel() gives them for many points at once). */
    void basis(Point2d u, double* bx, double* by, bool withLattice = true) const;
    /** The lattice's kernel column at n pixel points u: phi[k * n + i] is the derivative of D_x(u_i)
        (and of D_y(u_i)) w.r.t. the x (y) weight of control point k. */
    void latticeKernel(const Point2d* u, int n, double* phi) const;
    /** Writes the full linear parameter vector (length numLinear()). */
    void getLinear(double* p) const;
    /** Reads the full linear parameter vector (length numLinear()). */
    void setLinear(const double* p);
};

}}} // namespace cv::microdistort::detail

#endif
