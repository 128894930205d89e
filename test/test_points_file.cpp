// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "test_precomp.hpp"
#include <fstream>

namespace opencv_test { namespace {

using namespace cv::microdistort;

struct TwoViews
{
    std::vector<std::vector<Point3f> > object;
    std::vector<std::vector<Point2d> > image;
    TwoViews()
    {
        RNG rng(7);
        for (int v = 0; v < 2; v++)
        {
            object.emplace_back();
            image.emplace_back();
            for (int i = 0; i < 10 + 5 * v; i++)
            {
                object[v].push_back(Point3f((float)(i % 4), (float)(i / 4), 0.f));
                image[v].push_back(Point2d(rng.uniform(0.0, 640.0), rng.uniform(0.0, 480.0)));
            }
        }
    }
};

void writeText(const std::string& path, const std::string& text)
{
    std::ofstream f(path);
    f << text;
}

TEST(Microdistort_PointsFile, round_trip_is_exact_in_yaml_and_json)
{
    const TwoViews in;
    for (const char* ext : { ".yml", ".json" })
    {
        const std::string path = cv::tempfile(ext);
        writeCalibrationPoints(path, in.object, in.image, Size(640, 480));
        std::vector<Mat> object, image;
        const Size size = readCalibrationPoints(path, object, image);
        std::remove(path.c_str());
        EXPECT_EQ(Size(640, 480), size) << ext;
        ASSERT_EQ(2u, object.size()) << ext;
        ASSERT_EQ(2u, image.size()) << ext;
        for (int v = 0; v < 2; v++)
        {
            ASSERT_EQ((int)in.image[v].size(), image[v].rows) << ext;
            ASSERT_EQ(CV_64F, image[v].type());
            ASSERT_EQ(2, object[v].cols);
            for (int i = 0; i < image[v].rows; i++)
            {
                EXPECT_EQ(in.image[v][i].x, image[v].at<double>(i, 0)) << ext;
                EXPECT_EQ(in.image[v][i].y, image[v].at<double>(i, 1)) << ext;
                EXPECT_EQ((double)in.object[v][i].x, object[v].at<double>(i, 0)) << ext;
                EXPECT_EQ((double)in.object[v][i].y, object[v].at<double>(i, 1)) << ext;
            }
        }
    }
}

TEST(Microdistort_PointsFile, file_written_by_hand_with_three_columns_is_read)
{
    const std::string path = cv::tempfile(".yml");
    writeText(path, "%YAML:1.0\nmicrodistort_points:\n  format_version: 1\n  image_size: [ 100, 80 ]\n  views:\n"
                    "    - object_points: !!opencv-matrix\n        rows: 2\n        cols: 3\n        dt: f\n"
                    "        data: [ 0, 0, 0, 1, 0, 0 ]\n"
                    "      image_points: !!opencv-matrix\n        rows: 2\n        cols: 2\n        dt: d\n"
                    "        data: [ 10.5, 20, 30, 20.25 ]\n");
    std::vector<Mat> object, image;
    EXPECT_EQ(Size(100, 80), readCalibrationPoints(path, object, image));
    std::remove(path.c_str());
    ASSERT_EQ(1u, object.size());
    EXPECT_EQ(3, object[0].cols);
    EXPECT_EQ(CV_64F, object[0].type());
    EXPECT_EQ(20.25, image[0].at<double>(1, 1));
}

TEST(Microdistort_PointsFile, bad_files_and_inputs_throw_with_the_reason)
{
    std::vector<Mat> object, image;
    EXPECT_THROW(readCalibrationPoints("/nonexistent/points.yml", object, image), cv::Exception);

    const std::string path = cv::tempfile(".yml");
    writeText(path, "%YAML:1.0\nsomething_else: 1\n");
    CV_TEST_EXPECT_EXCEPTION_MESSAGE(readCalibrationPoints(path, object, image), "not a calibration points file");

    writeText(path, "%YAML:1.0\nmicrodistort_points:\n  format_version: 2\n  image_size: [ 100, 80 ]\n  views: []\n");
    CV_TEST_EXPECT_EXCEPTION_MESSAGE(readCalibrationPoints(path, object, image), "format_version");

    writeText(path, "%YAML:1.0\nmicrodistort_points:\n  format_version: 1\n  image_size: [ 100, 80 ]\n  views:\n"
                    "    - object_points: !!opencv-matrix\n        rows: 2\n        cols: 2\n        dt: d\n"
                    "        data: [ 0, 0, 1, 0 ]\n"
                    "      image_points: !!opencv-matrix\n        rows: 1\n        cols: 2\n        dt: d\n"
                    "        data: [ 10, 20 ]\n");
    CV_TEST_EXPECT_EXCEPTION_MESSAGE(readCalibrationPoints(path, object, image), "differ in count");
    std::remove(path.c_str());

    const TwoViews in;
    EXPECT_THROW(writeCalibrationPoints(path, in.object, in.image, Size()), cv::Exception);
    std::vector<std::vector<Point2d> > shorter = in.image;
    shorter[1].pop_back();
    EXPECT_THROW(writeCalibrationPoints(path, in.object, shorter, Size(640, 480)), cv::Exception);
    EXPECT_THROW(writeCalibrationPoints("/nonexistent/dir/points.yml", in.object, in.image, Size(640, 480)),
                 cv::Exception);
}

}} // namespace
