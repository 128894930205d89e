// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#ifndef OPENCV_MICRODISTORT_TEST_SUPPORT_TRUTHS_HPP
#define OPENCV_MICRODISTORT_TEST_SUPPORT_TRUTHS_HPP

// Ground-truth distortion fields and synthetic calibration views for the accuracy tests and the
// accuracy benchmark. Everything is in pixels. A truth maps an ideal image point (the image a
// distortion-free optic would form) to the distorted (observed) point.
//
// Every truth is parameterised by the image size: centres of distortion, bump positions and
// widths are fractions of the image, radii are normalised by the half-diagonal s of the image, and
// the displacements scale with s. The corner magnitudes documented below (|distort(q) - q| at the
// four image corners q) hold for the default 2448x2048 image (s = 1595.9 px), the format of a
// 5 Mpx microscope camera; at another size they scale with s. test_helpers_selfcheck.cpp
// computes and asserts them.

#include "opencv2/core.hpp"

#include <string>
#include <vector>

namespace opencv_test {

//! Default image size of the truths: a 5 Mpx microscope camera.
inline cv::Size defaultTruthImageSize() { return cv::Size(2448, 2048); }

/** @brief A known distortion field: ideal image pixels -> distorted image pixels. */
struct DistortionTruth
{
    virtual ~DistortionTruth();

    //! Short identifier, usable in test names and reports.
    virtual std::string name() const = 0;

    //! Forward model: ideal pixel -> distorted pixel.
    virtual cv::Point2d distort(cv::Point2d ideal) const = 0;

