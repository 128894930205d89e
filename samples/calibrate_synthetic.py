#!/usr/bin/env python3
# This file is part of OpenCV project.
# It is subject to the license terms in the LICENSE file found in the top-level directory
# of this distribution and at http://opencv.org/license.html.

"""Calibrates microscope lens distortion from one synthetic chessboard image with
cv.microdistort.GenericDistortion, and reports the error against the known truth.

Python twin of calibrate_synthetic.cpp. Needs an OpenCV build that contains the microdistort
module with its Python bindings (an in-tree build). Writes distorted.png, corrected.png,
distortion_field.png and model.yml to --out.
"""

import argparse
import os

import numpy as np
import cv2 as cv


def true_undistort(d, w, h):
    """The optics, unknown to the fit: barrel division model about an off-centre centre of
    distortion plus decentring, written distorted -> ideal (px), as in the C++ sample."""
    cod = np.array([0.5 * (w - 1) + 90, 0.5 * (h - 1) - 60])
    scale, lam, p1, p2 = 0.5 * np.hypot(w, h), -0.005, 3e-4, -2e-4
    x = (d - cod) / scale
    xx, yy = x[..., 0], x[..., 1]
    r2 = xx * xx + yy * yy
    dec = np.stack([2 * p1 * xx * yy + p2 * (r2 + 2 * xx * xx), p1 * (r2 + 2 * yy * yy) + 2 * p2 * xx * yy], -1)
    return cod + (x / (1 + lam * r2)[..., None] + dec) * scale


def render_chessboard(w, h, H, squares, unit, noise, rng, ss=4):
    """Chessboard (target -> ideal image by H) seen through the distortion, 4x4 samples per pixel,
    slightly blurred, with sensor noise."""
    Hinv = np.linalg.inv(H)
    offsets = (np.arange(ss) + 0.5) / ss - 0.5
    coverage = np.empty((h, w), np.float32)
    for y0 in range(0, h, 32):   # bands of rows bound the memory
        ys = np.arange(y0, min(y0 + 32, h))
        X = np.arange(w)[None, :, None, None] + offsets[None, None, None, :]   # (rows, cols, sy, sx)
        Y = ys[:, None, None, None] + offsets[None, None, :, None]
        u = true_undistort(np.stack(np.broadcast_arrays(X, Y), -1), w, h)
        a = u @ Hinv[:, :2].T + Hinv[:, 2]
        b = a[..., :2] / (a[..., 2:] * unit)   # in squares
        on_board = (b[..., 0] >= 0) & (b[..., 1] >= 0) & (b[..., 0] < squares[0]) & (b[..., 1] < squares[1])
        white = ~on_board | ((np.floor(b[..., 0]) + np.floor(b[..., 1])) % 2 != 0)
        coverage[ys] = white.mean(axis=(2, 3))
    image = cv.GaussianBlur(coverage * 190 + 30, (0, 0), 0.7) + rng.normal(0, noise, (h, w))
    return np.clip(np.round(image), 0, 255).astype(np.uint8)


def frame_free_residuals(corrected, truth, fit_set):
    """Residual (px) after the best homography corrected -> truth, fitted on fit_set."""
    ok = fit_set & np.isfinite(corrected).all(1)
    G, _ = cv.findHomography(corrected[ok], truth[ok], 0)
    mapped = cv.perspectiveTransform(corrected.reshape(-1, 1, 2), G).reshape(-1, 2)
    return np.linalg.norm(mapped - truth, axis=1)


def summary(r):
    r = r[np.isfinite(r)]
    return "rms %7.4f max %7.4f px" % (np.sqrt(np.mean(r ** 2)), r.max())


