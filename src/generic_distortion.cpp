// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "precomp.hpp"
#include "dense_map.hpp"
#include "new_projection.hpp"
#include "uncertainty_map.hpp"
#include "fitting.hpp"
#include "input_points.hpp"
#include "persistence.hpp"
#include "point_inverse.hpp"

namespace cv {
namespace microdistort {

GenericDistortion::Params::Params()
    : radialKernel(RBF_CUBIC), numControlRadii(0), asymmetricKernel(RBF_AUTOMATIC), controlLattice(),
      polynomialDegree(-1), smoothing(-1), useAsymmetric(true), estimateCenter(true), fixedCenter(-1, -1),
      numCentralNodes(25), cvFolds(0), rejectOutliers(true), estimateTargetOffsets(true),
      criteria(TermCriteria::COUNT + TermCriteria::EPS, 50, 1e-10),
      inverseCriteria(TermCriteria::COUNT + TermCriteria::EPS, 20, 1e-9)
{}

GenericDistortion::~GenericDistortion() {}

namespace {

using namespace detail;

/** n interleaved target points moved by `offsets`, src and dst possibly the same memory. */
template <typename T>
void moveTargetPoints(const TargetOffsets& offsets, const T* src, T* dst, int n)
{
    for (int i = 0; i < n; i++)
    {
        const Point2d p = offsets.apply(Point2d(src[2 * i], src[2 * i + 1]));
        dst[2 * i] = saturate_cast<T>(p.x);
        dst[2 * i + 1] = saturate_cast<T>(p.y);
    }
}

// Bounds of the knobs: beyond them a fit takes unbounded time, or the inversion cannot meet its
// tolerance anywhere and returns NaN for every point.
const int kMaxFolds = 50;
const int kMaxRefinementIterations = 10000;
const int kMinInverseIterations = 3;   // measured: 3 converge to 1e-12 px on the shared grids; 2 leave up to half
const int kMaxInverseIterations = 1000;
const double kMinInverseTolerance = 1e-12;   // px: a few ulps of a coordinate of a few thousand px

/** Checks a TermCriteria: COUNT and/or EPS, a count in [minCount, maxCount] when COUNT is set,
    and a finite epsilon in [minEps, 1] when EPS is set. */
void checkCriteria(const TermCriteria& c, const char* name, int minCount, int maxCount, double minEps)
{
    const int flags = TermCriteria::COUNT | TermCriteria::EPS;
    if (c.type == 0 || (c.type & ~flags) != 0)
        CV_Error_(Error::StsOutOfRange, ("%s.type must be COUNT, EPS or COUNT + EPS (got %d)", name, c.type));
    if ((c.type & TermCriteria::COUNT) && (c.maxCount < minCount || c.maxCount > maxCount))
        CV_Error_(Error::StsOutOfRange, ("%s.maxCount must be in [%d, %d] (got %d)", name, minCount, maxCount, c.maxCount));
    if ((c.type & TermCriteria::EPS) && !(c.epsilon >= minEps && c.epsilon <= 1))
        CV_Error_(Error::StsOutOfRange, ("%s.epsilon must be in [%g, 1] (got %g)", name, minEps, c.epsilon));
}

// A lattice centre per 8 px of the largest image is finer than any fit determines; the bound also
// keeps the lattice's 2 x area weights within int.
const int kMaxLatticeSide = kMaxImageSide / 8;
static_assert(kMaxLatticeSide == 4096, "checkParams' messages name the bound");

void checkParams(const GenericDistortion::Params& p)
{
    CV_CheckGE(p.radialKernel, (int)RBF_THIN_PLATE, "unknown radialKernel");
    CV_CheckLE(p.radialKernel, (int)RBF_INVERSE_MULTIQUADRIC, "unknown radialKernel");
    CV_CheckGE(p.asymmetricKernel, (int)RBF_AUTOMATIC, "unknown asymmetricKernel");
    CV_CheckLE(p.asymmetricKernel, (int)RBF_INVERSE_MULTIQUADRIC, "unknown asymmetricKernel");
    CV_CheckGE(p.numControlRadii, -1, "numControlRadii must be -1 (none), 0 (automatic) or positive");
    // The sides first: area() of a side near INT_MIN or INT_MAX overflows.
    CV_CheckGE(p.controlLattice.width, 0, "controlLattice must not have a negative side");
    CV_CheckGE(p.controlLattice.height, 0, "controlLattice must not have a negative side");
    CV_CheckLE(p.controlLattice.width, kMaxLatticeSide, "controlLattice has at most 4096 columns");
    CV_CheckLE(p.controlLattice.height, kMaxLatticeSide, "controlLattice has at most 4096 rows");
    if (p.controlLattice.area() > 0)
    {
        CV_CheckGE(p.controlLattice.width, 2, "controlLattice needs at least 2 columns");
        CV_CheckGE(p.controlLattice.height, 2, "controlLattice needs at least 2 rows");
    }
    CV_CheckGE(p.polynomialDegree, -1, "polynomialDegree must be -1 (automatic), 0 (none) or 2..10");
    CV_CheckLE(p.polynomialDegree, (int)kMaxPolynomialDegree, "polynomialDegree must be at most 10");
    CV_CheckNE(p.polynomialDegree, 1, "polynomialDegree 1 is the homography's: use 0 for no polynomial field");
    if (p.polynomialDegree > 0)
    {
        CV_Check(p.polynomialDegree, p.useAsymmetric, "a polynomial field needs useAsymmetric");
        CV_Check(p.polynomialDegree, p.controlLattice.area() == 0,
                 "a polynomial field of fixed degree replaces the lattice: controlLattice must be automatic");
    }
    CV_Check(p.smoothing, !cvIsNaN(p.smoothing) && !cvIsInf(p.smoothing), "smoothing must be a finite number (negative = automatic)");
    CV_Check(p.fixedCenter.x, std::isfinite(p.fixedCenter.x) && std::isfinite(p.fixedCenter.y), "fixedCenter must be finite");
    CV_CheckGE(p.numCentralNodes, 4, "numCentralNodes must be at least 4");
    CV_Check(p.cvFolds, p.cvFolds == 0 || (p.cvFolds >= 2 && p.cvFolds <= kMaxFolds), "cvFolds must be 0 (automatic) or 2..50");
    checkCriteria(p.criteria, "criteria", 1, kMaxRefinementIterations, 0);
    CV_Check(p.inverseCriteria.type, (p.inverseCriteria.type & TermCriteria::EPS) != 0, "inverseCriteria needs an EPS tolerance");
    checkCriteria(p.inverseCriteria, "inverseCriteria", kMinInverseIterations, kMaxInverseIterations, kMinInverseTolerance);
}

/** Image and map sizes: positive, and within the side the model files allow, so that no area or
    lattice size overflows and a mistyped size fails at once instead of after minutes of allocation. */
void checkImageSize(Size size, const char* what)
{
    if (size.width <= 0 || size.height <= 0 || size.width > kMaxImageSide || size.height > kMaxImageSide)
        CV_Error_(Error::StsOutOfRange, ("%s must be 1..%d px a side (got %d x %d)", what, kMaxImageSide,
                                         size.width, size.height));
}

Matx33d projectionInverse(InputArray newProjection)
{
    if (newProjection.empty())
        return Matx33d::eye();
    Mat P = newProjection.getMat();
    CV_CheckEQ(P.rows, 3, "newProjection must be 3x3");
    CV_CheckEQ(P.cols, 3, "newProjection must be 3x3");
    CV_CheckEQ(P.channels(), 1, "newProjection must be single-channel");
    Matx33d Pd;
    P.convertTo(Mat(Pd, false), CV_64F);
    const double det = cv::determinant(Pd);
    CV_Check(det, std::isfinite(det) && std::abs(det) > 1e-300, "newProjection must be invertible");
    return Pd.inv();
}

/** Newton steps allowed by Params::inverseCriteria (50 without a COUNT). */
int maxInverseIterations(const TermCriteria& tc)
{
    return (tc.type & TermCriteria::COUNT) ? tc.maxCount : 50;
}

class GenericDistortionImpl CV_FINAL : public GenericDistortion
{
public:
    explicit GenericDistortionImpl(const Params& p)
    {
        checkParams(p);
        state_.params = p;
    }

