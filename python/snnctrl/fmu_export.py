"""Export a scenario as FMI co-simulation FMUs (a controller and a plant).

One generic binary per kind (``snnctrl_controller``, ``snnctrl_plant``), built from the
same C++ core as :mod:`snnctrl._core` and shipped in ``snnctrl/fmu_binaries/``, serves
every scenario: the FMU carries the scenario's plain-text form
(:meth:`Scenario.to_text`) in ``resources/scenario.txt`` and its kind, method, default
seed and GUID in ``resources/fmu.txt``; the binary reads both at instantiation. The
``modelDescription.xml`` is generated here from the scenario's sizes and values.

The value references below mirror ``fmu/src/value_references.hpp``.
"""

import datetime
import os
import pathlib
import uuid
import zipfile
from xml.sax.saxutils import quoteattr

from . import _core
from .presets import load_scenario

#: Value references (``fmu/src/value_references.hpp``). Vectors: base reference; FMI 2
#: numbers the elements ``base + i``, FMI 3 uses one array variable.
VR = {
    "seed": 1, "N": 2, "max_spikes_per_step": 3,
    "lambda": 10, "mu": 11, "nu": 12, "delta": 13, "D_scale": 14, "Dbar_scale": 15,
    "voltage_noise": 16, "threshold_divisor": 17, "model_scale": 18,
    "spikes": 30, "active_fraction": 31,
    "A": 100, "B": 101, "C": 102, "Q": 103, "R": 104, "Qc": 105, "Rc": 106, "P0": 107, "x0": 108,
    "xhat0": 109, "Kc": 120, "time": 999,
    "z": 1000, "x_ref": 2000, "x_true": 3000, "u": 4000, "x_hat": 5000, "x": 6000,
}

#: Model identifiers (the binaries' names).
MODEL_IDENTIFIERS = {"controller": "snnctrl_controller", "plant": "snnctrl_plant"}

#: Methods a controller FMU can run.
FMU_METHODS = ("lqg", "lqr-msif", "snn-lqr-msif", "snn-msif+lqr", "lqr-sif")

_PLATFORM_DIR = {2: "linux64", 3: "x86_64-linux"}

# Scalar parameters of the controller: name, scenario-text key, type, when present, description.
_CONTROLLER_SCALARS = (
    ("N", "network.N", "int", "spiking", "number of neurons"),
    ("max_spikes_per_step", "network.max_spikes_per_step", "int", "spiking",
     "safety cap on spikes per internal step (0: the core default)"),
    ("lambda", "network.lambda", "real", "spiking", "leak rate of the filtered spike trains (1/s)"),
    ("mu", "network.mu", "real", "spiking", "quadratic spike cost"),
    ("nu", "network.nu", "real", "spiking", "linear spike cost"),
    ("delta", "estimator.delta", "real", "delta", "MSIF/SIF sliding boundary layer width"),
    ("D_scale", "network.D_scale", "real", "spiking", "standard deviation of the decoder D entries"),
    ("Dbar_scale", "network.Dbar_scale", "real", "spiking", "standard deviation of the decoder Dbar entries"),
    ("voltage_noise", "network.voltage_noise", "real", "spiking", "voltage noise density"),
    ("threshold_divisor", "network.threshold_divisor", "real", "spiking",
     "threshold T_i = (|G_i|^2 + nu lambda + mu lambda^2) / divisor"),
    ("model_scale", "estimator.model_scale", "real", "always",
     "model-mismatch fault: the estimator and network use model_scale * A"),
)

# FMI 3 array parameters: name, scenario-text key, description.
_CONTROLLER_MATRICES = (
    ("A", "A", "system matrix (the LQR design and, times model_scale, the estimator)"),
    ("B", "B", "input matrix"),
    ("C", "C", "measurement matrix"),
    ("Q", "Q", "process noise spectral density assumed by the estimator"),
    ("R", "R", "sensor noise covariance of one sample"),
    ("Qc", "Qc", "LQR state weight"),
    ("Rc", "Rc", "LQR input weight"),
    ("P0", "P0", "initial estimator covariance"),
    ("xhat0", "xhat0", "initial estimate"),
)
_PLANT_MATRICES = (
    ("A", "A", "true system matrix"),
    ("B", "B", "input matrix"),
    ("C", "C", "measurement matrix"),
    ("Q", "Q", "process noise spectral density"),
    ("R", "R", "sensor noise covariance of one sample"),
    ("x0", "x0", "initial true state"),
)


