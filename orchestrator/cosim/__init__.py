"""The co-simulation engine: FMI hosting, the connection table, the master algorithm, runs and
their results.

==================  =================================================================================
module              holds
==================  =================================================================================
``host``            :class:`FmuInstance`: one FMU instance through fmpy, errors as :class:`FmuError`
``connections``     the connection table as data (which output feeds which input, at which rate)
``master``          :class:`Master`: fixed coupling intervals, fast loop (spindle <-> bearing sets) and
                    slow loop (bearing losses -> thermal network -> expansions)
``runner``          building the FMUs and the master from a configuration; :func:`run_coupled`,
                    :func:`run_window`
``results``         :class:`RunResult`, saved and loaded as ``.npz``
``monolithic``      the same equations in one process (no FMI): the reference the coupling is checked
                    against
``ssp``             the coupled system as an SSP 1.0 package (``SystemStructure.ssd`` + FMUs) for other tools
==================  =================================================================================

Depends on :mod:`spindlecosim.models`, :mod:`spindlecosim.fmus` (to build FMUs) and
:mod:`spindlecosim.orchestrator.config`; the studies and the CLI build on it.
"""
