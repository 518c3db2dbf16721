#!/usr/bin/python3
"""Writes the fuzz targets' seed corpora (tests/fuzz/corpus/<target>/) from the project's own
tests, examples, profiles and docs, and from G-code the reference slicers make of an example
part. Run from the repository root after a build (it uses build/tools/zipfab); the output is
committed, and crashes the fuzzers find are added beside it by tools/fuzz."""
import hashlib
import json
import os
import pathlib
import re
import subprocess
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[2]
CORPUS = ROOT / "tests/fuzz/corpus"
MAX_SEED = 16384


def put(target, data, name=None):
    if isinstance(data, str):
        data = data.encode()
    data = data[:MAX_SEED]
    d = CORPUS / target
    d.mkdir(parents=True, exist_ok=True)
    name = name or hashlib.sha1(data).hexdigest()[:16]
    (d / name).write_bytes(data)


def requests():
    """Request lines: the protocol document's examples and every method with good params."""
    lines = []
    for line in (ROOT / "docs/control-protocol.md").read_text().splitlines():
        m = re.search(r"→ (\{.*\})\s*$", line)
        if m:
            lines.append(m.group(1))
    calls = [
        ("daemon.info", {}), ("printers.list", {}), ("printer.status", {"printer": "mk4"}),
        ("job.list", {"active": True}), ("job.get", {"job": 1, "events": True}),
        ("job.pause", {"printer": "mk4"}), ("job.resume", {"job": 1, "confirm": "mesh-placed"}),
        ("job.resume", {"confirm": "bed-cleared"}), ("job.cancel", {"job": "1"}),
        ("events.subscribe", {"job": 1}),
        ("job.submit", {"printer": "mk4", "path": "/etc/hostname", "kind": "gcode"}),
        ("job.submit", {"printer": "mk4", "content_base64": "RzI4Ck0xMDQgUzAK",
                        "file_name": "a.gcode", "name": "fuzz", "set": ["layer_height=0.2"],
                        "mesh": "fiberglass-screen-0.3", "material": "pla"}),
    ]
    for i, (method, params) in enumerate(calls):
        lines.append(json.dumps({"jsonrpc": "2.0", "id": i, "method": method, "params": params}))
    return lines


def control_socket():
    lines = requests()
    for line in lines:
        put("fuzz_control_socket", line + "\n")
    put("fuzz_control_socket", "\n".join(lines) + "\n", "all-methods")
    for text in ['{"jsonrpc":"2.0","id":1e400,"method":"job.list"}\n',
                 '{"jsonrpc":"2.0","id":1,"method":"job.get","params":{"job":18446744073709551615}}\n',
                 "[" * 70 + "]" * 70 + "\n", '{"jsonrpc":"2.0","method":"job.list"}\r\n\r\n',
                 '{"jsonrpc":"2.0","id":"x","method":"' + "m" * 300 + '"}\n']:
        put("fuzz_control_socket", text)


REPLIES = [
    "start", "echo:Marlin 2.1.2", "FIRMWARE_NAME:Marlin 2.1.2 (Github) SOURCE_CODE_URL:github.com/"
    "MarlinFirmware/Marlin PROTOCOL_VERSION:1.0 MACHINE_TYPE:3D Printer EXTRUDER_COUNT:1",
    "Cap:AUTOREPORT_TEMP:1", "Cap:EMERGENCY_PARSER:1", "Cap:ADVANCED_OK:1", "ok", "ok N12 P15 B3",
    "ok T:210.00 /210.00 B:60.00 /60.00 @:127 B@:0", " T:150.12 /210.00 B:60.00 /60.00 @:127 B@:0 W:?",
    "Resend: 12", "rs N12", "Error:checksum mismatch, Last Line: 11", "Error:Line Number is not "
    "Last Line Number+1, Last Line: 10", "echo:busy: processing", "echo:busy: paused for user",
    "X:10.00 Y:20.00 Z:0.30 E:1.23 Count X:800 Y:1600 Z:120", "//action:pause", "//action:resume",
    "//action:cancel", "//action:prompt_begin Mesh placed?", "//action:prompt_button Continue",
    "//action:prompt_show", "Error:Thermal Runaway, system stopped! Heater_ID: 0",
    "Error:Printer halted. kill() called!", "wait", "echo:Unknown command: \"M999\"",
    "T:20.5/200.0 B:21.0/60", "ok\r", "!! Shutdown due to MCU error", "// Klipper state: Ready",
]


def printer_reply():
    for reply in REPLIES:
        put("fuzz_printer_reply", reply + "\n")
    put("fuzz_printer_reply", "\n".join(REPLIES) + "\n", "all-replies")


