// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// Accuracy benchmark of cv::microdistort::GenericDistortion: the model and its
// alternatives (OpenCV's calibrateCamera with 5/8/12/14 coefficients, polynomial warps, thin-plate
// splines; test/anchors.hpp) fitted on the same nodes in the same run and scored with the
// frame-free error (test/test_frame_free_error.hpp) on known distortion fields
// (test/test_truths.hpp). Modes (--mode, comma-separated):
//   table     truth x model table (RMS inside the node hull / over the whole image) at --sigma, --pitch
//   sweeps    the paper's experiments: error vs number of control radii, vs control lattice, vs sigma
//   rendered  chessboard and dot-grid images rendered through each truth (test/test_renderer.hpp),
//             detected (OpenCV's detectors; dot centres refined by cv::microdistort::refineDotCenters,
//             and scored unrefined too), so detection error is part of the measurement
//   all       all of the above
//   stress    (only when named) families of optics and node sets beyond the truths (stress.hpp),
//             --trials seeds a cell (at least 8), --families to choose
//   real      (only when named) the shared real dot grids (--data), 5-fold cross-validation of ours
//             and every anchor on the module's own detection (real_data.hpp)
//   dic       (only when named) virtual strain of image correlation on a rigidly translated speckle
//             plate, raw and corrected each way, from 1 to --views calibration views, --trials seeds
//             from --seed, each checked (dic_strain.hpp)
// Everything printed is also written as CSV (and the sweeps as PNG plots) into --out.

#include "support/anchors.hpp"
#include "support/frame_free_error.hpp"
#include "support/renderer.hpp"
#include "support/truths.hpp"
#include "plot.hpp"
#include "dic_strain.hpp"
#include "real_data.hpp"
#include "stress.hpp"

#include "opencv2/core.hpp"
#include "opencv2/core/utility.hpp"
#include "opencv2/core/utils/filesystem.hpp"
#include "opencv2/imgcodecs.hpp"
#include "opencv2/microdistort.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace {

using namespace opencv_test;
using cv::microdistort::GenericDistortion;
using mdbench::PlotMarker;
using mdbench::PlotSeries;
using mdbench::PlotSpec;

const char* keys =
    "{ help h       |          | print this help }"
    "{ mode         | table    | comma-separated: table, sweeps, rendered, all (= those three), stress, real, dic }"
    "{ data         | ../shared/data | real mode: the shared data folder (dot-grids/) }"
    "{ images       | all      | real mode: all, or comma-separated dot-grid file names }"
    "{ families     | all      | stress families: all, or comma-separated radial, centre, decentring, outliers, density, coverage, local, smooth }"
    "{ sigma        | 0.05     | node noise sigma for table and the radii/lattice sweeps, px }"
    "{ pitch        | 100      | grid pitch, px (60, 100 and 160 are the sweeps' densities) }"
    "{ width        | 2448     | image width, px }"
    "{ height       | 2048     | image height, px }"
    "{ truths       | all      | truths of the table and rendered modes: all, or comma-separated names }"
    "{ sweep_truths | brown_conrady,radial_bumps,radial_waves | truths of the sweeps }"
    "{ trials       | 1        | noise realisations per table cell and rendered scenario (metrics averaged); dic mode: seeds, each checked }"
    "{ views        | 1,2,4,8,16 | dic mode: calibration view counts }"
    "{ strain_radius | 8       | dic mode: strain windows of 2 m x 10 px (DIC grid step 10 px) }"
    "{ seed         | 4        | base random seed }"
    "{ out o        | accuracy_out | output directory (created if missing) }"
    "{ save_images  | false    | also write the rendered calibration images }";

//! Command-line settings.
struct Config
{
    cv::Size size;
    double pitch, sigma;
    int trials;
    uint64 seed;
    std::string out;
    std::vector<TruthKind> truths, sweepTruths;
    bool saveImages;
};

//! Wall time since a cv::getTickCount() value, s.
double seconds(int64 since) { return (cv::getTickCount() - since) / cv::getTickFrequency(); }

//! Items of a comma-separated list.
std::vector<std::string> splitList(const std::string& s)
{
    std::vector<std::string> items;
    std::stringstream ss(s);
    std::string item;
    while (std::getline(ss, item, ','))
        if (!item.empty())
            items.push_back(item);
    return items;
}

