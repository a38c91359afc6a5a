#!/usr/bin/env bash
# Idempotent set-up on Debian 12 (or 13): Debian packages that are missing, the venv, the editable install.
set -euo pipefail
cd "$(dirname "$0")/.."

DEBIAN_PACKAGES="python3-dolfinx python3-petsc4py python3-slepc4py python3-gmsh python3-mpi4py python3-scipy
python3-matplotlib python3-venv python3-pip python3-sympy python3-h5py python3-pandas python3-sphinx
python3-myst-parser python3-pytest-xdist python3-distributed"

missing=""
for p in $DEBIAN_PACKAGES; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -n "$missing" ]; then
    echo "setup: installing Debian packages:$missing"
    SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends $missing
fi

if [ ! -x .venv/bin/python ]; then
    echo "setup: creating .venv on /usr/bin/python3 with the system site packages"
    /usr/bin/python3 -m venv --system-site-packages .venv
fi
stamp=.venv/.installed
if [ ! -f "$stamp" ] || [ pyproject.toml -nt "$stamp" ]; then
    echo "setup: installing the project (editable) and its test dependencies"
    .venv/bin/python -m pip install -q --disable-pip-version-check -e ".[test]"
    touch "$stamp"
fi
# An optimised BLAS and LAPACK (single-threaded; Debian's alternatives then serve it to every program in place of
# the reference BLAS): the 3D model's factorisations and eigen-solves take about 1.5 times less. Optional: without
# it everything runs, slower.
OPTIONAL_PACKAGES="libopenblas0-serial"
for p in $OPTIONAL_PACKAGES; do
    tried=.venv/.tried-$p  # one attempt: a machine without apt access does not retry at every run
    if [ ! -f "$tried" ] && ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
        echo "setup: installing the optional Debian package $p"
        SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo -n"
        { $SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "$p"; } \
            >/dev/null 2>&1 || echo "setup: $p could not be installed (no apt access): the reference BLAS stays"
        touch "$tried"
    fi
done

.venv/bin/python -c "import reproduction, dolfinx; print('setup: ok (dolfinx', dolfinx.__version__ + ')')"
