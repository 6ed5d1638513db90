#!/usr/bin/python3
"""docs/scenario.schema.json against the scenario loader (tests/scenario_schema.sh).

  scenario_schema.py FILE.yaml...             check scenario files against the schema
  scenario_schema.py check SCHEMA FILE...     the same with another schema
  scenario_schema.py selfcheck SCHEMA SRC     the schema is valid 2020-12; its keys, required
                                              keys and defaults are the loader's
  scenario_schema.py uncomment IN OUT         `apiary init`'s template with its commented
                                              optional keys uncommented (+ flight_path_deg)
  scenario_schema.py coverage SCHEMA FILE     FILE gives every key of the schema, each optional
                                              one with the schema's default
  scenario_schema.py mutants BASE DIR         broken variants of BASE: DIR/NAME.yaml, and
                                              DIR/NAME.token, a word both verdicts must name

YAML is read with the YAML 1.2 core schema's scalars (what yaml-cpp, the loader's parser,
does): 1e7 and 1.0e7 are numbers, yes/no/on/off are strings; PyYAML's default (YAML 1.1)
would read 1.0e7 as a string. A key given twice is refused, as the loader does.
"""
import json
import math
import os
import re
import sys

import jsonschema
import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
SCHEMA = os.path.join(HERE, "..", "docs", "scenario.schema.json")


class Yaml12Loader(yaml.SafeLoader):
    pass


Yaml12Loader.yaml_implicit_resolvers = {}
for tag, pattern, first in [
    ("tag:yaml.org,2002:null", r"^(?:~|null|Null|NULL|)$", ["~", "n", "N", ""]),
    ("tag:yaml.org,2002:bool", r"^(?:true|True|TRUE|false|False|FALSE)$", list("tTfF")),
    ("tag:yaml.org,2002:int", r"^(?:[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+)$", list("-+0123456789")),
    ("tag:yaml.org,2002:float",
     r"^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?"
     r"|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$", list("-+.0123456789")),
]:
    Yaml12Loader.add_implicit_resolver(tag, re.compile(pattern), first)


def _int(loader, node):
    text = loader.construct_scalar(node)
    if text.startswith("0o"):
        return int(text[2:], 8)
    return int(text, 16) if text.startswith("0x") else int(text)


def _float(loader, node):
    text = loader.construct_scalar(node).lower()
    if text.lstrip("+-") == ".inf":
        return -math.inf if text.startswith("-") else math.inf
    return math.nan if text == ".nan" else float(text)


def _mapping(loader, node):
    seen = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node)
        if key in seen:
            raise yaml.constructor.ConstructorError(
                None, None, f"{key} is given twice", key_node.start_mark)
        seen.add(key)
    return loader.construct_mapping(node)


Yaml12Loader.add_constructor("tag:yaml.org,2002:int", _int)
Yaml12Loader.add_constructor("tag:yaml.org,2002:float", _float)
Yaml12Loader.add_constructor("tag:yaml.org,2002:map", _mapping)


def load_yaml(path):
    with open(path, encoding="utf-8") as f:
        return yaml.load(f, Loader=Yaml12Loader)


def field(path):
    """A jsonschema path as the loader names fields: uavs[0].position_m."""
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out or "(document)"


def non_finite(value, path=()):
    if isinstance(value, float) and not math.isfinite(value):
        return [f"{field(path)}: {value} is not a JSON number (must be finite)"]
    if isinstance(value, dict):
        return [e for k, v in value.items() for e in non_finite(v, path + (k,))]
    if isinstance(value, list):
        return [e for i, v in enumerate(value) for e in non_finite(v, path + (i,))]
    return []


def problems(schema, path):
    """Every reason the schema refuses the file at path (empty: valid)."""
    try:
        doc = load_yaml(path)
    except yaml.YAMLError as e:
        return [f"not valid YAML: {e}".replace("\n", " ")]
    bad = non_finite(doc)
    validator = jsonschema.Draft202012Validator(schema)
    errors = sorted(validator.iter_errors(doc), key=lambda e: list(map(str, e.absolute_path)))
    return bad + [f"{field(e.absolute_path)}: {e.message}" for e in errors]


