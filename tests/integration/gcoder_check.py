#!/usr/bin/python3
"""Reads a G-code file with Printrun's gcoder (an independent parser) and prints JSON:
the number of layers it finds and its filament length. Run with the system interpreter:
Printrun's modules import only there."""
import json
import sys

from printrun import gcoder

with open(sys.argv[1]) as source:
    gcode = gcoder.GCode(source)
print(json.dumps({"layers": gcode.layers_count, "filament_mm": gcode.filament_length,
                  "xmin": gcode.xmin, "xmax": gcode.xmax, "ymin": gcode.ymin, "ymax": gcode.ymax}))