def streamer_replies():
    """Byte 0: window (bits 0-1), fuzzed handshake (bit 2), ADVANCED_OK behind (bit 3)."""
    marlin = ["", "FIRMWARE_NAME:Marlin 2.1.2\nCap:AUTOREPORT_TEMP:1\nCap:ADVANCED_OK:0\nok\n"]
    for window in (0, 1, 2):
        put("fuzz_streamer_replies", bytes([window | 4]) + "\x1e".join(marlin).encode())
        put("fuzz_streamer_replies", bytes([window | 8]) + b"ok\n", f"sane-handshake-{window}")
    credit = ["", "FIRMWARE_NAME:Marlin 2.1.2\nCap:ADVANCED_OK:1\nok\n"] + \
        [f"ok N{n} P15 B3\n" for n in range(1, 12)]
    put("fuzz_streamer_replies", bytes([2 | 4 | 8]) + "\x1e".join(credit).encode(), "credit")
    faults = ["", "FIRMWARE_NAME:Marlin\nok\n", "ok\n", "Error:checksum mismatch, Last Line: 1\n"
              "Resend: 2\nok\n", "ok\n", "echo:busy: processing\n", "ok\n", "ok\nok\n",
              "T:200.0 /210.0 B:60.0 /60.0\n", "start\n", "ok\n", "//action:pause\nok\n",
              "Resend: 99\nok\n", "rs N1\n", "X:0.00 Y:200.00 Z:20.90 E:0.00 Count X:0\nok\n",
              "Error:Thermal Runaway, system stopped! Heater_ID: 0\n"]
    put("fuzz_streamer_replies", bytes([1 | 4]) + "\x1e".join(faults).encode(), "faults")
    put("fuzz_streamer_replies", bytes([1]) + "\x1e".join(faults[2:]).encode(), "faults-printing")


def slice_gcode(work):
    """G-code of an example part from zipfab, PrusaSlicer and CuraEngine (matched anchors)."""
    part = ROOT / "examples/parts/box-20x10x3.stl"
    anchors = ROOT.parent / "shared/anchors"
    out = {}
    zipfab = ROOT / "build/tools/zipfab"
    subprocess.run([str(zipfab), "slice", str(part), "--printer", "prusa-mk4", "--material", "pla",
                    "--mesh", "fiberglass-screen-0.3", "-q", "-o", str(work / "z")], check=True)
    out["zipfab"] = (work / "z/box-20x10x3.gcode").read_text()
    subprocess.run(["prusa-slicer", "--datadir", str(work / "pd"), "--load",
                    str(anchors / "prusa_anchor.ini"), "--export-gcode", "-o",
                    str(work / "p.gcode"), str(part)], check=True, capture_output=True)
    out["prusaslicer"] = (work / "p.gcode").read_text()
    subprocess.run(["CuraEngine", "slice", "-j", str(anchors / "cura_anchor.resolved.def.json"),
                    "-l", str(part), "-o", str(work / "c.gcode")], check=True, capture_output=True)
    out["cura"] = (work / "c.gcode").read_text()
    return out


def pieces(text):
    """The head, the first layer changes and the tail of a G-code file, each under MAX_SEED."""
    lines = text.splitlines(keepends=True)
    yield "".join(lines[:150])
    starts = [i for i, l in enumerate(lines) if l.startswith((";LAYER:", ";LAYER_CHANGE"))]
    for start in starts[:4]:
        yield "".join(lines[max(0, start - 20):start + 60])
    yield "".join(lines[-120:])


def gcode(work):
    for slicer, text in slice_gcode(work).items():
        for i, piece in enumerate(pieces(text)):
            put("fuzz_gcode_reader", piece, f"{slicer}-{i}")
            # Embedder: byte 0 = choice (after_layer, no gap), byte 1 = layer 1.
            put("fuzz_mesh_embedder", b"\x01\x01" + piece.encode(), f"{slicer}-{i}")
        small = "".join(text.splitlines(keepends=True)[:400])
        put("fuzz_mesh_embedder", b"\x03\x00" + small.encode(), f"{slicer}-gap")


def stl():
    for part in sorted((ROOT / "examples/parts").glob("*.stl")):
        put("fuzz_stl_reader", part.read_bytes(), part.stem)
    put("fuzz_stl_reader", """solid t
facet normal 0 0 1
 outer loop
  vertex 0 0 0
  vertex 1 0 0
  vertex 0 1 0
 endloop
endfacet
endsolid t
""", "ascii-triangle")


