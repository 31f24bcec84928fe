#!/usr/bin/env bash
# Run the test suite in the project venv; arguments go to pytest.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/_venv.sh"
# Two workers (AIRDROP_TEST_WORKERS; 0: none), grouped as test/conftest.py says.
WORKERS="${AIRDROP_TEST_WORKERS:-2}"
if [ "$WORKERS" = "0" ]; then
    exec python -m pytest "$@"
fi
exec python -m pytest -n "$WORKERS" --dist loadgroup "$@"
