// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// Joint refinement of the centre of distortion and the view homographies with every RBF weight
// solved linearly inside (variable projection) (internal).

#ifndef OPENCV_MICRODISTORT_REFINEMENT_HPP
#define OPENCV_MICRODISTORT_REFINEMENT_HPP

#include "cross_validation.hpp"
#include "linear_system.hpp"
#include "model_state.hpp"
#include "rbf.hpp"
#include "regularized_solve.hpp"
#include <Eigen/Core>

namespace cv {
namespace microdistort {
namespace detail {

/** ModelConfig::asymKernel: the lattice keeps the base model's kernel. Apart from every RBFKernel,
    RBF_AUTOMATIC included (the selection resolves that before a candidate is built). */
const int KERNEL_OF_BASE = -2;

/** One candidate model structure. */
struct ModelConfig
{
    int numRadii = 0;        //!< control radii of delta (0 = none)
    Size lattice;            //!< control lattice (Size() = none)
    bool quadratic = false;  //!< thin-prism tail
    bool quartic = false;    //!< its quartic order (OpenCV's s2, s4)
    int polyDegree = 0;      //!< polynomial field in place of a lattice (0 = none); contains the tail
    double smoothing = 0;    //!< ridge weight relative to the diagonal of the normal matrix
    int asymKernel = KERNEL_OF_BASE;   //!< RBFKernel of the lattice, or KERNEL_OF_BASE
    /** Refine the COD with this candidate. A lattice field can mimic most of a COD shift, so with a
        lattice the COD stays where the lattice-free fit put it (the split is a convention). */
    bool refineCenter = true;
};

/** Nonlinear parameters: COD and one homography per view, in normalised coordinates
    (target: per-view centred and scaled; image: DistortionModel's normalisation). */
struct Theta
{
    Point2d center;               //!< COD, normalised image units
    std::vector<Matx33d> H;       //!< normalised target -> normalised ideal image, H(2,2) = 1
};

/** theta, whose homographies are normalised by the targets of `from`, re-expressed for the targets
    of `to`: the same views with other nodes (mis-detected ones left out or taken back). Each view's
    target normalisation follows its nodes' centroid and spread, so the same normalised homography
    is another pixel homography on other nodes (measured: a chessboard view of 54 corners without
    2 of them, tens of px). */
Theta transferTheta(const Theta& theta, const std::vector<ViewData>& from, const std::vector<ViewData>& to);

/** Variable-projection problem for one configuration. */
class CV_EXPORTS VarProProblem
{
public:
    /** @param views         the data
        @param base          image size and kernels (radialKernel, asymKernel) set
        @param config        model structure
        @param start         start of the refinement (fixes the control radii and the ridge scaling)
        @param estimateCenter refine the COD (otherwise it stays at start.center)
        @param centerPrior   weight (px per px) of a weak pull of the COD to start.center; 0 = none */
    VarProProblem(const std::vector<ViewData>& views, const DistortionModel& base, const ModelConfig& config,
                  const Theta& start, bool estimateCenter, double centerPrior);

    /** Changes the smoothing of the configuration (the regulariser's scaling stays). */
    void setSmoothing(double smoothing) { config_.smoothing = smoothing; }

    /** Levenberg-Marquardt over Theta with the linear weights projected out. */
    Theta refine(const Theta& start, const TermCriteria& criteria) const;

    /** Normal equations at theta. */
    LinearSystem buildSystem(const Theta& theta) const;
    /** The same without a copy: the problem's own system when theta is its start, otherwise the
        system assembled into scratch (reusing its memory). */
    const LinearSystem& buildSystem(const Theta& theta, LinearSystem& scratch) const;
    /** Ridge-regularised weights (reduced layout) for the given normal equations and smoothing. */
    Eigen::VectorXd solveWeights(const LinearSystem& sys, double smoothing, LinearSolveInfo* info = nullptr) const;
    /** Whether solveWeights() needs the rank-revealing fallback for this system and smoothing. */
    bool weightsNeedFallback(const LinearSystem& sys, double smoothing) const;

