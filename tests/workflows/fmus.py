"""Hand-written FMI 2.0 co-simulation FMUs for the workflows tests, compiled with gcc in a second.

They do not come from fmu_controller (another package, built separately): the point here is the
co-simulation master's behaviour with FMUs that fail in controlled ways, not the controller. Each
FMU commands constant surfaces (aileron, elevator, rudder 0, throttle 0.5) and, from step
``fail_after`` on, fails as ``mode`` says: ``status`` (fmi2DoStep returns fmi2Error), ``nan``
(fmi2GetReal returns NaN), ``segfault`` (the process dies inside fmi2DoStep) or ``hang``
(fmi2DoStep never returns, and no Python signal handler can make it).
"""

from __future__ import annotations

import shutil
import subprocess
import zipfile
from pathlib import Path
from xml.sax.saxutils import escape

import fmpy

from plant.signals import ACTION_NAMES, CONTROLLER_INPUT_NAMES

MODES = ("none", "status", "nan", "segfault", "hang")
FMI_HEADERS = Path(fmpy.__file__).resolve().parent / "c-code"

C_SOURCE = r"""
#include <math.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "fmi2Functions.h"

#define N_IN %(n_in)d
#define N_OUT %(n_out)d
#define FAIL_AFTER %(fail_after)d
#define MODE %(mode)d  /* 0 none, 1 status, 2 nan, 3 segfault, 4 hang */

typedef struct { double u[N_IN]; double y[N_OUT]; long steps; } Inst;

static const double Y0[4] = {0.0, 0.0, 0.0, 0.5};

static int failing(const Inst *m) { return MODE != 0 && FAIL_AFTER >= 0 && m->steps >= FAIL_AFTER; }

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }
fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cat[]) { return fmi2OK; }

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String res,
                              const fmi2CallbackFunctions *cb, fmi2Boolean vis, fmi2Boolean log) {
    if (type != fmi2CoSimulation || strcmp(guid, "%(guid)s") != 0) return NULL;
    Inst *m = calloc(1, sizeof(Inst));
    for (int i = 0; i < N_OUT && i < 4; i++) m->y[i] = Y0[i];
    return m;
}
void fmi2FreeInstance(fmi2Component c) { free(c); }
fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean td, fmi2Real tol, fmi2Real t0, fmi2Boolean sd,
                               fmi2Real t1) { return fmi2OK; }
fmi2Status fmi2EnterInitializationMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2Terminate(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2Reset(fmi2Component c) { ((Inst *)c)->steps = 0; return fmi2OK; }

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
    Inst *m = c;
    for (size_t i = 0; i < n; i++) { if (vr[i] >= N_IN) return fmi2Error; m->u[vr[i]] = v[i]; }
    return fmi2OK;
}
fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    Inst *m = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] < N_IN) v[i] = m->u[vr[i]];
        else if (vr[i] < N_IN + N_OUT) v[i] = (MODE == 2 && failing(m)) ? NAN : m->y[vr[i] - N_IN];
        else return fmi2Error;
    }
    return fmi2OK;
}
fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSet) {
    Inst *m = c;
    if (MODE == 1 && failing(m)) return fmi2Error;
    if (MODE == 3 && failing(m)) raise(SIGSEGV);
    if (MODE == 4 && failing(m)) for (;;) pause();  /* a caught signal returns from pause: still stuck */
    m->steps++;
    return fmi2OK;
}

/* the rest of the API, unsupported */
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[])
    { return fmi2Error; }
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[])
    { return fmi2Error; }
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[])
    { return fmi2Error; }
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[])
    { return fmi2Error; }
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[])
    { return fmi2Error; }
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[])
    { return fmi2Error; }
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) { return fmi2Error; }
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { return fmi2Error; }
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) { return fmi2Error; }
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) { return fmi2Error; }
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) { return fmi2Error; }
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) { return fmi2Error; }
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
    const fmi2ValueReference k[], size_t nk, const fmi2Real dk[], fmi2Real du[]) { return fmi2Error; }
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
    const fmi2Integer o[], const fmi2Real v[]) { return fmi2Error; }
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
    const fmi2Integer o[], fmi2Real v[]) { return fmi2Error; }
fmi2Status fmi2CancelStep(fmi2Component c) { return fmi2Error; }
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind k, fmi2Status *v) { return fmi2Error; }
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind k, fmi2Real *v) { return fmi2Error; }
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind k, fmi2Integer *v) { return fmi2Error; }
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind k, fmi2Boolean *v) { return fmi2Error; }
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind k, fmi2String *v) { return fmi2Error; }
"""


def model_description(identifier: str, guid: str, inputs: tuple[str, ...], outputs: tuple[str, ...]) -> str:
    vars_ = [f'    <ScalarVariable name="{escape(n)}" valueReference="{i}" causality="input" '
             f'variability="continuous"><Real start="0"/></ScalarVariable>' for i, n in enumerate(inputs)]
    vars_ += [f'    <ScalarVariable name="{escape(n)}" valueReference="{len(inputs) + i}" causality="output" '
              f'variability="continuous"><Real/></ScalarVariable>' for i, n in enumerate(outputs)]
    unknowns = "".join(f'<Unknown index="{len(inputs) + i + 1}"/>' for i in range(len(outputs)))
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="{identifier}" guid="{guid}" generationTool="tests/workflows/fmus.py"
    variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="{identifier}" canHandleVariableCommunicationStepSize="true"/>
  <DefaultExperiment stepSize="0.1"/>
  <ModelVariables>
{chr(10).join(vars_)}
  </ModelVariables>
  <ModelStructure>
    <Outputs>{unknowns}</Outputs>
    <InitialUnknowns>{unknowns}</InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
"""


def build_test_fmu(path: Path, *, mode: str = "none", fail_after: int = -1,
                   inputs: tuple[str, ...] = CONTROLLER_INPUT_NAMES, outputs: tuple[str, ...] = ACTION_NAMES,
                   with_binary: bool = True, xml_guid: str | None = None) -> Path:
    """Write ``path`` (.fmu): a constant-command controller FMU that fails as ``mode`` says.
    ``xml_guid`` puts another guid in modelDescription.xml than the binary's: fmi2Instantiate refuses it."""
    if mode not in MODES:
        raise ValueError(f"mode {mode!r} not in {MODES}")
    identifier = path.stem
    guid = f"{{ftdt-test-{identifier}-{mode}-{fail_after}}}"
    work = path.parent / f".{identifier}.build"
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    members = {"modelDescription.xml": model_description(identifier, xml_guid or guid, inputs, outputs).encode()}
    if with_binary:
        src = work / f"{identifier}.c"
        src.write_text(C_SOURCE % {"n_in": len(inputs), "n_out": len(outputs), "fail_after": fail_after,
                                   "mode": MODES.index(mode), "guid": guid})
        so = work / f"{identifier}.so"
        subprocess.run(["gcc", "-O1", "-shared", "-fPIC", "-w", f"-I{FMI_HEADERS}", str(src), "-o", str(so), "-lm"],
                       check=True, capture_output=True)
        members[f"binaries/{fmpy.platform}/{identifier}.so"] = so.read_bytes()
    with zipfile.ZipFile(path, "w") as zf:
        for name, data in members.items():
            zf.writestr(name, data)
    shutil.rmtree(work, ignore_errors=True)
    return path
