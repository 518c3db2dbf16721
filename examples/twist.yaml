# A twisting handrail: the teeth turn from θ 0° to 90° along a rising quarter turn.
zipfab: 1
kind: structcurve
name: twist
spline:
  control_points:
    - [0, 0, 0]
    - [120, 0, 20]
    - [240, 60, 60]
    - [300, 160, 100]
  theta_deg: [0, 30, 60, 90]
template: revolute-a
tolerance: 0.8
printer: prusa-mk4
material: pla
mesh: fiberglass-screen-0.3
