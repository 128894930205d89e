// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// Batched evaluation and inversion of the distortion model for distortPoints and undistortPoints
// (internal).

#ifndef OPENCV_MICRODISTORT_POINT_INVERSE_HPP
#define OPENCV_MICRODISTORT_POINT_INVERSE_HPP

#include "distortion_model.hpp"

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

/** Solves D(u) = d for n points (d = points.in, u = points.out): per point the contract of DistortionModel::inverse
    (|D(u) - d| <= tol px, or u = NaN and status 0), batched: Newton steps with the analytic
    Jacobian on blocks of points (SIMD model evaluation), started from a bicubic interpolation of
    the inverse on a 64 px lattice over the model image when n is large enough to pay for it (else
    from the first-order guess d - (D(d) - d)), parallel over blocks. Convergence is shown either
    by exact evaluation at the result or, after a step short enough, by the step's remainder bound
    (NewtonStepOut::bound in map_compute.hpp): the residual it leaves is then at most tol / 2. A
    point that has not converged after a few plain Newton steps, or whose step is singular, is
    finished by DistortionModel::inverse (backtracking, maxIter steps). Results do not depend on
    the number of threads. status may be null. Returns the number of points that did not
    converge. */
CV_EXPORTS int inversePoints(const DistortionModel& model, const PointPairs& points, int n, uchar* status,
                             int maxIter, double tol);

}}} // namespace cv::microdistort::detail

#endif
