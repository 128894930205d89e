// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#ifndef OPENCV_MICRODISTORT_HPP
#define OPENCV_MICRODISTORT_HPP

#include "opencv2/microdistort/generic_distortion.hpp"
#include "opencv2/microdistort/detection.hpp"
#include "opencv2/microdistort/points_file.hpp"
#include "opencv2/microdistort/resampling.hpp"

/** @defgroup microdistort Generic lens distortion models for metrology under optical microscopes

This module learns a lens distortion model from one (or several) images of a planar calibration
target without assuming a parametric form @cite li2018generic. The model is the sum of

- a radially symmetric part: a 1-D radial basis function (RBF) of the distance to an estimated
  centre of distortion (COD, found by the method of Hartley and Kang @cite hartley2007parameter),
- an asymmetric part: a 2-D vector RBF field over a lattice of control points, plus the
  thin-prism pair \f$(\rho^2, 0), (0, \rho^2)\f$ and, when selected, its quartic order
  \f$(\rho^4, 0), (0, \rho^4)\f$ (OpenCV's s1..s4); decentring is a COD shift plus the
  homography's perspective, so it needs no terms of its own. For fields that vary slowly over the
  whole image, a global polynomial field (Legendre products in the image coordinates) may take the
  lattice's place.

The COD and the target-to-image homographies are refined jointly with all RBF weights solved
linearly inside (variable projection), and the number of control radii, the control lattice (or
the polynomial field's degree) and the smoothing are chosen by cross-validation on the nodes (on
the views, when there are three or more). Mis-detected nodes are rejected, and a fit that cannot
be trusted says so (cv::microdistort::GenericDistortion::isReliable). The fitted model corrects points (cv::microdistort::GenericDistortion::undistortPoints), applies the distortion
(cv::microdistort::GenericDistortion::distortPoints) and builds maps for cv::remap
(cv::microdistort::GenericDistortion::initUndistortRectifyMap). cv::microdistort::refineDotCenters
gives dot-grid targets sub-pixel centres that uneven illumination does not bias.

Use it where the residual of OpenCV's parametric models (cv::calibrateCamera) matters: digital
image correlation (DIC), dimensional measurement under a microscope. The model's equations, the
fit, the model selection and the error bounds of the inverse and the maps are set out in
@ref microdistort_formulation.
*/

#endif // OPENCV_MICRODISTORT_HPP
