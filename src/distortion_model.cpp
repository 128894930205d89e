// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "precomp.hpp"
#include "distortion_model.hpp"
#include "rbf.hpp"

namespace cv {
namespace microdistort {
namespace detail {

namespace {

// Below this radius (normalised units) the radial term and its Jacobian are taken as 0:
// delta is O(rho^3) there, far below double precision of the result.
const double kTinyRadius = 1e-12;

// Odd radial basis with zero slope at the origin:
//   psi_j(rho) = phi(|rho - rho_j|) - phi(rho + rho_j) + 2 phi'(rho_j) rho.
// The mirrored pair makes delta odd (smooth through the COD); removing the slope keeps the
// scale in the homography (gauge).
inline double radialPsi(int kernel, double eps, double rho, double rj)
{
    return rbfPhi(kernel, std::abs(rho - rj), eps) - rbfPhi(kernel, rho + rj, eps)
           + 2.0 * rbfPhiPrime(kernel, rj, eps) * rho;
}

inline double radialPsiPrime(int kernel, double eps, double rho, double rj)
{
    const double s = rho >= rj ? 1.0 : -1.0;
    return s * rbfPhiPrime(kernel, std::abs(rho - rj), eps) - rbfPhiPrime(kernel, rho + rj, eps)
           + 2.0 * rbfPhiPrime(kernel, rj, eps);
}

} // namespace

void DistortionModel::setImageSize(Size sz)
{
    CV_CheckGT(sz.width, 0, "image width must be positive");
    CV_CheckGT(sz.height, 0, "image height must be positive");
    imageSize = sz;
    origin = Point2d((sz.width - 1) * 0.5, (sz.height - 1) * 0.5);
    scale = std::max(sz.width, sz.height) * 0.5;
    center = origin;
}

double DistortionModel::maxRadius() const
{
    const Point2d c = (center - origin) / scale;
    double r = 0;
    for (int k = 0; k < 4; k++)
    {
        const Point2d corner(k & 1 ? imageSize.width - 1.0 : 0.0, k & 2 ? imageSize.height - 1.0 : 0.0);
        r = std::max(r, cv::norm((corner - origin) / scale - c));
    }
    return r;
}

void DistortionModel::setRadii(int M, int kernel, double rmax)
{
    CV_CheckGE(M, 0, "number of control radii must be non-negative");
    radialKernel = kernel;
    radii.resize(M);
    radialWeights.assign(M, 0.0);
    rmax = std::max(rmax, maxRadius());
    // The quintic's psi_j is -20 rho_j^2 rho^3 - 2 rho^5 below rho_j: two radii at or beyond rmax
    // span rho^3 and rho^5 exactly over the image (Brown's k1 and k2), and the others are interior
    // knots. Other kernels: the outermost radius alone gives the rho^3 of the cubic.
    const bool twoOuter = kernel == RBF_QUINTIC && M >= 2;
    for (int j = 0; j < M; j++)
        radii[j] = twoOuter ? (j == M - 1 ? 2 * rmax : rmax * (j + 1) / (M - 1)) : rmax * (j + 1) / M;
    radialShape = M > 0 ? rbfDefaultShape(kernel, rmax / M) : 0.0;
    if (polyDegree > 0)
        setPolynomial(polyDegree);
}

void DistortionModel::setLattice(Size lat, int kernel)
{
    asymKernel = kernel;
    controlPoints.clear();
    controlWeights.clear();
    lattice = Size();
    asymShape = 0;
    if (lat.area() == 0)
        return;
    CV_CheckGE(lat.width, 2, "control lattice needs at least 2 columns");
    CV_CheckGE(lat.height, 2, "control lattice needs at least 2 rows");
    lattice = lat;
    const double x0 = -origin.x / scale, y0 = -origin.y / scale;
    const double dx = (imageSize.width - 1.0) / scale / (lat.width - 1);
    const double dy = (imageSize.height - 1.0) / scale / (lat.height - 1);
    for (int j = 0; j < lat.height; j++)
        for (int i = 0; i < lat.width; i++)
            controlPoints.push_back(Point2d(x0 + i * dx, y0 + j * dy));
    controlWeights.assign(controlPoints.size(), Vec2d());
    asymShape = rbfDefaultShape(kernel, std::sqrt(dx * dy));
}

void DistortionModel::setPolynomial(int degree)
{
    CV_CheckGE(degree, 0, "polynomial field degree must be non-negative");
    CV_CheckNE(degree, 1, "a polynomial field of degree 1 is the homography's (use 0 for none)");
    CV_CheckLE(degree, kMaxPolynomialDegree, "polynomial field degree too high");
    polyDegree = degree;
    polyTerms = polynomialTerms(degree, !radii.empty());
    polyCoeffs.assign(polyTerms.size(), 0.0);
}

void DistortionModel::radialProfile(double rho, double& delta, double& ddelta) const
{
    delta = ddelta = 0;
    if (rho <= kTinyRadius)
        return;
    for (size_t j = 0; j < radii.size(); j++)
    {
        delta += radialWeights[j] * radialPsi(radialKernel, radialShape, rho, radii[j]);
        ddelta += radialWeights[j] * radialPsiPrime(radialKernel, radialShape, rho, radii[j]);
    }
}

Point2d DistortionModel::forward(Point2d u) const
{
    Matx22d J;
    return forward(u, J);
}

Point2d DistortionModel::forward(Point2d u, Matx22d& J) const
{
    const Point2d un = (u - origin) * (1.0 / scale);
    const Point2d v = un - (center - origin) * (1.0 / scale);
    Point2d d = un;
    J = Matx22d::eye();

    const double rho = std::sqrt(v.dot(v));
    if (!radii.empty() && rho > kTinyRadius)
    {
        double delta, ddelta;
        radialProfile(rho, delta, ddelta);
        const Point2d n = v * (1.0 / rho);
        const double g = delta / rho;
        d += n * delta;
        // d/du [v g(rho)] = g I + n n^T (delta' - g)
        const double h = ddelta - g;
        J += Matx22d(g + h * n.x * n.x, h * n.x * n.y, h * n.x * n.y, g + h * n.y * n.y);
    }

    for (size_t k = 0; k < controlPoints.size(); k++)
    {
        const Point2d e = un - controlPoints[k];
        const double r = std::sqrt(e.dot(e));
        const double phi = rbfPhi(asymKernel, r, asymShape);
        const double q = rbfPhiPrimeOverR(asymKernel, r, asymShape);
        const Vec2d& w = controlWeights[k];
        d.x += w[0] * phi;
        d.y += w[1] * phi;
        J += Matx22d(w[0] * q * e.x, w[0] * q * e.y, w[1] * q * e.x, w[1] * q * e.y);
    }

    if (useQuadratic)
    {
        const double a = quadratic[0], b = quadratic[1];
        d += Point2d(a, b) * v.dot(v);
        J += Matx22d(2 * a * v.x, 2 * a * v.y, 2 * b * v.x, 2 * b * v.y);
    }
    if (useQuartic)
    {
        const double a = quartic[0], b = quartic[1], r2 = v.dot(v);
        d += Point2d(a, b) * (r2 * r2);
        J += Matx22d(4 * a * r2 * v.x, 4 * a * r2 * v.y, 4 * b * r2 * v.x, 4 * b * r2 * v.y);
    }
    if (!polyTerms.empty())
    {
        double Px[kMaxPolynomialDegree + 1], dPx[kMaxPolynomialDegree + 1];
        double Py[kMaxPolynomialDegree + 1], dPy[kMaxPolynomialDegree + 1];
        legendreSeries(un.x, polyDegree, Px, dPx, nullptr);
        legendreSeries(un.y, polyDegree, Py, dPy, nullptr);
        for (size_t t = 0; t < polyTerms.size(); t++)
        {
            const PolyTerm& p = polyTerms[t];
            const double c = polyCoeffs[t];
            (p.comp ? d.y : d.x) += c * Px[p.a] * Py[p.b];
            J(p.comp, 0) += c * dPx[p.a] * Py[p.b];
            J(p.comp, 1) += c * Px[p.a] * dPy[p.b];
        }
    }
    return origin + d * scale;
}

bool DistortionModel::inverse(Point2d d, Point2d& u, int maxIter, double tol) const
{
    // First-order start: D(u) ~ u + (D(d) - d) near the solution.
    u = d - (forward(d) - d);
    Matx22d J;
    Point2d r = forward(u, J) - d;
    double err = cv::norm(r);
    for (int it = 0; it < maxIter && err > tol; it++)
    {
        const double det = J(0, 0) * J(1, 1) - J(0, 1) * J(1, 0);
        if (!(std::abs(det) > 1e-12))
            break;
        const Point2d step((J(1, 1) * r.x - J(0, 1) * r.y) / det, (J(0, 0) * r.y - J(1, 0) * r.x) / det);
        // Backtracking keeps Newton safe far outside the data, where the field may fold.
        double t = 1.0;
        Point2d un;
        Matx22d Jn;
        double errn = 0;
        for (int bt = 0; bt < 30; bt++, t *= 0.5)
        {
            un = u - step * t;
            const Point2d rn = forward(un, Jn) - d;
            errn = cv::norm(rn);
            if (errn < err || errn <= tol)
            {
                r = rn;
                break;
            }
        }
        if (!(errn < err) && errn > tol)
            break;
        u = un;
        J = Jn;
        err = errn;
    }
    if (err <= tol && std::isfinite(u.x) && std::isfinite(u.y))
        return true;
    u = Point2d(std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN());
    return false;
}

bool DistortionModel::borderIdealBox(Rect2d& box, int samplesPerSide) const
{
    CV_CheckGE(samplesPerSide, 2, "the border needs both corners");
    const int n = samplesPerSide;
    const Point2d last(imageSize.width - 1.0, imageSize.height - 1.0);
    Point2d lo(0, 0), hi = last;
    bool all = true;
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j += (i == 0 || i == n - 1) ? 1 : n - 1)
        {
            Point2d u;
            if (!inverse(Point2d(last.x * i / (n - 1), last.y * j / (n - 1)), u, 50, 1e-6))
            {
                all = false;
                continue;
            }
            lo = Point2d(std::min(lo.x, u.x), std::min(lo.y, u.y));
            hi = Point2d(std::max(hi.x, u.x), std::max(hi.y, u.y));
        }
    box = Rect2d(lo, hi);
    return all;
}

double DistortionModel::minJacobianDeterminant(int samplesPerSide) const
{
    // The undistorted positions of the image lie within those of its border.
    Rect2d box;
    if (!borderIdealBox(box, samplesPerSide))
        return -std::numeric_limits<double>::infinity();
    const int n = samplesPerSide;
    const Point2d lo = box.tl(), hi = box.br();
    double minDet = std::numeric_limits<double>::infinity();
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++)
        {
            Matx22d J;
            forward(Point2d(lo.x + (hi.x - lo.x) * i / (n - 1), lo.y + (hi.y - lo.y) * j / (n - 1)), J);
            const double det = J(0, 0) * J(1, 1) - J(0, 1) * J(1, 0);
            if (std::isnan(det))
                return det;
            minDet = std::min(minDet, det);
        }
    return minDet;
}

double DistortionModel::minJacobianDeterminant(const std::vector<Point2d>& u) const
{
    double minDet = std::numeric_limits<double>::infinity();
    for (const Point2d& p : u)
    {
        Matx22d J;
        forward(p, J);
        minDet = std::min(minDet, J(0, 0) * J(1, 1) - J(0, 1) * J(1, 0));
    }
    return minDet;
}

void DistortionModel::basis(Point2d u, double* bx, double* by, bool withLattice) const
{
    const Point2d un = (u - origin) * (1.0 / scale);
    const Point2d v = un - (center - origin) * (1.0 / scale);
    int idx = 0;

    const double rho = std::sqrt(v.dot(v));
    const Point2d n = rho > kTinyRadius ? v * (1.0 / rho) : Point2d();
    for (size_t j = 0; j < radii.size(); j++, idx++)
    {
        const double psi = rho > kTinyRadius ? radialPsi(radialKernel, radialShape, rho, radii[j]) : 0.0;
        bx[idx] = scale * n.x * psi;
        by[idx] = scale * n.y * psi;
    }

    const int K = numControl();
    for (int k = 0; k < K && withLattice; k++)
    {
        const double phi = rbfPhi(asymKernel, cv::norm(un - controlPoints[k]), asymShape) * scale;
        bx[idx + k] = phi;
        by[idx + k] = 0;
        bx[idx + K + k] = 0;
        by[idx + K + k] = phi;
    }
    idx += 2 * K;

    if (useQuadratic)
    {
        const double r2 = v.dot(v) * scale;
        bx[idx] = r2;
        by[idx++] = 0;
        bx[idx] = 0;
        by[idx++] = r2;
    }
    if (useQuartic)
    {
        const double r4 = v.dot(v) * v.dot(v) * scale;
        bx[idx] = r4;
        by[idx++] = 0;
        bx[idx] = 0;
        by[idx++] = r4;
    }
    if (!polyTerms.empty())
    {
        double Px[kMaxPolynomialDegree + 1], Py[kMaxPolynomialDegree + 1];
        legendreSeries(un.x, polyDegree, Px, nullptr, nullptr);
        legendreSeries(un.y, polyDegree, Py, nullptr, nullptr);
        for (const PolyTerm& p : polyTerms)
        {
            const double f = Px[p.a] * Py[p.b] * scale;
            bx[idx] = p.comp ? 0.0 : f;
            by[idx++] = p.comp ? f : 0.0;
        }
    }
}

void DistortionModel::latticeKernel(const Point2d* u, int n, double* phi) const
{
    const int K = numControl();
    if (asymKernel != RBF_THIN_PLATE)
    {
        for (int i = 0; i < n; i++)
        {
            const Point2d un = (u[i] - origin) * (1.0 / scale);
            for (int k = 0; k < K; k++)
                phi[(size_t)k * n + i] = rbfPhi(asymKernel, cv::norm(un - controlPoints[k]), asymShape) * scale;
        }
        return;
    }
    // r^2 log r = r^2 log(r^2) / 2, with every logarithm of the block in one vectorised call: the
    // lattice columns are most of the cost of building the fit's normal equations.
    // Column by column (one centre at a time), so that the writes are contiguous.
    std::vector<double> ux(n), uy(n), r2((size_t)n * K), logr2(r2.size());
    for (int i = 0; i < n; i++)
    {
        const Point2d un = (u[i] - origin) * (1.0 / scale);
        ux[i] = un.x;
        uy[i] = un.y;
    }
    for (int k = 0; k < K; k++)
    {
        const double cx = controlPoints[k].x, cy = controlPoints[k].y;
        double* col = &r2[(size_t)k * n];
        for (int i = 0; i < n; i++)
        {
            const double dx = ux[i] - cx, dy = uy[i] - cy;
            col[i] = dx * dx + dy * dy;
        }
    }
    cv::log(Mat(1, (int)r2.size(), CV_64F, r2.data()), Mat(1, (int)logr2.size(), CV_64F, logr2.data()));
    for (size_t j = 0; j < r2.size(); j++)
        phi[j] = r2[j] > 0 ? 0.5 * scale * r2[j] * logr2[j] : 0.0;
}

void DistortionModel::getLinear(double* p) const
{
    int idx = 0;
    for (double w : radialWeights)
        p[idx++] = w;
    const int K = numControl();
    for (int k = 0; k < K; k++)
    {
        p[idx + k] = controlWeights[k][0];
        p[idx + K + k] = controlWeights[k][1];
    }
    idx += 2 * K;
    for (int i = 0; i < numQuadratic(); i++)
        p[idx++] = quadratic[i];
    for (int i = 0; i < numQuartic(); i++)
        p[idx++] = quartic[i];
    for (double c : polyCoeffs)
        p[idx++] = c;
}

void DistortionModel::setLinear(const double* p)
{
    int idx = 0;
    radialWeights.resize(radii.size());
    for (double& w : radialWeights)
        w = p[idx++];
    const int K = numControl();
    controlWeights.resize(K);
    for (int k = 0; k < K; k++)
        controlWeights[k] = Vec2d(p[idx + k], p[idx + K + k]);
    idx += 2 * K;
    quadratic = Vec2d();
    for (int i = 0; i < numQuadratic(); i++)
        quadratic[i] = p[idx++];
    quartic = Vec2d();
    for (int i = 0; i < numQuartic(); i++)
        quartic[i] = p[idx++];
    polyCoeffs.resize(polyTerms.size());
    for (double& c : polyCoeffs)
        c = p[idx++];
}

}}} // namespace cv::microdistort::detail