//! "all" or comma-separated truth names (DistortionTruth::name()) -> kinds.
std::vector<TruthKind> parseTruths(const std::string& list, cv::Size size)
{
    if (list == "all")
        return allTruthKinds();
    std::vector<TruthKind> kinds;
    for (const std::string& name : splitList(list))
    {
        bool found = false;
        for (TruthKind k : allTruthKinds())
            if (makeTruth(k, size)->name() == name)
            {
                kinds.push_back(k);
                found = true;
            }
        if (!found)
            CV_Error(cv::Error::StsBadArg, "unknown truth '" + name + "'");
    }
    return kinds;
}

//! The scores of every model on one scenario; scores[0] is ours.
struct Scenario
{
    std::string label;
    std::vector<ModelScore> scores;
    std::string note;
};

//! Deterministic seed per (truth, trial): the same noise pattern (scaled) at every sigma.
uint64 scenarioSeed(const Config& c, int truth, int trial) { return c.seed * 1000003ULL + (uint64)truth * 7919ULL + (uint64)trial; }

//! One synthetic view of a truth (makeGridView, 8 px border), ours fitted with @p params, optionally every anchor.
Scenario runSynthetic(const Config& c, TruthKind kind, double sigma, int trial, const GenericDistortion::Params& params,
                      bool withAnchors, cv::Ptr<GenericDistortion>* model = nullptr)
{
    const cv::Ptr<DistortionTruth> truth = makeTruth(kind, c.size);
    cv::RNG rng(scenarioSeed(c, kind, trial));
    const SyntheticView view = makeGridView(*truth, c.size, c.pitch, sigma, rng, 8);
    const DenseTestPoints pts = makeDenseTestPoints(*truth, c.size, view.imagePoints, 32);
    Scenario s;
    s.label = truth->name();
    s.note = cv::format("%d nodes", (int)view.imagePoints.size());
    s.scores.push_back(scoreGenericDistortion(params, view.objectPoints, view.imagePoints, c.size, pts, model));
    if (withAnchors)
    {
        const std::vector<ModelScore> a = scoreAnchors(view.objectPoints2d, view.imagePoints, c.size, pts);
        s.scores.insert(s.scores.end(), a.begin(), a.end());
    }
    return s;
}

//! Mean of the RMS values and fit times over trials, max of the max values.
Scenario aggregate(const std::vector<Scenario>& trials)
{
    Scenario s = trials[0];
    for (size_t m = 0; m < s.scores.size(); m++)
    {
        FrameFreeError& e = s.scores[m].error;
        double rmsIn = 0, rmsAll = 0, t = 0;
        for (const Scenario& tr : trials)
        {
            const FrameFreeError& f = tr.scores[m].error;
            rmsIn += f.rmsInside;
            rmsAll += f.rmsAll;
            t += tr.scores[m].fitSeconds;
            e.maxInside = std::max(e.maxInside, f.maxInside);
            e.maxAll = std::max(e.maxAll, f.maxAll);
        }
        e.rmsInside = rmsIn / trials.size();
        e.rmsAll = rmsAll / trials.size();
        s.scores[m].fitSeconds = t / trials.size();
    }
    if (trials.size() > 1)
        s.note += cv::format(", mean of %d trials (summary of trial 0)", (int)trials.size());
    return s;
}

//! The truths with a non-parametric asymmetric part (held to the stricter checks: <= 0.5 x the best OpenCV model, <= 0.8 x the best anchor).
bool isNonParametric(const std::string& truth) { return truth == "radial_bumps" || truth == "radial_waves"; }

//! The acceptance checks on one scenario.
struct Verdict
{
    int bestAnchor, bestOpenCV;
    double ratioAnchor, ratioOpenCV, ratioAllInside;
    bool okAnchor;       // ours <= 1.25 x best anchor (rendered: <= 1 x)
    bool okNonParamCV;   // non-parametric truths: <= 0.5 x best OpenCV
    bool okNonParamAny;  // non-parametric truths: <= 0.8 x best anchor
    bool okNone;         // no distortion: <= 0.01 px
    bool okWhole;        // whole image <= 1.5 x inside
};

