"""granmod from Python: the micromechanics of granular packings (Liao, Chang, Young & Chang
1997: Voigt, best-fit and piece-wise stiffness tensors, and the exact network response) from
DEM dumps or numpy arrays.

>>> import granmod
>>> p = granmod.read_dump("fixtures/lmp_hooke_history/packing.dump.gz")
>>> a = granmod.analyze(p, kn=1e5, ks=28571.428571428572, estimates=("voigt", "best_fit"))
>>> a["voigt"].moduli.E  # doctest: +SKIP

The configuration keywords are the keys of a scene file's tables (``[law]``, ``[effects]``,
``[estimates]``, ``[network]``, ``[policies]``): one option system for the command line, scene
files and Python. Adapters: :mod:`granmod.ovito`, :mod:`granmod.freud`; trajectories on a
Dask cluster: :mod:`granmod.dask`.
"""

from ._errors import ConfigError, DumpError, GranmodError, InputError
from ._granmod import (
    Analysis,
    Config,
    Contacts,
    Estimate,
    FrameIndex,
    Moduli,
    Packing,
    __version__,
    analyze,
    contacts,
    contacts_from_pairs,
    estimate_names,
    read_dump,
)

__all__ = [
    "Analysis",
    "Config",
    "ConfigError",
    "Contacts",
    "DumpError",
    "Estimate",
    "FrameIndex",
    "GranmodError",
    "InputError",
    "Moduli",
    "Packing",
    "__version__",
    "analyze",
    "contacts",
    "contacts_from_pairs",
    "estimate_names",
    "read_dump",
]
