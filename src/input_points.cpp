// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "precomp.hpp"
#include "input_points.hpp"

namespace cv {
namespace microdistort {
namespace detail {

namespace {

bool isArrayOfArrays(InputArrayOfArrays a)
{
    const _InputArray::KindFlag k = a.kind();
    return k == _InputArray::STD_VECTOR_VECTOR || k == _InputArray::STD_VECTOR_MAT ||
           k == _InputArray::STD_ARRAY_MAT || k == _InputArray::STD_VECTOR_UMAT;
}

// Target nodes: 2 or 3 coordinates (z must be 0), any float depth.
std::vector<Point2d> targetPoints(const Mat& m)
{
    if (m.depth() != CV_32F && m.depth() != CV_64F)
        CV_Error(Error::StsUnsupportedFormat, "objectPoints must be CV_32F or CV_64F");
    const int n3 = m.checkVector(3), n2 = n3 >= 0 ? -1 : m.checkVector(2);
    if (n3 <= 0 && n2 <= 0)
        CV_Error(Error::StsBadSize, "objectPoints must be N x 2 or N x 3 (1 channel) or N x 1 with 2/3 channels");
    const int cn = n3 > 0 ? 3 : 2, n = n3 > 0 ? n3 : n2;
    Mat d;
    m.reshape(1, n).convertTo(d, CV_64F);
    if (!d.isContinuous())
        d = d.clone();
    std::vector<Point2d> pts(n);
    double extent = 0, zmax = 0;
    for (int i = 0; i < n; i++)
    {
        const double* p = d.ptr<double>(i);
        pts[i] = Point2d(p[0], p[1]);
        extent = std::max(extent, std::max(std::abs(p[0]), std::abs(p[1])));
        if (cn == 3)
            zmax = std::max(zmax, std::abs(p[2]));
    }
    if (zmax > 1e-9 * std::max(extent, 1.0))
        CV_Error(Error::StsBadArg, "objectPoints must lie on the plane z = 0 (planar target)");
    return pts;
}

} // namespace

Mat pointsAsDouble(InputArray pts, const char* what)
{
    Mat m = pts.getMat();
    if (m.depth() != CV_32F && m.depth() != CV_64F)
        CV_Error_(Error::StsUnsupportedFormat, ("%s must be CV_32F or CV_64F", what));
    const int n = m.checkVector(2);
    if (n < 0)
        CV_Error_(Error::StsBadSize, ("%s must be N x 2 (1 channel) or N x 1 / 1 x N (2 channels)", what));
    if (m.depth() == CV_64F && m.isContinuous())
        return m.reshape(2, n);
    Mat d;
    m.reshape(2, n).convertTo(d, CV_64F);
    return d.isContinuous() ? d : d.clone();
}

Mat pointPairs(InputArray pts, const char* what)
{
    Mat m = pts.getMat();
    if (m.depth() != CV_32F && m.depth() != CV_64F)
        CV_Error_(Error::StsUnsupportedFormat, ("%s must be CV_32F or CV_64F", what));
    if (m.checkVector(2, -1, false) < 0)
        CV_Error_(Error::StsBadSize, ("%s must be N x 2 (1 channel) or N x 1 / 1 x N (2 channels)", what));
    return m.isContinuous() ? m : m.clone();
}

PointsOutput::PointsOutput(const Mat& like, OutputArray dst) : dst_(dst)
{
    CV_Assert(like.checkVector(2) >= 0);
    dst.create(like.size(), like.type(), -1, true);
    Mat d = dst.getMat();
    direct_ = d.isContinuous();
    target_ = direct_ ? d : Mat(like.size(), like.type());
}

void PointsOutput::finish()
{
    if (!direct_)
        target_.copyTo(dst_.getMat());
}

std::vector<ViewData> collectViews(InputArrayOfArrays objectPoints, InputArrayOfArrays imagePoints)
{
    CV_Assert(!objectPoints.empty() && "objectPoints must not be empty");
    CV_Assert(!imagePoints.empty() && "imagePoints must not be empty");
    std::vector<Mat> obj, img;
    if (isArrayOfArrays(objectPoints))
    {
        CV_Assert(isArrayOfArrays(imagePoints) && "objectPoints is a list of views, so imagePoints must be one too");
        objectPoints.getMatVector(obj);
        imagePoints.getMatVector(img);
    }
    else
    {
        CV_Assert(!isArrayOfArrays(imagePoints) && "imagePoints is a list of views, so objectPoints must be one too");
        obj.push_back(objectPoints.getMat());
        img.push_back(imagePoints.getMat());
    }
    CV_CheckEQ(obj.size(), img.size(), "objectPoints and imagePoints must have the same number of views");

    std::vector<ViewData> views(obj.size());
    for (size_t v = 0; v < obj.size(); v++)
    {
        CV_Check((int)v, !obj[v].empty() && !img[v].empty(), "every view must have points");
        views[v].target = targetPoints(obj[v]);
        const Mat d = pointsAsDouble(img[v], "imagePoints");
        CV_CheckEQ((int)views[v].target.size(), d.rows, "objectPoints and imagePoints must have the same count in every view");
        views[v].image.assign(d.ptr<Point2d>(0), d.ptr<Point2d>(0) + d.rows);
        for (const Point2d& p : views[v].image)
            CV_Check(p.x, std::isfinite(p.x) && std::isfinite(p.y), "imagePoints must be finite");
    }
    return views;
}

}}} // namespace cv::microdistort::detail