    double fit(InputArrayOfArrays objectPoints, InputArrayOfArrays imagePoints, Size imageSize) CV_OVERRIDE
    {
        CV_INSTRUMENT_REGION();
        checkImageSize(imageSize, "imageSize");
        const std::vector<ViewData> views = collectViews(objectPoints, imagePoints);
        checkViewsFitImage(views, imageSize, kMinNodesPerView, state_.params.cvFolds);
        setState(fitGenericDistortion(views, imageSize, state_.params));
        return state_.rms;
    }

    void undistortPoints(InputArray src, OutputArray dst) const CV_OVERRIDE
    {
        undistortPointsWithStatus(src, dst, noArray());
    }

    int undistortPointsWithStatus(InputArray src, OutputArray dst, OutputArray status) const CV_OVERRIDE
    {
        CV_INSTRUMENT_REGION();
        checkFitted();
        if (src.empty())
        {
            dst.release();
            if (status.needed())
                status.release();
            return 0;
        }
        const Mat d = pointPairs(src, "src");
        const int n = d.checkVector(2);
        PointsOutput u(d, dst);
        Mat ok;
        if (status.needed())
        {
            status.create(n, 1, CV_8U);
            ok = status.getMat();
        }
        if (ok.empty() || !ok.isContinuous())
            ok = Mat(n, 1, CV_8U);   // not create(): on a non-continuous status of this size it is a no-op
        const TermCriteria& tc = state_.params.inverseCriteria;
        const int maxIter = maxInverseIterations(tc);
        const int failed = inversePoints(state_.model, PointPairs(d.data, u.points(), d.depth()), n, ok.ptr<uchar>(),
                                         maxIter, tc.epsilon, inverseLattice_.get());
        u.finish();
        if (status.needed() && ok.data != status.getMat().data)
            ok.copyTo(status);
        return failed;
    }

