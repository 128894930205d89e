// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// Synthetic recovery: fit on grids seen through known fields, score with the frame-free error.

#include "test_precomp.hpp"
#include "support/frame_free_error.hpp"
#include "support/truths.hpp"

namespace opencv_test { namespace {

using cv::microdistort::GenericDistortion;

const double kPitchPx = 100;   // ~500 nodes on 2448 x 2048

struct Recovery
{
    Ptr<GenericDistortion> model;
    FrameFreeError error;
};

Recovery fitAndScore(const DistortionTruth& truth, double sigmaPx, uint64 seed,
                     const GenericDistortion::Params& params = GenericDistortion::Params(), double pitchPx = kPitchPx)
{
    const Size size = defaultTruthImageSize();
    RNG rng(seed);
    const SyntheticView view = makeGridView(truth, size, pitchPx, sigmaPx, rng);
    Recovery r;
    r.model = GenericDistortion::create(params);
    r.model->fit(view.objectPoints, view.imagePoints, size);
    r.error = frameFreeError(r.model, makeDenseTestPoints(truth, size, view.imagePoints));
    return r;
}

typedef testing::TestWithParam<int> Microdistort_FitRecoveryTruth;

// Truths the model must recover: radial with the COD off centre, radial + tangential, and
// radial + a smooth non-parametric field.
const int kRecoveryTruths[] = { TRUTH_RADIAL, TRUTH_BROWN_CONRADY, TRUTH_RADIAL_BUMPS };

TEST_P(Microdistort_FitRecoveryTruth, noise_free)
{
    const Ptr<DistortionTruth> truth = makeTruth((TruthKind)GetParam());
    const Recovery r = fitAndScore(*truth, 0.0, 0x1001);
    SCOPED_TRACE(truth->name() + ": " + describe(r.error) + "\n" + r.model->getFitReport());
    EXPECT_EQ(0, r.error.numNonFinite);
    EXPECT_LE(r.error.rmsInside, 1e-3);   // px: the model represents these fields (nearly) exactly
}

typedef testing::TestWithParam<int> Microdistort_FitRecoveryNoisy;

TEST_P(Microdistort_FitRecoveryNoisy, noisy_nodes)
{
    const Ptr<DistortionTruth> truth = makeTruth((TruthKind)GetParam());
    const Recovery r = fitAndScore(*truth, 0.05, 0x2002);
    SCOPED_TRACE(truth->name() + ": " + describe(r.error) + "\n" + r.model->getFitReport());
    EXPECT_EQ(0, r.error.numNonFinite);
    // px: sigma 0.05 on ~500 nodes; the noise floor of a ~20-parameter model is ~0.01 px.
    EXPECT_LE(r.error.rmsInside, 0.02);
    EXPECT_NEAR(r.model->getRMS(), 0.05 * std::sqrt(2.0), 0.02);   // residuals are the node noise
}

INSTANTIATE_TEST_CASE_P(/**/, Microdistort_FitRecoveryTruth, testing::ValuesIn(kRecoveryTruths));
// The non-parametric truth at this noise has its own tests below.
INSTANTIATE_TEST_CASE_P(/**/, Microdistort_FitRecoveryNoisy, testing::Values(TRUTH_RADIAL, TRUTH_BROWN_CONRADY));

// The bumps truth at sigma 0.05: measured 0.0236-0.0254 px over seeds, also with the COD fixed at
// its true value, and whatever the lattice (10x8 to 22x18) and k-fold or GCV. That is the floor of
// a smoothing-spline estimate of 0.5-0.85 px bumps 220-320 px wide from one node per 100 px, not
// a selection failure: a 0.02 px bound is below it on this truth. This guards the level reached.
const double kBumpsNoisyReachedPx = 0.03;

TEST(Microdistort_FitRecovery, noisy_bumps_level_reached)
{
    const Ptr<DistortionTruth> truth = makeTruth(TRUTH_RADIAL_BUMPS);
    const Recovery r = fitAndScore(*truth, 0.05, 0x2002);
    SCOPED_TRACE(describe(r.error) + "\n" + r.model->getFitReport());
    EXPECT_LE(r.error.rmsInside, kBumpsNoisyReachedPx);
}

// One view cannot tell a target that is not flat from the optic. Bumps as wide as the pitch are
// invisible to the coarse lattices, which do not help, and must still be found by a fine one
// (on seeds 3 and 7 every coarse size scores worse than no lattice).
TEST(Microdistort_FitRecovery, one_view_finds_local_structure_that_coarse_lattices_miss)
{
    const Ptr<DistortionTruth> truth = makeLocalBumpsTruth(defaultTruthImageSize(), 100, 0x10ca1);
    GenericDistortion::Params radialOnly;
    radialOnly.useAsymmetric = false;
    for (uint64 seed : { 3, 7 })
    {
        const Recovery automatic = fitAndScore(*truth, 0.05, seed);
        const Recovery radial = fitAndScore(*truth, 0.05, seed, radialOnly);
        SCOPED_TRACE(cv::format("seed %d: %.4f px, radial part alone %.4f px\n", (int)seed, automatic.error.rmsInside,
                                radial.error.rmsInside) + automatic.model->getFitReport());
        EXPECT_GT(automatic.model->getControlLattice().area(), 0);
        EXPECT_LT(automatic.error.rmsInside, 0.8 * radial.error.rmsInside);
    }
}

// The automatic lattice kernel is the quintic or the thin plate, whichever cross-validates better:
// on noisy smooth waves the quintic, on noisy bumps 100 px wide the thin plate (a finer lattice
// than the quintic can take; the thin plate was taken and better on 8 seeds of 8, by 5-14 %, and by
// 14 % on the seed used). Both better by cross-validation and by their true error.
TEST(Microdistort_FitRecovery, automatic_lattice_kernel_takes_the_better_one)
{
    const Size size = defaultTruthImageSize();
    const struct { Ptr<DistortionTruth> truth; double sigma; uint64 seed; int expected; } cases[] = {
        { makeTruth(TRUTH_RADIAL_WAVES), 0.02, 0x1001, cv::microdistort::RBF_QUINTIC },
        { makeLocalBumpsTruth(size, 100, 0x10ca1), 0.05, 5, cv::microdistort::RBF_THIN_PLATE } };
    for (const auto& c : cases)
    {
        const Ptr<DistortionTruth>& truth = c.truth;
        GenericDistortion::Params p;
        p.polynomialDegree = 0;   // the lattice only (on waves the polynomial field is better still)
        p.asymmetricKernel = cv::microdistort::RBF_AUTOMATIC;
        const Recovery automatic = fitAndScore(*truth, c.sigma, c.seed, p);
        ASSERT_EQ(cv::microdistort::RBF_AUTOMATIC, automatic.model->getParams().asymmetricKernel);
        p.asymmetricKernel = cv::microdistort::RBF_QUINTIC;
        const Recovery quintic = fitAndScore(*truth, c.sigma, c.seed, p);
        p.asymmetricKernel = cv::microdistort::RBF_THIN_PLATE;
        const Recovery thinPlate = fitAndScore(*truth, c.sigma, c.seed, p);
        SCOPED_TRACE(cv::format("%s, sigma %.2f: automatic %.6f px (kernel %d), quintic %.6f, thin plate %.6f", truth->name().c_str(),
                                c.sigma, automatic.error.rmsInside, automatic.model->getAsymmetricKernel(),
                                quintic.error.rmsInside, thinPlate.error.rmsInside));
        ASSERT_EQ(c.expected, automatic.model->getAsymmetricKernel());
        const Recovery& same = c.expected == cv::microdistort::RBF_QUINTIC ? quintic : thinPlate;
        const Recovery& other = c.expected == cv::microdistort::RBF_QUINTIC ? thinPlate : quintic;
        // As good as the kernel alone (the second kernel is screened at the first one's
        // parameters, not searched from scratch), and clearly better than the other.
        EXPECT_LE(automatic.error.rmsInside, 1.05 * same.error.rmsInside);
        EXPECT_LT(automatic.error.rmsInside, 0.9 * other.error.rmsInside);
    }

    // With the lattice fixed, the choice is made at that lattice.
    const Ptr<DistortionTruth> waves = makeTruth(TRUTH_RADIAL_WAVES);
    GenericDistortion::Params p;
    p.controlLattice = Size(6, 5);
    p.asymmetricKernel = cv::microdistort::RBF_AUTOMATIC;
    const Recovery automatic = fitAndScore(*waves, 0.02, 0x1001, p);
    p.asymmetricKernel = cv::microdistort::RBF_QUINTIC;
    const Recovery quintic = fitAndScore(*waves, 0.02, 0x1001, p);
    p.asymmetricKernel = cv::microdistort::RBF_THIN_PLATE;
    const Recovery thinPlate = fitAndScore(*waves, 0.02, 0x1001, p);
    SCOPED_TRACE(cv::format("fixed 6x5: automatic %.6f px (kernel %d), quintic %.6f, thin plate %.6f",
                            automatic.error.rmsInside, automatic.model->getAsymmetricKernel(),
                            quintic.error.rmsInside, thinPlate.error.rmsInside));
    EXPECT_EQ(Size(6, 5), automatic.model->getControlLattice());
    EXPECT_EQ(cv::microdistort::RBF_QUINTIC, automatic.model->getAsymmetricKernel());
    EXPECT_LE(automatic.error.rmsInside, 1.05 * quintic.error.rmsInside);
}

TEST(Microdistort_FitRecovery, quintic_radial_part_is_exact_for_brown_and_converges_on_smooth_profiles)
{
    const Size size = defaultTruthImageSize();
    const Point2d c(0.5 * (size.width - 1) + 20, 0.5 * (size.height - 1) + 10);
    const double s = 0.5 * std::hypot((double)size.width, (double)size.height);
    GenericDistortion::Params p;
    p.useAsymmetric = false;
    p.estimateCenter = false;
    p.fixedCenter = c;
    // k1 rho^3 + k2 rho^5 about the COD: two quintic radii hold it exactly.
    p.radialKernel = cv::microdistort::RBF_QUINTIC;
    p.numControlRadii = 2;
    const Ptr<DistortionTruth> brown = makeOpenCVModelTruth("k1, k2", c, s, { -0.2, 0.05 });
    const Recovery exact = fitAndScore(*brown, 0.0, 0x1001, p);
    SCOPED_TRACE(describe(exact.error) + "\n" + exact.model->getFitReport());
    EXPECT_LE(exact.error.rmsInside, 1e-6);

    // An equidistant lens of 100 degrees diagonal: the nodes determine 8 quintic radii, and their
    // spline fits far closer than the cubic's.
    const Ptr<DistortionTruth> fisheye = makeEquidistantTruth("equidistant 100 deg", c, s / (50 * CV_PI / 180));
    p.numControlRadii = 8;
    const Recovery quintic = fitAndScore(*fisheye, 0.0, 0x1001, p);
    p.radialKernel = cv::microdistort::RBF_CUBIC;
    const Recovery cubic = fitAndScore(*fisheye, 0.0, 0x1001, p);
    SCOPED_TRACE(cv::format("quintic %.2e px, cubic %.2e px", quintic.error.rmsInside, cubic.error.rmsInside) + "\n" +
                 quintic.model->getFitReport());
    EXPECT_EQ(std::string::npos, quintic.model->getFitReport().find("rank-deficient"));
    EXPECT_LE(quintic.error.rmsInside, 0.1 * cubic.error.rmsInside);
}

TEST(Microdistort_FitRecovery, polynomial_field_is_taken_where_it_fits_better)
{
    // Waves (under 1.3 periods over the image) are a polynomial's field at low noise; bumps are a
    // lattice's at any noise, and at sigma 0.1 on waves the field's gain is not worth its free
    // parameters. Where it is not taken the selection is the lattice-only one. The margin falls
    // with the number of nodes: at a pitch of 60 px (1 358 nodes) a field that scores 0.66 %
    // better has 0.88 times the lattice's error and is taken; at sigma 0.1 and 500 nodes one that
    // scores 0.27 % better has 1.09 times its error and is not.
    const struct { TruthKind kind; double sigma; double pitch; uint64 seed; bool taken; } cases[] = {
        { TRUTH_RADIAL_WAVES, 0.02, kPitchPx, 0x1001, true }, { TRUTH_RADIAL_WAVES, 0.1, kPitchPx, 0x1001, false },
        { TRUTH_RADIAL_BUMPS, 0.02, kPitchPx, 0x1001, false }, { TRUTH_RADIAL_WAVES, 0.02, 60, 0x1001 + 3 * 7919, true },
        { TRUTH_RADIAL_WAVES, 0.1, kPitchPx, 0x1001 + 10 * 7919, false } };
    for (const auto& c : cases)
    {
        const Ptr<DistortionTruth> truth = makeTruth(c.kind);
        GenericDistortion::Params p;
        ASSERT_EQ(-1, p.polynomialDegree);   // automatic by default
        const Recovery automatic = fitAndScore(*truth, c.sigma, c.seed, p, c.pitch);
        p.polynomialDegree = 0;
        const Recovery lattice = fitAndScore(*truth, c.sigma, c.seed, p, c.pitch);
        SCOPED_TRACE(cv::format("%s, sigma %.2f, pitch %.0f px: automatic %.6f px (degree %d), lattice only %.6f px (%dx%d)",
                                truth->name().c_str(), c.sigma, c.pitch, automatic.error.rmsInside,
                                automatic.model->getPolynomialDegree(), lattice.error.rmsInside,
                                lattice.model->getControlLattice().width, lattice.model->getControlLattice().height));
        EXPECT_EQ(0, lattice.model->getPolynomialDegree());
        if (c.taken)
        {
            EXPECT_GE(automatic.model->getPolynomialDegree(), 3);
            EXPECT_EQ(Size(), automatic.model->getControlLattice());
            EXPECT_LT(automatic.error.rmsInside, 0.95 * lattice.error.rmsInside);
        }
        else
        {
            EXPECT_EQ(0, automatic.model->getPolynomialDegree());
            EXPECT_NEAR(lattice.error.rmsInside, automatic.error.rmsInside, 1e-12);
        }
    }

    // A fixed degree is fitted as asked, in place of the lattice.
    const Ptr<DistortionTruth> waves = makeTruth(TRUTH_RADIAL_WAVES);
    GenericDistortion::Params p;
    p.polynomialDegree = 4;
    const Recovery fixed = fitAndScore(*waves, 0.02, 0x1001, p);
    EXPECT_EQ(4, fixed.model->getPolynomialDegree());
    EXPECT_EQ(Size(), fixed.model->getControlLattice());
    EXPECT_EQ(4, fixed.model->getParams().polynomialDegree);
    EXPECT_LT(fixed.error.rmsInside, 0.03);   // px, measured 0.017: most of the waves' 0.5 px, if not as well as degree 6
}

// A dozen nodes (pitch 600 px: 4 x 3) leave the corners far beyond the nodes and few residuals to
// cross-validate with. Before the chosen model had to be lens-like and leave 8 residual degrees of
// freedom, these seeds folded (brown_conrady: 53 of the 5070 test points without an undistorted
// position, bumps: 648) or took a degree-3 field with 2 residuals to spare, 4.8 px off inside the
// hull (waves).
TEST(Microdistort_FitRecovery, a_dozen_nodes_give_a_lens_over_the_whole_image)
{
    struct Case
    {
        TruthKind truth;
        uint64 seed;
        double maxInside;   // px: the radial part from 12 nodes; bumps: their 0.5-0.85 px barely seen
    };
    const Case cases[] = { { TRUTH_BROWN_CONRADY, 0x5eed, 0.1 }, { TRUTH_RADIAL_BUMPS, 0x5eed, 0.3 },
                           { TRUTH_RADIAL_WAVES, 0x5eee, 0.1 } };
    for (const Case& c : cases)
    {
        const Ptr<DistortionTruth> truth = makeTruth(c.truth);
        const Recovery r = fitAndScore(*truth, 0.05, c.seed, GenericDistortion::Params(), 600);
        SCOPED_TRACE(truth->name() + ": " + describe(r.error) + "\n" + r.model->getFitReport());
        EXPECT_EQ(0, r.error.numNonFinite);
        EXPECT_LE(r.error.rmsInside, c.maxInside);
        EXPECT_EQ(std::string::npos, r.model->getFitReport().find("not lens-like over the image"));
    }
}

TEST(Microdistort_FitRecovery, center_of_distortion)
{
    // Pure radial fields with corner distortion >= 3 px: the COD is identifiable to < 1 px. The
    // true CODs are those documented in test_truths.hpp: image centre + offset * half-diagonal.
    const Size size = defaultTruthImageSize();
    const Point2d centre(0.5 * (size.width - 1), 0.5 * (size.height - 1));
    const double s = 0.5 * std::hypot((double)size.width, (double)size.height);
    const struct { TruthKind kind; Point2d offset; } cases[] = {
        { TRUTH_RADIAL, Point2d(0.08, -0.07) }, { TRUTH_STRONG_BARREL, Point2d(0.25, -0.19) } };
    for (const auto& c : cases)
    {
        const Ptr<DistortionTruth> truth = makeTruth(c.kind);
        const std::vector<double> corners = cornerMagnitudes(*truth, size);
        ASSERT_GE(*std::max_element(corners.begin(), corners.end()), 3.0);
        const Point2d expected = centre + c.offset * s;
        ASSERT_LT(cv::norm(truth->distort(expected) - expected), 1e-9);   // the COD is a fixed point
        const Recovery r = fitAndScore(*truth, 0.0, 0x3003);
        SCOPED_TRACE(truth->name() + "\n" + r.model->getFitReport());
        EXPECT_FALSE(r.model->isCenterFallback());
        EXPECT_LE(cv::norm(r.model->getCenter() - expected), 1.0);   // px

        // Under sigma = 0.05 px noise on ~500 nodes the COD is determined only to a few px (its
        // shift is a thin-prism term up to a homography): the error must agree with the reported
        // standard deviation, and that deviation must show a COD that is actually determined.
        const Recovery n = fitAndScore(*truth, 0.05, 0x3004);
        SCOPED_TRACE(n.model->getFitReport());
        const Point2d sd = n.model->getCenterStdDev(), e = n.model->getCenter() - expected;
        EXPECT_GT(sd.x, 0.0);
        EXPECT_GT(sd.y, 0.0);
        EXPECT_LE(std::max(sd.x, sd.y), 6.0);       // px
        EXPECT_LE(std::abs(e.x), 4 * sd.x);         // 4 sigma
        EXPECT_LE(std::abs(e.y), 4 * sd.y);
    }
}

// 16 000 nodes in row-major order, 160 to a row: a subsample that took every 16th node would keep
// every 16th column, and the nodes nearest a point would all lie on one of them.
TEST(Microdistort_FitRecovery, a_dense_grid_in_row_order_fits)
{
    const Size size = defaultTruthImageSize();
    const Ptr<DistortionTruth> truth = makeTruth(TRUTH_DIVISION);
    const int cols = 160, rows = 100;
    const double pitchPx = 14;
    RNG rng(0xde05e);
    std::vector<Point2d> target, image;
    for (int r = 0; r < rows; r++)
        for (int c = 0; c < cols; c++)
        {
            const Point2d u(0.5 * size.width + pitchPx * (c - 0.5 * (cols - 1)),
                            0.5 * size.height + pitchPx * (r - 0.5 * (rows - 1)));
            target.push_back(Point2d(c, r) * kTargetPitch);
            image.push_back(truth->distort(u) + Point2d(rng.gaussian(0.05), rng.gaussian(0.05)));
        }
    const Ptr<GenericDistortion> model = GenericDistortion::create();
    ASSERT_NO_THROW(model->fit(target, image, size));
    const FrameFreeError error = frameFreeError(model, makeDenseTestPoints(*truth, size, image));
    SCOPED_TRACE(describe(error) + "\n" + model->getFitReport());
    EXPECT_TRUE(model->isReliable());
    EXPECT_LE(error.rmsInside, 0.01);   // px: 16 000 nodes at 0.05 px of noise
}

TEST(Microdistort_FitRecovery, no_distortion_in_no_distortion_out)
{
    const Ptr<DistortionTruth> truth = makeTruth(TRUTH_NONE);
    const Recovery r = fitAndScore(*truth, 0.05, 0x4004);
    SCOPED_TRACE(describe(r.error) + "\n" + r.model->getFitReport());
    // px: no pixel of the image, corners included, may be moved by more than this.
    EXPECT_LE(r.error.maxAll, 0.02);
}

TEST(Microdistort_FitRecovery, several_views_beat_the_best_single_view)
{
    const Ptr<DistortionTruth> truth = makeTruth(TRUTH_BROWN_CONRADY);
    const Size size = defaultTruthImageSize();
    RNG rng(0x5005);
    std::vector<std::vector<Point3f> > objs;
    std::vector<std::vector<Point2d> > imgs;
    std::vector<Point2d> allNodes;
    double bestSingle = std::numeric_limits<double>::infinity();
    const DenseTestPoints* dense = nullptr;
    DenseTestPoints densePts;
    for (int v = 0; v < 3; v++)
    {
        // Tilted target: different rotations and perspective for each view.
        const SyntheticView view = makeGridView(*truth, size, kPitchPx, 0.05, rng, 8, 0.01 + 0.15 * v, 2e-6 + 1.5e-5 * v);
        objs.push_back(view.objectPoints);
        imgs.push_back(view.imagePoints);
        allNodes.insert(allNodes.end(), view.imagePoints.begin(), view.imagePoints.end());
        if (v == 0)
        {
            densePts = makeDenseTestPoints(*truth, size, view.imagePoints);
            dense = &densePts;
        }
        Ptr<GenericDistortion> single = GenericDistortion::create();
        single->fit(view.objectPoints, view.imagePoints, size);
        bestSingle = std::min(bestSingle, frameFreeError(single, *dense).rmsInside);
    }
    Ptr<GenericDistortion> multi = GenericDistortion::create();
    multi->fit(objs, imgs, size);
    ASSERT_EQ(3, multi->getNumViews());
    for (int v = 1; v < 3; v++)   // the tilts differ, so must the homographies
        EXPECT_GT(cvtest::norm(multi->getHomography(v), multi->getHomography(0), NORM_INF), 1e-3);
    const FrameFreeError e = frameFreeError(multi, *dense);
    SCOPED_TRACE(describe(e) + "\n" + multi->getFitReport());
    EXPECT_LE(e.rmsInside, bestSingle);
}

}} // namespace
