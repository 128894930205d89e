// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#ifndef OPENCV_MICRODISTORT_GENERIC_DISTORTION_HPP
#define OPENCV_MICRODISTORT_GENERIC_DISTORTION_HPP

#include "opencv2/core.hpp"
#include "opencv2/imgproc.hpp"

namespace cv {
namespace microdistort {

//! @addtogroup microdistort
//! @{

/** @brief Radial basis function kernels \f$\varphi(r)\f$ used by the symmetric and asymmetric parts.

For the kernels with a shape parameter (Gaussian, multiquadric, inverse multiquadric) the shape
\f$\varepsilon\f$ is derived from the spacing of the centres, \f$r\f$ being measured in
normalised image units.
*/
enum RBFKernel
{
    RBF_AUTOMATIC = -1,           //!< for GenericDistortion::Params::asymmetricKernel only (default): #RBF_THIN_PLATE or #RBF_QUINTIC, whichever cross-validates better
    RBF_THIN_PLATE = 0,           //!< \f$r^2 \log r\f$ (the paper's kernel for the asymmetric part)
    RBF_CUBIC = 1,                //!< \f$r^3\f$ (default for the radial part: a natural cubic spline in 1-D)
    RBF_LINEAR = 2,               //!< \f$r\f$
    RBF_QUINTIC = 3,              //!< \f$r^5\f$ (a polyharmonic spline of order 3 in 2-D)
    RBF_GAUSSIAN = 4,             //!< \f$\exp(-(\varepsilon r)^2)\f$
    RBF_MULTIQUADRIC = 5,         //!< \f$\sqrt{1 + (\varepsilon r)^2}\f$
    RBF_INVERSE_MULTIQUADRIC = 6  //!< \f$1 / \sqrt{1 + (\varepsilon r)^2}\f$
};

/** @brief Generic lens distortion model learnt from a planar calibration target @cite li2018generic.

The forward model maps an ideal image point \f$u\f$ to the distorted (observed) point

\f[ d = D(u) = u + n\,\delta(\rho) + A(u), \qquad \rho = \lVert u - c \rVert,\; n = (u - c)/\rho \f]

where \f$c\f$ is the centre of distortion, \f$\delta\f$ a 1-D RBF over control radii (odd in
\f$\rho\f$, with \f$\delta'(0) = 0\f$ so that scale stays in the homography), and \f$A\f$ a 2-D vector
RBF over a lattice of control points with side conditions that exclude affine terms, plus a
tail: the thin-prism pair \f$\rho^2 (p_1, p_2)\f$ and, when the selection takes it, its quartic
order \f$\rho^4 (q_1, q_2)\f$ (\f$\rho\f$ about the COD). The target plane maps to
the ideal image by a homography \f$u = H(a)\f$ per view. The ideal frame coincides with the image
around the COD, so an ideal pixel is a pixel of the corrected image.

Typical use:
@code
Ptr<microdistort::GenericDistortion> model = microdistort::GenericDistortion::create();
double rms = model->fit(objectPoints, imagePoints, imageSize);
Mat map1, map2;
model->initUndistortRectifyMap(imageSize, CV_16SC2, map1, map2);
remap(distorted, corrected, map1, map2, INTER_LINEAR);
@endcode

Complexity of fit(): with N nodes and P linear parameters (radial radii + twice the lattice size
+ 4), one refinement step costs \f$O(N P^2 + P^3)\f$; model selection refines the lattice-free
candidates and screens the lattice sizes at fixed parameters (see fit()). undistortPoints()
costs one evaluation of the model and its Jacobian (\f$O(K)\f$) per point inside the image, where
an interpolated inverse (built once per model by fit() and read(), ~0.2 ms at 2448×2048) starts
it; a few outside.

The const methods are thread-safe.
*/
class CV_EXPORTS_W GenericDistortion : public Algorithm
{
public:
    /** @brief Fitting parameters. A value of 0 (or a negative value where noted) means "choose
    automatically from the data by cross-validation".
    */
    struct CV_EXPORTS_W_SIMPLE Params
    {
        CV_WRAP Params();