def check(schema_path, files):
    with open(schema_path, encoding="utf-8") as f:
        schema = json.load(f)
    ok = True
    for path in files:
        found = problems(schema, path)
        print(f"{path}: " + ("valid" if not found else "INVALID: " + "; ".join(found)))
        ok = ok and not found
    return 0 if ok else 1


# --- the loader's side -------------------------------------------------------------------

# The defaults the loader uses for every optional key (scenario_yaml.cpp: the fallbacks,
# taken from model.hpp / scenario.hpp's members except nonphysical.mode, which the loader
# sets to graded; roll from +-1.5707963267948966 rad, gamma_max from 1.5 rad).
LOADER_DEFAULTS = {
    "airframe.gravity_mps2": 9.81,
    "airframe.air_density_kgpm3": 1.29,
    "airframe.wing_area_m2": 21.5,
    "airframe.drag_coefficient": 0.08,
    "airframe.weight_n": 5000,
    "control_bounds.thrust_n": [1, 200000],
    "control_bounds.load_factor": [-10, 20],
    "control_bounds.roll_deg": [-90, 90],
    "constraints.formation_tolerance_m": 1,
    "uavs[].flight_path_deg": 0,
    "target.velocity": "free",
    "target.velocity_tolerance_mps": 1,
    "cptd.segments": 5,
    "cptd.dt_p_s": [1, 100],
    "cptd.substeps": 20,
    "cptd.max_step_s": 0.1,
    "cptd.reference_step_s": 0.0125,
    "objective.sigma1": 1e7,
    "objective.sigma2": 1e7,
    "objective.sigma3": 1e5,
    "objective.length_unit_m": 1000,
    "objective.velocity_weight_s": 10,
    "objective.model_limits.v_min_mps": 1,
    "objective.model_limits.gamma_max_deg": 1.5 * 180 / math.pi,
    "objective.nonphysical.mode": "graded",
    "objective.nonphysical.penalty": 1e15,
}

# The reader variable of each mapping in scenario_yaml.cpp's Parse, and its key path.
READERS = {"r": "", "a": "airframe", "b": "control_bounds", "c": "constraints", "u": "uavs[]",
           "target": "target", "k": "cptd", "o": "objective", "lim": "objective.model_limits",
           "np": "objective.nonphysical"}


def schema_keys(node, prefix=""):
    """{path: (subschema, required?)} for every key of the schema (uavs[] for list items)."""
    out = {}
    required = set(node.get("required", []))
    for key, sub in node.get("properties", {}).items():
        path = f"{prefix}.{key}" if prefix else key
        out[path] = (sub, key in required)
        if sub.get("type") == "object":
            out.update(schema_keys(sub, path))
        items = sub.get("items")
        if isinstance(items, dict) and items.get("type") == "object":
            out.update(schema_keys(items, path + "[]"))
    return out


def same(a, b):
    if isinstance(a, list) or isinstance(b, list):
        return (isinstance(a, list) and isinstance(b, list) and len(a) == len(b)
                and all(same(x, y) for x, y in zip(a, b)))
    if isinstance(a, str) or isinstance(b, str):
        return a == b
    return type(a) is not bool and type(b) is not bool and math.isclose(a, b, rel_tol=1e-12)


