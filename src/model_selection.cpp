// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "precomp.hpp"
#include "model_selection.hpp"

#include <cstdio>

namespace cv {
namespace microdistort {
namespace detail {

namespace {

// A lattice size screened at the parameters refined for another size within this fraction of
// that one's score is refined as well: on the accuracy benchmark's fields refining lowers the
// score of a screened size by up to a few per cent.
const double kScreenSlack = 1e-2;

// The polynomial field must beat the lattice chosen by kFieldWins / sqrt(nodes) of its score to
// replace it (0.45 % at 500 nodes, 0.27 % at 1 400, 0.71 % at 200): all of its parameters are free
// where the lattice's are smoothed, so it wins by chance by a few tenths of a per cent, a spread
// that falls with the number of nodes, and where it is the better model at low noise it wins by
// little more (the formulation page has the measurements).
const double kFieldWins = 0.1;

// Residual degrees of freedom a candidate must leave: the relative spread of the residual sum of
// squares, sqrt(2 / dof), is 0.5 at 8, and beyond that cross-validation cannot rank candidates
// (measured: 12 nodes of waves, a degree-3 field leaving 2 scored 0.16 px against 0.23 px for the
// radial fit, and missed by 4.8 px inside the hull).
const int kMinResidualDof = 8;

// Smoothing grid (relative to each column's energy): from "interpolate" to "heavily smoothed".
std::vector<double> smoothingGrid(const GenericDistortion::Params& p)
{
    if (p.smoothing >= 0)
        return std::vector<double>(1, p.smoothing);
    std::vector<double> g;
    for (int e = -20; e <= -2; e++)   // half decades from 1e-10 to 1e-1
        g.push_back(std::pow(10.0, 0.5 * e));
    return g;
}

// Candidates are refined until a step, or the Gauss-Newton step's predicted gain, lowers the cost
// by less than this fraction (or by less than params.criteria asks, if that is looser): the score
// is then within about 5e-6 of its converged value by the linearisation, 400 times below the
// margins that decide. The chosen one is refined to params.criteria at the end. Where a lattice
// trades with the homographies along a flat valley, the steps creep: a quintic lattice on
// dot_pattern_05 took 45 steps of 1e-6 to 1e-8 to reach 1e-10, a 19 x 16 thin-plate lattice on
// dot_pattern_01 (6 000 nodes) all 50 steps at 1e-5 each (3.1 s of an 8 s fit), for 0.04 % of score.
const double kSelectionTolerance = 1e-5;

} // namespace

TermCriteria selectionCriteria(const TermCriteria& criteria)
{
    TermCriteria c = criteria;
    c.epsilon = (c.type & TermCriteria::EPS) ? std::max(c.epsilon, kSelectionTolerance) : kSelectionTolerance;
    c.type |= TermCriteria::EPS;
    return c;
}

namespace {

std::vector<int> radiiCandidates(const GenericDistortion::Params& p)
{
    if (p.numControlRadii > 0)
        return std::vector<int>(1, p.numControlRadii);
    if (p.numControlRadii < 0)
        return std::vector<int>(1, 0);
    // No single radius: with one control radius delta is exactly c rho^3 over the nodes (Seidel's
    // third order), a parametric shape whose misfit (e.g. a division lens's rho^5 part) sits in the
    // corners, where the few nodes cannot make cross-validation see it. Two radii include that
    // shape and cost one parameter.
    return std::vector<int>{ 0, 2, 3, 4, 5, 6, 8 };
}

std::vector<Size> latticeCandidates(const GenericDistortion::Params& p, Size imageSize)
{
    if (!p.useAsymmetric || p.polynomialDegree > 0)
        return std::vector<Size>(1, Size());
    if (p.controlLattice.area() > 0)
        return std::vector<Size>(1, p.controlLattice);
    std::vector<Size> c(1, Size());
    const double aspect = (double)imageSize.width / imageSize.height;
    for (int rows : { 3, 4, 5, 6, 8, 10, 12, 16 })
    {
        const int cols = std::max(3, cvRound(rows * aspect));
        c.push_back(aspect >= 1 ? Size(cols, rows) : Size(rows, std::max(3, cvRound(rows / aspect))));
    }
    return c;
}

// Degrees of the polynomial field the automatic choice tries in place of the lattice: below 3 it
// is the thin-prism tail, and beyond 8 it has more terms (81) than a coarse lattice for the same
// smooth field.
const int kFieldDegrees[] = { 3, 4, 5, 6, 7, 8 };

int numResiduals(const std::vector<ViewData>& views)
{
    int n = 0;
    for (const ViewData& v : views)
        n += 2 * (int)v.target.size();
    return n;
}

std::string describe(const ModelConfig& c)
{
    char buf[32];
    std::snprintf(buf, sizeof(buf), ", smoothing %.1e", c.smoothing);
    return describeStructure(c) + buf;
}

/** Scores one candidate on the nodes: refined from given parameters (evaluate()) or at fixed ones
    (screen()), each with its smoothing picked, and logged. */
class CandidateScorer
{
public:
    CandidateScorer(const std::vector<ViewData>& views, const DistortionModel& base,
                    const GenericDistortion::Params& params, double centerPrior, std::string& log)
        : views_(views), base_(base), params_(params), centerPrior_(centerPrior), log_(log),
          grid_(smoothingGrid(params)), criteria_(selectionCriteria(params.criteria))
    {}

