// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "precomp.hpp"
#include "target_structure.hpp"

#include <Eigen/Dense>
#include <numeric>

namespace cv {
namespace microdistort {
namespace detail {

namespace {

const int kMinGroupNodes = 5;
const int kMinGroups = 3;
// Backfitting sweeps of the two-way layout; each shrinks the change by the rows' and columns'
// overlap, which for a lattice seen whole is gone after one sweep.
const int kSweeps = 20;
// What varies smoothly from row to row (or column to column) may be the lens's, or a target that
// is not flat: only the offsets' departure from a cubic in the row's (column's) place counts.
const int kTrendDegree = 3;

/** Group index of every node of one view by equal coordinates `axis` (0: x, a column; 1: y, a
    row), equal within a millionth of the target's extent, numbered from firstGroup in increasing
    coordinate; appends each group's coordinate to coords. */
void groupView(const std::vector<Point2d>& target, int axis, int firstGroup, std::vector<int>& group,
               std::vector<double>& coords)
{
    const auto coord = [&](int i) { return axis == 0 ? target[i].x : target[i].y; };
    std::vector<int> order(target.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return coord(a) < coord(b); });
    const double extent = order.empty() ? 0 : coord(order.back()) - coord(order.front());
    const double tol = 1e-6 * extent;
    group.assign(target.size(), -1);
    int g = firstGroup;
    for (size_t s = 0; s < order.size(); g++)
    {
        size_t e = s + 1;
        while (e < order.size() && coord(order[e]) - coord(order[e - 1]) <= tol)
            e++;
        for (size_t k = s; k < e; k++)
            group[order[k]] = g;
        coords.push_back(coord(order[s]));
        s = e;
    }
}

/** Rows (axis 1) or columns (axis 0) of every view: each node's group (-1 in one of fewer than
    kMinGroupNodes used nodes), and each group's view and target coordinate. */
struct Groups
{
    std::vector<int> ofNode;
    std::vector<int> view;
    std::vector<double> coord;
    int size() const { return (int)view.size(); }
};

Groups groupNodes(const std::vector<ViewData>& views, const std::vector<uchar>& outlier, int axis)
{
    std::vector<int> all;
    std::vector<double> coords;
    std::vector<int> viewOf;
    for (size_t v = 0; v < views.size(); v++)
    {
        std::vector<int> g;
        groupView(views[v].target, axis, (int)coords.size(), g, coords);
        all.insert(all.end(), g.begin(), g.end());
        viewOf.resize(coords.size(), (int)v);
    }
    std::vector<int> count(coords.size(), 0), renumber(coords.size(), -1);
    for (size_t k = 0; k < all.size(); k++)
        count[all[k]] += !outlier[k];
    Groups out;
    for (size_t g = 0; g < coords.size(); g++)
        if (count[g] >= kMinGroupNodes)
        {
            renumber[g] = out.size();
            out.view.push_back(viewOf[g]);
            out.coord.push_back(coords[g]);
        }
    for (int g : all)
        out.ofNode.push_back(renumber[g]);
    return out;
}

/** Removes from the offsets of each view's groups their weighted least-squares polynomial of
    kTrendDegree in the group's coordinate; returns the degrees of freedom left. */
int removeTrends(const Groups& groups, int numViews, const std::vector<int>& count, std::vector<Vec2d>& offset)
{
    int dof = 0;
    for (int v = 0; v < numViews; v++)
    {
        std::vector<int> members;
        for (int g = 0; g < groups.size(); g++)
            if (groups.view[g] == v)
                members.push_back(g);
        if (members.empty())
            continue;
        const int terms = std::min((int)members.size(), kTrendDegree + 1);
        const double lo = groups.coord[members.front()], hi = groups.coord[members.back()];
        const double mid = 0.5 * (lo + hi), half = std::max(0.5 * (hi - lo), 1e-300);
        Eigen::MatrixXd A((int)members.size(), terms), B((int)members.size(), 2);
        for (size_t r = 0; r < members.size(); r++)
        {
            const int g = members[r];
            const double w = std::sqrt((double)count[g]), t = (groups.coord[g] - mid) / half;
            double p = w;
            for (int c = 0; c < terms; c++, p *= t)
                A((int)r, c) = p;
            B((int)r, 0) = w * offset[g][0];
            B((int)r, 1) = w * offset[g][1];
        }
        // Rank-revealing: a view's rows may all but coincide in weight with few nodes each.
        const Eigen::MatrixXd fit = A * A.colPivHouseholderQr().solve(B);
        for (size_t r = 0; r < members.size(); r++)
        {
            const int g = members[r];
            if (count[g] > 0)
                offset[g] -= Vec2d(fit((int)r, 0), fit((int)r, 1)) / std::sqrt((double)count[g]);
        }
        dof += (int)members.size() - terms;
    }
    return dof;
}

/** Per-group means of value - other[group2] over the nodes in `used`. */
void groupMeans(const std::vector<Vec2d>& value, const std::vector<int>& group, int numGroups,
                const std::vector<Vec2d>& other, const std::vector<int>& group2, const std::vector<int>& used,
                std::vector<Vec2d>& mean)
{
    mean.assign(numGroups, Vec2d());
    std::vector<int> count(numGroups, 0);
    for (int k : used)
    {
        mean[group[k]] += value[k] - other[group2[k]];
        count[group[k]]++;
    }
    for (int g = 0; g < numGroups; g++)
        if (count[g] > 0)
            mean[g] *= 1.0 / count[g];
}

} // namespace

TargetStructure measureTargetStructure(const std::vector<ViewData>& views, const std::vector<Vec2d>& residuals,
                                       const std::vector<uchar>& outlier)
{
    CV_CheckEQ(residuals.size(), outlier.size(), "one outlier flag per residual");
    TargetStructure out;
    const Groups rows = groupNodes(views, outlier, 1), cols = groupNodes(views, outlier, 0);
    CV_CheckEQ(rows.ofNode.size(), residuals.size(), "one residual per node of the views");
    const std::vector<int>& row = rows.ofNode;
    const std::vector<int>& col = cols.ofNode;
    std::vector<int> used, rowCount(rows.size(), 0), colCount(cols.size(), 0);
    for (size_t k = 0; k < residuals.size(); k++)
        if (!outlier[k] && row[k] >= 0 && col[k] >= 0)
        {
            used.push_back((int)k);
            rowCount[row[k]]++;
            colCount[col[k]]++;
        }
    if (rows.size() < kMinGroups || cols.size() < kMinGroups || (int)used.size() <= 2 * (rows.size() + cols.size()))
        return out;

    std::vector<Vec2d> rowOffset(rows.size()), colOffset(cols.size());
    for (int sweep = 0; sweep < kSweeps; sweep++)
    {
        groupMeans(residuals, row, rows.size(), colOffset, col, used, rowOffset);
        groupMeans(residuals, col, cols.size(), rowOffset, row, used, colOffset);
    }
    double scatter = 0;
    for (int k : used)
    {
        const Vec2d e = residuals[k] - rowOffset[row[k]] - colOffset[col[k]];
        scatter += e.dot(e);
    }
    // Each view's rows and columns share one free offset; the trends take kTrendDegree + 1 more each.
    const int n = (int)used.size();
    const int free = rows.size() + cols.size() - (int)views.size();
    if (n <= free)
        return out;
    const double s2 = scatter / (2.0 * (n - free));
    const int dof = removeTrends(rows, (int)views.size(), rowCount, rowOffset) +
                      removeTrends(cols, (int)views.size(), colCount, colOffset);
    double explained = 0;
    for (int k : used)
    {
        const Vec2d offset = rowOffset[row[k]] + colOffset[col[k]];
        explained += offset.dot(offset);
        out.offsetMax = std::max(out.offsetMax, cv::norm(offset));
    }
    out.rows = rows.size();
    out.columns = cols.size();
    out.nodes = n;
    out.offsetRms = std::sqrt(std::max(0.0, explained - 2.0 * dof * s2) / n);
    out.scatter = std::sqrt(2 * s2);
    return out;
}

}}} // namespace cv::microdistort::detail
