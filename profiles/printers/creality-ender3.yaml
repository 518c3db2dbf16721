# Creality Ender-3 (Marlin 2 firmware), 0.4 mm nozzle, Bowden extruder.
printer_name: Creality Ender-3
bed_width: 220
bed_depth: 220
max_height: 250
nozzle_diameter: 0.4
filament_diameter: 1.75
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
  G1 X0 Y220 F3000 ; present the print
  M84
park_x: 0
park_y: 220
pause_lift: 20
pause_retract_length: 5
pause_mode: host
serial_baud: 115200
rx_buffer_bytes: 128
command_buffer_lines: 4
max_acceleration_mm_s2: 500
max_z_speed_mm_s: 5
retract_min_travel: 1.5
