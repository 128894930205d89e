// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// SIMD kernels of the dense maps: per-row cubic interpolation of the map lattice (float32 lanes)
// and the packing into the cv::remap layouts. Compiled once per instruction set (baseline, AVX2
// and AVX-512: in-tree via ocv_add_dispatched_file, standalone by CMakeLists.txt), so the
// interface is plain data.

#include "map_compute.hpp"

namespace cv {
namespace microdistort {
namespace detail {

CV_CPU_OPTIMIZATION_NAMESPACE_BEGIN

void rowCoefficientsBatch(const float* const* leafT, const double* ty, int n, float* coef);
void interpolateMapRow(const RowInterpJob& job);
void packMapRow(int m1type, const float* xs, const float* ys, int width, uchar* row1, uchar* row2, bool stream);

#ifndef CV_CPU_OPTIMIZATION_DECLARATIONS_ONLY

namespace {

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
/** The CV_16SC2 encoding of a register of pixels: the integer parts interleaved (x0, y0, x1, y1,
    ...: the first pixels in lo, the rest in hi) and the fractional table indices. */
inline void fixedPoint(const v_float32& fx, const v_float32& fy, v_int32& lo, v_int32& hi, v_int32& frac)
{
    const v_float32 scale = vx_setall_f32((float)INTER_TAB_SIZE);
    const v_int32 mask = vx_setall_s32(INTER_TAB_SIZE - 1);
    const v_int32 ix = v_round(fx * scale), iy = v_round(fy * scale);
    v_zip(ix >> INTER_BITS, iy >> INTER_BITS, lo, hi);
    frac = ((iy & mask) << INTER_BITS) | (ix & mask);
}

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
        v_int32 lo, hi, frac;
        fixedPoint(fx, fy, lo, hi, frac);
        storeMaybeStream(reinterpret_cast<short*>(row1) + 2 * x, v_pack(lo, hi), stream);
        v_pack_u_store(reinterpret_cast<ushort*>(row2) + x, frac);
    }
}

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
        v_int32 lo, hi, frac;
        fixedPoint(fx, fy, lo, hi, frac);
        v_store_low(reinterpret_cast<short*>(row1) + 2 * x, v_pack(lo, hi));
        ushort buf[2 * v_float32::nlanes];
        v_store(buf, v_pack_u(frac, frac));
        std::memcpy(reinterpret_cast<ushort*>(row2) + x, buf, v_float32::nlanes / 2 * sizeof(ushort));
    }
}
#endif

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
