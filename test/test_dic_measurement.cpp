// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// The virtual-strain measurement of the samples (samples/speckle.hpp, samples/dic_measurement.hpp):
// the speckle plate's exact blur, subset DIC on rigid and homogeneously strained plates, and the
// strain fit. Tolerances come from measured errors; each says what it was measured at.

#include "test_precomp.hpp"
#include "../samples/speckle.hpp"
#include "../samples/dic_measurement.hpp"

namespace opencv_test { namespace {

const Size kImageSize(400, 320);
const double kPsfSigma = 0.6;   // px: a sharp optical system, speckles well above the pixel pitch

/** The plate `p` seen through `planeOfPixel` (CV_64FC2) as a CV_64FC1 image without noise or
    8-bit rounding: the exact intensities, to test DIC's own error apart from the image's. */
Mat renderExact(const dic::SpecklePattern& p, const Mat& planeOfPixel, Point2d shift, double psfSigma)
{
    Mat image(planeOfPixel.size(), CV_64FC1);
    for (int y = 0; y < image.rows; y++)
        for (int x = 0; x < image.cols; x++)
        {
            const Point2d q(planeOfPixel.at<Vec2d>(y, x));
            image.at<double>(y, x) = p.greyBackground + p.greyPerUnit * dic::speckleSum(p, q - shift, psfSigma);
        }
    return image;
}

//! Largest and mean deviation of the measured displacements from `truth(position)`; counts NaN.
struct DisplacementErrors
{
    double worst = 0;
    Vec2d mean;
    int failed = 0;
};

template <typename Truth>
DisplacementErrors displacementErrors(const dic::DicField& f, Truth truth)
{
    DisplacementErrors e;
    int n = 0;
    for (int j = 0; j < f.displacements.rows; j++)
        for (int i = 0; i < f.displacements.cols; i++)
        {
            const Vec2d d = f.displacements.at<Vec2d>(j, i);
            if (cvIsNaN(d[0]) || cvIsNaN(d[1]))
            {
                e.failed++;
                continue;
            }
            const Vec2d err = d - truth(f.positions.at<Vec2d>(j, i));
            e.worst = std::max(e.worst, cv::norm(err));
            e.mean += err;
            n++;
        }
    if (n > 0)
        e.mean *= 1.0 / n;
    return e;
}

TEST(Microdistort_Dic, speckle_blur_is_the_exact_convolution_of_the_plate)
{
    RNG rng(11);
    const dic::SpecklePattern p = dic::makeSpecklePattern(Size2d(kImageSize), rng);
    const Mat plane = dic::identityPlaneMap(Size(120, 100));
    const double sigma = 1.2;
    const Mat blurred = renderExact(p, plane, Point2d(0, 0), sigma);
    Mat sharp = renderExact(p, plane, Point2d(0, 0), 0), convolved;
    // Sampled at 1 px, a blob of radius 3 aliases by exp(-22): the discrete convolution is the
    // continuous one, up to the kernel's cut at 6.7 sigma and the blobs' at 4 radii (exp(-16)).
    GaussianBlur(sharp, convolved, Size(2 * 8 + 1, 2 * 8 + 1), sigma, sigma, BORDER_REPLICATE);
    const Rect inside(10, 10, plane.cols - 20, plane.rows - 20);
    // Measured 2e-5 grey; a blur that did not keep the blobs' integrals is off by tens of greys.
    EXPECT_LT(cvtest::norm(blurred(inside), convolved(inside), NORM_INF), 1e-3);

    double sharpMin = 0, sharpMax = 0;
    minMaxLoc(sharp, &sharpMin, &sharpMax);
    EXPECT_NEAR(p.greyBackground, sharpMin, 5.0) << "the bare plate shows between the speckles";
    EXPECT_GT(sharpMax, 180.0) << "the speckles reach near the top of the grey range";
}

TEST(Microdistort_Dic, speckle_image_does_not_depend_on_the_number_of_threads)
{
    RNG rng(12);
    const dic::SpecklePattern p = dic::makeSpecklePattern(Size2d(kImageSize), rng);
    const Mat plane = dic::identityPlaneMap(kImageSize);
    const int threads = getNumThreads();
    RNG noise1(5), noise2(5);
    setNumThreads(1);
    const Mat one = dic::renderSpeckle(p, plane, Point2d(1.5, -2.25), kPsfSigma, 2.0, noise1);
    setNumThreads(std::max(threads, 2));
    const Mat many = dic::renderSpeckle(p, plane, Point2d(1.5, -2.25), kPsfSigma, 2.0, noise2);
    setNumThreads(threads);
    EXPECT_EQ(0, cvtest::norm(one, many, NORM_INF));
}

TEST(Microdistort_Dic, exact_rigid_subpixel_translation_is_measured_to_a_thousandth_of_a_pixel)
{
    RNG rng(7);
    const dic::SpecklePattern p = dic::makeSpecklePattern(Size2d(kImageSize), rng);
    const Point2d shift(12.37, -7.61);
    const Mat plane = dic::identityPlaneMap(kImageSize);
    const Mat reference = renderExact(p, plane, Point2d(0, 0), kPsfSigma);
    const Mat current = renderExact(p, plane, shift, kPsfSigma);
    const dic::DicOptions o;
    const dic::DicField f = dic::measureDisplacements(reference, current, Point2d(12, -8), o);
    ASSERT_EQ(CV_64FC2, f.positions.type());
    ASSERT_EQ(CV_64FC2, f.displacements.type());
    ASSERT_EQ(CV_64FC1, f.zncc.type());
    ASSERT_GE(f.positions.total(), 900u);

    const DisplacementErrors e = displacementErrors(f, [&](const Vec2d&) { return Vec2d(shift.x, shift.y); });
    EXPECT_EQ(0, e.failed);
    // Measured at most 4.7e-4 px over seven plates and PSF sigmas 0 .. 1 px, mean 1e-4 px (the
    // B-spline's own bias at this sub-pixel phase). An interpolator quantised to 1/32 px, or one
    // reading the current image without its B-spline prefilter, fails this.
    EXPECT_LT(e.worst, 1e-3);
    EXPECT_LT(cv::norm(e.mean), 3e-4);

    const dic::StrainSummary s = dic::summarizeStrain(dic::computeStrain(f.positions, f.displacements, o.strainRadius));
    EXPECT_EQ((int)f.positions.total(), s.valid);
    // Measured at most 2.4 microstrain RMS per component.
    EXPECT_LT(s.worst, 5.0);
}

TEST(Microdistort_Dic, rigid_translation_of_8bit_images_stays_at_their_noise_floor)
{
    RNG rng(7);
    const dic::SpecklePattern p = dic::makeSpecklePattern(Size2d(kImageSize), rng);
    const Point2d shift(12.37, -7.61);
    const Mat plane = dic::identityPlaneMap(kImageSize);
    const Mat reference = dic::renderSpeckle(p, plane, Point2d(0, 0), kPsfSigma, 0.5, rng);
    const Mat current = dic::renderSpeckle(p, plane, shift, kPsfSigma, 0.5, rng);
    const dic::DicOptions o;
    const dic::DicField f = dic::measureDisplacements(reference, current, Point2d(12, -8), o);
    const DisplacementErrors e = displacementErrors(f, [&](const Vec2d&) { return Vec2d(shift.x, shift.y); });
    EXPECT_EQ(0, e.failed);
    // Rounding to 8 bits (0.29 grey RMS) and 0.5 grey of noise: measured at most 0.0143 px over
    // seven plates, mean at most 6e-4 px, the random error of a 31 px subset.
    EXPECT_LT(e.worst, 0.025);
    EXPECT_LT(cv::norm(e.mean), 2e-3);

    // That random error, differentiated over a 40 px window, is the virtual-strain floor of
    // 8-bit images: measured 51 .. 102 microstrain RMS per component over seven plates.
    const dic::StrainSummary s = dic::summarizeStrain(dic::computeStrain(f.positions, f.displacements, o.strainRadius));
    EXPECT_EQ((int)f.positions.total(), s.valid);
    EXPECT_LT(s.worst, 150.0);
}

TEST(Microdistort_Dic, homogeneous_strain_is_recovered)
{
    RNG rng(8);
    const dic::SpecklePattern p = dic::makeSpecklePattern(Size2d(kImageSize), rng);
    // The plate stretched about c by F = I + strain, and shifted: the current pixel x sees the
    // material point c + F^-1 (x - c - shift), whose displacement is (F - I)(X - c) + shift.
    const Vec3d strain(2000, -1000, 500);   // exx, eyy, exy, microstrain
    const Matx22d F(1 + strain[0] * 1e-6, strain[2] * 1e-6, strain[2] * 1e-6, 1 + strain[1] * 1e-6);
    const Matx22d Finv = F.inv();
    const Vec2d c(200, 160), shift(3.3, 1.7);
    const Mat reference = dic::identityPlaneMap(kImageSize);
    Mat stretched(kImageSize, CV_64FC2);
    for (int y = 0; y < kImageSize.height; y++)
        for (int x = 0; x < kImageSize.width; x++)
            stretched.at<Vec2d>(y, x) = c + Finv * (Vec2d(x, y) - c - shift);
    const auto truth = [&](const Vec2d& X) { return Vec2d((F - Matx22d::eye()) * (X - c)) + shift; };
    const dic::DicOptions o;

    // Exact intensities: the first-order warp holds a homogeneous strain exactly, so every point
    // is right. Measured at most 4.1e-4 px and 11 microstrain (1 % of the largest component,
    // 2 % of the shear) over ten plates.
    const dic::DicField exact = dic::measureDisplacements(renderExact(p, reference, Point2d(0, 0), kPsfSigma),
                                                          renderExact(p, stretched, Point2d(0, 0), kPsfSigma),
                                                          Point2d(shift), o);
    const DisplacementErrors e = displacementErrors(exact, truth);
    EXPECT_EQ(0, e.failed);
    EXPECT_LT(e.worst, 1e-3);
    const dic::StrainField s = dic::computeStrain(exact.positions, exact.displacements, o.strainRadius);
    const Mat* component[3] = { &s.exx, &s.eyy, &s.exy };
    for (int k = 0; k < 3; k++)
    {
        Mat error = *component[k] - strain[k];
        EXPECT_LT(cvtest::norm(error, NORM_INF), 20.0) << "strain component " << k;
    }

    // 8-bit images with noise: single points sit at the ~100 microstrain floor, but the mean over
    // the grid is the stretch between the image's edges, whose random error measured 5 microstrain
    // RMS over 75 plates and noises (worst 15): 25 microstrain is 1 % .. 5 % of the components.
    RNG noise(9);
    const Mat reference8 = dic::renderSpeckle(p, reference, Point2d(0, 0), kPsfSigma, 0.5, noise);
    const Mat stretched8 = dic::renderSpeckle(p, stretched, Point2d(0, 0), kPsfSigma, 0.5, noise);
    const dic::DicField rounded = dic::measureDisplacements(reference8, stretched8, Point2d(shift), o);
    EXPECT_EQ(0, displacementErrors(rounded, truth).failed);
    const dic::StrainField r = dic::computeStrain(rounded.positions, rounded.displacements, o.strainRadius);
    EXPECT_NEAR(strain[0], mean(r.exx)[0], 25.0);
    EXPECT_NEAR(strain[1], mean(r.eyy)[0], 25.0);
    EXPECT_NEAR(strain[2], mean(r.exy)[0], 25.0);
}

TEST(Microdistort_Dic, unrelated_images_give_no_displacement)
{
    RNG rng(10);
    const Mat plane = dic::identityPlaneMap(Size(160, 120));
    const dic::SpecklePattern one = dic::makeSpecklePattern(Size2d(160, 120), rng);
    const dic::SpecklePattern other = dic::makeSpecklePattern(Size2d(160, 120), rng);
    const Mat a = dic::renderSpeckle(one, plane, Point2d(0, 0), kPsfSigma, 0.5, rng);
    const Mat b = dic::renderSpeckle(other, plane, Point2d(0, 0), kPsfSigma, 0.5, rng);
    const dic::DicField f = dic::measureDisplacements(a, b, Point2d(0, 0), dic::DicOptions());
    ASSERT_GT(f.positions.total(), 50u);
    const DisplacementErrors e = displacementErrors(f, [](const Vec2d&) { return Vec2d(0, 0); });
    EXPECT_EQ((int)f.positions.total(), e.failed) << "two different plates correlate far below 0.9";
}

TEST(Microdistort_Dic, strain_of_a_linear_field_at_scattered_positions_is_exact)
{
    // Subset centres jittered by up to 3 px, as a point correction moves them, and a displacement
    // exactly linear in them: the fit is pure algebra, exact to rounding.
    const Size grid(9, 7);
    const Matx22d gradient(1200e-6, -300e-6, 700e-6, -450e-6);   // du/dx du/dy; dv/dx dv/dy
    const Vec3d truth(1200, -450, (-300 + 700) / 2.0);           // exx, eyy, exy, microstrain
    RNG rng(13);
    Mat positions(grid, CV_64FC2), displacements(grid, CV_64FC2);
    for (int j = 0; j < grid.height; j++)
        for (int i = 0; i < grid.width; i++)
        {
            const Vec2d x(30 + 10 * i + rng.uniform(-3.0, 3.0), 40 + 10 * j + rng.uniform(-3.0, 3.0));
            positions.at<Vec2d>(j, i) = x;
            displacements.at<Vec2d>(j, i) = Vec2d(12.37, -7.61) + gradient * x;
        }
    const double nan = std::numeric_limits<double>::quiet_NaN();
    displacements.at<Vec2d>(3, 4) = Vec2d(nan, nan);   // a failed subset inside
    displacements.at<Vec2d>(1, 0) = Vec2d(nan, nan);   // and one on the left edge

    const dic::StrainField s = dic::computeStrain(positions, displacements, 2);
    const Mat* component[3] = { &s.exx, &s.eyy, &s.exy };
    for (int k = 0; k < 3; k++)
        for (int j = 0; j < grid.height; j++)
            for (int i = 0; i < grid.width; i++)
                EXPECT_NEAR(truth[k], component[k]->at<double>(j, i), 1e-6 * std::fabs(truth[k]))
                    << "component " << k << " at (" << i << ", " << j << ")";
    const dic::StrainSummary summary = dic::summarizeStrain(s);
    EXPECT_EQ(grid.area(), summary.valid);
    EXPECT_NEAR(1200.0, summary.rmsExx, 1e-6 * 1200);
    EXPECT_NEAR(1200.0, summary.worst, 1e-6 * 1200);

    // With a 3 x 3 window a corner has only 4 neighbours, an edge point 6, and the edge point
    // beside the failed one 5: too few for the planes' 3 + 3 unknowns with any redundancy.
    const dic::StrainField small = dic::computeStrain(positions, displacements, 1);
    EXPECT_TRUE(cvIsNaN(small.exx.at<double>(0, 0)));
    EXPECT_NEAR(truth[0], small.exx.at<double>(0, 4), 1e-6 * truth[0]);
    EXPECT_TRUE(cvIsNaN(small.exx.at<double>(2, 0))) << "5 valid neighbours";
    EXPECT_NEAR(truth[1], small.eyy.at<double>(3, 3), 1e-6 * std::fabs(truth[1])) << "8 valid neighbours";
    EXPECT_EQ(grid.area() - 4 - 3, dic::summarizeStrain(small).valid);
}

}} // namespace
