// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#ifndef OPENCV_MICRODISTORT_TEST_SUPPORT_ANCHORS_HPP
#define OPENCV_MICRODISTORT_TEST_SUPPORT_ANCHORS_HPP

// The parametric and interpolating alternatives ("anchors") GenericDistortion is measured against
// fitted on the same nodes: OpenCV's single-view calibrateCamera with 5/8/12/14
// coefficients, global polynomial warps of orders 3/5/7 and thin-plate-spline interpolation. Each
// maps distorted pixels to its own corrected frame (OpenCV: ideal pixels; warps and TPS: target
// units); the frame-free error compares them on equal terms. Used by the accuracy benchmark
// (bench/accuracy) and the pinned accuracy tests; gtest-free.

#include "opencv2/core.hpp"
#include "frame_free_error.hpp"

#include <string>
#include <vector>

namespace opencv_test {

//! Family of an anchor, for "best OpenCV model" and "best anchor of any kind".
enum AnchorFamily
{
    ANCHOR_FAMILY_OPENCV = 1,      //!< cv::calibrateCamera + cv::undistortPoints (500 iterations)
    ANCHOR_FAMILY_POLYNOMIAL = 2,  //!< global 2-D polynomial warp
    ANCHOR_FAMILY_TPS = 4,         //!< thin-plate-spline interpolation
    ANCHOR_FAMILY_ANY = 7,         //!< the anchors of the acceptance criteria
    /** The OpenCV fits undistorted with cv::undistortPoints' default 5 iterations: diagnostic rows
        that show the cost of the default; not in ANCHOR_FAMILY_ANY (inside the hull they tie with
        the 500-iteration rows to ~1e-6 px, and a tie would name a diagnostic as the best anchor). */
    ANCHOR_FAMILY_OPENCV_DEFAULT_UNDISTORT = 8
};

/** @brief A correction fitted on the nodes of one view: distorted pixel -> corrected point. */
class Anchor
{
public:
    virtual ~Anchor();
    //! Short identifier for tables and CSV, e.g. "opencv14", "poly7", "tps-gcv".
    virtual std::string name() const = 0;
    virtual AnchorFamily family() const = 0;
    /** @brief Fits on one view.
    @param objectPoints nodes on the target plane, target units.
    @param imagePoints the same nodes detected in the distorted image, px.
    @param imageSize image size, px.
    */
    virtual void fit(const std::vector<cv::Point2d>& objectPoints, const std::vector<cv::Point2d>& imagePoints,
                     cv::Size imageSize) = 0;
    //! Corrected positions of distorted pixels, in the anchor's own frame.
    virtual std::vector<cv::Point2d> correct(const std::vector<cv::Point2d>& distorted) const = 0;
    //! One-line summary of the last fit (node RMS, chosen smoothing, ...).
    virtual std::string fitSummary() const = 0;
};

/** @brief cv::calibrateCamera on a single view, corrected with cv::undistortPoints(..., P = K).

Start: f = 2 max(W, H), principal point at the image centre, flags CALIB_USE_INTRINSIC_GUESS |
CALIB_FIX_FOCAL_LENGTH | CALIB_FIX_ASPECT_RATIO (one fronto-parallel view cannot separate the
focal length from the target distance), plus CALIB_RATIONAL_MODEL for 8, + CALIB_THIN_PRISM_MODEL
for 12, + CALIB_TILTED_MODEL for 14 coefficients. The optimiser runs to 1000 iterations / DBL_EPSILON.
calibrateCamera works in float internally (node rounding ~4e-5 px RMS at 2448 px).
@param numCoefficients 5, 8, 12 or 14.
@param defaultUndistortCriteria false: undistortPoints with TermCriteria(COUNT + EPS, 500, 1e-14);
true: OpenCV's default (5 fixed-point iterations), itself a known source of error.
*/
cv::Ptr<Anchor> makeOpenCVAnchor(int numCoefficients, bool defaultUndistortCriteria = false);

/** @brief Global polynomial warp of total degree @p order, distorted pixel -> target plane.

Least squares (Householder QR) on coordinates normalised to [-1, 1] over the nodes' bounding
box. Order 3 is the cross-grating method of the paper's references.
*/
cv::Ptr<Anchor> makePolynomialAnchor(int order);

/** @brief Thin-plate spline, distorted pixel -> target plane, centred on every node.

\f$f(x) = \sum_j w_j \varphi(|x - x_j|) + a_0 + a_1 x + a_2 y\f$, \f$\varphi(r) = r^2 \log r\f$, minimising
\f$\sum_i |f(x_i) - y_i|^2 + \lambda\, w^T \Phi w\f$ on normalised coordinates (as the polynomial
warp). Solved in the null space of the affine side conditions through one eigendecomposition, so
\f$\lambda\f$ can be chosen by generalised cross-validation at no extra cost.
@param gcvSmoothing false: \f$\lambda = 0\f$ (interpolation of the nodes); true: \f$\lambda\f$
minimising GCV over a log grid (a small, data-driven smoothing that gives TPS its best chance).
*/
cv::Ptr<Anchor> makeThinPlateAnchor(bool gcvSmoothing);

/** @brief The anchors of the accuracy benchmark, in table order: opencv5, opencv8, opencv12, opencv14 (500
iterations in undistortPoints), the same four with OpenCV's default 5 iterations, poly3, poly5,
poly7, tps (lambda 0), tps-gcv. */
std::vector<cv::Ptr<Anchor>> makeAllAnchors();

/** @brief Score of one model on one scenario. */
struct ModelScore
{
    std::string model;        //!< model name
    int family;               //!< AnchorFamily, or 0 for GenericDistortion
    FrameFreeError error;     //!< frame-free error on the dense test points
    double fitSeconds;        //!< wall time of the fit, s
    std::string summary;      //!< fit summary
};

/** @brief Fits the anchors of makeAllAnchors() whose family is in @p familyMask on the nodes and
scores them on @p pts. Anchors whose fit throws get a score of +Inf and the exception message as
summary.
*/
std::vector<ModelScore> scoreAnchors(const std::vector<cv::Point2d>& objectPoints,
                                     const std::vector<cv::Point2d>& imagePoints, cv::Size imageSize,
                                     const DenseTestPoints& pts,
                                     int familyMask = ANCHOR_FAMILY_ANY | ANCHOR_FAMILY_OPENCV_DEFAULT_UNDISTORT);

/** @brief Fits GenericDistortion (the model under test, named "ours") on one view and scores it on @p pts.
@param params fitting parameters (GenericDistortion::Params() = every knob automatic).
@param objectPoints nodes on the target plane, target units, z = 0.
@param imagePoints the same nodes in the distorted image, px.
@param imageSize image size, px.
@param pts dense test points.
@param model optional output: the fitted model.
The summary lists the automatic choices (control radii, lattice, smoothing, COD).
*/
ModelScore scoreGenericDistortion(const cv::microdistort::GenericDistortion::Params& params,
                                  const std::vector<cv::Point3f>& objectPoints,
                                  const std::vector<cv::Point2d>& imagePoints, cv::Size imageSize,
                                  const DenseTestPoints& pts,
                                  cv::Ptr<cv::microdistort::GenericDistortion>* model = nullptr);

/** @brief Index of the score with the smallest RMS inside the hull among those whose family is in
@p familyMask (a combination of AnchorFamily); -1 if there is none. */
int bestScore(const std::vector<ModelScore>& scores, int familyMask);

} // namespace opencv_test

#endif // OPENCV_MICRODISTORT_TEST_SUPPORT_ANCHORS_HPP
