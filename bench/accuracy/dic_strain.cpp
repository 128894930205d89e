// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "dic_strain.hpp"

#include "support/anchors.hpp"
#include "support/truths.hpp"

#include "dic_measurement.hpp"
#include "speckle.hpp"

#include "opencv2/calib3d.hpp"
#include "opencv2/core/utils/filesystem.hpp"
#include "opencv2/imgproc.hpp"
#include "opencv2/microdistort.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <sstream>
#include <vector>

namespace mdbench {

namespace {

using namespace opencv_test;
using cv::microdistort::GenericDistortion;

//! A reference image of the plate and the image after its rigid translation.
struct ImagePair
{
    cv::Mat reference, current;
};

//! One row of the table.
struct StrainRow
{
    std::string label;
    dic::StrainSummary strain;
};

//! Distorted pixel -> corrected point, in the correction's own frame.
typedef std::function<std::vector<cv::Point2d>(const std::vector<cv::Point2d>&)> PointCorrection;

class DicBench
{
public:
    explicit DicBench(const DicStrainOptions& o) : o_(o), rng_(o.seed)
    {
        dic_.step = o.step;
        dic_.subsetRadius = o.subsetRadius;
        dic_.strainRadius = o.strainRadius;
        dic_.searchMargin = 4;
    }

    //! The plate seen through planeOfPixel (the plane point of every image pixel), before and after the shift.
    ImagePair render(const dic::SpecklePattern& plate, const cv::Mat& planeOfPixel)
    {
        ImagePair p;
        p.reference = dic::renderSpeckle(plate, planeOfPixel, cv::Point2d(0, 0), o_.psfSigma, o_.noiseGrey, rng_);
        p.current = dic::renderSpeckle(plate, planeOfPixel, o_.shift, o_.psfSigma, o_.noiseGrey, rng_);
        return p;
    }

    dic::DicField correlate(const ImagePair& p) const
    {
        return dic::measureDisplacements(p.reference, p.current, o_.shift, dic_);
    }

    dic::StrainSummary strain(const dic::DicField& f) const
    {
        return dic::summarizeStrain(dic::computeStrain(f.positions, f.displacements, dic_.strainRadius));
    }

    //! Point-level correction of the DIC field on the raw images.
    dic::StrainSummary strainAtPoints(const dic::DicField& raw, const PointCorrection& correct) const
    {
        return strain(dic::correctField(raw, correct));
    }

    //! Image-level correction through `map` (dic::measureThroughMap).
    dic::StrainSummary strainOfImages(const ImagePair& raw, const cv::Mat& map, int interpolation) const
    {
        return strain(dic::measureThroughMap(raw.reference, raw.current, map, interpolation, o_.shift, dic_));
    }

    const DicStrainOptions& options() const { return o_; }
    cv::RNG& rng() { return rng_; }

private:
    DicStrainOptions o_;
    dic::DicOptions dic_;
    cv::RNG rng_;
};

const char* interpolationName(int interpolation)
{
    switch (interpolation)
    {
    case cv::INTER_LINEAR: return "remap linear";
    case cv::INTER_CUBIC: return "remap cubic";
    case cv::INTER_LANCZOS4: return "remap lanczos4";
    default: return "remapBSpline";
    }
}

/** K calibration views through the truth. View 0 lies in the plate's plane (no perspective); the
    others are moved (a random phase) and turned and tilted a little more each. */
std::vector<SyntheticView> calibrationViews(const DistortionTruth& truth, const DicStrainOptions& o, int K, cv::RNG& rng)
{
    std::vector<SyntheticView> views;
    for (int k = 0; k < K; k++)
    {
        const double rotation = 0.01 + 0.04 * k, perspective = k == 0 ? 0.0 : 2e-6 * ((k % 3) - 1 + 0.5);
        views.push_back(makeGridView(truth, o.size, o.pitch, o.sigma, rng, 8, rotation, perspective));
    }
    return views;
}

cv::Ptr<GenericDistortion> fitOurs(const std::vector<SyntheticView>& views, cv::Size size,
                                   const GenericDistortion::Params& params = GenericDistortion::Params())
{
    std::vector<std::vector<cv::Point3f> > objects;
    std::vector<std::vector<cv::Point2d> > images;
    for (const SyntheticView& v : views)
    {
        objects.push_back(v.objectPoints);
        images.push_back(v.imagePoints);
    }
    cv::Ptr<GenericDistortion> model = GenericDistortion::create(params);
    model->fit(objects, images, size);
    return model;
}

PointCorrection oursAtPoints(const cv::Ptr<GenericDistortion>& model, const cv::Mat& P)
{
    return [model, P](const std::vector<cv::Point2d>& d) {
        std::vector<cv::Point2d> u;
        model->undistortPoints(d, u);
        if (!P.empty())
            cv::perspectiveTransform(u, u, P);
        return u;
    };
}

/** The homography from our ideal frame to the truth's, least squares over a grid of the image: the
    frame-free comparison's frame, which no user has (it needs the truth). */
cv::Mat truthFrame(const GenericDistortion& model, const DistortionTruth& truth, cv::Size size)
{
    std::vector<cv::Point2d> grid, ours, ideal;
    for (int y = 0; y < size.height; y += 32)
        for (int x = 0; x < size.width; x += 32)
            grid.push_back(cv::Point2d(x, y));
    model.undistortPoints(grid, ours);
    for (const cv::Point2d& d : grid)
        ideal.push_back(truth.undistort(d));
    return cv::findHomography(ours, ideal, 0);
}

//! The rows printed so far; the first is the control.
class StrainTable
{
public:
    double add(const std::string& label, const dic::StrainSummary& s)
    {
        rows_.push_back(StrainRow{label, s});
        const double control = rows_.front().strain.worst;
        std::printf("  %-58s %8.1f %8.1f %8.1f %8.1f %7.2f\n", label.c_str(), s.worst, s.rmsExx, s.rmsEyy, s.rmsExy,
                    s.worst / control);
        std::fflush(stdout);
        return s.worst;
    }

