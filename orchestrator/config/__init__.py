"""Configuration: the TOML file a user edits, validated and converted to SI once, and the model
objects built from it.

=================  ==================================================================================
module             holds
=================  ==================================================================================
``schema``         the keys, their units and allowed ranges; :func:`load_config` -> :class:`SystemConfig`
``units``          the one table of unit suffixes (``_mm``, ``_rpm``, ``_degC``, ...) and SI conversion
``system``         configuration -> model objects (bearing sets, operating points, thermal unit, the
                   thermo-mechanical model): what every FMU and study builds, so all see one system
``default_system.toml``  the built-in default: the paper's spindle
=================  ==================================================================================

It sits below the FMUs (they read their configuration from their resources with it) and imports
only :mod:`spindlecosim.models`.
"""

from .schema import ConfigError, SystemConfig, build_config, default_config_text, load_config

__all__ = ["ConfigError", "SystemConfig", "build_config", "default_config_text", "load_config"]
