// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "precomp.hpp"
#include "refinement.hpp"
#include "dense_products.hpp"
#include "rbf.hpp"
#include "batch_eval.hpp"
#include "homography.hpp"

#include <Eigen/Dense>

namespace cv {
namespace microdistort {
namespace detail {

namespace {

const double kStepTolerancePx = 1e-6;
// When the Gauss-Newton step would lower the cost by less than this part of the noise variance of
// one residual (Delta chi^2 < 1e-3), the optimum is about 3 % of the parameters' standard deviation
// away: the refinement has converged, whatever relative decrease Params::criteria asks. Further
// steps change the cost at the level of the solves' rounding.
const double kChiSquareTolerance = 1e-3;

Matx33d targetNormalisation(const std::vector<Point2d>& a)
{
    Point2d m(0, 0);
    for (const Point2d& p : a)
        m += p;
    m *= 1.0 / a.size();
    double d = 0;
    for (const Point2d& p : a)
        d += cv::norm(p - m);
    d /= a.size();
    CV_CheckGT(d, 0.0, "target points are all identical");
    const double s = std::sqrt(2.0) / d;
    return Matx33d(s, 0, -s * m.x, 0, s, -s * m.y, 0, 0, 1);
}

} // namespace

Theta transferTheta(const Theta& theta, const std::vector<ViewData>& from, const std::vector<ViewData>& to)
{
    CV_CheckEQ(from.size(), to.size(), "transferTheta: the same views");
    CV_CheckEQ(theta.H.size(), from.size(), "transferTheta: one homography per view");
    Theta out = theta;
    for (size_t v = 0; v < from.size(); v++)
    {
        const Matx33d H = theta.H[v] * targetNormalisation(from[v].target) * targetNormalisation(to[v].target).inv();
        out.H[v] = H * (1.0 / H(2, 2));
    }
    return out;
}

namespace {

bool sameTheta(const Theta& a, const Theta& b)
{
    if (a.center != b.center || a.H.size() != b.H.size())
        return false;
    for (size_t v = 0; v < a.H.size(); v++)
        if (a.H[v] != b.H[v])
            return false;
    return true;
}

} // namespace

VarProProblem::VarProProblem(const std::vector<ViewData>& views, const DistortionModel& base,
                             const ModelConfig& config, const Theta& start, bool estimateCenter, double centerPrior)
    : views_(views), base_(base), config_(config), estimateCenter_(estimateCenter && config.refineCenter),
      centerPrior_(centerPrior), start_(start)
{
    CV_CheckEQ(start.H.size(), views.size(), "VarProProblem: one start homography per view");
    base_.center = base_.origin + start.center * base_.scale;
    CV_Assert(config.asymKernel != RBF_AUTOMATIC);
    base_.setLattice(config.lattice, config.asymKernel != KERNEL_OF_BASE ? config.asymKernel : base.asymKernel);
    base_.useQuadratic = config.quadratic;
    base_.quadratic = Vec2d();
    base_.useQuartic = config.quartic;
    base_.quartic = Vec2d();
    base_.setPolynomial(config.polyDegree);
    base_.covariance.release();

    for (const ViewData& v : views_)
    {
        numNodes_ += (int)v.target.size();
        const Matx33d T = targetNormalisation(v.target);
        targetNorm_.push_back(T);
        std::vector<Point2d> an(v.target.size());
        for (size_t i = 0; i < an.size(); i++)
            an[i] = applyHomography(T, v.target[i]);
        targetN_.push_back(an);
    }
    // The radii span the nodes' ideal radii too: under a strong barrel those reach a quarter and
    // more beyond the image corners, where the spline would only extrapolate (quadratically, for
    // the cubic kernel) and could not follow the profile.
    double rmaxNodes = 0;
    if (config.numRadii > 0)
    {
        for (size_t v = 0; v < views_.size(); v++)
            for (const Point2d& a : targetN_[v])
                rmaxNodes = std::max(rmaxNodes, cv::norm(applyHomography(start.H[v], a) - start.center));
    }
    base_.setRadii(config.numRadii, base.radialKernel, rmaxNodes);

    const int K = base_.numControl();
    Eigen::MatrixXd C(K, 2);
    for (int k = 0; k < K; k++)
        C.row(k) << base_.controlPoints[k].x, base_.controlPoints[k].y;
    if (K > 0)
        // At least affine (the gauge: H owns the affine part), and as high as the kernel's order
        // needs for w^T Phi w to be a semi-norm (quadratic for the quintic): with affine
        // conditions only, a quintic lattice's regulariser is indefinite.
        basis_ = SideConditionBasis(C, std::max(1, rbfMinTailDegree(base_.asymKernel)));

    // Regulariser R = L^T L (reduced layout), on the lattice only: the kernel's native energy
    // w^T Phi w on the side-condition null space (for the thin plate, the bending energy, so the
    // smoothing gives a smoothing spline), scaled to the mean energy of the lattice's data columns,
    // so `smoothing` means the same for every kernel, lattice and image size. The radial spline has
    // few knots and its number is chosen by cross-validation: a ridge there only biases it.
    const int M = config.numRadii, kr = K > 0 ? (int)basis_.Z().cols() : 0;
    const int P = M + 2 * kr + base_.numTail();
    R_ = Eigen::MatrixXd::Zero(P, P);
    assembleRows(start, startSystem_);
    radialT_ = startSystem_.orthonormalRadialBasis();
    startSystem_.applyRadialBasis(radialT_);
    startSystem_.formNormalEquations();
    if (kr > 0)
    {
        const LinearSystem& sys = startSystem_;
        Eigen::MatrixXd E =
            product(basis_.Z(), product(rbfDesign(C, C, base_.asymKernel, base_.asymShape), basis_.Z()), true);
        E = 0.5 * (E + E.transpose());
        if (E.trace() < 0)   // conditionally negative definite kernels (linear, multiquadric)
            E = -E;
        const double dataEnergy = sys.N.diagonal().segment(M, 2 * kr).mean();
        // On the side-condition null space the energy is positive definite, and Cholesky gives a
        // square root at a small part of an eigendecomposition's cost; when rounding has left it
        // semi-definite, it is clipped at zero in its eigenbasis instead.
        Eigen::MatrixXd Eb;
        const Eigen::LLT<Eigen::MatrixXd> llt(E);
        if (llt.info() == Eigen::Success)
        {
            const double gain = dataEnergy * kr / E.trace();
            Eb = gain * E;
            rootBlock_ = std::sqrt(gain) * Eigen::MatrixXd(llt.matrixU());
        }
        else
        {
            const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(E);
            const Eigen::VectorXd ev = es.eigenvalues().cwiseMax(0.0);
            const double gain = ev.sum() > 0 ? dataEnergy * kr / ev.sum() : 0.0;
            Eb = es.eigenvectors() * (gain * ev).asDiagonal() * es.eigenvectors().transpose();
            rootBlock_ = (gain * ev).cwiseSqrt().asDiagonal() * es.eigenvectors().transpose();
        }
        for (int b = 0; b < 2; b++)
            R_.block(M + b * kr, M + b * kr, kr, kr) = Eb;
    }
}

Eigen::MatrixXd VarProProblem::ridgeRows(const Eigen::MatrixXd& X) const
{
    Eigen::MatrixXd out = Eigen::MatrixXd::Zero(X.rows(), X.cols());
    const int kr = (int)rootBlock_.rows(), M = config_.numRadii;
    for (int b = 0; b < 2 && kr > 0; b++)
        out.middleRows(M + b * kr, kr).noalias() = rootBlock_ * X.middleRows(M + b * kr, kr);
    return out;
}

Eigen::MatrixXd VarProProblem::reducedToFull(const DistortionModel& m) const
{
    const int M = m.numRadial(), K = m.numControl(), q = m.numTail();
    const int kr = K > 0 ? (int)basis_.Z().cols() : 0;
    Eigen::MatrixXd T = Eigen::MatrixXd::Zero(M + 2 * K + q, M + 2 * kr + q);
    if (radialT_.size() > 0)
        T.topLeftCorner(M, M) = radialT_;
    else
        T.topLeftCorner(M, M).setIdentity();
    if (K > 0)
    {
        T.block(M, M, K, kr) = basis_.Z();
        T.block(M + K, M + kr, K, kr) = basis_.Z();
    }
    if (q)
        T.bottomRightCorner(q, q).setIdentity();
    return T;
}

DistortionModel VarProProblem::structureAt(const Theta& theta) const
{
    DistortionModel m = base_;
    m.center = m.origin + theta.center * m.scale;
    return m;
}

// The design has a block structure that the normal equations exploit: the radial and tail columns
// (S) are dense in the x and y rows, while a lattice weight for x acts only on x rows and one for y
// only on y rows, both through the same kernel matrix A = Phi Z (N x kr). So the lattice blocks of
// B^T B are A^T A twice (no x-y coupling), and only S couples to both: about N kr^2 flops instead
// of 8 N kr^2 for the dense product. B itself is never formed (2N x P would be most of the memory
// traffic of a fit); Phi is formed and reduced a block of nodes at a time.
LinearSystem VarProProblem::buildSystem(const Theta& theta) const
{
    LinearSystem sys;
    return buildSystem(theta, sys);
}

const LinearSystem& VarProProblem::buildSystem(const Theta& theta, LinearSystem& scratch) const
{
    // Every candidate's scoring and refinement starts where the problem was made.
    if (sameTheta(theta, start_))
        return startSystem_;
    assembleSystem(theta, scratch);
    return scratch;
}

void VarProProblem::assembleSystem(const Theta& theta, LinearSystem& sys) const
{
    assembleRows(theta, sys);
    sys.formNormalEquations();
}

void VarProProblem::assembleRows(const Theta& theta, LinearSystem& sys) const
{
    const int kNodeBlock = 256;   // rows of Phi per reduction: a few hundred KB
    const DistortionModel m = structureAt(theta);
    const int M = m.numRadial(), K = m.numControl(), q = m.numTail();
    const int full = m.numLinear();
    const int kr = K > 0 ? (int)basis_.Z().cols() : 0;
    const int S = M + q, N = numNodes_;
    sys.M = M;
    sys.kr = kr;
    sys.q = q;

    sys.t.resize(2 * N);
    sys.Sx.resize(N, S);
    sys.Sy.resize(N, S);
    sys.A.resize(N, kr);
    std::vector<int> viewStart(1, 0);   // first node of each view, then N
    for (const auto& tv : targetN_)
        viewStart.push_back(viewStart.back() + (int)tv.size());
    // Blocks of kNodeBlock nodes are independent (their rows of S, A and t) and fixed by the node
    // order, so the system is the same for any number of threads.
    const int numBlocks = (N + kNodeBlock - 1) / kNodeBlock;
    parallel_for_(Range(0, numBlocks), [&](const Range& range) {
        std::vector<double> bx(full), by(full);
        std::vector<Point2d> ub(kNodeBlock);
        Eigen::MatrixXd Phi;
        for (int blk = range.start; blk < range.end; blk++)
        {
            const int i0 = blk * kNodeBlock, i1 = std::min(N, i0 + kNodeBlock);
            int v = (int)(std::upper_bound(viewStart.begin(), viewStart.end(), i0) - viewStart.begin()) - 1;
            for (int i = i0; i < i1; i++)
            {
                while (i >= viewStart[v + 1])
                    v++;
                const int j = i - viewStart[v];
                const Point2d u = m.origin + applyHomography(theta.H[v], targetN_[v][j]) * m.scale;
                ub[i - i0] = u;
                if (full > 0)
                    m.basis(u, bx.data(), by.data(), false);
                for (int c = 0; c < M; c++)
                {
                    sys.Sx(i, c) = bx[c];
                    sys.Sy(i, c) = by[c];
                }
                for (int c = 0; c < q; c++)
                {
                    sys.Sx(i, M + c) = bx[M + 2 * K + c];
                    sys.Sy(i, M + c) = by[M + 2 * K + c];
                }
                const Point2d r = views_[v].image[j] - u;
                sys.t[i] = r.x;
                sys.t[N + i] = r.y;
            }
            if (K > 0)
            {
                Phi.resize(i1 - i0, K);
                m.latticeKernel(ub.data(), i1 - i0, Phi.data());
                basis_.applyQ(Phi);
                sys.A.middleRows(i0, i1 - i0) = Phi.rightCols(kr);
            }
        }
    });
    sys.clearVanishingRadialColumns();
    sys.applyRadialBasis(radialT_);
}

Eigen::VectorXd VarProProblem::solveWeights(const LinearSystem& sys, double smoothing, LinearSolveInfo* info) const
{
    if (sys.N.rows() == 0)
        return Eigen::VectorXd();
    return solveNormalRegularized(sys.N, sys.g, smoothing, R_, info);
}

bool VarProProblem::weightsNeedFallback(const LinearSystem& sys, double smoothing) const
{
    return sys.N.rows() > 0 && !solvesWithoutFallback(sys.N, sys.g, smoothing, R_);
}

struct VarProProblem::Evaluation
{
    const LinearSystem* start = nullptr;   // the problem's own system, when theta is its start
    LinearSystem own;                      // otherwise the system at theta
    const LinearSystem& sys() const { return start ? *start : own; }
    Eigen::VectorXd beta;     // reduced linear weights at theta
    Eigen::VectorXd r;        // [data residuals (2N) | ridge rows (P) | COD prior (0 or 2)]
    double cost = 0;
};

void VarProProblem::evaluate(const Theta& theta, Evaluation& ev) const
{
    const LinearSystem& sys = buildSystem(theta, ev.own);
    ev.start = &sys == &startSystem_ ? &startSystem_ : nullptr;
    ev.beta = solveWeights(sys, config_.smoothing);
    const int P = (int)ev.beta.size();
    const bool prior = estimateCenter_ && centerPrior_ > 0;
    ev.r.resize(sys.t.size() + P + (prior ? 2 : 0));
    ev.r.head(sys.t.size()) = sys.residual(ev.beta);
    if (P > 0)
        ev.r.segment(sys.t.size(), P) = -std::sqrt(config_.smoothing) * ridgeRows(ev.beta);
    if (prior)
    {
        const Point2d dc = (theta.center - start_.center) * (centerPrior_ * base_.scale);
        ev.r[ev.r.size() - 2] = dc.x;
        ev.r[ev.r.size() - 1] = dc.y;
    }
    ev.cost = ev.r.squaredNorm();
}

// At fixed weights the data residual of node i moves by -J_D(u_i) du_i/dtheta - dD/dc dc/dtheta.
Eigen::MatrixXd VarProProblem::dataJacobian(const Theta& theta, const Eigen::VectorXd& beta) const
{
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(2 * numNodes_, numNonlinear());
    DistortionModel m = structureAt(theta);
    if (beta.size() > 0)
    {
        const Eigen::MatrixXd T = reducedToFull(m);
        const Eigen::VectorXd full = T * beta;
        m.setLinear(full.data());
    }
    // D and its Jacobian at every node in one batched (SIMD) evaluation.
    std::vector<double> ux(numNodes_), uy(numNodes_), dxv(numNodes_), dyv(numNodes_), jd(4 * (size_t)numNodes_);
    int row = 0;
    for (size_t v = 0; v < views_.size(); v++)
        for (size_t i = 0; i < targetN_[v].size(); i++, row++)
        {
            const Point2d u = m.origin + applyHomography(theta.H[v], targetN_[v][i]) * m.scale;
            ux[row] = u.x;
            uy[row] = u.y;
        }
    evalForwardBatch(BatchModelStorage(m).get(), ux.data(), uy.data(), numNodes_, dxv.data(), dyv.data(), jd.data());
    // The COD enters only through the radial and tail terms: central differences of D in c.
    const bool centerFree = estimateCenter_ && config_.numRadii > 0;
    const double hc = 1e-3;   // px
    const double fd = m.scale / (2 * hc);   // per normalised unit of the COD
    std::vector<double> dc[4][2];
    if (centerFree)
    {
        for (int k = 0; k < 4; k++)
        {
            DistortionModel mc = m;
            (k < 2 ? mc.center.x : mc.center.y) += k % 2 ? -hc : hc;
            dc[k][0].resize(numNodes_);
            dc[k][1].resize(numNodes_);
            evalForwardBatch(BatchModelStorage(mc).get(), ux.data(), uy.data(), numNodes_, dc[k][0].data(),
                             dc[k][1].data(), nullptr);
        }
    }

    row = 0;
    const int c0 = estimateCenter_ ? 2 : 0;
    for (size_t v = 0; v < views_.size(); v++)
    {
        const Matx33d& H = theta.H[v];
        const int col = c0 + 8 * (int)v;
        for (size_t i = 0; i < targetN_[v].size(); i++, row++)
        {
            const Point2d a = targetN_[v][i];
            const double w = H(2, 0) * a.x + H(2, 1) * a.y + 1.0;
            const Point2d un((ux[row] - m.origin.x) / m.scale, (uy[row] - m.origin.y) / m.scale);
            const double* JD = &jd[4 * (size_t)row];
            // du (px) / dh for h0..h7
            const double s = m.scale / w;
            const double dux[8] = { s * a.x, s * a.y, s, 0, 0, 0, -s * un.x * a.x, -s * un.x * a.y };
            const double duy[8] = { 0, 0, 0, s * a.x, s * a.y, s, -s * un.y * a.x, -s * un.y * a.y };
            for (int k = 0; k < 8; k++)
            {
                J(row, col + k) = -(JD[0] * dux[k] + JD[1] * duy[k]);
                J(numNodes_ + row, col + k) = -(JD[2] * dux[k] + JD[3] * duy[k]);
            }
            if (centerFree)
            {
                J(row, 0) = -(dc[0][0][row] - dc[1][0][row]) * fd;
                J(numNodes_ + row, 0) = -(dc[0][1][row] - dc[1][1][row]) * fd;
                J(row, 1) = -(dc[2][0][row] - dc[3][0][row]) * fd;
                J(numNodes_ + row, 1) = -(dc[2][1][row] - dc[3][1][row]) * fd;
            }
        }
    }
    return J;
}

// Variable projection with Kaufman's Jacobian: dataJacobian() projected onto the orthogonal
// complement of the (ridge-augmented) design accounts for the weights re-solving.
Eigen::MatrixXd VarProProblem::jacobian(const Theta& theta, const Evaluation& ev) const
{
    const int n2 = (int)ev.sys().t.size(), P = (int)ev.beta.size();
    const bool prior = estimateCenter_ && centerPrior_ > 0;
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(ev.r.size(), numNonlinear());
    J.topRows(n2) = dataJacobian(theta, ev.beta);
    if (P > 0)
    {
        // (I - Baug A^-1 Baug^T) on the [data | ridge] rows; the ridge rows of J are zero.
        Eigen::MatrixXd A = ev.sys().N + config_.smoothing * R_;
        Eigen::MatrixXd X = ev.sys().designTransposeTimes(J.topRows(n2));
        // Cholesky (blocked, in place) when A is positive definite, as it is whenever it has a
        // ridge; the pivoted LDLT otherwise.
        if (choleskyInPlace(A))
            choleskySolveInPlace(A, X);
        else
        {
            A = ev.sys().N + config_.smoothing * R_;   // the Cholesky attempt overwrote it
            PivotedLdlt(A).solveInPlace(X);
        }
        ev.sys().subtractDesignTimes(X, J.topRows(n2));
        J.middleRows(n2, P) = -std::sqrt(config_.smoothing) * ridgeRows(X);
    }
    if (prior)
    {
        J(J.rows() - 2, 0) = J(J.rows() - 1, 1) = centerPrior_ * base_.scale;
    }
    return J;
}

Eigen::VectorXd VarProProblem::pack(const Theta& theta) const
{
    Eigen::VectorXd x(numNonlinear());
    int k = 0;
    if (estimateCenter_)
    {
        x[k++] = theta.center.x;
        x[k++] = theta.center.y;
    }
    for (const Matx33d& H : theta.H)
        for (int i = 0; i < 8; i++)
            x[k++] = H.val[i];
    return x;
}

Theta VarProProblem::unpack(const Eigen::VectorXd& x) const
{
    Theta theta;
    int k = 0;
    theta.center = start_.center;
    if (estimateCenter_)
    {
        theta.center = Point2d(x[0], x[1]);
        k = 2;
    }
    theta.H.resize(views_.size());
    for (Matx33d& H : theta.H)
    {
        for (int i = 0; i < 8; i++)
            H.val[i] = x[k++];
        H.val[8] = 1.0;
    }
    return theta;
}

Theta VarProProblem::refine(const Theta& start, const TermCriteria& criteria) const
{
    const int maxIter = (criteria.type & TermCriteria::COUNT) ? criteria.maxCount : 50;
    const double eps = (criteria.type & TermCriteria::EPS) ? criteria.epsilon : 1e-10;

    Eigen::VectorXd x = pack(start);
    Evaluation ev, evn;   // current and trial; swapped on success, so their memory is reused
    evaluate(unpack(x), ev);
    const int n = (int)x.size();
    const double dof = std::max(1.0, (double)ev.sys().t.size() - ev.beta.size() - n);
    double mu = -1, growth = 2;
    for (int it = 0; it < maxIter; it++)
    {
        const Eigen::MatrixXd J = jacobian(unpack(x), ev);
        const Eigen::MatrixXd A = gram(J);
        const Eigen::VectorXd g = J.transpose() * ev.r;
        const double dmax = std::max(A.diagonal().maxCoeff(), 1e-300);
        // What the undamped (Gauss-Newton) step would gain by the linearisation: below the relative
        // decrease asked, or below kChiSquareTolerance, the optimum is nearer than any step can
        // tell apart (a damped step's small gain, by contrast, says nothing of the distance).
        Eigen::MatrixXd An = A;
        An.diagonal().array() += 1e-12 * dmax;
        const double gauss = g.dot(An.ldlt().solve(g));
        if (gauss < std::max(eps * ev.cost, kChiSquareTolerance * ev.cost / dof))
            return unpack(x);
        if (mu < 0)
            mu = 1e-4;
        bool improved = false;
        Eigen::VectorXd dx;
        for (int tries = 0; tries < 12; tries++)
        {
            Eigen::MatrixXd Ad = A;
            for (int k = 0; k < n; k++)
                Ad(k, k) += mu * std::max(A(k, k), 1e-12 * dmax);
            dx = Ad.ldlt().solve(-g);
            evaluate(unpack(x + dx), evn);
            if (std::isfinite(evn.cost) && evn.cost < ev.cost)
            {
                // Nielsen's update from the gain ratio (the decrease over the one the linearisation
                // predicts): a step only partly trusted keeps the damping, so that along the valleys
                // where the homographies trade with the weights the steps are not by turns too long
                // and too short.
                const double predicted = -2 * g.dot(dx) - dx.dot(A * dx);
                const double gain = predicted > 0 ? (ev.cost - evn.cost) / predicted : 1.0;
                const double rel = (ev.cost - evn.cost) / std::max(ev.cost, 1e-300);
                x += dx;
                std::swap(ev, evn);
                mu = std::max(mu * std::max(1.0 / 3, 1 - std::pow(2 * gain - 1, 3)), 1e-15);
                growth = 2;
                improved = true;
                if (rel < eps)
                    return unpack(x);
                break;
            }
            mu *= growth;
            growth *= 2;
        }
        // Normalised parameters move nodes by about |dx| * scale px: below a micro-pixel, stop.
        if (!improved || dx.lpNorm<Eigen::Infinity>() * base_.scale < kStepTolerancePx)
            break;
    }
    return unpack(x);
}

DistortionModel VarProProblem::modelAt(const Theta& theta, const LinearSystem& sys, double smoothing,
                                       LinearSolveInfo* info, Eigen::VectorXd* beta) const
{
    DistortionModel m = structureAt(theta);
    m.covariance = Mat();
    if (sys.N.rows() == 0)
    {
        if (beta)
            beta->resize(0);
        return m;
    }
    const Eigen::VectorXd b = solveWeights(sys, smoothing, info);
    const Eigen::VectorXd full = reducedToFull(m) * b;
    m.setLinear(full.data());
    if (beta)
        *beta = b;
    return m;
}

DistortionModel VarProProblem::makeModel(const Theta& theta, const LinearSystem& sys, double smoothing,
                                         double* rss, LinearSolveInfo* info, bool withCovariance) const
{
    Eigen::VectorXd beta;
    LinearSolveInfo solveInfo;
    DistortionModel m = modelAt(theta, sys, smoothing, &solveInfo, &beta);
    if (info)
        *info = solveInfo;
    const double n = (double)sys.t.size();
    if (sys.N.rows() == 0)
    {
        if (rss)
            *rss = sys.t.squaredNorm();
        return m;
    }
    const double r2 = sys.residual(beta).squaredNorm();
    if (rss)
        *rss = r2;
    if (!withCovariance)
        return m;
    const Eigen::MatrixXd T = reducedToFull(m);
    // Sandwich covariance of the ridge estimate: A^-1 Nh A^-1 sigma^2, A = Nh + lambda R, with Nh
    // the weights' normal matrix with the homographies free (Schur complement of their block):
    // the ideal frame moves with the weights (a barrel's scale and perspective trade against the
    // homography's), which a covariance at fixed homographies leaves out (measured on a 30 %
    // barrel: errors 1.9 times the standard deviation between the centre and the corners).
    const Eigen::MatrixXd Jh = dataJacobian(theta, beta).rightCols(8 * (int)views_.size());
    const Eigen::MatrixXd BtJ = sys.designTransposeTimes(Jh);
    const Eigen::MatrixXd Nh = sys.N - BtJ * (Jh.transpose() * Jh).completeOrthogonalDecomposition().solve(BtJ.transpose());
    // A is inverted by Cholesky when it is positive definite, and by the pseudo-inverse (several
    // times the cost) otherwise.
    Eigen::MatrixXd A = Nh + smoothing * R_;
    Eigen::MatrixXd Ainv;
    if (!solveInfo.usedFallback && choleskyInPlace(A))
    {
        Ainv = Eigen::MatrixXd::Identity(A.rows(), A.cols());
        choleskySolveInPlace(A, Ainv);
    }
    else
        Ainv = (Nh + smoothing * R_).completeOrthogonalDecomposition().pseudoInverse();
    const double df = Ainv.cwiseProduct(Nh.transpose()).sum();   // tr(A^-1 Nh)
    const double sigma2 = r2 / std::max(n - df - numNonlinear(), 1.0);
    // A^-1 Nh A^-1 as A^-1 - lambda A^-1 R A^-1 (Nh = A - lambda R; also for the pseudo-inverse):
    // where Nh is null (radii beyond every node, whose columns are then the same there), A^-1 is
    // of order 1/lambda, and the product with Nh would multiply Nh's rounding by it twice (hundreds
    // of px at the nodes of 6 views that leave 5 of 8 radii beyond them).
    const Eigen::MatrixXd TC = product(T, Eigen::MatrixXd(Ainv - smoothing * product(product(Ainv, R_), Ainv)));
    const Eigen::MatrixXd cov = product(T, TC.transpose()) * sigma2;
    m.covariance.create((int)cov.rows(), (int)cov.cols(), CV_64F);
    for (int i = 0; i < cov.rows(); i++)
        for (int j = 0; j < cov.cols(); j++)
            m.covariance.at<double>(i, j) = cov(i, j);
    return m;
}

Matx22d VarProProblem::centerCovariance(const Theta& theta) const
{
    if (!estimateCenter_ || config_.numRadii == 0)
        return Matx22d();
    Evaluation ev;
    evaluate(theta, ev);
    const Eigen::MatrixXd J = jacobian(theta, ev);
    const Eigen::MatrixXd cov = (J.transpose() * J).completeOrthogonalDecomposition().pseudoInverse();
    const double n = (double)ev.sys().t.size();
    const double dof = std::max(n - numLinear() - numNonlinear(), 1.0);
    const double sigma2 = ev.sys().t.size() ? ev.r.head(ev.sys().t.size()).squaredNorm() / dof : 0.0;
    const double s2 = base_.scale * base_.scale * sigma2;
    return Matx22d(cov(0, 0) * s2, cov(0, 1) * s2, cov(1, 0) * s2, cov(1, 1) * s2);
}

Matx33d VarProProblem::pixelHomography(const Theta& theta, int v) const
{
    const double s = base_.scale;
    const Matx33d Sinv(s, 0, base_.origin.x, 0, s, base_.origin.y, 0, 0, 1);
    Matx33d H = Sinv * theta.H[v] * targetNorm_[v];
    return H * (1.0 / H(2, 2));
}

std::vector<Point2d> VarProProblem::idealNodes(const Theta& theta) const
{
    std::vector<Point2d> u;
    u.reserve(numNodes_);
    for (size_t v = 0; v < views_.size(); v++)
    {
        const Matx33d H = pixelHomography(theta, (int)v);
        for (const Point2d& a : views_[v].target)
            u.push_back(applyHomography(H, a));
    }
    return u;
}

Matx33d VarProProblem::normalisedHomography(const Matx33d& Hpx, int v) const
{
    const double s = base_.scale;
    const Matx33d S(1 / s, 0, -base_.origin.x / s, 0, 1 / s, -base_.origin.y / s, 0, 0, 1);
    Matx33d H = S * Hpx * targetNorm_[v].inv();
    return H * (1.0 / H(2, 2));
}

}}} // namespace cv::microdistort::detail
