# Ultimaker S5 (the StructCurves paper's printer), AA 0.4 print core, 2.85 mm filament.
# It prints from its own storage, so the mesh pause is written as a firmware sequence.
printer_name: Ultimaker S5
bed_width: 330
bed_depth: 240
max_height: 300
nozzle_diameter: 0.4
filament_diameter: 2.85
gcode_flavour: marlin
relative_e: false
start_gcode: |
  M140 S{first_layer_bed_temperature_c}
  M104 S{first_layer_hotend_temperature_c}
  G28 ; home
  M190 S{first_layer_bed_temperature_c}
  M109 S{first_layer_hotend_temperature_c}
  G92 E0
end_gcode: |
  M104 S0
  M140 S0
  M107
  G91
  G1 Z10 F600
  G90
  M84
park_x: 165
park_y: 240
pause_lift: 20
pause_retract_length: 6.5
pause_mode: m0
serial_baud: 250000
rx_buffer_bytes: 128
command_buffer_lines: 16
max_acceleration_mm_s2: 3000
max_z_speed_mm_s: 10