class _ScenarioText:
    """The fields of the core's scenario text that the XML needs."""

    def __init__(self, text):
        self.text = text
        self.fields = {}
        for line in text.splitlines():
            if not line or line.startswith("#"):
                continue
            key, _, rest = line.partition(" ")
            if key != "silencing":
                self.fields[key] = rest.split()

    def scalar(self, key):
        return self.fields[key][0]

    def matrix(self, key):
        tok = self.fields[key]
        rows, cols = int(tok[0]), int(tok[1])
        vals = [float(v) for v in tok[2:]]
        return rows, cols, vals  # column-major

    def reference0(self, nx):
        rows, cols, vals = self.matrix("x_ref")
        if rows == 0 or cols == 0:
            return [0.0] * nx
        return vals[:nx]


def _num(v):
    return repr(float(v))


def fmu_binary_dir():
    """Folder that holds the FMU binaries (``fmi2/`` and ``fmi3/`` sub-folders).

    ``SNNCTRL_FMU_BINARIES`` overrides the default, ``snnctrl/fmu_binaries`` next to the
    installed extension module (a CMake build with ``-DSNNCTRL_BUILD_FMU=ON`` puts them
    in ``<build>/fmu_binaries``).

    Returns
    -------
    pathlib.Path
    """
    env = os.environ.get("SNNCTRL_FMU_BINARIES")
    if env:
        return pathlib.Path(env)
    return pathlib.Path(_core.__file__).resolve().parent / "fmu_binaries"


def _binary(kind, fmi_version):
    path = fmu_binary_dir() / f"fmi{fmi_version}" / f"{MODEL_IDENTIFIERS[kind]}.so"
    if not path.is_file():
        raise FileNotFoundError(
            f"FMU binary not found: {path}. Install snnctrl with the FMU libraries (pip install . builds them, "
            f"SNNCTRL_BUILD_FMU=ON) or point SNNCTRL_FMU_BINARIES at a CMake build's fmu_binaries folder.")
    return path


class _Var:
    """One variable of the generated modelDescription.xml."""

    def __init__(self, name, vr, type_, causality, variability, description, start=None, initial=None, shape=()):
        self.name, self.vr, self.type, self.causality = name, vr, type_, causality
        self.variability, self.description, self.start, self.initial = variability, description, start, initial
        self.shape = tuple(shape)


