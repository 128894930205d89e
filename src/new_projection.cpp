// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "precomp.hpp"
#include "new_projection.hpp"

namespace cv {
namespace microdistort {
namespace detail {

namespace {

//! px between samples of the image border: the undistorted side bulges negligibly (~1e-5 px) in between
const int kBorderStep = 4;
const int kInteriorGrid = 9;      //!< 9 x 9 grid over the image (as cv::getOptimalNewCameraMatrix) for the outer box
const int kInverseMaxIter = 50;
const double kInverseTol = 1e-8;  //!< px

/** Axis-aligned rectangle by its corners, in the ideal frame. */
struct Box
{
    double x0, y0, x1, y1;
};

/** Samples 0..len with at most kBorderStep between them, both ends included. */
std::vector<double> borderSamples(double len)
{
    const int n = std::max(2, cvCeil(len / kBorderStep) + 1);
    std::vector<double> s(n);
    for (int i = 0; i < n; i++)
        s[i] = len * i / (n - 1);
    return s;
}

} // namespace

Matx33d optimalNewProjection(const DistortionModel& model, double alpha, Size newSize)
{
    CV_INSTRUMENT_REGION();
    CV_Assert(!model.empty());
    CV_CheckGE(newSize.width, 2, "microdistort: the output needs at least 2 columns");
    CV_CheckGE(newSize.height, 2, "microdistort: the output needs at least 2 rows");

    const double W1 = model.imageSize.width - 1, H1 = model.imageSize.height - 1;
    const double inf = std::numeric_limits<double>::infinity();
    // inner: the innermost undistorted point of each side; outer: the bounding box of every sample.
    Box inner = {-inf, -inf, inf, inf}, outer = {inf, inf, -inf, -inf};
    auto ideal = [&](double x, double y, Point2d& u) {
        if (!model.inverse(Point2d(x, y), u, kInverseMaxIter, kInverseTol))
            return false;   // skipped: the other samples still bound the image
        outer.x0 = std::min(outer.x0, u.x);
        outer.y0 = std::min(outer.y0, u.y);
        outer.x1 = std::max(outer.x1, u.x);
        outer.y1 = std::max(outer.y1, u.y);
        return true;
    };
    Point2d u;
    for (double y : borderSamples(H1))
    {
        if (ideal(0, y, u))
            inner.x0 = std::max(inner.x0, u.x);
        if (ideal(W1, y, u))
            inner.x1 = std::min(inner.x1, u.x);
    }
    for (double x : borderSamples(W1))
    {
        if (ideal(x, 0, u))
            inner.y0 = std::max(inner.y0, u.y);
        if (ideal(x, H1, u))
            inner.y1 = std::min(inner.y1, u.y);
    }
    for (int j = 1; j < kInteriorGrid - 1; j++)
        for (int i = 1; i < kInteriorGrid - 1; i++)
            ideal(W1 * i / (kInteriorGrid - 1), H1 * j / (kInteriorGrid - 1), u);

    const Box r = {inner.x0 + alpha * (outer.x0 - inner.x0), inner.y0 + alpha * (outer.y0 - inner.y0),
                   inner.x1 + alpha * (outer.x1 - inner.x1), inner.y1 + alpha * (outer.y1 - inner.y1)};
    const double w = r.x1 - r.x0, h = r.y1 - r.y0;
    if (!(std::isfinite(w) && std::isfinite(h) && w > 0 && h > 0))
        CV_Error(Error::StsError, cv::format("microdistort: no output rectangle for alpha = %g: the undistorted image "
                                             "border does not enclose an area (inner box [%g, %g] x [%g, %g]; a side "
                                             "whose inversion never converged is infinite)",
                                             alpha, inner.x0, inner.x1, inner.y0, inner.y1));
    const double sx = (newSize.width - 1) / w, sy = (newSize.height - 1) / h;
    return Matx33d(sx, 0, -sx * r.x0,
                   0, sy, -sy * r.y0,
                   0, 0, 1);
}

Matx33d planeProjection(const Matx33d& H, Size imageSize, double pixelsPerUnit, Size newSize)
{
    const Matx33d Hinv = H.inv();
    const Vec3d centre((imageSize.width - 1) * 0.5, (imageSize.height - 1) * 0.5, 1);
    const Vec3d a0h = Hinv * centre;
    CV_Check(a0h[2], std::fabs(a0h[2]) > 0, "the view's plane does not reach the image centre");
    const Point2d a0(a0h[0] / a0h[2], a0h[1] / a0h[2]);
    double s = pixelsPerUnit;
    if (!(s > 0))
    {
        // d u / d a of u = H a at a0: (H_ij - u_i H_2j) / w, with u the image centre.
        const double w = H(2, 0) * a0.x + H(2, 1) * a0.y + H(2, 2);
        const double j00 = (H(0, 0) - centre[0] * H(2, 0)) / w, j01 = (H(0, 1) - centre[0] * H(2, 1)) / w;
        const double j10 = (H(1, 0) - centre[1] * H(2, 0)) / w, j11 = (H(1, 1) - centre[1] * H(2, 1)) / w;
        s = std::sqrt(std::fabs(j00 * j11 - j01 * j10));
    }
    CV_Check(s, s > 0 && std::isfinite(s), "the plane's scale must be positive and finite");
    const Matx33d S(s, 0, (newSize.width - 1) * 0.5 - s * a0.x,
                    0, s, (newSize.height - 1) * 0.5 - s * a0.y,
                    0, 0, 1);
    const Matx33d P = S * Hinv;
    return P * (1.0 / P(2, 2));
}

}}} // namespace cv::microdistort::detail