    /** cfg refined from the parameters `from` (the incumbent's, or the neutral start), with its
        smoothing. */
    ScoredCandidate evaluate(ModelConfig cfg, const Theta& from)
    {
        ScoredCandidate out;
        out.config = cfg;
        if (tooFewNodes(cfg))
            return out;
        // The smoothing is picked at the incumbent's parameters first (a lightly smoothed rich model
        // would let (COD, H) absorb noise and bias the pick), then the parameters are refined at it
        // and the pick is repeated until it settles. The candidate is refined to convergence;
        // starting from the incumbent only saves iterations.
        VarProProblem problem(views_, base_, cfg, from, params_.estimateCenter, centerPrior_);
        out.start = from;
        out.theta = from;
        LinearSystem scratch;
        const LinearSystem* sys = &problem.buildSystem(out.theta, scratch);
        Pick pick = pickSmoothing(problem, *sys, cfg);
        for (int round = 0; round < 3; round++)
        {
            problem.setSmoothing(pick.smoothing);
            out.theta = problem.refine(out.theta, criteria_);
            sys = &problem.buildSystem(out.theta, scratch);
            const double previous = pick.smoothing;
            pick = pickSmoothing(problem, *sys, cfg);
            if (pick.smoothing == previous)
                break;
        }
        LinearSolveInfo info;
        double minDet = 0;
        out.lensLike = isLensLike(problem.modelAt(out.theta, *sys, pick.smoothing, &info),
                                  problem.idealNodes(out.theta), &minDet);
        // Only the choices between lattice kernels and between a lattice and the polynomial field
        // ask (search()).
        if ((params_.asymmetricKernel == RBF_AUTOMATIC && cfg.lattice.area() > 0) || cfg.polyDegree > 0)
            out.illConditioned = info.usedFallback;
        char note[64] = "";
        if (!out.lensLike)
            std::snprintf(note, sizeof(note), ", not lens-like: det dD/du %.2f over the image", minDet);
        return scored(out, cfg, pick, note);
    }

    /** cfg scored at fixed parameters theta (those of a refined relative of it): its smoothing and
        cross-validation error there, from one linear system instead of a refinement. */
    ScoredCandidate screen(ModelConfig cfg, const Theta& theta)
    {
        ScoredCandidate out;
        out.config = cfg;
        out.theta = theta;
        out.start = theta;
        if (tooFewNodes(cfg))
            return out;
        const VarProProblem problem(views_, base_, cfg, theta, params_.estimateCenter, centerPrior_);
        LinearSystem scratch;
        const LinearSystem& sys = problem.buildSystem(theta, scratch);
        Pick pick = pickSmoothing(problem, sys, cfg);
        // A fine quintic lattice can be numerically rank-deficient at its best smoothing, and its
        // GCV then meaningless (measured: 0.00000 px for 19x16 on 500 noisy nodes, whose refined
        // fit scores 0.071 px): such a size is not a candidate. So for a polynomial field that the
        // radial part's many radii make degenerate.
        const bool mayDegenerate = (cfg.asymKernel == RBF_QUINTIC && cfg.lattice.area() > 0) || cfg.polyDegree > 0;
        if (mayDegenerate && problem.weightsNeedFallback(sys, pick.smoothing))
            pick.cvError = std::numeric_limits<double>::infinity();
        return scored(out, cfg, pick, ", screened at fixed (COD, H)");
    }