//! Evaluates the checks; @p anchorFactor is 1.25 (synthetic grids) or 1 (rendered images).
Verdict judge(const Scenario& s, double anchorFactor)
{
    Verdict v;
    const double ours = s.scores[0].error.rmsInside;
    v.bestAnchor = bestScore(s.scores, ANCHOR_FAMILY_ANY);
    v.bestOpenCV = bestScore(s.scores, ANCHOR_FAMILY_OPENCV);
    v.ratioAnchor = ours / s.scores[v.bestAnchor].error.rmsInside;
    v.ratioOpenCV = ours / s.scores[v.bestOpenCV].error.rmsInside;
    v.ratioAllInside = s.scores[0].error.rmsAll / ours;
    v.okAnchor = v.ratioAnchor <= anchorFactor;
    v.okNonParamCV = !isNonParametric(s.label) || v.ratioOpenCV <= 0.5;
    v.okNonParamAny = !isNonParametric(s.label) || v.ratioAnchor <= 0.8;
    v.okNone = s.label != "none" || ours <= 0.01;
    v.okWhole = v.ratioAllInside <= 1.5;
    return v;
}

/** Prints the truth x model table (models as rows, scenarios as columns, "RMS inside/whole",
    '*' = best anchor of the column) and the per-scenario verdicts: for synthetic
    grids all its checks, for rendered images its one check there (ours <= best anchor; the
    rendered pattern lies inside the image, so the whole-image figure is mostly extrapolation).
    Returns the number of failed checks. */
int printTable(const std::string& title, const std::vector<Scenario>& rows, bool rendered)
{
    const double anchorFactor = rendered ? 1.0 : 1.25;
    std::printf("\n=== %s ===\nRMS px, inside the node hull / whole image; * = best anchor of the truth; "
                "-5it rows: the opencv fits above undistorted with OpenCV's default 5 iterations (diagnostic, not an anchor)\n",
                title.c_str());
    std::printf("%-13s", "model");
    for (const Scenario& s : rows) std::printf(" %16s", s.label.c_str());
    std::printf("\n");
    std::vector<int> best;
    for (const Scenario& s : rows) best.push_back(bestScore(s.scores, ANCHOR_FAMILY_ANY));
    for (size_t m = 0; m < rows[0].scores.size(); m++)
    {
        std::printf("%-13s", rows[0].scores[m].model.c_str());
        for (size_t r = 0; r < rows.size(); r++)
        {
            const FrameFreeError& e = rows[r].scores[m].error;
            std::printf(" %7.4f/%7.4f%s", e.rmsInside, e.rmsAll, (int)m == best[r] ? "*" : " ");
        }
        std::printf("\n");
    }
    std::printf("\n%-14s %-8s %-17s %-10s %-17s %-11s %-7s %s\n", "truth", "ours", "best anchor", "ours/best", "best OpenCV",
                "ours/bestCV", "all/in", "checks");
    int failed = 0;
    for (const Scenario& s : rows)
    {
        const Verdict v = judge(s, anchorFactor);
        std::string checks;
        auto check = [&](bool ok, const std::string& what) {
            checks += (ok ? "ok " : "FAIL ") + what + "  ";
            failed += ok ? 0 : 1;
        };
        check(v.okAnchor, cv::format("<=%.3gxbest", anchorFactor));
        if (!rendered)
        {
            if (isNonParametric(s.label))
            {
                check(v.okNonParamCV, "<=0.5xbestCV");
                check(v.okNonParamAny, "<=0.8xbest");
            }
            if (s.label == "none")
                check(v.okNone, "<=0.01px");
            check(v.okWhole, "all<=1.5xin");
        }
        std::printf("%-14s %-8.4f %-8s %-8.4f %-10.2f %-8s %-8.4f %-11.2f %-7.2f %s\n", s.label.c_str(),
                    s.scores[0].error.rmsInside, s.scores[v.bestAnchor].model.c_str(), s.scores[v.bestAnchor].error.rmsInside,
                    v.ratioAnchor, s.scores[v.bestOpenCV].model.c_str(), s.scores[v.bestOpenCV].error.rmsInside,
                    v.ratioOpenCV, v.ratioAllInside, checks.c_str());
    }
    std::printf("\nours per truth: fit time and automatic choices\n");
    for (const Scenario& s : rows)
        std::printf("  %-14s %6.1f s  %s; %s\n", s.label.c_str(), s.scores[0].fitSeconds, s.scores[0].summary.c_str(), s.note.c_str());
    double anchorTime = 0;
    for (const Scenario& s : rows)
        for (size_t m = 1; m < s.scores.size(); m++) anchorTime += s.scores[m].fitSeconds;
    std::printf("anchors: %.1f s of fitting in total; %d check(s) failed\n", anchorTime, failed);
    std::fflush(stdout);
    return failed;
}