def _variables(kind, method, sc, nx, nu, nz, seed, fmi_version):
    """The FMU's variables in XML order (FMI 3 arrays; FMI 2 splits them into scalars)."""
    spiking = method is not None and method.startswith("snn-")
    out = [_Var("seed", VR["seed"], "seed", "parameter", "fixed",
                "seed of the random streams " + ("(network noise, decoders, silencing, prediction noise)"
                                                 if kind == "controller" else "(plant and sensor noise)"),
                start=str(int(seed)), initial="exact")]
    matrices = _CONTROLLER_MATRICES if kind == "controller" else _PLANT_MATRICES
    if kind == "controller":
        true_state = not spiking and sc.scalar("feedback") == "true-state"
        for name, key, typ, when, desc in _CONTROLLER_SCALARS:
            if when == "spiking" and not spiking:
                continue
            if when == "delta" and method == "lqg":
                continue
            value = sc.scalar(key)
            start = str(int(float(value))) if typ == "int" else _num(value)
            out.append(_Var(name, VR[name], "int" if typ == "int" else "real", "parameter", "fixed", desc,
                            start=start, initial="exact"))
    if fmi_version == 3:
        for name, key, desc in matrices:
            rows, cols, vals = sc.matrix(key)
            shape = (rows,) if name in ("x0", "xhat0") else (rows, cols)
            out.append(_Var(name, VR[name], "real", "parameter", "fixed", desc,
                            start=" ".join(_num(v) for v in _row_major(rows, cols, vals)), initial="exact",
                            shape=shape))
        if kind == "controller":
            out.append(_Var("Kc", VR["Kc"], "real", "calculatedParameter", "fixed",
                            "LQR gain (u = -Kc (x_hat - x_ref) for the filter methods)", initial="calculated",
                            shape=(nu, nx)))
    if kind == "controller":
        out.append(_Var("z", VR["z"], "real", "input", "discrete",
                        "measurement z[k+1] of the plant at the end of the communication step",
                        start=["0.0"] * nz, shape=(nz,)))
        ref0 = sc.reference0(nx)
        out.append(_Var("x_ref", VR["x_ref"], "real", "input", "discrete",
                        "desired state x_ref[k] (held over the communication step; its value at initialisation is "
                        "the initial desired state)", start=[_num(v) for v in ref0], shape=(nx,)))
        if true_state:
            _, _, x0 = sc.matrix("x0")
            out.append(_Var("x_true", VR["x_true"], "real", "input", "discrete",
                            "true plant state (the scenario's feedback = \"true-state\": u = -Kc (x_true - x_ref))",
                            start=[_num(v) for v in x0], shape=(nx,)))
        out.append(_Var("u", VR["u"], "real", "output", "discrete", "control u[k], held by the plant over the step",
                        initial="calculated", shape=(nu,)))
        out.append(_Var("x_hat", VR["x_hat"], "real", "output", "discrete", "state estimate x_hat[k]",
                        initial="calculated", shape=(nx,)))
        if spiking:
            out.append(_Var("spikes", VR["spikes"], "int", "output", "discrete",
                            "number of spikes emitted in the last communication step", initial="calculated"))
            out.append(_Var("active_fraction", VR["active_fraction"], "real", "output", "discrete",
                            "share of the N neurons that spiked in the last communication step",
                            initial="calculated"))
    else:
        out.append(_Var("u", VR["u"], "real", "input", "discrete", "control u[k], held over the communication step",
                        start=["0.0"] * nu, shape=(nu,)))
        out.append(_Var("z", VR["z"], "real", "output", "discrete",
                        "measurement z[k] = C x[k] + v[k] (with the scenario's outliers)", initial="calculated",
                        shape=(nz,)))
        out.append(_Var("x", VR["x"], "real", "output", "discrete", "true state x[k]", initial="calculated",
                        shape=(nx,)))
    return out


def _row_major(rows, cols, colmajor):
    """FMI 3 array start values are listed in row-major order."""
    return [colmajor[j * rows + i] for i in range(rows) for j in range(cols)]


def _scalarise(variables):
    """FMI 2 view: vectors become name[1..n] scalars with consecutive references."""
    out = []
    for v in variables:
        if not v.shape:
            out.append(v)
            continue
        if len(v.shape) == 2 or v.causality == "calculatedParameter":
            continue  # matrices are FMI 3 only
        for i in range(v.shape[0]):
            start = v.start[i] if isinstance(v.start, list) else None
            out.append(_Var(f"{v.name}[{i + 1}]", v.vr + i, v.type, v.causality, v.variability,
                            f"{v.description}, element {i + 1}", start=start, initial=v.initial))
    return out


def _header(kind, method, sc_name, guid, fmi_version):
    what = f"{method} controller" if kind == "controller" else "plant (true dynamics, noise, faults)"
    from . import __version__

    now = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    attrs = {
        "fmiVersion": "2.0" if fmi_version == 2 else "3.0",
        "modelName": f"snnctrl {sc_name} {what}",
        ("guid" if fmi_version == 2 else "instantiationToken"): guid,
        "description": f"snnctrl {__version__}: scenario '{sc_name}', {what}",
        "generationTool": f"snnctrl {__version__}",
        "generationDateAndTime": now,
        "variableNamingConvention": "structured",
    }
    if fmi_version == 2:
        attrs["numberOfEventIndicators"] = "0"
    return " ".join(f"{k}={quoteattr(v)}" for k, v in attrs.items())


_LOG_CATEGORIES = (
    ("logStatusError", "errors: bad calls, bad values, failed steps (always logged)"),
    ("logStatusWarning", "warnings (always logged)"),
    ("logCalls", "a trace of the FMI calls (debug logging)"),
)


