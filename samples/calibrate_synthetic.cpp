// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// Calibrates the lens distortion of a microscope from one image of a chessboard with
// cv::microdistort::GenericDistortion. The image is rendered here through a known distortion, so
// the sample needs no data and can report the true error of the correction. It writes to --out:
//   distorted.png         the rendered calibration image
//   corrected.png         the same image corrected by the fitted model
//   distortion_field.png  the fitted distortion field (magnitude heat map + arrows, legend in px)
//   model.yml             the fitted model (GenericDistortion::load() reads it back)

#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/core/utils/filesystem.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/microdistort.hpp>

#include "distortion_pictures.hpp"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

using namespace cv;

namespace {

const char* keys =
    "{ help h   |             | print this help }"
    "{ out o    | demo_output | output directory (created if missing) }"
    "{ width    | 2448        | image width, px }"
    "{ height   | 2048        | image height, px }"
    "{ square   | 100         | chessboard square in the image, px }"
    "{ unit     | 50          | chessboard square on the target, target units (e.g. um) }"
    "{ noise    | 2           | image noise sigma, grey levels }"
    "{ seed     | 20180103    | random seed of the noise }";

//! [truth]
// The optics, unknown to the fit: barrel distortion (division model) about a centre of distortion
// off the image centre, plus decentring. Written distorted -> ideal, so that rendering and the
// error check below are closed form.
struct KnownDistortion
{
    explicit KnownDistortion(Size imageSize)
        : cod(0.5 * (imageSize.width - 1) + 90, 0.5 * (imageSize.height - 1) - 60),
          scale(0.5 * std::hypot(imageSize.width, imageSize.height)),
          lambda(-0.005), p1(3e-4), p2(-2e-4) {}

    Point2d undistort(Point2d d) const
    {
        const Point2d x = (d - cod) * (1.0 / scale);
        const double r2 = x.dot(x);
        const Point2d decentring(2 * p1 * x.x * x.y + p2 * (r2 + 2 * x.x * x.x),
                                 p1 * (r2 + 2 * x.y * x.y) + 2 * p2 * x.x * x.y);
        return cod + (x * (1.0 / (1 + lambda * r2)) + decentring) * scale;
    }

    Point2d cod;
    double scale, lambda, p1, p2;
};
//! [truth]

//! [render]
// A chessboard of `squares` squares of `unit` target units; the target maps to the ideal image by
// the homography H. Every pixel integrates 4x4 samples of the board seen through the distortion;
// then a slight blur (the optics' PSF) and sensor noise.
Mat renderChessboard(Size imageSize, const KnownDistortion& truth, const Matx33d& H, Size squares, double unit,
                     double noiseSigma, RNG& rng)
{
    const int ss = 4;
    const Matx33d Hinv = H.inv();
    Mat coverage(imageSize, CV_32F);
    parallel_for_(Range(0, imageSize.height), [&](const Range& rows) {
        for (int y = rows.start; y < rows.end; y++)
        {
            float* row = coverage.ptr<float>(y);
            for (int x = 0; x < imageSize.width; x++)
            {
                int white = 0;
                for (int j = 0; j < ss; j++)
                    for (int i = 0; i < ss; i++)
                    {
                        const Point2d u = truth.undistort(Point2d(x + (i + 0.5) / ss - 0.5, y + (j + 0.5) / ss - 0.5));
                        const Vec3d a = Hinv * Vec3d(u.x, u.y, 1);
                        const double bx = a[0] / (a[2] * unit), by = a[1] / (a[2] * unit);   // in squares
                        const bool onBoard = bx >= 0 && by >= 0 && bx < squares.width && by < squares.height;
                        white += (!onBoard || (cvFloor(bx) + cvFloor(by)) % 2 != 0) ? 1 : 0;
                    }
                row[x] = (float)white / (ss * ss);
            }
        }
    });
    Mat image = coverage * 190 + 30, noise(imageSize, CV_32F), image8u;
    GaussianBlur(image, image, Size(), 0.7);
    rng.fill(noise, RNG::NORMAL, 0, noiseSigma);
    image += noise;
    image.convertTo(image8u, CV_8U);
    return image8u;
}
//! [render]

//! [evaluate]
// Frame-free error: a perfect correction differs from the truth only by a homography (which a
// metrologist calibrates away with a scale bar), so fit the best one corrected -> truth on the
// points flagged in `fitSet` and return what remains at every point, px. findHomography(..., 0)
// refines its DLT solution on the pixel residual.
std::vector<double> frameFreeResiduals(const std::vector<Point2d>& corrected, const std::vector<Point2d>& truth,
                                       const std::vector<uchar>& fitSet)
{
    std::vector<Point2d> src, dst, mapped;
    for (size_t i = 0; i < corrected.size(); i++)
        if (fitSet[i] && std::isfinite(corrected[i].x) && std::isfinite(corrected[i].y))
        {
            src.push_back(corrected[i]);
            dst.push_back(truth[i]);
        }
    perspectiveTransform(corrected, mapped, findHomography(src, dst, 0));
    std::vector<double> residuals;
    for (size_t i = 0; i < mapped.size(); i++)
        residuals.push_back(norm(mapped[i] - truth[i]));   // NaN where the correction did not converge
    return residuals;
}
//! [evaluate]

//! RMS and max of the residuals where `select` is set, as "rms R max M px".
std::string summary(const std::vector<double>& residuals, const std::vector<uchar>& select)
{
    double ss = 0, maxErr = 0;
    int n = 0, nonFinite = 0;
    for (size_t i = 0; i < residuals.size(); i++)
    {
        if (!select[i])
            continue;
        if (!std::isfinite(residuals[i]))
        {
            nonFinite++;
            continue;
        }
        ss += residuals[i] * residuals[i];
        maxErr = std::max(maxErr, residuals[i]);
        n++;
    }
    return format("rms %7.4f max %7.4f px", std::sqrt(ss / std::max(n, 1)), maxErr) +
           (nonFinite ? format(" (%d points not converged)", nonFinite) : std::string());
}


} // namespace