//! CSV field in double quotes.
std::string csvQuote(const std::string& s)
{
    std::string q = "\"";
    for (char ch : s) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
    return q + "\"";
}

//! One CSV row per scenario and model; @p extra adds one column (@p extraHeader) per scenario.
void writeScenariosCsv(const std::string& path, const std::vector<Scenario>& rows, const std::string& extraHeader,
                       const std::vector<std::string>& extra)
{
    std::ofstream f(path.c_str());
    f << "scenario," << (extraHeader.empty() ? "" : extraHeader + ",")
      << "model,family,rms_inside,max_inside,rms_all,max_all,n_inside,n_all,non_finite,fit_seconds,summary,note\n";
    for (size_t r = 0; r < rows.size(); r++)
        for (const ModelScore& m : rows[r].scores)
        {
            const FrameFreeError& e = m.error;
            f << rows[r].label << "," << (extraHeader.empty() ? "" : extra[r] + ",") << m.model << "," << m.family << ","
              << cv::format("%.6g,%.6g,%.6g,%.6g,%d,%d,%d,%.3f,", e.rmsInside, e.maxInside, e.rmsAll, e.maxAll,
                            e.numInside, e.numAll, e.numNonFinite, m.fitSeconds)
              << csvQuote(m.summary) << "," << csvQuote(rows[r].note) << "\n";
        }
    std::printf("wrote %s\n", path.c_str());
}

//! Path inside the output directory.
std::string join(const Config& c, const std::string& file) { return cv::utils::fs::join(c.out, file); }

//! Mode "table": every truth at --sigma and --pitch.
void runTable(const Config& c)
{
    const int64 t0 = cv::getTickCount();
    std::vector<Scenario> rows;
    for (TruthKind k : c.truths)
    {
        std::vector<Scenario> trials;
        for (int t = 0; t < c.trials; t++)
            trials.push_back(runSynthetic(c, k, c.sigma, t, GenericDistortion::Params(), true));
        rows.push_back(aggregate(trials));
        std::printf("  %-14s done (%.0f s so far)\n", rows.back().label.c_str(), seconds(t0));
        std::fflush(stdout);
    }
    printTable(cv::format("synthetic grid, sigma %.3g px, pitch %.3g px, %dx%d", c.sigma, c.pitch, c.size.width, c.size.height),
               rows, false);
    writeScenariosCsv(join(c, cv::format("table_sigma%g_pitch%g.csv", c.sigma, c.pitch)), rows, "", {});
    std::printf("table: %.0f s\n", seconds(t0));
}

//! A plot series with its label and the colour of palette entry `colorIndex`.
PlotSeries makeSeries(const std::string& label, int colorIndex, bool dashed = false)
{
    PlotSeries ps;
    ps.label = label;
    ps.color = mdbench::plotColor(colorIndex);
    ps.dashed = dashed;
    return ps;
}

//! The dashed horizontal line of the best anchor's RMS inside the hull, from x0 to x1.
PlotSeries bestAnchorLine(const ModelScore& best, double x0, double x1)
{
    PlotSeries ps = makeSeries("best anchor: " + best.model, 7, true);
    ps.x = { x0, x1 };
    ps.y = { best.error.rmsInside, best.error.rmsInside };
    return ps;
}

//! The CSV tail of a score: rms_inside,rms_all,fit_seconds,summary.
std::string csvMetrics(const ModelScore& s)
{
    return cv::format("%.6g,%.6g,%.2f,", s.error.rmsInside, s.error.rmsAll, s.fitSeconds) + csvQuote(s.summary);
}

//! "lattice WxH", "polynomial field degree D" or "no lattice".
std::string latticeName(const cv::microdistort::GenericDistortion& model)
{
    const cv::Size lattice = model.getControlLattice();
    if (lattice.area() > 0)
        return cv::format("lattice %dx%d", lattice.width, lattice.height);
    return model.getPolynomialDegree() > 0 ? cv::format("polynomial field degree %d", model.getPolynomialDegree())
                                           : std::string("no lattice");
}

