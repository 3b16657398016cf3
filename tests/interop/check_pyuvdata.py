"""pyuvdata reads our UVFITS files: antenna positions, times, (u, v, w), visibilities and
flags match our dump (pyuvdata's convention: our (u, v, w) and the conjugate visibility; see
the exchange crate's overview), and it says nothing about our files but the one
disagreement measured here (see `explain_uvw`).

usage: check_pyuvdata.py EXPORT_DIR OURS_JSON"""

import sys
import warnings

import numpy as np

from common import Checks, load

c = Checks("pyuvdata")
from astropy.utils import iers  # noqa: E402
from pyuvdata import UVData  # noqa: E402

iers.conf.auto_download = False

export, ours = sys.argv[1], load(sys.argv[2])
ground = {a["name"]: np.array(a["itrf_m"]) for a in ours["antennas"] if not a["space"]}
RAD_TO_ARCSEC = 206264.806
#: pyuvdata's acceptability check of (u, v, w) against the antenna positions.
UVW_FROM_POSITIONS = r"The uvw_array does not match the expected values given the antenna positions"
#: Largest rotation of the (u, v, w) frame that `explain_uvw` takes for the apparent-place
#: corrections (annual aberration, up to 20.8 arcsec; light deflection, diurnal aberration).
MAX_ROTATION_ARCSEC = 30.0


def explain_uvw(stem, uv):
    """pyuvdata checks each record's (u, v, w) against those it derives from the antenna
    positions and the apparent place of the phase centre. Our files disagree with it for two
    reasons of their own: a baseline to an orbiting antenna has no (u, v, w) derivable from a
    fixed position (pyuvdata puts the antenna at the array centre); and our (u, v, w) are
    toward the catalogue direction in GCRS axes (recordings::geometry::uvw, no aberration),
    while pyuvdata phases to the apparent place, so that its ground (u, v, w) are ours in a
    frame turned by about 20 arcsec (docs/ARCHITECTURE.md, "Reference clients"). Measured here: on the ground baselines, pyuvdata's (u, v, w) are ours rotated by
    less than MAX_ROTATION_ARCSEC to within 1 m, and every record off by more than that after
    the rotation has an orbiting antenna. Only then is pyuvdata's warning accepted."""
    tel = uv.telescope
    temp = uv.copy(metadata_only=True)
    with warnings.catch_warnings():
        # Our recomputation, not pyuvdata reading our file.
        warnings.simplefilter("ignore")
        temp.set_uvws_from_antenna_positions()
    orbiting = [n for n, m in zip(tel.antenna_numbers, tel.mount_type or []) if m == "orbiting"]
    space = np.isin(uv.ant_1_array, orbiting) | np.isin(uv.ant_2_array, orbiting)
    theirs, diff = temp.uvw_array, uv.uvw_array - temp.uvw_array
    g = ~space
    # Small rotation w: ours - theirs = w x theirs, least squares over the ground records.
    x = theirs[g]
    zero = np.zeros(len(x))
    a = np.stack(
        [
            np.stack([zero, x[:, 2], -x[:, 1]], axis=1),
            np.stack([-x[:, 2], zero, x[:, 0]], axis=1),
            np.stack([x[:, 1], -x[:, 0], zero], axis=1),
        ],
        axis=1,
    ).reshape(-1, 3)
    w = np.linalg.lstsq(a, diff[g].reshape(-1), rcond=None)[0]
    rotated = theirs + np.cross(w, theirs)
    residual = np.abs(uv.uvw_array - rotated).max(axis=1)
    angle = float(np.linalg.norm(w)) * RAD_TO_ARCSEC
    ground_residual = float(residual[g].max()) if g.any() else 0.0
    off = residual > 1.0
    ok = (
        g.any()
        and angle < MAX_ROTATION_ARCSEC
        and ground_residual < 1.0
        and bool(np.all(space[off]))
    )
    c.check(
        ok,
        f"{stem}: pyuvdata's (u, v, w) from the antenna positions: on the {int(g.sum())} ground "
        f"records ours turned by {angle:.1f} arcsec (apparent place; limit "
        f"{MAX_ROTATION_ARCSEC:.0f}) to within {ground_residual:.2f} m; {int(off.sum())} records "
        f"off by more, all {int(space[off].sum())} to the orbiting antenna "
        f"({int(space.sum())} space records)",
    )
    if ok:
        c.explain(
            stem,
            UVW_FROM_POSITIONS,
            f"measured above: the orbiting antenna's baselines, and on the ground ones the "
            f"{angle:.1f}-arcsec apparent-place rotation our GCRS simulation leaves out",
        )


for stem, d in ours["datasets"].items():
    c.context = stem
    uv = UVData.from_file(f"{export}/{stem}.uvfits", file_type="uvfits")
    explain_uvw(stem, uv)
    tel = uv.telescope
    c.check(uv.Nblts == d["n"], f"{stem}: {uv.Nblts} records (ours {d['n']})")
    xyz0 = np.array(tel.location.itrs.cartesian.xyz.to("m").value)
    names = [name.strip() for name in tel.antenna_names]
    worst = 0.0
    for name, pos in ground.items():
        k = names.index(name)
        worst = max(worst, float(np.abs(xyz0 + tel.antenna_positions[k] - pos).max()))
    c.check(worst < 1e-3, f"{stem}: ground antenna positions within {worst:.1e} m")
    number_to_name = dict(zip(tel.antenna_numbers, names))
    dt = du = dv = 0.0
    flags_ok = True
    for s in d["samples"]:
        k = s["k"]
        a1 = number_to_name[uv.ant_1_array[k]]
        a2 = number_to_name[uv.ant_2_array[k]]
        if [a1, a2] != s["names"]:
            c.check(False, f"{stem}: record {k} is {a1}-{a2}, ours {s['names']}")
            continue
        dt = max(dt, abs(uv.time_array[k] - s["jd"]) * 86400.0)
        du = max(du, float(np.abs(uv.uvw_array[k] - np.array(s["uvw_m"])).max()))
        vis = uv.data_array[k, :, 0]
        mine = np.array([complex(re, im) for re, im in s["vis"]])
        dv = max(dv, float(np.abs(vis - np.conj(mine)).max()))
        flags_ok &= bool(uv.flag_array[k, 0, 0]) == s["flagged"]
    n = len(d["samples"])
    c.check(dt < 1e-3, f"{stem}: times of {n} sampled records within {dt * 1e6:.1f} us")
    uvw_max = max(abs(x) for s in d["samples"] for x in s["uvw_m"])
    # UVFITS random parameters are 32-bit floats: ~6e-8 of the largest |u, v, w|.
    c.check(du < 1e-7 * uvw_max, f"{stem}: (u, v, w) within {du:.2f} m (largest {uvw_max:.3e} m)")
    c.check(dv < 1e-6, f"{stem}: visibilities = conj(ours) within {dv:.1e} Jy")
    c.check(flags_ok, f"{stem}: flags agree")
    c.check(list(uv.polarization_array) == [-1], f"{stem}: polarisation RR")
c.done()
