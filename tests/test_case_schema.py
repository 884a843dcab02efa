"""The case schema: every built-in case (discovered, so new cases are covered) declares each
parameter once with type, unit, default and description, loads under its schema, prints
its table with ``hybrid-uwx cases --describe``, and rejects values just outside each
declared bound with a message naming key and value."""
import importlib
import shutil
import subprocess
import sys
import tomllib
from importlib import resources

import pytest

from hybrid_uwx import load_case
from hybrid_uwx.errors import SchemaError, UserError
from hybrid_uwx.io.case import TYPES, _parse_schema, builtin_case_files, case_schema

EXE = [shutil.which("hybrid-uwx")] if shutil.which("hybrid-uwx") else [sys.executable, "-m", "hybrid_uwx.cli"]
CASES = list(builtin_case_files())


def _declarations(name):
    """{parameter: [file declaring it]} read straight from the TOML files."""
    folder = resources.files("hybrid_uwx.cases")
    table = tomllib.loads(folder.joinpath(f"{name}.toml").read_text())
    seen = {}
    for file in ["_common.toml"] + [f"_{i}.toml" for i in table.get("include", [])] + [f"{name}.toml"]:
        for key in tomllib.loads(folder.joinpath(file).read_text()).get("parameters", {}):
            seen.setdefault(key, []).append(file)
    return seen


@pytest.mark.parametrize("name", CASES)
def test_every_parameter_is_declared_once_with_type_unit_default_description(name):
    declared = _declarations(name)
    twice = {k: v for k, v in declared.items() if len(v) > 1}
    assert not twice
    _, schema = case_schema(name)
    assert sorted(schema) == sorted(declared)
    for p in schema.values():
        assert p.type in TYPES and p.unit and p.description.strip(), p


@pytest.mark.parametrize("name", CASES)
def test_builtin_case_loads_with_its_defaults(name):
    case = load_case(name)
    _, schema = case_schema(name)
    assert set(case.values) == set(schema)
    units = _units(name, case)
    for key, p in schema.items():
        expected = p.default if p.scaled is None else p.scaled * units[p.unit]
        assert case[key] == expected and type(case[key]) is TYPES[p.type], key


def _units(name, case):
    """The case module's units of its scaled defaults (none for a case without them)."""
    module = importlib.import_module(f"hybrid_uwx.cases.{case.setup}")
    return module.scales(case.values) if hasattr(module, "scales") else {}


@pytest.mark.parametrize("name", [n for n in CASES if n.startswith("undex")])
def test_undex_lengths_and_end_time_scale_with_the_charge_radius(name):
    """Hopkinson scaling of the defaults: with charge_mass alone changed, every scaled
    length grows as r0 (cube root of the mass) and the end time as r0 / c."""
    small, large = load_case(name), load_case(name, ["charge_mass=0.5"])
    ratio = (0.5 / 0.04) ** (1.0 / 3.0)
    _, schema = case_schema(name)
    scaled = [key for key, p in schema.items() if p.scaled is not None]
    assert "t_end" in scaled
    for key in scaled:
        assert large[key] == pytest.approx(ratio * small[key], rel=1e-12), key
    unscaled = [key for key in schema if key not in scaled + ["charge_mass"]]
    assert all(large[key] == small[key] for key in unscaled)


@pytest.mark.parametrize("name", CASES)
def test_describe_prints_one_row_per_parameter(name):
    proc = subprocess.run(EXE + ["cases", "--describe", name], capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 0, proc.stderr
    _, schema = case_schema(name)
    body = proc.stdout.split("\n\n")[1]
    rows = {line.split()[0]: line.split() for line in body.splitlines()[1:] if line.strip()}
    assert sorted(rows) == sorted(schema)
    for key, p in schema.items():
        assert rows[key][1] == p.type and rows[key][2] == p.unit
        if p.scaled is None:
            assert rows[key][3] == repr(p.default)
        else:  # "27.74 r0 (= 0.5001)": the multiple, its unit, then its value at the defaults
            assert float(rows[key][3]) == p.scaled and rows[key][4] in ("r0", "r0/c", "R0")
    scaled = [key for key, p in schema.items() if p.scaled is not None]
    if scaled:
        assert ("Scales with the case: " + ", ".join(scaled)) in proc.stdout


def test_describe_into_a_closed_pipe_ends_quietly():
    """``hybrid-uwx cases --describe NAME | head -0``: the reader is gone before the write."""
    proc = subprocess.Popen(EXE + ["cases", "--describe", CASES[0]], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE)
    proc.stdout.close()
    stderr = proc.stderr.read().decode()
    assert proc.wait(timeout=60) == 0 and stderr == "", stderr


def _outside(p):
    """(value, bound) pairs just outside each declared bound of a numeric parameter."""
    step = 1 if p.type == "int" else max(abs(v) for v in (p.min, p.max, p.min_exclusive,
                                                          p.max_exclusive, 1.0) if v is not None) * 1e-9
    out = []
    if p.min is not None:
        out.append(p.min - step)
    if p.max is not None:
        out.append(p.max + step)
    if p.min_exclusive is not None:
        out.append(p.min_exclusive)
    if p.max_exclusive is not None:
        out.append(p.max_exclusive)
    return [TYPES[p.type](v) for v in out]


@pytest.mark.parametrize("name", CASES)
def test_values_just_outside_each_declared_bound_are_rejected(name):
    _, schema = case_schema(name)
    tried = 0
    for key, p in schema.items():
        bad = _outside(p) if p.type in ("int", "float") else []
        if p.choices:
            bad.append("not-" + str(p.choices[0]))
        for value in bad:
            with pytest.raises(UserError) as err:
                load_case(name, {key: value})
            message = str(err.value)
            assert f"'{key}'" in message and repr(value) in message and "\n" not in message
            tried += 1
    assert tried >= 1


def test_a_user_case_file_equals_the_same_overrides(tmp_path):
    path = tmp_path / "mine.toml"
    path.write_text('case = "periodic-box"\ncells = 8\ncfl = 0.2\nwall_slip = "no-slip"\n')
    from_file = load_case(path)
    from_sets = load_case("periodic-box", ["cells=8", "cfl=0.2", "wall_slip=no-slip"])
    assert from_file.values == from_sets.values and from_file.digest() == from_sets.digest()
    # a Case object goes back in, with further overrides
    again = load_case(from_file, {"cells": 10})
    assert again["cells"] == 10 and again["cfl"] == 0.2


@pytest.mark.parametrize("spec, problem", [
    ({"type": "float", "default": 1.0, "description": "x"}, "lacks unit"),
    ({"type": "float", "unit": "m", "default": 1.0, "description": "x", "minimum": 0}, "minimum"),
    ({"type": "double", "unit": "m", "default": 1.0, "description": "x"}, "'double'"),
])
def test_a_malformed_declaration_is_a_schema_error(spec, problem):
    with pytest.raises(SchemaError, match=problem):
        _parse_schema({"parameters": {"x": spec}}, "test.toml")
