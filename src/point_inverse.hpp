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

/** d[i] = D(u[i]) for n points with the batched SIMD evaluation (the evaluator the inversion
    checks its convergence with), parallel over blocks. */
CV_EXPORTS void forwardPoints(const DistortionModel& model, const Point2d* u, int n, Point2d* d);

/** Solves D(u[i]) = d[i] for n points: per point the contract of DistortionModel::inverse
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
CV_EXPORTS int inversePoints(const DistortionModel& model, const Point2d* d, int n, Point2d* u, uchar* status,
                             int maxIter, double tol);

}}} // namespace cv::microdistort::detail

#endif
