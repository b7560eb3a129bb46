"""Generate the model file's JSON Schema (models/schema.json) and the field table of its
reference page (docs/model-format.md, between the "fields:begin" and "fields:end" markers)
from the library's own tables: BB_SIM_FIELDS (each field's unit, range and json path, through
biobiped._core), the option table and tendon.h's ranges of the structures' parameters.

    PYTHONPATH=python python docs/gen_model_docs.py          # rewrite both files
    PYTHONPATH=python python docs/gen_model_docs.py --check  # exit 1 if either is stale

tests/python/test_model_file.py runs --check.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import sys

from biobiped import _core

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCHEMA = os.path.join(ROOT, "models", "schema.json")
DOC = os.path.join(ROOT, "docs", "model-format.md")
FORMAT = "biobiped-model/1"


def tendon_ranges():
    """tendon.h's BB_MAX_* and BB_MIN_LENGTH."""
    text = open(os.path.join(ROOT, "include", "biobiped", "tendon.h")).read()
    return {m.group(1): float(m.group(2))
            for m in re.finditer(r"#define (BB_M(?:AX|IN)_\w+) ([0-9.e+-]+)", text)}


def fields():
    meta = {name: (kind, rows, cols, unit, doc) for name, kind, rows, cols, unit, doc in
            _core.sim_fields()}
    out = []
    for name, rule, lo, hi, path in _core.sim_field_rules():
        kind, rows, cols, unit, doc = meta[name]
        out.append(dict(name=name, kind=kind, rows=rows, cols=cols, unit=unit, doc=doc,
                        rule=rule, lo=lo, hi=hi, json=path))
    return out


def options():
    out = {}
    for field, name, value, doc in _core.sim_options():
        out.setdefault(field, []).append(name)
    return out


FILE_NAMES = {("trunk_mode", "guide"): "vertical"}

#: Fields that a model file holds as its structure, not as a value at their path.
DERIVED = {"motor_mode": 'what the motor drives: {"structure": NAME} its joint\'s b-SEA or '
                         'u-SEA (sea), {"joint": NAME} the joint directly through the gear '
                         '(direct); a joint without a motor is none'}


def num(x):
    return int(x) if float(x).is_integer() and abs(x) < 1e15 else x


def bounds(f):
    """JSON Schema keywords of one element's range."""
    scaled = " x " in f["json"]
    rule, lo, hi = f["rule"], f["lo"], f["hi"]
    s = {"type": "number"}
    if rule == "any":
        s.update(minimum=-num(hi), maximum=num(hi))
        return s
    if rule in ("pos", "unit"):
        s["exclusiveMinimum"] = 0
        if not scaled and lo > 0:
            s["minimum"] = num(lo)
    else:
        s["minimum"] = 0
        if not scaled and lo > 0:
            s["anyOf"] = [{"const": 0}, {"minimum": num(lo)}]
    if not scaled:
        s["maximum"] = num(hi)
    return s


def describe(f):
    unit = f" [{f['unit']}]" if f["unit"] not in ("", "1") else ""
    return f"{f['doc']}{unit} (field {f['name']})"


