// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "precomp.hpp"
#include "input_points.hpp"

namespace cv {
namespace microdistort {

namespace {

const char* const kNodeName = "microdistort_points";
const int kFormatVersion = 1;

Mat pointRows(const std::vector<Point2d>& p)
{
    return Mat((int)p.size(), 2, CV_64F, (void*)p.data()).clone();
}

/** One view's array from the file as N x cols CV_64F, checked. */
Mat readPointArray(const FileNode& view, const char* key, bool allowThreeColumns, int v)
{
    Mat m;
    view[key] >> m;
    if (m.empty())
        CV_Error(Error::StsParseError, cv::format("%s: view %d has no %s", kNodeName, v, key));
    if (m.channels() != 1 || !(m.cols == 2 || (allowThreeColumns && m.cols == 3)))
        CV_Error(Error::StsBadSize, cv::format("%s: %s of view %d must be an N x 2%s matrix", kNodeName, key, v,
                                               allowThreeColumns ? " (or N x 3)" : ""));
    Mat d;
    m.convertTo(d, CV_64F);
    return d;
}

} // namespace

void writeCalibrationPoints(const String& filename, InputArrayOfArrays objectPoints, InputArrayOfArrays imagePoints,
                            Size imageSize)
{
    CV_Check(imageSize, imageSize.width > 0 && imageSize.height > 0, "imageSize must not be empty");
    const std::vector<detail::ViewData> views = detail::collectViews(objectPoints, imagePoints);
    FileStorage fs(filename, FileStorage::WRITE);
    if (!fs.isOpened())
        CV_Error(Error::StsError, "writeCalibrationPoints: cannot open " + filename + " for writing");
    fs << kNodeName << "{";
    fs << "format_version" << kFormatVersion;
    fs << "image_size" << imageSize;
    fs << "views" << "[";
    for (const detail::ViewData& view : views)
        fs << "{" << "object_points" << pointRows(view.target) << "image_points" << pointRows(view.image) << "}";
    fs << "]" << "}";
}

Size readCalibrationPoints(const String& filename, OutputArrayOfArrays objectPoints, OutputArrayOfArrays imagePoints)
{
    FileStorage fs(filename, FileStorage::READ);
    if (!fs.isOpened())
        CV_Error(Error::StsError, "readCalibrationPoints: cannot open " + filename);
    const FileNode root = fs[kNodeName];
    if (!root.isMap())
        CV_Error(Error::StsParseError, filename + " has no '" + kNodeName + "' map: not a calibration points file");
    const int version = (int)root["format_version"];
    CV_CheckEQ(version, kFormatVersion, "calibration points file of an unknown format_version");
    Size imageSize;
    root["image_size"] >> imageSize;
    CV_Check(imageSize, imageSize.width > 0 && imageSize.height > 0, "calibration points file: image_size must be positive");
    const FileNode views = root["views"];
    CV_Check((int)views.size(), views.isSeq() && views.size() > 0, "calibration points file: 'views' must be a non-empty list");

    std::vector<Mat> obj, img;
    int v = 0;
    for (FileNodeIterator it = views.begin(); it != views.end(); ++it, ++v)
    {
        obj.push_back(readPointArray(*it, "object_points", true, v));
        img.push_back(readPointArray(*it, "image_points", false, v));
        CV_CheckEQ(obj.back().rows, img.back().rows, "calibration points file: object_points and image_points differ in count");
    }
    objectPoints.create((int)obj.size(), 1, CV_64F);
    imagePoints.create((int)img.size(), 1, CV_64F);
    for (size_t i = 0; i < obj.size(); i++)
    {
        objectPoints.create(obj[i].size(), CV_64F, (int)i, true);
        obj[i].copyTo(objectPoints.getMat((int)i));
        imagePoints.create(img[i].size(), CV_64F, (int)i, true);
        img[i].copyTo(imagePoints.getMat((int)i));
    }
    return imageSize;
}

}} // namespace cv::microdistort
