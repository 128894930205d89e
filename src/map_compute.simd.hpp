// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// SIMD kernels of the dense maps and the batched point inversion: batched exact evaluation of the
// distortion model (float64 lanes), per-row cubic interpolation of the map (float32 lanes) and the
// packing into the cv::remap layouts. Compiled once per instruction set (baseline, AVX2 and
// AVX-512: in-tree via ocv_add_dispatched_file, standalone by CMakeLists.txt), so the interface is
// plain data.

#include "map_compute.hpp"

namespace cv {
namespace microdistort {
namespace detail {

CV_CPU_OPTIMIZATION_NAMESPACE_BEGIN

void evalForwardBatch(const BatchModel& model, const double* ux, const double* uy, int n,
                      double* dx, double* dy, double* jac);
void newtonStepBatch(const BatchModel& model, const double* ux, const double* uy, const double* dx,
                     const double* dy, int n, const NewtonStepOut& out);
void inverseStartBatch(const InverseLatticeView& lattice, const double* d, int n, double* u, uchar* valid);
void rowCoefficientsBatch(const float* const* leafT, const double* ty, int n, float* coef);
void interpolateMapRow(const RowInterpJob& job);
void packMapRow(int m1type, const float* xs, const float* ys, int width, uchar* row1, uchar* row2, bool stream);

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

#if CV_SIMD
inline bool simdAligned(const void* p)
{
    return ((size_t)p & (CV_SIMD_WIDTH - 1)) == 0;
}

/** Plain or non-temporal store (the caller guarantees the alignment of the latter). */
template<typename T, typename V>
inline void storeMaybeStream(T* p, const V& v, bool stream)
{
    if (stream)
        v_store_aligned_nocache(p, v);
    else
        v_store(p, v);
}
#endif

/** c0 + t (c1 + t (c2 + t c3)) in float. */
inline float cubicAt(const float* c, float t)
{
    return c[0] + t * (c[1] + t * (c[2] + t * c[3]));
}

/** Stores pixel x of a row in the layout of M1TYPE (CV_16SC2 rounded as cv::convertMaps does
    from a CV_32FC2 map, so that both encodings agree bit for bit). */
template<int M1TYPE>
inline void storePixel(uchar* row1, uchar* row2, int x, float fx, float fy)
{
    if (M1TYPE == CV_32FC1)
    {
        reinterpret_cast<float*>(row1)[x] = fx;
        reinterpret_cast<float*>(row2)[x] = fy;
    }
    else if (M1TYPE == CV_32FC2)
    {
        reinterpret_cast<float*>(row1)[2 * x] = fx;
        reinterpret_cast<float*>(row1)[2 * x + 1] = fy;
    }
    else
    {
        const int ix = saturate_cast<int>(fx * INTER_TAB_SIZE);
        const int iy = saturate_cast<int>(fy * INTER_TAB_SIZE);
        reinterpret_cast<short*>(row1)[2 * x] = saturate_cast<short>(ix >> INTER_BITS);
        reinterpret_cast<short*>(row1)[2 * x + 1] = saturate_cast<short>(iy >> INTER_BITS);
        reinterpret_cast<ushort*>(row2)[x] = (ushort)((iy & (INTER_TAB_SIZE - 1)) * INTER_TAB_SIZE + (ix & (INTER_TAB_SIZE - 1)));
    }
}

#if CV_SIMD
/** Stores the v_float32::nlanes pixels from x on (x a multiple of the lane count: with `stream`
    the stores of whole registers are non-temporal and aligned when the rows are). */
template<int M1TYPE>
inline void storeChunk(uchar* row1, uchar* row2, int x, const v_float32& fx, const v_float32& fy, bool stream)
{
    if (M1TYPE == CV_32FC1)
    {
        storeMaybeStream(reinterpret_cast<float*>(row1) + x, fx, stream);
        storeMaybeStream(reinterpret_cast<float*>(row2) + x, fy, stream);
    }
    else if (M1TYPE == CV_32FC2)
    {
        v_store_interleave(reinterpret_cast<float*>(row1) + 2 * x, fx, fy,
                           stream ? hal::STORE_ALIGNED_NOCACHE : hal::STORE_UNALIGNED);
    }
    else
    {
        const v_float32 scale = vx_setall_f32((float)INTER_TAB_SIZE);
        const v_int32 mask = vx_setall_s32(INTER_TAB_SIZE - 1);
        const v_int32 ix = v_round(fx * scale), iy = v_round(fy * scale);
        v_int32 lo, hi;
        v_zip(ix >> INTER_BITS, iy >> INTER_BITS, lo, hi);   // (x0, y0, x1, y1, ...)
        storeMaybeStream(reinterpret_cast<short*>(row1) + 2 * x, v_pack(lo, hi), stream);
        v_pack_u_store(reinterpret_cast<ushort*>(row2) + x, ((iy & mask) << INTER_BITS) | (ix & mask));
    }
}
#endif

/** Stores the first v_float32::nlanes / 2 pixels of fx, fy from x on, with plain stores. */
template<int M1TYPE>
inline void storeHalfChunk(uchar* row1, uchar* row2, int x, const v_float32& fx, const v_float32& fy)
{
    if (M1TYPE == CV_32FC1)
    {
        v_store_low(reinterpret_cast<float*>(row1) + x, fx);
        v_store_low(reinterpret_cast<float*>(row2) + x, fy);
    }
    else if (M1TYPE == CV_32FC2)
    {
        v_float32 lo, hi;
        v_zip(fx, fy, lo, hi);   // the first half's pixels, interleaved
        v_store(reinterpret_cast<float*>(row1) + 2 * x, lo);
    }
    else
    {
        const v_float32 scale = vx_setall_f32((float)INTER_TAB_SIZE);
        const v_int32 mask = vx_setall_s32(INTER_TAB_SIZE - 1);
        const v_int32 ix = v_round(fx * scale), iy = v_round(fy * scale);
        v_int32 lo, hi;
        v_zip(ix >> INTER_BITS, iy >> INTER_BITS, lo, hi);
        v_store_low(reinterpret_cast<short*>(row1) + 2 * x, v_pack(lo, hi));
        ushort frac[2 * v_float32::nlanes];
        const v_int32 f = ((iy & mask) << INTER_BITS) | (ix & mask);
        v_store(frac, v_pack_u(f, f));
        std::memcpy(reinterpret_cast<ushort*>(row2) + x, frac, v_float32::nlanes / 2 * sizeof(ushort));
    }
}

/** interpolateMapRow() for one map layout. */
template<int M1TYPE>
void interpolateRow(const RowInterpJob& job)
{
    uchar* row1 = job.row1;
    uchar* row2 = job.row2;
#if CV_SIMD
    const int nl = v_float32::nlanes;
    float laneBuf[v_float32::nlanes];
    for (int l = 0; l < nl; l++)
        laneBuf[l] = (float)l;
    const v_float32 vlane = vx_load(laneBuf), vy = vx_setall_f32(job.y);
    // Segments start at multiples of 8 px and whole registers are stored: every SIMD store is
    // aligned when the rows are.
    const bool stream = job.streamOut && simdAligned(row1) && (row2 == nullptr || simdAligned(row2));
#if CV_SIMD_64F
    const int nl64 = v_float64::nlanes;
    double lane64Buf[v_float64::nlanes];
    for (int l = 0; l < nl64; l++)
        lane64Buf[l] = (double)l;
    const v_float64 vlane64 = vx_load(lane64Buf);
    const v_float64 nX0 = vx_setall_f64(job.numX0), nXs = vx_setall_f64(job.numXStep);
    const v_float64 nY0 = vx_setall_f64(job.numY0), nYs = vx_setall_f64(job.numYStep);
    const v_float64 w0 = vx_setall_f64(job.w0), ws = vx_setall_f64(job.wStep);
    const bool simd = true;
#else
    const bool simd = !job.perspective;
#endif
#endif
    for (int k = 0; k < job.numSegments; k++)
    {
        const float* c = job.coef + 8 * k;
        const float kx = job.offset ? job.offset[2 * k] : 0.f, ky = job.offset ? job.offset[2 * k + 1] : 0.f;
        const int x0 = job.segStart[k], x1 = job.segStart[k + 1];
        // exact: cells are powers of two, so t = (x - x0) / h is exact too
        const float invh = 1.f / (float)(1 << job.segShift[k]);
        int x = x0;
#if CV_SIMD
        if (simd)
        {
            const v_float32 vinvh = vx_setall_f32(invh);
            const v_float32 cx0 = vx_setall_f32(c[0]), cx1 = vx_setall_f32(c[1]), cx2 = vx_setall_f32(c[2]), cx3 = vx_setall_f32(c[3]);
            const v_float32 cy0 = vx_setall_f32(c[4]), cy1 = vx_setall_f32(c[5]), cy2 = vx_setall_f32(c[6]), cy3 = vx_setall_f32(c[7]);
            // t and x step exactly (multiples of 1 / h and integers).
            const v_float32 tStep = vx_setall_f32(nl * invh), xStep = vx_setall_f32((float)nl);
            const v_float32 vkx = vx_setall_f32(kx), vky = vy + vx_setall_f32(ky);   // exact: integers
            v_float32 t = vlane * vinvh, xv = vx_setall_f32((float)x) + vlane;
            // Whole registers, then (with 16 lanes) the 8 px of a cell of the finest size as half a register.
            for (; x + nl <= x1 || (nl > 8 && x + nl / 2 <= x1); x += nl, t = t + tStep, xv = xv + xStep)
            {
                const bool half = x + nl > x1;
                const v_float32 gx = v_fma(v_fma(v_fma(cx3, t, cx2), t, cx1), t, cx0);
                const v_float32 gy = v_fma(v_fma(v_fma(cy3, t, cy2), t, cy1), t, cy0);
                v_float32 fx, fy;
                if (!job.perspective)
                {
                    fx = (xv + vkx) + gx;
                    fy = vky + gy;
                }
#if CV_SIMD_64F
                else
                {
                    // Exact projective step in float64, one rounding to float at the end.
                    const v_float64 xa = vx_setall_f64((double)x) + vlane64;
                    const v_float64 xb = xa + vx_setall_f64((double)nl64);
                    const v_float64 one = vx_setall_f64(1.0);
                    const v_float64 ia = one / v_fma(ws, xa, w0), ib = one / v_fma(ws, xb, w0);
                    const v_float64 uxa = v_fma(nXs, xa, nX0) * ia, uxb = v_fma(nXs, xb, nX0) * ib;
                    const v_float64 uya = v_fma(nYs, xa, nY0) * ia, uyb = v_fma(nYs, xb, nY0) * ib;
                    const v_float64 dkx = vx_setall_f64((double)kx), dky = vx_setall_f64((double)ky);
                    fx = v_cvt_f32((uxa + dkx) + v_cvt_f64(gx), (uxb + dkx) + v_cvt_f64_high(gx));
                    fy = v_cvt_f32((uya + dky) + v_cvt_f64(gy), (uyb + dky) + v_cvt_f64_high(gy));
                }
#endif
                if (half)
                {
                    storeHalfChunk<M1TYPE>(row1, row2, x, fx, fy);
                    x += nl / 2;
                    break;
                }
                storeChunk<M1TYPE>(row1, row2, x, fx, fy, stream);
            }
        }
#endif
        for (; x < x1; x++)
        {
            const float t = (float)(x - x0) * invh;
            const float gx = cubicAt(c, t), gy = cubicAt(c + 4, t);
            if (job.perspective)
            {
                const double iw = 1.0 / (job.w0 + job.wStep * x);
                storePixel<M1TYPE>(row1, row2, x, (float)((job.numX0 + job.numXStep * x) * iw + (double)kx + (double)gx),
                                   (float)((job.numY0 + job.numYStep * x) * iw + (double)ky + (double)gy));
            }
            else
            {
                storePixel<M1TYPE>(row1, row2, x, ((float)x + kx) + gx, (job.y + ky) + gy);
            }
        }
    }
#if CV_SIMD
    vx_cleanup();
#endif
}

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

void rowCoefficientsBatch(const float* const* leafT, const double* ty, int n, float* coef)
{
    for (int k = 0; k < n; k++)
    {
        const float* T = leafT[k];
        float* c = coef + 8 * k;
        if (!T)
        {
            std::fill(c, c + 8, 0.f);
            continue;
        }
        const double t = ty[k];
        int j = 0;
#if CV_SIMD_64F
        // float64 lanes from half a float register: the 8 coefficients in 8 / nlanes steps.
        const v_float64 vt = vx_setall_f64(t);
        for (; j + v_float64::nlanes <= 8; j += v_float64::nlanes)
        {
            const v_float64 a0 = v_cvt_f64(vx_load_low(T + j)), a1 = v_cvt_f64(vx_load_low(T + 8 + j));
            const v_float64 a2 = v_cvt_f64(vx_load_low(T + 16 + j)), a3 = v_cvt_f64(vx_load_low(T + 24 + j));
            v_store_low(c + j, v_cvt_f32(a0 + vt * (a1 + vt * (a2 + vt * a3))));
        }
#endif
        for (; j < 8; j++)
            c[j] = (float)((double)T[j] + t * ((double)T[8 + j] + t * ((double)T[16 + j] + t * (double)T[24 + j])));
    }
#if CV_SIMD_64F
    vx_cleanup();
#endif
}

void interpolateMapRow(const RowInterpJob& job)
{
    if (job.m1type == CV_32FC1)
        interpolateRow<CV_32FC1>(job);
    else if (job.m1type == CV_32FC2)
        interpolateRow<CV_32FC2>(job);
    else
        interpolateRow<CV_16SC2>(job);
}

namespace {

template<int M1TYPE>
void packRow(const float* xs, const float* ys, int width, uchar* row1, uchar* row2, bool stream)
{
    int x = 0;
#if CV_SIMD
    // Chunks start at multiples of the lane count: aligned whenever the row starts are.
    stream = stream && simdAligned(row1) && (row2 == nullptr || simdAligned(row2));
    for (; x + v_float32::nlanes <= width; x += v_float32::nlanes)
        storeChunk<M1TYPE>(row1, row2, x, vx_load(xs + x), vx_load(ys + x), stream);
    vx_cleanup();
#else
    (void)stream;
#endif
    for (; x < width; x++)
        storePixel<M1TYPE>(row1, row2, x, xs[x], ys[x]);
}

} // namespace

void packMapRow(int m1type, const float* xs, const float* ys, int width, uchar* row1, uchar* row2, bool stream)
{
    if (m1type == CV_32FC1)
        packRow<CV_32FC1>(xs, ys, width, row1, row2, stream);
    else if (m1type == CV_32FC2)
        packRow<CV_32FC2>(xs, ys, width, row1, row2, stream);
    else
        packRow<CV_16SC2>(xs, ys, width, row1, row2, stream);
}

#endif // CV_CPU_OPTIMIZATION_DECLARATIONS_ONLY

CV_CPU_OPTIMIZATION_NAMESPACE_END

}}} // namespace cv::microdistort::detail
