# A short straight StructCurve for the noisy-line test: one plate on small-bed.yaml with its
# mesh pause, small enough to print one line at a time on a paced link in a minute.
zipfab: 1
kind: structcurve
name: short-bar
spline:
  control_points:
    - [0, 0, 0]
    - [14, 0, 0]
    - [28, 0, 0]
    - [42, 0, 0]
  theta_deg: [0, 0, 0, 0]
template: revolute-a
tooth: {pitch: 10, width: 18, height: 3}
tolerance: 0.8
printer: prusa-mk4
material: pla
mesh: fiberglass-screen-0.3
set: {}
