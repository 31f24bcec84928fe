# Shared by tools/test.sh and tools/demo.sh: cd to the repo root, make sure
# .venv exists and is up to date, and put it first on PATH.
# Sourced, not executed; the caller has `set -euo pipefail`.

cd "$(dirname "${BASH_SOURCE[0]}")/.."
REPO_ROOT="$(pwd)"
VENV="$REPO_ROOT/.venv"

if [ ! -x "$VENV/bin/python" ]; then
    if ! command -v python3 >/dev/null 2>&1; then
        echo "error: python3 not found (need Python >= 3.10)" >&2
        exit 1
    fi
    if ! python3 -c 'import sys; sys.exit(sys.version_info < (3, 10))'; then
        echo "error: need Python >= 3.10, found $(python3 --version 2>&1)" >&2
        exit 1
    fi
    echo "creating $VENV" >&2
    if ! python3 -m venv "$VENV"; then
        rm -rf "$VENV"
        echo "error: 'python3 -m venv' failed; on Debian install the package" \
             "python3-venv (apt-get install python3-venv)" >&2
        exit 1
    fi
fi

# Reinstall when requirements.txt, constraints.txt (the pinned numerics build) or
# setup.py changed since the last install.
STAMP="$VENV/.airdrop_requirements.sha256"
WANT="$(cat requirements.txt constraints.txt setup.py | sha256sum | cut -d' ' -f1)"
if [ "$(cat "$STAMP" 2>/dev/null || true)" != "$WANT" ]; then
    echo "installing requirements into $VENV" >&2
    "$VENV/bin/python" -m pip install -q -r requirements.txt -c constraints.txt
    # Editable install: console scripts on PATH, package data from the tree.
    "$VENV/bin/python" -m pip install -q -e . --no-deps
    echo "$WANT" > "$STAMP"
fi

export VIRTUAL_ENV="$VENV"
export PATH="$VENV/bin:$PATH"

# Project defaults that keep DDS traffic on this machine and away from other
# runs: localhost-only discovery and a random domain unless the caller set one.
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-$(( (RANDOM % 100) + 1 ))}"