        //! Kernel of the radial part, one of #RBFKernel (default #RBF_CUBIC).
        CV_PROP_RW int radialKernel;
        //! Number of control radii of the radial part; 0 = automatic (default), -1 = no radial RBF.
        CV_PROP_RW int numControlRadii;
        /** Kernel of the asymmetric part, one of #RBFKernel; #RBF_AUTOMATIC (default) takes
        #RBF_THIN_PLATE or #RBF_QUINTIC, whichever cross-validates better. The lattice weights
        satisfy the side conditions of the kernel's order (quadratic for #RBF_QUINTIC, affine for
        #RBF_THIN_PLATE and #RBF_CUBIC), and the smoothing penalises the kernel's own energy (for
        the thin plate, the bending energy). On the smooth non-parametric truths of the module's
        accuracy benchmark the quintic's third-order energy leaves 5-20 % less error than the
        thin plate's; with noise-free nodes the thin plate resolves finer detail. The automatic
        choice fits the thin plate first and screens the quintic at its parameters, which costs
        1.2-1.5 times the fit of one kernel. */
        CV_PROP_RW int asymmetricKernel;
        /** Control-point lattice of the asymmetric RBF field (columns × rows, each ≥ 2);
        Size() = automatic (default). The automatic choice includes "no lattice". */
        CV_PROP_RW Size controlLattice;
        /** Degree of the global polynomial field that may stand in for the lattice: -1 = automatic
        (default): degrees 3 to 8 are candidates next to the lattice sizes, and the field is taken
        when it cross-validates better; 0 = never; 2 to 10 = the asymmetric part is this field
        (with no lattice, so #controlLattice must be automatic). The field is a sum of Legendre
        products in normalised image coordinates, unsmoothed, without the directions the
        homography and the radial part own. For fields that vary slowly over the whole image (under
        about one period) and nodes of low noise, it needs fewer parameters than a lattice for the
        same fit. */
        CV_PROP_RW int polynomialDegree;
        //! Ridge smoothing of the RBF weights (relative to the data term); negative = automatic (default).
        CV_PROP_RW double smoothing;
        //! Use the asymmetric part (lattice field and thin-prism tail). Default true.
        CV_PROP_RW bool useAsymmetric;
        //! Estimate the centre of distortion (default true); when false, #fixedCenter is used.
        CV_PROP_RW bool estimateCenter;
        //! Centre of distortion in pixels used when #estimateCenter is false; a negative coordinate means the image centre.
        CV_PROP_RW Point2d fixedCenter;
        //! Number of nodes nearest to the COD used for the initial homography (default 25, at least 4).
        CV_PROP_RW int numCentralNodes;
        /** Cross-validation of the automatic choices: 0 (default) = with 3 views or more, leave one
        view out (its nodes predicted from the others, after their best homography), else
        generalised cross-validation (closed form); k >= 2 = k-fold over the nodes. */
        CV_PROP_RW int cvFolds;
        /** Leave out mis-detected nodes (default true): nodes whose residual departs from those of
        their neighbours in the image by far more than the nodes' noise are rejected, and the model
        (its selection included) is fitted again without them. getInlierMask() tells which nodes were
        used. */
        CV_PROP_RW bool rejectOutliers;
        /** Termination of the joint refinement of COD and homographies of the chosen model (default
        50 iterations, 1e-10 relative decrease of the cost). The candidates compared while choosing
        it stop at a relative decrease of 1e-6, or of this epsilon if it is larger. */
        CV_PROP_RW TermCriteria criteria;
        //! Termination of the Newton inversion in undistortPoints() (default 20 iterations, 1e-9 px).
        CV_PROP_RW TermCriteria inverseCriteria;
    };

    /** @brief Creates an unfitted model.
    @param params fitting parameters; defaults choose every knob automatically.
    */
    CV_WRAP static Ptr<GenericDistortion> create(const GenericDistortion::Params& params = GenericDistortion::Params());

    /** @brief Loads a model written by Algorithm::save() (YAML, JSON or XML).
    @param filename file name.
    @param objname name of the node holding the model; empty = the first top-level node.
    @return the loaded model; empty Ptr if the file holds no fitted model.
    */
    CV_WRAP static Ptr<GenericDistortion> load(const String& filename, const String& objname = String());

    virtual ~GenericDistortion();

