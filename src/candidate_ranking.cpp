// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "precomp.hpp"
#include "candidate_ranking.hpp"
#include "polynomial_field.hpp"

namespace cv {
namespace microdistort {
namespace detail {

namespace {

bool sameStructure(const ModelConfig& a, const ModelConfig& b)
{
    return a.numRadii == b.numRadii && a.lattice == b.lattice && a.quadratic == b.quadratic && a.quartic == b.quartic &&
           a.polyDegree == b.polyDegree && (a.lattice.area() == 0 || a.asymKernel == b.asymKernel);
}

} // namespace

std::vector<ScoredCandidate> closeAlternatives(const std::vector<ScoredCandidate>& scored, const ScoredCandidate& chosen)
{
    std::vector<ScoredCandidate> close;
    if (!std::isfinite(chosen.cvError))
        return close;
    for (const ScoredCandidate& c : scored)
    {
        if (!std::isfinite(c.cvError) || !c.lensLike || c.illConditioned || sameStructure(c.config, chosen.config) ||
            c.cvError > chosen.cvError * (1 + kIndistinguishable))
            continue;
        auto same = std::find_if(close.begin(), close.end(),
                                 [&](const ScoredCandidate& k) { return sameStructure(k.config, c.config); });
        if (same == close.end())
            close.push_back(c);
        else if (c.cvError < same->cvError)
            *same = c;
    }
    std::stable_sort(close.begin(), close.end(),
                     [](const ScoredCandidate& a, const ScoredCandidate& b) { return a.cvError < b.cvError; });
    if (close.size() > (size_t)kMaxAlternatives)
        close.resize(kMaxAlternatives);
    return close;
}

CandidateRanking::CandidateRanking(int residuals) : residuals_(residuals)
{
    CV_CheckGT(residuals, 0, "CandidateRanking needs the number of residuals");
}

int CandidateRanking::complexity(const ModelConfig& c)
{
    return c.numRadii + (c.quadratic ? 2 : 0) + (c.quartic ? 2 : 0) + 2 * c.lattice.area() +
           numPolynomialTerms(c.polyDegree, c.numRadii > 0);
}

// GCV alone takes a spurious radius often enough among many lattice-free candidates, and one that
// fits noise at the outermost radii costs several times the noise floor there. With a lattice the
// nominal count says little: fewer radii leave more of the field to the lattice.
double CandidateRanking::requiredMargin(const ScoredCandidate& best, const ScoredCandidate& cand) const
{
    const int extra = complexity(cand.config) - complexity(best.config);
    if (cand.config.lattice.area() == 0 && best.config.lattice.area() == 0 && std::isfinite(best.cvError))
        return std::max(kSimplerWins, std::abs(extra) * (0.5 * std::log((double)residuals_) - 1) / residuals_);
    return kSimplerWins;
}

int CandidateRanking::lensOrder(const ScoredCandidate& best, const ScoredCandidate& cand)
{
    if (best.lensLike == cand.lensLike || !std::isfinite(best.cvError) || !std::isfinite(cand.cvError))
        return 0;
    const ScoredCandidate& lens = cand.lensLike ? cand : best;
    const ScoredCandidate& other = cand.lensLike ? best : cand;
    if (lens.cvError > kLensLikeSlack * other.cvError)
        return 0;
    return cand.lensLike ? 1 : -1;
}

bool CandidateRanking::takes(const ScoredCandidate& best, const ScoredCandidate& cand, double margin) const
{
    if (!std::isfinite(cand.cvError))
        return false;
    const int order = lensOrder(best, cand);
    if (order != 0)
        return order > 0;
    if (margin < 0)
        margin = requiredMargin(best, cand);
    const int extra = complexity(cand.config) - complexity(best.config);
    return cand.cvError < best.cvError * std::exp(extra > 0 ? -margin : margin);
}

bool CandidateRanking::takesAlternative(const ScoredCandidate& best, const ScoredCandidate& cand,
                                        double minMargin) const
{
    if (!std::isfinite(cand.cvError))
        return false;
    const int order = lensOrder(best, cand);
    if (order != 0)
        return order > 0;
    const double bar = best.cvError * std::exp(-std::max(minMargin, requiredMargin(best, cand)));
    return cand.cvError < bar && (!cand.illConditioned || best.illConditioned);
}

}}} // namespace cv::microdistort::detail
