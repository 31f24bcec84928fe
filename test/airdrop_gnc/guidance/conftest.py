"""Loads ``kinematic_plant.py`` (a helper, not a test module) once, as the module
``guidance_test_kinematic_plant``, for the closed-loop tests to import: under
``--import-mode=importlib`` test files cannot import their neighbours by path."""

import importlib.util
import sys
from pathlib import Path

NAME = 'guidance_test_kinematic_plant'

if NAME not in sys.modules:
    _spec = importlib.util.spec_from_file_location(NAME, Path(__file__).with_name(
        'kinematic_plant.py'))
    _module = importlib.util.module_from_spec(_spec)
    sys.modules[NAME] = _module
    _spec.loader.exec_module(_module)
