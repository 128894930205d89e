// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "precomp.hpp"
#include "nearest_neighbours.hpp"

#include <algorithm>

namespace cv {
namespace microdistort {
namespace detail {

std::vector<int> nearestNeighbours(const std::vector<Point2d>& p, const std::vector<uchar>& reference, int k)
{
    const int n = (int)p.size();
    std::vector<int> out((size_t)n * k);
    double x0 = p[0].x, y0 = p[0].y, x1 = x0, y1 = y0;
    for (const Point2d& q : p)
    {
        x0 = std::min(x0, q.x); x1 = std::max(x1, q.x);
        y0 = std::min(y0, q.y); y1 = std::max(y1, q.y);
    }
    const int numRef = (int)std::count(reference.begin(), reference.end(), (uchar)1);
    CV_Assert(k >= 1 && k < numRef);
    const double cell = std::max(std::sqrt(std::max((x1 - x0) * (y1 - y0), 1.0) * 2.0 / numRef), 1e-9);
    const int cols = std::min(cvFloor((x1 - x0) / cell) + 1, 4096), rows = std::min(cvFloor((y1 - y0) / cell) + 1, 4096);
    auto cellOf = [&](const Point2d& q) {
        return Point(std::min(cvFloor((q.x - x0) / cell), cols - 1), std::min(cvFloor((q.y - y0) / cell), rows - 1));
    };
    // Buckets in compressed form: start[c] .. start[c + 1] index into members.
    std::vector<int> start(cols * rows + 1, 0), members(n);
    for (int i = 0; i < n; i++)
        if (reference[i])
        {
            const Point c = cellOf(p[i]);
            start[c.y * cols + c.x + 1]++;
        }
    for (size_t c = 1; c < start.size(); c++)
        start[c] += start[c - 1];
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (int i = 0; i < n; i++)
        if (reference[i])
        {
            const Point c = cellOf(p[i]);
            members[fill[c.y * cols + c.x]++] = i;
        }

    std::vector<std::pair<double, int> > best;
    for (int i = 0; i < n; i++)
    {
        best.clear();
        const Point c = cellOf(p[i]);
        for (int ring = 0; ring <= std::max(cols, rows); ring++)
        {
            for (int cy = c.y - ring; cy <= c.y + ring; cy++)
            {
                if (cy < 0 || cy >= rows)
                    continue;
                const bool edgeRow = cy == c.y - ring || cy == c.y + ring;
                for (int cx = c.x - ring; cx <= c.x + ring; cx += edgeRow ? 1 : 2 * std::max(ring, 1))
                {
                    if (cx < 0 || cx >= cols)
                        continue;
                    for (int m = start[cy * cols + cx]; m < start[cy * cols + cx + 1]; m++)
                        if (members[m] != i)
                        {
                            const Point2d d = p[members[m]] - p[i];
                            best.emplace_back(d.dot(d), members[m]);
                        }
                }
            }
            if ((int)best.size() >= k)
            {
                std::nth_element(best.begin(), best.begin() + (k - 1), best.end());
                best.resize(k);
                const double kth = std::max_element(best.begin(), best.end())->first;
                // A node in the next ring is at least ring * cell away.
                if (kth <= (ring * cell) * (ring * cell))
                    break;
            }
        }
        std::sort(best.begin(), best.end());
        for (int j = 0; j < k; j++)
            out[(size_t)i * k + j] = best[j].second;
    }
    return out;
}

}}} // namespace cv::microdistort::detail
