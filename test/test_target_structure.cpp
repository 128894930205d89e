// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "test_precomp.hpp"
#include "../src/target_structure.hpp"

namespace opencv_test { namespace {

using cv::microdistort::detail::TargetStructure;
using cv::microdistort::detail::ViewData;
using cv::microdistort::detail::measureTargetStructure;
using cv::microdistort::detail::TargetOffsets;
using cv::microdistort::detail::estimateTargetOffsets;

/** A cols x rows lattice of pitch 2.5 target units, rotated in the image; residuals of noise sigma
    per coordinate plus, when `offset` > 0, a random 2-D offset of that spread per row and per column.
    trueRms receives the RMS over the nodes of the offsets put in. */
ViewData lattice(int cols, int rows, double sigma, double offset, RNG& rng, std::vector<Vec2d>& residuals,
                 double* trueRms = nullptr)
{
    ViewData v;
    std::vector<Vec2d> rowOff(rows), colOff(cols);
    for (Vec2d& o : rowOff)
        o = Vec2d(rng.gaussian(offset), rng.gaussian(offset));
    for (Vec2d& o : colOff)
        o = Vec2d(rng.gaussian(offset), rng.gaussian(offset));
    double sum = 0;
    for (int j = 0; j < rows; j++)
        for (int i = 0; i < cols; i++)
        {
            v.target.push_back(Point2d(2.5 * i, 2.5 * j));
            v.image.push_back(Point2d(100 + 40 * i - 5 * j, 80 + 5 * i + 40 * j));
            const Vec2d o = rowOff[j] + colOff[i];
            sum += o.dot(o);
            residuals.push_back(o + Vec2d(rng.gaussian(sigma), rng.gaussian(sigma)));
        }
    if (trueRms)
        *trueRms = std::sqrt(sum / (rows * cols));
    return v;
}

TEST(Microdistort_TargetStructure, noise_alone_shares_nothing_with_rows_and_columns)
{
    RNG rng(11);
    std::vector<Vec2d> residuals;
    const std::vector<ViewData> views{ lattice(40, 30, 0.05, 0, rng, residuals) };
    const TargetStructure t = measureTargetStructure(views, residuals, std::vector<uchar>(residuals.size(), 0));
    EXPECT_EQ(30, t.rows);
    EXPECT_EQ(40, t.columns);
    EXPECT_EQ(1200, t.nodes);
    EXPECT_NEAR(0.05 * std::sqrt(2.0), t.scatter, 0.005);
    EXPECT_LT(t.offsetRms, 0.2 * t.scatter);
}

TEST(Microdistort_TargetStructure, offsets_of_rows_and_columns_are_measured)
{
    for (uint64 seed : { 1, 2, 3 })
    {
        RNG rng(seed);
        std::vector<Vec2d> residuals;
        double trueA = 0, trueB = 0;
        std::vector<ViewData> views{ lattice(40, 30, 0.05, 0.1, rng, residuals, &trueA) };
        views.push_back(lattice(25, 20, 0.05, 0.1, rng, residuals, &trueB));   // a second view
        std::vector<uchar> outlier(residuals.size(), 0);
        outlier[7] = 1;
        residuals[7] = Vec2d(30, -20);   // a rejected node does not count
        const TargetStructure t = measureTargetStructure(views, residuals, outlier);
        const double trueRms = std::sqrt((1200 * trueA * trueA + 500 * trueB * trueB) / 1700);
        SCOPED_TRACE(cv::format("seed %d: offsets %.4f px (true %.4f), scatter %.4f", (int)seed, t.offsetRms,
                                trueRms, t.scatter));
        EXPECT_EQ(50, t.rows);
        EXPECT_EQ(65, t.columns);
        EXPECT_EQ(1699, t.nodes);
        EXPECT_NEAR(trueRms, t.offsetRms, 0.1 * trueRms);
        EXPECT_NEAR(0.05 * std::sqrt(2.0), t.scatter, 0.005);
    }
}

TEST(Microdistort_TargetStructure, a_smooth_trend_over_the_rows_is_not_counted)
{
    // The lens's misfit, or a target that is not flat: smooth from row to row and column to column.
    RNG rng(3);
    std::vector<Vec2d> residuals;
    const std::vector<ViewData> views{ lattice(40, 30, 0.05, 0, rng, residuals) };
    for (size_t k = 0; k < residuals.size(); k++)
    {
        const double t = views[0].target[k].y / 72.5 - 0.5, u = views[0].target[k].x / 97.5 - 0.5;
        residuals[k] += Vec2d(0.4 * t * t - 0.3 * u * u * u, 0.2 * t * t * t + 0.5 * u);
    }
    const TargetStructure t = measureTargetStructure(views, residuals, std::vector<uchar>(residuals.size(), 0));
    EXPECT_NEAR(0.05 * std::sqrt(2.0), t.scatter, 0.005);
    EXPECT_LT(t.offsetRms, 0.2 * t.scatter);
}

TEST(Microdistort_TargetStructure, scattered_targets_have_no_rows)
{
    RNG rng(5);
    ViewData v;
    std::vector<Vec2d> residuals;
    for (int i = 0; i < 500; i++)
    {
        v.target.push_back(Point2d(rng.uniform(0.0, 100.0), rng.uniform(0.0, 100.0)));
        v.image.push_back(10 * v.target.back());
        residuals.push_back(Vec2d(1, 1));
    }
    const TargetStructure t = measureTargetStructure({ v }, residuals, std::vector<uchar>(500, 0));
    EXPECT_EQ(0, t.nodes);
    EXPECT_EQ(0, t.offsetRms);
}

TEST(Microdistort_TargetOffsets, estimated_offsets_leave_nothing_shared_by_rows_and_columns)
{
    // Two views of one target: the same misplaced rows and columns in both.
    RNG rng(21);
    std::vector<Vec2d> first, second;
    const ViewData a = lattice(40, 30, 0.05, 0.1, rng, first);
    RNG again(21);
    ViewData b = lattice(40, 30, 0.05, 0.1, again, second);
    for (size_t k = 0; k < second.size(); k++)   // the same offsets, other noise
    {
        b.image[k] = Point2d(1500, 900) - b.image[k];
        second[k] += Vec2d(rng.gaussian(0.05), rng.gaussian(0.05)) - (second[k] - first[k]);
    }
    std::vector<Vec2d> residuals = first;
    residuals.insert(residuals.end(), second.begin(), second.end());
    const std::vector<ViewData> views{ a, b };
    const std::vector<uchar> none(residuals.size(), 0);
    const TargetStructure before = measureTargetStructure(views, residuals, none);
    const TargetOffsets t = estimateTargetOffsets(views, residuals, none, 0.1);
    ASSERT_EQ(30u, t.rowY.size());
    ASSERT_EQ(40u, t.columnX.size());
    std::vector<Vec2d> left = residuals;
    size_t k = 0;
    for (const ViewData& v : views)
        for (const Point2d& p : v.target)
        {
            const Point2d d = t.apply(p) - p;
            left[k++] -= Vec2d(d.x, d.y);
        }
    const TargetStructure after = measureTargetStructure(views, left, none);
    SCOPED_TRACE(cv::format("row and column offsets %.4f -> %.4f, scatter %.4f", before.offsetRms, after.offsetRms,
                            after.scatter));
    EXPECT_GT(before.offsetRms, after.scatter);
    EXPECT_LT(after.offsetRms, 0.2 * after.scatter);
    // A nominal point of no listed row or column stays.
    EXPECT_EQ(Point2d(1.25, 1.25), t.apply(Point2d(1.25, 1.25)));
}

TEST(Microdistort_TargetOffsets, noise_or_a_smooth_field_gives_none)
{
    RNG rng(23);
    std::vector<Vec2d> residuals;
    const std::vector<ViewData> views{ lattice(40, 30, 0.05, 0, rng, residuals) };
    const std::vector<uchar> none(residuals.size(), 0);
    EXPECT_TRUE(estimateTargetOffsets(views, residuals, none, 0.1).empty());
    EXPECT_TRUE(estimateTargetOffsets(views, residuals, none, 0.0).empty());
    // A smooth field over the whole target (the lens's misfit) is no target's error.
    for (size_t k = 0; k < residuals.size(); k++)
    {
        const double t = views[0].target[k].y / 72.5 - 0.5, u = views[0].target[k].x / 97.5 - 0.5;
        residuals[k] += Vec2d(0.4 * t * t - 0.3 * u * u * u, 0.2 * t * t * t + 0.5 * u);
    }
    EXPECT_TRUE(estimateTargetOffsets(views, residuals, none, 0.1).empty());
}

}} // namespace
