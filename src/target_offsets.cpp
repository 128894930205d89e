// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "precomp.hpp"
#include "target_offsets.hpp"

namespace cv {
namespace microdistort {
namespace detail {

namespace {

/** The offset listed for coordinate c in (coords, offsets), zero when none is within tol. */
Vec2d lookUp(const std::vector<double>& coords, const std::vector<Vec2d>& offsets, double c, double tol)
{
    const auto it = std::lower_bound(coords.begin(), coords.end(), c - tol);
    if (it == coords.end() || *it > c + tol)
        return Vec2d();
    return offsets[it - coords.begin()];
}

/** Offsets of (moreCoords, moreOffsets) added to those of the same coordinates in (coords, offsets),
    the others taken up in order. */
void merge(std::vector<double>& coords, std::vector<Vec2d>& offsets, const std::vector<double>& moreCoords,
           const std::vector<Vec2d>& moreOffsets, double tol)
{
    for (size_t i = 0; i < moreCoords.size(); i++)
    {
        const auto it = std::lower_bound(coords.begin(), coords.end(), moreCoords[i] - tol);
        const size_t at = it - coords.begin();
        if (it != coords.end() && *it <= moreCoords[i] + tol)
            offsets[at] += moreOffsets[i];
        else
        {
            coords.insert(it, moreCoords[i]);
            offsets.insert(offsets.begin() + at, moreOffsets[i]);
        }
    }
}

} // namespace

void TargetOffsets::add(const TargetOffsets& more)
{
    tolerance = std::max(tolerance, more.tolerance);
    merge(rowY, rowOffset, more.rowY, more.rowOffset, tolerance);
    merge(columnX, columnOffset, more.columnX, more.columnOffset, tolerance);
}

Point2d TargetOffsets::apply(const Point2d& p) const
{
    const Vec2d d = lookUp(rowY, rowOffset, p.y, tolerance) + lookUp(columnX, columnOffset, p.x, tolerance);
    return Point2d(p.x + d[0], p.y + d[1]);
}

double TargetOffsets::rms(const std::vector<Point2d>& points) const
{
    double s = 0;
    for (const Point2d& p : points)
    {
        const Point2d d = apply(p) - p;
        s += d.dot(d);
    }
    return points.empty() ? 0.0 : std::sqrt(s / points.size());
}

}}} // namespace cv::microdistort::detail
