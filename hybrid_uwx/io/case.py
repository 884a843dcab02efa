"""Cases: TOML files whose parameters are declared once, with type, unit, default, range.

A built-in case is ``hybrid_uwx/cases/<name>.toml``::

    name = "dambreak-2d"
    description = "one line"
    setup = "dambreak_2d"            # module in hybrid_uwx.cases with build(params)
    [defaults]                       # case defaults for the common parameters
    dx = 0.02
    t_end = 1.0
    [parameters.alpha]
    type = "float"                   # float | int | bool | str
    unit = "-"
    default = 0.1
    min = 0.0                        # inclusive bounds; min_exclusive / max_exclusive too
    max = 1.0
    description = "artificial viscosity coefficient"

A parameter with a length (unit "m") or a time (unit "s") may instead take a default that
scales with the case, under [scaled_defaults] (in the case file or an include)::

    [scaled_defaults]                # lengths in charge radii r0, times in r0 / c
    size = 27.74
    t_end = 10.0

The case module's ``scales(values)`` gives the length and time units ({"m": r0,
"s": r0 / c}) from the other parameters (the charge mass), and its ``SCALE_LABELS`` their
names where they are not r0 and r0/c (the bubble cases: R0 and R0 (rho/p_inf)^(1/2)); a
value the user sets stays absolute.  ``describe`` shows both the multiple and its value at the default charge.

Parameters every case has (dx, t_end, output and checkpoint cadence, ...) are declared in
``hybrid_uwx/cases/_common.toml``; a case may also ``include = ["sph"]`` to take the
parameter declarations of ``_sph.toml`` (files starting with "_" are such includes).  Each
parameter is declared exactly once; a case changes only its default, under [defaults].
A malformed declaration is the package's bug and raises ``SchemaError``.

A user's case file is flat: ``case = "<built-in name>"`` followed by ``key = value``
lines; ``--set key=value`` overrides either.  Every value is checked against the schema,
then against the common consistency rules and the case module's ``check(case)`` (a gauge
outside the domain, a spacing too coarse, ...); problems raise ``UserError`` with a
one-line message naming the key, the value and what is allowed.
"""
import difflib
import hashlib
import importlib
import math
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import tomli_w

from ..errors import SchemaError, UserError

TYPES = {"float": float, "int": int, "bool": bool, "str": str}
# what a scaled default multiplies, by the parameter's unit
SCALED_UNITS = {"m": "r0", "s": "r0/c"}
# what a parameter declaration may say; "type", "unit", "default", "description" are required
SPEC_REQUIRED = ("type", "unit", "default", "description")
SPEC_OPTIONAL = ("min", "max", "min_exclusive", "max_exclusive", "choices")


