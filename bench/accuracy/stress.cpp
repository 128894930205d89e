// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "stress.hpp"

#include "support/anchors.hpp"
#include "support/frame_free_error.hpp"
#include "support/truths.hpp"

#include "opencv2/core/utils/filesystem.hpp"
#include "opencv2/microdistort.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <vector>

namespace mdbench {

namespace {

using namespace opencv_test;
using cv::microdistort::GenericDistortion;

//! One cell of the stress table: an optic and a way of seeing its target.
struct Cell
{
    std::string family, label;
    cv::Ptr<DistortionTruth> truth;
    double pitch = 100, sigma = 0.05;
    double coverage = 1;        //!< share of the image width and height the target covers, centred
    double outlierShare = 0;    //!< nodes moved by 1-20 px
    double misindexShare = 0;   //!< nodes labelled with their neighbour's lattice index
};

/** k1 of OpenCV's radial polynomial at f = s (the half-diagonal) that puts the ideal position of
    the distorted corner radius s at s (1 + share) (barrel) or s (1 - share) (pincushion). */
double cornerK1(double share, bool barrel)
{
    const double x = barrel ? 1 + share : 1 - share;
    return (1 / x - 1) / (x * x);
}

double largestCorner(const DistortionTruth& t, cv::Size s)
{
    const std::vector<double> m = cornerMagnitudes(t, s);
    return *std::max_element(m.begin(), m.end());
}

/** OpenCV's 12-coefficient formula with a radial part of radialPx and tangential + thin-prism parts
    of decentringPx at the farthest corner (each scaled on its own; they are small enough to add). */
cv::Ptr<DistortionTruth> decentringTruth(cv::Size s, double radialPx, double decentringPx)
{
    const double f = 1.25 * halfDiagonal(s);
    const cv::Point2d pp = imageCentre(s) + halfDiagonal(s) * cv::Point2d(0.07, 0.05);
    const std::vector<double> radial = { -0.012 };
    const std::vector<double> asym = { 0, 0, 6e-4, -4e-4, 0, 0, 0, 0, 4e-4, -1e-4, -3e-4, 1.5e-4 };
    const double kr = radialPx / largestCorner(*makeOpenCVModelTruth("r", pp, f, radial), s);
    const double ka = decentringPx / largestCorner(*makeOpenCVModelTruth("a", pp, f, asym), s);
    std::vector<double> c = asym;
    for (double& v : c)
        v *= ka;
    c[0] = radial[0] * kr;
    return makeOpenCVModelTruth(cv::format("radial %.1f px + decentring %.0f px", radialPx, decentringPx), pp, f, c);
}

std::vector<Cell> makeCells(cv::Size size, const std::string& families)
{
    const double s = halfDiagonal(size);
    const cv::Point2d c = imageCentre(size);
    std::vector<Cell> cells;
    auto add = [&](const std::string& family, const std::string& label, const cv::Ptr<DistortionTruth>& t) -> Cell& {
        Cell cell;
        cell.family = family;
        cell.label = label;
        cell.truth = t;
        cells.push_back(cell);
        return cells.back();
    };
    for (bool barrel : { true, false })
        for (double share : { 0.01, 0.05, 0.1, 0.2, 0.3 })
        {
            const std::string name = cv::format("%s %.0f %%", barrel ? "barrel" : "pincushion", 100 * share);
            add("radial", name, makeOpenCVModelTruth(name, c + cv::Point2d(13, -7), s, { cornerK1(share, barrel) }));
        }
    add("radial", "division 25 %", makeStrongDivisionTruth(size));
    for (double fov : { 60.0, 100.0 })
        add("radial", cv::format("equidistant %.0f deg", fov), makeWideAngleTruth(size, fov));
    // A division barrel, monotone at any radius: 5 % at the half-diagonal from the COD, more in the
    // far corners when the COD is off centre or outside the image.
    const cv::Point2d offCentre = c + 0.25 * cv::Point2d(size.width, size.height);
    const cv::Point2d outside(-0.2 * size.width, 0.5 * size.height);
    add("centre", "centred", makeDivisionTruth("centred", c, s, -0.05));
    add("centre", "25 % off", makeDivisionTruth("25 % off", offCentre, s, -0.05));
    add("centre", "outside", makeDivisionTruth("outside", outside, s, -0.05));
    add("decentring", "0.1 + 1 px", decentringTruth(size, 0.1, 1));
    add("decentring", "0.5 + 3 px", decentringTruth(size, 0.5, 3));
    add("decentring", "1 + 5 px", decentringTruth(size, 1, 5));
    for (double share : { 0.005, 0.01, 0.02, 0.05 })
        add("outliers", cv::format("%.1f %% moved", 100 * share), makeTruth(TRUTH_BROWN_CONRADY, size)).outlierShare = share;
    add("outliers", "1 % mis-indexed", makeTruth(TRUTH_BROWN_CONRADY, size)).misindexShare = 0.01;
    for (double pitch : { 40.0, 60.0, 160.0, 300.0 })
        add("density", cv::format("pitch %.0f px", pitch), makeTruth(TRUTH_BROWN_CONRADY, size)).pitch = pitch;
    for (double coverage : { 0.4, 0.6, 0.8 })
        add("coverage", cv::format("%.0f %% of the image", 100 * coverage), makeTruth(TRUTH_BROWN_CONRADY, size)).coverage = coverage;
    for (double width : { 60.0, 100.0, 150.0 })
        add("local", cv::format("bumps %.0f px", width), makeLocalBumpsTruth(size, width, 0x10ca1));
    // Waves under 1.3 periods over the image: a polynomial field's and a lattice's alike, where the
    // choice between them rests on the score's small differences. Low noise (a dot detector's) at
    // two densities, and high noise.
    const struct { double pitch, sigma; } smooth[] = { { 60, 0.02 }, { 100, 0.02 }, { 100, 0.1 } };
    for (const auto& w : smooth)
    {
        Cell& cell = add("smooth", cv::format("waves %.0f px, sigma %.2f", w.pitch, w.sigma), makeRadialWavesTruth(size));
        cell.pitch = w.pitch;
        cell.sigma = w.sigma;
    }

    if (families == "all")
        return cells;
    std::vector<std::string> wanted;
    std::stringstream ss(families);
    std::string item;
    while (std::getline(ss, item, ','))
        wanted.push_back(item);
    std::vector<Cell> chosen;
    for (const Cell& cell : cells)
        if (std::find(wanted.begin(), wanted.end(), cell.family) != wanted.end())
            chosen.push_back(cell);
    if (chosen.empty())
        CV_Error(cv::Error::StsBadArg, "no stress family in '" + families + "'");
    return chosen;
}

/** The target's nodes as the cell sees them, noise-free: those the truth images once (a node
    beyond the radius where a polynomial folds back is not a lens's) and within the coverage. */
SyntheticView cellView(const Cell& cell, cv::Size size, cv::RNG& rng)
{
    const SyntheticView all = makeGridView(*cell.truth, size, cell.pitch, 0.0, rng, 8);
    SyntheticView v = all;
    v.objectPoints.clear();
    v.objectPoints2d.clear();
    v.gridIndex.clear();
    v.idealPoints.clear();
    v.imagePoints.clear();
    const cv::Point2d c = imageCentre(size);
    for (size_t i = 0; i < all.imagePoints.size(); i++)
    {
        const cv::Point2d d = all.imagePoints[i];
        if (std::abs(d.x - c.x) > 0.5 * cell.coverage * size.width || std::abs(d.y - c.y) > 0.5 * cell.coverage * size.height)
            continue;
        try
        {
            if (cv::norm(cell.truth->undistort(d) - all.idealPoints[i]) > 1e-6)
                continue;
        }
        catch (const cv::Exception&)
        {
            continue;
        }
        v.objectPoints.push_back(all.objectPoints[i]);
        v.objectPoints2d.push_back(all.objectPoints2d[i]);
        v.gridIndex.push_back(all.gridIndex[i]);
        v.idealPoints.push_back(all.idealPoints[i]);
        v.imagePoints.push_back(d);
    }
    return v;
}

//! One seed of one cell.
struct SeedResult
{
    int nodes = 0;
    double ours = 0, best = 0, clean = 0;
    double oracle = 0;   // the fit on the clean nodes that were not corrupted: what a perfect rejection leaves
    std::string bestName, summary;
    bool reliable = true;
    int moved = 0, missed = 0;   // corrupted nodes displaced by more than 1 px, and those the model used
    // Share of the test points inside the node hull, and of all of them, whose frame-free error is
    // within 3 times the standard deviation computeUncertaintyMap() reports there (uncertaintyCoverage()).
    double coveredInside = 0, coveredAll = 0;
};

SeedResult runSeed(const Cell& cell, cv::Size size, uint64 seed)
{
    cv::RNG rng(seed);
    SyntheticView view = cellView(cell, size, rng);
    for (cv::Point2d& d : view.imagePoints)
    {
        const double nx = rng.gaussian(cell.sigma);
        d += cv::Point2d(nx, rng.gaussian(cell.sigma));
    }
    const std::vector<cv::Point2d> clean = view.imagePoints;
    const std::vector<cv::Point3f> cleanObject = view.objectPoints;
    std::vector<uchar> corrupted(clean.size(), 0);
    const int n = (int)clean.size();
    for (int k = 0; k < cvRound((cell.outlierShare + cell.misindexShare) * n); k++)
    {
        int i = rng.uniform(0, n);
        while (corrupted[i])
            i = rng.uniform(0, n);
        corrupted[i] = 1;
        if (k < cvRound(cell.outlierShare * n))
        {
            const double a = rng.uniform(0.0, 2 * CV_PI), m = rng.uniform(1.0, 20.0);
            const cv::Point2d q = view.imagePoints[i] + m * cv::Point2d(std::cos(a), std::sin(a));
            view.imagePoints[i] = cv::Point2d(std::min(std::max(q.x, 0.0), size.width - 1.0),
                                              std::min(std::max(q.y, 0.0), size.height - 1.0));
        }
        else
        {
            view.objectPoints[i].x += (float)view.targetPitch;
            view.objectPoints2d[i].x += view.targetPitch;
        }
    }
    const DenseTestPoints pts = makeDenseTestPoints(*cell.truth, size, clean, 32);
    SeedResult r;
    r.nodes = n;
    cv::Ptr<GenericDistortion> model;
    const ModelScore ours = scoreGenericDistortion(GenericDistortion::Params(), view.objectPoints, view.imagePoints,
                                                   size, pts, &model);
    r.ours = ours.error.rmsInside;
    r.summary = ours.summary;
    r.reliable = model->isReliable();
    const UncertaintyCoverage covered = uncertaintyCoverage(model, pts, ours.error.homography, size);
    r.coveredInside = covered.inside ? (double)covered.coveredInside / covered.inside : 1.0;
    r.coveredAll = covered.all ? (double)covered.coveredAll / covered.all : 1.0;
    const std::vector<ModelScore> anchors = scoreAnchors(view.objectPoints2d, view.imagePoints, size, pts, ANCHOR_FAMILY_ANY);
    const int b = bestScore(anchors, ANCHOR_FAMILY_ANY);
    r.best = anchors[b].error.rmsInside;
    r.bestName = anchors[b].model;
    if (cell.outlierShare + cell.misindexShare > 0)
    {
        r.clean = scoreGenericDistortion(GenericDistortion::Params(), cleanObject, clean, size, pts).error.rmsInside;
        std::vector<cv::Point3f> keptObject;
        std::vector<cv::Point2d> kept;
        for (int i = 0; i < n; i++)
            if (!corrupted[i])
            {
                keptObject.push_back(cleanObject[i]);
                kept.push_back(clean[i]);
            }
        r.oracle = scoreGenericDistortion(GenericDistortion::Params(), keptObject, kept, size, pts).error.rmsInside;
        cv::Mat mask;
        model->getInlierMask(0, mask);
        for (int i = 0; i < n; i++)
        {
            // A mis-indexed node is a pitch off; a moved one by its move.
            const bool displaced = corrupted[i] && (cv::norm(view.imagePoints[i] - clean[i]) > 1 ||
                                                    view.objectPoints[i].x != cleanObject[i].x);
            r.moved += displaced;
            r.missed += displaced && mask.at<uchar>(i);
        }
    }
    return r;
}

} // namespace

int runStress(const StressOptions& o)
{
    const std::vector<Cell> cells = makeCells(o.size, o.families);
    const std::string csvPath = cv::utils::fs::join(o.out, "stress.csv");
    std::ofstream csv(csvPath.c_str());
    csv << "family,cell,seed,nodes,ours,best_anchor,best_rms,ratio,reliable,clean,oracle,moved,missed,"
           "covered_inside,covered_all,summary\n";
    std::printf("\n=== stress: %dx%d, sigma 0.05 px unless said, %d seeds a cell; RMS px inside the node hull ===\n"
                "ratio = mean ours / mean best anchor of each seed; worst = max over seeds of ours / best anchor "
                "of that seed\n", o.size.width, o.size.height, o.seeds);
    std::printf("dirty/cln = worst over seeds of ours on corrupted nodes / ours on the clean ones; /orcl = the same "
                "against ours on the clean nodes less the corrupted ones (what a perfect rejection leaves); missed = "
                "corrupted nodes displaced > 1 px that the fit used / all of them\n");
    std::printf("3sd in/all = least share over seeds of the test points, inside the node hull / all that the "
                "correction maps into the image, whose error is within 3 times computeUncertaintyMap()'s standard "
                "deviation\n");
    std::printf("%-10s %-26s %6s %8s %-9s %8s %6s %6s %5s %9s %5s %6s %11s  %s\n", "family", "cell", "nodes", "ours",
                "best", "best rms", "ratio", "worst", "unrel", "dirty/cln", "/orcl", "missed", "3sd in/all", "checks");
    int failed = 0;
    const int64 t0 = cv::getTickCount();
    for (const Cell& cell : cells)
    {
        double ours = 0, best = 0, worst = 0, worstClean = 0, worstOracle = 0, coveredInside = 1, coveredAll = 1;
        int nodes = 0, unreliable = 0, moved = 0, missed = 0;
        std::map<std::string, int> bestNames;
        for (int k = 0; k < o.seeds; k++)
        {
            const SeedResult r = runSeed(cell, o.size, o.seed * 1000003ULL + (uint64)k * 7919ULL + 17);
            ours += r.ours / o.seeds;
            best += r.best / o.seeds;
            nodes += r.nodes / o.seeds;
            worst = std::max(worst, r.ours / r.best);
            unreliable += !r.reliable;
            bestNames[r.bestName]++;
            if (r.clean > 0)
            {
                worstClean = std::max(worstClean, r.ours / r.clean);
                worstOracle = std::max(worstOracle, r.ours / r.oracle);
            }
            moved += r.moved;
            missed += r.missed;
            coveredInside = std::min(coveredInside, r.coveredInside);
            coveredAll = std::min(coveredAll, r.coveredAll);
            csv << cell.family << ",\"" << cell.label << "\"," << k << "," << r.nodes << "," << r.ours << ","
                << r.bestName << "," << r.best << "," << r.ours / r.best << "," << (int)r.reliable << "," << r.clean << ","
                << r.oracle << "," << r.moved << "," << r.missed << "," << r.coveredInside << "," << r.coveredAll << ",\""
                << r.summary << "\"\n" << std::flush;
        }
        const std::string bestName = std::max_element(bestNames.begin(), bestNames.end(),
            [](const std::pair<const std::string, int>& a, const std::pair<const std::string, int>& b) {
                return a.second < b.second; })->first;
        std::string checks;
        auto check = [&](bool ok, const char* what) {
            checks += std::string(ok ? "ok " : "FAIL ") + what + "  ";
            failed += !ok;
        };
        check(worst <= 1.25, "worst<=1.25");
        check(ours <= best, "mean<=1");
        check(coveredInside >= 0.95 && coveredAll >= 0.95, "3sd>=95%");
        std::string outl = "-";
        if (worstClean > 0)
        {
            check(worstClean <= 1.25 && missed == 0, "<=1.25xclean, all found");
            outl = cv::format("%.2f  %.2f %6s", worstClean, worstOracle, cv::format("%d/%d", missed, moved).c_str());
        }
        std::printf("%-10s %-26s %6d %8.4f %-9s %8.4f %6.2f %6.2f %5d %22s %5.3f/%5.3f  %s\n", cell.family.c_str(),
                    cell.label.c_str(), nodes, ours, bestName.c_str(), best, ours / best, worst, unreliable,
                    outl.c_str(), coveredInside, coveredAll, checks.c_str());
        std::fflush(stdout);
    }
    std::printf("stress: %d check(s) failed, %.0f s; wrote %s\n", failed,
                (cv::getTickCount() - t0) / cv::getTickFrequency(), csvPath.c_str());
    return failed;
}

} // namespace mdbench
