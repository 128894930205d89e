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

// The dusty grid's dots sit in rows and columns displaced by up to about a pixel from one to the
// next (0.43 px RMS against 0.20 px of scatter about them): the target's error, which no lens
// makes. Estimated, it leaves the fit's residuals at a third of what they are without, and the fit
// trustworthy; taken as listed, the fit must say it cannot be trusted. The clean grid's rows and
// columns share nothing beyond its noise: no offsets.
TEST(Microdistort_RealDotGrid_Fit, a_target_with_misplaced_rows_and_columns_is_corrected)
{
#ifdef MD_SANITIZED_BUILD
    MD_TEST_SKIP("default fits of 4 400-4 900 dots take minutes under the sanitizers: run in the Release build");
#endif
    for (const char* name : { "03", "05" })
    {
        const std::string path = sharedPath(std::string("dot-grids/dot_pattern_") + name + ".jpg");
        MD_SKIP_WITHOUT(path);
        const Mat image = imread(path, IMREAD_GRAYSCALE);
        ASSERT_FALSE(image.empty());
        Mat points, indices;
        ASSERT_GT(cv::microdistort::findDotGrid(image, points, indices), 1000);
        Mat object, moved;
        indices.reshape(1).convertTo(object, CV_64F);
        Ptr<GenericDistortion> model = GenericDistortion::create();
        model->fit(object, points, image.size());
        const std::string report = model->getFitReport();
        SCOPED_TRACE(std::string("dot_pattern_") + name + "\n" + report);
        EXPECT_TRUE(model->isReliable());
        EXPECT_EQ(std::string::npos, report.find("the nodes of each target row and column are displaced together"));
        model->correctTargetPoints(object, moved);
        const double movedRms = cvtest::norm(moved, object, NORM_L2) / std::sqrt((double)object.rows);
        if (std::string(name) == "05")
        {
            EXPECT_EQ(0, movedRms);
            continue;
        }
        // Target units are pitches of about 45 px: 0.005 of them is about 0.2 px.
        EXPECT_GT(movedRms, 0.005);
        GenericDistortion::Params nominal;
        nominal.estimateTargetOffsets = false;
        Ptr<GenericDistortion> asListed = GenericDistortion::create(nominal);
        asListed->fit(object, points, image.size());
        const std::string listedReport = asListed->getFitReport();
        EXPECT_FALSE(asListed->isReliable()) << listedReport;
        EXPECT_NE(std::string::npos, listedReport.find("the nodes of each target row and column are displaced together"))
            << listedReport;
        EXPECT_LE(model->getRMS(), asListed->getRMS() / 2) << listedReport;
    }
}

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

/** Whether full = T crop + t for one of the 8 lattice symmetries T and one shift t. */
bool sameBoardCoordinates(const std::vector<Vec2i>& crop, const std::vector<Vec2i>& full)
{
    for (int s = 0; s < 8; s++)
    {
        const int a = (s & 1) ? -1 : 1, b = (s & 2) ? -1 : 1;
        const bool swap = (s & 4) != 0;
        const auto apply = [&](const Vec2i& i) { return swap ? Vec2i(a * i[1], b * i[0]) : Vec2i(a * i[0], b * i[1]); };
        const Vec2i t = full[0] - apply(crop[0]);
        bool all = true;
        for (size_t k = 0; k < crop.size() && all; k++)
            all = apply(crop[k]) + t == full[k];
        if (all)
            return true;
    }
    return false;
}

/** Detects the board in the view of `im` with the least pattern size `least` (n corners) and
    checks every corner returned against the whole board's (points, indices): a corner of the board,
    with its board coordinates. */
void checkCutView(const Mat& im, Rect view, Size least, const Mat& points, const Mat& indices, const std::string& where,
                  int& n)
{
    Mat cutPoints, cutIndices;
    n = cv::microdistort::findChessboardGrid(im(view), least, cutPoints, cutIndices);
    std::vector<Vec2i> crop, full;
    for (int i = 0; i < n; i++)
    {
        const Point2d p = cutPoints.at<Point2d>(i) + Point2d(view.x, view.y);
        int nearest = -1;
        for (int j = 0; j < points.rows; j++)
            if (cv::norm(points.at<Point2d>(j) - p) < 0.5)
                nearest = j;
        ASSERT_GE(nearest, 0) << where << ": corner " << p << " is not a corner of the board";
        crop.push_back(cutIndices.at<Vec2i>(i));
        full.push_back(indices.at<Vec2i>(nearest));
    }
    if (n > 0)
    {
        EXPECT_TRUE(sameBoardCoordinates(crop, full)) << where;
    }
}

