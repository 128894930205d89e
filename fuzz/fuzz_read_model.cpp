// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// libFuzzer target: model text (YAML, JSON or XML) -> GenericDistortion::read(), as
// Algorithm::loadFromString() does, then a cheap use of every entry point of a model that loads
// and a save/load round trip. A cv::Exception is the expected outcome of bad input; any other
// exception is left to escape (the library promises only cv::Exception), so libFuzzer reports it
// like a crash, a sanitizer report, a leak or a failed check below.
//
// Checks beyond the documented contract only with MD_FUZZ_STRICT=1 in the environment: a loaded
// model then must give finite distortPoints() inside its image, and the same points after the
// round trip.

#include "opencv2/microdistort.hpp"
#include "opencv2/core/utils/logger.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using cv::microdistort::GenericDistortion;

bool strictMode = false;

/** A failed check: the message, then abort() so that libFuzzer keeps the input. */
void fail(const char* what)
{
    std::fprintf(stderr, "fuzz_read_model: %s\n", what);
    std::abort();
}

/** XML text whose last attribute has its '=' and nothing after it but blanks: libopencv_core 4.6's
    XML parser (parseTag) then dereferences the NULL that skipSpaces() returns at the end of the
    text ("<?xml version=" is enough). Not our code: such inputs are skipped. */
bool xmlEndsInAttributeEquals(const std::string& parsed)
{
    if (parsed.empty() || parsed[0] != '<')
        return false;
    const size_t last = parsed.find_last_not_of(" \t\r\n");
    return last != std::string::npos && parsed[last] == '=';
}

/** YAML text on which libopencv_core 4.6's YAML parser never returns. When a document ends before the
    text (at a line indented less than its first line, or at "..."), YAMLParser::parse() skips 3
    characters as if they were a "---" or "...", and if blanks and comments then lead to a '-' that
    does not start "---", its directive loop neither advances nor fails ("%YAML:1.0\n a: 1\nab\n-").
    Not our code. Skipped: every text where such a line (or a "---" line, also one followed by
    "...", an empty document) leads there, a superset of those that hang; a model file has its
    first line at indent 0 and one "---", so it has none. A document's first line may be its
    "---" line itself ("--- a: 0\n--\n--" hangs at the second "--", indented less than "a"). */
bool yamlParserMayHang(const std::string& parsed)
{
    if (parsed.empty() || parsed[0] == '<' || parsed[0] == '{')   // XML and JSON have parsers of their own
        return false;
    const size_t n = parsed.size();
    size_t documentIndent = std::string::npos;   // of the first line of the current document
    for (size_t line = 0; line < n;)
    {
        const size_t eol = std::min(parsed.find('\n', line), n);
        const size_t first = parsed.find_first_not_of(" \t", line);
        if (first < eol && parsed[first] != '\r' && parsed[first] != '#' && parsed[first] != '%')
        {
            const size_t indent = first - line;
            const bool marker = parsed.compare(first, 3, "...") == 0 || parsed.compare(first, 3, "---") == 0;
            if (marker || (documentIndent != std::string::npos && indent < documentIndent))
            {
                size_t p = first + 3;
                while (p < n)
                {
                    if (parsed[p] == ' ' || parsed[p] == '\t' || parsed[p] == '\r' || parsed[p] == '\n')
                        p++;
                    else if (parsed[p] == '#')
                        p = std::min(parsed.find('\n', p), n);
                    else if (parsed.compare(p, 3, "...") == 0)   // an empty document: "---..."
                        p += 3;
                    else
                        break;
                }
                if (p < n && parsed[p] == '-' && parsed.compare(p, 3, "---") != 0)
                    return true;
                // The parser goes on with a new document, whose first line may follow the marker.
                const size_t content = marker ? parsed.find_first_not_of(" \t\r", first + 3) : eol;
                documentIndent = content < eol && parsed[content] != '#' ? content - line : std::string::npos;
            }
            else if (documentIndent == std::string::npos)
                documentIndent = indent;
        }
        line = eol + 1;
    }
    return false;
}

/** What Algorithm::loadFromString() does, on an open storage: the first top-level node read() into
    a new model (which throws unless it holds a fitted one); an empty Ptr when there is no node. */
cv::Ptr<GenericDistortion> readFirstNode(const cv::FileStorage& fs)
{
    const cv::FileNode fn = fs.getFirstTopLevelNode();
    if (fn.empty())
        return cv::Ptr<GenericDistortion>();
    cv::Ptr<GenericDistortion> model = GenericDistortion::create();
    model->read(fn);
    return model;
}

/** A 5 x 5 grid over the image, corners included: every point lies inside it. */
std::vector<cv::Point2d> imagePoints(cv::Size size)
{
    std::vector<cv::Point2d> pts;
    for (int j = 0; j <= 4; j++)
        for (int i = 0; i <= 4; i++)
            pts.push_back(cv::Point2d((size.width - 1) * i / 4.0, (size.height - 1) * j / 4.0));
    return pts;
}

bool samePoint(const cv::Point2d& a, const cv::Point2d& b)
{
    // == so that 0 and -0 agree (their sign is not persisted); NaN where the other is NaN too.
    return (a.x == b.x || (std::isnan(a.x) && std::isnan(b.x))) && (a.y == b.y || (std::isnan(a.y) && std::isnan(b.y)));
}

/** Every entry point, each on a few points or a map of a few hundred pixels, so that an input costs
    milliseconds; a model that loads but cannot be used shows up here. A cv::Exception is allowed:
    a loaded model may be one fit() would have called unreliable (folded: no output rectangle). */
