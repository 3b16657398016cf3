"""Shared by the interoperability checks: our dump (ours.json, written by tests/interop.rs),
the sky position of a point given as offsets (l, m) from the phase centre, and a sub-pixel
peak finder that matches the imager's (a 3 x 3 quadratic fit on the logarithm)."""

import json
import math
import sys

import numpy as np

C = 299_792_458.0


def load(path):
    with open(path) as f:
        return json.load(f)


def lm_to_radec(l, m, ra0, dec0):
    """Inverse SIN (orthographic) projection: direction cosines (l east, m north) about
    (ra0, dec0) to (ra, dec), radians."""
    n = math.sqrt(max(0.0, 1.0 - l * l - m * m))
    dec = math.asin(m * math.cos(dec0) + n * math.sin(dec0))
    ra = ra0 + math.atan2(l, n * math.cos(dec0) - m * math.sin(dec0))
    return ra, dec


def separation(ra1, dec1, ra2, dec2):
    """Angle between two directions, radians (haversine)."""
    s = math.sin((dec2 - dec1) / 2) ** 2 + math.cos(dec1) * math.cos(dec2) * math.sin(
        (ra2 - ra1) / 2
    ) ** 2
    return 2 * math.asin(math.sqrt(s))


def refine_peak(img):
    """(value, x, y) of the brightest pixel of a 2-D array img[y, x], refined to sub-pixel
    position by a least-squares quadratic surface through the logarithms of its 3 x 3
    neighbourhood (the measurement our imager makes, here solved with numpy's lstsq)."""
    y0, x0 = np.unravel_index(np.nanargmax(img), img.shape)
    v = float(img[y0, x0])
    if not (0 < x0 < img.shape[1] - 1 and 0 < y0 < img.shape[0] - 1):
        return v, float(x0), float(y0)
    z = np.array(img[y0 - 1 : y0 + 2, x0 - 1 : x0 + 2], dtype=float)
    use_log = bool(np.all(z > 0))
    if use_log:
        z = np.log(z)
    yy, xx = np.mgrid[-1:2, -1:2]
    x, y = xx.ravel().astype(float), yy.ravel().astype(float)
    a = np.stack([np.ones(9), x, y, x * x, x * y, y * y], axis=1)
    c0, c1, c2, c3, c4, c5 = np.linalg.lstsq(a, z.ravel(), rcond=None)[0]
    det = 4 * c3 * c5 - c4 * c4
    if c3 >= 0 or det <= 0:
        return v, float(x0), float(y0)
    dx = (-2 * c1 * c5 + c4 * c2) / det
    dy = (-2 * c3 * c2 + c4 * c1) / det
    if abs(dx) > 1 or abs(dy) > 1:
        return v, float(x0), float(y0)
    f = c0 + c1 * dx + c2 * dy + c3 * dx * dx + c4 * dx * dy + c5 * dy * dy
    return (math.exp(f) if use_log else f), x0 + dx, y0 + dy


class Checks:
    """Collects pass/fail lines; exits non-zero at the end if any failed."""

    def __init__(self, name):
        self.name = name
        self.failed = 0
        self.passed = 0

    def check(self, ok, text):
        print(f"{self.name}: {'ok  ' if ok else 'FAIL'} {text}", flush=True)
        if ok:
            self.passed += 1
        else:
            self.failed += 1

    def done(self):
        print(f"{self.name}: {self.passed} passed, {self.failed} failed", flush=True)
        sys.exit(1 if self.failed else 0)