    /** @brief Inverse model: distorted pixel -> ideal pixel.

    Newton iterations with a central-difference Jacobian, started from the first-order guess
    d - (D(d) - d), until |D(u) - d| <= 1e-12 px or no further progress (double round-off of the
    pixel coordinates is ~5e-13 px). Throws if the iteration fails to reach 1e-9 px.
    */
    cv::Point2d undistort(cv::Point2d distorted) const;
};

//! The truths, in the order of makeTruth(); handy for parameterised tests.
enum TruthKind
{
    TRUTH_NONE = 0,        //!< makeNoDistortionTruth()
    TRUTH_RADIAL,          //!< makeRadialPolynomialTruth()
    TRUTH_DIVISION,        //!< makeDivisionTruth()
    TRUTH_BROWN_CONRADY,   //!< makeBrownConradyTruth()
    TRUTH_RATIONAL_PRISM,  //!< makeRationalThinPrismTruth()
    TRUTH_STRONG_BARREL,   //!< makeStrongBarrelTruth()
    TRUTH_RADIAL_BUMPS,    //!< makeRadialBumpsTruth()
    TRUTH_RADIAL_WAVES,    //!< makeRadialWavesTruth()
    TRUTH_KIND_COUNT
};

//! Scale of a truth: the half-diagonal of the image, px.
double halfDiagonal(cv::Size imageSize);

//! Centre of the image, px.
cv::Point2d imageCentre(cv::Size imageSize);

//! Creates the truth of the given kind for an image of the given size.
cv::Ptr<DistortionTruth> makeTruth(TruthKind kind, cv::Size imageSize = defaultTruthImageSize());

//! Every TruthKind, in order.
std::vector<TruthKind> allTruthKinds();

//! Identity (a distortion-free optic). Corner magnitude 0 px.
cv::Ptr<DistortionTruth> makeNoDistortionTruth();

/** @brief Radial polynomial (barrel) about a centre of distortion off the image centre.

\f$d = c + (u - c)(1 + k_1 r^2 + k_2 r^4 + k_3 r^6)\f$, \f$r = |u - c| / s\f$, with
k = (-4e-3, 1e-3, -2e-4) and c = image centre + (0.08, -0.07) s, i.e. (+128, -112) px.
Corner magnitudes at 2448x2048: 3.8 - 6.6 px.
*/
cv::Ptr<DistortionTruth> makeRadialPolynomialTruth(cv::Size imageSize = defaultTruthImageSize());

/** @brief Division model (pincushion) about an off-centre COD.

Defined by its inverse \f$u = c + (d - c) / (1 + \lambda r_d^2)\f$, \f$r_d = |d - c| / s\f$, with
lambda = 6e-3 and c = image centre + (-0.07, 0.065) s, i.e. (-112, +104) px; the forward model is
the closed-form root of the quadratic.
Corner magnitudes at 2448x2048: 7.1 - 12.8 px.
*/
cv::Ptr<DistortionTruth> makeDivisionTruth(cv::Size imageSize = defaultTruthImageSize());

/** @brief Division model about @p centre with its own @p lambda (radii normalised by @p scalePx);
lambda < 0 is a barrel: the ideal radius of the distorted radius s is s / (1 + lambda). */
cv::Ptr<DistortionTruth> makeDivisionTruth(const std::string& name, cv::Point2d centre, double scalePx, double lambda);

/** @brief Equidistant projection of a pinhole image about @p centre, \f$r_d = f \arctan(r_u / f)\f$: the
barrel of a fisheye, whose diagonal field of view is 2 r / f for a distorted corner radius r. */
cv::Ptr<DistortionTruth> makeEquidistantTruth(const std::string& name, cv::Point2d centre, double focalPx);

/** @brief The stress benchmark's strong division barrel, "division 25 %": lambda -0.2 about a COD
(-40, 30) px from the image centre (at the default size; the offset scales with the half-diagonal). */
cv::Ptr<DistortionTruth> makeStrongDivisionTruth(cv::Size imageSize);

/** @brief The stress benchmark's equidistant profile of @p fovDeg degrees diagonal field of view,
"equidistant F deg", about a COD (20, 10) px from the image centre (scaled as makeStrongDivisionTruth()). */
cv::Ptr<DistortionTruth> makeWideAngleTruth(cv::Size imageSize, double fovDeg);

/** @brief makeRadialPolynomialTruth() + local bumps, as from a target that is not flat.

Gaussian vector bumps of sigma widthPx / 2 on a jittered grid of spacing 3 widthPx over the image,
amplitudes 0.2 - 0.5 px in random directions drawn from @p seed.
*/
cv::Ptr<DistortionTruth> makeLocalBumpsTruth(cv::Size imageSize, double widthPx, uint64 seed);

/** @brief OpenCV's distortion formula (k1..k6, p1, p2, s1..s4; no tilt) in pixel terms.

\f$x = (u - p) / f\f$ is distorted by the formula of cv::projectPoints and mapped back to pixels as
\f$d = p + f x'\f$. @p coefficients holds (k1, k2, p1, p2, k3, k4, k5, k6, s1, s2, s3, s4), the order
of OpenCV's distCoeffs; fewer values mean zeros for the rest.
*/
cv::Ptr<DistortionTruth> makeOpenCVModelTruth(const std::string& name, cv::Point2d principalPoint, double focalPx,
                                              const std::vector<double>& coefficients);

/** @brief Brown-Conrady: radial k1, k2 + tangential (decentring) p1, p2.

makeOpenCVModelTruth() with f = 1.25 s, principal point = image centre + (0.07, 0.05) s
(+112, +80 px), k1 = -0.012, k2 = 0.0025, p1 = 6e-4, p2 = -4e-4. The tangential part alone is
0.8 - 2.7 px at the corners.
Corner magnitudes at 2448x2048: 8.1 - 13.6 px.
*/
cv::Ptr<DistortionTruth> makeBrownConradyTruth(cv::Size imageSize = defaultTruthImageSize());

/** @brief Rational radial + thin prism + tangential: OpenCV's 12-coefficient formula.

makeOpenCVModelTruth() with f = 1.25 s, principal point = image centre + (-0.06, -0.075) s
(-96, -120 px), k = (0.03, -0.006, 0.001, 0.039, -0.004, 0.0008), p1 = -3e-4, p2 = 5e-4,
s = (4e-4, -1e-4, -3e-4, 1.5e-4).
Corner magnitudes at 2448x2048: 7.5 - 13.1 px.
*/
cv::Ptr<DistortionTruth> makeRationalThinPrismTruth(cv::Size imageSize = defaultTruthImageSize());

/** @brief Strong barrel about a centre of distortion far off the image centre.

Radial polynomial with k = (-5e-3, 0, 0) and c = image centre + (0.25, -0.19) s, i.e. (+399, -303)
px, so the image corners sit at very different radii.
Corner magnitudes at 2448x2048: 2.6 - 18.1 px.
*/
cv::Ptr<DistortionTruth> makeStrongBarrelTruth(cv::Size imageSize = defaultTruthImageSize());

/** @brief makeRadialPolynomialTruth() + smooth non-parametric asymmetric bumps.

Adds four Gaussian vector bumps \f$a_j \exp(-|u - x_j|^2 / 2\sigma_j^2)\f$ with |a_j| = 0.5 - 0.85 px
and sigma_j = 0.14 - 0.2 s (220 - 320 px), far enough apart that the bump field stays within
0.3 - 1 px at its peak. The radial part is exactly makeRadialPolynomialTruth(imageSize).
Corner magnitudes at 2448x2048: 3.8 - 6.5 px.
*/
cv::Ptr<DistortionTruth> makeRadialBumpsTruth(cv::Size imageSize = defaultTruthImageSize());

/** @brief makeRadialPolynomialTruth() + low-frequency waves.

Adds three plane waves \f$a_j \sin(2\pi\, k_j \cdot u / s + \phi_j)\f$ with |a_j| = 0.25 - 0.4 px and
0.45 - 0.7 cycles per s (one to two periods across the image); the wave field peaks within
0.3 - 1 px. The radial part is exactly makeRadialPolynomialTruth(imageSize).
Corner magnitudes at 2448x2048: 3.6 - 6.8 px.
*/
cv::Ptr<DistortionTruth> makeRadialWavesTruth(cv::Size imageSize = defaultTruthImageSize());

//! |distort(q) - q| at the four image corners q = (0,0), (W-1,0), (0,H-1), (W-1,H-1), px.
std::vector<double> cornerMagnitudes(const DistortionTruth& truth, cv::Size imageSize);

/** @brief One synthetic view of a planar grid target. */
struct SyntheticView
{
    std::vector<cv::Point3f> objectPoints;   //!< nodes in target units, z = 0 (integer multiples of targetPitch: exact in float)
    std::vector<cv::Point2d> objectPoints2d; //!< the same nodes as 2-D points
    std::vector<cv::Point>   gridIndex;      //!< (column, row) of each node on the target
    std::vector<cv::Point2d> idealPoints;    //!< exact ideal image positions H(a), px
    std::vector<cv::Point2d> imagePoints;    //!< distorted + Gaussian noise, px (what a detector reports)
    cv::Matx33d homography;                  //!< target units -> ideal image px
    double targetPitch;                      //!< pitch of the target in target units
};

/** H p after the homogeneous division. */
cv::Point2d applyHomography(const cv::Matx33d& H, cv::Point2d p);

/** applyHomography() of each point. */
std::vector<cv::Point2d> applyHomography(const cv::Matx33d& H, const std::vector<cv::Point2d>& p);

//! Pitch of the synthetic target in target units (think µm).
const double kTargetPitch = 50.0;

/** @brief The exact inverse of a truth on a lattice (one node beyond each image border, two beyond
the far ones) and Catmull-Rom bicubic interpolation in between: per-pixel Newton inversions would
dominate the rendering of an image. The displacement is interpolated, so the identity is
reproduced exactly; on a 4 px lattice the interpolation error is below 2e-7 px for the truths
above at 2448x2048. */
class InverseLattice
{
public:
    InverseLattice(const DistortionTruth& truth, cv::Size imageSize, double step);
    //! Ideal position of distorted point d, px.
    cv::Point2d operator()(cv::Point2d d) const;
    //! CV_64FC2 map of the ideal position of every pixel of an image of @p size.
    cv::Mat idealOfPixels(cv::Size size) const;

private:
    double step_;
    cv::Mat disp_;
};

/** @brief The truth's own undistortion map for cv::remap: CV_32FC2, for every pixel of the true ideal
frame its distorted position. */
cv::Mat undistortionMap(const DistortionTruth& truth, cv::Size size);

/** @brief Synthesises the nodes of a planar grid seen through @p truth.

The target (pitch kTargetPitch units) overfills the field of view. It maps to the ideal image by
H = T(image centre + random sub-pitch phase) * P * R(rotationRad) * S(pitchPx / kTargetPitch),
where P adds the perspective row (g, 1) in image-centred pixels, g = perspective * (0.8, -0.6)
(1/px); the default 2e-6 changes the local pitch by ~0.25 % from centre to border. Nodes are
distorted by the truth; those whose noise-free distorted position lies within @p borderPx of the
image border are dropped; then N(0, sigmaPx) noise is added to each coordinate. Nodes are in
row-major grid order. About 500 nodes at pitch 100 px on 2448x2048.
*/
SyntheticView makeGridView(const DistortionTruth& truth, cv::Size imageSize, double pitchPx, double sigmaPx,
                           cv::RNG& rng, double borderPx = 8, double rotationRad = 0.01, double perspective = 2e-6);

/** @brief Dense test points with known truth, for the frame-free error. */
struct DenseTestPoints
{
    std::vector<cv::Point2d> distorted;  //!< regular grid over the whole distorted image (both borders included), px
    std::vector<cv::Point2d> ideal;      //!< their true ideal positions truth.undistort(distorted), px
    std::vector<uchar>       insideHull; //!< 1 where the point lies inside (or on) the convex hull of the nodes
};

/** @brief Dense points over the whole image with their true ideal positions.
@param truth the distortion.
@param imageSize image size; the grid spans [0, W-1] x [0, H-1].
@param nodes detected nodes (distorted image, px) whose convex hull defines DenseTestPoints::insideHull.
@param stepPx grid step, px.
*/
DenseTestPoints makeDenseTestPoints(const DistortionTruth& truth, cv::Size imageSize,
                                    const std::vector<cv::Point2d>& nodes, double stepPx = 32);

} // namespace opencv_test

#endif // OPENCV_MICRODISTORT_TEST_SUPPORT_TRUTHS_HPP
