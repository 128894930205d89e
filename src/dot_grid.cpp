// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// Dot-grid detection for targets that overfill the view: dots against a local background, their
// centres, and the lattice index of the visible part (findDotGrid, detection.hpp).

#include "precomp.hpp"
#include "nearest_neighbours.hpp"

#include <map>

namespace cv {
namespace microdistort {

DotGridParams::DotGridParams() : polarity(DOTS_DARK), maxDotDiameter(0), refineCenters(false) {}

namespace {

// Regions whose background is below this share of the median background (a vignetted corner,
// the black outside of the field) have no contrast to measure.
const double kMinBackgroundShare = 0.5;
// A dot on a steep illumination gradient (the edge of a vignetted region) is measured against a
// background estimate that lags the gradient, and the uncompensated part of the gradient pulls its
// centroid: on a real grid whose view ends in a dark band, held-out residuals grow from 0.027 px
// with the background flat within 0.5 % over a window's radius to 0.05 px at 2-3 % and 0.46 px
// beyond 12 %. Above this relative change across the window's radius a dot counts as clipped.
const double kMaxShading = 0.02;
// A dot's area relative to the median dot area, and its shape: bounding-box aspect and the share
// of the box it fills (pi / 4 for a disc).
const double kMinAreaRatio = 0.4, kMaxAreaRatio = 2.0, kMaxAspect = 1.7, kMinFill = 0.55;
// A lattice neighbour is accepted within this share of a lattice step of its predicted position.
const double kStepTolerance = 0.3;
// A dot more than this share of a lattice step from the affine map of its indexed neighbours is
// not indexed.
const double kAffineTolerance = 0.25;

//! Radius (px) of the window a dot's centroid is taken over, for dots of radius r: the dot, its
//! blurred edge and a margin.
double centroidWindow(double r)
{
    return 1.25 * r + 2;
}

struct Candidate
{
    Point2d centre;
    int label = 0;
    uchar status = DOT_REJECTED;
};

/** Contrast of every pixel against a background (returned) estimated at a quarter of the resolution by a
    closing (dark dots) or an opening (bright ones) with a kernel wider than a dot; 0 where the
    background is too dark to measure against (valid = 0 there). */
Mat dotContrast(const Mat& image, int polarity, double maxDiameter, Mat& valid, Mat& background)
{
    Mat img;
    image.convertTo(img, CV_32F);
    Mat small;
    resize(img, small, Size(), 0.25, 0.25, INTER_AREA);
    const int k = 2 * cvCeil(0.5 * (maxDiameter / 4 + 2)) + 1;
    const Mat kernel = getStructuringElement(MORPH_RECT, Size(k, k));
    morphologyEx(small, background, polarity == DOTS_DARK ? MORPH_CLOSE : MORPH_OPEN, kernel);
    blur(background, background, Size(k, k));
    resize(background, background, img.size(), 0, 0, INTER_LINEAR);
    std::vector<float> values(background.begin<float>(), background.end<float>());
    std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
    const float minBackground = (float)(kMinBackgroundShare * values[values.size() / 2]);
    Mat contrast(img.size(), CV_32F);
    valid.create(img.size(), CV_8U);
    for (int y = 0; y < img.rows; y++)
    {
        const float* I = img.ptr<float>(y);
        const float* b = background.ptr<float>(y);
        float* w = contrast.ptr<float>(y);
        uchar* v = valid.ptr<uchar>(y);
        for (int x = 0; x < img.cols; x++)
        {
            v[x] = b[x] > minBackground && b[x] > 0;
            w[x] = !v[x] ? 0.f : polarity == DOTS_DARK ? 1.f - I[x] / b[x] : I[x] / b[x] - 1.f;
        }
    }
    return contrast;
}

/** Relative change of the background across a centroid window of radius R about c: the larger of
    its changes along x and y over the window's diameter, per side, relative to its value at c. */
double backgroundShading(const Mat& background, Point2d c, double R)
{
    const auto at = [&](double x, double y) {
        return (double)background.at<float>(std::min(std::max(cvRound(y), 0), background.rows - 1),
                                            std::min(std::max(cvRound(x), 0), background.cols - 1));
    };
    const double dx = std::abs(at(c.x + R, c.y) - at(c.x - R, c.y)), dy = std::abs(at(c.x, c.y + R) - at(c.x, c.y - R));
    return std::max(dx, dy) / (2 * at(c.x, c.y));
}

/** The connected components of the thresholded contrast, classified (DotStatus), with the
    median dot radius. Components too small to be more than noise are left out. */
std::vector<Candidate> classifyBlobs(const Mat& contrast, const Mat& valid, const Mat& background, Mat& labels, double& radius)
{
    Mat w8;
    contrast.convertTo(w8, CV_8U, 255.0);
    Mat binary;
    threshold(w8, binary, 0, 255, THRESH_BINARY | THRESH_OTSU);
    Mat stats, centroids;
    const int n = connectedComponentsWithStats(binary, labels, stats, centroids, 8, CV_32S);
    std::vector<int> areas;
    for (int i = 1; i < n; i++)
        if (stats.at<int>(i, CC_STAT_AREA) >= 5)
            areas.push_back(stats.at<int>(i, CC_STAT_AREA));
    std::vector<Candidate> out;
    radius = 0;
    if (areas.empty())
        return out;
    std::nth_element(areas.begin(), areas.begin() + areas.size() / 2, areas.end());
    const double medianArea = areas[areas.size() / 2];
    radius = std::sqrt(medianArea / CV_PI);
    // A dot is clipped when its centroid window (contrastCentroids()) reaches where there is no
    // background to measure against.
    Mat validWindow;
    const int win = 2 * cvCeil(centroidWindow(radius)) + 1;
    erode(valid, validWindow, getStructuringElement(MORPH_ELLIPSE, Size(win, win)));
    for (int i = 1; i < n; i++)
    {
        const int area = stats.at<int>(i, CC_STAT_AREA);
        if (area < std::max(3.0, 0.1 * medianArea))
            continue;
        const Rect box(stats.at<int>(i, CC_STAT_LEFT), stats.at<int>(i, CC_STAT_TOP), stats.at<int>(i, CC_STAT_WIDTH),
                       stats.at<int>(i, CC_STAT_HEIGHT));
        Candidate c;
        c.label = i;
        c.centre = Point2d(centroids.at<double>(i, 0), centroids.at<double>(i, 1));
        const double aspect = (double)std::max(box.width, box.height) / std::min(box.width, box.height);
        const bool shaped = area >= kMinAreaRatio * medianArea && area <= kMaxAreaRatio * medianArea &&
                            aspect <= kMaxAspect && area >= kMinFill * box.area();
        const bool clipped = box.x == 0 || box.y == 0 || box.x + box.width == contrast.cols ||
                             box.y + box.height == contrast.rows ||
                             !validWindow.at<uchar>(cvRound(c.centre.y), cvRound(c.centre.x)) ||
                             backgroundShading(background, c.centre, centroidWindow(radius)) > kMaxShading;
        c.status = !shaped ? (uchar)DOT_REJECTED : clipped ? (uchar)DOT_CLIPPED : (uchar)DOT_NOT_INDEXED;
        out.push_back(c);
    }
    return out;
}

/** Centroid of the contrast over a disc of 1.25 r + 2 px about the centre, iterated, without the
    pixels of other components: symmetric effects (blur, the threshold) cancel about a dot. */
void contrastCentroids(const Mat& contrast, const Mat& labels, double radius, std::vector<Candidate>& cands)
{
    const double R = centroidWindow(radius), R2 = R * R;
    parallel_for_(Range(0, (int)cands.size()), [&](const Range& range) {
        for (int i = range.start; i < range.end; i++)
        {
            Candidate& c = cands[i];
            if (c.status == DOT_REJECTED)
                continue;
            for (int it = 0; it < 3; it++)
            {
                const int x0 = std::max(0, cvFloor(c.centre.x - R)), x1 = std::min(contrast.cols - 1, cvCeil(c.centre.x + R));
                const int y0 = std::max(0, cvFloor(c.centre.y - R)), y1 = std::min(contrast.rows - 1, cvCeil(c.centre.y + R));
                double sw = 0, sx = 0, sy = 0;
                for (int y = y0; y <= y1; y++)
                {
                    const float* w = contrast.ptr<float>(y);
                    const int* l = labels.ptr<int>(y);
                    for (int x = x0; x <= x1; x++)
                    {
                        const double dx = x - c.centre.x, dy = y - c.centre.y;
                        if (dx * dx + dy * dy > R2 || w[x] <= 0 || (l[x] != 0 && l[x] != c.label))
                            continue;
                        sw += w[x];
                        sx += w[x] * x;
                        sy += w[x] * y;
                    }
                }
                if (sw <= 0)
                    break;
                c.centre = Point2d(sx / sw, sy / sw);
            }
        }
    });
}

/** The two lattice vectors at point s from its neighbours (nb, k per point): the nearest
    neighbour's, and the nearest of about the same length across it; oriented along +x and +y.
    False when s has no such pair. */
bool latticeBasis(const std::vector<Point2d>& p, const std::vector<int>& nb, int k, int s, Point2d& e1, Point2d& e2)
{
    const Point2d v1 = p[nb[(size_t)s * k]] - p[s];
    const double d = cv::norm(v1);
    for (int j = 1; j < k; j++)
    {
        const Point2d v = p[nb[(size_t)s * k + j]] - p[s];
        const double len = cv::norm(v);
        if (len < 0.7 * d || len > 1.4 * d || std::abs(v.dot(v1)) > 0.35 * len * d)
            continue;
        e1 = std::abs(v1.x) >= std::abs(v.x) ? v1 : v;
        e2 = std::abs(v1.x) >= std::abs(v.x) ? v : v1;
        if (e1.x < 0)
            e1 = -e1;
        if (e2.y < 0)
            e2 = -e2;
        return true;
    }
    return false;
}

/** Lattice indices grown from the point nearest `centre`; has[i] = 0 for points not reached. Each
    indexed point predicts its four neighbours with its own lattice vectors, and a neighbour found
    takes over the vector of its step. */
std::vector<Point> growLattice(const std::vector<Point2d>& p, Point2d centre, std::vector<uchar>& has)
{
    const int n = (int)p.size();
    std::vector<Point> index(n);
    has.assign(n, 0);
    if (n < 5)
        return index;
    const int k = std::min(8, n - 1);
    const std::vector<int> nb = detail::nearestNeighbours(p, std::vector<uchar>(n, 1), k);
    std::vector<int> order(n);
    for (int i = 0; i < n; i++)
        order[i] = i;
    std::sort(order.begin(), order.end(), [&](int a, int b) { return cv::norm(p[a] - centre) < cv::norm(p[b] - centre); });
    Point2d e1, e2;
    int seed = -1;
    for (int i = 0; i < std::min(n, 20) && seed < 0; i++)
        if (latticeBasis(p, nb, k, order[i], e1, e2))
            seed = order[i];
    if (seed < 0)
        return index;
    std::vector<Point2d> a1(n), a2(n);
    std::map<std::pair<int, int>, int> taken;
    std::vector<int> queue(1, seed);
    has[seed] = 1;
    a1[seed] = e1;
    a2[seed] = e2;
    taken[std::make_pair(0, 0)] = seed;
    for (size_t head = 0; head < queue.size(); head++)
    {
        const int i = queue[head];
        const Point steps[4] = { Point(1, 0), Point(-1, 0), Point(0, 1), Point(0, -1) };
        for (const Point& st : steps)
        {
            const Point2d v = st.x * a1[i] + st.y * a2[i];
            const Point2d pred = p[i] + v;
            int q = -1;
            double bestDist = kStepTolerance * cv::norm(v);
            for (int j = 0; j < k; j++)
            {
                const int c = nb[(size_t)i * k + j];
                const double dist = cv::norm(p[c] - pred);
                if (dist < bestDist)
                {
                    bestDist = dist;
                    q = c;
                }
            }
            const Point target = index[i] + st;
            if (q < 0 || has[q] || taken.count(std::make_pair(target.x, target.y)))
                continue;
            has[q] = 1;
            index[q] = target;
            taken[std::make_pair(target.x, target.y)] = q;
            a1[q] = st.x != 0 ? (p[q] - p[i]) * st.x : a1[i];
            a2[q] = st.y != 0 ? (p[q] - p[i]) * st.y : a2[i];
            queue.push_back(q);
        }
    }
    return index;
}

/** Drops the indices of points that depart from the affine map (index -> position) of their
    indexed neighbours within two steps by more than kAffineTolerance of a step. */
void checkAffine(const std::vector<Point2d>& p, const std::vector<Point>& index, std::vector<uchar>& has)
{
    std::map<std::pair<int, int>, int> at;
    for (size_t i = 0; i < p.size(); i++)
        if (has[i])
            at[std::make_pair(index[i].x, index[i].y)] = (int)i;
    std::vector<uchar> keep = has;
    for (size_t i = 0; i < p.size(); i++)
    {
        if (!has[i])
            continue;
        Matx33d A = Matx33d::zeros();
        Matx32d b = Matx32d::zeros();
        int count = 0;
        for (int dj = -2; dj <= 2; dj++)
            for (int di = -2; di <= 2; di++)
            {
                const auto it = at.find(std::make_pair(index[i].x + di, index[i].y + dj));
                if ((di == 0 && dj == 0) || it == at.end())
                    continue;
                const Vec3d f(1, di, dj);
                A += f * f.t();
                b += f * Matx12d(p[it->second].x, p[it->second].y);
                count++;
            }
        Matx32d m;
        if (count < 6 || !solve(A, b, m, DECOMP_CHOLESKY))
            continue;   // too few neighbours to judge: the fit's own outlier rejection will
        const double step = 0.5 * (std::hypot(m(1, 0), m(1, 1)) + std::hypot(m(2, 0), m(2, 1)));
        if (cv::norm(p[i] - Point2d(m(0, 0), m(0, 1))) > kAffineTolerance * step)
            keep[i] = 0;
    }
    has = keep;
}

} // namespace

int findDotGrid(InputArray _image, OutputArray imagePoints, OutputArray gridIndices, const DotGridParams& params,
                OutputArray candidates, OutputArray candidateStatus)
{
    CV_INSTRUMENT_REGION();
    const Mat image = _image.getMat();
    CV_Assert(!image.empty() && "findDotGrid: the image is empty");
    CV_CheckEQ(image.channels(), 1, "findDotGrid: the image must be single-channel");
    CV_Check(image.depth(), image.depth() == CV_8U || image.depth() == CV_16U || image.depth() == CV_32F,
             "findDotGrid: the image must be CV_8U, CV_16U or CV_32F");
    CV_Check(params.polarity, params.polarity == DOTS_DARK || params.polarity == DOTS_BRIGHT,
             "findDotGrid: polarity must be DOTS_DARK or DOTS_BRIGHT");
    CV_CheckGE(params.maxDotDiameter, 0.0, "findDotGrid: maxDotDiameter must not be negative");
    const double maxDiameter = params.maxDotDiameter > 0 ? params.maxDotDiameter : std::max(image.cols, image.rows) / 30.0;

    Mat valid, labels, background;
    const Mat contrast = dotContrast(image, params.polarity, maxDiameter, valid, background);
    double radius = 0;
    std::vector<Candidate> cands = classifyBlobs(contrast, valid, background, labels, radius);
    contrastCentroids(contrast, labels, radius, cands);

    std::vector<Point2d> dots;
    std::vector<int> which;
    for (size_t i = 0; i < cands.size(); i++)
        if (cands[i].status == DOT_NOT_INDEXED)
        {
            dots.push_back(cands[i].centre);
            which.push_back((int)i);
        }
    std::vector<uchar> has;
    const std::vector<Point> index = growLattice(dots, Point2d(0.5 * (image.cols - 1), 0.5 * (image.rows - 1)), has);
    checkAffine(dots, index, has);
    if (params.refineCenters && radius >= 1)
    {
        std::vector<uchar> ok;
        std::vector<Point2d> refined = dots;
        refineDotCenters(image, refined, radius, params.polarity,
                         TermCriteria(TermCriteria::COUNT + TermCriteria::EPS, 10, 1e-4), ok);
        for (size_t i = 0; i < dots.size(); i++)
            if (ok[i])
                dots[i] = refined[i];
    }

    std::vector<Point2d> pts;
    std::vector<Point> idx;
    for (size_t i = 0; i < dots.size(); i++)
    {
        cands[which[i]].centre = dots[i];
        if (!has[i])
            continue;
        cands[which[i]].status = DOT_INDEXED;
        pts.push_back(dots[i]);
        idx.push_back(index[i]);
    }
    Mat(pts, true).reshape(2, (int)pts.size()).copyTo(imagePoints);
    Mat(idx, true).reshape(2, (int)idx.size()).copyTo(gridIndices);
    if (candidates.needed() || candidateStatus.needed())
    {
        std::vector<Point2d> all;
        std::vector<uchar> status;
        for (const Candidate& c : cands)
        {
            all.push_back(c.centre);
            status.push_back(c.status);
        }
        if (candidates.needed())
            Mat(all, true).reshape(2, (int)all.size()).copyTo(candidates);
        if (candidateStatus.needed())
            Mat(status, true).copyTo(candidateStatus);
    }
    return (int)pts.size();
}

}} // namespace cv::microdistort