def selfcheck(schema_path, src):
    with open(schema_path, encoding="utf-8") as f:
        schema = json.load(f)
    errors = []
    try:
        jsonschema.Draft202012Validator.check_schema(schema)
    except jsonschema.SchemaError as e:
        errors.append(f"not a valid draft 2020-12 schema: {e.message}")
    keys = schema_keys(schema)

    # additionalProperties: false on every mapping (the loader refuses unknown keys).
    def closed(node, where):
        if node.get("type") == "object" and node.get("additionalProperties") is not False:
            errors.append(f"{where or '(root)'}: no additionalProperties: false")
        for key, sub in node.get("properties", {}).items():
            closed(sub, f"{where}.{key}" if where else key)
        if isinstance(node.get("items"), dict):
            closed(node["items"], where + "[]")
    closed(schema, "")

    # Every key has a description; the optional ones with a default have the loader's.
    for path, (sub, _) in keys.items():
        if not sub.get("description"):
            errors.append(f"{path}: no description")
    for path, value in LOADER_DEFAULTS.items():
        if path not in keys:
            errors.append(f"{path}: a loader default, not in the schema")
        elif "default" not in keys[path][0]:
            errors.append(f"{path}: no default in the schema (the loader's is {value!r})")
        elif not same(keys[path][0]["default"], value):
            errors.append(f"{path}: schema default {keys[path][0]['default']!r}, "
                          f"the loader's {value!r}")
    for path, (sub, _) in keys.items():
        if "default" in sub and path not in LOADER_DEFAULTS:
            errors.append(f"{path}: a schema default {sub['default']!r} the loader does not have")

    # The key sets and the required keys, as scenario_yaml.cpp reads them.
    with open(os.path.join(src, "common/yaml/src/scenario_yaml.cpp"), encoding="utf-8") as f:
        cpp = f.read()
    known = {}
    for var, body in re.findall(r"\b(\w+)\.Known\(\{(.*?)\}\)", cpp, re.S):
        if var not in READERS:
            errors.append(f"scenario_yaml.cpp: {var}.Known(...): a mapping this test does not know")
            continue
        prefix = READERS[var]
        known.update({(f"{prefix}.{k}" if prefix else k): var for k in re.findall(r'"(\w+)"', body)})
    if len(known) < 40:
        errors.append(f"scenario_yaml.cpp: only {len(known)} keys found in its Known() lists")
    for path in sorted(set(known) - set(keys)):
        errors.append(f"{path}: the loader knows it, the schema does not")
    for path in sorted(set(keys) - set(known)):
        errors.append(f"{path}: in the schema, not a key the loader knows")
    required = set()
    for var, key in re.findall(r'\b(\w+)\.(?:Str|Real|Int32|Map|SeqOfMaps|Node)\("(\w+)"\)', cpp):
        required.add(f"{READERS[var]}.{key}" if READERS.get(var) else key)
    for var, key in re.findall(r'\b(\w+)\.Reals\("(\w+)", \d+\)', cpp):
        required.add(f"{READERS[var]}.{key}" if READERS.get(var) else key)
    schema_required = {p for p, (_, req) in keys.items() if req}
    for path in sorted(required ^ schema_required):
        errors.append(f"{path}: required by the {'loader' if path in required else 'schema'} "
                      f"only")

    # docs/configuration.md's "(default X)" agree with the table too.
    with open(os.path.join(src, "docs/configuration.md"), encoding="utf-8") as f:
        docs = f.read()
    documented = 0
    for key, value in re.findall(r"^\| `([\w.\[\]]+)` \|.*?\(default (\[[^\]]*\]|[^\s():,]+)",
                                 docs, re.M):
        path = key.replace("[i]", "[]")
        if path not in LOADER_DEFAULTS:
            continue
        documented += 1
        got = yaml.load(value, Loader=Yaml12Loader)
        want = LOADER_DEFAULTS[path]
        if not (same(got, want) or (isinstance(want, float) and isinstance(got, (int, float))
                                    and math.isclose(got, want, rel_tol=1e-6))):
            errors.append(f"{path}: docs/configuration.md says default {value}, the loader's "
                          f"is {want!r}")
    if documented < 20:
        errors.append(f"docs/configuration.md: only {documented} defaults found")

    for e in errors:
        print("selfcheck: " + e)
    print(f"selfcheck: {len(keys)} keys, {len(schema_required)} required, "
          f"{len(LOADER_DEFAULTS)} defaults, {documented} documented defaults: "
          + ("ok" if not errors else f"{len(errors)} problems"))
    return 1 if errors else 0


def uncomment(src_path, out_path):
    with open(src_path, encoding="utf-8") as f:
        lines = f.read().splitlines()
    out = ["# yaml-language-server: $schema=../docs/scenario.schema.json"]
    n = 0
    for line in lines:
        m = re.match(r"^(\s*)# ?(\s*[A-Za-z_]\w*:(?:\s.*)?)$", line)
        if m:
            line, n = m.group(1) + m.group(2), n + 1
        out.append(line)
    text = "\n".join(out) + "\n"
    text, k = re.subn(r"(heading_deg: [-\d.]+)\}", r"\1, flight_path_deg: 0}", text)
    if n < 20 or k < 2:
        print(f"uncomment: only {n} commented keys and {k} UAVs found in {src_path}")
        return 1
    with open(out_path, "w", encoding="utf-8") as f:
        f.write(text)
    return 0


