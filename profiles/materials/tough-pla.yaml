# Tough PLA (the StructCurves paper's material): PLA with higher impact strength.
material_name: Tough PLA
hotend_temperature_c: 215
first_layer_hotend_temperature_c: 215
standby_temperature_c: 175
bed_temperature_c: 60
first_layer_bed_temperature_c: 60
fan_speed_percent: 100
fan_start_layer: 1
filament_density_g_cm3: 1.22
extrusion_multiplier: 1.0
retract_length: 1
retract_speed_mm_s: 35
