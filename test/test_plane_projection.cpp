// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// getPlaneProjection(): corrected points of a tilted target, expressed in the output frame, are
// its target coordinates scaled (no perspective, no rotation left), and the maps under it agree.

#include "test_precomp.hpp"
#include "support/truths.hpp"

namespace opencv_test { namespace {

using cv::microdistort::GenericDistortion;

//! RMS distance of points q from s a + t, t fitted (the mean offset).
double rmsFromScaledTarget(const std::vector<Point2d>& q, const std::vector<Point2d>& a, double s)
{
    Point2d t(0, 0);
    for (size_t i = 0; i < q.size(); i++)
        t += q[i] - s * a[i];
    t *= 1.0 / q.size();
    double sum = 0;
    for (size_t i = 0; i < q.size(); i++)
    {
        const Point2d e = q[i] - s * a[i] - t;
        sum += e.dot(e);
    }
    return std::sqrt(sum / q.size());
}

TEST(Microdistort_PlaneProjection, corrected_points_are_the_target_scaled_without_perspective)
{
    const Size size(1224, 1024);
    const Ptr<DistortionTruth> truth = makeTruth(TRUTH_BROWN_CONRADY, size);
    RNG rng(17);
    // A target tilted and rotated: a perspective row of 2e-5 /px changes the local pitch by ~2 %.
    const SyntheticView view = makeGridView(*truth, size, 50, 0.02, rng, 8, 0.2, 2e-5);
    Ptr<GenericDistortion> model = GenericDistortion::create();
    model->fit(view.objectPoints, view.imagePoints, size);
    ASSERT_TRUE(model->isReliable()) << model->getFitReport();

    const double s = 2.0;   // output px per target unit
    const Mat P = model->getPlaneProjection(0, s);
    ASSERT_EQ(P.type(), CV_64F);
    std::vector<Point2d> ideal, projected;
    model->undistortPoints(view.imagePoints, ideal);
    perspectiveTransform(ideal, projected, P);
    std::vector<Point2d> target;
    for (const Point3f& a : view.objectPoints)
        target.push_back(Point2d(a.x, a.y));
    // Left: the node noise (0.02 px) scaled by s / (50 px / 50 units) = 2. The ideal frame keeps
    // the target's perspective and rotation: tens of px from any scaled copy of the target.
    EXPECT_LE(rmsFromScaledTarget(projected, target, s), 0.1);
    EXPECT_GE(rmsFromScaledTarget(ideal, target, 1.0), 10.0);

    // The default scale keeps the corrected image's pixel size at the centre: about 1 px per unit
    // here (50 px per 50 units, changed by the perspective by ~1 % across the image).
    const Mat P1 = model->getPlaneProjection(0);
    const Mat S1 = P1 * model->getHomography(0);
    const double s1 = S1.at<double>(0, 0) / S1.at<double>(2, 2);
    EXPECT_NEAR(s1, 1.0, 0.01);
    std::vector<Point2d> projected1;
    perspectiveTransform(ideal, projected1, P1);
    EXPECT_LE(rmsFromScaledTarget(projected1, target, s1), 0.05);
    // The target point seen at the image centre lands at the output centre.
    const Point2d centre((size.width - 1) * 0.5, (size.height - 1) * 0.5);
    std::vector<Point2d> c(1, centre), cq;
    perspectiveTransform(c, cq, P1);
    EXPECT_LE(cv::norm(cq[0] - centre), 1e-9);

    // The maps under P: each output pixel's source, undistorted and projected, is that pixel.
    Mat map;
    model->initUndistortRectifyMap(size, CV_32FC2, map, noArray(), P);
    std::vector<Point2d> sources, back;
    std::vector<Point> pixels;
    for (int y = 100; y < size.height; y += 200)
        for (int x = 100; x < size.width; x += 200)
        {
            pixels.push_back(Point(x, y));
            const Vec2f m = map.at<Vec2f>(y, x);
            sources.push_back(Point2d(m[0], m[1]));
        }
    model->undistortPoints(sources, back);
    perspectiveTransform(back, back, P);
    for (size_t i = 0; i < pixels.size(); i++)
        EXPECT_LE(cv::norm(back[i] - Point2d(pixels[i])), 1e-3) << pixels[i];

    EXPECT_THROW(model->getPlaneProjection(1), cv::Exception);
    EXPECT_THROW(GenericDistortion::create()->getPlaneProjection(0), cv::Exception);
}

}} // namespace opencv_test