void exercise(const GenericDistortion& model, std::vector<cv::Point2d>& distorted)
{
    const cv::Size size = model.getImageSize();
    const std::vector<cv::Point2d> pts = imagePoints(size);
    try
    {
        model.distortPoints(pts, distorted);
        if (strictMode)
            for (const cv::Point2d& d : distorted)
                if (!std::isfinite(d.x) || !std::isfinite(d.y))
                    fail("distortPoints() is not finite at a point inside the image");
        std::vector<cv::Point2f> ptsf(pts.begin(), pts.end()), outf;   // the CV_32F path
        model.distortPoints(ptsf, outf);
    }
    catch (const cv::Exception&) {}
    try
    {
        std::vector<cv::Point2d> ideal;
        std::vector<uchar> status;
        model.undistortPointsWithStatus(pts, ideal, status);
        cv::Mat inPlace(pts, true);   // N x 1 CV_64FC2, src == dst
        model.undistortPoints(inPlace, inPlace);
    }
    catch (const cv::Exception&) {}
    cv::Mat P;
    try
    {
        P = model.getOptimalNewProjection(0.5);
    }
    catch (const cv::Exception&) {}
    try
    {
        cv::Mat map1, map2;
        model.initUndistortRectifyMap(cv::Size(17, 13), CV_32FC2, map1, map2);
        model.initUndistortRectifyMap(cv::Size(17, 13), CV_16SC2, map1, map2);
        if (!P.empty())
            model.initUndistortRectifyMap(cv::Size(17, 13), CV_32FC1, map1, map2, P);
    }
    catch (const cv::Exception&) {}
    try
    {
        cv::Mat stddev;
        model.computeUncertaintyMap(cv::Size(9, 7), stddev);
    }
    catch (const cv::Exception&) {}
    try
    {
        const std::vector<double> radii = {0.0, 1.0, 0.5 * std::hypot(size.width, size.height)};
        std::vector<double> delta;
        model.computeRadialProfile(radii, delta);
        (void)model.getCenter();
        (void)model.isReliable();
        (void)model.getFitReport().size();
        (void)model.getParams();
        (void)model.getNumControlRadii();
        (void)model.getControlLattice();
        (void)model.getSmoothing();
        (void)model.getAsymmetricKernel();
        (void)model.getPolynomialDegree();
        (void)model.getRMS();
        (void)model.getCrossValidationError();
        (void)model.getCenterStdDev();
        (void)model.isCenterFallback();
        // A model file may hold many views; a few are enough to read each kind.
        for (int v = 0; v < std::min(model.getNumViews(), 3); v++)
        {
            cv::Mat H, residuals, mask;
            H = model.getHomography(v);
            model.getNodeResiduals(v, residuals);
            model.getInlierMask(v, mask);
        }
    }
    catch (const cv::Exception&) {}
}

/** save() of a loaded model must load again (in the format picked by `format`): anything else
    loses a user's model. */
void roundTrip(const GenericDistortion& model, const std::vector<cv::Point2d>& distorted, size_t format)
{
    static const char* const kExtensions[] = {".yml", ".json", ".xml"};
    std::string text;
    try
    {
        cv::Ptr<cv::FileStorage> out = cv::makePtr<cv::FileStorage>(kExtensions[format % 3],
                                                                    cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
        model.write(out, model.getDefaultName());
        text = out->releaseAndGetString();
    }
    catch (const cv::Exception& e)
    {
        std::fprintf(stderr, "fuzz_read_model: save() of a loaded model threw: %s\n", e.what());
        fail("save");
    }
    cv::Ptr<GenericDistortion> again;
    try
    {
        again = readFirstNode(cv::FileStorage(text, cv::FileStorage::READ | cv::FileStorage::MEMORY));
    }
    catch (const cv::Exception& e)
    {
        std::fprintf(stderr, "fuzz_read_model: the saved model does not load again: %s\n", e.what());
        fail("round trip");
    }
    if (!again)
        fail("the saved model loads as an unfitted one");
    if (strictMode && !distorted.empty())
    {
        std::vector<cv::Point2d> d2;
        again->distortPoints(imagePoints(model.getImageSize()), d2);
        for (size_t i = 0; i < d2.size(); i++)
            if (!samePoint(distorted[i], d2[i]))
                fail("the saved model gives other points than the loaded one");
    }
}

} // namespace

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/)
{
    const char* strict = std::getenv("MD_FUZZ_STRICT");
    strictMode = strict && std::string(strict) == "1";
    // One thread: libFuzzer's -timeout and -rss_limit_mb then measure the input alone, on a
    // machine whose cores the run shares.
    cv::setNumThreads(1);
    cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    const std::string text(reinterpret_cast<const char*>(data), size);
    // What libopencv_core's parsers see: they stop at a NUL byte as at the end of the text.
    const std::string parsed = text.substr(0, text.find('\0'));
    if (xmlEndsInAttributeEquals(parsed) || yamlParserMayHang(parsed))
        return 0;
    cv::FileStorage fs;
    try
    {
        if (!fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY))
            return 0;
    }
    catch (const cv::Exception&)   // malformed text
    {
        return 0;
    }
    catch (const std::length_error&)
    {
        // libopencv_core 4.6's YAML parser, not our code: an empty key indented under a map
        // ("a:\n   b: 1\n   :") makes parseKey() scan back over the indent and build a std::string of
        // negative length. Only the parser gets this pass; read() below does not.
        return 0;
    }
    cv::Ptr<GenericDistortion> model;
    try
    {
        model = readFirstNode(fs);
    }
    catch (const cv::Exception&)   // what read() throws on anything it does not accept as a model
    {
        return 0;
    }
    if (!model)
        return 0;
    std::vector<cv::Point2d> distorted;
    exercise(*model, distorted);
    roundTrip(*model, distorted, size);
    return 0;
}
