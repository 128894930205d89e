// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "precomp.hpp"
#include "point_inverse.hpp"
#include "batch_eval.hpp"

namespace cv {
namespace microdistort {
namespace detail {

namespace {

/** Points per batch: enough to amortise the per-centre broadcasts, small enough for the stack. */
const int kBlock = 128;
/** Plain Newton steps before a point is handed to the safeguarded scalar inverse. From the
    lattice start (~1e-3 px) one step converges; from the first-order start (~0.1 px) two or three. */
const int kFastSteps = 4;
/** A Newton step this small (px) leaves a residual of ~|D''| step^2, far below 1e-9 px. */
const double kSmallStepPx = 1e-3;
/** Inverse lattice: 64 px cells over the model image. Without a lattice given, one is built for
    a call with at least this many points per node, to amortise solving the nodes. */
const int kLatticeShift = 6;
const int kPointsPerNode = 16;

/** Newton iterations for n points of one block; u holds the start values. A step whose remainder
    bound (NewtonStepOut::bound) is within tol / 2 finishes its point: from a good start this is the
    one evaluation per point. Otherwise a point whose last step was below kSmallStepPx is expected
    to have converged: it is checked by a value-only evaluation first (the Jacobian costs extra),
    and evaluated again with the Jacobian only if not. */
void newtonBlock(const BatchModel& bm, const DistortionModel& model, const Point2d* d, int n, Point2d* u,
                 uchar* ok, int maxIter, double tol)
{
    CV_Assert(n > 0 && n <= kBlock);
    int act[kBlock], steps[kBlock];
    bool wantJ[kBlock];
    double px[kBlock], py[kBlock], tx[kBlock], ty[kBlock], ex[kBlock], ey[kBlock];
    double nx[kBlock], ny[kBlock], resid[kBlock], stepLen[kBlock], bound[kBlock];
    const NewtonStepOut so(nx, ny, resid, stepLen, bound);
    int m = 0;
    for (int i = 0; i < n; i++)
    {
        ok[i] = 0;
        steps[i] = 0;
        wantJ[i] = true;
        act[m++] = i;
    }
    const int fastSteps = std::min(kFastSteps, maxIter);
    while (m > 0)
    {
        // Each active point goes to one pass of this round, as it stands at the round's start: a
        // value-only point found unconverged is stepped in the next round, not again in this one.
        int passIdx[2][kBlock], passCnt[2] = { 0, 0 };
        for (int k = 0; k < m; k++)
        {
            const int pass = wantJ[act[k]] ? 1 : 0;
            passIdx[pass][passCnt[pass]++] = act[k];
        }
        int next = 0;   // at most one entry per point of this round: act[0 .. next) <= m
        for (int pass = 0; pass < 2; pass++)   // value-only points, then those needing the Jacobian
        {
            const bool withJ = pass == 1;
            const int* idx = passIdx[pass];
            const int cnt = passCnt[pass];
            if (cnt == 0)
                continue;
            for (int k = 0; k < cnt; k++)
            {
                px[k] = u[idx[k]].x;
                py[k] = u[idx[k]].y;
                tx[k] = d[idx[k]].x;
                ty[k] = d[idx[k]].y;
            }
            if (withJ)
            {
                newtonStepBatch(bm, px, py, tx, ty, cnt, so);
            }
            else
            {
                evalForwardBatch(bm, px, py, cnt, ex, ey, nullptr);
                for (int k = 0; k < cnt; k++)
                    resid[k] = std::hypot(ex[k] - tx[k], ey[k] - ty[k]);
            }
            for (int k = 0; k < cnt; k++)
            {
                const int i = idx[k];
                if (withJ && steps[i] < fastSteps && bound[k] <= 0.5 * tol && std::isfinite(nx[k]) && std::isfinite(ny[k]))
                {
                    u[i] = Point2d(nx[k], ny[k]);   // its residual is the step's remainder (up to rounding)
                    ok[i] = 1;
                    continue;
                }
                if (resid[k] <= tol && std::isfinite(px[k]) && std::isfinite(py[k]))
                {
                    ok[i] = 1;
                    continue;
                }
                if (!std::isfinite(resid[k]) || steps[i] >= fastSteps)
                    continue;   // left to the safeguarded inverse below
                if (!withJ)
                {
                    wantJ[i] = true;   // not converged after all: step from here
                    act[next++] = i;
                    continue;
                }
                if (!(stepLen[k] >= 0))
                    continue;   // singular Jacobian
                u[i] = Point2d(nx[k], ny[k]);
                steps[i]++;
                wantJ[i] = !(stepLen[k] <= kSmallStepPx);
                act[next++] = i;
            }
        }
        m = next;
    }
    for (int i = 0; i < n; i++)
        if (!ok[i])
            ok[i] = model.inverse(d[i], u[i], maxIter, tol) ? 1 : 0;
}

/** Points i0 .. i0 + m of `data` (interleaved pairs of `depth`) into p. */
void loadBlock(const void* data, int depth, int i0, int m, Point2d* p)
{
    if (depth == CV_64F)
    {
        std::memcpy(p, static_cast<const Point2d*>(data) + i0, m * sizeof(Point2d));
        return;
    }
    const Point2f* f = static_cast<const Point2f*>(data) + i0;
    for (int k = 0; k < m; k++)
        p[k] = Point2d(f[k].x, f[k].y);
}

/** p into points i0 .. i0 + m of `data`. */
void storeBlock(void* data, int depth, int i0, int m, const Point2d* p)
{
    if (depth == CV_64F)
    {
        std::memcpy(static_cast<Point2d*>(data) + i0, p, m * sizeof(Point2d));
        return;
    }
    Point2f* f = static_cast<Point2f*>(data) + i0;
    for (int k = 0; k < m; k++)
        f[k] = Point2f((float)p[k].x, (float)p[k].y);
}

void checkPointPairs(const PointPairs& points, int n)
{
    CV_CheckGE(n, 0, "number of points must be non-negative");
    CV_Check(points.depth, points.depth == CV_32F || points.depth == CV_64F, "points must be CV_32F or CV_64F");
    CV_Assert(n == 0 || (points.in && points.out));
}

/** body(i0, m) for the blocks [i0, i0 + m) of kBlock points covering n, in parallel. */
template<typename Body>
void forEachBlock(int n, double nstripes, const Body& body)
{
    parallel_for_(Range(0, (n + kBlock - 1) / kBlock), [&](const Range& r) {
        for (int b = r.start; b < r.end; b++)
            body(b * kBlock, std::min(kBlock, n - b * kBlock));
    }, nstripes);
}

/** D(u) for n <= kBlock points (batched SIMD evaluation). */
void forwardBlock(const BatchModel& bm, const Point2d* u, int n, Point2d* d)
{
    CV_Assert(n > 0 && n <= kBlock);
    double px[kBlock] = { 0 }, py[kBlock] = { 0 }, ex[kBlock], ey[kBlock];
    for (int k = 0; k < n; k++)
    {
        px[k] = u[k].x;
        py[k] = u[k].y;
    }
    evalForwardBatch(bm, px, py, n, ex, ey, nullptr);
    for (int k = 0; k < n; k++)
        d[k] = Point2d(ex[k], ey[k]);
}

/** First-order starts u = d - (D(d) - d) for n <= kBlock points. */
void firstOrderStart(const BatchModel& bm, const Point2d* d, int n, Point2d* u)
{
    forwardBlock(bm, d, n, u);
    for (int k = 0; k < n; k++)
        u[k] = 2 * d[k] - u[k];
}

} // namespace

InverseLattice::InverseLattice(const DistortionModel& model, int maxIter, double tol)
{
    CV_Assert(!model.empty());
    const BatchModelStorage storage(model);
    const BatchModel& bm = storage.get();
    const Size sz = model.imageSize;
    const int h = 1 << kLatticeShift;
    v_.h = h;
    v_.nx = latticeCells(sz.width, kLatticeShift);
    v_.ny = latticeCells(sz.height, kLatticeShift);
    v_.xmax = sz.width - 1.0;
    v_.ymax = sz.height - 1.0;
    const int cols = v_.nx + 3, total = cols * (v_.ny + 3);
    std::vector<Point2d> d(total);
    for (int j = 0; j < v_.ny + 3; j++)
        for (int i = 0; i < cols; i++)
            d[j * cols + i] = Point2d((i - 1.0) * h, (j - 1.0) * h);
    g_.resize(total);
    std::vector<uchar> ok(total);
    forEachBlock(total, -1, [&](int i0, int m) {
        firstOrderStart(bm, &d[i0], m, &g_[i0]);
        newtonBlock(bm, model, &d[i0], m, &g_[i0], &ok[i0], maxIter, tol);
    });
    // A node without an inverse (far outside the data the field may fold) disables its cells.
    for (int k = 0; k < total; k++)
        g_[k] = ok[k] ? g_[k] - d[k] : Point2d(std::numeric_limits<double>::quiet_NaN(), 0.0);
    v_.g = &g_[0].x;
}

int InverseLattice::numNodes(Size sz)
{
    return (latticeCells(sz.width, kLatticeShift) + 3) * (latticeCells(sz.height, kLatticeShift) + 3);
}

void InverseLattice::start(const Point2d* d, int n, Point2d* u, uchar* valid) const
{
    inverseStartBatch(v_, &d[0].x, n, &u[0].x, valid);
}

void forwardPoints(const DistortionModel& model, const PointPairs& points, int n)
{
    CV_INSTRUMENT_REGION();
    CV_Assert(!model.empty());
    checkPointPairs(points, n);
    if (n == 0)
        return;
    const BatchModelStorage storage(model);
    forEachBlock(n, n / 4096.0, [&](int i0, int m) {
        Point2d u[kBlock], d[kBlock];
        loadBlock(points.in, points.depth, i0, m, u);
        forwardBlock(storage.get(), u, m, d);
        storeBlock(points.out, points.depth, i0, m, d);
    });
}

int inversePoints(const DistortionModel& model, const PointPairs& points, int n, uchar* status,
                  int maxIter, double tol, const InverseLattice* lattice)
{
    CV_INSTRUMENT_REGION();
    CV_Assert(!model.empty());
    checkPointPairs(points, n);
    CV_CheckGT(tol, 0.0, "tolerance must be positive");
    if (n == 0)
        return 0;
    const BatchModelStorage storage(model);
    const BatchModel& bm = storage.get();
    std::unique_ptr<InverseLattice> own;
    if (!lattice && n >= kPointsPerNode * InverseLattice::numNodes(model.imageSize))
    {
        own.reset(new InverseLattice(model, maxIter, tol));
        lattice = own.get();
    }

    std::vector<uchar> okBuf(status ? 0 : (size_t)n);
    uchar* ok = status ? status : okBuf.data();
    forEachBlock(n, n / 4096.0, [&](int i0, int m) {
        Point2d d[kBlock], u[kBlock];
        loadBlock(points.in, points.depth, i0, m, d);
        // Points without a lattice start get the first-order one, batched.
        uchar started[kBlock] = { 0 };
        if (lattice)
            lattice->start(d, m, u, started);
        int rest[kBlock], numRest = 0;
        for (int k = 0; k < m; k++)
            if (!started[k])
                rest[numRest++] = k;
        if (numRest > 0)
        {
            Point2d dr[kBlock], ur[kBlock];
            for (int k = 0; k < numRest; k++)
                dr[k] = d[rest[k]];
            firstOrderStart(bm, dr, numRest, ur);
            for (int k = 0; k < numRest; k++)
                u[rest[k]] = ur[k];
        }
        newtonBlock(bm, model, d, m, u, ok + i0, maxIter, tol);
        storeBlock(points.out, points.depth, i0, m, u);
    });
    int failed = 0;
    for (int i = 0; i < n; i++)
        failed += ok[i] ? 0 : 1;
    return failed;
}

}}} // namespace cv::microdistort::detail
