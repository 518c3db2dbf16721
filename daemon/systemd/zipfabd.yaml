# zipfabd's configuration: copy to /etc/zipfab/zipfabd.yaml (the unit starts
# `zipfabd --config /etc/zipfab/zipfabd.yaml`) and edit the printers.
# Unknown keys are errors (zipfabd names the file, line and key and does not start).

# The job journal (jobs/000001/...). The unit's StateDirectory=zipfab creates it.
state_dir: /var/lib/zipfab
# The control socket (mode 0660). The unit's RuntimeDirectory=zipfab creates /run/zipfab.
socket: /run/zipfab/zipfabd.sock
# Group of the socket; only root, the daemon's user and members of this group may connect.
# "" = the daemon's own group.
group: zipfab
# trace | debug | info | warn | error
log_level: info

# The web server (docs/web.md): off without this key. Beyond loopback it starts only once an API
# key exists (`sudo zipfab api-key create NAME`); put TLS in front with a reverse proxy.
# http:
#   listen: [127.0.0.1:8090]   # ADDRESS:PORT, one or a list ("0.0.0.0:8090": every interface)
#   trust_loopback: false      # true: requests from this machine need no key
#   api_keys: /var/lib/zipfab/api-keys   # the default: <state_dir>/api-keys
#   upload_max_mb: 200         # uploads (slicers, the page) beyond it get 413
#   max_sessions: 16           # logged-in browsers at once; one more login gets 503

printers:
  # A real printer on USB. Prefer a stable path: /dev/serial/by-id/usb-..., or usb:<serial
  # number> (`zipfab ports` lists both), over /dev/ttyACM0, which can change at replug.
  # - name: mk4
  #   port: /dev/serial/by-id/usb-Prusa_Research__prusa3d.com__Original_Prusa_MK4_XXXXXXXX-if00
  #   profile: prusa-mk4
  #   material: pla
  #   mesh: fiberglass-screen-0.3      # default mesh of STL jobs (zipfab submit --mesh)
  #   set: [layer_height=0.2]          # key=value settings applied to every job
  #   reply_timeout_s: 6               # silence before an M105 probe (and between probes)

  # The built-in simulated printer: zipfabd starts zipfab-sim on a pty. Try the queue, the
  # mesh pause and `zipfab tui` without hardware.
  - name: sim
    port: sim
    profile: generic-marlin
    material: pla
    mesh: fiberglass-screen-0.3
    sim:
      time_scale: 0.05       # real seconds per simulated second of motion
      heat_time_scale: 0.05  # real seconds per simulated second of heating
