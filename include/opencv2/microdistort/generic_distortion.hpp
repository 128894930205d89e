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
    RBF_AUTOMATIC = -1,           //!< for GenericDistortion::Params::asymmetricKernel only (its default): fit() chooses #RBF_THIN_PLATE or #RBF_QUINTIC
    RBF_THIN_PLATE = 0,           //!< \f$r^2 \log r\f$ (the paper's kernel for the asymmetric part)
    RBF_CUBIC = 1,                //!< \f$r^3\f$ (default for the radial part: a cubic spline in 1-D)
    RBF_LINEAR = 2,               //!< \f$r\f$
    RBF_QUINTIC = 3,              //!< \f$r^5\f$ (a polyharmonic spline of order 3 in 2-D, a quintic spline in 1-D)
    RBF_GAUSSIAN = 4,             //!< \f$\exp(-(\varepsilon r)^2)\f$
    RBF_MULTIQUADRIC = 5,         //!< \f$\sqrt{1 + (\varepsilon r)^2}\f$
    RBF_INVERSE_MULTIQUADRIC = 6  //!< \f$1 / \sqrt{1 + (\varepsilon r)^2}\f$
};

/** @brief How GenericDistortion::undistortImage() treats an image whose size differs from the
fitted one (GenericDistortion::getImageSize()).
*/
enum ImageSizePolicy
{
    IMAGE_SIZE_EXACT = 0,   //!< the image must have the fitted size; another size throws (default)
    IMAGE_SIZE_RESCALE = 1  //!< the image is the fitted view resampled to its size (binning, a resized image): the model is scaled with it
};

/** @brief Generic lens distortion model learnt from a planar calibration target @cite li2018generic.

The forward model maps an ideal image point \f$u\f$ to the distorted (observed) point

\f[ d = D(u) = u + n\,\delta(\rho) + A(u), \qquad \rho = \lVert u - c \rVert,\; n = (u - c)/\rho \f]

where \f$c\f$ is the centre of distortion (COD), \f$\delta\f$ a 1-D RBF of the radius (the
radially symmetric part) and \f$A\f$ the asymmetric part: a 2-D vector RBF field over a lattice
of control points (or a global polynomial field) plus the thin-prism terms \f$\rho^2 (p_1, p_2)\f$
and \f$\rho^4 (q_1, q_2)\f$. The target plane maps to the ideal image by a homography
\f$u = H(a)\f$ per view. The ideal frame coincides with the image around the COD, so an ideal
pixel is a pixel of the corrected image. The equations, the fit, the model selection and the
accuracy of the inverse and of the maps are set out in @ref microdistort_formulation.

Typical use:
@code
Ptr<microdistort::GenericDistortion> model = microdistort::GenericDistortion::create();
double rms = model->fit(objectPoints, imagePoints, imageSize);
if (!model->isReliable())
    std::cerr << model->getFitReport() << std::endl;
Mat map1, map2;
model->initUndistortRectifyMap(imageSize, CV_16SC2, map1, map2);
remap(distorted, corrected, map1, map2, INTER_LINEAR);
@endcode

A fitted model is saved with Algorithm::save() or Algorithm::write() and loaded with load() or
read() (YAML, JSON or XML; the file carries a format version: older versions are read, a newer one
is refused). Saving a model neither fitted nor loaded, or to a file that cannot be opened, throws
cv::Exception. The const methods are
thread-safe. On a model neither fitted nor loaded, the corrections, the maps, getOptimalNewProjection(),
computeUncertaintyMap(), computeRadialProfile(), getCenter(), getHomography(), getNodeResiduals(),
correctTargetPoints(), getInlierMask() and isReliable() throw cv::Exception; the other getters return empty values.
*/
class CV_EXPORTS_W GenericDistortion : public Algorithm
{
public:
    /** @brief Fitting parameters. Each field says which value lets fit() choose it from the data;
    the defaults choose every knob that way.
    */
    struct CV_EXPORTS_W_SIMPLE Params
    {
        //! Sets the defaults listed with each field.
        CV_WRAP Params();

