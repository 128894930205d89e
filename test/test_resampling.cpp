// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// remapBSpline(): an interpolating spline (pixel values back at integer points, cubics reproduced
// away from the border), no rounding of the coordinates, the border modes as documented, every
// depth and channel count the same numbers, and undistortImage's INTER_CUBIC_BSPLINE.

#include "test_precomp.hpp"
#include "support/truths.hpp"

#include <cstring>

namespace opencv_test { namespace {

using cv::microdistort::remapBSpline;

//! A CV_32FC2 map of the given points, one row.
Mat pointMap(const std::vector<Point2f>& points)
{
    return Mat(points, true).reshape(2, 1);
}

//! A smooth CV_32F image of f(x, y).
template <typename F>
Mat sampledImage(Size size, F f)
{
    Mat image(size, CV_32F);
    for (int y = 0; y < size.height; y++)
        for (int x = 0; x < size.width; x++)
            image.at<float>(y, x) = static_cast<float>(f(x, y));
    return image;
}

double cubicSurface(double x, double y)
{
    return 40 + 1.5 * x - 0.7 * y + 0.02 * x * y - 0.01 * x * x + 2e-4 * x * x * x - 1e-4 * y * y * y;
}

TEST(Microdistort_RemapBSpline, returns_the_pixel_values_at_integer_coordinates)
{
    // Lines longer and shorter than the prefilter's horizon (two ways of starting the recursion),
    // down to one pixel.
    for (const Size size : {Size(31, 23), Size(5, 3), Size(2, 1), Size(1, 4)})
    {
        RNG rng(7);
        Mat src(size, CV_32F);
        rng.fill(src, RNG::UNIFORM, 0, 255);
        Mat mapX(size, CV_32F), mapY(size, CV_32F);
        for (int y = 0; y < size.height; y++)
            for (int x = 0; x < size.width; x++)
            {
                mapX.at<float>(y, x) = static_cast<float>(x);
                mapY.at<float>(y, x) = static_cast<float>(y);
            }
        Mat dst;
        remapBSpline(src, dst, mapX, mapY);
        // An interpolating spline: only the float rounding of the coefficients (values up to 255).
        EXPECT_LE(cvtest::norm(dst, src, NORM_INF), 2e-4) << size;
    }
}

TEST(Microdistort_RemapBSpline, reproduces_a_cubic_away_from_the_border)
{
    const Size size(64, 48);
    const Mat src = sampledImage(size, cubicSurface);
    RNG rng(11);
    std::vector<Point2f> points;
    for (int i = 0; i < 500; i++)
        points.push_back(Point2f(rng.uniform(12.f, size.width - 13.f), rng.uniform(12.f, size.height - 13.f)));
    Mat dst;
    remapBSpline(src, dst, pointMap(points), noArray());
    double worst = 0;
    for (size_t i = 0; i < points.size(); i++)
        worst = std::max(worst, std::fabs(dst.at<float>(0, static_cast<int>(i)) - cubicSurface(points[i].x, points[i].y)));
    // Exact for cubics; the mirror boundary's error decays by 0.27 per pixel (0.27^12 = 1e-7 of
    // the values' range) and float rounding of ~100-level values is ~1e-5.
    EXPECT_LE(worst, 2e-4);
}

TEST(Microdistort_RemapBSpline, does_not_round_the_coordinates)
{
    // A ramp of 10 grey levels per px: rounding x to 1/32 px would be off by up to 0.16 levels.
    const Size size(40, 8);
    const Mat src = sampledImage(size, [](double x, double) { return 10 * x; });
    std::vector<Point2f> points;
    for (int k = 1; k < 100; k++)
        points.push_back(Point2f(18.f + k * 0.01f, 4.f));
    Mat dst;
    remapBSpline(src, dst, pointMap(points), noArray());
    for (size_t i = 0; i < points.size(); i++)
        ASSERT_NEAR(dst.at<float>(0, static_cast<int>(i)), 10 * points[i].x, 2e-3) << "x = " << points[i].x;
}

TEST(Microdistort_RemapBSpline, border_modes_are_the_documented_extensions)
{
    RNG rng(3);
    Mat src(12, 17, CV_32F);
    rng.fill(src, RNG::UNIFORM, 0, 100);
    const float w1 = src.cols - 1.f, h1 = src.rows - 1.f;
    const std::vector<Point2f> points = {
        Point2f(-0.4f, 3.2f), Point2f(0.4f, 3.2f),      // constant: inside the pixel area, mirrored
        Point2f(-0.6f, 3.2f), Point2f(5.f, h1 + 0.7f),  // constant: outside the pixel area
        Point2f(-3.3f, 4.6f), Point2f(3.3f, 4.6f),      // mirror about the first column
        Point2f(w1 + 2.5f, 7.1f), Point2f(w1 - 2.5f, 7.1f),
        Point2f(-9.f, -4.f), Point2f(0.f, 0.f),         // replicate: clamped to the corner
        Point2f(std::numeric_limits<float>::quiet_NaN(), 2.f), Point2f(w1, 7.1f)};
    const Mat map = pointMap(points);
    Mat constant, reflect, replicate;
    remapBSpline(src, constant, map, noArray(), BORDER_CONSTANT, Scalar(-7));
    remapBSpline(src, reflect, map, noArray(), BORDER_REFLECT_101);
    remapBSpline(src, replicate, map, noArray(), BORDER_REPLICATE);
    auto at = [](const Mat& m, int i) { return m.at<float>(0, i); };
    EXPECT_NEAR(at(constant, 0), at(constant, 1), 1e-4);
    EXPECT_EQ(at(constant, 2), -7.f);
    EXPECT_EQ(at(constant, 3), -7.f);
    EXPECT_EQ(at(constant, 10), -7.f);
    EXPECT_NEAR(at(reflect, 4), at(reflect, 5), 1e-4);
    EXPECT_NEAR(at(reflect, 6), at(reflect, 7), 1e-4);
    EXPECT_NEAR(at(replicate, 8), src.at<float>(0, 0), 1e-4);
    EXPECT_NEAR(at(replicate, 9), src.at<float>(0, 0), 1e-4);
    EXPECT_NEAR(at(replicate, 6), at(reflect, 11), 1e-4);
    EXPECT_NE(at(reflect, 8), at(replicate, 8));
}

TEST(Microdistort_RemapBSpline, depths_and_channels_give_the_same_values)
{
    RNG rng(5);
    Mat grey(30, 26, CV_32F);
    rng.fill(grey, RNG::UNIFORM, 20, 230);
    Mat grey8u, grey16u;
    grey.convertTo(grey8u, CV_8U);
    grey8u.convertTo(grey, CV_32F);   // the same integer levels in every depth
    grey8u.convertTo(grey16u, CV_16U, 256);
    std::vector<Point2f> points;
    for (int i = 0; i < 300; i++)
        points.push_back(Point2f(rng.uniform(-1.f, 26.f), rng.uniform(-1.f, 30.f)));
    const Mat map = pointMap(points);
    Mat ref, out8u, out16u, out3;
    remapBSpline(grey, ref, map, noArray(), BORDER_REFLECT_101);
    remapBSpline(grey8u, out8u, map, noArray(), BORDER_REFLECT_101);
    remapBSpline(grey16u, out16u, map, noArray(), BORDER_REFLECT_101);
    Mat rounded8u, rounded16u;
    ref.convertTo(rounded8u, CV_8U);
    ref.convertTo(rounded16u, CV_16U, 256);
    // Rounded and saturated values of the float result (a level off only where the value sits on a
    // rounding boundary).
    EXPECT_LE(cvtest::norm(out8u, rounded8u, NORM_INF), 1);
    EXPECT_LE(cvtest::norm(out16u, rounded16u, NORM_INF), 1);
    // Three channels: each channel is its own single-channel image.
    std::vector<Mat> planes = {grey, 255 - grey, grey * 0.5};
    Mat colour;
    merge(planes, colour);
    remapBSpline(colour, out3, map, noArray(), BORDER_REFLECT_101);
    std::vector<Mat> outPlanes;
    split(out3, outPlanes);
    for (int c = 0; c < 3; c++)
    {
        Mat single;
        remapBSpline(planes[c], single, map, noArray(), BORDER_REFLECT_101);
        EXPECT_LE(cvtest::norm(outPlanes[c], single, NORM_INF), 2e-4) << "channel " << c;
    }
}

TEST(Microdistort_RemapBSpline, refuses_rounded_maps_and_unsupported_inputs)
{
    const Mat src(10, 10, CV_8U, Scalar(1));
    Mat dst;
    const Mat map32fc2(4, 4, CV_32FC2, Scalar(2, 2));
    Mat map16s, map16u;
    convertMaps(map32fc2, noArray(), map16s, map16u, CV_16SC2);
    EXPECT_THROW(remapBSpline(src, dst, map16s, map16u), cv::Exception);
    EXPECT_THROW(remapBSpline(src, dst, map32fc2, noArray(), BORDER_WRAP), cv::Exception);
    Mat fiveChannels(10, 10, CV_8UC(5));   // a Scalar holds only four channels to fill it with
    std::memset(fiveChannels.data, 1, fiveChannels.total() * fiveChannels.elemSize());
    EXPECT_THROW(remapBSpline(fiveChannels, dst, map32fc2, noArray()), cv::Exception);
    EXPECT_THROW(remapBSpline(Mat(10, 10, CV_64F, Scalar(1)), dst, map32fc2, noArray()), cv::Exception);
    EXPECT_THROW(remapBSpline(Mat(), dst, map32fc2, noArray()), cv::Exception);
    const Mat mapX(4, 4, CV_32F, Scalar(1)), mapY(5, 4, CV_32F, Scalar(1));
    EXPECT_THROW(remapBSpline(src, dst, mapX, mapY), cv::Exception);
    EXPECT_NO_THROW(remapBSpline(src, dst, map32fc2, noArray()));
    EXPECT_EQ(dst.size(), Size(4, 4));
    EXPECT_EQ(cvtest::norm(dst, Mat(4, 4, CV_8U, Scalar(1)), NORM_INF), 0);
}

TEST(Microdistort_RemapBSpline, undistortImage_with_the_bspline_interpolation_uses_the_exact_maps)
{
    const Size size(320, 240);
    const cv::Ptr<DistortionTruth> truth = makeTruth(TRUTH_BROWN_CONRADY, size);
    std::vector<Point3f> object;
    std::vector<Point2f> image;
    for (int y = 10; y < size.height; y += 20)
        for (int x = 10; x < size.width; x += 20)
        {
            object.push_back(Point3f(static_cast<float>(x), static_cast<float>(y), 0.f));
            image.push_back(Point2f(truth->distort(Point2d(x, y))));
        }
    cv::Ptr<cv::microdistort::GenericDistortion> model = cv::microdistort::GenericDistortion::create();
    model->fit(std::vector<std::vector<Point3f> >(1, object), std::vector<std::vector<Point2f> >(1, image), size);
    Mat src(size, CV_8U);
    RNG(9).fill(src, RNG::UNIFORM, 0, 256);
    GaussianBlur(src, src, Size(), 1.5);
    Mat viaModel, map, viaMap;
    model->undistortImage(src, viaModel, cv::microdistort::INTER_CUBIC_BSPLINE, BORDER_REFLECT_101);
    model->initUndistortRectifyMap(size, CV_32FC2, map, noArray());
    remapBSpline(src, viaMap, map, noArray(), BORDER_REFLECT_101);
    EXPECT_EQ(cvtest::norm(viaModel, viaMap, NORM_INF), 0);
    Mat quantised;
    model->undistortImage(src, quantised, INTER_CUBIC, BORDER_REFLECT_101);
    EXPECT_GT(cvtest::norm(viaModel, quantised, NORM_INF), 0) << "cv::remap's INTER_CUBIC must differ";
}

}} // namespace opencv_test
