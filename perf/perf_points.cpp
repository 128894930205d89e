// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "perf_precomp.hpp"
#include "perf_models.hpp"

namespace opencv_test { namespace {

using namespace perf_models;

typedef TestBaseWithParam<int> Microdistort_UndistortPoints;
typedef TestBaseWithParam<int> Microdistort_DistortPoints;

#define MD_PERF_POINT_COUNTS Values(1000, 100000, 1000000)

const Size kPointsImage(2448, 2048);

/** n random points over the perf image and an output of the same layout. */
struct PointData
{
    explicit PointData(int n) : src(randomImagePoints(kPointsImage, n)), dst(src.size(), src.type()) {}
    Mat src, dst;
};

// Ours, converged to Params::inverseCriteria (1e-9 px), on points spread over a 2448 x 2048 image.
PERF_TEST_P(Microdistort_UndistortPoints, generic, MD_PERF_POINT_COUNTS)
{
    const Ptr<GenericDistortion> model = fittedModel(kPointsImage);
    PointData p(GetParam());
    declare.in(p.src).out(p.dst);
    TEST_CYCLE() model->undistortPoints(p.src, p.dst);
    SANITY_CHECK_NOTHING();
}

// The same with a polynomial field of degree 6 in place of the lattice.
PERF_TEST_P(Microdistort_UndistortPoints, generic_polynomial_field, MD_PERF_POINT_COUNTS)
{
    const Ptr<GenericDistortion> model = fittedModel(kPointsImage, true);
    ASSERT_EQ(6, model->getPolynomialDegree());
    PointData p(GetParam());
    declare.in(p.src).out(p.dst);
    TEST_CYCLE() model->undistortPoints(p.src, p.dst);
    SANITY_CHECK_NOTHING();
}

// Baseline: calib3d with its default criteria (5 fixed-point iterations, not converged), the
// 5-coefficient model, P = K so that both return pixels.
PERF_TEST_P(Microdistort_UndistortPoints, calib3d_5coeffs, MD_PERF_POINT_COUNTS)
{
    Mat K, dist;
    opencvCamera(kPointsImage, K, dist);
    PointData p(GetParam());
    declare.in(p.src).out(p.dst);
    TEST_CYCLE() cv::undistortPoints(p.src, p.dst, K, dist, noArray(), K);
    SANITY_CHECK_NOTHING();
}

// The forward model on the same points.
PERF_TEST_P(Microdistort_DistortPoints, generic, MD_PERF_POINT_COUNTS)
{
    const Ptr<GenericDistortion> model = fittedModel(kPointsImage);
    PointData p(GetParam());
    declare.in(p.src).out(p.dst);
    TEST_CYCLE() model->distortPoints(p.src, p.dst);
    SANITY_CHECK_NOTHING();
}

// Baseline: calib3d's forward direction, cv::projectPoints of the points' rays (made outside the
// timed loop), zero rotation and translation, the 5-coefficient model.
PERF_TEST_P(Microdistort_DistortPoints, calib3d_5coeffs, MD_PERF_POINT_COUNTS)
{
    Mat K, dist;
    opencvCamera(kPointsImage, K, dist);
    PointData p(GetParam());
    const Mat rays = normalisedRays(p.src, K), zero = Mat::zeros(3, 1, CV_64F);
    declare.in(rays).out(p.dst);
    TEST_CYCLE() cv::projectPoints(rays, zero, zero, K, dist, p.dst);
    SANITY_CHECK_NOTHING();
}

}} // namespace opencv_test::<anonymous>