    /** @brief Fits the model to one or several views of a planar target.

    @param objectPoints target nodes in target units: for one view an N×2 or N×3 array (z = 0),
    `std::vector<Point2f/Point2d/Point3f/Point3d>` or a CV_32F/CV_64F Mat (N×2/N×3 1-channel or
    N×1/1×N 2/3-channel); for several views a vector of those.
    @param imagePoints detected nodes in pixels in the distorted image, same layout with 2
    coordinates and the same count per view.
    @param imageSize size of the image in pixels (width x height); every node must lie in it, or
    within a pixel of its border.
    @return RMS residual of the nodes in pixels.
    @throws cv::Exception on empty or mismatched inputs, nodes outside the image (e.g. width and
    height swapped) or fewer nodes than the model needs.

    Every candidate model, a configuration fixed by Params included, must leave at least 8 residual
    degrees of freedom (2 per node minus its linear parameters, 8 per view and 2 for the centre;
    fit() throws when none does), and one that is lens-like over the whole image beats one that is
    not: it does not fold there (det dD/du >= 0.05 at the undistorted positions of the image,
    sampled on a grid), and it compresses the image at most 4 times as much as it does at the
    nodes. A strong barrel legitimately reaches det 0.3 in its corners, nodes included; a model
    that extrapolates, its radial part bending back before the corners, does it where no node asks
    for it. A configuration fixed by Params is fitted as asked; if it is not lens-like,
    getFitReport() says so in a warning and isReliable() is false.

    With Params::rejectOutliers (default), nodes whose residual departs from what their neighbours'
    residuals predict by more than 5 sigma of the nodes' noise are rejected and the model is fitted
    again without them (up to twice, and not at all when more than a fifth of the nodes would go);
    getInlierMask() tells which nodes were used.

    Cost, for N nodes and a candidate with K lattice centres and P = radii + 2K + tail linear
    parameters: assembling its normal equations is O(N K P) (the x and y lattice columns share one
    kernel matrix), each Levenberg-Marquardt step of the refinement O(N P^2 / 4 + P^3), and the
    generalised cross-validation of the whole smoothing grid one O(K^3) decomposition (the x and y
    lattice blocks share it). The automatic selection refines the lattice-free candidates (about 8,
    P <= 12); the lattice sizes (3 to 16 rows, as many columns as the image's aspect gives) and the
    radii next to the chosen ones are screened at fixed COD and homographies, one system each, and
    only the one to three candidates taken are refined; the polynomial field's degrees (up to 81
    terms) are refined each, until two in a row have not helped. So the fit grows about linearly
    with N at a fixed lattice: single-threaded, when a lattice is selected, about 0.5-0.8 s for 500
    synthetic nodes, 2 s for 5 000 and 7-9 s for 20 000 on the 2-core machines this module is
    developed on (the polynomial field's degrees take 10-20 % of it); a real dot grid of 4 400-6 000
    nodes that selects a 19 x 16 to 26 x 16 lattice takes 12-30 s. The rows of the normal equations'
    design are evaluated in parallel (cv::parallel_for_) in blocks fixed by the node order, so the
    result does not depend on the number of threads; with two threads 5 000 and 20 000 nodes take
    about a fifth less.
    */
    CV_WRAP virtual double fit(InputArrayOfArrays objectPoints, InputArrayOfArrays imagePoints, Size imageSize) = 0;

    /** @brief Removes the distortion: distorted pixels → ideal-frame pixels.

    Solves \f$D(u) = d\f$ by Newton iterations with the analytic Jacobian to Params::inverseCriteria,
    \f$|D(u) - d| \le\f$ epsilon px, shown for each point either by exact evaluation or, with the
    thin-plate and cubic kernels, a quintic lattice and the polynomial field (every model the
    default parameters fit), by a bound on the remainder of the last Newton step of at most
    epsilon / 2: the second derivative of the model along the step, bounded analytically, times
    half the squared step. Inside the image the iteration starts from an interpolated inverse built
    with the model, and one step with one evaluation of the model and its Jacobian usually
    suffices; a point gets the same result in a call of any size. Points are processed in SIMD
    batches, in parallel for large inputs, and may be undistorted in place (dst = src). Points
    where the iteration does not converge come out as NaN.
    @param src points, N×1/1×N CV_32FC2/CV_64FC2, N×2 CV_32F/CV_64F or vector<Point2f/Point2d>.
    @param dst output of the same shape and depth as src.
    */
    CV_WRAP virtual void undistortPoints(InputArray src, OutputArray dst) const = 0;

