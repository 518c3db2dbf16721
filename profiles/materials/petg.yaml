# Generic PETG: hotter, less fan, and a bed that must stay hot through the mesh pause.
material_name: PETG
hotend_temperature_c: 240
first_layer_hotend_temperature_c: 235
standby_temperature_c: 190
bed_temperature_c: 85
first_layer_bed_temperature_c: 85
fan_speed_percent: 40
fan_start_layer: 2
filament_density_g_cm3: 1.27
extrusion_multiplier: 1.0
retract_length: 1.2
retract_speed_mm_s: 30
