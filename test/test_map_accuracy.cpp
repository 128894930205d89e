// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "test_precomp.hpp"
#include "test_models.hpp"
#include "support/truths.hpp"
#include "../src/dense_map.hpp"
#include "../src/batch_eval.hpp"
#include "../src/map_compute.hpp"
#include "../src/persistence.hpp"
#include "../src/point_inverse.hpp"
#include "../src/rbf.hpp"

namespace opencv_test { namespace {

using cv::microdistort::GenericDistortion;
using cv::microdistort::detail::BatchModelStorage;
using cv::microdistort::detail::DistortionModel;
using cv::microdistort::detail::MapBuildInfo;
using cv::microdistort::detail::MAP_INTERP_TOL_PX;
using cv::microdistort::detail::ModelState;
using cv::microdistort::detail::computeUndistortMaps;
using cv::microdistort::detail::evalForwardBatch;
using cv::microdistort::detail::forwardPoints;
using cv::microdistort::detail::inversePoints;
using cv::microdistort::detail::newtonStepBatch;
using cv::microdistort::detail::PointPairs;
using cv::microdistort::detail::NewtonStepOut;

/** The internal model of a fitted GenericDistortion (through its persisted state). */
DistortionModel internalModel(const GenericDistortion& g)
{
    FileStorage fs("model.yml", FileStorage::WRITE | FileStorage::MEMORY);
    g.write(fs);
    const std::string text = fs.releaseAndGetString();
    FileStorage in(text, FileStorage::READ | FileStorage::MEMORY);
    ModelState s;
    cv::microdistort::detail::readState(in.root(), s);
    return s.model;
}

/** Largest |map(q) - D(Pinv q)| over every pixel of CV_32FC1 maps, exact D by the batched
    evaluator (checked against DistortionModel::forward in BatchEval.matches_forward), and over
    every 7th pixel of every 7th row by DistortionModel::forward itself. */
double maxMapError(const DistortionModel& model, const Matx33d& Pinv, const Mat& mx, const Mat& my)
{
    const BatchModelStorage storage(model);
    const int W = mx.cols;
    std::vector<double> rowErr(mx.rows, 0.0);
    cv::parallel_for_(Range(0, mx.rows), [&](const Range& r) {
        std::vector<double> ux(W), uy(W), dx(W), dy(W);
        for (int y = r.start; y < r.end; y++)
        {
            for (int x = 0; x < W; x++)
            {
                const Vec3d h = Pinv * Vec3d(x, y, 1);
                ux[x] = h[0] / h[2];
                uy[x] = h[1] / h[2];
            }
            evalForwardBatch(storage.get(), ux.data(), uy.data(), W, dx.data(), dy.data(), nullptr);
            double e = 0;
            for (int x = 0; x < W; x++)
            {
                e = std::max(e, std::hypot(mx.at<float>(y, x) - dx[x], my.at<float>(y, x) - dy[x]));
                if (x % 7 == 0 && y % 7 == 0)
                    e = std::max(e, cv::norm(Point2d(mx.at<float>(y, x), my.at<float>(y, x)) -
                                             model.forward(Point2d(ux[x], uy[x]))));
            }
            rowErr[y] = e;
        }
    });
    return *std::max_element(rowErr.begin(), rowErr.end());
}

/** The documented bound of the CV_32F maps: the interpolation tolerance plus half an ulp of the
    largest map value (the rounding to float, which exact evaluation has too). */
double mapBound(const Mat& mx, const Mat& my, double tolPx)
{
    return tolPx + std::max(cvtest::norm(mx, NORM_INF), cvtest::norm(my, NORM_INF)) / (1 << 24);
}

/** Maps of every type for one (model, size, Pinv); checks the three layouts against each other. */
void checkLayouts(const DistortionModel& model, Size size, const Matx33d& Pinv, Mat& mx, Mat& my,
                  MapBuildInfo* info = nullptr, double tolPx = MAP_INTERP_TOL_PX)
{
    Mat mxy, m16, mfrac;
    computeUndistortMaps(model, size, Pinv, CV_32FC1, mx, my, info, tolPx);
    computeUndistortMaps(model, size, Pinv, CV_32FC2, mxy, noArray(), nullptr, tolPx);
    computeUndistortMaps(model, size, Pinv, CV_16SC2, m16, mfrac, nullptr, tolPx);
    Mat planar;
    cv::merge(std::vector<Mat>{ mx, my }, planar);
    EXPECT_EQ(0.0, cvtest::norm(planar, mxy, NORM_INF));   // same floats in both float layouts
    Mat c16, cfrac;
    cv::convertMaps(mxy, noArray(), c16, cfrac, CV_16SC2);
    EXPECT_EQ(0.0, cvtest::norm(m16, c16, NORM_INF));      // fixed point exactly as cv::convertMaps
    EXPECT_EQ(0.0, cvtest::norm(mfrac, cfrac, NORM_INF));
}

/** The automatic fit of one grid view of `truth` (pitch 50 px, 0.02 px noise) into fitted, and its
    internal model. */
DistortionModel fitGridView(const DistortionTruth& truth, Size size, RNG& rng, Ptr<GenericDistortion>& fitted)
{
    const SyntheticView view = makeGridView(truth, size, 50, 0.02, rng);
    fitted = GenericDistortion::create();
    fitted->fit(view.objectPoints2d, view.imagePoints, size);
    return internalModel(*fitted);
}

typedef testing::TestWithParam<TruthKind> Microdistort_MapAccuracyFitted;

TEST_P(Microdistort_MapAccuracyFitted, truth)
{
    const Size size(1224, 1024);
    RNG rng(0x3a9c1 + (int)GetParam());
    const Ptr<DistortionTruth> truth = makeTruth(GetParam(), size);
    Ptr<GenericDistortion> fitted;
    const DistortionModel model = fitGridView(*truth, size, rng, fitted);
    SCOPED_TRACE(truth->name() + ": " + fitted->getFitReport());

    // Identity projection: the displacement from the pixel is interpolated; the default tolerance
    // (the CV_32F maps within 1e-4 px below 1024 px) and the loose one the maps promise at the largest sizes (within 1e-3 px).
    Mat mx, my;
    MapBuildInfo info;
    for (double tol : { MAP_INTERP_TOL_PX, 7.5e-4 })
    {
        SCOPED_TRACE(cv::format("tolerance %g px", tol));
        checkLayouts(model, size, Matx33d::eye(), mx, my, &info, tol);
        EXPECT_TRUE(info.lattice);   // the lattice path, not the exact fallback
        EXPECT_FALSE(info.idealBase);
        EXPECT_LE(maxMapError(model, Matx33d::eye(), mx, my), mapBound(mx, my, tol));
    }
    EXPECT_LE(mapBound(mx, my, 7.5e-4), 1e-3);

    // A projection with a perspective row (w changes by ~8 % over the image) after the optimal
    // scaling: the projective step is exact per pixel, D(u) - u is interpolated.
    Matx33d P;
    fitted->getOptimalNewProjection(0.5).convertTo(Mat(P, false), CV_64F);
    P = Matx33d(1, 0, 0, 0, 1, 0, 4e-5, -3e-5, 1) * P;
    const Matx33d Pinv = P.inv();
    checkLayouts(model, size, Pinv, mx, my, &info);
    EXPECT_TRUE(info.lattice);
    EXPECT_TRUE(info.idealBase);
    EXPECT_LE(maxMapError(model, Pinv, mx, my), mapBound(mx, my, MAP_INTERP_TOL_PX));
}

// Every truth of the accuracy suite.
INSTANTIATE_TEST_CASE_P(/**/, Microdistort_MapAccuracyFitted,
                        testing::Values(TRUTH_NONE, TRUTH_RADIAL, TRUTH_DIVISION, TRUTH_BROWN_CONRADY,
                                        TRUTH_RATIONAL_PRISM, TRUTH_STRONG_BARREL, TRUTH_RADIAL_BUMPS,
                                        TRUTH_RADIAL_WAVES));

// A wide-angle profile moves the corners by hundreds of px: the displacement's whole pixels go to
// the base exactly, so the float rounding of the row polynomials does not use up the tolerance and
// the cells are interpolated, not evaluated pixel by pixel.
TEST(Microdistort_MapAccuracy, large_displacements_are_interpolated_within_the_tolerance)
{
    const Size size(1224, 1024);
    const Ptr<DistortionTruth> truth = makeWideAngleTruth(size, 100);
    RNG rng(0x1a7e);
    Ptr<GenericDistortion> fitted;
    const DistortionModel model = fitGridView(*truth, size, rng, fitted);
    SCOPED_TRACE(fitted->getFitReport());
    Mat mx, my;
    MapBuildInfo info;
    checkLayouts(model, size, Matx33d::eye(), mx, my, &info);
    double largest = 0;
    for (int y = 0; y < size.height; y++)
        for (int x = 0; x < size.width; x++)
            largest = std::max(largest, std::hypot((double)mx.at<float>(y, x) - x, (double)my.at<float>(y, x) - y));
    EXPECT_GT(largest, 100.0);   // the case this is about
    EXPECT_LE(maxMapError(model, Matx33d::eye(), mx, my), mapBound(mx, my, MAP_INTERP_TOL_PX));
    EXPECT_TRUE(info.lattice);
    EXPECT_LT((double)info.exactCells * 64, 0.01 * size.area()) << info.exactCells << " exact cells of 8 x 8 px";
}

/** 5 radii of radialKernel + a 5 x 4 lattice of asymKernel + the thin-prism tail with random weights
    (kernels other than the fitted defaults too): a few px of distortion over 640 x 480. */
DistortionModel makeKernelMixModel(RNG& rng, int radialKernel, int asymKernel)
{
    return makeRandomModel(rng, Size(640, 480), Point2d(333.3, 222.2), 5, radialKernel, Size(5, 4), asymKernel, 3e-3);
}

/** A polynomial field of `degree` with coefficients of about 1 px at the image corners in all. */
void setRandomPolynomial(RNG& rng, DistortionModel& m, int degree)
{
    m.setPolynomial(degree);
    for (double& c : m.polyCoeffs)
        c = rng.uniform(-1.0, 1.0) / m.scale / std::sqrt((double)m.polyCoeffs.size());
}

TEST(Microdistort_MapAccuracy, odd_sizes_and_threads)
{
    RNG rng(0x0dd5);
    const DistortionModel model = makeKernelMixModel(rng, cv::microdistort::RBF_GAUSSIAN, cv::microdistort::RBF_MULTIQUADRIC);
    const Matx33d perspective(1.02, 0.01, -5.5, -0.02, 0.99, 3.25, 6e-5, -4e-5, 1.0);
    for (const Size& size : { Size(517, 389), Size(1001, 37), Size(33, 300) })
        for (const Matx33d& Pinv : { Matx33d::eye(), perspective })
        {
            SCOPED_TRACE(cv::format("%dx%d%s", size.width, size.height, Pinv == perspective ? " perspective" : ""));
            Mat mx, my;
            checkLayouts(model, size, Pinv, mx, my);
            EXPECT_LE(maxMapError(model, Pinv, mx, my), mapBound(mx, my, MAP_INTERP_TOL_PX));
            EXPECT_LE(maxMapError(model, Pinv, mx, my), 1e-4);   // px, coordinates below 1024 px
            checkLayouts(model, size, Pinv, mx, my, nullptr, 7.5e-4);
            EXPECT_LE(maxMapError(model, Pinv, mx, my), mapBound(mx, my, 7.5e-4));

            // One thread and the default pool give the same bits, for every layout.
            const int nthreads = getNumThreads();
            for (int m1type : { CV_32FC1, CV_32FC2, CV_16SC2 })
            {
                Mat a1, a2, b1, b2;
                computeUndistortMaps(model, size, Pinv, m1type, a1, a2);
                setNumThreads(1);
                computeUndistortMaps(model, size, Pinv, m1type, b1, b2);
                setNumThreads(nthreads);
                EXPECT_EQ(0, std::memcmp(a1.data, b1.data, a1.total() * a1.elemSize()));
                if (!a2.empty())
                {
                    EXPECT_EQ(0, std::memcmp(a2.data, b2.data, a2.total() * a2.elemSize()));
                }
            }
        }
}

// Each stripe of rows chooses between the lattice and exact evaluation. A perspective Pinv whose
// horizon lies just below the map stretches the lower rows over a wide, strongly curved part of
// the model, where the lattice would cost more evaluations than those rows have pixels; the
// upper rows are still interpolated. The choice does not depend on the threads (a thread copies
// the nodes a stripe shares with the one it built just before, and counts them as evaluations).
TEST(Microdistort_MapAccuracy, each_stripe_takes_the_cheaper_path)
{
    RNG rng(0x5721);
    const DistortionModel model = makeRandomModel(rng, Size(640, 480), Point2d(333.3, 222.2), 3,
                                                  cv::microdistort::RBF_CUBIC, Size(5, 4),
                                                  cv::microdistort::RBF_THIN_PLATE, 3e-3);
    const Size size(640, 480);
    const Matx33d Pinv(1, 0, 0, 0, 1, 0, 0, -1.0 / 700, 1);   // horizon at y = 700
    MapBuildInfo info;
    Mat mx, my;
    checkLayouts(model, size, Pinv, mx, my, &info);
    EXPECT_FALSE(info.lattice);
    EXPECT_GE(info.exactStripes, 1);
    EXPECT_GT(info.leaves, 0);
    EXPECT_LT(info.evaluations, (size_t)size.area());
    EXPECT_LE(maxMapError(model, Pinv, mx, my), mapBound(mx, my, MAP_INTERP_TOL_PX));

    const int nthreads = getNumThreads();
    Mat ax, ay;
    MapBuildInfo one;
    setNumThreads(1);
    computeUndistortMaps(model, size, Pinv, CV_32FC1, ax, ay, &one);
    setNumThreads(nthreads);
    EXPECT_EQ(0, std::memcmp(mx.data, ax.data, mx.total() * mx.elemSize()));
    EXPECT_EQ(0, std::memcmp(my.data, ay.data, my.total() * my.elemSize()));
    EXPECT_EQ(info.exactStripes, one.exactStripes);
    EXPECT_EQ(info.leaves, one.leaves);
}

TEST(Microdistort_MapAccuracy, optimized_and_baseline_paths_agree)
{
    // The kernels are dispatched (AVX2 / AVX-512); setUseOptimized(false) forces the baseline.
    // Fused and separate multiply-adds round differently, so the two agree to the map bound.
    RNG rng(0xba5e);
    const DistortionModel model = makeKernelMixModel(rng, cv::microdistort::RBF_CUBIC, cv::microdistort::RBF_THIN_PLATE);
    const Size size(643, 211);
    const bool optimized = cv::useOptimized();
    Mat ax, ay, bx, by;
    computeUndistortMaps(model, size, Matx33d::eye(), CV_32FC1, ax, ay);
    cv::setUseOptimized(false);
    computeUndistortMaps(model, size, Matx33d::eye(), CV_32FC1, bx, by);
    cv::setUseOptimized(optimized);
    EXPECT_LE(cvtest::norm(ax, bx, NORM_INF), 2 * mapBound(ax, ay, MAP_INTERP_TOL_PX));
    EXPECT_LE(cvtest::norm(ay, by, NORM_INF), 2 * mapBound(ax, ay, MAP_INTERP_TOL_PX));
}

TEST(Microdistort_MapAccuracy, default_tolerance_follows_float_rounding)
{
    using cv::microdistort::detail::mapTolerance;
    EXPECT_EQ(MAP_INTERP_TOL_PX, mapTolerance(Size(1024, 768)));   // coordinates below 1024 px
    EXPECT_EQ(std::ldexp(1.0, -14), mapTolerance(Size(1025, 10)));  // [1024, 2048): half ulp 6.1e-5 px
    EXPECT_EQ(std::ldexp(1.0, -13), mapTolerance(Size(2448, 2048)));
    EXPECT_EQ(std::ldexp(1.0, -13), mapTolerance(Size(4096, 3000)));   // largest coordinate 4095 px
    EXPECT_EQ(std::ldexp(1.0, -12), mapTolerance(Size(3000, 4097)));
    EXPECT_LE(mapTolerance(Size(8192, 8192)), 1e-3 - std::ldexp(1.0, -11));   // + float rounding <= 1e-3

    // A wide strip with coordinates above 2048 px: the default maps keep the documented bound.
    RNG rng(0x51de);
    const DistortionModel model = makeKernelMixModel(rng, cv::microdistort::RBF_CUBIC, cv::microdistort::RBF_THIN_PLATE);
    const Size size(2400, 48);
    Mat mx, my;
    computeUndistortMaps(model, size, Matx33d::eye(), CV_32FC1, mx, my);
    EXPECT_LE(maxMapError(model, Matx33d::eye(), mx, my), mapBound(mx, my, mapTolerance(size)));
    EXPECT_LE(maxMapError(model, Matx33d::eye(), mx, my), 2.5e-4);   // px
}

TEST(Microdistort_BatchEval, matches_forward)
{
    RNG rng(0xe7a1);
    const int kernels[] = { cv::microdistort::RBF_THIN_PLATE, cv::microdistort::RBF_CUBIC, cv::microdistort::RBF_LINEAR,
                            cv::microdistort::RBF_QUINTIC, cv::microdistort::RBF_GAUSSIAN,
                            cv::microdistort::RBF_MULTIQUADRIC, cv::microdistort::RBF_INVERSE_MULTIQUADRIC };
    for (int rk : kernels)
        for (int ak : kernels)
        {
            SCOPED_TRACE(cv::format("radial kernel %d, lattice kernel %d", rk, ak));
            DistortionModel model = makeKernelMixModel(rng, rk, ak);
            model.useQuartic = (rk + ak) % 2 == 0;   // the quartic tail in half of the pairs
            model.quartic = Vec2d(rng.uniform(-3e-3, 3e-3), rng.uniform(-3e-3, 3e-3));
            if ((rk + 2 * ak) % 3 == 0)   // and a polynomial field in a third, of several degrees
                setRandomPolynomial(rng, model, 2 + (rk + ak) % 7);
            const BatchModelStorage storage(model);
            // An odd count (SIMD tail), points over and beyond the image, one exactly on a
            // control point (r = 0) and one on the COD (rho = 0).
            const int n = 37;
            std::vector<double> ux(n), uy(n), dx(n), dy(n), jac(4 * n), vx(n), vy(n);
            for (int i = 0; i < n; i++)
            {
                ux[i] = rng.uniform(-100.0, 740.0);
                uy[i] = rng.uniform(-100.0, 580.0);
            }
            const Point2d c0 = model.origin + model.controlPoints[7] * model.scale;
            ux[3] = c0.x; uy[3] = c0.y;
            ux[4] = model.center.x; uy[4] = model.center.y;
            evalForwardBatch(storage.get(), ux.data(), uy.data(), n, dx.data(), dy.data(), jac.data());
            evalForwardBatch(storage.get(), ux.data(), uy.data(), n, vx.data(), vy.data(), nullptr);
            double errD = 0, errJ = 0;
            for (int i = 0; i < n; i++)
            {
                Matx22d J;
                const Point2d d = model.forward(Point2d(ux[i], uy[i]), J);
                errD = std::max(errD, cv::norm(Point2d(dx[i], dy[i]) - d));
                errD = std::max(errD, cv::norm(Point2d(vx[i], vy[i]) - d));
                for (int c = 0; c < 4; c++)
                    errJ = std::max(errJ, std::abs(jac[4 * i + c] - J.val[c]));
            }
            EXPECT_LE(errD, 1e-10);   // px: double rounding of coordinates < 1000 px is ~1e-13
            EXPECT_LE(errJ, 1e-10);   // dimensionless
        }
}

TEST(Microdistort_ForwardPoints, matches_forward)
{
    RNG rng(0xf0d1);
    const DistortionModel model = makeKernelMixModel(rng, cv::microdistort::RBF_CUBIC, cv::microdistort::RBF_THIN_PLATE);
    // Several blocks and a partial last one.
    const int n = 1000;
    std::vector<Point2d> u(n), d(n);
    for (int i = 0; i < n; i++)
        u[i] = Point2d(rng.uniform(-40.0, 680.0), rng.uniform(-40.0, 520.0));
    forwardPoints(model, PointPairs(u.data(), d.data()), n);
    double err = 0;
    for (int i = 0; i < n; i++)
        err = std::max(err, cv::norm(d[i] - model.forward(u[i])));
    EXPECT_LE(err, 1e-10);   // px, as the batched evaluation itself
    EXPECT_THROW(forwardPoints(model, PointPairs(u.data(), d.data()), -1), cv::Exception);
}

/** Points for the remainder-bound test: uniform over the image, and a third within 0.5-40 px of
    where the bound's terms grow (the COD, the lattice centres, the radii's knot circles). */
std::vector<Point2d> pointsNearSingularities(RNG& rng, const DistortionModel& m, int n)
{
    std::vector<Point2d> u(n);
    for (int i = 0; i < n; i++)
    {
        const double r = std::exp(rng.uniform(std::log(0.5), std::log(40.0))), a = rng.uniform(0.0, 2 * CV_PI);
        const Point2d off(r * std::cos(a), r * std::sin(a));
        switch (i % 6)
        {
        case 0: u[i] = m.center + off; break;
        case 1: u[i] = m.origin + m.controlPoints[rng.uniform(0, m.numControl())] * m.scale + off; break;
        case 2:
        {
            const double rho = m.radii[rng.uniform(0, m.numRadial())] * m.scale;
            u[i] = m.center + Point2d(rho * std::cos(a), rho * std::sin(a)) + off * (1 / r) * rng.uniform(0.5, 40.0);
            break;
        }
        default: u[i] = Point2d(rng.uniform(0.0, m.imageSize.width - 1.0), rng.uniform(0.0, m.imageSize.height - 1.0));
        }
    }
    return u;
}

/** The rounding of one evaluation of D at u, px: 1e-12, plus with radialTerms 32 ulp of the radial
    part's terms there (a quintic psi_j sums phi(rho + rho_j) = (rho + rho_j)^5 and its like for a
    result of rho_j^2 rho^3, and its outermost radius lies at twice the image's). */
double evaluationRounding(const DistortionModel& m, Point2d u, bool radialTerms)
{
    if (!radialTerms)
        return 1e-12;
    const double rho = cv::norm(u - m.center) / m.scale;
    double terms = 0;
    for (size_t j = 0; j < m.radii.size(); j++)
        terms += std::abs(m.radialWeights[j]) *
                 cv::microdistort::detail::rbfPhi(m.radialKernel, rho + m.radii[j], m.radialShape);
    return 1e-12 + 32 * DBL_EPSILON * m.scale * terms;
}

/** The bound's check on one model: no violation for steps of 1e-4 .. 3 px in 8 directions from
    each point, certification of most short steps, and a median over points of the tightest
    direction's bound / remainder of at most maxRatio; evaluations compared to within
    evaluationRounding(). */
void checkRemainderBound(RNG& rng, const DistortionModel& m, double maxRatio, bool radialRounding)
{
    const BatchModelStorage storage(m);
    ASSERT_TRUE(storage.get().boundable);
    const int points = 400, dirs = 8, n = points * dirs;
    const std::vector<Point2d> base = pointsNearSingularities(rng, m, points);
    std::vector<double> ux(n), uy(n), dx(n), dy(n), nx(n), ny(n), resid(n), step(n), bound(n);
    for (int p = 0; p < points; p++)
    {
        const double len = std::exp(rng.uniform(std::log(1e-4), std::log(3.0))), a0 = rng.uniform(0.0, CV_PI);
        const Point2d D0 = m.forward(base[p]);
        for (int k = 0; k < dirs; k++)
        {
            const int i = p * dirs + k;
            const double a = a0 + CV_PI * k / dirs;   // half a turn: the remainder is even in s to leading order
            ux[i] = base[p].x; uy[i] = base[p].y;
            dx[i] = D0.x + len * std::cos(a); dy[i] = D0.y + len * std::sin(a);
        }
    }
    const NewtonStepOut out(nx.data(), ny.data(), resid.data(), step.data(), bound.data());
    newtonStepBatch(storage.get(), ux.data(), uy.data(), dx.data(), dy.data(), n, out);
    int shortSteps = 0, shortApplied = 0, violations = 0;
    double worstExcess = 0;
    std::vector<double> ratios;
    for (int p = 0; p < points; p++)
    {
        double tightest = DBL_MAX;
        for (int k = 0; k < dirs; k++)
        {
            const int i = p * dirs + k;
            const Point2d u0(ux[i], uy[i]), d(dx[i], dy[i]);
            Matx22d J;
            const Point2d r = m.forward(u0, J) - d;
            const Point2d s(J.inv() * Vec2d(r.x, r.y));
            ASSERT_NEAR(resid[i], cv::norm(r), evaluationRounding(m, u0, radialRounding));
            ASSERT_LE(cv::norm(Point2d(nx[i], ny[i]) - (u0 - s)), 1e-9 * (1 + cv::norm(s)));
            ASSERT_NEAR(step[i], cv::norm(s), 1e-9 * (1 + cv::norm(s)));
            shortSteps += step[i] < 1e-3 ? 1 : 0;
            if (!std::isfinite(bound[i]))
                continue;
            shortApplied += step[i] < 1e-3 ? 1 : 0;
            const double actual = cv::norm(m.forward(Point2d(nx[i], ny[i])) - d);
            if (!(actual <= bound[i] + evaluationRounding(m, Point2d(nx[i], ny[i]), radialRounding)))
            {
                violations++;
                worstExcess = std::max(worstExcess, actual / bound[i]);
            }
            if (actual > 1e-10)
                tightest = std::min(tightest, bound[i] / actual);
        }
        if (tightest < DBL_MAX)
            ratios.push_back(tightest);
    }
    EXPECT_EQ(0, violations) << "worst remainder / bound " << worstExcess;
    EXPECT_GE(shortApplied, 0.9 * shortSteps);   // the inversion's steps are mostly this short
    ASSERT_GE(ratios.size(), 50u);
    std::nth_element(ratios.begin(), ratios.begin() + ratios.size() / 2, ratios.end());
    EXPECT_LE(ratios[ratios.size() / 2], maxRatio);
}

enum ModelPart { PART_RADIAL, PART_LATTICE, PART_QUADRATIC, PART_QUARTIC, PART_POLYNOMIAL, PART_ALL };

/** checkRemainderBound() on each part of a model alone (where its term of the bound is close to
    attained in some direction) and on all parts together, for each pair of kernels given. */
void checkRemainderBoundByPart(RNG& rng, const std::vector<int>& parts, const std::vector<int>& radialKernels,
                               const std::vector<int>& latticeKernels)
{
    for (int part : parts)
        for (int rk : radialKernels)
            for (int ak : latticeKernels)
            {
                if ((part == PART_QUADRATIC || part == PART_QUARTIC || part == PART_POLYNOMIAL) &&
                    (rk != radialKernels[0] || ak != latticeKernels[0]))
                    continue;   // no kernel involved
                if (part == PART_RADIAL && ak != latticeKernels[0])
                    continue;   // the lattice is cleared
                SCOPED_TRACE(cv::format("part %d, radial kernel %d, lattice kernel %d", part, rk, ak));
                DistortionModel m = makeKernelMixModel(rng, rk, ak);
                m.useQuartic = true;
                m.quartic = Vec2d(2e-3, -1.5e-3);
                if (part != PART_RADIAL && part != PART_ALL)
                    std::fill(m.radialWeights.begin(), m.radialWeights.end(), 0.0);
                if (part != PART_LATTICE && part != PART_ALL)
                    std::fill(m.controlWeights.begin(), m.controlWeights.end(), Vec2d());
                if (part == PART_LATTICE)   // one centre: its term alone is nearly attained (no cancellation)
                {
                    std::fill(m.controlWeights.begin() + 1, m.controlWeights.end(), Vec2d());
                    m.controlWeights[0] *= 30;
                }
                m.useQuadratic = part == PART_QUADRATIC || part == PART_ALL;
                m.useQuartic = part == PART_QUARTIC || part == PART_ALL;
                if (part == PART_POLYNOMIAL || part == PART_ALL)
                    setRandomPolynomial(rng, m, 8);
                // Parts together: the triangle inequality. The quintic's outermost radius puts large
                // terms into every evaluation.
                checkRemainderBound(rng, m, part == PART_ALL ? 20.0 : 3.0, rk == cv::microdistort::RBF_QUINTIC);
            }
}

TEST(Microdistort_NewtonStep, remainder_bound_holds)
{
    // The residual a step leaves, |D(u - s) - d| with s = J^-1 (D(u) - d), is the step's
    // second-order remainder.
    RNG rng(0xb0d5);
    checkRemainderBoundByPart(rng, { PART_RADIAL, PART_LATTICE, PART_QUADRATIC, PART_QUARTIC, PART_POLYNOMIAL, PART_ALL },
                              { cv::microdistort::RBF_CUBIC, cv::microdistort::RBF_THIN_PLATE },
                              { cv::microdistort::RBF_CUBIC, cv::microdistort::RBF_THIN_PLATE, cv::microdistort::RBF_QUINTIC });
}

TEST(Microdistort_NewtonStep, remainder_bound_holds_for_the_quintic_radial_part)
{
    // Its radii as the fit places them (two at and beyond the image), alone and with every other part.
    RNG rng(0x5e71);
    checkRemainderBoundByPart(rng, { PART_RADIAL, PART_ALL }, { cv::microdistort::RBF_QUINTIC },
                              { cv::microdistort::RBF_THIN_PLATE, cv::microdistort::RBF_QUINTIC });
}

TEST(Microdistort_InversePoints, converged_or_flagged)
{
    RNG rng(0x1a7e);
    const DistortionModel model = makeKernelMixModel(rng, cv::microdistort::RBF_CUBIC, cv::microdistort::RBF_THIN_PLATE);
    const double tol = 1e-9;   // px
    // Enough points for the lattice start (64 px nodes over 640 x 480: 13 x 11) and few points
    // (first-order start); some outside the image.
    for (int n : { 5000, 25 })
    {
        SCOPED_TRACE(cv::format("%d points", n));
        std::vector<Point2d> d(n), u(n);
        for (int i = 0; i < n; i++)
            d[i] = Point2d(rng.uniform(-40.0, 680.0), rng.uniform(-40.0, 520.0));
        std::vector<uchar> status(n);
        const int failed = inversePoints(model, PointPairs(d.data(), u.data()), n, status.data(), 20, tol);
        EXPECT_EQ(0, failed);
        double maxRes = 0, maxDiff = 0;
        for (int i = 0; i < n; i++)
        {
            EXPECT_EQ(1, status[i]);
            maxRes = std::max(maxRes, cv::norm(model.forward(u[i]) - d[i]));
            Point2d ref;
            ASSERT_TRUE(model.inverse(d[i], ref, 50, 1e-12));
            maxDiff = std::max(maxDiff, cv::norm(ref - u[i]));
        }
        EXPECT_LE(maxRes, tol);
        EXPECT_LE(maxDiff, 1e-8);   // px: |J^-1| ~ 1 times the residual bound, with margin

        // The same bits with one thread.
        std::vector<Point2d> u1(n);
        const int nthreads = getNumThreads();
        setNumThreads(1);
        inversePoints(model, PointPairs(d.data(), u1.data()), n, nullptr, 20, tol);
        setNumThreads(nthreads);
        EXPECT_EQ(0, std::memcmp(u.data(), u1.data(), n * sizeof(Point2d)));
    }

    // No iterations allowed: only an exactly converged start could pass; the others are NaN, status 0.
    std::vector<Point2d> d = { Point2d(100.25, 200.5), Point2d(std::numeric_limits<double>::quiet_NaN(), 3.0) };
    std::vector<Point2d> u(d.size());
    std::vector<uchar> status(d.size());
    EXPECT_EQ(2, inversePoints(model, PointPairs(d.data(), u.data()), (int)d.size(), status.data(), 0, tol));
    for (size_t i = 0; i < d.size(); i++)
    {
        EXPECT_EQ(0, status[i]);
        EXPECT_TRUE(cvIsNaN(u[i].x) && cvIsNaN(u[i].y));
    }
    EXPECT_THROW(inversePoints(model, PointPairs(d.data(), u.data()), 1, status.data(), 20, 0.0), cv::Exception);
}

}} // namespace
