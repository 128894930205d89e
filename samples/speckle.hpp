// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// A random speckle plate for digital image correlation (DIC), made of Gaussian blobs on the plane,
// and its rendering through any map from image pixels to plane points. The plate's value at a real
// point is an analytic sum, so a rigid translation and a Gaussian point-spread function are exact:
// a synthetic image pair holds no resampling error of its own, and any strain DIC reports on a
// rigidly translated plate comes from the imaging model under test.

#ifndef MICRODISTORT_SAMPLES_SPECKLE_HPP
#define MICRODISTORT_SAMPLES_SPECKLE_HPP

#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace dic {

//! Speckle radius of a standard DIC pattern, px: speckles 5 px across at half maximum.
const double kDefaultSpeckleRadiusPx = 3.0;

/** Random Gaussian blobs on the plane. Blob k adds amplitudes[k] * exp(-|q - centres[k]|^2 / radius^2)
    at the plane point q: `radius` is the 1/e radius, and a blob's full width at half maximum is
    1.67 radius. The value at any real point is exact, so a translated plate is exact too (no
    resampling); so is its blur by a Gaussian point-spread function of standard deviation s: a
    blob's variance radius^2 / 2 grows by s^2 and its amplitude shrinks by the same ratio, which
    keeps its integral. The blobs are bucketed on a square grid so that a point visits only the
    blobs near it. */
struct SpecklePattern
{
    std::vector<cv::Point2d> centres;  //!< plane px
    std::vector<double> amplitudes;    //!< 0.5 .. 1, so that overlapping blobs vary the contrast
    double radius = kDefaultSpeckleRadiusPx;   //!< 1/e radius of every blob, px
    cv::Point2d origin;                //!< plane point of the outer corner of bucket (0, 0)
    double cellSize = 0;               //!< side of a bucket, px
    cv::Size cells;                    //!< buckets across and down
    /** Blobs of bucket b = j * cells.width + i: cellBlobs[cellStart[b] .. cellStart[b + 1]). */
    std::vector<int> cellStart;
    std::vector<int> cellBlobs;        //!< blob indices, bucket after bucket
    double greyBackground = 30;        //!< grey level of the bare plate
    double greyPerUnit = 0;            //!< grey levels per unit of the blob sum
};

/** The blob sum of `p` at the plane point `q`, blurred by a Gaussian point-spread function of
    standard deviation psfSigmaPx (0: none). Blobs farther than 4 blurred radii add less than
    exp(-16) of their amplitude and are skipped. */
inline double speckleSum(const SpecklePattern& p, cv::Point2d q, double psfSigmaPx = 0)
{
    const double r2 = p.radius * p.radius + 2 * psfSigmaPx * psfSigmaPx;   // blurred radius^2
    const double gain = p.radius * p.radius / r2;                           // keeps the integral
    const double cutoff2 = 16 * r2, cutoff = std::sqrt(cutoff2);
    const double cx = (q.x - p.origin.x) / p.cellSize, cy = (q.y - p.origin.y) / p.cellSize;
    const double reach = cutoff / p.cellSize;
    if (!(cx + reach >= 0 && cx - reach < p.cells.width && cy + reach >= 0 && cy - reach < p.cells.height))
        return 0;   // off the plate, or a NaN point: the bare plate
    const int i0 = (int)std::max(0.0, std::floor(cx - reach));
    const int i1 = (int)std::min(p.cells.width - 1.0, std::floor(cx + reach));
    const int j0 = (int)std::max(0.0, std::floor(cy - reach));
    const int j1 = (int)std::min(p.cells.height - 1.0, std::floor(cy + reach));
    double sum = 0;
    for (int j = j0; j <= j1; j++)
        for (int i = i0; i <= i1; i++)
        {
            const int b = j * p.cells.width + i;
            for (int k = p.cellStart[b]; k < p.cellStart[b + 1]; k++)
            {
                const int n = p.cellBlobs[k];
                const double dx = q.x - p.centres[n].x, dy = q.y - p.centres[n].y, d2 = dx * dx + dy * dy;
                if (d2 < cutoff2)
                    sum += p.amplitudes[n] * std::exp(-d2 / r2);
            }
        }
    return gain * sum;
}

/** A speckle plate covering the plane rectangle [0, extent.width] x [0, extent.height] grown on
    every side by a margin of 4 radii plus 5 % of the larger side, so that the translations and
    distortions of an image of that size still see speckles everywhere; beyond it the plate is bare.
    The 1/e discs of the blobs cover half of the plane (density ln 2 / (pi radius^2)), the usual
    choice for a DIC speckle: a two-tone pattern has its largest contrast at half coverage. The grey map
    puts the bare plate at 30 and the blob sum that 99.9 % of the plane stays under at 220, so that
    an 8-bit image almost never saturates. */
