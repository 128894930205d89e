// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// remapBSpline(): cubic B-spline interpolation at exact map coordinates. The image is first turned
// into the coefficients of its interpolating spline (Unser's recursive filter, mirror boundaries),
// then every output pixel is the 4 x 4 sum of coefficients times B-spline weights of its
// coordinate's fraction, computed in float with no rounding of the coordinate.

#include "precomp.hpp"
#include "opencv2/microdistort/resampling.hpp"
#include "opencv2/core/hal/intrin.hpp"

#include <cmath>
#include <cstring>
#include <limits>

namespace cv {
namespace microdistort {

namespace {

// The interpolating cubic B-spline's filter 6 / (z + 4 + 1/z) factors into a causal and an
// anti-causal first-order recursion with this pole.
const double kPole = std::sqrt(3.0) - 2.0;
// Each coefficient pass leaves the padded border this wide, enough for the 4 taps of a point in
// [0, n - 1] (taps floor(x) - 1 .. floor(x) + 2).
const int kPad = 2;

/** Turns `count` parallel lines of n samples into spline coefficients, in place. Sample k of line
l is at base[l * laneStride + k * step]; the signal beyond both ends is its mirror image about the
end samples (whole-sample symmetry, as BORDER_REFLECT_101). The loops run over the lines
innermost, so that lines adjacent in memory (the columns of an image) vectorise. The samples come
multiplied by the filter's gain, 6. */
void prefilterLines(float* base, int n, ptrdiff_t step, int count, ptrdiff_t laneStride)
{
    if (n < 2)
    {
        // A single sample is its own coefficient: undo the gain the caller applied for this axis.
        for (int l = 0; l < count; l++)
            base[l * laneStride] *= 1.f / 6.f;
        return;
    }
    const float z = static_cast<float>(kPole);
    // Causal start: sum of z^k s[k] over the mirrored signal. For long lines the terms beyond
    // `horizon` are below float precision; short lines use the closed form over one period.
    const int horizon = static_cast<int>(std::ceil(std::log(1e-9) / std::log(std::fabs(kPole))));
    AutoBuffer<float> start(count);
    for (int l = 0; l < count; l++)
        start[l] = 0.f;
    if (n > horizon)
    {
        double zk = 1;
        for (int k = 0; k < horizon; k++, zk *= kPole)
        {
            const float* s = base + k * step;
            for (int l = 0; l < count; l++)
                start[l] += static_cast<float>(zk) * s[l * laneStride];
        }
    }
    else
    {
        // Over one period of the mirrored signal s0, s1, .., s(n-1), s(n-2), .., s1: the inner
        // samples are met twice, at k and at 2n - 2 - k.
        const double zn = std::pow(kPole, n - 1);
        const double norm = 1.0 / (1.0 - zn * zn);
        double zk = 1, zMirror = zn * zn;   // z^k and z^(2n-2-k)
        for (int k = 0; k < n; k++, zk *= kPole, zMirror /= kPole)
        {
            const double w = (k == 0 || k == n - 1) ? zk : zk + zMirror;
            const float* s = base + k * step;
            for (int l = 0; l < count; l++)
                start[l] += static_cast<float>(w * norm) * s[l * laneStride];
        }
    }
    for (int l = 0; l < count; l++)
        base[l * laneStride] = start[l];
    for (int k = 1; k < n; k++)
    {
        float* c = base + k * step;
        const float* p = c - step;
        for (int l = 0; l < count; l++)
            c[l * laneStride] += z * p[l * laneStride];
    }
    // Anti-causal start from the last two causal values (mirror symmetry), then the recursion.
    const float endGain = z / (z * z - 1.f);
    {
        float* c = base + (n - 1) * step;
        const float* p = c - step;
        for (int l = 0; l < count; l++)
            c[l * laneStride] = endGain * (c[l * laneStride] + z * p[l * laneStride]);
    }
    for (int k = n - 2; k >= 0; k--)
    {
        float* c = base + k * step;
        const float* q = c + step;
        for (int l = 0; l < count; l++)
            c[l * laneStride] = z * (q[l * laneStride] - c[l * laneStride]);
    }
}

/** Fills the kPad-wide border of `padded` around its interior of `size` with the interior's mirror
image about its border pixels: a mirror-symmetric signal has mirror-symmetric coefficients. */
void fillMirroredBorder(Mat& padded, Size size)
{
    const size_t pixel = padded.elemSize();
    for (int y = 0; y < size.height; y++)
    {
        uchar* row = padded.ptr(y + kPad);
        for (int b = 0; b < kPad; b++)
        {
            const int left = borderInterpolate(-1 - b, size.width, BORDER_REFLECT_101);
            const int right = borderInterpolate(size.width + b, size.width, BORDER_REFLECT_101);
            std::memcpy(row + (kPad - 1 - b) * pixel, row + (left + kPad) * pixel, pixel);
            std::memcpy(row + (size.width + kPad + b) * pixel, row + (right + kPad) * pixel, pixel);
        }
    }
    for (int b = 0; b < kPad; b++)
    {
        const int top = borderInterpolate(-1 - b, size.height, BORDER_REFLECT_101);
        const int bottom = borderInterpolate(size.height + b, size.height, BORDER_REFLECT_101);
        padded.row(top + kPad).copyTo(padded.row(kPad - 1 - b));
        padded.row(bottom + kPad).copyTo(padded.row(size.height + kPad + b));
    }
}

/** The spline coefficients of src (CV_32F, cn channels), in the interior of a buffer padded by
kPad on every side with the coefficients' own mirror image. */
Mat splineCoefficients(const Mat& src)
{
    const int cn = src.channels();
    Mat padded(src.rows + 2 * kPad, src.cols + 2 * kPad, CV_MAKETYPE(CV_32F, cn));
    Mat interior = padded(Rect(kPad, kPad, src.cols, src.rows));
    src.convertTo(interior, CV_32F, 36.0);   // the gain of both axes' filters
    const ptrdiff_t rowStep = static_cast<ptrdiff_t>(padded.step1());
    // Along the rows: a band of rows at once per channel, so that the recursions of the band
    // overlap instead of each waiting on its own previous sample.
    const int band = 8;
    parallel_for_(Range(0, (src.rows + band - 1) / band), [&](const Range& r) {
        for (int b = r.start; b < r.end; b++)
        {
            const int y0 = b * band, count = std::min(band, src.rows - y0);
            for (int c = 0; c < cn; c++)
                prefilterLines(interior.ptr<float>(y0) + c, src.cols, cn, count, rowStep);
        }
    });
    // Along the columns: all columns of a stripe at once, a stripe narrow enough that its whole
    // height stays in cache between the passes.
    const int width = src.cols * cn, stripe = 64;
    parallel_for_(Range(0, (width + stripe - 1) / stripe), [&](const Range& r) {
        for (int s = r.start; s < r.end; s++)
        {
            const int x0 = s * stripe, count = std::min(stripe, width - x0);
            prefilterLines(interior.ptr<float>(0) + x0, src.rows, rowStep, count, 1);
        }
    });
    fillMirroredBorder(padded, src.size());
    return padded;
}

//! Mirror of x about 0 and n - 1 into [0, n - 1] (the coordinate under BORDER_REFLECT_101).
inline float reflectCoordinate(float x, int n)
{
    if (n == 1)
        return 0.f;
    const float period = 2.f * (n - 1);
    x = std::fabs(x);
    if (x >= period)
        x = std::fmod(x, period);
    return x > n - 1 ? period - x : x;
}

/** The coordinate on [0, n - 1] at which the spline is evaluated, or NaN for borderValue. */
inline float sourceCoordinate(float x, int n, int borderMode)
{
    if (borderMode == BORDER_REPLICATE)
        return x != x ? x : std::min(std::max(x, 0.f), static_cast<float>(n - 1));
    if (borderMode == BORDER_CONSTANT && !(x >= -0.5f && x < n - 0.5f))
        return std::numeric_limits<float>::quiet_NaN();
    return x != x ? x : reflectCoordinate(x, n);
}

//! Tap index (first of four, in the padded buffer) and the cubic B-spline weights at x.
inline int splineWeights(float x, int n, float w[4])
{
    const int i = std::min(static_cast<int>(x), std::max(n - 2, 0));   // x >= 0: truncation is floor
    const float t = x - static_cast<float>(i), s = 1.f - t, t2 = t * t, t3 = t2 * t;
    w[0] = s * s * s * (1.f / 6.f);
    w[1] = (3.f * t3 - 6.f * t2 + 4.f) * (1.f / 6.f);
    w[2] = (-3.f * t3 + 3.f * t2 + 3.f * t + 1.f) * (1.f / 6.f);
    w[3] = t3 * (1.f / 6.f);
    return i - 1 + kPad;
}

//! One output pixel: the 4 x 4 weighted sum of the coefficients from (col, row) on.
inline float samplePixel(const Mat& coeffs, int col, int row, const float wx[4], const float wy[4])
{
    float sum = 0.f;
    for (int j = 0; j < 4; j++)
    {
        const float* c = coeffs.ptr<float>(row + j) + col;
        sum += wy[j] * (wx[0] * c[0] + wx[1] * c[1] + wx[2] * c[2] + wx[3] * c[3]);
    }
    return sum;
}

//! One output pixel at map point (x, y), or NaN for borderValue.
inline float sampleScalar(const Mat& coeffs, Size srcSize, int borderMode, float x, float y)
{
    const float sx = sourceCoordinate(x, srcSize.width, borderMode);
    const float sy = sourceCoordinate(y, srcSize.height, borderMode);
    if (sx != sx || sy != sy)
        return std::numeric_limits<float>::quiet_NaN();
    float wx[4], wy[4];
    const int col = splineWeights(sx, srcSize.width, wx), row = splineWeights(sy, srcSize.height, wy);
    return samplePixel(coeffs, col, row, wx, wy);
}

#if CV_SIMD128
/** The border rule on four coordinates (lanes), as sourceCoordinate(); `inside` is false in the
lanes that take borderValue. Returns false when a lane needs the scalar rule: a NaN outside
BORDER_CONSTANT, or a point more than a mirror period away. Needs n >= 2. */
inline bool reduceLanes(v_float32x4& v, int n, int borderMode, v_float32x4& inside)
{
    const v_float32x4 last = v_setall_f32(static_cast<float>(n - 1));
    if (borderMode == BORDER_CONSTANT)
    {
        inside = (v >= v_setall_f32(-0.5f)) & (v < v_setall_f32(n - 0.5f));
        v = v_select(inside, v, v_setzero_f32());
    }
    else
    {
        inside = v == v;
        if (!v_check_all(inside))
            return false;
        if (borderMode == BORDER_REPLICATE)
        {
            v = v_min(v_max(v, v_setzero_f32()), last);
            return true;
        }
    }
    const v_float32x4 period = last + last;
    v = v_abs(v);
    if (!v_check_all(v <= period))
        return false;
    v = v_min(v, period - v);
    return true;
}

/** Tap indices (first of four, in the padded buffer) and the B-spline weights of four reduced
coordinates, as splineWeights(). */
inline void laneWeights(const v_float32x4& v, int n, int index[4], v_float32x4 w[4])
{
    const v_int32x4 i = v_min(v_trunc(v), v_setall_s32(n - 2));
    v_store(index, i + v_setall_s32(kPad - 1));
    const v_float32x4 t = v - v_cvt_f32(i), s = v_setall_f32(1.f) - t, t2 = t * t, t3 = t2 * t;
    const v_float32x4 sixth = v_setall_f32(1.f / 6.f);
    w[0] = s * s * s * sixth;
    w[1] = (v_setall_f32(3.f) * t3 - v_setall_f32(6.f) * t2 + v_setall_f32(4.f)) * sixth;
    w[2] = (v_setall_f32(3.f) * (t2 - t3 + t) + v_setall_f32(1.f)) * sixth;
    w[3] = t3 * sixth;
}

/** Four output pixels (lanes) at map points (x, y); false when one of them needs the scalar path.
The four taps of each pixel in one row are loaded together and transposed, so that the lanes stay
pixels throughout. */
inline bool sampleLanes(const Mat& coeffs, Size srcSize, int borderMode, v_float32x4 x, v_float32x4 y,
                        float border, v_float32x4& out)
{
    v_float32x4 insideX, insideY;
    if (!reduceLanes(x, srcSize.width, borderMode, insideX) || !reduceLanes(y, srcSize.height, borderMode, insideY))
        return false;
    int col[4], row[4];
    v_float32x4 wx[4], wy[4];
    laneWeights(x, srcSize.width, col, wx);
    laneWeights(y, srcSize.height, row, wy);
    const float* p[4];
    for (int k = 0; k < 4; k++)
        p[k] = coeffs.ptr<float>(row[k]) + col[k];
    const size_t step = coeffs.step1();
    v_float32x4 acc = v_setzero_f32();
    for (int j = 0; j < 4; j++)
    {
        v_float32x4 t0, t1, t2, t3;
        v_transpose4x4(v_load(p[0] + j * step), v_load(p[1] + j * step), v_load(p[2] + j * step),
                       v_load(p[3] + j * step), t0, t1, t2, t3);
        const v_float32x4 h = v_fma(t3, wx[3], v_fma(t2, wx[2], v_fma(t1, wx[1], t0 * wx[0])));
        acc = v_fma(h, wy[j], acc);
    }
    out = v_select(insideX & insideY, acc, v_setall_f32(border));
    return true;
}
#endif

/** Resamples single-channel coefficients into dst (one channel) at the map's points. */
template <typename T>
void resampleRows(const Mat& coeffs, Size srcSize, const Mat& map1, const Mat& map2, int borderMode,
                  double borderValue, Mat& dst)
{
    const bool interleaved = map2.empty();
    const float border = static_cast<float>(borderValue);
    const T borderT = saturate_cast<T>(borderValue);
    parallel_for_(Range(0, dst.rows), [&](const Range& r) {
        for (int y = r.start; y < r.end; y++)
        {
            const float* mx = map1.ptr<float>(y);
            const float* my = interleaved ? mx + 1 : map2.ptr<float>(y);
            const int mstep = interleaved ? 2 : 1;
            T* out = dst.ptr<T>(y);
            int x = 0;
#if CV_SIMD128
            float values[4];
            for (; srcSize.width > 1 && srcSize.height > 1 && x + 4 <= dst.cols; x += 4)
            {
                v_float32x4 px, py, value;
                if (interleaved)
                    v_load_deinterleave(mx + 2 * x, px, py);
                else
                    px = v_load(mx + x), py = v_load(my + x);
                if (!sampleLanes(coeffs, srcSize, borderMode, px, py, border, value))
                    break;   // the scalar loop below takes this group and the rest of the row
                v_store(values, value);
                for (int k = 0; k < 4; k++)
                    out[x + k] = saturate_cast<T>(values[k]);
            }
#endif
            for (; x < dst.cols; x++)
            {
                const float v = sampleScalar(coeffs, srcSize, borderMode, mx[x * mstep], my[x * mstep]);
                out[x] = v != v ? borderT : saturate_cast<T>(v);
            }
        }
    });
}

//! One channel of src resampled into dst.
void resamplePlane(const Mat& src, const Mat& map1, const Mat& map2, int borderMode, double borderValue, Mat& dst)
{
    const Mat coeffs = splineCoefficients(src);
    if (src.depth() == CV_8U)
        resampleRows<uchar>(coeffs, src.size(), map1, map2, borderMode, borderValue, dst);
    else if (src.depth() == CV_16U)
        resampleRows<ushort>(coeffs, src.size(), map1, map2, borderMode, borderValue, dst);
    else
        resampleRows<float>(coeffs, src.size(), map1, map2, borderMode, borderValue, dst);
}

} // namespace

void remapBSpline(InputArray _src, OutputArray _dst, InputArray _map1, InputArray _map2, int borderMode,
                  const Scalar& borderValue)
{
    CV_INSTRUMENT_REGION();
    CV_Assert(!_src.empty() && "src image must not be empty");
    const Mat src = _src.getMat(), map1 = _map1.getMat(), map2 = _map2.getMat();
    const int depth = src.depth(), cn = src.channels();
    CV_Check(depth, depth == CV_8U || depth == CV_16U || depth == CV_32F, "src must be CV_8U, CV_16U or CV_32F");
    CV_CheckLE(cn, 4, "src must have 1 to 4 channels");
    CV_Check(borderMode, borderMode == BORDER_CONSTANT || borderMode == BORDER_REPLICATE || borderMode == BORDER_REFLECT_101,
             "borderMode must be BORDER_CONSTANT, BORDER_REPLICATE or BORDER_REFLECT_101");
    if (map2.empty())
        CV_Check(map1.type(), map1.type() == CV_32FC2,
                 "map1 must be CV_32FC2 when map2 is empty (CV_16SC2 maps are rounded to 1/32 px already)");
    else
    {
        CV_Check(map1.type(), map1.type() == CV_32FC1 && map2.type() == CV_32FC1,
                 "map1 and map2 must both be CV_32FC1, or map1 CV_32FC2 with an empty map2");
        CV_CheckEQ(map1.size(), map2.size(), "map1 and map2 must have the same size");
    }
    CV_Assert(!map1.empty() && "map1 must not be empty");
    _dst.create(map1.size(), src.type());
    Mat dst = _dst.getMat();
    if (cn == 1)
    {
        resamplePlane(src, map1, map2, borderMode, borderValue[0], dst);
        return;
    }
    // Channel by channel: the single-channel kernel keeps its lanes for pixels.
    std::vector<Mat> planes, outPlanes(cn);
    split(src, planes);
    for (int c = 0; c < cn; c++)
    {
        outPlanes[c].create(map1.size(), src.depth());
        resamplePlane(planes[c], map1, map2, borderMode, borderValue[c], outPlanes[c]);
    }
    merge(outPlanes, dst);
}

}} // namespace cv::microdistort
