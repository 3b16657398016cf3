"""Shared by the interoperability checks: our dump (ours.json, written by tests/interop.rs),
the sky position of a point given as offsets (l, m) from the phase centre, a sub-pixel
peak finder that matches the imager's (a 3 x 3 quadratic fit on the logarithm), and the
checks themselves, which fail on any diagnostic a client gives about our files."""

import atexit
import json
import math
import os
import re
import sys
import tempfile
import warnings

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


# What a client says that is not about our files -- about its own environment, or no
# diagnostic at all: (client, regular expression searched in the text, why). Every other
# diagnostic -- a Python warning, a line on the client's standard error, a WARN or SEVERE
# line of CASA's log -- fails the checks. Each entry says why it cannot be about our files.
ENVIRONMENT = [
    (
        "casa",
        r"Leap second table TAI_UTC seems out-of-date"
        r"|Until the table is updated \(see the CASA documentation"
        r"|times and coordinates derived from UTC could be wrong by 1s or more",
        "casacore (MeasTable::dUTC) compares the date of its leap-second table with the "
        "machine's clock; venv.sh keeps CASA's measures offline and never updates them "
        "(measures_auto_update = False), and our observation (2007) lies well inside the table",
    ),
    (
        "casa",
        r"^0%(\.{4}\d0)+\.{4}100%$",
        "not a diagnostic: the progress meter CASA's tasks print on standard error",
    ),
]


def casa_log_entry(line):
    """(priority, "origin: message") of a WARN or SEVERE line of CASA's log (tab-separated:
    time, priority, origin, message), else None."""
    parts = line.split("\t")
    if len(parts) < 4 or parts[1].strip() not in ("WARN", "SEVERE"):
        return None
    origin, message = parts[2].strip(), "\t".join(parts[3:]).strip()
    return parts[1].strip(), f"{origin}: {message}" if origin else message


class Checks:
    """Collects pass/fail lines and the client's diagnostics; exits non-zero at the end if
    a check failed or the client reported something about our files.

    From construction on, Python warnings are recorded (every occurrence, none filtered
    out) and the process's standard error (file descriptor 2, so also what C++ libraries
    print) goes to a scratch file, read when the checks end and then echoed to the real
    standard error. `context` names what the client is working on, for the report."""

    def __init__(self, name):
        self.name = name
        self.failed = 0
        self.passed = 0
        self.context = "start"
        self.diagnostics = []  # (context, source, text)
        self.explained = []  # (context, compiled pattern, why)
        self._casa_offset = 0
        self._casa_seen = set()  # CASA's log lines, which it also prints on stderr
        warnings.simplefilter("always")
        warnings.showwarning = self._warning
        sys.stderr.flush()
        self._stderr = tempfile.TemporaryFile()
        self._real_stderr = os.dup(2)
        os.dup2(self._stderr.fileno(), 2)
        self._released = False
        atexit.register(self._release_stderr)

    def check(self, ok, text):
        print(f"{self.name}: {'ok  ' if ok else 'FAIL'} {text}", flush=True)
        if ok:
            self.passed += 1
        else:
            self.failed += 1

    def _warning(self, message, category, filename, lineno, file=None, line=None):
        self.diagnostics.append((self.context, "warning", f"{category.__name__}: {message}"))

    def casa_log(self, path):
        """Record the WARN and SEVERE lines CASA's log (casalog.setlogfile(path)) gained
        since the last call."""
        if not os.path.exists(path):
            return
        with open(path, errors="replace") as f:
            f.seek(self._casa_offset)
            text = f.read()
            self._casa_offset = f.tell()
        for line in text.splitlines():
            entry = casa_log_entry(line)
            if entry is not None:
                self._casa_seen.add(entry)
                self.diagnostics.append((self.context, f"CASA {entry[0]}", entry[1]))

    def explain(self, context, pattern, why):
        """Accept, in `context` only, the diagnostics matching `pattern`: for a disagreement
        the caller has just measured and found to be `why` (never for an unmeasured one)."""
        self.explained.append((context, re.compile(pattern), why))

    def _release_stderr(self):
        """Give the process its standard error back; return what was written to it."""
        if self._released:
            return ""
        self._released = True
        sys.stderr.flush()
        os.dup2(self._real_stderr, 2)
        self._stderr.seek(0)
        text = self._stderr.read().decode(errors="replace")
        os.write(2, text.encode())
        return text

    def _judge_diagnostics(self):
        for line in self._release_stderr().splitlines():
            # CASA prints its WARN and SEVERE log lines here too: judged once, from the log,
            # where the task that gave them is known.
            if line.strip() and casa_log_entry(line) not in self._casa_seen:
                self.diagnostics.append(("stderr", "stderr", line.strip()))
        counts = {}
        for d in self.diagnostics:
            counts[d] = counts.get(d, 0) + 1
        for (context, source, text), n in counts.items():
            times = f" ({n} times)" if n > 1 else ""
            allowed = [why for client, rx, why in ENVIRONMENT if client == self.name and re.search(rx, text)]
            if allowed:
                print(f"{self.name}: env  {context}: {source}: {text}{times} -- {allowed[0]}", flush=True)
                continue
            why = [w for c, rx, w in self.explained if c == context and rx.search(text)]
            if why:
                print(f"{self.name}: expl {context}: {source}: {text}{times} -- {why[0]}", flush=True)
                continue
            self.check(False, f"{context}: the client reports about our file: {source}: {text}{times}")
        if not counts:
            self.check(True, "no warnings or errors from the client")

    def done(self):
        self._judge_diagnostics()
        print(f"{self.name}: {self.passed} passed, {self.failed} failed", flush=True)
        sys.exit(1 if self.failed else 0)
