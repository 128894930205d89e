// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "test_precomp.hpp"
#include "support/truths.hpp"
#include "../src/refinement.hpp"

#include <Eigen/Eigenvalues>

namespace opencv_test { namespace {

using namespace cv::microdistort::detail;

/** One noisy view of the bumps truth and the problem of a radial + lattice configuration at the
    start the fit would use (COD at the image centre, homography from all nodes). */
struct LatticeProblemFixture
{
    std::vector<ViewData> views;
    DistortionModel base;
    Theta start;

    explicit LatticeProblemFixture(int pitchPx)
    {
        const Size size(1224, 1024);
        RNG rng(0x5eed);
        const Ptr<DistortionTruth> truth = makeTruth(TRUTH_RADIAL_BUMPS, size);
        const SyntheticView view = makeGridView(*truth, size, pitchPx, 0.05, rng);
        views.push_back(ViewData{ view.objectPoints2d, view.imagePoints });
        base.setImageSize(size);
        base.radialKernel = cv::microdistort::RBF_CUBIC;
        base.asymKernel = cv::microdistort::RBF_THIN_PLATE;
        start.center = Point2d(0, 0);
        start.H.assign(1, Matx33d::eye());
        const VarProProblem frame(views, base, ModelConfig(), start, false, 0);
        start.H[0] = frame.normalisedHomography(cv::findHomography(view.objectPoints2d, view.imagePoints), 0);
    }
};

// A refinement asked for an unreachable relative decrease stops where the Gauss-Newton step would
// gain less than a thousandth of the noise variance: there, and not at a step that merely gained
// little, for refining on from it gains next to nothing more.
TEST(Microdistort_Refinement, stops_at_the_optimum_when_the_tolerance_cannot_be_met)
{
    const LatticeProblemFixture f(50);
    // Radial with the thin-prism tail, COD refined: nothing is smoothed, so the cost is the RSS.
    ModelConfig cfg;
    cfg.numRadii = 4;
    cfg.quadratic = true;
    const VarProProblem problem(f.views, f.base, cfg, f.start, true, 0);
    const TermCriteria unreachable(TermCriteria::COUNT + TermCriteria::EPS, 500, 1e-30);
    const auto rss = [&](const Theta& t) {
        double r = 0;
        problem.makeModel(t, problem.buildSystem(t), cfg.smoothing, &r, nullptr);
        return r;
    };
    const Theta once = problem.refine(f.start, unreachable);
    const Theta twice = problem.refine(once, unreachable);
    const double r0 = rss(f.start), r1 = rss(once), r2 = rss(twice);
    const double variance = r1 / (2.0 * f.views[0].target.size() - problem.numLinear() - problem.numNonlinear());
    EXPECT_LT(r1, r0 - 100 * variance);   // it did refine: the start's COD and homography are rough
    EXPECT_LE(r1 - r2, 1e-2 * variance);
}

// The ridge path solves the lattice's x and y blocks in tridiagonal form and the free columns (radial
// and tail) through their Schur complement, which has to agree with factorising the whole system,
// with and without free columns.
TEST(Microdistort_CrossValidation, spectral_gcv_matches_direct)
{
    const LatticeProblemFixture f(50);
    for (int variant = 0; variant < 3; variant++)
    {
        SCOPED_TRACE(cv::format("variant %d", variant));
        ModelConfig cfg;
        cfg.numRadii = variant == 0 ? 0 : 4;
        cfg.quadratic = variant > 0;
        cfg.quartic = variant == 2;
        cfg.lattice = Size(8, 6);
        const VarProProblem problem(f.views, f.base, cfg, f.start, true, 0);
        const LinearSystem sys = problem.buildSystem(f.start);
        const CrossValidation scores = problem.crossValidation();
        const RidgeSpectrum spectrum = scores.ridgeSpectrum(sys);
        ASSERT_TRUE(spectrum.valid);
        ASSERT_EQ(sys.kr, spectrum.diag.size());
        ASSERT_EQ(sys.M + sys.q, spectrum.NFF.rows());
        for (int e = -20; e <= -2; e++)
        {
            const double s = std::pow(10.0, 0.5 * e);
            SCOPED_TRACE(cv::format("smoothing %g", s));
            const double direct = scores.gcvError(sys, s), spectral = scores.gcvError(sys, spectrum, s);
            ASSERT_TRUE(std::isfinite(direct));
            EXPECT_NEAR(direct, spectral, 1e-7 * direct);
        }
        // T is similar to L^-1 G L^-T, whose eigenvalues (those of the pencil (G, G + E)) lie in [0, 1].
        Eigen::MatrixXd T = Eigen::MatrixXd::Zero(spectrum.diag.size(), spectrum.diag.size());
        T.diagonal() = spectrum.diag;
        T.diagonal(1) = T.diagonal(-1) = spectrum.sub;
        const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(T).eigenvalues();
        EXPECT_GE(ev.minCoeff(), -1e-9);   // rounding of the transform and of the tridiagonalisation
        EXPECT_LE(ev.maxCoeff(), 1 + 1e-9);
    }
}

// The lattice's weights satisfy the side conditions of its kernel's order: affine for the thin
// plate, affine and quadratic for the quintic (whose regulariser w^T Phi w is a semi-norm only
// then); the quadratic directions are the tail's (thin prism) and the homography's (perspective).
TEST(Microdistort_Refinement, lattice_side_conditions_follow_the_kernel)
{
    const LatticeProblemFixture f(60);
    for (int kernel : { cv::microdistort::RBF_THIN_PLATE, cv::microdistort::RBF_QUINTIC })
    {
        SCOPED_TRACE(cv::format("lattice kernel %d", kernel));
        DistortionModel base = f.base;
        base.asymKernel = kernel;
        ModelConfig cfg;
        cfg.numRadii = 3;
        cfg.quadratic = true;
        cfg.lattice = Size(7, 6);
        cfg.smoothing = 1e-4;
        const VarProProblem problem(f.views, base, cfg, f.start, false, 0);
        const LinearSystem sys = problem.buildSystem(f.start);
        const DistortionModel m = problem.makeModel(f.start, sys, cfg.smoothing, nullptr, nullptr);
        ASSERT_EQ(42, m.numControl());
        double wNorm = 0;
        Vec2d moment[6];   // sum w p(c) for p = 1, x, y, x^2, xy, y^2
        for (int k = 0; k < m.numControl(); k++)
        {
            const Point2d c = m.controlPoints[k];
            const double p[6] = { 1, c.x, c.y, c.x * c.x, c.x * c.y, c.y * c.y };
            for (int j = 0; j < 6; j++)
                moment[j] += m.controlWeights[k] * p[j];
            wNorm += cv::norm(m.controlWeights[k]);
        }
        ASSERT_GT(wNorm, 0.0);
        for (int j = 0; j < 6; j++)
        {
            SCOPED_TRACE(j);
            const double rel = cv::norm(moment[j]) / wNorm;
            if (j < 3 || kernel == cv::microdistort::RBF_QUINTIC)
                EXPECT_LE(rel, 1e-12);
            else
                EXPECT_GT(rel, 1e-6);   // the thin plate is free there
        }
    }
}

TEST(Microdistort_CrossValidation, spectral_gcv_without_linear_part)
{
    const LatticeProblemFixture f(80);
    const VarProProblem problem(f.views, f.base, ModelConfig(), f.start, false, 0);   // homography only
    const LinearSystem sys = problem.buildSystem(f.start);
    const CrossValidation scores = problem.crossValidation();
    const RidgeSpectrum spectrum = scores.ridgeSpectrum(sys);
    ASSERT_TRUE(spectrum.valid);
    EXPECT_EQ(scores.gcvError(sys, 1e-6), scores.gcvError(sys, spectrum, 1e-6));
}

// With one fold per node, k-fold is leave-one-node-out whatever the folds' order, so the downdated
// normal equations must give what a least-squares solve on the other nodes' rows gives.
TEST(Microdistort_CrossValidation, kfold_with_a_fold_per_node_is_leave_one_out)
{
    const LatticeProblemFixture f(90);
    ModelConfig cfg;
    cfg.numRadii = 3;
    cfg.quadratic = true;
    cfg.lattice = Size(5, 4);
    const VarProProblem problem(f.views, f.base, cfg, f.start, true, 0);
    const LinearSystem sys = problem.buildSystem(f.start);
    const int n = sys.numNodes(), P = (int)sys.N.rows();
    ASSERT_GT(2 * n, 4 * P);
    Eigen::MatrixXd B(2 * n, P);
    std::vector<double> row(P);
    for (int r = 0; r < 2 * n; r++)
    {
        sys.designRow(r, row.data());
        B.row(r) = Eigen::Map<const Eigen::RowVectorXd>(row.data(), P);
    }
    double err = 0;
    for (int i = 0; i < n; i++)
    {
        Eigen::MatrixXd Bi(2 * n - 2, P);
        Eigen::VectorXd ti(2 * n - 2);
        for (int r = 0, k = 0; r < 2 * n; r++)
            if (r != i && r != n + i)
            {
                Bi.row(k) = B.row(r);
                ti[k++] = sys.t[r];
            }
        const Eigen::VectorXd beta = Bi.colPivHouseholderQr().solve(ti);
        err += std::pow(sys.t[i] - B.row(i).dot(beta), 2) + std::pow(sys.t[n + i] - B.row(n + i).dot(beta), 2);
    }
    const double loo = std::sqrt(err / n);
    EXPECT_NEAR(problem.crossValidation().kfoldError(sys, 0, n), loo, 1e-6 * loo);
    // Fewer, larger folds hold out more of the lattice's support: never a smaller error here.
    EXPECT_GT(problem.crossValidation().kfoldError(sys, 0, 2), loo);
}

TEST(Microdistort_Refinement, structured_design_products_match_dense_design)
{
    const LatticeProblemFixture f(60);
    ModelConfig cfg;
    cfg.numRadii = 3;
    cfg.quadratic = true;
    cfg.quartic = true;
    cfg.lattice = Size(6, 5);
    const VarProProblem problem(f.views, f.base, cfg, f.start, true, 0);
    const LinearSystem sys = problem.buildSystem(f.start);
    const int rows = (int)sys.t.size(), P = (int)sys.N.rows();
    ASSERT_EQ(rows, 2 * problem.numNodes());
    ASSERT_EQ(P, 3 + 2 * (6 * 5 - 3) + 4);
    // More nodes than one block of buildSystem's kernel reduction, so block edges are covered.
    ASSERT_GT(problem.numNodes(), 256);
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> B(rows, P);
    for (int r = 0; r < rows; r++)
        sys.designRow(r, B.row(r).data());
    const Eigen::MatrixXd Bd = B;
    const double scale = Bd.cwiseAbs().maxCoeff();
    ASSERT_GT(scale, 0);
    EXPECT_LE((Bd.transpose() * Bd - sys.N).cwiseAbs().maxCoeff(), 1e-9 * scale * scale * rows);
    EXPECT_LE((Bd.transpose() * sys.t - sys.g).cwiseAbs().maxCoeff(), 1e-9 * scale * sys.t.cwiseAbs().sum());
    // A lattice x weight never reaches a y row and vice versa.
    EXPECT_EQ(Bd.block(0, 3 + 27, rows / 2, 27).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ(Bd.block(rows / 2, 3, rows / 2, 27).cwiseAbs().maxCoeff(), 0.0);

    cv::RNG rng(0x5d5d);
    Eigen::MatrixXd X(rows, 3), Y(P, 3);
    for (int i = 0; i < X.size(); i++)
        X.data()[i] = rng.uniform(-1.0, 1.0);
    for (int i = 0; i < Y.size(); i++)
        Y.data()[i] = rng.uniform(-1.0, 1.0);
    EXPECT_LE((sys.designTransposeTimes(X) - Bd.transpose() * X).cwiseAbs().maxCoeff(), 1e-10 * scale * rows);
    Eigen::MatrixXd Z = X;
    sys.subtractDesignTimes(Y, Z);
    EXPECT_LE((Z - (X - Bd * Y)).cwiseAbs().maxCoeff(), 1e-10 * scale * P);
    const Eigen::VectorXd beta = Y.col(0);
    EXPECT_LE((sys.residual(beta) - (sys.t - Bd * beta)).cwiseAbs().maxCoeff(), 1e-10 * scale * P);
}

// buildSystem evaluates blocks of nodes in parallel: every row must still be its own node's (a
// block here spans the boundary between two views), and the system the same for any thread count.
TEST(Microdistort_Refinement, design_rows_follow_the_views_for_any_thread_count)
{
    LatticeProblemFixture f(60);
    const SyntheticView second = [&] {
        RNG rng(0x2f2);
        return makeGridView(*makeTruth(TRUTH_RADIAL_BUMPS, f.base.imageSize), f.base.imageSize, 60, 0.05, rng, 8, -0.03);
    }();
    f.views.push_back(ViewData{ second.objectPoints2d, second.imagePoints });
    f.start.H.push_back(Matx33d::eye());
    {
        const VarProProblem frame(f.views, f.base, ModelConfig(), f.start, false, 0);
        f.start.H[1] = frame.normalisedHomography(cv::findHomography(second.objectPoints2d, second.imagePoints), 1);
    }
    ModelConfig cfg;
    cfg.numRadii = 3;
    cfg.quadratic = true;
    cfg.lattice = Size(6, 5);
    const VarProProblem problem(f.views, f.base, cfg, f.start, true, 0);
    const int first = (int)f.views[0].target.size(), N = problem.numNodes();
    ASSERT_GT(first, 256);
    ASSERT_LT(first, 512);   // the second block holds nodes of both views
    ASSERT_GT(N, 2 * 256);   // three blocks

    const LinearSystem sys = problem.buildSystem(f.start);
    for (int i = 0; i < N; i++)
    {
        const int v = i < first ? 0 : 1, j = i - (v ? first : 0);
        const Matx33d H = problem.pixelHomography(f.start, v);
        const Point2d r = f.views[v].image[j] - applyHomography(H, f.views[v].target[j]);
        ASSERT_NEAR(r.x, sys.t[i], 1e-9) << "node " << i;
        ASSERT_NEAR(r.y, sys.t[N + i], 1e-9) << "node " << i;
    }

    const int nthreads = getNumThreads();
    setNumThreads(1);
    const LinearSystem serial = problem.buildSystem(f.start);
    setNumThreads(nthreads);
    EXPECT_EQ(0.0, (serial.t - sys.t).cwiseAbs().maxCoeff());
    EXPECT_EQ(0.0, (serial.N - sys.N).cwiseAbs().maxCoeff());
    EXPECT_EQ(0.0, (serial.g - sys.g).cwiseAbs().maxCoeff());
    EXPECT_EQ(0.0, (serial.A - sys.A).cwiseAbs().maxCoeff());
    EXPECT_EQ(0.0, (serial.Sx - sys.Sx).cwiseAbs().maxCoeff());
}

}} // namespace opencv_test::<anonymous>