def schema():
    fl = fields()
    opts = options()
    tr = tendon_ranges()
    length = {"type": "number", "exclusiveMinimum": 0, "maximum": num(tr["BB_MAX_LENGTH"])}
    point = {"type": "array", "items": {"type": "number", "minimum": -num(tr["BB_MAX_LENGTH"]),
                                        "maximum": num(tr["BB_MAX_LENGTH"])},
             "minItems": 2, "maxItems": 2}
    name = {"type": "string", "pattern": "^[A-Za-z0-9_-]{1,31}$"}
    angle = {"type": "number", "minimum": -tr["BB_MAX_REST_ANGLE"],
             "maximum": tr["BB_MAX_REST_ANGLE"]}
    k = {"type": "number", "minimum": 0, "maximum": num(tr["BB_MAX_STIFFNESS"])}
    defs = {
        "name": name,
        "point": point,
        "root": {"type": "object", "description": "The root body (the trunk), frame origin on "
                 "the hip axis.", "properties": {
                     "reach": dict(length, description="radius about the root's origin within "
                                   "which its points lie [m]")}},
        "leg": {"type": "object", "description": "A leg: a chain of segments from the root "
                "outward.", "properties": {
                    "name": {"$ref": "#/$defs/name"},
                    "attach": dict(point, description="the leg's first joint on the root, root "
                                   "frame [m]"),
                    "segments": {"type": "array", "minItems": 1,
                                 "items": {"$ref": "#/$defs/segment"}},
                    "structures": {"type": "array", "items": {"$ref": "#/$defs/structure"}},
                    "motors": {"type": "array", "items": {"$ref": "#/$defs/motor"}},
                    "postures": {"type": "object", "properties": {
                        "stretched": {"$ref": "#/$defs/posture"},
                        "bent": {"$ref": "#/$defs/posture"}},
                        "required": ["stretched", "bent"], "additionalProperties": False}},
                "required": ["name", "attach", "segments", "structures", "motors", "postures"]},
        "mirror_leg": {"type": "object", "description": "A leg declared as the mirror (a copy) "
                       "of another.", "properties": {
                           "name": {"$ref": "#/$defs/name"}, "mirror": {"$ref": "#/$defs/name"}},
                       "required": ["name", "mirror"], "additionalProperties": False},
        "segment": {"type": "object", "description": "A segment with its proximal joint; frame "
                    "origin on that joint, the segment along -y.", "properties": {
                        "name": {"$ref": "#/$defs/name"},
                        "reach": dict(length, description="radius about the segment's axis "
                                      "within which its points lie [m]; default: its length"),
                        "contacts": {"type": "object", "description": "contact points by name, "
                                     "segment frame [m]",
                                     "additionalProperties": {"$ref": "#/$defs/point"}},
                        "joint": {"$ref": "#/$defs/joint"}},
                    "required": ["name", "mass", "com", "inertia", "joint"]},
        "joint": {"type": "object", "description": "A hinge joint.", "properties": {
            "name": {"$ref": "#/$defs/name"}},
            "required": ["name", "limits", "damping", "coulomb"]},
        "structure": {"type": "object", "properties": {
            "name": {"$ref": "#/$defs/name"},
            "kind": {"enum": ["bsea", "usea", "passive", "biarticular"]},
            "joints": {"type": "array", "items": {"$ref": "#/$defs/name"}, "minItems": 1,
                       "maxItems": 2},
            "enabled": {"type": "boolean"},
            "k": dict(k, description="spring stiffness [N/m] (bsea: [N m/rad])"),
            "d": {"type": "number", "minimum": 0, "maximum": num(tr["BB_MAX_DAMPING"]),
                  "description": "b-SEA damping [N m s/rad]"},
            "r_m": {"type": "number", "exclusiveMinimum": 0, "maximum": num(tr["BB_MAX_PULLEY"]),
                    "description": "u-SEA pulley radius [m]"},
            "fixed": dict(point, description="point on the proximal body, frame of the first "
                          "joint spanned [m]"),
            "attach": dict(point, description="point on the distal body, frame of the last "
                           "joint spanned [m]"),
            "q0": {"description": "rest angle(s) [rad]", "oneOf": [
                angle, {"type": "array", "items": angle, "minItems": 2, "maxItems": 2}]}},
            "required": ["name", "kind", "joints", "k"],
            "additionalProperties": False,
            "allOf": [
                {"if": {"properties": {"kind": {"const": "bsea"}}},
                 "then": {"required": ["d"], "properties": {"r_m": False, "fixed": False,
                                                              "attach": False, "q0": False}}},
                {"if": {"properties": {"kind": {"const": "usea"}}},
                 "then": {"required": ["r_m", "fixed", "attach", "q0"],
                          "properties": {"d": False}}},
                {"if": {"properties": {"kind": {"const": "passive"}}},
                 "then": {"required": ["fixed", "attach", "q0"],
                          "properties": {"d": False, "r_m": False}}},
                {"if": {"properties": {"kind": {"const": "biarticular"}}},
                 "then": {"required": ["fixed", "attach", "q0"],
                          "properties": {"d": False, "r_m": False}}}]},
        "motor": {"type": "object", "description": "A geared DC motor; its constants are the "
                  "motor's own, the simulator reflects them through gear_ratio.", "properties": {
                      "name": {"$ref": "#/$defs/name"},
                      "drives": {"oneOf": [
                          {"type": "object", "properties": {"structure": {"$ref": "#/$defs/name"}},
                           "required": ["structure"], "additionalProperties": False},
                          {"type": "object", "properties": {"joint": {"$ref": "#/$defs/name"}},
                           "required": ["joint"], "additionalProperties": False}]},
                      "gear_ratio": {"type": "number", "exclusiveMinimum": 0, "maximum": 1e6}},
                  "required": ["name", "drives", "gear_ratio"]},
        "posture": {"type": "object", "description": "joint angles by joint name [rad]",
                    "additionalProperties": None},
    }
    top = {"format": {"const": FORMAT}, "name": {"type": "string", "maxLength": 255},
           "description": {"type": "string", "maxLength": 255}, "$schema": {"type": "string"},
           "root": {"$ref": "#/$defs/root"},
           "legs": {"type": "array", "minItems": 1, "items": {
               "oneOf": [{"$ref": "#/$defs/leg"}, {"$ref": "#/$defs/mirror_leg"}]}},
           "variants": {"type": "object", "description": "named overlays of the base model "
                        "(docs/model-format.md, Variants)",
                        "additionalProperties": {"type": "object"}}}
    required_top = ["format", "name", "root", "legs"]

    def target(f):
        """(properties dict, key, item?) where field f's bound goes."""
        path = f["json"].split(" x ")[0]
        path = re.sub(r"\[\d*\]", "[]", path)
        parts = path.split(".")
        if parts[0] in ("root",):
            return defs["root"], parts[1], False
        if parts[0] == "legs[]":
            rest = parts[1:]
            if rest[0] == "segments[]":
                if rest[1] == "joint":
                    key = rest[2]
                    if key.endswith("[]"):
                        return defs["joint"], key[:-2], True
                    return defs["joint"], key, False
                if rest[1] == "contacts":
                    return None, None, None  # points: #/$defs/point
                key = rest[1]
                if key.endswith("[]"):
                    return defs["segment"], key[:-2], True
                return defs["segment"], key, False
            if rest[0] == "motors[]":
                return defs["motor"], rest[1], False
            if rest[0] == "postures":
                return defs["posture"], "*", False
            return defs["leg"], rest[0], False
        if len(parts) == 1:
            return None, parts[0], False
        section = parts[0]
        defs.setdefault(section, {"type": "object", "properties": {}})
        return defs[section], parts[1], False

    top_fields = {}
    for f in fl:
        obj, key, item = target(f)
        if key is None:
            continue
        if f["name"] in DERIVED:  # not a value in the file: what its structure says
            obj["properties"][key]["description"] = DERIVED[f["name"]] + f" (field {f['name']})"
            continue
        if f["kind"] == "i":
            if f["name"] in opts:
                names = [FILE_NAMES.get((f["name"], o), o) for o in opts[f["name"]]]
                if f["name"] == "trunk_mode":
                    names += [n for n in ("planar", "boom") if n not in names]
                s = {"enum": names}
            elif f["lo"] == 0 and f["hi"] == 1:
                s = {"type": "boolean"}
            else:
                s = {"type": "integer", "minimum": num(f["lo"]), "maximum": num(f["hi"])}
        else:
            s = bounds(f)
            if item or (f["cols"] == 2 and f["rows"] == 1 and not f["json"].startswith("legs")):
                s = {"type": "array", "items": s, "minItems": 2, "maxItems": 2}
        s["description"] = describe(f)
        if obj is None:
            top_fields[key] = s
            required_top.append(key)
            continue
        props = obj.setdefault("properties", {})
        if key == "*":
            obj["additionalProperties"] = {k: v for k, v in s.items() if k != "description"}
            continue
        if key in props:
            old = {k: v for k, v in props[key].items() if k != "description"}
            new = {k: v for k, v in s.items() if k != "description"}
            assert old == new, (key, old, new)
            props[key]["description"] += "; " + s["description"]
            continue
        props[key] = s
        req = obj.setdefault("required", [])
        if key not in req and not (obj is defs["segment"] and key == "length"):
            req.append(key)
    defs["mirror_leg"]["properties"]["phase"] = defs["leg"]["properties"]["phase"]
    defs["root"]["required"].append("reach")
    for section in ("actuation", "joints", "control", "ground", "integrator", "metrics"):
        top[section] = {"$ref": f"#/$defs/{section}"}
        required_top.append(section)
    for d in defs.values():
        if d.get("type") == "object" and "additionalProperties" not in d:
            d["additionalProperties"] = False
    top.update(top_fields)
    return {"$schema": "https://json-schema.org/draft/2020-12/schema",
            "$id": "https://biobiped.invalid/model-format/1/schema.json",
            "title": "biobiped model file, format " + FORMAT,
            "description": "Generated by docs/gen_model_docs.py from BB_SIM_FIELDS; do not edit. "
                           "SI units, angles in radians (docs/model-format.md).",
            "type": "object", "properties": top, "required": required_top,
            "additionalProperties": False, "$defs": defs}


