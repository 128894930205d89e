// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// Hand-made internal models for the tests of what consumes a fitted model (maps, uncertainty,
// batched evaluation, inversion).

#ifndef OPENCV_MICRODISTORT_TEST_MODELS_HPP
#define OPENCV_MICRODISTORT_TEST_MODELS_HPP

#include "../src/distortion_model.hpp"

namespace opencv_test {

/** A DistortionModel over imageSize with COD `center`, `radii` control radii of radialKernel, a
    `lattice` of asymKernel and the thin-prism tail, every linear weight uniform in
    [-weightRange, weightRange] (normalised units; 0 leaves them zero). */
cv::microdistort::detail::DistortionModel makeRandomModel(cv::RNG& rng, cv::Size imageSize, cv::Point2d center,
                                                          int radii, int radialKernel, cv::Size lattice,
                                                          int asymKernel, double weightRange);

} // namespace opencv_test

#endif
