// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "test_precomp.hpp"
#include "support/truths.hpp"
#include "../src/center_of_distortion.hpp"

namespace opencv_test { namespace {

using namespace cv::microdistort::detail;

const Size kImageSize(2448, 2048);
const Point2d kImageCentre((2448 - 1) * 0.5, (2048 - 1) * 0.5);

//! Target (50 um pitch) to ideal image: 0.5 deg rotation, 97 px per pitch, mild perspective.
Matx33d trueHomography()
{
    const double a = 0.5 * CV_PI / 180, s = 97.0 / 50;
    return Matx33d(s * std::cos(a), -s * std::sin(a), 60,
                   s * std::sin(a), s * std::cos(a), 50,
                   2e-7, -1e-7, 1);
}


/** A 25 x 21 node view filling the 2448 x 2048 image, with radial distortion d = c + (u - c)(1 + k r^2)
    about `cod`, k set so that the farthest image corner moves by `cornerPx`, plus Gaussian noise. */
void makeView(double cornerPx, Point2d cod, double sigma, RNG& rng, std::vector<Point2d>& target, std::vector<Point2d>& image)
{
    const Matx33d H = trueHomography();
    double rCorner = 0;
    for (int j = 0; j < 2; j++)
        for (int i = 0; i < 2; i++)
            rCorner = std::max(rCorner, cv::norm(Point2d(i * (kImageSize.width - 1.0), j * (kImageSize.height - 1.0)) - cod));
    const double k = cornerPx / (rCorner * rCorner * rCorner);
    target.clear();
    image.clear();
    for (int j = 0; j < 21; j++)
        for (int i = 0; i < 25; i++)
        {
            const Point2d a(i * 50.0, j * 50.0);
            const Point2d v = applyHomography(H, a) - cod;
            const Point2d d = cod + v * (1 + k * v.dot(v));
            target.push_back(a);
            image.push_back(d + Point2d(rng.gaussian(sigma), rng.gaussian(sigma)));
        }
}

TEST(Microdistort_CenterOfDistortion, noise_free_radial)
{
    RNG rng(0xc0d1);
    std::vector<Point2d> target, image;
    const Point2d cod(1400, 900);
    makeView(10, cod, 0, rng, target, image);
    const CenterEstimate est = estimateCenterOfDistortion(target, image, kImageSize);
    EXPECT_FALSE(est.degenerate);
    EXPECT_LE(cv::norm(est.center - cod), 1e-3);  // px; measured 1e-10
    EXPECT_LT(est.nullRatio, 1e-9);
    EXPECT_NEAR(1.0, cv::norm(est.F), 1e-12);    // unit Frobenius norm
    // The returned F satisfies the collinearity constraints and has the COD as its left epipole.
    const Matx33d F = est.F;
    const Vec3d c(est.center.x, est.center.y, 1);
    const Vec3d cF = F.t() * c;
    EXPECT_LE(cv::norm(cF), 1e-12 * cv::norm(c));
    for (size_t i = 0; i < image.size(); i++)
    {
        const Vec3d d(image[i].x, image[i].y, 1), a(target[i].x, target[i].y, 1);
        const Vec3d Fa = F * a;
        // d^T F a / |(F a)_xy| is the distance (px) of d to the line through the COD and u.
        EXPECT_LE(std::abs(d.dot(Fa)) / std::hypot(Fa[0], Fa[1]), 1e-6) << "node " << i;
    }
}

TEST(Microdistort_CenterOfDistortion, eight_nodes_are_enough_without_noise)
{
    RNG rng(0xc0d2);
    std::vector<Point2d> target, image, t8, i8;
    const Point2d cod(1400, 900);
    makeView(10, cod, 0, rng, target, image);
    const int pick[] = { 0, 24, 500, 524, 137, 262, 310, 88 };  // corners and spread interior nodes
    for (int i : pick)
    {
        t8.push_back(target[i]);
        i8.push_back(image[i]);
    }
    const CenterEstimate est = estimateCenterOfDistortion(t8, i8, kImageSize);
    EXPECT_FALSE(est.degenerate);
    EXPECT_LE(cv::norm(est.center - cod), 1e-3);
}

TEST(Microdistort_CenterOfDistortion, noisy_radial)
{
    // sigma = 0.05 px on 525 nodes with 10 px corner distortion (up to 9 px at the nodes). The
    // collinearity constraint only sees the tangential part of each node's error, weighted by its
    // distortion/radius ratio (< 0.6 %), so the COD is far less precise than the nodes. Measured
    // over 200 seeds: 6.8 px RMS, 15.2 px max; at sigma = 0.01 px: 1.27 px RMS, 3.1 px max. A
    // nonlinear maximum-likelihood fit of (c, H) to the same constraint is within 10 % of the
    // linear estimate, so this is the information limit of the constraint, not an implementation
    // loss; the joint refinement of the fit uses the full 2-D residuals. Bounds: 1.3x the RMS,
    // 1.1x the max of the 200 seeds (these 20 seeds: 7.0 / 13.6 px and 1.21 / 2.2 px).
    const Point2d cod(1400, 900);
    const double sigmas[] = { 0.05, 0.01 };
    const double rmsBound[] = { 8.8, 1.65 }, maxBound[] = { 16.8, 3.4 };
    for (int k = 0; k < 2; k++)
    {
        SCOPED_TRACE(cv::format("sigma %.2f px", sigmas[k]));
        double sum2 = 0, worst = 0;
        const int trials = 20;
        for (int t = 0; t < trials; t++)
        {
            RNG rng(0xc0d3 + t);
            std::vector<Point2d> target, image;
            makeView(10, cod, sigmas[k], rng, target, image);
            const CenterEstimate est = estimateCenterOfDistortion(target, image, kImageSize);
            EXPECT_FALSE(est.degenerate) << "trial " << t << ", nullRatio " << est.nullRatio;
            const double err = cv::norm(est.center - cod);
            sum2 += err * err;
            worst = std::max(worst, err);
        }
        EXPECT_LE(std::sqrt(sum2 / trials), rmsBound[k]);
        EXPECT_LE(worst, maxBound[k]);
    }
}

TEST(Microdistort_CenterOfDistortion, no_distortion_is_degenerate)
{
    for (double sigma : { 0.0, 0.05 })
    {
        SCOPED_TRACE(cv::format("sigma %.2f px", sigma));
        RNG rng(0xc0d4);
        std::vector<Point2d> target, image;
        makeView(0, Point2d(1400, 900), sigma, rng, target, image);
        const CenterEstimate est = estimateCenterOfDistortion(target, image, kImageSize);
        EXPECT_TRUE(est.degenerate);
        EXPECT_EQ(kImageCentre, est.center);
        if (sigma > 0)
        {
            EXPECT_GT(est.nullRatio, 0.5);  // 3-D null space filled with noise: s9 ~ s8
        }
    }
    // Distortion (0.5 px at the corners) buried in the noise: also degenerate.
    RNG rng(0xc0d5);
    std::vector<Point2d> target, image;
    makeView(0.5, Point2d(1400, 900), 0.05, rng, target, image);
    EXPECT_TRUE(estimateCenterOfDistortion(target, image, kImageSize).degenerate);
}

TEST(Microdistort_CenterOfDistortion, implausible_centre_is_degenerate)
{
    // A COD three image diagonals away is located exactly without noise, but rejected as implausible.
    const double diagonal = std::hypot(2448.0, 2048.0);
    RNG rng(0xc0d6);
    std::vector<Point2d> target, image;
    makeView(10, kImageCentre + Point2d(-3 * diagonal, 0), 0, rng, target, image);
    const CenterEstimate est = estimateCenterOfDistortion(target, image, kImageSize);
    EXPECT_LT(est.nullRatio, 1e-6);
    EXPECT_TRUE(est.degenerate);
    EXPECT_EQ(kImageCentre, est.center);
}

TEST(Microdistort_CenterOfDistortion, bad_arguments)
{
    RNG rng(0xc0d7);
    std::vector<Point2d> target, image;
    makeView(10, Point2d(1400, 900), 0, rng, target, image);
    const std::vector<Point2d> t7(target.begin(), target.begin() + 7), i7(image.begin(), image.begin() + 7);
    EXPECT_THROW(estimateCenterOfDistortion(t7, i7, kImageSize), cv::Exception);
    EXPECT_THROW(estimateCenterOfDistortion(target, i7, kImageSize), cv::Exception);
    EXPECT_THROW(estimateCenterOfDistortion(target, image, Size(0, 2048)), cv::Exception);
    const std::vector<Point2d> same(10, Point2d(5, 5));
    EXPECT_THROW(estimateCenterOfDistortion(same, same, kImageSize), cv::Exception);
}

TEST(Microdistort_NearestNodes, order_and_bounds)
{
    const std::vector<Point2d> pts = { Point2d(10, 0), Point2d(1, 1), Point2d(-3, 0), Point2d(0, 3), Point2d(0.5, 0) };
    const std::vector<int> two = nearestNodes(pts, Point2d(0, 0), 2);
    ASSERT_EQ(2u, two.size());
    EXPECT_EQ(4, two[0]);
    EXPECT_EQ(1, two[1]);
    // Nodes 2 and 3 tie at distance 3: ascending index.
    const std::vector<int> all = nearestNodes(pts, Point2d(0, 0), 10);
    const std::vector<int> expected = { 4, 1, 2, 3, 0 };
    EXPECT_EQ(expected, all);
    EXPECT_TRUE(nearestNodes(pts, Point2d(0, 0), 0).empty());
    EXPECT_EQ(0, nearestNodes(pts, Point2d(9, 0.5), 1)[0]);
    EXPECT_THROW(nearestNodes(pts, Point2d(0, 0), -1), cv::Exception);
}

TEST(Microdistort_HomographyFromNodes, exact_on_undistorted_nodes)
{
    RNG rng(0xc0d8);
    std::vector<Point2d> target, image;
    makeView(0, Point2d(1400, 900), 0, rng, target, image);
    const std::vector<int> central = nearestNodes(image, kImageCentre, 25);
    const Matx33d H = homographyFromNodes(target, image, central);
    EXPECT_EQ(1.0, H(2, 2));
    const Matx33d Ht = trueHomography();
    EXPECT_LE(cv::norm(H - Ht, NORM_INF) / cv::norm(Ht, NORM_INF), 1e-10);
    // 25 central nodes predict every node of the image (extrapolation included).
    double worst = 0;
    for (size_t i = 0; i < image.size(); i++)
        worst = std::max(worst, cv::norm(applyHomography(H, target[i]) - image[i]));
    EXPECT_LE(worst, 1e-8);  // px
}

TEST(Microdistort_HomographyFromNodes, least_squares_and_bad_arguments)
{
    // With noisy nodes the DLT is a least-squares fit: with all 525 nodes at sigma = 0.05 px the
    // predicted positions are within a few sigma/sqrt(N/8) of the truth.
    RNG rng(0xc0d9);
    std::vector<Point2d> target, image;
    makeView(0, Point2d(1400, 900), 0.05, rng, target, image);
    std::vector<int> all(image.size());
    for (size_t i = 0; i < all.size(); i++)
        all[i] = (int)i;
    const Matx33d H = homographyFromNodes(target, image, all);
    double worst = 0;
    for (size_t i = 0; i < target.size(); i++)
        worst = std::max(worst, cv::norm(applyHomography(H, target[i]) - applyHomography(trueHomography(), target[i])));
    EXPECT_LE(worst, 0.03);  // px; 8 parameters from 525 nodes: std ~0.05 * sqrt(8 / 525) = 0.006 px

    EXPECT_THROW(homographyFromNodes(target, image, std::vector<int>{ 0, 1, 2 }), cv::Exception);
    EXPECT_THROW(homographyFromNodes(target, image, std::vector<int>{ 0, 1, 2, 525 }), cv::Exception);
    EXPECT_THROW(homographyFromNodes(target, image, std::vector<int>{ 0, 1, -1, 3 }), cv::Exception);
    const std::vector<Point2d> shorter(target.begin(), target.end() - 1);
    EXPECT_THROW(homographyFromNodes(shorter, image, std::vector<int>{ 0, 1, 2, 3 }), cv::Exception);
}

}} // namespace