def coverage(schema_path, path):
    with open(schema_path, encoding="utf-8") as f:
        keys = schema_keys(json.load(f))
    doc = load_yaml(path)
    errors = []

    def values(node, prefix=""):
        if isinstance(node, dict):
            for k, v in node.items():
                p = f"{prefix}.{k}" if prefix else k
                yield p, v
                yield from values(v, p)
        elif isinstance(node, list) and node and all(isinstance(x, dict) for x in node):
            for x in node:
                yield from values(x, prefix + "[]")

    given = {}
    for p, v in values(doc):
        given.setdefault(p, []).append(v)
    for p in sorted(set(keys) - set(given)):
        errors.append(f"{p}: in the schema, not in {path}")
    for p, (sub, _) in sorted(keys.items()):
        if "default" in sub and p in given:
            for v in given[p]:
                # The template writes gamma_max_deg rounded (85.9437 for 1.5 rad).
                if not (same(v, sub["default"]) or (isinstance(v, (int, float)) and not
                        isinstance(v, bool) and math.isclose(v, sub["default"], rel_tol=1e-6))):
                    errors.append(f"{p}: the template's default {v!r}, the schema's "
                                  f"{sub['default']!r}")
    for e in errors:
        print("coverage: " + e)
    print(f"coverage: {path}: {len(given)} keys, {len(keys)} in the schema: "
          + ("ok" if not errors else f"{len(errors)} problems"))
    return 1 if errors else 0


# name: (what it breaks, [(old, new)] replacements on the base text, each old found once,
# a word both the loader's and the schema's verdicts must contain).
MUTANTS = {
    "unknown_top_key": ("unknown key", [("name: my_formation", "name: my_formation\ncolour: red")],
                        "colour"),
    "unknown_cptd_key": ("unknown key", [("  substeps: 20", "  substeps: 20\n  integrator: rk4")],
                         "integrator"),
    "typo_d_comm": ("typo'd key (also missing)", [("d_comm_m:", "d_com_m:")], "d_com_m"),
    "typo_gravity": ("typo'd optional key", [("gravity_mps2:", "gravity_mps:")], "gravity_mps"),
    "typo_uav_key": ("typo'd key in a UAV", [("speed_mps: 200, heading_deg: 90, flight_path_deg: 0}"
                                              "\n  - {id: 2",
                                              "speed_mps: 200, heading_dg: 90, flight_path_deg: 0}"
                                              "\n  - {id: 2")], "heading_dg"),
    "missing_name": ("missing required key", [("name: my_formation\n", "")], "name"),
    "missing_centre": ("missing required key", [(re.compile(r"^centre_uav: .*\n", re.M), "")],
                       "centre_uav"),
    "missing_d_safe": ("missing required key", [(re.compile(r"^  d_safe_m: .*\n", re.M), "")],
                       "d_safe_m"),
    "missing_speed": ("missing required key in a UAV", [("{id: 4, position_m: [15000, -20000, 2000]"
                                                         ", speed_mps: 200, ",
                                                         "{id: 4, position_m: [15000, -20000, "
                                                         "2000], ")], "speed_mps"),
    "type_d_safe": ("wrong type", [(re.compile(r"d_safe_m: \d+"), "d_safe_m: far")], "d_safe_m"),
    "type_segments": ("wrong type (a fraction for an integer)", [("segments: 5 ", "segments: 5.5 ")],
                      "segments"),
    "type_name": ("wrong type (a list for a string)", [("name: my_formation", "name: [a, b]")],
                  "name"),
    "type_nonphysical": ("wrong type (a string for a mapping)",
                         [(re.compile(r"  nonphysical:\n    mode: graded\n    penalty: .*\n"),
                           "  nonphysical: graded\n")], "nonphysical"),
    "type_position": ("wrong type in a list", [("position_m: [0, 0, 0]", "position_m: [0, zero, 0]")],
                      "position_m"),
    "length_position": ("list of wrong length", [("position_m: [0, 0, 0]", "position_m: [0, 0]")],
                        "position_m"),
    "length_thrust": ("list of wrong length", [("thrust_n: [1, 200000]", "thrust_n: [1, 200000, 3]")],
                      "thrust_n"),
    "length_dt_p": ("list of wrong length", [("dt_p_s: [1, 100]", "dt_p_s: [1]")], "dt_p_s"),
    "length_offset": ("list of wrong length", [("- [0, 0, 0]", "- [0, 0]")], "offsets_m"),
    "range_segments": ("outside a schema range", [("segments: 5 ", "segments: 0 ")], "segments"),
    "range_substeps": ("outside a schema range", [("substeps: 20", "substeps: 100001")], "substeps"),
    "range_max_step": ("outside a schema range", [("max_step_s: 0.1 ", "max_step_s: 11 ")],
                       "max_step_s"),
    "range_roll": ("outside a schema range", [("roll_deg: [-90, 90]", "roll_deg: [-90, 91]")],
                   "roll_deg"),
    "range_gamma_max": ("outside a schema range", [(re.compile(r"gamma_max_deg: [\d.]+"),
                                                    "gamma_max_deg: 90")], "gamma_max_deg"),
    "range_id": ("outside a schema range", [("{id: 1,", "{id: 0,")], "uavs[0].id"),
    "range_weight": ("outside a schema range", [("weight_n: 5000", "weight_n: -5")], "weight_n"),
    "range_heading": ("outside a schema range", [("{id: 2, position_m: [-15000, -20000, -2000], "
                                                  "speed_mps: 200, heading_deg: 90",
                                                  "{id: 2, position_m: [-15000, -20000, -2000], "
                                                  "speed_mps: 200, heading_deg: 4000")],
                      "heading_deg"),
    "range_speed": ("outside a schema range", [("{id: 5, position_m: [15000, -40000, 4000], "
                                                "speed_mps: 200",
                                                "{id: 5, position_m: [15000, -40000, 4000], "
                                                "speed_mps: 200000")], "speed_mps"),
    "range_velocity_tolerance": ("outside a schema range", [("velocity_tolerance_mps: 1 ",
                                                             "velocity_tolerance_mps: 0 ")],
                                 "velocity_tolerance_mps"),
    "range_sigma1": ("outside a schema range", [("sigma1: 1.0e7", "sigma1: -1.0e7")], "sigma1"),
    "range_position": ("outside a schema range", [("position_m: [0, 0, 0]", "position_m: [0, 0, 2e9]")],
                       "position_m"),
    "empty_name": ("outside a schema range (empty)", [("name: my_formation", 'name: ""')], "name"),
    "enum_velocity": ("bad enum", [("velocity: free ", "velocity: fixed ")], "velocity"),
    "enum_mode": ("bad enum", [("mode: graded", "mode: Graded")], "mode"),
    "not_finite": ("not a finite number", [("wing_area_m2: 21.5", "wing_area_m2: .inf")],
                   "wing_area_m2"),
}


