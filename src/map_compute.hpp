// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// Plain-data interface of the map kernels in map_compute.simd.hpp (internal): the rows of the
// interpolated map and their packing into the cv::remap layouts. The kernels are compiled once per
// instruction set, so they only see pointers, sizes and these structs.

#ifndef OPENCV_MICRODISTORT_MAP_COMPUTE_HPP
#define OPENCV_MICRODISTORT_MAP_COMPUTE_HPP

#include "opencv2/core.hpp"

namespace cv {
namespace microdistort {
namespace detail {

/** One output row of the interpolated map, as segments of whole lattice cells (sizes powers of two,
    at least 8 px; the last segment ends at the end of the row, possibly one pixel past its cell).
    Per segment, the power-basis coefficients of the cubic in t = (x - x0) / cell size of the x and
    y displacement (8 floats: gx0..gx3, gy0..gy3). The source position is base + displacement,
    where base is the pixel itself (affine newProjection near identity) or its exact ideal point,
    plus the segment's whole-pixel offset;
    it is written straight into the map rows in the layout of m1type. */
struct RowInterpJob
{
    int width = 0;
    int numSegments = 0;
    const int* segStart = nullptr;   //!< numSegments + 1 entries, the last = width
    const int* segShift = nullptr;   //!< log2 of each segment's cell size
    const float* coef = nullptr;     //!< 8 per segment
    /** 2 per segment: whole pixels (x, y) added to the base before the cubic, exactly (the base
        and they are integers below 2^24); null = none. */
    const float* offset = nullptr;
    bool perspective = false;
    float y = 0;                     //!< affine base: the row index
    /** Exact base: u(x) = (numX0 + numXStep x, numY0 + numYStep x) / (w0 + wStep x). */
    double numX0 = 0, numXStep = 0, numY0 = 0, numYStep = 0, w0 = 1, wStep = 0;
    int m1type = CV_32FC1;           //!< CV_32FC1 (row1 = x, row2 = y), CV_32FC2 (row1) or CV_16SC2 (row1 + row2)
    uchar* row1 = nullptr;
    uchar* row2 = nullptr;
    /** The rows are written with non-temporal stores where aligned: a map larger than the caches
        is not read back by the generator, so the stores skip the line fills. */
    bool streamOut = false;
};

/** The row coefficients of n map segments: coef[8 k + j] = T[j] + ty[k] (T[8 + j] + ty[k] (T[16 + j] +
    ty[k] T[24 + j])) in float64, rounded once to float, with T = leafT[k] (the 4 x 8 floats of a
    lattice leaf, RowInterpJob::coef's order per power of ty); zeros where leafT[k] is null.
    Dispatched. */
void rowCoefficientsBatch(const float* const* leafT, const double* ty, int n, float* coef);
/** Writes the row of job. Dispatched. */
void interpolateMapRow(const RowInterpJob& job);

/** Writes one row of float source coordinates in the layout of m1type (CV_32FC2 interleaved,
    CV_16SC2 + CV_16UC1 encoded exactly as cv::convertMaps does), non-temporal where aligned when
    `stream` is set (see RowInterpJob::streamOut). Dispatched. */
void packMapRow(int m1type, const float* xs, const float* ys, int width, uchar* row1, uchar* row2, bool stream);

}}} // namespace cv::microdistort::detail

#endif