def yaml_files():
    for path in sorted((ROOT / "examples").glob("*.yaml")) + \
            sorted((ROOT / "tests/daemon_e2e/data").glob("*.yaml")):
        put("fuzz_design_yaml", path.read_bytes(), path.stem)
    groups = {"printers": 0, "materials": 1, "meshes": 2}
    for folder, group in groups.items():
        for path in sorted((ROOT / "profiles" / folder).glob("*.yaml")):
            put("fuzz_profile_yaml", bytes([group]) + path.read_bytes(), f"{folder}-{path.stem}")
    put("fuzz_daemon_config", (ROOT / "daemon/systemd/zipfabd.yaml").read_bytes(), "example")
    put("fuzz_daemon_config", """state_dir: /tmp/z
socket: /tmp/z/sock
group: ""
log_level: debug
printers:
  - name: mk4
    port: usb:CZPX1234
    profile: prusa-mk4
    material: pla
    mesh: fiberglass-screen-0.3
    set: [layer_height=0.2]
    reply_timeout_s: 6
    window: credit
  - name: sim
    port: sim
    profile: generic-marlin
    material: pla
    sim: {time_scale: 0.05, heat_time_scale: 0.05}
""", "two-printers")
    put("fuzz_daemon_config", """state_dir: /tmp/zipfab-fuzz
socket: /tmp/zipfab-fuzz.sock
http:
  listen: [127.0.0.1:8090, "[::1]:0"]
  trust_loopback: true
  api_keys: keys
printers:
  - {name: sim, port: sim, profile: generic-marlin, material: pla}
""", "http")


def journal(work):
    """A real journal: zipfabd prints the box with a mesh pause on its simulated printer."""
    state = work / "state"
    config = work / "zipfabd.yaml"
    sock = work / "sock"
    config.write_text(f"state_dir: {state}\nsocket: {sock}\ngroup: \"\"\nlog_level: warn\n"
                      "printers:\n  - name: sim1\n    port: sim\n    profile: prusa-mk4\n"
                      "    material: pla\n    sim: {time_scale: 0, heat_time_scale: 0}\n")
    daemon = subprocess.Popen([str(ROOT / "build/daemon/zipfabd"), "--config", str(config)])
    env = dict(os.environ, ZIPFAB_SOCKET=str(sock))
    zipfab = str(ROOT / "build/tools/zipfab")
    try:
        import time
        for _ in range(200):
            if sock.exists():
                break
            time.sleep(0.05)
        part = ROOT / "examples/parts/box-20x10x3.stl"
        subprocess.run([zipfab, "submit", str(part), "--printer", "sim1", "--mesh",
                        "fiberglass-screen-0.3", "--follow", "--yes"], env=env, check=True,
                       capture_output=True, timeout=300)
    finally:
        daemon.terminate()
        daemon.wait()
        subprocess.run(["pkill", "-f", str(state)], check=False)
    job = state / "jobs/000001"
    events = (job / "events.jsonl").read_bytes()
    progress = (job / "progress").read_bytes()
    put("fuzz_journal", bytes([len(progress)]) + progress + events, "printed-with-pause")
    put("fuzz_journal", b"\x00" + events, "no-progress")
    lines = events.splitlines(keepends=True)
    put("fuzz_journal", b"\x00" + b"".join(lines[:4]) + b"{not json}\n" + b"".join(lines[4:8]),
        "damaged-middle")


def multipart_form():
    """Upload bodies: PrusaSlicer's form (curl's MIME), a browser's, and broken ones."""
    b = "------------------------a1b2c3d4e5f6"
    typ = f"multipart/form-data; boundary={b}\n"
    gcode = "G28\r\nG1 Z0.3\r\nG1 X10 Y10 E1\r\nM601\r\n"
    curl = (f"--{b}\r\nContent-Disposition: form-data; name=\"print\"\r\n\r\ntrue\r\n"
            f"--{b}\r\nContent-Disposition: form-data; name=\"path\"\r\n\r\n\r\n"
            f"--{b}\r\nContent-Disposition: form-data; name=\"file\"; filename=\"box.gcode\"\r\n"
            f"Content-Type: application/octet-stream\r\n\r\n{gcode}\r\n--{b}--\r\n")
    put("fuzz_multipart_form", typ + curl, "prusaslicer-upload")
    w = "----WebKitFormBoundaryx7ZbQ1"
    browser = (f"--{w}\r\nContent-Disposition: form-data; name=\"file\"; "
               f"filename*=UTF-8''t%C3%A9st.yaml\r\nContent-Type: application/x-yaml\r\n\r\n"
               f"zipfab: 1\r\n--{w}\r\nContent-Disposition: form-data; name=\"printer\"\r\n\r\n"
               f"sim1\r\n--{w}--\r\n")
    put("fuzz_multipart_form", f"multipart/form-data; boundary=\"{w}\"\n" + browser, "browser-upload")
    put("fuzz_multipart_form", typ + curl[: len(curl) // 2], "cut-off")
    put("fuzz_multipart_form", "multipart/form-data; boundary=b\npreamble\n--b\nContent-Disposition: "
        "form-data; name=x\n\nA\n--b--", "bare-line-feeds")


def main():
    with tempfile.TemporaryDirectory() as tmp:
        work = pathlib.Path(tmp)
        if os.environ.get("ZIPFAB_SEEDS_ONLY") == "streamer":
            streamer_replies()
            return
        control_socket()
        printer_reply()
        streamer_replies()
        gcode(work)
        stl()
        yaml_files()
        journal(work)
        multipart_form()
    for d in sorted(CORPUS.iterdir()):
        print(f"{d.name}: {len(list(d.iterdir()))} seeds")


if __name__ == "__main__":
    main()
