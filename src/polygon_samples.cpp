// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "precomp.hpp"
#include "polygon_samples.hpp"

namespace cv {
namespace microdistort {
namespace detail {

std::vector<Point2d> polygonSamples(const std::vector<Point2d>& polygon, int maxPoints)
{
    std::vector<Point2d> samples;
    if (polygon.size() < 3)
        return samples;
    std::vector<Point2f> poly(polygon.begin(), polygon.end());
    const Rect2f box = boundingRect(poly);
    const double area = std::max(std::abs(contourArea(poly)), 1.0);
    const double step = std::max(std::sqrt(area / maxPoints), 1e-3);
    for (double y = box.y + 0.5 * step; y < box.y + box.height; y += step)
        for (double x = box.x + 0.5 * step; x < box.x + box.width; x += step)
            if (pointPolygonTest(poly, Point2f((float)x, (float)y), false) >= 0)
                samples.push_back(Point2d(x, y));
    return samples;
}

}}} // namespace cv::microdistort::detail