def _shown(value):
    """A value as the user wrote it in TOML (true, not True)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    return repr(value)


@dataclass(frozen=True)
class Parameter:
    """One declared case parameter."""

    name: str
    type: str
    unit: str
    default: object
    description: str
    min: float | None = None
    max: float | None = None
    min_exclusive: float | None = None
    max_exclusive: float | None = None
    choices: tuple | None = None
    scaled: float | None = None   # default = scaled x the case's unit of this length/time

    def allowed(self):
        """Human description of the allowed values."""
        if self.choices:
            return "one of " + ", ".join(repr(c) for c in self.choices)
        parts = []
        if self.min is not None:
            parts.append(f">= {self.min:g}")
        if self.min_exclusive is not None:
            parts.append(f"> {self.min_exclusive:g}")
        if self.max is not None:
            parts.append(f"<= {self.max:g}")
        if self.max_exclusive is not None:
            parts.append(f"< {self.max_exclusive:g}")
        kind = {"float": "a finite number", "int": "an integer", "bool": "true or false",
                "str": "a string"}[self.type]
        return kind + (" " + " and ".join(parts) if parts else "")

    def check(self, value, case_name):
        """The value converted to the declared type, or UserError."""
        def bad():
            return UserError(f"parameter '{self.name}' of case '{case_name}' = {_shown(value)} "
                             f"is not allowed: must be {self.allowed()}"
                             + (f" [{self.unit}]" if self.unit not in ("", "-") else ""))
        if self.type == "float":
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise bad()
            value = float(value)
            if not math.isfinite(value):
                raise bad()
        elif self.type == "int":
            if isinstance(value, bool):
                raise bad()
            if isinstance(value, float) and value.is_integer():
                value = int(value)
            if not isinstance(value, int):
                raise bad()
        elif self.type == "bool":
            if not isinstance(value, bool):
                raise bad()
        else:
            if not isinstance(value, str):
                raise bad()
        if self.choices and value not in self.choices:
            raise bad()
        if self.type in ("float", "int"):
            if ((self.min is not None and value < self.min)
                    or (self.max is not None and value > self.max)
                    or (self.min_exclusive is not None and value <= self.min_exclusive)
                    or (self.max_exclusive is not None and value >= self.max_exclusive)):
                raise bad()
        return value


@dataclass
class Case:
    """A resolved case: its name, schema and the value of every parameter."""

    name: str
    description: str
    setup: str
    schema: dict
    values: dict = field(default_factory=dict)

    def __getitem__(self, key):
        return self.values[key]

    def to_toml(self):
        return tomli_w.dumps({"case": self.name, **self.values})

    def digest(self):
        """SHA-256 of the resolved case (name and every value), for run records."""
        return hashlib.sha256(self.to_toml().encode()).hexdigest()

    def build(self):
        """Run the case's setup: returns (solver, gauges {name: (x, y, z)})."""
        module = importlib.import_module(f"hybrid_uwx.cases.{self.setup}")
        return module.build(self)


def _read_toml_text(text, where):
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise UserError(f"{where} is not valid TOML: {err}") from None


def _parse_schema(table, where):
    """Parameter declarations of one TOML table; a malformed declaration is a SchemaError
    (the package's own bug), never blamed on the user."""
    schema = {}
    for name, spec in table.get("parameters", {}).items():
        if not isinstance(spec, dict):
            raise SchemaError(f"{where}: parameter '{name}' must be a table [parameters.{name}]")
        missing = [k for k in SPEC_REQUIRED if k not in spec]
        unknown = [k for k in spec if k not in SPEC_REQUIRED + SPEC_OPTIONAL]
        if missing or unknown:
            raise SchemaError(f"{where}: parameter '{name}' "
                              + (f"lacks {', '.join(missing)}" if missing else "")
                              + ("; " if missing and unknown else "")
                              + (f"has unknown fields {', '.join(unknown)}" if unknown else ""))
        if spec["type"] not in TYPES:
            raise SchemaError(f"{where}: parameter '{name}' has type {spec['type']!r}; "
                              f"allowed are {', '.join(TYPES)}")
        schema[name] = Parameter(name=name, type=spec["type"], unit=spec["unit"],
                                 default=spec["default"], description=spec["description"],
                                 min=spec.get("min"), max=spec.get("max"),
                                 min_exclusive=spec.get("min_exclusive"),
                                 max_exclusive=spec.get("max_exclusive"),
                                 choices=tuple(spec["choices"]) if "choices" in spec else None)
    return schema


def builtin_case_files():
    """Name -> parsed TOML table of every built-in case (``hybrid_uwx/cases/*.toml`` not
    starting with "_")."""
    out = {}
    for entry in resources.files("hybrid_uwx.cases").iterdir():
        if entry.name.endswith(".toml") and not entry.name.startswith("_"):
            try:
                table = tomllib.loads(entry.read_text())
            except tomllib.TOMLDecodeError as err:
                raise SchemaError(f"built-in case file {entry.name} is not valid TOML: {err}") from None
            for key in ("name", "description", "setup"):
                if not isinstance(table.get(key), str):
                    raise SchemaError(f"built-in case file {entry.name} lacks {key} = \"...\"")
            out[table["name"]] = table
    return dict(sorted(out.items()))


