// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// Outlier scan: residuals that depart from their neighbours', against smooth misfit and noise.

#include "test_precomp.hpp"
#include "../src/outlier_rejection.hpp"

namespace opencv_test { namespace {

using cv::microdistort::detail::OutlierScan;
using cv::microdistort::detail::scanOutliers;

/** A 40 x 30 grid of nodes (pitch 50 px) with residuals: a smooth field of 1 px (what a model too
    stiff for the distortion leaves) plus noise of sigma per coordinate. */
struct Nodes
{
    std::vector<Point2d> pos;
    std::vector<Vec2d> res;
};

Nodes makeNodes(double sigma, uint64 seed)
{
    RNG rng(seed);
    Nodes nodes;
    std::vector<Point2d>& pos = nodes.pos;
    std::vector<Vec2d>& res = nodes.res;
    for (int y = 0; y < 30; y++)
        for (int x = 0; x < 40; x++)
        {
            const Point2d p(25 + 50 * x + rng.uniform(-2.0, 2.0), 25 + 50 * y + rng.uniform(-2.0, 2.0));
            pos.push_back(p);
            res.push_back(Vec2d(std::sin(p.x / 400) + rng.gaussian(sigma), std::cos(p.y / 300) + rng.gaussian(sigma)));
        }
    return nodes;
}

TEST(Microdistort_OutlierRejection, smooth_misfit_is_not_an_outlier)
{
    Nodes nodes = makeNodes(0.05, 0x0a1);
    std::vector<Point2d>& pos = nodes.pos;
    std::vector<Vec2d>& res = nodes.res;
    const OutlierScan scan = scanOutliers(pos, res, std::vector<uchar>());
    EXPECT_EQ(0, countNonZero(scan.outlier));
    EXPECT_NEAR(0.05, scan.sigma, 0.01);   // the noise, not the 1 px field
}

TEST(Microdistort_OutlierRejection, departures_beyond_five_sigma_are_outliers)
{
    Nodes nodes = makeNodes(0.05, 0x0a2);
    std::vector<Point2d>& pos = nodes.pos;
    std::vector<Vec2d>& res = nodes.res;
    const int spikes[] = { 0, 39, 600, 601, 1199 };   // corners, and two neighbours
    for (int i : spikes)
        res[i] += Vec2d(0.6, -0.5);   // 0.78 px, 14 sigma
    const OutlierScan scan = scanOutliers(pos, res, std::vector<uchar>());
    for (int i : spikes)
        EXPECT_TRUE(scan.outlier[i]) << "node " << i;
    EXPECT_EQ(5, countNonZero(scan.outlier));
    EXPECT_NEAR(0.05, scan.sigma, 0.01);
}

TEST(Microdistort_OutlierRejection, an_outlier_stays_one_until_below_four_sigma)
{
    Nodes nodes = makeNodes(0.05, 0x0a3);
    std::vector<Point2d>& pos = nodes.pos;
    std::vector<Vec2d>& res = nodes.res;
    const OutlierScan clean = scanOutliers(pos, res, std::vector<uchar>());
    // Node 300 departs by 4.5 departure scales: not new, but a known outlier stays one.
    const double scale = clean.rejectAbove / 5;
    const Vec2d before = res[300];
    res[300] = Vec2d(std::sin(pos[300].x / 400) + 4.5 * scale, std::cos(pos[300].y / 300));
    std::vector<uchar> previous(pos.size(), 0);
    EXPECT_FALSE(scanOutliers(pos, res, previous).outlier[300]);
    previous[300] = 1;
    EXPECT_TRUE(scanOutliers(pos, res, previous).outlier[300]);
    res[300] = before;
    EXPECT_FALSE(scanOutliers(pos, res, previous).outlier[300]);
}

TEST(Microdistort_OutlierRejection, noise_free_nodes_keep_a_floor)
{
    Nodes nodes = makeNodes(0.0, 0x0a4);
    std::vector<Point2d>& pos = nodes.pos;
    std::vector<Vec2d>& res = nodes.res;
    res[500] += Vec2d(0.005, 0);   // far beyond the (zero) noise, but immaterial
    res[700] += Vec2d(0.05, 0);
    const OutlierScan scan = scanOutliers(pos, res, std::vector<uchar>());
    EXPECT_FALSE(scan.outlier[500]);
    EXPECT_TRUE(scan.outlier[700]);
    EXPECT_EQ(1, countNonZero(scan.outlier));
}

}} // namespace