def draw_field(model, w, h, down=4, cell=48):
    """Heat map of |D(u) - u| with arrows, the COD as a cross and a colour bar in px (1/4 scale)."""
    xs, ys = np.meshgrid((np.arange(w // down) + 0.5) * down - 0.5, (np.arange(h // down) + 0.5) * down - 0.5)
    ideal = np.stack([xs, ys], -1).reshape(-1, 2)
    disp = (model.distortPoints(ideal).reshape(-1, 2) - ideal).reshape(xs.shape + (2,))
    mag = np.linalg.norm(disp, axis=2)
    top = max(mag.max(), 1e-3)
    heat = cv.applyColorMap(np.uint8(np.round(255 * mag / top)), cv.COLORMAP_VIRIDIS)
    k = 0.9 * cell / top
    for y in range(cell // 2, heat.shape[0], cell):
        for x in range(cell // 2, heat.shape[1], cell):
            tip = (int(round(x + k * disp[y, x, 0])), int(round(y + k * disp[y, x, 1])))
            cv.arrowedLine(heat, (x, y), tip, (255, 255, 255), 1, cv.LINE_AA, 0, 0.25)
    c = model.getCenter()
    cv.drawMarker(heat, (int(round(c[0] / down)), int(round(c[1] / down))), (0, 0, 255), cv.MARKER_CROSS, 24, 2)
    bar = cv.applyColorMap(np.linspace(255, 0, heat.shape[0] - 100).astype(np.uint8)[:, None].repeat(24, 1),
                           cv.COLORMAP_VIRIDIS)
    legend = np.full((heat.shape[0], 170, 3), 255, np.uint8)
    legend[50:50 + bar.shape[0], 20:44] = bar
    for i in range(5):
        y = 50 + (bar.shape[0] - 1) * (4 - i) // 4
        cv.putText(legend, "%.2f px" % (top * i / 4), (50, y + 5),
                   cv.FONT_HERSHEY_SIMPLEX, 0.45, (0, 0, 0), 1, cv.LINE_AA)
    cv.putText(legend, "|D(u) - u|", (20, 30), cv.FONT_HERSHEY_SIMPLEX, 0.5, (0, 0, 0), 1, cv.LINE_AA)
    return np.hstack([heat, legend])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", "-o", default="demo_output", help="output directory")
    parser.add_argument("--width", type=int, default=2448, help="image width, px")
    parser.add_argument("--height", type=int, default=2048, help="image height, px")
    parser.add_argument("--square", type=float, default=100, help="chessboard square in the image, px")
    parser.add_argument("--unit", type=float, default=50, help="chessboard square on the target, target units")
    parser.add_argument("--noise", type=float, default=2, help="image noise sigma, grey levels")
    parser.add_argument("--seed", type=int, default=20180103, help="random seed of the noise")
    args = parser.parse_args()
    w, h = args.width, args.height
    os.makedirs(args.out, exist_ok=True)

    # The target: fully inside the image, small rotation and perspective.
    squares = (int(w / args.square - 2.4), int(h / args.square - 2.4))
    angle, g, s = 0.006, 1.5e-6, args.square / args.unit
    T = np.array([[1, 0, 0.5 * (w - 1) + 7.3], [0, 1, 0.5 * (h - 1) - 4.1], [0, 0, 1]])
    P = np.array([[1, 0, 0], [0, 1, 0], [g, -0.5 * g, 1]])
    RS = np.array([[s * np.cos(angle), -s * np.sin(angle), 0], [s * np.sin(angle), s * np.cos(angle), 0], [0, 0, 1]])
    C = np.array([[1, 0, -0.5 * squares[0] * args.unit], [0, 1, -0.5 * squares[1] * args.unit], [0, 0, 1]])
    H = T @ P @ RS @ C
    image = render_chessboard(w, h, H, squares, args.unit, args.noise, np.random.default_rng(args.seed))

    pattern = (squares[0] - 1, squares[1] - 1)
    found, corners = cv.findChessboardCornersSB(image, pattern, flags=cv.CALIB_CB_EXHAUSTIVE | cv.CALIB_CB_ACCURACY)
    if not found:
        raise SystemExit("chessboard not found")
    corners = corners.reshape(-1, 2).astype(np.float64)
    i, j = np.meshgrid(np.arange(1, pattern[0] + 1), np.arange(1, pattern[1] + 1))
    object_points = np.stack([i.ravel(), j.ravel(), np.zeros(i.size)], 1) * [args.unit, args.unit, 1]

    model = cv.microdistort.GenericDistortion_create()
    rms = model.fit([object_points.astype(np.float32)], [corners.astype(np.float32)], (w, h))
    print("detected %d corners; fit RMS %.4f px, cross-validation %.4f px" % (len(corners), rms,
                                                                              model.getCrossValidationError()))
    print("chosen: %d control radii, control lattice %s, polynomial field degree %d, smoothing %.3g, COD %s px"
          % (model.getNumControlRadii(), model.getControlLattice(), model.getPolynomialDegree(), model.getSmoothing(),
             model.getCenter()))
    print(model.getFitReport())

    model.save(os.path.join(args.out, "model.yml"))
    cv.imwrite(os.path.join(args.out, "distorted.png"), image)
    cv.imwrite(os.path.join(args.out, "corrected.png"), model.undistortImage(image))
    cv.imwrite(os.path.join(args.out, "distortion_field.png"), draw_field(model, w, h))

    # Frame-free error against the truth: nodes (detections, noise included) and a dense 16 px grid
    # (the correction itself; homography fitted inside the node hull).
    node_truth = cv.perspectiveTransform(np.ascontiguousarray(object_points[:, None, :2]), H).reshape(-1, 2)
    node_corr = model.undistortPoints(corners).reshape(-1, 2)
    xs, ys = np.meshgrid(np.arange(0, w, 16.0), np.arange(0, h, 16.0))
    dense = np.stack([xs.ravel(), ys.ravel()], 1)
    hull = cv.convexHull(corners.astype(np.float32))
    inside = np.array([cv.pointPolygonTest(hull, (float(x), float(y)), False) >= 0 for x, y in dense])
    dense_corr = model.undistortPoints(dense).reshape(-1, 2)
    dense_truth = true_undistort(dense, w, h)
    every = np.ones(len(corners), bool)
    print("error against the truth, frame-free:  uncorrected | corrected")
    print("  nodes:            %s | %s" % (summary(frame_free_residuals(corners, node_truth, every)),
                                           summary(frame_free_residuals(node_corr, node_truth, every))))
    print("  dense, in hull:   %s | %s" % (summary(frame_free_residuals(dense, dense_truth, inside)[inside]),
                                           summary(frame_free_residuals(dense_corr, dense_truth, inside)[inside])))
    print("wrote distorted.png, corrected.png, distortion_field.png, model.yml to", args.out)


if __name__ == "__main__":
    main()
