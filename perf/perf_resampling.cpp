// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "perf_precomp.hpp"

namespace opencv_test { namespace {

CV_ENUM(ResampleType, CV_8UC1, CV_16UC1, CV_32FC1, CV_8UC3)

typedef TestBaseWithParam<tuple<Size, ResampleType> > Microdistort_RemapBSpline;

//! A CV_32FC2 map with a smooth sub-pixel displacement of a few px, as an undistortion map has.
Mat smoothMap(Size size)
{
    Mat map(size, CV_32FC2);
    const double cx = 0.5 * size.width, cy = 0.5 * size.height, r2max = cx * cx + cy * cy;
    for (int y = 0; y < size.height; y++)
        for (int x = 0; x < size.width; x++)
        {
            const double dx = x - cx, dy = y - cy, k = 1 - 0.01 * (dx * dx + dy * dy) / r2max;
            map.at<Vec2f>(y, x) = Vec2f(static_cast<float>(cx + k * dx + 0.3), static_cast<float>(cy + k * dy - 0.2));
        }
    return map;
}

// The whole call: the spline's coefficients of src, then the 16-tap sum per output pixel.
PERF_TEST_P(Microdistort_RemapBSpline, remap,
            Combine(Values(szVGA, sz1080p, Size(2448, 2048)), ResampleType::all()))
{
    const Size size = get<0>(GetParam());
    const int type = get<1>(GetParam());
    Mat src(size, type), dst(size, type);
    randu(src, Scalar::all(0), Scalar::all(200));
    const Mat map = smoothMap(size);
    declare.in(src, map).out(dst);

    TEST_CYCLE() remapBSpline(src, dst, map, noArray(), BORDER_REFLECT_101);

    SANITY_CHECK_NOTHING();
}

}} // namespace opencv_test
