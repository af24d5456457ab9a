"""Configuration spaces of several robots, turrets or arms that share one workspace.

The Python face of the cspace library, the same code as the ``cspace`` command:

>>> import cspace
>>> task = cspace.write_example("dt")                # the paper's double turret
>>> scene = cspace.Scene.load(task)
>>> c = scene.compute(method="surface")             # the full-density 4-D C-space
>>> c.occupancy.shape, c.occupancy.mean()            # a read-only numpy view, no copy
>>> distances, collides = scene.query([[40, -10, 160, 16]])
>>> c.save("dt.npz"); cspace.load("dt.npz").blocking([40, -10, 160, 16])

Errors are subclasses of :class:`CspaceError`, one per kind, with the file, line or field
at fault in the message. Long calls release the GIL and stop on Ctrl-C.
"""
from ._cspace import (
    BlockedError,
    CSpace,
    CSpaceFileError,
    ConfigError,
    CspaceError,
    FileError,
    MeshError,
    MismatchError,
    OutputError,
    PackageNotFoundError,
    Scene,
    SettingError,
    SrdfError,
    TaskError,
    TooLargeError,
    UrdfError,
    XacroError,
    __version__,
    compare,
    coordinate,
    load,
    write_coordination_example,
    write_example,
)

__all__ = [
    "BlockedError",
    "CSpace",
    "CSpaceFileError",
    "ConfigError",
    "CspaceError",
    "FileError",
    "MeshError",
    "MismatchError",
    "OutputError",
    "PackageNotFoundError",
    "Scene",
    "SettingError",
    "SrdfError",
    "TaskError",
    "TooLargeError",
    "UrdfError",
    "XacroError",
    "__version__",
    "compare",
    "coordinate",
    "load",
    "write_coordination_example",
    "write_example",
]