//! Error vs number of control radii, without and with the asymmetric part; the automatic model marked.
void sweepRadii(const Config& c, std::ofstream& csv, TruthKind kind, const Scenario& ref,
                const cv::Ptr<GenericDistortion>& autoModel)
{
    PlotSeries radialOnly = makeSeries("radial only (useAsymmetric = false)", 0);
    PlotSeries withAsym = makeSeries("radial + asymmetric (lattice by CV)", 1);
    for (int m = 1; m <= 10; m++)
    {
        for (int asym = 0; asym < 2; asym++)
        {
            GenericDistortion::Params p;
            p.numControlRadii = m;
            p.useAsymmetric = asym == 1;
            const ModelScore s = runSynthetic(c, kind, c.sigma, 0, p, false).scores[0];
            PlotSeries& series = asym ? withAsym : radialOnly;
            series.x.push_back(m);
            series.y.push_back(s.error.rmsInside);
            csv << ref.label << "," << (asym ? "asymmetric_auto_lattice" : "radial_only") << "," << m << ","
                << csvMetrics(s) << "\n";
        }
        std::printf("    radii %2d: radial only %.4f, with asymmetric %.4f px\n", m, radialOnly.y.back(), withAsym.y.back());
        std::fflush(stdout);
    }
    const PlotSeries anchor = bestAnchorLine(ref.scores[bestScore(ref.scores, ANCHOR_FAMILY_ANY)], 1.0, 10.0);
    csv << ref.label << ",automatic," << autoModel->getNumControlRadii() << "," << csvMetrics(ref.scores[0]) << "\n";
    PlotSpec spec;
    spec.title = cv::format("%s: error vs control radii (sigma %g px, pitch %g px)", ref.label.c_str(), c.sigma, c.pitch);
    spec.xLabel = "number of control radii";
    spec.yLabel = "frame-free RMS inside hull, px";
    const PlotMarker mark = { (double)autoModel->getNumControlRadii(), ref.scores[0].error.rmsInside,
                              cv::format("automatic: %d radii, %s", autoModel->getNumControlRadii(), latticeName(*autoModel).c_str()),
                              cv::Scalar(0, 0, 220) };
    mdbench::writeLinePlot(join(c, "radii_" + ref.label + ".png"), spec, { radialOnly, withAsym, anchor }, { mark });
}

//! Error vs fixed control lattices (radii and smoothing by CV); the automatic model marked.
void sweepLattice(const Config& c, std::ofstream& csv, TruthKind kind, const Scenario& ref,
                  const cv::Ptr<GenericDistortion>& autoModel)
{
    const double aspect = (double)c.size.width / c.size.height;
    PlotSeries fixed = makeSeries("fixed lattice (radii, smoothing by CV)", 1);
    PlotSeries none = makeSeries("no asymmetric part (useAsymmetric = false)", 0);
    {
        GenericDistortion::Params p;
        p.useAsymmetric = false;
        const ModelScore s = runSynthetic(c, kind, c.sigma, 0, p, false).scores[0];
        none.x.push_back(0);
        none.y.push_back(s.error.rmsInside);
        csv << ref.label << ",none,0,0," << csvMetrics(s) << "\n";
    }
    for (int rows : { 2, 3, 4, 5, 6, 8, 10, 12 })
    {
        GenericDistortion::Params p;
        p.controlLattice = aspect >= 1 ? cv::Size(std::max(2, cvRound(rows * aspect)), rows)
                                       : cv::Size(rows, std::max(2, cvRound(rows / aspect)));
        const ModelScore s = runSynthetic(c, kind, c.sigma, 0, p, false).scores[0];
        fixed.x.push_back(p.controlLattice.area());
        fixed.y.push_back(s.error.rmsInside);
        csv << ref.label << ",fixed," << p.controlLattice.width << "," << p.controlLattice.height << ","
            << csvMetrics(s) << "\n";
        std::printf("    lattice %2dx%-2d: %.4f px\n", p.controlLattice.width, p.controlLattice.height, s.error.rmsInside);
        std::fflush(stdout);
    }
    const cv::Size lat = autoModel->getControlLattice();
    csv << ref.label << ",automatic," << lat.width << "," << lat.height << "," << csvMetrics(ref.scores[0]) << "\n";
    const PlotSeries anchor = bestAnchorLine(ref.scores[bestScore(ref.scores, ANCHOR_FAMILY_ANY)], 0.0, fixed.x.back());
    PlotSpec spec;
    spec.title = cv::format("%s: error vs control lattice (sigma %g px, pitch %g px)", ref.label.c_str(), c.sigma, c.pitch);
    spec.xLabel = "number of control points (lattice columns x rows)";
    spec.yLabel = "frame-free RMS inside hull, px";
    const PlotMarker mark = { (double)lat.area(), ref.scores[0].error.rmsInside,
                              cv::format("automatic: %s, %d radii", latticeName(*autoModel).c_str(), autoModel->getNumControlRadii()),
                              cv::Scalar(0, 0, 220) };
    mdbench::writeLinePlot(join(c, "lattice_" + ref.label + ".png"), spec, { none, fixed, anchor }, { mark });
}

