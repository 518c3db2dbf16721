# Original Prusa i3 MK3S/MK3S+ (Prusa-Firmware 3.x), 0.4 mm nozzle.
printer_name: Prusa i3 MK3S
bed_width: 250
bed_depth: 210
max_height: 210
nozzle_diameter: 0.4
filament_diameter: 1.75
gcode_flavour: marlin
relative_e: true
start_gcode: |
  M862.3 P "MK3S" ; printer model check
  G90 ; absolute coordinates
  M140 S{first_layer_bed_temperature_c}
  M104 S{first_layer_hotend_temperature_c}
  M190 S{first_layer_bed_temperature_c}
  M109 S{first_layer_hotend_temperature_c}
  G28 W ; home all without mesh bed level
  G80 ; mesh bed levelling
  G92 E0
end_gcode: |
  M104 S0
  M140 S0
  M107
  G1 X0 Y200 F3000 ; present the print
  M84
park_x: 211
park_y: 0
pause_lift: 20
pause_retract_length: 0.8
pause_mode: host
serial_baud: 115200
rx_buffer_bytes: 128
command_buffer_lines: 4
max_acceleration_mm_s2: 1250
max_z_speed_mm_s: 12
# Prusa-Firmware 3.x's safety timer switches the heaters off after 30 min of an idle printer; M86 sets it
# (S0: off). See docs/operator.md, "How long a pause can last".
idle_timeout_s: 1800
pause_disarm_gcode: |
  M86 S0 ; safety timer off
pause_restore_gcode: |
  M86 S{idle_timeout_s}
