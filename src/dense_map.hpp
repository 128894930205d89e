// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// Dense remap maps from a fitted model (internal): the adaptive lattice and its tolerance.

#ifndef OPENCV_MICRODISTORT_DENSE_MAP_HPP
#define OPENCV_MICRODISTORT_DENSE_MAP_HPP

#include "distortion_model.hpp"

namespace cv {
namespace microdistort {
namespace detail {

/** Smallest interpolation tolerance (px) of computeUndistortMaps(): the CV_32F maps satisfy
    |map(q) - D(Pinv q)| <= tolerance + half an ulp of the float value, the rounding that exact
    evaluation has too (<= 3.1e-5 px below 1024 px). 5e-5 keeps maps below 1024 px within 1e-4 px
    of the model (the agreement the model's tests ask of initUndistortRectifyMap and distortPoints). */
const double MAP_INTERP_TOL_PX = 5e-5;

/** The tolerance computeUndistortMaps() uses for a map of `size`: MAP_INTERP_TOL_PX, or half an ulp
    of float at the largest pixel coordinate max(width, height) - 1 when that is larger (6.1e-5 px
    from 1024 px, 1.2e-4 px from 2048 px, 2.4e-4 px from 4096 px): interpolating more finely than
    the float storage of the result can represent only costs lattice evaluations. The CV_32F maps
    then stay within twice the float rounding of the model, and within 1e-3 px below 8192 px. */
CV_EXPORTS double mapTolerance(Size size);

/** Fraction of the interpolation budget that the error sampled at the check points may use; the
    rest covers maxima between the samples (measured up to 1.5 times the sampled error next to
    thin-plate centres of fitted models; at most 1.15 times elsewhere). */
const double MAP_SAMPLE_SAFETY = 0.5;

/** What computeUndistortMaps() did (for tests and benchmarks). */
struct MapBuildInfo
{
    bool lattice = false;          //!< every stripe interpolated (true), or some exact per pixel (false)
    int exactStripes = 0;          //!< stripes (rows of top-level cells) evaluated exactly per pixel
    bool idealBase = false;        //!< interpolated the displacement from the exact ideal point
    int leaves = 0;                //!< lattice cells used for interpolation
    int exactCells = 0;            //!< cells of the finest size that failed the check: evaluated exactly
    int finestCell = 0;            //!< smallest and largest cell used, px
    int coarsestCell = 0;
    size_t evaluations = 0;        //!< exact model evaluations: lattice, checks and exact cells
    double worstSampledError = 0;  //!< largest interpolation error at the check points, px
};

/** map(q) = D(Pinv q) for every output pixel q, in the cv::remap layouts (m1type already
    normalised to CV_16SC2, CV_32FC1 or CV_32FC2 and validated by the caller); tolPx is the
    interpolation tolerance, 0 for mapTolerance(size).

    The map is built in stripes of rows, rows of top-level cells (256 px, or smaller so that there
    are at least 8 stripes, down to 32 px), each independently and in parallel. In a stripe, D is
    evaluated exactly (batched SIMD evaluation) on an adaptive lattice of output pixels and
    interpolated per pixel by the tensor-product cubic through the 4 x 4 nearest nodes. Cells are
    squares of 2^k px, from the top size down to 8; a cell is kept when its interpolation error,
    compared with exact evaluation at its centre and edge midpoints, is at most MAP_SAMPLE_SAFETY
    times what the tolerance leaves after the float rounding of the row polynomial, and split into
    four otherwise (fine cells gather around the singular points of the kernels, e.g. thin-plate
    centres). The interpolated quantity is the displacement from the pixel itself when Pinv is
    affine and moves the image by at most 32 px, and otherwise the displacement D(u) - u from the
    exact ideal point u = Pinv q, whose projective division is done per pixel in float64: a
    perspective Pinv stays exact up to the interpolation of the (smooth) displacement. A cell of the
    finest size (8 px) that still fails is evaluated exactly, pixel by pixel; a stripe whose lattice
    would cost as many evaluations as it has pixels is evaluated exactly, and the whole map is when
    the lattice would cross the horizon of P.
    CV_16SC2 is encoded from the float value exactly as cv::convertMaps encodes a CV_32FC2 map. A
    pixel without an ideal point gets a source far outside the image (remap's border). The result
    does not depend on the number of threads.
    Cost: one exact evaluation per lattice node and about three per leaf (the checks), then a cubic
    per component and pixel. Extra memory, per thread: the node blocks its stripe touches (16 bytes
    per node), 136 bytes per leaf of the stripe, a few rows. Maps of 8 MB and more are written with
    non-temporal stores. */
CV_EXPORTS void computeUndistortMaps(const DistortionModel& model, Size size, const Matx33d& Pinv, int m1type,
                          OutputArray map1, OutputArray map2, MapBuildInfo* info = nullptr,
                          double tolPx = 0);

}}} // namespace cv::microdistort::detail

#endif
