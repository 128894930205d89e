// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "precomp.hpp"
#include "opencv2/calib3d.hpp"
#include "opencv2/imgproc.hpp"

#include <numeric>

namespace cv {
namespace microdistort {

namespace {

const int kDetectionAttempts = 3;

/** The board origin marked in the meta data (a white cell with a black dot), else (0, 0). */
Point markedOrigin(const Mat& meta)
{
    for (int r = 0; r < meta.rows; r++)
        for (int c = 0; c < meta.cols; c++)
            if (meta.at<uchar>(r, c) == 4)
                return Point(c, r);
    return Point(0, 0);
}

/** Whether the image about p is an X-junction of a chessboard: on a circle of radius r the grey
    level crosses its mean exactly 4 times, each arc at least a tenth of the circle, with contrast,
    and is the same at opposite points.
    Where a square meets the board's white margin the circle crosses it only twice; the detector,
    allowed to grow the board, takes such points for corners. */
bool isXJunction(const Mat& grey, Point2d p, double r)
{
    const int n = 48;
    std::vector<float> v(n);
    Mat patch;
    for (int k = 0; k < n; k++)
    {
        const double a = 2 * CV_PI * k / n;
        getRectSubPix(grey, Size(1, 1), Point2f((float)(p.x + r * std::cos(a)), (float)(p.y + r * std::sin(a))),
                      patch, CV_32F);
        v[k] = patch.at<float>(0);
    }
    const float mean = std::accumulate(v.begin(), v.end(), 0.f) / n;
    float bright = 0, dark = 0;
    int nBright = 0, start = 0;
    for (int k = 0; k < n; k++)
    {
        if (v[k] > mean) { bright += v[k]; nBright++; }
        else dark += v[k];
        if ((v[k] > mean) != (v[(k + n - 1) % n] > mean))
            start = k;
    }
    if (nBright == 0 || nBright == n)
        return false;
    const float contrast = bright / nBright - dark / (n - nBright);
    // Opposite squares of an X-junction have the same colour; where two squares meet a margin
    // or the background they do not.
    float asymmetry = 0;
    for (int k = 0; k < n / 2; k++)
        asymmetry += std::abs(v[k] - v[k + n / 2]);
    if (contrast < 10 || asymmetry / (n / 2) > 0.3f * contrast)
        return false;
    int crossings = 0, run = 0, shortest = n;
    for (int k = 1; k <= n; k++)
    {
        run++;
        if ((v[(start + k) % n] > mean) != (v[(start + k - 1) % n] > mean))
        {
            crossings++;
            shortest = std::min(shortest, run);
            run = 0;
        }
    }
    return crossings == 4 && shortest >= n / 10;
}

/** Median length of the steps between neighbouring corners (index offset `step`). */
double medianStep(const std::vector<Point2f>& c, const Size& board, Point step)
{
    std::vector<double> d;
    for (int r = 0; r + step.y < board.height; r++)
        for (int k = 0; k + step.x < board.width; k++)
        {
            const Point2f a = c[r * board.width + k], b = c[(r + step.y) * board.width + k + step.x];
            if (std::isfinite(a.x) && std::isfinite(b.x))
                d.push_back(norm(b - a));
        }
    if (d.empty())
        return 0;
    std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
    return d[d.size() / 2];
}

/** Whether the kept corners form the board's own lattice: not a sublattice of it that skips rows
    or columns or runs along the diagonals. On the board the midpoint between neighbouring corners
    lies on the edge between two squares and the centre of a cell inside a square: neither is a
    corner. Points at `offsets` (index units, from each corner) that are corners in more than a
    quarter of the places give a sublattice away; without a single cell of kept corners nothing
    can be checked, and the detection is not taken. */
bool isOwnLattice(const Mat& grey, const std::vector<Point2f>& c, const std::vector<uchar>& keep, const Size& board,
                  double radius)
{
    const Point offsets[3] = { Point(1, 0), Point(0, 1), Point(1, 1) };
    for (const Point& o : offsets)
    {
        int tested = 0, corners = 0;
        for (int r = 0; r + o.y < board.height; r++)
            for (int k = 0; k + o.x < board.width; k++)
            {
                // The corners spanned: two for an edge's midpoint, four for a cell's centre.
                const int i00 = r * board.width + k, i10 = i00 + o.x, i01 = i00 + o.y * board.width, i11 = i01 + o.x;
                if (!keep[i00] || !keep[i10] || !keep[i01] || !keep[i11])
                    continue;
                tested++;
                corners += isXJunction(grey, 0.25 * Point2d(c[i00] + c[i10] + c[i01] + c[i11]), radius) ? 1 : 0;
            }
        if (tested == 0 || 4 * corners > tested)
            return false;
    }
    return true;
}

/** Clears `keep` of corners that fewer than two of their four lattice neighbours confirm: kept
    themselves and, where a neighbour has its opposite kept too, half-way between the two. What the
    X-junction test lets through off the board (texture beyond its margin) has no such support. */
void keepSupported(const std::vector<Point2f>& c, const Size& board, double step, std::vector<uchar>& keep)
{
    const Point dirs[4] = { Point(1, 0), Point(-1, 0), Point(0, 1), Point(0, -1) };
    const auto at = [&](Point q) { return q.y * board.width + q.x; };
    const auto kept = [&](Point q) {
        return q.x >= 0 && q.y >= 0 && q.x < board.width && q.y < board.height && keep[at(q)];
    };
    for (bool changed = true; changed;)
    {
        changed = false;
        for (int i = 0; i < (int)c.size(); i++)
        {
            if (!keep[i])
                continue;
            const Point q(i % board.width, i / board.width);
            int support = 0;
            bool consistent = true;
            for (const Point& d : dirs)
            {
                if (!kept(q + d))
                    continue;
                support++;
                if (kept(q - d) && norm(0.5 * (c[at(q + d)] + c[at(q - d)]) - c[i]) > 0.2 * step)
                    consistent = false;
            }
            if (support < 2 || !consistent)
            {
                keep[i] = 0;
                changed = true;
            }
        }
    }
}

/** The corners of a detection that are corners of the board, with their board coordinates; false
    when the detection is not the board (a sublattice of it). The corners come row by row over the
    whole detected board (meta's size), those the detector could not place as NaN. */
bool boardCorners(const Mat& grey, const Mat& corners, const Mat& meta, bool marked, std::vector<Point2d>& points,
                  std::vector<Vec2i>& indices)
{
    points.clear();
    indices.clear();
    if (meta.empty() || (int)corners.total() != meta.rows * meta.cols)
        return false;
    const std::vector<Point2f> c = corners.reshape(2, (int)corners.total());
    const Size board(meta.cols, meta.rows);
    const double step = std::min(medianStep(c, board, Point(1, 0)), medianStep(c, board, Point(0, 1)));
    const double radius = 0.3 * step;
    if (!(radius > 1))
        return false;
    // A corner whose neighbourhood the image border cuts is biased, as a clipped dot is.
    const double margin = 0.5 * step;
    const Rect2d inside(margin, margin, grey.cols - 1 - 2 * margin, grey.rows - 1 - 2 * margin);
    std::vector<uchar> keep(c.size(), 0);
    for (size_t i = 0; i < c.size(); i++)
        keep[i] = inside.contains(Point2d(c[i])) && isXJunction(grey, Point2d(c[i]), radius);
    keepSupported(c, board, step, keep);
    if (!isOwnLattice(grey, c, keep, board, radius))
        return false;
    const Point origin = marked ? markedOrigin(meta) : Point(0, 0);
    for (size_t i = 0; i < c.size(); i++)
        if (keep[i])
        {
            points.push_back(Point2d(c[i]));
            indices.push_back(Vec2i((int)i % board.width - origin.x, (int)i / board.width - origin.y));
        }
    return true;
}

} // namespace

int findChessboardGrid(InputArray image, Size patternSize, OutputArray imagePoints, OutputArray gridIndices, int flags)
{
    CV_CheckGE(patternSize.width, 3, "patternSize: at least 3 inner corners per row");
    CV_CheckGE(patternSize.height, 3, "patternSize: at least 3 inner corners per column");
    Mat grey;
    if (image.channels() == 1)
        grey = image.getMat();
    else
        cvtColor(image, grey, COLOR_BGR2GRAY);
    // Growing a board beyond patternSize needs the exhaustive search's larger budget of points.
    // The detector, parallel inside, does not always return the same board, and sometimes one
    // that skips rows: such a detection is refused and the detector asked again.
    std::vector<Point2d> points;
    std::vector<Vec2i> indices;
    for (int attempt = 0; attempt < kDetectionAttempts; attempt++)
    {
        Mat corners, meta;
        if (!findChessboardCornersSB(grey, patternSize, corners, flags | CALIB_CB_LARGER | CALIB_CB_EXHAUSTIVE, meta))
            break;
        if (boardCorners(grey, corners, meta, (flags & CALIB_CB_MARKER) != 0, points, indices))
            break;
    }
    Mat(points, true).reshape(2, (int)points.size()).copyTo(imagePoints);
    Mat(indices, true).reshape(2, (int)indices.size()).copyTo(gridIndices);
    return (int)points.size();
}

}} // namespace cv::microdistort
