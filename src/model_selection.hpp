// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// Automatic choice of the control radii, the control lattice and the smoothing by
// cross-validation over the nodes (internal).

#ifndef OPENCV_MICRODISTORT_MODEL_SELECTION_HPP
#define OPENCV_MICRODISTORT_MODEL_SELECTION_HPP

#include "candidate_ranking.hpp"

namespace cv {
namespace microdistort {
namespace detail {

/** Searches the candidates that `params` leaves open (every fixed knob stays fixed): first the
    radial part (number of radii, quadratic and quartic tail), then the lattice with its smoothing,
    then the radii again with the chosen lattice; with the automatic lattice kernel these two
    stages with the thin plate, then the quintic's lattices and radii screened at that choice's
    parameters and its best refined; then (Params::polynomialDegree automatic) the polynomial
    field in place of the lattice, its degrees refined from the radial fit's parameters, taken when
    it beats the lattice by 0.1 / sqrt(nodes) of its score. A configuration that leaves fewer than
    8 residual degrees of freedom is not a candidate; CandidateRanking decides between two
    candidates.
    Every radial candidate refits the COD and the homographies from `start`, so rich models are not
    favoured by a start taken from a rich model; its smoothing is chosen on a log grid at its
    parameters, which are then refined at that smoothing until the choice settles. Lattice sizes,
    and then the radii next to the chosen ones, are screened at the parameters of the model they
    extend (one linear system and one GCV sweep each), and only the one taken is refined.
    @param log receives one line per candidate.
    @param alternatives if given, receives closeAlternatives() of the scored candidates. */
ScoredCandidate selectModel(const std::vector<ViewData>& views, const DistortionModel& base, const Theta& start,
                            const GenericDistortion::Params& params, double centerPrior, std::string& log,
                            std::vector<ScoredCandidate>* alternatives = nullptr);

/** Whether model can describe a lens over its image: it does not fold there, with a margin, and
    it compresses the image beyond the nodes at most 4 times as much as it does at the nodes
    (idealNodes, px). That is, det dD/du over the image (DistortionModel::minJacobianDeterminant(),
    into minDet if given) is at least max(0.05, det at the nodes / 4) (into required if given). A
    strong barrel compresses its corners legitimately (30 % shorter radii: det about 0.3, nodes
    included); a model whose radial part bends back between the outermost nodes and the corners
    does it where no node asks for it. */
bool isLensLike(const DistortionModel& model, const std::vector<Point2d>& idealNodes, double* minDet = nullptr,
                double* required = nullptr);

/** "radii M, quadratic on|off, quartic on|off, lattice WxH[ (kernel)][, polynomial field degree D]":
    the structure of a candidate, as the selection's log and the fit report name it. */
std::string describeStructure(const ModelConfig& c);

/** Termination of the refinements that compare candidates, and of the passes whose residuals the
    check for mis-detected nodes reads: `criteria`, stopped at a relative decrease of the cost of
    1e-5 at the latest. The final model is refined to `criteria` itself. */
TermCriteria selectionCriteria(const TermCriteria& criteria);

//! Views from which the default cross-validation leaves one view out at a time instead of GCV.
const int kMinViewFolds = 3;

/** Whether crossValidationError() leaves views out: with folds < 2 and kMinViewFolds views or more. */
bool scoresByView(const VarProProblem& problem, int folds);

/** Cross-validation error of a configuration at theta: k-fold over the nodes when folds >= 2,
    else leave-one-view-out (CrossValidation::viewFoldError()) from kMinViewFolds views, else GCV. */
double crossValidationError(const VarProProblem& problem, const LinearSystem& sys, double smoothing, int folds);

}}} // namespace cv::microdistort::detail

#endif
