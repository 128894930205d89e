// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// Subset digital image correlation (DIC) and the strain of its displacement field, to measure the
// virtual strain of a distortion correction: a rigidly translated plate has no strain, so any
// strain measured between two of its images is the error of the images' geometry. Displacements:
// an integer zero-normalised cross-correlation search, then the first-order inverse-compositional
// Gauss-Newton (IC-GN) subset matcher with bicubic B-spline interpolation. Strain: least-squares
// planes fitted to the displacements over a window of grid points.

#ifndef MICRODISTORT_SAMPLES_DIC_MEASUREMENT_HPP
#define MICRODISTORT_SAMPLES_DIC_MEASUREMENT_HPP

#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/microdistort/resampling.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <vector>

namespace dic {

//! Parameters of measureDisplacements and computeStrain.
struct DicOptions
{
    int subsetRadius = 15;      //!< subset (2r+1)^2 px
    int step = 10;              //!< grid spacing px
    int searchMargin = 8;       //!< integer search around the guess, px
    int maxIterations = 30;     //!< IC-GN iterations before a subset counts as failed
    /** px, norm of the update of the displacement: of (u, v) and of the gradient terms times the
        subset radius, that is, of the change of the displacement across the subset. */
    double convergence = 1e-4;
    int strainRadius = 2;       //!< strain window (2m+1)^2 grid points, (2m) * step px across
};

//! The displacement of every subset of a grid, reference image to current image.
struct DicField
{
    cv::Mat positions;          //!< CV_64FC2 rows x cols grid: subset centres in the reference image
    cv::Mat displacements;      //!< CV_64FC2: (u,v) of each subset, NaN where it failed
    cv::Mat zncc;               //!< CV_64FC1 final correlation (NaN where none could be computed)
};

//! Strain on the grid of a DicField.
struct StrainField
{
    cv::Mat exx, eyy, exy;      //!< CV_64FC1 on the grid, microstrain, NaN where undefined
};

//! RMS of a StrainField about zero, the true strain of a rigid translation.
struct StrainSummary
{
    double rmsExx, rmsEyy, rmsExy;  //!< microstrain
    double worst;                   //!< max of the three RMS, microstrain
    int valid;                      //!< grid points where all three components are defined
};

namespace detail {

const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kMinZncc = 0.9;    //!< below it a subset counts as mismatched

//! True if no element of v is NaN or infinite.
template <int n> inline bool isFinite(const cv::Vec<double, n>& v)
{
    for (int k = 0; k < n; k++)
        if (!std::isfinite(v[k]))
            return false;
    return true;
}

/** Cubic B-spline prefilter of one line of n samples, in place: turns samples into coefficients
    whose B-spline sum interpolates them (one causal and one anti-causal pass with the pole
    sqrt(3) - 2, mirror boundaries, after Unser). */
inline void bsplinePrefilterLine(double* c, int n)
{
    if (n < 2)
        return;
    const double z = std::sqrt(3.0) - 2, gain = (1 - z) * (1 - 1 / z);
    for (int k = 0; k < n; k++)
        c[k] *= gain;
    // Causal initial value: the sum over the mirrored line, truncated where z^k < 1e-16.
    const int horizon = (int)std::ceil(std::log(1e-16) / std::log(std::fabs(z)));
    double sum = c[0];
    if (horizon < n)
    {
        double zk = z;
        for (int k = 1; k < horizon; k++, zk *= z)
            sum += zk * c[k];
    }
    else
    {
        double zk = z, z2n = std::pow(z, n - 1);
        sum += z2n * c[n - 1];
        z2n *= z2n / z;
        for (int k = 1; k < n - 1; k++, zk *= z, z2n /= z)
            sum += (zk + z2n) * c[k];
        sum /= 1 - zk * zk;
    }
    c[0] = sum;
    for (int k = 1; k < n; k++)
        c[k] += z * c[k - 1];
    c[n - 1] = z / (z * z - 1) * (c[n - 1] + z * c[n - 2]);
    for (int k = n - 2; k >= 0; k--)
        c[k] = z * (c[k + 1] - c[k]);
}

//! Prefilters every row of a CV_64FC1 image in place.
inline void bsplinePrefilterRows(cv::Mat& image)
{
    cv::parallel_for_(cv::Range(0, image.rows), [&](const cv::Range& rows) {
        for (int y = rows.start; y < rows.end; y++)
            bsplinePrefilterLine(image.ptr<double>(y), image.cols);
    });
}

//! Cubic B-spline coefficients (CV_64FC1) of a single-channel image: rows, then columns.
inline cv::Mat bsplineCoefficients(const cv::Mat& image)
{
    cv::Mat c, t;
    image.convertTo(c, CV_64F);
    bsplinePrefilterRows(c);
    cv::transpose(c, t);      // the columns as rows, to filter them in contiguous memory
    bsplinePrefilterRows(t);
    cv::transpose(t, c);
    return c;
}

//! The 4 cubic B-spline weights of the nodes floor(x) - 1 .. floor(x) + 2 for t = x - floor(x).
inline void bsplineWeights(double t, double w[4])
{
    const double t2 = t * t, t3 = t2 * t, s = 1 - t;
    w[0] = s * s * s / 6;
    w[1] = (3 * t3 - 6 * t2 + 4) / 6;
    w[2] = (-3 * t3 + 3 * t2 + 3 * t + 1) / 6;
    w[3] = t3 / 6;
}

//! The B-spline interpolant at (x, y); the caller keeps 1 <= x < cols - 2 and 1 <= y < rows - 2.
inline double bsplineValue(const cv::Mat& coef, double x, double y)
{
    const double fx = std::floor(x), fy = std::floor(y);
    double wx[4], wy[4];
    bsplineWeights(x - fx, wx);
    bsplineWeights(y - fy, wy);
    const int ix = (int)fx - 1, iy = (int)fy - 1;
    double sum = 0;
    for (int j = 0; j < 4; j++)
    {
        const double* row = coef.ptr<double>(iy + j) + ix;
        sum += wy[j] * (wx[0] * row[0] + wx[1] * row[1] + wx[2] * row[2] + wx[3] * row[3]);
    }
    return sum;
}

/** The gradient of the B-spline interpolant at the pixel (x, y), 1 pixel inside the image: the
    derivative of the same model the current image is read through, so that the linearisation of
    the reference matches the reads of the current image. */
inline cv::Vec2d bsplineGradientAtPixel(const cv::Mat& coef, int x, int y)
{
    const double* up = coef.ptr<double>(y - 1) + x;
    const double* mid = coef.ptr<double>(y) + x;
    const double* down = coef.ptr<double>(y + 1) + x;
    // At a node the B-spline weights are 1/6, 4/6, 1/6 and its derivative's -1/2, 0, 1/2.
    const double gx = ((up[1] - up[-1]) + 4 * (mid[1] - mid[-1]) + (down[1] - down[-1])) / 12;
    const double gy = ((down[-1] - up[-1]) + 4 * (down[0] - up[0]) + (down[1] - up[1])) / 12;
    return cv::Vec2d(gx, gy);
}

//! The two images, converted once for the template search and the IC-GN matcher.
struct ImagePair
{
    cv::Mat reference32, current32;   //!< CV_32FC1 for matchTemplate
    cv::Mat reference64;              //!< CV_64FC1 reference grey levels
    cv::Mat referenceCoef, currentCoef;   //!< B-spline coefficients
};

/** What IC-GN needs of a reference subset, computed once: zero-mean grey levels, their norm, the
    steepest-descent images J = grad f * dW/dp for p = (u, ux, uy, v, vx, vy), and the inverse of
    the Gauss-Newton Hessian sum J^T J. */
struct ReferenceSubset
{
    std::vector<double> f;            //!< f - mean f, row by row
    std::vector<cv::Vec6d> J;
    cv::Matx66d Hinv;
    double norm = 0;                  //!< sqrt(sum (f - mean f)^2)
};

//! The reference subset of centre c; false if it is flat (nothing to correlate).
inline bool prepareReferenceSubset(const ImagePair& im, cv::Point c, int r, ReferenceSubset& s)
{
    const int side = 2 * r + 1, n = side * side;
    s.f.resize(n);
    s.J.resize(n);
    double mean = 0;
    cv::Matx66d H = cv::Matx66d::zeros();
    for (int dy = -r, i = 0; dy <= r; dy++)
        for (int dx = -r; dx <= r; dx++, i++)
        {
            s.f[i] = im.reference64.at<double>(c.y + dy, c.x + dx);
            mean += s.f[i];
            const cv::Vec2d g = bsplineGradientAtPixel(im.referenceCoef, c.x + dx, c.y + dy);
            const cv::Vec6d& J = s.J[i] = cv::Vec6d(g[0], g[0] * dx, g[0] * dy, g[1], g[1] * dx, g[1] * dy);
            for (int a = 0; a < 6; a++)   // the upper triangle; H is symmetric
                for (int b = a; b < 6; b++)
                    H(a, b) += J[a] * J[b];
        }
    for (int a = 0; a < 6; a++)
        for (int b = 0; b < a; b++)
            H(a, b) = H(b, a);
    mean /= n;
    double sum2 = 0;
    for (double& f : s.f)
    {
        f -= mean;
        sum2 += f * f;
    }
    s.norm = std::sqrt(sum2);
    if (s.norm < 1e-3 * std::sqrt((double)n))   // RMS contrast below 1e-3 grey
        return false;
    s.Hinv = H.inv(cv::DECOMP_CHOLESKY);
    return isFinite(cv::Vec<double, 36>(s.Hinv.val)) && s.Hinv(0, 0) > 0;
}

/** The integer displacement of the subset of centre c: the ZNCC peak in the current image within
    +-margin px of c + guess. False if the search window leaves the image. */
inline bool integerDisplacement(const ImagePair& im, cv::Point c, cv::Point guess, int r, int margin, cv::Point& d)
{
    const cv::Rect subset(c.x - r, c.y - r, 2 * r + 1, 2 * r + 1);
    const cv::Rect window(c.x + guess.x - r - margin, c.y + guess.y - r - margin,
                          2 * (r + margin) + 1, 2 * (r + margin) + 1);
    if ((window & cv::Rect(0, 0, im.current32.cols, im.current32.rows)) != window)
        return false;
    cv::Mat score;
    cv::matchTemplate(im.current32(window), im.reference32(subset), score, cv::TM_CCOEFF_NORMED);
    cv::Point peak;
    cv::minMaxLoc(score, nullptr, nullptr, nullptr, &peak);
    d = guess + peak - cv::Point(margin, margin);
    return true;
}

//! The affine warp x -> (1 + ux) x + uy y + u, y -> vx x + (1 + vy) y + v as a 3x3 matrix.
inline cv::Matx33d warpMatrix(const cv::Vec6d& p)
{
    return cv::Matx33d(1 + p[1], p[2], p[0], p[4], 1 + p[5], p[3], 0, 0, 1);
}

/** IC-GN refinement of the warp p = (u, ux, uy, v, vx, vy) of the subset of centre c, minimising
    the zero-normalised sum of squared differences: each iteration reads the current image at the
    warped points, solves with the precomputed Hessian and composes the warp with the inverse of
    the update. False if it leaves the image, diverges or does not converge; `zncc` is the
    correlation at the last warp the current image was read at. */
inline bool refineSubset(const ImagePair& im, const ReferenceSubset& s, cv::Point c, const DicOptions& o,
                         cv::Vec6d& p, double& zncc)
{
    const int r = o.subsetRadius, n = (int)s.f.size();
    const cv::Mat& coef = im.currentCoef;
    std::vector<double> g(n);
    for (int iteration = 0; iteration < o.maxIterations; iteration++)
    {
        const cv::Matx33d M = warpMatrix(p);
        for (int sx = -1; sx <= 1; sx += 2)   // the warp is affine: its corners bound the subset
            for (int sy = -1; sy <= 1; sy += 2)
            {
                const double x = c.x + M(0, 0) * sx * r + M(0, 1) * sy * r + M(0, 2);
                const double y = c.y + M(1, 0) * sx * r + M(1, 1) * sy * r + M(1, 2);
                if (!(x >= 1 && x < coef.cols - 2 && y >= 1 && y < coef.rows - 2))
                    return false;
            }
        double mean = 0;
        for (int dy = -r, i = 0; dy <= r; dy++)
            for (int dx = -r; dx <= r; dx++, i++)
            {
                g[i] = bsplineValue(coef, c.x + M(0, 0) * dx + M(0, 1) * dy + M(0, 2),
                                    c.y + M(1, 0) * dx + M(1, 1) * dy + M(1, 2));
                mean += g[i];
            }
        mean /= n;
        double sum2 = 0, cross = 0;
        for (int i = 0; i < n; i++)
        {
            g[i] -= mean;
            sum2 += g[i] * g[i];
            cross += s.f[i] * g[i];
        }
        const double norm = std::sqrt(sum2);
        if (norm < 1e-3 * std::sqrt((double)n))
            return false;
        zncc = cross / (s.norm * norm);
        const double ratio = s.norm / norm;
        cv::Vec6d b = cv::Vec6d::all(0);
        for (int i = 0; i < n; i++)
            b += s.J[i] * (s.f[i] - ratio * g[i]);
        const cv::Vec6d dp = -(s.Hinv * b);
        const cv::Matx33d next = M * warpMatrix(dp).inv();
        p = cv::Vec6d(next(0, 2), next(0, 0) - 1, next(0, 1), next(1, 2), next(1, 0), next(1, 1) - 1);
        const double change = std::sqrt(dp[0] * dp[0] + dp[3] * dp[3] +
                                        r * r * (dp[1] * dp[1] + dp[2] * dp[2] + dp[4] * dp[4] + dp[5] * dp[5]));
        if (!isFinite(p))
            return false;
        if (change < o.convergence)
            return true;
    }
    return false;
}

/** The region of subset centres whose subset, search window and B-spline reads fit both images
    (2 px for the interpolant's support and the sub-pixel part of the displacement). */
inline cv::Rect defaultRoi(cv::Size reference, cv::Size current, cv::Point guess, const DicOptions& o)
{
    const int r = o.subsetRadius, reach = r + o.searchMargin + 2;
    const int x0 = std::max(r + 1, reach - guess.x), y0 = std::max(r + 1, reach - guess.y);
    const int x1 = std::min(reference.width - 2 - r, current.width - 1 - reach - guess.x);
    const int y1 = std::min(reference.height - 2 - r, current.height - 1 - reach - guess.y);
    return cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
}

} // namespace detail

/** The displacement field from `reference` to `current` (single channel, 8-bit, 16-bit or float) on
    a grid of subset centres every o.step px inside `roi`, centred in it (an empty roi: every centre
    whose subset and search fit both images). Each subset first gets the integer displacement of
    its ZNCC peak (cv::matchTemplate, TM_CCOEFF_NORMED) within +-o.searchMargin px of `guess`, then
    the sub-pixel one of the first-order IC-GN matcher, which reads the current image at exact real
    positions through its bicubic B-spline interpolant with exact double weights (the standard DIC
    choice: it does not bias sub-pixel displacements the way a quantised interpolator does).
    Subsets that fall outside an image, do not converge or correlate below 0.9 get NaN. */
inline DicField measureDisplacements(const cv::Mat& reference, const cv::Mat& current, cv::Point2d guess,
                                     const DicOptions& o, cv::Rect roi = cv::Rect())
{
    CV_Assert(reference.channels() == 1 && current.channels() == 1 && !reference.empty() && !current.empty());
    CV_Assert(o.subsetRadius >= 1 && o.step >= 1 && o.searchMargin >= 0 && o.maxIterations >= 1);
    const cv::Point g(cvRound(guess.x), cvRound(guess.y));
    if (roi.empty())
        roi = detail::defaultRoi(reference.size(), current.size(), g, o);
    if (roi.width <= 0 || roi.height <= 0)
        CV_Error(cv::Error::StsBadSize, "dic: the images are too small for the subsets and the search");
    detail::ImagePair im;
    reference.convertTo(im.reference32, CV_32F);
    current.convertTo(im.current32, CV_32F);
    reference.convertTo(im.reference64, CV_64F);
    im.referenceCoef = detail::bsplineCoefficients(reference);
    im.currentCoef = detail::bsplineCoefficients(current);

    const int cols = (roi.width - 1) / o.step + 1, rows = (roi.height - 1) / o.step + 1;
    const cv::Point first(roi.x + (roi.width - 1) % o.step / 2, roi.y + (roi.height - 1) % o.step / 2);
    DicField field;
    field.positions.create(rows, cols, CV_64FC2);
    field.displacements.create(rows, cols, CV_64FC2);
    field.zncc.create(rows, cols, CV_64FC1);
    const int r = o.subsetRadius;
    const cv::Rect inside(1 + r, 1 + r, reference.cols - 2 - 2 * r, reference.rows - 2 - 2 * r);
    cv::parallel_for_(cv::Range(0, rows), [&](const cv::Range& range) {
        detail::ReferenceSubset subset;
        for (int j = range.start; j < range.end; j++)
            for (int i = 0; i < cols; i++)
            {
                const cv::Point c = first + cv::Point(i * o.step, j * o.step);
                field.positions.at<cv::Vec2d>(j, i) = cv::Vec2d(c.x, c.y);
                field.displacements.at<cv::Vec2d>(j, i) = cv::Vec2d(detail::kNaN, detail::kNaN);
                field.zncc.at<double>(j, i) = detail::kNaN;
                cv::Point d;
                if (!inside.contains(c) || !detail::prepareReferenceSubset(im, c, r, subset) ||
                    !detail::integerDisplacement(im, c, g, r, o.searchMargin, d))
                    continue;
                cv::Vec6d p(d.x, 0, 0, d.y, 0, 0);
                double zncc = detail::kNaN;
                const bool converged = detail::refineSubset(im, subset, c, o, p, zncc);
                field.zncc.at<double>(j, i) = zncc;
                if (converged && zncc >= detail::kMinZncc)
                    field.displacements.at<cv::Vec2d>(j, i) = cv::Vec2d(p[0], p[3]);
            }
    });
    return field;
}

/** The small strain of a displacement field, in microstrain: at every grid point, least-squares
    planes u = a + b x + c y and v = d + e x + f y over its (2m+1)^2 grid neighbours (m =
    strainRadius; a window (2m) * step px across on a regular grid), at their actual positions, so
    that scattered positions (subset centres moved by a point correction) are handled exactly;
    exx = b, eyy = f, exy = (c + e) / 2. Neighbours with a NaN position or displacement are skipped;
    the strain is NaN where fewer than 6 remain or they lie on a line. */
inline StrainField computeStrain(const cv::Mat& positions, const cv::Mat& displacements, int strainRadius)
{
    CV_Assert(positions.type() == CV_64FC2 && displacements.type() == CV_64FC2);
    CV_Assert(positions.size() == displacements.size() && strainRadius >= 1);
    StrainField s;
    s.exx.create(positions.size(), CV_64FC1);
    s.eyy.create(positions.size(), CV_64FC1);
    s.exy.create(positions.size(), CV_64FC1);
    const int m = strainRadius;
    std::vector<cv::Vec4d> pts;   // x, y, u, v
    for (int j = 0; j < positions.rows; j++)
        for (int i = 0; i < positions.cols; i++)
        {
            pts.clear();
            cv::Vec4d mean = cv::Vec4d::all(0);
            for (int jj = std::max(0, j - m); jj <= std::min(positions.rows - 1, j + m); jj++)
                for (int ii = std::max(0, i - m); ii <= std::min(positions.cols - 1, i + m); ii++)
                {
                    const cv::Vec2d x = positions.at<cv::Vec2d>(jj, ii), u = displacements.at<cv::Vec2d>(jj, ii);
                    const cv::Vec4d q(x[0], x[1], u[0], u[1]);
                    if (detail::isFinite(q))
                    {
                        pts.push_back(q);
                        mean += q;
                    }
                }
            s.exx.at<double>(j, i) = s.eyy.at<double>(j, i) = s.exy.at<double>(j, i) = detail::kNaN;
            if (pts.size() < 6)
                continue;
            mean *= 1.0 / (double)pts.size();
            // Centred sums: the slopes of a plane need only the 2x2 system of x and y.
            double sxx = 0, sxy = 0, syy = 0, sxu = 0, syu = 0, sxv = 0, syv = 0;
            for (const cv::Vec4d& q : pts)
            {
                const cv::Vec4d d = q - mean;
                sxx += d[0] * d[0]; sxy += d[0] * d[1]; syy += d[1] * d[1];
                sxu += d[0] * d[2]; syu += d[1] * d[2]; sxv += d[0] * d[3]; syv += d[1] * d[3];
            }
            const double det = sxx * syy - sxy * sxy;
            if (!(det > 1e-9 * sxx * syy))
                continue;
            const double b = (syy * sxu - sxy * syu) / det, c = (sxx * syu - sxy * sxu) / det;
            const double e = (syy * sxv - sxy * syv) / det, f = (sxx * syv - sxy * sxv) / det;
            s.exx.at<double>(j, i) = 1e6 * b;
            s.eyy.at<double>(j, i) = 1e6 * f;
            s.exy.at<double>(j, i) = 1e6 * (c + e) / 2;
        }
    return s;
}

/** Point-level correction of a field measured on distorted images: each subset centre p and its
    displaced position p + d go through `correct` (distorted px -> corrected points, e.g. a
    GenericDistortion's undistortPoints), and the corrected displacement sits at the corrected
    centre. No image is resampled. Subsets without a displacement stay NaN. */
inline DicField correctField(const DicField& raw,
                             const std::function<std::vector<cv::Point2d>(const std::vector<cv::Point2d>&)>& correct)
{
    std::vector<cv::Point2d> from, to;
    std::vector<int> index;
    for (int k = 0; k < (int)raw.positions.total(); k++)
    {
        const cv::Vec2d p = raw.positions.at<cv::Vec2d>(k), d = raw.displacements.at<cv::Vec2d>(k);
        if (!detail::isFinite(cv::Vec4d(p[0], p[1], d[0], d[1])))
            continue;
        from.push_back(cv::Point2d(p[0], p[1]));
        to.push_back(cv::Point2d(p[0] + d[0], p[1] + d[1]));
        index.push_back(k);
    }
    DicField f;
    f.positions.create(raw.positions.size(), CV_64FC2);
    f.positions.setTo(cv::Scalar::all(detail::kNaN));
    f.displacements = f.positions.clone();
    f.zncc = raw.zncc.clone();
    if (index.empty())
        return f;
    const std::vector<cv::Point2d> a = correct(from), b = correct(to);
    CV_Assert(a.size() == from.size() && b.size() == to.size());
    for (size_t i = 0; i < index.size(); i++)
    {
        f.positions.at<cv::Vec2d>(index[i]) = cv::Vec2d(a[i].x, a[i].y);
        f.displacements.at<cv::Vec2d>(index[i]) = cv::Vec2d(b[i].x - a[i].x, b[i].y - a[i].y);
    }
    return f;
}

/** Sets NaN at the subsets of a field measured on images resampled through `map` (CV_32FC2, output
    pixel -> source pixel) whose window, in either image, holds an output pixel with no source in
    the source image of `sourceSize`: the resampler can only extend the border there, and DIC would
    correlate that extension. */
inline void dropUnmappedSubsets(DicField& f, const cv::Mat& map, cv::Size sourceSize, int subsetRadius)
{
    CV_Assert(map.type() == CV_32FC2);
    cv::Mat inside(map.size(), CV_8U);
    for (int y = 0; y < map.rows; y++)
        for (int x = 0; x < map.cols; x++)
        {
            const cv::Vec2f m = map.at<cv::Vec2f>(y, x);
            inside.at<uchar>(y, x) = m[0] >= 0 && m[1] >= 0 && m[0] <= sourceSize.width - 1 && m[1] <= sourceSize.height - 1;
        }
    const int side = 2 * subsetRadius + 5;   // the subset and the B-spline's reach
    cv::erode(inside, inside, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(side, side)));
    auto valid = [&](double x, double y) {
        const int ix = cvRound(x), iy = cvRound(y);
        return ix >= 0 && iy >= 0 && ix < inside.cols && iy < inside.rows && inside.at<uchar>(iy, ix) != 0;
    };
    for (int k = 0; k < (int)f.positions.total(); k++)
    {
        const cv::Vec2d p = f.positions.at<cv::Vec2d>(k), d = f.displacements.at<cv::Vec2d>(k);
        if (!valid(p[0], p[1]) || !detail::isFinite(cv::Vec4d(p[0], p[1], d[0], d[1])) || !valid(p[0] + d[0], p[1] + d[1]))
            f.displacements.at<cv::Vec2d>(k) = cv::Vec2d(detail::kNaN, detail::kNaN);
    }
}

