# Original Prusa MK4 (Buddy firmware, Marlin-derived), 0.4 mm nozzle.
printer_name: Prusa MK4
bed_width: 250
bed_depth: 210
max_height: 220
nozzle_diameter: 0.4
filament_diameter: 1.75
gcode_flavour: marlin
relative_e: true
start_gcode: |
  M862.3 P "MK4" ; printer model check
  M17 ; enable steppers
  G90 ; absolute coordinates
  M140 S{first_layer_bed_temperature_c}
  M104 S{standby_temperature_c} ; soak without oozing while homing
  G28 ; home
  M190 S{first_layer_bed_temperature_c}
  G29 ; mesh bed levelling
  M109 S{first_layer_hotend_temperature_c}
  G92 E0
end_gcode: |
  M104 S0 ; hotend off
  M140 S0 ; bed off
  M107 ; fan off
  G91
  G1 Z10 F720 ; lift away from the part
  G90
  G1 X241 Y170 F3600 ; park
  M84 ; motors off
park_x: 241
park_y: 170
pause_lift: 20
pause_retract_length: 0.8
pause_mode: host
serial_baud: 115200
rx_buffer_bytes: 128
command_buffer_lines: 4
max_acceleration_mm_s2: 2500
max_z_speed_mm_s: 12
# the Buddy firmware's safety timer switches the heaters off after 30 min of an idle printer; M86 sets it
# (S0: off). See docs/operator.md, "How long a pause can last".
idle_timeout_s: 1800
pause_disarm_gcode: |
  M86 S0 ; safety timer off
pause_restore_gcode: |
  M86 S{idle_timeout_s}