    //! Every candidate scored so far with a finite score, in order.
    const std::vector<ScoredCandidate>& all() const { return all_; }

private:
    struct Pick
    {
        double smoothing = 0;
        double cvError = std::numeric_limits<double>::infinity();
    };

    // Best smoothing of the grid for sys: every other grid value first, then the two between
    // around the best of those (the score is unimodal in the smoothing in practice). Without a
    // lattice nothing is regularised and the smoothing does not matter. When views are left out,
    // the smoothing is GCV's (it sets how much of the node noise the field follows, which node
    // residuals tell) and the candidate's score the views' at it: one solve per view instead of
    // one per view and smoothing.
    Pick pickSmoothing(const VarProProblem& problem, const LinearSystem& sys, const ModelConfig& cfg) const
    {
        const bool hasRidge = cfg.lattice.area() > 0, kfold = params_.cvFolds >= 2;
        const CrossValidation scores = problem.crossValidation();
        // GCV of every smoothing from one decomposition of the system.
        const RidgeSpectrum spectrum = kfold || !hasRidge ? RidgeSpectrum() : scores.ridgeSpectrum(sys);
        const int n = hasRidge ? (int)grid_.size() : 1;
        std::vector<double> score(n, std::numeric_limits<double>::infinity());
        auto eval = [&](int i) {
            if (i >= 0 && i < n && !std::isfinite(score[i]))
                score[i] = kfold ? scores.kfoldError(sys, grid_[i], params_.cvFolds)
                                 : scores.gcvError(sys, spectrum, grid_[i]);
        };
        for (int i = 0; i < n; i += 2)
            eval(i);
        int best = (int)(std::min_element(score.begin(), score.end()) - score.begin());
        eval(best - 1);
        eval(best + 1);
        best = (int)(std::min_element(score.begin(), score.end()) - score.begin());
        Pick p;
        p.smoothing = grid_[best];
        p.cvError = scoresByView(problem, params_.cvFolds) ? scores.viewFoldError(sys, p.smoothing) : score[best];
        return p;
    }

    bool tooFewNodes(const ModelConfig& cfg)
    {
        const int nLinear = CandidateRanking::complexity(cfg) - 2 * std::min(cfg.lattice.area(), 3);
        // The regulariser keeps a rich lattice well-posed, but never more unknowns than residuals.
        if (numResiduals(views_) - (nLinear + 8 * (int)views_.size() + 2) >= kMinResidualDof)
            return false;
        // Stages screen the same sizes again: the log names a skipped one once.
        const std::string line = describe(cfg) + ": skipped (too few nodes)\n";
        if (log_.find(line) == std::string::npos)
            log_ += line;
        return true;
    }

    ScoredCandidate scored(ScoredCandidate out, ModelConfig cfg, const Pick& pick, const char* how)
    {
        cfg.smoothing = pick.smoothing;
        out.config = cfg;
        out.cvError = pick.cvError;
        if (std::isfinite(out.cvError))
            all_.push_back(out);
        char buf[96];
        std::snprintf(buf, sizeof(buf), ": cv error %.5f px%s\n", out.cvError, how);
        log_ += describe(cfg) + buf;
        return out;
    }

    const std::vector<ViewData>& views_;
    const DistortionModel& base_;
    const GenericDistortion::Params& params_;
    double centerPrior_;
    std::string& log_;
    std::vector<double> grid_;
    TermCriteria criteria_;   // of the candidates' refinements
    std::vector<ScoredCandidate> all_;
};

/** The staged search over the candidates (the formulation page's model selection): which are
    scored, from which parameters, and which of two is kept. */
class Selector
{
public:
    Selector(const std::vector<ViewData>& views, const DistortionModel& base, const Theta& start,
             const GenericDistortion::Params& params, double centerPrior, std::string& log)
        : params_(params), imageSize_(base.imageSize), scorer_(views, base, params, centerPrior, log),
          ranking_(numResiduals(views)), start_(start), oneView_(views.size() == 1),
          fieldMargin_(kFieldWins / std::sqrt(0.5 * numResiduals(views)))
    {}

