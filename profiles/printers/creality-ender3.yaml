# Creality Ender-3 (Marlin 2 firmware), 0.4 mm nozzle, Bowden extruder: the generic Marlin
# printer with Creality's bed, a slower Z and acceleration, and no firmware idle timers.
inherits: generic-marlin
printer_name: Creality Ender-3
bed_width: 220
bed_depth: 220
max_height: 250
end_gcode: |
  M104 S0
  M140 S0
  M107
  G91
  G1 Z10 F600
  G90
  G1 X0 Y220 F3000 ; present the print
  M84
park_y: 220
pause_retract_length: 5
max_acceleration_mm_s2: 500
max_z_speed_mm_s: 5
retract_min_travel: 1.5
# Creality's stock Marlin 2.0 is built without HOTEND_IDLE_TIMEOUT: nothing to disarm.
idle_timeout_s: 0
pause_disarm_gcode: ""
pause_restore_gcode: ""