    void distortPoints(InputArray src, OutputArray dst) const CV_OVERRIDE
    {
        CV_INSTRUMENT_REGION();
        checkFitted();
        if (src.empty())
        {
            dst.release();
            return;
        }
        const Mat u = pointPairs(src, "src");
        PointsOutput d(u, dst);
        forwardPoints(state_.model, PointPairs(u.data, d.points(), u.depth()), u.checkVector(2));
        d.finish();
    }

    void initUndistortRectifyMap(Size size, int m1type, OutputArray map1, OutputArray map2,
                                 InputArray newProjection, Size srcSize) const CV_OVERRIDE
    {
        CV_INSTRUMENT_REGION();
        checkFitted();
        checkImageSize(size, "the map size");
        if (m1type <= 0)
            m1type = CV_16SC2;
        CV_CheckType(m1type, m1type == CV_16SC2 || m1type == CV_32FC1 || m1type == CV_32FC2,
                     "map type must be CV_16SC2, CV_32FC1 or CV_32FC2");
        const Size fitted = state_.model.imageSize;
        if (srcSize.area() == 0 || srcSize == fitted)
        {
            computeUndistortMaps(state_.model, size, projectionInverse(newProjection), m1type, map1, map2);
            return;
        }
        checkImageSize(srcSize, "srcSize");
        // Source pixel centres of a resampled view: x_src + 1/2 = (x + 1/2) * srcSize / fitted size.
        const double sx = (double)srcSize.width / fitted.width, sy = (double)srcSize.height / fitted.height;
        const Matx33d S(sx, 0, 0.5 * (sx - 1), 0, sy, 0.5 * (sy - 1), 0, 0, 1);
        const Matx33d Pinv = newProjection.empty() ? S.inv() : projectionInverse(newProjection);
        Mat xy;
        computeUndistortMaps(state_.model, size, Pinv, CV_32FC2, xy, noArray());
        transform(xy, xy, Matx23f((float)sx, 0, (float)S(0, 2), 0, (float)sy, (float)S(1, 2)));
        if (m1type == CV_32FC2)
        {
            xy.copyTo(map1);
            map2.release();
        }
        else
            convertMaps(xy, noArray(), map1, map2, m1type);
    }

    void undistortImage(InputArray src, OutputArray dst, int interpolation, int borderMode,
                        const Scalar& borderValue, InputArray newProjection, Size newSize,
                        int sizePolicy) const CV_OVERRIDE
    {
        CV_INSTRUMENT_REGION();
        checkFitted();
        CV_Assert(!src.empty() && "src image must not be empty");
        CV_Check(sizePolicy, sizePolicy == IMAGE_SIZE_EXACT || sizePolicy == IMAGE_SIZE_RESCALE,
                 "sizePolicy must be IMAGE_SIZE_EXACT or IMAGE_SIZE_RESCALE");
        const Size fitted = state_.model.imageSize;
        if (src.size() != fitted && sizePolicy == IMAGE_SIZE_EXACT)
            CV_Error_(Error::StsUnmatchedSizes,
                      ("src is %d x %d but the model was fitted to %d x %d images; for the same view resampled "
                       "(binning, resizing) pass IMAGE_SIZE_RESCALE", src.cols(), src.rows(), fitted.width, fitted.height));
        const Size size = newSize.area() > 0 ? newSize : src.size();
        Mat map1, map2;
        if (interpolation == INTER_CUBIC_BSPLINE)
        {
            initUndistortRectifyMap(size, CV_32FC2, map1, map2, newProjection, src.size());
            remapBSpline(src, dst, map1, noArray(), borderMode, borderValue);
            return;
        }
        initUndistortRectifyMap(size, CV_16SC2, map1, map2, newProjection, src.size());
        remap(src, dst, map1, map2, interpolation, borderMode, borderValue);
    }

