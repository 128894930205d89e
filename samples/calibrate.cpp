// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// Calibrates the lens distortion of a microscope from real images of a planar target (a dot grid
// or a chessboard, which may overfill the view) or from a points file, with
// cv::microdistort::GenericDistortion. Prints a report and writes the model and four pictures:
//   distortion_field.png  the fitted field D(u) - u (magnitude, arrows, colour bar)
//   radial_profile.png    the radial part delta(rho) with the nodes
//   residuals.png         the residual vectors of the nodes, the rejected ones marked
//   uncertainty.png       the standard deviation of the correction, with the hull of the nodes
// Example:
//   example_microdistort_calibrate dot_pattern_01.jpg --pitch=1 --out=calibration

#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/core/utils/filesystem.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/microdistort.hpp>

#include "distortion_pictures.hpp"
#include "input_files.hpp"

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

using namespace cv;
using distortion_pictures::ViewNodes;

namespace {

const char* keys =
    "{ help h   |                  | print this help }"
    "{ @input   |                  | an image, a folder of images, a glob pattern (\"views/*.png\"), or a points "
    "file (.yml, .yaml, .json, .xml) written by writeCalibrationPoints or by this app's --points }"
    "{ target   | dots             | target in the images: dots (a dot grid) or chessboard }"
    "{ polarity | dark             | dots: dark (on a bright background) or bright (on a dark one) }"
    "{ board    | 5x4              | chessboard: least number of inner corners (columns x rows) visible in each view }"
    "{ pitch    | 1                | lattice step of the target (dot pitch or square size), target units }"
    "{ model m  |                  | model file to write (.yml, .json or .xml); default: model.yml in --out }"
    "{ out o    | calibrate_output | folder for the pictures (created if missing) }"
    "{ points   |                  | also write the detected nodes to this points file }";

bool isPointsFile(const std::string& path)
{
    return input_files::hasExtension(path, { ".yml", ".yaml", ".json", ".xml", ".yml.gz", ".json.gz" });
}

//! One channel, 8-bit or 16-bit as stored (colour images are turned grey).
Mat readGrey(const std::string& file)
{
    Mat image = imread(file, IMREAD_ANYDEPTH | IMREAD_ANYCOLOR);
    if (image.channels() == 3 || image.channels() == 4)
        cvtColor(image, image, image.channels() == 3 ? COLOR_BGR2GRAY : COLOR_BGRA2GRAY);
    return image;
}

//! The target's nodes in one image, printed with what the detector made of the candidates.
ViewNodes detectNodes(const Mat& image, const std::string& name, const CommandLineParser& args)
{
    const double pitch = args.get<double>("pitch");
    Mat points, indices;
    int n = 0;
    TickMeter timer;
    timer.start();
    if (args.get<std::string>("target") == "chessboard")
    {
        int cols = 0, rows = 0;
        if (std::sscanf(args.get<std::string>("board").c_str(), "%dx%d", &cols, &rows) != 2)
            CV_Error(Error::StsBadArg, "--board must be COLUMNSxROWS, e.g. 9x6");
        Mat image8u = image;
        if (image.depth() != CV_8U)
            normalize(image, image8u, 0, 255, NORM_MINMAX, CV_8U);
        n = microdistort::findChessboardGrid(image8u, Size(cols, rows), points, indices, CALIB_CB_ACCURACY);
        timer.stop();
        std::printf("  %s: %d chessboard corners (%.2f s)\n", name.c_str(), n, timer.getTimeSec());
    }
    else
    {
        microdistort::DotGridParams params;
        params.polarity = args.get<std::string>("polarity") == "bright" ? microdistort::DOTS_BRIGHT : microdistort::DOTS_DARK;
        Mat candidates, status;
        n = microdistort::findDotGrid(image, points, indices, params, candidates, status);
        timer.stop();
        int count[4] = { 0, 0, 0, 0 };
        for (int i = 0; i < status.rows; i++)
            count[std::min<int>(status.at<uchar>(i), 3)]++;
        std::printf("  %s: %d dot candidates: %d indexed, %d not connected to the lattice, %d clipped, "
                    "%d rejected (dust, merged dots) (%.2f s)\n", name.c_str(), status.rows,
                    count[microdistort::DOT_INDEXED], count[microdistort::DOT_NOT_INDEXED],
                    count[microdistort::DOT_CLIPPED], count[microdistort::DOT_REJECTED], timer.getTimeSec());
    }
    ViewNodes view;
    for (int i = 0; i < n; i++)
    {
        const Vec2i k = indices.at<Vec2i>(i);
        view.target.push_back(Point2d(k[0] * pitch, k[1] * pitch));
        view.image.push_back(points.at<Point2d>(i));
    }
    return view;
}

//! The views of the input with their nodes, and the image size; empty when nothing was found.
std::vector<ViewNodes> loadViews(const std::string& input, const CommandLineParser& args, Size& imageSize)
{
    std::vector<ViewNodes> views;
    if (isPointsFile(input))
    {
        std::vector<Mat> object, image;
        imageSize = microdistort::readCalibrationPoints(input, object, image);
        for (size_t v = 0; v < object.size(); v++)
        {
            ViewNodes view;
            for (int i = 0; i < object[v].rows; i++)
            {
                view.target.push_back(Point2d(object[v].at<double>(i, 0), object[v].at<double>(i, 1)));
                view.image.push_back(Point2d(image[v].at<double>(i, 0), image[v].at<double>(i, 1)));
            }
            views.push_back(view);
        }
        std::printf("read %d views from %s\n", (int)views.size(), input.c_str());
        return views;
    }
    const std::vector<std::string> files = input_files::imageFiles(input);
    std::printf("detecting the %s target in %d image(s)\n", args.get<std::string>("target").c_str(), (int)files.size());
    for (const std::string& file : files)
    {
        const Mat image = readGrey(file);
        if (image.empty())
            CV_Error(Error::StsError, "cannot read the image " + file);
        if (imageSize.area() > 0 && image.size() != imageSize)
            CV_Error(Error::StsBadSize, "all images must have the same size: " + file + " differs");
        imageSize = image.size();
        ViewNodes view = detectNodes(image, file, args);
        if (view.image.size() >= 12)
            views.push_back(view);
        else
            std::printf("  %s: too few nodes, view left out\n", file.c_str());
    }
    return views;
}

//! Largest frame-free distortion over a grid on the image, with where it is.
double largestDistortion(const microdistort::GenericDistortion& model, Point2d& where)
{
    const Size size = model.getImageSize();
    std::vector<Point2d> ideal;
    for (int y = 0; y <= 32; y++)
        for (int x = 0; x <= 32; x++)
            ideal.push_back(Point2d((size.width - 1) * x / 32.0, (size.height - 1) * y / 32.0));
    const std::vector<Point2d> field = distortion_pictures::frameFreeDistortion(model, ideal);
    double largest = 0;
    for (size_t i = 0; i < ideal.size(); i++)
        if (norm(field[i]) > largest)
        {
            largest = norm(field[i]);
            where = ideal[i];
        }
    return largest;
}

void printReport(const microdistort::GenericDistortion& model, const std::vector<ViewNodes>& views, double seconds)
{
    int found = 0, used = 0;
    for (int v = 0; v < (int)views.size(); v++)
    {
        Mat mask;
        model.getInlierMask(v, mask);
        found += mask.rows;
        used += countNonZero(mask);
    }
    const Point2d c = model.getCenter(), sd = model.getCenterStdDev();
    const Size lattice = model.getControlLattice();
    Point2d where;
    const double largest = largestDistortion(model, where);
    std::printf("\nfit of %d view(s) in %.1f s\n", (int)views.size(), seconds);
    std::printf("  nodes:                 %d found, %d used, %d rejected as mis-detected\n", found, used, found - used);
    std::printf("  centre of distortion:  (%.2f, %.2f) px, std. dev. (%.2f, %.2f) px%s\n", c.x, c.y, sd.x, sd.y,
                model.isCenterFallback() ? " (image centre: the nodes do not determine it)" : "");
    std::printf("  chosen:                %d control radii, lattice %dx%d, polynomial field degree %d, smoothing %.3g\n",
                model.getNumControlRadii(), lattice.width, lattice.height, model.getPolynomialDegree(),
                model.getSmoothing());
    std::printf("  RMS residual:          %.4f px\n", model.getRMS());
    std::printf("  cross-validated:       %.4f px\n", model.getCrossValidationError());
    std::printf("  largest distortion:    %.2f px at (%.0f, %.0f), beyond the best homography\n", largest, where.x,
                where.y);
    std::printf("  reliable:              %s\n", model.isReliable() ? "yes" : "NO (see the report below)");
    std::printf("\nfit report:\n%s\n", model.getFitReport().c_str());
}

} // namespace

