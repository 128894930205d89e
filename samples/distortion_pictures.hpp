// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// Pictures of a fitted cv::microdistort::GenericDistortion for the samples: the distortion field,
// the radial profile with the nodes, the residuals of the nodes and the uncertainty map. Every
// picture has a title with its numbers, a colour bar or labelled axes, and a scale.

#ifndef MICRODISTORT_SAMPLES_DISTORTION_PICTURES_HPP
#define MICRODISTORT_SAMPLES_DISTORTION_PICTURES_HPP

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/microdistort.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace distortion_pictures {

//! The nodes of one view as the fit saw them.
struct ViewNodes
{
    std::vector<cv::Point2d> target;   //!< target units (z = 0)
    std::vector<cv::Point2d> image;    //!< px, distorted image
};

const cv::Scalar kInk = cv::Scalar::all(0);

//! Downscaling that makes a picture of the image about 1000 px wide.
inline int pictureScale(cv::Size imageSize)
{
    return std::max(1, cvRound(imageSize.width / 1000.0));
}

inline void text(cv::Mat& canvas, const std::string& s, cv::Point at, double size = 0.45)
{
    cv::putText(canvas, s, at, cv::FONT_HERSHEY_SIMPLEX, size, kInk, 1, cv::LINE_AA);
}

//! A length of 1, 2 or 5 times a power of ten near `x`.
inline double roundLength(double x)
{
    const double p = std::pow(10.0, std::floor(std::log10(std::max(x, 1e-12))));
    return x >= 5 * p ? 5 * p : x >= 2 * p ? 2 * p : p;
}

/** `picture` with a title bar above it and a colour bar (viridis, 0 .. maxValue, `unit`) on its
    right; `notes` are written under the colour bar. */
inline cv::Mat withColorBar(const cv::Mat& picture, const std::string& title, double maxValue, const std::string& label,
                            const std::vector<std::string>& notes = std::vector<std::string>())
{
    const int titleHeight = 36, legendWidth = 230, barWidth = 24;
    cv::Mat canvas(picture.rows + titleHeight, picture.cols + legendWidth, CV_8UC3, cv::Scalar::all(255));
    picture.copyTo(canvas(cv::Rect(0, titleHeight, picture.cols, picture.rows)));
    text(canvas, title, cv::Point(8, 24), 0.55);
    const int x0 = picture.cols + 20, top = titleHeight + 40;
    const int bottom = std::max(top + 60, titleHeight + picture.rows - 30 - 20 * (int)notes.size());
    for (int y = top; y <= bottom; y++)
    {
        cv::Mat level(1, 1, CV_8U, cv::Scalar(255.0 * (bottom - y) / (bottom - top))), color;
        cv::applyColorMap(level, color, cv::COLORMAP_VIRIDIS);
        cv::line(canvas, cv::Point(x0, y), cv::Point(x0 + barWidth, y), cv::Scalar(color.at<cv::Vec3b>(0)));
    }
    text(canvas, label, cv::Point(x0, top - 15));
    for (int k = 0; k <= 4; k++)
    {
        const int y = bottom - (bottom - top) * k / 4;
        cv::line(canvas, cv::Point(x0 + barWidth, y), cv::Point(x0 + barWidth + 5, y), kInk);
        text(canvas, cv::format("%.3g px", maxValue * k / 4), cv::Point(x0 + barWidth + 10, y + 5));
    }
    for (size_t i = 0; i < notes.size(); i++)
        text(canvas, notes[i], cv::Point(x0, bottom + 30 + 20 * (int)i), 0.4);
    return canvas;
}

//! `values` (CV_32F) as a viridis heat map scaled to 0 .. maxValue.
inline cv::Mat heatMap(const cv::Mat& values, double maxValue)
{
    cv::Mat v8u, heat;
    values.convertTo(v8u, CV_8U, 255.0 / std::max(maxValue, 1e-12));
    cv::applyColorMap(v8u, heat, cv::COLORMAP_VIRIDIS);
    return heat;
}

//! [field]
/** The distortion at the ideal points u that no pinhole camera can undo: D(u) - H(u), with H the
    homography closest to D over these points. The rest of D(u) - u is a tilt of the target or a
    change of magnification, which a metrologist calibrates away with a scale bar, and which the
    model's gauge may put in or leave out. */
inline std::vector<cv::Point2d> frameFreeDistortion(const cv::microdistort::GenericDistortion& model,
                                                    const std::vector<cv::Point2d>& ideal)
{
    std::vector<cv::Point2d> distorted, projected;
    model.distortPoints(ideal, distorted);
    cv::perspectiveTransform(ideal, projected, cv::findHomography(ideal, distorted, 0));
    for (size_t i = 0; i < ideal.size(); i++)
        distorted[i] -= projected[i];
    return distorted;
}

//! The frame-free distortion field: magnitude heat map, arrows, the centre of distortion.
inline cv::Mat drawDistortionField(const cv::microdistort::GenericDistortion& model)
{
    const int cell = 48;
    const cv::Size imageSize = model.getImageSize();
    const int down = pictureScale(imageSize);
    const cv::Size small(imageSize.width / down, imageSize.height / down);
    std::vector<cv::Point2d> ideal;
    for (int y = 0; y < small.height; y++)
        for (int x = 0; x < small.width; x++)
            ideal.push_back(cv::Point2d((x + 0.5) * down - 0.5, (y + 0.5) * down - 0.5));
    const std::vector<cv::Point2d> field = frameFreeDistortion(model, ideal);
    cv::Mat magnitude(small, CV_32F);
    for (int i = 0; i < (int)ideal.size(); i++)
        magnitude.at<float>(i / small.width, i % small.width) = (float)cv::norm(field[i]);
    double maxMag = 0;
    cv::minMaxLoc(magnitude, nullptr, &maxMag);
    maxMag = std::max(maxMag, 1e-3);

    cv::Mat heat = heatMap(magnitude, maxMag);
    const double arrowScale = 0.9 * cell / maxMag;   // the longest arrow spans 0.9 cell
    for (int y = cell / 2; y < small.height; y += cell)
        for (int x = cell / 2; x < small.width; x += cell)
        {
            const int i = y * small.width + x;
            const cv::Point2d from(x, y), to = from + field[i] * arrowScale;
            cv::arrowedLine(heat, from, to, cv::Scalar::all(255), 1, cv::LINE_AA, 0, 0.25);
        }
    cv::drawMarker(heat, model.getCenter() * (1.0 / down), cv::Scalar(0, 0, 255), cv::MARKER_CROSS, 24, 2, cv::LINE_AA);
    const double legendPx = roundLength(maxMag / 2);
    // The first two note lines are left free for the arrow's legend.
    cv::Mat canvas = withColorBar(heat, cv::format("distortion beyond the best homography |D(u) - H(u)|: largest "
                                                   "%.2f px", maxMag), maxMag, "|D(u) - H(u)|",
                                  { "", "", "red +: centre of distortion" });
    const cv::Point arrowFrom(small.width + 20, canvas.rows - 60);
    cv::arrowedLine(canvas, arrowFrom, arrowFrom + cv::Point(cvRound(legendPx * arrowScale), 0), kInk, 1, cv::LINE_AA, 0, 0.25);
    text(canvas, cv::format("arrow: %g px", legendPx), arrowFrom + cv::Point(0, 20), 0.4);
    return canvas;
}

//! [field]

/** The radial profile delta(rho) of the model out to the farthest image corner, with every node's
    observed displacement along the radius less the model's asymmetric part (the profile plus the
    node's residual along the radius, magnified by `magnify`), so that the scatter shows how well
    the profile follows the nodes and how far they reach; rejected nodes in red. */
inline cv::Mat drawRadialProfile(const cv::microdistort::GenericDistortion& model, const std::vector<ViewNodes>& views)
{
    const cv::Size plot(760, 440), margin(80, 60);
    const cv::Point2d c = model.getCenter();
    const cv::Size size = model.getImageSize();
    double rhoMax = 0;
    for (cv::Point2d corner : { cv::Point2d(0, 0), cv::Point2d(size.width, 0), cv::Point2d(0, size.height),
                                cv::Point2d(size.width, size.height) })
        rhoMax = std::max(rhoMax, cv::norm(corner - c));
    std::vector<double> rho;
    for (int i = 0; i <= 200; i++)
        rho.push_back(rhoMax * i / 200);
    cv::Mat curve;
    model.computeRadialProfile(rho, curve);

    double lo = 0, hi = 0;
    cv::minMaxLoc(curve, &lo, &hi);
    // Residuals magnified so that 3 RMS span a tenth of the profile's range.
    const double magnify = std::max(1.0, roundLength(0.1 * std::max(hi - lo, 1e-3) / (3 * std::max(model.getRMS(), 1e-9))));
    std::vector<cv::Point2d> nodes;
    std::vector<bool> used;
    for (int v = 0; v < (int)views.size(); v++)
    {
        cv::Mat mask, residuals;
        model.getInlierMask(v, mask);
        model.getNodeResiduals(v, residuals);
        std::vector<cv::Point2d> ideal;   // the nodes in the ideal frame: the view's homography applied
        cv::perspectiveTransform(views[v].target, ideal, model.getHomography(v));
        std::vector<double> nodeRho;
        std::vector<cv::Point2d> along;
        for (size_t i = 0; i < ideal.size(); i++)
        {
            const cv::Point2d e = ideal[i] - c;
            nodeRho.push_back(cv::norm(e));
            along.push_back(nodeRho.back() > 0 ? e * (1.0 / nodeRho.back()) : cv::Point2d(0, 0));
        }
        cv::Mat delta;
        model.computeRadialProfile(nodeRho, delta);
        for (size_t i = 0; i < nodeRho.size(); i++)
        {
            const double r = residuals.at<cv::Point2d>((int)i).dot(along[i]);
            nodes.push_back(cv::Point2d(nodeRho[i], delta.at<double>((int)i) + magnify * r));
            used.push_back(mask.at<uchar>((int)i) != 0);
        }
    }
    for (size_t i = 0; i < nodes.size(); i++)
        if (used[i])
        {
            lo = std::min(lo, nodes[i].y);
            hi = std::max(hi, nodes[i].y);
        }
    const double pad = 0.05 * std::max(hi - lo, 1e-3);
    lo -= pad;
    hi += pad;

    cv::Mat canvas(plot.height + 2 * margin.height, plot.width + 2 * margin.width, CV_8UC3, cv::Scalar::all(255));
    const auto at = [&](double r, double d) {
        return cv::Point(margin.width + cvRound(plot.width * r / rhoMax),
                         margin.height + cvRound(plot.height * (hi - d) / (hi - lo)));
    };
    cv::rectangle(canvas, at(0, hi), at(rhoMax, lo), kInk);
    const double dr = roundLength(rhoMax / 6), dd = roundLength((hi - lo) / 6);
    for (double r = 0; r <= rhoMax; r += dr)
    {
        cv::line(canvas, at(r, lo), at(r, lo) + cv::Point(0, 5), kInk);
        text(canvas, cv::format("%g", r), at(r, lo) + cv::Point(-15, 22), 0.4);
    }
    for (double d = std::ceil(lo / dd) * dd; d <= hi; d += dd)
    {
        cv::line(canvas, at(0, d), at(0, d) - cv::Point(5, 0), kInk);
        text(canvas, cv::format("%.3g", d), at(0, d) - cv::Point(62, -5), 0.4);
    }
    if (lo < 0 && hi > 0)
        cv::line(canvas, at(0, 0), at(rhoMax, 0), cv::Scalar::all(200));
    for (size_t i = 0; i < nodes.size(); i++)
        if (used[i])
            cv::circle(canvas, at(nodes[i].x, nodes[i].y), 1, cv::Scalar(200, 130, 40), cv::FILLED);
    for (size_t i = 0; i < nodes.size(); i++)
        if (!used[i])
            cv::circle(canvas, at(nodes[i].x, nodes[i].y), 3, cv::Scalar(0, 0, 255), 1, cv::LINE_AA);
    for (int i = 1; i < curve.rows * curve.cols; i++)
        cv::line(canvas, at(rho[i - 1], curve.at<double>(i - 1)), at(rho[i], curve.at<double>(i)), kInk, 2, cv::LINE_AA);

    text(canvas, cv::format("radial profile delta(rho): %d control radii, centre (%.1f, %.1f) px",
                            model.getNumControlRadii(), c.x, c.y), cv::Point(margin.width, 30), 0.55);
    text(canvas, "rho: distance from the centre of distortion, ideal px", cv::Point(margin.width + 180, canvas.rows - 15));
    text(canvas, "delta, px", cv::Point(8, margin.height - 12));
    text(canvas, cv::format("black: model   blue: nodes, profile + %g x their residual along the radius   "
                            "red o: rejected", magnify), cv::Point(margin.width, margin.height - 12), 0.4);
    return canvas;
}

/** The residual vector of every node after the fit, magnified so that the RMS residual spans half
    the nodes' spacing; rejected nodes as red circles. */
inline cv::Mat drawResiduals(const cv::microdistort::GenericDistortion& model, const std::vector<ViewNodes>& views)
{
    const cv::Size size = model.getImageSize();
    const int down = pictureScale(size);
    cv::Mat canvas(size.height / down, size.width / down, CV_8UC3, cv::Scalar::all(255));
    std::vector<cv::Mat> residuals(views.size()), masks(views.size());
    double sumSquares = 0, hullArea = 0;
    int used = 0, rejected = 0;
    for (int v = 0; v < (int)views.size(); v++)
    {
        model.getNodeResiduals(v, residuals[v]);
        model.getInlierMask(v, masks[v]);
        for (int i = 0; i < residuals[v].rows; i++)
            if (masks[v].at<uchar>(i))
            {
                const cv::Point2d r = residuals[v].at<cv::Point2d>(i);
                sumSquares += r.dot(r);
                used++;
            }
            else
                rejected++;
        std::vector<cv::Point2f> p(views[v].image.begin(), views[v].image.end()), hull;
        cv::convexHull(p, hull);
        hullArea += cv::contourArea(hull);
    }
    const double rms = std::sqrt(sumSquares / std::max(used, 1));
    const double spacing = std::sqrt(hullArea / std::max(used + rejected, 1)) / down;   // display px
    const double magnify = 0.5 * spacing / std::max(rms, 1e-9);   // display px per residual px
    const double legendPx = roundLength(rms);
    for (int v = 0; v < (int)views.size(); v++)
        for (int i = 0; i < residuals[v].rows; i++)
        {
            const cv::Point2d p = views[v].image[i] * (1.0 / down);
            const cv::Point2d r = residuals[v].at<cv::Point2d>(i);
            if (!masks[v].at<uchar>(i))
            {
                cv::circle(canvas, p, 6, cv::Scalar(0, 0, 255), 2, cv::LINE_AA);
                continue;
            }
            cv::line(canvas, p, p + r * magnify, cv::Scalar(160, 60, 0), 1, cv::LINE_AA);
            cv::circle(canvas, p, 1, kInk, cv::FILLED);
        }
    const std::string title = cv::format("node residuals after the fit: RMS %.4f px, cross-validated %.4f px, "
                                         "%d rejected", model.getRMS(), model.getCrossValidationError(), rejected);
    const int titleHeight = 36, legendHeight = 40;
    cv::Mat out(canvas.rows + titleHeight + legendHeight, std::max(canvas.cols, 900), CV_8UC3, cv::Scalar::all(255));
    canvas.copyTo(out(cv::Rect(0, titleHeight, canvas.cols, canvas.rows)));
    cv::rectangle(out, cv::Rect(0, titleHeight, canvas.cols, canvas.rows), cv::Scalar::all(160));
    text(out, title, cv::Point(8, 24), 0.55);
    const cv::Point from(10, out.rows - 15);
    const int legendLength = cvRound(legendPx * magnify);
    cv::line(out, from, from + cv::Point(legendLength, 0), cv::Scalar(160, 60, 0), 2);
    text(out, cv::format("%g px residual   (image at 1/%d; red o: rejected as mis-detected)", legendPx, down),
         from + cv::Point(legendLength + 10, 5), 0.4);
    return out;
}

/** The standard deviation of the correction over the image, with the convex hull of each view's
    nodes: outside it the model extrapolates. */
inline cv::Mat drawUncertainty(const cv::microdistort::GenericDistortion& model, const std::vector<ViewNodes>& views)
{
    const cv::Size size = model.getImageSize();
    const int down = pictureScale(size);
    const cv::Size small(size.width / down, size.height / down);
    const cv::Mat scaleDown = (cv::Mat_<double>(3, 3) << 1.0 / down, 0, 0, 0, 1.0 / down, 0, 0, 0, 1);
    cv::Mat sd;
    model.computeUncertaintyMap(small, sd, scaleDown);
    double inside = 0, largest = 0;
    cv::Mat hullMask = cv::Mat::zeros(small, CV_8U);
    std::vector<std::vector<cv::Point> > hulls;
    for (const ViewNodes& v : views)
    {
        std::vector<cv::Point> p, hull;
        for (const cv::Point2d& q : v.image)
            p.push_back(cv::Point(cvRound(q.x / down), cvRound(q.y / down)));
        cv::convexHull(p, hull);
        hulls.push_back(hull);
        cv::fillConvexPoly(hullMask, hull, cv::Scalar(255));
    }
    cv::minMaxLoc(sd, nullptr, &inside, nullptr, nullptr, hullMask);
    cv::minMaxLoc(sd, nullptr, &largest);
    // Scaled to the largest value inside the hulls, so that the fitted region is readable; the
    // extrapolated corners saturate.
    const double top = std::max(inside, 1e-6);
    cv::Mat heat = heatMap(cv::min(sd, top), top);
    cv::polylines(heat, hulls, true, cv::Scalar::all(255), 2, cv::LINE_AA);
    return withColorBar(heat, cv::format("uncertainty of the correction: up to %.4f px inside the nodes, %.3f px "
                                         "in the corners", inside, largest), top, "std. dev.",
                        { "white: hull of the nodes", "(outside: extrapolated;", " the colours saturate)" });
}

} // namespace distortion_pictures

#endif