    Mat getOptimalNewProjection(double alpha, Size newSize) const CV_OVERRIDE
    {
        checkFitted();
        CV_Check(alpha, alpha >= 0 && alpha <= 1, "alpha must be in [0, 1]");
        return Mat(optimalNewProjection(state_.model, alpha, newSize.area() > 0 ? newSize : state_.model.imageSize), true);
    }

    Mat getPlaneProjection(int view, double pixelsPerUnit, Size newSize) const CV_OVERRIDE
    {
        checkView(view, state_.homographies.size());
        return Mat(planeProjection(state_.homographies[view], state_.model.imageSize, pixelsPerUnit,
                                   newSize.area() > 0 ? newSize : state_.model.imageSize), true);
    }

    void computeUncertaintyMap(Size size, OutputArray stddev, InputArray newProjection) const CV_OVERRIDE
    {
        checkFitted();
        checkImageSize(size, "the map size");
        computeUncertainty(state_.model, size, projectionInverse(newProjection), stddev, state_.centerStdDev,
                           state_.nodeHull, state_.selectionSpread);
    }

    Params getParams() const CV_OVERRIDE { return state_.params; }
    Point2d getCenter() const CV_OVERRIDE { checkFitted(); return state_.model.center; }
    Mat getHomography(int view) const CV_OVERRIDE
    {
        checkView(view, state_.homographies.size());
        return Mat(state_.homographies[view], true);
    }
    int getNumViews() const CV_OVERRIDE { return (int)state_.homographies.size(); }
    Size getImageSize() const CV_OVERRIDE { return state_.model.imageSize; }
    int getNumControlRadii() const CV_OVERRIDE { return state_.model.numRadial(); }
    Size getControlLattice() const CV_OVERRIDE { return state_.model.lattice; }
    int getPolynomialDegree() const CV_OVERRIDE { return state_.model.polyDegree; }
    double getSmoothing() const CV_OVERRIDE { return state_.smoothing; }
    RBFKernel getAsymmetricKernel() const CV_OVERRIDE { return static_cast<RBFKernel>(state_.model.asymKernel); }
    double getRMS() const CV_OVERRIDE { return state_.rms; }
    double getCrossValidationError() const CV_OVERRIDE { return state_.cvError; }
    void getNodeResiduals(int view, OutputArray residuals) const CV_OVERRIDE
    {
        checkView(view, state_.residuals.size());
        state_.residuals[view].copyTo(residuals);
    }
    void getInlierMask(int view, OutputArray mask) const CV_OVERRIDE
    {
        checkView(view, state_.inlierMasks.size());
        state_.inlierMasks[view].copyTo(mask);
    }
    void correctTargetPoints(InputArray src, OutputArray dst) const CV_OVERRIDE
    {
        checkFitted();
        if (src.empty())
        {
            dst.release();
            return;
        }
        const Mat s = pointPairs(src, "src");
        const int n = s.checkVector(2);
        PointsOutput out(s, dst);
        if (s.depth() == CV_32F)
            moveTargetPoints(state_.targetOffsets, s.ptr<float>(), (float*)out.points(), n);
        else
            moveTargetPoints(state_.targetOffsets, s.ptr<double>(), (double*)out.points(), n);
        out.finish();
    }
    void computeRadialProfile(InputArray radii, OutputArray displacement) const CV_OVERRIDE
    {
        checkFitted();
        CV_CheckEQ(radii.channels(), 1, "radii must be single-channel");
        CV_CheckDepth(radii.depth(), radii.depth() == CV_32F || radii.depth() == CV_64F, "radii must be CV_32F or CV_64F");
        Mat rho;
        radii.getMat().convertTo(rho, CV_64F);
        const DistortionModel& m = state_.model;
        Mat out(rho.size(), CV_64F);
        for (int i = 0; i < rho.rows; i++)
            for (int j = 0; j < rho.cols; j++)
            {
                double delta, ddelta;
                m.radialProfile(rho.at<double>(i, j) / m.scale, delta, ddelta);
                out.at<double>(i, j) = delta * m.scale;
            }
        out.copyTo(displacement);
    }
    bool isReliable() const CV_OVERRIDE { checkFitted(); return state_.reliable; }
    bool isCenterFallback() const CV_OVERRIDE { return state_.centerFallback; }
    Point2d getCenterStdDev() const CV_OVERRIDE { return state_.centerStdDev; }
    String getFitReport() const CV_OVERRIDE { return state_.report; }

