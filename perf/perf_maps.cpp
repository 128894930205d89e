// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "perf_precomp.hpp"
#include "perf_models.hpp"

namespace opencv_test { namespace {

using namespace perf_models;

CV_ENUM(MapType, CV_16SC2, CV_32FC1, CV_32FC2)

typedef TestBaseWithParam<tuple<Size, MapType> > Microdistort_InitUndistortRectifyMap;

#define MD_PERF_MAP_PARAMS Combine(Values(szVGA, sz1080p, Size(2448, 2048), Size(4096, 3000), szODD), MapType::all())

// Ours: a fitted model (6 control radii, 6 x 5 thin-plate lattice), the lattice built and checked
// in every call (nothing is cached between calls).
PERF_TEST_P(Microdistort_InitUndistortRectifyMap, generic, MD_PERF_MAP_PARAMS)
{
    const Size size = get<0>(GetParam());
    const int m1type = get<1>(GetParam());
    const Ptr<GenericDistortion> model = fittedModel(size);
    ASSERT_FALSE(model.empty());

    Mat map1, map2;
    allocateMaps(size, m1type, map1, map2);
    declareMaps(declare, map1, map2);

    TEST_CYCLE() model->initUndistortRectifyMap(size, m1type, map1, map2);

    SANITY_CHECK_NOTHING();
}

// The same model with a polynomial field of degree 6 in place of the lattice.
PERF_TEST_P(Microdistort_InitUndistortRectifyMap, generic_polynomial_field,
            Combine(Values(Size(2448, 2048)), MapType::all()))
{
    const Size size = get<0>(GetParam());
    const int m1type = get<1>(GetParam());
    const Ptr<GenericDistortion> model = fittedModel(size, true);
    ASSERT_EQ(6, model->getPolynomialDegree());

    Mat map1, map2;
    allocateMaps(size, m1type, map1, map2);
    declareMaps(declare, map1, map2);

    TEST_CYCLE() model->initUndistortRectifyMap(size, m1type, map1, map2);

    SANITY_CHECK_NOTHING();
}

// The same call with a newProjection that has a perspective row (exact projective step per pixel).
PERF_TEST_P(Microdistort_InitUndistortRectifyMap, generic_perspective,
            Combine(Values(Size(2448, 2048)), MapType::all()))
{
    const Size size = get<0>(GetParam());
    const int m1type = get<1>(GetParam());
    const Ptr<GenericDistortion> model = fittedModel(size);
    ASSERT_FALSE(model.empty());
    const Mat P = (Mat_<double>(3, 3) << 1, 0, 0, 0, 1, 0, 2e-5, -1.5e-5, 1) * model->getOptimalNewProjection(0.5);

    Mat map1, map2;
    allocateMaps(size, m1type, map1, map2);
    declareMaps(declare, map1, map2);

    TEST_CYCLE() model->initUndistortRectifyMap(size, m1type, map1, map2, P);

    SANITY_CHECK_NOTHING();
}

// Baseline: calib3d's 5-coefficient model on the same sizes and map types.
PERF_TEST_P(Microdistort_InitUndistortRectifyMap, calib3d_5coeffs, MD_PERF_MAP_PARAMS)
{
    const Size size = get<0>(GetParam());
    const int m1type = get<1>(GetParam());
    Mat K, dist;
    opencvCamera(size, K, dist);

    Mat map1, map2;
    allocateMaps(size, m1type, map1, map2);
    declare.in(K, dist);
    declareMaps(declare, map1, map2);

    TEST_CYCLE() cv::initUndistortRectifyMap(K, dist, noArray(), K, size, m1type, map1, map2);

    SANITY_CHECK_NOTHING();
}

}} // namespace opencv_test::<anonymous>
