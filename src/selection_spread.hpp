// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// How differently the candidates that cross-validation cannot tell from the chosen model correct
// the image (internal).

#ifndef OPENCV_MICRODISTORT_SELECTION_SPREAD_HPP
#define OPENCV_MICRODISTORT_SELECTION_SPREAD_HPP

#include "distortion_model.hpp"

#include <vector>

namespace cv {
namespace microdistort {
namespace detail {

/** Per point u of the ideal frame (px), the largest distance between the chosen model's correction
    and an alternative's, after the homography that aligns that alternative's corrections with the
    chosen ones best over the nodes' hull (the ideal frame's gauge): the part of the correction that
    the choice between equally scored models leaves open, which the weights' covariance does not
    contain. Held on a grid over the ideal positions of the image, bilinear in between and the
    nearest edge's value beyond. Empty (0 everywhere) without alternatives. */
class CV_EXPORTS SelectionSpread
{
public:
    SelectionSpread() {}

    /** @param chosen the fitted model.
        @param alternatives models of the same nodes, each in the ideal frame of its own homographies.
        @param hull polygon (ideal px) of the nodes: where the alignment is fitted; with fewer than 3
        points, the grid. */
    SelectionSpread(const DistortionModel& chosen, const std::vector<DistortionModel>& alternatives,
                    const std::vector<Point2d>& hull);

    /** A stored spread: grid (CV_64FC1, at least 2 x 2) whose corner nodes sit at the corners of
        box (ideal px, not empty); an empty grid is the empty spread. */
    SelectionSpread(const Mat& grid, const Rect2d& box);

    bool empty() const { return grid_.empty(); }
    /** Spread (px) at ideal point u; 0 when empty, NaN at a point that is not finite. */
    double at(Point2d u) const;

    const Mat& grid() const { return grid_; }
    const Rect2d& box() const { return box_; }

private:
    Mat grid_;      // rows x cols nodes, CV_64FC1
    Rect2d box_;    // node (0, 0) at box_.tl(), node (rows - 1, cols - 1) at box_.br()
};

}}} // namespace cv::microdistort::detail

#endif
