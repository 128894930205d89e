// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#ifndef OPENCV_MICRODISTORT_TEST_SUPPORT_RENDERER_HPP
#define OPENCV_MICRODISTORT_TEST_SUPPORT_RENDERER_HPP

// Rendered calibration images seen through a known distortion (so that detection error is part of the accuracy measured): a chessboard or a
// dot grid on a planar target, imaged by a homography and a DistortionTruth, area-sampled, blurred
// by a Gaussian PSF, darkened by vignetting, with photon (Poisson) and read noise, quantised to 8
// bits. Then detected (OpenCV's detectors, the dot centres refined by the module), so that detection
// error becomes part of an accuracy measurement. Used by the accuracy benchmark and tests; gtest-free.

#include "opencv2/core.hpp"
#include "truths.hpp"

#include <vector>

namespace opencv_test {

//! Calibration pattern printed on the target.
enum RenderPattern
{
    RENDER_CHESSBOARD = 0,  //!< black/white squares; nodes = inner corners (cv::findChessboardCornersSB)
    RENDER_DOT_GRID = 1     //!< dark dots on white; nodes = dot centres (cv::findCirclesGrid, symmetric, then
                            //!< cv::microdistort::refineDotCenters)
};

/** @brief Image formation of renderTarget(). */
struct RenderOptions
{
    int supersampling = 6;             //!< samples per axis (squared per pixel) for pixels crossed by an edge
    double psfSigmaPx = 1.0;           //!< Gaussian point-spread function, px
    double vignetting = 0.3;           //!< relative irradiance loss at the image corners (1 - v (r / r_corner)^2)
    double darkReflectance = 0.1;      //!< black squares / dots
    double brightReflectance = 0.9;    //!< white squares / background
    double fullWellElectrons = 10000;  //!< electrons at reflectance 1 in the image centre; 255 grey levels
    double readNoiseElectrons = 3;     //!< Gaussian read noise, electrons RMS
    double dotDiameter = 0.5;          //!< dot diameter as a fraction of the pitch
    double rotationRad = 0.01;         //!< in-plane rotation of the target
    double perspective = 2e-6;         //!< perspective row magnitude, 1/px (as makeGridView())
    double marginPx = 24;              //!< quiet zone beyond one pitch between the pattern and the image border, px
};

/** @brief A rendered target and its ground truth. */
struct RenderedTarget
{
    cv::Mat image;                            //!< CV_8UC1
    RenderPattern pattern;                    //!< what was rendered
    cv::Size patternSize;                     //!< nodes per row and column: inner corners or dots
    std::vector<cv::Point2d> objectPoints;    //!< nodes in target units, row-major over patternSize
    std::vector<cv::Point2d> trueImagePoints; //!< exact distorted image positions of the nodes, px
    cv::Matx33d homography;                   //!< target units -> ideal image px
    double pitchPx;                           //!< node pitch in the ideal image (at the centre), px
};

/** @brief Renders @p pattern with pitch @p pitchPx (px, in the ideal image) through @p truth.

The pattern is as large as fits inside the image with one pitch + RenderOptions::marginPx of quiet
zone, centred with a random sub-pitch offset. Each pixel integrates the pattern over its area
(exactly for pixels away from edges, by supersampling otherwise); the ideal position of every
sample comes from the exact inverse of the truth on a 4 px lattice, interpolated bicubically
(interpolation error below 2e-7 px for the truths of test_truths.hpp at 2448x2048).
*/
RenderedTarget renderTarget(const DistortionTruth& truth, cv::Size imageSize, RenderPattern pattern, double pitchPx,
                            const RenderOptions& options, cv::RNG& rng);

/** @brief Nodes found in a rendered image, matched to the truth. */
struct DetectedNodes
{
    bool found = false;                       //!< the detector found the whole pattern
    std::vector<cv::Point3f> objectPoints;    //!< target units, z = 0 (for GenericDistortion::fit)
    std::vector<cv::Point2d> objectPoints2d;  //!< the same, 2-D
    std::vector<cv::Point2d> imagePoints;     //!< detected positions, px
    std::vector<cv::Point2d> trueImagePoints; //!< exact positions of the same nodes, px
    double detectionRms = 0;                  //!< RMS of detected - true, px
    double detectionMax = 0;                  //!< max |detected - true|, px
};

/** @brief Detects the nodes: cv::findChessboardCornersSB (CALIB_CB_EXHAUSTIVE | CALIB_CB_ACCURACY)
or cv::findCirclesGrid (symmetric grid, SimpleBlobDetector sized for the dots) followed, when
@p refineDots, by cv::microdistort::refineDotCenters (a dot it cannot refine makes @c found false).

The detector's ordering (it may start at another corner) is resolved by matching every detection
to the nearest true node (within a third of the pitch); a detection without a match makes
@c found false.
*/
DetectedNodes detectNodes(const RenderedTarget& target, const RenderOptions& options, bool refineDots = true);

} // namespace opencv_test

#endif // OPENCV_MICRODISTORT_TEST_SUPPORT_RENDERER_HPP
