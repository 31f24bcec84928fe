#!/usr/bin/env bash
# Produce the demo plots under out/.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/_venv.sh"
mkdir -p out
airdrop-modes --preset gpdas --altitudes 0,2500,5000,7500,9000 --plot out/modes_gpdas.png
airdrop-glide --preset gpdas --duration-s 120 --plot out/glide_gpdas.png
