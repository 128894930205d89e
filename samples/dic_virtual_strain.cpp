// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// The virtual strain a distortion correction leaves for digital image correlation (DIC): a specimen
// translated rigidly has no strain, so whatever strain DIC reports between its image before and
// its image after the translation is the error of the images' geometry. The sample corrects the
// images with cv::microdistort::GenericDistortion fitted to calibration nodes, and with OpenCV's
// camera model (cv::calibrateCamera on the specimen's plane view) for comparison, each at the
// points (the DIC field corrected) and through the images (both resampled before DIC), and prints
// the RMS strain each leaves. With --synthetic the images and the nodes are made here through a
// known distortion, and the table also holds that distortion's own correction and a control
// without distortion. It writes to --out:
//   strain_maps.png  strain magnitude on the DIC grid for the main corrections, on one colour scale
//   strain.csv       the table: RMS strain of each component per correction, microstrain
//   reference.png, current.png, points.yml  with --synthetic only: the inputs it made, which the
//                    file mode reads back
// Examples:
//   example_microdistort_dic_virtual_strain --synthetic --out=dic
//   example_microdistort_dic_virtual_strain --points=calibration/points.yml --reference=before.tif
//       --current=after.tif --plane-view=0 --out=dic

#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/core/utils/filesystem.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/microdistort.hpp>

#include "dic_measurement.hpp"
#include "distortion_pictures.hpp"
#include "input_files.hpp"
#include "speckle.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <string>
#include <utility>
#include <vector>

using namespace cv;

namespace {

const char* keys =
    "{ help h        |            | print this help }"
    "{ synthetic     |            | make the images and the calibration nodes here, through a known distortion }"
    "{ points        |            | calibration points file (.yml, .json, .xml), e.g. from the calibrate sample's --points }"
    "{ reference     |            | image of the specimen before its rigid translation }"
    "{ current       |            | image of the specimen after it }"
    "{ shift         |            | translation from the reference to the current image, px, as dx,dy: the DIC search's "
    "guess (default: estimated by phase correlation); with --synthetic the translation made (default 25,15) }"
    "{ plane-view    | 0          | index of the calibration view whose target lay in the specimen's plane }"
    "{ views         | 4          | --synthetic: number of calibration views }"
    "{ width         | 2448       | --synthetic: image width, px }"
    "{ height        | 2048       | --synthetic: image height, px }"
    "{ seed          | 20180103   | --synthetic: random seed }"
    "{ subset        | 15         | DIC subset radius, px (subsets of 2r + 1 px) }"
    "{ step          | 10         | DIC grid step, px }"
    "{ strain-radius | 8          | strain windows of 2m + 1 grid points, 2m x step px across }"
    "{ out o         | dic_output | output folder (created if missing) }";

//! The nodes of one calibration view.
struct CalibrationView
{
    std::vector<Point3f> object;   //!< target units, z = 0
    std::vector<Point2d> image;    //!< px in the distorted image
};

//! An image of the specimen before and one after its translation.
struct ImagePair
{
    Mat reference, current;
};

// The optics of --synthetic, unknown to the fits: barrel distortion (division model) about a
// centre of distortion off the image centre, decentring, and one smooth local bump, which no
// parametric lens model holds. Written distorted -> ideal in closed form; distort() inverts it.
struct SyntheticOptics
{
    explicit SyntheticOptics(Size imageSize)
        : scale(0.5 * std::hypot(imageSize.width, imageSize.height)),
          cod(Point2d(0.5 * (imageSize.width - 1), 0.5 * (imageSize.height - 1)) + scale * Point2d(-0.07, 0.05)),
          lambda(-0.015), p1(6e-4), p2(-4e-4),
          bumpCentre(0.30 * imageSize.width, 0.62 * imageSize.height), bumpAmplitude(1.2, -0.9), bumpSigma(320) {}

    Point2d undistort(Point2d d) const
    {
        const Point2d x = (d - cod) * (1.0 / scale), v = d - bumpCentre;
        const double r2 = x.dot(x);
        const Point2d decentring(2 * p1 * x.x * x.y + p2 * (r2 + 2 * x.x * x.x),
                                 p1 * (r2 + 2 * x.y * x.y) + 2 * p2 * x.x * x.y);
        return cod + (x * (1.0 / (1 + lambda * r2)) + decentring) * scale +
               bumpAmplitude * std::exp(-v.dot(v) / (2 * bumpSigma * bumpSigma));
    }

    //! The distorted point of the ideal point u: Newton's method on undistort(d) = u.
    Point2d distort(Point2d u) const
    {
        const double h = 1e-3;   // px, for the Jacobian: the optics change over hundreds of px
        Point2d d = u;
        for (int iteration = 0; iteration < 20; iteration++)
        {
            const Point2d f = undistort(d), e = f - u;
            if (e.dot(e) < 1e-22)
                break;
            const Point2d jx = (undistort(d + Point2d(h, 0)) - f) * (1 / h);
            const Point2d jy = (undistort(d + Point2d(0, h)) - f) * (1 / h);
            const double det = jx.x * jy.y - jy.x * jx.y;
            d -= Point2d(jy.y * e.x - jy.x * e.y, jx.x * e.y - jx.y * e.x) * (1 / det);
        }
        return d;
    }

