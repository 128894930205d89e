// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#ifndef OPENCV_MICRODISTORT_DETECTION_HPP
#define OPENCV_MICRODISTORT_DETECTION_HPP

#include "opencv2/core.hpp"

namespace cv {
namespace microdistort {

//! @addtogroup microdistort
//! @{

//! Contrast of the dots of refineDotCenters().
enum DotPolarity
{
    DOTS_DARK = 0,   //!< dark dots on a bright background
    DOTS_BRIGHT = 1  //!< bright dots on a dark background
};

/** @brief Refines the centres of the dots of a dot-grid target to sub-pixel accuracy, free of the
bias that uneven illumination gives thresholded blob centres.

Call it on the centres any detector found (cv::findCirclesGrid, cv::SimpleBlobDetector) and feed
the result to GenericDistortion::fit. Each centre becomes the centroid of the dot's contrast
against a plane fitted to the local background, over a disc of radius \f$1.25\,r + 2\f$ px about
it, iterated to a fixed point; how and why: @ref microdistort_formulation_detection.

@param image single-channel image, CV_8U, CV_16U or CV_32F.
@param centers approximate dot centres, px (vector of Point2f or Point2d, or an N x 1 two-channel
or N x 2 one-channel CV_32F / CV_64F matrix); refined in place. A centre that cannot be refined
keeps its input value.
@param radius dot radius in the image, px (within 20 % is enough). The neighbourhood out to
\f$1.65\,r + 5\f$ px must hold only this dot and background: the dots must be at least
\f$2.65\,r + 5\f$ px apart.
@param polarity one of #DotPolarity.
@param criteria stops when the centre moves by less than criteria.epsilon px or after
criteria.maxCount iterations.
@param status optional output, CV_8U, one per centre: 1 refined; 0 left unchanged because the
window leaves the image, the dot has too little contrast (mean \f$w\f$ inside the dot below 0.05),
the background is not positive, or the centre moved by more than r / 2.
@return the number of refined centres.
@throws cv::Exception on an image that is not single-channel CV_8U, CV_16U or CV_32F, a radius
under 1 px or over half the image, an unknown polarity, or criteria with neither COUNT nor EPS
(or a non-positive maxCount, a negative epsilon).
@sa findDotGrid
*/
CV_EXPORTS_W int refineDotCenters(InputArray image, InputOutputArray centers, double radius,
                                  int polarity = DOTS_DARK,
                                  TermCriteria criteria = TermCriteria(TermCriteria::COUNT + TermCriteria::EPS, 10, 1e-4),
                                  OutputArray status = noArray());

//! What findDotGrid() made of each dot candidate.
enum DotStatus
{
    DOT_INDEXED = 0,      //!< a dot of the lattice, with its index
    DOT_NOT_INDEXED = 1,  //!< a dot, but not connected to the lattice grown from the centre (or a duplicate index)
    DOT_CLIPPED = 2,      //!< touches the image border or a region without background, or lies on a steep illumination gradient (the edge of a vignetted region): its centre would be biased
    DOT_REJECTED = 3      //!< not a dot: its area or shape is not a dot's (dust, scratches, merged dots)
};

/** @brief Parameters of findDotGrid(). */
struct CV_EXPORTS_W_SIMPLE DotGridParams
{
    //! Sets the defaults listed with each field.
    CV_WRAP DotGridParams();
    //! One of #DotPolarity (default #DOTS_DARK).
    CV_PROP_RW int polarity;
    /** Largest dot diameter expected, px; 0 (default) = 1/30 of the larger image side. It sizes the
    background estimate, which must not follow the dots. */
    CV_PROP_RW double maxDotDiameter;
    /** Refine the centres with refineDotCenters() (default false: the centroid of the dot's contrast
    over its own window, which needs no ring of background around the dot; @ref
    microdistort_formulation compares the two). */
    CV_PROP_RW bool refineCenters;
};

/** @brief Finds the dots of a dot-grid target, which may overfill the view, and indexes the part
of its lattice that is visible.

Dots are segmented by their contrast against an estimate of the background; components that
are not discs of the dots' size (dust, scratches, merged dots) are rejected, and dots whose centre
would be biased (cut by the border, on the edge of a vignetted region) are not indexed. The lattice
is grown from the dot nearest the image centre, following strong distortion (25 % barrel) and any
rotation of the target; a dot that departs from its indexed neighbours by more than a quarter of a
lattice step is not indexed. Details: @ref microdistort_formulation_detection.

@param image single-channel image, CV_8U, CV_16U or CV_32F.
@param imagePoints output N x 1 CV_64FC2: the centres of the indexed dots, px.
@param gridIndices output N x 1 CV_32SC2: their lattice indices (column, row), the dot nearest the
image centre at (0, 0), columns along the lattice axis nearer to the image x axis; object points
are these times the pitch.
@param params see DotGridParams.
@param candidates optional output M x 1 CV_64FC2: every dot candidate's centre, px.
@param candidateStatus optional output M x 1 CV_8U: a #DotStatus per candidate.
@return the number of indexed dots N (0 when no lattice is found).
@throws cv::Exception on an empty image, one that is not single-channel CV_8U, CV_16U or CV_32F,
an unknown polarity or a negative maxDotDiameter.
@sa refineDotCenters, GenericDistortion::fit
*/
CV_EXPORTS_W int findDotGrid(InputArray image, OutputArray imagePoints, OutputArray gridIndices,
                             const DotGridParams& params = DotGridParams(), OutputArray candidates = noArray(),
                             OutputArray candidateStatus = noArray());

/** @brief Finds the inner corners of a chessboard that may overfill the view, with their board
coordinates.

A wrapper of cv::findChessboardCornersSBWithMeta with CALIB_CB_LARGER: the board may be larger
than patternSize, which is the least part of it that must be visible, and every inner corner of the
detected part is returned with its (column, row) on the board, so that the partly visible boards
of a microscope's views can be calibrated. Only corners that are X-junctions of the image,
confirmed by their lattice neighbours and not cut by the image border are returned; a detection
whose lattice is not the board's own (one that skips rows or runs along the diagonals, as the
detector sometimes returns on a cut board) is refused and the detector asked again, at most three
times. The detector runs in parallel internally and may return different parts of a cut board on
different calls.

@param image 8-bit single-channel or BGR image.
@param patternSize least number of inner corners (columns, rows) that must be visible; each at
least 3.
@param imagePoints output N x 1 CV_64FC2: the corners, px.
@param gridIndices output N x 1 CV_32SC2: their (column, row) on the board; object points are these
times the square size. With CALIB_CB_MARKER in flags, (0, 0) is the board's origin, the corner of
the cell with the black marker dot, so that the coordinates agree between views; without it,
(0, 0) is the first corner of the detected part, and views may differ by a shift or a turn of the
board, which is harmless to GenericDistortion::fit (each view has its own homography).
@param flags CALIB_CB_* flags of cv::findChessboardCornersSB (CALIB_CB_NORMALIZE_IMAGE,
CALIB_CB_ACCURACY, CALIB_CB_MARKER); CALIB_CB_LARGER and CALIB_CB_EXHAUSTIVE are always added.
@return the number of corners N (0 when no board is found or every detection was refused).
@throws cv::Exception on a patternSize under 3 x 3 or an image cv::findChessboardCornersSB refuses.
@sa findDotGrid, GenericDistortion::fit
*/
CV_EXPORTS_W int findChessboardGrid(InputArray image, Size patternSize, OutputArray imagePoints,
                                    OutputArray gridIndices, int flags = 0);

//! @}

}} // namespace cv::microdistort

#endif // OPENCV_MICRODISTORT_DETECTION_HPP