        /** Kernel of the radial part, one of #RBFKernel but #RBF_AUTOMATIC (default #RBF_CUBIC).
        #RBF_QUINTIC holds \f$k_1 \rho^3 + k_2 \rho^5\f$ with 2 radii and adds a spline knot with
        each further one: it follows a strong, smooth radial profile (a fisheye's) with fewer radii,
        and extrapolates less tamely beyond the nodes (@ref microdistort_formulation). */
        CV_PROP_RW int radialKernel;
        //! Number of control radii of the radial part: 0 = chosen by fit() (default), -1 = no radial part.
        CV_PROP_RW int numControlRadii;
        /** Kernel of the lattice field, one of #RBFKernel; #RBF_AUTOMATIC (default) lets fit()
        choose between #RBF_THIN_PLATE and #RBF_QUINTIC by the error of positions. The smoothing
        penalises the kernel's own energy (for the thin plate, the bending energy). #RBF_QUINTIC
        has continuous second derivatives, where the thin plate's are log-singular at its centres:
        fix it when the correction's derivatives matter, as for strain by image correlation
        (@ref microdistort_formulation). */
        CV_PROP_RW int asymmetricKernel;
        /** Control-point lattice of the asymmetric RBF field (columns x rows, each 2 to 4096);
        Size() = chosen by fit() (default), "no lattice" included. */
        CV_PROP_RW Size controlLattice;
        /** Degree of the global polynomial field that may stand in for the lattice: -1 = fit()
        considers degrees 3 to 8 next to the lattice sizes (default); 0 = never; 2 to 10 = the
        asymmetric part is this field (then #controlLattice must be Size() and #useAsymmetric
        true). */
        CV_PROP_RW int polynomialDegree;
        //! Ridge smoothing of the RBF weights, relative to the data term; negative = chosen by fit() (default).
        CV_PROP_RW double smoothing;
        //! Use the asymmetric part (lattice or polynomial field, and the thin-prism terms). Default true.
        CV_PROP_RW bool useAsymmetric;
        //! Estimate the centre of distortion (default true); when false, #fixedCenter is used.
        CV_PROP_RW bool estimateCenter;
        //! Centre of distortion in pixels used when #estimateCenter is false; a negative coordinate means the image centre.
        CV_PROP_RW Point2d fixedCenter;
        //! Number of nodes nearest to the COD used for the initial homography (default 25, at least 4).
        CV_PROP_RW int numCentralNodes;
        /** Cross-validation of the automatic choices: 0 (default) = leave one view out with 3 views
        or more (each view's nodes predicted from the others, after their best homography), else
        generalised cross-validation; k = 2..50 = k-fold over the nodes (at most one fold per node). */
        CV_PROP_RW int cvFolds;
        /** Leave out mis-detected nodes (default true): the model is fitted again without the nodes
        whose residual departs from their neighbours' far beyond the noise. */
        CV_PROP_RW bool rejectOutliers;
        /** Estimate how the target's rows and columns are misplaced (default true), as printed,
        plotted or lithographically written targets misplace them: when the residuals of the nodes
        of each target row (equal target y) and column (equal target x) share an offset that
        predicts held-out nodes, one 2-D offset per row and per column is estimated beyond a smooth
        trend, and the lens is fitted to the target so corrected rather than taking the target's
        error into the correction. correctTargetPoints() applies the offsets. */
        CV_PROP_RW bool estimateTargetOffsets;
        /** Termination of the refinement of the chosen model (default 50 iterations, 1e-10 relative
        decrease of the cost). The candidates compared while choosing it stop at a relative decrease
        of 1e-6, or of this epsilon if it is larger. Every refinement also stops once a step lowers
        the cost by less than a thousandth of the noise variance of one residual, where the
        parameters move by a few per cent of their standard deviation. The type is COUNT, EPS or
        both; maxCount 1..10000, epsilon 0..1. */
        CV_PROP_RW TermCriteria criteria;
        /** Termination of the inversion in undistortPoints() (default 20 iterations, 1e-9 px): the
        type must include EPS, with epsilon 1e-12..1 px, and with COUNT, maxCount is 3..1000. */
        CV_PROP_RW TermCriteria inverseCriteria;
    };

    /** @brief Creates an unfitted model.
    @param params fitting parameters; the defaults choose every knob from the data.
    @return the new model; fit() or read() makes it usable.
    @throws cv::Exception when a parameter is out of its range (an unknown kernel, a lattice under
    2 x 2 or with a side that is negative or above 4096, a polynomial degree outside -1..10 or equal
    to 1, a polynomial field with a lattice or without the asymmetric part, a non-finite smoothing or
    fixedCenter, numCentralNodes under 4, cvFolds 1 or above 50, criteria or inverseCriteria outside
    the ranges their fields state).
    */
    CV_WRAP static Ptr<GenericDistortion> create(const GenericDistortion::Params& params = GenericDistortion::Params());

