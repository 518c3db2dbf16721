# A generic Marlin 2 printer with a 200 x 200 mm bed, 0.4 mm nozzle, 1.75 mm filament.
printer_name: Generic Marlin
bed_width: 200
bed_depth: 200
max_height: 200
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
  M84
park_x: 0
park_y: 200
pause_lift: 20
pause_retract_length: 2
pause_mode: host
serial_baud: 115200
rx_buffer_bytes: 128
command_buffer_lines: 4
max_acceleration_mm_s2: 1000
max_z_speed_mm_s: 10
# The firmware's own idle timers (docs/operator.md, "How long a pause can last"): Marlin 2.1.3+
# built with HOTEND_IDLE_TIMEOUT turns the hotend and the bed off after 5 min without extrusion
# (M86); M85 halts an inactive printer. Firmware without them answers "Unknown command".
idle_timeout_s: 300
pause_disarm_gcode: |
  M86 S0 ; hotend idle timeout off
  M85 S0 ; inactivity shutdown off
pause_restore_gcode: |
  M86 S{idle_timeout_s}
