"""``python -m spindlecosim.models.thermal [path]``: draw the default unit's network figure
(:func:`.figure.write_network_figure`, default path ``docs/thermal_network.png``)."""

import logging

from .figure import write_network_figure

if __name__ == "__main__":
    import sys

    logging.basicConfig(level=logging.INFO)
    write_network_figure(*(sys.argv[1:2] or ["docs/thermal_network.png"]))