    bool empty() const CV_OVERRIDE { return state_.empty(); }
    void clear() CV_OVERRIDE
    {
        ModelState s;
        s.params = state_.params;
        setState(s);
    }
    String getDefaultName() const CV_OVERRIDE { return "microdistort_GenericDistortion"; }

    void write(FileStorage& fs) const CV_OVERRIDE
    {
        if (empty())
            CV_Error(Error::StsError, "GenericDistortion: nothing to save: call fit() or read() first");
        writeFormat(fs);
        fs << "name" << getDefaultName();
        fs << "version" << (int)MODEL_FORMAT_VERSION;
        writeParams(fs, state_.params);
        writeState(fs, state_);
    }

    void save(const String& filename) const CV_OVERRIDE
    {
        if (empty())   // before the file is created: a failed save must not truncate it
            CV_Error(Error::StsError, "GenericDistortion: nothing to save: call fit() or read() first");
        FileStorage fs(filename, FileStorage::WRITE);
        if (!fs.isOpened())
            CV_Error_(Error::StsError, ("GenericDistortion: cannot open '%s' for writing (does its folder exist?)",
                                        filename.c_str()));
        fs << getDefaultName() << "{";
        write(fs);
        fs << "}";
    }

    void read(const FileNode& fn) CV_OVERRIDE
    {
        checkModelNode(fn, getDefaultName());
        ModelState s;
        readParams(fn, s.params);
        checkParams(s.params);
        readState(fn, s);
        setState(s);   // only a fully read state replaces the current one
    }

private:
    void checkFitted() const
    {
        if (empty())
            CV_Error(Error::StsBadArg, "GenericDistortion: call fit() or read() first");
    }

    void checkView(int view, size_t numViews) const
    {
        checkFitted();
        CV_CheckGE(view, 0, "view index out of range");
        CV_CheckLT(view, (int)numViews, "view index out of range");
    }

    /** Replaces the model and its inverse lattice. Built here, once per model (~0.2 ms at
        2448 x 2048), the lattice starts every undistortPoints call, however few its points: a
        per-call lattice pays only from ~2e4 points, and without one each point costs two Newton
        steps instead of one. Results then do not depend on the size of the call either. */
    void setState(const ModelState& s)
    {
        state_ = s;
        inverseLattice_.reset();
        if (!state_.empty())
        {
            const TermCriteria& tc = state_.params.inverseCriteria;
            inverseLattice_.reset(new InverseLattice(state_.model, maxInverseIterations(tc), tc.epsilon));
        }
    }

    ModelState state_;
    std::unique_ptr<const InverseLattice> inverseLattice_;
};

} // namespace

Ptr<GenericDistortion> GenericDistortion::create(const GenericDistortion::Params& params)
{
    return makePtr<GenericDistortionImpl>(params);
}

Ptr<GenericDistortion> GenericDistortion::load(const String& filename, const String& objname)
{
    FileStorage fs;
    try
    {
        fs.open(filename, FileStorage::READ);
    }
    catch (const cv::Exception&)
    {
        throw;
    }
    catch (const std::exception& e)   // libopencv_core 4.6's YAML parser throws std::length_error on some input
    {
        CV_Error_(Error::StsParseError, ("GenericDistortion::load: cannot parse '%s': %s", filename.c_str(), e.what()));
    }
    if (!fs.isOpened())
        CV_Error_(Error::StsError, ("GenericDistortion::load: cannot open '%s'", filename.c_str()));
    const FileNode fn = objname.empty() ? fs.getFirstTopLevelNode() : fs[objname];
    if (fn.empty())
        CV_Error_(Error::StsParseError, ("GenericDistortion::load: '%s' has no node '%s'", filename.c_str(),
                                         objname.empty() ? "(any)" : objname.c_str()));
    Ptr<GenericDistortion> model = create();
    model->read(fn);
    return model;
}

}} // namespace cv::microdistort
