"""astropy reads our FITS images: the WCS puts the restored image's peak where our imager
measured it, the dirty beam's peak on the phase centre, and the header carries the beam;
every exchange file (images, UVFITS, FITS-IDI) passes astropy's FITS verification, and
astropy says nothing about any of them.

usage: check_images.py EXPORT_DIR OURS_JSON"""

import math
import os
import sys

from common import Checks, load, lm_to_radec, refine_peak, separation

c = Checks("astropy")
from astropy import units as u  # noqa: E402
from astropy.io import fits  # noqa: E402
from astropy.utils import iers  # noqa: E402
from astropy.wcs import WCS  # noqa: E402

iers.conf.auto_download = False

export, ours = sys.argv[1], load(sys.argv[2])
ra0, dec0 = ours["phase_centre"]["ra_rad"], ours["phase_centre"]["dec_rad"]
im = ours["image"]
beam_minor = im["beam"]["minor_rad"]


def sky_of_peak(name):
    c.context = name
    with fits.open(f"{export}/{name}") as h:
        hdr, data = h[0].header, h[0].data
    wcs = WCS(hdr).celestial
    value, x, y = refine_peak(data[0, 0])
    sky = wcs.pixel_to_world(x, y)
    return hdr, value, sky.ra.to(u.rad).value, sky.dec.to(u.rad).value


hdr, value, ra, dec = sky_of_peak("clean.fits")
ra_true, dec_true = lm_to_radec(im["l_rad"], im["m_rad"], ra0, dec0)
sep = separation(ra, dec, ra_true, dec_true)
c.check(hdr["CTYPE1"] == "RA---SIN" and hdr["CTYPE2"] == "DEC--SIN", "RA---SIN / DEC--SIN axes")
c.check(hdr["CDELT1"] < 0 and hdr["CDELT2"] > 0, f"CDELT1 {hdr['CDELT1']:.3e} < 0 (east left)")
c.check(
    abs(value - im["peak_jy_per_beam"]) < 1e-4 * abs(im["peak_jy_per_beam"]),
    f"restored peak {value:.5f} Jy/beam (ours {im['peak_jy_per_beam']:.5f})",
)
c.check(
    sep < 0.1 * beam_minor,
    f"restored peak at RA {math.degrees(ra):.9f} Dec {math.degrees(dec):.9f} deg: "
    f"{sep * 206264.806e6:.2f} uas from our peak (limit {0.1 * beam_minor * 206264.806e6:.1f})",
)
for key, mine in [("BMAJ", "major_rad"), ("BMIN", "minor_rad"), ("BPA", "position_angle_rad")]:
    c.check(
        abs(hdr[key] - math.degrees(im["beam"][mine])) < 1e-9,
        f"{key} {hdr[key]:.6e} deg",
    )
hdr, value, ra, dec = sky_of_peak("beam.fits")
sep = separation(ra, dec, ra0, dec0)
c.check(abs(value - 1.0) < 1e-3, f"dirty beam peak {value:.4f}")
c.check(
    sep < 0.01 * beam_minor,
    f"dirty beam peak {sep * 206264.806e6:.3f} uas from the phase centre",
)
for name in ["dirty.fits", "residual.fits"]:
    c.context = name
    with fits.open(f"{export}/{name}") as h:
        w = WCS(h[0].header).celestial
        centre = w.pixel_to_world(ours["pixels"] // 2 - 1, ours["pixels"] // 2)
        # Our pixel (n/2, n/2) is FITS (n/2, n/2 + 1), 1-based: astropy's 0-based (n/2 - 1, n/2).
        s = separation(centre.ra.to(u.rad).value, centre.dec.to(u.rad).value, ra0, dec0)
        c.check(s < 1e-12, f"{name}: reference pixel on the phase centre ({s:.1e} rad)")
for name in sorted(os.listdir(export)):
    # The FITS Standard's rules (astropy reports each breach as a warning), every HDU read.
    c.context = name
    with fits.open(f"{export}/{name}") as h:
        h.verify("warn")
        for hdu in h:
            _ = hdu.header, hdu.data
c.done()
