// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "anchors.hpp"

#include "opencv2/calib3d.hpp"
#include "opencv2/core/utility.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <limits>

namespace opencv_test {

Anchor::~Anchor() {}

namespace {

//! Affine map of the nodes' bounding box onto [-1, 1]^2: keeps polynomial and TPS systems well scaled.
struct BoxNormalisation
{
    cv::Point2d centre, halfExtent;

    void fit(const std::vector<cv::Point2d>& p)
    {
        CV_CheckGE(p.size(), (size_t)3, "at least 3 nodes are needed");
        cv::Point2d lo = p[0], hi = p[0];
        for (const cv::Point2d& q : p)
        {
            lo = cv::Point2d(std::min(lo.x, q.x), std::min(lo.y, q.y));
            hi = cv::Point2d(std::max(hi.x, q.x), std::max(hi.y, q.y));
        }
        CV_Check(hi.x - lo.x, hi.x > lo.x && hi.y > lo.y, "nodes must span a 2-D region");
        centre = 0.5 * (lo + hi);
        halfExtent = 0.5 * (hi - lo);
    }

    cv::Point2d operator()(cv::Point2d q) const
    {
        return cv::Point2d((q.x - centre.x) / halfExtent.x, (q.y - centre.y) / halfExtent.y);
    }
};

class OpenCVAnchor : public Anchor
{
public:
    OpenCVAnchor(int numCoefficients, bool defaultCriteria) : n_(numCoefficients), defaultCriteria_(defaultCriteria), rms_(0)
    {
        CV_Check(n_, n_ == 5 || n_ == 8 || n_ == 12 || n_ == 14, "OpenCV's models have 5, 8, 12 or 14 coefficients");
    }

    std::string name() const CV_OVERRIDE { return cv::format("opencv%d%s", n_, defaultCriteria_ ? "-5it" : ""); }
    AnchorFamily family() const CV_OVERRIDE
    {
        return defaultCriteria_ ? ANCHOR_FAMILY_OPENCV_DEFAULT_UNDISTORT : ANCHOR_FAMILY_OPENCV;
    }

    void fit(const std::vector<cv::Point2d>& objectPoints, const std::vector<cv::Point2d>& imagePoints,
             cv::Size imageSize) CV_OVERRIDE
    {
        CV_CheckEQ(objectPoints.size(), imagePoints.size(), "one image point per object point");
        std::vector<std::vector<cv::Point3f>> obj(1);
        std::vector<std::vector<cv::Point2f>> img(1);
        for (size_t i = 0; i < objectPoints.size(); i++)
        {
            obj[0].push_back(cv::Point3f((float)objectPoints[i].x, (float)objectPoints[i].y, 0.f));
            img[0].push_back(cv::Point2f((float)imagePoints[i].x, (float)imagePoints[i].y));
        }
        const double f = 2.0 * std::max(imageSize.width, imageSize.height);
        K_ = (cv::Mat_<double>(3, 3) << f, 0, 0.5 * (imageSize.width - 1), 0, f, 0.5 * (imageSize.height - 1), 0, 0, 1);
        dist_ = cv::Mat::zeros(1, n_, CV_64F);
        int flags = cv::CALIB_USE_INTRINSIC_GUESS | cv::CALIB_FIX_FOCAL_LENGTH | cv::CALIB_FIX_ASPECT_RATIO;
        if (n_ >= 8)  flags |= cv::CALIB_RATIONAL_MODEL;
        if (n_ >= 12) flags |= cv::CALIB_THIN_PRISM_MODEL;
        if (n_ >= 14) flags |= cv::CALIB_TILTED_MODEL;
        std::vector<cv::Mat> rvecs, tvecs;
        rms_ = cv::calibrateCamera(obj, img, imageSize, K_, dist_, rvecs, tvecs, flags,
                                   cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 1000, DBL_EPSILON));
    }

