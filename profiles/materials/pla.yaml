# Generic PLA.
material_name: PLA
hotend_temperature_c: 210
first_layer_hotend_temperature_c: 215
standby_temperature_c: 170
bed_temperature_c: 60
first_layer_bed_temperature_c: 60
fan_speed_percent: 100
fan_start_layer: 1
filament_density_g_cm3: 1.24
extrusion_multiplier: 1.0
retract_length: 1
retract_speed_mm_s: 35
