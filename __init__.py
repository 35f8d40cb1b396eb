"""spindle-cosim: spindle-bearing dynamics with thermal effects as a co-simulation of FMUs.

The import package ``spindlecosim`` maps the repository's top-level folders:

* ``spindlecosim.models``       <- ``models/``       physics, plain functions and classes, SI units, no FMI
* ``spindlecosim.fmus``         <- ``fmus/``         thin pythonfmu slaves over the models, and their build
* ``spindlecosim.orchestrator`` <- ``orchestrator/`` configuration, master algorithm, CLI, analysis
"""

__version__ = "0.2.0"
