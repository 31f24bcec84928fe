"""Write the installed default params files: airdrop_gnc/config/<node>.yaml.

They are what airdrop-graph would write for the default drop (gpdas, steady_wind,
seed 0, lockstep), so `ros2 run airdrop_gnc <node> --ros-args --params-file
share/airdrop_gnc/config/<node>.yaml` starts each node as the graph does.  A test checks
the files are up to date; run this after changing a default:

    python tools/make_configs.py
"""

from pathlib import Path

from airdrop_gnc.graph.config import default_parameters, write_params_files

if __name__ == '__main__':
    out = Path(__file__).resolve().parent.parent / 'airdrop_gnc' / 'config'
    for name, path in write_params_files(default_parameters(), out).items():
        print(path)
