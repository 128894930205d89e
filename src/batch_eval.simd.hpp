// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// SIMD kernels of the batched model evaluation: the distortion model and its Jacobian at many
// points (float64 lanes), the Newton step of the point inversion with its remainder bound, and the
// inverse lattice's start values. Compiled once per instruction set (baseline, AVX2 and AVX-512:
// in-tree via ocv_add_dispatched_file, standalone by CMakeLists.txt), so the interface is plain
// data.

#include "batch_eval.hpp"

namespace cv {
namespace microdistort {
namespace detail {

CV_CPU_OPTIMIZATION_NAMESPACE_BEGIN

void evalForwardBatch(const BatchModel& model, const double* ux, const double* uy, int n,
                      double* dx, double* dy, double* jac);
void newtonStepBatch(const BatchModel& model, const double* ux, const double* uy, const double* dx,
                     const double* dy, int n, const NewtonStepOut& out);
void inverseStartBatch(const InverseLatticeView& lattice, const double* d, int n, double* u, uchar* valid);

#ifndef CV_CPU_OPTIMIZATION_DECLARATIONS_ONLY

namespace {

/** NewtonStepOut::bound applies while the step is at most 1 / kReach of the distance to the
    nearest singularity of the Hessian: the Hessian then changes by a few percent at most along the
    step, which the bound adds explicitly. */
const double kReach = 64;

// ---- float64 lanes: the same kernel code runs on v_float64 or, without 64-bit SIMD, on double ----

#if CV_SIMD_64F
typedef v_float64 VD;
const int kLanes64 = v_float64::nlanes;
inline VD vdSet(double a) { return vx_setall_f64(a); }
inline VD vdLoad(const double* p) { return vx_load(p); }
inline void vdStore(double* p, const VD& a) { v_store(p, a); }
inline VD vdSqrt(const VD& a) { return v_sqrt(a); }
inline VD vdFma(const VD& a, const VD& b, const VD& c) { return v_fma(a, b, c); }
inline VD vdSelect(const VD& mask, const VD& a, const VD& b) { return v_select(mask, a, b); }
inline VD vdAbs(const VD& a) { return v_abs(a); }
inline VD vdMin(const VD& a, const VD& b) { return v_min(a, b); }
inline VD vdMax(const VD& a, const VD& b) { return v_max(a, b); }

/** Natural logarithm for x > 0 (normal): x = m 2^e with m in [1, 2); for any c,
    log m = log c + 2 atanh(s), s = (m - c) / (m + c), and c = sqrt(2) (rounded) gives |s| < 0.172
    with m - c exact. The series 2 s sum_k s^2k / (2k + 1) to k = 9 leaves 2e-17 relative. */
inline VD vdLog(const VD& x)
{
    const double c = 1.41421356237309504880, logC = 0.3465735902799727;   // log of the rounded c
    const v_uint64 bits = v_reinterpret_as_u64(x);
    const VD m = v_reinterpret_as_f64((bits & vx_setall_u64(0x000FFFFFFFFFFFFFULL)) | vx_setall_u64(0x3FF0000000000000ULL));
    // Biased exponent as a double without an int64 conversion: the bits of 2^52 + E.
    const VD e = v_reinterpret_as_f64((bits >> 52) | vx_setall_u64(0x4330000000000000ULL)) - vdSet(4503599627370496.0 + 1023.0);
    const VD s = (m - vdSet(c)) / (m + vdSet(c));
    // sum_{k=0..9} z^k / (2k + 1) by Estrin's scheme: a short dependency chain.
    const VD z = s * s, z2 = z * z, z4 = z2 * z2, z8 = z4 * z4;
    const VD q0 = v_fma(z, vdSet(1.0 / 3), vdSet(1.0)), q1 = v_fma(z, vdSet(1.0 / 7), vdSet(1.0 / 5));
    const VD q2 = v_fma(z, vdSet(1.0 / 11), vdSet(1.0 / 9)), q3 = v_fma(z, vdSet(1.0 / 15), vdSet(1.0 / 13));
    const VD q4 = v_fma(z, vdSet(1.0 / 19), vdSet(1.0 / 17));
    const VD p = v_fma(z8, q4, v_fma(z4, v_fma(z2, q3, q2), v_fma(z2, q1, q0)));
    const double ln2Hi = 6.93147180369123816490e-01, ln2Lo = 1.90821492927058770002e-10;
    return v_fma(e, vdSet(ln2Hi), v_fma(e, vdSet(ln2Lo), v_fma(s + s, p, vdSet(logC))));
}

/** exp per lane (only the Gaussian kernel needs it). */
inline VD vdExp(const VD& x)
{
    double buf[kLanes64];
    v_store(buf, x);
    for (int i = 0; i < kLanes64; i++)
        buf[i] = std::exp(buf[i]);
    return vx_load(buf);
}
#else
typedef double VD;
const int kLanes64 = 1;
inline VD vdSet(double a) { return a; }
inline VD vdLoad(const double* p) { return *p; }
inline void vdStore(double* p, const VD& a) { *p = a; }
inline VD vdSqrt(const VD& a) { return std::sqrt(a); }
inline VD vdFma(const VD& a, const VD& b, const VD& c) { return a * b + c; }
inline VD vdSelect(bool mask, const VD& a, const VD& b) { return mask ? a : b; }
inline VD vdAbs(const VD& a) { return std::abs(a); }
inline VD vdMin(const VD& a, const VD& b) { return std::min(a, b); }
inline VD vdMax(const VD& a, const VD& b) { return std::max(a, b); }
inline VD vdLog(const VD& x) { return std::log(x); }
inline VD vdExp(const VD& x) { return std::exp(x); }
#endif

/** phi(r) and q = phi'(r) / r at r^2 for one RBFKernel (as rbfPhi / rbfPhiPrimeOverR). */
template<int KERNEL>
inline void kernelAt(const VD& r2, double eps2, VD& phi, VD& q)
{
    const VD zero = vdSet(0.0);
    switch (KERNEL)
    {
    case RBF_THIN_PLATE:
    {
        const auto pos = r2 > zero;
        const VD L = vdLog(vdSelect(pos, r2, vdSet(1.0)));   // r^2 log r = r^2 log(r^2) / 2
        phi = vdSelect(pos, r2 * L * vdSet(0.5), zero);
        q = vdSelect(pos, L + vdSet(1.0), zero);
        break;
    }
    case RBF_CUBIC:
    {
        const VD r = vdSqrt(r2);
        phi = r2 * r;
        q = r * vdSet(3.0);
        break;
    }
    case RBF_LINEAR:
    {
        const VD r = vdSqrt(r2);
        phi = r;
        q = vdSelect(r2 > zero, vdSet(1.0) / vdSelect(r2 > zero, r, vdSet(1.0)), zero);
        break;
    }
    case RBF_QUINTIC:
    {
        const VD r = vdSqrt(r2);
        phi = r2 * r2 * r;
        q = r2 * r * vdSet(5.0);
        break;
    }
    case RBF_GAUSSIAN:
    {
        phi = vdExp(vdSet(-eps2) * r2);
        q = phi * vdSet(-2.0 * eps2);
        break;
    }
    case RBF_MULTIQUADRIC:
    {
        phi = vdSqrt(vdFma(vdSet(eps2), r2, vdSet(1.0)));
        q = vdSet(eps2) / phi;
        break;
    }
    default:   // RBF_INVERSE_MULTIQUADRIC
    {
        const VD s = vdFma(vdSet(eps2), r2, vdSet(1.0));
        phi = vdSet(1.0) / vdSqrt(s);
        q = vdSet(-eps2) * phi / s;
        break;
    }
    }
}

/** Cubic Lagrange weights of the nodes at -1, 0, 1, 2 for a point at t in [0, 1] (the 1-D factor
    of the tensor-product interpolation of the inverse lattice). */
inline void cubicLagrangeWeights(double t, double w[4])
{
    // Products, no divisions: a start value needs no correctly rounded weights.
    const double a = t + 1, b = t - 1, c = t - 2, ab = a * b, tc = t * c;
    w[0] = tc * b * (-1.0 / 6);
    w[1] = ab * c * 0.5;
    w[2] = a * tc * -0.5;
    w[3] = ab * t * (1.0 / 6);
}

/** Bound on the norm of the Hessian of phi(|x|) at r > 0, from q = phi'(r) / r, for the kernels
    whose Newton remainder the point inversion can bound (0 for the others, which it never asks):
    thin plate (2 log r + 1) I + 2 x x^T / r^2, eigenvalues q and q + 2 (q = 2 log r + 1), norm
    |q + 1| + 1; cubic 3 r I + 3 x x^T / r, norm 6 r; quintic 5 r^3 I + 15 r x x^T, norm 20 r^3. */
template<int KERNEL>
inline VD hessianNormAt(const VD& q)
{
    if (KERNEL == RBF_THIN_PLATE)
        return vdAbs(q + vdSet(1.0)) + vdSet(1.0);
    if (KERNEL == RBF_CUBIC)
        return q + q;
    if (KERNEL == RBF_QUINTIC)
        return q * vdSet(4.0);
    return vdSet(0.0);
}

/** phi(a) and phi'(a) at a >= 0 for one RBFKernel (as rbfPhi / rbfPhiPrime), for the radial
    part, where a is at hand (no square root of a^2); with CURV also phi''(a) for the kernels of
    hessianNormAt and the quintic (2 log a + 3, 6 a and 20 a^3; 0 for the others). */
template<int KERNEL, bool CURV = false>
inline void kernel1D(const VD& a, double eps2, VD& phi, VD& dphi, VD* d2phi = nullptr)
{
    switch (KERNEL)
    {
    case RBF_THIN_PLATE:
    {
        VD q;
        kernelAt<RBF_THIN_PLATE>(a * a, eps2, phi, q);
        dphi = a * q;
        if (CURV)
            *d2phi = q + vdSet(2.0);
        break;
    }
    case RBF_CUBIC:
        phi = a * a * a;
        dphi = a * a * vdSet(3.0);
        if (CURV)
            *d2phi = a * vdSet(6.0);
        break;
    case RBF_LINEAR:
        phi = a;
        dphi = vdSet(1.0);   // the right derivative at 0, as rbfPhiPrime
        if (CURV)
            *d2phi = vdSet(0.0);
        break;
    case RBF_QUINTIC:
    {
        const VD a2 = a * a;
        phi = a2 * a2 * a;
        dphi = a2 * a2 * vdSet(5.0);
        if (CURV)
            *d2phi = a2 * a * vdSet(20.0);
        break;
    }
    default:   // the shaped kernels depend on a^2 only
    {
        VD q;
        kernelAt<KERNEL>(a * a, eps2, phi, q);
        dphi = a * q;
        if (CURV)
            *d2phi = vdSet(0.0);
        break;
    }
    }
}

/** Accumulated normalised displacement and Jacobian of a lane group; with CURV also what the
    Newton remainder bound needs (NewtonStepOut::bound: latticeCurvature, radialCurvature). */
struct Acc
{
    VD dx, dy, j00, j01, j10, j11;
    VD latCurv, latR2Min, latWR2, radD2, radDelta, radDDelta, radKnotMin, polyCurv;
};

/** Polynomial field (BatchModel::polyDegree > 0) at the normalised (x, y); with CURV also the
    Frobenius norm of its Hessian, sqrt(|H_x|_F^2 + |H_y|_F^2), which bounds ||A''|| at u. */
template<bool JAC, bool CURV>
inline void addPolynomial(const BatchModel& m, const VD& x, const VD& y, Acc& a)
{
    const int d = m.polyDegree, D = d + 1;
    const VD zero = vdSet(0.0);
    VD Px[kMaxPolynomialDegree + 1], Py[kMaxPolynomialDegree + 1];
    VD dPx[kMaxPolynomialDegree + 1], dPy[kMaxPolynomialDegree + 1];
    VD d2Px[kMaxPolynomialDegree + 1], d2Py[kMaxPolynomialDegree + 1];
    Px[0] = Py[0] = vdSet(1.0);
    Px[1] = x;
    Py[1] = y;
    dPx[0] = dPy[0] = d2Px[0] = d2Py[0] = d2Px[1] = d2Py[1] = zero;
    dPx[1] = dPy[1] = vdSet(1.0);
    for (int k = 1; k < d; k++)   // the recurrences of legendreSeries
    {
        const VD c1 = vdSet((2.0 * k + 1) / (k + 1)), c0 = vdSet((double)k / (k + 1)), c2 = vdSet(2.0 * k + 1);
        Px[k + 1] = c1 * x * Px[k] - c0 * Px[k - 1];
        Py[k + 1] = c1 * y * Py[k] - c0 * Py[k - 1];
        if (JAC || CURV)
        {
            dPx[k + 1] = vdFma(c2, Px[k], dPx[k - 1]);
            dPy[k + 1] = vdFma(c2, Py[k], dPy[k - 1]);
        }
        if (CURV)
        {
            d2Px[k + 1] = vdFma(c2, dPx[k], d2Px[k - 1]);
            d2Py[k + 1] = vdFma(c2, dPy[k], d2Py[k - 1]);
        }
    }
    VD hx0 = zero, hx1 = zero, hx2 = zero, hy0 = zero, hy1 = zero, hy2 = zero;
    for (int i = 0; i <= d; i++)
        for (int j = std::max(0, 2 - i); i + j <= d; j++)
        {
            const double cxs = m.polyCX[i * D + j], cys = m.polyCY[i * D + j];
            if (cxs == 0 && cys == 0)
                continue;
            const VD cx = vdSet(cxs), cy = vdSet(cys);
            const VD f = Px[i] * Py[j];
            a.dx = vdFma(cx, f, a.dx);
            a.dy = vdFma(cy, f, a.dy);
            if (JAC)
            {
                const VD fx = dPx[i] * Py[j], fy = Px[i] * dPy[j];
                a.j00 = vdFma(cx, fx, a.j00);
                a.j01 = vdFma(cx, fy, a.j01);
                a.j10 = vdFma(cy, fx, a.j10);
                a.j11 = vdFma(cy, fy, a.j11);
            }
            if (CURV)
            {
                const VD fxx = d2Px[i] * Py[j], fxy = dPx[i] * dPy[j], fyy = Px[i] * d2Py[j];
                hx0 = vdFma(cx, fxx, hx0); hx1 = vdFma(cx, fxy, hx1); hx2 = vdFma(cx, fyy, hx2);
                hy0 = vdFma(cy, fxx, hy0); hy1 = vdFma(cy, fxy, hy1); hy2 = vdFma(cy, fyy, hy2);
            }
        }
    if (CURV)
    {
        const VD two = vdSet(2.0);
        VD f2 = vdFma(hx0, hx0, vdFma(two * hx1, hx1, hx2 * hx2));
        f2 = f2 + vdFma(hy0, hy0, vdFma(two * hy1, hy1, hy2 * hy2));
        a.polyCurv = vdSqrt(f2);
    }
}

/** Radial term n delta(rho) (and its Jacobian) about the COD, v = un - cod. */
template<int KERNEL, bool JAC, bool CURV>
inline void addRadial(const BatchModel& m, const VD& vx, const VD& vy, Acc& a)
{
    const double eps2 = m.radialShape * m.radialShape;
    const VD rho2 = vdFma(vx, vx, vy * vy);
    const VD rho = vdSqrt(rho2);
    const VD zero = vdSet(0.0), one = vdSet(1.0);
    VD delta = zero, ddelta = zero, d2 = zero, knotMin = vdSet(DBL_MAX);
    for (int j = 0; j < m.numRadial; j++)
    {
        // psi_j(rho) = phi(|rho - r_j|) - phi(rho + r_j) + 2 phi'(r_j) rho
        const VD rj = vdSet(m.radii[j]);
        const VD am = rho - rj, ap = rho + rj;
        const VD sm = vdSelect(am >= zero, one, vdSet(-1.0));   // d|rho - r_j| / drho (+1 at 0, as the model)
        VD phiM, dM, phiP, dP, d2M, d2P;
        kernel1D<KERNEL, CURV>(am * sm, eps2, phiM, dM, &d2M);
        kernel1D<KERNEL, CURV>(ap, eps2, phiP, dP, &d2P);
        const VD w = vdSet(m.radialWeights[j]), slope = vdSet(m.radialSlope[j]);
        delta = vdFma(w, phiM - phiP + slope * rho, delta);
        if (JAC)
            ddelta = vdFma(w, sm * dM - dP + slope, ddelta);
        if (CURV)
        {
            d2 = vdFma(w, d2M - d2P, d2);   // |rho - r_j|'' is a delta at r_j, times phi'(0) = 0
            knotMin = vdMin(knotMin, am * sm);
        }
    }
    if (CURV)
    {
        a.radD2 = d2;
        a.radDelta = delta;
        a.radDDelta = ddelta;
        a.radKnotMin = knotMin;
    }
    const auto valid = rho > vdSet(1e-12);   // as DistortionModel::forward: delta = O(rho^3) below
    const VD invRho = one / vdSelect(valid, rho, one);
    const VD g = vdSelect(valid, delta * invRho, zero);   // n delta = v g
    a.dx = vdFma(vx, g, a.dx);
    a.dy = vdFma(vy, g, a.dy);
    if (JAC)
    {
        // d/du [v g(rho)] = g I + n n^T (delta' - g)
        const VD nx = vx * invRho, ny = vy * invRho;
        const VD h = vdSelect(valid, ddelta, zero) - g;
        a.j00 = a.j00 + vdFma(h * nx, nx, g);
        a.j11 = a.j11 + vdFma(h * ny, ny, g);
        const VD hxy = h * nx * ny;
        a.j01 = a.j01 + hxy;
        a.j10 = a.j10 + hxy;
    }
}

/** Lattice field sum_k w_k phi(|un - c_k|) (and its Jacobian) for G lane groups at once: the
    groups are independent chains, which keeps the pipelines busy during the long log. */
template<int KERNEL, bool JAC, bool CURV, int G>
inline void addLattice(const BatchModel& m, const VD* ux, const VD* uy, Acc* a)
{
    const double eps2 = m.asymShape * m.asymShape;
    for (int k = 0; k < m.numControl; k++)
    {
        const VD cx = vdSet(m.ctrlX[k]), cy = vdSet(m.ctrlY[k]);
        const VD wx = vdSet(m.ctrlWX[k]), wy = vdSet(m.ctrlWY[k]);
        for (int g = 0; g < G; g++)
        {
            const VD ex = ux[g] - cx, ey = uy[g] - cy;
            const VD r2 = vdFma(ex, ex, ey * ey);
            VD phi, q;
            kernelAt<KERNEL>(r2, eps2, phi, q);
            if (CURV)
            {
                a[g].latCurv = vdFma(vdSet(m.ctrlWNorm[k]), hessianNormAt<KERNEL>(q), a[g].latCurv);
                a[g].latR2Min = vdMin(a[g].latR2Min, r2);
                if (KERNEL == RBF_QUINTIC)
                    a[g].latWR2 = vdFma(vdSet(m.ctrlWNorm[k]), r2, a[g].latWR2);
            }
            a[g].dx = vdFma(wx, phi, a[g].dx);
            a[g].dy = vdFma(wy, phi, a[g].dy);
            if (JAC)
            {
                const VD qx = q * ex, qy = q * ey;
                a[g].j00 = vdFma(wx, qx, a[g].j00);
                a[g].j01 = vdFma(wx, qy, a[g].j01);
                a[g].j10 = vdFma(wy, qx, a[g].j10);
                a[g].j11 = vdFma(wy, qy, a[g].j11);
            }
        }
    }
}

#define MD_KERNEL_SWITCH(kernel, call) \
    switch (kernel) \
    { \
    case RBF_THIN_PLATE: call(RBF_THIN_PLATE); break; \
    case RBF_CUBIC: call(RBF_CUBIC); break; \
    case RBF_LINEAR: call(RBF_LINEAR); break; \
    case RBF_QUINTIC: call(RBF_QUINTIC); break; \
    case RBF_GAUSSIAN: call(RBF_GAUSSIAN); break; \
    case RBF_MULTIQUADRIC: call(RBF_MULTIQUADRIC); break; \
    default: call(RBF_INVERSE_MULTIQUADRIC); break; \
    }

/** D (and J, and with CURV the remainder-bound terms) for G groups of kLanes64 points. */
template<bool JAC, bool CURV, int G>
inline void evalLanes(const BatchModel& m, const double* px, const double* py, Acc* a)
{
    VD ux[G], uy[G];
    const VD zero = vdSet(0.0), one = vdSet(1.0);
    for (int g = 0; g < G; g++)
    {
        ux[g] = (vdLoad(px + g * kLanes64) - vdSet(m.originX)) * vdSet(m.invScale);
        uy[g] = (vdLoad(py + g * kLanes64) - vdSet(m.originY)) * vdSet(m.invScale);
        a[g].dx = ux[g];
        a[g].dy = uy[g];
        a[g].j00 = one; a[g].j01 = zero; a[g].j10 = zero; a[g].j11 = one;
        if (CURV)
        {
            a[g].latCurv = zero; a[g].latR2Min = vdSet(DBL_MAX); a[g].latWR2 = zero;
            a[g].radD2 = zero; a[g].radDelta = zero; a[g].radDDelta = zero; a[g].radKnotMin = vdSet(DBL_MAX);
            a[g].polyCurv = zero;
        }
        const VD vx = ux[g] - vdSet(m.codX), vy = uy[g] - vdSet(m.codY);
        if (m.numRadial > 0)
        {
#define MD_RADIAL(K) addRadial<K, JAC, CURV>(m, vx, vy, a[g])
            MD_KERNEL_SWITCH(m.radialKernel, MD_RADIAL)
#undef MD_RADIAL
        }
        if (m.useQuadratic)
        {
            const VD qa = vdSet(m.quad[0]), qb = vdSet(m.quad[1]);
            const VD r2 = vdFma(vx, vx, vy * vy);
            a[g].dx = vdFma(qa, r2, a[g].dx);
            a[g].dy = vdFma(qb, r2, a[g].dy);
            if (JAC)
            {
                a[g].j00 = a[g].j00 + (qa * vx + qa * vx);
                a[g].j01 = a[g].j01 + (qa * vy + qa * vy);
                a[g].j10 = a[g].j10 + (qb * vx + qb * vx);
                a[g].j11 = a[g].j11 + (qb * vy + qb * vy);
            }
        }
        if (m.useQuartic)
        {
            // (a, b) r^4 and its Jacobian 4 r^2 (a, b) v^T.
            const VD qa = vdSet(m.quart[0]), qb = vdSet(m.quart[1]);
            const VD r2 = vdFma(vx, vx, vy * vy), r4 = r2 * r2;
            a[g].dx = vdFma(qa, r4, a[g].dx);
            a[g].dy = vdFma(qb, r4, a[g].dy);
            if (JAC)
            {
                const VD f = vdSet(4.0) * r2;
                a[g].j00 = vdFma(qa * f, vx, a[g].j00);
                a[g].j01 = vdFma(qa * f, vy, a[g].j01);
                a[g].j10 = vdFma(qb * f, vx, a[g].j10);
                a[g].j11 = vdFma(qb * f, vy, a[g].j11);
            }
        }
        if (m.polyDegree > 0)
            addPolynomial<JAC, CURV>(m, ux[g], uy[g], a[g]);
    }
    if (m.numControl > 0)
    {
#define MD_LATTICE(K) addLattice<K, JAC, CURV, G>(m, ux, uy, a)
        MD_KERNEL_SWITCH(m.asymKernel, MD_LATTICE)
#undef MD_LATTICE
    }
    for (int g = 0; g < G; g++)
    {
        a[g].dx = vdFma(a[g].dx, vdSet(m.scale), vdSet(m.originX));
        a[g].dy = vdFma(a[g].dy, vdSet(m.scale), vdSet(m.originY));
    }
}

/** Stores lanes [0, count) of a lane group as points i, i + 1, ... (count <= kLanes64). */
template<bool JAC>
inline void storeGroup(const Acc& a, int i, int count, double* dx, double* dy, double* jac)
{
    if (count == kLanes64)
    {
        vdStore(dx + i, a.dx);
        vdStore(dy + i, a.dy);
    }
    else
    {
        double x[kLanes64], y[kLanes64];
        vdStore(x, a.dx);
        vdStore(y, a.dy);
        std::copy(x, x + count, dx + i);
        std::copy(y, y + count, dy + i);
    }
    if (JAC)
    {
        double j[4][kLanes64];
        vdStore(j[0], a.j00); vdStore(j[1], a.j01); vdStore(j[2], a.j10); vdStore(j[3], a.j11);
        for (int l = 0; l < count; l++)
            for (int c = 0; c < 4; c++)
                jac[4 * (i + l) + c] = j[c][l];
    }
}

/** Runs body2(i, px, py, count) over n points two lane groups at a time, then body1 on one group
    at a time; px/py are the coordinates from point i on (G * kLanes64 of them), count the points
    to store. The tail goes through the same lanes padded with its last point, so that a point's
    value does not depend on where a batch starts: single- and multi-threaded results agree. */
template<typename Body2, typename Body1>
inline void forLaneGroups(const double* ux, const double* uy, int n, const Body2& body2, const Body1& body1)
{
    int i = 0;
    for (; i + 2 * kLanes64 <= n; i += 2 * kLanes64)
        body2(i, ux + i, uy + i, (int)kLanes64);
    for (; i + kLanes64 <= n; i += kLanes64)
        body1(i, ux + i, uy + i, (int)kLanes64);
    if (i < n)
    {
        double bx[kLanes64], by[kLanes64];
        const int rest = std::min(n - i, (int)kLanes64);   // n - i < kLanes64: spelled out for -Wmaybe-uninitialized
        for (int l = 0; l < kLanes64; l++)
        {
            bx[l] = ux[i + std::min(l, rest - 1)];
            by[l] = uy[i + std::min(l, rest - 1)];
        }
        body1(i, bx, by, rest);
    }
}

template<bool JAC>
void evalForwardImpl(const BatchModel& m, const double* ux, const double* uy, int n, double* dx, double* dy, double* jac)
{
    Acc a[2];
    forLaneGroups(ux, uy, n,
        [&](int i, const double* px, const double* py, int) {
            evalLanes<JAC, false, 2>(m, px, py, a);
            storeGroup<JAC>(a[0], i, kLanes64, dx, dy, jac);
            storeGroup<JAC>(a[1], i + kLanes64, kLanes64, dx, dy, jac);
        },
        [&](int i, const double* px, const double* py, int count) {
            evalLanes<JAC, false, 1>(m, px, py, a);
            storeGroup<JAC>(a[0], i, count, dx, dy, jac);
        });
}

/** The part of NewtonStepOut::bound's sup ||f''|| (normalised units, f = D - identity) that the
    lattice contributes along a step of length l; invalid lanes (step too close to a centre)
    cleared in `valid`. */
inline VD latticeCurvature(const BatchModel& m, const Acc& a, const VD& l, VD& valid)
{
    const VD zero = vdSet(0.0), inf = vdSet(std::numeric_limits<double>::infinity());
    if (m.numControl == 0)
        return zero;
    if (m.asymKernel == RBF_THIN_PLATE)
    {
        // ||H|| = |2 log r + 2| + 1, and |2 log r - 2 log r0| <= 4 l / r0 while l <= r0 / 2.
        const VD rMin = vdSqrt(a.latR2Min);
        valid = vdSelect(l * vdSet(kReach) <= rMin, valid, inf);
        return a.latCurv + vdSet(4 * m.latWeightSum) * l / rMin;
    }
    if (m.asymKernel == RBF_QUINTIC)
    {
        // ||H|| = 20 r^3 grows by at most 20 (3 r^2 l + 3 r l^2 + l^3); summed with the weights,
        // sum |w| r <= sqrt(sum |w| sum |w| r^2) (Cauchy-Schwarz).
        const VD S0 = vdSet(m.latWeightSum), S2 = a.latWR2, S1 = vdSqrt(S0 * S2);
        return a.latCurv + vdSet(20.0) * l * vdFma(vdSet(3.0), S2, l * vdFma(vdSet(3.0), S1, l * S0));
    }
    return a.latCurv + vdSet(6 * m.latWeightSum) * l;   // cubic: ||H|| = 6 r
}

/** The radial part's contribution: v g(rho) with g = delta / rho. Along a line,
    ||d2/dt2 v g|| <= |s|^2 (3 |g'| + rho |g''|), and g' = E = (rho delta' - delta) / rho^2,
    rho g'' = delta'' - 2 E: at most A + 5 B, A and B the sups of |delta''| and |E| over rho +- l. */
inline VD radialCurvature(const BatchModel& m, const Acc& a, const VD& rho, const VD& l, VD& valid)
{
    const VD zero = vdSet(0.0), one = vdSet(1.0), inf = vdSet(std::numeric_limits<double>::infinity());
    if (m.numRadial == 0)
        return zero;
    valid = vdSelect(l * vdSet(kReach) <= rho, valid, inf);
    VD A = vdAbs(a.radD2);
    if (m.radialKernel == RBF_THIN_PLATE)
    {
        // phi'' = 2 log a + 3 at a = |rho - r_j| and rho + r_j, both at least the knot distance.
        valid = vdSelect(l * vdSet(kReach) <= a.radKnotMin, valid, inf);
        A = A + vdSet(8 * m.radWeightSum) * l / a.radKnotMin;
    }
    else if (m.radialKernel == RBF_QUINTIC)
    {
        // delta''' is piecewise quadratic, bounded by radialK3 out to radialBoundRadius.
        valid = vdSelect(rho + l <= vdSet(m.radialBoundRadius), valid, inf);
        A = A + vdSet(m.radialK3) * l;
    }
    else
    {
        A = A + vdSet(12 * m.radWeightSum) * l;   // cubic: phi'' = 6 a, two terms per radius
    }
    // E' = delta'' / rho - 2 E / rho: over rho +- l, B <= |E0| + eps (A + 2 B), eps = l / (rho - l).
    const VD E0 = (rho * a.radDDelta - a.radDelta) / (rho * rho);
    const VD eps = l / (rho - l);
    const VD B = (vdAbs(E0) + eps * A) / (one - eps - eps);
    return A + vdSet(5.0) * B;
}

/** The polynomial field's contribution: its Hessian norm at u plus l sup ||A'''|| over the step,
    bounded by polyK3 at R = max(1, |x| + l, |y| + l). */
inline VD polynomialCurvature(const BatchModel& m, const Acc& a, const VD& ux, const VD& uy, const VD& l)
{
    if (m.polyDegree < 3)
        return a.polyCurv;
    const VD x = (ux - vdSet(m.originX)) * vdSet(m.invScale), y = (uy - vdSet(m.originY)) * vdSet(m.invScale);
    const VD R = vdMax(vdSet(1.0), vdMax(vdAbs(x), vdAbs(y)) + l);
    VD K = vdSet(m.polyK3[m.polyDegree]);
    for (int n = m.polyDegree - 1; n >= 3; n--)   // Horner in R
        K = vdFma(K, R, vdSet(m.polyK3[n]));
    return vdFma(K, l, a.polyCurv);
}

/** The Newton step of one lane group from its evaluation a at (px, py), stored as points i.. */
template<bool BOUND>
inline void finishStep(const BatchModel& m, const Acc& a, const double* px, const double* py, const double* dx,
                       const double* dy, int i, int count, const NewtonStepOut& out)
{
    const VD ux = vdLoad(px), uy = vdLoad(py);
    double tx[kLanes64], ty[kLanes64];
    for (int l = 0; l < kLanes64; l++)
    {
        tx[l] = dx[i + std::min(l, count - 1)];
        ty[l] = dy[i + std::min(l, count - 1)];
    }
    const VD rx = a.dx - vdLoad(tx), ry = a.dy - vdLoad(ty);
    const VD det = a.j00 * a.j11 - a.j01 * a.j10;
    const VD nan = vdSet(std::numeric_limits<double>::quiet_NaN()), inf = vdSet(std::numeric_limits<double>::infinity());
    const auto regular = vdAbs(det) > vdSet(1e-12);
    const VD idet = vdSet(1.0) / vdSelect(regular, det, vdSet(1.0));
    const VD sx = (a.j11 * rx - a.j01 * ry) * idet, sy = (a.j00 * ry - a.j10 * rx) * idet;
    const VD step = vdSelect(regular, vdSqrt(vdFma(sx, sx, sy * sy)), nan);
    double res[5][kLanes64];
    vdStore(res[0], vdSelect(regular, ux - sx, ux));
    vdStore(res[1], vdSelect(regular, uy - sy, uy));
    vdStore(res[2], vdSqrt(vdFma(rx, rx, ry * ry)));
    vdStore(res[3], step);
    VD bound = inf;
    if (BOUND)
    {
        const VD l = step * vdSet(m.invScale);
        const VD vx = (ux - vdSet(m.originX)) * vdSet(m.invScale) - vdSet(m.codX);
        const VD vy = (uy - vdSet(m.originY)) * vdSet(m.invScale) - vdSet(m.codY);
        const VD rho = vdSqrt(vdFma(vx, vx, vy * vy));
        VD valid = vdSet(0.0);   // 0 where the bound applies, +inf where not
        VD M = vdSet(2 * m.quadNorm);   // (a, b) |v|^2: Hessian 2 (a, b) I
        M = M + latticeCurvature(m, a, l, valid);
        M = M + radialCurvature(m, a, rho, l, valid);
        const VD r = rho + l;
        M = vdFma(vdSet(12 * m.quartNorm) * r, r, M);   // (a, b) |v|^4: Hessian (a, b) (4 |v|^2 I + 8 v v^T)
        M = M + polynomialCurvature(m, a, ux, uy, l);
        bound = vdSet(0.5 * m.scale) * M * l * l + valid;   // NaN steps stay NaN
    }
    vdStore(res[4], bound);
    for (int l = 0; l < count; l++)
    {
        out.ux[i + l] = res[0][l];
        out.uy[i + l] = res[1][l];
        out.resid[i + l] = res[2][l];
        out.step[i + l] = res[3][l];
        out.bound[i + l] = res[4][l];
    }
}

template<bool BOUND>
void newtonStepImpl(const BatchModel& m, const double* ux, const double* uy, const double* dx, const double* dy,
                    int n, const NewtonStepOut& out)
{
    Acc a[2];
    forLaneGroups(ux, uy, n,
        [&](int i, const double* px, const double* py, int) {
            evalLanes<true, BOUND, 2>(m, px, py, a);
            finishStep<BOUND>(m, a[0], px, py, dx, dy, i, kLanes64, out);
            finishStep<BOUND>(m, a[1], px + kLanes64, py + kLanes64, dx, dy, i + kLanes64, kLanes64, out);
        },
        [&](int i, const double* px, const double* py, int count) {
            evalLanes<true, BOUND, 1>(m, px, py, a);
            finishStep<BOUND>(m, a[0], px, py, dx, dy, i, count, out);
        });
}

#undef MD_KERNEL_SWITCH

} // namespace

void evalForwardBatch(const BatchModel& model, const double* ux, const double* uy, int n,
                      double* dx, double* dy, double* jac)
{
    CV_INSTRUMENT_REGION();
    if (jac)
        evalForwardImpl<true>(model, ux, uy, n, dx, dy, jac);
    else
        evalForwardImpl<false>(model, ux, uy, n, dx, dy, nullptr);
}

void newtonStepBatch(const BatchModel& model, const double* ux, const double* uy, const double* dx,
                     const double* dy, int n, const NewtonStepOut& out)
{
    CV_INSTRUMENT_REGION();
    if (model.boundable)
        newtonStepImpl<true>(model, ux, uy, dx, dy, n, out);
    else
        newtonStepImpl<false>(model, ux, uy, dx, dy, n, out);
}

void inverseStartBatch(const InverseLatticeView& lat, const double* d, int n, double* u, uchar* valid)
{
    const int cols = lat.nx + 3;
    const double invH = 1.0 / lat.h;
    for (int k = 0; k < n; k++)
    {
        const double x = d[2 * k], y = d[2 * k + 1];
        valid[k] = 0;
        if (!(x >= 0 && y >= 0 && x <= lat.xmax && y <= lat.ymax))
            continue;
        const int ci = std::min((int)(x * invH), lat.nx - 1), cj = std::min((int)(y * invH), lat.ny - 1);
        double wx[4], wy[4];
        cubicLagrangeWeights(x * invH - ci, wx);
        cubicLagrangeWeights(y * invH - cj, wy);
        const double* g = lat.g + 2 * ((size_t)cj * cols + ci);
        // One stencil row is 4 nodes = 8 interleaved doubles: weights (wx0, wx0, wx1, wx1, ...).
        double wxx[8];
        for (int c = 0; c < 8; c++)
            wxx[c] = wx[c >> 1];
        VD acc[8 / kLanes64];
        for (int c = 0; c < 8 / kLanes64; c++)
            acc[c] = vdSet(0.0);
        for (int b = 0; b < 4; b++)
        {
            const double* row = g + 2 * (size_t)b * cols;
            const VD w = vdSet(wy[b]);
            for (int c = 0; c < 8 / kLanes64; c++)
                acc[c] = vdFma(vdLoad(row + c * kLanes64) * w, vdLoad(wxx + c * kLanes64), acc[c]);
        }
        double sum[8];
        for (int c = 0; c < 8 / kLanes64; c++)
            vdStore(sum + c * kLanes64, acc[c]);
        const double gx = (sum[0] + sum[2]) + (sum[4] + sum[6]);
        const double gy = (sum[1] + sum[3]) + (sum[5] + sum[7]);
        if (cvIsNaN(gx) || cvIsNaN(gy))
            continue;
        u[2 * k] = x + gx;
        u[2 * k + 1] = y + gy;
        valid[k] = 1;
    }
}

#endif // CV_CPU_OPTIMIZATION_DECLARATIONS_ONLY

CV_CPU_OPTIMIZATION_NAMESPACE_END

}}} // namespace cv::microdistort::detail
