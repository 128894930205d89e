// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "perf_precomp.hpp"
#include "perf_models.hpp"

namespace opencv_test { namespace {

using namespace perf_models;

typedef TestBaseWithParam<int> Microdistort_UndistortPoints;

#define MD_PERF_POINT_COUNTS Values(1000, 100000, 1000000)

// Ours, converged to Params::inverseCriteria (1e-9 px), on points spread over a 2448 x 2048 image.
PERF_TEST_P(Microdistort_UndistortPoints, generic, MD_PERF_POINT_COUNTS)
{
    const int n = GetParam();
    const Size size(2448, 2048);
    const Ptr<GenericDistortion> model = fittedModel(size);
    ASSERT_FALSE(model.empty());
    const Mat src = randomImagePoints(size, n);
    Mat dst(src.size(), src.type());
    declare.in(src).out(dst);

    TEST_CYCLE() model->undistortPoints(src, dst);

    SANITY_CHECK_NOTHING();
}

// The same with a polynomial field of degree 6 in place of the lattice.
PERF_TEST_P(Microdistort_UndistortPoints, generic_polynomial_field, MD_PERF_POINT_COUNTS)
{
    const int n = GetParam();
    const Size size(2448, 2048);
    const Ptr<GenericDistortion> model = fittedModel(size, true);
    ASSERT_EQ(6, model->getPolynomialDegree());
    const Mat src = randomImagePoints(size, n);
    Mat dst(src.size(), src.type());
    declare.in(src).out(dst);

    TEST_CYCLE() model->undistortPoints(src, dst);

    SANITY_CHECK_NOTHING();
}

// Baseline: calib3d with its default criteria (5 fixed-point iterations, not converged), the
// 5-coefficient model, P = K so that both return pixels.
PERF_TEST_P(Microdistort_UndistortPoints, calib3d_5coeffs, MD_PERF_POINT_COUNTS)
{
    const int n = GetParam();
    const Size size(2448, 2048);
    Mat K, dist;
    opencvCamera(size, K, dist);
    const Mat src = randomImagePoints(size, n);
    Mat dst(src.size(), src.type());
    declare.in(src).out(dst);

    TEST_CYCLE() cv::undistortPoints(src, dst, K, dist, noArray(), K);

    SANITY_CHECK_NOTHING();
}

typedef TestBaseWithParam<int> Microdistort_DistortPoints;

// The forward model on ideal points spread over a 2448 x 2048 image.
PERF_TEST_P(Microdistort_DistortPoints, generic, MD_PERF_POINT_COUNTS)
{
    const int n = GetParam();
    const Size size(2448, 2048);
    const Ptr<GenericDistortion> model = fittedModel(size);
    ASSERT_FALSE(model.empty());
    const Mat src = randomImagePoints(size, n);
    Mat dst(src.size(), src.type());
    declare.in(src).out(dst);

    TEST_CYCLE() model->distortPoints(src, dst);

    SANITY_CHECK_NOTHING();
}

// Baseline: calib3d's forward direction, cv::projectPoints of the rays K^-1 (u, 1) of the same
// points (made outside the timed loop), zero rotation and translation, the 5-coefficient model.
PERF_TEST_P(Microdistort_DistortPoints, calib3d_5coeffs, MD_PERF_POINT_COUNTS)
{
    const int n = GetParam();
    const Size size(2448, 2048);
    Mat K, dist;
    opencvCamera(size, K, dist);
    const Mat pts = randomImagePoints(size, n);
    Mat rays(1, n, CV_64FC3);
    for (int i = 0; i < n; i++)
    {
        const Point2d u = pts.at<Point2d>(i);
        rays.at<Point3d>(i) = Point3d((u.x - K.at<double>(0, 2)) / K.at<double>(0, 0),
                                      (u.y - K.at<double>(1, 2)) / K.at<double>(1, 1), 1.0);
    }
    const Mat zero = Mat::zeros(3, 1, CV_64F);
    Mat dst;
    declare.in(rays).out(dst);

    TEST_CYCLE() cv::projectPoints(rays, zero, zero, K, dist, dst);

    SANITY_CHECK_NOTHING();
}

}} // namespace opencv_test::<anonymous>