def rule_text(f):
    if f["name"] in DERIVED:
        return ('`{"structure": NAME}` (sea), `{"joint": NAME}` (direct); no motor object: '
                'none')
    unit = f" {f['unit']}" if f["unit"] not in ("", "1") else ""
    lo, hi = f"{f['lo']:g}", f"{f['hi']:g}"
    if f["kind"] == "i":
        if f["name"] in options():
            return "one of " + ", ".join(
                f"`{FILE_NAMES.get((f['name'], o), o)}`" for o in options()[f["name"]])
        if f["lo"] == 0 and f["hi"] == 1:
            return "true or false"
        return f"integer {f['lo']:.0f} to {f['hi']:.0f}"
    r = {"any": f"within ±{hi}{unit}",
         "pos": f"> 0" + (f", >= {lo}{unit}" if f["lo"] > 0 else "") + f", <= {hi}{unit}",
         "nonneg": f"0" + (f" or >= {lo}{unit}" if f["lo"] > 0 else " or more") + f", <= {hi}{unit}",
         "unit": f"in (0, 1], >= {lo}"}[f["rule"]]
    if " x " in f["json"]:
        r += " (the product)"
    return r


def table():
    rows = ["| JSON path | field | unit | valid range | meaning |", "| --- | --- | --- | --- | --- |"]
    for f in fields():
        rows.append(f"| `{f['json']}` | `{f['name']}` | {f['unit'] or '-'} | {rule_text(f)} | "
                    f"{f['doc'].replace('|', '/')} |")
    return "\n".join(rows)


def render_doc(old):
    begin, end = "<!-- fields:begin (docs/gen_model_docs.py) -->", "<!-- fields:end -->"
    a, b = old.index(begin) + len(begin), old.index(end)
    return old[:a] + "\n" + table() + "\n" + old[b:]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--check", action="store_true", help="exit 1 if a file is out of date")
    args = ap.parse_args(argv)
    new_schema = json.dumps(schema(), indent=2) + "\n"
    new_doc = render_doc(open(DOC, encoding="utf-8").read())
    stale = []
    for path, text in ((SCHEMA, new_schema), (DOC, new_doc)):
        old = open(path, encoding="utf-8").read() if os.path.exists(path) else ""
        if old != text:
            stale.append(os.path.relpath(path, ROOT))
            if not args.check:
                with open(path, "w", encoding="utf-8") as f:
                    f.write(text)
    if args.check and stale:
        print("out of date (run docs/gen_model_docs.py): " + ", ".join(stale))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
