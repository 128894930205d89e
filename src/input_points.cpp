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

/** What an array is, for error messages: "R x C, K channel(s), depth". */
std::string describe(const Mat& m)
{
    return cv::format("%d x %d, %d channel(s), %s", m.rows, m.cols, m.channels(), depthToString(m.depth()));
}

/** The array itself when continuous, else a continuous copy (a strided slice, as numpy passes it). */
Mat continuous(const Mat& m)
{
    return m.isContinuous() ? m : m.clone();
}

/** Each element a single point of 2 or 3 coordinates: the rows of one N x 2 / N x 3 array, which
    OpenCV's Python bindings pass as one array per row. No view has a single node. */
bool isRowsOfOneView(const std::vector<Mat>& arrays)
{
    for (const Mat& a : arrays)
        if (a.total() * a.channels() != 2 && a.total() * a.channels() != 3)
            return false;
    return arrays.size() > 1;
}

/** The rows of isRowsOfOneView() as one N x K CV_64F array. */
Mat stackRows(const std::vector<Mat>& rows)
{
    const int k = (int)(rows[0].total() * rows[0].channels());
    Mat out((int)rows.size(), k, CV_64F);
    for (size_t i = 0; i < rows.size(); i++)
    {
        CV_CheckEQ((int)(rows[i].total() * rows[i].channels()), k, "every point must have the same number of coordinates");
        continuous(rows[i]).reshape(1, 1).convertTo(out.row((int)i), CV_64F);
    }
    return out;
}

// Target nodes: 2 or 3 coordinates (z must be 0), any float depth.
std::vector<Point2d> targetPoints(const Mat& input)
{
    const Mat m = continuous(input);
    if (m.depth() != CV_32F && m.depth() != CV_64F)
        CV_Error_(Error::StsUnsupportedFormat, ("objectPoints must be CV_32F or CV_64F (got %s)", describe(m).c_str()));
    const int n3 = m.checkVector(3), n2 = n3 >= 0 ? -1 : m.checkVector(2);
    if (n3 <= 0 && n2 <= 0)
        CV_Error_(Error::StsBadSize, ("objectPoints must be N x 2 or N x 3 (1 channel) or N x 1 with 2/3 channels (got %s)",
                                      describe(m).c_str()));
    const int cn = n3 > 0 ? 3 : 2, n = n3 > 0 ? n3 : n2;
    Mat d;
    m.reshape(1, n).convertTo(d, CV_64F);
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
    const Mat m = pointPairs(pts, what);
    const int n = m.checkVector(2);
    if (m.depth() == CV_64F)
        return m.reshape(2, n);
    Mat d;
    m.reshape(2, n).convertTo(d, CV_64F);
    return d;
}

Mat pointPairs(InputArray pts, const char* what)
{
    Mat m = pts.getMat();
    if (m.depth() != CV_32F && m.depth() != CV_64F)
        CV_Error_(Error::StsUnsupportedFormat, ("%s must be CV_32F or CV_64F (got %s)", what, describe(m).c_str()));
    if (m.checkVector(2, -1, false) < 0)
        CV_Error_(Error::StsBadSize, ("%s must be N x 2 (1 channel) or N x 1 / 1 x N (2 channels) (got %s)", what,
                                      describe(m).c_str()));
    return continuous(m);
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
        if (isRowsOfOneView(obj) && isRowsOfOneView(img))
        {
            obj.assign(1, stackRows(obj));
            img.assign(1, stackRows(img));
        }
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

void checkViewsFitImage(const std::vector<ViewData>& views, Size imageSize, int minNodesPerView, int cvFolds)
{
    size_t numNodes = 0;
    for (const ViewData& v : views)
        numNodes += v.target.size();
    if (cvFolds > 0 && (size_t)cvFolds > numNodes)
        CV_Error_(Error::StsOutOfRange, ("Params::cvFolds = %d is more folds than the %d nodes", cvFolds, (int)numNodes));
    // Detectors stay within a pixel of the border; a node beyond it would misplace the
    // normalisation and the maps.
    const Rect2d image(-1.5, -1.5, imageSize.width + 2.0, imageSize.height + 2.0);
    for (const ViewData& v : views)
    {
        CV_CheckGE((int)v.target.size(), minNodesPerView, "too few nodes in a view for GenericDistortion::fit");
        for (const Point2d& p : v.image)
            if (!image.contains(p))
                CV_Error_(Error::StsOutOfRange, ("imagePoints must lie in the image: (%.1f, %.1f) is outside "
                                                 "imageSize %d x %d (width x height)",
                                                 p.x, p.y, imageSize.width, imageSize.height));
    }
}

}}} // namespace cv::microdistort::detail
