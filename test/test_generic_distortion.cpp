// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// The public API: accepted inputs, shapes of outputs, exact inverses, accessors, bad arguments.

#include "test_precomp.hpp"
#include "support/truths.hpp"

#include <set>
#include <sstream>

namespace opencv_test { namespace {

using cv::microdistort::GenericDistortion;

// Small, fixed-knob model so that these API tests stay fast; the lattice and the tail are in,
// so every term of the forward model and its Jacobian is exercised.
GenericDistortion::Params fixedParams()
{
    GenericDistortion::Params p;
    p.numControlRadii = 4;
    p.controlLattice = Size(5, 4);
    p.smoothing = 1e-4;
    return p;
}

struct Fixture
{
    Size size = defaultTruthImageSize();
    SyntheticView view;
    Ptr<GenericDistortion> model;

    explicit Fixture(TruthKind kind = TRUTH_RADIAL_BUMPS, double sigma = 0.05,
                     const GenericDistortion::Params& params = fixedParams())
    {
        RNG rng(0xa11);
        view = makeGridView(*makeTruth(kind, size), size, 100, sigma, rng);
        model = GenericDistortion::create(params);
        model->fit(view.objectPoints, view.imagePoints, size);
    }
};

Fixture& sharedFit()
{
    static Fixture f;
    return f;
}

/** A fit with a polynomial field of degree 6 in place of the lattice, on waves. */
Fixture& sharedPolynomialFit()
{
    static Fixture f(TRUTH_RADIAL_WAVES, 0.02, [] {
        GenericDistortion::Params p = fixedParams();
        p.controlLattice = Size();
        p.polynomialDegree = 6;
        return p;
    }());
    return f;
}

// Pixel grid over the whole image, borders included.
std::vector<Point2d> imageGrid(Size size, double step)
{
    std::vector<Point2d> pts;
    for (double y = 0; y <= size.height - 1; y += step)
        for (double x = 0; x <= size.width - 1; x += step)
            pts.push_back(Point2d(x, y));
    return pts;
}

double maxDistance(const std::vector<Point2d>& a, const std::vector<Point2d>& b)
{
    CV_Assert(a.size() == b.size());
    double m = 0;
    for (size_t i = 0; i < a.size(); i++)
        m = std::max(m, cv::norm(a[i] - b[i]));
    return m;
}

TEST(Microdistort_GenericDistortion, empty_before_fit_and_after_clear)
{
    Ptr<GenericDistortion> m = GenericDistortion::create();
    EXPECT_TRUE(m->empty());
    std::vector<Point2f> pts(3, Point2f(10, 10)), out;
    EXPECT_THROW(m->undistortPoints(pts, out), cv::Exception);
    EXPECT_THROW(m->distortPoints(pts, out), cv::Exception);
    Mat m1, m2;
    EXPECT_THROW(m->initUndistortRectifyMap(Size(64, 48), CV_32FC1, m1, m2), cv::Exception);
    EXPECT_THROW(m->getCenter(), cv::Exception);

    Fixture f(TRUTH_RADIAL);
    EXPECT_FALSE(f.model->empty());
    f.model->clear();
    EXPECT_TRUE(f.model->empty());
    EXPECT_EQ(4, f.model->getParams().numControlRadii);   // clear() keeps the parameters
}

TEST(Microdistort_GenericDistortion, accessors_describe_the_fit)
{
    Fixture& f = sharedFit();
    EXPECT_EQ(f.size, f.model->getImageSize());
    EXPECT_EQ(1, f.model->getNumViews());
    EXPECT_EQ(4, f.model->getNumControlRadii());
    EXPECT_EQ(Size(5, 4), f.model->getControlLattice());
    EXPECT_DOUBLE_EQ(1e-4, f.model->getSmoothing());
    Mat H = f.model->getHomography(0);
    ASSERT_EQ(3, H.rows);
    EXPECT_NEAR(1.0, H.at<double>(2, 2), 1e-12);
    EXPECT_THROW(f.model->getHomography(1), cv::Exception);

    Mat res;
    f.model->getNodeResiduals(0, res);
    ASSERT_EQ((int)f.view.imagePoints.size(), res.rows);
    ASSERT_EQ(CV_64FC2, res.type());
    // RMS of the residual vectors is what fit() returned.
    EXPECT_NEAR(f.model->getRMS(), cvtest::norm(res, NORM_L2) / std::sqrt((double)res.rows), 1e-9);
    EXPECT_FALSE(f.model->getFitReport().empty());
}

TEST(Microdistort_GenericDistortion, radial_profile_is_the_radial_part_of_the_model)
{
    // Without the asymmetric part the model is u + n delta(|u - c|): the profile must reproduce
    // distortPoints along any ray from the centre.
    GenericDistortion::Params p = fixedParams();
    p.useAsymmetric = false;
    p.polynomialDegree = 0;
    Fixture f(TRUTH_DIVISION, 0.05, p);
    const Point2d c = f.model->getCenter();
    std::vector<double> rho;
    std::vector<Point2d> u;
    for (int a = 0; a < 8; a++)
        for (double r = 0; r <= 1500; r += 50)
        {
            rho.push_back(r);
            u.push_back(c + r * Point2d(std::cos(a * CV_PI / 4 + 0.3), std::sin(a * CV_PI / 4 + 0.3)));
        }
    std::vector<Point2d> d;
    f.model->distortPoints(u, d);
    Mat delta;
    f.model->computeRadialProfile(rho, delta);
    ASSERT_EQ(CV_64F, delta.type());
    ASSERT_EQ(rho.size(), delta.total());
    double largest = 0;
    for (size_t i = 0; i < u.size(); i++)
    {
        const Point2d n = rho[i] > 0 ? (u[i] - c) * (1.0 / rho[i]) : Point2d(0, 0);
        EXPECT_LE(cv::norm(d[i] - u[i] - delta.at<double>((int)i) * n), 1e-9) << "rho " << rho[i];
        largest = std::max(largest, std::abs(delta.at<double>((int)i)));
    }
    EXPECT_GT(largest, 1.0);   // the division truth is a real barrel: the profile is not zero

    GenericDistortion::Params none = fixedParams();
    none.numControlRadii = -1;
    Fixture g(TRUTH_DIVISION, 0.05, none);
    g.model->computeRadialProfile(rho, delta);
    EXPECT_EQ(0.0, cvtest::norm(delta, NORM_INF));
    EXPECT_THROW(GenericDistortion::create()->computeRadialProfile(rho, delta), cv::Exception);
}

TEST(Microdistort_GenericDistortion, fit_accepts_calibrateCamera_layouts)
{
    Fixture& f = sharedFit();
    const std::vector<Point3f>& obj3 = f.view.objectPoints;
    std::vector<Point2f> obj2, img2f;
    for (const Point3f& p : obj3)
        obj2.push_back(Point2f(p.x, p.y));
    for (const Point2d& p : f.view.imagePoints)
        img2f.push_back(Point2f((float)p.x, (float)p.y));
    const int n = (int)obj3.size();

    Ptr<GenericDistortion> ref = GenericDistortion::create(fixedParams());
    const double rmsRef = ref->fit(obj3, img2f, f.size);

    Mat obj64;
    Mat(obj3).reshape(1, n).convertTo(obj64, CV_64F);                     // N x 3, CV_64F
    Mat img64;
    Mat(img2f).reshape(1, n).convertTo(img64, CV_64F);                    // N x 2, CV_64F
    const Mat obj2row = Mat(obj2).reshape(2, 1);                          // 1 x N, CV_32FC2
    const std::vector<std::vector<Point3f> > objViews(1, obj3);
    const std::vector<std::vector<Point2f> > imgViews(1, img2f);

    struct { const char* what; double rms; } cases[] = {
        { "vector<Point2f> target", GenericDistortion::create(fixedParams())->fit(obj2, img2f, f.size) },
        { "N x 3 / N x 2 CV_64F Mat", GenericDistortion::create(fixedParams())->fit(obj64, img64, f.size) },
        { "1 x N 2-channel target", GenericDistortion::create(fixedParams())->fit(obj2row, img2f, f.size) },
        { "one view as a list", GenericDistortion::create(fixedParams())->fit(objViews, imgViews, f.size) },
    };
    for (const auto& c : cases)
        EXPECT_NEAR(rmsRef, c.rms, 1e-9) << c.what;   // the same numbers in, the same fit out
}

TEST(Microdistort_GenericDistortion, fit_rejects_bad_input)
{
    Fixture& f = sharedFit();
    const std::vector<Point3f>& obj = f.view.objectPoints;
    const std::vector<Point2d>& img = f.view.imagePoints;
    Ptr<GenericDistortion> m = GenericDistortion::create();

    EXPECT_THROW(m->fit(std::vector<Point3f>(), std::vector<Point2f>(), f.size), cv::Exception);
    EXPECT_THROW(m->fit(obj, std::vector<Point2d>(img.begin(), img.end() - 1), f.size), cv::Exception);
    EXPECT_THROW(m->fit(std::vector<Point3f>(obj.begin(), obj.begin() + 8),
                        std::vector<Point2d>(img.begin(), img.begin() + 8), f.size), cv::Exception);
    EXPECT_THROW(m->fit(obj, img, Size(0, 100)), cv::Exception);
    EXPECT_THROW(m->fit(obj, img, Size(4194113, 4194177)), cv::Exception);   // lattice sizes beyond int
    EXPECT_THROW(m->fit(obj, img, Size(f.size.width, 32769)), cv::Exception);
    std::vector<Point3f> tilted = obj;
    tilted[3].z = 1.0f;
    EXPECT_THROW(m->fit(tilted, img, f.size), cv::Exception);   // not a planar z = 0 target
    Mat ints(Mat(img).size(), CV_32SC2, Scalar::all(1));
    EXPECT_THROW(m->fit(obj, ints, f.size), cv::Exception);
    std::vector<Point2d> nan = img;
    nan[0].x = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(m->fit(obj, nan, f.size), cv::Exception);
    const std::vector<std::vector<Point3f> > two(2, obj);
    EXPECT_THROW(m->fit(two, img, f.size), cv::Exception);    // a list of views with a single view
    // Width and height swapped: the nodes reach beyond the right border of the image it describes.
    ASSERT_GT(f.size.width, f.size.height);
    EXPECT_THROW(m->fit(obj, img, Size(f.size.height, f.size.width)), cv::Exception);
    EXPECT_TRUE(m->empty());
}

/** The lines of a fit report that name a candidate (scored or skipped), each of which must appear
    once; their number. */
int expectCandidatesListedOnce(const std::string& report)
{
    std::istringstream lines(report);
    std::set<std::string> seen;
    int listed = 0;
    for (std::string line; std::getline(lines, line);)
        if (line.find("cv error") != std::string::npos || line.find("skipped") != std::string::npos)
        {
            listed++;
            EXPECT_TRUE(seen.insert(line).second) << "listed twice: " << line;
        }
    return listed;
}

/** The automatic fit of `kind` at 1280 x 1024 on a 64 px grid (sigma 0.02 px). */
Ptr<GenericDistortion> fitOnCoarseGrid(TruthKind kind)
{
    const Size size(1280, 1024);
    RNG rng(7);
    const SyntheticView view = makeGridView(*makeTruth(kind, size), size, 64, 0.02, rng);
    Ptr<GenericDistortion> m = GenericDistortion::create();
    m->fit(view.objectPoints, view.imagePoints, size);
    return m;
}

TEST(Microdistort_GenericDistortion, report_lists_each_scored_candidate_once)
{
    // A strong barrel: the selection takes 2 radii and screens the counts around them, where
    // "none" is both the list's front and the count below.
    const Ptr<GenericDistortion> m = fitOnCoarseGrid(TRUTH_STRONG_BARREL);
    const std::string report = m->getFitReport();
    ASSERT_EQ(2, m->getNumControlRadii()) << report;
    EXPECT_GT(expectCandidatesListedOnce(report), 10) << report;
}

TEST(Microdistort_GenericDistortion, report_lists_a_skipped_lattice_once)
{
    // Bumps: the finest lattice has too few nodes, at the lattice stage and when the sizes are
    // screened again at the refined parameters.
    const std::string report = fitOnCoarseGrid(TRUTH_RADIAL_BUMPS)->getFitReport();
    ASSERT_NE(std::string::npos, report.find("skipped (too few nodes)")) << report;
    expectCandidatesListedOnce(report);
}

TEST(Microdistort_GenericDistortion, report_flags_a_misdetected_node)
{
    Fixture& f = sharedFit();
    const std::string warning = "residual over 6 sigma";
    EXPECT_EQ(std::string::npos, f.model->getFitReport().find(warning)) << f.model->getFitReport();
    EXPECT_EQ(std::string::npos, f.model->getFitReport().find("Outliers:")) << f.model->getFitReport();
    // One node 1.3 px off (26 sigma), as a detector's mismatch would put it: rejected and named.
    std::vector<Point2d> img = f.view.imagePoints;
    img[100] += Point2d(1.0, -0.8);
    Ptr<GenericDistortion> m = GenericDistortion::create(fixedParams());
    m->fit(f.view.objectPoints, img, f.size);
    std::string report = m->getFitReport();
    EXPECT_NE(std::string::npos, report.find(cv::format("Outliers: 1 of %d nodes rejected", (int)img.size()))) << report;
    EXPECT_NE(std::string::npos, report.find(": view 0 node 100 (")) << report;
    EXPECT_EQ(std::string::npos, report.find(warning)) << report;
    Mat mask;
    m->getInlierMask(0, mask);
    EXPECT_EQ(0, mask.at<uchar>(100));
    EXPECT_EQ(mask.rows - 1, countNonZero(mask));
    Mat residuals;
    m->getNodeResiduals(0, residuals);
    EXPECT_GT(cv::norm(residuals.at<Vec2d>(100)), 1.0);   // the rejected node's residual, under the model

    // Without the rejection the node is fitted, and the report warns about it.
    GenericDistortion::Params p = fixedParams();
    p.rejectOutliers = false;
    m = GenericDistortion::create(p);
    m->fit(f.view.objectPoints, img, f.size);
    report = m->getFitReport();
    EXPECT_NE(std::string::npos, report.find("warning: 1 node(s) with a " + warning)) << report;
    EXPECT_NE(std::string::npos, report.find("at view 0, node 100:")) << report;
    m->getInlierMask(0, mask);
    EXPECT_EQ(mask.rows, countNonZero(mask));
}

TEST(Microdistort_GenericDistortion, report_says_when_the_nodes_do_not_determine_every_weight)
{
    // 8 radii up to the farthest corner, nodes only within a fifth of the image about its centre:
    // the outer radii's columns vanish over the nodes.
    Fixture& f = sharedFit();
    std::vector<Point3f> obj;
    std::vector<Point2d> img;
    const Point2d centre(0.5 * f.size.width, 0.5 * f.size.height);
    for (size_t i = 0; i < f.view.imagePoints.size(); i++)
        if (cv::norm(f.view.imagePoints[i] - centre) < 0.2 * f.size.width)
        {
            obj.push_back(f.view.objectPoints[i]);
            img.push_back(f.view.imagePoints[i]);
        }
    GenericDistortion::Params p;
    p.numControlRadii = 8;
    p.useAsymmetric = false;
    Ptr<GenericDistortion> m = GenericDistortion::create(p);
    m->fit(obj, img, f.size);
    const std::string report = m->getFitReport();
    EXPECT_NE(std::string::npos, report.find("warning: linear system rank-deficient (rank ")) << report;
    EXPECT_NE(std::string::npos, report.find(" of 8): the nodes do not determine every weight")) << report;
}

TEST(Microdistort_GenericDistortion, a_configuration_with_more_weights_than_nodes_is_refused)
{
    Fixture& f = sharedFit();
    const std::vector<Point3f> obj(f.view.objectPoints.begin(), f.view.objectPoints.begin() + 100);
    const std::vector<Point2d> img(f.view.imagePoints.begin(), f.view.imagePoints.begin() + 100);
    GenericDistortion::Params p;
    p.numControlRadii = 200;   // 200 residuals
    Ptr<GenericDistortion> m = GenericDistortion::create(p);
    try
    {
        m->fit(obj, img, f.size);
        ADD_FAILURE() << "no exception";
    }
    catch (const cv::Exception& e)
    {
        EXPECT_NE(std::string::npos, e.err.find("too few nodes for any candidate model")) << e.err;
        EXPECT_NE(std::string::npos, e.err.find("100 nodes")) << e.err;
        EXPECT_NE(std::string::npos, e.err.find("numControlRadii = 200")) << e.err;
    }
    EXPECT_TRUE(m->empty());
}

TEST(Microdistort_GenericDistortion, fit_takes_nodes_within_a_pixel_of_the_border)
{
    Fixture& f = sharedFit();
    GenericDistortion::Params p;   // the homography alone: the check, not the model, is tested
    p.numControlRadii = -1;
    p.useAsymmetric = false;
    Ptr<GenericDistortion> m = GenericDistortion::create(p);
    std::vector<Point2d> img = f.view.imagePoints;
    img[0] = Point2d(-1.4, 3);                                   // px: the border pixel's edge is at -0.5
    img[1] = Point2d(f.size.width + 0.4, f.size.height + 0.4);
    EXPECT_NO_THROW(m->fit(f.view.objectPoints, img, f.size));
    img[0].x = -1.6;
    EXPECT_THROW(m->fit(f.view.objectPoints, img, f.size), cv::Exception);
}

TEST(Microdistort_GenericDistortion, params_are_validated)
{
    GenericDistortion::Params p;
    p.radialKernel = 42;
    EXPECT_THROW(GenericDistortion::create(p), cv::Exception);
    p = GenericDistortion::Params();
    p.controlLattice = Size(1, 5);
    EXPECT_THROW(GenericDistortion::create(p), cv::Exception);
    p = GenericDistortion::Params();
    p.cvFolds = 1;
    EXPECT_THROW(GenericDistortion::create(p), cv::Exception);
    p = GenericDistortion::Params();
    p.numCentralNodes = 3;
    EXPECT_THROW(GenericDistortion::create(p), cv::Exception);
    for (int degree : { -2, 1, 11 })
    {
        p = GenericDistortion::Params();
        p.polynomialDegree = degree;
        EXPECT_THROW(GenericDistortion::create(p), cv::Exception) << degree;
    }
    p = GenericDistortion::Params();
    p.polynomialDegree = 5;
    EXPECT_NO_THROW(GenericDistortion::create(p));
    p.controlLattice = Size(4, 3);   // a fixed field replaces the lattice
    EXPECT_THROW(GenericDistortion::create(p), cv::Exception);
    p = GenericDistortion::Params();
    p.polynomialDegree = 5;
    p.useAsymmetric = false;
    EXPECT_THROW(GenericDistortion::create(p), cv::Exception);
}

TEST(Microdistort_GenericDistortion, points_keep_shape_and_depth)
{
    Fixture& f = sharedFit();
    const std::vector<Point2f> vf(5, Point2f(100.5f, 200.25f));
    std::vector<Point2f> outf;
    f.model->undistortPoints(vf, outf);
    EXPECT_EQ(vf.size(), outf.size());

    const std::vector<Point2d> vd(5, Point2d(1000.5, 700.25));
    std::vector<Point2d> outd;
    f.model->distortPoints(vd, outd);
    EXPECT_EQ(vd.size(), outd.size());

    const Mat row(1, 7, CV_64FC2, Scalar(300, 400));
    Mat outRow;
    f.model->undistortPoints(row, outRow);
    EXPECT_EQ(row.size(), outRow.size());
    EXPECT_EQ(row.type(), outRow.type());

    const Mat cols(7, 2, CV_32F, Scalar(500));
    Mat outCols;
    f.model->distortPoints(cols, outCols);
    EXPECT_EQ(cols.size(), outCols.size());
    EXPECT_EQ(cols.type(), outCols.type());

    // Float and double inputs give the same answer (to float precision).
    Mat colsD, outColsD;
    cols.convertTo(colsD, CV_64F);
    f.model->distortPoints(colsD, outColsD);
    Mat outColsF;
    outCols.convertTo(outColsF, CV_64F);
    EXPECT_LE(cvtest::norm(outColsD, outColsF, NORM_INF), 1e-3);

    EXPECT_THROW(f.model->undistortPoints(Mat(5, 3, CV_32F, Scalar(1)), outCols), cv::Exception);
    EXPECT_THROW(f.model->undistortPoints(Mat(5, 1, CV_32SC2, Scalar(1)), outCols), cv::Exception);
}

TEST(Microdistort_GenericDistortion, points_in_place_and_into_other_memory)
{
    // Results are written straight into dst in the depth of src, block by block; in place (dst is
    // src), into a preallocated dst of another shape, into a non-continuous dst, with a status of
    // the wrong type and from a non-continuous src they must come out as into a fresh array.
    Fixture& f = sharedFit();
    const auto xAt = [](const Mat& m, int r, int c) {
        return m.depth() == CV_64F ? m.at<Vec2d>(r, c)[0] : (double)m.at<Vec2f>(r, c)[0];
    };
    for (int depth : { CV_64F, CV_32F })
    {
        SCOPED_TRACE(depth == CV_64F ? "CV_64F" : "CV_32F");
        const int type = CV_MAKETYPE(depth, 2);
        Mat src(1, 300, type);
        RNG rng(0x1d);
        rng.fill(src, RNG::UNIFORM, Scalar(0, 0), Scalar(f.size.width - 1, f.size.height - 1));
        Mat ref, refStatus, refD;
        f.model->undistortPointsWithStatus(src, ref, refStatus);
        f.model->distortPoints(src, refD);
        ASSERT_EQ(type, ref.type());
        Mat ref64;
        ref.convertTo(ref64, CV_64F);
        Mat expect;
        src.convertTo(expect, CV_64F);
        f.model->undistortPoints(expect, expect);   // the double answer, rounded like the float one
        expect.convertTo(expect, depth);
        EXPECT_LE(cvtest::norm(ref, expect, NORM_INF), depth == CV_32F ? 1e-3 : 0.0);

        Mat inPlace = src.clone();
        f.model->undistortPoints(inPlace, inPlace);
        EXPECT_EQ(0, cvtest::norm(inPlace, ref, NORM_INF));
        inPlace = src.clone();
        f.model->distortPoints(inPlace, inPlace);
        EXPECT_EQ(0, cvtest::norm(inPlace, refD, NORM_INF));

        Mat other(5, 5, CV_8U), status(2, 2, CV_32F);
        f.model->undistortPointsWithStatus(src, other, status);
        EXPECT_EQ(0, cvtest::norm(other, ref, NORM_INF));
        EXPECT_EQ(0, cvtest::norm(status, refStatus, NORM_INF));
        Mat statusCols(300, 3, CV_8U, Scalar(7));
        Mat statusColumn = statusCols.col(1);   // the right type and size, not continuous
        f.model->undistortPointsWithStatus(src, other, statusColumn);
        EXPECT_EQ(0, cvtest::norm(statusColumn, refStatus, NORM_INF));
        EXPECT_EQ(0, cvtest::norm(statusCols.col(0), Mat(300, 1, CV_8U, Scalar(7)), NORM_INF));
        EXPECT_EQ(0, cvtest::norm(statusCols.col(2), Mat(300, 1, CV_8U, Scalar(7)), NORM_INF));

        Mat big(3, 600, type, Scalar::all(-1));
        Mat roi = big(Rect(100, 1, 300, 1));   // a continuous part of another array
        f.model->undistortPoints(src, roi);
        EXPECT_EQ(0, cvtest::norm(roi, ref, NORM_INF));
        EXPECT_EQ(-1, xAt(big, 1, 99));
        EXPECT_EQ(-1, xAt(big, 1, 400));

        Mat wide(300, 3, type, Scalar::all(-1));
        Mat column = wide.col(1);   // N x 1, not continuous: as dst, and as src
        f.model->undistortPoints(src.reshape(2, 300), column);
        EXPECT_EQ(0, cvtest::norm(column, ref.reshape(2, 300), NORM_INF));
        EXPECT_EQ(-1, xAt(wide, 7, 0));
        EXPECT_EQ(-1, xAt(wide, 7, 2));
        Mat fromColumn;
        src.reshape(2, 300).copyTo(column);
        f.model->undistortPoints(column, fromColumn);
        EXPECT_EQ(0, cvtest::norm(fromColumn, ref.reshape(2, 300), NORM_INF));
    }
}

TEST(Microdistort_GenericDistortion, point_results_do_not_depend_on_the_call)
{
    // Every call starts from the model's own inverse lattice, so a point comes out with the same
    // bits whether it is inverted alone, in a small call or in a large one, before or after a
    // save / load round trip (which rebuilds the lattice).
    Fixture& f = sharedFit();
    Mat src(1, 30000, CV_64FC2);
    RNG rng(0xca11);
    rng.fill(src, RNG::UNIFORM, Scalar(-20, -20), Scalar(f.size.width + 20, f.size.height + 20));
    Mat all;
    f.model->undistortPoints(src, all);
    for (int i = 0; i < 30000; i += 997)
    {
        Mat one;
        f.model->undistortPoints(src.colRange(i, i + 1), one);
        EXPECT_EQ(0, std::memcmp(one.ptr(), all.ptr<Vec2d>(0, i), sizeof(Vec2d))) << "point " << i;
    }
    FileStorage fs("model.yml", FileStorage::WRITE | FileStorage::MEMORY);
    f.model->write(fs);
    FileStorage in(fs.releaseAndGetString(), FileStorage::READ | FileStorage::MEMORY);
    Ptr<GenericDistortion> loaded = GenericDistortion::create();
    loaded->read(in.root());
    Mat some;
    loaded->undistortPoints(src.colRange(0, 500), some);
    EXPECT_EQ(0, std::memcmp(some.ptr(), all.ptr(), 500 * sizeof(Vec2d)));
}

TEST(Microdistort_GenericDistortion, inverse_is_exact_over_the_whole_image)
{
    for (Fixture* f : { &sharedFit(), &sharedPolynomialFit() })
    {
        SCOPED_TRACE(f->model->getPolynomialDegree() > 0 ? "polynomial field" : "lattice");
        ASSERT_EQ(f == &sharedFit() ? 0 : 6, f->model->getPolynomialDegree());
        const std::vector<Point2d> grid = imageGrid(f->size, 16);
        std::vector<Point2d> u, d, uu;
        Mat status;
        EXPECT_EQ(0, f->model->undistortPointsWithStatus(grid, u, status));
        EXPECT_EQ((int)grid.size(), countNonZero(status));
        f->model->distortPoints(u, d);
        EXPECT_LE(maxDistance(d, grid), 1e-6);   // px: D(D^-1(p)) = p, corners included

        f->model->distortPoints(grid, d);          // the other order: the grid as ideal points
        f->model->undistortPoints(d, uu);
        EXPECT_LE(maxDistance(uu, grid), 1e-6);   // px
    }
}

TEST(Microdistort_GenericDistortion, unconverged_points_are_nan_and_counted)
{
    Fixture& f = sharedFit();
    // Far outside the calibrated image the radial spline folds over; the inversion must say so
    // rather than return a wrong point.
    const std::vector<Point2d> pts = { Point2d(1200, 1000), Point2d(-5e7, 3e7), Point2d(9e7, 9e7) };
    std::vector<Point2d> out;
    Mat status;
    const int failed = f.model->undistortPointsWithStatus(pts, out, status);
    ASSERT_EQ(3u, out.size());
    EXPECT_EQ(1, status.at<uchar>(0));
    EXPECT_TRUE(std::isfinite(out[0].x));
    EXPECT_EQ(3 - countNonZero(status), failed);
    for (int i = 0; i < 3; i++)
        if (!status.at<uchar>(i))
            EXPECT_TRUE(std::isnan(out[i].x) && std::isnan(out[i].y));
        else
        {
            std::vector<Point2d> back;
            f.model->distortPoints(std::vector<Point2d>(1, out[i]), back);
            EXPECT_LE(cv::norm(back[0] - pts[i]), 1e-6 * std::max(1.0, cv::norm(pts[i]) / 1e3));
        }
}

TEST(Microdistort_GenericDistortion, inversion_budget_too_small_gives_nan)
{
    // The smallest budget allowed (3 evaluations, 1e-12 px) meets its tolerance in the image; a
    // point 1e8 px away, where the extrapolated model has no inverse within reach, must come out
    // NaN and be counted, not silently approximate.
    GenericDistortion::Params p = fixedParams();
    p.inverseCriteria = TermCriteria(TermCriteria::COUNT + TermCriteria::EPS, 3, 1e-12);
    Fixture& f = sharedFit();
    Ptr<GenericDistortion> m = GenericDistortion::create(p);
    m->fit(f.view.objectPoints, f.view.imagePoints, f.size);
    const std::vector<Point2d> pts = { Point2d(10, 10), Point2d(2400, 2000), Point2d(-6.5e7, -7.6e7) };
    std::vector<Point2d> out;
    Mat status;
    EXPECT_EQ(1, m->undistortPointsWithStatus(pts, out, status));
    EXPECT_EQ(1, status.at<uchar>(0));
    EXPECT_EQ(1, status.at<uchar>(1));
    EXPECT_EQ(0, status.at<uchar>(2));
    EXPECT_TRUE(std::isnan(out[2].x) && std::isnan(out[2].y));
    std::vector<Point2d> back;
    m->distortPoints(std::vector<Point2d>(out.begin(), out.begin() + 2), back);
    for (int i = 0; i < 2; i++)
        EXPECT_LE(cv::norm(back[i] - pts[i]), 1e-11) << pts[i];
}

// Points that converge slowly (the linear kernel's kink; the smallest tolerance allowed) stay in
// the Newton blocks for several rounds, where each one must be stepped once a round. The linear
// kernel's outermost radius has no node beyond it: a weight there would be fitted to rounding.
TEST(Microdistort_GenericDistortion, slow_inversion_with_every_radial_kernel)
{
    Fixture& f = sharedFit();
    const std::vector<Point2d> pts = imageGrid(f.size, 61);   // 1 400 points: blocks of 128 and a lattice
    using namespace cv::microdistort;
    for (int kernel : { RBF_THIN_PLATE, RBF_CUBIC, RBF_LINEAR, RBF_QUINTIC })
        for (double eps : { 1e-9, 1e-12 })
        {
            SCOPED_TRACE(cv::format("radial kernel %d, tolerance %g px", kernel, eps));
            GenericDistortion::Params p = fixedParams();
            p.radialKernel = kernel;
            p.inverseCriteria = TermCriteria(TermCriteria::COUNT + TermCriteria::EPS, 20, eps);
            Ptr<GenericDistortion> m = GenericDistortion::create(p);
            m->fit(f.view.objectPoints, f.view.imagePoints, f.size);
            std::vector<Point2d> out;
            Mat status;
            const int failed = m->undistortPointsWithStatus(pts, out, status);
            ASSERT_EQ(pts.size(), out.size());
            EXPECT_EQ((int)pts.size() - countNonZero(status), failed);
            std::vector<Point2d> back;
            m->distortPoints(out, back);
            const double tol = std::max(eps, 1e-9);
            for (size_t i = 0; i < pts.size(); i++)
                if (status.at<uchar>((int)i))
                    EXPECT_LE(cv::norm(back[i] - pts[i]), tol) << pts[i];
                else
                    EXPECT_TRUE(std::isnan(out[i].x) && std::isnan(out[i].y)) << pts[i];
        }
}

TEST(Microdistort_GenericDistortion, maps_agree_with_distortPoints)
{
    Fixture& f = sharedFit();
    const Size small(f.size.width / 4 + 3, f.size.height / 4 + 1);   // odd sizes exercise the tails
    // Maps of a scaled-down output: newProjection = scale by 1/4.
    const Matx33d P(0.25, 0, 0, 0, 0.25, 0, 0, 0, 1);
    for (Fixture* g : { &sharedFit(), &sharedPolynomialFit() })
    {
        SCOPED_TRACE(g->model->getPolynomialDegree() > 0 ? "polynomial field" : "lattice");
        Mat mapx, mapy;
        g->model->initUndistortRectifyMap(small, CV_32FC1, mapx, mapy, Mat(P));
        ASSERT_EQ(CV_32FC1, mapx.type());
        ASSERT_EQ(small, mapx.size());
        std::vector<Point2d> ideal;
        for (int y = 0; y < small.height; y += 7)
            for (int x = 0; x < small.width; x += 5)
                ideal.push_back(Point2d(x * 4.0, y * 4.0));
        std::vector<Point2d> expected;
        g->model->distortPoints(ideal, expected);
        double err = 0;
        for (size_t i = 0; i < ideal.size(); i++)
        {
            const int x = cvRound(ideal[i].x / 4), y = cvRound(ideal[i].y / 4);
            err = std::max(err, cv::norm(Point2d(mapx.at<float>(y, x), mapy.at<float>(y, x)) - expected[i]));
        }
        EXPECT_LE(err, 1e-3);   // px: float storage of ~2000 px coordinates is ~1e-4, plus the map's bound
    }

    Mat m1, m2;
    EXPECT_THROW(f.model->initUndistortRectifyMap(small, CV_64FC1, m1, m2), cv::Exception);   // (<= 0 means CV_16SC2)
    EXPECT_THROW(f.model->initUndistortRectifyMap(small, CV_32FC1, m1, m2, Mat::zeros(3, 3, CV_64F)), cv::Exception);
    EXPECT_THROW(f.model->initUndistortRectifyMap(small, CV_32FC1, m1, m2, Mat::eye(2, 3, CV_64F)), cv::Exception);
}

TEST(Microdistort_GenericDistortion, undistortImage_matches_remap_with_maps)
{
    Fixture& f = sharedFit();
    Mat img(f.size, CV_8UC1);
    RNG rng(0xb0b);
    rng.fill(img, RNG::UNIFORM, 0, 255);
    GaussianBlur(img, img, Size(9, 9), 3);
    // A 1/8-scale corrected view of the full distorted image.
    const Size out(f.size.width / 8, f.size.height / 8);
    const Matx33d P(0.125, 0, 0, 0, 0.125, 0, 0, 0, 1);
    Mat direct;
    f.model->undistortImage(img, direct, INTER_LINEAR, BORDER_CONSTANT, Scalar(), Mat(P), out);
    ASSERT_EQ(out, direct.size());
    ASSERT_EQ(img.type(), direct.type());
    Mat m1, m2, expected;
    f.model->initUndistortRectifyMap(out, CV_16SC2, m1, m2, Mat(P));
    remap(img, expected, m1, m2, INTER_LINEAR, BORDER_CONSTANT, Scalar());
    EXPECT_EQ(0, cvtest::norm(direct, expected, NORM_INF));
    EXPECT_THROW(f.model->undistortImage(Mat(), direct), cv::Exception);
}

TEST(Microdistort_GenericDistortion, report_says_a_model_without_radial_part_has_no_cod)
{
    GenericDistortion::Params p = fixedParams();
    p.numControlRadii = -1;
    Fixture& f = sharedFit();
    Ptr<GenericDistortion> m = GenericDistortion::create(p);
    m->fit(f.view.objectPoints, f.view.imagePoints, f.size);
    ASSERT_EQ(0, m->getNumControlRadii());
    EXPECT_NE(std::string::npos, m->getFitReport().find("COD: none, the model has no radial part")) << m->getFitReport();
    EXPECT_EQ(std::string::npos, m->getFitReport().find("COD: refined")) << m->getFitReport();
    EXPECT_EQ(Point2d(0, 0), m->getCenterStdDev());
}

// A view resampled to another size (2 x 2 binning here): source pixel centres scale as
// x_src + 1/2 = (x + 1/2) s. The maps must address the resampled image, and by default show it at
// its own scale: q -> S(D(S^-1 q)).
TEST(Microdistort_GenericDistortion, maps_of_a_resampled_view)
{
    using cv::microdistort::IMAGE_SIZE_RESCALE;
    Fixture& f = sharedFit();
    const Size binned(f.size.width / 2, f.size.height / 2);
    const double s = 0.5;
    Mat map;
    f.model->initUndistortRectifyMap(binned, CV_32FC2, map, noArray(), noArray(), binned);
    ASSERT_EQ(binned, map.size());
    std::vector<Point2d> q, ideal;
    for (int y = 0; y < binned.height; y += 37)
        for (int x = 0; x < binned.width; x += 41)
        {
            q.push_back(Point2d(x, y));
            ideal.push_back(Point2d((x + 0.5) / s - 0.5, (y + 0.5) / s - 0.5));
        }
    std::vector<Point2d> distorted;
    f.model->distortPoints(ideal, distorted);
    double err = 0;
    for (size_t i = 0; i < q.size(); i++)
    {
        const Point2d expected((distorted[i].x + 0.5) * s - 0.5, (distorted[i].y + 0.5) * s - 0.5);
        const Vec2f got = map.at<Vec2f>((int)q[i].y, (int)q[i].x);
        err = std::max(err, cv::norm(Point2d(got[0], got[1]) - expected));
    }
    EXPECT_LE(err, 1e-3);

    // undistortImage with IMAGE_SIZE_RESCALE is remap with those maps (CV_16SC2).
    Mat img(binned, CV_8UC1);
    RNG rng(0xb1);
    rng.fill(img, RNG::UNIFORM, 0, 255);
    GaussianBlur(img, img, Size(9, 9), 3);
    Mat direct, m1, m2, expected;
    f.model->undistortImage(img, direct, INTER_LINEAR, BORDER_CONSTANT, Scalar(), noArray(), Size(), IMAGE_SIZE_RESCALE);
    f.model->initUndistortRectifyMap(binned, CV_16SC2, m1, m2, noArray(), binned);
    remap(img, expected, m1, m2, INTER_LINEAR, BORDER_CONSTANT, Scalar());
    EXPECT_EQ(0, cvtest::norm(direct, expected, NORM_INF));

    // The fitted size itself is the plain map.
    Mat plain, same;
    f.model->initUndistortRectifyMap(Size(97, 53), CV_32FC2, plain, noArray());
    f.model->initUndistortRectifyMap(Size(97, 53), CV_32FC2, same, noArray(), noArray(), f.size);
    EXPECT_EQ(0, cvtest::norm(plain, same, NORM_INF));
}

}} // namespace
