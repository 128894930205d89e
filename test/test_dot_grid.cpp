// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// findDotGrid on rendered targets that overfill the view: strong barrel, rotation, missing dots
// and dust.

#include "test_precomp.hpp"
#include "support/truths.hpp"

namespace opencv_test { namespace {

struct RenderedGrid
{
    Mat image;
    std::vector<Point2d> centres;   //!< distorted centres of the drawn dots
    std::vector<Point> index;       //!< their lattice indices
    std::vector<uchar> whole;       //!< 1 for a dot inside the image and clear of dust
};

/** A dark-dot lattice (pitch 40 px, radius 8 px) rotated by `angle`, out to maxIdealRadius from the
    image centre, seen through `truth`, with a share of the dots missing and dust (dark blotches and
    a scratch) drawn over it; blurred. */
RenderedGrid renderGrid(const DistortionTruth& truth, Size size, double angle, double missing, double maxIdealRadius,
                        RNG& rng)
{
    const double pitch = 40, radius = 8;
    RenderedGrid g;
    g.image = Mat(size, CV_8U, Scalar(200));
    Mat dust = Mat::zeros(size, CV_8U);
    for (int k = 0; k < 6; k++)
    {
        const Point c(rng.uniform(0, size.width), rng.uniform(0, size.height));
        const Size axes(rng.uniform(15, 30), rng.uniform(6, 12));
        ellipse(dust, c, axes, rng.uniform(0.0, 180.0), 0, 360, Scalar(255), -1);
    }
    line(dust, Point(50, size.height / 3), Point(size.width / 2, size.height / 3 + 40), Scalar(255), 3);
    const Point2d centre(0.5 * (size.width - 1), 0.5 * (size.height - 1));
    const double c = std::cos(angle), s = std::sin(angle);
    const int n = cvCeil(std::hypot(size.width, size.height) / pitch);
    Mat dustZone;
    dilate(dust, dustZone, getStructuringElement(MORPH_ELLIPSE, Size(2 * (int)radius + 7, 2 * (int)radius + 7)));
    for (int j = -n; j <= n; j++)
        for (int i = -n; i <= n; i++)
        {
            if (rng.uniform(0.0, 1.0) < missing)
                continue;
            const Point2d u = centre + pitch * Point2d(c * i - s * j, s * i + c * j);
            if (cv::norm(u - centre) > maxIdealRadius)   // a polynomial barrel folds back further out
                continue;
            const Point2d d = truth.distort(u);
            if (d.x < -radius || d.y < -radius || d.x > size.width + radius || d.y > size.height + radius)
                continue;
            circle(g.image, Point(cvRound(d.x * 16), cvRound(d.y * 16)), (int)(radius * 16), Scalar(40), -1, LINE_AA, 4);
            const bool inside = d.x > radius + 3 && d.y > radius + 3 && d.x < size.width - radius - 4 &&
                                d.y < size.height - radius - 4;
            g.centres.push_back(d);
            g.index.push_back(Point(i, j));
            g.whole.push_back(inside && !dustZone.at<uchar>(cvRound(d.y), cvRound(d.x)));
        }
    g.image.setTo(Scalar(60), dust);
    GaussianBlur(g.image, g.image, Size(), 1.2);
    return g;
}

/** Of the 8 symmetries of the square lattice, the most index differences (found relative to the
    first found, true relative to its true match) that one of them maps onto the true ones. */
int consistentIndices(const std::vector<Point>& found, const std::vector<Point>& truth)
{
    int best = 0;
    for (int t = 0; t < 8; t++)
    {
        int agree = 0;
        for (size_t k = 0; k < found.size(); k++)
        {
            Point d = found[k] - found[0];
            if (t & 1)
                d = Point(d.y, d.x);
            if (t & 2)
                d.x = -d.x;
            if (t & 4)
                d.y = -d.y;
            agree += d == truth[k] - truth[0];
        }
        best = std::max(best, agree);
    }
    return best;
}

typedef testing::TestWithParam<double> Microdistort_DotGrid;

TEST_P(Microdistort_DotGrid, strong_barrel_rotation_missing_dots_and_dust)
{
    const Size size(1600, 1200);
    // 25 % barrel at the corners: OpenCV's k1 at f = the half-diagonal s, for which the corner
    // radius s has the ideal radius 1.25 s.
    const double s = 0.5 * std::hypot(size.width, size.height), x = 1.25;
    const Ptr<DistortionTruth> truth =
        makeOpenCVModelTruth("barrel", Point2d(0.5 * (size.width - 1) + 9, 0.5 * (size.height - 1) - 6), s,
                             { (1 / x - 1) / (x * x) });
    RNG rng(0xd07 + cvRound(GetParam()));
    const RenderedGrid g = renderGrid(*truth, size, GetParam() * CV_PI / 180, 0.1, 1.3 * s, rng);

    Mat points, indices;
    const int n = cv::microdistort::findDotGrid(g.image, points, indices);
    ASSERT_GT(n, 0);
    std::vector<Point> found, matched;
    std::vector<uchar> hit(g.centres.size(), 0);
    double worst = 0;
    for (int k = 0; k < n; k++)
    {
        const Point2d p = points.at<Point2d>(k);
        size_t best = 0;
        for (size_t m = 1; m < g.centres.size(); m++)
            if (cv::norm(g.centres[m] - p) < cv::norm(g.centres[best] - p))
                best = m;
        worst = std::max(worst, cv::norm(g.centres[best] - p));
        hit[best] = 1;
        found.push_back(indices.at<Point>(k));
        matched.push_back(g.index[best]);
    }
    EXPECT_LT(worst, 0.5) << "an indexed dot is not at a drawn dot";
    EXPECT_EQ(n, consistentIndices(found, matched)) << "wrongly indexed dots";
    int whole = 0, wholeFound = 0;
    for (size_t m = 0; m < g.centres.size(); m++)
    {
        whole += g.whole[m];
        wholeFound += g.whole[m] && hit[m];
    }
    EXPECT_GE(wholeFound, 0.98 * whole) << "whole dots not indexed";
}

INSTANTIATE_TEST_CASE_P(/**/, Microdistort_DotGrid, testing::Values(0.0, 20.0, 45.0));

TEST(Microdistort_DotGridInput, bad_input_throws_and_a_blank_image_has_no_grid)
{
    Mat points, indices;
    EXPECT_THROW(cv::microdistort::findDotGrid(Mat(), points, indices), cv::Exception);
    EXPECT_THROW(cv::microdistort::findDotGrid(Mat(100, 100, CV_8UC3, Scalar::all(128)), points, indices),
                 cv::Exception);
    cv::microdistort::DotGridParams p;
    p.polarity = 7;
    EXPECT_THROW(cv::microdistort::findDotGrid(Mat(100, 100, CV_8U, Scalar(128)), points, indices, p), cv::Exception);
    EXPECT_EQ(0, cv::microdistort::findDotGrid(Mat(200, 300, CV_8U, Scalar(128)), points, indices));
    EXPECT_EQ(0, points.rows);
}

}} // namespace
