// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "test_precomp.hpp"
#include "test_models.hpp"
#include "support/truths.hpp"
#include "../src/dense_map.hpp"
#include "../src/new_projection.hpp"

namespace opencv_test { namespace {

using cv::microdistort::detail::DistortionModel;
using cv::microdistort::detail::computeUndistortMaps;
using cv::microdistort::detail::optimalNewProjection;

const Size kModelSize(640, 480);

/** Radial + lattice + quadratic field with random weights: a few px of distortion over kModelSize. */
DistortionModel makeMapTestModel(RNG& rng)
{
    return makeRandomModel(rng, kModelSize, Point2d(300.5, 251.25), 4, cv::microdistort::RBF_CUBIC, Size(4, 3),
                           cv::microdistort::RBF_THIN_PLATE, 2e-3);   // COD off the image centre
}

/** Output -> ideal mapping with a perspective row (w varies by ~10 % over 515 px). */
Matx33d perspectivePinv()
{
    return Matx33d(1.05, 0.02, 20.3,
                   -0.01, 0.97, 10.7,
                   1.2e-4, -6e-5, 1.0);
}

/** Plain scalar reference: D(Pinv q) for every output pixel q, CV_64FC2. */
Mat referenceMap(const DistortionModel& model, Size size, const Matx33d& Pinv)
{
    Mat ref(size, CV_64FC2);
    for (int y = 0; y < size.height; y++)
        for (int x = 0; x < size.width; x++)
        {
            ref.at<Vec2d>(y, x) = Vec2d(model.forward(applyHomography(Pinv, Point2d(x, y))));
        }
    return ref;
}

/** Largest |D(u) - u| over the model image, px (so that the tests are not run on a near-identity). */
double maxDisplacement(const DistortionModel& model)
{
    double m = 0;
    for (int y = 0; y < kModelSize.height; y += 16)
        for (int x = 0; x < kModelSize.width; x += 16)
            m = std::max(m, cv::norm(model.forward(Point2d(x, y)) - Point2d(x, y)));
    return m;
}

typedef testing::TestWithParam<tuple<Size, bool> > Microdistort_Map;

TEST_P(Microdistort_Map, exact_types_and_threads)
{
    const Size size = get<0>(GetParam());
    const Matx33d Pinv = get<1>(GetParam()) ? perspectivePinv() : Matx33d::eye();
    RNG rng(0x5eed1);
    const DistortionModel model = makeMapTestModel(rng);
    ASSERT_GT(maxDisplacement(model), 2.0);   // px

    Mat mx, my, mxy, m16, mfrac, unused = Mat::ones(3, 3, CV_8U);
    computeUndistortMaps(model, size, Pinv, CV_32FC1, mx, my);
    computeUndistortMaps(model, size, Pinv, CV_32FC2, mxy, unused);
    computeUndistortMaps(model, size, Pinv, CV_16SC2, m16, mfrac);
    ASSERT_EQ(CV_32FC1, mx.type());
    ASSERT_EQ(CV_32FC1, my.type());
    ASSERT_EQ(CV_32FC2, mxy.type());
    ASSERT_EQ(CV_16SC2, m16.type());
    ASSERT_EQ(CV_16UC1, mfrac.type());
    ASSERT_EQ(size, mx.size());
    ASSERT_EQ(size, m16.size());
    EXPECT_TRUE(unused.empty());   // map2 is released for CV_32FC2

    // Exact evaluation: only the rounding to float remains (half an ulp of coordinates < 1024 px).
    const double kFloatTolPx = 1e-4;
    Mat planar, ref = referenceMap(model, size, Pinv);
    cv::merge(std::vector<Mat>{mx, my}, planar);
    Mat planar64;
    planar.convertTo(planar64, CV_64F);
    EXPECT_LE(cvtest::norm(planar64, ref, NORM_INF), kFloatTolPx);
    EXPECT_EQ(0.0, cvtest::norm(planar, mxy, NORM_INF));

    // CV_16SC2 is exactly what cv::convertMaps makes of the CV_32FC2 map.
    Mat c16, cfrac;
    cv::convertMaps(mxy, noArray(), c16, cfrac, CV_16SC2);
    EXPECT_EQ(0.0, cvtest::norm(m16, c16, NORM_INF));
    EXPECT_EQ(0.0, cvtest::norm(mfrac, cfrac, NORM_INF));

    // One thread and the default pool give the same bits.
    const int nthreads = getNumThreads();
    setNumThreads(1);
    Mat sx, sy, sxy, s16, sfrac;
    computeUndistortMaps(model, size, Pinv, CV_32FC1, sx, sy);
    computeUndistortMaps(model, size, Pinv, CV_32FC2, sxy, noArray());
    computeUndistortMaps(model, size, Pinv, CV_16SC2, s16, sfrac);
    setNumThreads(nthreads);
    EXPECT_EQ(0, std::memcmp(sx.data, mx.data, mx.total() * mx.elemSize()));
    EXPECT_EQ(0, std::memcmp(sy.data, my.data, my.total() * my.elemSize()));
    EXPECT_EQ(0, std::memcmp(sxy.data, mxy.data, mxy.total() * mxy.elemSize()));
    EXPECT_EQ(0, std::memcmp(s16.data, m16.data, m16.total() * m16.elemSize()));
    EXPECT_EQ(0, std::memcmp(sfrac.data, mfrac.data, mfrac.total() * mfrac.elemSize()));
}

INSTANTIATE_TEST_CASE_P(/**/, Microdistort_Map,
                        Combine(Values(Size(127, 61), Size(515, 512), Size(1, 7), Size(7, 1)), testing::Bool()));

/** Bilinear sample of a CV_32FC1 image at (x, y), in double. */
double bilinear(const Mat& img, double x, double y)
{
    const int x0 = std::min(cvFloor(x), img.cols - 2), y0 = std::min(cvFloor(y), img.rows - 2);
    const double tx = x - x0, ty = y - y0;
    const float* r0 = img.ptr<float>(y0);
    const float* r1 = img.ptr<float>(y0 + 1);
    return (1 - ty) * ((1 - tx) * r0[x0] + tx * r0[x0 + 1]) + ty * ((1 - tx) * r1[x0] + tx * r1[x0 + 1]);
}

TEST(Microdistort_UndistortMap, remap_matches_direct_sampling)
{
    RNG rng(0x5eed2);
    const DistortionModel model = makeMapTestModel(rng);
    Mat img(kModelSize, CV_32FC1);
    for (int y = 0; y < img.rows; y++)
        for (int x = 0; x < img.cols; x++)
            img.at<float>(y, x) = (float)(128 + 60 * std::sin(x / 7.0) * std::cos(y / 11.0));
    // remap rounds the source to 1/32 px: at most 1/64 px per axis times the largest step between
    // neighbours (60/7 along x, 60/11 along y).
    const double tol = (60 / 7.0 + 60 / 11.0) / 64 + 1e-3;

    for (int m1type : {CV_32FC1, CV_16SC2})
    {
        SCOPED_TRACE(m1type == CV_32FC1 ? "CV_32FC1" : "CV_16SC2");
        Mat map1, map2, out;
        computeUndistortMaps(model, kModelSize, Matx33d::eye(), m1type, map1, map2);
        cv::remap(img, out, map1, map2, INTER_LINEAR, BORDER_CONSTANT);
        double maxErr = 0;
        int compared = 0;
        for (int y = 0; y < out.rows; y++)
            for (int x = 0; x < out.cols; x++)
            {
                const Point2d s = model.forward(Point2d(x, y));
                if (s.x < 1 || s.y < 1 || s.x > img.cols - 2 || s.y > img.rows - 2)
                    continue;   // near the border remap blends in the border value
                maxErr = std::max(maxErr, std::abs(out.at<float>(y, x) - bilinear(img, s.x, s.y)));
                compared++;
            }
        EXPECT_GT(compared, (int)(0.9 * kModelSize.area()));
        EXPECT_LE(maxErr, tol);
    }
}

TEST(Microdistort_UndistortMap, bad_type)
{
    RNG rng(0x5eed3);
    const DistortionModel model = makeMapTestModel(rng);
    Mat map1, map2;
    for (int t : {CV_8UC1, CV_16SC1, CV_32FC3, CV_64FC2, CV_16UC2})
        EXPECT_THROW(computeUndistortMaps(model, Size(16, 16), Matx33d::eye(), t, map1, map2), cv::Exception);
    EXPECT_THROW(computeUndistortMaps(model, Size(0, 16), Matx33d::eye(), CV_32FC2, map1, map2), cv::Exception);
    EXPECT_THROW(computeUndistortMaps(DistortionModel(), Size(16, 16), Matx33d::eye(), CV_32FC2, map1, map2),
                 cv::Exception);
}

TEST(Microdistort_InitUndistortRectifyMap, map_types)
{
    const Size sz(320, 240);
    RNG rng(0x5eed5);
    const SyntheticView v = makeGridView(*makeRadialPolynomialTruth(sz), sz, 20, 0.02, rng);
    cv::microdistort::GenericDistortion::Params params;
    params.numControlRadii = 4;
    params.controlLattice = Size(2, 2);
    params.smoothing = 1e-6;
    const Ptr<cv::microdistort::GenericDistortion> model = cv::microdistort::GenericDistortion::create(params);
    Mat map1, map2;
    EXPECT_THROW(model->initUndistortRectifyMap(sz, CV_32FC2, map1, map2), cv::Exception);   // not fitted
    model->fit(v.objectPoints2d, v.imagePoints, sz);

    const Mat P = model->getOptimalNewProjection(0.5);
    const Size size(101, 77);
    Mat mxy, m16, mfrac;
    map2 = Mat::ones(2, 2, CV_8U);
    model->initUndistortRectifyMap(size, CV_32FC2, mxy, map2, P);
    EXPECT_TRUE(map2.empty());
    ASSERT_EQ(CV_32FC2, mxy.type());
    ASSERT_EQ(size, mxy.size());
    for (int m1type : {0, -1, CV_16SC2})
    {
        model->initUndistortRectifyMap(size, m1type, m16, mfrac, P);
        ASSERT_EQ(CV_16SC2, m16.type());
        ASSERT_EQ(CV_16UC1, mfrac.type());
        Mat c16, cfrac;
        cv::convertMaps(mxy, noArray(), c16, cfrac, CV_16SC2);
        EXPECT_EQ(0.0, cvtest::norm(m16, c16, NORM_INF));
        EXPECT_EQ(0.0, cvtest::norm(mfrac, cfrac, NORM_INF));
    }
    Mat mx, my;
    model->initUndistortRectifyMap(size, CV_32FC1, mx, my, P);
    ASSERT_EQ(CV_32FC1, mx.type());
    ASSERT_EQ(CV_32FC1, my.type());

    // The map is distortPoints(P^-1 q), up to the rounding to float.
    std::vector<Point2d> q, u, d;
    for (int y = 0; y < size.height; y += 5)
        for (int x = 0; x < size.width; x += 7)
            q.push_back(Point2d(x, y));
    cv::perspectiveTransform(q, u, P.inv());
    model->distortPoints(u, d);
    double maxErr = 0;
    for (size_t i = 0; i < q.size(); i++)
    {
        const Vec2f m = mxy.at<Vec2f>((int)q[i].y, (int)q[i].x);
        maxErr = std::max(maxErr, cv::norm(Point2d(m[0], m[1]) - d[i]));
        maxErr = std::max(maxErr, cv::norm(Point2d(mx.at<float>((int)q[i].y, (int)q[i].x),
                                                   my.at<float>((int)q[i].y, (int)q[i].x)) - d[i]));
    }
    EXPECT_LE(maxErr, 1e-4);   // px: float rounding of coordinates < 512 px

    for (int bad : {CV_16SC1, CV_32FC3, CV_64FC2, CV_16UC2})   // (CV_8UC1 is 0, i.e. the default)
        EXPECT_THROW(model->initUndistortRectifyMap(size, bad, map1, map2), cv::Exception);
}

/** Distorted border of the model image, every pixel. */
std::vector<Point2d> imageBorder()
{
    std::vector<Point2d> b;
    const double W1 = kModelSize.width - 1, H1 = kModelSize.height - 1;
    for (int x = 0; x < kModelSize.width; x++)
    {
        b.push_back(Point2d(x, 0));
        b.push_back(Point2d(x, H1));
    }
    for (int y = 0; y < kModelSize.height; y++)
    {
        b.push_back(Point2d(0, y));
        b.push_back(Point2d(W1, y));
    }
    return b;
}

TEST(Microdistort_OptimalNewProjection, alpha_bounds)
{
    RNG rng(0x5eed4);
    const DistortionModel model = makeMapTestModel(rng);
    const double W1 = kModelSize.width - 1, H1 = kModelSize.height - 1;
    const double kInsideTolPx = 1e-3;   // border sampled every 4 px: the undistorted side bulges ~1e-5 px between samples

    for (Size newSize : {kModelSize, Size(800, 500)})
    {
        SCOPED_TRACE(cv::format("newSize %dx%d", newSize.width, newSize.height));
        const Matx33d P0 = optimalNewProjection(model, 0, newSize);
        const Matx33d P1 = optimalNewProjection(model, 1, newSize);
        const Matx33d Ph = optimalNewProjection(model, 0.5, newSize);
        for (const Matx33d& P : {P0, P1, Ph})
        {
            EXPECT_EQ(0.0, P(0, 1));
            EXPECT_EQ(0.0, P(1, 0));
            EXPECT_EQ(0.0, P(2, 0));
            EXPECT_EQ(0.0, P(2, 1));
            EXPECT_EQ(1.0, P(2, 2));
            EXPECT_GT(P(0, 0), 0.0);
            EXPECT_GT(P(1, 1), 0.0);
        }

        // alpha = 0: every output pixel has a source inside the image, and each side is touched.
        Mat map;
        computeUndistortMaps(model, newSize, P0.inv(), CV_32FC2, map, noArray());
        std::vector<Mat> xy;
        cv::split(map, xy);
        double xmin, xmax, ymin, ymax;
        cv::minMaxLoc(xy[0], &xmin, &xmax);
        cv::minMaxLoc(xy[1], &ymin, &ymax);
        EXPECT_GE(xmin, -kInsideTolPx);
        EXPECT_GE(ymin, -kInsideTolPx);
        EXPECT_LE(xmax, W1 + kInsideTolPx);
        EXPECT_LE(ymax, H1 + kInsideTolPx);
        const double kTouchPx = 0.05;   // output rows/columns sample the touching point to within half a pixel
        EXPECT_LE(xmin, kTouchPx);
        EXPECT_LE(ymin, kTouchPx);
        EXPECT_GE(xmax, W1 - kTouchPx);
        EXPECT_GE(ymax, H1 - kTouchPx);

        // alpha = 1: every source pixel of the border lands in the output, and the box is tight.
        double oxmin = DBL_MAX, oymin = DBL_MAX, oxmax = -DBL_MAX, oymax = -DBL_MAX;
        for (const Point2d& d : imageBorder())
        {
            Point2d u;
            ASSERT_TRUE(model.inverse(d, u, 50, 1e-10));
            const Vec3d q = P1 * Vec3d(u.x, u.y, 1);
            oxmin = std::min(oxmin, q[0]);
            oymin = std::min(oymin, q[1]);
            oxmax = std::max(oxmax, q[0]);
            oymax = std::max(oymax, q[1]);
        }
        EXPECT_NEAR(0.0, oxmin, kInsideTolPx);
        EXPECT_NEAR(0.0, oymin, kInsideTolPx);
        EXPECT_NEAR(newSize.width - 1.0, oxmax, kInsideTolPx);
        EXPECT_NEAR(newSize.height - 1.0, oymax, kInsideTolPx);

        // The outer box is larger than the inner one; alpha interpolates their corners.
        for (const Point2d& q : {Point2d(0, 0), Point2d(newSize.width - 1.0, newSize.height - 1.0)})
        {
            const Vec3d a = P0.inv() * Vec3d(q.x, q.y, 1), b = P1.inv() * Vec3d(q.x, q.y, 1);
            const Vec3d h = Ph.inv() * Vec3d(q.x, q.y, 1);
            EXPECT_NEAR(0.5 * (a[0] + b[0]), h[0], 1e-9);
            EXPECT_NEAR(0.5 * (a[1] + b[1]), h[1], 1e-9);
        }
        EXPECT_LT(P1(0, 0), P0(0, 0));
        EXPECT_LT(P1(1, 1), P0(1, 1));
    }
    EXPECT_THROW(optimalNewProjection(model, 0, Size(1, 100)), cv::Exception);
}

}} // namespace