inline SpecklePattern makeSpecklePattern(cv::Size2d extent, double speckleRadiusPx, cv::RNG& rng)
{
    CV_Assert(extent.width > 0 && extent.height > 0 && speckleRadiusPx > 0);
    SpecklePattern p;
    p.radius = speckleRadiusPx;
    const double margin = 4 * speckleRadiusPx + 0.05 * std::max(extent.width, extent.height);
    const double w = extent.width + 2 * margin, h = extent.height + 2 * margin;
    p.origin = cv::Point2d(-margin, -margin);
    p.cellSize = 2 * speckleRadiusPx;    // a point visits about 5 x 5 buckets
    p.cells = cv::Size((int)std::ceil(w / p.cellSize), (int)std::ceil(h / p.cellSize));

    const int n = cvRound(std::log(2.0) / (CV_PI * speckleRadiusPx * speckleRadiusPx) * w * h);
    std::vector<int> cellOf(n);
    p.cellStart.assign((size_t)p.cells.area() + 1, 0);
    for (int k = 0; k < n; k++)
    {
        const cv::Point2d c(p.origin.x + rng.uniform(0.0, w), p.origin.y + rng.uniform(0.0, h));
        p.centres.push_back(c);
        p.amplitudes.push_back(rng.uniform(0.5, 1.0));
        const int i = std::min(p.cells.width - 1, (int)((c.x - p.origin.x) / p.cellSize));
        const int j = std::min(p.cells.height - 1, (int)((c.y - p.origin.y) / p.cellSize));
        cellOf[k] = j * p.cells.width + i;
        p.cellStart[cellOf[k] + 1]++;
    }
    for (int b = 0; b < p.cells.area(); b++)    // counting sort of the blobs into their buckets
        p.cellStart[b + 1] += p.cellStart[b];
    p.cellBlobs.resize(n);
    std::vector<int> fill(p.cellStart.begin(), p.cellStart.end() - 1);
    for (int k = 0; k < n; k++)
        p.cellBlobs[fill[cellOf[k]]++] = k;

    // The blob sum's distribution depends only on the coverage and the amplitudes, not on the
    // radius; its 99.9 % quantile, from points of the plate away from its bare margin.
    std::vector<double> samples(20000);
    for (double& s : samples)
        s = speckleSum(p, cv::Point2d(rng.uniform(0.0, extent.width), rng.uniform(0.0, extent.height)));
    std::nth_element(samples.begin(), samples.begin() + 19980, samples.end());
    p.greyPerUnit = (220.0 - p.greyBackground) / std::max(samples[19980], 1e-9);
    return p;
}

//! makeSpecklePattern with the standard speckle radius.
inline SpecklePattern makeSpecklePattern(cv::Size2d extent, cv::RNG& rng)
{
    return makeSpecklePattern(extent, kDefaultSpeckleRadiusPx, rng);
}

/** The 8-bit image of the plate `p` translated by `shift` on the plane: pixel (x, y) sees the plane
    point planeOfPixel(x, y) (CV_64FC2 or CV_32FC2, one point per pixel: this is where a distortion
    model enters), so its grey level is the blurred pattern at planeOfPixel(x, y) - shift, plus
    Gaussian noise of standard deviation noiseSigmaGrey, rounded and saturated. The pixel is a point
    sample; to model its area, add 1/12 px^2 to the PSF variance. Each row draws its noise from its
    own generator seeded from `rng`, so that the image does not depend on the number of threads. */
inline cv::Mat renderSpeckle(const SpecklePattern& p, const cv::Mat& planeOfPixel, cv::Point2d shift,
                             double psfSigmaPx, double noiseSigmaGrey, cv::RNG& rng)
{
    CV_Assert(planeOfPixel.type() == CV_64FC2 || planeOfPixel.type() == CV_32FC2);
    CV_Assert(psfSigmaPx >= 0 && noiseSigmaGrey >= 0 && p.cellSize > 0);
    cv::Mat image(planeOfPixel.size(), CV_8UC1);
    const uint64 seed = ((uint64)rng.next() << 32) | rng.next();
    const bool isDouble = planeOfPixel.depth() == CV_64F;
    cv::parallel_for_(cv::Range(0, image.rows), [&](const cv::Range& rows) {
        for (int y = rows.start; y < rows.end; y++)
        {
            cv::RNG rowRng(seed ^ (0x9E3779B97F4A7C15ULL * (uint64)(y + 1)));
            uchar* out = image.ptr<uchar>(y);
            for (int x = 0; x < image.cols; x++)
            {
                const cv::Point2d q = isDouble ? cv::Point2d(planeOfPixel.at<cv::Vec2d>(y, x))
                                               : cv::Point2d(planeOfPixel.at<cv::Vec2f>(y, x));
                double grey = p.greyBackground + p.greyPerUnit * speckleSum(p, q - shift, psfSigmaPx);
                if (noiseSigmaGrey > 0)
                    grey += rowRng.gaussian(noiseSigmaGrey);
                out[x] = cv::saturate_cast<uchar>(grey);
            }
        }
    });
    return image;
}

//! The plane map of an undistorted image: pixel (x, y) sees the plane point (x, y). CV_64FC2.
inline cv::Mat identityPlaneMap(cv::Size size)
{
    cv::Mat map(size, CV_64FC2);
    for (int y = 0; y < size.height; y++)
        for (int x = 0; x < size.width; x++)
            map.at<cv::Vec2d>(y, x) = cv::Vec2d(x, y);
    return map;
}

} // namespace dic

#endif // MICRODISTORT_SAMPLES_SPECKLE_HPP