def _xml_fmi2(kind, method, sc, nx, nu, nz, dt, steps, guid, seed):
    variables = _scalarise(_variables(kind, method, sc, nx, nu, nz, seed, 2))
    ident = MODEL_IDENTIFIERS[kind]
    lines = ['<?xml version="1.0" encoding="UTF-8"?>',
             f"<fmiModelDescription {_header(kind, method, sc.scalar('name'), guid, 2)}>",
             f'  <CoSimulation modelIdentifier="{ident}" needsExecutionTool="false" '
             'canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" '
             'maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" '
             'canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" '
             'providesDirectionalDerivative="false"/>',
             "  <LogCategories>"]
    lines += [f'    <Category name="{n}" description={quoteattr(d)}/>' for n, d in _LOG_CATEGORIES]
    lines += ["  </LogCategories>",
              f'  <DefaultExperiment startTime="0.0" stopTime="{_num(steps * dt)}" stepSize="{_num(dt)}"/>',
              "  <ModelVariables>"]
    index = {}
    for i, v in enumerate(variables, start=1):
        index[v.name] = i
        attrs = [f"name={quoteattr(v.name)}", f'valueReference="{v.vr}"', f"description={quoteattr(v.description)}",
                 f'causality="{v.causality}"', f'variability="{v.variability}"']
        if v.initial and v.causality != "input":
            attrs.append(f'initial="{v.initial}"')
        typ = "Real" if v.type == "real" else "Integer"
        extra = ' min="0"' if v.type == "seed" else ""
        start = f" start={quoteattr(v.start)}" if v.start is not None else ""
        lines.append(f"    <!-- {i} --><ScalarVariable {' '.join(attrs)}><{typ}{start}{extra}/></ScalarVariable>")
    lines.append("  </ModelVariables>")
    outputs = [v for v in variables if v.causality == "output"]
    x_true = [index[v.name] for v in variables if v.name.startswith("x_true[")]
    lines += ["  <ModelStructure>", "    <Outputs>"]
    for v in outputs:
        deps = " ".join(map(str, x_true)) if (x_true and v.name.startswith("u[")) else ""
        lines.append(f'      <Unknown index="{index[v.name]}" dependencies="{deps}"/>')
    lines += ["    </Outputs>", "    <InitialUnknowns>"]
    for v in outputs:
        lines.append(f'      <Unknown index="{index[v.name]}"/>')
    lines += ["    </InitialUnknowns>", "  </ModelStructure>", "</fmiModelDescription>", ""]
    return "\n".join(lines)


def _xml_fmi3(kind, method, sc, nx, nu, nz, dt, steps, guid, seed):
    variables = _variables(kind, method, sc, nx, nu, nz, seed, 3)
    ident = MODEL_IDENTIFIERS[kind]
    lines = ['<?xml version="1.0" encoding="UTF-8"?>',
             f"<fmiModelDescription {_header(kind, method, sc.scalar('name'), guid, 3)}>",
             f'  <CoSimulation modelIdentifier="{ident}" needsExecutionTool="false" '
             'canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" '
             'providesDirectionalDerivatives="false" providesAdjointDerivatives="false" '
             'providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" '
             'maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" canReturnEarlyAfterIntermediateUpdate='
             '"false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>',
             "  <LogCategories>"]
    lines += [f'    <Category name="{n}" description={quoteattr(d)}/>' for n, d in _LOG_CATEGORIES]
    lines += ["  </LogCategories>",
              f'  <DefaultExperiment startTime="0.0" stopTime="{_num(steps * dt)}" stepSize="{_num(dt)}"/>',
              "  <ModelVariables>",
              '    <Float64 name="time" valueReference="999" causality="independent" variability="continuous" '
              'description="simulation time"/>']
    for v in variables:
        tag = {"real": "Float64", "int": "Int32", "seed": "UInt64"}[v.type]
        attrs = [f"name={quoteattr(v.name)}", f'valueReference="{v.vr}"', f"description={quoteattr(v.description)}",
                 f'causality="{v.causality}"', f'variability="{v.variability}"']
        if v.initial and v.causality != "input":
            attrs.append(f'initial="{v.initial}"')
        if v.start is not None:
            start = " ".join(v.start) if isinstance(v.start, list) else v.start
            attrs.append(f"start={quoteattr(start)}")
        if not v.shape:
            lines.append(f"    <{tag} {' '.join(attrs)}/>")
        else:
            dims = "".join(f'<Dimension start="{n}"/>' for n in v.shape)
            lines.append(f"    <{tag} {' '.join(attrs)}>{dims}</{tag}>")
    lines.append("  </ModelVariables>")
    vr_true = [str(VR["x_true"])] if any(v.name == "x_true" for v in variables) else []
    lines.append("  <ModelStructure>")
    for v in variables:
        if v.causality == "output":
            deps = " ".join(vr_true) if v.name == "u" else ""
            lines.append(f'    <Output valueReference="{v.vr}" dependencies="{deps}"/>')
    for v in variables:
        if v.causality in ("output", "calculatedParameter"):
            lines.append(f'    <InitialUnknown valueReference="{v.vr}"/>')
    lines += ["  </ModelStructure>", "</fmiModelDescription>", ""]
    return "\n".join(lines)