    // Takes cand when the ranking says so.
    void consider(ScoredCandidate& best, const ScoredCandidate& cand, double margin = -1) const
    {
        if (ranking_.takes(best, cand, margin))
            best = cand;
    }

    ScoredCandidate search()
    {
        const std::vector<int> radii = radiiCandidates(params_);
        const std::vector<Size> lattices = latticeCandidates(params_, imageSize_);
        const std::vector<int> kernels = params_.asymmetricKernel == RBF_AUTOMATIC
            ? std::vector<int>{ RBF_THIN_PLATE, RBF_QUINTIC } : std::vector<int>{ params_.asymmetricKernel };
        // Stage 1: radial part (with the thin-prism tail when asymmetric terms are allowed) without a
        // lattice, unless the lattice is fixed; then whether the tail earns its 2 parameters. Every
        // candidate of this stage is refined from the neutral start: with the tail, a rho^3-only
        // candidate leaves the COD undetermined, and its drift must not become another's start.
        const Size lattice0 = lattices.size() == 1 ? lattices[0] : Size();
        ScoredCandidate best;
        for (int M : radii)
        {
            ModelConfig c;
            c.numRadii = M;
            c.quadratic = params_.useAsymmetric;
            c.lattice = lattice0;
            c.asymKernel = kernels[0];
            consider(best, scorer_.evaluate(c, start_));
        }
        if (!std::isfinite(best.cvError))   // no candidate fits these nodes: nothing to build on
            return best;
        if (best.config.quadratic && lattice0.area() == 0)
        {
            // The tail's next order (OpenCV's s2, s4) is a lattice's job otherwise, which costs
            // far more parameters for a field this smooth. It refines the COD: the COD of the fit
            // without it has absorbed part of the quartic prism field.
            ModelConfig c = best.config;
            c.quartic = true;
            consider(best, scorer_.evaluate(c, start_));
            if (!best.config.quartic)
            {
                // Without the tail the COD mimics decentring, and its two parameters are not
                // charged BIC's extra: dropping them must be all but free (measured: Brown-Conrady
                // over the central 80 % of the image, the tail-free fit 0.5 % worse in GCV, its COD
                // 130 px off and its correction 1.4 times that of the fit with the tail).
                c.quartic = false;
                c.quadratic = false;
                consider(best, scorer_.evaluate(c, start_), kSimplerWins);
            }
        }
        if (params_.polynomialDegree > 0)   // the field the user asked for, on the chosen radial part
            return scorer_.evaluate(polynomialConfig(best.config, params_.polynomialDegree), best.theta);
        if (lattices.size() == 1)
        {
            // A fixed lattice was part of stage 1 with the first kernel; the others at its radial part.
            for (size_t k = 1; k < kernels.size() && lattice0.area() > 0; k++)
            {
                ModelConfig c = best.config;
                c.asymKernel = kernels[k];
                consider(best, refined(best, c));
            }
            return best;
        }

        // Stages 2 and 3 with the first kernel; every other kernel is screened at the parameters
        // of that choice, and its best refined once: it is taken when it beats the choice by the
        // margin that ties leave to the simpler model. A candidate whose system needs the
        // rank-revealing solve loses to one that does not: its GCV, from normal equations near
        // rcond 1e-14, is no longer its error (noise-free nodes, a fine quintic lattice: GCV
        // 1.2e-4 px against a node RMS of 1.1e-3 px).
        // The polynomial field, last, is refined from the radial fit's parameters (polynomialStage()),
        // and must beat the choice by fieldMargin_.
        const ScoredCandidate radial = best;
        best = latticeStages(radial, radii, lattices, kernels[0]);
        for (size_t k = 1; k < kernels.size(); k++)
            takeIfClearlyBetter(best, otherKernel(best, radial.config, radii, lattices, kernels[k]));
        if (params_.polynomialDegree < 0)
            takeIfClearlyBetter(best, polynomialStage(radial, radii), fieldMargin_);
        return best;
    }

