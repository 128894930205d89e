// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// The catalogue of bad input: every kind of invalid argument, parameter and model file the public
// API can be given, each with the exact behaviour it must get (a cv::Exception whose message says
// what is wrong, or a defined result). No other exception type may escape.

#include "test_precomp.hpp"
#include "support/truths.hpp"

#include <fstream>
#include <functional>
#include <regex>

namespace opencv_test { namespace {

using cv::microdistort::GenericDistortion;

struct FittedModel
{
    Size size = Size(640, 480);
    SyntheticView view;
    Ptr<GenericDistortion> model;
    std::string yml;   // the model as Algorithm::save() writes it
};

GenericDistortion::Params smallParams()
{
    GenericDistortion::Params p;
    p.numControlRadii = 4;
    p.controlLattice = Size(3, 3);
    p.smoothing = 1e-6;
    return p;
}

const FittedModel& fitted()
{
    static FittedModel f;
    if (f.model.empty())
    {
        RNG rng(0xbad1);
        f.view = makeGridView(*makeBrownConradyTruth(f.size), f.size, 32, 0.05, rng);
        f.model = GenericDistortion::create(smallParams());
        f.model->fit(f.view.objectPoints2d, f.view.imagePoints, f.size);
        FileStorage fs(".yml", FileStorage::WRITE | FileStorage::MEMORY);
        fs << f.model->getDefaultName() << "{";
        f.model->write(fs);
        fs << "}";
        f.yml = fs.releaseAndGetString();
    }
    return f;
}

/** The saved model with the value of the first `key` after `after` (a key of an enclosing map, or
    "" for the first occurrence anywhere) replaced by `value` (YAML text). */
std::string editedModel(const std::string& key, const std::string& value, const std::string& after = "")
{
    const std::string& yml = fitted().yml;
    const size_t from = after.empty() ? 0 : yml.find("\n" + after + ":");
    const std::string head = yml.substr(0, from), tail = yml.substr(from);
    const std::regex line("\n( *)" + key + ":[^\n]*");
    std::smatch m;
    EXPECT_TRUE(std::regex_search(tail, m, line)) << key;
    const std::string edited = head + m.prefix().str() + "\n" + m[1].str() + key + ": " + value + m.suffix().str();
    EXPECT_NE(yml, edited) << key;
    return edited;
}

Ptr<GenericDistortion> readModel(const std::string& text)
{
    return Algorithm::loadFromString<GenericDistortion>(text);
}

std::string writeTemp(const std::string& text)
{
    const std::string path = cv::tempfile(".yml");
    std::ofstream(path) << text;
    return path;
}

Ptr<GenericDistortion> createWith(const std::function<void(GenericDistortion::Params&)>& edit)
{
    GenericDistortion::Params p = smallParams();
    edit(p);
    return GenericDistortion::create(p);
}

/** fit() on the fixture's nodes with edited parameters. */
void fitWith(const std::function<void(GenericDistortion::Params&)>& edit)
{
    const FittedModel& f = fitted();
    createWith(edit)->fit(f.view.objectPoints2d, f.view.imagePoints, f.size);
}

/** Where the cases write their outputs. */
struct Outputs
{
    Mat m1, m2, out;
    std::vector<Point2d> pts;
};

Outputs& outputs()
{
    static Outputs o;
    return o;
}

struct Case
{
    const char* what;
    std::function<void()> run;
    const char* message;   // what Exception::err must contain
};

std::vector<Case> catalogue()
{
    using namespace cv::microdistort;
    const FittedModel& f = fitted();
    const Ptr<GenericDistortion> m = f.model;
    const std::vector<Point2d>& obj = f.view.objectPoints2d;
    const std::vector<Point2d>& img = f.view.imagePoints;
    const Size size = f.size;
    Outputs* o = &outputs();
    // Captured by value: the cases run after this function returns.
    return {
        // ---- model files ----
        {"load: a file that does not exist", [] { GenericDistortion::load("/nonexistent/model.yml"); }, "cannot open"},
        {"load: no node of that name", [=] { GenericDistortion::load(writeTemp(f.yml), "other"); }, "has no node 'other'"},
        {"load: the top-level node is a sequence", [] { GenericDistortion::load(writeTemp("%YAML:1.0\nmodel: [ 1, 2 ]\n")); },
         "not a microdistort_GenericDistortion"},
        {"read: another algorithm's node", [=] { readModel(std::regex_replace(f.yml, std::regex("name: microdistort_GenericDistortion"), "name: other")); },
         "not a microdistort_GenericDistortion"},
        {"read: parameters without a model (an unfitted model's file)",
         [=] { readModel(f.yml.substr(0, f.yml.find("\n   model:")) + "\n"); }, "no fitted model"},
        {"read: a future format version", [=] { readModel(editedModel("version", "99")); }, "format version 99 is not supported"},
        {"read: a version that is not an integer", [=] { readModel(editedModel("version", "abc")); }, "'version' must be an integer"},
        {"read: a missing key", [=] { readModel(std::regex_replace(f.yml, std::regex("\n( *)radii:"), "\n$1renamed:")); }, "missing key 'radii'"},
        {"read: text where a number belongs", [=] { readModel(editedModel("scale", "abc")); }, "key 'scale' does not hold a value"},
        {"read: a sequence where a number belongs", [=] { readModel(editedModel("numControlRadii", "[ 1, 2 ]")); }, "key 'numControlRadii'"},
        {"read: a real where an integer belongs", [=] { readModel(editedModel("cvFolds", "2.5")); }, "key 'cvFolds'"},
        {"read: a point with one coordinate", [=] { readModel(editedModel("center", "[ 1 ]")); }, "key 'center'"},
        {"read: an image size whose lattice overflows int", [=] { readModel(editedModel("imageSize", "[ 4194113, 4194177 ]")); },
         "exceeds 32768 px"},
        {"read: an image size beyond memory", [=] { readModel(editedModel("imageSize", "[ 2000000000, 2000000000 ]")); }, "exceeds 32768 px"},
        {"read: a negative image size", [=] { readModel(editedModel("imageSize", "[ -640, 480 ]")); }, "not positive"},
        {"read: a NaN centre", [=] { readModel(editedModel("center", "[ .Nan, 240. ]")); }, "centre of distortion is not finite"},
        {"read: an infinite origin", [=] { readModel(editedModel("origin", "[ .Inf, 240. ]")); }, "not finite"},
        {"read: a zero scale", [=] { readModel(editedModel("scale", "0.")); }, "scale is not positive"},
        {"read: an unknown kernel", [=] { readModel(editedModel("radialKernel", "99", "   model")); }, "invalid model file"},
        {"read: a parameter out of range (inverseCriteria.maxCount 1)", [=] { readModel(editedModel("maxCount", "1", "      inverseCriteria")); },
         "inverseCriteria.maxCount must be in [3, 1000]"},
        {"read: a parameter out of range (cvFolds 100000)", [=] { readModel(editedModel("cvFolds", "100000")); }, "cvFolds must be 0"},
        // Matrices that libopencv_core 4.6's own reader mishandles: refused before it sees them.
        {"read: a matrix whose dt overruns OpenCV's reader", [=] { readModel(editedModel("dt", "\"" + std::string(70, 'c') + "\"", "      covariance")); },
         "the covariance is not a matrix of its type"},
        {"read: a matrix with 40 sizes", [=] {
             std::string sizes = "1";
             for (int i = 1; i < 40; i++)
                 sizes += ", 1";
             readModel(editedModel("rows", "-1\n         sizes: [ " + sizes + " ]", "      covariance"));
         }, "the covariance is not a matrix of its type"},
        {"read: a matrix declaring 1e10 elements", [=] { readModel(editedModel("rows", "100000", "      covariance")); },
         "the covariance is not a matrix of its type"},
        {"read: a homography of text", [=] {
             readModel(std::regex_replace(f.yml, std::regex("(homographies:\n *- !!opencv-matrix\n *rows: 3\n *cols: 3\n *dt: d\n *data: \\[ )"), "$1abc, "));
         }, "a homography is not a matrix of its type"},
        {"load: YAML on which OpenCV's parser throws std::length_error", [] { GenericDistortion::load(writeTemp("%YAML:1.0\n---\na:\n   b: 1\n   :\n")); },
         "cannot parse"},
        // ---- saving ----
        {"save: an unfitted model", [] { GenericDistortion::create()->save(cv::tempfile(".yml")); }, "nothing to save"},
        {"write: an unfitted model", [] {
             FileStorage fs(".yml", FileStorage::WRITE | FileStorage::MEMORY);
             GenericDistortion::create()->write(fs);
         }, "nothing to save"},
        {"save: into a folder that does not exist", [=] { m->save("/nonexistent-folder/model.yml"); }, "cannot open '/nonexistent-folder/model.yml' for writing"},
        // ---- parameters ----
        {"create: unknown radialKernel", [] { createWith([](GenericDistortion::Params& p) { p.radialKernel = 99; }); }, "unknown radialKernel"},
        {"create: radialKernel automatic", [] { createWith([](GenericDistortion::Params& p) { p.radialKernel = RBF_AUTOMATIC; }); }, "unknown radialKernel"},
        {"create: unknown asymmetricKernel", [] { createWith([](GenericDistortion::Params& p) { p.asymmetricKernel = -2; }); }, "unknown asymmetricKernel"},
        {"create: numControlRadii -2", [] { createWith([](GenericDistortion::Params& p) { p.numControlRadii = -2; }); }, "numControlRadii must be"},
        {"create: a lattice of one column", [] { createWith([](GenericDistortion::Params& p) { p.controlLattice = Size(1, 5); }); }, "at least 2 columns"},
        // Sides whose product overflows int, as a model file's params may hold.
        {"create: a lattice with a side of INT_MIN", [] { createWith([](GenericDistortion::Params& p) { p.controlLattice = Size(INT_MIN, 2); }); },
         "must not have a negative side"},
        {"create: a lattice with a negative side", [] { createWith([](GenericDistortion::Params& p) { p.controlLattice = Size(4, -3); }); },
         "must not have a negative side"},
        {"create: a lattice of INT_MAX rows", [] { createWith([](GenericDistortion::Params& p) { p.controlLattice = Size(3, INT_MAX); }); },
         "at most 4096 rows"},
        {"create: polynomialDegree 1", [] { createWith([](GenericDistortion::Params& p) { p.controlLattice = Size(); p.polynomialDegree = 1; }); },
         "polynomialDegree 1 is the homography's"},
        {"create: polynomialDegree 11", [] { createWith([](GenericDistortion::Params& p) { p.polynomialDegree = 11; }); }, "at most 10"},
        {"create: a polynomial field with a lattice", [] { createWith([](GenericDistortion::Params& p) { p.polynomialDegree = 4; }); },
         "controlLattice must be automatic"},
        {"create: NaN smoothing", [] { createWith([](GenericDistortion::Params& p) { p.smoothing = std::numeric_limits<double>::quiet_NaN(); }); },
         "smoothing must be a finite number"},
        {"create: NaN fixedCenter", [] { createWith([](GenericDistortion::Params& p) { p.fixedCenter.y = std::numeric_limits<double>::quiet_NaN(); }); },
         "fixedCenter must be finite"},
        {"create: numCentralNodes 3", [] { createWith([](GenericDistortion::Params& p) { p.numCentralNodes = 3; }); }, "numCentralNodes must be at least 4"},
        {"create: cvFolds 1", [] { createWith([](GenericDistortion::Params& p) { p.cvFolds = 1; }); }, "cvFolds must be 0 (automatic) or 2..50"},
        {"create: cvFolds 100000", [] { createWith([](GenericDistortion::Params& p) { p.cvFolds = 100000; }); }, "cvFolds must be 0 (automatic) or 2..50"},
        {"create: criteria without a type", [] { createWith([](GenericDistortion::Params& p) { p.criteria.type = 0; }); }, "criteria.type must be COUNT, EPS"},
        {"create: criteria.maxCount 0", [] { createWith([](GenericDistortion::Params& p) { p.criteria.maxCount = 0; }); }, "criteria.maxCount must be in [1, 10000]"},
        {"create: NaN criteria.epsilon", [] { createWith([](GenericDistortion::Params& p) { p.criteria.epsilon = std::numeric_limits<double>::quiet_NaN(); }); },
         "criteria.epsilon must be in [0, 1]"},
        {"create: inverseCriteria without EPS", [] { createWith([](GenericDistortion::Params& p) { p.inverseCriteria.type = TermCriteria::COUNT; }); },
         "inverseCriteria needs an EPS tolerance"},
        {"create: inverseCriteria.maxCount 1", [] { createWith([](GenericDistortion::Params& p) { p.inverseCriteria.maxCount = 1; }); },
         "inverseCriteria.maxCount must be in [3, 1000]"},
        {"create: inverseCriteria.epsilon 1e-300", [] { createWith([](GenericDistortion::Params& p) { p.inverseCriteria.epsilon = 1e-300; }); },
         "inverseCriteria.epsilon must be in [1e-12, 1]"},
        // ---- fit() ----
        {"fit: no nodes", [=] { GenericDistortion::create()->fit(std::vector<Point2d>(), std::vector<Point2d>(), size); }, "must not be empty"},
        {"fit: different counts", [=] {
             GenericDistortion::create()->fit(obj, std::vector<Point2d>(img.begin(), img.end() - 1), size);
         }, "the same count in every view"},
        {"fit: a list of views against one array", [=] { GenericDistortion::create()->fit(std::vector<std::vector<Point2d> >(1, obj), img, size); },
         "so imagePoints must be one too"},
        {"fit: integer points", [=] { GenericDistortion::create()->fit(Mat(obj).reshape(1) > 0, img, size); }, "must be CV_32F or CV_64F (got"},
        {"fit: five coordinates a point", [=] { GenericDistortion::create()->fit(Mat::zeros(40, 5, CV_64F), img, size); }, "must be N x 2 or N x 3"},
        {"fit: a target that is not planar", [=] {
             std::vector<Point3d> bent;
             for (const Point2d& p : obj)
                 bent.push_back(Point3d(p.x, p.y, p.x * 1e-3));
             GenericDistortion::create()->fit(bent, img, size);
         }, "plane z = 0"},
        {"fit: a NaN image point", [=] {
             std::vector<Point2d> bad = img;
             bad[7].y = std::numeric_limits<double>::quiet_NaN();
             GenericDistortion::create()->fit(obj, bad, size);
         }, "imagePoints must be finite"},
        {"fit: width and height swapped", [=] { GenericDistortion::create()->fit(obj, img, Size(size.height, size.width)); }, "must lie in the image"},
        {"fit: an empty image size", [=] { GenericDistortion::create()->fit(obj, img, Size(0, 480)); },
         "imageSize must be 1..32768 px a side (got 0 x 480)"},
        {"fit: an image size whose lattice overflows int", [=] { GenericDistortion::create()->fit(obj, img, Size(4194113, 4194177)); },
         "imageSize must be 1..32768 px a side (got 4194113 x 4194177)"},
        {"fit: 11 nodes in a view", [=] {
             GenericDistortion::create()->fit(std::vector<Point2d>(obj.begin(), obj.begin() + 11), std::vector<Point2d>(img.begin(), img.begin() + 11), size);
         }, "too few nodes in a view"},
        {"fit: more folds than nodes", [=] {
             createWith([](GenericDistortion::Params& p) { p.cvFolds = 20; })->fit(std::vector<Point2d>(obj.begin(), obj.begin() + 15),
                                                                                 std::vector<Point2d>(img.begin(), img.begin() + 15), size);
         }, "cvFolds = 20 is more folds than the 15 nodes"},
        {"fit: a fixed lattice larger than the nodes carry", [] { fitWith([](GenericDistortion::Params& p) { p.controlLattice = Size(30, 30); }); },
         "too few nodes for any candidate model (289 nodes in 1 view(s), 578 residuals; Params::numControlRadii = 4 asks for as "
         "many weights; Params::controlLattice = 30 x 30 asks for 1800 weights)"},
        {"fit: 1000 fixed radii", [] { fitWith([](GenericDistortion::Params& p) { p.numControlRadii = 1000; }); },
         "Params::numControlRadii = 1000 asks for as many weights"},
        // ---- points ----
        {"undistortPoints: an unfitted model", [=] { GenericDistortion::create()->undistortPoints(img, o->pts); }, "call fit() or read() first"},
        {"undistortPoints: integer points", [=] { m->undistortPoints(Mat(5, 2, CV_32S, Scalar(1)), o->out); }, "src must be CV_32F or CV_64F (got 5 x 2"},
        {"undistortPoints: three coordinates a point", [=] { m->undistortPoints(Mat(5, 3, CV_64F, Scalar(1)), o->out); }, "src must be N x 2"},
        {"distortPoints: three channels", [=] { m->distortPoints(Mat(5, 1, CV_64FC3, Scalar::all(1)), o->out); }, "src must be N x 2"},
        {"computeRadialProfile: integer radii", [=] { m->computeRadialProfile(Mat(3, 1, CV_32S, Scalar(1)), o->out); }, "radii must be CV_32F or CV_64F"},
        // ---- maps and images ----
        {"maps: an empty size", [=] { m->initUndistortRectifyMap(Size(0, 10), CV_32FC2, o->m1, o->m2); }, "the map size must be 1..32768 px a side"},
        {"maps: a size whose area overflows int", [=] { m->initUndistortRectifyMap(Size(46341, 46341), CV_32FC2, o->m1, o->m2); },
         "the map size must be 1..32768 px a side (got 46341 x 46341)"},
        {"maps: a double map type", [=] { m->initUndistortRectifyMap(size, CV_64FC1, o->m1, o->m2); }, "map type must be CV_16SC2"},
        {"maps: a singular newProjection", [=] { m->initUndistortRectifyMap(size, CV_32FC2, o->m1, o->m2, Mat::zeros(3, 3, CV_64F)); },
         "newProjection must be invertible"},
        {"maps: a 2 x 3 newProjection", [=] { m->initUndistortRectifyMap(size, CV_32FC2, o->m1, o->m2, Mat::eye(2, 3, CV_64F)); }, "newProjection must be 3x3"},
        {"maps: a srcSize beyond the limit", [=] { m->initUndistortRectifyMap(size, CV_32FC2, o->m1, o->m2, noArray(), Size(40000, 10)); },
         "srcSize must be 1..32768 px a side"},
        {"uncertainty: a size whose area overflows int", [=] { m->computeUncertaintyMap(Size(46341, 46341), o->out); }, "the map size must be 1..32768"},
        {"uncertainty: 100000 x 100000", [=] { m->computeUncertaintyMap(Size(100000, 100000), o->out); }, "the map size must be 1..32768"},
        {"undistortImage: an empty image", [=] { m->undistortImage(Mat(), o->out); }, "src image must not be empty"},
        {"undistortImage: an image of half the size", [=] { m->undistortImage(Mat(size / 2, CV_8UC1, Scalar(0)), o->out); },
         "src is 320 x 240 but the model was fitted to 640 x 480 images"},
        {"undistortImage: a transposed image", [=] { m->undistortImage(Mat(size.width, size.height, CV_8UC1, Scalar(0)), o->out); },
         "pass IMAGE_SIZE_RESCALE"},
        {"undistortImage: an unknown size policy", [=] { m->undistortImage(Mat(size, CV_8UC1, Scalar(0)), o->out, INTER_LINEAR, BORDER_CONSTANT,
                                                                            Scalar(), noArray(), Size(), 7); }, "sizePolicy must be"},
        {"undistortImage: an unfitted model", [=] { GenericDistortion::create()->undistortImage(Mat(size, CV_8UC1, Scalar(0)), o->out); },
         "call fit() or read() first"},
        // ---- accessors ----
        {"getHomography: a view out of range", [=] { m->getHomography(1); }, "view index out of range"},
        {"getInlierMask: a negative view", [=] { m->getInlierMask(-1, o->out); }, "view index out of range"},
        {"getOptimalNewProjection: alpha 2", [=] { m->getOptimalNewProjection(2); }, "alpha must be in [0, 1]"},
        {"isReliable: an unfitted model", [] { GenericDistortion::create()->isReliable(); }, "call fit() or read() first"},
    };
}

TEST(Microdistort_BadInput, every_case_throws_what_it_says)
{
    const std::vector<Case> cases = catalogue();
    EXPECT_GE(cases.size(), 40u);
    for (const Case& c : cases)
    {
        SCOPED_TRACE(c.what);
        try
        {
            c.run();
            ADD_FAILURE() << "no exception";
        }
        catch (const cv::Exception& e)
        {
            EXPECT_NE(std::string::npos, e.err.find(c.message)) << "message: " << e.err << "\nexpected: " << c.message;
        }
        catch (const std::exception& e)
        {
            ADD_FAILURE() << "not a cv::Exception: " << e.what();
        }
    }
}

TEST(Microdistort_BadInput, empty_points_give_empty_results)
{
    const Ptr<GenericDistortion> m = fitted().model;
    std::vector<Point2f> none, out(3);
    m->undistortPoints(none, out);
    EXPECT_TRUE(out.empty());
    out.resize(3);
    m->distortPoints(none, out);
    EXPECT_TRUE(out.empty());
    Mat status(3, 1, CV_8U);
    EXPECT_EQ(0, m->undistortPointsWithStatus(Mat(), out, status));
    EXPECT_TRUE(status.empty());
}

TEST(Microdistort_BadInput, strided_arrays_and_rows_of_one_view_are_accepted)
{
    const FittedModel& f = fitted();
    const Mat obj = Mat(f.view.objectPoints2d).reshape(1), img = Mat(f.view.imagePoints).reshape(1);
    // The first two columns of a wider array: a strided N x 2 slice, as numpy passes a[:, :2].
    Mat wide(img.rows, 4, CV_64F, Scalar(7));
    img.copyTo(wide.colRange(0, 2));
    const Mat strided = wide.colRange(0, 2);
    ASSERT_FALSE(strided.isContinuous());
    Mat fromStrided, fromContinuous;
    f.model->undistortPoints(strided, fromStrided);
    f.model->undistortPoints(img, fromContinuous);
    EXPECT_EQ(0, cvtest::norm(fromStrided, fromContinuous, NORM_INF));

    // One view given as its rows (OpenCV's Python bindings pass an N x 2 array for an
    // InputArrayOfArrays this way) fits as that view, and a strided view as its copy.
    std::vector<Mat> objRows, imgRows;
    for (int i = 0; i < obj.rows; i++)
    {
        objRows.push_back(obj.row(i));
        imgRows.push_back(img.row(i));
    }
    Mat objWide(obj.rows, 3, CV_64F, Scalar(7));
    obj.copyTo(objWide.colRange(0, 2));
    const Ptr<GenericDistortion> a = GenericDistortion::create(smallParams()), b = GenericDistortion::create(smallParams()),
                                 c = GenericDistortion::create(smallParams());
    a->fit(obj, img, f.size);
    b->fit(objRows, imgRows, f.size);
    c->fit(objWide.colRange(0, 2), img, f.size);
    EXPECT_EQ(1, b->getNumViews());
    EXPECT_EQ(a->getRMS(), b->getRMS());
    EXPECT_EQ(a->getRMS(), c->getRMS());
    EXPECT_EQ(a->getCenter(), b->getCenter());
}

}} // namespace