    /** @brief Loads a model written by Algorithm::save() (YAML, JSON or XML).
    @param filename file name.
    @param objname name of the node holding the model; empty = the first top-level node.
    @return the loaded model, never empty.
    @throws cv::Exception when the file cannot be opened or parsed, it has no node objname, the node
    is not a GenericDistortion or holds no fitted model (an unfitted model is never saved), its
    format version is newer than this module's, a key is missing or malformed, a parameter is out of its
    range (as create() checks them), or the model is inconsistent (counts that differ, a non-finite
    number, an image side above 32768 px). No other exception type escapes.
    @sa Algorithm::save
    */
    CV_WRAP static Ptr<GenericDistortion> load(const String& filename, const String& objname = String());

    virtual ~GenericDistortion();

    /** @brief Fits the model to one or several views of a planar target.

    Chooses the model's configuration (control radii, lattice or polynomial field, kernel,
    smoothing) by cross-validation unless Params fixes it, refines the COD and the homographies
    jointly with the linear weights, with Params::rejectOutliers fits again without the nodes it
    finds mis-detected, and with Params::estimateTargetOffsets fits again to the target with its
    misplaced rows and columns corrected. A model that cannot be trusted (it folds or collapses the
    image where no node constrains it, its cross-validated error is far above the nodes' noise, the
    target's rows and columns stay misplaced, or too many nodes look mis-detected) is still
    returned, with isReliable() false and the reasons in getFitReport(). A previous fit is replaced; the result does not depend on it or on the number
    of threads.

    @param objectPoints target nodes in target units: for one view an N x 2 or N x 3 array (z = 0),
    `std::vector<Point2f/Point2d/Point3f/Point3d>` or a CV_32F/CV_64F Mat (N x 2/N x 3 1-channel or
    N x 1/1 x N 2/3-channel); for several views a vector of those.
    @param imagePoints detected nodes in pixels in the distorted image, same layout with 2
    coordinates and the same count per view.
    @param imageSize size of the image in pixels (width x height); every node must lie in it, or
    within a pixel of its border.
    @return RMS residual of the nodes used, px.
    @throws cv::Exception on empty or mismatched inputs, non-planar or non-finite points, an image
    side above 32768 px, nodes outside the image (e.g. width and height swapped), fewer nodes than
    Params::cvFolds or than every candidate model needs (each must leave at least 8 residual degrees
    of freedom).
    @sa isReliable, getFitReport, getInlierMask, getCrossValidationError
    */
    CV_WRAP virtual double fit(InputArrayOfArrays objectPoints, InputArrayOfArrays imagePoints, Size imageSize) = 0;

    /** @brief Removes the distortion: distorted pixels to ideal-frame pixels.

    Each result u satisfies \f$|D(u) - d| \le\f$ Params::inverseCriteria.epsilon px for its point
    d, or is NaN where the inversion does not converge. A point gets the same result in a call of
    any size, and src may be dst (in place). An empty src gives an empty dst.
    @param src points: N x 1 or 1 x N CV_32FC2/CV_64FC2, N x 2 CV_32F/CV_64F, or vector<Point2f/Point2d>.
    @param dst output of the same shape and depth as src.
    @throws cv::Exception on an unfitted model or points of another layout.
    @sa undistortPointsWithStatus, distortPoints
    */
    CV_WRAP virtual void undistortPoints(InputArray src, OutputArray dst) const = 0;

    /** @brief Same as undistortPoints(), also reporting which points converged.
    @param src points as in undistortPoints().
    @param dst output of the same shape and depth as src.
    @param status output CV_8U vector: 1 where the inversion converged, 0 where it did not (dst is NaN there).
    @return the number of points that did not converge.
    @throws cv::Exception on an unfitted model or points of another layout.
    @sa undistortPoints
    */
    CV_WRAP virtual int undistortPointsWithStatus(InputArray src, OutputArray dst, OutputArray status) const = 0;

    /** @brief Applies the distortion (the forward model): ideal-frame pixels to distorted pixels.
    @param src points as in undistortPoints().
    @param dst output of the same shape and depth as src.
    @throws cv::Exception on an unfitted model or points of another layout.
    @sa undistortPoints
    */
    CV_WRAP virtual void distortPoints(InputArray src, OutputArray dst) const = 0;

