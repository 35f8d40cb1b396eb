"""Shipped into every FMU's resources/ as a top-level module (``_spindlecosim_host_path``) and
imported by each slave script before anything of ``spindlecosim``.

pythonfmu puts the FMU's resources/ first on the host's sys.path. A host that has its own
spindlecosim keeps it (the bundled copy would shadow it for the host's later imports, and vanish
with the FMU's folder); the bundled copy is used only where the host has none.
"""

import importlib.util
import os
import sys


def prefer_host_package(here: str) -> None:
    """Take ``here`` (the FMU's resources/) off sys.path; append it again only if the host has no
    spindlecosim of its own. Nothing outside an FMU (the build imports the slave scripts)."""
    if os.path.basename(here) != "resources":
        return
    for p in [p for p in sys.path if p and os.path.abspath(p) == here]:
        sys.path.remove(p)
    if "spindlecosim" not in sys.modules and importlib.util.find_spec("spindlecosim") is None:
        sys.path.append(here)  # no host copy: the bundled one, behind the host's own entries


prefer_host_package(os.path.dirname(os.path.abspath(__file__)))
