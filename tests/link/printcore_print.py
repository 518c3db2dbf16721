#!/usr/bin/python3
"""Prints a G-code file through Printrun's printcore to a serial port (zipfab's printcore test).

usage: printcore_print.py PORT GCODE_FILE TIMEOUT_S
Exit 0 when printcore finished the file, 2 when it never came online, 3 on timeout,
4 when printrun cannot be imported (run it with the system /usr/bin/python3).
"""
import sys
import time

try:
    from printrun.printcore import printcore
    from printrun import gcoder
except ImportError as e:
    print("cannot import printrun: %s" % e)
    sys.exit(4)


def main():
    port, path, timeout = sys.argv[1], sys.argv[2], float(sys.argv[3])
    with open(path) as f:
        lines = [line.rstrip("\n") for line in f]
    deadline = time.time() + timeout
    p = printcore(port, 115200)
    while not p.online and time.time() < deadline:
        time.sleep(0.05)
    if not p.online:
        print("printer never came online")
        p.disconnect()
        return 2
    p.startprint(gcoder.LightGCode(lines))
    while p.printing and time.time() < deadline:
        time.sleep(0.05)
    finished = not p.printing
    time.sleep(0.3)  # let the final "M110" go out and be answered
    p.disconnect()
    print("finished" if finished else "timeout")
    return 0 if finished else 3


if __name__ == "__main__":
    sys.exit(main())