    /** @brief Computes maps for cv::remap that produce the ideal (undistorted) image.

    For every output pixel q the maps hold the distorted source position \f$D(P^{-1} q)\f$ in the
    pixels of an image of getImageSize(), or with srcSize, of that view resampled to srcSize: a
    source pixel centre \f$x_s + \frac12 = (x + \frac12)\,s_x\f$ with \f$s_x\f$ = srcSize.width /
    getImageSize().width (binning, a resized image), and likewise in y. The
    CV_32F maps are within max(5e-5 px, half a float ulp at the largest pixel coordinate) of the
    model, plus the rounding of the value to float: within 1e-4 px below 1024 px, 2.5e-4 px below
    4096 px and 1e-3 px below 8192 px. CV_16SC2 maps carry cv::remap's 1/32 px fixed point.
    @param size size of the output image.
    @param m1type type of map1: CV_32FC1, CV_32FC2 or CV_16SC2 (a value <= 0 means CV_16SC2), as in
    cv::initUndistortRectifyMap.
    @param map1 first output map.
    @param map2 second output map (CV_32FC1 for CV_32FC1, CV_16UC1 for CV_16SC2, released for CV_32FC2).
    @param newProjection optional 3 x 3 homography P from the ideal frame (in the fitted image's
    pixels) to the output image (the role of newCameraMatrix); empty = identity, or with srcSize
    the same resampling as the source's.
    @param srcSize size of the image the maps will be applied to; Size() = getImageSize().
    @throws cv::Exception on an unfitted model, a size or srcSize that is empty or above 32768 px a
    side, another map type, or a newProjection that is not an invertible 3 x 3 matrix.
    @sa undistortImage, getOptimalNewProjection, cv::initUndistortRectifyMap, cv::remap
    */
    CV_WRAP virtual void initUndistortRectifyMap(Size size, int m1type, OutputArray map1, OutputArray map2,
                                                 InputArray newProjection = noArray(), Size srcSize = Size()) const = 0;

    /** @brief Removes the distortion from an image (initUndistortRectifyMap() and cv::remap).
    @param src distorted image.
    @param dst corrected image, of size src.size() unless newSize is given.
    @param interpolation interpolation of cv::remap on CV_16SC2 maps (coordinates rounded to 1/32 px),
    or #INTER_CUBIC_BSPLINE: remapBSpline() on CV_32FC2 maps, at the exact coordinates (for
    image correlation and other sub-pixel measurement on the corrected image).
    @param borderMode border mode of cv::remap (of remapBSpline() with #INTER_CUBIC_BSPLINE).
    @param borderValue border value of cv::remap.
    @param newProjection optional 3 x 3 homography from the ideal frame to the output image, as in
    initUndistortRectifyMap() with srcSize = src.size().
    @param newSize output size; Size() = the size of src.
    @param sizePolicy one of #ImageSizePolicy: what a src of another size than getImageSize() is.
    @throws cv::Exception on an unfitted model, an empty src, a src of another size than the fitted
    one under #IMAGE_SIZE_EXACT, or an invalid newProjection.
    @sa initUndistortRectifyMap, remapBSpline, cv::undistort
    */
    CV_WRAP virtual void undistortImage(InputArray src, OutputArray dst, int interpolation = INTER_LINEAR,
                                        int borderMode = BORDER_CONSTANT, const Scalar& borderValue = Scalar(),
                                        InputArray newProjection = noArray(), Size newSize = Size(),
                                        int sizePolicy = IMAGE_SIZE_EXACT) const = 0;

    /** @brief Output projection for a corrected image, as cv::getOptimalNewCameraMatrix does for
    OpenCV's camera model.
    @param alpha 0: only valid pixels are visible (no black border); 1: all source pixels are kept;
    in between, the scale between the two.
    @param newSize size of the output image; Size() = the calibrated image size.
    @return 3 x 3 CV_64F matrix to pass as newProjection.
    @throws cv::Exception on an unfitted model or alpha outside [0, 1].
    @sa initUndistortRectifyMap, undistortImage, cv::getOptimalNewCameraMatrix
    */
    CV_WRAP virtual Mat getOptimalNewProjection(double alpha, Size newSize = Size()) const = 0;