    /** @brief Same as undistortPoints(), also reporting which points converged.
    @param src points as in undistortPoints().
    @param dst output of the same shape and depth as src.
    @param status output CV_8U vector: 1 where the inversion converged, 0 where it did not (dst is NaN there).
    @return the number of points that did not converge.
    */
    CV_WRAP virtual int undistortPointsWithStatus(InputArray src, OutputArray dst, OutputArray status) const = 0;

    /** @brief Applies the distortion (forward model): ideal-frame pixels → distorted pixels.
    @param src points as in undistortPoints().
    @param dst output of the same shape and depth as src.
    */
    CV_WRAP virtual void distortPoints(InputArray src, OutputArray dst) const = 0;

    /** @brief Computes maps for cv::remap that produce the ideal (undistorted) image.

    For every output pixel q the maps hold the distorted source position \f$D(P^{-1} q)\f$. The
    model is evaluated exactly on an adaptive lattice (8 to 256 px cells, each checked against exact
    evaluation while the maps are built) and interpolated bicubically in between. The CV_32F maps
    are within max(5e-5 px, half a float ulp at the largest pixel coordinate) of the model, plus the
    rounding of the value to float: within 1e-4 px below 1024 px, 2.5e-4 px below 4096 px and
    1e-3 px below 8192 px. A perspective newProjection is applied exactly per pixel. Cost: a few
    thousand model evaluations (each O(K) for K lattice centres) plus two cubics per pixel.
    @param size size of the output image.
    @param m1type type of map1: CV_32FC1, CV_32FC2 or CV_16SC2 (≤ 0 means CV_16SC2), as in
    cv::initUndistortRectifyMap.
    @param map1 first output map.
    @param map2 second output map (CV_32FC1 for CV_32FC1, CV_16UC1 for CV_16SC2, released for CV_32FC2).
    @param newProjection optional 3×3 homography P from the ideal frame to the output image
    (the role of newCameraMatrix); empty = identity.
    */
    CV_WRAP virtual void initUndistortRectifyMap(Size size, int m1type, OutputArray map1, OutputArray map2,
                                                 InputArray newProjection = noArray()) const = 0;

    /** @brief Removes the distortion from an image (initUndistortRectifyMap() + cv::remap).
    @param src distorted image.
    @param dst corrected image, of size src.size() unless newSize is given.
    @param interpolation interpolation of cv::remap.
    @param borderMode border mode of cv::remap.
    @param borderValue border value of cv::remap.
    @param newProjection optional 3×3 homography from the ideal frame to the output image.
    @param newSize output size; Size() = the size of src.
    */
    CV_WRAP virtual void undistortImage(InputArray src, OutputArray dst, int interpolation = INTER_LINEAR,
                                        int borderMode = BORDER_CONSTANT, const Scalar& borderValue = Scalar(),
                                        InputArray newProjection = noArray(), Size newSize = Size()) const = 0;

    /** @brief Output projection for a corrected image, as cv::getOptimalNewCameraMatrix.
    @param alpha 0: only valid pixels are visible (no black border); 1: all source pixels are kept.
    @param newSize size of the output image; Size() = the calibrated image size.
    @return 3×3 CV_64F matrix to pass as newProjection.
    */
    CV_WRAP virtual Mat getOptimalNewProjection(double alpha, Size newSize = Size()) const = 0;

    /** @brief Per-pixel standard deviation (px) of the correction, propagated from the linear fit.
    Large values mark where the model extrapolates (outside the convex hull of the nodes).
    @param size size of the output map.
    @param stddev output CV_32FC1 map.
    @param newProjection optional 3×3 homography from the ideal frame to the output image.
    */
    CV_WRAP virtual void computeUncertaintyMap(Size size, OutputArray stddev, InputArray newProjection = noArray()) const = 0;