//! Error vs node noise for ours (automatic) and every anchor (500-iteration undistortion for OpenCV).
void sweepSigma(const Config& c, std::ofstream& csv, TruthKind kind)
{
    const double sigmas[] = { 0, 0.02, 0.05, 0.1, 0.2 };
    std::vector<PlotSeries> series;
    std::string label;
    for (double sigma : sigmas)
    {
        const Scenario s = runSynthetic(c, kind, sigma, 0, GenericDistortion::Params(), true);
        label = s.label;
        int k = 0;
        for (const ModelScore& m : s.scores)
        {
            csv << s.label << "," << sigma << "," << m.model << "," << csvMetrics(m) << "\n";
            if (m.family == ANCHOR_FAMILY_OPENCV_DEFAULT_UNDISTORT)
                continue;
            if (series.size() <= (size_t)k)
                series.push_back(makeSeries(m.model == "ours" ? "ours (automatic)" : m.model, k, m.family != 0));
            // sigma = 0 sits at the left end of a linear axis; a zero error cannot be drawn on log y.
            series[k].x.push_back(sigma);
            series[k].y.push_back(std::max(m.error.rmsInside, 1e-6));
            k++;
        }
        std::printf("    sigma %.2f: ours %.4f, best anchor %s %.4f px (%s)\n", sigma, s.scores[0].error.rmsInside,
                    s.scores[bestScore(s.scores, ANCHOR_FAMILY_ANY)].model.c_str(),
                    s.scores[bestScore(s.scores, ANCHOR_FAMILY_ANY)].error.rmsInside, s.scores[0].summary.c_str());
        std::fflush(stdout);
    }
    PlotSpec spec;
    spec.title = cv::format("%s: error vs node noise (pitch %g px)", label.c_str(), c.pitch);
    spec.xLabel = "node noise sigma, px";
    spec.yLabel = "frame-free RMS inside hull, px";
    mdbench::writeLinePlot(join(c, "sigma_" + label + ".png"), spec, series);
}

//! Mode "sweeps": the paper's experiments on --sweep_truths.
void runSweeps(const Config& c)
{
    const int64 t0 = cv::getTickCount();
    std::ofstream radii(join(c, "sweep_radii.csv").c_str()), lattice(join(c, "sweep_lattice.csv").c_str()),
        sigma(join(c, "sweep_sigma.csv").c_str());
    radii << "truth,variant,num_control_radii,rms_inside,rms_all,fit_seconds,summary\n";
    lattice << "truth,variant,lattice_cols,lattice_rows,rms_inside,rms_all,fit_seconds,summary\n";
    sigma << "truth,sigma,model,rms_inside,rms_all,fit_seconds,summary\n";
    for (TruthKind k : c.sweepTruths)
    {
        std::printf("\n--- sweeps on %s ---\n", makeTruth(k, c.size)->name().c_str());
        // Reference: the automatic model and the anchors on the same view as every sweep point.
        cv::Ptr<GenericDistortion> autoModel;
        const Scenario ref = runSynthetic(c, k, c.sigma, 0, GenericDistortion::Params(), true, &autoModel);
        sweepRadii(c, radii, k, ref, autoModel);
        sweepLattice(c, lattice, k, ref, autoModel);
        sweepSigma(c, sigma, k);
        std::printf("  (%.0f s so far)\n", seconds(t0));
    }
    std::printf("wrote %s, %s, %s and radii_/lattice_/sigma_<truth>.png\nsweeps: %.0f s\n", join(c, "sweep_radii.csv").c_str(),
                join(c, "sweep_lattice.csv").c_str(), join(c, "sweep_sigma.csv").c_str(), seconds(t0));
}