    //! The rows as CSV lines, each led by the seed.
    void writeCsv(std::ostream& csv, uint64 seed) const
    {
        for (const StrainRow& r : rows_)
            csv << seed << ",\"" << r.label << "\"," << r.strain.worst << "," << r.strain.rmsExx << ","
                << r.strain.rmsEyy << "," << r.strain.rmsExy << "," << r.strain.valid << "\n";
    }

private:
    std::vector<StrainRow> rows_;
};

//! What the checks compare, measured by the rows.
struct DicResults
{
    double control = 0, oracleBSpline = 0, oracleBest = 0, openCVBest = 1e300;
    double oursOneViewBest = 0, oursPointsOne = 0, oursCubicOne = 0;
    std::vector<double> oursByViews;   //!< each view count's best
    std::vector<double> quinticByViews;   //!< with the quintic lattice, at the points
};

/** The control (no distortion), the raw images, and the truth's own correction at the points and
    through its map with every interpolation: what any model is measured against. */
void referenceRows(DicBench& bench, const DistortionTruth& truth, const ImagePair& raw, const dic::DicField& rawField,
                   const dic::SpecklePattern& plate, StrainTable& table, DicResults& r)
{
    const cv::Size size = bench.options().size;
    r.control = table.add("control: no distortion", bench.strain(bench.correlate(bench.render(plate, dic::identityPlaneMap(size)))));
    table.add("raw distorted images", bench.strain(rawField));
    r.oracleBest = table.add("truth's correction at the points",
        bench.strainAtPoints(rawField, [&](const std::vector<cv::Point2d>& d) {
            std::vector<cv::Point2d> u;
            for (const cv::Point2d& p : d)
                u.push_back(truth.undistort(p));
            return u;
        }));
    const cv::Mat oracleMap = undistortionMap(truth, size);
    for (int interpolation : std::vector<int>{cv::INTER_LINEAR, cv::INTER_CUBIC, cv::INTER_LANCZOS4, cv::microdistort::INTER_CUBIC_BSPLINE})
    {
        const double s = table.add(std::string("truth's map, ") + interpolationName(interpolation),
                                   bench.strainOfImages(raw, oracleMap, interpolation));
        r.oracleBest = std::min(r.oracleBest, s);
        if (interpolation == cv::microdistort::INTER_CUBIC_BSPLINE)
            r.oracleBSpline = s;
    }
}

/** Ours from the first K views, at the points (in the fit's ideal frame and on view 0's plane) and
    through its map on view 0's plane (every interpolation for the first count, remapBSpline after). */
void oursRows(DicBench& bench, const DistortionTruth& truth, const std::vector<SyntheticView>& views, int K, bool first, const ImagePair& raw,
              const dic::DicField& rawField, StrainTable& table, DicResults& r)
{
    const DicStrainOptions& o = bench.options();
    const cv::Ptr<GenericDistortion> model = fitOurs(std::vector<SyntheticView>(views.begin(), views.begin() + K), o.size);
    const cv::Mat plane = model->getPlaneProjection(0, o.pitch / kTargetPitch);
    const std::string tag = cv::format("ours, %2d view%s, ", K, K == 1 ? " " : "s");
    double best = table.add(tag + "ideal frame, at the points", bench.strainAtPoints(rawField, oursAtPoints(model, cv::Mat())));
    const double points = table.add(tag + "plane of view 0, at the points", bench.strainAtPoints(rawField, oursAtPoints(model, plane)));
    best = std::min(best, points);
    if (first)   // diagnostic: what is left of ours in the truth's own frame, the error of the model itself
        table.add(tag + "truth's frame (diagnostic), at the points",
                  bench.strainAtPoints(rawField, oursAtPoints(model, truthFrame(*model, truth, o.size))));
    cv::Mat map;
    model->initUndistortRectifyMap(o.size, CV_32FC2, map, cv::noArray(), plane);
    const std::vector<int> interpolations = first
        ? std::vector<int>{cv::INTER_CUBIC, cv::INTER_LANCZOS4, cv::microdistort::INTER_CUBIC_BSPLINE}
        : std::vector<int>{cv::microdistort::INTER_CUBIC_BSPLINE};
    for (int interpolation : interpolations)
    {
        const double s = table.add(tag + "plane of view 0, " + interpolationName(interpolation),
                                   bench.strainOfImages(raw, map, interpolation));
        best = std::min(best, s);
        if (K == 1 && interpolation == cv::INTER_CUBIC)
            r.oursCubicOne = s;
    }
    if (K == 1)
    {
        r.oursOneViewBest = best;
        r.oursPointsOne = points;
    }
    r.oursByViews.push_back(best);
    // The quintic lattice's second derivatives are continuous where the thin plate's are
    // log-singular at its centres, and strain differentiates the correction.
    GenericDistortion::Params quintic;
    quintic.asymmetricKernel = cv::microdistort::RBF_QUINTIC;
    const cv::Ptr<GenericDistortion> smooth =
        fitOurs(std::vector<SyntheticView>(views.begin(), views.begin() + K), o.size, quintic);
    r.quinticByViews.push_back(table.add(tag + "quintic lattice, plane of view 0, at the points",
        bench.strainAtPoints(rawField, oursAtPoints(smooth, smooth->getPlaneProjection(0, o.pitch / kTargetPitch)))));
}

//! One check of the acceptance: what it asks, whether it holds, and the values compared.
struct Check
{
    std::string what;
    bool ok;
    std::string values;
};

std::vector<Check> checksOf(const DicResults& r, const std::vector<int>& counts)
{
    std::vector<Check> checks;
    checks.push_back(Check{"remapBSpline with the truth's map <= 1.5 x control", r.oracleBSpline <= 1.5 * r.control,
                           cv::format("%.1f against %.1f", r.oracleBSpline, r.control)});
    if (counts.front() == 1)
    {
        checks.push_back(Check{"ours from 1 view <= 0.5 x OpenCV's best", r.oursOneViewBest <= 0.5 * r.openCVBest,
                               cv::format("%.1f against %.1f (%.3f x)", r.oursOneViewBest, r.openCVBest,
                                          r.oursOneViewBest / r.openCVBest)});
        checks.push_back(Check{"ours at the points <= ours through remap cubic", r.oursPointsOne <= r.oursCubicOne,
                               cv::format("%.1f against %.1f", r.oursPointsOne, r.oursCubicOne)});
    }
    for (int quintic = 0; quintic < 2; quintic++)
    {
        const std::vector<double>& v = quintic ? r.quinticByViews : r.oursByViews;
        const std::string which = quintic ? "ours with the quintic lattice" : "ours";
        std::string values;
        bool falls = true;
        for (size_t i = 0; i < v.size(); i++)
        {
            values += cv::format("%s%.2f", i ? ", " : "", v[i]);
            falls = falls && (i == 0 || v[i] <= v[i - 1]);
        }
        checks.push_back(Check{which + " falls with the number of views", falls, values});
        checks.push_back(Check{cv::format("%s from %d views <= 2 x the truth's best", which.c_str(), counts.back()),
                               v.back() <= 2 * r.oracleBest, cv::format("%.1f against %.1f", v.back(), r.oracleBest)});
    }
    return checks;
}

std::vector<int> viewCounts(const std::string& list)
{
    std::vector<int> counts;
    std::stringstream ss(list);
    for (std::string item; std::getline(ss, item, ',');)
        counts.push_back(std::max(1, std::atoi(item.c_str())));
    CV_Assert(!counts.empty() && "dic mode: --views lists no view count");
    return counts;
}

/** One seed's table for the view counts of o.views: the plate, the image noise and the
    calibration views all follow o.seed. */
DicResults runSeed(const DicStrainOptions& o, const std::vector<int>& counts, std::ostream* csv)
{
    DicBench bench(o);
    const cv::Ptr<DistortionTruth> truth = makeRadialBumpsTruth(o.size);
    std::printf("\n== DIC virtual strain, seed %d: %s truth, %d x %d px, plate shifted by (%.1f, %.1f) px, image noise "
                "%.2f grey + 8 bits, PSF %.2f px; subsets %d px every %d px, strain windows %d px; calibration nodes "
                "every %.0f px, sigma %.3f px ==\n", (int)o.seed, truth->name().c_str(), o.size.width, o.size.height,
                o.shift.x, o.shift.y, o.noiseGrey, o.psfSigma, 2 * o.subsetRadius + 1, o.step,
                2 * o.strainRadius * o.step, o.pitch, o.sigma);
    std::printf("  %-58s %8s %8s %8s %8s %7s\n", "correction (worst component's RMS strain, microstrain)", "worst", "exx",
                "eyy", "exy", "/ctrl");
    const dic::SpecklePattern plate = dic::makeSpecklePattern(cv::Size2d(o.size.width, o.size.height), bench.rng());
    const ImagePair raw = bench.render(plate, InverseLattice(*truth, o.size, 4.0).idealOfPixels(o.size));
    const dic::DicField rawField = bench.correlate(raw);
    StrainTable table;
    DicResults r;
    referenceRows(bench, *truth, raw, rawField, plate, table, r);

    cv::RNG viewRng(o.seed + 1);
    const std::vector<SyntheticView> views =
        calibrationViews(*truth, o, *std::max_element(counts.begin(), counts.end()), viewRng);
    // OpenCV's single-view models on view 0's nodes, applied at the points (no resampling at all).
    for (int n : {5, 14})
    {
        cv::Ptr<Anchor> anchor = makeOpenCVAnchor(n);
        anchor->fit(views[0].objectPoints2d, views[0].imagePoints, o.size);
        r.openCVBest = std::min(r.openCVBest, table.add(cv::format("calibrateCamera %d coefficients, at the points", n),
            bench.strainAtPoints(rawField, [&](const std::vector<cv::Point2d>& d) { return anchor->correct(d); })));
    }
    for (size_t i = 0; i < counts.size(); i++)
        oursRows(bench, *truth, views, counts[i], i == 0, raw, rawField, table, r);
    if (csv)
        table.writeCsv(*csv, o.seed);
    return r;
}

} // namespace

int runDicStrain(const DicStrainOptions& o)
{
    CV_CheckGE(o.seeds, 1, "dic mode: at least one seed");
    std::ofstream csv;
    if (!o.out.empty())
    {
        cv::utils::fs::createDirectories(o.out);
        csv.open(cv::utils::fs::join(o.out, "dic_strain.csv"));
        csv << "seed,correction,worst_ue,exx_ue,eyy_ue,exy_ue,valid\n";
    }
    const std::vector<int> counts = viewCounts(o.views);
    std::vector<std::vector<Check> > bySeed;
    for (int k = 0; k < o.seeds; k++)
    {
        DicStrainOptions one = o;
        one.seed = o.seed + (uint64)k;
        bySeed.push_back(checksOf(runSeed(one, counts, csv.is_open() ? &csv : nullptr), counts));
        std::printf("checks, seed %d:\n", (int)one.seed);
        for (const Check& c : bySeed.back())
            std::printf("  [%s] %s: %s\n", c.ok ? "pass" : "FAIL", c.what.c_str(), c.values.c_str());
    }
    // Every seed is its own realisation of plate, noise and views: a check holds when it holds on each.
    int failed = 0;
    std::printf("\nchecks over seeds %d to %d:\n", (int)o.seed, (int)o.seed + o.seeds - 1);
    for (size_t i = 0; i < bySeed[0].size(); i++)
    {
        std::string failing;
        for (int k = 0; k < o.seeds; k++)
            if (!bySeed[k][i].ok)
                failing += cv::format("%s%d (%s)", failing.empty() ? "" : "; ", (int)o.seed + k, bySeed[k][i].values.c_str());
        failed += failing.empty() ? 0 : 1;
        std::printf("  [%s] %s%s\n", failing.empty() ? "pass" : "FAIL", bySeed[0][i].what.c_str(),
                    failing.empty() ? ", every seed" : (", fails on seed " + failing).c_str());
    }
    return failed;
}

} // namespace mdbench
