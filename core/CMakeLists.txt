# zipfab_core: what every library shares and that belongs to none of them: the InputError every
# refusal of user input is, bounded excerpts of hostile text for messages, the "did you mean"
# of unknown names, the net that keeps a callback's exception out of an event loop, and the
# one atomic writer of output files.
add_library(zipfab_core STATIC atomic_output.cpp closest_name.cpp excerpt.cpp)
zipfab_layer_view(zipfab_core core)
target_link_libraries(zipfab_core PUBLIC fmt::fmt spdlog::spdlog)
