// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// FileStorage layout of a fitted model, with its format version (internal).

#ifndef OPENCV_MICRODISTORT_PERSISTENCE_HPP
#define OPENCV_MICRODISTORT_PERSISTENCE_HPP

#include "model_state.hpp"

namespace cv {
namespace microdistort {
namespace detail {

/** Version of our own schema, written as `version`. Increase on any layout change; read() migrates
    older ones. 2: the quartic thin-prism tail (`useQuartic`, `quartic`); a version 1 model has none.
    3: Params::asymmetricKernel may be RBF_AUTOMATIC (-1).
    4: the polynomial field (`polyDegree`, `polyCoeffs`) and Params::polynomialDegree; older models
    have no field, and their params read as polynomialDegree 0, which refits them as they were fitted.
    5: Params::rejectOutliers, the fit's `inlierMasks` and `reliable`; older fits used every node
    (their params read as rejectOutliers false) and read as reliable.
    6: Params::estimateTargetOffsets, the fit's `targetOffsets` and `nodeHull`; older fits took the
    target as nominal (their params read as estimateTargetOffsets false), and their uncertainty maps
    take the gauge over the output image.
    7: the fit's `selectionSpread`; older fits have none, and their uncertainty maps leave out the
    choice between equally scored candidates. */
enum { MODEL_FORMAT_VERSION = 7 };

/** Write params + model + fit statistics into the open map of the caller (after its writeFormat /
    name / version keys): writeParams writes the map `params`; writeState writes the maps `model`
    `fit`, `targetOffsets` and `selectionSpread`, the matrix `nodeHull` and the sequences `homographies`, `residuals` and `inlierMasks`. Doubles are written with 17
    significant digits, so every value reads back bit-exactly (except the sign of a zero). */
CV_EXPORTS void writeParams(FileStorage& fs, const GenericDistortion::Params& p);
CV_EXPORTS void writeState(FileStorage& fs, const ModelState& s);
/** Read what writeParams / writeState wrote from the caller's node `fn` (the one holding `version`);
    every key is required: a missing one throws StsParseError naming it, and inconsistent content
    throws StsParseError too. readState leaves `s` untouched when it throws and does not touch
    s.params (readParams fills it). Both read the layout of the `version` in `fn` (the current one
    when `fn` holds none). */
/** Throws unless fn is a model node named `name` whose format version this build reads (1 to
    MODEL_FORMAT_VERSION), saying which key is missing or wrong. */
void checkModelNode(const FileNode& fn, const String& name);
CV_EXPORTS void readParams(const FileNode& fn, GenericDistortion::Params& p);
CV_EXPORTS void readState(const FileNode& fn, ModelState& s);

}}} // namespace cv::microdistort::detail

#endif
