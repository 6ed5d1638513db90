#!/usr/bin/env python3
"""The recording schema (docs/recording.schema.json) kept true to the IDL, and recordings
checked against it (docs/recording.md).

  recording_schema.py --write             rewrite the schema's per-type sample definitions
                                          ($defs) from idl/apiary_msgs.idl
  recording_schema.py --check-idl         exit 1 if the schema's $defs differ from the IDL
  recording_schema.py FILE.jsonl [--partial]
                                          validate every line of a recording (JSON Schema
                                          2020-12, python3-jsonschema); --partial: the last
                                          line may be cut (an interrupted recording)

Every field of an IDL type is required in its sample and no other is allowed: a double is a
number or null (a non-finite value), an integer type a non-negative integer, a sequence an
array of those. Exit 0 when everything holds; otherwise each problem is printed with the
line number, the field path and the rule, and the exit code is 1.
"""
import argparse
import json
import os
import re
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
IDL = os.path.join(ROOT, "idl", "apiary_msgs.idl")
SCHEMA = os.path.join(ROOT, "docs", "recording.schema.json")

INTEGER = {"octet", "unsigned long", "unsigned long long", "long", "long long", "unsigned short",
           "short"}


def field_schema(idl_type):
    m = re.fullmatch(r"sequence<\s*(.+?)\s*>", idl_type)
    if m:
        return {"type": "array", "items": field_schema(m.group(1))}
    if idl_type == "double" or idl_type == "float":
        return {"type": ["number", "null"]}
    if idl_type in INTEGER:
        return {"type": "integer", "minimum": 0} if not idl_type.startswith(("long", "short")) \
            else {"type": "integer"}
    if idl_type == "boolean":
        return {"type": "boolean"}
    if idl_type == "string":
        return {"type": "string"}
    raise SystemExit(f"recording_schema: {IDL}: type '{idl_type}' has no JSON rule here")


def idl_defs():
    text = re.sub(r"//[^\n]*", "", open(IDL).read())
    defs = {}
    for name, body in re.findall(r"struct\s+(\w+)\s*\{(.*?)\};", text, re.S):
        props = {}
        for decl in body.split(";"):
            decl = " ".join(decl.split())
            if not decl:
                continue
            t, field = decl.rsplit(" ", 1)
            props[field] = field_schema(t)
        defs[name] = {"type": "object", "required": list(props), "additionalProperties": False,
                      "properties": props}
    if not defs:
        raise SystemExit(f"recording_schema: no struct found in {IDL}")
    return defs


def sample_branch(schema):
    for b in schema["oneOf"]:
        if b["properties"]["record"].get("const") == "sample":
            return b
    raise SystemExit(f"recording_schema: {SCHEMA} has no sample record")


def with_defs(schema, defs):
    schema = dict(schema)
    schema["$defs"] = defs
    b = sample_branch(schema)
    b["properties"]["type"] = {"enum": list(defs)}
    b["allOf"] = [{"if": {"properties": {"type": {"const": n}}},
                   "then": {"properties": {"sample": {"$ref": f"#/$defs/{n}"}}}} for n in defs]
    return schema


def dumps(v, indent=0, width=100):
    """JSON with every object or array that fits on one line written on one line."""
    flat = json.dumps(v, ensure_ascii=False)
    if len(flat) + indent <= width or not isinstance(v, (dict, list)) or not v:
        return flat
    pad, inner = " " * indent, " " * (indent + 2)
    if isinstance(v, list):
        items = [inner + dumps(x, indent + 2, width) for x in v]
        return "[\n" + ",\n".join(items) + "\n" + pad + "]"
    items = [f"{inner}{json.dumps(k)}: {dumps(x, indent + 2, width)}" for k, x in v.items()]
    return "{\n" + ",\n".join(items) + "\n" + pad + "}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("recording", nargs="?")
    ap.add_argument("--write", action="store_true")
    ap.add_argument("--check-idl", action="store_true")
    ap.add_argument("--partial", action="store_true")
    a = ap.parse_args()
    schema = json.load(open(SCHEMA))
    want = with_defs(schema, idl_defs())
    if a.write:
        with open(SCHEMA, "w") as f:
            f.write(dumps(want) + "\n")
        print(f"recording_schema: wrote {len(want['$defs'])} sample types to {SCHEMA}")
        return 0
    if want != schema:
        print(f"recording_schema: {SCHEMA} differs from {IDL}: run scripts/recording_schema.py "
              "--write")
        return 1
    if a.check_idl:
        print(f"recording_schema: the schema's {len(schema['$defs'])} sample types match the IDL")
        return 0
    if not a.recording:
        ap.error("a recording (FILE.jsonl), --write or --check-idl")
    import jsonschema  # python3-jsonschema (scripts/debian-packages.txt)
    v = jsonschema.Draft202012Validator(schema)
    # The branch of each record kind, to name the field that is wrong (a failed oneOf only
    # says that no branch matched).
    resolver = jsonschema.RefResolver.from_schema(schema)
    branch = {b["properties"]["record"]["const"]: jsonschema.Draft202012Validator(b, resolver=resolver)
              for b in schema["oneOf"]}
    lines = open(a.recording).read().split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    elif a.partial and lines:
        lines.pop()  # the cut last line of an interrupted recording
    problems, kinds = 0, {}
    for n, line in enumerate(lines, 1):
        try:
            rec = json.loads(line)
        except ValueError as e:
            print(f"{a.recording}:{n}: not JSON: {e}")
            problems += 1
            continue
        errors = list(v.iter_errors(rec))
        if errors and isinstance(rec, dict) and rec.get("record") in branch:
            errors = list(branch[rec["record"]].iter_errors(rec)) or errors
        errors.sort(key=lambda e: [str(p) for p in e.absolute_path])
        for e in errors[:3]:
            path = "/".join(str(p) for p in e.absolute_path) or "(the record)"
            print(f"{a.recording}:{n}: {path}: {e.message}")
        problems += bool(errors)
        k = rec.get("type", rec.get("record")) if isinstance(rec, dict) else "?"
        kinds[k] = kinds.get(k, 0) + 1
    summary = ", ".join(f"{c} {k}" for k, c in sorted(kinds.items()))
    print(f"recording_schema: {len(lines)} lines, {problems} invalid ({summary})")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