    std::vector<cv::Point2d> correct(const std::vector<cv::Point2d>& distorted) const CV_OVERRIDE
    {
        CV_Assert(!K_.empty());
        std::vector<cv::Point2d> out;
        if (defaultCriteria_)
            cv::undistortPoints(distorted, out, K_, dist_, cv::noArray(), K_);
        else
            cv::undistortPoints(distorted, out, K_, dist_, cv::noArray(), K_,
                                cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 500, 1e-14));
        return out;
    }

    std::string fitSummary() const CV_OVERRIDE
    {
        return cv::format("node rms %.4f px, c = (%.1f, %.1f)", rms_, K_.at<double>(0, 2), K_.at<double>(1, 2));
    }

private:
    int n_;
    bool defaultCriteria_;
    double rms_;
    cv::Mat K_, dist_;
};

//! Monomials x^i y^j, i + j <= order, graded.
void monomials(cv::Point2d p, int order, double* out)
{
    int k = 0;
    for (int d = 0; d <= order; d++)
        for (int j = 0; j <= d; j++)
            out[k++] = std::pow(p.x, d - j) * std::pow(p.y, j);
}

class PolynomialAnchor : public Anchor
{
public:
    explicit PolynomialAnchor(int order) : order_(order), rms_(0)
    {
        CV_CheckGE(order_, 1, "polynomial order must be at least 1");
    }

    std::string name() const CV_OVERRIDE { return cv::format("poly%d", order_); }
    AnchorFamily family() const CV_OVERRIDE { return ANCHOR_FAMILY_POLYNOMIAL; }

    void fit(const std::vector<cv::Point2d>& objectPoints, const std::vector<cv::Point2d>& imagePoints,
             cv::Size) CV_OVERRIDE
    {
        CV_CheckEQ(objectPoints.size(), imagePoints.size(), "one image point per object point");
        const int terms = (order_ + 1) * (order_ + 2) / 2;
        CV_CheckGE((int)imagePoints.size(), terms, "too few nodes for the polynomial order");
        norm_.fit(imagePoints);
        const int N = (int)imagePoints.size();
        cv::Mat A(N, terms, CV_64F), T(N, 2, CV_64F);
        for (int i = 0; i < N; i++)
        {
            monomials(norm_(imagePoints[i]), order_, A.ptr<double>(i));
            T.at<double>(i, 0) = objectPoints[i].x;
            T.at<double>(i, 1) = objectPoints[i].y;
        }
        CV_Assert(cv::solve(A, T, coef_, cv::DECOMP_QR));
        rms_ = cv::norm(A * coef_ - T, cv::NORM_L2) / std::sqrt((double)N);
    }

    std::vector<cv::Point2d> correct(const std::vector<cv::Point2d>& distorted) const CV_OVERRIDE
    {
        CV_Assert(!coef_.empty());
        std::vector<cv::Point2d> out(distorted.size());
        std::vector<double> m(coef_.rows);
        for (size_t i = 0; i < distorted.size(); i++)
        {
            monomials(norm_(distorted[i]), order_, m.data());
            double x = 0, y = 0;
            for (int k = 0; k < coef_.rows; k++)
            {
                x += m[k] * coef_.at<double>(k, 0);
                y += m[k] * coef_.at<double>(k, 1);
            }
            out[i] = cv::Point2d(x, y);
        }
        return out;
    }

    std::string fitSummary() const CV_OVERRIDE
    {
        return cv::format("%d terms, node rms %.3g target units", coef_.rows, rms_);
    }

private:
    int order_;
    double rms_;
    BoxNormalisation norm_;
    cv::Mat coef_;   // terms x 2
};

//! r^2 log r from r^2.
double tpsPhi(double r2) { return r2 > 0 ? 0.5 * r2 * std::log(r2) : 0.0; }