    const std::vector<ScoredCandidate>& scored() const { return scorer_.all(); }

private:
    // The polynomial field of `degree` on the radial part of radialConfig (the field contains the
    // thin-prism tail). It keeps the COD, as a lattice does: it can mimic most of a COD shift.
    static ModelConfig polynomialConfig(const ModelConfig& radialConfig, int degree)
    {
        ModelConfig c = radialConfig;
        c.quadratic = c.quartic = false;
        c.lattice = Size();
        c.polyDegree = degree;
        c.refineCenter = false;
        return c;
    }

    // An alternative to the chosen model's asymmetric part, refined on its own: taken when it beats
    // the choice clearly, at least by minMargin (CandidateRanking::takesAlternative()).
    void takeIfClearlyBetter(ScoredCandidate& best, const ScoredCandidate& cand, double minMargin = 0) const
    {
        if (ranking_.takesAlternative(best, cand, minMargin))
            best = cand;
    }

    // The polynomial field in place of the lattice on the radial part of `radial`: its degrees
    // refined from its parameters, in increasing order until two in a row have not helped (every
    // parameter of the field is unsmoothed, so between degrees the lattice-free margin of
    // consider() applies), then the radii next to the best screened at its parameters. Unlike a
    // lattice, the field cannot be screened at the radial fit's parameters: it leaves the
    // first-order perspective to the homographies, so their error there is not fitted (measured,
    // waves at sigma 0.008: 0.10-0.61 px screened, 0.012 px refined).
    ScoredCandidate polynomialStage(const ScoredCandidate& radial, const std::vector<int>& radii)
    {
        ScoredCandidate best;
        int worse = 0;
        Theta from = radial.theta;
        for (int degree : kFieldDegrees)
        {
            if (worse == 2)
                break;
            const ScoredCandidate cand = scorer_.evaluate(polynomialConfig(radial.config, degree), from);
            if (std::isfinite(cand.cvError))
                from = cand.theta;   // the next degree contains this field: start there
            worse = cand.cvError < best.cvError ? 0 : worse + 1;
            consider(best, cand);   // the first finite one is taken outright
        }
        return std::isfinite(best.cvError) ? radiiAgain(best, radii) : best;
    }

    // Stage 3 for `chosen`: the radii next to its own screened at its parameters, and a better
    // number refined.
    ScoredCandidate radiiAgain(const ScoredCandidate& chosen, const std::vector<int>& radii)
    {
        const ScoredCandidate best = screenRadii(chosen, radii, chosen.theta);
        return best.config.numRadii == chosen.config.numRadii ? chosen : refined(chosen, best.config);
    }

    // Stage 2: the lattice (with its own smoothing) on top of the chosen radial part, whose COD it
    // keeps. The sizes are screened at fixed (COD, H), one linear system each (a refinement costs
    // ten or more), and only the size taken is refined. At the radial fit's parameters a finer
    // lattice also makes up for the homography error of a field the radial part could not fit, so
    // it screens better than it refines: the sizes are screened again at the refined parameters of
    // the one taken, and a different winner there is refined too.
    // Stage 3: the radial part again, now that the lattice takes part of the field: its neighbours
    // and none at all, screened at the chosen model's parameters.
    ScoredCandidate latticeStages(const ScoredCandidate& radialFit, const std::vector<int>& radii,
                                  const std::vector<Size>& lattices, int kernel)
    {
        ScoredCandidate radial = radialFit;
        radial.config.asymKernel = kernel;
        ScoredCandidate best = screenLattices(radial, radial.config, lattices);
        if (best.config.lattice.area() == 0)
            return best;
        best = refined(radial, best.config);
        if (best.config.lattice.area() > 0)
        {
            // Screened at another size's parameters a lattice scores a little worse than refined at
            // its own, so a close runner-up is refined too.
            ScoredCandidate runnerUp;
            const ScoredCandidate again = screenLattices(best, radial.config, lattices, &runnerUp);
            if (again.config.lattice != best.config.lattice)
                best = refined(best, again.config);
            else if (runnerUp.cvError < best.cvError * (1 + kScreenSlack))
                best = refined(best, runnerUp.config);
        }
        return best.config.lattice.area() == 0 ? best : radiiAgain(best, radii);
    }

