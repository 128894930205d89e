// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// How the automatic model selection compares two scored candidates (internal).

#ifndef OPENCV_MICRODISTORT_CANDIDATE_RANKING_HPP
#define OPENCV_MICRODISTORT_CANDIDATE_RANKING_HPP

#include "refinement.hpp"

namespace cv {
namespace microdistort {
namespace detail {

/** A candidate after its own refinement of (COD, H) and its cross-validation score. */
struct ScoredCandidate
{
    ModelConfig config;
    Theta theta;
    Theta start;   //!< the start its problem was built from, which placed its control radii
    double cvError = std::numeric_limits<double>::infinity();   //!< RMS px of held-out 2-D residuals
    /** Its weights need the rank-revealing fallback of the solve (known for refined lattice
        candidates when the lattice kernel is automatic; false otherwise). */
    bool illConditioned = false;
    /** isLensLike() of its model (checked for refined candidates; true for screened ones). */
    bool lensLike = true;
};

/** A richer candidate must beat the incumbent by this fraction of its score to be taken, and a
    simpler one may lose by as much. Small: near the noise floor a systematic error of 0.1 sigma
    changes the score by only 0.5 %. */
const double kSimplerWins = 2e-3;

/** The lens-like candidate of two, one of which is not lens-like (isLensLike()), wins while its
    score is at most this many times the other's. A model that folds or collapses the image beyond
    its nodes must not win on a slightly better score; one that is many times better at the nodes
    is the better model there, and the fit then reports that it is not lens-like rather than
    returning a lens-like model that is far off at every node. */
const double kLensLikeSlack = 2;

/** Candidates whose scores differ by less than this fraction cannot be told apart by them: between
    candidates GCV differs by up to about 0.7 % by chance (waves at sigma 0.1, 500 nodes), and on a
    Brown-Conrady view at a 160 px pitch 3 radii scored within 0.7 % of the 2 chosen and had 24-48 %
    less error in 4 of 5 seeds. */
const double kIndistinguishable = 1e-2;

/** Alternatives kept for the spread of the choice: the closest few; more add time, not coverage. */
const int kMaxAlternatives = 3;

/** The candidates of `scored` that cross-validation cannot tell from `chosen`: other structures
    (ModelConfig but its smoothing), lens-like and well-conditioned, whose score is at most
    kIndistinguishable above chosen's (a better score included: it lost by a rule); each structure
    once, at its best score, at most kMaxAlternatives of them, best score first. */
CV_EXPORTS std::vector<ScoredCandidate> closeAlternatives(const std::vector<ScoredCandidate>& scored,
                                                          const ScoredCandidate& chosen);

/** The rules by which selectModel() decides between two scored candidates: scores compared in log
    with a margin that favours the simpler candidate, the lens-like candidate first within
    kLensLikeSlack, and a candidate without a finite score never taken. Stateless but for the number
    of residuals, which sets BIC's charge per parameter. */
class CV_EXPORTS CandidateRanking
{
public:
    /** @param residuals number of residuals the candidates are fitted to (2 per node). */
    explicit CandidateRanking(int residuals);

    /** Linear parameters a candidate is charged for: radii, tail terms, 2 per lattice point and the
        polynomial field's terms. */
    static int complexity(const ModelConfig& c);

    /** Margin in log score between best and cand that decides for the simpler of the two:
        kSimplerWins, and between lattice-free candidates (every parameter unsmoothed) at least
        BIC's charge beyond GCV's, (ln(n) / 2 - 1) / n per parameter of difference over n
        residuals. */
    double requiredMargin(const ScoredCandidate& best, const ScoredCandidate& cand) const;

    /** Whether cand replaces best: cand is lens-like, best is not, and cand's score is within
        kLensLikeSlack of best's; or, lens-likeness not deciding, cand's score is below best's by
        `margin` (richer cand) or above it by less than `margin` (simpler or equally rich cand).
        @param margin log-score margin; negative = requiredMargin(). */
    bool takes(const ScoredCandidate& best, const ScoredCandidate& cand, double margin = -1) const;

    /** Whether an alternative to best's asymmetric part, refined on its own, replaces it: as takes()
        with a margin of at least minMargin on the score in either direction of complexity, and never
        an ill-conditioned cand over a well-conditioned best by score. */
    bool takesAlternative(const ScoredCandidate& best, const ScoredCandidate& cand, double minMargin) const;

private:
    /** +1 when cand wins on lens-likeness, -1 when best does, 0 when the scores decide. */
    static int lensOrder(const ScoredCandidate& best, const ScoredCandidate& cand);

    int residuals_;
};

}}} // namespace cv::microdistort::detail

#endif
