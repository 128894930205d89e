// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// Checks of the test helpers themselves (truths, grid synthesiser, frame-free error): every
// accuracy test trusts them, so they are tested against independent facts here.

#include "test_precomp.hpp"
#include "support/truths.hpp"
#include "support/frame_free_error.hpp"

namespace opencv_test { namespace {

//! Points over the whole image, borders included.
std::vector<cv::Point2d> imageGrid(cv::Size sz, double step)
{
    std::vector<cv::Point2d> p;
    for (double y = 0; y <= sz.height - 1; y += step)
        for (double x = 0; x <= sz.width - 1; x += step)
            p.push_back(cv::Point2d(x, y));
    return p;
}

//! Documented corner magnitudes at 2448x2048 (test_truths.hpp), px, with 0.05 px of rounding slack.
struct CornerRange { TruthKind kind; double lo, hi; };
const CornerRange kCornerRanges[] = {
    { TRUTH_NONE,           0.0,  0.0  },
    { TRUTH_RADIAL,         3.8,  6.6  },
    { TRUTH_DIVISION,       7.1,  12.8 },
    { TRUTH_BROWN_CONRADY,  8.1,  13.6 },
    { TRUTH_RATIONAL_PRISM, 7.5,  13.1 },
    { TRUTH_STRONG_BARREL,  2.6,  18.1 },
    { TRUTH_RADIAL_BUMPS,   3.8,  6.5  },
    { TRUTH_RADIAL_WAVES,   3.6,  6.8  },
};

typedef testing::TestWithParam<int> Microdistort_TestTruth;

TEST_P(Microdistort_TestTruth, inverse_accuracy)
{
    const cv::Size sz = defaultTruthImageSize();
    const cv::Ptr<DistortionTruth> truth = makeTruth((TruthKind)GetParam(), sz);
    const double kInverseTolPx = 1e-11;   // undistort() aims at 1e-12 px; coordinates ~2e3 px round off at ~5e-13
    double worstFwd = 0, worstBack = 0;
    // Beyond the image by 50 px: models are evaluated a little outside too.
    for (const cv::Point2d& p : imageGrid(sz + cv::Size(100, 100), 37))
    {
        const cv::Point2d d = p - cv::Point2d(50, 50);
        const cv::Point2d u = truth->undistort(d);
        worstFwd = std::max(worstFwd, cv::norm(truth->distort(u) - d));
        worstBack = std::max(worstBack, cv::norm(truth->undistort(truth->distort(d)) - d));
    }
    EXPECT_LE(worstFwd, kInverseTolPx) << truth->name();
    EXPECT_LE(worstBack, kInverseTolPx) << truth->name();
}

TEST_P(Microdistort_TestTruth, corner_magnitude_as_documented)
{
    const TruthKind kind = (TruthKind)GetParam();
    const cv::Size sz = defaultTruthImageSize();
    const cv::Ptr<DistortionTruth> truth = makeTruth(kind, sz);
    const std::vector<double> m = cornerMagnitudes(*truth, sz);
    const double lo = *std::min_element(m.begin(), m.end()), hi = *std::max_element(m.begin(), m.end());
    const CornerRange& r = kCornerRanges[kind];
    ASSERT_EQ(kind, r.kind);
    const double kSlackPx = 0.05;   // the documented values are rounded to 0.1 px
    EXPECT_GE(lo, r.lo - kSlackPx) << truth->name();
    EXPECT_LE(hi, r.hi + kSlackPx) << truth->name();
    EXPECT_LE(lo, r.lo + kSlackPx) << truth->name() << ": documented range is not tight";
    EXPECT_GE(hi, r.hi - kSlackPx) << truth->name() << ": documented range is not tight";
    if (kind != TRUTH_NONE)
    {
        // A real microscope: 1 - 20 px at the corners.
        EXPECT_GE(lo, 1.0) << truth->name();
        EXPECT_LE(hi, 20.0) << truth->name();
    }
}

TEST_P(Microdistort_TestTruth, scales_with_image_size)
{
    // Everything is defined relative to the image: at half the size the field is the same shape at
    // half the magnitude (up to the half-pixel shift of the image centre).
    const TruthKind kind = (TruthKind)GetParam();
    const cv::Size big = defaultTruthImageSize(), small(big.width / 2, big.height / 2);
    const std::vector<double> mBig = cornerMagnitudes(*makeTruth(kind, big), big);
    const std::vector<double> mSmall = cornerMagnitudes(*makeTruth(kind, small), small);
    for (size_t i = 0; i < mBig.size(); i++)
        EXPECT_NEAR(mSmall[i], 0.5 * mBig[i], 0.01 * mBig[i] + 1e-12) << "corner " << i;
}

INSTANTIATE_TEST_CASE_P(/**/, Microdistort_TestTruth, testing::Range(0, (int)TRUTH_KIND_COUNT));

TEST(Microdistort_TestTruths, nonparametric_part_amplitude)
{
    // The bumps and the waves are added to exactly the radial truth; their own peak must be the
    // 0.3 - 1 px the accuracy tests rely on (larger than the noise, smaller than the radial part).
    const cv::Size sz = defaultTruthImageSize();
    const cv::Ptr<DistortionTruth> radial = makeRadialPolynomialTruth(sz);
    for (const cv::Ptr<DistortionTruth>& t : { makeRadialBumpsTruth(sz), makeRadialWavesTruth(sz) })
    {
        double peak = 0;
        for (const cv::Point2d& u : imageGrid(sz, 8))
            peak = std::max(peak, cv::norm(t->distort(u) - radial->distort(u)));
        EXPECT_GE(peak, 0.3) << t->name();
        EXPECT_LE(peak, 1.0) << t->name();
    }
}

TEST(Microdistort_TestTruths, opencv_model_matches_projectPoints)
{
    // The pixel-terms formula must be exactly OpenCV's: project through a pinhole camera with
    // R = I, t = 0 and compare with the truth applied to the undistorted projection.
    const cv::Size sz = defaultTruthImageSize();
    const double f = 2000;
    const cv::Point2d pp(1300, 950);
    const std::vector<double> k = { 0.03, -0.006, -3e-4, 5e-4, 0.001, 0.045, -0.004, 0.0008, 4e-4, -1e-4, -3e-4, 1.5e-4 };
    const cv::Ptr<DistortionTruth> truth = makeOpenCVModelTruth("check", pp, f, k);
    std::vector<cv::Point3d> rays;
    std::vector<cv::Point2d> ideal;
    for (const cv::Point2d& u : imageGrid(sz, 97))
    {
        ideal.push_back(u);
        rays.push_back(cv::Point3d((u.x - pp.x) / f, (u.y - pp.y) / f, 1));
    }
    const cv::Matx33d K(f, 0, pp.x, 0, f, pp.y, 0, 0, 1);
    std::vector<cv::Point2d> projected;
    cv::projectPoints(rays, cv::Vec3d::all(0), cv::Vec3d::all(0), K, k, projected);
    double worst = 0;
    for (size_t i = 0; i < ideal.size(); i++)
        worst = std::max(worst, cv::norm(truth->distort(ideal[i]) - projected[i]));
    EXPECT_LE(worst, 1e-9);   // px; both are the same double-precision formula
}

TEST(Microdistort_TestTruths, bad_arguments)
{
    EXPECT_THROW(makeTruth(TRUTH_KIND_COUNT), cv::Exception);
    EXPECT_THROW(makeOpenCVModelTruth("bad", cv::Point2d(0, 0), 0.0, {}), cv::Exception);
    EXPECT_THROW(makeOpenCVModelTruth("bad", cv::Point2d(0, 0), 1000.0, std::vector<double>(14, 0.0)), cv::Exception);
}

TEST(Microdistort_TestGridView, node_count_and_geometry)
{
    const cv::Size sz = defaultTruthImageSize();
    const cv::Ptr<DistortionTruth> truth = makeStrongBarrelTruth(sz);
    cv::RNG rng(0x4d44);
    const double border = 8;
    const SyntheticView v = makeGridView(*truth, sz, 100, 0.0, rng, border);
    const size_t n = v.imagePoints.size();
    // (2448 - 16) / 100 x (2048 - 16) / 100 ~ 24 x 20, less the barrel's pull towards the COD.
    EXPECT_GE(n, 450u);
    EXPECT_LE(n, 530u);
    ASSERT_EQ(n, v.objectPoints.size());
    ASSERT_EQ(n, v.objectPoints2d.size());
    ASSERT_EQ(n, v.idealPoints.size());
    ASSERT_EQ(n, v.gridIndex.size());
    EXPECT_EQ(kTargetPitch, v.targetPitch);

    double worstH = 0, worstD = 0;
    for (size_t i = 0; i < n; i++)
    {
        const cv::Point3f& a = v.objectPoints[i];
        EXPECT_EQ(0.f, a.z);
        EXPECT_EQ(v.gridIndex[i].x * kTargetPitch, (double)a.x);
        EXPECT_EQ(v.gridIndex[i].y * kTargetPitch, (double)a.y);
        worstH = std::max(worstH, cv::norm(applyHomography(v.homography, cv::Point2d(a.x, a.y)) - v.idealPoints[i]));
        worstD = std::max(worstD, cv::norm(truth->distort(v.idealPoints[i]) - v.imagePoints[i]));
        const cv::Point2d& d = v.imagePoints[i];
        EXPECT_TRUE(d.x >= border && d.y >= border && d.x <= sz.width - 1 - border && d.y <= sz.height - 1 - border);
    }
    EXPECT_LE(worstH, 1e-9);   // px
    EXPECT_EQ(0.0, worstD);    // sigma = 0: exactly the truth

    // The target overfills the field: nodes reach within a pitch (+ border) of every image side.
    cv::Rect2d box = cv::boundingRect(std::vector<cv::Point2f>(v.imagePoints.begin(), v.imagePoints.end()));
    EXPECT_LE(box.x, border + 100);
    EXPECT_LE(box.y, border + 100);
    EXPECT_GE(box.x + box.width, sz.width - 1 - border - 100);
    EXPECT_GE(box.y + box.height, sz.height - 1 - border - 100);

    // Scale and rotation at the target origin (mapped near the image centre, where the perspective
    // row hardly matters): the pitch is 100 px and the grid's x axis is turned by 0.01 rad.
    const cv::Vec3d o = v.homography * cv::Vec3d(0, 0, 1), e = v.homography * cv::Vec3d(kTargetPitch, 0, 1);
    const cv::Point2d step = cv::Point2d(e[0] / e[2], e[1] / e[2]) - cv::Point2d(o[0] / o[2], o[1] / o[2]);
    EXPECT_NEAR(cv::norm(step), 100.0, 0.1);
    EXPECT_NEAR(std::atan2(step.y, step.x), 0.01, 1e-4);
}

TEST(Microdistort_TestGridView, noise_level)
{
    const cv::Size sz = defaultTruthImageSize();
    const cv::Ptr<DistortionTruth> truth = makeRadialPolynomialTruth(sz);
    cv::RNG rng(0x5eed);
    const double sigma = 0.05;
    const SyntheticView v = makeGridView(*truth, sz, 60, sigma, rng);
    double ss = 0;
    for (size_t i = 0; i < v.imagePoints.size(); i++)
    {
        const cv::Point2d e = v.imagePoints[i] - truth->distort(v.idealPoints[i]);
        ss += e.dot(e);
    }
    const double perCoordinate = std::sqrt(ss / (2.0 * v.imagePoints.size()));
    EXPECT_NEAR(perCoordinate, sigma, 0.1 * sigma);   // ~2800 coordinates: 3 % standard error
}

TEST(Microdistort_TestGridView, bad_arguments)
{
    cv::RNG rng(1);
    const cv::Ptr<DistortionTruth> truth = makeNoDistortionTruth();
    EXPECT_THROW(makeGridView(*truth, cv::Size(640, 480), 0.5, 0.0, rng), cv::Exception);
    EXPECT_THROW(makeGridView(*truth, cv::Size(640, 480), 50, -1.0, rng), cv::Exception);
    EXPECT_THROW(makeGridView(*truth, cv::Size(0, 480), 50, 0.0, rng), cv::Exception);
}

TEST(Microdistort_TestDensePoints, truth_and_hull)
{
    const cv::Size sz = defaultTruthImageSize();
    const cv::Ptr<DistortionTruth> truth = makeDivisionTruth(sz);
    cv::RNG rng(0xd0);
    const SyntheticView v = makeGridView(*truth, sz, 100, 0.0, rng);
    const DenseTestPoints pts = makeDenseTestPoints(*truth, sz, v.imagePoints, 32);
    ASSERT_EQ(pts.distorted.size(), pts.ideal.size());
    ASSERT_EQ(pts.distorted.size(), pts.insideHull.size());
    // ceil(2447/32) + 1 columns x ceil(2047/32) + 1 rows, both borders included.
    EXPECT_EQ((size_t)(78 * 65), pts.distorted.size());
    EXPECT_EQ(cv::Point2d(0, 0), pts.distorted.front());
    EXPECT_EQ(cv::Point2d(sz.width - 1, sz.height - 1), pts.distorted.back());

    double worst = 0;
    int inside = 0;
    for (size_t i = 0; i < pts.distorted.size(); i++)
    {
        worst = std::max(worst, cv::norm(truth->distort(pts.ideal[i]) - pts.distorted[i]));
        inside += pts.insideHull[i];
    }
    EXPECT_LE(worst, 1e-11);   // px
    // The hull stops within about a pitch of the border: 80 - 95 % of the image.
    const double fraction = inside / (double)pts.distorted.size();
    EXPECT_GT(fraction, 0.80);
    EXPECT_LT(fraction, 0.95);
    EXPECT_EQ(0, pts.insideHull.front());   // image corner
    EXPECT_EQ(0, pts.insideHull.back());
    const size_t centre = 32 * 78 + 38;     // (1216, 1024)
    EXPECT_EQ(1, pts.insideHull[centre]);

    EXPECT_THROW(makeDenseTestPoints(*truth, sz, v.imagePoints, 0), cv::Exception);
    EXPECT_THROW(makeDenseTestPoints(*truth, sz, std::vector<cv::Point2d>(2), 32), cv::Exception);
}

//! Dense points of one view of `kind`, for the frame-free error tests.
DenseTestPoints densePointsFor(TruthKind kind, cv::RNG& rng)
{
    const cv::Size sz = defaultTruthImageSize();
    const cv::Ptr<DistortionTruth> truth = makeTruth(kind, sz);
    const SyntheticView v = makeGridView(*truth, sz, 100, 0.0, rng);
    return makeDenseTestPoints(*truth, sz, v.imagePoints, 40);
}

//! A homography far from identity: scale, shear, rotation, translation, perspective.
const cv::Matx33d kSomeHomography(0.93, 0.12, -35.0,
                                  -0.08, 1.07, 120.0,
                                  2e-5, -3e-5, 1.0);


//! A smooth non-projective corruption of the ideal points: 0.4 px wave + 1 px quadratic bowl.
std::vector<cv::Point2d> corrupt(const std::vector<cv::Point2d>& p)
{
    std::vector<cv::Point2d> q(p);
    for (cv::Point2d& x : q)
    {
        const cv::Point2d c = (x - cv::Point2d(1224, 1024)) * (1.0 / 1600);
        x += cv::Point2d(0.4 * std::sin(6.0 * c.y + 0.3), 0.4 * std::cos(5.0 * c.x)) + c * c.dot(c);
    }
    return q;
}

TEST(Microdistort_FrameFreeError, exact_homography_of_truth_is_zero)
{
    cv::RNG rng(0xf1);
    const DenseTestPoints pts = densePointsFor(TRUTH_RATIONAL_PRISM, rng);
    const FrameFreeError e = frameFreeError(applyHomography(kSomeHomography, pts.ideal), pts.ideal, pts.insideHull);
    const double kExactPx = 1e-9;   // double round-off of the fit and of perspectiveTransform
    EXPECT_LE(e.maxInside, kExactPx) << describe(e);
    EXPECT_LE(e.maxAll, kExactPx) << describe(e);
    EXPECT_EQ(0, e.numNonFinite);
    EXPECT_EQ((int)pts.distorted.size(), e.numAll);
    // The fitted homography is the inverse of the applied one.
    const cv::Matx33d G = e.homography * kSomeHomography;
    EXPECT_LE(cv::norm(G * (1.0 / G(2, 2)), cv::Matx33d::eye(), cv::NORM_INF), 1e-9);
}

TEST(Microdistort_FrameFreeError, identity_correction_leaves_the_distortion)
{
    // "Correcting" nothing must report the non-projective part of the distortion, several px.
    cv::RNG rng(0xf2);
    const DenseTestPoints pts = densePointsFor(TRUTH_RADIAL, rng);
    const FrameFreeError e = frameFreeError(pts.distorted, pts.ideal, pts.insideHull);
    EXPECT_GT(e.maxInside, 1.0) << describe(e);
    EXPECT_GT(e.maxAll, e.maxInside) << describe(e);
}

TEST(Microdistort_FrameFreeError, corrupted_correction_is_detected)
{
    cv::RNG rng(0xf3);
    const DenseTestPoints pts = densePointsFor(TRUTH_BROWN_CONRADY, rng);
    const FrameFreeError e = frameFreeError(corrupt(pts.ideal), pts.ideal, pts.insideHull);
    EXPECT_GT(e.rmsInside, 0.1) << describe(e);
    EXPECT_GT(e.maxInside, 0.2) << describe(e);
    EXPECT_LT(e.maxAll, 2.0) << describe(e);     // and it is not inflated beyond the corruption (<= 1.5 px)
}

TEST(Microdistort_FrameFreeError, invariant_under_homography)
{
    cv::RNG rng(0xf4);
    const DenseTestPoints pts = densePointsFor(TRUTH_RADIAL_BUMPS, rng);
    const std::vector<cv::Point2d> corrected = corrupt(pts.ideal);
    const FrameFreeError a = frameFreeError(corrected, pts.ideal, pts.insideHull);
    const FrameFreeError b = frameFreeError(applyHomography(kSomeHomography, corrected), pts.ideal, pts.insideHull);
    const double kTolPx = 1e-9;
    EXPECT_NEAR(a.rmsInside, b.rmsInside, kTolPx);
    EXPECT_NEAR(a.maxInside, b.maxInside, kTolPx);
    EXPECT_NEAR(a.rmsAll, b.rmsAll, kTolPx);
    EXPECT_NEAR(a.maxAll, b.maxAll, kTolPx);
}

TEST(Microdistort_FrameFreeError, fit_minimises_geometric_residual)
{
    // At the returned H the pixel residual is stationary (first-order optimality in every entry)
    // and no larger than that of cv::findHomography.
    cv::RNG rng(0xf5);
    const DenseTestPoints pts = densePointsFor(TRUTH_STRONG_BARREL, rng);
    std::vector<cv::Point2d> src, dst;
    for (size_t i = 0; i < pts.distorted.size(); i++)
        if (pts.insideHull[i])
        {
            src.push_back(pts.distorted[i]);
            dst.push_back(pts.ideal[i]);
        }
    const cv::Matx33d H = fitHomographyGeometric(src, dst);
    auto cost = [&](const cv::Matx33d& G) -> double {
        const std::vector<cv::Point2d> m = applyHomography(G, src);
        double s = 0;
        for (size_t i = 0; i < m.size(); i++) s += (m[i] - dst[i]).dot(m[i] - dst[i]);
        return s;
    };
    const double c0 = cost(H);
    ASSERT_GT(c0, 1.0);   // a strongly non-projective pair: the optimum matters
    for (int k = 0; k < 8; k++)
    {
        // Relative perturbation of each entry (translations are ~1e2, perspective ~1e-5).
        const double eps = 1e-5 * std::max(std::abs(H.val[k]), k >= 6 ? 1e-6 : 1e-3);
        cv::Matx33d Hp = H, Hm = H;
        Hp.val[k] += eps;
        Hm.val[k] -= eps;
        const double cp = cost(Hp), cm = cost(Hm);
        // Along this entry the quadratic model of the cost predicts a decrease grad^2 / (2 curv):
        // nothing to gain at a minimum.
        const double grad = (cp - cm) / (2 * eps), curv = (cp - 2 * c0 + cm) / (eps * eps);
        EXPECT_GT(curv, 0.0) << "entry " << k;
        EXPECT_LE(grad * grad / (2 * curv), 1e-12 * c0) << "entry " << k << ": not stationary";
    }
    const cv::Mat Hcv = cv::findHomography(src, dst, 0);
    EXPECT_LE(c0, cost(cv::Matx33d(Hcv)) * (1 + 1e-12));
}

TEST(Microdistort_FrameFreeError, only_the_hull_is_fitted)
{
    // A correction that is wrong only outside the node hull: zero inside, non-zero over the image.
    cv::RNG rng(0xf6);
    const DenseTestPoints pts = densePointsFor(TRUTH_DIVISION, rng);
    std::vector<cv::Point2d> corrected = applyHomography(kSomeHomography, pts.ideal);
    for (size_t i = 0; i < corrected.size(); i++)
        if (!pts.insideHull[i])
            corrected[i] += cv::Point2d(0.5, -0.5);
    const FrameFreeError e = frameFreeError(corrected, pts.ideal, pts.insideHull);
    EXPECT_LE(e.maxInside, 1e-9) << describe(e);
    EXPECT_GT(e.maxAll, 0.3) << describe(e);   // 0.71 px, shrunk by the homography's scale
}

TEST(Microdistort_FrameFreeError, non_finite_points_fail_loudly)
{
    cv::RNG rng(0xf7);
    const DenseTestPoints pts = densePointsFor(TRUTH_NONE, rng);
    std::vector<cv::Point2d> corrected = pts.ideal;
    const size_t inside = std::find(pts.insideHull.begin(), pts.insideHull.end(), 1) - pts.insideHull.begin();
    corrected[inside].x = std::numeric_limits<double>::quiet_NaN();
    const FrameFreeError e = frameFreeError(corrected, pts.ideal, pts.insideHull);
    EXPECT_EQ(1, e.numNonFinite);
    EXPECT_TRUE(std::isinf(e.maxInside));
    EXPECT_TRUE(std::isinf(e.rmsAll));
}

TEST(Microdistort_FrameFreeError, bad_arguments)
{
    const std::vector<cv::Point2d> p(10, cv::Point2d(1, 2));
    EXPECT_THROW(frameFreeError(p, std::vector<cv::Point2d>(9), std::vector<uchar>(10, 1)), cv::Exception);
    EXPECT_THROW(frameFreeError(p, p, std::vector<uchar>(9, 1)), cv::Exception);
    std::vector<uchar> three(10, 0);
    three[0] = three[1] = three[2] = 1;
    EXPECT_THROW(frameFreeError(p, p, three), cv::Exception);   // < 4 points to fit
    EXPECT_THROW(fitHomographyGeometric(p, p), cv::Exception);   // all points coincide
}

TEST(Microdistort_FrameFreeError, model_overload_runs_undistortPoints)
{
    // The model overload must be exactly frameFreeError(model->undistortPoints(distorted), ...).
    const cv::Size sz = defaultTruthImageSize();
    const cv::Ptr<DistortionTruth> truth = makeRadialPolynomialTruth(sz);
    cv::RNG rng(0xf8);
    const SyntheticView v = makeGridView(*truth, sz, 100, 0.02, rng);
    // Knobs fixed, so the fit skips model selection: this test checks the helper, not the fit.
    cv::microdistort::GenericDistortion::Params params;
    params.numControlRadii = 4;
    params.useAsymmetric = false;
    params.smoothing = 1e-6;
    cv::Ptr<cv::microdistort::GenericDistortion> model = cv::microdistort::GenericDistortion::create(params);
    model->fit(v.objectPoints, v.imagePoints, sz);
    const DenseTestPoints pts = makeDenseTestPoints(*truth, sz, v.imagePoints, 64);
    std::vector<cv::Point2d> corrected;
    model->undistortPoints(pts.distorted, corrected);
    const FrameFreeError a = frameFreeError(model, pts);
    const FrameFreeError b = frameFreeError(corrected, pts.ideal, pts.insideHull);
    EXPECT_EQ(a.rmsInside, b.rmsInside);
    EXPECT_EQ(a.maxAll, b.maxAll);
    EXPECT_EQ(0, a.numNonFinite);
    EXPECT_THROW(frameFreeError(cv::Ptr<cv::microdistort::GenericDistortion>(), pts), cv::Exception);
}

}} // namespace opencv_test::<anonymous>
