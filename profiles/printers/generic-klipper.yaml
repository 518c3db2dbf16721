# A generic Klipper printer (Marlin-like G-code through Klipper's pseudo terminal), 235 x 235 mm
# bed, 0.4 mm nozzle, 1.75 mm filament. Klipper's [idle_timeout] runs TURN_OFF_HEATERS and M84
# after 600 s of an idle toolhead: the pause disarms it and the resume restores it.
printer_name: Generic Klipper
bed_width: 235
bed_depth: 235
max_height: 250
nozzle_diameter: 0.4
filament_diameter: 1.75
gcode_flavour: klipper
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
park_x: 0
park_y: 235
pause_lift: 20
pause_retract_length: 1
pause_mode: host
serial_baud: 250000
rx_buffer_bytes: 4096
command_buffer_lines: 8
max_acceleration_mm_s2: 3000
max_z_speed_mm_s: 10
idle_timeout_s: 600
idle_timeout_stops_motors: true
pause_disarm_gcode: |
  SET_IDLE_TIMEOUT TIMEOUT=86400 ; a day: motors and heaters stay on
pause_restore_gcode: |
  SET_IDLE_TIMEOUT TIMEOUT={idle_timeout_s}
# A dwell restarts Klipper's idle timer; M105 alone does not.
pause_keepalive_gcode: G4 P1
# After the motors went off Klipper knows no axis: home X and Y, declare the parked Z.
pause_rehome_gcode: |
  G28 X Y
  SET_KINEMATIC_POSITION Z={park_z}