    double scale;
    Point2d cod;
    double lambda, p1, p2;
    Point2d bumpCentre, bumpAmplitude;
    double bumpSigma;   //!< px
};

//! CV_64FC2 map of undistort() at every pixel (the plate's plane point each pixel sees).
Mat planeOfPixels(const SyntheticOptics& optics, Size size)
{
    Mat map(size, CV_64FC2);
    parallel_for_(Range(0, size.height), [&](const Range& rows) {
        for (int y = rows.start; y < rows.end; y++)
            for (int x = 0; x < size.width; x++)
            {
                const Point2d u = optics.undistort(Point2d(x, y));
                map.at<Vec2d>(y, x) = Vec2d(u.x, u.y);
            }
    });
    return map;
}

//! The truth's own undistortion map: CV_32FC2, the distorted pixel of every ideal pixel.
Mat oracleMap(const SyntheticOptics& optics, Size size)
{
    Mat map(size, CV_32FC2);
    parallel_for_(Range(0, size.height), [&](const Range& rows) {
        for (int y = rows.start; y < rows.end; y++)
            for (int x = 0; x < size.width; x++)
            {
                const Point2d d = optics.distort(Point2d(x, y));
                map.at<Vec2f>(y, x) = Vec2f((float)d.x, (float)d.y);
            }
    });
    return map;
}

/** Grid target views through the optics: pitch 100 px (50 target units), overfilling the image.
    View 0 lies in the plate's plane (a small rotation, no perspective); the others are turned and
    tilted a little more each. Nodes within 8 px of the border are dropped, as a detector loses
    them; the others get the noise of a detector, 0.05 px. */
std::vector<CalibrationView> syntheticViews(const SyntheticOptics& optics, Size size, int count, RNG& rng)
{
    const double pitchPx = 100, unit = 50, border = 8, sigma = 0.05;
    const int n = cvCeil(0.6 * std::hypot(size.width, size.height) / pitchPx) + 2;
    std::vector<CalibrationView> views;
    for (int k = 0; k < count; k++)
    {
        const double angle = 0.01 + 0.04 * k, g = k == 0 ? 0.0 : 2e-6 * ((k % 3) - 0.5);
        const Point2d centre(0.5 * (size.width - 1) + rng.uniform(0.0, pitchPx),
                             0.5 * (size.height - 1) + rng.uniform(0.0, pitchPx));
        const double s = pitchPx / unit;
        const Matx33d H = Matx33d(1, 0, centre.x, 0, 1, centre.y, 0, 0, 1)
                        * Matx33d(1, 0, 0, 0, 1, 0, 0.8 * g, -0.6 * g, 1)
                        * Matx33d(s * std::cos(angle), -s * std::sin(angle), 0, s * std::sin(angle), s * std::cos(angle), 0,
                                  0, 0, 1);
        CalibrationView view;
        for (int j = -n; j <= n; j++)
            for (int i = -n; i <= n; i++)
            {
                const Vec3d a = H * Vec3d(i * unit, j * unit, 1);
                const Point2d d = optics.distort(Point2d(a[0] / a[2], a[1] / a[2]));
                if (d.x < border || d.y < border || d.x > size.width - 1 - border || d.y > size.height - 1 - border)
                    continue;
                view.object.push_back(Point3f((float)(i * unit), (float)(j * unit), 0.f));
                const double nx = rng.gaussian(sigma);
                view.image.push_back(d + Point2d(nx, rng.gaussian(sigma)));
            }
        views.push_back(view);
    }
    return views;
}

//! Everything the measurement needs; the optics and the control only with --synthetic.
struct Study
{
    ImagePair raw;
    Point2d guess;
    std::vector<CalibrationView> views;
    int planeView = 0;
    Ptr<SyntheticOptics> optics;
    ImagePair control;   //!< the same plate and translation without distortion
};

// A speckle plate seen through the optics before and after the translation, 0.6 px of blur and
// 0.5 grey levels of noise, and the same without distortion as the control.
Study makeSyntheticStudy(Size size, Point2d shift, int numViews, uint64 seed)
{
    const double psf = 0.6, noise = 0.5;
    Study s;
    RNG rng(seed);
    s.optics = makePtr<SyntheticOptics>(size);
    const dic::SpecklePattern plate = dic::makeSpecklePattern(Size2d(size.width, size.height), rng);
    const Mat plane = planeOfPixels(*s.optics, size), identity = dic::identityPlaneMap(size);
    s.raw.reference = dic::renderSpeckle(plate, plane, Point2d(0, 0), psf, noise, rng);
    s.raw.current = dic::renderSpeckle(plate, plane, shift, psf, noise, rng);
    s.control.reference = dic::renderSpeckle(plate, identity, Point2d(0, 0), psf, noise, rng);
    s.control.current = dic::renderSpeckle(plate, identity, shift, psf, noise, rng);
    s.views = syntheticViews(*s.optics, size, numViews, rng);
    s.guess = shift;
    return s;
}

//! One channel, 8-bit or 16-bit as stored (colour images are turned grey).
Mat readGrey(const std::string& file)
{
    Mat image = imread(file, IMREAD_ANYDEPTH | IMREAD_ANYCOLOR);
    if (image.channels() == 3 || image.channels() == 4)
        cvtColor(image, image, image.channels() == 3 ? COLOR_BGR2GRAY : COLOR_BGRA2GRAY);
    return image;
}

//! False, with a message, when `file` (given as --option) does not exist.
bool fileExists(const std::string& option, const std::string& file)
{
    if (utils::fs::exists(file) && !utils::fs::isDirectory(file))
        return true;
    std::cerr << "--" << option << ": no such file: " << file << std::endl;
    return false;
}

/** The translation reference -> current by phase correlation, windowed so that the images' edges
    do not correlate: a guess for the DIC search, good to a pixel or so. */
Point2d estimateShift(const ImagePair& p)
{
    Mat a, b, window;
    p.reference.convertTo(a, CV_64F);
    p.current.convertTo(b, CV_64F);
    createHanningWindow(window, a.size(), CV_64F);
    double response = 0;
    const Point2d shift = phaseCorrelate(a, b, window, &response);
    std::printf("translation by phase correlation: (%.2f, %.2f) px (peak response %.2f)\n", shift.x, shift.y, response);
    return shift;
}

//! The study of the files given; false, with a message, on input it cannot use.
bool loadStudy(const CommandLineParser& args, Study& s)
{
    const std::string points = args.get<std::string>("points"), reference = args.get<std::string>("reference"),
                      current = args.get<std::string>("current");
    if (reference.empty() || current.empty())
    {
        std::cerr << "--points needs --reference=<image> and --current=<image>" << std::endl;
        return false;
    }
    if (!fileExists("points", points) || !fileExists("reference", reference) || !fileExists("current", current))
        return false;
    std::vector<Mat> object, image;
    Size pointsSize;
    try
    {
        pointsSize = microdistort::readCalibrationPoints(points, object, image);
    }
    catch (const cv::Exception& e)
    {
        std::cerr << "cannot read the points file " << points << ": " << e.err << std::endl;
        return false;
    }
    for (size_t v = 0; v < object.size(); v++)
    {
        CalibrationView view;
        for (int i = 0; i < object[v].rows; i++)
        {
            if (object[v].cols == 3 && object[v].at<double>(i, 2) != 0)
            {
                std::cerr << format("%s: view %d: the target points are not on the plane z = 0", points.c_str(), (int)v)
                          << std::endl;
                return false;
            }
            view.object.push_back(Point3f((float)object[v].at<double>(i, 0), (float)object[v].at<double>(i, 1), 0.f));
            view.image.push_back(Point2d(image[v].at<double>(i, 0), image[v].at<double>(i, 1)));
        }
        s.views.push_back(view);
    }
    s.raw.reference = readGrey(reference);
    s.raw.current = readGrey(current);
    for (int k = 0; k < 2; k++)
        if ((k == 0 ? s.raw.reference : s.raw.current).empty())
        {
            std::cerr << "cannot read the image " << (k == 0 ? reference : current) << std::endl;
            return false;
        }
    const Size size = s.raw.reference.size();
    if (s.raw.current.size() != size || pointsSize != size)
    {
        std::cerr << format("sizes differ: reference %dx%d, current %dx%d, points file %dx%d px", size.width,
                            size.height, s.raw.current.cols, s.raw.current.rows, pointsSize.width,
                            pointsSize.height) << std::endl;
        return false;
    }
    std::printf("read %d calibration view(s) from %s and two %dx%d images\n", (int)s.views.size(), points.c_str(),
                size.width, size.height);
    return true;
}

//! "dx,dy" as a point; false if it is not two numbers.
bool parseShift(const std::string& text, Point2d& shift)
{
    char rest = 0;
    return std::sscanf(text.c_str(), "%lf,%lf%c", &shift.x, &shift.y, &rest) == 2 &&
           std::isfinite(shift.x) && std::isfinite(shift.y);
}

//! Distorted px -> corrected points.
typedef std::function<std::vector<Point2d>(const std::vector<Point2d>&)> PointCorrection;

//! DIC on the raw images and on corrected ones, and the strain of the fields.
class StrainMeter
{
public:
    StrainMeter(const ImagePair& raw, Point2d guess, const dic::DicOptions& o)
        : raw_(raw), guess_(guess), o_(o), rawField_(correlate(raw)) {}

