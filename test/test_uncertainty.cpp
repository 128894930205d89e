// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "test_precomp.hpp"
#include "test_models.hpp"
#include "support/truths.hpp"
#include "support/frame_free_error.hpp"
#include "../src/uncertainty_map.hpp"
#include "../src/selection_spread.hpp"

namespace opencv_test { namespace {

using cv::microdistort::detail::DistortionModel;
using cv::microdistort::detail::computeUncertainty;
using cv::microdistort::detail::UNCERTAINTY_GRID_STEP;
using cv::microdistort::detail::SelectionSpread;

const Size kImageSize(320, 240);

/** 3 radii, 3 x 3 lattice, quadratic tail; random weights of a few px unless `zeroWeights`. */
DistortionModel makeUncertaintyTestModel(RNG& rng, bool zeroWeights)
{
    return makeRandomModel(rng, kImageSize, Point2d(171.5, 109.0), 3, cv::microdistort::RBF_CUBIC, Size(3, 3),
                           cv::microdistort::RBF_THIN_PLATE, zeroWeights ? 0.0 : 3e-3);
}

Matx33d perspectivePinv()
{
    return Matx33d(0.9, 0.03, 12.0,
                   -0.02, 1.04, -7.0,
                   2e-4, 1e-4, 1.0);
}

/** The grid coordinates 0, step, 2 step, ... and n - 1 on which computeUncertainty() is exact. */
std::vector<int> exactNodes(int n)
{
    std::vector<int> v;
    for (int x = 0; x < n - 1; x += UNCERTAINTY_GRID_STEP)
        v.push_back(x);
    v.push_back(n - 1);
    return v;
}

/** Independent reference of the correction's first-order change per linear parameter at output
    pixel q (2 x P): J by central differences of forward(), dD/dp by perturbing the parameters (D
    is linear in them), then J^-1 dD/dp. */
Mat referenceFields(const DistortionModel& model, const Matx33d& Pinv, Point2d q)
{
    const Point2d u = applyHomography(Pinv, q);
    const double du = 1e-3;   // px; forward is smooth at this scale, the central difference is O(du^2)
    const Point2d fx = (model.forward(u + Point2d(du, 0)) - model.forward(u - Point2d(du, 0))) / (2 * du);
    const Point2d fy = (model.forward(u + Point2d(0, du)) - model.forward(u - Point2d(0, du))) / (2 * du);
    const Matx22d Ji = Matx22d(fx.x, fy.x, fx.y, fy.y).inv();

    const int P = model.numLinear();
    std::vector<double> p(P);
    model.getLinear(p.data());
    Mat B(2, P, CV_64F);
    for (int k = 0; k < P; k++)
    {
        DistortionModel mp = model, mm = model;
        std::vector<double> pp = p, pm = p;
        pp[k] += 1e-3;
        pm[k] -= 1e-3;
        mp.setLinear(pp.data());
        mm.setLinear(pm.data());
        const Point2d b = (mp.forward(u) - mm.forward(u)) / 2e-3;
        B.at<double>(0, k) = b.x;
        B.at<double>(1, k) = b.y;
    }
    return Mat(Ji) * B;
}

/** The 2 x 8 first-order fields of a homography at ideal point u (pixel coordinates about the
    image's middle, in units of its size: any affine choice spans the same fields). */
Mat homographyFields(Point2d u, Size size)
{
    const double x = (u.x - 0.5 * size.width) / size.width, y = (u.y - 0.5 * size.height) / size.width;
    return (Mat_<double>(2, 8) << 1, 0, x, y, 0, 0, -x * x, -x * y,
                                  0, 1, 0, 0, x, y, -x * y, -y * y);
}

/** The reference's gauge: per parameter, the least-squares homography field over every exact grid
    node of a map of `size` (8 x P), which computeUncertainty() takes out of the weights' share. */
Mat referenceGauge(const DistortionModel& model, const Matx33d& Pinv, Size size)
{
    Mat G, Hs;
    for (int y : exactNodes(size.height))
        for (int x : exactNodes(size.width))
        {
            G.push_back(referenceFields(model, Pinv, Point2d(x, y)));
            Hs.push_back(homographyFields(applyHomography(Pinv, Point2d(x, y)), size));
        }
    Mat C;
    cv::solve(Hs, G, C, DECOMP_SVD);
    return C;
}

/** Reference standard deviation at output pixel q: sqrt(trace(g S g^T)) with g the fields less
    their gauge C. */
double referenceStddev(const DistortionModel& model, const Matx33d& Pinv, Point2d q, const Mat& C, Size size)
{
    const Mat g = referenceFields(model, Pinv, q) - homographyFields(applyHomography(Pinv, q), size) * C;
    const Mat S = g * model.covariance * g.t();
    return std::sqrt(S.at<double>(0, 0) + S.at<double>(1, 1));
}

TEST(Microdistort_Uncertainty, zero_covariance_gives_zero_map)
{
    RNG rng(0x0c0);
    DistortionModel model = makeUncertaintyTestModel(rng, false);
    model.covariance = Mat::zeros(model.numLinear(), model.numLinear(), CV_64F);
    Mat sd;
    computeUncertainty(model, Size(127, 61), Matx33d::eye(), sd);
    ASSERT_EQ(CV_32FC1, sd.type());
    ASSERT_EQ(Size(127, 61), sd.size());
    EXPECT_EQ(0.0, cvtest::norm(sd, NORM_INF));
}

TEST(Microdistort_Uncertainty, bad_covariance_throws)
{
    RNG rng(0x0c1);
    DistortionModel model = makeUncertaintyTestModel(rng, false);
    Mat sd;
    CV_TEST_EXPECT_EXCEPTION_MESSAGE(computeUncertainty(model, kImageSize, Matx33d::eye(), sd), "covariance");
    model.covariance = Mat::eye(model.numLinear() - 1, model.numLinear() - 1, CV_64F);
    EXPECT_THROW(computeUncertainty(model, kImageSize, Matx33d::eye(), sd), cv::Exception);
    model.covariance = Mat::eye(model.numLinear(), model.numLinear(), CV_32F);
    EXPECT_THROW(computeUncertainty(model, kImageSize, Matx33d::eye(), sd), cv::Exception);
}

TEST(Microdistort_Uncertainty, one_parameter_modulo_its_best_homography)
{
    // Identity field (all weights 0, so J = I) and variance only on the P1 tail direction
    // (x^2 + y^2, 0) about the COD: the map is sigma times the distance of the field
    // (|u - c|^2 / scale, 0) from its least-squares homography field over the exact grid.
    RNG rng(0x0c2);
    DistortionModel model = makeUncertaintyTestModel(rng, true);
    const int P = model.numLinear(), kP1 = P - 2;
    const double sigma = 0.25;
    model.covariance = Mat::zeros(P, P, CV_64F);
    model.covariance.at<double>(kP1, kP1) = sigma * sigma;
    Mat sd;
    computeUncertainty(model, kImageSize, Matx33d::eye(), sd);
    Mat field, Hs;
    for (int y : exactNodes(kImageSize.height))
        for (int x : exactNodes(kImageSize.width))
        {
            const Point2d v = Point2d(x, y) - model.center;
            field.push_back(v.dot(v) / model.scale);
            field.push_back(0.0);
            Hs.push_back(homographyFields(Point2d(x, y), kImageSize));
        }
    Mat c;
    cv::solve(Hs, field, c, DECOMP_SVD);
    const Mat left = field - Hs * c;
    double maxRelErr = 0, maxVal = 0;
    int k = 0;
    for (int y : exactNodes(kImageSize.height))
        for (int x : exactNodes(kImageSize.width))
        {
            const double expected = sigma * std::hypot(left.at<double>(2 * k), left.at<double>(2 * k + 1));
            k++;
            maxVal = std::max(maxVal, expected);
            maxRelErr = std::max(maxRelErr, std::abs(sd.at<float>(y, x) - expected));
        }
    ASSERT_GT(maxVal, 0.01);
    EXPECT_LE(maxRelErr, 1e-6 * maxVal);   // float output: 6e-8 relative
}

typedef testing::TestWithParam<bool> Microdistort_UncertaintyMap;

TEST_P(Microdistort_UncertaintyMap, matches_reference)
{
    const Matx33d Pinv = GetParam() ? perspectivePinv() : Matx33d::eye();
    RNG rng(0x0c3);
    for (bool polynomial : { false, true })
    {
        SCOPED_TRACE(polynomial ? "polynomial field" : "lattice");
        DistortionModel model = makeUncertaintyTestModel(rng, false);
        if (polynomial)   // the field of degree 4 in place of the lattice and the tail
        {
            model.setLattice(Size(), model.asymKernel);
            model.useQuadratic = false;
            model.setPolynomial(4);
            for (double& c : model.polyCoeffs)
                c = rng.uniform(-3e-3, 3e-3);
        }
        const int P = model.numLinear(), K = model.numControl(), M = model.numRadial();
        const Size size(203, 157);   // last grid cell shorter than the step on both axes

        // One parameter at a time (a radial weight, a lattice y weight or a y term of the field, a
        // tail coefficient), then a full random covariance, as S = A A^T scaled to ~0.01 px.
        std::vector<Mat> covs;
        for (int k : {1, polynomial ? M + 3 : M + K + 4, polynomial ? P - 1 : M + 2 * K + 1})
        {
            Mat S = Mat::zeros(P, P, CV_64F);
            S.at<double>(k, k) = 1e-6;
            covs.push_back(S);
        }
        Mat A(P, P, CV_64F);
        rng.fill(A, RNG::NORMAL, 0, 1e-4);
        covs.push_back(A * A.t());

        for (size_t c = 0; c < covs.size(); c++)
        {
            SCOPED_TRACE(cv::format("covariance #%d", (int)c));
            model.covariance = covs[c];
            Mat sd;
            computeUncertainty(model, size, Pinv, sd);
            double maxVal = 0;
            cv::minMaxLoc(sd, nullptr, &maxVal);
            ASSERT_GT(maxVal, 1e-4);

            // Grid nodes are exact (up to the reference's finite differences, ~1e-7 relative).
            const Mat C = referenceGauge(model, Pinv, size);
            double nodeErr = 0;
            for (int y : exactNodes(size.height))
                for (int x : exactNodes(size.width))
                    nodeErr = std::max(nodeErr, std::abs(sd.at<float>(y, x) -
                                                         referenceStddev(model, Pinv, Point2d(x, y), C, size)));
            EXPECT_LE(nodeErr, 1e-5 * maxVal);

            // In between, bilinear: for the full covariance the stddev varies over the ~100 px
            // lattice spacing, but taken modulo its gauge it dips where the fields cross their best
            // homography, which bilinear follows less well than (8 / 100)^2 / 8 ~ 1e-3 of the value:
            // measured 0.6-1.3 % of the largest. (A single parameter gives |linear function|, whose
            // kinks at its zeros bilinear cannot follow.)
            if (c + 1 == covs.size())
            {
                double cellErr = 0;
                for (int y = 3; y < size.height; y += 11)
                    for (int x = 5; x < size.width; x += 13)
                        cellErr = std::max(cellErr, std::abs(sd.at<float>(y, x) -
                                                             referenceStddev(model, Pinv, Point2d(x, y), C, size)));
                EXPECT_LE(cellErr, 2e-2 * maxVal);
            }
        }
    }
}

INSTANTIATE_TEST_CASE_P(/**/, Microdistort_UncertaintyMap, testing::Bool());

TEST(Microdistort_Uncertainty, grows_outside_the_nodes)
{
    // Nodes only in the central part of the image: the corrections in the corners are extrapolated.
    const Size sz(800, 600);
    const Ptr<DistortionTruth> truth = makeBrownConradyTruth(sz);
    RNG rng(0x0c4);
    const SyntheticView v = makeGridView(*truth, sz, 40, 0.05, rng);
    std::vector<Point2d> obj, img;
    const Rect2d central(0.25 * sz.width, 0.25 * sz.height, 0.5 * sz.width, 0.5 * sz.height);
    for (size_t i = 0; i < v.imagePoints.size(); i++)
        if (central.contains(v.imagePoints[i]))
        {
            obj.push_back(v.objectPoints2d[i]);
            img.push_back(v.imagePoints[i]);
        }
    ASSERT_GE(obj.size(), 60u);

    cv::microdistort::GenericDistortion::Params params;
    params.numControlRadii = 3;
    params.controlLattice = Size(3, 3);
    params.smoothing = 1e-6;
    Ptr<cv::microdistort::GenericDistortion> model = cv::microdistort::GenericDistortion::create(params);
    model->fit(obj, img, sz);
    Mat sd;
    model->computeUncertaintyMap(sz, sd);
    ASSERT_EQ(CV_32FC1, sd.type());

    Mat inside = Mat::zeros(sz, CV_8U);
    cv::rectangle(inside, Rect(central), Scalar(255), FILLED);
    const double meanInside = cv::mean(sd, inside)[0];
    const double corners = std::min(std::min(sd.at<float>(0, 0), sd.at<float>(0, sz.width - 1)),
                                    std::min(sd.at<float>(sz.height - 1, 0), sd.at<float>(sz.height - 1, sz.width - 1)));
    EXPECT_GT(meanInside, 0.0);
    // Extrapolation over half the node extent: the polynomial/RBF terms grow at least ~(2x)^2.
    EXPECT_GT(corners, 3 * meanInside);
}

// Radii beyond every node have the same columns at the nodes (each is the rho^3 term there), so
// the weights' normal matrix is singular in their difference and its inverse, regularised by the
// ridge alone, is of order 1e10 in it. The map must stay of the order of the node noise where the
// nodes are: the propagation must not multiply the normal matrix's rounding by that inverse.
TEST(Microdistort_Uncertainty, radii_beyond_every_node_leave_the_map_at_the_noise)
{
    const Size sz(1224, 1024);
    const Ptr<DistortionTruth> truth = makeBrownConradyTruth(sz);
    RNG rng(0x7a1);
    std::vector<std::vector<Point3f> > objs;
    std::vector<std::vector<Point2d> > imgs;
    std::vector<Point2d> all;
    const Rect2d central(0.3 * sz.width, 0.3 * sz.height, 0.4 * sz.width, 0.4 * sz.height);
    for (int k = 0; k < 6; k++)
    {
        const SyntheticView v = makeGridView(*truth, sz, 40, 0.05, rng, 8, 0.05 + 0.1 * k, 2e-5 * (k % 3));
        objs.push_back(std::vector<Point3f>());
        imgs.push_back(std::vector<Point2d>());
        for (size_t i = 0; i < v.imagePoints.size(); i++)
            if (central.contains(v.imagePoints[i]))
            {
                objs.back().push_back(v.objectPoints[i]);
                imgs.back().push_back(v.imagePoints[i]);
                all.push_back(v.imagePoints[i]);
            }
        ASSERT_GE(imgs.back().size(), 30u);
    }
    // The quintic's radii beyond the nodes raise the map by orders of magnitude within a few pixels
    // of the hull's edge.
    for (int kernel : { (int)cv::microdistort::RBF_CUBIC, (int)cv::microdistort::RBF_QUINTIC })
    {
        cv::microdistort::GenericDistortion::Params params;
        params.radialKernel = kernel;
        params.numControlRadii = 8;   // out to rho_max: the nodes end at 0.4 of it
        params.useAsymmetric = false;
        Ptr<cv::microdistort::GenericDistortion> model = cv::microdistort::GenericDistortion::create(params);
        model->fit(objs, imgs, sz);
        Mat sd;
        model->computeUncertaintyMap(sz, sd);
        double worst = 0;
        for (const Point2d& p : all)
            worst = std::max(worst, (double)sd.at<float>(cvRound(p.y), cvRound(p.x)));
        SCOPED_TRACE(model->getFitReport());
        EXPECT_LT(worst, 0.05) << "largest standard deviation at a node (px), radial kernel " << kernel;
    }
}

// The map is a standard deviation a user can take at its word: over noise seeds, the frame-free error
// of the correction lies within 3 of them at nearly every point inside the node hull. Conditional on
// the COD it did not: it vanishes at the COD, where every radial basis function does, and about 40 %
// of the points were outside 3 standard deviations.
TEST(Microdistort_Uncertainty, three_standard_deviations_cover_the_error)
{
    const Size sz(1224, 1024);
    const Ptr<DistortionTruth> truth = makeBrownConradyTruth(sz);
    int inside = 0, covered = 0;
    for (int seed = 0; seed < 8; seed++)
    {
        RNG rng(0x3c0 + seed);
        const SyntheticView v = makeGridView(*truth, sz, 60, 0.05, rng);
        Ptr<cv::microdistort::GenericDistortion> model = cv::microdistort::GenericDistortion::create();
        model->fit(v.objectPoints2d, v.imagePoints, sz);
        ASSERT_GT(model->getNumControlRadii(), 0);
        ASSERT_EQ(0, model->getControlLattice().area());
        const DenseTestPoints pts = makeDenseTestPoints(*truth, sz, v.imagePoints, 24);
        const UncertaintyCoverage c = uncertaintyCoverage(model, pts, frameFreeError(model, pts).homography, sz);
        inside += c.inside;
        covered += c.coveredInside;
    }
    ASSERT_GT(inside, 1000);
    EXPECT_GE(covered, 0.95 * inside) << covered << " of " << inside << " points within 3 sd";
}

/** Reference of SelectionSpread at ideal point u: the alternative's correction of the chosen
    model's distorted position, mapped by G, less u (px). */
double referenceSpread(const DistortionModel& chosen, const DistortionModel& alternative, const Matx33d& G, Point2d u)
{
    Point2d v;
    if (!alternative.inverse(chosen.forward(u), v, 100, 1e-10))
        return std::numeric_limits<double>::quiet_NaN();
    return cv::norm(applyHomography(G, v) - u);
}

// The spread is what an alternative corrects differently beyond the homography that aligns it:
// checked against an alignment by cv::findHomography on the points of the hull that SelectionSpread
// aligns over (polygonSamples()' grid for 512 points; the aligned difference reaches 0.9 px here,
// so other points give another homography). The alternative's COD is 25 px away, so the two frames
// differ by 2.9 px; an alignment to first order in the homography left 1.1e-2 px, the converged
// one 1.2e-5 px (the reference's float points).
TEST(Microdistort_SelectionSpread, is_the_difference_beyond_the_aligning_homography)
{
    const Size sz(640, 480);
    RNG rng(0x5e1);
    const DistortionModel chosen = makeRandomModel(rng, sz, Point2d(331, 228), 3, cv::microdistort::RBF_CUBIC, Size(),
                                                   cv::microdistort::RBF_THIN_PLATE, 2e-2);
    DistortionModel alternative = chosen;
    alternative.center += Point2d(25, -10);
    for (double& w : alternative.radialWeights)
        w *= 1.03;
    const std::vector<Point2d> hull = { Point2d(64, 48), Point2d(576, 48), Point2d(576, 432), Point2d(64, 432) };
    const SelectionSpread spread(chosen, std::vector<DistortionModel>(1, alternative), hull);
    ASSERT_FALSE(spread.empty());

    // The reference alignment, in coordinates about the image centre in units of its size
    // (findHomography takes floats), over a grid of 512 px * 384 px / 512 cells.
    const double scale = sz.width;
    const Point2d mid(0.5 * sz.width, 0.5 * sz.height);
    std::vector<Point2d> from, to;
    const double step = std::sqrt(512.0 * 384.0 / 512);
    for (double y = 48 + 0.5 * step; y < 432; y += step)
        for (double x = 64 + 0.5 * step; x < 576; x += step)
        {
            Point2d v;
            ASSERT_TRUE(alternative.inverse(chosen.forward(Point2d(x, y)), v, 100, 1e-10));
            from.push_back((v - mid) * (1 / scale));
            to.push_back((Point2d(x, y) - mid) * (1 / scale));
        }
    const Matx33d N(1 / scale, 0, -mid.x / scale, 0, 1 / scale, -mid.y / scale, 0, 0, 1);
    const Matx33d G = N.inv() * Matx33d(cv::findHomography(from, to, 0)) * N;
    double raw = 0;
    for (size_t i = 0; i < from.size(); i++)
        raw = std::max(raw, cv::norm(from[i] - to[i]) * scale);
    ASSERT_GT(raw, 2.0) << "the frames must differ by pixels for the test to tell";

    const Mat& grid = spread.grid();
    const Rect2d box = spread.box();
    EXPECT_LE(box.x, 0.5);   // the grid covers the image's ideal positions
    EXPECT_GE(box.br().x, sz.width - 1.5);
    double largest = 0, worst = 0;
    for (int j = 0; j < grid.rows; j++)
        for (int i = 0; i < grid.cols; i++)
        {
            const Point2d u(box.x + box.width * i / (grid.cols - 1), box.y + box.height * j / (grid.rows - 1));
            const double ref = referenceSpread(chosen, alternative, G, u);
            ASSERT_TRUE(std::isfinite(ref));
            largest = std::max(largest, ref);
            worst = std::max(worst, std::abs(grid.at<double>(j, i) - ref));
            EXPECT_NEAR(grid.at<double>(j, i), spread.at(u), 1e-12);   // exact at the nodes
        }
    EXPECT_GT(largest, 0.02);
    EXPECT_LT(worst, 1e-3) << "largest spread " << largest;
    // Beyond the grid, the nearest edge's value.
    EXPECT_EQ(spread.at(box.tl()), spread.at(box.tl() - Point2d(100, 50)));
    EXPECT_EQ(0.0, SelectionSpread().at(Point2d(10, 10)));
}

// On a Brown-Conrady view at a 160 px pitch, 2 radii are chosen in about half of the seeds, and 3
// score within 1 % of them with less error: the weights' covariance alone left up to 9 % of the
// points inside the hull beyond 3 standard deviations in a seed. The choice's spread covers them.
TEST(Microdistort_Uncertainty, three_standard_deviations_cover_the_choice_between_radii)
{
    const Size sz(2448, 2048);
    const Ptr<DistortionTruth> truth = makeBrownConradyTruth(sz);
    double worst = 1;
    int withAlternatives = 0;
    for (int seed = 0; seed < 8; seed++)
    {
        RNG rng(0x5eed + 977 * seed);
        const SyntheticView v = makeGridView(*truth, sz, 160, 0.05, rng);
        Ptr<cv::microdistort::GenericDistortion> model = cv::microdistort::GenericDistortion::create();
        model->fit(v.objectPoints2d, v.imagePoints, sz);
        withAlternatives += model->getFitReport().find("Alternatives that cross-validation scores") != std::string::npos;
        const DenseTestPoints pts = makeDenseTestPoints(*truth, sz, v.imagePoints, 32);
        const UncertaintyCoverage c = uncertaintyCoverage(model, pts, frameFreeError(model, pts).homography, sz);
        ASSERT_GT(c.inside, 500);
        worst = std::min(worst, (double)c.coveredInside / c.inside);

        if (seed == 0)
        {
            // The spread is part of the model file.
            Ptr<cv::microdistort::GenericDistortion> loaded = cv::microdistort::GenericDistortion::create();
            FileStorage out(".yml", FileStorage::WRITE | FileStorage::MEMORY);
            model->write(out);
            FileStorage in(out.releaseAndGetString(), FileStorage::READ | FileStorage::MEMORY);
            loaded->read(in.root());
            Mat a, b;
            model->computeUncertaintyMap(Size(306, 256), a);
            loaded->computeUncertaintyMap(Size(306, 256), b);
            EXPECT_EQ(0.0, cvtest::norm(a, b, NORM_INF));
        }
    }
    EXPECT_GE(withAlternatives, 4);
    EXPECT_GE(worst, 0.95) << "least share over seeds of the points within 3 sd";
}

}} // namespace
