#!/usr/bin/env bash
# The main job, for now: trim and flight modes of the default preset along the glide
# and against line length (root-locus plots), a short open-loop glide, and a whole drop
# flown in one process (dynamics, sensors, EKF, guidance, master controller, winches).
# Everything lands in out/.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/_venv.sh"
mkdir -p out
airdrop-modes --preset gpdas --altitudes 0,2500,5000,7500,9000 --plot out/modes_gpdas_altitude.png
airdrop-modes --preset gpdas --altitudes 0 --line-to-span 0.6,1,1.5,2,2.5 \
    --plot out/modes_gpdas_lines.png > out/modes_gpdas_lines.txt
echo "line-length study: out/modes_gpdas_lines.txt"
airdrop-glide --preset gpdas --duration-s 120 --plot out/glide_gpdas.png
airdrop-sim --preset snowflake --scenario steady_wind --plot out/drop_snowflake.png
