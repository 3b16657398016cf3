"""CASA loads our files and images them like our imager: importfitsidi and importuvfits make
Measurement Sets with our times, antennas and flags, the files' (u, v, w) (antenna 1 minus
antenna 2: minus ours) and our visibilities (importfitsidi conjugates the FITS-IDI ones,
importuvfits copies the UVFITS ones); tclean on the phase-referenced target gives a
peak within 5 % of our imager's flux and a tenth of the beam of its position. CASA says
nothing about our files: no WARN or SEVERE line in its log (casa.log in WORK_DIR), nothing
on its standard error.

usage: check_casa.py EXPORT_DIR OURS_JSON WORK_DIR   (CASASITECONFIG set by the caller)"""

import math
import os
import shutil
import sys
import time

import numpy as np

from common import Checks, load, lm_to_radec, refine_peak, separation

export, ours, work = sys.argv[1], load(sys.argv[2]), sys.argv[3]
os.makedirs(work, exist_ok=True)
os.chdir(work)  # CASA writes its scratch files into the current folder
c = Checks("casa")
t0 = time.time()
from casatasks import casalog, exportfits, importfitsidi, importuvfits, tclean  # noqa: E402
from casatools import table  # noqa: E402

from astropy import units as u  # noqa: E402
from astropy.io import fits  # noqa: E402
from astropy.utils import iers  # noqa: E402
from astropy.wcs import WCS  # noqa: E402

iers.conf.auto_download = False
# The offline configuration has no log file (venv.sh): CASA's messages go here instead.
CASA_LOG = os.path.join(work, "casa.log")
if os.path.exists(CASA_LOG):
    os.remove(CASA_LOG)
casalog.setlogfile(CASA_LOG)
print(f"casa: imported casatools/casatasks in {time.time() - t0:.1f} s", flush=True)
c.casa_log(CASA_LOG)
ra0, dec0 = ours["phase_centre"]["ra_rad"], ours["phase_centre"]["dec_rad"]
im = ours["image"]
n = ours["pixels"]
RAD_TO_UAS = 206264.806e6


def ms_columns(ms):
    tb = table()
    tb.open(ms)
    cols = {k: tb.getcol(k) for k in ["DATA", "UVW", "TIME", "ANTENNA1", "ANTENNA2", "FLAG"]}
    tb.close()
    tb.open(ms + "/ANTENNA")
    # importuvfits names antennas by number and keeps the codes as STATION.
    cols["names"] = list(tb.getcol("STATION"))
    cols["mount"] = list(tb.getcol("MOUNT"))
    tb.close()
    return cols


def compare_ms(label, ms, d):
    col = ms_columns(ms)
    names = col["names"]
    c.check(col["TIME"].size == d["n"], f"{label}: {col['TIME'].size} rows (ours {d['n']})")
    space = [a["name"] for a in ours["antennas"] if a["space"]]
    for s in space:
        if s in names:
            c.check(
                col["mount"][names.index(s)].upper().startswith("ORBIT"),
                f"{label}: {s} mount {col['mount'][names.index(s)]}",
            )
    # Rows by (time to 0.1 s, antenna names).
    index = {}
    for r in range(col["TIME"].size):
        key = (
            round(col["TIME"][r] * 10),
            names[col["ANTENNA1"][r]],
            names[col["ANTENNA2"][r]],
        )
        index[key] = r
    missing, du, dv, flags_ok = 0, 0.0, 0.0, True
    for s in d["samples"]:
        mjd_s = (s["jd"] - 2400000.5) * 86400.0
        r = index.get((round(mjd_s * 10), s["names"][0], s["names"][1]))
        if r is None:
            missing += 1
            continue
        du = max(du, float(np.abs(col["UVW"][:, r] + np.array(s["uvw_m"])).max()))
        vis = col["DATA"][0, :, r]
        mine = np.array([complex(re, im) for re, im in s["vis"]])
        dv = max(dv, float(np.abs(vis - mine).max()))
        flags_ok &= bool(col["FLAG"][0, 0, r]) == s["flagged"]
    k = len(d["samples"])
    c.check(missing == 0 and k > 0, f"{label}: {k - missing} of {k} sampled records found by time and antennas")
    uvw_max = max(abs(x) for s in d["samples"] for x in s["uvw_m"])
    # UVFITS holds (u, v, w) as 32-bit floats: ~6e-8 of the largest.
    c.check(du < max(1e-3, 1e-7 * uvw_max), f"{label}: UVW = -(ours) within {du:.2e} m")
    c.check(dv < 1e-6, f"{label}: DATA = our visibility within {dv:.1e} Jy")
    c.check(flags_ok, f"{label}: flags agree")


def explain_diameters(ms):
    """tclean warns that "The MS has multiple antenna diameters ..PB could be wrong": CASA
    has one primary-beam model per array and ours mixes the VLBA's dishes with the orbiting
    antenna's. Accepted when measured: the Measurement Set holds our antennas' diameters
    (so the file says what we simulated), and more than one of them; the image is not
    primary-beam corrected (pbcor off, pblimit < 0), so the beam model does not enter it."""
    tb = table()
    tb.open(ms + "/ANTENNA")
    names, diameters = list(tb.getcol("STATION")), list(tb.getcol("DISH_DIAMETER"))
    tb.close()
    mine = {a["name"]: a["diameter_m"] for a in ours["antennas"]}
    ok = len(set(diameters)) > 1 and all(abs(mine[n] - d) < 1e-3 for n, d in zip(names, diameters))
    c.check(ok, f"{ms}: dish diameters {sorted(set(diameters))} m, ours antenna by antenna")
    if ok:
        c.explain(
            c.context,
            r"The MS has multiple antenna diameters \.\.PB could be wrong",
            "measured above: our array mixes dish sizes, and the images are not primary-beam corrected",
        )