//! Applies the Householder reflection I - 2 v v^T (|v| = 1, zero above row k) to the rows of M from the left.
void reflectRows(const cv::Mat& v, int k, cv::Mat& M)
{
    for (int c = 0; c < M.cols; c++)
    {
        double s = 0;
        for (int r = k; r < M.rows; r++) s += v.at<double>(r) * M.at<double>(r, c);
        for (int r = k; r < M.rows; r++) M.at<double>(r, c) -= 2 * s * v.at<double>(r);
    }
}

class ThinPlateAnchor : public Anchor
{
public:
    explicit ThinPlateAnchor(bool gcv) : gcv_(gcv), lambda_(0), lambdaRel_(0), dof_(0) {}

    std::string name() const CV_OVERRIDE { return gcv_ ? "tps-gcv" : "tps"; }
    AnchorFamily family() const CV_OVERRIDE { return ANCHOR_FAMILY_TPS; }

    void fit(const std::vector<cv::Point2d>& objectPoints, const std::vector<cv::Point2d>& imagePoints,
             cv::Size) CV_OVERRIDE
    {
        CV_CheckEQ(objectPoints.size(), imagePoints.size(), "one image point per object point");
        const int N = (int)imagePoints.size();
        CV_CheckGE(N, 4, "thin-plate spline needs at least 4 nodes");
        norm_.fit(imagePoints);
        centres_.resize(N);
        for (int i = 0; i < N; i++) centres_[i] = norm_(imagePoints[i]);

        cv::Mat Phi(N, N, CV_64F), P(N, 3, CV_64F), Y(N, 2, CV_64F);
        for (int i = 0; i < N; i++)
        {
            for (int j = 0; j < N; j++)
            {
                const cv::Point2d d = centres_[i] - centres_[j];
                Phi.at<double>(i, j) = tpsPhi(d.dot(d));
            }
            P.at<double>(i, 0) = 1; P.at<double>(i, 1) = centres_[i].x; P.at<double>(i, 2) = centres_[i].y;
            Y.at<double>(i, 0) = objectPoints[i].x; Y.at<double>(i, 1) = objectPoints[i].y;
        }

        // Q = H0 H1 H2 from the Householder QR of P; its last N - 3 columns Q2 span the weights that
        // satisfy the side conditions P^T w = 0. In that basis the problem is (B + lambda I) g = Q2^T y
        // with B = Q2^T Phi Q2 positive definite (TPS is conditionally positive definite of order 2).
        std::vector<cv::Mat> v(3);
        cv::Mat R = P.clone();
        for (int k = 0; k < 3; k++)
        {
            v[k] = cv::Mat::zeros(N, 1, CV_64F);
            double norm2 = 0;
            for (int r = k; r < N; r++) norm2 += R.at<double>(r, k) * R.at<double>(r, k);
            const double alpha = R.at<double>(k, k) >= 0 ? -std::sqrt(norm2) : std::sqrt(norm2);
            for (int r = k; r < N; r++) v[k].at<double>(r) = R.at<double>(r, k);
            v[k].at<double>(k) -= alpha;
            const double vn = cv::norm(v[k]);
            CV_Check(vn, vn > 0, "degenerate node layout for the thin-plate spline");
            v[k] /= vn;
            reflectRows(v[k], k, R);
        }
        cv::Mat M = Phi.clone(), Qty = Y.clone();
        for (int k = 0; k < 3; k++)
        {
            reflectRows(v[k], k, M);
            cv::Mat Mt = M.t();
            reflectRows(v[k], k, Mt);
            M = Mt.t();
            reflectRows(v[k], k, Qty);
        }
        cv::Mat B = M(cv::Range(3, N), cv::Range(3, N)).clone();
        B = 0.5 * (B + B.t());
        cv::Mat evals, evecs;   // evecs rows are eigenvectors: B = E^T diag(evals) E
        CV_Assert(cv::eigen(B, evals, evecs));
        const cv::Mat z = evecs * Qty.rowRange(3, N);   // (N - 3) x 2

        const double lmax = evals.at<double>(0);
        lambda_ = 0;
        if (gcv_)
        {
            double best = std::numeric_limits<double>::infinity();
            for (int e = 0; e <= 140; e++)
            {
                const double lambda = lmax * std::pow(10.0, -0.1 * e);
                double rss = 0, tr = 0;
                for (int i = 0; i < N - 3; i++)
                {
                    const double f = lambda / (std::max(evals.at<double>(i), 0.0) + lambda);
                    const cv::Vec2d zi(z.at<double>(i, 0), z.at<double>(i, 1));
                    rss += f * f * zi.dot(zi);
                    tr += f;
                }
                const double score = N * rss / (tr * tr);
                if (score < best)
                {
                    best = score;
                    lambda_ = lambda;
                }
            }
        }
        lambdaRel_ = lambda_ / lmax;

        cv::Mat g = z.clone();
        dof_ = 3;
        for (int i = 0; i < N - 3; i++)
        {
            const double den = std::max(evals.at<double>(i), 0.0) + lambda_;
            CV_Check(den, den > 0, "singular thin-plate system (coincident nodes?)");
            g.row(i) /= den;
            dof_ += evals.at<double>(i) / den;
        }
        W_ = cv::Mat::zeros(N, 2, CV_64F);
        cv::Mat gq = evecs.t() * g;
        gq.copyTo(W_.rowRange(3, N));
        for (int k = 2; k >= 0; k--)
            reflectRows(v[k], k, W_);
        // Affine part from the residual of the RBF part (consistent: P a = y - (Phi + lambda I) w).
        CV_Assert(cv::solve(P, Y - Phi * W_ - lambda_ * W_, A_, cv::DECOMP_QR));
    }