def export_fmu(scenario, path, method="snn-lqr-msif", plant=False, fmi_version=2, seed=0):
    """Write a co-simulation FMU of a scenario's controller or plant.

    Parameters
    ----------
    scenario : str, pathlib.Path or Scenario
        Preset name, TOML path or scenario object.
    path : str or pathlib.Path
        The ``.fmu`` file to write.
    method : str, optional
        Controller method (one of :data:`FMU_METHODS`); ignored for the plant.
    plant : bool, optional
        Export the plant (true dynamics, process and sensor noise, outliers) instead
        of the controller.
    fmi_version : {2, 3}, optional
        FMI 2.0 (scalar variables) or FMI 3.0 (array variables, matrices as arrays).
    seed : int, optional
        Start value of the FMU's ``seed`` parameter.

    Returns
    -------
    pathlib.Path
        The written file.

    Raises
    ------
    ValueError
        On a bad method, FMI version or seed.
    FileNotFoundError
        When the FMU binaries are not installed.
    """
    sc_obj = load_scenario(scenario)
    if fmi_version not in (2, 3):
        raise ValueError(f"fmi_version: must be 2 or 3, got {fmi_version!r}")
    limit = 2**31 if fmi_version == 2 else 2**64
    if not isinstance(seed, int) or isinstance(seed, bool) or not 0 <= seed < limit:
        raise ValueError(f"seed: must be an integer in [0, {limit}) for FMI {fmi_version}, got {seed!r}")
    kind = "plant" if plant else "controller"
    if kind == "controller" and method not in FMU_METHODS:
        raise ValueError(f"method: unknown method {method!r} (known: {', '.join(FMU_METHODS)})")
    text = sc_obj.to_text()
    sc = _ScenarioText(text)
    core = sc_obj._core
    nx, nu, nz = core.nx, core.nu, core.nz
    if max(nx, nu, nz) > 1000:
        raise ValueError("scenario: the FMUs support at most 1000 states, inputs and measurements")
    guid = "{" + str(uuid.uuid4()) + "}"
    binary = _binary(kind, fmi_version)
    meth = method if kind == "controller" else None
    build = _xml_fmi2 if fmi_version == 2 else _xml_fmi3
    xml = build(kind, meth, sc, nx, nu, nz, core.dt, core.steps, guid, seed)
    config = ["# snnctrl FMU resources", "format 1", f"kind {kind}", f"fmi {fmi_version}", f"guid {guid}",
              f"seed {int(seed)}"]
    if kind == "controller":
        config.append(f"method {method}")
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    ident = MODEL_IDENTIFIERS[kind]
    tmp = path.with_name(path.name + ".tmp")
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as zf:
        zf.writestr("modelDescription.xml", xml)
        zf.write(binary, f"binaries/{_PLATFORM_DIR[fmi_version]}/{ident}.so")
        zf.writestr("resources/scenario.txt", text)
        zf.writestr("resources/fmu.txt", "\n".join(config) + "\n")
        licence = fmu_binary_dir() / "LICENSE-fmi-headers.txt"
        if licence.is_file():
            zf.write(licence, "documentation/licenses/LICENSE-fmi-headers.txt")
    os.replace(tmp, path)
    return path
