# One rib of a boat: a 1.5 m arch at θ 0°, so the structure bends in its own plane (stiffest).
# It is far longer than the bed: the pipeline cuts each chain into segments and packs them.
zipfab: 1
kind: structcurve
name: boat-arch
spline:
  control_points:
    - [0, 0, 0]
    - [0, 0, 280]
    - [220, 0, 470]
    - [500, 0, 470]
    - [780, 0, 470]
    - [1000, 0, 280]
    - [1000, 0, 0]
  theta_deg: [0, 0, 0, 0, 0, 0, 0]
template: revolute-a
tooth: {pitch: 10, width: 24, height: 6}
tolerance: 0.8
printer: prusa-mk4
material: tough-pla
mesh: fiberglass-screen-0.3
