"""Type stubs of cspace's native module."""
from os import PathLike
from typing import Any, Callable, Mapping, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, PathLike[str]]

__version__: str

class CspaceError(Exception): ...
class FileError(CspaceError): ...
class OutputError(CspaceError): ...
class TooLargeError(CspaceError): ...
class TaskError(CspaceError): ...
class UrdfError(CspaceError): ...
class XacroError(CspaceError): ...
class SrdfError(CspaceError): ...
class MeshError(CspaceError): ...
class PackageNotFoundError(CspaceError): ...
class ConfigError(CspaceError, ValueError): ...
class BlockedError(ConfigError):
    pairs: list[tuple[str, str]]
class SettingError(CspaceError, ValueError): ...
class MismatchError(CspaceError): ...
class CSpaceFileError(CspaceError): ...

class Scene:
    """A task and everything it refers to, loaded and checked."""

    @staticmethod
    def load(
        path: _Path,
        package_paths: Optional[Sequence[_Path]] = None,
        xacro_args: Optional[Mapping[str, str]] = None,
        steps: Optional[Union[float, Sequence[float]]] = None,
    ) -> "Scene":
        """Loads a task file (TOML), its URDF or xacro robots, meshes and SRDFs; steps
        replaces the task's steps (one for every axis, or one per axis), as --step."""
    @staticmethod
    def from_dict(
        task: Mapping[str, Any],
        base_dir: Optional[_Path] = None,
        package_paths: Optional[Sequence[_Path]] = None,
        xacro_args: Optional[Mapping[str, str]] = None,
        steps: Optional[Union[float, Sequence[float]]] = None,
    ) -> "Scene":
        """Builds a scene from a task given as a dict; relative paths start at base_dir."""
    @property
    def axes(self) -> list[dict[str, Any]]:
        """The grid's axes in task order (joint, start, step, count, unit, ...)."""
    @property
    def bodies(self) -> list[dict[str, Any]]:
        """The bodies: name, points (cloud size), axes (indices of the axes moving it)."""
    @property
    def pairs(self) -> list[tuple[str, str]]:
        """The checked pairs (a, b), in the order of query columns and factors."""
    def compute(
        self,
        method: str = "point-cloud",
        engine: str = "fast",
        threads: Optional[int] = None,
        certify_motion: bool = False,
        solid: bool = False,
        paper_literal: bool = False,
        progress: Optional[Callable[[int, int], Any]] = None,
        reuse: Optional["CSpace"] = None,
        checkpoint: Optional[_Path] = None,
        occupancy_only: bool = False,
    ) -> "CSpace":
        """Computes the C-space; progress(done, total) is called about every 50 ms."""
    def query(
        self,
        configs: npt.ArrayLike,
        method: Optional[str] = None,
        solid: bool = False,
        paper_literal: bool = False,
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.bool_]]:
        """Each pair's exact distance (m) and collision flag at each configuration."""
    def free(
        self, configs: npt.ArrayLike, method: Optional[str] = None, solid: bool = False
    ) -> Any:
        """Whether each configuration is free (no pair within delta), as the planners decide."""
    def motion_free(
        self,
        a: Sequence[float],
        b: Sequence[float],
        method: Optional[str] = None,
        solid: bool = False,
    ) -> bool:
        """Whether the straight motion from a to b is certified free over its whole length."""
    def plan(
        self,
        start: Sequence[float],
        goal: Sequence[float],
        planner: str = "astar",
        cspace: Optional["CSpace"] = None,
        order: Optional[Sequence[Sequence[int]]] = None,
        neighbourhood: Optional[str] = None,
        cost: Optional[str] = None,
        speeds: Optional[Sequence[float]] = None,
        method: Optional[str] = None,
        solid: bool = False,
        seed: Optional[int] = None,
        seeds: Optional[int] = None,
        max_iterations: Optional[int] = None,
        shortcut: Optional[int] = None,
        max_cells: Optional[int] = None,
        time_limit: Optional[float] = None,
        memory_limit: Optional[float] = None,
    ) -> tuple[dict[str, Any], npt.NDArray[np.float64]]:
        """Plans from start to goal: (status dict, (n, axes) path); unset settings take the
        library's defaults, as `cspace plan`'s do."""
    def verify(
        self,
        path: npt.ArrayLike,
        method: Optional[str] = None,
        solid: bool = False,
        resolution: Optional[Sequence[float]] = None,
    ) -> dict[str, Any]:
        """Replays path with exact distances: its smallest clearance."""
    def store_units(
        self,
        store: _Path,
        method: str = "point-cloud",
        solid: bool = False,
        certify_motion: bool = False,
        chunks: Optional[Sequence[int]] = None,
        occupancy_only: bool = False,
    ) -> tuple[list[str], list[str]]:
        """Opens (or creates) a Zarr store: (factor units, occupancy units)."""
    def run_unit(
        self,
        store: _Path,
        unit: str,
        method: str = "point-cloud",
        solid: bool = False,
        certify_motion: bool = False,
        occupancy_only: bool = False,
    ) -> bool:
        """Runs one unit of a store; False when it was done already."""
    def finish_store(
        self,
        store: _Path,
        method: str = "point-cloud",
        solid: bool = False,
        certify_motion: bool = False,
        occupancy_only: bool = False,
    ) -> dict[str, Any]:
        """Checks every unit is done and writes the store's metadata."""
    def profile(
        self,
        path: npt.ArrayLike,
        max_speed: Optional[Sequence[float]] = None,
        max_accel: Optional[Sequence[float]] = None,
        dt: float = 0.05,
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """A time-parameterised motion along path: (times, positions)."""

class CSpace:
    """A computed or loaded C-space."""

    @property
    def occupancy(self) -> npt.NDArray[np.uint8]:
        """The occupancy grid over the task's axes: a read-only view, no copy."""
    @property
    def factors(self) -> dict[str, npt.NDArray[np.uint8]]:
        """Each pair's factor over its own axes, keyed "a--b" (fast engine only)."""
    @property
    def meta(self) -> dict[str, Any]:
        """How the C-space was made, as stored in the file."""
    @property
    def shape(self) -> tuple[int, ...]:
        """The occupancy grid's shape."""
    def blocking(
        self, config: Sequence[float], scene: Optional[Scene] = None
    ) -> list[tuple[str, str]]:
        """The pairs blocking the cell at config (task units): from the factors, or, for a
        C-space without them, found by the fast engine on scene (the one it was computed for)."""
    def section(
        self, axes: Sequence[int], at: Sequence[float], scene: Optional[Scene] = None
    ) -> tuple[npt.NDArray[np.uint16], list[str]]:
        """The section over axes through at: labels (0 free, k + 1 blocked by names[k]);
        a C-space without factors has its pairs found from scene when it is given."""
    def save(self, path: _Path) -> None:
        """Writes the C-space as an .npz, through a temporary file."""

def load(path: _Path) -> CSpace:
    """Reads a C-space file (.npz) written by `cspace compute` or CSpace.save."""

def read_store_box(path: _Path, array: str, starts: Sequence[int], stops: Sequence[int]) -> Any:
    """The cells of a finished store's array over a box, each chunk checked as it is read."""

def compare(first: CSpace, second: CSpace) -> dict[str, Any]:
    """Where two C-spaces over the same grid differ, cell counts and per pair."""
def coordinate(
    task: _Path,
    paths: Optional[dict[str, tuple[Sequence[str], Any]]] = None,
    package_paths: Optional[Sequence[_Path]] = None,
    xacro_args: Optional[dict[str, str]] = None,
    out: Optional[_Path] = None,
) -> dict[str, Any]:
    """Robots on their own paths: the coordination space, the fewest-slot schedule, its
    interlocks and its replay; some paths may be given as (joints, waypoints) arrays;
    ``out`` a directory for the files `cspace coordinate --out` writes."""
def write_coordination_example(directory: _Path, arms: int = 3) -> str:
    """Writes the coordination example (arms round a table, each on its own path)."""
def write_example(directory: _Path) -> str:
    """Writes the paper's double-turret example into directory; returns the task's path."""
