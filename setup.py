from glob import glob

from setuptools import find_packages, setup

package_name = 'airdrop_gnc'

# One list, read by test/package/test_colcon_layout.py (parsed with ast).
CONSOLE_SCRIPTS = [
    'airdrop-modes = airdrop_sim.cli.modes:main',
    'airdrop-bench = airdrop_sim.cli.bench:main',
    'airdrop-glide = airdrop_sim.cli.glide:main',
    'airdrop-sim = airdrop_sim.cli.sim:main',
    'airdrop-batch = airdrop_sim.cli.batch:main',
    'airdrop-forecast-floor = airdrop_sim.cli.forecast_floor:main',
    'airdrop-graph = airdrop_gnc.cli.graph:main',
    'airdrop-analyze = airdrop_gnc.traces.cli:main',
    'airdrop-replay = airdrop_gnc.cli.replay:main',
    'dynamics = airdrop_gnc.nodes.dynamics_node:main',
    'navigation = airdrop_gnc.nodes.navigation_node:main',
    'guidance = airdrop_gnc.nodes.guidance_node:main',
    'master_controller = airdrop_gnc.nodes.master_controller_node:main',
    'actuator = airdrop_gnc.nodes.actuator_node:main',
    'winch = airdrop_gnc.nodes.winch_node:main',
    'ground_station = airdrop_gnc.nodes.ground_station_node:main',
    'recorder = airdrop_gnc.nodes.recorder_node:main',
    'player = airdrop_gnc.nodes.player_node:main',
]

# YAML folders: (source folder, share/<pkg> subfolder).
YAML_DIRS = [
    ('airdrop_sim/presets', 'presets'),
    ('airdrop_sim/scenarios', 'scenarios'),
    ('airdrop_gnc/config', 'config'),
]

data_files = [
    ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
    ('share/' + package_name, ['package.xml']),
]
for src, dest in YAML_DIRS:
    files = sorted(glob(src + '/*.yaml'))
    if files:
        data_files.append(('share/' + package_name + '/' + dest, files))

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'test.*']),
    package_data={
        'airdrop_sim': ['presets/*.yaml', 'scenarios/*.yaml'],
        'airdrop_gnc': ['config/*.yaml'],
    },
    data_files=data_files,
    # Runtime deps are in requirements.txt / package.xml: on a real Jazzy
    # install rclpy etc. are system packages, not pip distributions.
    install_requires=['setuptools'],
    extras_require={'test': ['pytest']},
    zip_safe=True,
    python_requires='>=3.10',
    maintainer='airdrop_gnc developers',
    maintainer_email='airdrop-gnc@example.org',
    description='9-DoF parafoil-payload simulation and GNC for precision '
                'airdrop, over ROS 2.',
    license='Apache-2.0',
    entry_points={'console_scripts': CONSOLE_SCRIPTS},
)
