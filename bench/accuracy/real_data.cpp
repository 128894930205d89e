// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "real_data.hpp"

#include "support/anchors.hpp"
#include "opencv2/calib3d.hpp"
#include "opencv2/core/utility.hpp"
#include "opencv2/core/utils/filesystem.hpp"
#include "opencv2/imgcodecs.hpp"
#include "opencv2/microdistort.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <numeric>

namespace mdbench {

namespace {

using cv::microdistort::GenericDistortion;

const int kFolds = 5;

/** Sum of squared residuals (px) of the best homography from the target to the corrected points.
    The anchors correct into frames of their own (target units for the warps and splines): the
    residuals are scaled to image pixels by the magnification of the affine map from the corrected
    points to the image points. */
double homographySquares(const std::vector<cv::Point2d>& target, const std::vector<cv::Point2d>& corrected,
                         const std::vector<cv::Point2d>& image)
{
    std::vector<cv::Point2d> mapped;
    cv::perspectiveTransform(target, mapped, cv::findHomography(target, corrected, 0));
    cv::Mat X((int)corrected.size(), 3, CV_64F), Y((int)corrected.size(), 2, CV_64F), A;
    for (int i = 0; i < X.rows; i++)
    {
        X.at<double>(i, 0) = corrected[i].x;
        X.at<double>(i, 1) = corrected[i].y;
        X.at<double>(i, 2) = 1;
        Y.at<double>(i, 0) = image[i].x;
        Y.at<double>(i, 1) = image[i].y;
    }
    cv::solve(X, Y, A, cv::DECOMP_SVD);   // least squares: image ~ [x y 1] A
    const double scale2 = std::abs(A.at<double>(0, 0) * A.at<double>(1, 1) - A.at<double>(0, 1) * A.at<double>(1, 0));
    double s = 0;
    for (size_t i = 0; i < mapped.size(); i++)
        s += std::pow(cv::norm(mapped[i] - corrected[i]), 2);
    return s * scale2;
}

struct Folds
{
    std::vector<std::vector<cv::Point2d>> trainTarget, trainImage, testTarget, testImage;
};

//! A fixed shuffle of the nodes into kFolds folds.
Folds makeFolds(const std::vector<cv::Point2d>& target, const std::vector<cv::Point2d>& image)
{
    std::vector<int> order(target.size());
    std::iota(order.begin(), order.end(), 0);
    cv::RNG rng(1);
    for (size_t i = order.size(); i > 1; i--)
        std::swap(order[i - 1], order[rng.uniform(0, (int)i)]);
    Folds f;
    f.trainTarget.resize(kFolds);
    f.trainImage.resize(kFolds);
    f.testTarget.resize(kFolds);
    f.testImage.resize(kFolds);
    for (size_t k = 0; k < order.size(); k++)
        for (int fold = 0; fold < kFolds; fold++)
        {
            const bool test = (int)(k % kFolds) == fold;
            (test ? f.testTarget : f.trainTarget)[fold].push_back(target[order[k]]);
            (test ? f.testImage : f.trainImage)[fold].push_back(image[order[k]]);
        }
    return f;
}

struct Row
{
    std::map<std::string, double> rms, seconds;
};

//! The pooled held-out residual of every model over the folds.
Row crossValidate(const Folds& f, cv::Size size)
{
    Row row;
    std::map<std::string, double> squares;
    int count = 0;
    for (int fold = 0; fold < kFolds; fold++)
    {
        cv::TickMeter t;
        t.start();
        cv::Ptr<GenericDistortion> ours = GenericDistortion::create();
        ours->fit(f.trainTarget[fold], f.trainImage[fold], size);
        t.stop();
        // Ours predicts a held-out node from its target point as the fit holds it (misplaced rows
        // and columns corrected); "ours-nominal" scores the same correction against the nominal
        // target, which is what the lens alone explains.
        std::vector<cv::Point2d> corrected, moved;
        ours->undistortPoints(f.testImage[fold], corrected);
        ours->correctTargetPoints(f.testTarget[fold], moved);
        squares["ours"] += homographySquares(moved, corrected, f.testImage[fold]);
        squares["ours-nominal"] += homographySquares(f.testTarget[fold], corrected, f.testImage[fold]);
        row.seconds["ours"] += t.getTimeSec() / kFolds;
        row.seconds["ours-nominal"] = row.seconds["ours"];
        for (const cv::Ptr<opencv_test::Anchor>& a : opencv_test::makeAllAnchors())
        {
            if (a->family() & opencv_test::ANCHOR_FAMILY_OPENCV_DEFAULT_UNDISTORT)
                continue;
            cv::TickMeter ta;
            ta.start();
            a->fit(f.trainTarget[fold], f.trainImage[fold], size);
            ta.stop();
            squares[a->name()] += homographySquares(f.testTarget[fold], a->correct(f.testImage[fold]), f.testImage[fold]);
            row.seconds[a->name()] += ta.getTimeSec() / kFolds;
        }
        count += (int)f.testTarget[fold].size();
        std::fprintf(stderr, "  fold %d: ours %.1f s\n", fold, t.getTimeSec());
    }
    for (const auto& s : squares)
        row.rms[s.first] = std::sqrt(s.second / count);
    return row;
}

} // namespace

int runRealData(const RealDataOptions& o)
{
    const std::string folder = cv::utils::fs::join(o.dataDir, "dot-grids");
    if (!cv::utils::fs::isDirectory(folder))
    {
        std::printf("real: %s not found (the project's shared data): skipped\n", folder.c_str());
        return 0;
    }
    std::vector<cv::String> files;
    cv::glob(cv::utils::fs::join(folder, "*.jpg"), files, false);
    std::sort(files.begin(), files.end());
    std::ofstream csv(cv::utils::fs::join(o.out, "real.csv").c_str());
    csv << "image,nodes,model,cv_rms,fit_seconds\n";
    std::printf("\n=== real dot grids: 5-fold cross-validation, RMS px of the held-out nodes after the best homography ===\n");
    std::printf("%-18s %6s %8s %8s %8s %-8s %8s %6s  %s\n", "image", "nodes", "ours", "nominal", "ours s", "best",
                "best rms", "ratio", "others");
    int above = 0;
    for (const std::string& file : files)
    {
        const std::string name = file.substr(file.find_last_of('/') + 1);
        if (o.images != "all" && ("," + o.images + ",").find("," + name + ",") == std::string::npos)
            continue;
        const cv::Mat image = cv::imread(file, cv::IMREAD_GRAYSCALE);
        cv::Mat points, indices;
        const int n = cv::microdistort::findDotGrid(image, points, indices);
        std::vector<cv::Point2d> target, pixels;
        for (int i = 0; i < n; i++)
        {
            target.push_back(cv::Point2d(indices.at<cv::Vec2i>(i)));
            pixels.push_back(points.at<cv::Point2d>(i));
        }
        std::fprintf(stderr, "%s: %d nodes\n", name.c_str(), n);
        const Row row = crossValidate(makeFolds(target, pixels), image.size());
        std::string best, others;
        for (const auto& r : row.rms)
        {
            csv << name << "," << n << "," << r.first << "," << r.second << "," << row.seconds.at(r.first) << "\n";
            if (r.first == "ours" || r.first == "ours-nominal")
                continue;
            others += cv::format("%s %.4f  ", r.first.c_str(), r.second);
            if (best.empty() || r.second < row.rms.at(best))
                best = r.first;
        }
        const double ratio = row.rms.at("ours") / row.rms.at(best);
        above += ratio > 1;
        std::printf("%-18s %6d %8.4f %8.4f %8.1f %-8s %8.4f %6.3f  %s\n", name.c_str(), n, row.rms.at("ours"),
                    row.rms.at("ours-nominal"), row.seconds.at("ours"), best.c_str(), row.rms.at(best), ratio,
                    others.c_str());
        std::fflush(stdout);
    }
    return above;
}

} // namespace mdbench
