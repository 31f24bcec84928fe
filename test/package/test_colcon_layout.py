"""Packaging checks: the ROS package metadata agrees with itself, and a real
`colcon build` installs the console scripts where `ros2 run` looks for them."""
import ast
import configparser
import json
import os
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
PKG = 'airdrop_gnc'
# (source folder, share/<pkg> subfolder), as in setup.py.
YAML_DIRS = [
    ('airdrop_sim/presets', 'presets'),
    ('airdrop_sim/scenarios', 'scenarios'),
    ('airdrop_gnc/config', 'config'),
]


def _setup_py():
    return ast.parse((REPO / 'setup.py').read_text(), 'setup.py')


def _literal_assign(tree, name):
    for node in ast.walk(tree):
        if isinstance(node, ast.Assign) and any(
                isinstance(t, ast.Name) and t.id == name for t in node.targets):
            return ast.literal_eval(node.value)
    raise AssertionError(f'setup.py has no literal assignment to {name}')


def console_scripts():
    """[(name, module)] from setup.py's CONSOLE_SCRIPTS, without running it."""
    out = []
    for entry in _literal_assign(_setup_py(), 'CONSOLE_SCRIPTS'):
        name, _, target = entry.partition('=')
        out.append((name.strip(), target.split(':')[0].strip()))
    return out


def setup_name():
    tree = _setup_py()
    for node in ast.walk(tree):
        if (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
                and node.func.id == 'setup'):
            for kw in node.keywords:
                if kw.arg == 'name':
                    if isinstance(kw.value, ast.Name):
                        return _literal_assign(tree, kw.value.id)
                    return ast.literal_eval(kw.value)
    raise AssertionError('setup.py: no setup(name=...) found')


# ---- quick checks, no colcon ----

def test_names_agree():
    xml_name = ET.parse(REPO / 'package.xml').getroot().findtext('name')
    assert xml_name == PKG, f'package.xml <name> is {xml_name!r}'
    assert setup_name() == PKG, f'setup.py name is {setup_name()!r}'
    markers = sorted(p.name for p in (REPO / 'resource').iterdir())
    assert markers == [PKG], f'resource/ should hold only the marker {PKG}, has {markers}'


def test_package_xml_is_ament_python_format_3():
    root = ET.parse(REPO / 'package.xml').getroot()
    assert root.get('format') == '3', 'package.xml is not format 3'
    assert root.findtext('export/build_type') == 'ament_python', \
        'package.xml <export><build_type> is not ament_python'


def test_setup_cfg_script_dirs():
    cfg = configparser.RawConfigParser()
    cfg.read(REPO / 'setup.cfg')
    want = f'$base/lib/{PKG}'
    for section, key in [('develop', 'script_dir'), ('install', 'install_scripts')]:
        got = cfg.get(section, key, fallback=None)
        assert got == want, f'setup.cfg [{section}] {key} is {got!r}, want {want!r}'


def test_console_script_names_unique():
    names = [n for n, _ in console_scripts()]
    assert names, 'setup.py CONSOLE_SCRIPTS is empty'
    assert len(set(names)) == len(names), f'duplicate console scripts: {names}'


# ---- one real colcon build for the rest of the module ----

@pytest.fixture(scope='module')
def colcon_install(tmp_path_factory):
    """Build the repo with colcon (no --symlink-install); return the package prefix."""
    base = tmp_path_factory.mktemp('colcon')
    colcon = Path(sys.executable).parent / 'colcon'
    assert colcon.exists(), f'colcon not found at {colcon}; install requirements.txt'
    env = dict(os.environ)
    env['COLCON_HOME'] = str(base / 'colcon_home')  # ignore a user's defaults.yaml
    cmd = [str(colcon), '--log-base', str(base / 'log'), 'build',
           '--base-paths', str(REPO),
           '--build-base', str(base / 'build'),
           '--install-base', str(base / 'install')]
    res = subprocess.run(cmd, cwd=base, env=env, capture_output=True,
                         text=True, timeout=600)
    out = res.stdout + res.stderr
    assert res.returncode == 0, f'colcon build failed ({res.returncode}):\n{out[-4000:]}'
    layout_file = base / 'install' / '.colcon_install_layout'
    layout = layout_file.read_text().strip() if layout_file.exists() else 'isolated'
    prefix = base / 'install' / PKG if layout == 'isolated' else base / 'install'
    assert (prefix / 'share' / PKG / 'package.xml').exists(), \
        f'share/{PKG}/package.xml not installed under {prefix}\n{out[-4000:]}'
    site = sorted(prefix.glob('lib/python3*/site-packages'))
    assert len(site) == 1, f'expected one lib/python3*/site-packages under {prefix}, got {site}'
    return {'prefix': prefix, 'site': site[0], 'base': base}


