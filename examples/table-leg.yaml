# A table leg: a straight foot that curves up into a vertical post. The teeth start stiff
# (θ 0°, bending in their own plane) and turn to 90° where the glass top rests on them.
zipfab: 1
kind: structcurve
name: table-leg
spline:
  control_points:            # piecewise cubic Bézier, 3n+1 points, mm
    - [0, 0, 0]
    - [60, 0, 0]
    - [120, 0, 60]
    - [120, 0, 120]
  theta_deg: [0, 0, 90, 90]  # tooth orientation at each control point, interpolated along the curve
template: revolute-a         # revolute-a | revolute-b
tooth: {pitch: 10, width: 24, height: 6}
tolerance: 0.8               # mm, 0.6–1.2 recommended
printer: prusa-mk4
material: pla
mesh: fiberglass-screen-0.3
set: {}                      # optional setting overrides, as --set