    dic::DicField correlate(const ImagePair& p) const
    {
        return dic::measureDisplacements(p.reference, p.current, guess_, o_);
    }

    dic::StrainField strain(const dic::DicField& f) const
    {
        return dic::computeStrain(f.positions, f.displacements, o_.strainRadius);
    }

    dic::StrainField rawStrain() const { return strain(rawField_); }

    //! The field of the raw images with its subset centres and their displaced points corrected.
    dic::StrainField atPoints(const PointCorrection& correct) const
    {
        return strain(dic::correctField(rawField_, correct));
    }

    //! Image-level correction through `map` (dic::measureThroughMap).
    dic::StrainField throughImages(const Mat& map, int interpolation) const
    {
        return strain(dic::measureThroughMap(raw_.reference, raw_.current, map, interpolation, guess_, o_));
    }

private:
    ImagePair raw_;
    Point2d guess_;
    dic::DicOptions o_;
    dic::DicField rawField_;
};

//! One correction and the strain it leaves.
struct StrainRow
{
    std::string label;
    dic::StrainField field;
    dic::StrainSummary summary;
};

//! The rows, printed as they come: the first is the raw images' and, with a control, the second the control's.
class StrainTable
{
public:
    explicit StrainTable(bool hasControl) : hasControl_(hasControl)
    {
        std::printf("  %-40s %8s %8s %8s %8s %7s%s\n", "correction (RMS strain, microstrain)", "worst", "exx", "eyy",
                    "exy", "/raw", hasControl_ ? " /control" : "");
    }

