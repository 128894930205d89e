// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// Virtual strain, end to end on a small case: a speckle plate translated rigidly under a radial +
// bumps distortion, measured by subset DIC (the samples' dic_measurement.hpp) raw and corrected.
// The module's resampler must not add strain of its own, the correction at the points must be at
// least as good as the corrected images through cv::remap, and ours must beat OpenCV's model
// fitted on the same nodes. The full-size table is the accuracy benchmark's dic mode.

#include "test_precomp.hpp"
#include "support/anchors.hpp"
#include "support/truths.hpp"

#include "../samples/dic_measurement.hpp"
#include "../samples/speckle.hpp"

namespace opencv_test { namespace {

using cv::microdistort::GenericDistortion;

class Microdistort_DicStrain : public testing::Test
{
protected:
    void SetUp() override
    {
        truth = makeRadialBumpsTruth(size);
        RNG rng(4);
        plate = dic::makeSpecklePattern(cv::Size2d(size.width, size.height), rng);
        distortedPlane = InverseLattice(*truth, size, 4.0).idealOfPixels(size);
        reference = dic::renderSpeckle(plate, distortedPlane, Point2d(0, 0), 0.6, 0.5, rng);
        current = dic::renderSpeckle(plate, distortedPlane, shift, 0.6, 0.5, rng);
        options.searchMargin = 4;
        options.strainRadius = 6;
        raw = dic::measureDisplacements(reference, current, shift, options);
    }

    double strainOf(const dic::DicField& f) const
    {
        return dic::summarizeStrain(dic::computeStrain(f.positions, f.displacements, options.strainRadius)).worst;
    }

    //! Worst strain of DIC on both images resampled through map, the subsets reaching outside the source dropped.
    double strainThroughMap(const Mat& map, int interpolation) const
    {
        return strainOf(dic::measureThroughMap(reference, current, map, interpolation, shift, options));
    }

    const Size size = Size(1024, 768);
    const Point2d shift = Point2d(25, 15);
    Ptr<DistortionTruth> truth;
    dic::SpecklePattern plate;
    Mat distortedPlane, reference, current;
    dic::DicOptions options;
    dic::DicField raw;
};

TEST_F(Microdistort_DicStrain, the_bspline_resampler_adds_no_strain_of_its_own)
{
    RNG rng(7);
    const Mat identity = dic::identityPlaneMap(size);
    const Mat a = dic::renderSpeckle(plate, identity, Point2d(0, 0), 0.6, 0.5, rng);
    const Mat b = dic::renderSpeckle(plate, identity, shift, 0.6, 0.5, rng);
    const double control = strainOf(dic::measureDisplacements(a, b, shift, options));
    const double rawStrain = strainOf(raw);
    const Mat oracle = undistortionMap(*truth, size);
    const double bspline = strainThroughMap(oracle, cv::microdistort::INTER_CUBIC_BSPLINE);
    const double lanczos = strainThroughMap(oracle, INTER_LANCZOS4);
    // The truth's own map: what remains is the resampler's. Measured (microstrain): control 18,
    // remapBSpline 25, cv::remap INTER_LANCZOS4 40 (its 1/32 px rounding), raw images 344.
    EXPECT_GT(rawStrain, 10 * control);
    EXPECT_LE(bspline, 1.5 * control) << "control " << control;
    EXPECT_LT(bspline, lanczos);
}

TEST_F(Microdistort_DicStrain, ours_at_the_points_beats_remap_and_opencvs_model)
{
    RNG viewRng(5);
    const SyntheticView view = makeGridView(*truth, size, 64, 0.05, viewRng, 8, 0.01, 0.0);
    Ptr<GenericDistortion> model = GenericDistortion::create();
    model->fit(view.objectPoints, view.imagePoints, size);
    const Mat plane = model->getPlaneProjection(0, 64 / kTargetPitch);
    const double atPoints = strainOf(dic::correctField(raw, [&](const std::vector<Point2d>& d) {
        std::vector<Point2d> u;
        model->undistortPoints(d, u);
        perspectiveTransform(u, u, plane);
        return u;
    }));
    Mat map;
    model->initUndistortRectifyMap(size, CV_32FC2, map, noArray(), plane);
    const double cubic = strainThroughMap(map, INTER_CUBIC);
    const double bspline = strainThroughMap(map, cv::microdistort::INTER_CUBIC_BSPLINE);
    Ptr<Anchor> openCV = makeOpenCVAnchor(5);
    openCV->fit(view.objectPoints2d, view.imagePoints, size);
    const double openCVAtPoints = strainOf(dic::correctField(raw, [&](const std::vector<Point2d>& d) { return openCV->correct(d); }));
    // Measured (microstrain): ours at the points 98, through remapBSpline 99, through cv::remap
    // INTER_CUBIC 201; OpenCV's 5 coefficients at the points 154.
    EXPECT_LE(atPoints, cubic);
    EXPECT_LE(bspline, 1.1 * atPoints);
    EXPECT_LE(atPoints, 0.8 * openCVAtPoints);
}

}} // namespace opencv_test