    /** The cross-validation scores of this problem's systems (valid while the problem lives). */
    CrossValidation crossValidation() const { return CrossValidation(R_, numNonlinear(), views_); }
    int numViews() const { return (int)views_.size(); }

    /** The model at theta with weights from `smoothing`, without a covariance; beta, if given,
        receives the weights in the reduced layout. */
    DistortionModel modelAt(const Theta& theta, const LinearSystem& sys, double smoothing,
                            LinearSolveInfo* info = nullptr, Eigen::VectorXd* beta = nullptr) const;
    /** modelAt() with the residual sum of squares and, unless withCovariance is false, the
        covariance of the full linear parameters (sandwich estimate with the residual variance). */
    DistortionModel makeModel(const Theta& theta, const LinearSystem& sys, double smoothing, double* rss,
                              LinearSolveInfo* info, bool withCovariance = true) const;

    /** Covariance (px^2) of the COD at a refined theta from the Gauss-Newton approximation
        sigma^2 (J^T J)^-1 with sigma^2 from the residuals; zero when the COD is not refined. */
    Matx22d centerCovariance(const Theta& theta) const;

    /** Pixel homography target -> ideal frame for view v. */
    Matx33d pixelHomography(const Theta& theta, int v) const;
    /** Ideal-frame positions (px) of every node at theta, views in order. */
    std::vector<Point2d> idealNodes(const Theta& theta) const;
    /** Normalised homography of view v from a pixel one. */
    Matx33d normalisedHomography(const Matx33d& Hpx, int v) const;

    int numNodes() const { return numNodes_; }
    int numLinear() const { return (int)R_.rows(); }
    int numNonlinear() const { return (estimateCenter_ ? 2 : 0) + 8 * (int)views_.size(); }

private:
    struct Evaluation;
    void evaluate(const Theta& theta, Evaluation& ev) const;   // residual augmented with the ridge and prior terms
    Eigen::MatrixXd jacobian(const Theta& theta, const Evaluation& ev) const;
    /** d(data residuals) / d(nonlinear parameters) at theta and the weights beta, without the
        projection of the weights' re-solve (2N x numNonlinear()). */
    Eigen::MatrixXd dataJacobian(const Theta& theta, const Eigen::VectorXd& beta) const;
    Theta unpack(const Eigen::VectorXd& x) const;
    Eigen::VectorXd pack(const Theta& theta) const;
    DistortionModel structureAt(const Theta& theta) const;
    /** Reduced linear layout -> full layout (DistortionModel's): radial weights radialT_ beta,
        lattice weights Z alpha, the tail as it is. */
    Eigen::MatrixXd reducedToFull(const DistortionModel& m) const;
    void assembleSystem(const Theta& theta, LinearSystem& sys) const;   // buildSystem() without the copy
    void assembleRows(const Theta& theta, LinearSystem& sys) const;     // t, Sx, Sy and A
    /** The ridge rows L_R X of R_ = L_R^T L_R, from L_R's lattice blocks alone: stored dense, L_R
        would be one more P x P matrix per candidate, zero but for those blocks. */
    Eigen::MatrixXd ridgeRows(const Eigen::MatrixXd& X) const;

    const std::vector<ViewData>& views_;
    DistortionModel base_;         // structure (radii, lattice, quadratic) with zero weights
    ModelConfig config_;
    bool estimateCenter_;
    double centerPrior_;
    Theta start_;                         // the prior's centre, and where startSystem_ is
    int numNodes_ = 0;
    std::vector<Matx33d> targetNorm_;     // per view: target -> normalised target
    std::vector<std::vector<Point2d> > targetN_;
    SideConditionBasis basis_;            // side-condition null space Z of the lattice
    Eigen::MatrixXd R_;                   // regulariser (reduced layout), zero on the tails
    Eigen::MatrixXd rootBlock_;           // L, with L^T L each lattice coordinate's block of R_ (kr x kr)
    Eigen::MatrixXd radialT_;             // radial weights = radialT_ * solved ones (empty: the same)
    LinearSystem startSystem_;            // the normal equations at start_
};

}}} // namespace cv::microdistort::detail

#endif
