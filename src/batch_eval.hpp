// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// Plain-data interface of the batched model evaluation in batch_eval.simd.hpp (internal): the
// model flattened for SIMD lanes, the forward evaluation, the Newton step of the point inversion
// and the inverse lattice's start values. The kernels are compiled once per instruction set, so
// they only see pointers, sizes and these structs.

#ifndef OPENCV_MICRODISTORT_BATCH_EVAL_HPP
#define OPENCV_MICRODISTORT_BATCH_EVAL_HPP

#include "distortion_model.hpp"

namespace cv {
namespace microdistort {
namespace detail {

/** A DistortionModel flattened for batched evaluation: the same formula as DistortionModel::forward,
    with the normalisation folded into constants and per-radius constants precomputed. */
struct BatchModel
{
    double originX = 0, originY = 0;   //!< normalisation origin, px
    double scale = 1, invScale = 1;    //!< px per normalised unit and its inverse
    double codX = 0, codY = 0;         //!< COD in normalised units (relative to the origin)

    int radialKernel = 0;
    double radialShape = 0;
    int numRadial = 0;
    const double* radii = nullptr;          //!< rho_j
    const double* radialWeights = nullptr;  //!< w_j
    const double* radialSlope = nullptr;    //!< 2 phi'(rho_j), the slope removed from psi_j

    int asymKernel = 0;
    double asymShape = 0;
    int numControl = 0;
    const double* ctrlX = nullptr;   //!< control points (normalised), K of each
    const double* ctrlY = nullptr;
    const double* ctrlWX = nullptr;  //!< vector weights
    const double* ctrlWY = nullptr;
    const double* ctrlWNorm = nullptr;   //!< |(ctrlWX, ctrlWY)|, for the Newton remainder bound

    bool useQuadratic = false;
    double quad[2] = { 0, 0 };         //!< thin-prism tail: d += (quad[0], quad[1]) |v|^2
    bool useQuartic = false;
    double quart[2] = { 0, 0 };        //!< its next order: d += (quart[0], quart[1]) |v|^4
    /** Polynomial field (polynomial_field.hpp), 0 = none: d += sum over a + b <= polyDegree of
        (polyCX, polyCY)[a (polyDegree + 1) + b] P_a(x) P_b(y), (x, y) = un (0 where no term). */
    int polyDegree = 0;
    const double* polyCX = nullptr;
    const double* polyCY = nullptr;
    const double* polyK3 = nullptr;    //!< polynomialThirdDerivativeBound, polyDegree + 1 entries

    /** The Newton remainder bound's constants (see NewtonStepOut::bound): whether the kernels
        admit it, sum_k |w_k| of the lattice, sum_j |w_j| of the radii, |quad| and |quart|. */
    bool boundable = false;
    double latWeightSum = 0, radWeightSum = 0, quadNorm = 0, quartNorm = 0;
    /** The quintic radial kernel's: sup |delta'''| (normalised) over rho in [0, radialBoundRadius],
        the outermost control radius. */
    double radialK3 = 0, radialBoundRadius = 0;
};

/** Owns the arrays a BatchModel points to. */
class CV_EXPORTS BatchModelStorage
{
public:
    explicit BatchModelStorage(const DistortionModel& model);
    const BatchModel& get() const { return bm_; }

private:
    BatchModel bm_;
    std::vector<double> radii_, radialWeights_, radialSlope_, cx_, cy_, wx_, wy_, wn_, pcx_, pcy_, pk3_;
};

/** Cells of 2^shift px covering pixel coordinates 0 .. length - 1 (at least one): the node grids of
    the map lattice and of the inverse lattice. */
inline int latticeCells(int length, int shift)
{
    return std::max(1, (length - 1 + (1 << shift) - 1) >> shift);
}

/** D at n pixels (ux, uy) -> (dx, dy); with jac != nullptr also dD/du, 4 values per point
    (row-major J00, J01, J10, J11). Dispatched to the best SIMD variant. */
CV_EXPORTS void evalForwardBatch(const BatchModel& model, const double* ux, const double* uy, int n,
                                 double* dx, double* dy, double* jac);

/** Results of newtonStepBatch, n values each. */
struct NewtonStepOut
{
    NewtonStepOut(double* ux_, double* uy_, double* resid_, double* step_, double* bound_)
        : ux(ux_), uy(uy_), resid(resid_), step(step_), bound(bound_) {}
    double* ux;      //!< u - J^-1 r, or u where J is singular (|det J| <= 1e-12)
    double* uy;
    double* resid;   //!< |r| = |D(u) - d| at the given u, px
    double* step;    //!< |J^-1 r|, px; NaN where J is singular
    /** Upper bound on the residual at the new u, px: the second-order remainder of the step,
        |D(u - s) - D(u) + J s| <= |s|^2 / 2 sup ||D''|| along the step, with sup ||D''|| from the
        Hessian norms at u plus their change along the step (thin-plate, cubic and quintic kernels
        in either part, the quintic radial part within its outermost radius, any polynomial field;
        the thin-plate Hessian grows like log r
        at its centres and knots, the radial part's like 1 / rho at the COD, so the bound holds only
        while the step is at most 1/64 of the distance to each). +inf where it does not apply or for other kernels
        (BatchModel::boundable). */
    double* bound;
};

/** One Newton step towards D(u) = d for n points (ux, uy, dx, dy in px). Dispatched. */
CV_EXPORTS void newtonStepBatch(const BatchModel& model, const double* ux, const double* uy, const double* dx,
                                const double* dy, int n, const NewtonStepOut& out);

/** The inverse lattice of the point inversion (point_inverse.cpp): the displacement u - d of the
    inverse on the nodes (i h, j h), i = -1..nx+1, j = -1..ny+1, row-major, x and y interleaved
    (NaN where a node has no inverse), interpolated by the tensor-product cubic through the 4 x 4
    nearest nodes. */
struct InverseLatticeView
{
    double h = 1;
    int nx = 0, ny = 0;
    double xmax = 0, ymax = 0;   //!< the model image, px
    const double* g = nullptr;
};

/** Start values u = d + (u - d)(d) for n points (x, y interleaved); valid[k] = 0 (u untouched)
    outside the model image or next to a node without an inverse. Dispatched. */
void inverseStartBatch(const InverseLatticeView& lattice, const double* d, int n, double* u, uchar* valid);

}}} // namespace cv::microdistort::detail

#endif