int main(int argc, char** argv)
{
    CommandLineParser args(argc, argv, keys);
    args.about("Calibrates microscope lens distortion with cv::microdistort::GenericDistortion from images of a "
               "dot grid or a chessboard (which may overfill the view) or from a points file.");
    if (args.has("help") || !args.has("@input"))
    {
        args.printMessage();
        return args.has("help") ? 0 : 1;
    }
    if (!input_files::optionValuesGiven(args, { "target", "polarity", "board", "model", "out", "points" }))
        return 1;
    const std::string input = args.get<std::string>("@input");
    const std::string outDir = args.get<std::string>("out");
    const std::string modelFile = args.has("model") && !args.get<std::string>("model").empty()
                                  ? args.get<std::string>("model") : utils::fs::join(outDir, "model.yml");
    const std::string pointsFile = args.get<std::string>("points");
    if (!args.check())
    {
        args.printErrors();
        return 1;
    }
    try
    {
        utils::fs::createDirectories(outDir);
        Size imageSize;
        const std::vector<ViewNodes> views = loadViews(input, args, imageSize);
        if (views.empty())
        {
            std::cerr << "no view with nodes in " << input << std::endl;
            return 1;
        }
        std::vector<std::vector<Point2d> > object, image;
        for (const ViewNodes& v : views)
        {
            object.push_back(v.target);
            image.push_back(v.image);
        }
        if (!pointsFile.empty())
            microdistort::writeCalibrationPoints(pointsFile, object, image, imageSize);

        Ptr<microdistort::GenericDistortion> model = microdistort::GenericDistortion::create();
        TickMeter timer;
        timer.start();
        model->fit(object, image, imageSize);
        timer.stop();
        printReport(*model, views, timer.getTimeSec());
        model->save(modelFile);

        imwrite(utils::fs::join(outDir, "distortion_field.png"), distortion_pictures::drawDistortionField(*model));
        imwrite(utils::fs::join(outDir, "radial_profile.png"), distortion_pictures::drawRadialProfile(*model, views));
        imwrite(utils::fs::join(outDir, "residuals.png"), distortion_pictures::drawResiduals(*model, views));
        imwrite(utils::fs::join(outDir, "uncertainty.png"), distortion_pictures::drawUncertainty(*model, views));
        std::printf("wrote %s and distortion_field.png, radial_profile.png, residuals.png, uncertainty.png to %s\n",
                    modelFile.c_str(), outDir.c_str());
        return model->isReliable() ? 0 : 2;
    }
    catch (const cv::Exception& e)
    {
        std::cerr << "calibrate: " << e.err << std::endl;
        return 1;
    }
}