    //! Adds and prints a row; returns its index.
    size_t add(const std::string& label, const dic::StrainField& field)
    {
        StrainRow r;
        r.label = label;
        r.field = field;
        r.summary = dic::summarizeStrain(field);
        rows_.push_back(r);
        const dic::StrainSummary& s = r.summary;
        std::printf("  %-40s %8.1f %8.1f %8.1f %8.1f %7.3f", label.c_str(), s.worst, s.rmsExx, s.rmsEyy, s.rmsExy,
                    s.worst / rows_.front().summary.worst);
        if (hasControl_ && rows_.size() >= 2)
            std::printf(" %8.2f", s.worst / rows_[1].summary.worst);
        std::printf("\n");
        std::fflush(stdout);
        return rows_.size() - 1;
    }

    const StrainRow& row(size_t i) const { return rows_[i]; }
    double worst(size_t i) const { return rows_[i].summary.worst; }

    void writeCsv(const std::string& file) const
    {
        std::ofstream csv(file.c_str());
        csv << "correction,worst_ue,exx_ue,eyy_ue,exy_ue,grid_points,ratio_to_raw"
            << (hasControl_ ? ",ratio_to_control" : "") << "\n";
        for (const StrainRow& r : rows_)
        {
            const dic::StrainSummary& s = r.summary;
            csv << '"' << r.label << "\"," << s.worst << "," << s.rmsExx << "," << s.rmsEyy << "," << s.rmsExy << ","
                << s.valid << "," << s.worst / rows_.front().summary.worst;
            if (hasControl_)
                csv << "," << s.worst / rows_[1].summary.worst;
            csv << "\n";
        }
        if (!csv)
            CV_Error(Error::StsError, "cannot write " + file);
    }

private:
    bool hasControl_;
    std::vector<StrainRow> rows_;
};

//! OpenCV's camera model of one view.
struct OpenCVCamera
{
    int numCoefficients;
    Mat K, dist;
};

// cv::calibrateCamera on the plane view's nodes with 5 or 14 coefficients. One flat view does not
// determine a microscope's focal length: it is fixed at 2 max(W, H), and the principal point
// starts at the image centre.
OpenCVCamera calibrateOpenCV(const CalibrationView& view, Size size, int numCoefficients)
{
    std::vector<std::vector<Point3f> > object(1, view.object);
    std::vector<std::vector<Point2f> > image(1);
    for (const Point2d& p : view.image)
        image[0].push_back(Point2f((float)p.x, (float)p.y));
    const double f = 2.0 * std::max(size.width, size.height);
    OpenCVCamera c;
    c.numCoefficients = numCoefficients;
    c.K = (Mat_<double>(3, 3) << f, 0, 0.5 * (size.width - 1), 0, f, 0.5 * (size.height - 1), 0, 0, 1);
    c.dist = Mat::zeros(1, numCoefficients, CV_64F);
    int flags = CALIB_USE_INTRINSIC_GUESS | CALIB_FIX_FOCAL_LENGTH | CALIB_FIX_ASPECT_RATIO;
    if (numCoefficients == 14)
        flags |= CALIB_RATIONAL_MODEL | CALIB_THIN_PRISM_MODEL | CALIB_TILTED_MODEL;
    std::vector<Mat> rvecs, tvecs;
    const double rms = calibrateCamera(object, image, size, c.K, c.dist, rvecs, tvecs, flags,
                                       TermCriteria(TermCriteria::COUNT + TermCriteria::EPS, 1000, DBL_EPSILON));
    std::printf("OpenCV, %d coefficients, on the plane view's %d nodes: RMS %.4f px\n", numCoefficients,
                (int)view.image.size(), rms);
    return c;
}

Ptr<microdistort::GenericDistortion> fitOurs(const std::vector<CalibrationView>& views, Size size)
{
    std::vector<std::vector<Point3f> > object;
    std::vector<std::vector<Point2d> > image;
    for (const CalibrationView& v : views)
    {
        object.push_back(v.object);
        image.push_back(v.image);
    }
    // Strain differentiates the correction: the quintic lattice's second derivatives are continuous,
    // the thin plate's are log-singular at its centres (the automatic choice goes by position alone).
    microdistort::GenericDistortion::Params params;
    params.asymmetricKernel = microdistort::RBF_QUINTIC;
    Ptr<microdistort::GenericDistortion> model = microdistort::GenericDistortion::create(params);
    TickMeter timer;
    timer.start();
    const double rms = model->fit(object, image, size);
    timer.stop();
    const Size lattice = model->getControlLattice();
    std::string field = "no lattice";
    if (model->getPolynomialDegree() > 0)
        field = format("polynomial field of degree %d", model->getPolynomialDegree());
    else if (lattice.area() > 0)
        field = format("%s lattice %dx%d", model->getAsymmetricKernel() == microdistort::RBF_QUINTIC ? "quintic"
                       : "thin-plate", lattice.width, lattice.height);
    std::printf("ours, on %d view(s): RMS %.4f px, reliable: %s; chosen: %d control radii, %s, smoothing %.3g "
                "(%.2f s)\n", (int)views.size(), rms, model->isReliable() ? "yes" : "NO", model->getNumControlRadii(),
                field.c_str(), model->getSmoothing(), timer.getTimeSec());
    if (!model->isReliable())
        std::printf("fit report:\n%s\n", model->getFitReport().c_str());
    return model;
}

//! The rows drawn in the picture, by their index in the table.
struct PictureRows
{
    size_t raw = 0, openCVBest = 0, oursAtPoints = 0, oursBSpline = 0, oracle = 0;
    bool hasOracle = false;
};

/** The rows that need no calibration: the raw images, and with --synthetic the control and the
    truth's own correction at the points and through its map, which no calibration can beat. */
void referenceRows(const Study& s, const StrainMeter& meter, StrainTable& table, PictureRows& picture)
{
    picture.raw = table.add("raw images, no correction", meter.rawStrain());
    if (!s.optics)
        return;
    table.add("control: no distortion", meter.strain(meter.correlate(s.control)));
    const SyntheticOptics& optics = *s.optics;
    picture.oracle = table.add("truth's correction, at the points", meter.atPoints([&optics](const std::vector<Point2d>& d) {
        std::vector<Point2d> u;
        for (const Point2d& p : d)
            u.push_back(optics.undistort(p));
        return u;
    }));
    picture.hasOracle = true;
    table.add("truth's map, remapBSpline", meter.throughImages(oracleMap(optics, s.raw.reference.size()),
                                                              microdistort::INTER_CUBIC_BSPLINE));
}

//! OpenCV's models at the points and through remapBSpline, its best way to the images.
void openCVRows(const std::vector<OpenCVCamera>& cameras, Size size, const StrainMeter& meter, StrainTable& table,
                PictureRows& picture)
{
    bool first = true;
    for (const OpenCVCamera& c : cameras)
    {
        const std::string name = format("OpenCV %d coefficients, ", c.numCoefficients);
        const size_t points = table.add(name + "at the points", meter.atPoints([&c](const std::vector<Point2d>& d) {
            std::vector<Point2d> u;
            undistortPoints(d, u, c.K, c.dist, noArray(), c.K,
                            TermCriteria(TermCriteria::COUNT + TermCriteria::EPS, 500, 1e-14));
            return u;
        }));
        Mat map;
        initUndistortRectifyMap(c.K, c.dist, noArray(), c.K, size, CV_32FC2, map, noArray());
        const size_t images = table.add(name + "remapBSpline", meter.throughImages(map, microdistort::INTER_CUBIC_BSPLINE));
        for (size_t r : { points, images })
            if (first || table.worst(r) < table.worst(picture.openCVBest))
            {
                picture.openCVBest = r;
                first = false;
            }
    }
}

/** Ours at the points and through its map, both onto the plane view's target plane at the image's
    pixel size: the fit's ideal frame keeps whatever perspective its gauge gave it, which DIC would
    read as strain. Through the images with remapBSpline, and with cv::remap for its share. */
void oursRows(const microdistort::GenericDistortion& model, int planeView, Size size, const StrainMeter& meter,
              StrainTable& table, PictureRows& picture)
{
    const Mat plane = model.getPlaneProjection(planeView, 0);
    picture.oursAtPoints = table.add("ours, at the points", meter.atPoints([&model, &plane](const std::vector<Point2d>& d) {
        std::vector<Point2d> u;
        model.undistortPoints(d, u);
        perspectiveTransform(u, u, plane);
        return u;
    }));
    Mat map;
    model.initUndistortRectifyMap(size, CV_32FC2, map, noArray(), plane);
    picture.oursBSpline = table.add("ours, remapBSpline", meter.throughImages(map, microdistort::INTER_CUBIC_BSPLINE));
    table.add("ours, remap INTER_CUBIC", meter.throughImages(map, INTER_CUBIC));
    table.add("ours, remap INTER_LANCZOS4", meter.throughImages(map, INTER_LANCZOS4));
}

//! Largest of |exx|, |eyy|, |exy| at every grid point: CV_32F, NaN where the strain is undefined.
Mat strainMagnitude(const dic::StrainField& s)
{
    Mat m(s.exx.size(), CV_32F);
    for (int j = 0; j < m.rows; j++)
        for (int i = 0; i < m.cols; i++)
            m.at<float>(j, i) = (float)std::max(std::fabs(s.exx.at<double>(j, i)),
                                                std::max(std::fabs(s.eyy.at<double>(j, i)), std::fabs(s.exy.at<double>(j, i))));
    const Mat undefined = (s.exx != s.exx) | (s.eyy != s.eyy) | (s.exy != s.exy);   // NaN != NaN
    m.setTo(Scalar::all(std::numeric_limits<double>::quiet_NaN()), undefined);
    return m;
}

//! The q-quantile (0 .. 1) of the finite values of a CV_32F matrix; 0 if there are none.
double quantile(const Mat& values, double q)
{
    std::vector<float> v;
    for (int j = 0; j < values.rows; j++)
        for (int i = 0; i < values.cols; i++)
            if (std::isfinite(values.at<float>(j, i)))
                v.push_back(values.at<float>(j, i));
    if (v.empty())
        return 0;
    std::vector<float>::iterator k = v.begin() + std::min(v.size() - 1, (size_t)(q * (double)v.size()));
    std::nth_element(v.begin(), k, v.end());
    return *k;
}

/** The colour scale of the picture: logarithmic from lo to hi, so that corrections that differ
    tenfold are told apart next to raw images a hundred times worse. Returns 0 .. 1, clamped. */
double colourLevel(double value, double lo, double hi)
{
    return std::min(1.0, std::max(0.0, std::log(value / lo) / std::log(hi / lo)));
}

//! A magnitude map on the colour scale, `zoom` px per grid point (grey: no strain), under a two-line title.
Mat drawPanel(const Mat& magnitude, double lo, double hi, int zoom, const std::string& title, const std::string& subtitle)
{
    Mat levels(magnitude.size(), CV_32F), heat, mask;
    for (int j = 0; j < magnitude.rows; j++)
        for (int i = 0; i < magnitude.cols; i++)
        {
            const float m = magnitude.at<float>(j, i);
            levels.at<float>(j, i) = std::isnan(m) ? 0.f : (float)colourLevel(m, lo, hi);
        }
    resize(distortion_pictures::heatMap(levels, 1.0), heat, Size(), zoom, zoom, INTER_NEAREST);
    resize(magnitude != magnitude, mask, heat.size(), 0, 0, INTER_NEAREST);   // NaN != NaN
    heat.setTo(Scalar::all(170), mask);
    const int titleHeight = 44;
    Mat panel(heat.rows + titleHeight, heat.cols, CV_8UC3, Scalar::all(255));
    heat.copyTo(panel(Rect(0, titleHeight, heat.cols, heat.rows)));
    distortion_pictures::text(panel, title, Point(2, 17), 0.5);
    distortion_pictures::text(panel, subtitle, Point(2, 37), 0.45);
    return panel;
}

//! A strain for a label: whole microstrain from 100 up, else 3 significant digits.
std::string strainLabel(double value)
{
    return format(value >= 100 ? "%.0f" : "%.3g", value);
}

//! The vertical colour bar of drawPanel()'s scale from y0 (hi) to y1 (lo) at x0, ticks at 1, 2, 5 x 10^k.
void drawColourBar(Mat& canvas, int x0, int y0, int y1, double lo, double hi)
{
    for (int y = y0; y <= y1; y++)
    {
        Mat level(1, 1, CV_8U, Scalar(255.0 * (y1 - y) / (y1 - y0))), colour;
        applyColorMap(level, colour, COLORMAP_VIRIDIS);
        line(canvas, Point(x0, y), Point(x0 + 24, y), Scalar(colour.at<Vec3b>(0)));
    }
    distortion_pictures::text(canvas, "microstrain", Point(x0, y0 - 34));
    distortion_pictures::text(canvas, "(log scale)", Point(x0, y0 - 16), 0.4);
    std::vector<double> ticks(1, lo);
    for (double decade = std::pow(10.0, std::floor(std::log10(lo))); decade <= hi; decade *= 10)
        for (double m : { 1.0, 2.0, 5.0 })
            if (m * decade > lo * 1.25 && m * decade < hi / 1.25)
                ticks.push_back(m * decade);
    ticks.push_back(hi);
    for (size_t k = 0; k < ticks.size(); k++)
    {
        const int y = y1 - cvRound((y1 - y0) * colourLevel(ticks[k], lo, hi));
        line(canvas, Point(x0 + 24, y), Point(x0 + 29, y), distortion_pictures::kInk);
        const std::string value = strainLabel(ticks[k]);
        distortion_pictures::text(canvas, k == 0 ? "<= " + value : k + 1 == ticks.size() ? ">= " + value : value,
                                  Point(x0 + 34, y + 5));
    }
}

/** The strain magnitude of the rows (label, row) side by side, all on one colour scale up to the
    99th percentile of the first row's (the raw images'), with one colour bar. */
Mat drawStrainMaps(const StrainTable& table, const std::vector<std::pair<std::string, size_t> >& rows, int windowPx)
{
    std::vector<Mat> magnitudes;
    for (size_t k = 0; k < rows.size(); k++)
        magnitudes.push_back(strainMagnitude(table.row(rows[k].second).field));
    const double hi = std::max(quantile(magnitudes[0], 0.99), 1.0), lo = hi / 300;
    const int zoom = std::max(1, cvRound(440.0 / magnitudes[0].cols));
    std::vector<Mat> panels;
    Size cell;
    for (size_t k = 0; k < rows.size(); k++)
    {
        panels.push_back(drawPanel(magnitudes[k], lo, hi, zoom, rows[k].first,
                                   format("RMS %.1f microstrain (worst component)", table.worst(rows[k].second))));
        cell = Size(std::max(cell.width, panels.back().cols), std::max(cell.height, panels.back().rows));
    }
    const int columns = rows.size() <= 4 ? 2 : 3, gridRows = ((int)rows.size() + columns - 1) / columns;
    const int gap = 16, header = 60, legend = 150;
    Mat canvas(header + gridRows * (cell.height + gap), columns * (cell.width + gap) + legend, CV_8UC3, Scalar::all(255));
    for (size_t k = 0; k < panels.size(); k++)
        panels[k].copyTo(canvas(Rect(gap / 2 + ((int)k % columns) * (cell.width + gap),
                                     header + ((int)k / columns) * (cell.height + gap), panels[k].cols, panels[k].rows)));
    distortion_pictures::text(canvas, format("virtual strain of a rigid translation: max(|exx|, |eyy|, |exy|) on the DIC "
                                             "grid, strain windows %d px", windowPx), Point(8, 22), 0.6);
    distortion_pictures::text(canvas, "one logarithmic colour scale for every panel, " + strainLabel(lo) + " .. " +
                                  strainLabel(hi) + " microstrain (the raw images' 99th percentile); grey: no measurement",
                              Point(8, 46), 0.45);
    drawColourBar(canvas, columns * (cell.width + gap) + 10, header + 90, header + std::max(cell.height, 300) - 20, lo, hi);
    return canvas;
}

//! Calibrates, measures every correction and writes the picture and the table; returns the exit code.
int measure(const Study& s, const dic::DicOptions& o, const std::string& outDir)
{
    TickMeter timer;
    timer.start();
    const Size size = s.raw.reference.size();
    const Ptr<microdistort::GenericDistortion> ours = fitOurs(s.views, size);
    std::vector<OpenCVCamera> cameras;
    cameras.push_back(calibrateOpenCV(s.views[s.planeView], size, 5));
    cameras.push_back(calibrateOpenCV(s.views[s.planeView], size, 14));
    const int windowPx = 2 * o.strainRadius * o.step;
    std::printf("\nDIC: %dx%d px images, subsets %d px every %d px, translation guess (%.2f, %.2f) px; strain windows "
                "%d px (%dx%d grid points)\n", size.width, size.height, 2 * o.subsetRadius + 1, o.step, s.guess.x,
                s.guess.y, windowPx, 2 * o.strainRadius + 1, 2 * o.strainRadius + 1);
    const StrainMeter meter(s.raw, s.guess, o);
    StrainTable table(!s.optics.empty());
    PictureRows picture;
    referenceRows(s, meter, table, picture);
    openCVRows(cameras, size, meter, table, picture);
    oursRows(*ours, s.planeView, size, meter, table, picture);
    timer.stop();

    const double ratio = table.worst(picture.oursAtPoints) / table.worst(picture.openCVBest);
    std::printf("OpenCV's best: %s, %.1f microstrain\n", table.row(picture.openCVBest).label.c_str(),
                table.worst(picture.openCVBest));
    std::printf("ours at the points / OpenCV's best: %.2f\n", ratio);
    utils::fs::createDirectories(outDir);
    table.writeCsv(utils::fs::join(outDir, "strain.csv"));
    std::vector<std::pair<std::string, size_t> > panels;
    panels.push_back(std::make_pair(table.row(picture.raw).label, picture.raw));
    panels.push_back(std::make_pair("OpenCV's best: " + table.row(picture.openCVBest).label.substr(7), picture.openCVBest));
    panels.push_back(std::make_pair(table.row(picture.oursAtPoints).label, picture.oursAtPoints));
    panels.push_back(std::make_pair("ours, images through remapBSpline", picture.oursBSpline));
    if (picture.hasOracle)
        panels.push_back(std::make_pair("oracle: " + table.row(picture.oracle).label, picture.oracle));
    if (!imwrite(utils::fs::join(outDir, "strain_maps.png"), drawStrainMaps(table, panels, windowPx)))
        CV_Error(Error::StsError, "cannot write strain_maps.png to " + outDir);
    std::printf("wrote strain_maps.png and strain.csv to %s (%.1f s)\n", outDir.c_str(), timer.getTimeSec());
    return 0;
}

//! The synthetic inputs in the file mode's formats, so that it can be run on them.
void writeSyntheticInputs(const Study& s, const std::string& outDir)
{
    utils::fs::createDirectories(outDir);
    std::vector<std::vector<Point3f> > object;
    std::vector<std::vector<Point2d> > image;
    for (const CalibrationView& v : s.views)
    {
        object.push_back(v.object);
        image.push_back(v.image);
    }
    microdistort::writeCalibrationPoints(utils::fs::join(outDir, "points.yml"), object, image, s.raw.reference.size());
    imwrite(utils::fs::join(outDir, "reference.png"), s.raw.reference);
    imwrite(utils::fs::join(outDir, "current.png"), s.raw.current);
}

//! The command line, checked.
struct Options
{
    bool synthetic = false;
    std::string outDir;
    bool shiftGiven = false;
    Point2d shift = Point2d(25, 15);
    int planeView = 0, numViews = 4;
    Size size;
    uint64 seed = 0;
    dic::DicOptions dic;
};

//! The options of the command line; false, with a message, when they cannot be used.
bool readOptions(const CommandLineParser& args, Options& o)
{
    if (!input_files::optionValuesGiven(args, { "points", "reference", "current", "shift", "plane-view", "views", "width",
                                                "height", "seed", "subset", "step", "strain-radius", "out" }))
        return false;
    o.synthetic = args.has("synthetic");
    o.outDir = args.get<std::string>("out");
    const std::string shift = args.get<std::string>("shift");
    o.planeView = args.get<int>("plane-view");
    o.numViews = args.get<int>("views");
    o.size = Size(args.get<int>("width"), args.get<int>("height"));
    o.seed = args.get<uint64>("seed");
    o.dic.subsetRadius = args.get<int>("subset");
    o.dic.step = args.get<int>("step");
    o.dic.strainRadius = args.get<int>("strain-radius");
    if (!args.check())
    {
        args.printErrors();
        return false;
    }
    o.shiftGiven = !shift.empty();
    if (o.shiftGiven && !parseShift(shift, o.shift))
    {
        std::cerr << "--shift must be dx,dy in px, e.g. --shift=25.5,-12" << std::endl;
        return false;
    }
    if (o.synthetic == args.has("points") || (o.synthetic && (args.has("reference") || args.has("current"))))
    {
        std::cerr << "give either --synthetic, or --points=<file> with --reference=<image> and --current=<image>" << std::endl;
        return false;
    }
    if (o.dic.subsetRadius < 3 || o.dic.step < 1 || o.dic.strainRadius < 1 || o.planeView < 0 || o.numViews < 1 ||
        o.numViews > 32 || (o.synthetic && (std::min(o.size.width, o.size.height) < 400 ||
                                            std::max(o.size.width, o.size.height) > 8192)))
    {
        std::cerr << "need --subset >= 3, --step >= 1, --strain-radius >= 1, --plane-view >= 0, 1 <= --views <= 32, "
                     "and 400 <= --width, --height <= 8192" << std::endl;
        return false;
    }
    if (o.synthetic && o.planeView >= o.numViews)
    {
        std::cerr << format("--plane-view=%d: --views=%d makes views 0 to %d", o.planeView, o.numViews, o.numViews - 1)
                  << std::endl;
        return false;
    }
    return true;
}

} // namespace