    std::vector<cv::Point2d> correct(const std::vector<cv::Point2d>& distorted) const CV_OVERRIDE
    {
        CV_Assert(!W_.empty());
        std::vector<cv::Point2d> out(distorted.size());
        cv::parallel_for_(cv::Range(0, (int)distorted.size()), [&](const cv::Range& range) {
            for (int i = range.start; i < range.end; i++)
            {
                const cv::Point2d p = norm_(distorted[i]);
                double x = A_.at<double>(0, 0) + A_.at<double>(1, 0) * p.x + A_.at<double>(2, 0) * p.y;
                double y = A_.at<double>(0, 1) + A_.at<double>(1, 1) * p.x + A_.at<double>(2, 1) * p.y;
                for (size_t j = 0; j < centres_.size(); j++)
                {
                    const cv::Point2d d = p - centres_[j];
                    const double phi = tpsPhi(d.dot(d));
                    x += phi * W_.at<double>((int)j, 0);
                    y += phi * W_.at<double>((int)j, 1);
                }
                out[i] = cv::Point2d(x, y);
            }
        });
        return out;
    }

    std::string fitSummary() const CV_OVERRIDE
    {
        return cv::format("lambda %.2e (%.1e of the largest eigenvalue), %.0f effective parameters of %d",
                          lambda_, lambdaRel_, dof_, (int)centres_.size());
    }

private:
    bool gcv_;
    double lambda_, lambdaRel_, dof_;
    BoxNormalisation norm_;
    std::vector<cv::Point2d> centres_;
    cv::Mat W_;   // N x 2 RBF weights
    cv::Mat A_;   // 3 x 2 affine part
};

} // namespace

cv::Ptr<Anchor> makeOpenCVAnchor(int numCoefficients, bool defaultUndistortCriteria)
{
    return cv::makePtr<OpenCVAnchor>(numCoefficients, defaultUndistortCriteria);
}

cv::Ptr<Anchor> makePolynomialAnchor(int order) { return cv::makePtr<PolynomialAnchor>(order); }

