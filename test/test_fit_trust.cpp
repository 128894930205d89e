// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// A fit that can be trusted: a strong barrel whose corners are legitimately compressed, a target
// that folds inside the image (no lens can produce it), a target whose rows and columns are
// misplaced, and mis-detected nodes.

#include "test_precomp.hpp"
#include "support/anchors.hpp"
#include "support/frame_free_error.hpp"
#include "support/truths.hpp"

namespace opencv_test { namespace {

using cv::microdistort::GenericDistortion;

// OpenCV's radial polynomial at f = 2200 px on 2448 x 2048, principal point near the centre.
Ptr<DistortionTruth> barrel(double k1, double k2)
{
    return makeOpenCVModelTruth("barrel", Point2d(1237, 1017), 2200, { k1, k2 });
}

TEST(Microdistort_FitTrust, strong_barrel_is_a_lens_and_beats_calibrateCamera)
{
    // k1 = -0.25: radii 13 % shorter at the corners, where det dD/du is 0.29 (a lens, no fold).
    const Ptr<DistortionTruth> truth = barrel(-0.25, 0);
    const Size size = defaultTruthImageSize();
    const Ptr<Anchor> opencv5 = makeOpenCVAnchor(5);
    for (uint64 seed : { 1, 2, 3 })
    {
        RNG rng(seed);
        const SyntheticView view = makeGridView(*truth, size, 100, 0.05, rng);
        const DenseTestPoints pts = makeDenseTestPoints(*truth, size, view.imagePoints);
        Ptr<GenericDistortion> model;
        const ModelScore ours = scoreGenericDistortion(GenericDistortion::Params(), view.objectPoints,
                                                       view.imagePoints, size, pts, &model);
        opencv5->fit(view.objectPoints2d, view.imagePoints, size);
        const FrameFreeError cv5 = frameFreeError(opencv5->correct(pts.distorted), pts.ideal, pts.insideHull);
        SCOPED_TRACE(cv::format("seed %d: ours %.4f px, opencv5 %.4f px inside the hull\n", (int)seed,
                                ours.error.rmsInside, cv5.rmsInside) + model->getFitReport());
        EXPECT_TRUE(model->isReliable());
        EXPECT_GT(model->getNumControlRadii(), 0);   // the radial part, not a lattice, carries the barrel
        EXPECT_EQ(0, ours.error.numNonFinite);
        EXPECT_LE(ours.error.rmsInside, cv5.rmsInside);
    }
}

TEST(Microdistort_FitTrust, a_target_folded_inside_the_image_is_not_reliable)
{
    // k1 = -0.35, k2 = 0.2 k1^2: the polynomial's distorted radius peaks at 1488 px, short of the
    // corners (1596 px), so the corners show nodes from beyond the peak, interleaved with the others.
    const Ptr<DistortionTruth> truth = barrel(-0.35, 0.2 * 0.35 * 0.35);
    const Size size = defaultTruthImageSize();
    RNG rng(1);
    const SyntheticView view = makeGridView(*truth, size, 100, 0.05, rng);
    Ptr<GenericDistortion> model = GenericDistortion::create();
    model->fit(view.objectPoints, view.imagePoints, size);
    const std::string report = model->getFitReport();
    EXPECT_FALSE(model->isReliable()) << report;
    EXPECT_NE(std::string::npos, report.find("Reliable: NO\n")) << report;
}

//! Subtracts from the offsets their least-squares cubic in the key.
void removeCubicTrend(std::map<int, Point2d>& offsets)
{
    Mat A((int)offsets.size(), 4, CV_64F), b((int)offsets.size(), 2, CV_64F), c;
    int r = 0;
    for (const auto& o : offsets)
    {
        for (int d = 0; d < 4; d++)
            A.at<double>(r, d) = std::pow(0.1 * o.first, d);
        b.at<double>(r, 0) = o.second.x;
        b.at<double>(r++, 1) = o.second.y;
    }
    cv::solve(A, b, c, DECOMP_SVD);
    const Mat fit = A * c;
    r = 0;
    for (auto& o : offsets)
    {
        o.second -= Point2d(fit.at<double>(r, 0), fit.at<double>(r, 1));
        r++;
    }
}

TEST(Microdistort_FitTrust, a_target_whose_rows_and_columns_are_misplaced_is_corrected)
{
    // A printed target whose rows and columns each sit up to a few tenths of a pixel off their
    // nominal place (random from one to the next, as a printer's quantisation leaves them): the
    // fit is given the nominal target. The same view without the misplacement is the control.
    // Estimated, the misplacement must be found and the fit trustworthy; taken as listed, the fit
    // must say it cannot be trusted.
    const Ptr<DistortionTruth> truth = makeTruth(TRUTH_BROWN_CONRADY);
    const Size size = defaultTruthImageSize();
    RNG rng(7);
    const SyntheticView view = makeGridView(*truth, size, 100, 0.05, rng);
    const DenseTestPoints pts = makeDenseTestPoints(*truth, size, view.imagePoints);
    // Offsets in target units: 0.15 px at the view's 100 px per pitch.
    const double unitsPerPx = view.targetPitch / 100.0;
    std::map<int, Point2d> rowOffset, colOffset;
    for (const Point& g : view.gridIndex)
    {
        if (!rowOffset.count(g.y))
            rowOffset[g.y] = Point2d(rng.gaussian(0.15), rng.gaussian(0.15)) * unitsPerPx;
        if (!colOffset.count(g.x))
            colOffset[g.x] = Point2d(rng.gaussian(0.15), rng.gaussian(0.15)) * unitsPerPx;
    }
    // What varies smoothly over the rows of one view is the lens's as much as the target's: only
    // the offsets' departure from a cubic in the row (column) can be told apart.
    removeCubicTrend(rowOffset);
    removeCubicTrend(colOffset);
    // The misplaced dots imaged through the same truth, with the same noise.
    std::vector<Point2d> misplaced = view.imagePoints;
    for (size_t i = 0; i < misplaced.size(); i++)
    {
        const Point2d a = view.objectPoints2d[i] + rowOffset[view.gridIndex[i].y] + colOffset[view.gridIndex[i].x];
        const Matx33d& H = view.homography;
        const double w = H(2, 0) * a.x + H(2, 1) * a.y + H(2, 2);
        const Point2d ideal((H(0, 0) * a.x + H(0, 1) * a.y + H(0, 2)) / w, (H(1, 0) * a.x + H(1, 1) * a.y + H(1, 2)) / w);
        misplaced[i] += truth->distort(ideal) - truth->distort(view.idealPoints[i]);
    }
    Ptr<GenericDistortion> clean;
    const ModelScore control = scoreGenericDistortion(GenericDistortion::Params(), view.objectPoints,
                                                      view.imagePoints, size, pts, &clean);
    EXPECT_TRUE(clean->isReliable()) << clean->getFitReport();
    std::vector<Point2d> unmoved;
    clean->correctTargetPoints(view.objectPoints2d, unmoved);
    EXPECT_EQ(0, cvtest::norm(Mat(unmoved).reshape(1), Mat(view.objectPoints2d).reshape(1), NORM_INF))
        << "offsets estimated on a target placed as listed\n" << clean->getFitReport();

    Ptr<GenericDistortion> model;
    const ModelScore corrected = scoreGenericDistortion(GenericDistortion::Params(), view.objectPoints, misplaced,
                                                        size, pts, &model);
    GenericDistortion::Params nominal;
    nominal.estimateTargetOffsets = false;
    Ptr<GenericDistortion> uncorrected;
    const ModelScore asListed = scoreGenericDistortion(nominal, view.objectPoints, misplaced, size, pts, &uncorrected);
    SCOPED_TRACE(cv::format("inside the hull: control %.4f px, misplaced target corrected %.4f px, taken as listed "
                            "%.4f px\n", control.error.rmsInside, corrected.error.rmsInside, asListed.error.rmsInside) +
                 model->getFitReport());
    EXPECT_TRUE(model->isReliable());
    // The nodes are explained as well as the control's; the correction keeps the configuration
    // chosen on the target as listed (here radii 2, where the control's has 3), refitted, and is
    // no worse for the misplacement taken out of its data.
    EXPECT_LE(model->getRMS(), 1.1 * clean->getRMS());
    EXPECT_GT(uncorrected->getRMS(), 2 * clean->getRMS());
    EXPECT_LE(corrected.error.rmsInside, asListed.error.rmsInside);
    // The estimated offsets follow the applied ones.
    std::vector<Point2d> moved;
    model->correctTargetPoints(view.objectPoints2d, moved);
    double applied = 0, missed = 0;
    for (size_t i = 0; i < moved.size(); i++)
    {
        const Point g = view.gridIndex[i];
        const Point2d truthOffset = rowOffset[g.y] + colOffset[g.x];
        applied += truthOffset.dot(truthOffset);
        const Point2d e = moved[i] - view.objectPoints2d[i] - truthOffset;
        missed += e.dot(e);
    }
    EXPECT_LE(std::sqrt(missed), 0.5 * std::sqrt(applied));

    EXPECT_FALSE(uncorrected->isReliable()) << uncorrected->getFitReport();
    EXPECT_NE(std::string::npos, uncorrected->getFitReport().find("the nodes of each target row and column are displaced together"))
        << uncorrected->getFitReport();
}

/** Moves a share of the nodes by 2-20 px in random directions (within the image); returns their indices. */
std::vector<int> misdetect(std::vector<Point2d>& img, double share, Size size, RNG& rng)
{
    std::vector<int> moved;
    std::vector<uchar> taken(img.size(), 0);
    while (moved.size() < share * img.size())
    {
        const int i = rng.uniform(0, (int)img.size());
        if (taken[i])
            continue;
        const double a = rng.uniform(0.0, 2 * CV_PI), m = rng.uniform(2.0, 20.0);
        const Point2d q = img[i] + m * Point2d(std::cos(a), std::sin(a));
        img[i] = Point2d(std::min(std::max(q.x, 0.0), size.width - 1.0), std::min(std::max(q.y, 0.0), size.height - 1.0));
        taken[i] = 1;
        moved.push_back(i);
    }
    return moved;
}

TEST(Microdistort_FitTrust, misdetected_nodes_are_rejected_and_named)
{
    const Ptr<DistortionTruth> truth = makeTruth(TRUTH_BROWN_CONRADY);
    const Size size = defaultTruthImageSize();
    for (uint64 seed : { 11, 12, 13 })
    {
        RNG rng(seed);
        const SyntheticView view = makeGridView(*truth, size, 100, 0.05, rng);
        const DenseTestPoints pts = makeDenseTestPoints(*truth, size, view.imagePoints);
        const ModelScore clean = scoreGenericDistortion(GenericDistortion::Params(), view.objectPoints,
                                                        view.imagePoints, size, pts);
        std::vector<Point2d> img = view.imagePoints;
        const std::vector<int> moved = misdetect(img, 0.05, size, rng);
        Ptr<GenericDistortion> model;
        const ModelScore robust = scoreGenericDistortion(GenericDistortion::Params(), view.objectPoints, img, size,
                                                         pts, &model);
        GenericDistortion::Params plain;
        plain.rejectOutliers = false;
        Ptr<GenericDistortion> plainModel;
        const ModelScore all = scoreGenericDistortion(plain, view.objectPoints, img, size, pts, &plainModel);
        SCOPED_TRACE(cv::format("seed %d, %d nodes moved: clean %.4f px, rejecting %.4f px, all nodes %.4f px\n",
                                (int)seed, (int)moved.size(), clean.error.rmsInside, robust.error.rmsInside,
                                all.error.rmsInside) + model->getFitReport());
        EXPECT_LE(robust.error.rmsInside, 1.25 * clean.error.rmsInside);
        EXPECT_GT(all.error.rmsInside, 2 * robust.error.rmsInside);   // what the rejection is for
        EXPECT_TRUE(model->isReliable());

        Mat mask;
        model->getInlierMask(0, mask);
        ASSERT_EQ(CV_8UC1, mask.type());
        ASSERT_EQ((int)img.size(), mask.rows);
        std::vector<uchar> isMoved(img.size(), 0);
        for (int i : moved)
            isMoved[i] = cv::norm(img[i] - view.imagePoints[i]) > 1;
        int missed = 0, wrong = 0;
        for (int i = 0; i < mask.rows; i++)
        {
            missed += isMoved[i] && mask.at<uchar>(i);
            wrong += !isMoved[i] && !mask.at<uchar>(i);
        }
        EXPECT_EQ(0, missed);
        EXPECT_EQ(0, wrong);
        EXPECT_NE(std::string::npos, model->getFitReport().find(cv::format("Outliers: %d of %d nodes rejected",
                                                                            mask.rows - countNonZero(mask), mask.rows)));
        plainModel->getInlierMask(0, mask);
        EXPECT_EQ(mask.rows, countNonZero(mask));
    }
}

TEST(Microdistort_FitTrust, too_many_misdetected_nodes_are_kept_and_not_reliable)
{
    // A third of the nodes moved: not a detector's stray mistakes but a failed detection.
    const Ptr<DistortionTruth> truth = makeTruth(TRUTH_BROWN_CONRADY);
    const Size size = defaultTruthImageSize();
    RNG rng(21);
    const SyntheticView view = makeGridView(*truth, size, 100, 0.05, rng);
    std::vector<Point2d> img = view.imagePoints;
    misdetect(img, 1.0 / 3, size, rng);
    Ptr<GenericDistortion> model = GenericDistortion::create();
    model->fit(view.objectPoints, img, size);
    const std::string report = model->getFitReport();
    EXPECT_FALSE(model->isReliable()) << report;
    EXPECT_NE(std::string::npos, report.find("more than a fifth of the nodes depart from their neighbours, or so many "
                                             "of one view's that it would keep fewer than 12:")) << report;
}

}} // namespace
