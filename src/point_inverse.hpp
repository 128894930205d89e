// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// Batched evaluation and inversion of the distortion model for distortPoints and undistortPoints
// (internal).

#ifndef OPENCV_MICRODISTORT_POINT_INVERSE_HPP
#define OPENCV_MICRODISTORT_POINT_INVERSE_HPP

#include "distortion_model.hpp"
#include "batch_eval.hpp"

namespace cv {
namespace microdistort {
namespace detail {

/** n points stored as interleaved (x, y) pairs of one depth, CV_32F or CV_64F, as the point
    arrays of the public API are. The batched functions below read and write them block by block,
    so no full-size copy is made in either depth, and the output may be the input (in place). */
struct PointPairs
{
    const void* in = nullptr;
    void* out = nullptr;
    int depth = CV_64F;
    PointPairs(const void* in_, void* out_, int depth_) : in(in_), out(out_), depth(depth_) {}
    PointPairs(const Point2d* in_, Point2d* out_) : in(in_), out(out_), depth(CV_64F) {}
};

/** out[i] = D(in[i]) for n points with the batched SIMD evaluation (the evaluator the inversion
    checks its convergence with), parallel over blocks. */
CV_EXPORTS void forwardPoints(const DistortionModel& model, const PointPairs& points, int n);

/** The interpolated inverse that starts inversePoints: u - d on the nodes of a 64 px lattice over
    the model image (plus an outer ring), solved there to (maxIter, tol), interpolated bicubically
    (~1e-3 px). Building it costs about three model evaluations per node, (W/64 + 3)(H/64 + 3)
    nodes: ~0.2 ms at 2448 x 2048. GenericDistortion keeps one per fitted model. */
class CV_EXPORTS InverseLattice
{
public:
    InverseLattice(const DistortionModel& model, int maxIter, double tol);
    InverseLattice(const InverseLattice&) = delete;
    InverseLattice& operator=(const InverseLattice&) = delete;

    /** Nodes of the lattice for an image of size sz. */
    static int numNodes(Size sz);
    /** Start values for n points; valid[k] = 0 (u[k] untouched) outside the model image or next to
        a node without an inverse. */
    void start(const Point2d* d, int n, Point2d* u, uchar* valid) const;

private:
    InverseLatticeView v_;   //!< g points into g_
    std::vector<Point2d> g_;
};

/** Solves D(u) = d for n points (d = points.in, u = points.out): per point the contract of
    DistortionModel::inverse (|D(u) - d| <= tol px, or u = NaN and status 0), batched: Newton steps
    with the analytic Jacobian on blocks of points (SIMD model evaluation), started from `lattice`
    (or, without one, from an InverseLattice built for this call when n is large enough to pay for
    it) inside the model image, else from the first-order guess d - (D(d) - d), parallel over
    blocks. Convergence is shown either
    by exact evaluation at the result or, after a step short enough, by the step's remainder bound
    (NewtonStepOut::bound in batch_eval.hpp): the residual it leaves is then at most tol / 2. A
    point that has not converged after a few plain Newton steps, or whose step is singular, is
    finished by DistortionModel::inverse (backtracking, maxIter steps). Results do not depend on
    the number of threads. status may be null. Returns the number of points that did not
    converge. */
CV_EXPORTS int inversePoints(const DistortionModel& model, const PointPairs& points, int n, uchar* status,
                             int maxIter, double tol, const InverseLattice* lattice = nullptr);

}}} // namespace cv::microdistort::detail

#endif
