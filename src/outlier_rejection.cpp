// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "precomp.hpp"
#include "outlier_rejection.hpp"
#include "nearest_neighbours.hpp"

#include <algorithm>

namespace cv {
namespace microdistort {
namespace detail {

namespace {

// Neighbours whose values predict a node's: a plane through them (residuals) or a quadratic
// (positions) follows a smooth field's gradient and curvature, at the border of the nodes too,
// where they all lie on one side; fitted again without the quarter that fits it worst, so that as
// many other outliers among them do not move it.
const int kPlaneNeighbours = 12, kQuadraticNeighbours = 20;
const double kRejectSigmas = 5, kKeepSigmas = 4;

double median(std::vector<double>& v)
{
    const size_t h = v.size() / 2;
    std::nth_element(v.begin(), v.begin() + h, v.end());
    if (v.size() % 2)
        return v[h];
    return 0.5 * (v[h] + *std::max_element(v.begin(), v.begin() + h));
}

/** A least-squares polynomial of degree 1 or 2 per coordinate through values at points, in
    coordinates centred on a point and scaled to the points' spread; a rank-deficient fit
    (collinear points) takes the minimum-norm solution. */
class LocalPolynomial
{
public:
    LocalPolynomial(const Point2d& centre, const std::vector<Point2d>& q, const std::vector<Vec2d>& r,
                    const std::vector<int>& use, int degree)
        : centre_(centre), terms_(degree == 1 ? 3 : 6)
    {
        spread_ = 0;
        for (int j : use)
            spread_ += cv::norm(q[j] - centre);
        spread_ = std::max(spread_ / use.size(), 1e-12);
        Mat A((int)use.size(), terms_, CV_64F), B((int)use.size(), 2, CV_64F);
        for (int row = 0; row < (int)use.size(); row++)
        {
            monomials(q[use[row]], A.ptr<double>(row));
            B.at<double>(row, 0) = r[use[row]][0];
            B.at<double>(row, 1) = r[use[row]][1];
        }
        solve(A, B, coef_, DECOMP_SVD);
    }

    Vec2d at(const Point2d& p) const
    {
        double m[6];
        monomials(p, m);
        Vec2d v(0, 0);
        for (int t = 0; t < terms_; t++)
            v += m[t] * Vec2d(coef_.at<double>(t, 0), coef_.at<double>(t, 1));
        return v;
    }

private:
    void monomials(const Point2d& p, double* m) const
    {
        const double x = (p.x - centre_.x) / spread_, y = (p.y - centre_.y) / spread_;
        m[0] = 1;
        m[1] = x;
        m[2] = y;
        if (terms_ == 6)
        {
            m[3] = x * x;
            m[4] = x * y;
            m[5] = y * y;
        }
    }

    Point2d centre_;
    int terms_;
    double spread_;
    Mat coef_;
};

/** The indices of all but the `trimmed` largest of `cost`. */
std::vector<int> allButWorst(const std::vector<double>& cost, int trimmed)
{
    std::vector<int> order(cost.size());
    for (size_t j = 0; j < order.size(); j++)
        order[j] = (int)j;
    std::sort(order.begin(), order.end(), [&](int a, int b) { return cost[a] < cost[b]; });
    order.resize(order.size() - trimmed);
    return order;
}

/** The value at p predicted by the neighbours q with values r: a local polynomial through all but
    the `trimmed` it fits worst, twice. Residuals (degree 1) start from all but the `trimmed`
    farthest from their median, which no outlier moves; positions (degree 2) vary across the
    neighbourhood, and start from all but the `trimmed` that a plane through all of them fits
    worst: a plane has too few terms to bend towards an outlier, as a quadratic can. */
Vec2d localPrediction(const Point2d& p, const std::vector<Point2d>& q, const std::vector<Vec2d>& r, int degree,
                      int trimmed)
{
    std::vector<double> cost(r.size(), 0.0);
    std::vector<int> use(r.size());
    for (size_t j = 0; j < r.size(); j++)
        use[j] = (int)j;
    if (degree == 1)
    {
        std::vector<double> xs(r.size()), ys(r.size());
        for (size_t j = 0; j < r.size(); j++)
        {
            xs[j] = r[j][0];
            ys[j] = r[j][1];
        }
        const Vec2d level(median(xs), median(ys));
        for (size_t j = 0; j < r.size(); j++)
            cost[j] = cv::norm(r[j] - level);
        use = allButWorst(cost, trimmed);
    }
    else
    {
        const LocalPolynomial plane(p, q, r, use, 1);
        for (size_t j = 0; j < r.size(); j++)
            cost[j] = cv::norm(r[j] - plane.at(q[j]));
        use = allButWorst(cost, trimmed);
    }
    for (int round = 0; round < 2; round++)
    {
        const LocalPolynomial fit(p, q, r, use, degree);
        for (size_t j = 0; j < r.size(); j++)
            cost[j] = cv::norm(r[j] - fit.at(q[j]));
        use = allButWorst(cost, trimmed);
    }
    return LocalPolynomial(p, q, r, use, degree).at(p);
}

} // namespace

OutlierScan scanOutliers(const std::vector<Point2d>& positions, const std::vector<Vec2d>& values,
                         const std::vector<uchar>& previous, int degree, double minDeparture)
{
    CV_Assert(positions.size() == values.size());
    CV_Assert(previous.empty() || previous.size() == positions.size());
    CV_Assert(degree == 1 || degree == 2);
    const int k = degree == 1 ? kPlaneNeighbours : kQuadraticNeighbours, trimmed = k / 4;
    const int n = (int)positions.size();
    OutlierScan scan;
    scan.outlier.assign(n, 0);
    scan.departure.assign(n, 0.0);
    // Neighbours come from the nodes that were not outliers, so that those do not pull the fits.
    std::vector<uchar> reference(n, 1);
    for (size_t i = 0; i < previous.size(); i++)
        reference[i] = !previous[i];
    if (std::count(reference.begin(), reference.end(), (uchar)1) <= k)
        return scan;
    const std::vector<int> nb = nearestNeighbours(positions, reference, k);
    parallel_for_(Range(0, n), [&](const Range& range) {
        std::vector<Point2d> q(k);
        std::vector<Vec2d> r(k);
        for (int i = range.start; i < range.end; i++)
        {
            for (int j = 0; j < k; j++)
            {
                q[j] = positions[nb[(size_t)i * k + j]];
                r[j] = values[nb[(size_t)i * k + j]];
            }
            scan.departure[i] = cv::norm(values[i] - localPrediction(positions[i], q, r, degree, trimmed));
        }
    });
    // For Gaussian noise of sigma per coordinate the departure is about Rayleigh with scale
    // sigma sqrt(1 + terms / m) (the fit through m nodes adds its own variance), whose median is
    // that scale times sqrt(2 ln 2); it passes 5 of its scales with probability exp(-12.5) = 4e-6.
    std::vector<double> sorted = scan.departure;
    const double scale = median(sorted) / std::sqrt(2 * std::log(2.0));
    scan.sigma = scale / std::sqrt(1 + (degree == 1 ? 3.0 : 6.0) / (k - trimmed));
    scan.rejectAbove = std::max(kRejectSigmas * scale, minDeparture);
    scan.keepBelow = std::max(kKeepSigmas * scale, minDeparture);
    for (int i = 0; i < n; i++)
    {
        const bool was = !previous.empty() && previous[i];
        scan.outlier[i] = scan.departure[i] > (was ? scan.keepBelow : scan.rejectAbove);
    }
    return scan;
}

}}} // namespace cv::microdistort::detail
