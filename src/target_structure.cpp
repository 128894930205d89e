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
// Nominal coordinates closer than this share of the target's extent are one row (column).
const double kGroupTolerance = 1e-6;
// Folds of the check that estimated offsets predict held-out nodes.
const int kOffsetFolds = 5;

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
    const double tol = kGroupTolerance * extent;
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

/** Groups of every node by `axis` with at least kMinGroupNodes used nodes: of each view apart
    (perView), or of all views pooled, as one target seen several times (view 0 for every group). */
Groups groupNodes(const std::vector<ViewData>& views, const std::vector<uchar>& outlier, int axis, bool perView)
{
    std::vector<int> all;
    std::vector<double> coords;
    std::vector<int> viewOf;
    if (perView)
        for (size_t v = 0; v < views.size(); v++)
        {
            std::vector<int> g;
            groupView(views[v].target, axis, (int)coords.size(), g, coords);
            all.insert(all.end(), g.begin(), g.end());
            viewOf.resize(coords.size(), (int)v);
        }
    else
    {
        std::vector<Point2d> pooled;
        for (const ViewData& v : views)
            pooled.insert(pooled.end(), v.target.begin(), v.target.end());
        groupView(pooled, axis, 0, all, coords);
        viewOf.resize(coords.size(), 0);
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

/** The rows and columns of the nodes, and the additive two-way layout fitted to some of them. */
struct TwoWay
{
    Groups rows, cols;
    std::vector<Vec2d> rowOffset, colOffset;

    /** Fits the offsets to value over the nodes in `used` (all in a row and a column). */
    void fit(const std::vector<Vec2d>& value, const std::vector<int>& used)
    {
        rowOffset.assign(rows.size(), Vec2d());
        colOffset.assign(cols.size(), Vec2d());
        for (int sweep = 0; sweep < kSweeps; sweep++)
        {
            groupMeans(value, rows.ofNode, rows.size(), colOffset, cols.ofNode, used, rowOffset);
            groupMeans(value, cols.ofNode, cols.size(), rowOffset, rows.ofNode, used, colOffset);
        }
    }
    /** Removes the smooth trends from the offsets (weighted by the nodes in `used`); returns the
        degrees of freedom left. */
    int removeSmoothTrends(const std::vector<int>& used, int numViews)
    {
        std::vector<int> rowCount(rows.size(), 0), colCount(cols.size(), 0);
        for (int k : used)
        {
            rowCount[rows.ofNode[k]]++;
            colCount[cols.ofNode[k]]++;
        }
        return removeTrends(rows, numViews, rowCount, rowOffset) + removeTrends(cols, numViews, colCount, colOffset);
    }
    Vec2d at(int k) const { return rowOffset[rows.ofNode[k]] + colOffset[cols.ofNode[k]]; }
};

/** The rows and columns of the views' nodes (of each view apart, or pooled: groupNodes()) into
    layout, and the used nodes (outlier 0) that lie in one of each into used; false when they are
    too few to fit the layout to. */
bool makeLayout(const std::vector<ViewData>& views, const std::vector<Vec2d>& residuals,
                const std::vector<uchar>& outlier, bool perView, TwoWay& layout, std::vector<int>& used)
{
    CV_CheckEQ(residuals.size(), outlier.size(), "one outlier flag per residual");
    layout.rows = groupNodes(views, outlier, 1, perView);
    layout.cols = groupNodes(views, outlier, 0, perView);
    CV_CheckEQ(layout.rows.ofNode.size(), residuals.size(), "one residual per node of the views");
    used.clear();
    for (size_t k = 0; k < outlier.size(); k++)
        if (!outlier[k] && layout.rows.ofNode[k] >= 0 && layout.cols.ofNode[k] >= 0)
            used.push_back((int)k);
    const int groups = layout.rows.size() + layout.cols.size();
    return layout.rows.size() >= kMinGroups && layout.cols.size() >= kMinGroups && (int)used.size() > 2 * groups;
}

} // namespace

TargetStructure measureTargetStructure(const std::vector<ViewData>& views, const std::vector<Vec2d>& residuals,
                                       const std::vector<uchar>& outlier)
{
    TargetStructure out;
    TwoWay layout;
    std::vector<int> used;
    if (!makeLayout(views, residuals, outlier, true, layout, used))
        return out;
    const int numRows = layout.rows.size(), numCols = layout.cols.size();

    layout.fit(residuals, used);
    double scatter = 0;
    for (int k : used)
    {
        const Vec2d e = residuals[k] - layout.at(k);
        scatter += e.dot(e);
    }
    // Each view's rows and columns share one free offset; the trends take kTrendDegree + 1 more each.
    const int n = (int)used.size();
    const int free = numRows + numCols - (int)views.size();
    if (n <= free)
        return out;
    const double s2 = scatter / (2.0 * (n - free));
    const int dof = layout.removeSmoothTrends(used, (int)views.size());
    double explained = 0;
    for (int k : used)
    {
        const Vec2d offset = layout.at(k);
        explained += offset.dot(offset);
        out.offsetMax = std::max(out.offsetMax, cv::norm(offset));
    }
    out.rows = numRows;
    out.columns = numCols;
    out.nodes = n;
    out.offsetRms = std::sqrt(std::max(0.0, explained - 2.0 * dof * s2) / n);
    out.scatter = std::sqrt(2 * s2);
    return out;
}

TargetOffsets estimateTargetOffsets(const std::vector<ViewData>& views, const std::vector<Vec2d>& residuals,
                                    const std::vector<uchar>& outlier, double minGain)
{
    TwoWay layout;
    std::vector<int> used;
    if (!makeLayout(views, residuals, outlier, false, layout, used))
        return TargetOffsets();

    // Offsets fitted without a fold must predict its nodes' residuals, by a clear margin over
    // predicting none: noise alone makes them predict worse.
    double with = 0, without = 0;
    for (int fold = 0; fold < kOffsetFolds; fold++)
    {
        std::vector<int> train, test;
        for (size_t i = 0; i < used.size(); i++)
            ((int)(i % kOffsetFolds) == fold ? test : train).push_back(used[i]);
        layout.fit(residuals, train);
        layout.removeSmoothTrends(train, 1);
        for (int k : test)
        {
            const Vec2d e = residuals[k] - layout.at(k);
            with += e.dot(e);
            without += residuals[k].dot(residuals[k]);
        }
    }
    if (!(with < (1 - minGain) * without))
        return TargetOffsets();

    layout.fit(residuals, used);
    layout.removeSmoothTrends(used, 1);
    TargetOffsets out;
    out.rowY = layout.rows.coord;
    out.rowOffset = layout.rowOffset;
    out.columnX = layout.cols.coord;
    out.columnOffset = layout.colOffset;
    const double lo = std::min(out.rowY.front(), out.columnX.front());
    const double hi = std::max(out.rowY.back(), out.columnX.back());
    out.tolerance = kGroupTolerance * (hi - lo);
    return out;
}

}}} // namespace cv::microdistort::detail