    // Stages 2 and 3 for `kernel` at the parameters of the model chosen with another kernel: the
    // sizes up to the chosen one and then the radii screened there, and only the best refined
    // (latticeStages refines up to three). A smoother kernel needs no finer lattice (the quintic
    // alone took the thin plate's size or a coarser one in every fit measured: bumps, waves, the
    // perf grid), and the finest sizes are the costly screens. Infinite cvError when no size is a
    // candidate.
    ScoredCandidate otherKernel(const ScoredCandidate& chosen, const ModelConfig& radialConfig,
                                const std::vector<int>& radii, const std::vector<Size>& lattices, int kernel)
    {
        ScoredCandidate none;
        none.config = radialConfig;
        none.config.asymKernel = kernel;
        none.theta = chosen.theta;
        const int cap = chosen.config.lattice.area() > 0 ? chosen.config.lattice.area() : std::numeric_limits<int>::max();
        std::vector<Size> sizes;
        for (const Size& s : lattices)
            if (s.area() <= cap)
                sizes.push_back(s);
        ScoredCandidate best = screenLattices(none, none.config, sizes);
        if (best.config.lattice.area() == 0)
            return best;
        best = screenRadii(best, radii, chosen.theta);
        return scorer_.evaluate(best.config, chosen.theta);
    }

    // Stage 3's candidates around `chosen` (the neighbouring numbers of radii and none at all)
    // screened at theta: the best of them and chosen.
    ScoredCandidate screenRadii(const ScoredCandidate& chosen, const std::vector<int>& radii, const Theta& theta)
    {
        ScoredCandidate best = chosen;
        if (radii.size() == 1)
            return best;
        const auto pos = std::find(radii.begin(), radii.end(), chosen.config.numRadii);
        std::vector<int> around(1, radii.front());
        if (pos != radii.end())
        {
            if (pos - radii.begin() > 1)   // the count below, unless it is the front already listed
                around.push_back(*(pos - 1));
            if (pos + 1 != radii.end())
                around.push_back(*(pos + 1));
        }
        for (int M : around)
        {
            if (M == chosen.config.numRadii)
                continue;
            ModelConfig c = chosen.config;
            c.numRadii = M;
            consider(best, scorer_.screen(c, theta));
        }
        return best;
    }

    // The incumbent or the lattice size on top of radialConfig that beats it, screened at the
    // incumbent's parameters (its own size is not screened again); runnerUp, if given, receives the
    // best screened size. Every size is screened, coarser ones included, except from a lattice-free
    // incumbent with several views: the target moves between them, so a lattice can fit only what
    // stays fixed in the image, the optic's smooth field, and once two sizes in a row have not
    // helped a finer one only costs more (with many views, leave-one-view-out makes the finest
    // screens the fit's dearest). One view cannot tell the target's own departures from the
    // optic's, and those can be local at any scale (a target that is not flat): a coarse lattice
    // that does not see them says nothing of a finer one.
    ScoredCandidate screenLattices(const ScoredCandidate& incumbent, const ModelConfig& radialConfig,
                                   const std::vector<Size>& lattices, ScoredCandidate* runnerUp = nullptr)
    {
        ScoredCandidate best = incumbent;
        const bool everySize = incumbent.config.lattice.area() > 0 || oneView_;
        const int patience = everySize ? (int)lattices.size() : 2;
        int worse = 0;
        for (size_t i = 1; i < lattices.size() && worse < patience; i++)
        {
            if (lattices[i] == incumbent.config.lattice)
                continue;
            ModelConfig c = radialConfig;
            c.quadratic = true;
            c.lattice = lattices[i];
            c.refineCenter = false;
            const ScoredCandidate cand = scorer_.screen(c, incumbent.theta);
            if (runnerUp && cand.cvError < runnerUp->cvError)
                *runnerUp = cand;
            worse = cand.cvError < best.cvError ? 0 : worse + 1;
            consider(best, cand);
        }
        return best;
    }

