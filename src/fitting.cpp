// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "precomp.hpp"
#include "fitting.hpp"
#include "center_of_distortion.hpp"
#include "model_selection.hpp"

#include <cstdio>

namespace cv {
namespace microdistort {
namespace detail {

namespace {

// Weak pull (px of residual per px of COD displacement) of a fallback COD to the image centre:
// 100 px of drift costs as much as one node off by 0.1 px.
const double kFallbackCenterPrior = 1e-3;

std::string format(const char* fmt, double a, double b = 0, double c = 0)
{
    char buf[256];
    std::snprintf(buf, sizeof(buf), fmt, a, b, c);
    return buf;
}

/** A report line on the nodes whose residual is far beyond the noise, or "": a mis-detected or
    mislabelled node pulls the fit towards it and should be removed (on OpenCV's chessboard samples,
    single views of 54 corners, 6 of 13 views have such nodes, 0.4-1.0 px off). The noise comes
    from the median residual, which a few such nodes do not move: for Gaussian noise of sigma per
    coordinate the residual's length has median sigma sqrt(2 ln 2), and exceeds 6 sigma with
    probability exp(-18) = 1.5e-8. Below 1e-3 px (noise-free nodes) nothing is flagged. */
std::string outlierWarning(const std::vector<Mat>& residuals)
{
    std::vector<double> lengths;
    for (const Mat& r : residuals)
        for (int i = 0; i < r.rows; i++)
            lengths.push_back(cv::norm(r.at<Vec2d>(i)));
    std::vector<double> sorted = lengths;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double sigma = sorted[sorted.size() / 2] / std::sqrt(2 * std::log(2.0));
    const double limit = std::max(6 * sigma, 1e-3);
    int count = 0, worstView = 0, worstNode = 0;
    double worst = 0;
    size_t k = 0;
    for (size_t v = 0; v < residuals.size(); v++)
        for (int i = 0; i < residuals[v].rows; i++, k++)
            if (lengths[k] > limit)
            {
                count++;
                if (lengths[k] > worst)
                {
                    worst = lengths[k];
                    worstView = (int)v;
                    worstNode = i;
                }
            }
    if (count == 0)
        return std::string();
    char buf[256];
    std::snprintf(buf, sizeof(buf), "warning: %d node(s) with a residual over 6 sigma (%.4f px, sigma from the median "
                  "residual), the largest %.4f px at view %d, node %d: mis-detected, or a misfit there\n",
                  count, limit, worst, worstView, worstNode);
    return buf;
}

} // namespace

ModelState fitGenericDistortion(const std::vector<ViewData>& views, Size imageSize,
                                const GenericDistortion::Params& params)
{
    ModelState state;
    state.params = params;
    DistortionModel base;
    base.setImageSize(imageSize);
    base.radialKernel = params.radialKernel;
    // The automatic kernel's candidates are the selection's (ModelConfig::asymKernel); the first one here.
    base.asymKernel = params.asymmetricKernel == RBF_AUTOMATIC ? RBF_THIN_PLATE : params.asymmetricKernel;
    std::string& report = state.report;

    // Step 1 (paper): centre of distortion by Hartley-Kang, from the best-conditioned view.
    Point2d c0 = base.origin;
    if (params.estimateCenter)
    {
        double bestRatio = std::numeric_limits<double>::infinity();
        for (const ViewData& v : views)
        {
            if (v.target.size() < 8)
                continue;
            const CenterEstimate e = estimateCenterOfDistortion(v.target, v.image, imageSize);
            if (!e.degenerate && e.nullRatio < bestRatio)
            {
                bestRatio = e.nullRatio;
                c0 = e.center;
            }
        }
        state.centerFallback = !std::isfinite(bestRatio);
        if (state.centerFallback)
            report += "COD: Hartley-Kang estimate degenerate (distortion too small to locate it); "
                      "starting from the image centre with a weak prior\n";
        else
            report += format("COD: Hartley-Kang estimate (%.3f, %.3f) px, null-space ratio %.3g\n", c0.x, c0.y, bestRatio);
    }
    else
    {
        if (params.fixedCenter.x >= 0 && params.fixedCenter.y >= 0)
            c0 = params.fixedCenter;
        report += format("COD: fixed at (%.3f, %.3f) px\n", c0.x, c0.y);
    }
    base.center = c0;

    // Step 2 (paper): homographies from the nodes nearest the COD, where distortion is negligible.
    const int central = std::max(params.numCentralNodes, 4);
    std::vector<Matx33d> H0;
    for (const ViewData& v : views)
        H0.push_back(homographyFromNodes(v.target, v.image, nearestNodes(v.image, c0, central)));

    // Normalised start; the problem object only provides the normalisations here.
    Theta start;
    start.center = (c0 - base.origin) * (1.0 / base.scale);
    start.H.assign(views.size(), Matx33d::eye());
    {
        const VarProProblem frame(views, base, ModelConfig(), start, false, 0);
        for (size_t v = 0; v < views.size(); v++)
            start.H[v] = frame.normalisedHomography(H0[v], (int)v);
    }

    const double prior = state.centerFallback ? kFallbackCenterPrior : 0.0;
    std::string log;
    const ScoredCandidate best = selectModel(views, base, start, params, prior, log);
    report += "Candidates:\n" + log;

    // Final model at the chosen configuration and its own refined (COD, H).
    Ptr<VarProProblem> problem =
        makePtr<VarProProblem>(views, base, best.config, best.theta, params.estimateCenter, prior);
    Theta theta = problem->refine(best.theta, params.criteria);
    LinearSystem sys = problem->buildSystem(theta);
    double rss = 0;
    LinearSolveInfo info;
    state.model = problem->makeModel(theta, sys, best.config.smoothing, &rss, &info);
    double minDet = 0;
    bool lensLike = isLensLike(state.model, problem->idealNodes(theta), &minDet);
    // With few nodes the COD is barely determined, and refining on along that flat valley, with the
    // control radii placed from the chosen COD, can end in a fold (measured: 12 nodes of bumps, the
    // corners without an undistorted position). Then the model is the one the selection checked.
    if (best.lensLike && !lensLike)
    {
        problem = makePtr<VarProProblem>(views, base, best.config, best.start, params.estimateCenter, prior);
        theta = best.theta;
        problem->buildSystem(theta, sys);
        state.model = problem->makeModel(theta, sys, best.config.smoothing, &rss, &info);
        lensLike = isLensLike(state.model, problem->idealNodes(theta), &minDet);
    }
    state.smoothing = best.config.smoothing;
    state.cvError = crossValidationError(*problem, sys, best.config.smoothing, params.cvFolds);
    // With a lattice the COD stays where the lattice-free fit put it: report that fit's deviation.
    ModelConfig codConfig = best.config;
    codConfig.lattice = Size();
    codConfig.quadratic = best.config.quadratic || best.config.polyDegree > 0;   // the field's lattice-free relative
    codConfig.polyDegree = 0;
    codConfig.refineCenter = true;
    const Matx22d cc = best.config.refineCenter
        ? problem->centerCovariance(theta)
        : VarProProblem(views, base, codConfig, theta, params.estimateCenter, prior).centerCovariance(theta);
    state.centerStdDev = Point2d(std::sqrt(cc(0, 0)), std::sqrt(cc(1, 1)));

    const int n = problem->numNodes();
    const Eigen::VectorXd resid = sys.residual(problem->solveWeights(sys, best.config.smoothing));
    int node = 0;
    state.residuals.clear();
    state.homographies.clear();
    for (size_t v = 0; v < views.size(); v++)
    {
        state.homographies.push_back(problem->pixelHomography(theta, (int)v));
        Mat res((int)views[v].target.size(), 1, CV_64FC2);
        for (int i = 0; i < res.rows; i++, node++)
            res.at<Vec2d>(i) = Vec2d(resid[node], resid[n + node]);
        state.residuals.push_back(res);
    }
    state.rms = std::sqrt(rss / problem->numNodes());

    report += "Chosen: " + describeStructure(best.config) + "\n";
    report += format("COD: refined (%.3f, %.3f) px, standard deviation (%.3f, ", state.model.center.x,
                     state.model.center.y, state.centerStdDev.x) + format("%.3f) px\n", state.centerStdDev.y);
    report += format("RMS %.5f px, cross-validation error %.5f px, smoothing %.1e\n", state.rms, state.cvError,
                     state.smoothing);
    if (!lensLike)
        report += format("warning: the model is not lens-like over the image (det dD/du %.2f): it extrapolates "
                         "beyond the nodes, and may leave parts of the image without an undistorted position\n",
                         minDet);
    report += outlierWarning(state.residuals);
    // The weights' system: rcond 0 is LDLT's verdict "not positive definite" (LinearSolveInfo).
    if (info.usedFallback && info.rcond > 0)
        report += format("warning: linear system ill-conditioned (rcond %.2e, rank %.0f of %.0f); "
                         "a rank-revealing solve was used\n", info.rcond, info.rank, (double)sys.N.rows());
    else if (info.usedFallback)
        report += format("warning: linear system rank-deficient (rank %.0f of %.0f): the nodes do not determine "
                         "every weight; a rank-revealing solve was used\n", info.rank, (double)sys.N.rows());
    return state;
}

}}} // namespace cv::microdistort::detail
