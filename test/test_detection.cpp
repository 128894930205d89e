// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "test_precomp.hpp"
#include "opencv2/microdistort/detection.hpp"

namespace opencv_test { namespace {

using cv::microdistort::refineDotCenters;
using cv::microdistort::DOTS_BRIGHT;
using cv::microdistort::DOTS_DARK;

/** Dots of radius r (px) at `centres` as a camera sees them: the pattern (reflectance 0.1 / 0.9 for
    dark dots, swapped for bright ones) blurred by a Gaussian PSF of 1 px, then integrated over each
    pixel (on an 8x finer grid whose cells are area-sampled, so the pixel integration biases no
    centroid), under an illumination that falls off by `gradient` per px along x and by `falloff`
    per px^2 from the image centre. CV_32F, grey levels up to ~200. */
Mat renderDots(Size sz, const std::vector<Point2d>& centres, double r, bool dark, double gradient, double falloff)
{
    const int k = 8, columns = 16;
    const double inside = dark ? 0.1 : 0.9, outside = dark ? 0.9 : 0.1, cell = 1.0 / k;
    Mat coverage = Mat::zeros(sz.height * k, sz.width * k, CV_64F);
    for (const Point2d& c : centres)
    {
        // Fine cells whose centre is within r + cell of c; cell (X, Y) is centred at (X + 0.5) / k - 0.5 px.
        const int X0 = std::max(0, cvFloor((c.x - r + 0.5) * k - 1.5)), X1 = std::min(coverage.cols - 1, cvCeil((c.x + r + 0.5) * k + 0.5));
        const int Y0 = std::max(0, cvFloor((c.y - r + 0.5) * k - 1.5)), Y1 = std::min(coverage.rows - 1, cvCeil((c.y + r + 0.5) * k + 0.5));
        for (int Y = Y0; Y <= Y1; Y++)
            for (int X = X0; X <= X1; X++)
            {
                const Point2d q((X + 0.5) * cell - 0.5, (Y + 0.5) * cell - 0.5);
                double f = 0;   // exact along y, midpoint rule over the cell's columns along x
                for (int sx = 0; sx < columns; sx++)
                {
                    const double dx = q.x + ((sx + 0.5) / columns - 0.5) * cell - c.x, h2 = r * r - dx * dx;
                    if (h2 > 0)
                    {
                        const double h = std::sqrt(h2);
                        f += std::max(0.0, std::min(q.y + 0.5 * cell, c.y + h) - std::max(q.y - 0.5 * cell, c.y - h));
                    }
                }
                coverage.at<double>(Y, X) += f / (columns * cell);
            }
    }
    Mat fine;
    coverage.convertTo(fine, CV_32F, inside - outside, outside);
    GaussianBlur(fine, fine, Size(0, 0), k * 1.0, k * 1.0, BORDER_REFLECT);
    Mat blurred;
    resize(fine, blurred, sz, 0, 0, INTER_AREA);
    const Point2d mid(0.5 * (sz.width - 1), 0.5 * (sz.height - 1));
    for (int y = 0; y < sz.height; y++)
        for (int x = 0; x < sz.width; x++)
        {
            const Point2d d = Point2d(x, y) - mid;
            blurred.at<float>(y, x) *= (float)(220.0 * (1.0 - gradient * d.x - falloff * d.dot(d)));
        }
    return blurred;
}

//! A 10 x 8 lattice of dot centres `pitch` px apart from (40, 40), each moved by up to 0.5 px.
std::vector<Point2d> jitteredGrid(double pitch, RNG& rng)
{
    std::vector<Point2d> truth;
    for (int j = 0; j < 8; j++)
        for (int i = 0; i < 10; i++)
            truth.push_back(Point2d(40 + i * pitch + rng.uniform(-0.5, 0.5), 40 + j * pitch + rng.uniform(-0.5, 0.5)));
    return truth;
}

// Under an illumination gradient of 0.4 % per px (20 % across a 25 px dot) the refined centre must
// be within 1e-3 px of the truth (1e-2 px after 8-bit quantisation), from a start 0.8 px away, for
// small and large dots of either polarity, in every supported depth.
TEST(Microdistort_DotCenters, unbiased_under_an_illumination_gradient)
{
    RNG rng(0xd07);
    for (double r : { 4.0, 9.0, 25.0 })
        for (bool dark : { true, false })
        {
            const int side = 2 * cvCeil(1.65 * r + 5) + 12;
            const Size sz(side, side);
            const Point2d truth(0.5 * side + rng.uniform(-0.5, 0.5), 0.5 * side + rng.uniform(-0.5, 0.5));
            const Mat img = renderDots(sz, { truth }, r, dark, 0.004, 0.0);
            for (int depth : { CV_32F, CV_16U, CV_8U })
            {
                Mat typed;
                img.convertTo(typed, depth, depth == CV_16U ? 256.0 : 1.0);
                std::vector<Point2d> centres = { truth + Point2d(0.5, -0.6) };
                std::vector<uchar> status;
                const int n = refineDotCenters(typed, centres, r, dark ? DOTS_DARK : DOTS_BRIGHT,
                                               TermCriteria(TermCriteria::COUNT + TermCriteria::EPS, 20, 1e-6), status);
                SCOPED_TRACE(cv::format("r %.0f px, %s dot, depth %d: error (%.5f, %.5f) px", r, dark ? "dark" : "bright",
                                        depth, centres[0].x - truth.x, centres[0].y - truth.y));
                ASSERT_EQ(1, n);
                ASSERT_EQ(1, (int)status[0]);
                // px: noise-free, so 8-bit quantisation of the few edge pixels is not averaged out
                EXPECT_LE(cv::norm(centres[0] - truth), depth == CV_8U ? 1e-2 : 1e-3);
            }
        }
}

// A grid of dots under vignetting and photon-like noise: the errors must average out (no bias
// beyond 3 standard errors, which for 80 dots is ~1.5e-3 px) and stay small (RMS <= 0.02 px).
TEST(Microdistort_DotCenters, noise_averages_out_over_a_vignetted_grid)
{
    RNG rng(0xd08);
    const double r = 10, pitch = 40;
    const std::vector<Point2d> truth = jitteredGrid(pitch, rng);
    const Size sz(440, 360);
    const Mat clean = renderDots(sz, truth, r, true, 0.0, 2e-6);   // 25 % darker in the corners
    Mat noisy(sz, CV_32F);
    for (int y = 0; y < sz.height; y++)
        for (int x = 0; x < sz.width; x++)
        {
            const float v = clean.at<float>(y, x);
            noisy.at<float>(y, x) = v + (float)rng.gaussian(0.1 * std::sqrt(v));   // ~1 % at the background
        }
    Mat img8;
    noisy.convertTo(img8, CV_8U);

    std::vector<Point2f> centres;
    for (const Point2d& t : truth)
        centres.push_back(Point2f((float)(t.x + rng.uniform(-1.0, 1.0)), (float)(t.y + rng.uniform(-1.0, 1.0))));
    ASSERT_EQ((int)truth.size(), refineDotCenters(img8, centres, r));
    Point2d mean(0, 0);
    double ss = 0;
    for (size_t i = 0; i < truth.size(); i++)
    {
        const Point2d e = Point2d(centres[i]) - truth[i];
        mean += e;
        ss += e.dot(e);
    }
    mean *= 1.0 / truth.size();
    const double rms = std::sqrt(ss / truth.size());
    SCOPED_TRACE(cv::format("mean error (%.5f, %.5f), rms %.5f px", mean.x, mean.y, rms));
    EXPECT_LE(rms, 0.02);
    EXPECT_LE(std::abs(mean.x), 3 * rms / std::sqrt((double)truth.size()) + 1e-4);
    EXPECT_LE(std::abs(mean.y), 3 * rms / std::sqrt((double)truth.size()) + 1e-4);
}

// A view that ends in a dark band (the shadow of a field stop): dots on the steep illumination
// ramp are measured against a background that lags it, so findDotGrid must flag them clipped
// rather than index them with biased centres. Noise-free, every indexed dot stays within 0.02 px of
// the truth; indexed, the ramp's dots would be up to 0.07 px off.
TEST(Microdistort_DotGridShading, dots_on_a_vignetting_edge_are_clipped_not_biased)
{
    RNG rng(0xed9e);
    const double r = 8, pitch = 40, top = 60, ramp = 80;   // dark above `top`, fully lit from top + ramp on
    const std::vector<Point2d> truth = jitteredGrid(pitch, rng);
    const Size sz(440, 360);
    Mat img = renderDots(sz, truth, r, true, 0.0, 0.0);
    for (int y = 0; y < sz.height; y++)
    {
        const double t = std::min(1.0, std::max(0.0, (y - top) / ramp));
        img.row(y) *= 0.1 + 0.9 * t * t * (3 - 2 * t);
    }
    Mat img8, points, indices, candidates, status;
    img.convertTo(img8, CV_8U);
    cv::microdistort::DotGridParams params;
    params.maxDotDiameter = 80;   // the default of a 2400 px image: a background window as wide as the ramp
    const int n = cv::microdistort::findDotGrid(img8, points, indices, params, candidates, status);
    ASSERT_GE(n, 40);
    double worst = 0;
    for (int k = 0; k < n; k++)
    {
        double nearest = 1e9;
        for (const Point2d& t : truth)
            nearest = std::min(nearest, cv::norm(t - points.at<Point2d>(k)));
        worst = std::max(worst, nearest);
    }
    int onRamp = 0, clipped = 0;
    for (int k = 0; k < candidates.rows; k++)
        if (candidates.at<Point2d>(k).y > top && candidates.at<Point2d>(k).y < top + ramp)
        {
            onRamp++;
            clipped += status.at<uchar>(k) == cv::microdistort::DOT_CLIPPED;
        }
    EXPECT_LT(worst, 0.02) << "an indexed dot is off its true centre";
    EXPECT_GE(onRamp, 10);
    EXPECT_EQ(onRamp, clipped) << "dots on the ramp are not flagged";
}

// What cannot be refined is left as it was and flagged: a window over the border, a flat region,
// a non-finite start, a start so far off that the dot is not in the window.
TEST(Microdistort_DotCenters, what_cannot_be_refined_is_flagged_and_kept)
{
    const double r = 8;
    const Size sz(200, 120);
    const std::vector<Point2d> dots = { Point2d(50.3, 60.2), Point2d(150.7, 59.6) };
    Mat img;
    renderDots(sz, dots, r, true, 0.0, 0.0).convertTo(img, CV_8U);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const std::vector<Point2d> start = { Point2d(50, 60),      // refined
                                         Point2d(8, 60),       // window leaves the image
                                         Point2d(100, 60),     // flat background: no contrast
                                         Point2d(nan, 60),     // not finite
                                         Point2d(150.7 + 1.2 * r, 59.6) };   // off by more than r / 2
    Mat centres(start, true);   // N x 1 CV_64FC2
    Mat status;
    EXPECT_EQ(1, refineDotCenters(img, centres, r, DOTS_DARK, TermCriteria(TermCriteria::COUNT, 10, 0), status));
    ASSERT_EQ(CV_8UC1, status.type());
    ASSERT_EQ(start.size(), status.total());
    EXPECT_EQ(1, (int)status.at<uchar>(0));
    EXPECT_LE(cv::norm(centres.at<Point2d>(0) - dots[0]), 0.01);
    for (int i = 1; i < (int)start.size(); i++)
    {
        SCOPED_TRACE(i);
        EXPECT_EQ(0, (int)status.at<uchar>(i));
        const Point2d c = centres.at<Point2d>(i);
        if (i == 3)
            EXPECT_TRUE(cvIsNaN(c.x));
        else
            EXPECT_EQ(start[i], c);
    }

    // The other point layouts: N x 2 one-channel float, written back in place.
    Mat flat = (Mat_<float>(2, 2) << 50.f, 60.f, 151.f, 60.f);
    EXPECT_EQ(2, refineDotCenters(img, flat, r));
    EXPECT_LE(cv::norm(Point2d(flat.at<float>(1, 0), flat.at<float>(1, 1)) - dots[1]), 0.01);
    std::vector<Point2d> none;
    EXPECT_EQ(0, refineDotCenters(img, none, r));
}

TEST(Microdistort_DotCenters, bad_arguments_throw)
{
    Mat img(64, 64, CV_8UC1, Scalar(200));
    std::vector<Point2d> c = { Point2d(32, 32) };
    EXPECT_THROW(refineDotCenters(Mat(64, 64, CV_8UC3, Scalar::all(200)), c, 5), cv::Exception);
    EXPECT_THROW(refineDotCenters(Mat(64, 64, CV_64FC1, Scalar(200)), c, 5), cv::Exception);
    EXPECT_THROW(refineDotCenters(img, c, 0.5), cv::Exception);
    EXPECT_THROW(refineDotCenters(img, c, 5, 2), cv::Exception);
    EXPECT_THROW(refineDotCenters(img, c, 5, DOTS_DARK, TermCriteria(0, 10, 0)), cv::Exception);
    EXPECT_THROW(refineDotCenters(img, c, 5, DOTS_DARK, TermCriteria(TermCriteria::COUNT, 0, 0)), cv::Exception);
    Mat wrong(1, 3, CV_64FC1, Scalar(32));
    EXPECT_THROW(refineDotCenters(img, wrong, 5), cv::Exception);
}

}} // namespace
