// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "precomp.hpp"
#include "fitting.hpp"
#include "center_of_distortion.hpp"
#include "model_selection.hpp"
#include "outlier_rejection.hpp"
#include "target_structure.hpp"
#include "homography.hpp"

#include <cstdio>
#include <memory>

namespace cv {
namespace microdistort {
namespace detail {

namespace {

// Weak pull (px of residual per px of COD displacement) of a fallback COD to the image centre:
// 100 px of drift costs as much as one node off by 0.1 px.
const double kFallbackCenterPrior = 1e-3;

// Step of the central differences of the map from the target to the image, relative to the
// target's extent: a thousandth of a pitch of a 100 x 100 lattice.
const double kTargetStep = 1e-5;
// Rounds of estimating the target's offsets and fitting again (correctTarget()). The first must
// predict held-out nodes' residuals clearly better than none, by this share of their square: below
// it the misplacement does not matter. Later rounds only take up what the refitted model gave back.
const int kMaxTargetRounds = 4;
const double kMinTargetGain = 0.1;

/** The view and node of pooled node k (views' nodes in order). */
Point viewAndNode(const std::vector<ViewData>& views, size_t k)
{
    int v = 0;
    while (k >= views[v].target.size())
        k -= views[v++].target.size();
    return Point(v, (int)k);
}

/** A report line on the used nodes whose residual is far beyond the noise, or "": a misfit there,
    or a mis-detected node that its neighbours share (which scanOutliers() cannot tell). The noise
    comes from the median residual, which a few such nodes do not move: for Gaussian noise of
    sigma per coordinate the residual's length has median sigma sqrt(2 ln 2), and exceeds 6 sigma
    with probability exp(-18) = 1.5e-8. Below 1e-3 px (noise-free nodes) nothing is flagged. */
std::string largeResidualWarning(const std::vector<ViewData>& views, const std::vector<Vec2d>& residuals,
                                 const std::vector<uchar>& outlier)
{
    std::vector<double> lengths;
    for (size_t k = 0; k < residuals.size(); k++)
        if (!outlier[k])
            lengths.push_back(cv::norm(residuals[k]));
    std::nth_element(lengths.begin(), lengths.begin() + lengths.size() / 2, lengths.end());
    const double sigma = lengths[lengths.size() / 2] / std::sqrt(2 * std::log(2.0));
    const double limit = std::max(6 * sigma, 1e-3);
    int count = 0;
    size_t worst = 0;
    double worstLength = 0;
    for (size_t k = 0; k < residuals.size(); k++)
        if (!outlier[k] && cv::norm(residuals[k]) > limit)
        {
            count++;
            if (cv::norm(residuals[k]) > worstLength)
            {
                worstLength = cv::norm(residuals[k]);
                worst = k;
            }
        }
    if (count == 0)
        return std::string();
    const Point w = viewAndNode(views, worst);
    char buf[256];
    std::snprintf(buf, sizeof(buf), "warning: %d node(s) with a residual over 6 sigma (%.4f px, sigma from the median "
                  "residual), the largest %.4f px at view %d, node %d: mis-detected, or a misfit there\n",
                  count, limit, worstLength, w.x, w.y);
    return buf;
}

/** The report's line on the rejected nodes, naming the worst few, or "". */
std::string rejectionLine(const std::vector<ViewData>& views, const std::vector<uchar>& outlier, const OutlierScan& scan)
{
    std::vector<std::pair<double, size_t> > rejected;
    for (size_t k = 0; k < outlier.size(); k++)
        if (outlier[k])
            rejected.emplace_back(-scan.departure[k], k);
    if (rejected.empty())
        return std::string();
    std::sort(rejected.begin(), rejected.end());
    char head[256];
    std::snprintf(head, sizeof(head), "Outliers: %d of %d nodes rejected (their residuals depart from their "
                  "neighbours' by more than %.4f px; noise %.4f px per coordinate):", (int)rejected.size(),
                  (int)outlier.size(), scan.rejectAbove, scan.sigma);
    std::string line = head;
    for (size_t j = 0; j < rejected.size() && j < 10; j++)
    {
        const Point w = viewAndNode(views, rejected[j].second);
        line += cv::format(" view %d node %d (%.3f px)", w.x, w.y, -rejected[j].first);
        line += j + 1 < rejected.size() ? "," : "";
    }
    return line + (rejected.size() > 10 ? " ...\n" : "\n");
}

// A fit on one set of nodes: the model and what the report and the reliability verdict need.
struct FitPass
{
    ModelState state;            // everything but the residuals, masks and the verdict
    ScoredCandidate chosen;      // the selection's choice, which refitChosen() fits again
    std::vector<ScoredCandidate> alternatives;   // the selection's closeAlternatives(), on the same nodes
    double prior = 0;            // the COD prior of the fit
    bool lensLike = true;
    double minDet = 0, requiredDet = 0;
    LinearSolveInfo info;
    int numLinear = 0;
    // The nodes it was fitted to, whose normalisation chosen and theta use, and its problem on them
    // (which refers to them): finalFit() refines on in it.
    std::shared_ptr<const std::vector<ViewData> > views;
    Ptr<const VarProProblem> problem;
    Theta theta;                 // its refined (COD, H)
};

DistortionModel baseModel(Size imageSize, const GenericDistortion::Params& params)
{
    DistortionModel base;
    base.setImageSize(imageSize);
    base.radialKernel = params.radialKernel;
    // The automatic kernel's candidates are the selection's (ModelConfig::asymKernel); the first one here.
    base.asymKernel = params.asymmetricKernel == RBF_AUTOMATIC ? RBF_THIN_PLATE : params.asymmetricKernel;
    return base;
}

/** The paper's step 1: the COD by Hartley-Kang from the best-conditioned view (or fixed); sets
    state.centerFallback and the report's COD line. */
Point2d hartleyKangCenter(const std::vector<ViewData>& views, const DistortionModel& base,
                          const GenericDistortion::Params& params, ModelState& state)
{
    Point2d c0 = base.origin;
    if (!params.estimateCenter)
    {
        if (params.fixedCenter.x >= 0 && params.fixedCenter.y >= 0)
            c0 = params.fixedCenter;
        state.report += cv::format("COD: fixed at (%.3f, %.3f) px\n", c0.x, c0.y);
        return c0;
    }
    double bestRatio = std::numeric_limits<double>::infinity();
    for (const ViewData& v : views)
    {
        if (v.target.size() < 8)
            continue;
        const CenterEstimate e = estimateCenterOfDistortion(v.target, v.image, base.imageSize);
        if (!e.degenerate && e.nullRatio < bestRatio)
        {
            bestRatio = e.nullRatio;
            c0 = e.center;
        }
    }
    state.centerFallback = !std::isfinite(bestRatio);
    if (state.centerFallback)
        state.report += "COD: Hartley-Kang estimate degenerate (distortion too small to locate it); "
                        "starting from the image centre with a weak prior\n";
    else
        state.report += cv::format("COD: Hartley-Kang estimate (%.3f, %.3f) px, null-space ratio %.3g\n",
                               c0.x, c0.y, bestRatio);
    return c0;
}

/** The paper's step 2 as the normalised start of the refinement: the COD c and the homographies
    from the nodes nearest it, where distortion is negligible. */
Theta startAt(const std::vector<ViewData>& views, const DistortionModel& base, Point2d c, int central)
{
    Theta start;
    DistortionModel frameModel = base;
    frameModel.center = c;
    start.center = (c - base.origin) * (1.0 / base.scale);
    start.H.assign(views.size(), Matx33d::eye());
    // The problem object only provides the normalisations here.
    const VarProProblem frame(views, frameModel, ModelConfig(), start, false, 0);
    for (size_t v = 0; v < views.size(); v++)
        start.H[v] = frame.normalisedHomography(
            homographyFromNodes(views[v].target, views[v].image, nearestNodes(views[v].image, c, central)), (int)v);
    return start;
}

/** About `limit` nodes in all, spread over each view's image: the first node in each cell of a
    square grid over the view's nodes, a view keeping at least kMinNodesPerView (all of them when the
    cells would keep fewer). A stride through the node order would alias with the rows of a grid
    target: every 20th node of 160 columns is every 20th column, and the nodes nearest a point then
    lie on one line, where no homography is defined. */
std::vector<ViewData> spreadSubset(const std::vector<ViewData>& views, size_t limit)
{
    size_t total = 0;
    for (const ViewData& v : views)
        total += v.target.size();
    if (total <= limit)
        return views;
    std::vector<ViewData> out(views.size());
    for (size_t v = 0; v < views.size(); v++)
    {
        const std::vector<Point2d>& image = views[v].image;
        const size_t n = image.size();
        const double keep = std::max((double)kMinNodesPerView, (double)n * limit / total);
        Point2d lo = image[0], hi = image[0];
        for (const Point2d& p : image)
        {
            lo = Point2d(std::min(lo.x, p.x), std::min(lo.y, p.y));
            hi = Point2d(std::max(hi.x, p.x), std::max(hi.y, p.y));
        }
        const Rect2d box(lo, hi);
        const double cell = std::max(std::sqrt(box.area() / keep), 1e-9 * (1 + box.width + box.height));
        const int cols = (int)(box.width / cell) + 1, rows = (int)(box.height / cell) + 1;
        std::vector<uchar> taken((size_t)cols * rows, 0);
        for (size_t i = 0; i < n; i++)
        {
            const int cx = std::min(cols - 1, (int)((image[i].x - box.x) / cell));
            const int cy = std::min(rows - 1, (int)((image[i].y - box.y) / cell));
            uchar& t = taken[(size_t)cy * cols + cx];
            if (t)
                continue;
            t = 1;
            out[v].target.push_back(views[v].target[i]);
            out[v].image.push_back(image[i]);
        }
        if ((int)out[v].target.size() < kMinNodesPerView)
            out[v] = views[v];
    }
    return out;
}

/** The COD to start the selection from: of the Hartley-Kang estimate, the image centre and a 3 x 3
    grid a quarter of the image apart, the one whose refinement of a probe model (3 radii and the
    thin-prism tail, on at most 1 000 of the nodes) ends at the lowest cost. From one start the
    refinement can stop in a local minimum when the nodes cover part of the image (measured:
    Brown-Conrady, nodes over the central 80 %, the COD 130 px off and the correction twice
    calibrateCamera's, while the true COD costs less). */
Point2d bestStartingCenter(const std::vector<ViewData>& views, const DistortionModel& base,
                           const GenericDistortion::Params& params, Point2d hartleyKang, int central)
{
    const std::vector<ViewData> probeViews = spreadSubset(views, 1000);
    ModelConfig probe;
    probe.numRadii = 3;
    probe.quadratic = params.useAsymmetric;
    std::vector<Point2d> starts(1, hartleyKang);
    const Point2d quarter(0.25 * base.imageSize.width, 0.25 * base.imageSize.height);
    for (int j = -1; j <= 1; j++)
        for (int i = -1; i <= 1; i++)
            starts.push_back(base.origin + Point2d(i * quarter.x, j * quarter.y));
    Point2d best = hartleyKang;
    double bestScore = std::numeric_limits<double>::infinity();
    for (const Point2d& c : starts)
    {
        const Theta t = startAt(probeViews, base, c, central);
        const VarProProblem problem(probeViews, base, probe, t, true, 0);
        const Theta refined = problem.refine(t, params.criteria);
        const double score = problem.crossValidation().gcvError(problem.buildSystem(refined), 0);
        // Another start must do clearly better: from the same basin the scores tie.
        if (score < bestScore * (1 - 1e-4))
        {
            bestScore = score;
            best = base.origin + refined.center * base.scale;
        }
    }
    return best;
}

/** The start of the refinement: the COD (Hartley-Kang, or the best of several starts, or fixed)
    and the homographies from the nodes nearest it. Sets state.centerFallback and the report's
    COD lines. */
Theta initialGuess(const std::vector<ViewData>& views, const DistortionModel& base,
                   const GenericDistortion::Params& params, ModelState& state)
{
    const int central = std::max(params.numCentralNodes, 4);
    Point2d c0 = hartleyKangCenter(views, base, params, state);
    // When Hartley-Kang finds no COD the data do not determine it: the image centre and its weak
    // prior fix that gauge, and the lowest of several starts would only follow the noise (measured:
    // decentring 1-5 px over a radial part of 0.1-1 px, the correction 1.3-1.8 times worse).
    if (params.estimateCenter && !state.centerFallback)
    {
        const Point2d c = bestStartingCenter(views, base, params, c0, central);
        if (c != c0)
            state.report += cv::format("COD: starting from (%.3f, %.3f) px, where a probe model costs least\n", c.x, c.y);
        c0 = c;
    }
    return startAt(views, base, c0, central);
}

/** The pass of `best` at theta: its model (with the parameter covariance when asked: only a final
    model needs it, and it costs several factorisations' worth), homographies and RMS; `report` holds
    the lines of the fit so far. */
FitPass passAt(const VarProProblem& problem, const Theta& theta, const GenericDistortion::Params& params,
               const ScoredCandidate& best, double prior, const ModelState& report, LinearSystem& sys,
               bool withCovariance)
{
    FitPass pass;
    ModelState& state = pass.state;
    state.params = params;
    state.report = report.report;
    state.centerFallback = report.centerFallback;
    pass.chosen = best;
    pass.prior = prior;
    pass.theta = theta;
    const LinearSystem& built = problem.buildSystem(theta, sys);
    if (&built != &sys)   // theta is the problem's start: sys must still hold the system
        sys = built;
    double rss = 0;
    state.model = problem.makeModel(theta, sys, best.config.smoothing, &rss, &pass.info, withCovariance);
    pass.numLinear = (int)sys.N.rows();
    state.smoothing = best.config.smoothing;
    for (int v = 0; v < problem.numViews(); v++)
        state.homographies.push_back(problem.pixelHomography(theta, v));
    state.rms = std::sqrt(rss / problem.numNodes());
    return pass;
}

/** The candidate `best`, chosen on the nodes `from`, on `views` (the same views, the same or other
    nodes), refined from its own (COD, H) as far as the selection refines candidates: enough for the
    check of its residuals, which may ask for another pass without some nodes; finalFit() takes the
    last pass on to Params::criteria. */
FitPass provisionalFit(const std::vector<ViewData>& views, const std::vector<ViewData>& from,
                       const DistortionModel& base, const GenericDistortion::Params& params,
                       ScoredCandidate best, std::vector<ScoredCandidate> alternatives, double prior,
                       const ModelState& report)
{
    best.theta = transferTheta(best.theta, from, views);
    best.start = transferTheta(best.start, from, views);
    for (ScoredCandidate& a : alternatives)
    {
        a.theta = transferTheta(a.theta, from, views);
        a.start = transferTheta(a.start, from, views);
    }
    const auto nodes = std::make_shared<const std::vector<ViewData> >(views);
    const Ptr<const VarProProblem> problem =
        makePtr<VarProProblem>(*nodes, base, best.config, best.theta, params.estimateCenter, prior);
    LinearSystem sys;
    FitPass pass = passAt(*problem, problem->refine(best.theta, selectionCriteria(params.criteria)), params, best,
                          prior, report, sys, false);
    pass.views = nodes;
    pass.problem = problem;
    pass.alternatives = alternatives;
    return pass;
}

/** The final model of `pass` on its nodes: its refinement taken on to Params::criteria, with the
    lens-like check, the cross-validation error and the COD's deviation. */
FitPass finalFit(const DistortionModel& base, const GenericDistortion::Params& params, const FitPass& pass)
{
    const std::vector<ViewData>& views = *pass.views;
    const ScoredCandidate& best = pass.chosen;
    Ptr<const VarProProblem> problem = pass.problem;
    LinearSystem sys;
    FitPass out = passAt(*problem, problem->refine(pass.theta, params.criteria), params, best, pass.prior,
                         pass.state, sys, true);
    out.views = pass.views;
    out.problem = problem;
    out.alternatives = pass.alternatives;
    out.lensLike = isLensLike(out.state.model, problem->idealNodes(out.theta), &out.minDet, &out.requiredDet);
    // With few nodes the COD is barely determined, and refining on along that flat valley, with the
    // control radii placed from the chosen COD, can end in a fold (measured: 12 nodes of bumps, the
    // corners without an undistorted position). Then the model the selection checked, if it is
    // lens-like on these nodes.
    if (best.lensLike && !out.lensLike)
    {
        const Ptr<const VarProProblem> selected =
            makePtr<VarProProblem>(views, base, best.config, best.start, params.estimateCenter, pass.prior);
        LinearSystem selectedSys;
        FitPass checked = passAt(*selected, best.theta, params, best, pass.prior, pass.state, selectedSys, true);
        checked.lensLike = isLensLike(checked.state.model, selected->idealNodes(checked.theta), &checked.minDet,
                                      &checked.requiredDet);
        if (checked.lensLike)
        {
            checked.views = pass.views;
            checked.problem = selected;
            checked.alternatives = pass.alternatives;
            out = checked;
            problem = selected;
            sys = selectedSys;
        }
    }
    ModelState& state = out.state;
    state.cvError = crossValidationError(*problem, sys, best.config.smoothing, params.cvFolds);
    // With a lattice the COD stays where the lattice-free fit put it: report that fit's deviation.
    ModelConfig codConfig = best.config;
    codConfig.lattice = Size();
    codConfig.quadratic = best.config.quadratic || best.config.polyDegree > 0;   // the field's lattice-free relative
    codConfig.polyDegree = 0;
    codConfig.refineCenter = true;
    const Matx22d cc = best.config.refineCenter
        ? problem->centerCovariance(out.theta)
        : VarProProblem(views, base, codConfig, out.theta, params.estimateCenter, pass.prior).centerCovariance(out.theta);
    state.centerStdDev = Point2d(std::sqrt(cc(0, 0)), std::sqrt(cc(1, 1)));
    return out;
}

/** Selects the configuration on `views` and makes its provisional pass. */
FitPass fitOnce(const std::vector<ViewData>& views, const DistortionModel& base, const GenericDistortion::Params& params)
{
    ModelState state;
    const Theta start = initialGuess(views, base, params, state);
    const double prior = state.centerFallback ? kFallbackCenterPrior : 0.0;
    std::string log;
    std::vector<ScoredCandidate> alternatives;
    const ScoredCandidate best = selectModel(views, base, start, params, prior, log, &alternatives);
    state.report += "Candidates:\n" + log;
    return provisionalFit(views, views, base, params, best, alternatives, prior, state);
}

/** The configuration `previous` chose, fitted again on `views` (the same views, other nodes). */
FitPass refitChosen(const std::vector<ViewData>& views, const DistortionModel& base,
                    const GenericDistortion::Params& params, const FitPass& previous)
{
    return provisionalFit(views, *previous.views, base, params, previous.chosen, previous.alternatives, previous.prior,
                          previous.state);
}

/** Convex hull of the points (px), as doubles. */
std::vector<Point2d> nodeHull(const std::vector<Point2d>& points)
{
    const std::vector<Point2f> p(points.begin(), points.end());
    std::vector<Point2f> hull;
    if (!p.empty())
        convexHull(p, hull);
    return std::vector<Point2d>(hull.begin(), hull.end());
}

/** The spread between pass's model and its lens-like alternatives, each built on pass's nodes at
    its own parameters from the selection (no refinement: they were refined or screened there, and a
    difference of their fields, not of their convergence, is what the spread is for). A screened
    alternative was not checked for folds there. */
SelectionSpread selectionSpread(const FitPass& pass, const DistortionModel& base, const GenericDistortion::Params& params,
                                const std::vector<Point2d>& hull)
{
    std::vector<DistortionModel> models;
    for (const ScoredCandidate& a : pass.alternatives)
    {
        const VarProProblem problem(*pass.views, base, a.config, a.start, params.estimateCenter, pass.prior);
        LinearSystem scratch;
        const DistortionModel m = problem.modelAt(a.theta, problem.buildSystem(a.theta, scratch), a.config.smoothing);
        if (isLensLike(m, problem.idealNodes(a.theta)))
            models.push_back(m);
    }
    return SelectionSpread(pass.state.model, models, hull);
}

/** The report's line on the alternatives and how far they correct from the chosen model. */
std::string alternativesLine(const FitPass& pass, const ModelState& state)
{
    if (pass.alternatives.empty())
        return std::string();
    std::string line = cv::format("Alternatives that cross-validation scores within %.0f %% of the choice's %.5f px:",
                                  100 * kIndistinguishable, pass.chosen.cvError);
    for (size_t k = 0; k < pass.alternatives.size(); k++)
        line += cv::format("%s %s (%.5f px)", k ? ";" : "", describeStructure(pass.alternatives[k].config).c_str(),
                           pass.alternatives[k].cvError);
    std::vector<double> atNodes;
    for (const Point2d& u : pass.problem->idealNodes(pass.theta))
        atNodes.push_back(state.selectionSpread.at(u));
    std::sort(atNodes.begin(), atNodes.end());
    const double median = atNodes.empty() ? 0 : atNodes[atNodes.size() / 2];
    const double p95 = atNodes.empty() ? 0 : atNodes[atNodes.size() * 95 / 100];
    return line + cv::format(". Beyond a homography their corrections differ from the chosen one by %.4f px at the "
                             "median node and by at most %.4f px at 95 %% of the nodes; computeUncertaintyMap() "
                             "includes this spread\n", median, p95);
}

/** The views without the nodes marked in `outlier` (all views' nodes in order). */
std::vector<ViewData> keepNodes(const std::vector<ViewData>& views, const std::vector<uchar>& outlier)
{
    std::vector<ViewData> kept(views.size());
    size_t k = 0;
    for (size_t v = 0; v < views.size(); v++)
        for (size_t i = 0; i < views[v].target.size(); i++, k++)
            if (!outlier[k])
            {
                kept[v].target.push_back(views[v].target[i]);
                kept[v].image.push_back(views[v].image[i]);
            }
    return kept;
}

/** Where the model of `state` images target point a of view v: its homography, then the forward
    map. */
Point2d predictedImage(const ModelState& state, size_t v, const Point2d& a)
{
    return state.model.forward(applyHomography(state.homographies[v], a));
}

/** Residuals (observed - predicted, px) of every node of every view under the model of `state`,
    and the nodes' positions, pooled in view order. */
void poolResiduals(const std::vector<ViewData>& views, const ModelState& state, std::vector<Point2d>& positions,
                   std::vector<Vec2d>& residuals)
{
    positions.clear();
    residuals.clear();
    for (size_t v = 0; v < views.size(); v++)
        for (size_t i = 0; i < views[v].target.size(); i++)
        {
            const Point2d r = views[v].image[i] - predictedImage(state, v, views[v].target[i]);
            positions.push_back(views[v].image[i]);
            residuals.push_back(Vec2d(r.x, r.y));
        }
}

/** The image residuals of every node (pooled in view order) as displacements of its target point
    (target units): through the inverse Jacobian of the map from the target to the image under
    `state` (its homography, then the model's forward map), by central differences. */
std::vector<Vec2d> targetResiduals(const std::vector<ViewData>& views, const ModelState& state,
                                   const std::vector<Vec2d>& residuals)
{
    std::vector<Vec2d> out;
    out.reserve(residuals.size());
    size_t k = 0;
    for (size_t v = 0; v < views.size(); v++)
    {
        const auto image = [&](const Point2d& a) { return predictedImage(state, v, a); };
        double lo = DBL_MAX, hi = -DBL_MAX;
        for (const Point2d& a : views[v].target)
        {
            lo = std::min(lo, std::min(a.x, a.y));
            hi = std::max(hi, std::max(a.x, a.y));
        }
        const double h = kTargetStep * std::max(hi - lo, DBL_MIN);
        for (const Point2d& a : views[v].target)
        {
            const Point2d dx = (image(a + Point2d(h, 0)) - image(a - Point2d(h, 0))) * (0.5 / h);
            const Point2d dy = (image(a + Point2d(0, h)) - image(a - Point2d(0, h))) * (0.5 / h);
            const Matx22d J(dx.x, dy.x, dx.y, dy.y);
            const double det = J(0, 0) * J(1, 1) - J(0, 1) * J(1, 0);
            // Where the model folds the node has no target displacement; it then counts as placed.
            const Vec2d d = std::isfinite(det) && det != 0 ? J.inv() * residuals[k] : Vec2d();
            out.push_back(std::isfinite(d[0]) && std::isfinite(d[1]) ? d : Vec2d());
            k++;
        }
    }
    return out;
}

// Outlier passes after the first fit: each refits the chosen configuration without the nodes
// found. The whole selection runs again, once, only when the nodes left out since it ran are more
// than kReselectShare of all: fewer barely move the choice, and a selection costs as much as the
// rest of the fit.
const int kMaxRefits = 2;
const double kReselectShare = 0.01;
// A refit is worth it for a node departing by this many times the threshold, or when more than
// this share of the nodes are new outliers (worthRefit()).
const double kGrossDepartures = 4, kFewChanges = 5e-3;
// More than this share of the nodes departing from their neighbours is not a detector's stray
// mistake but a failed detection or a non-planar target: they are not rejected.
const double kMaxRejectedShare = 0.2;
// A cross-validated error beyond this multiple of sqrt(2) sigma (the error of a perfect model at
// the noise of the nodes) means the model does not follow the distortion; below kFloorPx it does
// not matter (noise-free nodes have sigma near 0).
const double kMaxNoiseRatio = 3, kFloorPx = 0.01;
// Residual offsets of the target's rows and columns (measureTargetStructure()) larger than the
// scatter about them are the target's or the detector's error, and dominate what the fit says.
const double kMaxTargetOffsetRatio = 1;

/** Whether the residuals of `pass` on `views` are far above the nodes' noise: RMS beyond
    kMaxNoiseRatio times that of a model at the noise (and kFloorPx). */
bool farAboveNoise(const std::vector<ViewData>& views, const FitPass& pass, const std::vector<uchar>& outlier)
{
    std::vector<Point2d> positions;
    std::vector<Vec2d> residuals;
    poolResiduals(views, pass.state, positions, residuals);
    const OutlierScan scan = scanOutliers(positions, residuals, outlier);
    return pass.state.rms > std::max(kMaxNoiseRatio * std::sqrt(2.0) * scan.sigma, kFloorPx);
}

/** With Params::estimateTargetOffsets: the offsets of the target's rows and columns that the
    residuals show (estimateTargetOffsets()) into `offsets`, the target points of `fitted` (the
    views, on entry) so moved, and the model fitted again to them; `pass` when they show none. The
    model fitted to the nominal target has taken up part of the misplacement, which the next
    residuals may show again: rounds go on while they show more, up to kMaxTargetRounds. */
FitPass correctTarget(const std::vector<ViewData>& views, const DistortionModel& base,
                      const GenericDistortion::Params& params, const std::vector<uchar>& outlier, FitPass pass,
                      std::vector<ViewData>& fitted, TargetOffsets& offsets, std::string& passes)
{
    std::vector<Point2d> nominal;
    for (const ViewData& v : views)
        nominal.insert(nominal.end(), v.target.begin(), v.target.end());
    int rounds = 0;
    for (; rounds < kMaxTargetRounds; rounds++)
    {
        std::vector<Point2d> positions;
        std::vector<Vec2d> residuals;
        poolResiduals(fitted, pass.state, positions, residuals);
        const TargetOffsets more = estimateTargetOffsets(views, targetResiduals(fitted, pass.state, residuals), outlier,
                                                         rounds == 0 ? kMinTargetGain : 0.0);
        if (more.empty())
            break;
        offsets.add(more);
        size_t k = 0;
        for (ViewData& v : fitted)
            for (Point2d& p : v.target)
                p = offsets.apply(nominal[k++]);
        // A choice without a radial part where one was allowed may be the lattice taking up the
        // misplacement in its stead (measured: a misplaced Brown-Conrady target chose radii 0 and
        // a 19 x 16 lattice): then the whole selection runs again. So it does when the refitted
        // choice still leaves the nodes far above their noise: a COD or a configuration bent to
        // the misplacement (rows alternately 0.44 px off defeated Hartley-Kang, and the fallback's
        // prior held the COD 19 px from the truth: 5 times the noise left).
        const bool noRadial = pass.chosen.config.numRadii == 0 && params.numControlRadii >= 0;
        pass = noRadial ? fitOnce(keepNodes(fitted, outlier), base, params)
                        : refitChosen(keepNodes(fitted, outlier), base, params, pass);
        if (!noRadial && farAboveNoise(fitted, pass, outlier))
            pass = fitOnce(keepNodes(fitted, outlier), base, params);
    }
    if (rounds > 0)
        passes += cv::format("Target rows and columns: %d row and %d column offsets estimated in %d round(s), %.4g "
                             "target units RMS over the nodes; the model fitted again on the target so corrected\n",
                             (int)offsets.rowY.size(), (int)offsets.columnX.size(), rounds, offsets.rms(nominal));
    return pass;
}

// Before the fit only mistakes of this size (px) and beyond 5 sigma are rejected: a local quadratic
// of the raw positions leaves a field's finer structure (measured: 0.08 px on noise-free bumps at a
// 100 px pitch), which the check of the fit's residuals does not see.
const double kGrossBeforeFitPx = 0.5;

/** Nodes whose image position departs grossly from what their neighbours on the target predict (a
    local quadratic map from the target to the image, scanOutliers() of degree 2), view by view,
    before any fit: so the selection runs without them, and the check after the fit rarely asks
    for another. */
std::vector<uchar> prescreen(const std::vector<ViewData>& views)
{
    std::vector<uchar> outlier;
    for (const ViewData& v : views)
    {
        const std::vector<Vec2d> image(v.image.begin(), v.image.end());
        const OutlierScan scan = scanOutliers(v.target, image, std::vector<uchar>(), 2, kGrossBeforeFitPx);
        outlier.insert(outlier.end(), scan.outlier.begin(), scan.outlier.end());
    }
    return outlier;
}

/** Whether the check after a fit (scan) finds outliers among the nodes fitted (not in `outlier`)
    that are worth another fit: one far beyond the threshold, or more than a few. Otherwise the
    model would barely move; `note` says what was left. */
bool worthRefit(const OutlierScan& scan, const std::vector<uchar>& outlier, std::string& note)
{
    int added = 0;
    double largest = 0;
    for (size_t i = 0; i < outlier.size(); i++)
        if (scan.outlier[i] && !outlier[i])
        {
            added++;
            largest = std::max(largest, scan.departure[i]);
        }
    if (largest > kGrossDepartures * scan.rejectAbove || added > std::max(3.0, kFewChanges * outlier.size()))
        return true;
    if (added > 0)
        note = cv::format("After the fit %d more node(s) depart from their neighbours (at most %.4f px): too few to "
                      "refit for\n", added, largest);
    return false;
}

/** Whether the fit may drop the nodes marked in `outlier`: few enough, and every view keeps enough. */
bool mayReject(const std::vector<ViewData>& views, const std::vector<uchar>& outlier)
{
    size_t k = 0, total = 0;
    for (const ViewData& v : views)
    {
        size_t kept = 0;
        for (size_t i = 0; i < v.target.size(); i++, k++)
            kept += !outlier[k];
        if ((int)kept < kMinNodesPerView)
            return false;
        total += v.target.size() - kept;
    }
    return total <= kMaxRejectedShare * outlier.size();
}

/** The report's lines after the candidates: the choice, the COD, the fit, the rejected nodes,
    warnings and the verdict; sets state.reliable. */
void finishReport(const std::vector<ViewData>& views, const FitPass& pass, const std::vector<uchar>& outlier,
                  const OutlierScan& scan, const std::vector<Vec2d>& residuals, bool rejectionRefused,
                  ModelState& state)
{
    std::string& report = state.report;
    const GenericDistortion::Params& params = state.params;
    const Point2d c = state.model.center, sd = state.centerStdDev;
    report += "Chosen: " + describeStructure(pass.chosen.config) + "\n";
    report += alternativesLine(pass, state);
    if (pass.chosen.config.numRadii == 0)
        report += cv::format("COD: none, the model has no radial part ((%.3f, %.3f) px only anchors the ideal frame)\n",
                             c.x, c.y);
    else if (!params.estimateCenter)
        report += cv::format("COD: (%.3f, %.3f) px, held fixed\n", c.x, c.y);
    else if (pass.chosen.config.refineCenter)
        report += cv::format("COD: refined (%.3f, %.3f) px, standard deviation (%.3f, %.3f) px\n", c.x, c.y, sd.x,
                             sd.y);
    else
        report += cv::format("COD: (%.3f, %.3f) px, refined without the asymmetric field and held there with it; "
                             "standard deviation of that fit (%.3f, %.3f) px\n", c.x, c.y, sd.x, sd.y);
    report += cv::format("RMS %.5f px, cross-validation error %.5f px, smoothing %.1e\n", state.rms, state.cvError,
                         state.smoothing);
    report += rejectionLine(views, outlier, scan);
    if (!pass.lensLike)
        report += cv::format("warning: the model is not lens-like over the image (det dD/du %.2f, at least %.2f "
                             "expected from the nodes): it extrapolates beyond the nodes, and may leave parts of the "
                             "image without an undistorted position\n", pass.minDet, pass.requiredDet);
    report += largeResidualWarning(views, residuals, outlier);
    const TargetStructure target = measureTargetStructure(views, residuals, outlier);
    if (target.nodes > 0)
        report += cv::format("Target rows and columns: %d rows and %d columns share offsets of %.4f px RMS (up to %.4f px) "
                         "beyond the scatter, %.4f px RMS, about them\n", target.rows, target.columns,
                         target.offsetRms, target.offsetMax, target.scatter);
    // The weights' system: rcond 0 is LDLT's verdict "not positive definite" (LinearSolveInfo).
    if (pass.info.usedFallback && pass.info.rcond > 0)
        report += cv::format("warning: linear system ill-conditioned (rcond %.2e, rank %d of %d); "
                             "a rank-revealing solve was used\n", pass.info.rcond, pass.info.rank, pass.numLinear);
    else if (pass.info.usedFallback)
        report += cv::format("warning: linear system rank-deficient (rank %d of %d): the nodes do not determine "
                             "every weight; a rank-revealing solve was used\n", pass.info.rank, pass.numLinear);

    std::string issues;
    if (!pass.lensLike)
        issues += "  the model folds or compresses the image far beyond what its nodes show, so part of the "
                  "image has no trustworthy correction\n";
    const double expected = std::sqrt(2.0) * scan.sigma;
    if (state.cvError > std::max(kMaxNoiseRatio * expected, kFloorPx))
        issues += cv::format("  the cross-validated error (%.4f px) is %.1f times that of a model at the noise of "
                             "the nodes (%.4f px, from their scatter about their neighbours): no candidate follows "
                             "this distortion (a target that is not flat, a wrong imageSize, or an optic beyond the "
                             "model)\n", state.cvError, state.cvError / std::max(expected, 1e-12), expected);
    if (rejectionRefused)
        issues += cv::format("  more than a fifth of the nodes depart from their neighbours, or so many of one view's "
                             "that it would keep fewer than %d: the detection or the indexing of the target failed, "
                             "and they were kept\n", kMinNodesPerView);
    if (target.offsetRms > std::max(kMaxTargetOffsetRatio * target.scatter, kFloorPx))
        issues += cv::format("  the nodes of each target row and column are displaced together (%.4f px RMS, up to %.4f px), "
                         "more than they scatter about that (%.4f px): the target's dots are misplaced (a printed "
                         "target's rows and columns) or the detection is biased along them; no lens does this, the "
                         "correction takes up part of it, and the RMS and cross-validation error measure the target, "
                         "not the correction\n", target.offsetRms, target.offsetMax, target.scatter);
    state.reliable = issues.empty();
    report += state.reliable ? "Reliable: yes\n" : "Reliable: NO\n" + issues;
}

} // namespace

ModelState fitGenericDistortion(const std::vector<ViewData>& views, Size imageSize,
                                const GenericDistortion::Params& params)
{
    const DistortionModel base = baseModel(imageSize, params);
    size_t total = 0;
    for (const ViewData& v : views)
        total += v.target.size();
    std::vector<uchar> outlier(total, 0);
    std::string passes;
    if (params.rejectOutliers)
    {
        const std::vector<uchar> found = prescreen(views);
        const int count = (int)std::count(found.begin(), found.end(), (uchar)1);
        if (count > 0 && mayReject(views, found))
        {
            outlier = found;
            passes += cv::format("Outliers before the fit: %d node(s) depart from their neighbours on the target\n", count);
        }
    }
    FitPass pass = fitOnce(keepNodes(views, outlier), base, params);
    // The target as the fit holds it: with its misplaced rows and columns corrected.
    std::vector<ViewData> fitted = views;
    TargetOffsets offsets;
    if (params.estimateTargetOffsets)
        pass = correctTarget(views, base, params, outlier, pass, fitted, offsets, passes);
    const std::vector<uchar> selectedWithout = outlier;
    std::vector<Point2d> positions;
    std::vector<Vec2d> residuals;
    OutlierScan scan;
    // The residuals of every node under the current pass, and the outlier check of them.
    const auto rescan = [&]() {
        poolResiduals(fitted, pass.state, positions, residuals);
        scan = scanOutliers(positions, residuals, outlier);
    };
    rescan();
    bool refused = false;
    std::string leftOver;
    for (int round = 1; params.rejectOutliers && round <= kMaxRefits && worthRefit(scan, outlier, leftOver); round++)
    {
        refused = !mayReject(views, scan.outlier);
        if (refused)
            break;
        outlier = scan.outlier;
        passes += cv::format("Outlier pass %d: refitting the chosen configuration without %d node(s)\n", round,
                             (int)std::count(outlier.begin(), outlier.end(), (uchar)1));
        pass = refitChosen(keepNodes(fitted, outlier), base, params, pass);
        rescan();
    }
    size_t sinceSelection = 0;
    for (size_t i = 0; i < outlier.size(); i++)
        sinceSelection += outlier[i] && !selectedWithout[i];
    if (!refused && sinceSelection > kReselectShare * outlier.size())
    {
        passes += cv::format("Selection run again without the %d node(s) rejected since it ran\n", (int)sinceSelection);
        pass = fitOnce(keepNodes(fitted, outlier), base, params);
        rescan();
    }

    // Nodes left out that agree with the model are taken back, with one more refinement of the
    // chosen configuration (not a selection): a mistake of the check before the fit, next to an
    // outlier, costs neither their data nor another selection.
    std::vector<uchar> agreeing = outlier;
    for (size_t i = 0; i < outlier.size(); i++)
        agreeing[i] = outlier[i] && !scan.outlier[i];
    if (params.rejectOutliers && !refused && std::count(agreeing.begin(), agreeing.end(), (uchar)1) > 0)
    {
        for (size_t i = 0; i < outlier.size(); i++)
            outlier[i] = outlier[i] && !agreeing[i];
        pass = refitChosen(keepNodes(fitted, outlier), base, params, pass);
        rescan();
        passes += cv::format("Taken back after the fit: %d node(s) left out that agree with the model\n",
                             (int)std::count(agreeing.begin(), agreeing.end(), (uchar)1));
    }

    pass = finalFit(base, params, pass);
    rescan();

    ModelState state = pass.state;
    state.targetOffsets = offsets;
    state.nodeHull = nodeHull(pass.problem->idealNodes(pass.theta));
    state.selectionSpread = selectionSpread(pass, base, params, state.nodeHull);
    state.report = passes + leftOver + state.report;
    size_t k = 0;
    for (const ViewData& v : views)
    {
        Mat res((int)v.target.size(), 1, CV_64FC2), mask((int)v.target.size(), 1, CV_8U);
        for (int i = 0; i < res.rows; i++, k++)
        {
            res.at<Vec2d>(i) = residuals[k];
            mask.at<uchar>(i) = outlier[k] ? 0 : 1;
        }
        state.residuals.push_back(res);
        state.inlierMasks.push_back(mask);
    }
    finishReport(views, pass, outlier, scan, residuals, refused, state);
    return state;
}

}}} // namespace cv::microdistort::detail
