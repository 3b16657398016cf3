#!/usr/bin/env bash
# Make (once) and print the Python virtual environment of the interoperability tests.
#
# The environment holds the reference clients of requirements.txt (CASA, pyuvdata, astropy;
# ~2 GB installed, a ~1.5 GB download) and lives outside the work tree, keyed by the hash of
# requirements.txt and the Python version, so a repeated test run reuses it and a changed
# requirements file makes a new one:
#     ${ARIS_INTEROP_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/aris-interop}/venv-<hash>
# It also writes the offline CASA configuration (docs/ARCHITECTURE.md, "Reference clients of the
# interoperability tests") there as casa_config.py.
# Prints the environment's folder on its last line; exits non-zero with the reason otherwise.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
python="${ARIS_INTEROP_PYTHON:-python3}"
command -v "$python" >/dev/null || { echo "interop: no $python on PATH" >&2; exit 3; }
key="$( (cat "$here/requirements.txt"; "$python" -c 'import sys; print(sys.version)') | sha256sum | cut -c1-16)"
cache="${ARIS_INTEROP_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/aris-interop}"
venv="$cache/venv-$key"
mkdir -p "$cache"
exec 9>"$cache/lock"
flock 9
if [ ! -f "$venv/.complete" ]; then
    # No .complete marker: a first or an interrupted install. Start afresh.
    rm -rf "$venv"
    echo "interop: creating $venv (one time; downloads ~1.5 GB)" >&2
    start=$(date +%s)
    "$python" -m venv "$venv"
    "$venv/bin/python" -m pip install --quiet --disable-pip-version-check \
        -r "$here/requirements.txt" >&2
    cat > "$venv/casa_config.py" <<'PY'
# Offline CASA (docs/ARCHITECTURE.md, "Reference clients"): the measures and data of casadata.
import casadata
measurespath = casadata.datapath
datapath = [casadata.datapath]
measures_auto_update = False
data_auto_update = False
nologfile = True
PY
    # From the environment folder: CASA leaves a log file in the current folder.
    (cd "$venv" && CASASITECONFIG="$venv/casa_config.py" bin/python -c "import pyuvdata, astropy, casatools" >&2)
    echo "interop: created in $(( $(date +%s) - start )) s" >&2
    touch "$venv/.complete"
fi
echo "$venv"
