// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// Deterministic fitted models and baselines shared by the perf tests (perf/) and the side-by-side
// benchmark (bench/perf/). Only the public API and OpenCV: no test framework.

#ifndef OPENCV_MICRODISTORT_PERF_MODELS_HPP
#define OPENCV_MICRODISTORT_PERF_MODELS_HPP

#include "opencv2/microdistort.hpp"
#include "opencv2/calib3d.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

namespace opencv_test {
namespace perf_models {

/** Nodes of a cols x rows planar grid (default 25 x 20 = 500 nodes) spanning 90 % of the image, seen
    through a mild homography and a known lens distortion (radial + a little tangential; with
    `bumps`, also two smooth non-parametric bumps of 0.6 and 0.4 px, so that the automatic selection
    has an asymmetric field to find) with 0.05 px noise; fixed seed. */
struct SyntheticGrid
{
    std::vector<cv::Point2d> target;   //!< target units (grid pitch 1)
    std::vector<cv::Point2d> image;    //!< distorted image, px
};

inline SyntheticGrid makeSyntheticGrid(cv::Size imageSize, int cols = 25, int rows = 20, bool bumps = false)
{
    const double W = imageSize.width, H = imageSize.height;
    const double pitch = 0.9 * std::min(W / (cols - 1), H / (rows - 1));   // px per target unit
    const cv::Point2d centre(0.5 * W, 0.5 * H);
    const cv::Point2d cod(centre.x + 0.02 * W, centre.y - 0.015 * H);
    const double R = 0.5 * std::max(W, H);
    const double k1 = -4e-3, k2 = 1e-3, p1 = 2e-4, p2 = -1e-4;
    const double angle = 2.0 * CV_PI / 180.0;
    const double ca = std::cos(angle), sa = std::sin(angle);
    // Bumps: centre, amplitude (px, along (1, 1) / sqrt 2 and (1, -1) / sqrt 2), width (px).
    const cv::Point2d b1(0.3 * W, 0.35 * H), b2(0.7 * W, 0.6 * H);
    const double width = 0.12 * std::max(W, H);
    cv::RNG rng(0x6d64);

    SyntheticGrid g;
    for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c)
        {
            const double ax = c - 0.5 * (cols - 1), ay = r - 0.5 * (rows - 1);
            const double w = 1.0 + 2e-3 * ax / (cols - 1);
            const cv::Point2d u(centre.x + pitch * (ca * ax - sa * ay) / w, centre.y + pitch * (sa * ax + ca * ay) / w);
            const double x = (u.x - cod.x) / R, y = (u.y - cod.y) / R, r2 = x * x + y * y;
            const double radial = 1.0 + k1 * r2 + k2 * r2 * r2;
            const double xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
            const double yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
            cv::Point2d d(cod.x + R * xd, cod.y + R * yd);
            if (bumps)
            {
                const cv::Point2d e1 = u - b1, e2 = u - b2;
                const double g1 = 0.6 * std::exp(-(e1.dot(e1)) / (2 * width * width));
                const double g2 = 0.4 * std::exp(-(e2.dot(e2)) / (2 * width * width));
                d += cv::Point2d(g1 + g2, g1 - g2) * (1 / std::sqrt(2.0));
            }
            g.target.push_back(cv::Point2d(c, r));
            g.image.push_back(d + cv::Point2d(rng.gaussian(0.05), rng.gaussian(0.05)));
        }
    return g;
}

/** Fixed model complexity (6 control radii, 6 x 5 thin-plate lattice), so that timings do not
    move with the automatic selection. */
inline cv::microdistort::GenericDistortion::Params fixedParams()
{
    cv::microdistort::GenericDistortion::Params p;
    p.numControlRadii = 6;
    p.controlLattice = cv::Size(6, 5);
    p.asymmetricKernel = cv::microdistort::RBF_THIN_PLATE;
    p.smoothing = 1e-6;
    return p;
}

/** fixedParams() with a polynomial field of degree 6 (47 terms) in place of the lattice. */
inline cv::microdistort::GenericDistortion::Params fixedPolynomialParams()
{
    cv::microdistort::GenericDistortion::Params p = fixedParams();
    p.controlLattice = cv::Size();
    p.polynomialDegree = 6;
    return p;
}

/** The fitted model for `size` (fixedParams(), or with `polynomialField` fixedPolynomialParams()),
    fitted once per size (outside every timed loop). */
inline cv::Ptr<cv::microdistort::GenericDistortion> fittedModel(cv::Size size, bool polynomialField = false)
{
    static std::map<std::pair<std::pair<int, int>, bool>, cv::Ptr<cv::microdistort::GenericDistortion> > cache;
    cv::Ptr<cv::microdistort::GenericDistortion>& model = cache[std::make_pair(std::make_pair(size.width, size.height),
                                                                               polynomialField)];
    if (!model)
    {
        const SyntheticGrid g = makeSyntheticGrid(size);
        model = cv::microdistort::GenericDistortion::create(polynomialField ? fixedPolynomialParams() : fixedParams());
        model->fit(g.target, g.image, size);
    }
    return model;
}

/** calib3d baseline: camera matrix (f = max(W, H), centred) and a 5-coefficient distortion. */
inline void opencvCamera(cv::Size size, cv::Mat& K, cv::Mat& dist)
{
    const double f = std::max(size.width, size.height);
    K = (cv::Mat_<double>(3, 3) << f, 0, 0.5 * size.width, 0, f, 0.5 * size.height, 0, 0, 1);
    dist = (cv::Mat_<double>(1, 5) << -0.016, 0.016, 2e-4, -1e-4, 0.0);
}

/** Outputs allocated with their final type, so the timed call does not allocate. */
/** Declares the maps as outputs; ts rejects an empty declared output, and map2 does not exist
    for CV_32FC2. A template because ts' and the standalone shim's declare helpers differ in name. */
template <class DeclareHelper>
void declareMaps(DeclareHelper& d, cv::Mat& map1, cv::Mat& map2)
{
    if (map2.empty())
        d.out(map1);
    else
        d.out(map1, map2);
}

inline void allocateMaps(cv::Size size, int m1type, cv::Mat& map1, cv::Mat& map2)
{
    map1.create(size, m1type);
    if (m1type == CV_16SC2)
        map2.create(size, CV_16UC1);
    else if (m1type == CV_32FC1)
        map2.create(size, CV_32FC1);
    else
        map2.release();
}

/** n distorted points spread uniformly over the image (fixed seed), CV_64FC2 1 x n. */
inline cv::Mat randomImagePoints(cv::Size size, int n)
{
    cv::Mat pts(1, n, CV_64FC2);
    cv::RNG rng(0x70747321);
    rng.fill(pts, cv::RNG::UNIFORM, cv::Scalar(0, 0), cv::Scalar(size.width - 1, size.height - 1));
    return pts;
}

/** OpenCV's forward input for the ideal pixels pts (1 x n CV_64FC2): the rays K^-1 (u, 1), CV_64FC3,
    for cv::projectPoints with zero rotation and translation. */
inline cv::Mat normalisedRays(const cv::Mat& pts, const cv::Mat& K)
{
    cv::Mat rays(1, (int)pts.total(), CV_64FC3);
    for (int i = 0; i < (int)pts.total(); i++)
    {
        const cv::Point2d u = pts.at<cv::Point2d>(i);
        rays.at<cv::Point3d>(i) = cv::Point3d((u.x - K.at<double>(0, 2)) / K.at<double>(0, 0),
                                              (u.y - K.at<double>(1, 2)) / K.at<double>(1, 1), 1.0);
    }
    return rays;
}

}} // namespace opencv_test::perf_models

#endif
