// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "precomp.hpp"
#include "outlier_rejection.hpp"

#include <algorithm>

namespace cv {
namespace microdistort {
namespace detail {

namespace {

// Neighbours whose residuals predict a node's: a plane through them follows a smooth misfit's
// gradient (at the border of the nodes too, where they all lie on one side); fitted again without
// the kTrimmed that fit it worst, so that up to that many other outliers among them do not move it.
const int kNeighbours = 12, kTrimmed = 3;
const double kRejectSigmas = 5, kKeepSigmas = 4;
const double kMinDeparturePx = 0.01;

/** For every node, the k nearest other nodes among those with reference[i] != 0 (k per node,
    row-major; k must not exceed the reference nodes less one), found in a uniform grid of buckets
    of about two nodes each, ring by ring. */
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
        for (int j = 0; j < k; j++)
            out[(size_t)i * k + j] = best[j].second;
    }
    return out;
}

double median(std::vector<double>& v)
{
    const size_t h = v.size() / 2;
    std::nth_element(v.begin(), v.begin() + h, v.end());
    if (v.size() % 2)
        return v[h];
    return 0.5 * (v[h] + *std::max_element(v.begin(), v.begin() + h));
}

/** Least-squares plane per coordinate through the residuals r[j], j in use, of the nodes q, in
    coordinates centred on p: its value at p in row 0, its gradient in rows 1 and 2. Collinear
    nodes (a single row) give the mean and no gradient. */
Matx32d fitPlane(const Point2d& p, const std::vector<Point2d>& q, const std::vector<Vec2d>& r,
                 const std::vector<int>& use)
{
    Matx33d A = Matx33d::zeros();
    Matx32d b = Matx32d::zeros(), coef;
    for (int j : use)
    {
        const Vec3d x(1, q[j].x - p.x, q[j].y - p.y);
        A += x * x.t();
        b += x * Matx12d(r[j][0], r[j][1]);
    }
    if (cv::determinant(A) > 1e-12 * std::pow(cv::trace(A), 3) && cv::solve(A, b, coef, DECOMP_CHOLESKY))
        return coef;
    coef = Matx32d::zeros();
    for (int j : use)
    {
        coef(0, 0) += r[j][0] / use.size();
        coef(0, 1) += r[j][1] / use.size();
    }
    return coef;
}

/** The indices of all but the kTrimmed largest of `cost`. */
std::vector<int> allButWorst(const std::vector<double>& cost)
{
    std::vector<int> order(cost.size());
    for (size_t j = 0; j < order.size(); j++)
        order[j] = (int)j;
    std::sort(order.begin(), order.end(), [&](int a, int b) { return cost[a] < cost[b]; });
    order.resize(order.size() - kTrimmed);
    return order;
}

/** The residual at p predicted by the neighbours q with residuals r: a plane through all but the
    kTrimmed farthest from their median, then through all but the kTrimmed that plane fits worst. */
Vec2d planePrediction(const Point2d& p, const std::vector<Point2d>& q, const std::vector<Vec2d>& r)
{
    std::vector<double> xs(r.size()), ys(r.size()), cost(r.size());
    for (size_t j = 0; j < r.size(); j++)
    {
        xs[j] = r[j][0];
        ys[j] = r[j][1];
    }
    const Vec2d level(median(xs), median(ys));
    for (size_t j = 0; j < r.size(); j++)
        cost[j] = cv::norm(r[j] - level);
    const Matx32d first = fitPlane(p, q, r, allButWorst(cost));
    for (size_t j = 0; j < r.size(); j++)
    {
        const Vec3d x(1, q[j].x - p.x, q[j].y - p.y);
        cost[j] = cv::norm(r[j] - Vec2d(x.dot(Vec3d(first(0, 0), first(1, 0), first(2, 0))),
                                        x.dot(Vec3d(first(0, 1), first(1, 1), first(2, 1)))));
    }
    const Matx32d plane = fitPlane(p, q, r, allButWorst(cost));
    return Vec2d(plane(0, 0), plane(0, 1));
}

} // namespace

OutlierScan scanOutliers(const std::vector<Point2d>& positions, const std::vector<Vec2d>& residuals,
                         const std::vector<uchar>& previous)
{
    CV_Assert(positions.size() == residuals.size());
    CV_Assert(previous.empty() || previous.size() == positions.size());
    const int n = (int)positions.size();
    OutlierScan scan;
    scan.outlier.assign(n, 0);
    scan.departure.assign(n, 0.0);
    // Neighbours come from the nodes that were not outliers, so that those do not pull the planes.
    std::vector<uchar> reference(n, 1);
    for (size_t i = 0; i < previous.size(); i++)
        reference[i] = !previous[i];
    if (std::count(reference.begin(), reference.end(), (uchar)1) <= kNeighbours)
        return scan;
    const std::vector<int> nb = nearestNeighbours(positions, reference, kNeighbours);
    std::vector<Point2d> q(kNeighbours);
    std::vector<Vec2d> r(kNeighbours);
    for (int i = 0; i < n; i++)
    {
        for (int j = 0; j < kNeighbours; j++)
        {
            q[j] = positions[nb[(size_t)i * kNeighbours + j]];
            r[j] = residuals[nb[(size_t)i * kNeighbours + j]];
        }
        scan.departure[i] = cv::norm(residuals[i] - planePrediction(positions[i], q, r));
    }
    // For Gaussian noise of sigma per coordinate the departure is about Rayleigh with scale
    // sigma sqrt(1 + 1 / m) (the plane through m nodes adds its own variance), whose median is that
    // scale times sqrt(2 ln 2); it passes 5 of its scales with probability exp(-12.5) = 4e-6.
    std::vector<double> sorted = scan.departure;
    const double scale = median(sorted) / std::sqrt(2 * std::log(2.0));
    scan.sigma = scale / std::sqrt(1 + 1.0 / (kNeighbours - kTrimmed));
    scan.rejectAbove = std::max(kRejectSigmas * scale, kMinDeparturePx);
    scan.keepBelow = std::max(kKeepSigmas * scale, kMinDeparturePx);
    for (int i = 0; i < n; i++)
    {
        const bool was = !previous.empty() && previous[i];
        scan.outlier[i] = scan.departure[i] > (was ? scan.keepBelow : scan.rejectAbove);
    }
    return scan;
}

}}} // namespace cv::microdistort::detail
