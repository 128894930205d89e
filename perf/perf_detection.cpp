// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "perf_precomp.hpp"

namespace opencv_test { namespace {

typedef TestBaseWithParam<double> Microdistort_RefineDotCenters;

// A 2448 x 2048 dot grid, pitch 4 radii, dots drawn anti-aliased and blurred; the centres start
// 0.7 px off. Parameter: the dot radius, px.
PERF_TEST_P(Microdistort_RefineDotCenters, grid, Values(6.0, 25.0))
{
    const double r = GetParam(), pitch = 4 * r;
    const Size size(2448, 2048);
    Mat img(size, CV_8UC1, Scalar(200));
    std::vector<Point2f> start;
    for (double y = 2 * pitch; y < size.height - 2 * pitch; y += pitch)
        for (double x = 2 * pitch; x < size.width - 2 * pitch; x += pitch)
        {
            circle(img, Point(cvRound(x * 256), cvRound(y * 256)), cvRound(r * 256), Scalar(20), FILLED, LINE_AA, 8);
            start.push_back(Point2f((float)x + 0.7f, (float)y - 0.5f));
        }
    GaussianBlur(img, img, Size(0, 0), 1.0);
    std::vector<Point2f> centres;
    declare.in(img);

    TEST_CYCLE()
    {
        centres = start;
        refineDotCenters(img, centres, r);
    }

    SANITY_CHECK_NOTHING();
}

}} // namespace opencv_test::<anonymous>
