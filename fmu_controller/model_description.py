"""modelDescription.xml and sources/buildDescription.xml of a controller FMU, from its Contract.

Value references: input i (column i of `obs`) is i; output j (column j of `action`) is N_OBS + j.
The C wrapper (c/ftdt_fmi2.c) relies on the same numbering. An FMU with binaries for more platforms
than linux64 lists each binary (BinaryInfo); a linux64-only one keeps the form it had before.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass

from fmu_controller.contract import Contract

LOG_CATEGORIES = (
    ("logEvents", "life-cycle events (instantiate, reset); only with debug logging on"),
    ("logStatusWarning", "non-finite inputs or network results that made the controller hold its command"),
    ("logStatusError", "calls in the wrong state, refused step sizes, bad arguments"),
)

# SI base-unit exponents and factor (value_SI = factor * value) of the units the project uses.
# Sources: 1 ft = 0.3048 m exactly; standard gravity 9.80665 m/s^2 (CGPM 1901).
_BASE_UNITS: dict[str, dict[str, str]] = {
    "1": {},
    "m": {"m": "1"},
    "s": {"s": "1"},
    "m/s": {"m": "1", "s": "-1"},
    "ft": {"m": "1", "factor": "0.3048"},
    "ft/s": {"m": "1", "s": "-1", "factor": "0.3048"},
    "rad": {"rad": "1"},
    "rad/s": {"rad": "1", "s": "-1"},
    "deg": {"rad": "1", "factor": repr(math.pi / 180.0)},
    "deg/s": {"rad": "1", "s": "-1", "factor": repr(math.pi / 180.0)},
    "g": {"m": "1", "s": "-2", "factor": "9.80665"},
}


@dataclass(frozen=True)
class BinaryInfo:
    """How one platform's binary of a multi-platform FMU was made."""

    platform: str
    """FMI 2.0 platform folder, e.g. "win64"."""
    fmi3_platform: str
    """The same as an FMI 3.0 platform tuple, e.g. "x86_64-windows" (buildDescription.xml)."""
    path: str
    """Path in the archive, e.g. "binaries/win64/dt_controller.dll"."""
    compiler: str
    """Compiler command."""
    compiler_version: str
    """First line of `compiler --version`."""
    cflags: tuple[str, ...]
    defines: tuple[str, ...]
    """Preprocessor definitions (given to the compiler as -D)."""
    ldflags: tuple[str, ...]
    kernels: str
    """How the network's kernels are chosen."""
    needs: str
    """Shared libraries the binary needs at run time."""


@dataclass(frozen=True)
class BuildInfo:
    """How the binary was made, recorded in the modelDescription's VendorAnnotations."""

    isa_baseline: str
    """-march value of the shipped binary, e.g. "x86-64-v2"."""
    cflags: tuple[str, ...]
    """Full compiler flags."""
    generator: str
    """Name and version of the ONNX-to-C code generator."""
    builder_version: str
    """Version of this package."""
    max_steps_per_call: int = 6000
    """The most model steps one fmi2DoStep runs (fmu_controller.build.BuildOptions.max_steps_per_call)."""
    binaries: tuple[BinaryInfo, ...] = ()
    """Every binary of a multi-platform FMU, linux64's first; empty for a linux64-only FMU."""

    @property
    def platforms(self) -> tuple[str, ...]:
        return tuple(b.platform for b in self.binaries) or ("linux64",)