TEST(Microdistort_RealChessboards, a_board_cut_by_the_view_keeps_its_board_coordinates)
{
    // Views cut through the board at a half, a third and a quarter of it, with several least
    // pattern sizes: whatever is returned must be a corner of the board with its board
    // coordinates (up to one shift and lattice symmetry). On the two boards seen nearly square on,
    // each cut must yield most of the corners left in view by at least one pattern size; the
    // detector finds little of the board turned by 40 degrees (left07) once it is cut.
    for (const char* name : { "left01", "left03", "left07" })
    {
        const bool coverageExpected = std::string(name) != "left07";
        const std::string path = sharedPath(cv::format("opencv-chessboard/%s.jpg", name));
        MD_SKIP_WITHOUT(path);
        const Mat im = imread(path, IMREAD_GRAYSCALE);
        ASSERT_FALSE(im.empty());
        Mat points, indices;
        ASSERT_EQ(54, cv::microdistort::findChessboardGrid(im, Size(9, 6), points, indices, CALIB_CB_ACCURACY)) << name;
        ASSERT_EQ(CV_64FC2, points.type());
        ASSERT_EQ(CV_32SC2, indices.type());
        const Rect box = boundingRect(Mat_<Point2f>(points));
        for (int part : { 2, 3, 4 })
        {
            const Rect view(box.x + box.width / part, 0, im.cols - box.x - box.width / part, im.rows);
            int inView = 0, best = 0;
            for (int j = 0; j < points.rows; j++)
                inView += view.contains(Point(points.at<Point2d>(j))) ? 1 : 0;
            for (Size least : { Size(3, 3), Size(4, 3), Size(5, 4), Size(6, 4) })
            {
                int n = 0;
                ASSERT_NO_FATAL_FAILURE(checkCutView(im, view, least, points, indices,
                                                     cv::format("%s cut at 1/%d, %dx%d", name, part, least.width,
                                                                least.height), n));
                best = std::max(best, n);
            }
            std::cout << cv::format("%s cut at 1/%d of the board: %d corners in view, up to %d found\n", name, part,
                                    inView, best);
            if (coverageExpected)
            {
                EXPECT_GE(best, inView * 2 / 3) << name << " cut at 1/" << part;
            }
        }
    }
    Mat points, indices;
    EXPECT_EQ(0, cv::microdistort::findChessboardGrid(Mat(480, 640, CV_8U, Scalar(128)), Size(9, 6), points, indices));
    EXPECT_EQ(0, points.rows);
    EXPECT_THROW(cv::microdistort::findChessboardGrid(Mat(480, 640, CV_8U), Size(2, 6), points, indices), cv::Exception);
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
        std::vector<Point2d> a, b, target, moved;
        for (const Point3f& p : object[h])
            target.push_back(Point2d(p.x, p.y));
        model->undistortPoints(held, a);
        undistortPoints(held, b, K, D, noArray(), K);
        // Ours predicts the held-out corners from the target as the fit holds it.
        model->correctTargetPoints(target, moved);
        ours += homographyResidual(moved, a);
        opencv += homographyResidual(target, b);
        count += (int)held.size();
    }
    ours = std::sqrt(ours / count);
    opencv = std::sqrt(opencv / count);
    std::cout << cv::format("left*.jpg, leave one view out: ours %.4f px, calibrateCamera (5 coefficients) %.4f px\n",
                            ours, opencv);
    // Measured 0.2390 against 0.2393 px; the margin is for the outlier and model choices of single
    // folds, which flip with small changes of the refinement (one fold: 0.234 or 0.260 px).
    EXPECT_LE(ours, 1.03 * opencv);
}

}} // namespace
