// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// Sub-pixel dot centres: illumination-normalised centroids (refineDotCenters, detection.hpp).

#include "precomp.hpp"
#include "input_points.hpp"

namespace cv {
namespace microdistort {

namespace {

/** One dot's windows, px: the centroid disc and the background ring (see detection.hpp). */
struct DotWindows
{
    double disc, ringInner, ringOuter;
    explicit DotWindows(double r) : disc(1.25 * r + 2), ringInner(1.25 * r + 2.5), ringOuter(1.65 * r + 5) {}
};

/** Refines one centre in place; false (c unchanged) when it cannot. */
template <typename T>
bool refineOne(const Mat& img, Point2d& c, double radius, double sign, const TermCriteria& crit)
{
    const DotWindows win(radius);
    const bool byCount = (crit.type & TermCriteria::COUNT) != 0, byEps = (crit.type & TermCriteria::EPS) != 0;
    const int maxIter = byCount ? crit.maxCount : 100;
    const double eps = byEps ? crit.epsilon : 0.0;
    const double minContrast = 0.05, ringIn2 = win.ringInner * win.ringInner, ringOut2 = win.ringOuter * win.ringOuter;
    const double discInner2 = (win.disc - 0.5) * (win.disc - 0.5), discOuter2 = (win.disc + 0.5) * (win.disc + 0.5);
    const double dotArea = CV_PI * radius * radius;
    Point2d p = c;
    for (int it = 0; it < maxIter; it++)
    {
        const int x0 = cvFloor(p.x - win.ringOuter), x1 = cvCeil(p.x + win.ringOuter);
        const int y0 = cvFloor(p.y - win.ringOuter), y1 = cvCeil(p.y + win.ringOuter);
        if (x0 < 0 || y0 < 0 || x1 >= img.cols || y1 >= img.rows)
            return false;

        // Background b = b0 + bx dx + by dy over the ring (dx, dy in units of the ring radius).
        Matx33d A = Matx33d::zeros();
        Vec3d rhs(0, 0, 0);
        for (int y = y0; y <= y1; y++)
        {
            const T* row = img.ptr<T>(y);
            const double dy = y - p.y;
            for (int x = x0; x <= x1; x++)
            {
                const double dx = x - p.x, d2 = dx * dx + dy * dy;
                if (d2 < ringIn2 || d2 > ringOut2)
                    continue;
                const Vec3d f(1, dx / win.ringOuter, dy / win.ringOuter);
                A += f * f.t();
                rhs += f * (double)row[x];
            }
        }
        Vec3d b;
        if (!solve(A, rhs, b, DECOMP_CHOLESKY))
            return false;
        // The plane must be positive over the whole disc for 1 - I / b to mean contrast.
        const double slope = std::hypot(b[1], b[2]) * win.disc / win.ringOuter;
        if (b[0] - slope <= 0)
            return false;

        // Centroid of w over the disc, about p. Each pixel counts with the part of it inside the
        // disc (to first order), so the window's own centroid is p wherever p is within a pixel:
        // a hard window's pixel set is lopsided by up to ~0.05 px, which the residual w out there
        // (blur tails, the background's noise) would turn into a bias.
        double sw = 0, swx = 0, swy = 0;
        for (int y = y0; y <= y1; y++)
        {
            const T* row = img.ptr<T>(y);
            const double dy = y - p.y;
            for (int x = x0; x <= x1; x++)
            {
                const double dx = x - p.x, d2 = dx * dx + dy * dy;
                if (d2 >= discOuter2)
                    continue;
                const double share = d2 <= discInner2 ? 1.0 : win.disc + 0.5 - std::sqrt(d2);
                const double bg = b[0] + (b[1] * dx + b[2] * dy) / win.ringOuter;
                const double w = share * sign * (1.0 - (double)row[x] / bg);
                sw += w;
                swx += w * dx;
                swy += w * dy;
            }
        }
        if (!(sw > minContrast * dotArea))
            return false;
        const Point2d step(swx / sw, swy / sw);
        p += step;
        if (cv::norm(p - c) > 0.5 * radius)
            return false;
        if (cv::norm(step) < eps)
            break;
    }
    c = p;
    return true;
}

} // namespace

int refineDotCenters(InputArray _image, InputOutputArray _centers, double radius, int polarity,
                     TermCriteria criteria, OutputArray _status)
{
    CV_INSTRUMENT_REGION();
    const Mat img = _image.getMat();
    CV_CheckEQ(img.channels(), 1, "refineDotCenters: the image must be single-channel");
    CV_Check(img.depth(), img.depth() == CV_8U || img.depth() == CV_16U || img.depth() == CV_32F,
             "refineDotCenters: the image must be CV_8U, CV_16U or CV_32F");
    CV_Check(radius, radius >= 1 && radius < 0.5 * std::max(img.cols, img.rows),
             "refineDotCenters: the dot radius must be at least 1 px and smaller than the image");
    CV_Check(polarity, polarity == DOTS_DARK || polarity == DOTS_BRIGHT,
             "refineDotCenters: polarity must be DOTS_DARK or DOTS_BRIGHT");
    CV_Check(criteria.type, (criteria.type & (TermCriteria::COUNT | TermCriteria::EPS)) != 0,
             "refineDotCenters: criteria must set COUNT and/or EPS");
    CV_Check(criteria.maxCount, !(criteria.type & TermCriteria::COUNT) || criteria.maxCount > 0,
             "refineDotCenters: criteria.maxCount must be positive");
    CV_Check(criteria.epsilon, !(criteria.type & TermCriteria::EPS) || criteria.epsilon >= 0,
             "refineDotCenters: criteria.epsilon must not be negative");

    Mat points = _centers.getMat();
    if (points.empty())
    {
        if (_status.needed())
            _status.release();
        return 0;
    }
    // The caller's array itself when it is continuous CV_64F, else a double copy written back below.
    Mat pts = detail::pointsAsDouble(points, "centers");
    const int n = pts.rows;
    Point2d* refined = pts.ptr<Point2d>();
    std::vector<uchar> ok(n, 0);
    const double sign = polarity == DOTS_DARK ? 1.0 : -1.0;

    parallel_for_(Range(0, n), [&](const Range& range) {
        for (int i = range.start; i < range.end; i++)
        {
            Point2d& c = refined[i];
            if (!std::isfinite(c.x) || !std::isfinite(c.y))
                continue;
            bool done = false;
            switch (img.depth())
            {
            case CV_8U:  done = refineOne<uchar>(img, c, radius, sign, criteria); break;
            case CV_16U: done = refineOne<ushort>(img, c, radius, sign, criteria); break;
            default:     done = refineOne<float>(img, c, radius, sign, criteria); break;
            }
            ok[i] = done ? 1 : 0;
        }
    });

    if (pts.data != points.data)
        pts.reshape(points.channels(), points.rows).convertTo(points, points.depth());
    if (_status.needed())
        Mat(ok).copyTo(_status);
    return countNonZero(ok);
}

}} // namespace cv::microdistort
