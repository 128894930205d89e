// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "test_precomp.hpp"
#include "../src/candidate_ranking.hpp"

namespace opencv_test { namespace {

using cv::microdistort::detail::CandidateRanking;
using cv::microdistort::detail::closeAlternatives;
using cv::microdistort::detail::kIndistinguishable;
using cv::microdistort::detail::kMaxAlternatives;
using cv::microdistort::detail::ScoredCandidate;
using cv::microdistort::detail::kLensLikeSlack;
using cv::microdistort::detail::kSimplerWins;

const int kResiduals = 2 * 2000;

ScoredCandidate candidate(int radii, Size lattice, double cvError, bool lensLike = true, bool illConditioned = false)
{
    ScoredCandidate c;
    c.config.numRadii = radii;
    c.config.quadratic = true;
    c.config.lattice = lattice;
    c.cvError = cvError;
    c.lensLike = lensLike;
    c.illConditioned = illConditioned;
    return c;
}

TEST(Microdistort_CandidateRanking, complexity_counts_the_linear_parameters)
{
    ScoredCandidate c = candidate(4, Size(5, 3), 1);
    EXPECT_EQ(4 + 2 + 2 * 15, CandidateRanking::complexity(c.config));
    c.config.quartic = true;
    EXPECT_EQ(4 + 4 + 2 * 15, CandidateRanking::complexity(c.config));
    c.config.lattice = Size();
    c.config.quadratic = c.config.quartic = false;
    c.config.polyDegree = 3;   // (3 + 1)(3 + 2) - 8 terms, one fewer with a radial part
    EXPECT_EQ(4 + 11, CandidateRanking::complexity(c.config));
}

TEST(Microdistort_CandidateRanking, a_richer_candidate_must_win_by_the_margin)
{
    const CandidateRanking ranking(kResiduals);
    const ScoredCandidate best = candidate(3, Size(8, 6), 0.100);
    const double m = kSimplerWins;
    EXPECT_FALSE(ranking.takes(best, candidate(3, Size(10, 8), 0.100 * std::exp(-0.5 * m))));
    EXPECT_TRUE(ranking.takes(best, candidate(3, Size(10, 8), 0.100 * std::exp(-1.5 * m))));
    // A simpler one wins a tie, and loses when it is worse by more than the margin.
    EXPECT_TRUE(ranking.takes(best, candidate(3, Size(6, 4), 0.100 * std::exp(0.5 * m))));
    EXPECT_FALSE(ranking.takes(best, candidate(3, Size(6, 4), 0.100 * std::exp(1.5 * m))));
    // An explicit margin replaces the default one.
    EXPECT_FALSE(ranking.takes(best, candidate(3, Size(10, 8), 0.100 * std::exp(-1.5 * m)), 2 * m));
}

TEST(Microdistort_CandidateRanking, lattice_free_candidates_pay_bics_charge)
{
    const CandidateRanking ranking(kResiduals);
    const double perParameter = (0.5 * std::log((double)kResiduals) - 1) / kResiduals;
    ASSERT_GT(3 * perParameter, kSimplerWins);   // otherwise this test would not tell the two apart
    const ScoredCandidate best = candidate(2, Size(), 0.100);
    const ScoredCandidate richer = candidate(5, Size(), 0.100);
    EXPECT_NEAR(3 * perParameter, ranking.requiredMargin(best, richer), 1e-15);
    EXPECT_FALSE(ranking.takes(best, candidate(5, Size(), 0.100 * std::exp(-2.9 * perParameter))));
    EXPECT_TRUE(ranking.takes(best, candidate(5, Size(), 0.100 * std::exp(-3.1 * perParameter))));
    // With a lattice on either side the nominal count says little: the plain margin.
    EXPECT_EQ(kSimplerWins, ranking.requiredMargin(best, candidate(5, Size(4, 3), 0.1)));
}

TEST(Microdistort_CandidateRanking, a_lens_like_candidate_wins_within_the_slack_only)
{
    const CandidateRanking ranking(kResiduals);
    const ScoredCandidate folding = candidate(8, Size(), 0.100, false);
    // Worse by less than the slack: the lens-like one is taken, and is not displaced by a better
    // scored model that folds.
    const ScoredCandidate lens = candidate(3, Size(), 0.100 * 0.9 * kLensLikeSlack);
    EXPECT_TRUE(ranking.takes(folding, lens));
    EXPECT_FALSE(ranking.takes(lens, folding));
    EXPECT_TRUE(ranking.takesAlternative(folding, lens, 0));
    EXPECT_FALSE(ranking.takesAlternative(lens, folding, 0));
    // Many times worse (a homography against a strong barrel): the scores decide.
    const ScoredCandidate farOff = candidate(0, Size(), 0.100 * 1.1 * kLensLikeSlack);
    EXPECT_FALSE(ranking.takes(folding, farOff));
    EXPECT_TRUE(ranking.takes(farOff, folding));
    EXPECT_TRUE(ranking.takesAlternative(farOff, folding, 0));
}

TEST(Microdistort_CandidateRanking, a_candidate_without_a_score_never_wins)
{
    const CandidateRanking ranking(kResiduals);
    const double inf = std::numeric_limits<double>::infinity();
    EXPECT_FALSE(ranking.takes(candidate(3, Size(), 0.1, false), candidate(2, Size(), inf)));
    EXPECT_FALSE(ranking.takesAlternative(candidate(3, Size(), 0.1, false), candidate(2, Size(), inf), 0));
    // The first finite candidate is taken over the empty incumbent, lens-like or not.
    EXPECT_TRUE(ranking.takes(ScoredCandidate(), candidate(3, Size(), 0.1, false)));
}

TEST(Microdistort_CandidateRanking, an_alternative_must_win_clearly_and_be_well_conditioned)
{
    const CandidateRanking ranking(kResiduals);
    const ScoredCandidate best = candidate(3, Size(8, 6), 0.100);
    const double minMargin = 1e-2;
    // Even a simpler alternative must beat the choice by minMargin.
    EXPECT_FALSE(ranking.takesAlternative(best, candidate(3, Size(6, 4), 0.100 * std::exp(-0.5 * minMargin)), minMargin));
    EXPECT_TRUE(ranking.takesAlternative(best, candidate(3, Size(6, 4), 0.100 * std::exp(-1.5 * minMargin)), minMargin));
    // An ill-conditioned alternative's score is not its error: not taken over a well-conditioned
    // choice, however good, but compared on score with an ill-conditioned one.
    EXPECT_FALSE(ranking.takesAlternative(best, candidate(3, Size(6, 4), 0.010, true, true), minMargin));
    const ScoredCandidate illBest = candidate(3, Size(8, 6), 0.100, true, true);
    EXPECT_TRUE(ranking.takesAlternative(illBest, candidate(3, Size(6, 4), 0.010, true, true), minMargin));
}

TEST(Microdistort_CandidateRanking, close_alternatives_are_the_other_structures_scored_as_well)
{
    const ScoredCandidate chosen = candidate(2, Size(), 0.100);
    const double edge = 0.100 * (1 + kIndistinguishable);
    std::vector<ScoredCandidate> scored;
    scored.push_back(candidate(2, Size(), 0.099));                  // the choice itself, screened elsewhere
    scored.push_back(candidate(3, Size(), 0.1002));                  // close
    scored.push_back(candidate(3, Size(), 0.1001));                  // the same structure, better: kept instead
    scored.push_back(candidate(4, Size(), 0.096));                   // better, lost by a rule: close
    scored.push_back(candidate(5, Size(), 1.001 * edge));            // beyond the margin
    scored.push_back(candidate(6, Size(), 0.100, false));            // not lens-like
    scored.push_back(candidate(2, Size(6, 4), 0.100, true, true));   // ill-conditioned
    scored.push_back(candidate(2, Size(8, 6), 0.999 * edge));        // close, a lattice
    const std::vector<ScoredCandidate> close = closeAlternatives(scored, chosen);
    ASSERT_EQ(3u, close.size());
    EXPECT_EQ(4, close[0].config.numRadii);   // best score first
    EXPECT_EQ(3, close[1].config.numRadii);
    EXPECT_EQ(0.1001, close[1].cvError);
    EXPECT_EQ(Size(8, 6), close[2].config.lattice);
    // The same lattice with another kernel is another structure.
    ScoredCandidate quintic = candidate(2, Size(8, 6), 0.1003);
    quintic.config.asymKernel = cv::microdistort::RBF_QUINTIC;
    EXPECT_EQ(1u, closeAlternatives(std::vector<ScoredCandidate>(1, quintic), candidate(2, Size(8, 6), 0.100)).size());
    // Without a score the choice has no alternatives.
    EXPECT_TRUE(closeAlternatives(scored, candidate(2, Size(), std::numeric_limits<double>::infinity())).empty());
}

TEST(Microdistort_CandidateRanking, close_alternatives_are_at_most_a_few)
{
    std::vector<ScoredCandidate> scored;
    for (int M = 2; M < 2 + 2 * kMaxAlternatives; M++)
        scored.push_back(candidate(M, Size(), 0.100 + 1e-5 * (10 - M)));
    const std::vector<ScoredCandidate> close = closeAlternatives(scored, candidate(0, Size(), 0.100));
    ASSERT_EQ((size_t)kMaxAlternatives, close.size());
    for (size_t k = 1; k < close.size(); k++)
        EXPECT_LE(close[k - 1].cvError, close[k].cvError);
    EXPECT_EQ(1 + 2 * kMaxAlternatives, close[0].config.numRadii);   // the best scored
}

}} // namespace
