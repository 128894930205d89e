// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "perf_precomp.hpp"
#include "perf_models.hpp"

namespace opencv_test { namespace {

using namespace perf_models;

// The map tests are in perf_maps.cpp, the point tests in perf_points.cpp; here the fit and the
// uncertainty map.

PERF_TEST(Microdistort_Fit, nodes500_fixed_model)
{
    const Size size(2448, 2048);
    const SyntheticGrid g = makeSyntheticGrid(size);
    Ptr<GenericDistortion> model = GenericDistortion::create(fixedParams());

    TEST_CYCLE() model->fit(g.target, g.image, size);

    SANITY_CHECK_NOTHING();
}

// Automatic selection (the default create()) on 500, 5 000 and 20 000 nodes of a field with two
// non-parametric bumps, so that the lattice candidates are tried and refined.
typedef TestBaseWithParam<Size> Microdistort_FitAutomatic;

PERF_TEST_P(Microdistort_FitAutomatic, nodes, testing::Values(Size(25, 20), Size(80, 63), Size(160, 125)))
{
    const Size size(2448, 2048);
    const Size grid = GetParam();
    const SyntheticGrid g = makeSyntheticGrid(size, grid.width, grid.height, true);
    Ptr<GenericDistortion> model = GenericDistortion::create();

    declare.time(60);
    TEST_CYCLE() model->fit(g.target, g.image, size);

    SANITY_CHECK_NOTHING();
}

// The uncertainty map of the automatic fit of 5 000 nodes of the same field (a lattice model), at
// the image size.
PERF_TEST(Microdistort_UncertaintyMap, automatic_fit_5000_nodes)
{
    const Size size(2448, 2048);
    const SyntheticGrid g = makeSyntheticGrid(size, 80, 63, true);
    Ptr<GenericDistortion> model = GenericDistortion::create();
    model->fit(g.target, g.image, size);
    Mat sd(size, CV_32FC1);
    declare.out(sd).time(60);

    TEST_CYCLE() model->computeUncertaintyMap(size, sd);

    SANITY_CHECK_NOTHING();
}

}} // namespace opencv_test::<anonymous>
