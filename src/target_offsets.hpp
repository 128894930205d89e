// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// The target's misplaced rows and columns, as the fit estimated them (internal).

#ifndef OPENCV_MICRODISTORT_TARGET_OFFSETS_HPP
#define OPENCV_MICRODISTORT_TARGET_OFFSETS_HPP

#include "opencv2/core.hpp"
#include <vector>

namespace cv {
namespace microdistort {
namespace detail {

/** One 2-D offset (target units) per target row (nodes of equal target y) and per target column
    (equal target x), shared by every view: where a printed or written target put its dots, less
    the nominal lattice. Rows and columns absent here are taken as placed. */
struct CV_EXPORTS TargetOffsets
{
    std::vector<double> rowY, columnX;            //!< nominal coordinates, increasing
    std::vector<Vec2d> rowOffset, columnOffset;   //!< one per entry of rowY / columnX
    double tolerance = 0;                         //!< nominal coordinates this close are the same row (column)

    bool empty() const { return rowY.empty() && columnX.empty(); }
    /** Adds the offsets of `more` to those of the same rows and columns, taking up those it adds. */
    void add(const TargetOffsets& more);
    /** p moved by the offsets of its row and column. */
    Point2d apply(const Point2d& p) const;
    /** RMS (target units, 2-D) of the offsets over the given nominal points. */
    double rms(const std::vector<Point2d>& points) const;
};

}}} // namespace cv::microdistort::detail

#endif