def _run_env(inst):
    env = dict(os.environ)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env.setdefault('ROS_DOMAIN_ID', str(os.getpid() % 100 + 1))
    env['AMENT_PREFIX_PATH'] = os.pathsep.join(
        p for p in [str(inst['prefix']), env.get('AMENT_PREFIX_PATH')] if p)
    env['PYTHONPATH'] = os.pathsep.join(
        p for p in [str(inst['site']), env.get('PYTHONPATH')] if p)
    # Behave like a fresh shell: let the ROS wheels' .pth re-exec happen.
    env.pop('_ROS_WHEELS_BOOTSTRAP_COMPLETE', None)
    return env


def _find_executable(prefix, name):
    """The lookup of ros2run's get_executable_path."""
    hits = []
    for dirpath, dirnames, filenames in os.walk(os.path.join(prefix, 'lib', PKG)):
        dirnames[:] = [d for d in dirnames if not d.startswith('.')]
        hits += [os.path.join(dirpath, f) for f in filenames
                 if f == name and os.access(os.path.join(dirpath, f), os.X_OK)]
    assert hits, f'console script {name} not found (executable) under lib/{PKG}'
    assert len(hits) == 1, f'multiple executables named {name}: {hits}'
    return hits[0]


def test_ament_index_finds_install_prefix(colcon_install, monkeypatch):
    from ament_index_python.packages import get_package_prefix
    monkeypatch.setenv('AMENT_PREFIX_PATH', str(colcon_install['prefix']))
    got = get_package_prefix(PKG)
    assert Path(got) == colcon_install['prefix'], \
        f'get_package_prefix({PKG!r}) = {got}, want {colcon_install["prefix"]}'


@pytest.mark.parametrize('name', [n for n, _ in console_scripts()])
def test_console_script_runs_help(colcon_install, monkeypatch, name):
    from ament_index_python.packages import get_package_prefix
    env = _run_env(colcon_install)
    monkeypatch.setenv('AMENT_PREFIX_PATH', env['AMENT_PREFIX_PATH'])
    exe = _find_executable(get_package_prefix(PKG), name)
    res = subprocess.run([exe, '--help'], cwd=colcon_install['base'], env=env,
                         capture_output=True, text=True, timeout=60)
    assert res.returncode == 0, \
        f'{name} --help exited {res.returncode}:\n{res.stdout}\n{res.stderr}'
    assert res.stdout.strip() or res.stderr.strip(), f'{name} --help printed nothing'


def test_installed_copy_is_imported(colcon_install):
    """The scripts' metadata and modules come from the install, not the source tree."""
    code = (
        'import importlib, json, sys\n'
        'from importlib.metadata import distribution\n'
        f'dist = distribution({PKG!r})\n'
        'mods = {ep.name: ep.module for ep in dist.entry_points'
        " if ep.group == 'console_scripts'}\n"
        'files = {n: importlib.import_module(m).__file__ for n, m in mods.items()}\n'
        "print(json.dumps({'dist': str(dist.locate_file('')), 'files': files}))\n")
    env = _run_env(colcon_install)
    res = subprocess.run([sys.executable, '-c', code], cwd=colcon_install['base'],
                         env=env, capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, f'importing the installed modules failed:\n{res.stderr}'
    got = json.loads(res.stdout.strip().splitlines()[-1])
    site = colcon_install['site']
    assert Path(got['dist']) == site, f'{PKG} metadata found at {got["dist"]}, not {site}'
    assert sorted(got['files']) == sorted(n for n, _ in console_scripts()), \
        f'installed entry points {sorted(got["files"])} differ from setup.py'
    for name, path in got['files'].items():
        assert Path(path).is_relative_to(site), \
            f'console script {name} imports {path}, not the installed copy under {site}'


def test_yaml_data_installed(colcon_install):
    prefix, site = colcon_install['prefix'], colcon_install['site']
    for src, dest in YAML_DIRS:
        for f in sorted((REPO / src).glob('*.yaml')):
            assert (prefix / 'share' / PKG / dest / f.name).exists(), \
                f'{src}/{f.name} not installed under share/{PKG}/{dest}/'
            assert (site / src / f.name).exists(), \
                f'{src}/{f.name} not installed as package data in site-packages/{src}/'