    /** @brief Output projection onto the target plane of a calibration view: the corrected image
    becomes a scaled copy of that plane, with no perspective left.

    The ideal frame of the fit is free up to a homography, and whatever perspective of the target
    it keeps stays in the corrected image: a rigid translation of a specimen in that plane then
    looks like strain to image correlation. Under this projection an output pixel q sees the
    target point a with q = pixelsPerUnit a + t (t puts the target point seen at the image centre
    at the output centre), so distances in the output are target units times pixelsPerUnit. Pass
    it as newProjection to initUndistortRectifyMap(), undistortImage() or computeUncertaintyMap();
    for points, apply it to the output of undistortPoints(). It depends only on getHomography(view),
    which the model file keeps.
    @param view calibration view whose target plane the specimen lies in, 0 to getNumViews() - 1.
    @param pixelsPerUnit output px per target unit; <= 0: the ideal frame's px per unit at the
    image centre (the output keeps the corrected image's pixel size there).
    @param newSize size of the output image; Size() = the calibrated image size.
    @return 3 x 3 CV_64F matrix to pass as newProjection.
    @throws cv::Exception on an unfitted model or a view out of range.
    @sa getHomography, getOptimalNewProjection, initUndistortRectifyMap
    */
    CV_WRAP virtual Mat getPlaneProjection(int view, double pixelsPerUnit = 0, Size newSize = Size()) const = 0;

    /** @brief Per-pixel standard deviation (px) of the correction, from the fit: the covariance of the
    model's weights and the centre of distortion's (getCenterStdDev()) propagated through it, and
    how far the candidate models that the fit's cross-validation scored as well as the chosen one
    correct differently from it (the report's "Alternatives" line names them; a model file of
    format 6 or older has none). It leaves out what a homography of the corrected image would
    absorb, and a lens that no candidate can follow. Large values mark where the model extrapolates
    (outside the convex hull of the nodes).
    @param size size of the output map.
    @param stddev output CV_32FC1 map.
    @param newProjection optional 3 x 3 homography from the ideal frame to the output image.
    @throws cv::Exception on an unfitted model, a size that is empty or above 32768 px a side, or an
    invalid newProjection.
    @sa getCenterStdDev
    */
    CV_WRAP virtual void computeUncertaintyMap(Size size, OutputArray stddev, InputArray newProjection = noArray()) const = 0;