int main(int argc, char** argv)
{
    CommandLineParser args(argc, argv, keys);
    args.about("Measures the virtual strain that digital image correlation reports on a rigidly translated specimen, "
               "raw and after the distortion correction of cv::microdistort::GenericDistortion and of OpenCV's camera "
               "model, from a calibration points file and two images, or on synthetic data (--synthetic).");
    if (argc == 1 || args.has("help"))
    {
        args.printMessage();
        return args.has("help") ? 0 : 1;
    }
    Options o;
    if (!readOptions(args, o))
        return 1;
    try
    {
        Study s;
        if (o.synthetic)
        {
            TickMeter timer;
            timer.start();
            s = makeSyntheticStudy(o.size, o.shift, o.numViews, o.seed);
            writeSyntheticInputs(s, o.outDir);
            timer.stop();
            std::printf("synthetic: %dx%d px speckle images, translation (%.1f, %.1f) px, %d calibration view(s) of a "
                        "100 px grid (%.1f s)\n", o.size.width, o.size.height, o.shift.x, o.shift.y, o.numViews,
                        timer.getTimeSec());
        }
        else if (!loadStudy(args, s))
            return 1;
        else
            s.guess = o.shiftGiven ? o.shift : estimateShift(s.raw);
        if (o.planeView >= (int)s.views.size())
        {
            std::cerr << format("--plane-view=%d: the points file has views 0 to %d", o.planeView,
                                (int)s.views.size() - 1) << std::endl;
            return 1;
        }
        s.planeView = o.planeView;
        return measure(s, o.dic, o.outDir);
    }
    catch (const cv::Exception& e)
    {
        std::cerr << "dic_virtual_strain: " << e.err << std::endl;
        return 1;
    }
}
