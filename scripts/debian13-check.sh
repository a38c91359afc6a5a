#!/usr/bin/env bash
# Check that `make setup` and `make test` pass on Debian 13 (trixie, python3-dolfinx 0.9) in a chroot built
# with debootstrap from Debian's packages.  Run as root on any Debian machine:
#     bash scripts/debian13-check.sh [--tree] [CHROOT_DIR] [PYTEST_ARGS...]
# The chroot is kept (default /var/tmp/debian13-chroot) so that a second run skips the bootstrap.
# By default the committed HEAD is cloned into it; --tree copies the working tree instead (uncommitted changes
# included; .git, .venv, figures/out and caches left out) and keeps the chroot's .venv from the previous run.
# DEBIAN13_TARGETS="test figures docs" runs those make targets in turn, each even if one before failed, and prints
# a line per target with its status and wall time (default: test).
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
tree=0
if [ "${1:-}" = "--tree" ]; then tree=1; shift; fi
root=${1:-/var/tmp/debian13-chroot}; shift || true
command -v debootstrap >/dev/null || { apt-get update -qq && apt-get install -y -qq debootstrap; }
if [ ! -x "$root/usr/bin/python3" ]; then
    debootstrap --variant=minbase --include=python3,python3-venv,make,git,ca-certificates trixie "$root" \
        http://deb.debian.org/debian
fi
# The host's extra CA certificates (a TLS-intercepting proxy, if the network has one) and resolver.
cp -f /usr/local/share/ca-certificates/*.crt "$root/usr/local/share/ca-certificates/" 2>/dev/null || true
cp -f /etc/resolv.conf "$root/etc/resolv.conf"
chroot "$root" update-ca-certificates >/dev/null
for d in proc sys dev; do mountpoint -q "$root/$d" || mount --bind "/$d" "$root/$d"; done
trap 'for d in dev sys proc; do umount -l "$root/$d" 2>/dev/null || true; done' EXIT
work="$root/work/reproduction"
if [ "$tree" = 1 ]; then
    mkdir -p "$work"
    find "$work" -mindepth 1 -maxdepth 1 ! -name .venv -exec rm -rf {} +
    tar -C "$repo" --exclude=./.git --exclude=./.venv --exclude=./figures/out --exclude=./docs/_build \
        --exclude=__pycache__ --exclude=.pytest_cache --exclude=.hypothesis -cf - . | tar -C "$work" -xf -
else
    rm -rf "$work" && mkdir -p "$root/work"
    git clone -q "$repo" "$work"
fi
# Each target in turn, the next one run even if one fails; a line per target with its status and wall time.
cat > "$root/work/run-targets.sh" <<'SCRIPT'
cd /work/reproduction && cat /etc/debian_version
status=0
for target in $TARGETS; do
    start=$(date +%s)
    if make "$target" PYTEST_ARGS="$PYTEST_ARGS"; then result=ok; else result=FAILED; status=1; fi
    echo "debian13-check: make $target: $result in $(( $(date +%s) - start )) s"
done
exit $status
SCRIPT
# SIGINT at its default inside (a background job's ignored SIGINT would fail the suite's interrupt tests; a shell
# cannot reset a signal ignored at its start, so the reset is Python's)
python3 -c 'import os, signal, sys; signal.signal(signal.SIGINT, signal.SIG_DFL); os.execvp(sys.argv[1], sys.argv[1:])' \
    chroot "$root" /usr/bin/env -i HOME=/root PATH=/usr/sbin:/usr/bin:/sbin:/bin CI=true \
    PIP_CERT=/etc/ssl/certs/ca-certificates.crt TARGETS="${DEBIAN13_TARGETS:-test}" PYTEST_ARGS="$*" \
    bash /work/run-targets.sh
