// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// Real images from the project's shared data folder beside the repository (never copied into
// it): dot grids that overfill the view, and OpenCV's chessboard samples. Skipped, with a message
// naming the folder, when it is absent; MD_SHARED_DATA overrides its place.

#include "test_precomp.hpp"
#include "opencv2/core/utils/filesystem.hpp"
#include "opencv2/imgcodecs.hpp"

namespace opencv_test { namespace {

using cv::microdistort::GenericDistortion;

/** The path of `file` in the shared data folder (which may not exist). */
std::string sharedPath(const std::string& file)
{
    const char* env = std::getenv("MD_SHARED_DATA");
#ifdef MD_SHARED_DATA_DIR
    const std::string dir = env ? env : MD_SHARED_DATA_DIR;
#else
    const std::string dir = env ? env : "";
#endif
    return cv::utils::fs::join(dir, file);
}

// Skips the test, saying where the image was looked for, when it is not there.
#define MD_SKIP_WITHOUT(path) \
    if (!cv::utils::fs::exists(path)) \
        MD_TEST_SKIP("real image not found: " + (path) + " (the project's shared/data; set MD_SHARED_DATA)")

typedef testing::TestWithParam<std::string> Microdistort_RealDotGrid;

TEST_P(Microdistort_RealDotGrid, dots_are_found_and_indexed_consistently)
{
    const std::string path = sharedPath("dot-grids/dot_pattern_" + GetParam() + ".jpg");
    MD_SKIP_WITHOUT(path);
    const Mat image = imread(path, IMREAD_GRAYSCALE);
    ASSERT_FALSE(image.empty());
    Mat points, indices, candidates, status;
    const int n = cv::microdistort::findDotGrid(image, points, indices, cv::microdistort::DotGridParams(),
                                                candidates, status);
    ASSERT_GT(n, 1000);
    ASSERT_EQ(CV_64FC2, points.type());
    ASSERT_EQ(CV_32SC2, indices.type());
    ASSERT_EQ(n, points.rows);
    ASSERT_EQ(n, indices.rows);
    ASSERT_EQ(candidates.rows, status.rows);
    int indexed = 0, whole = 0;
    for (int i = 0; i < status.rows; i++)
    {
        indexed += status.at<uchar>(i) == cv::microdistort::DOT_INDEXED;
        whole += status.at<uchar>(i) == cv::microdistort::DOT_INDEXED || status.at<uchar>(i) == cv::microdistort::DOT_NOT_INDEXED;
    }
    EXPECT_EQ(n, indexed);
    EXPECT_GE(indexed, 0.98 * whole) << "of the whole dots found, too few were indexed";

    // A wrong index puts a node a whole lattice step off. A small fixed model (one candidate, no
    // outlier rejection, so every node keeps its residual) shows none is.
    std::vector<Point3f> object;
    std::vector<Point2d> image2d;
    for (int i = 0; i < n; i++)
    {
        object.push_back(Point3f((float)indices.at<Point>(i).x, (float)indices.at<Point>(i).y, 0.f));
        image2d.push_back(points.at<Point2d>(i));
    }
    GenericDistortion::Params p;
    p.numControlRadii = 4;
    p.controlLattice = Size(6, 5);
    p.smoothing = 1e-4;
    p.polynomialDegree = 0;
    p.asymmetricKernel = cv::microdistort::RBF_THIN_PLATE;
    p.rejectOutliers = false;
    Ptr<GenericDistortion> model = GenericDistortion::create(p);
    model->fit(object, image2d, image.size());
    Mat residuals;
    model->getNodeResiduals(0, residuals);
    const Matx33d H = Matx33d(model->getHomography(0));
    const double step = std::sqrt(std::abs(H(0, 0) * H(1, 1) - H(0, 1) * H(1, 0)));   // px per lattice step
    double worst = 0;
    for (int i = 0; i < n; i++)
        worst = std::max(worst, cv::norm(residuals.at<Vec2d>(i)));
    EXPECT_LT(worst, 0.25 * step) << "a node a lattice step off: wrongly indexed (step " << step << " px)\n"
                                  << model->getFitReport();
}

INSTANTIATE_TEST_CASE_P(/**/, Microdistort_RealDotGrid, testing::Values("01", "03", "05"));

/** Squared distance of the best homography from `object` to `pts` (px^2 summed). */
double homographyResidual(const std::vector<Point2d>& object, const std::vector<Point2d>& pts)
{
    const Mat H = findHomography(object, pts, 0);
    std::vector<Point2d> p;
    perspectiveTransform(object, p, H);
    double s = 0;
    for (size_t i = 0; i < p.size(); i++)
        s += std::pow(cv::norm(p[i] - pts[i]), 2);
    return s;
}

TEST(Microdistort_RealChessboards, leave_one_view_out_against_calibrateCamera)
{
#ifdef MD_SANITIZED_BUILD
    MD_TEST_SKIP("13 fits of 12 views take many minutes under the sanitizers: run in the Release build");
#endif
    const std::string first = sharedPath("opencv-chessboard/left01.jpg");
    MD_SKIP_WITHOUT(first);
    std::vector<std::vector<Point3f> > object;
    std::vector<std::vector<Point2f> > corners;
    Size size;
    for (int i : { 1, 2, 3, 4, 5, 6, 7, 8, 9, 11, 12, 13, 14 })
    {
        const Mat im = imread(sharedPath(cv::format("opencv-chessboard/left%02d.jpg", i)), IMREAD_GRAYSCALE);
        ASSERT_FALSE(im.empty());
        size = im.size();
        std::vector<Point2f> c;
        ASSERT_TRUE(findChessboardCornersSB(im, Size(9, 6), c, CALIB_CB_ACCURACY)) << "left" << i;
        std::vector<Point3f> o;
        for (int y = 0; y < 6; y++)
            for (int x = 0; x < 9; x++)
                o.push_back(Point3f((float)x, (float)y, 0.f));
        object.push_back(o);
        corners.push_back(c);
    }
    double ours = 0, opencv = 0;
    int count = 0;
    for (size_t h = 0; h < corners.size(); h++)
    {
        std::vector<std::vector<Point3f> > O;
        std::vector<std::vector<Point2f> > I;
        for (size_t v = 0; v < corners.size(); v++)
            if (v != h)
            {
                O.push_back(object[v]);
                I.push_back(corners[v]);
            }
        Ptr<GenericDistortion> model = GenericDistortion::create();
        model->fit(O, I, size);
        EXPECT_TRUE(model->isReliable()) << model->getFitReport();
        Mat K, D;
        std::vector<Mat> rv, tv;
        calibrateCamera(O, I, size, K, D, rv, tv);
        const std::vector<Point2d> held(corners[h].begin(), corners[h].end());
        std::vector<Point2d> a, b, target;
        for (const Point3f& p : object[h])
            target.push_back(Point2d(p.x, p.y));
        model->undistortPoints(held, a);
        undistortPoints(held, b, K, D, noArray(), K);
        ours += homographyResidual(target, a);
        opencv += homographyResidual(target, b);
        count += (int)held.size();
    }
    ours = std::sqrt(ours / count);
    opencv = std::sqrt(opencv / count);
    std::cout << cv::format("left*.jpg, leave one view out: ours %.4f px, calibrateCamera (5 coefficients) %.4f px\n",
                            ours, opencv);
    // Measured 0.2417 against 0.2393 px: the level reached, a little short of calibrateCamera's.
    EXPECT_LE(ours, 1.03 * opencv);
}

}} // namespace
