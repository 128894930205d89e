// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "perf_precomp.hpp"
#include "perf_models.hpp"

namespace opencv_test { namespace {

using namespace perf_models;

// The map tests are in perf_maps.cpp, the point tests in perf_points.cpp.

PERF_TEST(Microdistort_Fit, nodes500_fixed_model)
{
    const Size size(2448, 2048);
    const SyntheticGrid g = makeSyntheticGrid(size);
    Ptr<GenericDistortion> model = GenericDistortion::create(fixedParams());

    TEST_CYCLE() model->fit(g.target, g.image, size);

    SANITY_CHECK_NOTHING();
}

PERF_TEST(Microdistort_Fit, nodes500_automatic_selection)
{
    const Size size(2448, 2048);
    const SyntheticGrid g = makeSyntheticGrid(size);
    Ptr<GenericDistortion> model = GenericDistortion::create();

    TEST_CYCLE() model->fit(g.target, g.image, size);

    SANITY_CHECK_NOTHING();
}

}} // namespace opencv_test::<anonymous>
