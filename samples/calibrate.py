#!/usr/bin/env python3
# This file is part of OpenCV project.
# It is subject to the license terms in the LICENSE file found in the top-level directory
# of this distribution and at http://opencv.org/license.html.

"""Calibrates microscope lens distortion from real images of a dot grid or a chessboard (which may
overfill the view), or from a points file, with cv.microdistort, and corrects the images.

Python twin of the calibrate and undistort samples. Needs an OpenCV build that contains the
microdistort module with its Python bindings (an in-tree build). Writes to --out: model.yml,
residuals.png (the nodes' residual vectors, rejected nodes circled in red) and the corrected
images. Exits with 2 when the fit is not reliable.

    python3 calibrate.py dot_pattern_01.jpg --out calibration
"""

import argparse
import glob
import os
import sys
import time

import numpy as np
import cv2 as cv

IMAGE_EXTENSIONS = ('.png', '.jpg', '.jpeg', '.tif', '.tiff', '.bmp', '.pgm', '.ppm', '.webp')
POINTS_EXTENSIONS = ('.yml', '.yaml', '.json', '.xml')


def image_files(path):
    """The images a path names: itself, the images of a folder, or the matches of a pattern."""
    if os.path.isdir(path):
        names = glob.glob(os.path.join(path, '*'))
    elif any(c in path for c in '*?'):
        names = glob.glob(path)
    else:
        names = [path]
    return sorted(n for n in names if n.lower().endswith(IMAGE_EXTENSIONS))


def detect(image, args):
    """Target and image points of one view (N x 2 float64 each)."""
    grey = image if image.ndim == 2 else cv.cvtColor(image, cv.COLOR_BGR2GRAY)
    if args.target == 'chessboard':
        cols, rows = (int(v) for v in args.board.lower().split('x'))
        if grey.dtype != np.uint8:
            grey = cv.normalize(grey, None, 0, 255, cv.NORM_MINMAX, cv.CV_8U)
        n, points, indices = cv.microdistort.findChessboardGrid(grey, (cols, rows), flags=cv.CALIB_CB_ACCURACY)
        print('  %d chessboard corners' % n)
    else:
        params = cv.microdistort.DotGridParams()
        params.polarity = cv.microdistort.DOTS_BRIGHT if args.polarity == 'bright' else cv.microdistort.DOTS_DARK
        n, points, indices, _, status = cv.microdistort.findDotGrid(grey, params=params)
        counts = np.bincount(status.ravel(), minlength=4) if status is not None else np.zeros(4, int)
        print('  %d dots indexed; %d not connected, %d clipped, %d rejected' % (n, counts[1], counts[2], counts[3]))
    if n == 0:
        return None, None
    return indices.reshape(-1, 2).astype(np.float64) * args.pitch, points.reshape(-1, 2)


def draw_residuals(model, views, size):
    """The residual vectors of the nodes, magnified so that the RMS spans half the node spacing."""
    down = max(1, int(round(size[0] / 1000.0)))
    canvas = np.full((size[1] // down, size[0] // down, 3), 255, np.uint8)
    rms = max(model.getRMS(), 1e-9)
    n = sum(len(img) for _, img in views)
    area = sum(cv.contourArea(cv.convexHull(img.astype(np.float32))) for _, img in views)
    magnify = 0.5 * np.sqrt(area / n) / down / rms
    for v, (_, img) in enumerate(views):
        res = model.getNodeResiduals(v).reshape(-1, 2)
        mask = model.getInlierMask(v).ravel()
        for p, r, used in zip(img / down, res, mask):
            if used:
                cv.line(canvas, tuple(np.round(p).astype(int)), tuple(np.round(p + r * magnify).astype(int)),
                        (160, 60, 0), 1, cv.LINE_AA)
            else:
                cv.circle(canvas, tuple(np.round(p).astype(int)), 6, (0, 0, 255), 2, cv.LINE_AA)
    title = 'node residuals: RMS %.4f px, cross-validated %.4f px; %g px residual = %d px here' % (
        model.getRMS(), model.getCrossValidationError(), rms, int(round(rms * magnify)))
    out = np.full((canvas.shape[0] + 36, max(canvas.shape[1], 900), 3), 255, np.uint8)
    out[36:, :canvas.shape[1]] = canvas
    cv.putText(out, title, (8, 24), cv.FONT_HERSHEY_SIMPLEX, 0.5, (0, 0, 0), 1, cv.LINE_AA)
    return out


def load_views(args):
    """[(object, image)] per view and the image size, plus the image files (none for a points file)."""
    if args.input.lower().endswith(POINTS_EXTENSIONS):
        size, obj, img = cv.microdistort.readCalibrationPoints(args.input)
        return list(zip(obj, img)), tuple(size), []
    files = image_files(args.input)
    views, size = [], None
    for name in files:
        image = cv.imread(name, cv.IMREAD_ANYDEPTH | cv.IMREAD_ANYCOLOR)
        if image is None:
            sys.exit('cannot read %s' % name)
        if size is not None and (image.shape[1], image.shape[0]) != size:
            sys.exit('all images must have the same size: %s differs' % name)
        size = (image.shape[1], image.shape[0])
        print(name)
        obj, img = detect(image, args)
        if obj is not None and len(obj) >= 12:
            views.append((obj, img))
    return views, size, files


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('input', help='an image, a folder of images, a glob pattern or a points file (.yml, .json)')
    parser.add_argument('--target', choices=('dots', 'chessboard'), default='dots')
    parser.add_argument('--polarity', choices=('dark', 'bright'), default='dark', help='dots: dark or bright')
    parser.add_argument('--board', default='5x4', help='chessboard: least inner corners visible, COLSxROWS')
    parser.add_argument('--pitch', type=float, default=1.0, help='lattice step of the target, target units')
    parser.add_argument('--out', default='calibrate_output', help='output folder')
    args = parser.parse_args(argv)

    views, size, files = load_views(args)
    if not views:
        sys.exit('no view with nodes in %s' % args.input)
    model = cv.microdistort.GenericDistortion_create()
    start = time.time()
    model.fit([o for o, _ in views], [i for _, i in views], size)
    print('fit of %d view(s) in %.1f s' % (len(views), time.time() - start))
    print('centre of distortion (%.2f, %.2f) px, RMS %.4f px, cross-validated %.4f px, reliable: %s' % (
        model.getCenter() + (model.getRMS(), model.getCrossValidationError(), 'yes' if model.isReliable() else 'NO')))
    print(model.getFitReport())

    os.makedirs(args.out, exist_ok=True)
    model.save(os.path.join(args.out, 'model.yml'))
    cv.imwrite(os.path.join(args.out, 'residuals.png'), draw_residuals(model, views, size))
    # The maps once, then one remap per image (8/16-bit, grey or colour keep their type).
    map1, map2 = model.initUndistortRectifyMap(size, cv.CV_16SC2)
    for name in files:
        image = cv.imread(name, cv.IMREAD_UNCHANGED)
        cv.imwrite(os.path.join(args.out, 'corrected_' + os.path.basename(name)),
                   cv.remap(image, map1, map2, cv.INTER_LINEAR))
    print('wrote model.yml, residuals.png and %d corrected image(s) to %s' % (len(files), args.out))
    return 0 if model.isReliable() else 2


if __name__ == '__main__':
    sys.exit(main())