def case_schema(name):
    """(table, schema) of the built-in case ``name``: the common parameters, those of its
    includes and its own, each declared exactly once, with the case's defaults applied."""
    cases = builtin_case_files()
    if name not in cases:
        close = difflib.get_close_matches(name, list(cases), n=1)
        hint = f" (did you mean '{close[0]}'?)" if close else ""
        raise UserError(f"unknown case '{name}'{hint}: built-in cases are {', '.join(cases)}")
    table = cases[name]
    folder = resources.files("hybrid_uwx.cases")
    schema = {}
    declared_in = {}
    sources = []
    for include in ["common"] + list(table.get("include", [])):
        entry = folder.joinpath(f"_{include}.toml")
        if not entry.is_file():
            raise SchemaError(f"{name}.toml includes '{include}' but _{include}.toml does not exist")
        source = tomllib.loads(entry.read_text())
        if "defaults" in source:
            raise SchemaError(f"_{include}.toml has a [defaults] table, which only a case file "
                              "may have (an include declares parameters and their defaults)")
        sources.append((source, f"_{include}.toml"))
    sources.append((table, f"{name}.toml"))
    for source, where in sources:
        for key, p in _parse_schema(source, where).items():
            if key in schema:
                raise SchemaError(f"{where}: parameter '{key}' is already declared in "
                                  f"{declared_in[key]}; set a case default under [defaults]")
            schema[key] = p
            declared_in[key] = where
    for key, value in table.get("defaults", {}).items():
        if key not in schema:
            raise SchemaError(f"{name}.toml: [defaults] sets '{key}', which no schema declares")
        schema[key] = Parameter(**{**schema[key].__dict__, "default": value})
    for source, where in sources:
        for key, multiple in source.get("scaled_defaults", {}).items():
            if key not in schema:
                raise SchemaError(f"{where}: [scaled_defaults] sets '{key}', which no schema "
                                  "declares")
            if schema[key].unit not in SCALED_UNITS or not (
                    isinstance(multiple, (int, float)) and multiple > 0):
                raise SchemaError(f"{where}: [scaled_defaults] {key} must be a positive number "
                                  f"and '{key}' a length or time (unit m or s)")
            schema[key] = Parameter(**{**schema[key].__dict__, "scaled": float(multiple)})
    for key, p in schema.items():
        if p.scaled is not None:
            continue
        try:
            p.check(p.default, name)
        except UserError as err:
            raise SchemaError(f"default of {declared_in[key]}: {err}") from None
    return table, schema


def parse_override(text):
    """'key=value' -> (key, value), the value read as a TOML value (numbers, true/false,
    quoted strings) or else taken as a bare string."""
    if "=" not in text:
        raise UserError(f"--set expects key=value, got {text!r}")
    key, raw = text.split("=", 1)
    key = key.strip()
    raw = raw.strip()
    if not key:
        raise UserError(f"--set expects key=value, got {text!r}")
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw
    return key, value


def _read_case_file(path):
    path = Path(path)
    if path.is_dir():
        raise UserError(f"case file '{path}' is a directory, not a TOML file")
    if not path.exists():
        raise UserError(f"case file '{path}' does not exist")
    try:
        data = path.read_bytes()
    except OSError as err:
        raise UserError(f"case file '{path}' cannot be read: {err.strerror}") from None
    if not data.strip():
        raise UserError(f"case file '{path}' is empty")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise UserError(f"case file '{path}' is not a text (UTF-8 TOML) file") from None
    if "\x00" in text:
        raise UserError(f"case file '{path}' is not a text (UTF-8 TOML) file")
    table = _read_toml_text(text, f"case file '{path}'")
    if "case" not in table or not isinstance(table["case"], str):
        raise UserError(f"case file '{path}' must name its case: add case = \"<name>\" "
                        "(see 'hybrid-uwx cases')")
    return table


