# A short straight StructCurve for the daemon's end-to-end tests: on the 100 × 40 mm bed of
# small-bed.yaml its two segments need two plates, each with a mesh pause.
zipfab: 1
kind: structcurve
name: two-plates
spline:
  control_points:
    - [0, 0, 0]
    - [30, 0, 0]
    - [60, 0, 0]
    - [90, 0, 0]
  theta_deg: [0, 0, 0, 0]
template: revolute-a
tooth: {pitch: 10, width: 18, height: 4}
tolerance: 0.8
printer: prusa-mk4
material: pla
mesh: fiberglass-screen-0.3
set: {}
