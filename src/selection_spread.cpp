// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "precomp.hpp"
#include "selection_spread.hpp"
#include "homography.hpp"
#include "polygon_samples.hpp"

namespace cv {
namespace microdistort {
namespace detail {

namespace {

// Grid nodes along the longer side of the ideal frame: the alternatives differ smoothly (in their
// radial profiles, or by lattices of at most 26 columns), so a spacing of 1/32 of the frame
// follows them. Each node costs an inverse of each alternative: on a 19 x 16 thin-plate lattice,
// about 20 ms per alternative for the grid.
const int kNodesPerSide = 33;

// Points of the hull over which an alternative is aligned with the chosen model: 8 parameters.
const int kAlignmentPoints = 512;

// Accuracy (px) of the alternatives' inverses: far below any spread that matters.
const double kInverseTolerance = 1e-5;

/** One alternative's corrections, mapped by the homography that aligns them best (least squares)
    with the chosen ones over `samples`: their distance from the chosen corrections. The two frames
    may differ by tens of pixels (a fine lattice trades with the homographies along a flat valley),
    so the homography is fitted by Gauss-Newton steps, not to first order. */
class AlignedDifference
{
public:
    AlignedDifference(const DistortionModel& chosen, const DistortionModel& alternative,
                      const std::vector<Point2d>& samples)
        : chosen_(chosen), alternative_(alternative)
    {
        std::vector<Point2d> from, to;   // normalised: the alternative's corrections, the chosen ones
        for (const Point2d& u : samples)
        {
            Point2d v;
            if (alternative.inverse(chosen.forward(u), v, 50, kInverseTolerance))
            {
                from.push_back(normalised(v));
                to.push_back(normalised(u));
            }
        }
        for (int iter = 0; iter < kAlignmentSteps; iter++)
        {
            Matx<double, 8, 8> HtH;
            Matx<double, 8, 1> Htr;
            for (size_t i = 0; i < from.size(); i++)
            {
                const Point2d g = applyHomography(G_, from[i]), r = to[i] - g;
                double hx[8], hy[8];
                homographyRows(g, hx, hy);
                for (int a = 0; a < 8; a++)
                {
                    for (int b = 0; b < 8; b++)
                        HtH(a, b) += hx[a] * hx[b] + hy[a] * hy[b];
                    Htr(a) += hx[a] * r.x + hy[a] * r.y;
                }
            }
            // Rank-revealing: the samples may cover a narrow part of the frame.
            Matx<double, 8, 1> h;
            solve(Mat(HtH), Mat(Htr), Mat(h, false), DECOMP_SVD);
            const Matx33d step(1 + h(2), h(3), h(0),
                               h(4), 1 + h(5), h(1),
                               h(6), h(7), 1);
            G_ = step * G_;
            G_ *= 1.0 / G_(2, 2);
        }
    }

    /** Distance (px) at ideal point u; NaN where the alternative has no correction. */
    double at(Point2d u) const
    {
        Point2d v;
        if (!alternative_.inverse(chosen_.forward(u), v, 50, kInverseTolerance))
            return std::numeric_limits<double>::quiet_NaN();
        return norm(applyHomography(G_, normalised(v)) - normalised(u)) * chosen_.scale;
    }

private:
    // Gauss-Newton steps of the alignment: the first leaves about the square of the frames'
    // difference over the frame's size (20 px at 2 000 px: 0.13 px on dot_pattern_01), the second
    // already less than 1e-4 px of it.
    static const int kAlignmentSteps = 4;

    Point2d normalised(Point2d u) const { return (u - chosen_.origin) * (1.0 / chosen_.scale); }

    const DistortionModel& chosen_;
    const DistortionModel& alternative_;
    Matx33d G_ = Matx33d::eye();   // normalised alternative -> chosen corrections
};

} // namespace

SelectionSpread::SelectionSpread(const DistortionModel& chosen, const std::vector<DistortionModel>& alternatives,
                                 const std::vector<Point2d>& hull)
{
    if (alternatives.empty())
        return;
    // The frame an uncertainty map of the image covers; a border point without an inverse says nothing of it.
    chosen.borderIdealBox(box_);
    const double step = std::max(box_.width, box_.height) / (kNodesPerSide - 1);
    const int cols = std::max(2, cvCeil(box_.width / step) + 1), rows = std::max(2, cvCeil(box_.height / step) + 1);
    std::vector<Point2d> nodes;
    for (int j = 0; j < rows; j++)
        for (int i = 0; i < cols; i++)
            nodes.push_back(Point2d(box_.x + box_.width * i / (cols - 1), box_.y + box_.height * j / (rows - 1)));
    std::vector<Point2d> samples = polygonSamples(hull, kAlignmentPoints);
    if (samples.size() < 16)
        samples = nodes;

    grid_ = Mat(rows, cols, CV_64FC1, Scalar(0));
    for (const DistortionModel& alternative : alternatives)
    {
        const AlignedDifference difference(chosen, alternative, samples);
        double* g = grid_.ptr<double>();
        for (size_t k = 0; k < nodes.size(); k++)
        {
            // Where the alternative has no correction it says nothing about the chosen one.
            const double d = difference.at(nodes[k]);
            if (std::isfinite(d))
                g[k] = std::max(g[k], d);
        }
    }
}

SelectionSpread::SelectionSpread(const Mat& grid, const Rect2d& box)
{
    if (grid.empty())
        return;
    CV_Assert(grid.type() == CV_64FC1 && grid.rows >= 2 && grid.cols >= 2 && box.width > 0 && box.height > 0);
    grid_ = grid.clone();
    box_ = box;
}

double SelectionSpread::at(Point2d u) const
{
    if (grid_.empty())
        return 0;
    if (!std::isfinite(u.x) || !std::isfinite(u.y))
        return std::numeric_limits<double>::quiet_NaN();
    const double fx = std::min(std::max((u.x - box_.x) / box_.width, 0.0), 1.0) * (grid_.cols - 1);
    const double fy = std::min(std::max((u.y - box_.y) / box_.height, 0.0), 1.0) * (grid_.rows - 1);
    const int i = std::min((int)fx, grid_.cols - 2), j = std::min((int)fy, grid_.rows - 2);
    const double tx = fx - i, ty = fy - j;
    const double* r0 = grid_.ptr<double>(j);
    const double* r1 = grid_.ptr<double>(j + 1);
    const double top = r0[i] + tx * (r0[i + 1] - r0[i]), bottom = r1[i] + tx * (r1[i + 1] - r1[i]);
    return top + ty * (bottom - top);
}

}}} // namespace cv::microdistort::detail