/** Image-level correction: the displacement field between `reference` and `current` after both are
    resampled through `map` (CV_32FC2, output pixel -> source pixel) with remapBSpline when
    `interpolation` is INTER_CUBIC_BSPLINE, else with cv::remap and that interpolation, borders
    reflected; the subsets that see outside the source images are dropped (dropUnmappedSubsets). */
inline DicField measureThroughMap(const cv::Mat& reference, const cv::Mat& current, const cv::Mat& map,
                                  int interpolation, cv::Point2d guess, const DicOptions& o)
{
    cv::Mat resampled[2];
    const cv::Mat* sources[2] = { &reference, &current };
    for (int k = 0; k < 2; k++)
    {
        if (interpolation == cv::microdistort::INTER_CUBIC_BSPLINE)
            cv::microdistort::remapBSpline(*sources[k], resampled[k], map, cv::noArray(), cv::BORDER_REFLECT_101);
        else
            cv::remap(*sources[k], resampled[k], map, cv::noArray(), interpolation, cv::BORDER_REFLECT_101);
    }
    DicField f = measureDisplacements(resampled[0], resampled[1], guess, o);
    dropUnmappedSubsets(f, map, reference.size(), o.subsetRadius);
    return f;
}

//! RMS of each strain component about zero over the grid points where all three are defined.
inline StrainSummary summarizeStrain(const StrainField& s)
{
    double sxx = 0, syy = 0, sxy = 0;
    int valid = 0;
    for (int j = 0; j < s.exx.rows; j++)
        for (int i = 0; i < s.exx.cols; i++)
        {
            const double a = s.exx.at<double>(j, i), b = s.eyy.at<double>(j, i), c = s.exy.at<double>(j, i);
            if (std::isnan(a) || std::isnan(b) || std::isnan(c))
                continue;
            sxx += a * a;
            syy += b * b;
            sxy += c * c;
            valid++;
        }
    StrainSummary r;
    const double k = valid > 0 ? 1.0 / valid : detail::kNaN;
    r.rmsExx = std::sqrt(sxx * k);
    r.rmsEyy = std::sqrt(syy * k);
    r.rmsExy = std::sqrt(sxy * k);
    r.worst = std::max(r.rmsExx, std::max(r.rmsEyy, r.rmsExy));
    r.valid = valid;
    return r;
}

} // namespace dic

#endif // MICRODISTORT_SAMPLES_DIC_MEASUREMENT_HPP