def model_description_xml(
    contract: Contract,
    *,
    model_identifier: str,
    guid: str,
    source_files: Sequence[str],
    build: BuildInfo,
    onnx_sha256: str,
) -> bytes:
    """Return the modelDescription.xml of a controller FMU."""
    if build.binaries:
        native = (f"Native code for {' and '.join(build.platforms)}, ISA baseline {build.isa_baseline} ("
                  + "; ".join(f"{b.platform}: {b.kernels}" for b in build.binaries) + "); ")
    else:
        native = (f"Native code for linux64, ISA baseline {build.isa_baseline} "
                  "(network kernels also for x86-64-v3/v4, chosen at load time); ")
    description = (
        f"Controller '{contract.controller_id}' as an FMI 2.0 Co-Simulation FMU: {contract.n_obs} inputs, "
        f"{contract.n_action} normalized commands, sample period {contract.sample_period_text} s, "
        f"{contract.state_size} state values. One fmi2DoStep runs at most {build.max_steps_per_call} model steps. "
        + native + f"network in resources/model.onnx (sha256 {onnx_sha256}), C sources in sources/."
    )
    root = ET.Element(
        "fmiModelDescription",
        {
            "fmiVersion": "2.0",
            "modelName": f"ftdt_{contract.controller_id}_controller",
            "guid": guid,
            "description": description,
            "generationTool": f"ftdt fmu_controller {build.builder_version} with {build.generator}",
            "variableNamingConvention": "flat",
            "numberOfEventIndicators": "0",
        },
    )
    cs = ET.SubElement(
        root,
        "CoSimulation",
        {
            "modelIdentifier": model_identifier,
            "needsExecutionTool": "false",
            "canHandleVariableCommunicationStepSize": "true",
            "canInterpolateInputs": "false",
            "maxOutputDerivativeOrder": "0",
            "canRunAsynchronuously": "false",
            "canBeInstantiatedOnlyOncePerProcess": "false",
            "canNotUseMemoryManagementFunctions": "false",
            "canGetAndSetFMUstate": "true",
            "canSerializeFMUstate": "true",
            "providesDirectionalDerivative": "false",
        },
    )
    files = ET.SubElement(cs, "SourceFiles")
    for name in source_files:
        ET.SubElement(files, "File", {"name": name})

    units = ET.SubElement(root, "UnitDefinitions")
    for unit in sorted({s.unit for s in (*contract.obs, *contract.action)}):
        unit_el = ET.SubElement(units, "Unit", {"name": unit})
        if unit in _BASE_UNITS:
            ET.SubElement(unit_el, "BaseUnit", _BASE_UNITS[unit])

    categories = ET.SubElement(root, "LogCategories")
    for name, text in LOG_CATEGORIES:
        ET.SubElement(categories, "Category", {"name": name, "description": text})

    ET.SubElement(root, "DefaultExperiment", {"startTime": "0", "stepSize": contract.sample_period_text})

    vendor = ET.SubElement(root, "VendorAnnotations")
    tool = ET.SubElement(vendor, "Tool", {"name": "ftdt.fmu_controller"})
    build_el = ET.SubElement(
        tool,
        "Build",
        {
            "platform": " ".join(build.platforms),  # the binaries/ folders in the archive
            "isaBaseline": build.isa_baseline,
            "cflags": " ".join(build.cflags),
            "generator": build.generator,
            "onnxSha256": onnx_sha256,
            "controllerId": contract.controller_id,
        },
    )
    ET.SubElement(  # inside Build: the FMI 2.0 schema allows one element in a Tool
        build_el,
        "Limits",
        {
            "maxModelStepsPerDoStep": str(build.max_steps_per_call),
            "cancelStep": "unsupported: fmi2DoStep is synchronous and bounded by maxModelStepsPerDoStep",
            "fatalStatus": "never returned",
        },
    )
    for b in build.binaries:
        ET.SubElement(
            build_el,
            "Binary",
            {
                "platform": b.platform,
                "file": b.path,
                "compiler": b.compiler_version,
                "cflags": " ".join((*b.cflags, *(f"-D{d}" for d in b.defines))),
                "ldflags": " ".join(b.ldflags),
                "kernels": b.kernels,
                "needs": b.needs,
            },
        )

    variables = ET.SubElement(root, "ModelVariables")
    for vr, spec in enumerate(contract.obs):
        var = ET.SubElement(
            variables,
            "ScalarVariable",
            {
                "name": spec.name,
                "valueReference": str(vr),
                "description": spec.description,
                "causality": "input",
                "variability": "continuous",
            },
        )
        ET.SubElement(var, "Real", {"unit": spec.unit, "start": "0.0"})
    for j, spec in enumerate(contract.action):
        var = ET.SubElement(
            variables,
            "ScalarVariable",
            {
                "name": spec.name,
                "valueReference": str(contract.n_obs + j),
                "description": spec.description,
                "causality": "output",
                "variability": "discrete",
                "initial": "exact",
            },
        )
        ET.SubElement(var, "Real", {"unit": spec.unit, "start": "0.0"})

    structure = ET.SubElement(root, "ModelStructure")
    outputs = ET.SubElement(structure, "Outputs")
    for j in range(contract.n_action):
        # Outputs change only inside fmi2DoStep: no direct feed-through from the inputs.
        ET.SubElement(outputs, "Unknown", {"index": str(contract.n_obs + j + 1), "dependencies": ""})

    ET.indent(root)
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8") + b"\n"


def build_description_xml(model_identifier: str, source_files: Sequence[str], defines: Sequence[str] = (),
                          binaries: Sequence[BinaryInfo] = ()) -> bytes:
    """Return sources/buildDescription.xml (FMI 3.0 build-description format, also read for FMI 2.0).

    The first configuration is for any platform (no platform attribute). A multi-platform FMU adds one
    configuration per shipped binary, with the compiler and options that made it.
    """
    root = ET.Element("fmiBuildDescription", {"fmiVersion": "3.0"})
    config = ET.SubElement(root, "BuildConfiguration", {"modelIdentifier": model_identifier})
    file_set = ET.SubElement(config, "SourceFileSet", {"language": "C99"})
    for name in source_files:
        ET.SubElement(file_set, "SourceFile", {"name": name})
    for define in defines:
        ET.SubElement(file_set, "PreprocessorDefinition", {"name": define})
    for b in binaries:
        config = ET.SubElement(root, "BuildConfiguration", {
            "modelIdentifier": model_identifier, "platform": b.fmi3_platform,
            "description": f"{b.path} as shipped: {b.compiler_version}; {b.kernels}; needs only {b.needs}"})
        file_set = ET.SubElement(config, "SourceFileSet", {
            "language": "C99", "compiler": b.compiler, "compilerOptions": " ".join((*b.cflags, *b.ldflags))})
        for name in source_files:
            ET.SubElement(file_set, "SourceFile", {"name": name})
        for define in (*defines, *b.defines):
            ET.SubElement(file_set, "PreprocessorDefinition", {"name": define})
        ET.SubElement(config, "Library", {"name": "m"})
    ET.indent(root)
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8") + b"\n"