def _is_file_reference(case):
    """A path to a user's case file, rather than a built-in case's name."""
    text = str(case)
    if isinstance(case, Path) or text.endswith(".toml") or "/" in text:
        return True
    return text not in builtin_case_files() and Path(text).exists()


def _check_common(case):
    """Consistency of the parameters every case has."""
    if case["min_dt"] >= case["t_end"]:
        raise UserError(f"parameter 'min_dt' = {case['min_dt']!r} must be less than "
                        f"t_end = {case['t_end']!r} [s]")


DEFAULT_CASE = "undex-axisym"  # what ``hybrid-uwx run`` runs without a case name


def load_case(case=DEFAULT_CASE, overrides=None):
    """Resolve a case: a built-in name, a TOML file or a ``Case``, plus overrides.

    ``overrides`` is a dict or a list of 'key=value' strings.  Every value is checked
    against the schema, then the common consistency rules and the case's own ``check``;
    returns a ``Case``.
    """
    values = {}
    if isinstance(case, Case):
        name = case.name
        values.update(case.values)
    elif _is_file_reference(case):
        table = _read_case_file(case)
        name = table.pop("case")
        values.update(table)
    else:
        name = str(case)
    ctable, schema = case_schema(name)
    if isinstance(overrides, dict):
        values.update(overrides)
    else:
        for item in overrides or []:
            key, value = parse_override(item)
            values[key] = value
    for key in values:
        if key not in schema:
            close = difflib.get_close_matches(str(key).lower(), list(schema), n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise UserError(f"unknown parameter '{key}' for case '{name}'{hint}: allowed are "
                            + ", ".join(sorted(schema)))
    module = importlib.import_module(f"hybrid_uwx.cases.{ctable['setup']}")
    resolved = {key: p.check(values.get(key, p.default), name) for key, p in schema.items()
                if p.scaled is None or key in values}
    _resolve_scaled(schema, resolved, module, name)
    result = Case(name=name, description=ctable["description"], setup=ctable["setup"],
                  schema=schema, values={key: resolved[key] for key in schema})
    _check_common(result)
    if hasattr(module, "check"):
        module.check(result)
    return result


def _resolve_scaled(schema, resolved, module, name):
    """Fill in the scaled defaults the user did not set, in the units ``module.scales``
    gives for the other values."""
    missing = [key for key, p in schema.items() if key not in resolved]
    if missing:
        units = module.scales(resolved)
        for key in missing:
            p = schema[key]
            resolved[key] = p.check(p.scaled * units[p.unit], name)


def describe(name):
    """Table of a case's parameters: name, type, unit, default, allowed, description."""
    table, schema = case_schema(name)
    rows = [("parameter", "type", "unit", "default", "allowed", "description")]
    scaled = [p for p in schema.values() if p.scaled is not None]
    if scaled:
        module = importlib.import_module(f"hybrid_uwx.cases.{table['setup']}")
        units = module.scales({k: p.default for k, p in schema.items() if p.scaled is None})
    for p in schema.values():
        default = repr(p.default)
        if p.scaled is not None:
            label = getattr(module, "SCALE_LABELS", SCALED_UNITS)[p.unit]
            default = f"{p.scaled:g} {label} (= {p.scaled * units[p.unit]:.4g})"
        rows.append((p.name, p.type, p.unit, default, p.allowed(),
                     " ".join(p.description.split())))
    widths = [max(len(str(r[k])) for r in rows) for k in range(5)]
    lines = [f"{name}: {table['description']}", ""]
    for r in rows:
        lines.append("  ".join(str(r[k]).ljust(widths[k]) for k in range(5)) + "  " + r[5])
    if scaled:
        lines += ["", "Scales with the case: " + ", ".join(p.name for p in scaled)
                  + " default to multiples of " + getattr(module, "SCALES_NOTE", "its units")
                  + "; the values in brackets are those at the defaults.  A value you set is "
                  "absolute."]
    return "\n".join(lines)
