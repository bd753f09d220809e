# The soccer simulator (sim/) and its wire protocol (sim/protocol). Expected numbers in
# these suites are computed by hand from shared/reference/soccer-server-facts.md.
mural_cc_test(NAME sim_world_test SRCS world_test.cc DEPS mural::sim LABELS sim)
mural_cc_test(NAME sim_sensor_test SRCS sensor_test.cc DEPS mural::sim LABELS sim)
mural_cc_test(NAME sim_codec_test SRCS codec_test.cc DEPS mural::protocol LABELS unit)
mural_cc_test(NAME sim_trace_test SRCS trace_test.cc DEPS mural::sim LABELS sim)
mural_cc_test(NAME sim_params_test SRCS params_test.cc DEPS mural::sim LABELS unit)
mural_cc_test(NAME sim_game_log_test SRCS game_log_test.cc DEPS mural::sim LABELS sim)
# Real `mural sim serve` processes over real UDP on loopback (free ports, stopped by PID).
mural_cc_test(NAME sim_udp_server_test SRCS udp_server_test.cc DEPS mural::sim LABELS system)
target_compile_definitions(sim_udp_server_test PRIVATE MURAL_BIN="$<TARGET_FILE:mural>")
add_dependencies(sim_udp_server_test mural)
# A game log of `mural sim serve --synch --log`, read by a strict rcg v5 reader written from
# the format's description (every line kind, 22 player slots per show, the server's names).
add_test(NAME sim_rcg_reader_test
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/rcg_reader_test.py $<TARGET_FILE:mural>)
set_tests_properties(sim_rcg_reader_test PROPERTIES LABELS "sim;system" TIMEOUT 120)
