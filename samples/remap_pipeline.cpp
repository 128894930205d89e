// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// Use from an existing pipeline: load a calibrated model once, build the maps once, and correct
// every frame of a video (or camera) with cv::remap.
//   example_microdistort_remap_pipeline model.yml video.avi corrected.avi
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <opencv2/microdistort.hpp>

#include <iostream>
#include <string>

int main(int argc, char** argv)
{
    if (argc < 4)
    {
        std::cerr << "usage: " << argv[0] << " model.yml <video file | camera index> <output video>\n";
        return 1;
    }
    const std::string source = argv[2];
    cv::VideoCapture capture;
    if (source.find_first_not_of("0123456789") == std::string::npos)
        capture.open(std::stoi(source));
    else
        capture.open(source);
    if (!capture.isOpened())
    {
        std::cerr << "cannot open " << source << "\n";
        return 1;
    }
    // Throws, saying why, when the file holds no fitted model.
    cv::Ptr<cv::microdistort::GenericDistortion> model = cv::microdistort::GenericDistortion::load(argv[1]);
    // The maps are the expensive part: once per image size, then one remap per frame.
    cv::Mat map1, map2, frame, corrected;
    model->initUndistortRectifyMap(model->getImageSize(), CV_16SC2, map1, map2);
    cv::VideoWriter writer;
    int frames = 0;
    while (capture.read(frame))
    {
        CV_Assert(frame.size() == model->getImageSize());
        cv::remap(frame, corrected, map1, map2, cv::INTER_LINEAR);
        if (!writer.isOpened())
            writer.open(argv[3], cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25, corrected.size(),
                        corrected.channels() == 3);
        writer.write(corrected);
        frames++;
    }
    std::cout << "corrected " << frames << " frames into " << argv[3] << "\n";
    return 0;
}