    // cfg refined from incumbent's parameters, or the incumbent if the refined cfg does not beat it.
    ScoredCandidate refined(const ScoredCandidate& incumbent, const ModelConfig& cfg)
    {
        ScoredCandidate best = incumbent;
        consider(best, scorer_.evaluate(cfg, incumbent.theta));
        return best;
    }

    const GenericDistortion::Params& params_;
    Size imageSize_;
    CandidateScorer scorer_;
    CandidateRanking ranking_;
    Theta start_;  // the paper's initialisation
    bool oneView_;
    double fieldMargin_;   // the polynomial field's margin over the choice (kFieldWins)
};

} // namespace

bool isLensLike(const DistortionModel& model, const std::vector<Point2d>& idealNodes, double* minDet,
                double* required)
{
    // 0.05: a twentyfold compression of area is a fold in all but name (the model's inverse then
    // amplifies node noise twentyfold). 4: the most compressed image region may be four times as
    // compressed as the most compressed node; a lens's compression grows smoothly beyond its nodes,
    // while a radial part bending back makes it grow without bound.
    const double kFoldMargin = 0.05, kExtrapolationFactor = 4;
    const double det = model.minJacobianDeterminant();
    const double atNodes = model.minJacobianDeterminant(idealNodes);
    const double need = std::max(kFoldMargin, std::min(atNodes, 1.0) / kExtrapolationFactor);
    if (minDet)
        *minDet = det;
    if (required)
        *required = need;
    return det >= need;
}

std::string describeStructure(const ModelConfig& c)
{
    const std::string kernel = c.lattice.area() > 0 && c.asymKernel != KERNEL_OF_BASE
        ? std::string(" (") + rbfKernelName(c.asymKernel) + ")" : std::string();
    const std::string poly = c.polyDegree > 0 ? ", polynomial field degree " + std::to_string(c.polyDegree) : std::string();
    char buf[200];
    std::snprintf(buf, sizeof(buf), "radii %d, quadratic %s, quartic %s, lattice %dx%d%s%s", c.numRadii,
                  c.quadratic ? "on" : "off", c.quartic ? "on" : "off", c.lattice.width, c.lattice.height,
                  kernel.c_str(), poly.c_str());
    return buf;
}

bool scoresByView(const VarProProblem& problem, int folds)
{
    return folds < 2 && problem.numViews() >= kMinViewFolds;
}

double crossValidationError(const VarProProblem& problem, const LinearSystem& sys, double smoothing, int folds)
{
    const CrossValidation scores = problem.crossValidation();
    if (folds >= 2)
        return scores.kfoldError(sys, smoothing, folds);
    if (scoresByView(problem, folds))
        return scores.viewFoldError(sys, smoothing);
    // With a lattice, from its ridge path: a fraction of the cost of factorising the whole system.
    return sys.kr > 0 ? scores.gcvError(sys, scores.ridgeSpectrum(sys), smoothing) : scores.gcvError(sys, smoothing);
}

ScoredCandidate selectModel(const std::vector<ViewData>& views, const DistortionModel& base, const Theta& start,
                            const GenericDistortion::Params& params, double centerPrior, std::string& log,
                            std::vector<ScoredCandidate>* alternatives)
{
    Selector selector(views, base, start, params, centerPrior, log);
    ScoredCandidate best = selector.search();
    if (alternatives)
        *alternatives = closeAlternatives(selector.scored(), best);
    if (!std::isfinite(best.cvError))
    {
        std::string fixed;
        if (params.numControlRadii > 0)
            fixed += cv::format("; Params::numControlRadii = %d asks for as many weights", params.numControlRadii);
        if (params.controlLattice.area() > 0)
            fixed += cv::format("; Params::controlLattice = %d x %d asks for %d weights", params.controlLattice.width,
                                params.controlLattice.height, 2 * params.controlLattice.area());
        if (params.polynomialDegree > 0)
            fixed += cv::format("; Params::polynomialDegree = %d", params.polynomialDegree);
        CV_Error(Error::StsBadArg, cv::format("GenericDistortion::fit: too few nodes for any candidate model (%d nodes "
                                              "in %d view(s), %d residuals%s)", numResiduals(views) / 2, (int)views.size(),
                                              numResiduals(views), fixed.c_str()));
    }
    return best;
}

}}} // namespace cv::microdistort::detail
