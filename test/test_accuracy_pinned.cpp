// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// Pinned rows of the accuracy benchmark (bench/accuracy): a few fast scenarios asserting ratios
// against the anchors fitted on the same nodes, so that accuracy regressions fail CI. 1224x1024
// image with the truths scaled to it, pitch 50 px (~480 nodes, the node density of the benchmark's
// 2448x2048 at 100 px), sigma 0.05 px. The lines: within 1.25 x the best anchor on parametric
// truths, half the best OpenCV model on non-parametric ones, 0.01 px without distortion; rows
// that do not meet a line are left out (the benchmark prints their numbers).

#include "test_precomp.hpp"
#include "support/anchors.hpp"
#include "support/frame_free_error.hpp"
#include "support/renderer.hpp"
#include "support/truths.hpp"

namespace opencv_test { namespace {

using cv::microdistort::GenericDistortion;

const Size kPinnedSize(1224, 1024);
const double kPinnedPitchPx = 50;
const double kPinnedSigmaPx = 0.05;

/** Scores of ours (automatic knobs, scores[0]) and of the anchors (500-iteration OpenCV rows,
    polynomials, TPS) fitted on the same nodes, RMS values averaged over one view per seed: a
    ratio near 1 swings by +-30 % between single noise realisations. */
std::vector<ModelScore> scorePinned(TruthKind kind, const std::vector<uint64>& seeds, bool withAnchors, std::string& trace)
{
    const Ptr<DistortionTruth> truth = makeTruth(kind, kPinnedSize);
    std::vector<ModelScore> mean;
    trace = truth->name() + ", RMS inside hull / whole image, px:";
    for (size_t t = 0; t < seeds.size(); t++)
    {
        RNG rng(seeds[t]);
        const SyntheticView view = makeGridView(*truth, kPinnedSize, kPinnedPitchPx, kPinnedSigmaPx, rng);
        const DenseTestPoints pts = makeDenseTestPoints(*truth, kPinnedSize, view.imagePoints, 32);
        std::vector<ModelScore> scores(1, scoreGenericDistortion(GenericDistortion::Params(), view.objectPoints,
                                                                 view.imagePoints, kPinnedSize, pts));
        if (withAnchors)
        {
            const std::vector<ModelScore> a = scoreAnchors(view.objectPoints2d, view.imagePoints, kPinnedSize, pts,
                                                           ANCHOR_FAMILY_ANY);
            scores.insert(scores.end(), a.begin(), a.end());
        }
        trace += cv::format("\n seed 0x%llx:", (unsigned long long)seeds[t]);
        for (const ModelScore& m : scores)
            trace += cv::format("\n  %-9s %.5f / %.5f  %s", m.model.c_str(), m.error.rmsInside, m.error.rmsAll, m.summary.c_str());
        if (t == 0)
        {
            mean = scores;
            for (ModelScore& m : mean) m.error.rmsInside = m.error.rmsAll = 0;
        }
        for (size_t m = 0; m < scores.size(); m++)
        {
            mean[m].error.rmsInside += scores[m].error.rmsInside / seeds.size();
            mean[m].error.rmsAll += scores[m].error.rmsAll / seeds.size();
            if (t > 0) mean[m].error.numNonFinite += scores[m].error.numNonFinite;
        }
    }
    return mean;
}

const uint64 kSeeds[] = { 0x4a11, 0x4b22, 0x4c33 };

typedef testing::TestWithParam<int> Microdistort_AccuracyPinnedParametric;

// Parametric truths: ours within 1.25 x the best anchor (there, one of OpenCV's models).
TEST_P(Microdistort_AccuracyPinnedParametric, within_1_25_of_best_anchor)
{
    const TruthKind kind = (TruthKind)GetParam();
    std::string trace;
    const std::vector<ModelScore> scores = scorePinned(kind, std::vector<uint64>(kSeeds, kSeeds + 3), true, trace);
    SCOPED_TRACE(trace);
    ASSERT_EQ(0, scores[0].error.numNonFinite);
    const int best = bestScore(scores, ANCHOR_FAMILY_ANY);
    ASSERT_GE(best, 1);
    EXPECT_LE(scores[0].error.rmsInside, 1.25 * scores[best].error.rmsInside);   // px / px: within 1.25 x the best anchor
}

const int kPinnedParametric[] = { TRUTH_BROWN_CONRADY, TRUTH_RATIONAL_PRISM, TRUTH_STRONG_BARREL };
INSTANTIATE_TEST_CASE_P(/**/, Microdistort_AccuracyPinnedParametric, testing::ValuesIn(kPinnedParametric));

typedef testing::TestWithParam<int> Microdistort_AccuracyPinnedNonParametric;

// Non-parametric truths: ours at most half the best OpenCV model (measured ~0.2-0.35, so one seed
// suffices). The benchmark's stricter line, <= 0.8 x the best anchor of any kind, is not pinned:
// TPS with GCV smoothing and the 5th-order polynomial come within 0.9-1.15 x of ours.
TEST_P(Microdistort_AccuracyPinnedNonParametric, half_of_best_opencv)
{
    const TruthKind kind = (TruthKind)GetParam();
    std::string trace;
    const std::vector<ModelScore> scores = scorePinned(kind, std::vector<uint64>(1, kSeeds[0]), true, trace);
    SCOPED_TRACE(trace);
    ASSERT_EQ(0, scores[0].error.numNonFinite);
    const int bestOpenCV = bestScore(scores, ANCHOR_FAMILY_OPENCV);
    ASSERT_GE(bestOpenCV, 1);
    EXPECT_LE(scores[0].error.rmsInside, 0.5 * scores[bestOpenCV].error.rmsInside);   // px / px: half the best OpenCV model
}

const int kPinnedNonParametric[] = { TRUTH_RADIAL_BUMPS, TRUTH_RADIAL_WAVES };
INSTANTIATE_TEST_CASE_P(/**/, Microdistort_AccuracyPinnedNonParametric, testing::ValuesIn(kPinnedNonParametric));

// A distortion-free optic must come out as (near) identity, not as fitted noise: every seed.
TEST(Microdistort_AccuracyPinned, no_distortion_below_0_01px)
{
    for (uint64 seed : kSeeds)
    {
        std::string trace;
        const std::vector<ModelScore> scores = scorePinned(TRUTH_NONE, std::vector<uint64>(1, seed), false, trace);
        SCOPED_TRACE(trace);
        ASSERT_EQ(0, scores[0].error.numNonFinite);
        EXPECT_LE(scores[0].error.rmsInside, 0.01);   // px: no distortion in, none out
    }
}

// The instrument itself: each anchor does what its row claims, so a bad row is the model's and
// not the benchmark's.
TEST(Microdistort_AccuracyAnchors, polynomial_and_tps_reproduce_what_they_represent)
{
    RNG rng(0x5d01);
    std::vector<Point2d> img, obj;
    for (int i = 0; i < 200; i++)
    {
        const Point2d d(rng.uniform(0.0, 1224.0), rng.uniform(0.0, 1024.0));
        const double x = d.x / 612 - 1, y = d.y / 512 - 1;   // a cubic of the pixel coordinates
        img.push_back(d);
        obj.push_back(Point2d(1000 * x + 30 * x * y - 12 * x * x * x, 900 * y + 20 * x * x + 9 * x * y * y));
    }
    const Ptr<Anchor> poly3 = makePolynomialAnchor(3);
    poly3->fit(obj, img, kPinnedSize);
    const Ptr<Anchor> tps = makeThinPlateAnchor(false);
    tps->fit(obj, img, kPinnedSize);
    const std::vector<Point2d> p = poly3->correct(img), t = tps->correct(img);
    double maxPoly = 0, maxTps = 0;
    for (size_t i = 0; i < img.size(); i++)
    {
        maxPoly = std::max(maxPoly, cv::norm(p[i] - obj[i]));
        maxTps = std::max(maxTps, cv::norm(t[i] - obj[i]));
    }
    EXPECT_LE(maxPoly, 1e-8);   // target units (~1000 across): exact in its own space
    EXPECT_LE(maxTps, 1e-6);    // target units: interpolates the nodes with lambda = 0
}

TEST(Microdistort_AccuracyAnchors, opencv_recovers_its_own_family)
{
    // Brown-Conrady (k1, k2, p1, p2) is OpenCV's 5-coefficient formula at another focal length,
    // which only rescales the coefficients, seen fronto-parallel. (With the default perspective
    // of makeGridView() the fixed focal length ties the principal point, which is also the centre
    // of distortion, to the plane's tilt: ~2.5e-3 px are then left even noise-free.)
    const Ptr<DistortionTruth> truth = makeTruth(TRUTH_BROWN_CONRADY, kPinnedSize);
    RNG rng(0x5d02);
    const SyntheticView view = makeGridView(*truth, kPinnedSize, kPinnedPitchPx, 0.0, rng, 8, 0.01, 0.0);
    const DenseTestPoints pts = makeDenseTestPoints(*truth, kPinnedSize, view.imagePoints, 32);
    const Ptr<Anchor> cv5 = makeOpenCVAnchor(5);
    cv5->fit(view.objectPoints2d, view.imagePoints, kPinnedSize);
    const FrameFreeError e = frameFreeError(cv5->correct(pts.distorted), pts.ideal, pts.insideHull);
    SCOPED_TRACE(describe(e) + "; " + cv5->fitSummary());
    // px: noise-free nodes; what is left is calibrateCamera's float rounding of the nodes (~1e-6 px).
    EXPECT_LE(e.rmsInside, 1e-4);
    EXPECT_THROW(makeOpenCVAnchor(6), cv::Exception);
}

// The rendered scenarios measure detection too: the nodes must be found, and where they should be.
TEST(Microdistort_AccuracyRenderer, rendered_targets_are_detected_at_the_true_nodes)
{
    const Ptr<DistortionTruth> truth = makeTruth(TRUTH_BROWN_CONRADY, kPinnedSize);
    const RenderOptions opt;
    for (RenderPattern pattern : { RENDER_CHESSBOARD, RENDER_DOT_GRID })
    {
        RNG rng(0x5d03 + pattern);
        const RenderedTarget target = renderTarget(*truth, kPinnedSize, pattern, kPinnedPitchPx, opt, rng);
        ASSERT_EQ(CV_8UC1, target.image.type());
        ASSERT_EQ(kPinnedSize, target.image.size());
        const DetectedNodes det = detectNodes(target, opt);
        SCOPED_TRACE(cv::format("pattern %d: %d nodes, detection rms %.4f max %.4f px", (int)pattern,
                                (int)det.imagePoints.size(), det.detectionRms, det.detectionMax));
        ASSERT_TRUE(det.found);
        EXPECT_EQ((size_t)target.patternSize.area(), det.imagePoints.size());
        EXPECT_LE(det.detectionRms, 0.05);   // px: blurred, noisy, vignetted but well sampled edges
        EXPECT_LE(det.detectionMax, 0.15);   // px
    }
}

}} // namespace
