// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "precomp.hpp"
#include "persistence.hpp"

namespace cv {
namespace microdistort {
namespace detail {

namespace {

/** Longest raw piece of the report per sequence entry: FileStorage refuses scalars beyond ~4K. */
const size_t kReportPiece = 512;

/** Required key: FileNode reads a missing key as 0 / empty silently. */
FileNode required(const FileNode& fn, const char* key)
{
    FileNode n = fn[key];
    if (n.empty())
        CV_Error(Error::StsParseError, cv::format("microdistort: the model file is missing key '%s'", key));
    return n;
}

/** A number, or a sequence (of sequences) of numbers. */
bool isNumeric(const FileNode& n)
{
    if (n.isInt() || n.isReal())
        return true;
    if (!n.isSeq())
        return false;
    for (FileNodeIterator it = n.begin(); it != n.end(); ++it)
        if (!isNumeric(*it))
            return false;
    return true;
}

// Whether a node has the shape of a value of the tag's type: FileNode reads a string, a map or a
// sequence where a number belongs without complaint, as 0 or as a huge number.
bool hasShapeOf(const FileNode& n, const int*) { return n.isInt(); }
bool hasShapeOf(const FileNode& n, const double*) { return n.isInt() || n.isReal(); }
bool isPair(const FileNode& n) { return n.isSeq() && n.size() == 2 && isNumeric(n); }
bool hasShapeOf(const FileNode& n, const Point2d*) { return isPair(n); }
bool hasShapeOf(const FileNode& n, const Size*) { return isPair(n); }
bool hasShapeOf(const FileNode& n, const Vec2d*) { return isPair(n); }
bool hasShapeOf(const FileNode& n, const Vec4d*) { return n.isSeq() && n.size() == 4 && isNumeric(n); }
template<typename E> bool hasShapeOf(const FileNode& n, const std::vector<E>*) { return n.isNone() || isNumeric(n); }

/** Value of a required key, of the type's shape. */
template<typename T> T readValue(const FileNode& fn, const char* key)
{
    const FileNode n = required(fn, key);
    if (!hasShapeOf(n, (const T*)nullptr))
        CV_Error(Error::StsParseError, cv::format("microdistort: invalid model file: key '%s' does not hold a value "
                                                  "of its type", key));
    T v;
    n >> v;
    return v;
}

/** Flags are written as 0 / 1. */
bool readBool(const FileNode& fn, const char* key)
{
    return readValue<int>(fn, key) != 0;
}

/** XML reads a sequence back as a NONE node when it is empty and as the element itself when it
    holds one string; iterating over either gives the right elements. */
bool isSequence(const FileNode& n)
{
    return n.isSeq() || n.isNone() || n.isString();
}

/** Invalid content is a parse error, like a missing key. */
void parseCheck(bool ok, const char* what)
{
    if (!ok)
        CV_Error(Error::StsParseError, cv::format("microdistort: invalid model file: %s", what));
}

/** The `dt` cv::write() gives a matrix of `type`, for the three types a model file holds. */
const char* matrixFormat(int type)
{
    return type == CV_64FC1 ? "d" : type == CV_64FC2 ? "2d" : "u";
}

/** A matrix node, checked as cv::write() writes one of `type` before cv::read() sees it:
    libopencv_core 4.6's reader overruns stack buffers on a `dt` of more than 64 codes or an n-d
    `sizes` of more than 32 entries, and allocates the declared rows x cols before it counts the
    data (ten lines of text could ask for 80 GB). An empty matrix may have any short `dt`. */
Mat readMatrix(const FileNode& n, int type, const char* what)
{
    const std::string invalid = cv::format("%s is not a matrix of its type", what);
    parseCheck(n.isMap() && n["sizes"].empty(), invalid.c_str());
    const FileNode rows = n["rows"], cols = n["cols"], dt = n["dt"], data = n["data"];
    parseCheck(rows.isInt() && cols.isInt() && dt.isString() && dt.string().size() <= 4, invalid.c_str());
    const int r = (int)rows, c = (int)cols;
    parseCheck(r >= 0 && c >= 0, invalid.c_str());
    if (r > 0 && c > 0)
    {
        // XML reads a single number back as the number itself, not as a sequence of one.
        const double count = data.isSeq() ? (double)data.size() : (data.isInt() || data.isReal()) ? 1 : 0;
        parseCheck(dt.string() == matrixFormat(type) && isNumeric(data) &&
                   count == (double)r * c * CV_MAT_CN(type), invalid.c_str());
    }
    Mat m;
    n >> m;
    return m;
}

bool finite(const Point2d& p) { return std::isfinite(p.x) && std::isfinite(p.y); }
bool finite(const Vec2d& v) { return std::isfinite(v[0]) && std::isfinite(v[1]); }
bool allFinite(const std::vector<double>& v)
{
    return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

/** The format version of the caller's node `fn` (the current one when it holds none). */
int formatVersion(const FileNode& fn)
{
    return fn["version"].empty() ? (int)MODEL_FORMAT_VERSION : (int)fn["version"];
}

/** An RBFKernel, range-checked; RBF_AUTOMATIC only where `automatic` allows it (a parameter). */
int readKernel(const FileNode& fn, const char* key, bool automatic = false)
{
    const int k = readValue<int>(fn, key);
    parseCheck(k >= (automatic ? RBF_AUTOMATIC : RBF_THIN_PLATE) && k <= RBF_INVERSE_MULTIQUADRIC,
               "unknown RBF kernel");
    return k;
}

/** TermCriteria as a map {type, maxCount, epsilon}. */
void writeCriteria(FileStorage& fs, const char* key, const TermCriteria& c)
{
    fs << key << "{" << "type" << c.type << "maxCount" << c.maxCount << "epsilon" << c.epsilon << "}";
}

/** Reads what writeCriteria wrote. */
TermCriteria readCriteria(const FileNode& fn, const char* key)
{
    const FileNode n = required(fn, key);
    return TermCriteria(readValue<int>(n, "type"), readValue<int>(n, "maxCount"), readValue<double>(n, "epsilon"));
}

/** FileStorage mangles some strings (lone quotes, control characters, trailing blanks), so the report
    is written as pieces (one per line, at most kReportPiece bytes) with every byte outside printable
    ASCII, the quotes, '\\', '%', '$' and a final blank as %XX: a string that starts "$base64$" is
    read back as a base64 header, so a report line of that text would save but not load. */
bool isPlain(unsigned char c, bool last)
{
    return c > ' ' ? (c < 0x7f && c != '"' && c != '\'' && c != '\\' && c != '%' && c != '$') : (c == ' ' && !last);
}

/** The report as a sequence of escaped pieces (see isPlain). */
void writeReport(FileStorage& fs, const char* key, const std::string& text)
{
    fs << key << "[";
    for (size_t begin = 0; begin < text.size();)
    {
        size_t end = std::min(text.find('\n', begin), text.size() - 1) + 1;
        end = std::min(end, begin + kReportPiece);
        std::string piece;
        for (size_t i = begin; i < end; i++)
        {
            const unsigned char c = (unsigned char)text[i];
            piece += isPlain(c, i + 1 == end) ? std::string(1, (char)c) : cv::format("%%%02X", c);
        }
        cv::write(fs, String(), piece);   // not operator<<: it would open a structure for "[..." / "{..."
        begin = end;
    }
    fs << "]";
}

/** Value of an upper-case hex digit, -1 for anything else. */
int hexDigit(char c)
{
    return c >= '0' && c <= '9' ? c - '0' : c >= 'A' && c <= 'F' ? c - 'A' + 10 : -1;
}

/** Reads what writeReport wrote. */
std::string readReport(const FileNode& fn, const char* key)
{
    const FileNode n = required(fn, key);
    parseCheck(isSequence(n), "the report is not a sequence");
    std::string text;
    for (FileNodeIterator it = n.begin(); it != n.end(); ++it)
    {
        const std::string piece = (std::string)*it;
        for (size_t i = 0; i < piece.size(); i++)
        {
            if (piece[i] != '%')
            {
                text += piece[i];
                continue;
            }
            const int hi = i + 2 < piece.size() ? hexDigit(piece[i + 1]) : -1;
            const int lo = i + 2 < piece.size() ? hexDigit(piece[i + 2]) : -1;
            parseCheck(hi >= 0 && lo >= 0, "bad escape in the report");
            text += (char)(hi * 16 + lo);
            i += 2;
        }
    }
    return text;
}

/** Every field of the model, as the map `model`. */
void writeModel(FileStorage& fs, const DistortionModel& m)
{
    fs << "model" << "{";
    fs << "imageSize" << m.imageSize << "origin" << m.origin << "scale" << m.scale << "center" << m.center;
    fs << "radialKernel" << m.radialKernel << "radialShape" << m.radialShape;
    fs << "radii" << m.radii << "radialWeights" << m.radialWeights;
    fs << "asymKernel" << m.asymKernel << "asymShape" << m.asymShape << "lattice" << m.lattice;
    fs << "controlPoints" << m.controlPoints << "controlWeights" << m.controlWeights;
    fs << "useQuadratic" << (int)m.useQuadratic << "quadratic" << m.quadratic;
    fs << "useQuartic" << (int)m.useQuartic << "quartic" << m.quartic;
    fs << "polyDegree" << m.polyDegree << "polyCoeffs" << m.polyCoeffs;
    fs << "covariance" << m.covariance;
    fs << "}";
}

/** Reads what writeModel wrote and checks its consistency; `version` is the file's format version
    (version 1 had no quartic tail, versions 1-3 no polynomial field). */
DistortionModel readModel(const FileNode& fn, int version)
{
    const FileNode n = required(fn, "model");
    DistortionModel m;
    m.imageSize = readValue<Size>(n, "imageSize");
    m.origin = readValue<Point2d>(n, "origin");
    m.scale = readValue<double>(n, "scale");
    m.center = readValue<Point2d>(n, "center");
    m.radialKernel = readKernel(n, "radialKernel");
    m.radialShape = readValue<double>(n, "radialShape");
    m.radii = readValue<std::vector<double> >(n, "radii");
    m.radialWeights = readValue<std::vector<double> >(n, "radialWeights");
    m.asymKernel = readKernel(n, "asymKernel");
    m.asymShape = readValue<double>(n, "asymShape");
    m.lattice = readValue<Size>(n, "lattice");
    m.controlPoints = readValue<std::vector<Point2d> >(n, "controlPoints");
    m.controlWeights = readValue<std::vector<Vec2d> >(n, "controlWeights");
    m.useQuadratic = readBool(n, "useQuadratic");
    m.quadratic = readValue<Vec2d>(n, "quadratic");
    if (version >= 2)
    {
        m.useQuartic = readBool(n, "useQuartic");
        m.quartic = readValue<Vec2d>(n, "quartic");
    }
    if (version >= 4)
    {
        const int degree = readValue<int>(n, "polyDegree");
        parseCheck(degree == 0 || (degree >= 2 && degree <= kMaxPolynomialDegree), "invalid polynomial field degree");
        m.setPolynomial(degree);
        const std::vector<double> c = readValue<std::vector<double> >(n, "polyCoeffs");
        parseCheck(c.size() == m.polyTerms.size(), "the polynomial field's coefficients do not match its degree");
        m.polyCoeffs = c;
    }
    m.covariance = readMatrix(required(n, "covariance"), CV_64FC1, "the covariance");

    parseCheck(m.imageSize.width > 0 && m.imageSize.height > 0, "the image size is not positive");
    parseCheck(m.imageSize.width <= kMaxImageSide && m.imageSize.height <= kMaxImageSide,
               "the image size exceeds 32768 px a side");
    parseCheck(m.scale > 0 && std::isfinite(m.scale), "the normalisation scale is not positive");
    parseCheck(m.radialWeights.size() == m.radii.size(), "radii and radial weights differ in number");
    parseCheck(m.controlWeights.size() == m.controlPoints.size() && (int)m.controlPoints.size() == m.lattice.area(),
               "the control lattice, its points and weights differ in number");
    parseCheck(m.covariance.empty() || (m.covariance.type() == CV_64FC1 && m.covariance.rows == m.numLinear() &&
                                        m.covariance.cols == m.numLinear()),
               "the covariance does not match the linear parameters");
    // A non-finite number would not fail here but give NaN for every point.
    parseCheck(finite(m.origin) && finite(m.center), "the origin or the centre of distortion is not finite");
    parseCheck(std::isfinite(m.radialShape) && std::isfinite(m.asymShape), "a kernel shape is not finite");
    parseCheck(allFinite(m.radii) && allFinite(m.radialWeights), "a control radius or radial weight is not finite");
    for (size_t k = 0; k < m.controlPoints.size(); k++)
        parseCheck(finite(m.controlPoints[k]) && finite(m.controlWeights[k]),
                   "a control point or lattice weight is not finite");
    parseCheck(finite(m.quadratic) && finite(m.quartic) && allFinite(m.polyCoeffs),
               "a tail or polynomial field coefficient is not finite");
    parseCheck(m.covariance.empty() || cv::checkRange(m.covariance), "the covariance is not finite");
    return m;
}

/** Coordinates and their offsets as an N x 3 CV_64FC1 table (coordinate, dx, dy). */
Mat offsetTable(const std::vector<double>& coords, const std::vector<Vec2d>& offsets)
{
    Mat t((int)coords.size(), 3, CV_64FC1);
    for (int i = 0; i < t.rows; i++)
    {
        t.at<double>(i, 0) = coords[i];
        t.at<double>(i, 1) = offsets[i][0];
        t.at<double>(i, 2) = offsets[i][1];
    }
    return t;
}

/** One table of offsetTable(): coordinates increasing, every number finite. */
void readOffsetTable(const FileNode& n, const char* what, std::vector<double>& coords, std::vector<Vec2d>& offsets)
{
    const Mat t = readMatrix(required(n, what), CV_64FC1, what);
    parseCheck(t.empty() || (t.type() == CV_64FC1 && t.cols == 3), "a target offset table is not N x 3 CV_64FC1");
    for (int i = 0; i < t.rows; i++)
    {
        const double c = t.at<double>(i, 0);
        const Vec2d d(t.at<double>(i, 1), t.at<double>(i, 2));
        parseCheck(std::isfinite(c) && finite(d), "a target offset is not finite");
        parseCheck(coords.empty() || c > coords.back(), "the target offsets' coordinates do not increase");
        coords.push_back(c);
        offsets.push_back(d);
    }
}

void readTargetOffsets(const FileNode& n, TargetOffsets& out)
{
    TargetOffsets t;
    t.tolerance = readValue<double>(n, "tolerance");
    parseCheck(std::isfinite(t.tolerance) && t.tolerance >= 0, "the target offsets' tolerance is not a finite non-negative number");
    readOffsetTable(n, "rowOffsets", t.rowY, t.rowOffset);
    readOffsetTable(n, "columnOffsets", t.columnX, t.columnOffset);
    out = t;
}

} // namespace

void writeParams(FileStorage& fs, const GenericDistortion::Params& p)
{
    fs << "params" << "{";
    fs << "radialKernel" << p.radialKernel << "numControlRadii" << p.numControlRadii;
    fs << "asymmetricKernel" << p.asymmetricKernel << "controlLattice" << p.controlLattice;
    fs << "polynomialDegree" << p.polynomialDegree;
    fs << "smoothing" << p.smoothing << "useAsymmetric" << (int)p.useAsymmetric;
    fs << "estimateCenter" << (int)p.estimateCenter << "fixedCenter" << p.fixedCenter;
    fs << "numCentralNodes" << p.numCentralNodes << "cvFolds" << p.cvFolds;
    fs << "rejectOutliers" << (int)p.rejectOutliers << "estimateTargetOffsets" << (int)p.estimateTargetOffsets;
    writeCriteria(fs, "criteria", p.criteria);
    writeCriteria(fs, "inverseCriteria", p.inverseCriteria);
    fs << "}";
}

void readParams(const FileNode& fn, GenericDistortion::Params& out)
{
    const int version = formatVersion(fn);
    const FileNode n = required(fn, "params");
    GenericDistortion::Params p;
    p.radialKernel = readKernel(n, "radialKernel");
    p.numControlRadii = readValue<int>(n, "numControlRadii");
    p.asymmetricKernel = readKernel(n, "asymmetricKernel", true);
    p.controlLattice = readValue<Size>(n, "controlLattice");
    p.polynomialDegree = version >= 4 ? readValue<int>(n, "polynomialDegree") : 0;
    p.smoothing = readValue<double>(n, "smoothing");
    p.useAsymmetric = readBool(n, "useAsymmetric");
    p.estimateCenter = readBool(n, "estimateCenter");
    p.fixedCenter = readValue<Point2d>(n, "fixedCenter");
    p.numCentralNodes = readValue<int>(n, "numCentralNodes");
    p.cvFolds = readValue<int>(n, "cvFolds");
    p.rejectOutliers = version >= 5 ? readBool(n, "rejectOutliers") : false;   // older fits used every node
    p.estimateTargetOffsets = version >= 6 ? readBool(n, "estimateTargetOffsets") : false;   // nor moved the target
    p.criteria = readCriteria(n, "criteria");
    p.inverseCriteria = readCriteria(n, "inverseCriteria");
    out = p;
}

namespace {

/** The map `selectionSpread`: its box (x, y, width, height) and grid, empty for no spread. */
SelectionSpread readSelectionSpread(const FileNode& n)
{
    parseCheck(n.isMap(), "selectionSpread is not a map");
    const Vec4d box = readValue<Vec4d>(n, "box");
    const Mat grid = readMatrix(required(n, "grid"), CV_64FC1, "the selection spread's grid");
    if (grid.empty())
        return SelectionSpread();
    parseCheck(grid.type() == CV_64FC1 && grid.rows >= 2 && grid.cols >= 2,
               "the selection spread's grid is not a CV_64FC1 matrix of 2 x 2 nodes or more");
    parseCheck(checkRange(grid, true, nullptr, 0, DBL_MAX), "the selection spread's grid is not finite and >= 0");
    parseCheck(std::isfinite(box[0]) && std::isfinite(box[1]) && std::isfinite(box[2]) && std::isfinite(box[3]) &&
               box[2] > 0 && box[3] > 0, "the selection spread's box is not finite with a positive size");
    return SelectionSpread(grid, Rect2d(box[0], box[1], box[2], box[3]));
}

} // namespace

void writeState(FileStorage& fs, const ModelState& s)
{
    writeModel(fs, s.model);
    fs << "homographies" << "[";
    for (const Matx33d& H : s.homographies)
        fs << Mat(H);
    fs << "]";
    fs << "residuals" << "[";
    for (const Mat& r : s.residuals)
        fs << r;
    fs << "]";
    fs << "inlierMasks" << "[";
    for (const Mat& m : s.inlierMasks)
        fs << m;
    fs << "]";
    const TargetOffsets& t = s.targetOffsets;
    fs << "targetOffsets" << "{";
    fs << "tolerance" << t.tolerance;
    fs << "rowOffsets" << offsetTable(t.rowY, t.rowOffset) << "columnOffsets" << offsetTable(t.columnX, t.columnOffset);
    fs << "}";
    fs << "nodeHull" << Mat(s.nodeHull, false).reshape(1, (int)s.nodeHull.size());
    const Rect2d& box = s.selectionSpread.box();
    fs << "selectionSpread" << "{" << "box" << Vec4d(box.x, box.y, box.width, box.height)
       << "grid" << s.selectionSpread.grid() << "}";
    fs << "fit" << "{";
    fs << "rms" << s.rms << "cvError" << s.cvError << "smoothing" << s.smoothing;
    fs << "centerFallback" << (int)s.centerFallback << "centerStdDev" << s.centerStdDev;
    fs << "reliable" << (int)s.reliable;
    writeReport(fs, "report", s.report);
    fs << "}";
}

void readState(const FileNode& fn, ModelState& out)
{
    ModelState s;
    s.params = out.params;
    const int version = formatVersion(fn);
    s.model = readModel(fn, version);

    const FileNode hn = required(fn, "homographies");
    parseCheck(isSequence(hn), "homographies is not a sequence");
    for (FileNodeIterator it = hn.begin(); it != hn.end(); ++it)
    {
        const Mat H = readMatrix(*it, CV_64FC1, "a homography");
        parseCheck(H.type() == CV_64FC1 && H.size() == Size(3, 3), "a homography is not a 3x3 CV_64FC1 matrix");
        s.homographies.push_back(Matx33d(H));
    }
    const FileNode rn = required(fn, "residuals");
    parseCheck(isSequence(rn), "residuals is not a sequence");
    for (FileNodeIterator it = rn.begin(); it != rn.end(); ++it)
    {
        const Mat r = readMatrix(*it, CV_64FC2, "a residual list");
        parseCheck(r.empty() || (r.type() == CV_64FC2 && r.cols == 1), "residuals are not N x 1 CV_64FC2");
        s.residuals.push_back(r);
    }
    parseCheck(s.residuals.size() == s.homographies.size(), "homographies and residuals differ in number of views");
    if (version >= 5)
    {
        const FileNode mn = required(fn, "inlierMasks");
        parseCheck(isSequence(mn), "inlierMasks is not a sequence");
        for (FileNodeIterator it = mn.begin(); it != mn.end(); ++it)
        {
            s.inlierMasks.push_back(readMatrix(*it, CV_8UC1, "an inlier mask"));
        }
        parseCheck(s.inlierMasks.size() == s.residuals.size(), "inlierMasks and residuals differ in number of views");
        for (size_t v = 0; v < s.inlierMasks.size(); v++)
            parseCheck((s.inlierMasks[v].empty() && s.residuals[v].empty()) ||
                       (s.inlierMasks[v].type() == CV_8UC1 && s.inlierMasks[v].rows == s.residuals[v].rows &&
                        s.inlierMasks[v].cols == 1), "an inlier mask is not N x 1 CV_8UC1 with a row per residual");
    }
    else   // older fits used every node
        for (const Mat& r : s.residuals)
            s.inlierMasks.push_back(Mat::ones(r.rows, 1, CV_8U));

    if (version >= 6)
    {
        readTargetOffsets(required(fn, "targetOffsets"), s.targetOffsets);
        const Mat hull = readMatrix(required(fn, "nodeHull"), CV_64FC1, "the node hull");
        parseCheck(hull.empty() || (hull.type() == CV_64FC1 && hull.cols == 2), "the node hull is not N x 2 CV_64FC1");
        for (int i = 0; i < hull.rows; i++)
        {
            const Point2d p(hull.at<double>(i, 0), hull.at<double>(i, 1));
            parseCheck(finite(p), "a node hull point is not finite");
            s.nodeHull.push_back(p);
        }
    }
    if (version >= 7)
        s.selectionSpread = readSelectionSpread(required(fn, "selectionSpread"));
    const FileNode f = required(fn, "fit");
    s.rms = readValue<double>(f, "rms");
    s.cvError = readValue<double>(f, "cvError");
    s.smoothing = readValue<double>(f, "smoothing");
    s.centerFallback = readBool(f, "centerFallback");
    s.centerStdDev = readValue<Point2d>(f, "centerStdDev");
    s.reliable = version >= 5 ? readBool(f, "reliable") : true;
    s.report = readReport(f, "report");
    out = s;
}

void checkModelNode(const FileNode& fn, const String& name)
{
    if (fn.empty() || !fn.isMap() || fn["name"].empty() || !fn["name"].isString() || (std::string)fn["name"] != name)
        CV_Error(Error::StsParseError, "GenericDistortion::read: the node is not a " + name);
    if (fn["version"].empty())
        CV_Error(Error::StsParseError, "GenericDistortion::read: missing key 'version'");
    if (!fn["version"].isInt())
        CV_Error(Error::StsParseError, "GenericDistortion::read: key 'version' must be an integer");
    const int version = (int)fn["version"];
    if (version > MODEL_FORMAT_VERSION || version < 1)
        CV_Error_(Error::StsUnsupportedFormat, ("GenericDistortion::read: format version %d is not supported "
                                                "(this build reads up to %d)", version, (int)MODEL_FORMAT_VERSION));
    if (fn["model"].empty())
        CV_Error(Error::StsParseError, "GenericDistortion::read: the node holds parameters but no fitted model "
                                       "(missing key 'model')");
}

}}} // namespace cv::microdistort::detail
