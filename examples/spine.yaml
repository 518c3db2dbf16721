# A spine brace: a gentle S in the sagittal plane at θ 90°, so the structure bends out of its
# plane like a belt and stays slightly flexible against the back.
zipfab: 1
kind: structcurve
name: spine
spline:
  control_points:
    - [0, 0, 0]
    - [0, 25, 100]
    - [0, -25, 200]
    - [0, 0, 300]
    - [0, 25, 400]
    - [0, 20, 450]
    - [0, 0, 500]
  theta_deg: [90, 90, 90, 90, 90, 90, 90]
template: revolute-b
tooth: {pitch: 10, width: 24, height: 8}
tolerance: 0.8
printer: prusa-mk4
material: petg
mesh: polyester-tulle-0.15
