// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// Conversion and validation of the point arrays the public API accepts (internal).

#ifndef OPENCV_MICRODISTORT_INPUT_POINTS_HPP
#define OPENCV_MICRODISTORT_INPUT_POINTS_HPP

#include "model_state.hpp"

namespace cv {
namespace microdistort {
namespace detail {

/** Views from fit()'s arguments: one view (a point array) or several (a vector of point arrays),
    as cv::calibrateCamera accepts them. Throws on empty, mismatched or non-planar input. */
std::vector<ViewData> collectViews(InputArrayOfArrays objectPoints, InputArrayOfArrays imagePoints);

/** Throws unless the views can be fitted in an image of imageSize: at least minNodesPerView nodes
    per view, every image node inside the image (a node outside it means a wrong imageSize, often
    width and height swapped), and no more cross-validation folds (cvFolds > 0) than nodes. */
void checkViewsFitImage(const std::vector<ViewData>& views, Size imageSize, int minNodesPerView, int cvFolds);

/** A point array (N x 1 / 1 x N 2-channel, N x 2 1-channel, CV_32F or CV_64F) as N x 1 CV_64FC2
    (continuous): a header on the caller's data when it already is double and continuous, else a
    converted copy. `what` names the argument in error messages. */
Mat pointsAsDouble(InputArray pts, const char* what);

/** A point array (shapes as pointsAsDouble, CV_32F or CV_64F) in its own depth as continuous
    interleaved (x, y) pairs: the array itself when it is continuous, else a continuous copy. */
Mat pointPairs(InputArray pts, const char* what);

/** Result points for dst, which gets the shape and type of the input array `like`: points() is
    where to write the N interleaved pairs, dst's own memory when it is continuous (also when dst
    is `like`: the batched point functions work in place), else a buffer that finish() copies
    into dst. No conversion and no full-size copy on the common path: at 1e5 points the copies and
    their fresh pages had cost as much as the inversion itself. */
class PointsOutput
{
public:
    PointsOutput(const Mat& like, OutputArray dst);
    void* points() { return target_.data; }
    void finish();

private:
    Mat target_;
    _OutputArray dst_;
    bool direct_ = false;
};

}}} // namespace cv::microdistort::detail

#endif
