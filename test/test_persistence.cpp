// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "test_precomp.hpp"
#include "support/truths.hpp"
#include "../src/persistence.hpp"

#include <regex>

namespace opencv_test { namespace {

using cv::microdistort::GenericDistortion;
using cv::microdistort::detail::DistortionModel;
using cv::microdistort::detail::ModelState;
using cv::microdistort::detail::TargetOffsets;
using cv::microdistort::detail::readParams;
using cv::microdistort::detail::readState;
using cv::microdistort::detail::writeParams;
using cv::microdistort::detail::writeState;
using cv::microdistort::detail::SelectionSpread;

const char* const kFormats[] = {".yml", ".json", ".xml"};

/** Non-default values in every field, with doubles that need all 17 digits. */
GenericDistortion::Params makeParams()
{
    GenericDistortion::Params p;
    p.radialKernel = cv::microdistort::RBF_QUINTIC;
    p.numControlRadii = 7;
    p.asymmetricKernel = cv::microdistort::RBF_MULTIQUADRIC;
    p.controlLattice = Size(5, 4);
    p.polynomialDegree = 0;   // not the default (-1); a degree would need useAsymmetric and no lattice
    p.smoothing = 1.0 / 3;
    p.useAsymmetric = false;
    p.estimateCenter = false;
    p.fixedCenter = Point2d(0.1, 1e-300);
    p.numCentralNodes = 31;
    p.cvFolds = 3;
    p.rejectOutliers = false;
    p.estimateTargetOffsets = false;
    p.criteria = TermCriteria(TermCriteria::COUNT, 17, 0.7);
    p.inverseCriteria = TermCriteria(TermCriteria::EPS, 5, std::nextafter(1e-11, 1.0));
    return p;
}

/** Every field filled with random doubles (not a realistic model: persistence must not care). */
ModelState makeState(RNG& rng, int numViews = 2)
{
    ModelState s;
    DistortionModel& m = s.model;
    m.setImageSize(Size(1001, 777));
    m.center = Point2d(rng.uniform(400., 600.), rng.uniform(300., 400.));
    m.setRadii(4, cv::microdistort::RBF_GAUSSIAN);
    m.radialShape = rng.uniform(0.5, 2.);
    m.setLattice(Size(3, 2), cv::microdistort::RBF_INVERSE_MULTIQUADRIC);
    m.asymShape = rng.uniform(0.5, 2.);
    m.useQuadratic = true;
    m.useQuartic = true;
    m.setPolynomial(3);
    std::vector<double> p(m.numLinear());
    for (double& v : p)
        v = rng.gaussian(1e-3);
    m.setLinear(p.data());
    Mat A(m.numLinear(), m.numLinear(), CV_64F);
    rng.fill(A, RNG::NORMAL, 0, 1e-3);
    m.covariance = A * A.t();

    for (int view = 0; view < numViews; view++)
    {
        Matx33d H;
        rng.fill(H, RNG::UNIFORM, -2., 2.);
        s.homographies.push_back(H);
        Mat r(5 + view, 1, CV_64FC2);
        rng.fill(r, RNG::NORMAL, 0, 0.05);
        s.residuals.push_back(view == 1 ? Mat() : r);   // a view without residuals is allowed
        Mat mask(r.rows, 1, CV_8U);
        rng.fill(mask, RNG::UNIFORM, 0, 2);
        s.inlierMasks.push_back(view == 1 ? Mat() : mask);
    }
    // Rows at y = 0, 1, 2 (target units), columns at x = -1, 0.5; one table may be empty.
    s.targetOffsets.tolerance = 1e-6 * rng.uniform(1., 2.);
    for (int r = 0; r < 3; r++)
    {
        s.targetOffsets.rowY.push_back(r);
        s.targetOffsets.rowOffset.push_back(Vec2d(rng.gaussian(1e-3), rng.gaussian(1e-3)));
    }
    if (numViews != 2)
        for (double x : { -1.0, 0.5 })
        {
            s.targetOffsets.columnX.push_back(x);
            s.targetOffsets.columnOffset.push_back(Vec2d(rng.gaussian(1e-3), rng.gaussian(1e-3)));
        }
    for (int k = 0; k < 4 + numViews; k++)
        s.nodeHull.push_back(Point2d(rng.uniform(-10., 1000.), rng.uniform(-10., 800.)));
    Mat spread(3, 4 + numViews, CV_64F);
    rng.fill(spread, RNG::UNIFORM, 0., 0.1);
    s.selectionSpread = SelectionSpread(spread, Rect2d(rng.uniform(-90., -10.), rng.uniform(-90., -10.),
                                                       rng.uniform(1000., 1100.), rng.uniform(800., 900.)));
    s.reliable = false;
    s.rms = rng.uniform(0., 1.);
    s.cvError = rng.uniform(0., 1.);
    s.smoothing = std::exp(rng.uniform(-20., 0.));
    s.centerFallback = true;
    s.report = "chosen: 4 radii, lattice 3x2 'cubic' \"quoted\" 100%\n[bracket {brace}: colon # hash\ntrailing  \n";
    return s;
}

std::string writeToString(const char* ext, const GenericDistortion::Params& p, const ModelState& s)
{
    FileStorage fs(ext, FileStorage::WRITE | FileStorage::MEMORY);
    fs << "state" << "{";
    writeParams(fs, p);
    writeState(fs, s);
    fs << "}";
    return fs.releaseAndGetString();
}

void readFromString(const std::string& text, GenericDistortion::Params& p, ModelState& s)
{
    FileStorage fs(text, FileStorage::READ | FileStorage::MEMORY);
    readParams(fs["state"], p);
    readState(fs["state"], s);
}

void expectSameMat(const Mat& a, const Mat& b)
{
    ASSERT_EQ(a.type(), b.type());
    ASSERT_EQ(a.size(), b.size());
    if (!a.empty())
    {
        EXPECT_EQ(0.0, cvtest::norm(a, b, NORM_INF));
    }
}

void expectSameParams(const GenericDistortion::Params& a, const GenericDistortion::Params& b)
{
    EXPECT_EQ(a.radialKernel, b.radialKernel);
    EXPECT_EQ(a.numControlRadii, b.numControlRadii);
    EXPECT_EQ(a.asymmetricKernel, b.asymmetricKernel);
    EXPECT_EQ(a.controlLattice, b.controlLattice);
    EXPECT_EQ(a.polynomialDegree, b.polynomialDegree);
    EXPECT_EQ(a.smoothing, b.smoothing);
    EXPECT_EQ(a.useAsymmetric, b.useAsymmetric);
    EXPECT_EQ(a.estimateCenter, b.estimateCenter);
    EXPECT_EQ(a.fixedCenter, b.fixedCenter);
    EXPECT_EQ(a.numCentralNodes, b.numCentralNodes);
    EXPECT_EQ(a.cvFolds, b.cvFolds);
    EXPECT_EQ(a.rejectOutliers, b.rejectOutliers);
    EXPECT_EQ(a.estimateTargetOffsets, b.estimateTargetOffsets);
    for (const auto& c : {std::make_pair(a.criteria, b.criteria), std::make_pair(a.inverseCriteria, b.inverseCriteria)})
    {
        EXPECT_EQ(c.first.type, c.second.type);
        EXPECT_EQ(c.first.maxCount, c.second.maxCount);
        EXPECT_EQ(c.first.epsilon, c.second.epsilon);
    }
}

TEST(Microdistort_Persistence, state_round_trip_is_exact)
{
    RNG rng(0x9e51);
    const GenericDistortion::Params p0 = makeParams();
    std::vector<Point2d> pts;
    for (int y = -50; y < 850; y += 37)
        for (int x = -50; x < 1050; x += 41)
            pts.push_back(Point2d(x + 0.25, y + 0.5));

    for (int numViews = 1; numViews <= 3; numViews++)
        for (const char* ext : kFormats)
        {
            SCOPED_TRACE(cv::format("%s, %d views", ext, numViews));
            const ModelState s0 = makeState(rng, numViews);
            const DistortionModel& m0 = s0.model;
            GenericDistortion::Params p;
            ModelState s;
            ASSERT_NO_THROW(readFromString(writeToString(ext, p0, s0), p, s));
            expectSameParams(p0, p);

            const DistortionModel& m = s.model;
            EXPECT_EQ(m0.imageSize, m.imageSize);
            EXPECT_EQ(m0.origin, m.origin);
            EXPECT_EQ(m0.scale, m.scale);
            EXPECT_EQ(m0.center, m.center);
            EXPECT_EQ(m0.radialKernel, m.radialKernel);
            EXPECT_EQ(m0.radialShape, m.radialShape);
            EXPECT_EQ(m0.radii, m.radii);
            EXPECT_EQ(m0.radialWeights, m.radialWeights);
            EXPECT_EQ(m0.asymKernel, m.asymKernel);
            EXPECT_EQ(m0.asymShape, m.asymShape);
            EXPECT_EQ(m0.lattice, m.lattice);
            EXPECT_EQ(m0.controlPoints, m.controlPoints);
            EXPECT_EQ(m0.controlWeights, m.controlWeights);
            EXPECT_EQ(m0.polyDegree, m.polyDegree);
            EXPECT_EQ(m0.polyCoeffs, m.polyCoeffs);
            EXPECT_EQ(m0.numPolynomial(), m.numPolynomial());
            EXPECT_EQ(m0.useQuadratic, m.useQuadratic);
            EXPECT_EQ(m0.quadratic, m.quadratic);
            EXPECT_EQ(m0.useQuartic, m.useQuartic);
            EXPECT_EQ(m0.quartic, m.quartic);
            expectSameMat(m0.covariance, m.covariance);
            ASSERT_EQ(s0.homographies.size(), s.homographies.size());
            for (size_t i = 0; i < s.homographies.size(); i++)
                EXPECT_EQ(0.0, cvtest::norm(s0.homographies[i], s.homographies[i], NORM_INF));
            ASSERT_EQ(s0.residuals.size(), s.residuals.size());
            for (size_t i = 0; i < s.residuals.size(); i++)
                expectSameMat(s0.residuals[i], s.residuals[i]);
            ASSERT_EQ(s0.inlierMasks.size(), s.inlierMasks.size());
            for (size_t i = 0; i < s.inlierMasks.size(); i++)
                expectSameMat(s0.inlierMasks[i], s.inlierMasks[i]);
            const TargetOffsets& t0 = s0.targetOffsets;
            const TargetOffsets& t = s.targetOffsets;
            EXPECT_EQ(t0.tolerance, t.tolerance);
            EXPECT_EQ(t0.rowY, t.rowY);
            EXPECT_EQ(t0.rowOffset, t.rowOffset);
            EXPECT_EQ(t0.columnX, t.columnX);
            EXPECT_EQ(t0.columnOffset, t.columnOffset);
            EXPECT_EQ(s0.nodeHull, s.nodeHull);
            expectSameMat(s0.selectionSpread.grid(), s.selectionSpread.grid());
            EXPECT_EQ(s0.selectionSpread.box(), s.selectionSpread.box());
            EXPECT_EQ(s0.reliable, s.reliable);
            EXPECT_EQ(s0.rms, s.rms);
            EXPECT_EQ(s0.cvError, s.cvError);
            EXPECT_EQ(s0.smoothing, s.smoothing);
            EXPECT_EQ(s0.centerFallback, s.centerFallback);
            EXPECT_EQ(s0.report, s.report);

            double maxDiff = 0;
            for (const Point2d& u : pts)
                maxDiff = std::max(maxDiff, cv::norm(m0.forward(u) - m.forward(u)));
            EXPECT_EQ(0.0, maxDiff);
        }
}

TEST(Microdistort_Persistence, report_survives_any_bytes)
{
    RNG rng(0x9e52);
    ModelState s0 = makeState(rng);
    std::string all;
    for (int c = 0; c < 256; c++)
        all += (char)c;
    const std::string reports[] = {
        "", "'", "\"", "%", "%41", "\\", " ", "  lead and trail  ", "\n", "\n\n\r\n", "[open", "{open", "- dash",
        "# hash", "key: value", "123", "1.5e3", "~", "null", "<tag>&amp;", "$base64$", "$base64$AAAA\n$", std::string(5000, 'x'),
        std::string(3000, '"') + "\n" + std::string(3000, '\''), all + "\n" + all};
    for (const char* ext : kFormats)
        for (const std::string& report : reports)
        {
            SCOPED_TRACE(cv::format("%s, report of %d bytes starting with %d", ext, (int)report.size(),
                                    report.empty() ? -1 : (int)(uchar)report[0]));
            s0.report = report;
            GenericDistortion::Params p;
            ModelState s;
            ASSERT_NO_THROW(readFromString(writeToString(ext, makeParams(), s0), p, s));
            EXPECT_EQ(report, s.report);
        }
}

TEST(Microdistort_Persistence, version1_has_no_quartic_tail)
{
    RNG rng(0x51a7);
    ModelState s0 = makeState(rng);
    DistortionModel& m0 = s0.model;
    m0.useQuartic = false;
    m0.quartic = Vec2d();
    m0.setPolynomial(0);
    // The quartic pair and the polynomial field are last in the layout.
    m0.covariance = m0.covariance(Rect(0, 0, m0.numLinear(), m0.numLinear())).clone();
    FileStorage fs(".yml", FileStorage::WRITE | FileStorage::MEMORY);
    fs << "state" << "{" << "version" << 1;
    writeParams(fs, makeParams());
    writeState(fs, s0);
    fs << "}";
    const std::string v2 = fs.releaseAndGetString();
    const std::string v1 = std::regex_replace(v2, std::regex("\n *(useQuartic|quartic):[^\n]*"), "");
    ASSERT_EQ(std::string::npos, v1.find("quartic"));

    ModelState s;
    GenericDistortion::Params p;
    ASSERT_NO_THROW(readFromString(v1, p, s));
    EXPECT_FALSE(s.model.useQuartic);
    EXPECT_EQ(m0.numLinear(), s.model.numLinear());
    EXPECT_EQ(m0.quadratic, s.model.quadratic);
    expectSameMat(m0.covariance, s.model.covariance);
    // The same text as version 2 lacks required keys.
    const std::string broken = std::regex_replace(v1, std::regex("version: 1\n"), "version: 2\n");
    CV_TEST_EXPECT_EXCEPTION_MESSAGE(readFromString(broken, p, s), "'useQuartic'");
}

TEST(Microdistort_Persistence, version3_has_no_polynomial_field)
{
    RNG rng(0x51a8);
    ModelState s0 = makeState(rng);
    DistortionModel& m0 = s0.model;
    m0.setPolynomial(0);
    m0.covariance = m0.covariance(Rect(0, 0, m0.numLinear(), m0.numLinear())).clone();
    GenericDistortion::Params p0 = makeParams();
    FileStorage fs(".yml", FileStorage::WRITE | FileStorage::MEMORY);
    fs << "state" << "{" << "version" << 3;
    writeParams(fs, p0);
    writeState(fs, s0);
    fs << "}";
    const std::string v3 = std::regex_replace(fs.releaseAndGetString(),
                                              std::regex("\n *(polyDegree|polyCoeffs|polynomialDegree):[^\n]*"), "");
    ASSERT_EQ(std::string::npos, v3.find("poly"));

    ModelState s;
    GenericDistortion::Params p;
    ASSERT_NO_THROW(readFromString(v3, p, s));
    EXPECT_EQ(0, s.model.polyDegree);
    EXPECT_EQ(m0.numLinear(), s.model.numLinear());
    // A version 3 model was fitted without the field: refitting with its params does so again.
    EXPECT_EQ(0, p.polynomialDegree);
    p.polynomialDegree = p0.polynomialDegree;
    expectSameParams(p0, p);
    // As version 4 the same text lacks the field's keys.
    const std::string broken = std::regex_replace(v3, std::regex("version: 3\n"), "version: 4\n");
    CV_TEST_EXPECT_EXCEPTION_MESSAGE(readFromString(broken, p, s), "'polynomialDegree'");
}

/** p and s written as YAML of format `version`, without the lines of the keys matched by `keys`
    (an alternation) and without what is written from the node `block` up to the map `fit`. */
std::string olderText(int version, const GenericDistortion::Params& p, const ModelState& s, const std::string& keys,
                      const std::string& block)
{
    FileStorage fs(".yml", FileStorage::WRITE | FileStorage::MEMORY);
    fs << "state" << "{" << "version" << version;
    writeParams(fs, p);
    writeState(fs, s);
    fs << "}";
    return std::regex_replace(std::regex_replace(fs.releaseAndGetString(), std::regex("\n *(" + keys + "):[^\n]*"), ""),
                              std::regex("\n *" + block + ":[\\s\\S]*?\n( *)fit:"), "\n$1fit:");
}

TEST(Microdistort_Persistence, version4_used_every_node_and_reads_as_reliable)
{
    RNG rng(0x51a9);
    const ModelState s0 = makeState(rng);
    GenericDistortion::Params p0 = makeParams();
    p0.rejectOutliers = true;
    const std::string v4 = olderText(4, p0, s0, "rejectOutliers|reliable", "inlierMasks");
    ASSERT_EQ(std::string::npos, v4.find("reliable"));
    ASSERT_EQ(std::string::npos, v4.find("inlierMasks"));
    ASSERT_EQ(std::string::npos, v4.find("rejectOutliers"));

    ModelState s;
    GenericDistortion::Params p;
    ASSERT_NO_THROW(readFromString(v4, p, s));
    EXPECT_FALSE(p.rejectOutliers);   // refitting with its params fits every node again
    EXPECT_TRUE(s.reliable);
    ASSERT_EQ(s0.residuals.size(), s.inlierMasks.size());
    for (size_t v = 0; v < s.inlierMasks.size(); v++)
    {
        EXPECT_EQ(s0.residuals[v].rows, s.inlierMasks[v].rows);
        EXPECT_EQ(s.inlierMasks[v].rows, countNonZero(s.inlierMasks[v]));
    }
    // As version 5 the same text lacks the new keys.
    const std::string broken = std::regex_replace(v4, std::regex("version: 4\n"), "version: 5\n");
    CV_TEST_EXPECT_EXCEPTION_MESSAGE(readFromString(broken, p, s), "'rejectOutliers'");
}

TEST(Microdistort_Persistence, version5_took_the_target_as_listed)
{
    RNG rng(0x51aa);
    const ModelState s0 = makeState(rng, 3);
    ASSERT_FALSE(s0.targetOffsets.empty());
    GenericDistortion::Params p0 = makeParams();
    p0.estimateTargetOffsets = true;
    const std::string v5 = olderText(5, p0, s0, "estimateTargetOffsets", "targetOffsets");
    ASSERT_EQ(std::string::npos, v5.find("estimateTargetOffsets"));
    ASSERT_EQ(std::string::npos, v5.find("targetOffsets"));
    ASSERT_EQ(std::string::npos, v5.find("nodeHull"));

    ModelState s;
    GenericDistortion::Params p;
    ASSERT_NO_THROW(readFromString(v5, p, s));
    EXPECT_FALSE(p.estimateTargetOffsets);   // refitting with its params takes the target as listed again
    EXPECT_TRUE(s.targetOffsets.empty());
    EXPECT_TRUE(s.nodeHull.empty());   // its uncertainty map takes the gauge over the output image
    EXPECT_EQ(Point2d(3, -2), s.targetOffsets.apply(Point2d(3, -2)));
    // As version 6 the same text lacks the new keys.
    const std::string broken = std::regex_replace(v5, std::regex("version: 5\n"), "version: 6\n");
    CV_TEST_EXPECT_EXCEPTION_MESSAGE(readFromString(broken, p, s), "'estimateTargetOffsets'");
}

TEST(Microdistort_Persistence, version6_has_no_selection_spread)
{
    RNG rng(0x51ab);
    const ModelState s0 = makeState(rng);
    ASSERT_FALSE(s0.selectionSpread.empty());
    const std::string v6 = olderText(6, makeParams(), s0, "noSuchKey", "selectionSpread");
    ASSERT_EQ(std::string::npos, v6.find("selectionSpread"));

    ModelState s;
    GenericDistortion::Params p;
    ASSERT_NO_THROW(readFromString(v6, p, s));
    EXPECT_TRUE(s.selectionSpread.empty());   // its uncertainty map leaves the choice out
    EXPECT_EQ(s0.nodeHull, s.nodeHull);
    // As version 7 the same text lacks the new key.
    const std::string broken = std::regex_replace(v6, std::regex("version: 6\n"), "version: 7\n");
    CV_TEST_EXPECT_EXCEPTION_MESSAGE(readFromString(broken, p, s), "'selectionSpread'");
}

TEST(Microdistort_Persistence, missing_key_throws_and_names_it)
{
    RNG rng(0x9e53);
    const std::string yml = writeToString(".yml", makeParams(), makeState(rng));
    const std::vector<std::string> keys = {
        "params", "radialKernel", "numControlRadii", "asymmetricKernel", "controlLattice", "smoothing",
        "polynomialDegree", "useAsymmetric", "estimateCenter", "fixedCenter", "numCentralNodes", "cvFolds", "rejectOutliers",
        "estimateTargetOffsets", "criteria",
        "inverseCriteria", "type", "maxCount", "epsilon", "model", "imageSize", "origin", "scale", "center",
        "radialShape", "radii", "radialWeights", "asymKernel", "asymShape", "lattice", "controlPoints",
        "controlWeights", "useQuadratic", "quadratic", "useQuartic", "quartic", "polyDegree", "polyCoeffs", "covariance",
        "homographies",
        "residuals", "inlierMasks", "targetOffsets", "tolerance", "rowOffsets", "columnOffsets", "nodeHull",
        "selectionSpread", "box", "grid", "fit", "rms", "cvError", "centerFallback", "centerStdDev", "reliable", "report"};
    // Every occurrence of every key we write, renamed one at a time.
    const std::regex keyLine("\n( *)([A-Za-z]+):");
    int tested = 0;
    for (std::sregex_iterator it(yml.begin(), yml.end(), keyLine), end; it != end; ++it)
    {
        const std::string key = (*it)[2];
        if (std::find(keys.begin(), keys.end(), key) == keys.end())
            continue;   // rows / cols / dt / data of FileStorage's matrices
        SCOPED_TRACE(key + " at offset " + std::to_string(it->position()));
        const std::string broken = yml.substr(0, it->position()) + "\n" + (*it)[1].str() + "renamed_" + key + ":" +
                                   yml.substr(it->position() + it->length());
        GenericDistortion::Params p;
        ModelState s;
        s.rms = 42;
        try
        {
            readFromString(broken, p, s);
            ADD_FAILURE() << "no exception";
        }
        catch (const cv::Exception& e)
        {
            EXPECT_EQ(cv::Error::StsParseError, e.code);
            EXPECT_NE(std::string::npos, e.err.find("'" + key + "'")) << e.err;
        }
        EXPECT_EQ(42, s.rms);   // a failed read leaves the state alone
        tested++;
    }
    // params: 13 keys + 2 criteria maps of 3 + the map itself; state: model map + 20, three
    // sequences, targetOffsets map + 3, nodeHull, selectionSpread map + 2, fit map + 7.
    EXPECT_EQ(22 + 40, tested);
}

TEST(Microdistort_Persistence, inconsistent_content_throws)
{
    RNG rng(0x9e54);
    const ModelState good = makeState(rng);
    const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
    std::vector<ModelState> bad(26, good);
    bad[0].model.radialWeights.pop_back();
    bad[1].model.controlPoints.pop_back();
    bad[2].model.covariance = Mat::eye(3, 3, CV_64F);
    bad[3].model.radialKernel = 99;
    bad[4].residuals.pop_back();
    bad[5].model.polyCoeffs.pop_back();
    // Sizes whose lattices overflow int (a heap overrun once), and numbers that would load and
    // then give NaN for every point.
    bad[6].model.imageSize = Size(4194113, 4194177);
    bad[7].model.imageSize = Size(32769, 100);
    bad[8].model.center.x = nan;
    bad[9].model.origin.y = inf;
    bad[10].model.radii[0] = nan;
    bad[11].model.radialWeights[1] = inf;
    bad[12].model.controlPoints[2].x = nan;
    bad[13].model.controlWeights[3][1] = nan;
    bad[14].model.quadratic[0] = inf;
    bad[15].model.polyCoeffs[0] = nan;
    bad[16].model.covariance.at<double>(1, 1) = nan;
    bad[17].model.radialShape = nan;
    // Target offsets that would move points by NaN, or rows that are not in order (the lookup
    // would miss them).
    bad[18].targetOffsets.rowOffset[1][0] = nan;
    bad[19].targetOffsets.rowY[2] = inf;
    std::swap(bad[20].targetOffsets.rowY[0], bad[20].targetOffsets.rowY[1]);
    bad[21].targetOffsets.tolerance = -1;
    bad[22].nodeHull[1].y = nan;
    // A spread that would make a standard deviation NaN, or one that is not a distance.
    const Mat spread = good.selectionSpread.grid();
    const Rect2d box = good.selectionSpread.box();
    Mat negative = spread.clone(), notFinite = spread.clone();
    negative.at<double>(1, 2) = -1e-3;
    notFinite.at<double>(2, 0) = inf;
    bad[23].selectionSpread = SelectionSpread(negative, box);
    bad[24].selectionSpread = SelectionSpread(notFinite, box);
    bad[25].selectionSpread = SelectionSpread(spread, Rect2d(nan, box.y, box.width, box.height));
    for (size_t i = 0; i < bad.size(); i++)
    {
        SCOPED_TRACE(cv::format("case %d", (int)i));
        GenericDistortion::Params p;
        ModelState s;
        s.rms = 42;
        try
        {
            readFromString(writeToString(".yml", makeParams(), bad[i]), p, s);
            ADD_FAILURE() << "no exception";
        }
        catch (const cv::Exception& e)
        {
            EXPECT_EQ(cv::Error::StsParseError, e.code);
        }
        EXPECT_EQ(42, s.rms);
    }
}

// ---- through the public API ----

/** A fit with a 3 x 3 lattice, or with a polynomial field of `polynomialDegree` in its place. */
Ptr<GenericDistortion> fitSynthetic(int polynomialDegree = 0)
{
    const Size sz(640, 480);
    RNG rng(0x9e55);
    const SyntheticView v = makeGridView(*makeBrownConradyTruth(sz), sz, 32, 0.05, rng);
    GenericDistortion::Params params;
    params.numControlRadii = 4;
    params.controlLattice = polynomialDegree > 0 ? Size() : Size(3, 3);
    params.polynomialDegree = polynomialDegree;
    params.smoothing = 1e-6;
    Ptr<GenericDistortion> model = GenericDistortion::create(params);
    model->fit(v.objectPoints2d, v.imagePoints, sz);
    return model;
}

std::string saveToString(const GenericDistortion& model, const char* ext)
{
    Ptr<FileStorage> fs = makePtr<FileStorage>(ext, FileStorage::WRITE | FileStorage::MEMORY);
    model.write(fs, model.getDefaultName());
    return fs->releaseAndGetString();
}

void expectSameOutputs(const GenericDistortion& a, const GenericDistortion& b)
{
    expectSameParams(a.getParams(), b.getParams());
    EXPECT_EQ(a.getCenter(), b.getCenter());
    EXPECT_EQ(a.getNumViews(), b.getNumViews());
    EXPECT_EQ(0.0, cvtest::norm(a.getHomography(0), b.getHomography(0), NORM_INF));
    EXPECT_EQ(a.getImageSize(), b.getImageSize());
    EXPECT_EQ(a.getNumControlRadii(), b.getNumControlRadii());
    EXPECT_EQ(a.getControlLattice(), b.getControlLattice());
    EXPECT_EQ(a.getPolynomialDegree(), b.getPolynomialDegree());
    EXPECT_EQ(a.getSmoothing(), b.getSmoothing());
    EXPECT_EQ(a.getRMS(), b.getRMS());
    EXPECT_EQ(a.getCrossValidationError(), b.getCrossValidationError());
    EXPECT_EQ(a.isCenterFallback(), b.isCenterFallback());
    EXPECT_EQ(a.getFitReport(), b.getFitReport());
    Mat ra, rb;
    a.getNodeResiduals(0, ra);
    b.getNodeResiduals(0, rb);
    expectSameMat(ra, rb);

    std::vector<Point2d> pts;
    for (int y = 0; y < 480; y += 23)
        for (int x = 0; x < 640; x += 29)
            pts.push_back(Point2d(x + 0.3, y + 0.7));
    Mat da, db, ua, ub;
    a.distortPoints(pts, da);
    b.distortPoints(pts, db);
    a.undistortPoints(pts, ua);
    b.undistortPoints(pts, ub);
    EXPECT_EQ(0.0, cvtest::norm(da, db, NORM_INF));
    EXPECT_EQ(0.0, cvtest::norm(ua, ub, NORM_INF));
    Mat ma, mb, sa, sb;
    a.initUndistortRectifyMap(Size(97, 53), CV_32FC2, ma, noArray(), a.getOptimalNewProjection(0.3));
    b.initUndistortRectifyMap(Size(97, 53), CV_32FC2, mb, noArray(), b.getOptimalNewProjection(0.3));
    EXPECT_EQ(0.0, cvtest::norm(ma, mb, NORM_INF));
    a.computeUncertaintyMap(Size(97, 53), sa);
    b.computeUncertaintyMap(Size(97, 53), sb);
    EXPECT_EQ(0.0, cvtest::norm(sa, sb, NORM_INF));
}

TEST(Microdistort_GenericDistortion, persistence_round_trip_in_memory)
{
    for (int degree : { 0, 5 })
    {
        const Ptr<GenericDistortion> model = fitSynthetic(degree);
        ASSERT_FALSE(model->empty());
        ASSERT_EQ(degree, model->getPolynomialDegree());
        for (const char* ext : kFormats)
        {
            SCOPED_TRACE(cv::format("%s, polynomial degree %d", ext, degree));
            const Ptr<GenericDistortion> loaded = Algorithm::loadFromString<GenericDistortion>(saveToString(*model, ext));
            ASSERT_FALSE(loaded.empty());
            expectSameOutputs(*model, *loaded);
        }
    }
}

TEST(Microdistort_GenericDistortion, save_load_file)
{
    const Ptr<GenericDistortion> model = fitSynthetic();
    const std::string path = cv::tempfile(".yml");
    model->save(path);
    const Ptr<GenericDistortion> loaded = GenericDistortion::load(path);
    std::remove(path.c_str());
    ASSERT_FALSE(loaded.empty());
    expectSameOutputs(*model, *loaded);
}

TEST(Microdistort_GenericDistortion, persistence_rejects_future_version_and_missing_keys)
{
    const Ptr<GenericDistortion> model = fitSynthetic();
    const std::string yml = saveToString(*model, ".yml");
    const int version = cv::microdistort::detail::MODEL_FORMAT_VERSION;
    const std::string current = cv::format("version: %d\n", version);
    ASSERT_NE(std::string::npos, yml.find(current));
    const std::string future = std::regex_replace(yml, std::regex(current), cv::format("version: %d\n", version + 1));
    EXPECT_THROW(Algorithm::loadFromString<GenericDistortion>(future), cv::Exception);
    const std::string noRadii = std::regex_replace(yml, std::regex("\n( *)radii:"), "\n$1renamed:");
    CV_TEST_EXPECT_EXCEPTION_MESSAGE(Algorithm::loadFromString<GenericDistortion>(noRadii), "'radii'");
}

TEST(Microdistort_GenericDistortion, unfitted_model_is_never_saved_or_loaded)
{
    const Ptr<GenericDistortion> model = GenericDistortion::create(makeParams());
    CV_TEST_EXPECT_EXCEPTION_MESSAGE(saveToString(*model, ".yml"), "nothing to save");
    CV_TEST_EXPECT_EXCEPTION_MESSAGE(model->save(cv::tempfile(".yml")), "nothing to save");
    // A file with the parameters alone, as earlier versions saved an unfitted model.
    Ptr<FileStorage> fs = makePtr<FileStorage>(".yml", FileStorage::WRITE | FileStorage::MEMORY);
    *fs << model->getDefaultName() << "{" << "format" << 3 << "name" << model->getDefaultName()
        << "version" << (int)cv::microdistort::detail::MODEL_FORMAT_VERSION;
    cv::microdistort::detail::writeParams(*fs, makeParams());
    *fs << "}";
    CV_TEST_EXPECT_EXCEPTION_MESSAGE(Algorithm::loadFromString<GenericDistortion>(fs->releaseAndGetString()),
                                     "no fitted model");
}

}} // namespace