def image(label, ms):
    name = f"{work}/{label}"
    for f in os.listdir(work):
        if f.startswith(label + "."):
            shutil.rmtree(f"{work}/{f}", ignore_errors=True)
    half = ours["clean_box"] // 2
    lo, hi = n // 2 - half, n // 2 + half - 1
    t = time.time()
    c.context = f"{label}: tclean"
    tclean(
        vis=ms,
        imagename=name,
        imsize=n,
        cell=f"{math.degrees(ours['pixel_size_rad']) * 3600:.9f}arcsec",
        stokes="pseudoI",
        specmode="mfs",
        gridder="standard",
        deconvolver="hogbom",
        weighting="uniform" if ours["uniform"] else "natural",
        niter=1000,
        gain=ours["loop_gain"],
        threshold=f"{3 * im['residual_rms_jy']:.6f}Jy",
        mask=f"box[[{lo}pix,{lo}pix],[{hi}pix,{hi}pix]]",
        # Deep minor cycles: the default (cyclefactor 1 with VLBI sidelobes) runs ~15 major
        # cycles of ~2 s each for the same result; no primary-beam cut-off.
        cyclefactor=0.1,
        pblimit=-1e-6,
    )
    elapsed = time.time() - t
    explain_diameters(ms)
    c.casa_log(CASA_LOG)
    c.context = f"{label}: exportfits"
    exportfits(imagename=name + ".image", fitsimage=name + ".fits", overwrite=True)
    c.casa_log(CASA_LOG)
    c.context = f"{label}: the exported image"
    with fits.open(name + ".fits") as h:
        hdr, data = h[0].header, h[0].data
    value, x, y = refine_peak(data[0, 0] if data.ndim == 4 else data)
    # CASA's image, not ours: without astropy's header fixes (it would report the ones it
    # makes to CASA's DATE-OBS and OBSGEO keywords); the celestial axes need none.
    sky = WCS(hdr, fix=False).celestial.pixel_to_world(x, y)
    ra, dec = sky.ra.to(u.rad).value, sky.dec.to(u.rad).value
    ra_ours, dec_ours = lm_to_radec(im["l_rad"], im["m_rad"], ra0, dec0)
    sep = separation(ra, dec, ra_ours, dec_ours)
    ratio = value / im["peak_jy_per_beam"]
    print(
        f"casa: {label}: tclean {elapsed:.1f} s; peak {value:.4f} Jy/beam (ours "
        f"{im['peak_jy_per_beam']:.4f}, ratio {ratio:.4f}); "
        f"beam {hdr['BMAJ'] * 3.6e9:.1f} x {hdr['BMIN'] * 3.6e9:.1f} uas at {hdr['BPA']:.1f} deg "
        f"(ours {im['beam']['major_rad'] * RAD_TO_UAS:.1f} x {im['beam']['minor_rad'] * RAD_TO_UAS:.1f} "
        f"at {math.degrees(im['beam']['position_angle_rad']):.1f})",
        flush=True,
    )
    l_casa = (ra - ra0) * math.cos(dec0) * RAD_TO_UAS
    m_casa = (dec - dec0) * RAD_TO_UAS
    print(
        f"casa: {label}: peak at ({l_casa:+.2f}, {m_casa:+.2f}) uas east, north of the phase "
        f"centre (ours ({im['l_rad'] * RAD_TO_UAS:+.2f}, {im['m_rad'] * RAD_TO_UAS:+.2f}))",
        flush=True,
    )
    c.check(abs(ratio - 1) < 0.05, f"{label}: peak flux within 5 % of ours ({(ratio - 1) * 100:+.2f} %)")
    limit = 0.1 * im["beam"]["minor_rad"]
    c.check(
        sep < limit,
        f"{label}: peak {sep * RAD_TO_UAS:.2f} uas from ours (limit a tenth of the beam's minor "
        f"axis, {limit * RAD_TO_UAS:.1f} uas)",
    )


d = ours["datasets"]
for stem in d:
    fitsidi = f"{work}/{stem}.idi.ms"
    uvfits = f"{work}/{stem}.uv.ms"
    for ms in (fitsidi, uvfits):
        shutil.rmtree(ms, ignore_errors=True)
    t = time.time()
    c.context = f"{stem}.idifits: importfitsidi"
    importfitsidi(fitsidifile=[f"{export}/{stem}.idifits"], vis=fitsidi)
    c.casa_log(CASA_LOG)
    t_idi = time.time() - t
    t = time.time()
    c.context = f"{stem}.uvfits: importuvfits"
    importuvfits(fitsfile=f"{export}/{stem}.uvfits", vis=uvfits, antnamescheme="new")
    c.casa_log(CASA_LOG)
    print(f"casa: {stem}: importfitsidi {t_idi:.1f} s, importuvfits {time.time() - t:.1f} s", flush=True)
    c.context = f"{stem}: reading the Measurement Sets"
    compare_ms(f"{stem}.idifits", fitsidi, d[stem])
    compare_ms(f"{stem}.uvfits", uvfits, d[stem])
    c.casa_log(CASA_LOG)
    if stem == "target_phase_referenced":
        image("fitsidi", fitsidi)
        image("uvfits", uvfits)
c.casa_log(CASA_LOG)
c.done()
