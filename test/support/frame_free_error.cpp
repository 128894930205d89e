// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "frame_free_error.hpp"

#include "opencv2/calib3d.hpp"
#include "opencv2/imgproc.hpp"

#include <cmath>

namespace opencv_test {

namespace {

//! Similarity taking the points to centroid 0 and mean distance sqrt(2) (Hartley's normalisation).
cv::Matx33d normalisingTransform(const std::vector<cv::Point2d>& p)
{
    cv::Point2d m(0, 0);
    for (const cv::Point2d& q : p) m += q;
    m *= 1.0 / p.size();
    double meanDist = 0;
    for (const cv::Point2d& q : p) meanDist += cv::norm(q - m);
    meanDist /= p.size();
    CV_Check(meanDist, meanDist > 0, "points must not all coincide");
    const double k = std::sqrt(2.0) / meanDist;
    return cv::Matx33d(k, 0, -k * m.x, 0, k, -k * m.y, 0, 0, 1);
}

double sumSquares(const cv::Matx33d& H, const std::vector<cv::Point2d>& src, const std::vector<cv::Point2d>& dst)
{
    double s = 0;
    for (size_t i = 0; i < src.size(); i++)
    {
        const cv::Point2d r = applyHomography(H, src[i]) - dst[i];
        s += r.dot(r);
    }
    return s;
}

//! DLT: the null vector of the 2N x 9 system of x' x (H x) = 0.
cv::Matx33d dlt(const std::vector<cv::Point2d>& x, const std::vector<cv::Point2d>& y)
{
    cv::Mat A((int)x.size() * 2, 9, CV_64F, cv::Scalar(0));
    for (int i = 0; i < (int)x.size(); i++)
    {
        double* a = A.ptr<double>(2 * i);
        double* b = A.ptr<double>(2 * i + 1);
        const double X = x[i].x, Y = x[i].y, u = y[i].x, v = y[i].y;
        a[0] = X; a[1] = Y; a[2] = 1; a[6] = -u * X; a[7] = -u * Y; a[8] = -u;
        b[3] = X; b[4] = Y; b[5] = 1; b[6] = -v * X; b[7] = -v * Y; b[8] = -v;
    }
    cv::Mat h;
    cv::SVD::solveZ(A, h);
    cv::Matx33d H((const double*)h.data);
    CV_Check(H(2, 2), std::abs(H(2, 2)) > 1e-12, "degenerate homography");
    return H * (1.0 / H(2, 2));
}

} // namespace

cv::Matx33d fitHomographyGeometric(const std::vector<cv::Point2d>& src, const std::vector<cv::Point2d>& dst)
{
    CV_CheckEQ(src.size(), dst.size(), "src and dst must have the same number of points");
    CV_CheckGE(src.size(), (size_t)4, "a homography needs at least 4 points");

    const cv::Matx33d Ts = normalisingTransform(src), Td = normalisingTransform(dst);
    const std::vector<cv::Point2d> x = applyHomography(Ts, src), y = applyHomography(Td, dst);
    cv::Matx33d H = dlt(x, y);

    // Gauss-Newton on h = (h11..h32), h33 = 1. Residual r_i = H(x_i) - y_i in normalised units.
    const int N = (int)x.size();
    double cost = sumSquares(H, x, y);
    for (int it = 0; it < 100; it++)
    {
        cv::Matx<double, 8, 8> JtJ = cv::Matx<double, 8, 8>::zeros();
        cv::Matx<double, 8, 1> Jtr = cv::Matx<double, 8, 1>::zeros();
        for (int i = 0; i < N; i++)
        {
            const double X = x[i].x, Y = x[i].y;
            const double w = H(2, 0) * X + H(2, 1) * Y + 1;
            const double u = (H(0, 0) * X + H(0, 1) * Y + H(0, 2)) / w;
            const double v = (H(1, 0) * X + H(1, 1) * Y + H(1, 2)) / w;
            const cv::Matx<double, 8, 1> ju(X / w, Y / w, 1 / w, 0, 0, 0, -u * X / w, -u * Y / w);
            const cv::Matx<double, 8, 1> jv(0, 0, 0, X / w, Y / w, 1 / w, -v * X / w, -v * Y / w);
            JtJ += ju * ju.t() + jv * jv.t();
            Jtr += ju * (u - y[i].x) + jv * (v - y[i].y);
        }
        cv::Matx<double, 8, 1> step;
        if (!cv::solve(JtJ, -Jtr, step, cv::DECOMP_CHOLESKY))
            cv::solve(JtJ, -Jtr, step, cv::DECOMP_SVD);

        // Step halving guards against divergence. Near the optimum the cost is flat to round-off
        // (a relative 1e-16 change in cost hides a 1e-8 relative change in H), so a step that does
        // not increase the cost beyond round-off is taken, and the step size decides convergence.
        double t = 1;
        cv::Matx33d Hn;
        double newCost = std::numeric_limits<double>::infinity();
        for (int h = 0; h < 10; h++, t *= 0.5)
        {
            Hn = H;
            for (int k = 0; k < 8; k++) Hn.val[k] += t * step(k);
            newCost = sumSquares(Hn, x, y);
            if (newCost <= cost * (1 + 1e-12))
                break;
        }
        if (!(newCost <= cost * (1 + 1e-12)))
            break;
        H = Hn;
        cost = std::min(cost, newCost);
        if (t * cv::norm(step, cv::NORM_INF) <= 1e-14)   // entries are O(1) in normalised coordinates
            break;
    }

    cv::Matx33d Hpx = Td.inv() * H * Ts;
    return Hpx * (1.0 / Hpx(2, 2));
}

FrameFreeError frameFreeError(const std::vector<cv::Point2d>& corrected, const std::vector<cv::Point2d>& ideal,
                              const std::vector<uchar>& insideHull)
{
    CV_CheckEQ(corrected.size(), ideal.size(), "corrected and ideal points must correspond");
    CV_CheckEQ(corrected.size(), insideHull.size(), "one inside-hull flag per point");

    FrameFreeError e;
    e.numAll = (int)corrected.size();
    e.numInside = 0;
    e.numNonFinite = 0;
    std::vector<cv::Point2d> src, dst;
    for (size_t i = 0; i < corrected.size(); i++)
    {
        const bool finite = std::isfinite(corrected[i].x) && std::isfinite(corrected[i].y);
        e.numNonFinite += finite ? 0 : 1;
        if (!insideHull[i])
            continue;
        e.numInside++;
        if (finite)
        {
            src.push_back(corrected[i]);
            dst.push_back(ideal[i]);
        }
    }
    e.homography = fitHomographyGeometric(src, dst);

    double ssIn = 0, ssAll = 0;
    e.maxInside = e.maxAll = 0;
    for (size_t i = 0; i < corrected.size(); i++)
    {
        const double r = cv::norm(applyHomography(e.homography, corrected[i]) - ideal[i]);   // NaN for a non-finite point
        const double ri = std::isfinite(r) ? r : std::numeric_limits<double>::infinity();
        ssAll += ri * ri;
        e.maxAll = std::max(e.maxAll, ri);
        if (insideHull[i])
        {
            ssIn += ri * ri;
            e.maxInside = std::max(e.maxInside, ri);
        }
    }
    e.rmsInside = std::sqrt(ssIn / std::max(e.numInside, 1));
    e.rmsAll = std::sqrt(ssAll / std::max(e.numAll, 1));
    return e;
}

FrameFreeError frameFreeError(const cv::Ptr<cv::microdistort::GenericDistortion>& model, const DenseTestPoints& pts)
{
    CV_Assert(!model.empty());
    std::vector<cv::Point2d> corrected;
    model->undistortPoints(pts.distorted, corrected);
    return frameFreeError(corrected, pts.ideal, pts.insideHull);
}

UncertaintyCoverage uncertaintyCoverage(const cv::Ptr<cv::microdistort::GenericDistortion>& model,
                                        const DenseTestPoints& pts, const cv::Matx33d& homography, cv::Size imageSize)
{
    CV_Assert(!model.empty());
    std::vector<cv::Point2d> corrected;
    model->undistortPoints(pts.distorted, corrected);
    cv::Mat sd;
    model->computeUncertaintyMap(imageSize, sd);
    UncertaintyCoverage c;
    for (size_t i = 0; i < corrected.size(); i++)
    {
        const int x = cvRound(corrected[i].x), y = cvRound(corrected[i].y);
        if (!(x >= 0 && y >= 0 && x < imageSize.width && y < imageSize.height))
            continue;
        const double err = cv::norm(applyHomography(homography, corrected[i]) - pts.ideal[i]);
        const bool ok = std::isfinite(err) && err <= 3.0 * sd.at<float>(y, x);
        c.all++;
        c.coveredAll += ok;
        if (pts.insideHull[i])
        {
            c.inside++;
            c.coveredInside += ok;
        }
    }
    return c;
}

std::string describe(const FrameFreeError& e)
{
    return cv::format("inside hull: rms %.4g max %.4g px (%d pts); all: rms %.4g max %.4g px (%d pts); non-finite %d",
                      e.rmsInside, e.maxInside, e.numInside, e.rmsAll, e.maxAll, e.numAll, e.numNonFinite);
}

} // namespace opencv_test
