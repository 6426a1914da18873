# Types of the package's names for type checkers; the runtime loads the API lazily (__init__.py).
from pathlib import Path

from tamp_wipe.api import SCHEMA_VERSION as SCHEMA_VERSION
from tamp_wipe.api import CameraConfig as CameraConfig
from tamp_wipe.api import PlanReport as PlanReport
from tamp_wipe.api import ProblemLike as ProblemLike
from tamp_wipe.api import Settings as Settings
from tamp_wipe.api import SolveConfig as SolveConfig
from tamp_wipe.api import SolveReport as SolveReport
from tamp_wipe.api import detect as detect
from tamp_wipe.api import load_problem as load_problem
from tamp_wipe.api import load_settings as load_settings
from tamp_wipe.api import plan as plan
from tamp_wipe.api import random_scene as random_scene
from tamp_wipe.api import render as render
from tamp_wipe.api import settings_toml as settings_toml
from tamp_wipe.api import solve as solve
from tamp_wipe.api import wipe_path as wipe_path

__version__: str
PACKAGE_DIR: Path
ASSETS_DIR: Path
DOMAINS_DIR: Path
__all__: list[str]