    //! Parameters the model was created with.
    CV_WRAP virtual GenericDistortion::Params getParams() const = 0;
    //! Centre of distortion in pixels.
    CV_WRAP virtual Point2d getCenter() const = 0;
    //! Homography (3×3 CV_64F) from the target plane of view `view` to the ideal frame.
    CV_WRAP virtual Mat getHomography(int view = 0) const = 0;
    //! Number of views used by the fit.
    CV_WRAP virtual int getNumViews() const = 0;
    //! Image size given to fit().
    CV_WRAP virtual Size getImageSize() const = 0;
    //! Number of control radii chosen (0 = no radial RBF).
    CV_WRAP virtual int getNumControlRadii() const = 0;
    //! Control lattice chosen (Size() = no lattice field).
    CV_WRAP virtual Size getControlLattice() const = 0;
    //! Smoothing chosen.
    CV_WRAP virtual double getSmoothing() const = 0;
    //! Kernel of the lattice field (#RBFKernel), the one chosen when Params::asymmetricKernel is #RBF_AUTOMATIC.
    CV_WRAP virtual int getAsymmetricKernel() const = 0;
    //! Degree of the polynomial field chosen (0 = none).
    CV_WRAP virtual int getPolynomialDegree() const = 0;
    //! RMS residual of the nodes (px) at the end of fit().
    CV_WRAP virtual double getRMS() const = 0;
    //! Cross-validation error (px, RMS over held-out nodes, see Params::cvFolds) of the chosen model.
    CV_WRAP virtual double getCrossValidationError() const = 0;
    /** @brief Residuals (observed − predicted, px) of the nodes of one view.
    @param view view index.
    @param residuals output N×1 CV_64FC2.
    */
    CV_WRAP virtual void getNodeResiduals(int view, OutputArray residuals) const = 0;
    /** @brief Which nodes of one view the model was fitted to.
    @param view view index.
    @param mask output N×1 CV_8U: 1 for a node that was used, 0 for one rejected as mis-detected
    (Params::rejectOutliers); all 1 when nothing was rejected.
    @sa getNodeResiduals, isReliable
    */
    CV_WRAP virtual void getInlierMask(int view, OutputArray mask) const = 0;
    /** @brief The radially symmetric part of the fitted distortion: its displacement along the
    radius at given distances from the centre of distortion.

    A node at distance \f$\rho\f$ from getCenter() in the ideal frame is moved outwards by
    \f$\delta(\rho)\f$ (inwards where negative) before the asymmetric part is added. Zero
    everywhere when the model has no radial part (getNumControlRadii() is 0).
    @param radii distances from the centre, ideal-frame px (any shape, CV_32F or CV_64F, one
    channel).
    @param displacement output, same shape, CV_64F: \f$\delta\f$ in px.
    @throws cv::Exception when the model is not fitted or loaded.
    @sa getCenter, distortPoints
    */
    CV_WRAP virtual void computeRadialProfile(InputArray radii, OutputArray displacement) const = 0;
    /** @brief Standard deviation (px) of the COD in x and y, from the refinement's Gauss-Newton
    covariance; (0, 0) when the COD was fixed or not refined (with a lattice it keeps the value of
    the lattice-free fit, whose deviation is reported). Under noise the COD is much less well
    determined than the correction itself: a COD shift of a \f$\rho^3\f$ field is the same as a
    thin-prism term up to a homography. */
    CV_WRAP virtual Point2d getCenterStdDev() const = 0;
    //! True when the Hartley–Kang COD was degenerate and the image centre was used instead.
    CV_WRAP virtual bool isCenterFallback() const = 0;
    /** @brief Whether the fitted model can be trusted over the image.

    False when the model folds or compresses the image far beyond what its nodes show, when its
    cross-validated error is more than three times that of a model at the noise of the nodes (no
    candidate follows the distortion: a target that is not flat, a wrong image size, an optic
    beyond the model), or when more than a fifth of the nodes look mis-detected. getFitReport()
    then says which, after "Reliable: NO". A model that is not reliable still corrects points and
    images; check this before using it for measurement.
    @sa getFitReport
    */
    CV_WRAP virtual bool isReliable() const = 0;
    /** @brief Human-readable summary of the fit: the candidates and their scores, the choice, and
    the nodes rejected as mis-detected, warnings (a model that is not lens-like over the image, an
    ill-conditioned linear system, used nodes whose residual exceeds 6 sigma of the noise), and
    last the verdict of isReliable() with its reasons. */
    CV_WRAP virtual String getFitReport() const = 0;
};

//! @}

}} // namespace cv::microdistort

#endif // OPENCV_MICRODISTORT_GENERIC_DISTORTION_HPP
