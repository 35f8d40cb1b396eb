"""The paper's studies and their figures, built on the co-simulation engine and the analysis
library.

===================  ================================================================================
module               holds
===================  ================================================================================
``modes``            natural frequencies and Campbell diagram of the spindle (paper section 3)
``characteristics``  contact angles, loads, stiffness and heat against speed and preload (Figs. 12-15)
``warmup``           thermal warm-up (Fig. 10) and the nose response over operating time (Fig. 11)
``bifurcation``      bifurcation diagrams and 3-D spectra over speed, eccentricity and preload
``report``           the whole set of results with a one-page summary
``measured``         measured rig data read and checked (Figs. 10, 11)
``comparison``       a simulated curve beside the measured one: error, overlay figure, CSV
``plots``            the four-panel response figure and run summaries
``dataflow``         the co-simulation's data flow drawn from the connection table
===================  ================================================================================
"""