cv::Ptr<Anchor> makeThinPlateAnchor(bool gcvSmoothing) { return cv::makePtr<ThinPlateAnchor>(gcvSmoothing); }

std::vector<cv::Ptr<Anchor>> makeAllAnchors()
{
    std::vector<cv::Ptr<Anchor>> a;
    for (bool defaultCriteria : { false, true })
        for (int n : { 5, 8, 12, 14 })
            a.push_back(makeOpenCVAnchor(n, defaultCriteria));
    for (int order : { 3, 5, 7 })
        a.push_back(makePolynomialAnchor(order));
    a.push_back(makeThinPlateAnchor(false));
    a.push_back(makeThinPlateAnchor(true));
    return a;
}

std::vector<ModelScore> scoreAnchors(const std::vector<cv::Point2d>& objectPoints,
                                     const std::vector<cv::Point2d>& imagePoints, cv::Size imageSize,
                                     const DenseTestPoints& pts, int familyMask)
{
    std::vector<ModelScore> scores;
    for (const cv::Ptr<Anchor>& anchor : makeAllAnchors())
    {
        if (!(anchor->family() & familyMask))
            continue;
        ModelScore s;
        s.model = anchor->name();
        s.family = anchor->family();
        const int64 t0 = cv::getTickCount();
        try
        {
            anchor->fit(objectPoints, imagePoints, imageSize);
            s.fitSeconds = (cv::getTickCount() - t0) / cv::getTickFrequency();
            s.error = frameFreeError(anchor->correct(pts.distorted), pts.ideal, pts.insideHull);
            s.summary = anchor->fitSummary();
        }
        catch (const cv::Exception& e)
        {
            const double inf = std::numeric_limits<double>::infinity();
            s.fitSeconds = (cv::getTickCount() - t0) / cv::getTickFrequency();
            s.error = FrameFreeError();
            s.error.rmsInside = s.error.maxInside = s.error.rmsAll = s.error.maxAll = inf;
            s.error.numInside = s.error.numAll = s.error.numNonFinite = 0;
            s.summary = std::string("fit failed: ") + e.what();
        }
        scores.push_back(s);
    }
    return scores;
}

ModelScore scoreGenericDistortion(const cv::microdistort::GenericDistortion::Params& params,
                                  const std::vector<cv::Point3f>& objectPoints,
                                  const std::vector<cv::Point2d>& imagePoints, cv::Size imageSize,
                                  const DenseTestPoints& pts, cv::Ptr<cv::microdistort::GenericDistortion>* model)
{
    const cv::Ptr<cv::microdistort::GenericDistortion> m = cv::microdistort::GenericDistortion::create(params);
    const int64 t0 = cv::getTickCount();
    m->fit(objectPoints, imagePoints, imageSize);
    ModelScore s;
    s.model = "ours";
    s.family = 0;
    s.fitSeconds = (cv::getTickCount() - t0) / cv::getTickFrequency();
    s.error = frameFreeError(m, pts);
    const cv::Size lattice = m->getControlLattice();
    const std::string field = m->getPolynomialDegree() > 0
        ? cv::format(", polynomial field degree %d", m->getPolynomialDegree()) : std::string();
    s.summary = cv::format("radii %d, lattice %dx%d%s, smoothing %.1e, COD (%.1f, %.1f)%s, node rms %.4f px",
                           m->getNumControlRadii(), lattice.width, lattice.height, field.c_str(), m->getSmoothing(),
                           m->getCenter().x, m->getCenter().y, m->isCenterFallback() ? " (fallback)" : "", m->getRMS());
    if (model)
        *model = m;
    return s;
}

int bestScore(const std::vector<ModelScore>& scores, int familyMask)
{
    int best = -1;
    for (int i = 0; i < (int)scores.size(); i++)
        if ((scores[i].family & familyMask) && (best < 0 || scores[i].error.rmsInside < scores[best].error.rmsInside))
            best = i;
    return best;
}

} // namespace opencv_test