def mutants(base_path, out_dir):
    with open(base_path, encoding="utf-8") as f:
        base = f.read()
    os.makedirs(out_dir, exist_ok=True)
    bad = 0
    for name, (_, edits, token) in MUTANTS.items():
        text = base
        for old, new in edits:
            if isinstance(old, str):
                count = text.count(old)
                text = text.replace(old, new)
            else:
                text, count = old.subn(new, text)
            if count != 1:
                print(f"mutants: {name}: {getattr(old, 'pattern', old)!r} found {count} times")
                bad += 1
        with open(os.path.join(out_dir, name + ".yaml"), "w", encoding="utf-8") as f:
            f.write(text)
        with open(os.path.join(out_dir, name + ".token"), "w", encoding="utf-8") as f:
            f.write(token + "\n")
    print(f"mutants: {len(MUTANTS)} files in {out_dir}")
    return 1 if bad else 0


def main(argv):
    if len(argv) >= 2 and argv[1] == "check":
        return check(argv[2], argv[3:])
    if len(argv) == 4 and argv[1] == "selfcheck":
        return selfcheck(argv[2], argv[3])
    if len(argv) == 4 and argv[1] == "uncomment":
        return uncomment(argv[2], argv[3])
    if len(argv) == 4 and argv[1] == "coverage":
        return coverage(argv[2], argv[3])
    if len(argv) == 4 and argv[1] == "mutants":
        return mutants(argv[2], argv[3])
    if len(argv) >= 2 and not argv[1].startswith("-") and argv[1] not in (
            "check", "selfcheck", "uncomment", "coverage", "mutants"):
        return check(SCHEMA, argv[1:])
    print(__doc__, file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv))
