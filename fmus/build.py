"""Build the project's FMUs with pythonfmu into a folder.

Each FMU carries in ``resources/``: its slave script, a copy of the ``spindlecosim`` package (so the
FMU runs the code it was built from; the host's Python needs numpy and scipy only) and the system
configuration it was built from (``system.toml``). After pythonfmu writes the archive, the model
description is completed for FMI tools: units (``unit`` attributes and ``UnitDefinitions``) from
the slave's declarations (outputs are declared ``initial="exact"`` in the slaves, so that
``fmpy validate`` finds no InitialUnknowns missing).
"""

from __future__ import annotations

import logging
import shutil
import tempfile
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

from pythonfmu.builder import FmuBuilder

import spindlecosim

log = logging.getLogger(__name__)

FMU_SCRIPTS = {
    "SpindleFMU": "spindle_fmu.py",
    "BearingFMU": "bearing_fmu.py",
    "ThermalFMU": "thermal_fmu.py",
}
#: the composed system: built last, with the subsystem FMUs in its resources/fmus
SYSTEM_FMU = ("SpindleSystem", "system_fmu.py")


FINGERPRINT_FILE = "FINGERPRINT"


def fingerprint(config: str | Path | None = None) -> str:
    """SHA-256 of what the FMUs are built from: the configuration text and the package source. A
    folder of FMUs whose FINGERPRINT differs was built from something else and is rebuilt."""
    import hashlib

    import spindlecosim.fmus
    import spindlecosim.models
    import spindlecosim.orchestrator
    from spindlecosim.orchestrator.config import default_config_text

    h = hashlib.sha256()
    h.update((Path(config).read_text() if config is not None else default_config_text()).encode())
    for sub in (spindlecosim.models, spindlecosim.fmus, spindlecosim.orchestrator):
        top = Path(sub.__path__[0])
        for f in sorted(top.rglob("*.py")) + sorted(top.rglob("*.toml")):
            if "__pycache__" not in f.parts:  # sub-packages count: a change anywhere rebuilds
                h.update(f.relative_to(top).as_posix().encode())
                h.update(f.read_bytes())
    return h.hexdigest()


def _package_tree(dest: Path) -> Path:
    """Copy the importable ``spindlecosim`` package (models, fmus, orchestrator) under ``dest``."""
    import spindlecosim.fmus
    import spindlecosim.models
    import spindlecosim.orchestrator

    root = dest / "spindlecosim"
    root.mkdir(parents=True)
    shutil.copy2(Path(spindlecosim.__file__), root / "__init__.py")
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc")
    for sub in (spindlecosim.models, spindlecosim.fmus, spindlecosim.orchestrator):
        name = sub.__name__.rsplit(".", 1)[1]
        shutil.copytree(Path(sub.__path__[0]), root / name, ignore=ignore)
    return root


def _complete_model_description(fmu: Path, units: dict[str, str]) -> None:
    """Add unit attributes and UnitDefinitions to the FMU's model description."""
    with zipfile.ZipFile(fmu) as z:
        items = {n: z.read(n) for n in z.namelist()}
    root = ET.fromstring(items["modelDescription.xml"])
    used = sorted({u for u in units.values() if u})
    if used:
        defs = ET.Element("UnitDefinitions")
        for u in used:
            ET.SubElement(defs, "Unit", name=u)
        # UnitDefinitions must precede LogCategories / ModelVariables
        pos = [i for i, child in enumerate(root) if child.tag in ("LogCategories", "DefaultExperiment", "ModelVariables")][0]
        root.insert(pos, defs)
    index_of = {}
    for i, sv in enumerate(root.find("ModelVariables"), start=1):
        name = sv.get("name")
        index_of[name] = i
        real = sv.find("Real")
        if real is not None and units.get(name):
            real.set("unit", units[name])
    ET.indent(root)
    items["modelDescription.xml"] = ET.tostring(root, encoding="UTF-8", xml_declaration=True)
    tmp = fmu.with_suffix(".tmp")
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
        for name, data in items.items():
            z.writestr(name, data)
    tmp.replace(fmu)


def _slave_units(script: Path, model_name: str, config_text: str | None) -> dict[str, str]:
    """Instantiate the slave class once (outside any host) to read its declared units."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(f"_probe_{model_name}", script)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    cls = getattr(module, model_name)
    with tempfile.TemporaryDirectory() as res:
        if config_text is not None:
            (Path(res) / "system.toml").write_text(config_text)
        slave = cls(instance_name="probe", resources=res)
    return slave.units


def build_fmus(dest: str | Path = "build/fmus", config: str | Path | None = None, names=None) -> dict[str, Path]:
    """Build the FMUs (all, or ``names``) into ``dest``; ``config`` is a system TOML to embed
    (default: the built-in default). Returns {model name: path}."""
    from spindlecosim.orchestrator.config import default_config_text, load_config

    dest = Path(dest)
    dest.mkdir(parents=True, exist_ok=True)
    config_text = Path(config).read_text() if config is not None else default_config_text()
    load_config(config)  # fail here, before building, on a bad configuration
    here = Path(__file__).parent
    built = {}
    jobs = list(FMU_SCRIPTS.items()) + [SYSTEM_FMU]
    for model_name, script_name in jobs:
        if names and model_name not in names:
            continue
        is_system = (model_name, script_name) == SYSTEM_FMU
        if is_system and not all(n in built for n in FMU_SCRIPTS):
            continue  # the composed system needs every subsystem FMU of this build
        with tempfile.TemporaryDirectory(prefix="spindlecosim_fmu_") as tmp:
            tmp = Path(tmp)
            _package_tree(tmp / "pkg")
            (tmp / "system.toml").write_text(config_text)
            script = tmp / script_name
            shutil.copy2(here / script_name, script)
            extra = [tmp / "pkg" / "spindlecosim", tmp / "system.toml"]
            if is_system:
                nested = tmp / "fmus"
                nested.mkdir()
                for sub in FMU_SCRIPTS:
                    shutil.copy2(built[sub], nested / built[sub].name)
                extra.append(nested)
            fmu = FmuBuilder.build_FMU(
                script, dest=dest, project_files=extra,
                needsExecutionTool="true", canGetAndSetFMUstate="true", canSerializeFMUstate="true",
            )
            units = _slave_units(here / script_name, model_name, config_text)
        _complete_model_description(Path(fmu), units)
        log.info("built %s", fmu)
        built[model_name] = Path(fmu)
    if not names:
        (dest / FINGERPRINT_FILE).write_text(fingerprint(config) + "\n")
    return built
