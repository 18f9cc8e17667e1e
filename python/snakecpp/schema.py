"""The config schema as a table: every key of every section, its type, default, allowed values and meaning.

The C++ readers are the schema (``_core.config_schema()``: they record what they read); this module only prints it.

    snakecpp keys                 # every key, as text
    snakecpp keys control         # one section
    snakecpp keys --markdown      # docs/configuration.md's tables (a test checks that the page is this output)
"""
from __future__ import annotations

from . import _core

#: The order of the sections on the page, and what each is.
SECTIONS = {
    "robot": "the mechanism (and its mass model, for the support margin and MuJoCo)",
    "control": "the controller of eq. (9)-(20), the mode selection of eqs. (17)-(19), the loop's timing",
    "modes": "the candidates' conditions (ii') and (iii), the support-margin and rest-clearance conditions, and "
             "the set-down at a switch (read by every engine and by snake-controller)",
    "initial": "the initial state",
    "target": "the target trajectory",
    "sim": "the kinematic engine's integrator",
    "spatial": "the 3D head-and-tail model of the appendix (its presence makes a config 3D)",
    "engine": "which engine runs the config, and what the engines add to the model",
    "object": "what the MuJoCo robot carries (planar: a caged cylinder; 3D: the handcart)",
    "mocap": "the head pose: the calibration's export, snake-controller's source, the simulated motion capture",
    "bus": "snake-controller's servo bus",
    "calibration": "the Ceres calibration",
}


def keys(section: str | None = None) -> list:
    """The schema's keys (of one section)."""
    out = [k for k in _core.config_schema() if section is None or k.section == section]
    if section is not None and not out:
        raise ValueError(f"unknown section [{section}]; sections: {', '.join(SECTIONS)}")
    return out


def _cell(text: str) -> str:
    return text.replace("|", "\\|") if text else ""


def markdown() -> str:
    """Every section's keys as Markdown tables (docs/configuration.md's body)."""
    lines = []
    by_section: dict[str, list] = {}
    for k in keys():
        by_section.setdefault(k.section, []).append(k)
    for section, what in SECTIONS.items():
        lines += [f"## [{section}]", "", f"{what[0].upper()}{what[1:]}.", "",
                  "| key | type | default | allowed | meaning | model |", "| --- | --- | --- | --- | --- | --- |"]
        for k in by_section.get(section, []):
            model = {"planar": "planar", "spatial": "3D"}.get(k.models, "both")
            lines.append(f"| `{k.key}` | {_cell(k.type)} | {_cell(k.default)} | {_cell(k.allowed)} | "
                         f"{_cell(k.doc)} | {model} |")
        lines.append("")
    return "\n".join(lines)


def text(section: str | None = None) -> str:
    """The keys as plain text, one per line."""
    return "\n".join(f"[{k.section}] {k.key} = {k.default or '(none)'}  ({k.type}; {k.allowed})  {k.doc}"
                     for k in keys(section))