//! One detection of a rendered pattern: how its nodes are found, and the tables it goes into.
struct RenderedDetection
{
    RenderPattern pattern;
    bool refineDots;       //!< dots: cv::microdistort::refineDotCenters after OpenCV's blob centres
    std::string name;      //!< table and CSV name
    std::vector<Scenario> rows;
    std::vector<std::string> detectionRms;
};

//! Mode "rendered": chessboard and dot-grid images through every truth, detected, fitted, scored.
//! Each dot image is scored twice, with the module's refined centres (what the checks judge) and with
//! OpenCV's blob centres as they come (a diagnostic: what the refinement is worth).
void runRendered(const Config& c)
{
    const int64 t0 = cv::getTickCount();
    const RenderOptions opt;
    for (RenderPattern pattern : { RENDER_CHESSBOARD, RENDER_DOT_GRID })
    {
        std::vector<RenderedDetection> detections;
        if (pattern == RENDER_CHESSBOARD)
            detections.push_back({ pattern, false, "chessboard", {}, {} });
        else
        {
            detections.push_back({ pattern, true, "dots", {}, {} });
            detections.push_back({ pattern, false, "dots-blob", {}, {} });
        }
        for (TruthKind k : c.truths)
        {
            const cv::Ptr<DistortionTruth> truth = makeTruth(k, c.size);
            std::vector<std::vector<Scenario>> trials(detections.size());
            std::vector<double> detectionRms(detections.size(), 0.0);
            for (int t = 0; t < c.trials; t++)
            {
                // Trial 0 keeps the seed of the single-trial runs: their tables stay comparable.
                cv::RNG rng(scenarioSeed(c, k, t == 0 ? 100 + pattern : 200 + 10 * t + pattern));
                const int64 tr = cv::getTickCount();
                const RenderedTarget target = renderTarget(*truth, c.size, pattern, c.pitch, opt, rng);
                const double renderSec = seconds(tr);
                if (c.saveImages && t == 0)
                    cv::imwrite(join(c, "rendered_" + detections[0].name + "_" + truth->name() + ".png"), target.image);
                for (size_t d = 0; d < detections.size(); d++)
                {
                    const int64 td = cv::getTickCount();
                    const DetectedNodes det = detectNodes(target, opt, detections[d].refineDots);
                    const double detectSec = seconds(td);
                    if (!det.found)
                    {
                        std::printf("  %-10s %-14s trial %d NOT DETECTED (render %.1f s, detect %.1f s)\n",
                                    detections[d].name.c_str(), truth->name().c_str(), t, renderSec, detectSec);
                        continue;
                    }
                    const DenseTestPoints pts = makeDenseTestPoints(*truth, c.size, det.imagePoints, 32);
                    Scenario s;
                    s.label = truth->name();
                    s.note = cv::format("%d nodes, detection error rms %.4f max %.4f px, render %.1f s, detect %.1f s",
                                        (int)det.imagePoints.size(), det.detectionRms, det.detectionMax, renderSec, detectSec);
                    s.scores.push_back(scoreGenericDistortion(GenericDistortion::Params(), det.objectPoints, det.imagePoints, c.size, pts));
                    const std::vector<ModelScore> a = scoreAnchors(det.objectPoints2d, det.imagePoints, c.size, pts);
                    s.scores.insert(s.scores.end(), a.begin(), a.end());
                    trials[d].push_back(s);
                    detectionRms[d] += det.detectionRms;
                }
            }
            for (size_t d = 0; d < detections.size(); d++)
            {
                if (trials[d].empty())
                    continue;
                detections[d].rows.push_back(aggregate(trials[d]));
                detections[d].detectionRms.push_back(cv::format("%.6g", detectionRms[d] / trials[d].size()));
            }
            std::printf("  %-10s %-14s done (%.0f s so far)\n", detections[0].name.c_str(), truth->name().c_str(), seconds(t0));
            std::fflush(stdout);
        }
        for (const RenderedDetection& d : detections)
        {
            if (d.rows.empty())
                continue;
            const std::string what = d.refineDots ? "refined dot centres, detection error included (check: ours <= best anchor)"
                                   : pattern == RENDER_DOT_GRID ? "OpenCV's blob centres unrefined (diagnostic; check: ours <= best anchor)"
                                   : "detection error included (check: ours <= best anchor)";
            printTable(cv::format("rendered %s, pitch %g px, %dx%d, %s", d.name.c_str(), c.pitch, c.size.width, c.size.height,
                                  what.c_str()), d.rows, true);
            writeScenariosCsv(join(c, cv::format("rendered_%s_pitch%g.csv", d.name.c_str(), c.pitch)), d.rows,
                              "detection_rms", d.detectionRms);
        }
    }
    std::printf("rendered: %.0f s\n", seconds(t0));
}

} // namespace

