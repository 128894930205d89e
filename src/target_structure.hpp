// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// Residual displacement shared by the nodes of a target row or column: the target's error, not
// the lens's (internal).

#ifndef OPENCV_MICRODISTORT_TARGET_STRUCTURE_HPP
#define OPENCV_MICRODISTORT_TARGET_STRUCTURE_HPP

#include "model_state.hpp"
#include "target_offsets.hpp"

namespace cv {
namespace microdistort {
namespace detail {

/** What measureTargetStructure() found. */
struct TargetStructure
{
    int rows = 0, columns = 0;   //!< target rows and columns analysed (over all views)
    int nodes = 0;               //!< nodes in them
    /** RMS over the nodes (px, 2-D) of the displacement their row and column share beyond a
        smooth trend over the rows (columns) of their view, less what the scatter alone would put
        there. */
    double offsetRms = 0;
    double offsetMax = 0;        //!< largest such row-plus-column displacement of a node (px, 2-D)
    double scatter = 0;          //!< RMS (px, 2-D) of the residuals about their rows' and columns' shares
};

/** Fits the residuals of the used nodes (outlier 0) with one 2-D offset per target row and one per
    target column of each view (an additive two-way layout: rows are nodes of equal target y,
    columns of equal target x), and measures how much of them it explains. A lens moves nodes by a
    function of their image position, smooth over many rows; a printed target whose rows and
    columns are misplaced (a printer's quantisation or banding), or a detector biased along them,
    moves whole rows and columns with jumps from one to the next, which a smooth correction cannot
    follow and which leaks into it; only the offsets' departure from a cubic in the row's (column's)
    place is counted, since a smooth trend may be the lens's or a target that is not flat. Rows and
    columns of fewer than 5 nodes are left out; with fewer than 3 of each left the result is all
    zero. */
CV_EXPORTS TargetStructure measureTargetStructure(const std::vector<ViewData>& views, const std::vector<Vec2d>& residuals,
                                                  const std::vector<uchar>& outlier);

/** Estimates how the target's rows and columns are misplaced from the residuals of the used nodes
    (outlier 0), expressed on the target (target units): one 2-D offset per target row and per
    target column, shared by every view (the same target seen several times), each the departure
    from a cubic in the row's (column's) place, for the reasons measureTargetStructure() gives.
    Rows and columns of fewer than 5 used nodes get none. Empty unless offsets fitted on four
    fifths of the nodes remove more than the share minGain of the squared residual of the fifth,
    pooled over the five folds: noise alone makes them predict worse than none. */
CV_EXPORTS TargetOffsets estimateTargetOffsets(const std::vector<ViewData>& views, const std::vector<Vec2d>& residuals,
                                               const std::vector<uchar>& outlier, double minGain);

}}} // namespace cv::microdistort::detail

#endif