int main(int argc, char** argv)
{
    CommandLineParser parser(argc, argv, keys);
    parser.about("Calibrates microscope lens distortion from one synthetic chessboard image with "
                 "cv::microdistort::GenericDistortion and reports the error against the known truth.");
    if (parser.has("help"))
    {
        parser.printMessage();
        return 0;
    }
    const std::string outDir = parser.get<std::string>("out");
    const Size imageSize(parser.get<int>("width"), parser.get<int>("height"));
    const double squarePx = parser.get<double>("square");
    const double unit = parser.get<double>("unit");
    const double noiseSigma = parser.get<double>("noise");
    const uint64 seed = parser.get<uint64>("seed");
    if (!parser.check())
    {
        parser.printErrors();
        return 1;
    }
    if (imageSize.width < 200 || imageSize.height < 200 || squarePx < 10 || unit <= 0 || noiseSigma < 0)
    {
        std::cerr << "need width, height >= 200 px, square >= 10 px, unit > 0, noise >= 0" << std::endl;
        return 1;
    }
    utils::fs::createDirectories(outDir);

    //! [target]
    // The board fills the field of view but stays fully inside it (findChessboardCornersSB needs
    // the whole board), with a small rotation and perspective as on a real stage.
    const KnownDistortion truth(imageSize);
    const Size squares(cvFloor(imageSize.width / squarePx - 2.4), cvFloor(imageSize.height / squarePx - 2.4));
    const double angle = 0.006, g = 1.5e-6, s = squarePx / unit;
    const Point2d centre(0.5 * (imageSize.width - 1) + 7.3, 0.5 * (imageSize.height - 1) - 4.1);
    const Matx33d H = Matx33d(1, 0, centre.x, 0, 1, centre.y, 0, 0, 1)
                    * Matx33d(1, 0, 0, 0, 1, 0, g, -0.5 * g, 1)
                    * Matx33d(s * std::cos(angle), -s * std::sin(angle), 0,
                              s * std::sin(angle),  s * std::cos(angle), 0,
                              0, 0, 1)
                    * Matx33d(1, 0, -0.5 * squares.width * unit, 0, 1, -0.5 * squares.height * unit, 0, 0, 1);
    RNG rng(seed);
    const Mat image = renderChessboard(imageSize, truth, H, squares, unit, noiseSigma, rng);
    //! [target]
    std::printf("rendered %dx%d image: %dx%d squares of %g px (%g units), noise %g grey levels\n",
                imageSize.width, imageSize.height, squares.width, squares.height, squarePx, unit, noiseSigma);

    //! [detect]
    const Size patternSize(squares.width - 1, squares.height - 1);   // inner corners
    std::vector<Point2f> corners;
    if (!findChessboardCornersSB(image, patternSize, corners, CALIB_CB_EXHAUSTIVE | CALIB_CB_ACCURACY))
    {
        std::cerr << "chessboard not found" << std::endl;
        return 1;
    }
    // Target coordinates of the corners, in the detector's row-major order.
    std::vector<Point3f> objectPoints;
    for (int j = 1; j <= patternSize.height; j++)
        for (int i = 1; i <= patternSize.width; i++)
            objectPoints.push_back(Point3f((float)(i * unit), (float)(j * unit), 0.f));
    //! [detect]
    std::printf("detected %d corners\n", (int)corners.size());

    //! [fit]
    Ptr<microdistort::GenericDistortion> model = microdistort::GenericDistortion::create();
    const double rms = model->fit(objectPoints, corners, imageSize);
    //! [fit]
    const Size lattice = model->getControlLattice();
    std::printf("fit: RMS %.4f px, cross-validation error %.4f px\n", rms, model->getCrossValidationError());
    std::printf("chosen: %d control radii, control lattice %dx%d, polynomial field degree %d, smoothing %.3g\n",
                model->getNumControlRadii(), lattice.width, lattice.height, model->getPolynomialDegree(),
                model->getSmoothing());
    std::printf("centre of distortion: (%.1f, %.1f) px%s; true (%.1f, %.1f) px\n",
                model->getCenter().x, model->getCenter().y, model->isCenterFallback() ? " (fallback)" : "",
                truth.cod.x, truth.cod.y);
    std::printf("fit report:\n%s\n", model->getFitReport().c_str());

    //! [correct]
    Mat corrected;
    model->undistortImage(image, corrected);
    model->save(utils::fs::join(outDir, "model.yml"));
    //! [correct]
    imwrite(utils::fs::join(outDir, "distorted.png"), image);
    imwrite(utils::fs::join(outDir, "corrected.png"), corrected);
    imwrite(utils::fs::join(outDir, "distortion_field.png"), distortion_pictures::drawDistortionField(*model));

    // Error against the truth, before and after correction. At the nodes: the corrected detections
    // against the true node positions (this includes the detector's noise). Dense: the correction
    // itself on a 16 px grid, with the homography fitted inside the convex hull of the nodes.
    std::vector<Point2d> nodes(corners.begin(), corners.end()), nodesCorrected, nodesTruth;
    model->undistortPoints(nodes, nodesCorrected);
    for (const Point3f& a : objectPoints)
    {
        const Vec3d u = H * Vec3d(a.x, a.y, 1);
        nodesTruth.push_back(Point2d(u[0] / u[2], u[1] / u[2]));
    }
    std::vector<Point2f> hull;
    convexHull(corners, hull);
    std::vector<Point2d> dense, denseCorrected, denseTruth;
    std::vector<uchar> inside;
    for (int y = 0; y < imageSize.height; y += 16)
        for (int x = 0; x < imageSize.width; x += 16)
        {
            dense.push_back(Point2d(x, y));
            denseTruth.push_back(truth.undistort(dense.back()));
            inside.push_back(pointPolygonTest(hull, Point2f((float)x, (float)y), false) >= 0 ? 1 : 0);
        }
    model->undistortPoints(dense, denseCorrected);
    const std::vector<uchar> allNodes(nodes.size(), 1), allDense(dense.size(), 1);
    const std::vector<double> nodes0 = frameFreeResiduals(nodes, nodesTruth, allNodes);
    const std::vector<double> nodes1 = frameFreeResiduals(nodesCorrected, nodesTruth, allNodes);
    const std::vector<double> dense0 = frameFreeResiduals(dense, denseTruth, inside);
    const std::vector<double> dense1 = frameFreeResiduals(denseCorrected, denseTruth, inside);
    const char* row = "  %-32s %-30s | %s\n";
    std::printf("error against the truth, frame-free (after the best homography):\n");
    std::printf(row, "", "uncorrected", "corrected");
    std::printf(row, "nodes (detected corners)", summary(nodes0, allNodes).c_str(), summary(nodes1, allNodes).c_str());
    std::printf(row, "dense grid inside the node hull", summary(dense0, inside).c_str(), summary(dense1, inside).c_str());
    std::printf(row, "dense grid, whole image", summary(dense0, allDense).c_str(), summary(dense1, allDense).c_str());
    std::printf("wrote distorted.png, corrected.png, distortion_field.png, model.yml to %s\n", outDir.c_str());
    return 0;
}