    //! @return the parameters the model was created with (those of the file for a loaded model).
    CV_WRAP virtual GenericDistortion::Params getParams() const = 0;
    /** @return the centre of distortion, px.
    @throws cv::Exception on an unfitted model. */
    CV_WRAP virtual Point2d getCenter() const = 0;
    /** @param view view index, 0 to getNumViews() - 1.
    @return the homography (3 x 3 CV_64F) from the target plane of that view to the ideal frame.
    @throws cv::Exception on an unfitted model or a view out of range. */
    CV_WRAP virtual Mat getHomography(int view = 0) const = 0;
    //! @return the number of views used by the fit (0 before fit() or read()).
    CV_WRAP virtual int getNumViews() const = 0;
    //! @return the image size given to fit().
    CV_WRAP virtual Size getImageSize() const = 0;
    //! @return the number of control radii of the radial part (0 = no radial part).
    CV_WRAP virtual int getNumControlRadii() const = 0;
    //! @return the control lattice of the asymmetric field (Size() = no lattice).
    CV_WRAP virtual Size getControlLattice() const = 0;
    //! @return the smoothing of the RBF weights used (see Params::smoothing).
    CV_WRAP virtual double getSmoothing() const = 0;
    /** @return the kernel of the lattice field: the one fit() chose (#RBF_THIN_PLATE or
    #RBF_QUINTIC) when Params::asymmetricKernel is #RBF_AUTOMATIC, else that field's kernel. Python
    receives the constant's value, to compare with cv.microdistort.RBF_QUINTIC and the others. */
    CV_WRAP virtual RBFKernel getAsymmetricKernel() const = 0;
    //! @return the degree of the polynomial field (0 = none).
    CV_WRAP virtual int getPolynomialDegree() const = 0;
    //! @return the RMS residual of the nodes used, px, at the end of fit().
    CV_WRAP virtual double getRMS() const = 0;
    /** @return the cross-validation error of the chosen model: RMS over held-out nodes, px (see
    Params::cvFolds). */
    CV_WRAP virtual double getCrossValidationError() const = 0;
    /** @brief Residuals (observed minus predicted, px) of the nodes of one view, predicted from
    their target points as correctTargetPoints() moves them.
    @param view view index.
    @param residuals output N x 1 CV_64FC2, rejected nodes included.
    @throws cv::Exception on an unfitted model or a view out of range.
    @sa getInlierMask
    */
    CV_WRAP virtual void getNodeResiduals(int view, OutputArray residuals) const = 0;
    /** @brief Which nodes of one view the model was fitted to.
    @param view view index.
    @param mask output N x 1 CV_8U: 1 for a node that was used, 0 for one rejected as mis-detected
    (Params::rejectOutliers); all 1 when nothing was rejected.
    @throws cv::Exception on an unfitted model or a view out of range.
    @sa getNodeResiduals, isReliable
    */
    CV_WRAP virtual void getInlierMask(int view, OutputArray mask) const = 0;
    /** @brief Where the fit holds given target points to be: each moved by the offsets estimated for
    its target row and column (Params::estimateTargetOffsets).

    Target points in rows and columns without an estimate, and all points when none was estimated,
    are returned unchanged. To predict where a node is imaged, map its corrected target point by
    getHomography() and then distortPoints().
    @param src target points (N x 2 or N x 1 two-channel, CV_32F or CV_64F, or a vector of Point2f /
    Point2d), in the units of fit()'s objectPoints.
    @param dst output, the same shape and type as src.
    @throws cv::Exception on an unfitted model or points of another type.
    @sa fit, getNodeResiduals
    */
    CV_WRAP virtual void correctTargetPoints(InputArray src, OutputArray dst) const = 0;
    /** @brief The radially symmetric part of the fitted distortion: its displacement along the
    radius at given distances from the centre of distortion.

    A node at distance \f$\rho\f$ from getCenter() in the ideal frame is moved outwards by
    \f$\delta(\rho)\f$ (inwards where negative) before the asymmetric part is added. Zero
    everywhere when the model has no radial part (getNumControlRadii() is 0).
    @param radii distances from the centre, ideal-frame px (any shape, CV_32F or CV_64F, one
    channel).
    @param displacement output, same shape, CV_64F: \f$\delta\f$ in px.
    @throws cv::Exception on an unfitted model or radii of another type.
    @sa getCenter, distortPoints
    */
    CV_WRAP virtual void computeRadialProfile(InputArray radii, OutputArray displacement) const = 0;
    /** @return the standard deviation (px) of the COD in x and y from the refinement's
    Gauss-Newton covariance; (0, 0) when the COD was not estimated (Params::estimateCenter false)
    or the model has no radial part. A model with a lattice or a polynomial field keeps the COD of
    the fit without it, whose deviation this is. Under noise the COD is much less well determined
    than the correction itself.
    @sa getCenter, getFitReport */
    CV_WRAP virtual Point2d getCenterStdDev() const = 0;
    //! @return true when the Hartley-Kang estimate of the COD was degenerate and the image centre was used instead.
    CV_WRAP virtual bool isCenterFallback() const = 0;
    /** @brief Whether the fitted model can be trusted over the image.

    False when the model folds or compresses the image far beyond what its nodes show, when its
    cross-validated error is more than three times that of a model at the noise of the nodes (no
    candidate follows the distortion: a target that is not flat, a wrong image size, an optic
    beyond the model), when the nodes of each target row and column are still displaced together by
    more than they scatter about that (a target whose dots are misplaced, and which
    Params::estimateTargetOffsets did not correct: no lens does this), or when
    more than a fifth of the nodes (or nearly all of a view's) look mis-detected. A model that is
    not reliable still corrects points and images; check this before using it for measurement.
    @return true when none of these holds; the reasons otherwise follow "Reliable: NO" in
    getFitReport().
    @throws cv::Exception on an unfitted model.
    @sa getFitReport
    */
    CV_WRAP virtual bool isReliable() const = 0;
    /** @return a human-readable summary of the fit: the candidates and their scores, the choice,
    the nodes rejected as mis-detected, warnings (a model that is not lens-like over the image, an
    ill-conditioned linear system, used nodes whose residual exceeds 6 sigma of the noise), and
    last the verdict of isReliable() with its reasons; empty before fit().
    @sa fit, isReliable */
    CV_WRAP virtual String getFitReport() const = 0;
};

//! @}

}} // namespace cv::microdistort

#endif // OPENCV_MICRODISTORT_GENERIC_DISTORTION_HPP
