"""pyuvdata reads our UVFITS files: antenna positions, times, (u, v, w), visibilities and
flags match our dump (pyuvdata's convention: our (u, v, w) and the conjugate visibility; see
the exchange crate's overview).

usage: check_pyuvdata.py EXPORT_DIR OURS_JSON"""

import sys
import warnings

import numpy as np
from astropy.utils import iers
from pyuvdata import UVData

from common import Checks, load

iers.conf.auto_download = False

export, ours = sys.argv[1], load(sys.argv[2])
c = Checks("pyuvdata")
ground = {a["name"]: np.array(a["itrf_m"]) for a in ours["antennas"] if not a["space"]}

for stem, d in ours["datasets"].items():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        uv = UVData.from_file(f"{export}/{stem}.uvfits", file_type="uvfits")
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
