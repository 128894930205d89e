// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "renderer.hpp"

#include "opencv2/calib3d.hpp"
#include "opencv2/core/utility.hpp"
#include "opencv2/features2d.hpp"
#include "opencv2/imgproc.hpp"
#include "opencv2/microdistort/detection.hpp"

#include <algorithm>
#include <cmath>

namespace opencv_test {

namespace {


/** The pattern on the target plane (target units, centred on the origin): whether a point is
    dark, and a lower bound of its distance to the nearest edge. */
struct TargetPattern
{
    RenderPattern kind;
    cv::Size cells;    // chessboard: squares; dot grid: dots
    double pitch;      // target units
    double radius;     // dot radius, target units

    bool isDark(cv::Point2d a, double& edgeDistance) const
    {
        if (kind == RENDER_CHESSBOARD)
        {
            const double hx = 0.5 * cells.width * pitch, hy = 0.5 * cells.height * pitch;
            const double ox = std::abs(a.x) - hx, oy = std::abs(a.y) - hy;
            if (ox >= 0 || oy >= 0)
            {
                edgeDistance = std::hypot(std::max(ox, 0.0), std::max(oy, 0.0));
                return false;   // white surround
            }
            const double u = a.x + hx, v = a.y + hy;
            const int ix = cvFloor(u / pitch), iy = cvFloor(v / pitch);
            edgeDistance = std::min(std::min(u - ix * pitch, (ix + 1) * pitch - u),
                                    std::min(v - iy * pitch, (iy + 1) * pitch - v));
            return ((ix + iy) & 1) == 0;
        }
        const double cx = 0.5 * (cells.width - 1), cy = 0.5 * (cells.height - 1);
        const int ix = std::min(std::max(cvRound(a.x / pitch + cx), 0), cells.width - 1);
        const int iy = std::min(std::max(cvRound(a.y / pitch + cy), 0), cells.height - 1);
        const double r = std::hypot(a.x - (ix - cx) * pitch, a.y - (iy - cy) * pitch);
        edgeDistance = std::abs(r - radius);
        return r < radius;
    }
};

} // namespace

RenderedTarget renderTarget(const DistortionTruth& truth, cv::Size sz, RenderPattern pattern, double pitchPx,
                            const RenderOptions& o, cv::RNG& rng)
{
    CV_CheckGT(pitchPx, 4.0, "pitch must exceed 4 px");
    CV_CheckGE(o.supersampling, 1, "supersampling must be at least 1");
    CV_Check(pattern, pattern == RENDER_CHESSBOARD || pattern == RENDER_DOT_GRID, "unknown pattern");

    // Pattern extent: inside the image with one pitch + margin of quiet zone on each side.
    const double usable[2] = { sz.width - 2 * (pitchPx + o.marginPx), sz.height - 2 * (pitchPx + o.marginPx) };
    TargetPattern tp;
    tp.kind = pattern;
    tp.pitch = kTargetPitch;
    tp.radius = 0.5 * o.dotDiameter * kTargetPitch;
    RenderedTarget t;
    t.pattern = pattern;
    t.pitchPx = pitchPx;
    if (pattern == RENDER_CHESSBOARD)
    {
        tp.cells = cv::Size(cvFloor(usable[0] / pitchPx), cvFloor(usable[1] / pitchPx));
        t.patternSize = cv::Size(tp.cells.width - 1, tp.cells.height - 1);
    }
    else
    {
        CV_Check(o.dotDiameter, o.dotDiameter > 0 && o.dotDiameter < 1, "dot diameter must be a fraction of the pitch");
        tp.cells = cv::Size(cvFloor(usable[0] / pitchPx - o.dotDiameter) + 1, cvFloor(usable[1] / pitchPx - o.dotDiameter) + 1);
        t.patternSize = tp.cells;
    }
    CV_CheckGE(std::min(t.patternSize.width, t.patternSize.height), 3, "image too small for the pitch");

    // H = T(centre + phase) * P * R * S, as makeGridView(); the phase stays within the quiet zone.
    const double scale = pitchPx / kTargetPitch;
    const double cr = std::cos(o.rotationRad), sr = std::sin(o.rotationRad);
    const cv::Point2d centre(0.5 * (sz.width - 1), 0.5 * (sz.height - 1));
    const cv::Point2d shift = centre + cv::Point2d(rng.uniform(-0.25, 0.25), rng.uniform(-0.25, 0.25)) * pitchPx;
    const cv::Matx33d T(1, 0, shift.x, 0, 1, shift.y, 0, 0, 1);
    const cv::Matx33d P(1, 0, 0, 0, 1, 0, 0.8 * o.perspective, -0.6 * o.perspective, 1);
    const cv::Matx33d RS(scale * cr, -scale * sr, 0, scale * sr, scale * cr, 0, 0, 0, 1);
    t.homography = T * P * RS;
    t.homography *= 1.0 / t.homography(2, 2);
    const cv::Matx33d Hinv = t.homography.inv();

    // Nodes: inner corners or dot centres, row-major.
    const double ox = pattern == RENDER_CHESSBOARD ? 0.5 * t.patternSize.width - 0.5 : 0.5 * (t.patternSize.width - 1);
    const double oy = pattern == RENDER_CHESSBOARD ? 0.5 * t.patternSize.height - 0.5 : 0.5 * (t.patternSize.height - 1);
    for (int j = 0; j < t.patternSize.height; j++)
        for (int i = 0; i < t.patternSize.width; i++)
        {
            const cv::Point2d a((i - ox) * kTargetPitch, (j - oy) * kTargetPitch);
            t.objectPoints.push_back(a);
            t.trueImagePoints.push_back(truth.distort(applyHomography(t.homography, a)));
        }

    // Reflectance, area-integrated per pixel (pixel (x, y) covers [x - 0.5, x + 0.5] x [y - 0.5, y + 0.5]).
    const InverseLattice inverse(truth, sz, 4.0);
    // A pixel's footprint on the target is within 1 px / scale of its centre (half-diagonal 0.71 px,
    // local scale changes of the truths and the perspective are below 2 %).
    const double footprint = 1.0 / scale;
    const int ss = o.supersampling;
    cv::Mat reflectance(sz, CV_32F);
    cv::parallel_for_(cv::Range(0, sz.height), [&](const cv::Range& range) {
        for (int y = range.start; y < range.end; y++)
        {
            float* row = reflectance.ptr<float>(y);
            for (int x = 0; x < sz.width; x++)
            {
                double edge = 0;
                const bool dark = tp.isDark(applyHomography(Hinv, inverse(cv::Point2d(x, y))), edge);
                double coverage = dark ? 1.0 : 0.0;
                if (edge <= footprint)
                {
                    int n = 0;
                    for (int sy = 0; sy < ss; sy++)
                        for (int sx = 0; sx < ss; sx++)
                        {
                            const cv::Point2d d(x + (sx + 0.5) / ss - 0.5, y + (sy + 0.5) / ss - 0.5);
                            n += tp.isDark(applyHomography(Hinv, inverse(d)), edge) ? 1 : 0;
                        }
                    coverage = (double)n / (ss * ss);
                }
                row[x] = (float)(o.brightReflectance + (o.darkReflectance - o.brightReflectance) * coverage);
            }
        }
    });

    // Optics (PSF, vignetting), then the sensor: Poisson photon noise (Gaussian approximation,
    // thousands of electrons), read noise, 8-bit quantisation.
    cv::Mat blurred;
    cv::GaussianBlur(reflectance, blurred, cv::Size(0, 0), o.psfSigmaPx, o.psfSigmaPx, cv::BORDER_REFLECT);
    const double rCorner2 = centre.dot(centre);
    const double dnPerElectron = 255.0 / o.fullWellElectrons;
    t.image.create(sz, CV_8U);
    for (int y = 0; y < sz.height; y++)
    {
        const float* src = blurred.ptr<float>(y);
        uchar* dst = t.image.ptr<uchar>(y);
        for (int x = 0; x < sz.width; x++)
        {
            const cv::Point2d r = cv::Point2d(x, y) - centre;
            const double electrons = o.fullWellElectrons * src[x] * (1 - o.vignetting * r.dot(r) / rCorner2);
            const double noisy = electrons + rng.gaussian(std::sqrt(std::max(electrons, 0.0))) + rng.gaussian(o.readNoiseElectrons);
            dst[x] = cv::saturate_cast<uchar>(noisy * dnPerElectron);
        }
    }
    return t;
}

DetectedNodes detectNodes(const RenderedTarget& t, const RenderOptions& o, bool refineDots)
{
    CV_Assert(!t.image.empty());
    DetectedNodes out;
    std::vector<cv::Point2f> found;
    bool ok = false;
    const double radiusPx = 0.5 * o.dotDiameter * t.pitchPx;
    if (t.pattern == RENDER_CHESSBOARD)
    {
        ok = cv::findChessboardCornersSB(t.image, t.patternSize, found, cv::CALIB_CB_EXHAUSTIVE | cv::CALIB_CB_ACCURACY);
    }
    else
    {
        // Dots of known size; thresholds between the darkest background (vignetted) and the dots.
        cv::SimpleBlobDetector::Params bp;
        bp.blobColor = 0;
        bp.filterByColor = true;
        bp.filterByArea = true;
        bp.minArea = (float)(0.3 * CV_PI * radiusPx * radiusPx);
        bp.maxArea = (float)(3.0 * CV_PI * radiusPx * radiusPx);
        bp.filterByCircularity = true;
        bp.minCircularity = 0.7f;
        bp.filterByInertia = true;
        bp.minInertiaRatio = 0.6f;
        bp.filterByConvexity = true;
        bp.minConvexity = 0.9f;
        bp.minThreshold = 50;
        bp.maxThreshold = 150;
        bp.thresholdStep = 10;
        bp.minDistBetweenBlobs = (float)(0.5 * t.pitchPx);
        const cv::Ptr<cv::FeatureDetector> blobs = cv::SimpleBlobDetector::create(bp);
        ok = cv::findCirclesGrid(t.image, t.patternSize, found, cv::CALIB_CB_SYMMETRIC_GRID, blobs);
        if (!ok)
            ok = cv::findCirclesGrid(t.image, t.patternSize, found, cv::CALIB_CB_SYMMETRIC_GRID | cv::CALIB_CB_CLUSTERING, blobs);
    }
    if (!ok || found.size() != t.trueImagePoints.size())
        return out;
    // Double from here on: float resolution at 2000 px is 1e-4 px.
    std::vector<cv::Point2d> nodes(found.begin(), found.end());
    if (t.pattern == RENDER_DOT_GRID && refineDots &&
        cv::microdistort::refineDotCenters(t.image, nodes, radiusPx) != (int)nodes.size())
        return out;

    // Match each detection to the nearest true node; the detector may enumerate from any corner.
    const double maxDist = t.pitchPx / 3;
    std::vector<int> match(t.trueImagePoints.size(), -1);
    for (int k = 0; k < (int)nodes.size(); k++)
    {
        int best = -1;
        double bestDist = maxDist;
        for (int i = 0; i < (int)t.trueImagePoints.size(); i++)
        {
            const double dd = cv::norm(nodes[k] - t.trueImagePoints[i]);
            if (dd < bestDist)
            {
                bestDist = dd;
                best = i;
            }
        }
        if (best < 0 || match[best] >= 0)
            return out;
        match[best] = k;
    }
    double ss = 0;
    for (size_t i = 0; i < match.size(); i++)
    {
        const cv::Point2d a = t.objectPoints[i], d = nodes[match[i]];
        out.objectPoints.push_back(cv::Point3f((float)a.x, (float)a.y, 0.f));
        out.objectPoints2d.push_back(a);
        out.imagePoints.push_back(d);
        out.trueImagePoints.push_back(t.trueImagePoints[i]);
        const double e = cv::norm(d - t.trueImagePoints[i]);
        ss += e * e;
        out.detectionMax = std::max(out.detectionMax, e);
    }
    out.detectionRms = std::sqrt(ss / match.size());
    out.found = true;
    return out;
}

} // namespace opencv_test
