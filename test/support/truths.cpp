// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "truths.hpp"

#include "opencv2/calib3d.hpp"
#include "opencv2/imgproc.hpp"

#include <cmath>

namespace opencv_test {

DistortionTruth::~DistortionTruth() {}

cv::Point2d applyHomography(const cv::Matx33d& H, cv::Point2d p)
{
    const cv::Vec3d h = H * cv::Vec3d(p.x, p.y, 1);
    return cv::Point2d(h[0] / h[2], h[1] / h[2]);
}

std::vector<cv::Point2d> applyHomography(const cv::Matx33d& H, const std::vector<cv::Point2d>& p)
{
    std::vector<cv::Point2d> q(p.size());
    for (size_t i = 0; i < p.size(); i++)
        q[i] = applyHomography(H, p[i]);
    return q;
}

cv::Point2d DistortionTruth::undistort(cv::Point2d d) const
{
    const double kTolPx = 1e-12;      // target residual |D(u) - d|
    const double kAcceptPx = 1e-9;    // worst acceptable residual
    const double h = 1e-4;            // central-difference step, px: truncation error ~h^2 |D'''|, negligible
    const int kMaxIter = 50;

    cv::Point2d u = d - (distort(d) - d);
    cv::Point2d best = u;
    double bestRes = std::numeric_limits<double>::infinity();
    for (int it = 0; it < kMaxIter; it++)
    {
        const cv::Point2d r = distort(u) - d;
        const double res = std::hypot(r.x, r.y);
        if (!(res < bestRes))
            break;            // round-off floor reached: further steps only jitter
        bestRes = res;
        best = u;
        if (res <= kTolPx)
            break;
        const cv::Point2d dx = (distort(u + cv::Point2d(h, 0)) - distort(u - cv::Point2d(h, 0))) * (0.5 / h);
        const cv::Point2d dy = (distort(u + cv::Point2d(0, h)) - distort(u - cv::Point2d(0, h))) * (0.5 / h);
        const double det = dx.x * dy.y - dy.x * dx.y;
        CV_Assert(std::abs(det) > 1e-12);
        u -= cv::Point2d(( dy.y * r.x - dy.x * r.y) / det,
                         (-dx.y * r.x + dx.x * r.y) / det);
    }
    if (!(bestRes <= kAcceptPx))
        CV_Error(cv::Error::StsNoConv, cv::format("%s: inverse did not converge at (%.3f, %.3f): residual %g px",
                                                  name().c_str(), d.x, d.y, bestRes));
    return best;
}

double halfDiagonal(cv::Size sz) { return 0.5 * std::hypot(double(sz.width), double(sz.height)); }
cv::Point2d imageCentre(cv::Size sz) { return cv::Point2d(0.5 * (sz.width - 1), 0.5 * (sz.height - 1)); }

namespace {

struct NoDistortion CV_FINAL : DistortionTruth
{
    std::string name() const CV_OVERRIDE { return "none"; }
    cv::Point2d distort(cv::Point2d u) const CV_OVERRIDE { return u; }
};

//! d = c + (u - c)(1 + k1 r^2 + k2 r^4 + k3 r^6), r = |u - c| / s.
struct RadialPolynomial CV_FINAL : DistortionTruth
{
    RadialPolynomial(const std::string& n, cv::Point2d c_, double s_, double k1_, double k2_, double k3_)
        : id(n), c(c_), s(s_), k1(k1_), k2(k2_), k3(k3_) {}
    std::string name() const CV_OVERRIDE { return id; }
    cv::Point2d distort(cv::Point2d u) const CV_OVERRIDE
    {
        const cv::Point2d v = u - c;
        const double r2 = v.dot(v) / (s * s);
        return c + v * (1 + r2 * (k1 + r2 * (k2 + r2 * k3)));
    }
    std::string id;
    cv::Point2d c;
    double s, k1, k2, k3;
};

//! Division model u = c + (d - c) / (1 + lambda r_d^2); forward is the stable root of the quadratic.
struct DivisionModel CV_FINAL : DistortionTruth
{
    DivisionModel(const std::string& n, cv::Point2d c_, double s_, double lambda_) : id(n), c(c_), s(s_), lambda(lambda_) {}
    std::string name() const CV_OVERRIDE { return id; }
    cv::Point2d distort(cv::Point2d u) const CV_OVERRIDE
    {
        // rho_u = rho_d / (1 + lambda rho_d^2)  =>  rho_d = 2 rho_u / (1 + sqrt(1 - 4 lambda rho_u^2))
        // (normalised radii), the root that tends to rho_u as lambda -> 0; the ratio is what we need.
        const cv::Point2d v = u - c;
        const double ru2 = v.dot(v) / (s * s);
        const double disc = 1 - 4 * lambda * ru2;
        CV_Assert(disc > 0);
        return c + v * (2 / (1 + std::sqrt(disc)));
    }
    std::string id;
    cv::Point2d c;
    double s, lambda;
};

//! Equidistant projection of a pinhole image: r_d = f atan(r_u / f) about c (a fisheye's barrel).
struct Equidistant CV_FINAL : DistortionTruth
{
    Equidistant(const std::string& n, cv::Point2d c_, double f_) : id(n), c(c_), f(f_) {}
    std::string name() const CV_OVERRIDE { return id; }
    cv::Point2d distort(cv::Point2d u) const CV_OVERRIDE
    {
        const cv::Point2d v = u - c;
        const double r = std::sqrt(v.dot(v));
        return r < 1e-12 ? u : c + v * (f * std::atan(r / f) / r);
    }
    std::string id;
    cv::Point2d c;
    double f;
};

//! OpenCV's projectPoints distortion (k1..k6, p1, p2, s1..s4) in pixel terms.
struct OpenCVModel CV_FINAL : DistortionTruth
{
    OpenCVModel(const std::string& n, cv::Point2d pp_, double f_, const std::vector<double>& coeffs)
        : id(n), pp(pp_), f(f_)
    {
        CV_CheckLE(coeffs.size(), (size_t)12, "at most 12 coefficients (no tilt)");
        std::fill(k, k + 12, 0.0);
        std::copy(coeffs.begin(), coeffs.end(), k);
    }
    std::string name() const CV_OVERRIDE { return id; }
    cv::Point2d distort(cv::Point2d u) const CV_OVERRIDE
    {
        const double x = (u.x - pp.x) / f, y = (u.y - pp.y) / f;
        const double r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
        // distCoeffs order: k1 k2 p1 p2 k3 k4 k5 k6 s1 s2 s3 s4
        const double radial = (1 + k[0] * r2 + k[1] * r4 + k[4] * r6) / (1 + k[5] * r2 + k[6] * r4 + k[7] * r6);
        const double xd = x * radial + 2 * k[2] * x * y + k[3] * (r2 + 2 * x * x) + k[8] * r2 + k[9] * r4;
        const double yd = y * radial + k[2] * (r2 + 2 * y * y) + 2 * k[3] * x * y + k[10] * r2 + k[11] * r4;
        return cv::Point2d(pp.x + f * xd, pp.y + f * yd);
    }
    std::string id;
    cv::Point2d pp;
    double f;
    double k[12];
};

//! A base truth plus an additive smooth vector field evaluated at the ideal point.
struct BasePlusField : DistortionTruth
{
    explicit BasePlusField(const cv::Ptr<DistortionTruth>& b) : base(b) {}
    virtual cv::Point2d field(cv::Point2d u) const = 0;
    cv::Point2d distort(cv::Point2d u) const CV_OVERRIDE { return base->distort(u) + field(u); }
    cv::Ptr<DistortionTruth> base;
};

struct GaussianBump { cv::Point2d centre, amplitude; double sigma; };

struct RadialBumps CV_FINAL : BasePlusField
{
    RadialBumps(const std::string& n, const cv::Ptr<DistortionTruth>& b, const std::vector<GaussianBump>& bm)
        : BasePlusField(b), id(n), bumps(bm) {}
    std::string name() const CV_OVERRIDE { return id; }
    cv::Point2d field(cv::Point2d u) const CV_OVERRIDE
    {
        cv::Point2d sum(0, 0);
        for (const GaussianBump& g : bumps)
        {
            const cv::Point2d v = u - g.centre;
            sum += g.amplitude * std::exp(-v.dot(v) / (2 * g.sigma * g.sigma));
        }
        return sum;
    }
    std::string id;
    std::vector<GaussianBump> bumps;
};

struct PlaneWave { cv::Point2d amplitude, wavevector; double phase; };  // wavevector in cycles per px

struct RadialWaves CV_FINAL : BasePlusField
{
    RadialWaves(const cv::Ptr<DistortionTruth>& b, const std::vector<PlaneWave>& w) : BasePlusField(b), waves(w) {}
    std::string name() const CV_OVERRIDE { return "radial_waves"; }
    cv::Point2d field(cv::Point2d u) const CV_OVERRIDE
    {
        cv::Point2d sum(0, 0);
        for (const PlaneWave& w : waves)
            sum += w.amplitude * std::sin(2 * CV_PI * w.wavevector.dot(u) + w.phase);
        return sum;
    }
    std::vector<PlaneWave> waves;
};

} // namespace

cv::Ptr<DistortionTruth> makeNoDistortionTruth()
{
    return cv::makePtr<NoDistortion>();
}

cv::Ptr<DistortionTruth> makeRadialPolynomialTruth(cv::Size sz)
{
    const double s = halfDiagonal(sz);
    return cv::makePtr<RadialPolynomial>("radial", imageCentre(sz) + s * cv::Point2d(0.08, -0.07), s,
                                         -4e-3, 1e-3, -2e-4);
}

cv::Ptr<DistortionTruth> makeDivisionTruth(cv::Size sz)
{
    const double s = halfDiagonal(sz);
    return cv::makePtr<DivisionModel>("division", imageCentre(sz) + s * cv::Point2d(-0.07, 0.065), s, 6e-3);
}

cv::Ptr<DistortionTruth> makeDivisionTruth(const std::string& name, cv::Point2d centre, double scalePx, double lambda)
{
    CV_CheckGT(scalePx, 0.0, "scale must be positive");
    return cv::makePtr<DivisionModel>(name, centre, scalePx, lambda);
}

cv::Ptr<DistortionTruth> makeEquidistantTruth(const std::string& name, cv::Point2d centre, double focalPx)
{
    CV_CheckGT(focalPx, 0.0, "focal length must be positive");
    return cv::makePtr<Equidistant>(name, centre, focalPx);
}

cv::Ptr<DistortionTruth> makeStrongDivisionTruth(cv::Size sz)
{
    const double s = halfDiagonal(sz), k = s / halfDiagonal(defaultTruthImageSize());
    return makeDivisionTruth("division 25 %", imageCentre(sz) + cv::Point2d(-40, 30) * k, s, -0.2);
}

cv::Ptr<DistortionTruth> makeWideAngleTruth(cv::Size sz, double fovDeg)
{
    const double s = halfDiagonal(sz), k = s / halfDiagonal(defaultTruthImageSize());
    return makeEquidistantTruth(cv::format("equidistant %.0f deg", fovDeg), imageCentre(sz) + cv::Point2d(20, 10) * k,
                                s / (0.5 * fovDeg * CV_PI / 180));
}

cv::Ptr<DistortionTruth> makeLocalBumpsTruth(cv::Size sz, double widthPx, uint64 seed)
{
    CV_CheckGT(widthPx, 0.0, "bump width must be positive");
    cv::RNG rng(seed);
    const double spacing = 3 * widthPx;
    std::vector<GaussianBump> bumps;
    for (double y = 0.5 * spacing; y < sz.height; y += spacing)
        for (double x = 0.5 * spacing; x < sz.width; x += spacing)
        {
            const double a = rng.uniform(0.0, 2 * CV_PI), m = rng.uniform(0.2, 0.5);
            bumps.push_back({ cv::Point2d(x + rng.uniform(-0.5, 0.5) * widthPx, y + rng.uniform(-0.5, 0.5) * widthPx),
                              m * cv::Point2d(std::cos(a), std::sin(a)), 0.5 * widthPx });
        }
    return cv::makePtr<RadialBumps>(cv::format("local_bumps_%.0fpx", widthPx), makeRadialPolynomialTruth(sz), bumps);
}

cv::Ptr<DistortionTruth> makeOpenCVModelTruth(const std::string& name, cv::Point2d principalPoint, double focalPx,
                                              const std::vector<double>& coefficients)
{
    CV_CheckGT(focalPx, 0.0, "focal length must be positive");
    return cv::makePtr<OpenCVModel>(name, principalPoint, focalPx, coefficients);
}

cv::Ptr<DistortionTruth> makeBrownConradyTruth(cv::Size sz)
{
    const double s = halfDiagonal(sz);
    return makeOpenCVModelTruth("brown_conrady", imageCentre(sz) + s * cv::Point2d(0.07, 0.05), 1.25 * s,
                                { -0.012, 0.0025, 6e-4, -4e-4 });
}

cv::Ptr<DistortionTruth> makeRationalThinPrismTruth(cv::Size sz)
{
    const double s = halfDiagonal(sz);
    return makeOpenCVModelTruth("rational_prism", imageCentre(sz) + s * cv::Point2d(-0.06, -0.075), 1.25 * s,
                                { 0.03, -0.006, -3e-4, 5e-4, 0.001, 0.039, -0.004, 0.0008, 4e-4, -1e-4, -3e-4, 1.5e-4 });
}

cv::Ptr<DistortionTruth> makeStrongBarrelTruth(cv::Size sz)
{
    const double s = halfDiagonal(sz);
    return cv::makePtr<RadialPolynomial>("strong_barrel", imageCentre(sz) + s * cv::Point2d(0.25, -0.19), s,
                                         -5e-3, 0.0, 0.0);
}

cv::Ptr<DistortionTruth> makeRadialBumpsTruth(cv::Size sz)
{
    const double s = halfDiagonal(sz), W = sz.width, H = sz.height;
    const double a = s / halfDiagonal(defaultTruthImageSize());   // amplitudes are px at the default size
    std::vector<GaussianBump> bumps = {
        { cv::Point2d(0.25 * W, 0.30 * H), a * cv::Point2d( 0.60, -0.40), 0.16 * s },
        { cv::Point2d(0.72 * W, 0.25 * H), a * cv::Point2d(-0.50, -0.50), 0.20 * s },
        { cv::Point2d(0.62 * W, 0.76 * H), a * cv::Point2d( 0.30,  0.80), 0.14 * s },
        { cv::Point2d(0.18 * W, 0.82 * H), a * cv::Point2d(-0.70,  0.25), 0.18 * s },
    };
    return cv::makePtr<RadialBumps>("radial_bumps", makeRadialPolynomialTruth(sz), bumps);
}

cv::Ptr<DistortionTruth> makeRadialWavesTruth(cv::Size sz)
{
    const double s = halfDiagonal(sz);
    const double a = s / halfDiagonal(defaultTruthImageSize());
    std::vector<PlaneWave> waves = {
        { a * cv::Point2d( 0.30,  0.20), cv::Point2d( 0.55,  0.25) / s, 0.4 },
        { a * cv::Point2d(-0.15,  0.30), cv::Point2d(-0.20,  0.60) / s, 1.9 },
        { a * cv::Point2d( 0.20, -0.15), cv::Point2d( 0.45, -0.40) / s, 4.0 },
    };
    return cv::makePtr<RadialWaves>(makeRadialPolynomialTruth(sz), waves);
}

cv::Ptr<DistortionTruth> makeTruth(TruthKind kind, cv::Size sz)
{
    switch (kind)
    {
    case TRUTH_NONE:           return makeNoDistortionTruth();
    case TRUTH_RADIAL:         return makeRadialPolynomialTruth(sz);
    case TRUTH_DIVISION:       return makeDivisionTruth(sz);
    case TRUTH_BROWN_CONRADY:  return makeBrownConradyTruth(sz);
    case TRUTH_RATIONAL_PRISM: return makeRationalThinPrismTruth(sz);
    case TRUTH_STRONG_BARREL:  return makeStrongBarrelTruth(sz);
    case TRUTH_RADIAL_BUMPS:   return makeRadialBumpsTruth(sz);
    case TRUTH_RADIAL_WAVES:   return makeRadialWavesTruth(sz);
    default: break;
    }
    CV_Error(cv::Error::StsBadArg, cv::format("unknown truth kind %d", (int)kind));
}

std::vector<TruthKind> allTruthKinds()
{
    std::vector<TruthKind> kinds;
    for (int k = 0; k < TRUTH_KIND_COUNT; k++)
        kinds.push_back((TruthKind)k);
    return kinds;
}

std::vector<double> cornerMagnitudes(const DistortionTruth& truth, cv::Size sz)
{
    std::vector<double> m;
    for (const cv::Point2d q : { cv::Point2d(0, 0), cv::Point2d(sz.width - 1, 0),
                                 cv::Point2d(0, sz.height - 1), cv::Point2d(sz.width - 1, sz.height - 1) })
        m.push_back(cv::norm(truth.distort(q) - q));
    return m;
}

SyntheticView makeGridView(const DistortionTruth& truth, cv::Size sz, double pitchPx, double sigmaPx,
                           cv::RNG& rng, double borderPx, double rotationRad, double perspective)
{
    CV_CheckGT(pitchPx, 1.0, "grid pitch must exceed 1 px");
    CV_CheckGE(sigmaPx, 0.0, "noise sigma must be non-negative");
    CV_CheckGT(sz.width, 0, "image width must be positive");
    CV_CheckGT(sz.height, 0, "image height must be positive");

    // H = T(centre + phase) * P * R * S, perspective row applied in image-centred pixels.
    const double scale = pitchPx / kTargetPitch;
    const double cr = std::cos(rotationRad), sr = std::sin(rotationRad);
    const cv::Point2d phase(rng.uniform(0.0, pitchPx), rng.uniform(0.0, pitchPx));
    const cv::Point2d t = imageCentre(sz) + phase;
    const cv::Matx33d T(1, 0, t.x, 0, 1, t.y, 0, 0, 1);
    const cv::Matx33d P(1, 0, 0, 0, 1, 0, 0.8 * perspective, -0.6 * perspective, 1);
    const cv::Matx33d RS(scale * cr, -scale * sr, 0, scale * sr, scale * cr, 0, 0, 0, 1);

    SyntheticView view;
    view.homography = T * P * RS;
    view.homography *= 1.0 / view.homography(2, 2);
    view.targetPitch = kTargetPitch;

    // Enough nodes around the centre to overfill the image whatever the rotation, phase and distortion.
    const int n = cvCeil(halfDiagonal(sz) * 1.2 / pitchPx) + 2;
    const double xmax = sz.width - 1 - borderPx, ymax = sz.height - 1 - borderPx;
    for (int j = -n; j <= n; j++)
    {
        for (int i = -n; i <= n; i++)
        {
            const cv::Point2d a(i * kTargetPitch, j * kTargetPitch);
            const cv::Point2d u = applyHomography(view.homography, a);
            const cv::Point2d d = truth.distort(u);
            if (d.x < borderPx || d.y < borderPx || d.x > xmax || d.y > ymax)
                continue;
            view.objectPoints.push_back(cv::Point3f((float)a.x, (float)a.y, 0.f));
            view.objectPoints2d.push_back(a);
            view.gridIndex.push_back(cv::Point(i, j));
            view.idealPoints.push_back(u);
            view.imagePoints.push_back(d);
        }
    }
    if (sigmaPx > 0)
        for (cv::Point2d& d : view.imagePoints)
        {
            const double nx = rng.gaussian(sigmaPx);
            d += cv::Point2d(nx, rng.gaussian(sigmaPx));
        }
    return view;
}

DenseTestPoints makeDenseTestPoints(const DistortionTruth& truth, cv::Size sz,
                                    const std::vector<cv::Point2d>& nodes, double stepPx)
{
    CV_CheckGT(stepPx, 0.0, "grid step must be positive");
    CV_CheckGE(nodes.size(), (size_t)3, "the node hull needs at least 3 nodes");

    std::vector<cv::Point2f> nodes32(nodes.begin(), nodes.end()), hull;
    cv::convexHull(nodes32, hull);

    // Both borders included, so the whole image is covered.
    std::vector<double> xs, ys;
    for (double x = 0; x < sz.width - 1; x += stepPx) xs.push_back(x);
    xs.push_back(sz.width - 1);
    for (double y = 0; y < sz.height - 1; y += stepPx) ys.push_back(y);
    ys.push_back(sz.height - 1);

    DenseTestPoints pts;
    for (double y : ys)
    {
        for (double x : xs)
        {
            const cv::Point2d d(x, y);
            pts.distorted.push_back(d);
            pts.ideal.push_back(truth.undistort(d));
            pts.insideHull.push_back(cv::pointPolygonTest(hull, cv::Point2f((float)x, (float)y), false) >= 0 ? 1 : 0);
        }
    }
    return pts;
}

namespace {

//! Catmull-Rom weights of the 4 lattice nodes around fractional position t in [0, 1).
void catmullRom(double t, double w[4])
{
    w[0] = 0.5 * ((-t + 2) * t - 1) * t;
    w[1] = 0.5 * ((3 * t - 5) * t * t + 2);
    w[2] = 0.5 * ((-3 * t + 4) * t + 1) * t;
    w[3] = 0.5 * (t - 1) * t * t;
}

} // namespace

InverseLattice::InverseLattice(const DistortionTruth& truth, cv::Size imageSize, double step) : step_(step)
{
    const int cols = cvCeil(imageSize.width / step) + 4, rows = cvCeil(imageSize.height / step) + 4;
    disp_.create(rows, cols, CV_64FC2);
    cv::parallel_for_(cv::Range(0, rows), [&](const cv::Range& range) {
        for (int j = range.start; j < range.end; j++)
            for (int i = 0; i < cols; i++)
            {
                const cv::Point2d d((i - 1) * step_, (j - 1) * step_);
                const cv::Point2d u = truth.undistort(d);
                disp_.at<cv::Vec2d>(j, i) = cv::Vec2d(u.x - d.x, u.y - d.y);
            }
    });
}

cv::Point2d InverseLattice::operator()(cv::Point2d d) const
{
    const double fx = d.x / step_ + 1, fy = d.y / step_ + 1;
    const int ix = std::min(std::max(cvFloor(fx), 1), disp_.cols - 3);
    const int iy = std::min(std::max(cvFloor(fy), 1), disp_.rows - 3);
    double wx[4], wy[4];
    catmullRom(fx - ix, wx);
    catmullRom(fy - iy, wy);
    cv::Vec2d s(0, 0);
    for (int b = 0; b < 4; b++)
    {
        const cv::Vec2d* row = disp_.ptr<cv::Vec2d>(iy - 1 + b);
        cv::Vec2d r(0, 0);
        for (int a = 0; a < 4; a++)
            r += wx[a] * row[ix - 1 + a];
        s += wy[b] * r;
    }
    return d + cv::Point2d(s[0], s[1]);
}

cv::Mat InverseLattice::idealOfPixels(cv::Size size) const
{
    cv::Mat map(size, CV_64FC2);
    cv::parallel_for_(cv::Range(0, size.height), [&](const cv::Range& range) {
        for (int y = range.start; y < range.end; y++)
            for (int x = 0; x < size.width; x++)
            {
                const cv::Point2d u = (*this)(cv::Point2d(x, y));
                map.at<cv::Vec2d>(y, x) = cv::Vec2d(u.x, u.y);
            }
    });
    return map;
}

cv::Mat undistortionMap(const DistortionTruth& truth, cv::Size size)
{
    cv::Mat map(size, CV_32FC2);
    cv::parallel_for_(cv::Range(0, size.height), [&](const cv::Range& r) {
        for (int y = r.start; y < r.end; y++)
            for (int x = 0; x < size.width; x++)
            {
                const cv::Point2d d = truth.distort(cv::Point2d(x, y));
                map.at<cv::Vec2f>(y, x) = cv::Vec2f(static_cast<float>(d.x), static_cast<float>(d.y));
            }
    });
    return map;
}

} // namespace opencv_test
