# A small-bed printer for the daemon's end-to-end tests: a short design needs two plates on it.
printer_name: Small bed (test)
bed_width: 100
bed_depth: 40
max_height: 100
nozzle_diameter: 0.4
filament_diameter: 1.75
gcode_flavour: marlin
relative_e: true
park_x: 90
park_y: 35
