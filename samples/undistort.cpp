// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// Corrects images with a model written by the calibrate sample (or GenericDistortion::save): one
// image, a folder of images, a glob pattern or a video. The maps are built once and applied to
// every image with cv::remap; 8-bit and 16-bit, grey and colour images keep their type. Images are
// written under the same name to --out, the frames of a video as <name>_<frame>.png.
// Example:
//   example_microdistort_undistort model.yml dot_pattern_01.jpg --out=corrected --alpha=0

#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/core/utils/filesystem.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <opencv2/microdistort.hpp>

#include "input_files.hpp"

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

using namespace cv;

namespace {

const char* keys =
    "{ help h        |           | print this help }"
    "{ @model        |           | model file (.yml, .json or .xml) }"
    "{ @input        |           | an image, a folder of images, a glob pattern (\"views/*.tif\") or a video file }"
    "{ out o         | corrected | output folder (created if missing) }"
    "{ alpha         | -1        | output projection: < 0 the ideal frame as it is; 0 .. 1 getOptimalNewProjection(alpha), "
    "0 shows only valid pixels, 1 keeps every source pixel }"
    "{ interpolation | linear    | nearest, linear, cubic or lanczos }";

bool isVideo(const std::string& path)
{
    return input_files::hasExtension(path, { ".avi", ".mp4", ".mov", ".mkv", ".mpg", ".webm" });
}

int interpolationFlag(const std::string& name)
{
    if (name == "nearest") return INTER_NEAREST;
    if (name == "linear") return INTER_LINEAR;
    if (name == "cubic") return INTER_CUBIC;
    if (name == "lanczos") return INTER_LANCZOS4;
    CV_Error(Error::StsBadArg, "--interpolation must be nearest, linear, cubic or lanczos, not " + name);
}

//! The correction of one image size, built once.
struct Correction
{
    Mat map1, map2;
    int interpolation;

    Correction(const microdistort::GenericDistortion& model, double alpha, int interp) : interpolation(interp)
    {
        const Size size = model.getImageSize();
        const Mat P = alpha >= 0 ? model.getOptimalNewProjection(std::min(alpha, 1.0)) : Mat();
        model.initUndistortRectifyMap(size, CV_16SC2, map1, map2, P);
    }

    Mat apply(const Mat& image, const std::string& name) const
    {
        if (image.size() != map1.size())
            CV_Error(Error::StsBadSize, format("%s is %dx%d, the model was calibrated on %dx%d images", name.c_str(),
                                               image.cols, image.rows, map1.cols, map1.rows));
        Mat out;
        remap(image, out, map1, map2, interpolation, BORDER_CONSTANT);
        return out;
    }
};

int correctVideo(const Correction& correction, const std::string& input, const std::string& outDir)
{
    VideoCapture video(input);
    if (!video.isOpened())
        CV_Error(Error::StsError, "cannot open the video " + input);
    const std::string stem = input_files::baseName(input).substr(0, input_files::baseName(input).find_last_of('.'));
    Mat frame;
    int n = 0;
    for (; video.read(frame); n++)
    {
        imwrite(utils::fs::join(outDir, format("%s_%06d.png", stem.c_str(), n)), correction.apply(frame, input));
        std::fprintf(stderr, "\rframe %d", n + 1);
    }
    std::fprintf(stderr, "\n");
    return n;
}

int correctImages(const Correction& correction, const std::vector<std::string>& files, const std::string& outDir)
{
    int n = 0;
    for (const std::string& file : files)
    {
        const Mat image = imread(file, IMREAD_UNCHANGED);   // keeps 16-bit and colour
        std::fprintf(stderr, "\r[%d/%d] %s", ++n, (int)files.size(), file.c_str());
        if (image.empty())
            CV_Error(Error::StsError, "cannot read the image " + file);
        const std::string target = utils::fs::join(outDir, input_files::baseName(file));
        if (!imwrite(target, correction.apply(image, file)))
            CV_Error(Error::StsError, "cannot write " + target);
    }
    std::fprintf(stderr, "\n");
    return n;
}

} // namespace

int main(int argc, char** argv)
{
    CommandLineParser args(argc, argv, keys);
    args.about("Removes lens distortion from images with a cv::microdistort::GenericDistortion model.");
    if (args.has("help") || !args.has("@model") || !args.has("@input"))
    {
        args.printMessage();
        return args.has("help") ? 0 : 1;
    }
    if (!input_files::optionValuesGiven(args, { "out", "interpolation" }))
        return 1;
    const std::string modelFile = args.get<std::string>("@model"), input = args.get<std::string>("@input");
    const std::string outDir = args.get<std::string>("out"), interp = args.get<std::string>("interpolation");
    const double alpha = args.get<double>("alpha");
    if (!args.check())
    {
        args.printErrors();
        return 1;
    }
    try
    {
        const Ptr<microdistort::GenericDistortion> model = microdistort::GenericDistortion::load(modelFile);
        if (!model->isReliable())
            std::cerr << "warning: the model is marked not reliable; its fit report says why:\n"
                      << model->getFitReport() << std::endl;
        TickMeter timer;
        timer.start();
        const Correction correction(*model, alpha, interpolationFlag(interp));
        timer.stop();
        std::printf("maps for %dx%d built in %.3f s\n", correction.map1.cols, correction.map1.rows, timer.getTimeSec());
        utils::fs::createDirectories(outDir);
        int n = 0;
        if (isVideo(input))
            n = correctVideo(correction, input, outDir);
        else
        {
            const std::vector<std::string> files = input_files::imageFiles(input);
            if (files.empty())
                CV_Error(Error::StsError, "no image in " + input);
            n = correctImages(correction, files, outDir);
        }
        std::printf("wrote %d corrected image(s) to %s\n", n, outDir.c_str());
        return 0;
    }
    catch (const cv::Exception& e)
    {
        std::cerr << "\nundistort: " << e.err << std::endl;
        return 1;
    }
}
