"""Deprecated import paths of tripod 0.1, kept working for one release.

tripod 0.2 moved the flat modules into subpackages (``docs/architecture.md``). An old path such as
``tripod.simulation`` or ``from tripod import loader`` still imports: it gives a module that
re-exports the public names from their new homes, and a :class:`DeprecationWarning` naming them.
The table :data:`MOVED` is the whole map; the aliases are removed in tripod 0.3.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import importlib.util
import sys
import types
import warnings

__all__ = ["MOVED", "install"]

#: Old module -> the modules that now hold its public names (searched in this order).
MOVED: dict[str, tuple[str, ...]] = {
    "tripod.loader": ("tripod.closed_chain.urdf", "tripod.closed_chain.chain",
                      "tripod.closed_chain.elements", "tripod.closed_chain.azimuth"),
    "tripod.dynamics": ("tripod.closed_chain.dynamics", "tripod.closed_chain.rows",
                        "tripod.exceptions"),
    "tripod.integrators": ("tripod.closed_chain.integrators",),
    "tripod.urdf_gen": ("tripod.model.urdf_gen",),
    "tripod.coordinates": ("tripod.model.coordinates",),
    "tripod.kinematics": ("tripod.model.kinematics",),
    "tripod.polar": ("tripod.model.polar",),
    "tripod.robot": ("tripod.model.robot",),
    "tripod.simulation": ("tripod.sim.plant", "tripod.sim.episode", "tripod.sim.events",
                          "tripod.sim.analysis", "tripod.model.servo", "tripod.control.base",
                          "tripod.trajectories.reference"),
    "tripod.controllers": ("tripod.control.compensating", "tripod.control.baselines",
                           "tripod.control.base"),
    "tripod.figures": ("tripod.viz.figures", "tripod.paper.routes"),
    "tripod.plots": ("tripod.viz.control_plots",),
}


def _user_stacklevel() -> int:
    """The ``stacklevel`` for a warning raised in :meth:`_AliasLoader.exec_module` that points at
    the code doing the import. ``warnings.warn`` does not count CPython's internal
    ``importlib._bootstrap`` frames; it does count this module's and ``importlib.import_module``'s.
    """
    frame = sys._getframe(2)  # the caller of exec_module
    level = 2
    while frame is not None:
        name = frame.f_code.co_filename
        if "importlib" in name and "_bootstrap" in name:
            frame = frame.f_back
            continue
        if name != __file__ and name != importlib.__file__:
            return level
        frame = frame.f_back
        level += 1
    return level


class _AliasLoader(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Finds the old module names of :data:`MOVED` and builds their re-exporting modules."""

    def find_spec(self, fullname, path=None, target=None):
        if fullname not in MOVED:
            return None
        return importlib.util.spec_from_loader(fullname, self)

    def create_module(self, spec):
        return None  # the default module object

    def get_code(self, fullname: str):
        """``python -m <old module>``: warn (a FutureWarning, shown to the user of the command),
        then run the new module as ``__main__``."""
        home = MOVED[fullname][0]
        source = (f"import runpy, warnings\n"
                  f"warnings.warn({fullname!r} + ' is deprecated since tripod 0.2; run python -m '"
                  f" + {home!r}, FutureWarning, stacklevel=1)\n"
                  f"runpy.run_module({home!r}, run_name='__main__', alter_sys=True)\n")
        return compile(source, f"<tripod alias {fullname}>", "exec")

    def exec_module(self, module: types.ModuleType) -> None:
        homes = MOVED[module.__name__]
        warnings.warn(
            f"{module.__name__} is deprecated since tripod 0.2 and will be removed in 0.3; "
            f"import from {' or '.join(homes)} instead", DeprecationWarning,
            stacklevel=_user_stacklevel())
        names: list[str] = []
        for home in reversed(homes):  # the first home wins on a clash
            mod = importlib.import_module(home)
            public = getattr(mod, "__all__", [n for n in vars(mod) if not n.startswith("_")])
            for name in public:
                setattr(module, name, getattr(mod, name))
            names.extend(n for n in public if n not in names)
        module.__all__ = names
        module.__doc__ = f"Deprecated alias of {', '.join(homes)} (see tripod._compat)."


_LOADER = _AliasLoader()


def install() -> None:
    """Put the alias finder on ``sys.meta_path`` (once)."""
    if _LOADER not in sys.meta_path:
        sys.meta_path.append(_LOADER)


def package_getattr(name: str):
    """``tripod.<old module>`` as an attribute (``from tripod import loader``)."""
    full = f"tripod.{name}"
    if full in MOVED:
        return importlib.import_module(full)
    raise AttributeError(f"module 'tripod' has no attribute {name!r}")