int main(int argc, char** argv)
{
    cv::CommandLineParser parser(argc, argv, keys);
    parser.about("Accuracy benchmark of cv::microdistort::GenericDistortion against OpenCV's models, polynomial warps and TPS");
    if (parser.has("help"))
    {
        parser.printMessage();
        return 0;
    }
    Config c;
    c.size = cv::Size(parser.get<int>("width"), parser.get<int>("height"));
    c.pitch = parser.get<double>("pitch");
    c.sigma = parser.get<double>("sigma");
    c.trials = std::max(1, parser.get<int>("trials"));
    c.seed = (uint64)parser.get<int>("seed");
    c.out = parser.get<std::string>("out");
    c.saveImages = parser.get<bool>("save_images");
    const std::string modeList = parser.get<std::string>("mode");
    const std::string truths = parser.get<std::string>("truths"), sweepTruths = parser.get<std::string>("sweep_truths");
    const std::string families = parser.get<std::string>("families");
    const std::string dataDir = parser.get<std::string>("data"), images = parser.get<std::string>("images");
    const std::string views = parser.get<std::string>("views");
    const int strainRadius = parser.get<int>("strain_radius");
    if (!parser.check())
    {
        parser.printErrors();
        return 1;
    }
    try
    {
        c.truths = parseTruths(truths, c.size);
        c.sweepTruths = parseTruths(sweepTruths, c.size);
        if (!cv::utils::fs::createDirectories(c.out))
            CV_Error(cv::Error::StsError, "cannot create the output directory " + c.out);
        std::vector<std::string> modes = splitList(modeList);
        const bool all = std::find(modes.begin(), modes.end(), "all") != modes.end();
        auto wanted = [&](const char* m) { return all || std::find(modes.begin(), modes.end(), m) != modes.end(); };
        for (const std::string& m : modes)
            if (m != "all" && m != "table" && m != "sweeps" && m != "rendered" && m != "stress" && m != "real" && m != "dic")
                CV_Error(cv::Error::StsBadArg, "unknown mode " + m);
        std::printf("microdistort accuracy benchmark: %dx%d, pitch %g px, sigma %g px, seed %d, output %s\n", c.size.width,
                    c.size.height, c.pitch, c.sigma, (int)c.seed, c.out.c_str());
        if (wanted("table")) runTable(c);
        if (wanted("sweeps")) runSweeps(c);
        if (wanted("rendered")) runRendered(c);
        if (std::find(modes.begin(), modes.end(), "stress") != modes.end())
        {
            mdbench::StressOptions so;
            so.size = c.size;
            so.seeds = std::max(8, c.trials);
            so.seed = c.seed;
            so.families = families;
            so.out = c.out;
            mdbench::runStress(so);
        }
        if (std::find(modes.begin(), modes.end(), "dic") != modes.end())
        {
            mdbench::DicStrainOptions dopt;
            dopt.size = c.size;
            dopt.pitch = c.pitch;
            dopt.sigma = c.sigma;
            dopt.views = views;
            dopt.strainRadius = strainRadius;
            dopt.seed = c.seed;
            dopt.seeds = c.trials;
            dopt.out = c.out;
            mdbench::runDicStrain(dopt);
        }
        if (std::find(modes.begin(), modes.end(), "real") != modes.end())
        {
            mdbench::RealDataOptions ro;
            ro.dataDir = dataDir;
            ro.images = images;
            ro.out = c.out;
            mdbench::runRealData(ro);
        }
    }
    catch (const cv::Exception& e)
    {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 1;
    }
    return 0;
}
