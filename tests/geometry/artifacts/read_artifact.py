#!/usr/bin/python3
"""Reads an artifact with an independent reader and prints what it holds as JSON, for the C++
tests: `dxf FILE` (ezdxf: version, units, layers, polylines, lines, texts, audit errors),
`svg FILE` (xml.etree: the paths and texts of each layer group), `csv FILE` (the csv module).
Run it with /usr/bin/python3, where Debian's python3-ezdxf is."""
import csv
import json
import re
import sys
import xml.etree.ElementTree as ET


def read_dxf(path):
    import ezdxf
    doc = ezdxf.readfile(path)
    auditor = doc.audit()
    out = {
        "version": doc.dxfversion,
        "insunits": doc.header.get("$INSUNITS", None),
        "layers": {layer.dxf.name: {"color": layer.dxf.color, "linetype": layer.dxf.linetype}
                   for layer in doc.layers},
        "polylines": [], "texts": [], "lines": [],
        "audit_errors": len(auditor.errors),
    }
    msp = doc.modelspace()
    for entity in msp:
        kind = entity.dxftype()
        if kind == "POLYLINE":
            out["polylines"].append({
                "layer": entity.dxf.layer,
                "closed": entity.is_closed,
                "points": [[v.dxf.location.x, v.dxf.location.y] for v in entity.vertices],
            })
        elif kind == "TEXT":
            align = entity.dxf.get("align_point", entity.dxf.insert)
            out["texts"].append({"layer": entity.dxf.layer, "text": entity.dxf.text,
                                 "at": [align.x, align.y], "height": entity.dxf.height})
        elif kind == "LINE":
            out["lines"].append({"layer": entity.dxf.layer})
    return out


def read_svg(path):
    ns = {"svg": "http://www.w3.org/2000/svg"}
    root = ET.parse(path).getroot()
    out = {"width": root.get("width"), "height": root.get("height"), "groups": {}}
    for group in root.findall("svg:g", ns):
        paths = []
        for element in group.findall("svg:path", ns):
            points = [[float(x), float(y)]
                      for x, y in re.findall(r"[ML]([-0-9.]+),([-0-9.]+)", element.get("d"))]
            paths.append({"points": points, "closed": element.get("d").strip().endswith("Z")})
        texts = [{"text": t.text, "at": [float(t.get("x")), float(t.get("y"))]}
                 for t in group.findall("svg:text", ns)]
        out["groups"][group.get("id")] = {"paths": paths, "texts": texts}
    return out


def read_csv(path):
    with open(path, newline="") as f:
        return {"rows": list(csv.reader(f))}


if __name__ == "__main__":
    kind, path = sys.argv[1], sys.argv[2]
    print(json.dumps({"dxf": read_dxf, "svg": read_svg, "csv": read_csv}[kind](path)))
