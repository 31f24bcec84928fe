"""How the suite splits over pytest-xdist workers (``./tools/test.sh`` runs two, with
``--dist loadgroup``; without xdist the marks do nothing).

* Every test that starts DDS participants (``airdrop_gnc/nodes``, ``package``) runs in
  one group, on one worker, in order: their domain ids are spread within that run only.
* The tests of one folder otherwise stay together, so the session- and module-scoped
  fixtures of its conftest and modules (a drop, a bag, a colcon build) are built once.
* ``SPREAD_FILES``, whole drops without shared fixtures, go test by test to whichever
  worker is free.
"""

from __future__ import annotations

from pathlib import Path

import pytest

HERE = Path(__file__).parent
DDS_FOLDERS = (('airdrop_gnc', 'nodes'), ('package',))
SPREAD_FILES = ('test_drops.py',)


def xdist_group_of(test_path: Path) -> str | None:
    """The group a test file's tests run in (None: spread test by test)."""
    rel = test_path.resolve().relative_to(HERE.resolve())
    if any(rel.parts[:len(f)] == f for f in DDS_FOLDERS):
        return 'dds'
    if rel.name in SPREAD_FILES:
        return None
    return rel.parent.as_posix() or '.'


def pytest_collection_modifyitems(config, items):
    for item in items:
        group = xdist_group_of(Path(str(item.fspath)))
        if group is not None:
            item.add_marker(pytest.mark.xdist_group(group))


def pinned_numerics(path: Path = HERE.parent / 'constraints.txt') -> dict[str, str]:
    """The ``name==version`` pins of ``constraints.txt`` (the build the figures are of)."""
    pins = {}
    for line in path.read_text().splitlines():
        line = line.split('#', 1)[0].strip()
        if line:
            name, sep, version = line.partition('==')
            if not sep or not name.strip() or not version.strip():
                raise ValueError(f'{path.name}: not a name==version pin: {line!r}')
            pins[name.strip().lower()] = version.strip()
    return pins


def pytest_report_header(config):
    from importlib.metadata import PackageNotFoundError, version
    parts, off = [], []
    for name, pinned in pinned_numerics().items():
        try:
            have = version(name)
        except PackageNotFoundError:
            have = 'missing'
        parts.append(f'{name} {have}')
        if have != pinned:
            off.append(f'{name} {have} (pinned {pinned})')
    header = ['numerics: ' + ', '.join(parts)]
    if off:
        header.append('  not the pinned build: drops land near, not exactly on, the '
                      'quoted figures: ' + ', '.join(off))
    return header
